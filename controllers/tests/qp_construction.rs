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
            state: task.initial_state(),
            step: 0,
            task: &task,
        };
        let a = mpc.act(&obs).unwrap();
        assert_eq!(a.diagnostics.status, SolveStatus::Solved, "{name:?}");
        assert!(
            max_diff(&a.rest_lengths, task.initial_rest_lengths()) < 1e-6,
            "{name:?}: {:?}",
            a.rest_lengths
        );
        let (_, states) = mpc.last_plan();
        for s in &states {
            // The statics residual leaves a tiny drift; positions stay put to 1e-7 m.
            assert!(max_diff(s, task.initial_state()) < 1e-5, "{name:?}");
        }
    }
}

#[test]
fn reference_mpc_without_state_weight_clips_the_reference_input_to_the_box() {
    let task = static_task(TaskName::Bend2d, 1);
    // Sparse, 1 stage: 4 inputs + 6 states + 1 slack; 6 dynamics + 8 box + 1 collision + 1
    // slack rows. Condensed: 4 inputs + 1 slack; 8 box + 1 collision + 1 slack rows.
    for (condensed, size) in [(false, (11, 16)), (true, (5, 10))] {
        let config = ReferenceMpcConfig {
            horizon: 1,
            q: 0.0,
            p: 0.0,
            u_max: 0.1,
            condensed,
            ..ReferenceMpcConfig::default()
        };
        let mut mpc = ReferenceMpc::new(&task, config).unwrap();
        let obs = Observation {
            state: task.initial_state(),
            step: 0,
            task: &task,
        };
        let a = mpc.act(&obs).unwrap();
        let expected: Vec<f64> = task.initial_rest_lengths().iter().map(|u| u.clamp(5e-3, 0.1)).collect();
        assert!(expected.contains(&0.1), "the box must bind somewhere");
        assert!(
            max_diff(&a.rest_lengths, &expected) < 1e-7,
            "{condensed}: {:?} vs {expected:?}",
            a.rest_lengths
        );
        assert_eq!(mpc.size(), size);
    }
}

#[test]
fn condensed_and_sparse_reference_mpc_agree() {
    // The same optimum from both forms, plan states included, over a few closed-loop steps of
    // the moving 2D paper task and one step of the 3D task (to 1e-5 m: where an input bound is
    // active the interior-point iterates stop a few µm inside it).
    for (name, steps) in [(TaskName::Bend2dPaper, 5), (TaskName::Bend3dPaper, 1)] {
        let task = ultraspine_core::Task::new(name, 1).unwrap();
        let mk = |condensed| {
            ReferenceMpc::new(
                &task,
                ReferenceMpcConfig {
                    condensed,
                    ..ReferenceMpcConfig::default()
                },
            )
            .unwrap()
        };
        let (mut sparse, mut dense) = (mk(false), mk(true));
        let mut spine = ultraspine_core::Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
        for step in 0..steps {
            let obs = Observation {
                state: spine.state(),
                step,
                task: &task,
            };
            let a = sparse.act(&obs).unwrap();
            let b = dense.act(&obs).unwrap();
            assert!(
                max_diff(&a.rest_lengths, &b.rest_lengths) < 1e-5,
                "{name:?} step {step}: {:?} vs {:?}",
                a.rest_lengths,
                b.rest_lengths
            );
            let (pa, pb) = (sparse.last_plan(), dense.last_plan());
            for (xa, xb) in pa.1.iter().zip(&pb.1) {
                // Velocities (≈ 5 m/s) follow the inputs through k/m·dt: 1e-4 m/s.
                assert!(
                    max_diff(xa, xb) < 1e-4,
                    "{name:?} step {step}: plan states differ by {}",
                    max_diff(xa, xb)
                );
            }
            spine.control_step(&a.rest_lengths).unwrap();
        }
    }
}

