//! Repeat one MPC control step (for profilers and quick timings):
//! `cargo run --release -p ultraspine-controllers --example profile_mpc -- smoothing|reference 2d|3d REPS`.
//! The state is the bench's: ten steps into the paper bend under the feedforward input.
use std::time::Instant;

use ultraspine_controllers::{Observation, Policy, ReferenceMpc, ReferenceMpcConfig, SmoothingMpc, SmoothingMpcConfig};
use ultraspine_core::{Spine, Task, TaskName};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map_or("smoothing", String::as_str);
    let dim = args.get(2).map_or("3d", String::as_str);
    let reps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(20);
    let task = if dim == "2d" {
        Task::new(TaskName::Bend2dPaper, 1).unwrap()
    } else {
        Task::new(TaskName::Bend3dPaper, 3).unwrap()
    };
    let step = 10;
    let mut spine = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    for k in 0..step {
        spine.control_step(task.reference_input(k)).unwrap();
    }
    let x = spine.state().to_vec();
    let obs = Observation {
        state: &x,
        step,
        task: &task,
    };
    let (mut policy, stats): (Box<dyn Policy>, _) = if which == "reference" {
        let p = ReferenceMpc::new(&task, ReferenceMpcConfig::default()).unwrap();
        let s = p.qp_stats();
        (Box::new(p), s)
    } else {
        let p = SmoothingMpc::new(&task, SmoothingMpcConfig::default()).unwrap();
        let s = p.qp_stats();
        (Box::new(p), s)
    };
    println!("{which} {dim}: {stats:?}");
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    let mut last = None;
    for _ in 0..reps {
        let t = Instant::now();
        let a = policy.act(&obs).unwrap();
        let dt = t.elapsed().as_secs_f64();
        best = best.min(dt);
        total += dt;
        last = Some(a);
    }
    let a = last.unwrap();
    println!(
        "{reps} steps: mean {:.1} us, min {:.1} us; status {:?}, {} iterations, solve {:.1} us, u0[0] = {:.9}",
        1e6 * total / reps as f64,
        1e6 * best,
        a.diagnostics.status,
        a.diagnostics.iterations,
        1e6 * a.diagnostics.solve_time_s,
        a.rest_lengths[0]
    );
}
