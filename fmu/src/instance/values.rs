//! Value-reference dispatch: get and set of the Real (Float64), Integer (Int32) and Boolean
//! variables, the lazily refreshed outputs, which variable may be set in which phase, and the
//! atomic commit of parameter and input changes.

use super::config::check_rest_length;
use super::{CallResult, Config, FmuError, Instance, Sim, input_error, mask};
use crate::vars::{Causality, ModelId, Variability, VariableId, variables};

impl Instance {
    fn refresh_outputs(&mut self) {
        if !self.outputs_valid {
            let m = self.sim.spine.model();
            let x = self.sim.spine.state();
            let (t, l) = self.outputs.split_at_mut(self.nc);
            m.tensions(x, &self.sim.u, t);
            m.cable_lengths(x, l);
            self.outputs_valid = true;
        }
    }

    /// Get Real (Float64) values.
    pub fn get_real(&mut self, function: &str, vrs: &[u32], values: &mut [f64]) -> CallResult<()> {
        self.check_phase(function, mask::GET)?;
        for (k, &vr) in vrs.iter().enumerate() {
            let kind = self.decode(function, vr)?;
            let c = &self.sim.cfg;
            values[k] = match kind {
                VariableId::Time => self.time(),
                VariableId::Stiffness => c.stiffness,
                VariableId::Damping => c.damping,
                VariableId::Gravity => c.gravity,
                VariableId::NodeMass => c.node_mass,
                VariableId::InternalStep => c.internal_step,
                VariableId::RestLength(j) => self.sim.u[j],
                VariableId::State(i) => self.sim.spine.state()[i],
                VariableId::InitialState(i) => c.initial_state[i],
                VariableId::Tension(j) => {
                    self.refresh_outputs();
                    self.outputs[j]
                }
                VariableId::CableLength(j) => {
                    self.refresh_outputs();
                    self.outputs[self.nc + j]
                }
                VariableId::Derivative(i) => {
                    if !self.xdot_valid {
                        let s = &self.sim.spine;
                        s.model().derivative(s.state(), &self.sim.u, &mut self.xdot);
                        self.xdot_valid = true;
                    }
                    self.xdot[i]
                }
                other => {
                    return Err(FmuError::InvalidArgument(format!(
                        "{function}: {} is not a Real variable",
                        other.name()
                    )));
                }
            };
            if !values[k].is_finite() {
                return Err(self.not_finite(function, kind, values[k]));
            }
        }
        Ok(())
    }

    /// A computed value that is not finite (an extreme state or input overflows the cable law):
    /// Discard, as the standard has it for a model that cannot be evaluated at this point (an
    /// importer's solver may retry with a smaller step or roll back with SetFMUState).
    pub(super) fn not_finite(&self, function: &str, kind: VariableId, v: f64) -> FmuError {
        FmuError::Discarded(format!(
            "{function}: {} = {v} is not finite at t = {} (the state or inputs are out of the model's range)",
            kind.name(),
            self.time()
        ))
    }

    /// Get Integer (Int32) values.
    pub fn get_integer(&mut self, function: &str, vrs: &[u32], values: &mut [i32]) -> CallResult<()> {
        self.check_phase(function, mask::GET)?;
        for (k, &vr) in vrs.iter().enumerate() {
            values[k] = match self.decode(function, vr)? {
                VariableId::Variant => self.sim.cfg.variant,
                VariableId::Integrator => self.sim.cfg.integrator,
                VariableId::NoiseSeed => self.sim.cfg.noise_seed,
                VariableId::MaxSteps => self.sim.cfg.max_steps,
                other => {
                    return Err(FmuError::InvalidArgument(format!(
                        "{function}: {} is not an Integer variable",
                        other.name()
                    )));
                }
            };
        }
        Ok(())
    }

    /// Get Boolean values.
    pub fn get_boolean(&mut self, function: &str, vrs: &[u32], values: &mut [bool]) -> CallResult<()> {
        self.check_phase(function, mask::GET)?;
        for (k, &vr) in vrs.iter().enumerate() {
            values[k] = match self.decode(function, vr)? {
                VariableId::Noise => self.sim.cfg.noise,
                other => {
                    return Err(FmuError::InvalidArgument(format!(
                        "{function}: {} is not a Boolean variable",
                        other.name()
                    )));
                }
            };
        }
        Ok(())
    }

