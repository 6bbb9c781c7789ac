//! The policy interface: reset with a seed, act on an observation.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use ultraspine_core::Task;

use crate::error::ControlError;

/// What a policy sees at control step `step`: the plant state and the task (reference,
/// reference inputs, control period, parameters).
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Plant state, product.md §1 layout.
    pub state: &'a [f64],
    /// Control step index, 0 at the start of the episode (the state is meant to track
    /// `task.reference().state(step)`; the action is applied from `step` to `step + 1`).
    pub step: usize,
    /// The task being run.
    pub task: &'a Task,
}

impl Observation<'_> {
    /// Check the state's length against the task and that every entry is finite.
    pub fn validate(&self) -> Result<(), ControlError> {
        let expected = self.task.params().n_states();
        if self.state.len() != expected {
            return Err(ControlError::Dimension {
                what: "state",
                expected,
                got: self.state.len(),
            });
        }
        if let Some((index, &value)) = self.state.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ControlError::NonFinite {
                what: "state",
                index,
                value,
            });
        }
        Ok(())
    }
}

/// Outcome of the optimisation behind an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStatus {
    /// No optimisation (baselines).
    NotApplicable,
    /// Solved to the requested tolerances.
    Solved,
    /// Solved to the reduced tolerances.
    AlmostSolved,
    /// Certified (or almost) primal or dual infeasible.
    Infeasible,
    /// Iteration limit reached.
    MaxIterations,
    /// Time limit reached.
    MaxTime,
    /// Numerical error, insufficient progress or anything else.
    NumericalTrouble,
}

impl SolveStatus {
    /// Whether the solution is used as it is.
    pub fn is_usable(self) -> bool {
        matches!(self, Self::NotApplicable | Self::Solved | Self::AlmostSolved)
    }

    pub(crate) fn from_clarabel(s: clarabel::solver::SolverStatus) -> Self {
        use clarabel::solver::SolverStatus as S;
        match s {
            S::Solved => Self::Solved,
            S::AlmostSolved => Self::AlmostSolved,
            S::PrimalInfeasible | S::DualInfeasible | S::AlmostPrimalInfeasible | S::AlmostDualInfeasible => {
                Self::Infeasible
            }
            S::MaxIterations => Self::MaxIterations,
            S::MaxTime => Self::MaxTime,
            _ => Self::NumericalTrouble,
        }
    }
}

/// Diagnostics of one action.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// The optimiser's status.
    pub status: SolveStatus,
    /// Interior-point iterations (0 for baselines).
    pub iterations: u32,
    /// Time spent in the QP solver's iterations and its polish (if any), s (0 for baselines).
    /// Excludes the solver's one-off setup (clarabel's own `solve_time` includes it), see
    /// `setup_time_s`.
    pub solve_time_s: f64,
    /// Time spent building or updating the QP data in this call (assembly, clarabel's setup
    /// or in-place update), s (0 for baselines). Absent in older records: 0.
    #[serde(default)]
    pub setup_time_s: f64,
    /// Whole `act` call (linearisation, QP update, solve, fallback), s.
    pub act_time_s: f64,
    /// Whether the action is a fallback (shifted previous plan or held input) because the
    /// status was not usable.
    pub fallback: bool,
    /// Largest soft-constraint slack of the accepted plan (0 if none or no QP), in the
    /// constraint's units (m or rad).
    pub max_slack: f64,
    /// Whether the accepted plan is the active-set polish of the interior point's solution
    /// (the QP's optimum to round-off; the smoothing MPC, see `SmoothingMpcConfig::polish`).
    /// False when the policy does not polish, or when the polish was refused and the
    /// interior point's solution was applied. Absent in older records: false.
    #[serde(default)]
    pub polished: bool,
}

impl Diagnostics {
    /// Diagnostics of a policy that does not optimise.
    pub fn trivial(act_time_s: f64) -> Self {
        Self {
            status: SolveStatus::NotApplicable,
            iterations: 0,
            solve_time_s: 0.0,
            setup_time_s: 0.0,
            act_time_s,
            fallback: false,
            max_slack: 0.0,
            polished: false,
        }
    }
}

/// A policy's output: rest lengths (m, one per cable) and diagnostics.
#[derive(Clone, Debug, PartialEq)]
pub struct Action {
    /// Rest lengths to apply over the next control period, m.
    pub rest_lengths: Vec<f64>,
    /// How they were obtained.
    pub diagnostics: Diagnostics,
}

/// A controller usable by any caller (closed-loop runner, Gymnasium env, FMU examples, bench).
///
/// `act` is called once per control step with `obs.step` = 0, 1, 2, ... after `reset`;
/// policies with memory (the MPCs remember the last input and plan) rely on that order.
pub trait Policy: Send {
    /// The policy's name (`smoothing-mpc`, `reference-mpc`, `feedforward`, `zero-change`, ...).
    fn name(&self) -> &str;
    /// Start a new episode; `seed` drives any randomness of the policy (the built-in ones
    /// are deterministic and ignore it).
    fn reset(&mut self, seed: u64);
    /// The rest lengths for the next control period.
    fn act(&mut self, obs: &Observation<'_>) -> Result<Action, ControlError>;
}

/// Check that `task` has the model shape a policy was built for.
pub(crate) fn check_task_shape(task: &Task, n_states: usize, n_cables: usize) -> Result<(), ControlError> {
    if task.params().n_states() != n_states || task.params().n_cables() != n_cables {
        return Err(ControlError::TaskMismatch(format!(
            "policy built for {n_states} states / {n_cables} cables, task `{}` has {} / {}",
            task.name().as_str(),
            task.params().n_states(),
            task.params().n_cables()
        )));
    }
    Ok(())
}

/// Seconds since `t0`.
pub(crate) fn elapsed(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64()
}
