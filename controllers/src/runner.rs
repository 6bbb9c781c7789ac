//! The closed-loop runner: task + policy (+ noise) → trajectory, inputs, diagnostics and
//! [`Metrics`]. This is the one place tracking metrics are computed; the benchmark, the
//! Gymnasium environment and the examples call it.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use thiserror::Error;
use ultraspine_core::{HALF_HEIGHT, Spine, SpineError, SpineParams, Task};

use crate::error::ControlError;
use crate::policy::{Diagnostics, Observation, Policy};

/// How to run an episode.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RunOptions {
    /// `Some(seed)`: the plant adds the task model's §8 noise, seeded; `None`: no noise.
    pub noise_seed: Option<u64>,
    /// Seed passed to `Policy::reset`.
    pub policy_seed: u64,
    /// Run only this many control steps (default: `task.steps()`).
    pub steps: Option<usize>,
    /// The limits counted by [`Metrics::constraint_violations`].
    pub limits: ConstraintLimits,
}

/// Physical limits the runner checks on every applied input and every reached state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstraintLimits {
    /// Smallest rest length, m (default 0: a rest length must stay positive).
    pub rest_length_min: f64,
    /// Largest rest length, m (default 0.3, the seed's input bound).
    pub rest_length_max: f64,
    /// Smallest height of a vertebra's centre above the one below (the fixed one at z = 0),
    /// m: below it the centre node meets the lower vertebra's top node (default h/2 = 0.075).
    pub min_height: f64,
    /// Tolerance on every check (default 1e-6 m).
    pub tolerance: f64,
}

impl Default for ConstraintLimits {
    fn default() -> Self {
        Self {
            rest_length_min: 0.0,
            rest_length_max: 0.3,
            min_height: HALF_HEIGHT,
            tolerance: 1e-6,
        }
    }
}

/// Metrics of one episode (field names as product.md §5). Errors are compared at the states
/// reached after each control step, k = 1..=steps, against `task.reference().state(k)`; the
/// initial state (k = 0) is the reference's and is left out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Task name.
    pub task: String,
    /// Policy name.
    pub policy: String,
    /// Whether the plant was disturbed by the §8 noise.
    pub noise: bool,
    /// The noise seed, if any.
    pub seed: Option<u64>,
    /// Control steps run.
    pub steps: usize,
    /// Top vertebra: RMS over the episode of the centre's distance from the reference, m.
    pub top_rms_position_error_m: f64,
    /// Top vertebra: largest distance, m.
    pub top_max_position_error_m: f64,
    /// Top vertebra: distance at the end, m.
    pub top_final_position_error_m: f64,
    /// Top vertebra: RMS bending-angle error (2D θ, 3D G), rad.
    pub top_rms_angle_error_rad: f64,
    /// Top vertebra: largest absolute bending-angle error, rad.
    pub top_max_angle_error_rad: f64,
    /// Top vertebra: bending-angle error at the end, rad.
    pub top_final_angle_error_rad: f64,
    /// RMS position error of every vertebra, bottom first, m.
    pub rms_position_error_m: Vec<f64>,
    /// Largest position error of every vertebra, m.
    pub max_position_error_m: Vec<f64>,
    /// Final position error of every vertebra, m.
    pub final_position_error_m: Vec<f64>,
    /// RMS bending-angle error of every vertebra, rad.
    pub rms_angle_error_rad: Vec<f64>,
    /// Mean wall time of `act`, s (measured by the runner around the call).
    pub mean_act_time_s: f64,
    /// 95th percentile of the `act` time, s.
    pub p95_act_time_s: f64,
    /// Largest `act` time, s.
    pub max_act_time_s: f64,
    /// Mean solver iterations per step (0 for baselines).
    pub mean_iterations: f64,
    /// Steps whose QP was not solved (the policy fell back).
    pub solver_failures: usize,
    /// Checks of [`ConstraintLimits`] that failed: one per (step, cable) with a rest length
    /// out of bounds, plus one per (step, vertebra) below the minimum height.
    pub constraint_violations: usize,
}