    /// Whether `kind` may be set in the current phase (the error names the variable).
    fn check_settable(&self, function: &str, kind: VariableId) -> CallResult<()> {
        let table_row = variables_row(self.model, kind);
        let allowed = match (table_row.0, table_row.1) {
            (Causality::Input, _) => mask::INSTANTIATED | mask::INIT | mask::RUNNING,
            (Causality::Parameter, Variability::Tunable) => mask::INSTANTIATED | mask::INIT | mask::STEP | mask::EVENT,
            (Causality::Parameter, _) => mask::INSTANTIATED | mask::INIT,
            _ => 0,
        };
        if allowed == 0 {
            return Err(FmuError::InvalidArgument(format!(
                "{function}: {} cannot be set (causality {:?})",
                kind.name(),
                table_row.0
            )));
        }
        if self.phase as u32 & allowed == 0 {
            return Err(FmuError::IllegalCall(format!(
                "{function}: {} cannot be set in phase {:?}",
                kind.name(),
                self.phase
            )));
        }
        Ok(())
    }

    /// Apply a set of parameter/input changes atomically: on error nothing changes.
    fn commit(&mut self, function: &str, cfg: Config, u: Vec<f64>, params_changed: bool) -> CallResult<()> {
        let running = self.phase as u32 & mask::RUNNING != 0;
        // Build everything first, then commit: a failing call changes nothing.
        let new_sim = if params_changed {
            let result = if running {
                self.sim.retuned(self.model, cfg)
            } else {
                Sim::fresh(self.model, cfg, self.sim.u.clone(), self.sim.start_time).map(|mut s| {
                    s.stop_time = self.sim.stop_time;
                    s
                })
            };
            match result {
                Ok(s) => Some(s),
                Err(e) => return Err(FmuError::InvalidArgument(format!("{function}: {e}"))),
            }
        } else {
            None
        };
        if running {
            let model = new_sim.as_ref().unwrap_or(&self.sim).spine.model();
            if let Err(e) = model.check_input(&u) {
                return Err(FmuError::InvalidArgument(format!("{function}: {}", input_error(e))));
            }
        }
        if let Some(s) = new_sim {
            self.sim = s;
        }
        self.sim.u = u;
        self.invalidate();
        Ok(())
    }

    /// Set Real (Float64) values.
    pub fn set_real(&mut self, function: &str, vrs: &[u32], values: &[f64]) -> CallResult<()> {
        // Fast path: inputs only (the per-step call), validated first, then written.
        let mut inputs_only = true;
        for (&vr, &v) in vrs.iter().zip(values) {
            let kind = self.decode(function, vr)?;
            if let VariableId::RestLength(_) = kind {
                self.check_settable(function, kind)?;
                check_rest_length(kind, v, self.sim.cfg.variant)
                    .map_err(|e| FmuError::InvalidArgument(format!("{function}: {e}")))?;
            } else {
                inputs_only = false;
                break;
            }
        }
        if inputs_only {
            for (&vr, &v) in vrs.iter().zip(values) {
                if let Some(VariableId::RestLength(j)) = VariableId::from_vr(self.model, vr, self.ns, self.nc) {
                    self.sim.u[j] = v;
                }
            }
            self.invalidate();
            return Ok(());
        }
        let mut cfg = self.sim.cfg.clone();
        let mut u = self.sim.u.clone();
        let mut params_changed = false;
        for (&vr, &v) in vrs.iter().zip(values) {
            let kind = self.decode(function, vr)?;
            self.check_settable(function, kind)?;
            if !v.is_finite() {
                return Err(FmuError::InvalidArgument(format!(
                    "{function}: {} = {v}: not finite",
                    kind.name()
                )));
            }
            match kind {
                VariableId::RestLength(j) => {
                    check_rest_length(kind, v, cfg.variant)
                        .map_err(|e| FmuError::InvalidArgument(format!("{function}: {e}")))?;
                    u[j] = v;
                }
                _ => {
                    params_changed = true;
                    match kind {
                        VariableId::Stiffness => cfg.stiffness = v,
                        VariableId::Damping => cfg.damping = v,
                        VariableId::Gravity => cfg.gravity = v,
                        VariableId::NodeMass => cfg.node_mass = v,
                        VariableId::InternalStep => cfg.internal_step = v,
                        VariableId::InitialState(i) => cfg.initial_state[i] = v,
                        other => {
                            return Err(FmuError::InvalidArgument(format!(
                                "{function}: {} is not a Real variable",
                                other.name()
                            )));
                        }
                    }
                }
            }
        }
        self.commit(function, cfg, u, params_changed)
    }

