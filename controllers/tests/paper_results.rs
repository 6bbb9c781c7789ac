//! Full paper-timing episodes (heavy: run with `--release -- --ignored`, see
//! `mk/controllers.mk`). They pin what the controllers reach against the published runs
//! (original-model.md §7) and, where the target is out of reach, the mechanism.

use ultraspine_controllers::{
    ReferenceMpc, ReferenceMpcConfig, RunOptions, SmoothingMpc, SmoothingMpcConfig, run_episode,
};
use ultraspine_core::{SpineModel, Task, TaskName};

/// Top-vertebra position error after every control step, m.
fn top_errors(task: &Task, states: &[Vec<f64>]) -> Vec<f64> {
    let d = task.params().dof_per_body();
    let b = 2 * d * (task.params().vertebrae - 1);
    let np = if d == 6 { 3 } else { 2 };
    states
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, x)| {
            let r = task.reference().state(k);
            (0..np).map(|i| (x[b + i] - r[b + i]).powi(2)).sum::<f64>().sqrt()
        })
        .collect()
}

#[test]
#[ignore = "heavy: 11 episodes of the 3D n = 3 QP; run in release"]
fn smoothing_mpc_beats_the_published_3d_run_with_and_without_noise() {
    let task = Task::new(TaskName::Bend3dPaper, 3).unwrap();
    // Published: 0.49 cm without noise, 0.60 cm with (one noisy run). Reached (default 20 N
    // taut margin): 0.36 cm without noise. With it, over seeds 1-10 (every seed, so that no
    // choice of seeds hides the known limit): the median beats the published run, and so does
    // every run that keeps the loop, but some runs lose it (the top vertebra falls below the
    // minimum height and the error grows to centimetres). Measured with the portable noise
    // stream (core/src/noise.rs): seeds 2, 4, 5 and 10 lose it (1.7 to 5.2 cm RMS, 23 to 62
    // violations), the others reach 0.39 to 0.55 cm, the median 0.51 cm. A single seed is
    // not a stable figure: the noisy loops move by millimetres under 1e-14 changes of the
    // linearisation, so the test holds the median, the runs that keep the loop, and the count
    // that do not (today's limit, so that a regression shows).
    let run = |seed: Option<u64>| {
        let mut mpc = SmoothingMpc::new(&task, SmoothingMpcConfig::default()).unwrap();
        let options = RunOptions {
            noise_seed: seed,
            ..RunOptions::default()
        };
        let m = run_episode(&task, &mut mpc, &options).unwrap().metrics;
        assert_eq!(m.solver_failures, 0, "{seed:?} {m:?}");
        m
    };
    let clean = run(None);
    assert_eq!(clean.constraint_violations, 0, "{clean:?}");
    assert!(clean.top_rms_position_error_m < 0.0045, "{clean:?}");
    // The shrinking horizon at the end (as the seed's run) leaves no end error.
    assert!(clean.top_final_position_error_m < 1e-4, "{clean:?}");
    // One thread per seed: the episodes are independent, and this test is the suite's longest.
    let noisy: Vec<(f64, usize)> = std::thread::scope(|s| {
        let runs: Vec<_> = (1..=10)
            .map(|seed| {
                let run = &run;
                s.spawn(move || {
                    let m = run(Some(seed));
                    (m.top_rms_position_error_m, m.constraint_violations)
                })
            })
            .collect();
        runs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    println!("bend3d-paper smoothing-mpc with noise, seeds 1-10 (RMS m, violations): {noisy:?}");
    let mut rms: Vec<f64> = noisy.iter().map(|&(e, _)| e).collect();
    rms.sort_by(f64::total_cmp);
    let median = 0.5 * (rms[4] + rms[5]);
    assert!(median < 0.0060, "median {median} over {noisy:?}");
    let kept: Vec<f64> = noisy.iter().filter(|&&(_, v)| v == 0).map(|&(e, _)| e).collect();
    assert!(kept.iter().all(|&e| e < 0.0060), "{noisy:?}");
    assert!(
        noisy.len() - kept.len() <= 4,
        "{} of 10 runs lose the loop: {noisy:?}",
        noisy.len() - kept.len()
    );
}

#[test]
#[ignore = "heavy: 79 steps of the 3D n = 3 QP; run in release"]
fn smoothing_mpc_3d_start_up_lag_is_set_by_the_input_step_limit() {
    // Why the 0.05 cm RMS is out of reach on `bend3d-paper`: the task starts at rest
    // (as the original runs did) while the reference's top vertebra moves at ≈ 1.5 m/s from
    // the first sample. The rest lengths may change by at most w1 = 1 cm per step (20 N of
    // tension per cable), so the vertebra needs several steps to get up to speed; during them
    // the limit binds on every step, and the squared errors of the first five steps alone
    // exceed the whole episode's budget 79 · (0.05 cm)².
    let task = Task::new(TaskName::Bend3dPaper, 3).unwrap();
    let cfg = SmoothingMpcConfig::default();
    let mut mpc = SmoothingMpc::new(&task, cfg).unwrap();
    let ep = run_episode(&task, &mut mpc, &RunOptions::default()).unwrap();
    let e = top_errors(&task, &ep.states);
    let mut prev = task.initial_rest_lengths().to_vec();
    for (k, u) in ep.inputs.iter().take(5).enumerate() {
        let du = u.iter().zip(&prev).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(
            (du - cfg.input_step_limit).abs() < 1e-6,
            "step {k}: ‖Δu‖∞ = {du}, the limit does not bind"
        );
        prev.clone_from(u);
    }
    let early: f64 = e[..5].iter().map(|v| v * v).sum();
    let budget = task.steps() as f64 * 0.0005f64.powi(2);
    assert!(early > budget, "first five steps {early} vs budget {budget}");
    // The first step's error is nearly the reference's own displacement (≈ 1.5 mm).
    assert!(e[0] > 1e-3, "{e:?}");
}

#[test]
#[ignore = "heavy: a grid over the input box; run in release"]
fn bend2d_paper_reference_is_not_physically_trackable() {
    // Why the 0.01 cm final error of the reference MPC on `bend2d-paper` is out of
    // reach: the reference turns the vertebra on a 0.1 m arc at 4.9 m/s, which needs a
    // centripetal acceleration of ≈ 237 m/s². The vertical cables change length at ±6.3 m/s,
    // so with c = 50 N s/m a shortening cable is slack for every rest length ≥ 5 mm
    // (k (L − u) < c |L̇|) and a lengthening one pulls either nothing or at least c L̇ ≈ 320 N.
    // Over the whole input box no rest lengths come within 150 m/s² of the reference's
    // acceleration (x, z in m/s², θ scaled by 0.1 m), at the start, the middle and the end.
    // Over the 3.99 ms episode that deficit alone is a radial deviation of ½·150·t² ≈ 1.2 mm,
    // far above 0.01 cm: no controller, whatever its linearisation, reaches the target.
    let task = Task::new(TaskName::Bend2dPaper, 1).unwrap();
    let model = SpineModel::new(task.params().clone()).unwrap();
    let dt = task.control_period();
    let (lo, hi, n) = (5e-3, 0.3, 30usize);
    let level = |i: usize| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let mut out = vec![0.0; 6];
    for k in [1usize, 200, 398] {
        let (xp, x, xn) = (
            task.reference().state(k - 1),
            task.reference().state(k),
            task.reference().state(k + 1),
        );
        let a_ref: Vec<f64> = (0..3).map(|i| (xn[i] - 2.0 * x[i] + xp[i]) / (dt * dt)).collect();
        assert!(a_ref[1] < -230.0, "{a_ref:?}");
        let mut best = f64::INFINITY;
        for i in 0..n.pow(4) {
            let u = [
                level(i % n),
                level(i / n % n),
                level(i / n / n % n),
                level(i / n / n / n),
            ];
            model.derivative(x, &u, &mut out);
            let e = (0..3)
                .map(|j| (if j == 2 { 0.1 } else { 1.0 } * (out[3 + j] - a_ref[j])).powi(2))
                .sum::<f64>()
                .sqrt();
            best = best.min(e);
        }
        assert!(best > 150.0, "sample {k}: an input comes within {best} m/s²");
    }
    let t = dt * task.steps() as f64;
    assert!(0.5 * 150.0 * t * t > 1e-4);
    // The MPC itself runs without solver failures or constraint violations.
    let mut mpc = ReferenceMpc::new(&task, ReferenceMpcConfig::default()).unwrap();
    let m = run_episode(&task, &mut mpc, &RunOptions::default()).unwrap().metrics;
    assert_eq!(m.solver_failures, 0);
    assert_eq!(m.constraint_violations, 0);
}
