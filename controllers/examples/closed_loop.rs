//! Run every built-in policy on the bending tasks and print a table of tracking metrics.
//!
//! ```text
//! cargo run --release -p ultraspine-controllers --example closed_loop -- [--tasks bend2d,bend3d-paper] \
//!     [--policies reference-mpc,feedforward] [--noise SEED] [--vertebrae N] [--steps N] [--json]
//! ```

use std::str::FromStr;

use ultraspine_controllers::{POLICY_NAMES, RunOptions, policy_by_name, run_episode};
use ultraspine_core::{Task, TaskName};

fn main() {
    let mut tasks: Vec<String> = TaskName::ALL.iter().map(|t| t.as_str().to_string()).collect();
    let mut policies: Vec<String> = POLICY_NAMES.iter().map(|s| s.to_string()).collect();
    let mut noise = None;
    let mut vertebrae = 3;
    let mut json = false;
    let mut steps = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().expect("missing value");
        match a.as_str() {
            "--tasks" => tasks = value().split(',').map(str::to_string).collect(),
            "--policies" => policies = value().split(',').map(str::to_string).collect(),
            "--noise" => noise = Some(value().parse::<u64>().expect("seed")),
            "--vertebrae" => vertebrae = value().parse().expect("n"),
            "--steps" => steps = Some(value().parse::<usize>().expect("steps")),
            "--json" => json = true,
            other => panic!("unknown argument {other}"),
        }
    }
    println!(
        "| task | policy | noise | top RMS pos (cm) | top max pos (cm) | top final pos (cm) | top RMS angle (deg) | top final angle (deg) | mean act (ms) | p95 act (ms) | iters | failures | violations |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for t in &tasks {
        let name = TaskName::from_str(t).unwrap_or_else(|_| panic!("unknown task {t}"));
        let task = Task::new(name, vertebrae).expect("task");
        for p in &policies {
            let mut policy = policy_by_name(p, &task).expect("policy");
            let options = RunOptions {
                noise_seed: noise,
                policy_seed: noise.unwrap_or(0),
                steps,
                ..RunOptions::default()
            };
            match run_episode(&task, policy.as_mut(), &options) {
                Ok(ep) => {
                    let m = &ep.metrics;
                    println!(
                        "| {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} | {:.3} | {:.3} | {:.1} | {} | {} |",
                        m.task,
                        m.policy,
                        noise.map_or("-".to_string(), |s| s.to_string()),
                        m.top_rms_position_error_m * 100.0,
                        m.top_max_position_error_m * 100.0,
                        m.top_final_position_error_m * 100.0,
                        m.top_rms_angle_error_rad.to_degrees(),
                        m.top_final_angle_error_rad.to_degrees(),
                        m.mean_act_time_s * 1e3,
                        m.p95_act_time_s * 1e3,
                        m.mean_iterations,
                        m.solver_failures,
                        m.constraint_violations
                    );
                    if json {
                        println!("{}", serde_json::to_string(m).expect("json"));
                    }
                }
                Err(e) => println!("| {t} | {p} | {noise:?} | failed: {e} |"),
            }
        }
    }
}
