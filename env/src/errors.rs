//! The one place where core errors become Python exceptions.

use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use ultraspine_core::SpineError;

pyo3::create_exception!(
    _core,
    SimulationError,
    PyRuntimeError,
    "The simulation could not take the step (it diverged or reached the Euler-angle singularity); \
     the simulator was left as it was."
);
pyo3::create_exception!(
    _core,
    InfeasiblePoseError,
    PyValueError,
    "The inverse statics found no equilibrium with every tension above the minimum."
);

pyo3::create_exception!(
    _core,
    PluginError,
    PyValueError,
    "A policy plugin was refused: another ABI version, other dimensions, no UltraSpine ABI, or \
     its create function failed."
);

/// Map a plugin-loading error: a missing file is `FileNotFoundError`, everything else
/// `PluginError` (a `ValueError`).
pub fn plugin_to_py(e: ultraspine_plugin::PluginError) -> PyErr {
    let msg = e.to_string();
    match e {
        ultraspine_plugin::PluginError::Load { ref path, .. } if !path.exists() => PyFileNotFoundError::new_err(msg),
        _ => PluginError::new_err(msg),
    }
}

/// Map a core error to its Python exception: bad arguments (including a state at the Euler
/// singularity) are `ValueError`, failed integrations `SimulationError` (a `RuntimeError`),
/// infeasible statics `InfeasiblePoseError`.
pub fn to_py(e: SpineError) -> PyErr {
    let msg = e.to_string();
    match e {
        SpineError::Diverged { .. } => SimulationError::new_err(msg),
        SpineError::InfeasiblePose { .. } => InfeasiblePoseError::new_err(msg),
        SpineError::InvalidParameter { .. }
        | SpineError::Config { .. }
        | SpineError::Dimension { .. }
        | SpineError::NonFiniteRestLength { .. }
        | SpineError::NonPositiveRestLength { .. }
        | SpineError::NonFiniteState { .. }
        | SpineError::EulerSingularity { .. } => PyValueError::new_err(msg),
    }
}

/// An environment keyword argument refused by [`crate::options::EnvOptions`]: a wrong type or
/// an unknown argument is a `TypeError`, a value out of range a `ValueError`.
pub fn options_to_py(e: crate::options::OptionsError) -> PyErr {
    match e {
        crate::options::OptionsError::Type(m) => pyo3::exceptions::PyTypeError::new_err(m),
        crate::options::OptionsError::Value(m) => PyValueError::new_err(m),
    }
}

/// `ValueError` for a bad argument of this crate's own making.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// Map a controller error: misuse is `ValueError`, a QP that could not be set up
/// `RuntimeError`, model errors as [`to_py`].
pub fn control_to_py(e: ultraspine_controllers::ControlError) -> PyErr {
    use ultraspine_controllers::ControlError as C;
    match e {
        C::Model(inner) => to_py(inner),
        C::QpSetup(m) => PyRuntimeError::new_err(format!("QP setup failed: {m}")),
        other => PyValueError::new_err(other.to_string()),
    }
}
