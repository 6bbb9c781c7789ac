//! # ultraspine-controllers
//!
//! Policies for the ULTRA Spine and the closed loop that runs them.
//!
//! * [`Policy`]: `reset(seed)` and `act(&Observation) -> Action` (rest lengths plus
//!   [`Diagnostics`]: solve status, iterations, times, fallback). Misuse (wrong dimension,
//!   non-finite state, a task of another shape) is a typed [`ControlError`]; a QP that is not
//!   solved is *not* an error: the MPC falls back to its previous plan shifted by one step, or
//!   holds the last input, and says so in the diagnostics.
//! * [`SmoothingMpc`] (`smoothing-mpc`, seed §II.B) and [`ReferenceMpc`] (`reference-mpc`,
//!   seed §II.C): sparse QPs on clarabel, built once and updated in place every step,
//!   linearised with the core's exact discrete Jacobian over one control period at
//!   (x_t, u_{t−1}). Their module docs give the formulations. The reference MPC also takes
//!   its prediction model from outside ([`ReferenceMpc::act_with_model`] with an
//!   [`AffineModel`], e.g. from an FMU's directional derivatives), through the same QP code.
//! * Baselines [`Feedforward`] (the inverse-statics reference input, open loop) and
//!   [`ZeroChange`] (hold the initial rest lengths).
//! * [`run_episode`]: the closed-loop runner and the one place [`Metrics`] are computed.
//! * [`policy_by_name`]: the built-in policies by their product names, with a configuration:
//!   `smoothing-mpc@acc2017` (a preset) or `smoothing-mpc@my_mpc.toml` (a file).
//! * Configurations ([`ControllerConfig`], module `config`): [`SmoothingMpcConfig`] and
//!   [`ReferenceMpcConfig`] load from and save to TOML and JSON (unknown keys refused, every
//!   value validated, errors naming the file, the key and the value; f64s round-trip exactly).
//!   A file is the struct's fields, `[solver]` a table, and optionally `preset = "..."` whose
//!   values it overrides (example: `controllers/examples/acc2017.toml`):
//!
//!   ```toml
//!   preset = "acc2017"
//!   horizon = 8
//!   [solver]
//!   time_limit_s = 2.0
//!   ```
//!
//!   Presets ([`PRESETS`]): `paper` (the defaults), `acc2017` ([`acc2017`], the smoothing MPC of
//!   the published ACC 2017 runs as coded: an LP, for `bend3d-legacy`) and `tcst2018`
//!   ([`tcst2018`], the reference MPC of the published 2018 2D run as coded, for
//!   `bend2d-legacy`; it reproduces that closed loop to 2e-9 m in the inputs).
//! * [`published_figures`]: the one table of the original runs' published figures.
//!
//! Units: SI (m, rad, s). Inputs are absolute rest lengths.

mod baselines;
mod config;
mod error;
mod legacy;
mod mpc;
mod policy;
mod polish;
mod qp;
mod reference_mpc;
mod runner;
mod smoothing_mpc;

pub use baselines::{Feedforward, ZeroChange};
pub use config::{
    ConfigError, ConfigSource, ControllerConfig, PRESETS, PolicySpec, ResolvedConfig, acc2017, preset_names, tcst2018,
};
pub use error::ControlError;
pub use legacy::{PublishedFigure, published, published_figures, tcst2018_reference_inputs};
pub use mpc::AffineModel;
pub use policy::{Action, Diagnostics, Observation, Policy, SolveStatus};
pub use qp::{QpProblem, QpStats, SolverOptions};
pub use reference_mpc::{ReferenceFormulation, ReferenceMpc, ReferenceMpcConfig};
pub use runner::{
    ConstraintLimits, Episode, Metrics, RunError, RunOptions, Summary, SummaryError, TrackingErrors, compute_metrics,
    run_episode, run_episode_on_plant, run_episode_with, summarize,
};
pub use smoothing_mpc::{SmoothingFormulation, SmoothingMpc, SmoothingMpcConfig};

use ultraspine_core::Task;

/// The built-in policy names.
pub const POLICY_NAMES: [&str; 4] = ["smoothing-mpc", "reference-mpc", "feedforward", "zero-change"];

/// A built-in policy for tasks shaped like `task`, by its spec `NAME[@PRESET|@FILE]`
/// ([`PolicySpec`]; no `@`: the default configuration).
pub fn policy_by_name(spec: &str, task: &Task) -> Result<Box<dyn Policy>, ControlError> {
    let spec = PolicySpec::parse(spec);
    if !POLICY_NAMES.contains(&spec.name.as_str()) {
        return Err(ControlError::UnknownPolicy(spec.name));
    }
    let config = spec.resolve(None)?;
    policy_with_config(&spec.name, config, task)
}

/// A built-in policy with a resolved configuration (`None`: its defaults; a configuration
/// of the other controller is refused).
pub fn policy_with_config(
    name: &str,
    config: Option<ResolvedConfig>,
    task: &Task,
) -> Result<Box<dyn Policy>, ControlError> {
    match (name, config) {
        ("smoothing-mpc", Some(ResolvedConfig::Smoothing(c))) => return Ok(Box::new(SmoothingMpc::new(task, c)?)),
        ("reference-mpc", Some(ResolvedConfig::Reference(c))) => return Ok(Box::new(ReferenceMpc::new(task, c)?)),
        (_, None) => {}
        (other, Some(_)) => {
            return Err(ConfigError::NotConfigurable(format!("this configuration is not one of `{other}`")).into());
        }
    }
    Ok(match name {
        "smoothing-mpc" => Box::new(SmoothingMpc::new(task, SmoothingMpcConfig::default())?),
        "reference-mpc" => Box::new(ReferenceMpc::new(task, ReferenceMpcConfig::default())?),
        "feedforward" => Box::new(Feedforward::new(task)),
        "zero-change" => Box::new(ZeroChange::new(task)),
        other => return Err(ControlError::UnknownPolicy(other.to_string())),
    })
}