#[test]
fn predicted_first_state_is_the_exact_linearisation() {
    let task = displaced_task(TaskName::Bend2d, 1, 0.005);
    let model = SpineModel::new(task.params().clone()).unwrap();
    let mut x0 = task.initial_state().to_vec();
    x0[3] = 0.01; // some velocity
    let substeps = task.params().control_substeps as usize;
    let lin = model.discrete_jacobian(&x0, task.initial_rest_lengths(), substeps);
    let c = lin.offset(&x0, task.initial_rest_lengths());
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
    // With the default 20 N taut margin, cables whose static tension is below 20 N must be
    // retracted (the bound u ≤ L − T_min/k): the co-contraction moves the pose slightly; with a
    // 1 N margin the pose is pinned.
    let cases = [
        (TaskName::Bend2d, Some(1.0), 1e-4),
        (TaskName::Bend3d, Some(1.0), 1e-4),
        (TaskName::Bend2d, Some(20.0), 5e-4),
        (TaskName::Bend3d, Some(20.0), 5e-4),
    ];
    for (name, taut, tol) in cases {
        let task = static_task(name, 1);
        let cfg = SmoothingMpcConfig {
            taut_min_tension: taut,
            ..SmoothingMpcConfig::default()
        };
        let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
        let obs = Observation {
            state: task.initial_state(),
            step: 0,
            task: &task,
        };
        let a = mpc.act(&obs).unwrap();
        assert!(a.diagnostics.status.is_usable(), "{name:?}: {:?}", a.diagnostics.status);
        // The co-contraction (pretension) direction of the inputs does not move the pose and is
        // pinned only by the tiny regulariser: allow it within the input step limit.
        let du = max_diff(&a.rest_lengths, task.initial_rest_lengths());
        assert!(
            du <= SmoothingMpcConfig::default().input_step_limit + 1e-9,
            "{name:?}: {du}"
        );
        // The power-law weights make the terminal stage dominate (stage 1 weighs 25^-9 of it):
        // the terminal pose is pinned, the intermediate stages hardly.
        let (_, states) = mpc.last_plan();
        let last = states.last().unwrap();
        let dof = task.params().dof_per_body();
        let pose = |x: &[f64]| x[..dof].to_vec();
        let dx = max_diff(&pose(last), &pose(task.initial_state()));
        assert!(dx < tol, "{name:?} {taut:?}: {dx}");
    }
}

#[test]
fn smoothing_mpc_plan_respects_the_input_smoothing_limits() {
    let task = displaced_task(TaskName::Bend2d, 1, 0.01);
    let cfg = SmoothingMpcConfig::default();
    let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
    let obs = Observation {
        state: task.initial_state(),
        step: 0,
        task: &task,
    };
    let a = mpc.act(&obs).unwrap();
    assert!(a.diagnostics.status.is_usable());
    let (inputs, _) = mpc.last_plan();
    let tol = 1e-7;
    let step = max_diff(&inputs[0], task.initial_rest_lengths());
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

/// Entry (r, c) of a CSC matrix (0 if not stored).
fn entry(m: &clarabel::algebra::CscMatrix<f64>, r: usize, c: usize) -> f64 {
    (m.colptr[c]..m.colptr[c + 1])
        .find(|&i| m.rowval[i] == r)
        .map_or(0.0, |i| m.nzval[i])
}

#[test]
fn smoothing_mpc_shrinks_its_horizon_at_the_end_and_floors_the_weights() {
    // 2D: variables [u_0 (4), x_1 (6), u_1, x_2, ...]; x of stage k starts at (k − 1)·10 + 4.
    let task = ultraspine_core::Task::new(TaskName::Bend2dPaper, 1).unwrap();
    let xk = |k: usize| (k - 1) * 10 + 4;
    let t = task.reference().len() - 3; // stages 1, 2 inside the reference, 3.. past its end
    let obs_state = task.reference().state(t).to_vec();
    let obs = Observation {
        state: &obs_state,
        step: t,
        task: &task,
    };
    for shrink in [true, false] {
        let cfg = SmoothingMpcConfig {
            shrink_at_end: shrink,
            ..SmoothingMpcConfig::default()
        };
        let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
        mpc.act(&obs).unwrap();
        let p = mpc.problem().p;
        assert!(entry(&p, xk(2), xk(2)) > 0.0);
        let past = entry(&p, xk(3), xk(3));
        assert_eq!(past == 0.0, shrink, "shrink {shrink}: P at stage 3 = {past}");
    }
    // The floor lifts stage 1's weight (25/25^10 ≈ 4e-13 of the terminal one) to the floor.
    let cfg = SmoothingMpcConfig {
        weight_floor: 1e-3,
        shrink_at_end: false,
        ..SmoothingMpcConfig::default()
    };
    let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
    mpc.act(&obs).unwrap();
    let p = mpc.problem().p;
    assert!(entry(&p, xk(1), xk(1)) >= 2.0 * cfg.cost_scale * 1e-3);
}

#[test]
fn smoothing_mpc_second_sqp_pass_keeps_an_equilibrium() {
    // Pass 2 re-linearises at pass 1's u_0; on an equilibrium both keep the pose (the inputs
    // may differ along the pose-neutral co-contraction direction, within the step limit).
    let task = static_task(TaskName::Bend2d, 1);
    let obs = Observation {
        state: task.initial_state(),
        step: 0,
        task: &task,
    };
    for sqp_iterations in [1, 2] {
        let cfg = SmoothingMpcConfig {
            sqp_iterations,
            taut_min_tension: Some(1.0),
            ..SmoothingMpcConfig::default()
        };
        let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
        let a = mpc.act(&obs).unwrap();
        assert!(a.diagnostics.status.is_usable());
        assert!(max_diff(&a.rest_lengths, task.initial_rest_lengths()) <= cfg.input_step_limit + 1e-9);
        let (_, states) = mpc.last_plan();
        let dof = task.params().dof_per_body();
        let dx = max_diff(&states.last().unwrap()[..dof], &task.initial_state()[..dof]);
        assert!(dx < 1e-4, "{sqp_iterations} passes: {dx}");
    }
}
