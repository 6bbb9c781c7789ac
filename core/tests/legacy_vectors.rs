//! The legacy variants against the test vectors produced by running the original MATLAB code
//! (tests/vectors/README.md). These pin `tcst2018` and `acc2017` to the published runs.

mod common;
use common::*;
use ultraspine_core::*;

const STATE2D: [&str; 6] = ["x", "z", "theta", "dx", "dz", "dtheta"];

#[test]
fn tcst2018_derivatives_lengths_and_tensions() {
    let t = Table::load("2d_xidot_test_vectors.csv");
    let model = SpineModel::new(SpineParams::tcst2018()).unwrap();
    let mut worst = 0.0f64;
    for r in 0..t.rows.len() {
        let x = t.pick(r, &names(&STATE2D));
        let u = t.pick(r, &names(&["u1", "u2", "u3", "u4"]));
        let mut l = [0.0; 4];
        model.cable_lengths(&x, &mut l);
        let mut ld = [0.0; 4];
        model.cable_length_rates(&x, &mut ld);
        let mut tens = [0.0; 4];
        model.tensions(&x, &u, &mut tens);
        let mut xd = [0.0; 6];
        model.derivative(&x, &u, &mut xd);
        for c in 0..4 {
            worst = worst.max(rel(l[c], t.get(r, &format!("L{}", c + 1)), 1e-3));
            worst = worst.max(rel(ld[c], t.get(r, &format!("dL{}", c + 1)), 1e-3));
            let traw = t.get(r, &format!("T{}_raw", c + 1));
            worst = worst.max(rel(tens[c], traw.max(0.0), 1e-3));
        }
        for (i, name) in ["acc2_x", "acc2_z", "acc2_th"].iter().enumerate() {
            // Accelerations near zero (the symmetric cases) are compared against 1 m/s².
            worst = worst.max(rel(xd[3 + i], t.get(r, name), 1.0));
        }
    }
    eprintln!("max relative error {worst:e}");
    assert!(worst < 1e-12, "worst relative error {worst:e}");
}

#[test]
fn tcst2018_euler_run_matches_original() {
    let t = Table::load("2d_sim_example_dyn2_dt1e-3.csv");
    let params = SpineParams {
        internal_step: 1e-3,
        ..SpineParams::tcst2018()
    };
    let x0 = t.pick(0, &names(&STATE2D));
    let mut spine = Spine::with_state(params, &x0).unwrap();
    let u = [0.1, 0.12, 0.05, 0.06];
    let mut worst = 0.0f64;
    for r in 1..t.rows.len() {
        spine.step(&u).unwrap();
        let want = t.pick(r, &names(&STATE2D));
        for i in 0..6 {
            worst = worst.max(rel(spine.state()[i], want[i], 1.0));
        }
    }
    eprintln!("max relative error {worst:e}");
    assert!(worst < 1e-12, "worst relative error {worst:e}");
}

fn want_pos(t: &Table, cols: &[String], k: usize, i: usize) -> f64 {
    t.pick(k, cols)[i]
}

fn acc2017_model() -> SpineModel {
    SpineModel::new(SpineParams::acc2017()).unwrap()
}

#[test]
fn acc2017_tensions_and_accelerations() {
    let t = Table::load("3d_accel_test_vectors.csv");
    let model = acc2017_model();
    let r0 = model.params().nominal_rest_lengths();
    let (mut worst_t, mut worst_a) = (0.0f64, 0.0f64);
    for r in 0..t.rows.len() {
        let x = t.pick(r, &state3d_names(""));
        let u = retraction_to_rest(&t.pick(r, &(1..=24).map(|j| format!("u{j}")).collect::<Vec<_>>()), &r0);
        let mut tens = [0.0; 24];
        model.tensions(&x, &u, &mut tens);
        for k in 0..3 {
            for c in 0..8 {
                let want = t.get(r, &format!("Te{}_v{}", c + 1, k + 2));
                worst_t = worst_t.max(rel(tens[8 * k + c], want, 1.0));
            }
        }
        // Accelerations from the original tensions (duct_accel(state, Te)).
        let te: Vec<f64> = (0..3)
            .flat_map(|k| (0..8).map(move |c| (k, c)))
            .map(|(k, c)| t.get(r, &format!("Te{}_v{}", c + 1, k + 2)))
            .collect();
        let mut xd = [0.0; 36];
        model.derivative_with_tensions(&x, &te, &mut xd);
        for k in 0..3 {
            for (i, s) in ["x", "y", "z", "T", "G", "P"].iter().enumerate() {
                let want = t.get(r, &format!("dd{s}{}", k + 2));
                worst_a = worst_a.max(rel(xd[12 * k + 6 + i], want, 1.0));
            }
        }
    }
    eprintln!("acc2017 tensions {worst_t:e}, accelerations {worst_a:e} (relative)");
    assert!(worst_t < 1e-12, "tension error {worst_t:e}");
    assert!(worst_a < 1e-12, "acceleration error {worst_a:e}");
}

