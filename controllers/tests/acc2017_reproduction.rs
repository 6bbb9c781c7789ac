//! `smoothing-mpc@acc2017` on `bend3d-legacy` against the published ACC 2017 run (§6.2, §7.1
//! of the original-model spec): the original LP as coded, solved with clarabel.

use ultraspine_controllers::{Episode, RunOptions, SmoothingMpc, acc2017, published, run_episode};
use ultraspine_core::{Task, TaskName};

mod common;
use common::{column, read_csv};

const POLICY: &str = "smoothing-mpc@acc2017";

/// Per-vertebra RMS of e_x (m) and e_G (rad) over the 79 steps, refx(:, k) − traj(:, k + 1).
fn rms_ex_eg(task: &Task, ep: &Episode) -> (Vec<f64>, Vec<f64>) {
    let layout = task.params().layout();
    let n = layout.vertebrae();
    let steps = ep.inputs.len();
    let rms = |i: usize| {
        let s: f64 = (1..=steps)
            .map(|k| (ep.states[k][i] - task.reference().state(k)[i]).powi(2))
            .sum();
        (s / steps as f64).sqrt()
    };
    (
        (0..n).map(|b| rms(layout.x_position(b))).collect(),
        (0..n).map(|b| rms(layout.bend_angle(b))).collect(),
    )
}

fn run(seed: Option<u64>) -> (Task, Episode) {
    let task = Task::new(TaskName::Bend3dLegacy, 3).unwrap();
    let mut mpc = SmoothingMpc::new(&task, acc2017()).unwrap();
    let options = RunOptions {
        noise_seed: seed,
        ..RunOptions::default()
    };
    let ep = run_episode(&task, &mut mpc, &options).unwrap();
    (task, ep)
}

fn within(got: f64, published: f64, tol: f64) -> bool {
    ((got - published) / published).abs() <= tol
}

#[test]
#[ignore = "heavy: 79 LPs of the 3D n = 3 ACC 2017 controller; run in release"]
fn smoothing_mpc_acc2017_reproduces_the_published_3d_tracking_statistics() {
    let (task, ep) = run(None);
    let m = &ep.metrics;
    assert_eq!(m.steps, 79);
    assert_eq!(m.solver_failures, 0, "{m:?}");
    let (ex, eg) = rms_ex_eg(&task, &ep);
    let top = m.top_rms_position_error_m;
    let fig = |metric: &str| published("bend3d-legacy", POLICY, false, metric).unwrap();
    println!(
        "acc2017: RMS e_x = {:.4} / {:.4} / {:.4} cm (published {:.3} / {:.3} / {:.3}), RMS e_G = {:.3} / {:.3} / {:.3} deg \
         (published {:.3} / {:.3} / {:.3}), top RMS position error {:.4} cm (published {:.2}), first input {:?}",
        ex[0] * 100.0,
        ex[1] * 100.0,
        ex[2] * 100.0,
        fig("rms_ex_m[0]") * 100.0,
        fig("rms_ex_m[1]") * 100.0,
        fig("rms_ex_m[2]") * 100.0,
        eg[0].to_degrees(),
        eg[1].to_degrees(),
        eg[2].to_degrees(),
        fig("rms_eG_rad[0]").to_degrees(),
        fig("rms_eG_rad[1]").to_degrees(),
        fig("rms_eG_rad[2]").to_degrees(),
        top * 100.0,
        fig("top_rms_position_error_m") * 100.0,
        &ep.inputs[0][..8],
    );
    // Reached: e_x 0.0199 / 0.0985 / 0.4860 cm, e_G 0.878 / 0.893 / 1.140 deg, top position
    // error 0.486 cm, with the core's acc2017 variant carrying the generated code's L̇
    // artefact (§3.3) that touches the first step and the first linearisation. Without it the
    // e_G were 4 %, 8 % and 13 % off.
    // The first input (retractions r0 − u) against the published one: not asserted, as the
    // first LP sees the linearisation through the part of the L̇ artefact the spec does not give
    // (the first step is 1.9e-4 from the recording), and its optimum is degenerate; the
    // statistics below are the target.
    let (h, rows) = read_csv("3d_mpc_published_nonoise_recorded.csv");
    let r0 = task.params().nominal_rest_lengths();
    let off: Vec<f64> = (0..24)
        .map(|j| (r0[j] - ep.inputs[0][j] - column(&h, &rows, &format!("u{}", j + 1))[1]).abs())
        .collect();
    let cables = (0..24).filter(|&j| off[j] > 1e-6).map(|j| j + 1).collect::<Vec<_>>();
    println!("acc2017: first input off the published one by more than 1e-6 in cables {cables:?}");
    assert!(within(ex[2], fig("rms_ex_m[2]"), 0.03), "top e_x {}", ex[2]);
    assert!(within(top, fig("top_rms_position_error_m"), 0.03), "top {top}");
    for b in 0..3 {
        assert!(
            within(ex[b], fig(&format!("rms_ex_m[{b}]")), 0.05),
            "e_x[{b}] {}",
            ex[b]
        );
        assert!(
            within(eg[b], fig(&format!("rms_eG_rad[{b}]")), 0.05),
            "e_G[{b}] {}",
            eg[b]
        );
    }
}

#[test]
#[ignore = "heavy: 10 noisy episodes of the ACC 2017 controller; run in release, it prints the figures"]
fn smoothing_mpc_acc2017_with_the_published_noise_over_ten_seeds() {
    let mut tops = Vec::new();
    for seed in 1..=10 {
        let (task, ep) = run(Some(seed));
        let (ex, _) = rms_ex_eg(&task, &ep);
        println!(
            "seed {seed}: top RMS e_x {:.4} cm, top RMS position error {:.4} cm, solver failures {}",
            ex[2] * 100.0,
            ep.metrics.top_rms_position_error_m * 100.0,
            ep.metrics.solver_failures
        );
        tops.push(ex[2]);
    }
    let mean = tops.iter().sum::<f64>() / tops.len() as f64;
    let sd = (tops.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (tops.len() - 1) as f64).sqrt();
    let published = published("bend3d-legacy", POLICY, true, "rms_ex_m[2]").unwrap();
    println!(
        "acc2017 with noise, 10 seeds: top RMS e_x {:.3} ± {:.3} cm (published run: {:.3} cm)",
        mean * 100.0,
        sd * 100.0,
        published * 100.0
    );
    // One published run is one draw: it should lie within the spread of ours.
    assert!(
        (mean - published).abs() < 3.0 * sd.max(0.02 * published),
        "{mean} ± {sd}"
    );
}
