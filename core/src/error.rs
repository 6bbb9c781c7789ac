//! The core's typed errors. Adapters map them once, at their edge (FMI status, Python exception).

use thiserror::Error;

/// Everything that can go wrong in the core. A failed call leaves the model as it was.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SpineError {
    /// A parameter is out of range or inconsistent; `field` is its path, e.g. `cables[3].upper.node`.
    #[error("invalid parameter `{field}`: {message}")]
    InvalidParameter {
        /// Path of the offending field.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A model file could not be parsed (the message names the field and position).
    #[error("malformed {format} model file: {message}")]
    Config {
        /// "TOML" or "JSON".
        format: &'static str,
        /// The parser's message.
        message: String,
    },
    /// A vector has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// Which vector.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// A rest length is NaN or infinite.
    #[error("rest length {index} is not finite: {value}")]
    NonFiniteRestLength {
        /// Cable index (0-based).
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A rest length is zero or negative (refused by the physical variant).
    #[error("rest length {index} must be > 0 in the physical variant, got {value} m")]
    NonPositiveRestLength {
        /// Cable index (0-based).
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A state entry is NaN or infinite.
    #[error("state entry {index} is not finite: {value}")]
    NonFiniteState {
        /// State index (0-based).
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A 3D vertebra's bending angle G is at (or within the margin of) the Euler singularity.
    #[error(
        "vertebra {vertebra} is at the Euler-angle singularity: G = {angle} rad (|G| must stay below π/2 − margin)"
    )]
    EulerSingularity {
        /// Moving vertebra (1-based, bottom first).
        vertebra: usize,
        /// Its G angle.
        angle: f64,
    },
    /// Integration produced a non-finite or singular state; the model is unchanged.
    ///
    /// Match on `cause` to tell the kinds apart. `reason` is `cause.to_string()`, kept so that
    /// code written against the former `Diverged { time, reason }` still compiles; do not
    /// parse it.
    #[error("the step from t = {time} s diverged ({cause}); the state was left as it was")]
    Diverged {
        /// Time at the start of the failed step.
        time: f64,
        /// What went wrong, typed.
        cause: DivergenceCause,
        /// The same as `cause.to_string()` (kept for compatibility; prefer `cause`).
        reason: String,
    },
    /// The inverse statics has no solution with every tension at least the minimum.
    #[error("pose {pose} has no static equilibrium with every tension >= {min_tension} N ({status})")]
    InfeasiblePose {
        /// Index of the pose in the request (0 for a single pose).
        pose: usize,
        /// The minimum tension asked for, N.
        min_tension: f64,
        /// The solver's status.
        status: String,
    },
}

/// Why a step diverged: what the state it produced failed (see [`SpineError::Diverged`]).
/// The messages are those of the matching state errors ([`SpineError::NonFiniteState`],
/// [`SpineError::EulerSingularity`]).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DivergenceCause {
    /// A state entry became NaN or infinite.
    #[error("state entry {index} is not finite: {value}")]
    NonFinite {
        /// State index (0-based).
        index: usize,
        /// The value reached.
        value: f64,
    },
    /// A 3D vertebra's bending angle G reached (the margin of) the Euler singularity.
    #[error(
        "vertebra {vertebra} is at the Euler-angle singularity: G = {angle} rad (|G| must stay below π/2 − margin)"
    )]
    EulerSingularity {
        /// Moving vertebra (1-based, bottom first).
        vertebra: usize,
        /// Its G angle.
        angle: f64,
    },
}

impl From<DivergenceCause> for SpineError {
    /// The state error of the same kind (what [`crate::SpineModel::check_state`] reports).
    fn from(cause: DivergenceCause) -> Self {
        match cause {
            DivergenceCause::NonFinite { index, value } => SpineError::NonFiniteState { index, value },
            DivergenceCause::EulerSingularity { vertebra, angle } => SpineError::EulerSingularity { vertebra, angle },
        }
    }
}
