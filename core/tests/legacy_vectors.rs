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
    let raw = SpineModel::new(SpineParams::spine2d()).unwrap();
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
        let _ = &raw;
    }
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
    assert!(worst < 1e-12, "worst relative error {worst:e}");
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
    assert!(worst_t < 1e-12, "tension error {worst_t:e}");
    assert!(worst_a < 1e-12, "acceleration error {worst_a:e}");
}