/// A finished episode.
#[derive(Clone, Debug)]
pub struct Episode {
    /// States x_0..x_T (T = steps).
    pub states: Vec<Vec<f64>>,
    /// Tracking errors of x_1..x_T, per step and vertebra.
    pub errors: TrackingErrors,
    /// Applied rest lengths u_0..u_{T−1}.
    pub inputs: Vec<Vec<f64>>,
    /// The policy's diagnostics per step.
    pub diagnostics: Vec<Diagnostics>,
    /// Wall time of each `act` call measured by the runner, s.
    pub act_times_s: Vec<f64>,
    /// The metrics.
    pub metrics: Metrics,
}

/// Why an episode stopped.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RunError {
    /// The policy refused the observation.
    #[error("policy failed at step {step}: {source}")]
    Policy {
        /// Control step.
        step: usize,
        /// The policy's error.
        source: ControlError,
    },
    /// The caller's `after_step` hook asked to stop.
    #[error("stopped after step {step}")]
    Stopped {
        /// Control steps done.
        step: usize,
    },
    /// The plant refused the action or diverged.
    #[error("plant failed at step {step}: {source}")]
    Plant {
        /// Control step.
        step: usize,
        /// The core's error.
        source: SpineError,
    },
}

/// Run `policy` on `task` in closed loop.
pub fn run_episode(task: &Task, policy: &mut dyn Policy, options: &RunOptions) -> Result<Episode, RunError> {
    run_episode_with(task, policy, options, &mut |_| true)
}

/// [`run_episode`], calling `after_step(steps_done)` after every control step, outside the
/// timed `act` call (progress bars, interrupt checks); the episode stops with
/// [`RunError::Stopped`] when it returns false.
pub fn run_episode_with(
    task: &Task,
    policy: &mut dyn Policy,
    options: &RunOptions,
    after_step: &mut dyn FnMut(usize) -> bool,
) -> Result<Episode, RunError> {
    run_episode_on_plant(task, task.params(), policy, options, after_step)
}

/// [`run_episode_with`] on a plant that is not the task's model: the spine is built from
/// `plant` (stiffness, damping, masses of the robot), while the policy, the observation's
/// task, the reference inputs and the metrics stay the task's (the model the controllers were
/// built on). This is how a benchmark asks what a controller does when the robot is not its
/// model. `plant` must have the task's state and cable counts (otherwise a plant error at step
/// 0).
pub fn run_episode_on_plant(
    task: &Task,
    plant: &SpineParams,
    policy: &mut dyn Policy,
    options: &RunOptions,
    after_step: &mut dyn FnMut(usize) -> bool,
) -> Result<Episode, RunError> {
    let steps = options.steps.unwrap_or(task.steps());
    let plant_err = |step, source| RunError::Plant { step, source };
    for (what, expected, got) in [
        ("plant state length", task.params().n_states(), plant.n_states()),
        ("plant cable count", task.params().n_cables(), plant.n_cables()),
    ] {
        if expected != got {
            return Err(plant_err(0, SpineError::Dimension { what, expected, got }));
        }
    }
    let mut params = plant.clone();
    params.noise.enabled = options.noise_seed.is_some();
    if let Some(seed) = options.noise_seed {
        params.noise.seed = seed;
    }
    let mut spine = Spine::with_state(params, task.initial_state()).map_err(|e| plant_err(0, e))?;
    policy.reset(options.policy_seed);
    let mut states = Vec::with_capacity(steps + 1);
    let mut inputs = Vec::with_capacity(steps);
    let mut diagnostics = Vec::with_capacity(steps);
    let mut act_times_s = Vec::with_capacity(steps);
    states.push(spine.state().to_vec());
    for step in 0..steps {
        let obs = Observation {
            state: spine.state(),
            step,
            task,
        };
        let t0 = Instant::now();
        let action = policy.act(&obs).map_err(|source| RunError::Policy { step, source })?;
        act_times_s.push(t0.elapsed().as_secs_f64());
        spine
            .control_step(&action.rest_lengths)
            .map_err(|e| plant_err(step, e))?;
        states.push(spine.state().to_vec());
        inputs.push(action.rest_lengths);
        diagnostics.push(action.diagnostics);
        if !after_step(step + 1) {
            return Err(RunError::Stopped { step: step + 1 });
        }
    }
    let errors = TrackingErrors::of(task, &states);
    let metrics = Recorded {
        states: &states,
        errors: &errors,
        inputs: &inputs,
        diagnostics: &diagnostics,
        act_times_s: &act_times_s,
    }
    .metrics(task, policy.name(), options);
    Ok(Episode {
        states,
        errors,
        inputs,
        diagnostics,
        act_times_s,
        metrics,
    })
}

