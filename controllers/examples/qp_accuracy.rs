//! How far the smoothing MPC's applied inputs are from a tight-tolerance solve of the same QP,
//! and how much a 1-ulp perturbation of the state after every control period moves the closed
//! loop (issue 11).
//!
//! `cargo run --release -p ultraspine-controllers --example qp_accuracy [-- TASK [N]]`; the
//! environment variables `TOL` (solver tolerance), `POLISH=0` (no polish) and `REFINE=1`
//! (clarabel's iterative refinement on) change the default configuration, e.g.
//! `POLISH=0 REFINE=1` is the smoothing MPC before the polish (issue 11).

use std::time::Instant;

use ultraspine_controllers::{Observation, Policy, SmoothingMpc, SmoothingMpcConfig, SolverOptions};
use ultraspine_core::{Spine, Task, TaskName};

/// Top-vertebra RMS position error of a closed loop; `nudge`: move every state entry by one
/// ulp after every control period; `tight`: also solve every QP at a tight tolerance and
/// return the largest input difference.
fn run(task: &Task, nudge: bool, tight: bool) -> (f64, f64, f64, f64, f64, f64) {
    let mut config = SmoothingMpcConfig::default();
    if let Ok(t) = std::env::var("TOL") {
        config.solver.tolerance = t.parse().unwrap();
    }
    if std::env::var("POLISH").is_ok_and(|v| v == "0") {
        config.polish = false;
    }
    if std::env::var("REFINE").is_ok_and(|v| v == "1") {
        config.solver.iterative_refinement = true;
    }
    let mut mpc = SmoothingMpc::new(task, config).unwrap();
    let mut spine = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    let d = task.params().dof_per_body();
    let b = 2 * d * (task.params().vertebrae - 1);
    let np = if d == 6 { 3 } else { 2 };
    let nu = task.params().n_cables();
    let opts = SolverOptions {
        tolerance: 1e-12,
        max_iter: 400,
        time_limit_s: 60.0,
        ..SolverOptions::default()
    };
    let (mut sq, mut worst, mut iters, mut act, mut solve, mut setup) = (0.0, 0.0f64, 0.0, 0.0, 0.0, 0.0);
    for step in 0..task.steps() {
        let obs = Observation {
            state: spine.state(),
            step,
            task,
        };
        let t0 = Instant::now();
        let a = mpc.act(&obs).unwrap();
        act += t0.elapsed().as_secs_f64();
        iters += f64::from(a.diagnostics.iterations);
        solve += a.diagnostics.solve_time_s;
        setup += a.diagnostics.setup_time_s;
        if tight {
            let (status, x) = mpc.problem().solve_fresh(&opts).unwrap();
            let dev = mpc.applied_input(&x);
            let e = (0..nu).map(|j| (dev[j] - a.rest_lengths[j]).abs()).fold(0.0, f64::max);
            worst = worst.max(e);
            if e > 1e-7 {
                println!(
                    "step {step}: |u - u_tight| = {e:.2e} ({status:?}, {} it)",
                    a.diagnostics.iterations
                );
            }
        }
        spine.control_step(&a.rest_lengths).unwrap();
        if nudge {
            let x: Vec<f64> = spine.state().iter().map(|v| v.next_up()).collect();
            spine.set_state(&x).unwrap();
        }
        let r = task.reference().state(step + 1);
        let x = spine.state();
        sq += (0..np).map(|i| (x[b + i] - r[b + i]).powi(2)).sum::<f64>();
    }
    let n = task.steps() as f64;
    ((sq / n).sqrt(), worst, iters / n, act / n, solve / n, setup / n)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name: TaskName = args.get(1).map_or(TaskName::Bend3dPaper, |s| s.parse().unwrap());
    let n: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let task = Task::new(name, n).unwrap();
    let (rms, worst, it, act, solve, setup) = run(&task, false, true);
    println!(
        "plain: top RMS {rms:.6e} m, max |u - u_tight| {worst:.2e} m, {it:.1} it, act {:.1} ms, solve {:.1} ms, setup {:.2} ms",
        1e3 * act,
        1e3 * solve,
        1e3 * setup
    );
    let (rms2, ..) = run(&task, false, false);
    let (rms_n, ..) = run(&task, true, false);
    println!(
        "repeat: top RMS {rms2:.6e} m; nudged by 1 ulp: top RMS {rms_n:.6e} m, change {:.2e} m",
        (rms_n - rms).abs()
    );
}
