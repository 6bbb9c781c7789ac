//! The parameters of an instance ([`Config`]: the FMU's parameter variables, turned into the
//! core's `SpineParams`) and the value rules shared by the setters, initialization and
//! deserialization. Their messages name the FMU variable and its value.

use ultraspine_core::{SpineError, SpineParams};

use crate::vars::{DEFAULT_MAX_STEPS, MIN_INTERNAL_STEP, ModelId, VariableId, integrator_code, integrator_from_code};

/// The parameters of an instance as the FMU exposes them.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// k, N/m.
    pub stiffness: f64,
    /// c, N s/m.
    pub damping: f64,
    /// g, m/s².
    pub gravity: f64,
    /// Node mass, kg.
    pub node_mass: f64,
    /// h, s.
    pub internal_step: f64,
    /// 0 physical, 1 legacy.
    pub variant: i32,
    /// 0 Euler, 1 RK4, 2 legacy staging.
    pub integrator: i32,
    /// Disturbance on.
    pub noise: bool,
    /// Disturbance seed (>= 0).
    pub noise_seed: i32,
    /// `max_internal_steps_per_communication_step` (>= 1).
    pub max_steps: i32,
    /// Initial state.
    pub initial_state: Vec<f64>,
}

impl Config {
    /// The start values of the variable table.
    pub fn start(model: ModelId) -> Config {
        let p = model.physical_params();
        Config {
            stiffness: p.stiffness,
            damping: p.damping,
            gravity: p.gravity,
            node_mass: p.node_mass,
            internal_step: p.internal_step,
            variant: crate::vars::variant_code(p.variant),
            integrator: integrator_code(p.integrator),
            noise: p.noise.enabled,
            noise_seed: p.noise.seed as i32,
            max_steps: DEFAULT_MAX_STEPS,
            initial_state: model.start_state(),
        }
    }

    /// The core parameters: the physical or legacy base of the model, with these values.
    /// Errors name the FMU variable and its value.
    pub fn params(&self, model: ModelId) -> Result<SpineParams, String> {
        let mut p = match self.variant {
            0 => model.physical_params(),
            1 => model.legacy_params(),
            v => return Err(format!("variant = {v}: must be 0 (physical) or 1 (legacy)")),
        };
        p.integrator = integrator_from_code(self.integrator).ok_or_else(|| {
            format!(
                "integrator = {}: must be 0 (Euler), 1 (RK4) or 2 (legacy staging)",
                self.integrator
            )
        })?;
        if self.noise_seed < 0 {
            return Err(format!("noise_seed = {}: must be >= 0", self.noise_seed));
        }
        if self.max_steps < 1 {
            return Err(format!(
                "max_internal_steps_per_communication_step = {}: must be >= 1",
                self.max_steps
            ));
        }
        // NaN is refused by the core's validate() below (as "not finite"), +inf too.
        if self.internal_step < MIN_INTERNAL_STEP {
            return Err(format!(
                "internal_step = {}: must be >= {MIN_INTERNAL_STEP:e} s (the documented floor: below it a \
                 second of simulated time needs more than 10^9 internal steps)",
                self.internal_step
            ));
        }
        p.stiffness = self.stiffness;
        p.damping = self.damping;
        p.gravity = self.gravity;
        p.node_mass = self.node_mass;
        p.internal_step = self.internal_step;
        p.noise.enabled = self.noise;
        p.noise.seed = self.noise_seed as u64;
        p.validate().map_err(|e| match e {
            SpineError::InvalidParameter { field, message } => format!("{field}: {message}"),
            e => e.to_string(),
        })?;
        Ok(p)
    }
}

/// Name an error of the core in terms of FMU variables (`prefix` is `initial_state` or
/// `state`, the vector the state came from).
pub(super) fn state_error(e: SpineError, prefix: &str, x: &[f64]) -> String {
    match e {
        SpineError::NonFiniteState { index, value } => format!("{prefix}[{}] = {value}: not finite", index + 1),
        SpineError::EulerSingularity { vertebra, angle } => {
            let i = 12 * (vertebra - 1) + 5;
            format!(
                "{prefix}[{i}] = {angle}: vertebra {vertebra}'s angle G is at the Euler-angle singularity \
                 (|G| must stay below pi/2 - margin)"
            )
        }
        SpineError::Dimension { expected, got, .. } => {
            format!("{prefix} has {got} entries, expected {expected} ({x:?})")
        }
        e => e.to_string(),
    }
}

pub(super) fn input_error(e: SpineError) -> String {
    match e {
        SpineError::NonFiniteRestLength { index, value } => {
            format!("rest_length[{}] = {value}: not finite", index + 1)
        }
        SpineError::NonPositiveRestLength { index, value } => format!(
            "rest_length[{}] = {value}: must be > 0 in the physical variant (variant = 0)",
            index + 1
        ),
        e => e.to_string(),
    }
}

/// The setter's rule for one rest length (`SetReal`/`SetFloat64` and deserialization share it):
/// finite always, and > 0 in the physical variant.
pub(super) fn check_rest_length(kind: VariableId, v: f64, variant: i32) -> Result<(), String> {
    if !v.is_finite() {
        Err(format!("{} = {v}: not finite", kind.name()))
    } else if variant == 0 && v <= 0.0 {
        Err(format!(
            "{} = {v}: must be > 0 in the physical variant (variant = 0)",
            kind.name()
        ))
    } else {
        Ok(())
    }
}

/// The rule of setupExperiment / enterInitializationMode for the start and stop time.
pub(super) fn check_experiment(start_time: f64, stop_time: Option<f64>) -> Result<(), String> {
    if !start_time.is_finite() {
        return Err(format!("startTime = {start_time}: not finite"));
    }
    if let Some(t) = stop_time
        && !(t.is_finite() && t >= start_time)
    {
        return Err(format!(
            "stopTime = {t}: must be finite and >= startTime = {start_time}"
        ));
    }
    Ok(())
}
