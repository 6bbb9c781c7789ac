//! Updating the QP in place (clarabel `update_P/q/A/b`) must give the same solution as a
//! solver freshly built from the same data, at every step of a short closed loop.

mod common;

use common::max_diff;
use ultraspine_controllers::{
    Observation, Policy, ReferenceMpc, ReferenceMpcConfig, SmoothingMpc, SmoothingMpcConfig, SolverOptions,
};
use ultraspine_core::{Spine, Task, TaskName};

fn check<P: Policy>(task: &Task, mut policy: P, steps: usize, fresh: impl Fn(&P) -> (Vec<f64>, Vec<f64>)) {
    let mut spine = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    for step in 0..steps {
        let obs = Observation {
            state: spine.state(),
            step,
            task,
        };
        let action = policy.act(&obs).unwrap();
        assert!(action.diagnostics.status.is_usable(), "step {step}");
        let (updated, fresh) = fresh(&policy);
        let scale = updated.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        assert!(
            max_diff(&updated, &fresh) <= 1e-6 * scale,
            "step {step}: updated and fresh solutions differ by {}",
            max_diff(&updated, &fresh)
        );
        spine.control_step(&action.rest_lengths).unwrap();
    }
}

#[test]
fn reference_mpc_updated_solver_matches_a_fresh_one() {
    for (name, n, steps) in [(TaskName::Bend2dPaper, 1, 5), (TaskName::Bend3dPaper, 1, 3)] {
        let task = Task::new(name, n).unwrap();
        let mpc = ReferenceMpc::new(&task, ReferenceMpcConfig::default()).unwrap();
        check(&task, mpc, steps, |p| {
            let (_, x) = p.problem().solve_fresh(&p.config().solver).unwrap();
            (p.last_qp_solution().to_vec(), x)
        });
    }
}

/// ½ xᵀPx + qᵀx with P given by its upper triangle.
fn objective(p: &ultraspine_controllers::QpProblem, x: &[f64]) -> f64 {
    let mut quad = 0.0;
    for c in 0..p.p.n {
        for k in p.p.colptr[c]..p.p.colptr[c + 1] {
            let r = p.p.rowval[k];
            let v = p.p.nzval[k] * x[r] * x[c];
            quad += if r == c { v } else { 2.0 * v };
        }
    }
    0.5 * quad + p.q.iter().zip(x).map(|(a, b)| a * b).sum::<f64>()
}

#[test]
fn smoothing_mpc_updated_solver_matches_a_fresh_one() {
    // With a regulariser large enough to make the optimum unique, the solutions must agree.
    let config = SmoothingMpcConfig {
        input_regularization: 1e-2,
        ..SmoothingMpcConfig::default()
    };
    for (name, n, steps) in [(TaskName::Bend2dPaper, 1, 4), (TaskName::Bend3dPaper, 1, 3)] {
        let task = Task::new(name, n).unwrap();
        let mpc = SmoothingMpc::new(&task, config).unwrap();
        check(&task, mpc, steps, |p| {
            let (_, x) = p.problem().solve_fresh(&SolverOptions::default()).unwrap();
            // Compare inputs and states: the epigraph and slack variables are not unique
            // where their cost is ~0.
            let nu = task.params().n_cables();
            let ns = task.params().n_states();
            let core = config.horizon * (nu + ns);
            (p.last_solution()[..core].to_vec(), x[..core].to_vec())
        });
    }
}

#[test]
fn smoothing_mpc_default_updated_solver_reaches_the_fresh_optimum() {
    // The default (seed) weights leave flat directions (inputs that do not move the weighted
    // states cost ~1e-6 · Δu²), so the minimisers may differ within tolerance: compare the
    // optimal values instead.
    let task = Task::new(TaskName::Bend3dPaper, 1).unwrap();
    let mut mpc = SmoothingMpc::new(&task, SmoothingMpcConfig::default()).unwrap();
    let mut spine = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    for step in 0..3 {
        let obs = Observation {
            state: spine.state(),
            step,
            task: &task,
        };
        let action = mpc.act(&obs).unwrap();
        let problem = mpc.problem();
        let (status, x) = problem.solve_fresh(&SolverOptions::default()).unwrap();
        assert!(status.is_usable());
        let (a, b) = (objective(&problem, mpc.last_solution()), objective(&problem, &x));
        assert!((a - b).abs() <= 1e-6 * (1.0 + a.abs()), "step {step}: {a} vs {b}");
        spine.control_step(&action.rest_lengths).unwrap();
    }
}
