//! Typed errors of the controllers. A QP that is not solved is *not* an error: the MPC
//! policies fall back and report it in [`crate::Diagnostics`].

use thiserror::Error;
use ultraspine_core::SpineError;

/// Misuse of a policy or of the runner.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A vector has the wrong length for the task the policy was built for.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// Which vector.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// A matrix has the wrong shape (an affine model given to
    /// [`crate::ReferenceMpc::act_with_model`]).
    #[error("{what} has shape {}x{}, expected {}x{}", got.0, got.1, expected.0, expected.1)]
    Shape {
        /// Which matrix.
        what: &'static str,
        /// The expected (rows, columns).
        expected: (usize, usize),
        /// The given (rows, columns).
        got: (usize, usize),
    },
    /// An entry of an affine model given from outside is NaN or infinite.
    #[error("affine model {what}[{row}, {col}] is not finite: {value}")]
    NonFiniteModel {
        /// Which part: `A`, `B` or `c` (column 0).
        what: &'static str,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
        /// The value.
        value: f64,
    },
    /// An observation entry is NaN or infinite.
    #[error("observation {what}[{index}] is not finite: {value}")]
    NonFinite {
        /// Which vector.
        what: &'static str,
        /// Its index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The observation's task is not the kind of task the policy was built for.
    #[error("task mismatch: {0}")]
    TaskMismatch(String),
    /// A configuration value is out of range. `field` is the key as a configuration file
    /// spells it, prefixed by the controller (`smoothing-mpc.horizon`), and `message` ends with
    /// the value given (`must be >= 1, got 0`).
    #[error("{field}: {message}")]
    InvalidConfig {
        /// The field.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A configuration could not be loaded (file, syntax, key, type, preset or value).
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    /// No built-in policy of this name.
    #[error("unknown policy `{0}` (built-in: smoothing-mpc, reference-mpc, feedforward, zero-change)")]
    UnknownPolicy(String),
    /// The QP could not be set up at all (a bug or a degenerate model; never a per-step status).
    #[error("QP setup failed: {0}")]
    QpSetup(String),
    /// A policy from outside the crate (a Python object, a remote controller) failed or
    /// returned something unusable.
    #[error("policy `{policy}` failed at step {step}: {message}")]
    External {
        /// The policy's name.
        policy: String,
        /// Control step.
        step: usize,
        /// What went wrong.
        message: String,
    },
    /// The model refused something (from the core).
    #[error(transparent)]
    Model(#[from] SpineError),
}

impl ControlError {
    /// An [`ControlError::InvalidConfig`] whose field is not yet qualified, qualified by the
    /// controller (`u_min` → `reference-mpc.u_min`); other errors unchanged.
    pub(crate) fn prefixed(self, controller: &str) -> Self {
        match self {
            Self::InvalidConfig { field, message } if !field.contains('.') => Self::InvalidConfig {
                field: format!("{controller}.{field}"),
                message,
            },
            other => other,
        }
    }
}
