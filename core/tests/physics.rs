//! Physical invariants of the `physical` variant: energy conservation without damping,
//! dissipation with it, cables that never push, exact Jacobians, static equilibria.

mod common;

use common::cases::evaluate;
use proptest::prelude::*;
use ultraspine_core::*;

fn undamped(mut p: SpineParams) -> SpineParams {
    p.damping = 0.0;
    p.internal_step = 1e-5;
    p
}

/// A state near the inverse-statics equilibrium of the rest pose with a small kick.
fn kicked(model: &SpineModel, kick: f64) -> (Vec<f64>, Vec<f64>) {
    let x0 = model.rest_state();
    let s = model.inverse_statics(&x0, &StaticsOptions::default()).unwrap();
    let mut x = x0.clone();
    let d = model.dof();
    for b in 0..model.n_bodies() {
        for i in 0..d {
            // Deterministic, non-symmetric kick on every velocity.
            x[2 * d * b + d + i] = kick * ultraspine_core::math::sin((b * d + i) as f64 * 1.7);
        }
    }
    (x, s.rest_lengths)
}

fn energy_drift(params: SpineParams, kick: f64, seconds: f64) -> (f64, usize) {
    let model = SpineModel::new(params).unwrap();
    let (mut x, u) = kicked(&model, kick);
    let e0 = model.energy(&x, &u);
    let steps = (seconds / model.params().internal_step).round() as usize;
    let mut worst = 0.0f64;
    let mut slack_events = 0;
    let mut lengths = vec![0.0; model.n_cables()];
    for _ in 0..steps / 100 {
        model.integrate(&mut x, &u, 100);
        worst = worst.max((model.energy(&x, &u) - e0).abs() / e0.abs());
        model.cable_lengths(&x, &mut lengths);
        slack_events += lengths.iter().zip(&u).filter(|(l, r)| l <= r).count();
    }
    (worst, slack_events)
}

#[test]
fn energy_is_conserved_while_taut() {
    for params in [
        SpineParams::spine2d(),
        SpineParams::spine3d(1),
        SpineParams::spine3d(3),
        SpineParams::spine3d(5),
    ] {
        let label = format!("{:?} n={}", params.model, params.vertebrae);
        let (drift, slack) = energy_drift(undamped(params), 0.01, 1.0);
        eprintln!("{label}: taut, relative energy drift over 1 s {drift:e}");
        assert_eq!(slack, 0, "{label}: a cable went slack");
        assert!(drift < 1e-12, "{label}: drift {drift:e}");
    }
}

#[test]
fn energy_is_conserved_through_slack_and_taut() {
    for params in [
        SpineParams::spine2d(),
        SpineParams::spine3d(1),
        SpineParams::spine3d(3),
        SpineParams::spine3d(5),
    ] {
        let label = format!("{:?} n={}", params.model, params.vertebrae);
        let (drift, slack) = energy_drift(undamped(params), 0.5, 1.0);
        eprintln!("{label}: slack/taut, relative energy drift over 1 s {drift:e} ({slack} slack samples)");
        assert!(slack > 0, "{label}: the kick did not slacken any cable");
        assert!(drift < 1e-8, "{label}: drift {drift:e}");
    }
}

#[test]
fn damping_never_adds_energy_at_constant_input() {
    for params in [SpineParams::spine2d(), SpineParams::spine3d(3)] {
        let params = SpineParams {
            internal_step: 1e-5,
            ..params
        };
        let model = SpineModel::new(params).unwrap();
        let (mut x, u) = kicked(&model, 0.5);
        let mut e = model.energy(&x, &u);
        for _ in 0..200 {
            model.integrate(&mut x, &u, 10);
            let e1 = model.energy(&x, &u);
            // RK4's own error is far below this margin at h = 1e-5.
            assert!(e1 <= e + 1e-12 * e.abs(), "energy grew from {e} to {e1}");
            e = e1;
        }
    }
}

#[test]
fn inverse_statics_rest_lengths_hold_every_reference_pose() {
    for (kind, n) in [
        (ModelKind::Spine2d, 1),
        (ModelKind::Spine3d, 1),
        (ModelKind::Spine3d, 3),
        (ModelKind::Spine3d, 5),
    ] {
        let params = if kind == ModelKind::Spine2d {
            SpineParams::spine2d()
        } else {
            SpineParams::spine3d(n)
        };
        let model = SpineModel::new(params).unwrap();
        let mut worst = 0.0f64;
        for timing in [Timing::Paper, Timing::Default] {
            let reference = bending_reference(kind, n, timing);
            for x in reference.states.iter().step_by(7) {
                let mut x = x.clone();
                let d = model.dof();
                for b in 0..n {
                    for i in 0..d {
                        x[2 * d * b + d + i] = 0.0;
                    }
                }
                let s = model.inverse_statics(&x, &StaticsOptions::default()).unwrap();
                assert!(s.tensions.iter().all(|&t| t >= 5.0 - 1e-9), "tension below the minimum");
                let mut xd = vec![0.0; model.n_states()];
                model.derivative(&x, &s.rest_lengths, &mut xd);
                worst = xd.iter().fold(worst, |w, a| w.max(a.abs()));
            }
        }
        eprintln!("{kind:?} n={n}: largest acceleration at the inverse-statics input {worst:e}");
        assert!(worst <= 1e-9, "{kind:?} n={n}: acceleration {worst:e}");
    }
}

