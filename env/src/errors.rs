//! The one place where core errors become Python exceptions.

use pyo3::exceptions::{PyException, PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use ultraspine_core::SpineError;

pyo3::create_exception!(
    ultraspine._core,
    UltraSpineError,
    PyException,
    "The base of every error of UltraSpine's own making (the extension's and the Python \
     package's). Each also derives from the built-in exception it always was (ValueError, \
     RuntimeError, ...), so `except ValueError` keeps working; `except UltraSpineError` catches \
     them all."
);

/// The extension's exception classes below [`UltraSpineError`]. Each has two bases, the
/// package's and a built-in one, which `pyo3::create_exception!` cannot give; the class is
/// made once per interpreter by calling `type(name, bases, dict)`, as a `class` statement
/// would.
#[derive(Clone, Copy, Debug)]
pub enum ErrorClass {
    /// `SimulationError(UltraSpineError, RuntimeError)`.
    Simulation,
    /// `InfeasiblePoseError(UltraSpineError, ValueError)`.
    InfeasiblePose,
    /// `PluginError(UltraSpineError, ValueError)`.
    Plugin,
}

static SIMULATION_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static INFEASIBLE_POSE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static PLUGIN_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

impl ErrorClass {
    /// Every class, in the order the module exports them.
    pub const ALL: [ErrorClass; 3] = [Self::Simulation, Self::InfeasiblePose, Self::Plugin];

    /// The class's name in `ultraspine._core`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Simulation => "SimulationError",
            Self::InfeasiblePose => "InfeasiblePoseError",
            Self::Plugin => "PluginError",
        }
    }

    fn doc(self) -> &'static str {
        match self {
            Self::Simulation => {
                "The simulation could not take the step (it diverged or reached the Euler-angle \
                 singularity); the simulator was left as it was."
            }
            Self::InfeasiblePose => "The inverse statics found no equilibrium with every tension above the minimum.",
            Self::Plugin => {
                "A policy plugin was refused: another ABI version, other dimensions, a library the \
                 loader refuses (its reason in the message), no UltraSpine ABI, or its create \
                 function failed."
            }
        }
    }

    fn builtin(self, py: Python<'_>) -> Bound<'_, PyType> {
        match self {
            Self::Simulation => py.get_type::<PyRuntimeError>(),
            Self::InfeasiblePose | Self::Plugin => py.get_type::<PyValueError>(),
        }
    }

    fn cell(self) -> &'static PyOnceLock<Py<PyType>> {
        match self {
            Self::Simulation => &SIMULATION_ERROR,
            Self::InfeasiblePose => &INFEASIBLE_POSE_ERROR,
            Self::Plugin => &PLUGIN_ERROR,
        }
    }

    /// The class object (made on first use).
    pub fn type_object(self, py: Python<'_>) -> PyResult<Bound<'_, PyType>> {
        let ty = self.cell().get_or_try_init(py, || {
            let bases = PyTuple::new(py, [py.get_type::<UltraSpineError>(), self.builtin(py)])?;
            let namespace = PyDict::new(py);
            namespace.set_item("__doc__", self.doc())?;
            namespace.set_item("__module__", "ultraspine._core")?;
            let class = py.get_type::<PyType>().call1((self.name(), bases, namespace))?;
            Ok::<_, PyErr>(class.cast_into::<PyType>()?.unbind())
        })?;
        Ok(ty.bind(py).clone())
    }

    /// This exception with `msg`.
    pub fn err(self, msg: String) -> PyErr {
        Python::attach(|py| match self.type_object(py) {
            Ok(ty) => PyErr::from_type(ty, msg),
            Err(e) => e,
        })
    }
}

/// Add `UltraSpineError` and every [`ErrorClass`] to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("UltraSpineError", py.get_type::<UltraSpineError>())?;
    for class in ErrorClass::ALL {
        m.add(class.name(), class.type_object(py)?)?;
    }
    Ok(())
}

/// Map a plugin-loading error: a missing file is `FileNotFoundError`, everything else
/// `PluginError` (a `ValueError`).
pub fn plugin_to_py(e: ultraspine_plugin::PluginError) -> PyErr {
    let msg = e.to_string();
    match e {
        ultraspine_plugin::PluginError::Load { ref path, .. } if !path.exists() => PyFileNotFoundError::new_err(msg),
        _ => ErrorClass::Plugin.err(msg),
    }
}

/// Map a core error to its Python exception: bad arguments (including a state at the Euler
/// singularity) are `ValueError`, failed integrations `SimulationError` (a `RuntimeError`),
/// infeasible statics `InfeasiblePoseError`.
pub fn to_py(e: SpineError) -> PyErr {
    let msg = e.to_string();
    match e {
        SpineError::Diverged { .. } => ErrorClass::Simulation.err(msg),
        SpineError::InfeasiblePose { .. } => ErrorClass::InfeasiblePose.err(msg),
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
