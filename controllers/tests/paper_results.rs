//! Full paper-timing episodes (heavy: run with `--release -- --ignored`, see
//! `mk/controllers.mk`). They pin what the controllers reach against the published runs
//! (original-model.md §7) and, where the target is out of reach, why.

use ultraspine_controllers::{
    ReferenceMpc, ReferenceMpcConfig, RunOptions, SmoothingMpc, SmoothingMpcConfig, run_episode,
};
use ultraspine_core::{Task, TaskName};

#[test]
#[ignore = "heavy: 79 steps of the 3D n = 3 QP; run in release"]
fn smoothing_mpc_beats_the_published_3d_run() {
    let task = Task::new(TaskName::Bend3dPaper, 3).unwrap();
    let mut mpc = SmoothingMpc::new(&task, SmoothingMpcConfig::default()).unwrap();
    let m = run_episode(&task, &mut mpc, &RunOptions::default()).unwrap().metrics;
    assert_eq!(m.solver_failures, 0, "{m:?}");
    assert_eq!(m.constraint_violations, 0, "{m:?}");
    // Published: 0.49 cm without noise. Reached: 0.25 cm. (The 0.05 cm is not reached;
    // with the §8 noise the error is 2.1-2.5 cm against the published 0.60 cm: open.)
    assert!(m.top_rms_position_error_m < 0.004, "{m:?}");
}

#[test]
#[ignore = "heavy: 399 steps; run in release"]
fn reference_mpc_on_bend2d_paper_is_limited_by_the_input_bound() {
    // The 2D paper reference moves at ≈ 5 m/s and 49 rad/s; on the physical model the cable
    // damping (c = 50 N s/m on both ends) decelerates the vertebra faster than any rest length
    // in [5 mm, 0.3 m] can pull: the MPC saturates a saddle cable at u_min and lags. This pins
    // the lag (the 0.01 cm final error is out of reach with these bounds) and that the
    // bound, not the solver, is what limits it.
    let task = Task::new(TaskName::Bend2dPaper, 1).unwrap();
    let cfg = ReferenceMpcConfig::default();
    let mut mpc = ReferenceMpc::new(&task, cfg.clone()).unwrap();
    let ep = run_episode(&task, &mut mpc, &RunOptions::default()).unwrap();
    let m = &ep.metrics;
    assert_eq!(m.solver_failures, 0);
    assert_eq!(m.constraint_violations, 0);
    let saturated = ep
        .inputs
        .iter()
        .filter(|u| u.iter().any(|&v| v <= cfg.u_min + 1e-6 || v >= cfg.u_max - 1e-6))
        .count();
    assert!(saturated > ep.inputs.len() / 2, "saturated on {saturated} steps");
    assert!(m.top_final_position_error_m > 1e-3, "{m:?}");
}