#[test]
fn infeasible_pose_is_a_typed_error() {
    let model = SpineModel::new(SpineParams::spine2d()).unwrap();
    // Lift the vertebra so far that no cable can be short enough... then ask for huge tension.
    let x = model.rest_state();
    let err = model
        .inverse_statics(
            &x,
            &StaticsOptions {
                min_tension: 1e6,
                ..Default::default()
            },
        )
        .unwrap_err();
    assert!(matches!(err, SpineError::InfeasiblePose { .. }), "{err}");
    // A pose the cables cannot hold: the vertebra turned upside down above the base.
    let mut x = model.rest_state();
    x[1] = 0.4;
    x[2] = 3.0;
    let err = model.inverse_statics(&x, &StaticsOptions::default()).unwrap_err();
    assert!(matches!(err, SpineError::InfeasiblePose { .. }), "{err}");
}

/// Every variant and integrator: the AD Jacobians against central differences.
#[test]
fn jacobians_match_central_differences() {
    let mut cases = Vec::new();
    for integrator in [Integrator::Euler, Integrator::Rk4, Integrator::LegacyStaging] {
        cases.push(SpineParams {
            integrator,
            ..SpineParams::spine2d()
        });
        cases.push(SpineParams {
            integrator,
            ..SpineParams::tcst2018()
        });
        cases.push(SpineParams {
            integrator,
            ..SpineParams::spine3d(3)
        });
        cases.push(SpineParams {
            integrator,
            ..SpineParams::acc2017()
        });
    }
    let mut rng = 12345u64;
    let mut next = move || {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((rng >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for params in cases {
        let label = format!("{:?}/{:?}/{:?}", params.model, params.variant, params.integrator);
        let model = SpineModel::new(params).unwrap();
        for _ in 0..3 {
            let mut x = model.rest_state();
            for v in x.iter_mut() {
                *v += 0.01 * next();
            }
            let s = model
                .inverse_statics(&model.rest_state(), &StaticsOptions::default())
                .unwrap();
            let u: Vec<f64> = s.rest_lengths.iter().map(|r| r * (1.0 + 0.02 * next())).collect();
            for map in [None, Some(3usize)] {
                let lin = match map {
                    None => model.continuous_jacobian(&x, &u),
                    Some(n) => model.discrete_jacobian(&x, &u, n),
                };
                let f = |x: &[f64], u: &[f64]| evaluate(&model, x, u, map);
                let eps = 1e-7;
                let scale = lin.a.amax().max(lin.b.amax()).max(1.0);
                let mut worst = 0.0f64;
                for j in 0..model.n_states() + model.n_cables() {
                    let (mut xp, mut xm, mut up, mut um) = (x.clone(), x.clone(), u.clone(), u.clone());
                    if j < model.n_states() {
                        xp[j] += eps;
                        xm[j] -= eps;
                    } else {
                        up[j - model.n_states()] += eps;
                        um[j - model.n_states()] -= eps;
                    }
                    let (fp, fm) = (f(&xp, &up), f(&xm, &um));
                    for i in 0..model.n_states() {
                        let fd = (fp[i] - fm[i]) / (2.0 * eps);
                        let ad = if j < model.n_states() {
                            lin.a[(i, j)]
                        } else {
                            lin.b[(i, j - model.n_states())]
                        };
                        worst = worst.max((fd - ad).abs() / scale);
                    }
                }
                assert!(worst < 1e-6, "{label} {map:?}: {worst:e}");
                let want = f(&x, &u);
                assert_eq!(lin.value, want, "{label}: linearisation value differs from the map");
            }
        }
    }
}

#[test]
fn same_seed_same_trajectory_bit_for_bit() {
    let run = |seed: u64| {
        let mut p = SpineParams::spine3d(3);
        p.noise.enabled = true;
        p.noise.seed = seed;
        let mut spine = Spine::new(p).unwrap();
        let u = spine
            .model()
            .inverse_statics(spine.state(), &StaticsOptions::default())
            .unwrap()
            .rest_lengths;
        for _ in 0..50 {
            spine.control_step(&u).unwrap();
        }
        spine.state().iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(run(7), run(7));
    assert_ne!(run(7), run(8));
}

#[test]
fn noise_depends_on_time_not_on_call_pattern() {
    let mut p = SpineParams::spine2d();
    p.noise.enabled = true;
    p.noise.seed = 3;
    p.control_substeps = 4;
    let mut a = Spine::new(p.clone()).unwrap();
    let mut b = Spine::new(p).unwrap();
    let u = a
        .model()
        .inverse_statics(a.state(), &StaticsOptions::default())
        .unwrap()
        .rest_lengths;
    a.advance(&u, 12).unwrap();
    for n in [1, 5, 2, 4] {
        b.advance(&u, n).unwrap();
    }
    assert_eq!(a.state(), b.state());
    assert_eq!(a.time().to_bits(), b.time().to_bits());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// A cable never pushes: tension ≥ 0 always, and exactly 0 when the cable is not longer
    /// than its rest length (physical variant).
    #[test]
    fn a_cable_never_pushes(
        state in proptest::collection::vec(-0.05f64..0.05, 36),
        rest in proptest::collection::vec(0.02f64..0.3, 24),
    ) {
        let model = SpineModel::new(SpineParams::spine3d(3)).unwrap();
        let mut x = model.rest_state();
        for (xi, s) in x.iter_mut().zip(&state) { *xi += s * 10.0f64.powi(-((s.abs() * 100.0) as i32 % 3)); }
        let mut t = vec![0.0; 24];
        model.tensions(&x, &rest, &mut t);
        let mut l = vec![0.0; 24];
        model.cable_lengths(&x, &mut l);
        for c in 0..24 {
            prop_assert!(t[c] >= 0.0);
            if l[c] <= rest[c] { prop_assert_eq!(t[c], 0.0); }
        }
    }
}
