//! The simulator: a model plus its state, step counter and disturbance source.

use crate::error::SpineError;
use crate::model::SpineModel;
use crate::noise::Disturbance;
use crate::params::SpineParams;

/// A spine being simulated. Time is `t0 + steps · h` (never accumulated), and every failing
/// call leaves the state, time and disturbance stream as they were.
#[derive(Clone, Debug)]
pub struct Spine {
    model: SpineModel,
    state: Vec<f64>,
    t0: f64,
    steps: u64,
    disturbance: Option<Disturbance>,
}

impl Spine {
    /// A spine at the rest pose, at rest, at t = 0.
    pub fn new(params: SpineParams) -> Result<Self, SpineError> {
        let model = SpineModel::new(params)?;
        let state = model.rest_state();
        let disturbance = model
            .params()
            .noise
            .enabled
            .then(|| Disturbance::new(model.params().noise));
        Ok(Self {
            model,
            state,
            t0: 0.0,
            steps: 0,
            disturbance,
        })
    }

    /// A spine starting from `state`.
    pub fn with_state(params: SpineParams, state: &[f64]) -> Result<Self, SpineError> {
        let mut s = Self::new(params)?;
        s.set_state(state)?;
        Ok(s)
    }

    /// The model.
    pub fn model(&self) -> &SpineModel {
        &self.model
    }
    /// The parameters.
    pub fn params(&self) -> &SpineParams {
        self.model.params()
    }
    /// The state vector (product.md §1 layout).
    pub fn state(&self) -> &[f64] {
        &self.state
    }
    /// Replace the state (checked: length, finite, away from the Euler singularity).
    pub fn set_state(&mut self, state: &[f64]) -> Result<(), SpineError> {
        self.model.check_state(state)?;
        self.state.copy_from_slice(state);
        Ok(())
    }
    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.t0 + self.steps as f64 * self.model.params().internal_step
    }
    /// Internal steps taken since the time origin.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Set the clock: time origin and step count.
    pub fn set_clock(&mut self, t0: f64, steps: u64) {
        self.t0 = t0;
        self.steps = steps;
    }
    /// The disturbance source, if noise is enabled.
    pub fn disturbance(&self) -> Option<&Disturbance> {
        self.disturbance.as_ref()
    }
    /// Mutable disturbance source (to reseed, or to restore a snapshot's stream position).
    pub fn disturbance_mut(&mut self) -> Option<&mut Disturbance> {
        self.disturbance.as_mut()
    }

    /// Advance `n_steps` internal steps with rest lengths `u` held. The disturbance (if on) is
    /// added each time the step count reaches a multiple of `control_substeps`, so it depends
    /// on time only, not on how the caller splits its calls.
    pub fn advance(&mut self, u: &[f64], n_steps: u64) -> Result<(), SpineError> {
        self.model.check_input(u)?;
        let substeps = u64::from(self.model.params().control_substeps);
        let mut x = self.state.clone();
        let mut noise = self.disturbance.clone();
        let mut done = 0;
        while done < n_steps {
            // Integrate in one call up to the next disturbance instant (or the end).
            let to_boundary = substeps - (self.steps + done) % substeps;
            let chunk = to_boundary.min(n_steps - done);
            self.model.integrate(&mut x, u, chunk as usize);
            done += chunk;
            if let Some(d) = noise.as_mut()
                && (self.steps + done).is_multiple_of(substeps)
            {
                d.apply(&mut x, self.model.dof());
            }
            if let Err(cause) = self.model.state_fault(&x) {
                return Err(SpineError::Diverged {
                    time: self.time(),
                    reason: cause.to_string(),
                    cause,
                });
            }
        }
        self.state = x;
        self.disturbance = noise;
        self.steps += n_steps;
        Ok(())
    }

    /// One internal step.
    pub fn step(&mut self, u: &[f64]) -> Result<(), SpineError> {
        self.advance(u, 1)
    }

    /// One control period (`control_substeps` internal steps).
    pub fn control_step(&mut self, u: &[f64]) -> Result<(), SpineError> {
        self.advance(u, u64::from(self.model.params().control_substeps))
    }

    /// Tensions at the current state under rest lengths `u` (see [`SpineModel::tensions`]).
    pub fn tensions(&self, u: &[f64]) -> Result<Vec<f64>, SpineError> {
        self.model.check_input(u)?;
        let mut t = vec![0.0; self.model.n_cables()];
        self.model.tensions(&self.state, u, &mut t);
        Ok(t)
    }

    /// Cable lengths at the current state, m.
    pub fn cable_lengths(&self) -> Vec<f64> {
        let mut l = vec![0.0; self.model.n_cables()];
        self.model.cable_lengths(&self.state, &mut l);
        l
    }

    /// Cable length rates at the current state, m/s.
    pub fn cable_length_rates(&self) -> Vec<f64> {
        let mut l = vec![0.0; self.model.n_cables()];
        self.model.cable_length_rates(&self.state, &mut l);
        l
    }

    /// World node positions, fixed vertebra first.
    pub fn node_positions(&self) -> Vec<Vec<[f64; 3]>> {
        self.model.node_positions(&self.state)
    }

    /// The state derivative at the current state under `u`.
    pub fn derivative(&self, u: &[f64]) -> Result<Vec<f64>, SpineError> {
        self.model.check_input(u)?;
        let mut xd = vec![0.0; self.model.n_states()];
        self.model.derivative(&self.state, u, &mut xd);
        Ok(xd)
    }
}
