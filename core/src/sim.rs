//! The simulator: a model plus its state, step counter and disturbance source.

use arrayvec::ArrayVec;

use crate::error::{DivergenceCause, SpineError};
use crate::lanes::{LANES, LaneBlock, LanePath};
use crate::model::{MAX_STATES, SpineModel};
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
                return Err(self.diverged(cause));
            }
        }
        self.state = x;
        self.disturbance = noise;
        self.steps += n_steps;
        Ok(())
    }

    /// The error of a step from the current time that diverged.
    fn diverged(&self, cause: DivergenceCause) -> SpineError {
        SpineError::Diverged {
            time: self.time(),
            reason: cause.to_string(),
            cause,
        }
    }

    /// [`Self::advance`] of every spine with its input, each result and each spine's state,
    /// clock and disturbance stream exactly, bit for bit, as that call would leave them (a
    /// refused input or a diverging step changes nothing of that spine). The spines with a
    /// valid input that share the parameters and clock phase (steps modulo
    /// `control_substeps`) of the first such spine are integrated four at a time in SIMD lanes
    /// ([`SpineModel::integrate_lanes`]); the others, and a last single one, step alone.
    ///
    /// # Panics
    /// If `inputs` is not one per spine.
    pub fn advance_all(spines: &mut [&mut Spine], inputs: &[&[f64]], n_steps: u64) -> Vec<Result<(), SpineError>> {
        assert_eq!(spines.len(), inputs.len(), "one input per spine");
        let mut results: Vec<_> = spines.iter().zip(inputs).map(|(s, u)| s.model.check_input(u)).collect();
        let lead = (0..spines.len()).find(|&i| results[i].is_ok() && spines[i].model.uses_kernel());
        let mut lanes: Vec<usize> = Vec::with_capacity(spines.len());
        if let Some(lead) = lead {
            let substeps = u64::from(spines[lead].params().control_substeps);
            let phase = spines[lead].steps % substeps;
            for i in lead..spines.len() {
                let fits = results[i].is_ok()
                    && spines[i].steps % substeps == phase
                    && (i == lead || spines[i].params() == spines[lead].params());
                if fits {
                    lanes.push(i);
                }
            }
        }
        let mut in_lanes = lanes.iter().peekable();
        for i in 0..spines.len() {
            if in_lanes.next_if_eq(&&i).is_none() && results[i].is_ok() {
                results[i] = spines[i].advance(inputs[i], n_steps);
            }
        }
        for group in lanes.chunks(LANES) {
            if let [i] = *group {
                results[i] = spines[i].advance(inputs[i], n_steps);
            } else {
                Self::advance_lanes(spines, inputs, group, n_steps, &mut results);
            }
        }
        results
    }

    /// [`Self::advance`] of the 2 to 4 spines `group` (one model, one clock phase, valid
    /// inputs) in lanes: the same chunks, disturbances and divergence checks per lane.
    fn advance_lanes(
        spines: &mut [&mut Spine],
        inputs: &[&[f64]],
        group: &[usize],
        n_steps: u64,
        results: &mut [Result<(), SpineError>],
    ) {
        let lead = &spines[group[0]];
        let (ns, nc, dof) = (lead.model.n_states(), lead.model.n_cables(), lead.model.dof());
        let substeps = u64::from(lead.params().control_substeps);
        let start = lead.steps;
        let mut block = LaneBlock::gather(group.len(), ns, nc, |l| &spines[group[l]].state, |l| inputs[group[l]]);
        let mut noise: ArrayVec<Option<Disturbance>, LANES> =
            group.iter().map(|&i| spines[i].disturbance.clone()).collect();
        let mut fault: [Option<DivergenceCause>; LANES] = Default::default();
        let mut x = [0.0; MAX_STATES];
        let x = &mut x[..ns];
        let mut done = 0;
        while done < n_steps && fault[..group.len()].iter().any(Option::is_none) {
            let to_boundary = substeps - (start + done) % substeps;
            let chunk = to_boundary.min(n_steps - done);
            let kernel = spines[group[0]].model.kernel().expect("lanes are for kernel models");
            kernel.integrate_x4(&mut block.x, &block.u, chunk as usize, LanePath::Dispatched);
            done += chunk;
            let disturbed = (start + done).is_multiple_of(substeps);
            for (lane, &i) in group.iter().enumerate() {
                if fault[lane].is_some() {
                    continue;
                }
                block.state(lane, x);
                if let Some(d) = noise[lane].as_mut()
                    && disturbed
                {
                    d.apply(x, dof);
                    block.set_state(lane, x);
                }
                fault[lane] = spines[i].model.state_fault(x).err();
            }
        }
        for ((lane, &i), noise) in group.iter().enumerate().zip(noise) {
            let s = &mut *spines[i];
            results[i] = match fault[lane].take() {
                Some(cause) => Err(s.diverged(cause)),
                None => {
                    block.state(lane, &mut s.state);
                    s.disturbance = noise;
                    s.steps += n_steps;
                    Ok(())
                }
            };
        }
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
