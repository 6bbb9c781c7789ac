//! The smoothing MPC applies its QP's optimum, not a point the interior point stopped at
//! (issue 11): against a tight-tolerance solve of the same QP, and under one-ulp perturbations
//! of the plant's state, on `bend3d-paper` (n = 3; heavy: release, `--ignored`).

use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use ultraspine_controllers::{Observation, Policy, QpProblem, SmoothingMpc, SmoothingMpcConfig};
use ultraspine_core::{Spine, Task, TaskName};

/// The reference: a fresh clarabel solve at tolerance 1e-12. clarabel sometimes stalls short
/// of it on these QPs (`AlmostSolved`, which may be 1e-6 m off); then the same solve without
/// equilibration, with a smaller static regularisation and a tighter refinement, which
/// reaches it. Panics if neither is `Solved`.
fn tight_solution(p: &QpProblem, step: usize) -> Vec<f64> {
    let m = p.b.len();
    let cones = [
        SupportedConeT::ZeroConeT(p.n_eq),
        SupportedConeT::NonnegativeConeT(m - p.n_eq),
    ];
    let mut last = SolverStatus::Unsolved;
    for alternative in [false, true] {
        let mut b = DefaultSettingsBuilder::default();
        b.verbose(false)
            .max_iter(400)
            .time_limit(60.0)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .presolve_enable(false)
            .input_sparse_dropzeros(false);
        if alternative {
            b.equilibrate_enable(false)
                .static_regularization_constant(1e-10)
                .iterative_refinement_reltol(1e-15);
        }
        let mut solver = DefaultSolver::new(&p.p, &p.q, &p.a, &p.b, &cones, b.build().unwrap()).unwrap();
        solver.solve();
        if solver.solution.status == SolverStatus::Solved {
            return solver.solution.x.clone();
        }
        last = solver.solution.status;
    }
    panic!("step {step}: no tight reference ({last:?})");
}

/// Closed loop of the default smoothing MPC: top-vertebra RMS position error, m, and the
/// largest |u_applied − u_tight| over the steps if `tight` (see [`tight_solution`]). `nudge`:
/// move every state entry up by one ulp after every control period.
fn closed_loop(task: &Task, steps: usize, nudge: bool, tight: bool) -> (f64, f64) {
    let mut mpc = SmoothingMpc::new(task, SmoothingMpcConfig::default()).unwrap();
    let mut spine = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    let b = 2 * task.params().dof_per_body() * (task.params().vertebrae - 1);
    let (mut sq, mut worst) = (0.0, 0.0f64);
    let mut errors = Vec::new();
    let (mut iterations, mut solve_s, mut polished) = (0u32, 0.0, 0usize);
    for step in 0..steps {
        let obs = Observation {
            state: spine.state(),
            step,
            task,
        };
        let action = mpc.act(&obs).unwrap();
        let d = action.diagnostics;
        assert!(d.status.is_usable(), "step {step}");
        iterations += d.iterations;
        solve_s += d.solve_time_s;
        polished += usize::from(d.polished);
        if tight {
            let x = tight_solution(&mpc.problem(), step);
            let u = mpc.applied_input(&x);
            let e = u
                .iter()
                .zip(&action.rest_lengths)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            worst = worst.max(e);
            errors.push(e);
        }
        spine.control_step(&action.rest_lengths).unwrap();
        if nudge {
            let x: Vec<f64> = spine.state().iter().map(|v| v.next_up()).collect();
            spine.set_state(&x).unwrap();
        }
        let r = task.reference().state(step + 1);
        let x = spine.state();
        sq += (0..3).map(|i| (x[b + i] - r[b + i]).powi(2)).sum::<f64>();
    }
    errors.sort_by(f64::total_cmp);
    if let Some(median) = errors.get(errors.len() / 2) {
        println!(
            "max |u_applied - u_tight| {worst:.2e} m, median {median:.2e} m; polished {polished} of {steps} steps, \
             {:.2} iterations and {:.1} ms solve per step",
            f64::from(iterations) / steps as f64,
            1e3 * solve_s / steps as f64
        );
    }
    ((sq / steps as f64).sqrt(), worst)
}

#[test]
#[ignore = "heavy: 79 steps of the 3D n = 3 QP, each also solved at tolerance 1e-12; run in release"]
fn smoothing_mpc_applies_the_optimum_of_its_qp() {
    let task = Task::new(TaskName::Bend3dPaper, 3).unwrap();
    // Measured with the polish: 5.7e-8 m at worst, median 1.4e-8 m (the tight
    // references of two clarabel settings differ by up to 1.2e-7 m); 1.2e-4 m at worst
    // (median 5.7e-7 m) from the interior point alone at tolerance 1e-8, 3.6e-3 m before the
    // QP was solved in scaled variables.
    let (_, worst) = closed_loop(&task, task.steps(), false, true);
    assert!(worst < 1e-6, "max |u_applied - u_tight| = {worst:e} m");
}

#[test]
#[ignore = "heavy: two 79-step closed loops of the 3D n = 3 QP; run in release"]
fn smoothing_mpc_closed_loop_is_insensitive_to_one_ulp_state_perturbations() {
    let task = Task::new(TaskName::Bend3dPaper, 3).unwrap();
    let (plain, _) = closed_loop(&task, task.steps(), false, false);
    let (nudged, _) = closed_loop(&task, task.steps(), true, false);
    // Measured: 1e-15 m with the polish (1.8e-9 m without; 2.2e-3 m before the scaling:
    // 0.37 cm → 0.59 cm).
    assert!(
        (plain - nudged).abs() < 1e-6,
        "top RMS {plain} m, nudged by one ulp per period {nudged} m"
    );
}
