//! The co-simulation communication step: whole internal steps up to the grid point nearest
//! the requested end (time is `t0 + n h`, never accumulated), the step limits (stop time,
//! steps per communication step, total steps), the once-per-run rounding warning, and
//! `doStep` with Discard on a failed integration.

use ultraspine_core::SpineError;

use super::{CallResult, FmuError, Instance, Status, input_error, mask};
use crate::vars::MAX_TOTAL_STEPS;

impl Instance {
    /// The number of internal steps a communication step from `t` of length `dt` takes: up to
    /// the internal-step grid point nearest `t + dt` (time is `t0 + n h`, never accumulated).
    /// Refused (Error, nothing done): a bad `dt`, a `t` more than h/2 off the FMU's time, an end
    /// past a defined stop time, more internal steps than
    /// `max_internal_steps_per_communication_step`. A step that is not a whole number of
    /// internal steps is rounded to the grid and reported once per run with a Warning message
    /// (the call still returns OK: the result is exact on the grid, see `fmu/README.md`).
    pub fn steps_for(&mut self, function: &str, t: f64, dt: f64) -> CallResult<u64> {
        let h = self.sim.cfg.internal_step;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(FmuError::InvalidArgument(format!(
                "{function}: communicationStepSize = {dt}: must be finite and > 0"
            )));
        }
        let now = self.time();
        if !t.is_finite() || (t - now).abs() > 0.5 * h * (1.0 + 1e-9) + 1e-12 * now.abs().max(1.0) {
            return Err(FmuError::InvalidArgument(format!(
                "{function}: currentCommunicationPoint = {t} does not match the FMU time {now} (internal step h = {h} s)"
            )));
        }
        let end = t + dt;
        if let Some(stop) = self.sim.stop_time
            // The tolerance absorbs a master's accumulated rounding of t, not a real overshoot.
            && end - stop > 1e-9 * h + 1e-12 * stop.abs().max(1.0)
        {
            return Err(FmuError::InvalidArgument(format!(
                "{function}: currentCommunicationPoint + communicationStepSize = {end} is past the stop time \
                 {stop} (stopTimeDefined at initialization)"
            )));
        }
        let exact = (end - self.sim.start_time) / h;
        let target = exact.round();
        if !(target.is_finite() && target <= MAX_TOTAL_STEPS as f64) {
            return Err(FmuError::InvalidArgument(format!(
                "{function}: communicationStepSize = {dt}: the end time {end} is beyond {MAX_TOTAL_STEPS} internal \
                 steps of h = {h} s from the start (step counts must stay exact)"
            )));
        }
        let n = (target as u64).saturating_sub(self.sim.spine.steps());
        let max = self.sim.cfg.max_steps;
        if n > max as u64 {
            return Err(FmuError::InvalidArgument(format!(
                "{function}: communicationStepSize = {dt} needs {n} internal steps of h = {h} s, more than \
                 max_internal_steps_per_communication_step = {max} (split the step or raise the parameter)"
            )));
        }
        // 1e-6 of an internal step: far above a master's floating-point error in t + dt, far
        // below any intended fraction.
        if (exact - target).abs() > 1e-6 && !self.rounding_reported {
            self.rounding_reported = true;
            let grid = self.sim.start_time + target * h;
            self.log(
                Status::Warning,
                "logStatusWarning",
                &format!(
                    "{function}: the step to t = {end} is not a whole number of internal steps (h = {h} s): it \
                     ends at the nearest grid point t = {grid}; further rounded steps of this run are not reported"
                ),
            );
        }
        Ok(n)
    }

    /// One communication step. A failing integration returns Discard with the state unchanged.
    pub fn do_step(&mut self, function: &str, t: f64, dt: f64) -> CallResult<()> {
        self.check_phase(function, mask::STEP)?;
        let n = self.steps_for(function, t, dt)?;
        self.invalidate();
        match self.sim.spine.advance(&self.sim.u, n) {
            Ok(()) => {
                self.last_step_discarded = false;
                Ok(())
            }
            Err(e) => {
                self.last_step_discarded = true;
                let msg = match e {
                    SpineError::Diverged { .. } => e.to_string(),
                    e => input_error(e),
                };
                Err(FmuError::Discarded(format!("{function}: {msg}")))
            }
        }
    }
}