/// The per-step tracking errors of an episode (every vertebra, bottom first): row k − 1 is the
/// state x_k reached after control step k (k = 1..=T) against `task.reference().state(k)`, by
/// [`StateLayout::tracking_error`](ultraspine_core::StateLayout::tracking_error). The episode
/// metrics, the benchmark's `.npz` and the report's figures all derive from these.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TrackingErrors {
    /// Position error of each vertebra's centre, m: `[step][vertebra]`.
    pub position_m: Vec<Vec<f64>>,
    /// Absolute bending-angle error of each vertebra, rad: `[step][vertebra]`.
    pub angle_rad: Vec<Vec<f64>>,
}

impl TrackingErrors {
    /// The errors of the states x_1..x_T of `states` (x_0..x_T) against `task`'s reference.
    pub fn of(task: &Task, states: &[Vec<f64>]) -> Self {
        let layout = task.params().layout();
        let mut errors = Self {
            position_m: Vec::with_capacity(states.len().saturating_sub(1)),
            angle_rad: Vec::with_capacity(states.len().saturating_sub(1)),
        };
        for (k, x) in states.iter().enumerate().skip(1) {
            let r = task.reference().state(k);
            let (pos, ang): (Vec<f64>, Vec<f64>) = (0..layout.vertebrae())
                .map(|b| {
                    let e = layout.tracking_error(b, x, r);
                    (e.position_m, e.angle_rad)
                })
                .unzip();
            errors.position_m.push(pos);
            errors.angle_rad.push(ang);
        }
        errors
    }

    /// Control steps covered (T).
    pub fn steps(&self) -> usize {
        self.position_m.len()
    }
}

/// Metrics of a recorded episode (`states` x_0..x_T, `inputs` u_0..u_{T−1}).
pub fn compute_metrics(
    task: &Task,
    policy: &str,
    options: &RunOptions,
    states: &[Vec<f64>],
    inputs: &[Vec<f64>],
    diagnostics: &[Diagnostics],
    act_times_s: &[f64],
) -> Metrics {
    Recorded {
        states,
        errors: &TrackingErrors::of(task, states),
        inputs,
        diagnostics,
        act_times_s,
    }
    .metrics(task, policy, options)
}

/// A recorded episode, borrowed: what its [`Metrics`] are computed from (the runner's
/// [`Episode`] and [`compute_metrics`]'s arguments alike), with its [`TrackingErrors`]
/// computed once.
struct Recorded<'a> {
    states: &'a [Vec<f64>],
    errors: &'a TrackingErrors,
    inputs: &'a [Vec<f64>],
    diagnostics: &'a [Diagnostics],
    act_times_s: &'a [f64],
}

impl Recorded<'_> {
    fn metrics(&self, task: &Task, policy: &str, options: &RunOptions) -> Metrics {
        let Recorded {
            states,
            errors,
            inputs,
            diagnostics,
            act_times_s,
        } = *self;
        let ix = task.params().layout();
        let n = ix.vertebrae();
        let steps = errors.steps();
        let mut sum_pos = vec![0.0; n];
        let mut max_pos = vec![0.0f64; n];
        let mut fin_pos = vec![0.0; n];
        let mut sum_ang = vec![0.0; n];
        let mut max_ang = vec![0.0f64; n];
        let mut fin_ang = vec![0.0; n];
        for (pos, ang) in errors.position_m.iter().zip(&errors.angle_rad) {
            for b in 0..n {
                let (e, a) = (pos[b], ang[b]);
                sum_pos[b] += e * e;
                sum_ang[b] += a * a;
                max_pos[b] = max_pos[b].max(e);
                max_ang[b] = max_ang[b].max(a);
                fin_pos[b] = e;
                fin_ang[b] = a;
            }
        }
        let lim = options.limits;
        let mut violations = 0;
        for x in states.iter().skip(1) {
            for b in 0..n {
                let below = if b == 0 { 0.0 } else { x[ix.height(b - 1)] };
                if x[ix.height(b)] - below < lim.min_height - lim.tolerance {
                    violations += 1;
                }
            }
        }
        for u in inputs {
            violations += u
                .iter()
                .filter(|&&v| v < lim.rest_length_min - lim.tolerance || v > lim.rest_length_max + lim.tolerance)
                .count();
        }
        let denom = steps.max(1) as f64;
        let rms = |s: &[f64]| s.iter().map(|v| (v / denom).sqrt()).collect::<Vec<f64>>();
        let rms_pos = rms(&sum_pos);
        let rms_ang = rms(&sum_ang);
        let mut sorted = act_times_s.to_vec();
        sorted.sort_by(f64::total_cmp);
        let p95 = nearest_rank(&sorted, 0.95);
        let count = act_times_s.len().max(1) as f64;
        let top = n - 1;
        Metrics {
            task: task.name().as_str().to_string(),
            policy: policy.to_string(),
            noise: options.noise_seed.is_some(),
            seed: options.noise_seed,
            steps,
            top_rms_position_error_m: rms_pos[top],
            top_max_position_error_m: max_pos[top],
            top_final_position_error_m: fin_pos[top],
            top_rms_angle_error_rad: rms_ang[top],
            top_max_angle_error_rad: max_ang[top],
            top_final_angle_error_rad: fin_ang[top],
            rms_position_error_m: rms_pos,
            max_position_error_m: max_pos,
            final_position_error_m: fin_pos,
            rms_angle_error_rad: rms_ang,
            mean_act_time_s: act_times_s.iter().sum::<f64>() / count,
            p95_act_time_s: p95,
            max_act_time_s: sorted.last().copied().unwrap_or(0.0),
            mean_iterations: diagnostics.iter().map(|d| f64::from(d.iterations)).sum::<f64>()
                / diagnostics.len().max(1) as f64,
            solver_failures: diagnostics.iter().filter(|d| d.fallback).count(),
            constraint_violations: violations,
        }
    }
}

