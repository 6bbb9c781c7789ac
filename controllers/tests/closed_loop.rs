//! Short closed-loop regressions: convergence to a held pose, constraints satisfied within
//! tolerance, fallback on an infeasible QP, metrics, and bitwise determinism (with noise).

mod common;

use common::{displaced_task, static_task};
use ultraspine_controllers::{
    Feedforward, Policy, ReferenceMpc, ReferenceMpcConfig, RunOptions, SmoothingMpc, SmoothingMpcConfig, SolveStatus,
    ZeroChange, run_episode,
};
use ultraspine_core::{Task, TaskName};

fn bits(ep: &ultraspine_controllers::Episode) -> Vec<u64> {
    ep.states
        .iter()
        .flatten()
        .chain(ep.inputs.iter().flatten())
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn baselines_on_an_equilibrium_have_no_error() {
    let task = static_task(TaskName::Bend2d, 1);
    for mut p in [
        Box::new(ZeroChange::new(&task)) as Box<dyn Policy>,
        Box::new(Feedforward::new(&task)),
    ] {
        let options = RunOptions {
            steps: Some(20),
            ..Default::default()
        };
        let ep = run_episode(&task, p.as_mut(), &options).unwrap();
        let m = &ep.metrics;
        assert_eq!(m.steps, 20);
        assert_eq!(ep.states.len(), 21);
        assert!(m.top_max_position_error_m < 1e-6, "{}: {m:?}", p.name());
        assert_eq!(m.solver_failures, 0);
        assert_eq!(m.constraint_violations, 0);
    }
}

#[test]
fn reference_mpc_converges_to_a_displaced_pose() {
    // The reference pose is 5 mm to the side of the start, held still.
    let task = displaced_task(TaskName::Bend2d, 1, 0.005);
    // Q = I weighs a velocity of 1 cm/s like a position error of 1 cm, so the seed's weights
    // hold the vertebra nearly still against a still reference; weigh positions up.
    let config = ReferenceMpcConfig {
        state_weights: Some(vec![1e4, 1e4, 1e4, 1.0, 1.0, 1.0]),
        ..ReferenceMpcConfig::default()
    };
    let mut mpc = ReferenceMpc::new(&task, config).unwrap();
    let options = RunOptions {
        steps: Some(150),
        ..Default::default()
    };
    let ep = run_episode(&task, &mut mpc, &options).unwrap();
    let m = &ep.metrics;
    assert_eq!(m.solver_failures, 0);
    assert_eq!(m.constraint_violations, 0);
    assert!(m.top_final_position_error_m < 1e-4, "{m:?}");
    for u in &ep.inputs {
        assert!(u.iter().all(|&v| (5e-3 - 1e-9..=0.3 + 1e-9).contains(&v)));
    }
}

#[test]
fn smoothing_mpc_respects_the_input_step_limit_in_closed_loop() {
    let task = displaced_task(TaskName::Bend2d, 1, 0.01);
    let cfg = SmoothingMpcConfig::default();
    let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
    let options = RunOptions {
        steps: Some(30),
        ..Default::default()
    };
    let ep = run_episode(&task, &mut mpc, &options).unwrap();
    assert_eq!(ep.metrics.solver_failures, 0);
    let mut prev = task.initial_rest_lengths().to_vec();
    for u in &ep.inputs {
        let d = u.iter().zip(&prev).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(d <= cfg.input_step_limit + 1e-7, "{d}");
        prev.clone_from(u);
    }
    // It moves toward the displaced pose.
    let first = (ep.states[1][0] - task.reference().state(1)[0]).abs();
    let last = (ep.states[30][0] - task.reference().state(30)[0]).abs();
    assert!(last < first, "{first} -> {last}");
}

#[test]
fn infeasible_qp_falls_back_and_is_counted() {
    // The box [5 mm, 50 mm] is out of reach of the initial rest lengths (≈ 0.1 m) within the
    // 1 cm step limit: the first QP is primal infeasible. The policy must fall back (hold the
    // last input, clamped into the box) and say so; from there the QPs are feasible again.
    let task = static_task(TaskName::Bend2d, 1);
    let cfg = SmoothingMpcConfig {
        u_max: 0.05,
        ..Default::default()
    };
    let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
    let options = RunOptions {
        steps: Some(3),
        ..Default::default()
    };
    let ep = run_episode(&task, &mut mpc, &options).unwrap();
    let d0 = &ep.diagnostics[0];
    assert!(d0.fallback);
    assert_eq!(d0.status, SolveStatus::Infeasible);
    assert_eq!(ep.inputs[0], vec![0.05; 4]);
    assert!(ep.diagnostics[1..].iter().all(|d| !d.fallback && d.status.is_usable()));
    assert_eq!(ep.metrics.solver_failures, 1);
    for u in &ep.inputs {
        assert!(u.iter().all(|&v| (5e-3..=0.05 + 1e-9).contains(&v)), "{u:?}");
    }
}

#[test]
fn closed_loop_is_bitwise_deterministic_with_noise() {
    let task = Task::new(TaskName::Bend2dPaper, 1).unwrap();
    let run = |seed| {
        let mut mpc = ReferenceMpc::new(&task, ReferenceMpcConfig::default()).unwrap();
        let options = RunOptions {
            noise_seed: Some(seed),
            steps: Some(20),
            ..Default::default()
        };
        run_episode(&task, &mut mpc, &options).unwrap()
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
    assert!(a.metrics.noise && a.metrics.seed == Some(7));
}

#[test]
fn metrics_serialise_with_the_product_field_names() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let mut p = ZeroChange::new(&task);
    let options = RunOptions {
        steps: Some(5),
        ..Default::default()
    };
    let ep = run_episode(&task, &mut p, &options).unwrap();
    let json = serde_json::to_value(&ep.metrics).unwrap();
    for key in [
        "task",
        "policy",
        "noise",
        "seed",
        "top_rms_position_error_m",
        "top_max_position_error_m",
        "top_final_position_error_m",
        "top_rms_angle_error_rad",
        "rms_position_error_m",
        "mean_act_time_s",
        "p95_act_time_s",
        "solver_failures",
        "constraint_violations",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    let back: ultraspine_controllers::Metrics = serde_json::from_value(json).unwrap();
    assert_eq!(back, ep.metrics);
}