#[test]
fn reference_trajectories_match_original() {
    let t = Table::load("2d_reference_trajectory_and_uref.csv");
    let r = bending_reference(ModelKind::Spine2d, 1, Timing::Paper);
    assert_eq!(r.len(), t.rows.len());
    let cols = names(&["x_ref", "z_ref", "theta_ref", "dx_ref", "dz_ref", "dtheta_ref"]);
    let mut worst_pos = 0.0f64;
    let mut worst_vel = 0.0f64;
    for k in 0..r.len() {
        let want = t.pick(k, &cols);
        for i in 0..3 {
            worst_pos = worst_pos.max((r.states[k][i] - want[i]).abs());
            // Velocities are forward differences over 1e-5 s: the position rounding (1e-17)
            // is amplified 1e5 times, so they are compared relative to their size.
            worst_vel = worst_vel.max(rel(r.states[k][3 + i], want[3 + i], 1.0));
        }
    }
    eprintln!("2D reference: positions {worst_pos:e} abs, velocities {worst_vel:e} rel");
    assert!(worst_pos < 1e-15, "2D reference positions: {worst_pos:e}");
    assert!(worst_vel < 1e-10, "2D reference velocities: {worst_vel:e}");

    let t = Table::load("3d_reference_trajectory_acc2017.csv");
    let r = bending_reference(ModelKind::Spine3d, 3, Timing::Paper);
    assert_eq!(r.len(), t.rows.len());
    let cols = state3d_names("");
    let mut worst = 0.0f64;
    for k in 0..r.len() {
        let want = t.pick(k, &cols);
        for b in 0..3 {
            // Positions and angles as the original; the original's velocities are all zero,
            // the product's are the path's forward differences (checked below).
            for i in 0..6 {
                worst = worst.max((r.states[k][12 * b + i] - want[12 * b + i]).abs());
                let (a, c) = if k + 1 < r.len() { (k, k + 1) } else { (k - 1, k) };
                let fd = (want_pos(&t, &cols, c, 12 * b + i) - want_pos(&t, &cols, a, 12 * b + i)) / 1e-3;
                assert!((r.states[k][12 * b + 6 + i] - fd).abs() < 1e-12, "velocity {k} {b} {i}");
            }
        }
    }
    eprintln!("3D reference: {worst:e} abs");
    assert!(worst < 1e-15, "3D reference: {worst:e}");
}

#[test]
fn tcst2018_replays_published_closed_loop() {
    let t = Table::load("2d_mpc_published_nodisturb_replay.csv");
    let rec = names(&["x_rec", "z_rec", "theta_rec", "dx_rec", "dz_rec", "dtheta_rec"]);
    let ucols = names(&["u1_applied", "u2_applied", "u3_applied", "u4_applied"]);
    let mut spine = Spine::with_state(SpineParams::tcst2018(), &t.pick(0, &rec)).unwrap();
    let mut worst = 0.0f64;
    for k in 0..t.rows.len() - 1 {
        spine.control_step(&t.pick(k, &ucols)).unwrap();
        let want = t.pick(k + 1, &rec);
        for i in 0..6 {
            worst = worst.max(rel(spine.state()[i], want[i], 1e-3));
        }
    }
    eprintln!("tcst2018 published closed-loop replay: {worst:e} relative");
    assert!(worst < 1e-10, "closed-loop replay: {worst:e}");
}

fn replay_3d(file: &str) -> (f64, f64, f64) {
    let t = Table::load(file);
    let model = acc2017_model();
    let r0 = model.params().nominal_rest_lengths();
    let rec = state3d_names("_rec");
    let one = state3d_names("_onestep");
    let ucols: Vec<String> = (1..=24).map(|j| format!("u{j}")).collect();
    // One-step maps from recorded state k−1 with input u(k), from step 2 on; step 1 starts
    // at the exactly symmetric rest pose, where the generated code's L̇ artefact acts (§3.3),
    // and is checked on its own (`acc2017_first_published_step_carries_the_rate_artefact`).
    let mut worst_one = 0.0f64;
    for k in 2..t.rows.len() {
        let mut x = t.pick(k - 1, &rec);
        let u = retraction_to_rest(&t.pick(k, &ucols), &r0);
        model.integrate(&mut x, &u, 1);
        let want = t.pick(k, &one);
        for i in 0..36 {
            worst_one = worst_one.max(rel(x[i], want[i], 1.0));
        }
    }
    // Open-loop replay of every recorded input from the recorded initial state.
    let mut x = t.pick(0, &rec);
    let (mut worst_pos, mut worst_ang) = (0.0f64, 0.0f64);
    for k in 1..t.rows.len() {
        let u = retraction_to_rest(&t.pick(k, &ucols), &r0);
        model.integrate(&mut x, &u, 1);
        let want = t.pick(k, &rec);
        for b in 0..3 {
            for i in 0..3 {
                worst_pos = worst_pos.max((x[12 * b + i] - want[12 * b + i]).abs());
                worst_ang = worst_ang.max((x[12 * b + 3 + i] - want[12 * b + 3 + i]).abs());
            }
        }
    }
    (worst_one, worst_pos, worst_ang)
}

