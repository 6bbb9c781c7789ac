//! The controllers crate's built-in policies as Python objects.

use std::sync::Arc;

use nalgebra::DMatrix;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLikeDyn, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ultraspine_controllers::{
    Action, AffineModel, Feedforward, Observation, Policy, ReferenceMpc, ReferenceMpcConfig, SmoothingMpc,
    SmoothingMpcConfig, ZeroChange,
};
use ultraspine_core::{Linearization, Task};
use ultraspine_plugin::PluginPolicy;

use crate::bend::shared_task;
use crate::errors::{control_to_py, plugin_to_py, to_py, value_error};

/// An array argument of `act_with_model`: anything numpy turns into float64.
type ArrayArg<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// A shape as numpy prints it: `(6,)`, `(6, 4)`.
fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!("({})", s.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// `arg` as a vector of length `n` (ValueError naming it otherwise).
fn vector_arg(name: &str, arg: &ArrayArg<'_>, n: usize) -> PyResult<Vec<f64>> {
    let a = arg.as_array();
    if a.shape() != [n] {
        return Err(value_error(format!(
            "act_with_model: {name} must have shape ({n},), got {}",
            shape_str(a.shape())
        )));
    }
    Ok(a.iter().copied().collect())
}

/// `arg` as a `rows` × `cols` matrix (ValueError naming it otherwise).
fn matrix_arg(name: &str, arg: &ArrayArg<'_>, rows: usize, cols: usize) -> PyResult<DMatrix<f64>> {
    let a = arg.as_array();
    if a.shape() != [rows, cols] {
        return Err(value_error(format!(
            "act_with_model: {name} must have shape ({rows}, {cols}), got {}",
            shape_str(a.shape())
        )));
    }
    Ok(DMatrix::from_fn(rows, cols, |i, j| a[[i, j]]))
}

/// A ValueError if an entry of `v` is NaN or infinite.
fn check_finite(name: &str, v: &[f64]) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(value_error(format!(
            "act_with_model: {name}[{i}] is not finite: {}",
            v[i]
        ))),
        None => Ok(()),
    }
}

/// The `(rest_lengths_m, diagnostics)` pair both `act` methods return.
fn action_to_py<'py>(py: Python<'py>, action: Action) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
    let d = PyDict::new(py);
    let g = &action.diagnostics;
    d.set_item("status", format!("{:?}", g.status))?;
    d.set_item("iterations", g.iterations)?;
    d.set_item("solve_time_s", g.solve_time_s)?;
    d.set_item("act_time_s", g.act_time_s)?;
    d.set_item("fallback", g.fallback)?;
    d.set_item("max_slack", g.max_slack)?;
    Ok((action.rest_lengths.into_pyarray(py), d))
}

enum Any {
    Reference(Box<ReferenceMpc>),
    Smoothing(Box<SmoothingMpc>),
    Feedforward(Feedforward),
    ZeroChange(ZeroChange),
    Plugin(Box<PluginPolicy>),
}

impl Any {
    fn policy(&mut self) -> &mut dyn Policy {
        match self {
            Self::Reference(p) => p.as_mut(),
            Self::Smoothing(p) => p.as_mut(),
            Self::Feedforward(p) => p,
            Self::ZeroChange(p) => p,
            Self::Plugin(p) => p.as_mut(),
        }
    }
}