    /// Set Integer (Int32) values.
    pub fn set_integer(&mut self, function: &str, vrs: &[u32], values: &[i32]) -> CallResult<()> {
        let mut cfg = self.sim.cfg.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            let kind = self.decode(function, vr)?;
            self.check_settable(function, kind)?;
            match kind {
                VariableId::Variant => cfg.variant = v,
                VariableId::Integrator => cfg.integrator = v,
                VariableId::NoiseSeed => cfg.noise_seed = v,
                VariableId::MaxSteps => cfg.max_steps = v,
                other => {
                    return Err(FmuError::InvalidArgument(format!(
                        "{function}: {} is not an Integer variable",
                        other.name()
                    )));
                }
            }
        }
        let u = self.sim.u.clone();
        self.commit(function, cfg, u, !vrs.is_empty())
    }

    /// Set Boolean values.
    pub fn set_boolean(&mut self, function: &str, vrs: &[u32], values: &[bool]) -> CallResult<()> {
        let mut cfg = self.sim.cfg.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            let kind = self.decode(function, vr)?;
            self.check_settable(function, kind)?;
            match kind {
                VariableId::Noise => cfg.noise = v,
                other => {
                    return Err(FmuError::InvalidArgument(format!(
                        "{function}: {} is not a Boolean variable",
                        other.name()
                    )));
                }
            }
        }
        let u = self.sim.u.clone();
        self.commit(function, cfg, u, !vrs.is_empty())
    }

    /// Reject a get/set of a type the model has no variables of (any vr is unknown).
    pub fn no_such_type(&self, function: &str, allowed: u32, vrs: &[u32], type_name: &str) -> CallResult<()> {
        self.check_phase(function, allowed)?;
        match vrs.first() {
            None => Ok(()),
            Some(&vr) => match VariableId::from_vr(self.model, vr, self.ns, self.nc) {
                Some(k) => Err(FmuError::InvalidArgument(format!(
                    "{function}: {} is not a {type_name} variable",
                    k.name()
                ))),
                None => Err(FmuError::InvalidArgument(format!(
                    "{function}: unknown value reference {vr}"
                ))),
            },
        }
    }
}

/// (causality, variability) of a kind, from the table's rules.
fn variables_row(model: ModelId, kind: VariableId) -> (Causality, Variability) {
    let _ = model;
    match kind {
        VariableId::Time => (Causality::Independent, Variability::Continuous),
        VariableId::Stiffness | VariableId::Damping => (Causality::Parameter, Variability::Tunable),
        VariableId::Gravity
        | VariableId::NodeMass
        | VariableId::InternalStep
        | VariableId::Variant
        | VariableId::Integrator
        | VariableId::NoiseSeed
        | VariableId::Noise
        | VariableId::MaxSteps
        | VariableId::InitialState(_) => (Causality::Parameter, Variability::Fixed),
        VariableId::RestLength(_) => (Causality::Input, Variability::Continuous),
        VariableId::State(_) | VariableId::Tension(_) | VariableId::CableLength(_) => {
            (Causality::Output, Variability::Continuous)
        }
        VariableId::Derivative(_) => (Causality::Local, Variability::Continuous),
    }
}

/// Check that the fast rule above agrees with the table (used by tests).
pub fn settable_rules_match_table(model: ModelId) -> bool {
    variables(model)
        .iter()
        .all(|v| variables_row(model, v.kind) == (v.causality, v.variability))
}