/// Largest absolute difference of the first published step (rest pose, the LP's first input)
/// from the recording.
fn first_published_step(file: &str) -> f64 {
    let t = Table::load(file);
    let model = acc2017_model();
    let r0 = model.params().nominal_rest_lengths();
    let ucols: Vec<String> = (1..=24).map(|j| format!("u{j}")).collect();
    let mut x = t.pick(0, &state3d_names("_rec"));
    model.integrate(&mut x, &retraction_to_rest(&t.pick(1, &ucols), &r0), 1);
    let want = t.pick(1, &state3d_names("_onestep"));
    (0..36).map(|i| (x[i] - want[i]).abs()).fold(0.0, f64::max)
}

#[test]
fn acc2017_first_published_step_carries_the_rate_artefact() {
    // With L̇ = 0 on the chords with an exactly zero component (the vertical cables between
    // the shifted vertebrae 2 and 3), the first step is within 2e-4 of the recording; the clean
    // L̇ = d·v/L is 6.0e-3 off (in Ġ of vertebra 3). The rest of the difference is the part of
    // the generated expression not known from the spec; it affects this one step only.
    for file in [
        "3d_mpc_published_nonoise_recorded.csv",
        "3d_mpc_published_withnoise_recorded.csv",
    ] {
        let worst = first_published_step(file);
        eprintln!("{file}: first step {worst:e}");
        assert!(worst < 2e-4, "{file}: first step {worst:e}");
    }
}

#[test]
fn acc2017_replays_published_run_without_noise() {
    let (one, pos, ang) = replay_3d("3d_mpc_published_nonoise_recorded.csv");
    eprintln!("acc2017 published run: one-step maps {one:e} rel, replay {pos:e} m, {ang:e} rad");
    assert!(one < 1e-12, "one-step maps: {one:e}");
    // 5.5e-7 m and 5.2e-7 rad: what is left of the first step's artefact (see above).
    assert!(pos < 1e-6, "replay position: {pos:e} m");
    assert!(ang < 1e-6, "replay angle: {ang:e} rad");
}

#[test]
fn acc2017_one_step_maps_of_noisy_run() {
    // The noisy run's recorded states include the injected noise, so only the one-step maps
    // (recorded state k−1 → noise-free state k) are comparable.
    let (one, _, _) = replay_3d("3d_mpc_published_withnoise_recorded.csv");
    eprintln!("acc2017 noisy run: one-step maps {one:e} rel");
    assert!(one < 1e-12, "one-step maps: {one:e}");
}

#[test]
fn acc2017_open_loop_runs_from_rest() {
    // The first steps are touched by the generated-code L̇ artefact at the exactly symmetric
    // rest pose (README: about 1e-6), so the whole run is compared to that looser bound.
    for (file, per_vertebra) in [
        ("3d_sim_rest_u0_dt1e-3.csv", [0.0; 8]),
        (
            "3d_sim_rest_uconst_dt1e-3.csv",
            [0.02, 0.01, 0.01, 0.01, 0.02, 0.02, 0.02, 0.02],
        ),
    ] {
        let t = Table::load(file);
        let model = acc2017_model();
        let r0 = model.params().nominal_rest_lengths();
        let u: Vec<f64> = (0..24).map(|j| r0[j] - per_vertebra[j % 8]).collect();
        let cols = state3d_names("");
        let mut x = t.pick(0, &cols);
        let mut worst = 0.0f64;
        let mut worst_one = 0.0f64;
        for k in 1..t.rows.len() {
            model.integrate(&mut x, &u, 1);
            let want = t.pick(k, &cols);
            for b in 0..3 {
                for i in 0..6 {
                    worst = worst.max((x[12 * b + i] - want[12 * b + i]).abs());
                }
            }
            if k >= 3 {
                // One step from the original's own state k−1, once the symmetry is broken.
                let mut y = t.pick(k - 1, &cols);
                model.integrate(&mut y, &u, 1);
                for i in 0..36 {
                    worst_one = worst_one.max(rel(y[i], want[i], 1.0));
                }
            }
        }
        eprintln!("{file}: one-step maps from step 3 on {worst_one:e}");
        assert!(worst_one < 1e-12, "{file}: one-step {worst_one:e}");
        eprintln!("{file}: max |Δ| over the run {worst:e}");
        assert!(worst < 5e-6, "{file}: {worst:e}");
    }
}
