//! `reference-mpc@tcst2018` on `bend2d-legacy` against the published 2018 closed loop
//! (`tests/vectors/2d_mpc_published_nodisturb_replay.csv`, §6.1 and §7.2 of the original-model
//! spec): the original controller as coded, solved with clarabel.

use ultraspine_controllers::{ReferenceMpc, RunOptions, published, run_episode, tcst2018, tcst2018_reference_inputs};
use ultraspine_core::{Task, TaskName};

mod common;
use common::{column, read_csv};

#[test]
fn the_original_inverse_statics_reproduces_the_published_reference_inputs() {
    let task = Task::new(TaskName::Bend2dLegacy, 1).unwrap();
    let (h, rows) = read_csv("2d_reference_trajectory_and_uref.csv");
    let ur = tcst2018_reference_inputs(&task.reference().states);
    let mut worst = 0.0_f64;
    for j in 0..4 {
        let published = column(&h, &rows, &format!("u{}_pinv_a4c4169", j + 1));
        for (k, p) in published.iter().enumerate() {
            worst = worst.max((ur[k][j] - p).abs());
        }
    }
    println!("original inverse statics: max |u_ref - published| = {worst:.2e} m");
    assert!(worst < 1e-11, "{worst}");
}

#[test]
fn reference_mpc_tcst2018_reproduces_the_published_2d_closed_loop() {
    let task = Task::new(TaskName::Bend2dLegacy, 1).unwrap();
    let (h, rows) = read_csv("2d_mpc_published_nodisturb_replay.csv");
    let mut mpc = ReferenceMpc::new(&task, tcst2018()).unwrap();
    let ep = run_episode(&task, &mut mpc, &RunOptions::default()).unwrap();
    assert_eq!(ep.inputs.len(), 399);
    assert_eq!(ep.metrics.solver_failures, 0);
    let (mut du, mut dx) = (0.0_f64, 0.0_f64);
    for j in 0..4 {
        let published = column(&h, &rows, &format!("u{}_applied", j + 1));
        for k in 0..399 {
            du = du.max((ep.inputs[k][j] - published[k]).abs());
        }
    }
    for (i, name) in ["x_rec", "z_rec", "theta_rec"].iter().enumerate() {
        let published = column(&h, &rows, name);
        for k in 0..400 {
            let d = (ep.states[k][i] - published[k]).abs();
            // θ is an angle; the position tolerance applies to x and z.
            if i < 2 {
                dx = dx.max(d);
            }
        }
    }
    println!(
        "tcst2018: max input deviation {du:.2e} m, max position deviation {dx:.2e} m, top RMS {:.4e} m \
         (published {:.1e}), final {:.4e} m",
        ep.metrics.top_rms_position_error_m,
        published(
            "bend2d-legacy",
            "reference-mpc@tcst2018",
            false,
            "top_rms_position_error_m"
        )
        .unwrap(),
        ep.metrics.top_final_position_error_m,
    );
    assert!(du < 1e-6, "inputs deviate by {du} m");
    assert!(dx < 1e-7, "positions deviate by {dx} m");
}
