//! Time per control step (linearisation + QP update + solve) of each MPC policy on the 2D
//! model and on the 3D model with three vertebrae.
//!
//! `cargo bench -p ultraspine-benches --bench mpc`
//!
//! `baseline/matmul_36x36` (a nalgebra dense product, `common::baseline`, the same as in the
//! dynamics bench) runs in the same process, so results can be read as ratios on a shared,
//! noisy machine. The reference MPC is also measured with its settings before the speed work
//! of issue 3 (`-before`: clarabel's iterative refinement on, slack price 1e3), in the same run.

use std::hint::black_box;
use std::time::Duration;

mod common;

use common::baseline;
use criterion::{Criterion, criterion_group, criterion_main};
use ultraspine_controllers::{
    Observation, Policy, ReferenceMpc, ReferenceMpcConfig, SmoothingMpc, SmoothingMpcConfig, SolverOptions,
};
use ultraspine_core::{Spine, Task, TaskName};

/// A state a few steps into the bend, reached with the feedforward input.
fn state_after(task: &Task, steps: usize) -> Vec<f64> {
    let mut spine = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    for k in 0..steps {
        spine.control_step(task.reference_input(k)).unwrap();
    }
    spine.state().to_vec()
}

fn bench_policy(c: &mut Criterion, id: &str, task: &Task, mut policy: Box<dyn Policy>, slow: bool) {
    let step = 10;
    let x = state_after(task, step);
    let obs = Observation { state: &x, step, task };
    let mut group = c.benchmark_group("mpc_step");
    if slow {
        group.sample_size(10).measurement_time(Duration::from_secs(8));
    } else {
        group.measurement_time(Duration::from_secs(3));
    }
    group.bench_function(id, |b| b.iter(|| black_box(policy.act(black_box(&obs)).unwrap())));
    group.finish();
}

fn benches(c: &mut Criterion) {
    let t2 = Task::new(TaskName::Bend2dPaper, 1).unwrap();
    let t3 = Task::new(TaskName::Bend3dPaper, 3).unwrap();
    // The settings before the speed work: refinement on, slack price 1e3.
    let before = SolverOptions {
        iterative_refinement: true,
        ..ReferenceMpcConfig::default().solver
    };
    for (dim, task, slow) in [("2d", &t2, false), ("3d-n3", &t3, true)] {
        for (variant, cfg) in [
            ("condensed", ReferenceMpcConfig::default()),
            (
                "condensed-before",
                ReferenceMpcConfig {
                    solver: before,
                    slack_penalty: 1e3,
                    ..ReferenceMpcConfig::default()
                },
            ),
            (
                "sparse",
                ReferenceMpcConfig {
                    condensed: false,
                    ..ReferenceMpcConfig::default()
                },
            ),
        ] {
            bench_policy(
                c,
                &format!("reference-mpc/{dim}/{variant}"),
                task,
                Box::new(ReferenceMpc::new(task, cfg).unwrap()),
                slow,
            );
        }
    }
    // Faster smoothing settings that were measured but not adopted (they move the closed loop
    // beyond solver tolerance, see `SmoothingMpcConfig::slack_penalty`).
    let smoothing_before = SmoothingMpcConfig {
        solver: SolverOptions {
            iterative_refinement: false,
            ..SmoothingMpcConfig::default().solver
        },
        slack_penalty: 10.0,
        ..SmoothingMpcConfig::default()
    };
    for (dim, task, slow) in [("2d", &t2, false), ("3d-n3", &t3, true)] {
        for (variant, cfg) in [
            ("", SmoothingMpcConfig::default()),
            ("-slack10-norefine", smoothing_before),
        ] {
            bench_policy(
                c,
                &format!("smoothing-mpc/{dim}{variant}"),
                task,
                Box::new(SmoothingMpc::new(task, cfg).unwrap()),
                slow,
            );
        }
    }
    // The linearisation alone (exact AD Jacobian of one control period), for the breakdown.
    let mut group = c.benchmark_group("linearisation");
    for (id, task) in [("2d", &t2), ("3d-n3", &t3)] {
        let model = ultraspine_core::SpineModel::new(task.params().clone()).unwrap();
        let x = state_after(task, 10);
        let u = task.reference_input(10).to_vec();
        let n = task.params().control_substeps as usize;
        group.bench_function(id, |b| b.iter(|| black_box(model.discrete_jacobian(&x, &u, n))));
    }
    group.finish();
}

criterion_group!(mpc, baseline, benches);
criterion_main!(mpc);
