//! Summaries of several episodes: one episode is its own metrics, several are means (errors),
//! pooled percentiles (act times) and sums (counts); mixed episodes are refused.

use ultraspine_controllers::{Feedforward, RunOptions, SummaryError, ZeroChange, run_episode, summarize};
use ultraspine_core::{Task, TaskName};

#[test]
fn one_episode_summarises_to_its_metrics_and_several_to_their_means() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let run = |seed| {
        let options = RunOptions {
            noise_seed: Some(seed),
            policy_seed: seed,
            steps: Some(60),
            ..Default::default()
        };
        run_episode(&task, &mut Feedforward::new(&task), &options).unwrap()
    };
    let (a, b) = (run(7), run(8));
    assert_ne!(a.metrics.top_rms_position_error_m, b.metrics.top_rms_position_error_m);

    let one = summarize(7, &[(&a.metrics, &a.act_times_s)]).unwrap();
    let m = &a.metrics;
    assert_eq!((one.episodes, one.seed, one.noise, one.steps), (1, 7, true, 60));
    assert_eq!(one.top_rms_position_error_m, m.top_rms_position_error_m);
    assert_eq!(one.top_max_position_error_m, m.top_max_position_error_m);
    assert_eq!(one.top_final_position_error_m, m.top_final_position_error_m);
    assert_eq!(one.top_rms_angle_error_rad, m.top_rms_angle_error_rad);
    assert_eq!(one.rms_position_error_m, m.rms_position_error_m);
    assert_eq!(one.mean_act_time_s, m.mean_act_time_s);
    assert_eq!(one.p95_act_time_s, m.p95_act_time_s);
    assert_eq!(one.max_act_time_s, m.max_act_time_s);
    assert_eq!(one.top_rms_position_error_std_m, 0.0);

    let two = summarize(7, &[(&a.metrics, &a.act_times_s), (&b.metrics, &b.act_times_s)]).unwrap();
    let mean = 0.5 * (a.metrics.top_rms_position_error_m + b.metrics.top_rms_position_error_m);
    assert!((two.top_rms_position_error_m - mean).abs() <= 1e-18);
    let half_gap = (a.metrics.top_rms_position_error_m - b.metrics.top_rms_position_error_m).abs() / 2.0;
    assert!((two.top_rms_position_error_std_m - half_gap * 2f64.sqrt()).abs() < 1e-15);
    let mut pooled: Vec<f64> = a.act_times_s.iter().chain(&b.act_times_s).copied().collect();
    pooled.sort_by(f64::total_cmp);
    assert_eq!(two.p95_act_time_s, pooled[113]); // nearest rank: ceil(0.95 * 120) = 114
    assert_eq!(two.max_act_time_s, pooled[119]);
    assert_eq!(
        two.constraint_violations,
        a.metrics.constraint_violations + b.metrics.constraint_violations
    );
}

#[test]
fn mixed_or_missing_episodes_are_refused() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let options = RunOptions {
        steps: Some(5),
        ..Default::default()
    };
    let a = run_episode(&task, &mut Feedforward::new(&task), &options).unwrap();
    let b = run_episode(&task, &mut ZeroChange::new(&task), &options).unwrap();
    assert_eq!(summarize(0, &[]), Err(SummaryError::Empty));
    let e = summarize(0, &[(&a.metrics, &a.act_times_s), (&b.metrics, &b.act_times_s)]).unwrap_err();
    assert!(
        matches!(
            e,
            SummaryError::Mixed {
                index: 1,
                what: "policy",
                ..
            }
        ),
        "{e}"
    );
    let e = summarize(0, &[(&a.metrics, &a.act_times_s[..3])]).unwrap_err();
    assert!(e.to_string().contains("3 act times for 5 steps"), "{e}");
}
