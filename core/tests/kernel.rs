//! The specialised physical kernel against the generic, differentiable path: per evaluation
//! and per step at random states and inputs (slack, taut and taut-but-compressing cables), and
//! over 1 000 steps against the generic path's own rounding drift. Run with `--nocapture` to
//! see the measured figures (README, "Performance of the core").

mod common;

use common::cases::{Rng, cable_census, models, random_case};
use ultraspine_core::*;

/// Norm-wise relative difference `max |a − b| / max |b|`.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

#[test]
fn the_kernel_serves_the_physical_variant_and_the_generic_path_everything_else() {
    for (label, model) in models() {
        assert!(model.uses_kernel(), "{label}");
    }
    for p in [
        SpineParams::tcst2018(),
        SpineParams::acc2017(),
        SpineParams {
            integrator: Integrator::LegacyStaging,
            ..SpineParams::spine3d(3)
        },
    ] {
        assert!(!SpineModel::new(p).unwrap().uses_kernel());
    }
}

#[test]
fn kernel_derivative_and_step_agree_with_the_generic_path_to_1e_13_at_random_states() {
    let mut rng = Rng(7);
    for (label, model) in models() {
        let ns = model.n_states();
        let (mut worst_f, mut worst_step) = (0.0f64, 0.0f64);
        let mut census = [0; 3];
        for _ in 0..200 {
            let (x, u) = random_case(&model, &mut rng);
            let c = cable_census(&model, &x, &u);
            for i in 0..3 {
                census[i] += c[i];
            }
            let (mut fk, mut fg) = (vec![0.0; ns], vec![0.0; ns]);
            model.derivative(&x, &u, &mut fk);
            model.derivative_generic(&x, &u, &mut fg);
            worst_f = worst_f.max(rel(&fk, &fg));
            let (mut xk, mut xg) = (x.clone(), x.clone());
            model.integrate(&mut xk, &u, 1);
            model.integrate_generic(&mut xg, &u, 1);
            worst_step = worst_step.max(rel(&xk, &xg));
        }
        eprintln!(
            "{label}: ẋ {worst_f:.1e}, one step {worst_step:.1e} relative; cables slack / pulling / taut without \
             tension: {census:?}"
        );
        assert!(
            census.iter().all(|&n| n > 0),
            "{label}: every cable regime must occur {census:?}"
        );
        assert!(worst_f <= 1e-13, "{label}: ẋ differs by {worst_f:e}");
        assert!(worst_step <= 1e-13, "{label}: one step differs by {worst_step:e}");
    }
}

/// A start state and the one-step map that advances it.
type Trajectory<'a> = (Vec<f64>, &'a dyn Fn(&mut [f64]));

/// Largest norm-wise relative distance between two trajectories of `steps` steps (one step
/// per sample).
fn trajectory_gap(steps: usize, (mut xa, step_a): Trajectory, (mut xb, step_b): Trajectory) -> f64 {
    let mut worst = 0.0f64;
    for _ in 0..steps {
        step_a(&mut xa);
        step_b(&mut xb);
        worst = worst.max(rel(&xa, &xb));
    }
    worst
}