/// Metrics of several episodes of one policy on one task, as the benchmark reports them
/// (product.md §5): the errors are means over the episodes, the `act` times are pooled over
/// every step of every episode, the failure and violation counts are sums.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Task name.
    pub task: String,
    /// Policy name.
    pub policy: String,
    /// Episodes summarised.
    pub episodes: usize,
    /// The benchmark's base seed: episode e ran with seed `seed + e`.
    pub seed: u64,
    /// Whether the plant was disturbed by the §8 noise.
    pub noise: bool,
    /// Control steps of every episode.
    pub steps: usize,
    /// Mean over the episodes of [`Metrics::top_rms_position_error_m`], m.
    pub top_rms_position_error_m: f64,
    /// Mean of [`Metrics::top_max_position_error_m`], m.
    pub top_max_position_error_m: f64,
    /// Mean of [`Metrics::top_final_position_error_m`], m.
    pub top_final_position_error_m: f64,
    /// Mean of [`Metrics::top_rms_angle_error_rad`], rad.
    pub top_rms_angle_error_rad: f64,
    /// Mean of [`Metrics::top_max_angle_error_rad`], rad.
    pub top_max_angle_error_rad: f64,
    /// Mean of [`Metrics::top_final_angle_error_rad`], rad.
    pub top_final_angle_error_rad: f64,
    /// Mean RMS position error of every vertebra, bottom first, m.
    pub rms_position_error_m: Vec<f64>,
    /// Mean largest position error of every vertebra, m.
    pub max_position_error_m: Vec<f64>,
    /// Mean final position error of every vertebra, m.
    pub final_position_error_m: Vec<f64>,
    /// Mean RMS bending-angle error of every vertebra, rad.
    pub rms_angle_error_rad: Vec<f64>,
    /// Spread of the top vertebra's RMS position error over the episodes (sample standard
    /// deviation; 0 for one episode), m.
    pub top_rms_position_error_std_m: f64,
    /// Mean `act` time over every step, s.
    pub mean_act_time_s: f64,
    /// 95th percentile (nearest rank) of the `act` time over every step, s.
    pub p95_act_time_s: f64,
    /// Largest `act` time, s.
    pub max_act_time_s: f64,
    /// Mean solver iterations per step.
    pub mean_iterations: f64,
    /// Steps whose QP was not solved, summed over the episodes.
    pub solver_failures: usize,
    /// Failed limit checks, summed over the episodes.
    pub constraint_violations: usize,
}

