//! Baselines: the inverse-statics reference input applied open loop (`feedforward`) and the
//! initial rest lengths held (`zero-change`).

use std::time::Instant;

use ultraspine_core::Task;

use crate::error::ControlError;
use crate::policy::{Action, Diagnostics, Observation, Policy, check_task_shape, elapsed};

/// `feedforward`: `task.reference_input(step)`, whatever the state.
#[derive(Clone, Debug)]
pub struct Feedforward {
    n_states: usize,
    n_cables: usize,
}

impl Feedforward {
    /// For tasks shaped like `task`.
    pub fn new(task: &Task) -> Self {
        Self {
            n_states: task.params().n_states(),
            n_cables: task.params().n_cables(),
        }
    }
}

impl Policy for Feedforward {
    fn name(&self) -> &str {
        "feedforward"
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, obs: &Observation<'_>) -> Result<Action, ControlError> {
        let t0 = Instant::now();
        check_task_shape(obs.task, self.n_states, self.n_cables)?;
        obs.validate()?;
        let rest_lengths = obs.task.reference_input(obs.step).to_vec();
        Ok(Action {
            rest_lengths,
            diagnostics: Diagnostics::trivial(elapsed(t0)),
        })
    }
}

/// `zero-change`: hold `task.initial_rest_lengths()`.
#[derive(Clone, Debug)]
pub struct ZeroChange {
    n_states: usize,
    n_cables: usize,
}

impl ZeroChange {
    /// For tasks shaped like `task`.
    pub fn new(task: &Task) -> Self {
        Self {
            n_states: task.params().n_states(),
            n_cables: task.params().n_cables(),
        }
    }
}

impl Policy for ZeroChange {
    fn name(&self) -> &str {
        "zero-change"
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, obs: &Observation<'_>) -> Result<Action, ControlError> {
        let t0 = Instant::now();
        check_task_shape(obs.task, self.n_states, self.n_cables)?;
        obs.validate()?;
        Ok(Action {
            rest_lengths: obs.task.initial_rest_lengths().to_vec(),
            diagnostics: Diagnostics::trivial(elapsed(t0)),
        })
    }
}