#[test]
fn over_1000_steps_the_kernel_stays_within_the_generic_paths_own_rounding_drift() {
    // The generic path's drift: the same generic trajectory from a state one ulp away in
    // every component (what any change of operation order does to the first step). The
    // kernel's trajectory must stay within a small multiple of it (a floor of 1e-14 covers
    // models so damped that a 1-ulp perturbation dies out at once).
    let mut rng = Rng(11);
    for (label, model) in models() {
        let x0 = model.rest_state();
        let u0 = model
            .inverse_statics(&x0, &StaticsOptions::default())
            .unwrap()
            .rest_lengths;
        let mut x = x0.clone();
        let d = model.dof();
        for b in 0..model.n_bodies() {
            for i in 0..d {
                x[2 * d * b + d + i] = rng.sym(if i < d / 2 { 0.05 } else { 0.5 });
            }
        }
        let u: Vec<f64> = u0.iter().map(|r| r * (1.0 + rng.sym(0.01))).collect();
        let generic = |s: &mut [f64]| model.integrate_generic(s, &u, 1);
        let kernel = |s: &mut [f64]| model.integrate(s, &u, 1);
        let nudged: Vec<f64> = x.iter().map(|v| v.next_up()).collect();
        let drift = trajectory_gap(1000, (nudged, &generic), (x.clone(), &generic));
        let gap = trajectory_gap(1000, (x.clone(), &kernel), (x.clone(), &generic));
        eprintln!("{label}: 1000 steps, kernel vs generic {gap:.1e}; generic 1-ulp drift {drift:.1e}");
        assert!(gap <= 10.0 * drift.max(1e-15), "{label}: gap {gap:e}, drift {drift:e}");
    }
}

#[test]
fn every_face_steps_the_same_numbers_as_the_kernel_bit_for_bit() {
    // Spine (what the env, FMUs, controllers and benchmark step) against the model's integrate.
    for (label, model) in models() {
        let p = model.params().clone();
        let u = model
            .inverse_statics(&model.rest_state(), &StaticsOptions::default())
            .unwrap()
            .rest_lengths;
        let mut x0 = model.rest_state();
        x0[0] += 1e-3;
        let mut spine = Spine::with_state(p.clone(), &x0).unwrap();
        for _ in 0..5 {
            spine.control_step(&u).unwrap();
        }
        let mut x = x0.clone();
        model.integrate(&mut x, &u, 5 * p.control_substeps as usize);
        assert_eq!(spine.state(), &x[..], "{label}");
        let mut xd = vec![0.0; model.n_states()];
        model.derivative(&x, &u, &mut xd);
        assert_eq!(spine.derivative(&u).unwrap(), xd, "{label}");
    }
}

#[test]
fn a_linearisations_value_is_the_kernels_to_the_bit() {
    // The dual numbers' stage points are the kernel's (their values replaced by the kernel's
    // derivatives), so an MPC's affine offset is the plant's step, not the generic path's.
    let mut rng = Rng(13);
    for (label, model) in models() {
        let (x, u) = random_case(&model, &mut rng);
        let mut step = x.clone();
        model.integrate(&mut step, &u, 3);
        assert_eq!(model.discrete_jacobian(&x, &u, 3).value, step, "{label}");
        let mut xd = vec![0.0; model.n_states()];
        model.derivative(&x, &u, &mut xd);
        assert_eq!(model.continuous_jacobian(&x, &u).value, xd, "{label}");
    }
}

#[test]
fn a_diverging_state_surfaces_as_non_finite_in_the_kernel_too() {
    let model = SpineModel::new(SpineParams::spine3d(3)).unwrap();
    let mut x = model.rest_state();
    x[0] = f64::NAN;
    let u = model.params().nominal_rest_lengths();
    let mut xd = vec![0.0; model.n_states()];
    model.derivative(&x, &u, &mut xd);
    assert!(xd[6].is_nan());
}

#[test]
fn node_positions_into_gives_the_kinematics_positions_bit_for_bit() {
    let mut rng = Rng(57);
    for (label, model) in models() {
        let mut flat = Vec::new();
        let per = model.body_nodes().len();
        for _ in 0..8 {
            let (x, _) = random_case(&model, &mut rng);
            model.node_positions_into(&x, &mut flat);
            assert_eq!(flat.len(), (model.n_bodies() + 1) * per, "{label}");
            for (i, got) in flat.iter().enumerate() {
                let (body, node) = (i / per, i % per);
                let want = model.node_positions_generic(&x, body, &model.body_nodes()[node]);
                assert!(
                    got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{label} body {body} node {node}: {got:?} vs {want:?}"
                );
            }
            let nested = model.node_positions(&x);
            assert_eq!(nested.concat(), flat, "{label}: node_positions is the same, nested");
        }
    }
}