/// A built-in controller (`reference-mpc`, `smoothing-mpc`, `feedforward`, `zero-change`), or
/// a C-ABI policy plugin (`plugin:PATH.so`, see `plugin/include/ultraspine_policy.h`), for a
/// task, planning with the same model and control period as the environments:
/// `Controller(name, task="bend2d", vertebrae=3)`, `reset(seed)`, `act(state, step)` →
/// `(rest_lengths_m, diagnostics)`. `act` releases the GIL. `reference-mpc` also plans on a
/// model given from outside: `act_with_model(state, step, value, a, b, u=None)`, with the
/// linearisation point's input from `linearization_input(step)`.
#[pyclass(name = "Controller", module = "ultraspine._core")]
pub struct Controller {
    task: Arc<Task>,
    inner: Any,
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (name, task = "bend2d", vertebrae = 3))]
    fn new(name: &str, task: &str, vertebrae: usize) -> PyResult<Self> {
        let task = shared_task(task.parse().map_err(to_py)?, vertebrae).map_err(to_py)?;
        let inner = match name {
            "reference-mpc" => Any::Reference(Box::new(
                ReferenceMpc::new(&task, ReferenceMpcConfig::default()).map_err(control_to_py)?,
            )),
            "smoothing-mpc" => Any::Smoothing(Box::new(
                SmoothingMpc::new(&task, SmoothingMpcConfig::default()).map_err(control_to_py)?,
            )),
            "feedforward" => Any::Feedforward(Feedforward::new(&task)),
            "zero-change" => Any::ZeroChange(ZeroChange::new(&task)),
            plugin if plugin.starts_with("plugin:") => {
                let path = std::path::Path::new(&plugin["plugin:".len()..]);
                Any::Plugin(Box::new(PluginPolicy::load(path, &task).map_err(plugin_to_py)?))
            }
            other => {
                return Err(control_to_py(ultraspine_controllers::ControlError::UnknownPolicy(
                    other.to_string(),
                )));
            }
        };
        Ok(Self { task, inner })
    }

    /// The policy's name.
    #[getter]
    fn name(&mut self) -> String {
        self.inner.policy().name().to_string()
    }

    /// Start a new episode.
    #[pyo3(signature = (seed = 0))]
    fn reset(&mut self, seed: u64) {
        self.inner.policy().reset(seed);
    }

    /// Rest lengths (m) for control step `step` at plant state `state`, and diagnostics.
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        state: PyReadonlyArray1<'_, f64>,
        step: usize,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let x: Vec<f64> = state.as_array().iter().copied().collect();
        let (inner, task) = (&mut self.inner, &self.task);
        let action = py
            .detach(move || {
                let obs = ultraspine_controllers::Observation { state: &x, step, task };
                inner.policy().act(&obs)
            })
            .map_err(control_to_py)?;
        action_to_py(py, action)
    }

    /// The input ū (m) at which `reference-mpc` linearises at control step `step`: the task's
    /// initial rest lengths at step 0, otherwise the rest lengths it returned last. A model
    /// for `act_with_model` is to be taken at (state, ū). ValueError for other controllers.
    fn linearization_input<'py>(&mut self, py: Python<'py>, step: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let task = self.task.clone();
        let mpc = self.reference_mpc("linearization_input")?;
        let obs = Observation {
            state: &task.initial_state,
            step,
            task: &task,
        };
        Ok(PyArray1::from_slice(py, mpc.linearization_input(&obs)))
    }

    /// `act` of `reference-mpc` with its prediction model given by the caller instead of the
    /// core's exact linearisation (e.g. from an FMU's directional derivatives): the
    /// linearisation of one control period at (`state`, `u`) as the map's value
    /// `value` = x⁺ (n_states), `a` = ∂x⁺/∂x (n_states × n_states) and `b` = ∂x⁺/∂u
    /// (n_states × n_cables); `u` defaults to `linearization_input(step)`. The offset
    /// c = value − a·state − b·u is formed in Rust exactly as `act` forms its own, and the same
    /// QP code runs, so the native model gives `act`'s action bit for bit. Returns
    /// `(rest_lengths_m, diagnostics)`. ValueError (the controller unchanged) for a wrong
    /// shape, a NaN or infinite entry, or a controller other than `reference-mpc`. Releases
    /// the GIL.
    #[pyo3(signature = (state, step, value, a, b, u = None))]
    fn act_with_model<'py>(
        &mut self,
        py: Python<'py>,
        state: ArrayArg<'_>,
        step: usize,
        value: ArrayArg<'_>,
        a: ArrayArg<'_>,
        b: ArrayArg<'_>,
        u: Option<ArrayArg<'_>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let task = self.task.clone();
        let (ns, nu) = (task.params.n_states(), task.params.n_cables());
        let mpc = self.reference_mpc("act_with_model")?;
        let x = vector_arg("state", &state, ns)?;
        let value = vector_arg("value", &value, ns)?;
        check_finite("value", &value)?;
        let a = matrix_arg("a", &a, ns, ns)?;
        let b = matrix_arg("b", &b, ns, nu)?;
        let obs = Observation {
            state: &x,
            step,
            task: &task,
        };
        // The state is checked (length, finite) before it enters the offset.
        obs.validate().map_err(control_to_py)?;
        let u = match u {
            Some(u) => vector_arg("u", &u, nu)?,
            None => mpc.linearization_input(&obs).to_vec(),
        };
        check_finite("u", &u)?;
        let model = AffineModel::from_linearization(Linearization { value, a, b }, &x, &u).map_err(control_to_py)?;
        let action = py
            .detach(move || mpc.act_with_model(&obs, &model))
            .map_err(control_to_py)?;
        action_to_py(py, action)
    }
}

impl Controller {
    /// The reference MPC inside, or a ValueError naming `method`.
    fn reference_mpc(&mut self, method: &str) -> PyResult<&mut ReferenceMpc> {
        match &mut self.inner {
            Any::Reference(p) => Ok(p.as_mut()),
            other => Err(value_error(format!(
                "{method} needs the `reference-mpc` controller, this one is `{}`",
                other.policy().name()
            ))),
        }
    }
}