/// Why episodes cannot be summarised together.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SummaryError {
    /// No episodes.
    #[error("no episodes to summarise")]
    Empty,
    /// The episodes are of different tasks, policies, lengths or noise settings.
    #[error("episode {index} is of {what} `{got}`, the first of `{expected}`")]
    Mixed {
        /// Episode index.
        index: usize,
        /// What differs.
        what: &'static str,
        /// The first episode's value.
        expected: String,
        /// This episode's value.
        got: String,
    },
    /// The act times of an episode do not match its step count.
    #[error("episode {index} has {got} act times for {expected} steps")]
    ActTimes {
        /// Episode index.
        index: usize,
        /// Steps of the episode.
        expected: usize,
        /// Act times given.
        got: usize,
    },
}

/// Summarise episodes `(metrics, act times of every step)` of one policy on one task, run
/// with seeds `seed, seed + 1, ...`.
pub fn summarize(seed: u64, episodes: &[(&Metrics, &[f64])]) -> Result<Summary, SummaryError> {
    let (first, _) = *episodes.first().ok_or(SummaryError::Empty)?;
    for (index, (m, times)) in episodes.iter().enumerate() {
        let mixed = |what, expected: String, got: String| SummaryError::Mixed {
            index,
            what,
            expected,
            got,
        };
        if m.task != first.task {
            return Err(mixed("task", first.task.clone(), m.task.clone()));
        }
        if m.policy != first.policy {
            return Err(mixed("policy", first.policy.clone(), m.policy.clone()));
        }
        if m.steps != first.steps {
            return Err(mixed("length", first.steps.to_string(), m.steps.to_string()));
        }
        if m.noise != first.noise {
            return Err(mixed("noise", first.noise.to_string(), m.noise.to_string()));
        }
        if times.len() != m.steps {
            return Err(SummaryError::ActTimes {
                index,
                expected: m.steps,
                got: times.len(),
            });
        }
    }
    let k = episodes.len() as f64;
    let mean = |f: &dyn Fn(&Metrics) -> f64| episodes.iter().map(|(m, _)| f(m)).sum::<f64>() / k;
    let mean_vec = |f: &dyn Fn(&Metrics) -> &Vec<f64>| {
        let mut acc = vec![0.0; f(first).len()];
        for (m, _) in episodes {
            for (a, v) in acc.iter_mut().zip(f(m)) {
                *a += v;
            }
        }
        acc.iter().map(|a| a / k).collect::<Vec<f64>>()
    };
    let top_rms = mean(&|m| m.top_rms_position_error_m);
    let std = if episodes.len() > 1 {
        (episodes
            .iter()
            .map(|(m, _)| (m.top_rms_position_error_m - top_rms).powi(2))
            .sum::<f64>()
            / (k - 1.0))
            .sqrt()
    } else {
        0.0
    };
    let mut times: Vec<f64> = episodes.iter().flat_map(|(_, t)| t.iter().copied()).collect();
    let total_steps = times.len().max(1) as f64;
    let mean_act = times.iter().sum::<f64>() / total_steps;
    times.sort_by(f64::total_cmp);
    Ok(Summary {
        task: first.task.clone(),
        policy: first.policy.clone(),
        episodes: episodes.len(),
        seed,
        noise: first.noise,
        steps: first.steps,
        top_rms_position_error_m: top_rms,
        top_max_position_error_m: mean(&|m| m.top_max_position_error_m),
        top_final_position_error_m: mean(&|m| m.top_final_position_error_m),
        top_rms_angle_error_rad: mean(&|m| m.top_rms_angle_error_rad),
        top_max_angle_error_rad: mean(&|m| m.top_max_angle_error_rad),
        top_final_angle_error_rad: mean(&|m| m.top_final_angle_error_rad),
        rms_position_error_m: mean_vec(&|m| &m.rms_position_error_m),
        max_position_error_m: mean_vec(&|m| &m.max_position_error_m),
        final_position_error_m: mean_vec(&|m| &m.final_position_error_m),
        rms_angle_error_rad: mean_vec(&|m| &m.rms_angle_error_rad),
        top_rms_position_error_std_m: std,
        mean_act_time_s: mean_act,
        p95_act_time_s: nearest_rank(&times, 0.95),
        max_act_time_s: times.last().copied().unwrap_or(0.0),
        mean_iterations: mean(&|m| m.mean_iterations),
        solver_failures: episodes.iter().map(|(m, _)| m.solver_failures).sum(),
        constraint_violations: episodes.iter().map(|(m, _)| m.constraint_violations).sum(),
    })
}

/// Nearest-rank percentile of sorted values (0 for none).
fn nearest_rank(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}
