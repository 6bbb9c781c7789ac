//! The MPC QPs on small problems whose solutions are known: an equilibrium held at zero cost,
//! an input-only problem whose optimum is the reference input clipped to the box, and the
//! dynamics rows reproducing the core's exact linearisation.

mod common;

use common::{displaced_task, max_diff, static_task};
use ultraspine_controllers::{
    Observation, Policy, ReferenceMpc, ReferenceMpcConfig, SmoothingMpc, SmoothingMpcConfig, SolveStatus,
};
use ultraspine_core::{SpineModel, TaskName};

#[test]
fn reference_mpc_holds_an_equilibrium_with_the_reference_input() {
    for (name, n) in [(TaskName::Bend2d, 1), (TaskName::Bend3d, 1)] {
        let task = static_task(name, n);
        let mut mpc = ReferenceMpc::new(&task, ReferenceMpcConfig::default()).unwrap();
        let obs = Observation {
            state: &task.initial_state,
            step: 0,
            task: &task,
        };
        let a = mpc.act(&obs).unwrap();
        assert_eq!(a.diagnostics.status, SolveStatus::Solved, "{name:?}");
        assert!(
            max_diff(&a.rest_lengths, &task.initial_rest_lengths) < 1e-6,
            "{name:?}: {:?}",
            a.rest_lengths
        );
        let (_, states) = mpc.last_plan();
        for s in &states {
            // The statics residual leaves a tiny drift; positions stay put to 1e-7 m.
            assert!(max_diff(s, &task.initial_state) < 1e-5, "{name:?}");
        }
    }
}

#[test]
fn reference_mpc_without_state_weight_clips_the_reference_input_to_the_box() {
    let task = static_task(TaskName::Bend2d, 1);
    let config = ReferenceMpcConfig {
        horizon: 1,
        q: 0.0,
        p: 0.0,
        u_max: 0.1,
        ..ReferenceMpcConfig::default()
    };
    let mut mpc = ReferenceMpc::new(&task, config).unwrap();
    let obs = Observation {
        state: &task.initial_state,
        step: 0,
        task: &task,
    };
    let a = mpc.act(&obs).unwrap();
    let expected: Vec<f64> = task.initial_rest_lengths.iter().map(|u| u.clamp(5e-3, 0.1)).collect();
    assert!(expected.contains(&0.1), "the box must bind somewhere");
    assert!(
        max_diff(&a.rest_lengths, &expected) < 1e-7,
        "{:?} vs {expected:?}",
        a.rest_lengths
    );
    // 1 stage: 4 inputs + 6 states + 1 slack; 6 dynamics + 8 box + 1 collision + 1 slack rows.
    assert_eq!(mpc.size(), (11, 16));
}

#[test]
fn predicted_first_state_is_the_exact_linearisation() {
    let task = displaced_task(TaskName::Bend2d, 1, 0.005);
    let model = SpineModel::new(task.params.clone()).unwrap();
    let mut x0 = task.initial_state.clone();
    x0[3] = 0.01; // some velocity
    let substeps = task.params.control_substeps as usize;
    let lin = model.discrete_jacobian(&x0, &task.initial_rest_lengths, substeps);
    let c = lin.offset(&x0, &task.initial_rest_lengths);
    let predict = |u: &[f64], x: &[f64]| -> Vec<f64> {
        (0..x.len())
            .map(|i| {
                c[i] + (0..x.len()).map(|j| lin.a[(i, j)] * x[j]).sum::<f64>()
                    + (0..u.len()).map(|j| lin.b[(i, j)] * u[j]).sum::<f64>()
            })
            .collect()
    };
    let obs = Observation {
        state: &x0,
        step: 0,
        task: &task,
    };
    let mut r = ReferenceMpc::new(&task, ReferenceMpcConfig::default()).unwrap();
    r.act(&obs).unwrap();
    let mut s = SmoothingMpc::new(&task, SmoothingMpcConfig::default()).unwrap();
    s.act(&obs).unwrap();
    for (inputs, states) in [r.last_plan(), s.last_plan()] {
        let mut x = x0.clone();
        for (u, xs) in inputs.iter().zip(&states) {
            x = predict(u, &x);
            assert!(max_diff(&x, xs) < 1e-7, "{x:?} vs {xs:?}");
        }
    }
}

#[test]
fn smoothing_mpc_holds_an_equilibrium_without_moving_the_inputs() {
    for (name, n) in [(TaskName::Bend2d, 1), (TaskName::Bend3d, 1)] {
        let task = static_task(name, n);
        let mut mpc = SmoothingMpc::new(&task, SmoothingMpcConfig::default()).unwrap();
        let obs = Observation {
            state: &task.initial_state,
            step: 0,
            task: &task,
        };
        let a = mpc.act(&obs).unwrap();
        assert!(a.diagnostics.status.is_usable(), "{name:?}: {:?}", a.diagnostics.status);
        // The co-contraction (pretension) direction of the inputs does not move the pose and is
        // pinned only by the tiny regulariser: allow it within the input step limit.
        let du = max_diff(&a.rest_lengths, &task.initial_rest_lengths);
        assert!(
            du <= SmoothingMpcConfig::default().input_step_limit + 1e-9,
            "{name:?}: {du}"
        );
        // The power-law weights make the terminal stage dominate (stage 1 weighs 25^-9 of it):
        // the terminal pose is pinned, the intermediate stages hardly.
        let (_, states) = mpc.last_plan();
        let last = states.last().unwrap();
        let dof = task.params.dof_per_body();
        let pose = |x: &[f64]| x[..dof].to_vec();
        let dx = max_diff(&pose(last), &pose(&task.initial_state));
        assert!(dx < 1e-4, "{name:?}: {dx}");
    }
}

#[test]
fn smoothing_mpc_plan_respects_the_input_smoothing_limits() {
    let task = displaced_task(TaskName::Bend2d, 1, 0.01);
    let cfg = SmoothingMpcConfig::default();
    let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
    let obs = Observation {
        state: &task.initial_state,
        step: 0,
        task: &task,
    };
    let a = mpc.act(&obs).unwrap();
    assert!(a.diagnostics.status.is_usable());
    let (inputs, _) = mpc.last_plan();
    let tol = 1e-7;
    let step = max_diff(&inputs[0], &task.initial_rest_lengths);
    assert!(step <= cfg.input_step_limit + tol, "{step}");
    assert!(step > 1e-3, "a 1 cm displacement should move the inputs: {step}");
    for (k, u) in inputs.iter().enumerate().skip(1) {
        let lim = if k + 1 == inputs.len() {
            cfg.final_input_spread_limit
        } else {
            cfg.input_spread_limit
        };
        assert!(max_diff(u, &inputs[0]) <= lim + tol, "stage {k}");
        assert!(u.iter().all(|&v| (cfg.u_min - tol..=cfg.u_max + tol).contains(&v)));
    }
    // 10 stages × (4 + 6) + 3 × 10 extras.
    assert_eq!(mpc.size().0, 130);
}
