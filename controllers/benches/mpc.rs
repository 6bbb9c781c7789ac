//! Time per control step (linearisation + QP update + solve) of each MPC policy on the 2D
//! model and on the 3D model with three vertebrae.
//!
//! `cargo bench -p ultraspine-controllers --bench mpc`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ultraspine_controllers::{
    Observation, Policy, ReferenceMpc, ReferenceMpcConfig, SmoothingMpc, SmoothingMpcConfig, SolverOptions,
};
use ultraspine_core::{Spine, Task, TaskName};

/// A state a few steps into the bend, reached with the feedforward input.
fn state_after(task: &Task, steps: usize) -> Vec<f64> {
    let mut spine = Spine::with_state(task.params.clone(), &task.initial_state).unwrap();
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
    // Reference MPC variants, measured in the same run: the sparse form (the first
    // implementation, the baseline), the condensed form (the default), and the condensed form
    // with clarabel's iterative refinement off and tolerances 1e-6.
    let fast = SolverOptions {
        tolerance: 1e-6,
        iterative_refinement: false,
        ..ReferenceMpcConfig::default().solver
    };
    for (dim, task, slow) in [("2d", &t2, false), ("3d-n3", &t3, true)] {
        for (variant, condensed, solver) in [
            ("sparse", false, ReferenceMpcConfig::default().solver),
            ("condensed", true, ReferenceMpcConfig::default().solver),
            ("condensed-fast-solver", true, fast),
        ] {
            let cfg = ReferenceMpcConfig {
                condensed,
                solver,
                ..ReferenceMpcConfig::default()
            };
            bench_policy(
                c,
                &format!("reference-mpc/{dim}/{variant}"),
                task,
                Box::new(ReferenceMpc::new(task, cfg).unwrap()),
                slow,
            );
        }
    }
    bench_policy(
        c,
        "smoothing-mpc/2d",
        &t2,
        Box::new(SmoothingMpc::new(&t2, SmoothingMpcConfig::default()).unwrap()),
        false,
    );
    bench_policy(
        c,
        "smoothing-mpc/3d-n3",
        &t3,
        Box::new(SmoothingMpc::new(&t3, SmoothingMpcConfig::default()).unwrap()),
        true,
    );
    bench_policy(
        c,
        "smoothing-mpc/3d-n3-fast-solver",
        &t3,
        Box::new(
            SmoothingMpc::new(
                &t3,
                SmoothingMpcConfig {
                    solver: ultraspine_controllers::SolverOptions {
                        tolerance: 1e-6,
                        iterative_refinement: false,
                        ..SolverOptions::default()
                    },
                    ..SmoothingMpcConfig::default()
                },
            )
            .unwrap(),
        ),
        true,
    );
    // The linearisation alone (exact AD Jacobian of one control period), for the breakdown.
    let mut group = c.benchmark_group("linearisation");
    for (id, task) in [("2d", &t2), ("3d-n3", &t3)] {
        let model = ultraspine_core::SpineModel::new(task.params.clone()).unwrap();
        let x = state_after(task, 10);
        let u = task.reference_input(10).to_vec();
        let n = task.params.control_substeps as usize;
        group.bench_function(id, |b| b.iter(|| black_box(model.discrete_jacobian(&x, &u, n))));
    }
    group.finish();
}

criterion_group!(mpc, benches);
criterion_main!(mpc);
