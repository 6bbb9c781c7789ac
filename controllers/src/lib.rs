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
//! * [`policy_by_name`]: the built-in policies by their product names.
//!
//! Units: SI (m, rad, s). Inputs are absolute rest lengths.

mod baselines;
mod error;
mod mpc;
mod policy;
mod qp;
mod reference_mpc;
mod runner;
mod smoothing_mpc;

pub use baselines::{Feedforward, ZeroChange};
pub use error::ControlError;
pub use mpc::AffineModel;
pub use policy::{Action, Diagnostics, Observation, Policy, SolveStatus};
pub use qp::{QpProblem, QpStats, SolverOptions};
pub use reference_mpc::{ReferenceMpc, ReferenceMpcConfig};
pub use runner::{
    ConstraintLimits, Episode, Metrics, RunError, RunOptions, Summary, SummaryError, compute_metrics, run_episode,
    run_episode_with, summarize,
};
pub use smoothing_mpc::{SmoothingMpc, SmoothingMpcConfig};

use ultraspine_core::Task;

/// The built-in policy names.
pub const POLICY_NAMES: [&str; 4] = ["smoothing-mpc", "reference-mpc", "feedforward", "zero-change"];

/// A built-in policy with its default configuration, for tasks shaped like `task`.
pub fn policy_by_name(name: &str, task: &Task) -> Result<Box<dyn Policy>, ControlError> {
    Ok(match name {
        "smoothing-mpc" => Box::new(SmoothingMpc::new(task, SmoothingMpcConfig::default())?),
        "reference-mpc" => Box::new(ReferenceMpc::new(task, ReferenceMpcConfig::default())?),
        "feedforward" => Box::new(Feedforward::new(task)),
        "zero-change" => Box::new(ZeroChange::new(task)),
        other => return Err(ControlError::UnknownPolicy(other.to_string())),
    })
}
