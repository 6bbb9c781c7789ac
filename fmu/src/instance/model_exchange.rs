//! The Model Exchange calls: event and continuous-time mode, time, the continuous states
//! (`state[i]`, checked), their derivatives (the core's `derivative`), nominals, and the
//! (empty) event indicators. A Model Exchange call on a Co-Simulation instance is refused.

use super::{CallResult, FmuError, Instance, Phase, mask, state_error};
use crate::vars::VariableId;

impl Instance {
    /// Whether this is a Model Exchange instance.
    pub fn is_model_exchange(&self) -> bool {
        self.model_exchange
    }

    fn check_me(&self, function: &str, allowed: u32) -> CallResult<()> {
        if !self.model_exchange {
            return Err(FmuError::IllegalCall(format!(
                "{function}: a Model Exchange function, but this is a Co-Simulation instance"
            )));
        }
        self.check_phase(function, allowed)
    }

    fn check_len(&self, function: &str, what: &str, n: usize, expected: usize) -> CallResult<()> {
        if n == expected {
            Ok(())
        } else {
            Err(FmuError::InvalidArgument(format!(
                "{function}: {what} = {n}, expected {expected}"
            )))
        }
    }

    /// ME: enter event mode.
    pub fn enter_event_mode(&mut self, function: &str) -> CallResult<()> {
        self.check_me(function, mask::EVENT | mask::CONT)?;
        self.phase = Phase::Event;
        Ok(())
    }

    /// ME: the discrete-state update of event mode (there are no discrete states or events).
    pub fn update_discrete_states(&mut self, function: &str) -> CallResult<()> {
        self.check_me(function, mask::EVENT)
    }

    /// ME: enter continuous-time mode.
    pub fn enter_continuous_time_mode(&mut self, function: &str) -> CallResult<()> {
        self.check_me(function, mask::EVENT)?;
        self.phase = Phase::ContinuousTime;
        Ok(())
    }

    /// ME: an integrator step was completed (nothing to do: no step events).
    pub fn completed_integrator_step(&mut self, function: &str) -> CallResult<()> {
        self.check_me(function, mask::CONT)
    }

    /// ME: set the time.
    pub fn set_time(&mut self, function: &str, t: f64) -> CallResult<()> {
        self.check_me(function, mask::EVENT | mask::CONT)?;
        if !t.is_finite() {
            return Err(FmuError::InvalidArgument(format!("{function}: time = {t}: not finite")));
        }
        self.sim.start_time = t;
        self.sim.spine.set_clock(t, 0);
        Ok(())
    }

    /// ME: set the continuous states (the whole `state` vector, checked).
    pub fn set_continuous_states(&mut self, function: &str, x: &[f64]) -> CallResult<()> {
        self.check_me(function, mask::EVENT | mask::CONT)?;
        self.check_len(function, "nContinuousStates", x.len(), self.ns)?;
        if let Err(e) = self.sim.spine.set_state(x) {
            return Err(FmuError::InvalidArgument(format!(
                "{function}: {}",
                state_error(e, "state", x)
            )));
        }
        self.invalidate();
        Ok(())
    }

    /// ME: the continuous states.
    pub fn get_continuous_states(&mut self, function: &str, out: &mut [f64]) -> CallResult<()> {
        self.check_me(function, mask::GET)?;
        self.check_len(function, "nContinuousStates", out.len(), self.ns)?;
        out.copy_from_slice(self.sim.spine.state());
        Ok(())
    }

    /// ME: the state derivatives.
    pub fn get_derivatives(&mut self, function: &str, out: &mut [f64]) -> CallResult<()> {
        self.check_me(function, mask::GET)?;
        self.check_len(function, "nContinuousStates", out.len(), self.ns)?;
        let s = &self.sim.spine;
        s.model().derivative(s.state(), &self.sim.u, out);
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return Err(self.not_finite(function, VariableId::Derivative(i), out[i]));
        }
        Ok(())
    }

    /// ME: nominal values of the states (1).
    pub fn get_nominals(&mut self, function: &str, out: &mut [f64]) -> CallResult<()> {
        self.check_me(function, mask::GET | mask::INSTANTIATED)?;
        self.check_len(function, "nContinuousStates", out.len(), self.ns)?;
        out.fill(1.0);
        Ok(())
    }

    /// ME: event indicators (there are none).
    pub fn get_event_indicators(&mut self, function: &str, n: usize) -> CallResult<()> {
        self.check_me(function, mask::GET)?;
        self.check_len(function, "nEventIndicators", n, 0)
    }

    /// ME: the number of continuous states.
    pub fn number_of_states(&self, function: &str) -> CallResult<usize> {
        self.check_me(function, mask::ANY)?;
        Ok(self.ns)
    }
}
