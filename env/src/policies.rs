//! The controllers crate's built-in policies as Python objects.

use std::sync::Arc;

use nalgebra::DMatrix;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLikeDyn, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ultraspine_controllers::{
    Action, AffineModel, ConfigSource, ControlError, Feedforward, Observation, Policy, PolicySpec, ReferenceMpc,
    ResolvedConfig, SmoothingMpc, ZeroChange,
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

enum BuiltinPolicy {
    Reference(Box<ReferenceMpc>),
    Smoothing(Box<SmoothingMpc>),
    Feedforward(Feedforward),
    ZeroChange(ZeroChange),
    Plugin(Box<PluginPolicy>),
}

impl BuiltinPolicy {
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
/// `Controller(name, task="bend2d", vertebrae=3, preset=None, config=None)`: `name` may carry
/// its configuration (`smoothing-mpc@acc2017`, `smoothing-mpc@my_mpc.toml`), `preset` names
/// one, `config` is a dict of overrides on top (keys as in a configuration file); the
/// resolved configuration is `.config` (a dict, None for the baselines and plugins). A bad
/// configuration is a ValueError naming the file, the key and the value. `reset(seed)`, `act(state, step)` →
/// `(rest_lengths_m, diagnostics)`. `act` releases the GIL. `reference-mpc` also plans on a
/// model given from outside: `act_with_model(state, step, value, a, b, u=None)`, with the
/// linearisation point's input from `linearization_input(step)`.
#[pyclass(name = "Controller", module = "ultraspine._core")]
pub struct Controller {
    task: Arc<Task>,
    inner: BuiltinPolicy,
    config: Option<ResolvedConfig>,
}

/// A dict from Python as a JSON value (through the `json` module, so any JSON-able dict).
fn dict_to_json(py: Python<'_>, dict: &Bound<'_, PyDict>) -> PyResult<serde_json::Value> {
    let text: String = py.import("json")?.call_method1("dumps", (dict,))?.extract()?;
    serde_json::from_str(&text).map_err(|e| value_error(format!("config: {e}")))
}

/// The resolved configuration of `name` (`NAME[@PRESET|@FILE]`), `preset` replacing the
/// spec's, `config` overrides on top.
pub fn resolve_config(
    py: Python<'_>,
    name: &str,
    preset: Option<&str>,
    config: Option<&Bound<'_, PyDict>>,
) -> PyResult<(String, Option<ResolvedConfig>)> {
    let mut spec = PolicySpec::parse(name);
    if !ultraspine_controllers::POLICY_NAMES.contains(&spec.name.as_str()) {
        return Err(control_to_py(ControlError::UnknownPolicy(spec.name)));
    }
    if let Some(p) = preset {
        spec.source = ConfigSource::Preset(p.to_string());
    }
    let overrides = config.map(|d| dict_to_json(py, d)).transpose()?;
    let resolved = spec
        .resolve(overrides)
        .map_err(|e| control_to_py(ControlError::Config(e)))?;
    Ok((spec.name, resolved))
}

/// A resolved configuration as a Python dict.
pub fn config_to_py<'py>(py: Python<'py>, config: &Option<ResolvedConfig>) -> PyResult<Bound<'py, PyAny>> {
    match config {
        None => Ok(py.None().into_bound(py)),
        Some(c) => py.import("json")?.call_method1("loads", (c.to_value().to_string(),)),
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (name, task = "bend2d", vertebrae = 3, preset = None, config = None))]
    fn new(
        py: Python<'_>,
        name: &str,
        task: &str,
        vertebrae: usize,
        preset: Option<&str>,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let task = shared_task(task.parse().map_err(to_py)?, vertebrae).map_err(to_py)?;
        if name.starts_with("plugin:") && (preset.is_some() || config.is_some()) {
            return Err(value_error("a plugin policy takes no preset or config"));
        }
        let (base, resolved) = if name.starts_with("plugin:") {
            (name.to_string(), None)
        } else {
            resolve_config(py, name, preset, config)?
        };
        let inner = match (base.as_str(), resolved.clone()) {
            ("reference-mpc", Some(ResolvedConfig::Reference(c))) => {
                BuiltinPolicy::Reference(Box::new(ReferenceMpc::new(&task, c).map_err(control_to_py)?))
            }
            ("smoothing-mpc", Some(ResolvedConfig::Smoothing(c))) => {
                BuiltinPolicy::Smoothing(Box::new(SmoothingMpc::new(&task, c).map_err(control_to_py)?))
            }
            ("feedforward", _) => BuiltinPolicy::Feedforward(Feedforward::new(&task)),
            ("zero-change", _) => BuiltinPolicy::ZeroChange(ZeroChange::new(&task)),
            (plugin, _) if plugin.starts_with("plugin:") => {
                let path = std::path::Path::new(&plugin["plugin:".len()..]);
                BuiltinPolicy::Plugin(Box::new(PluginPolicy::load(path, &task).map_err(plugin_to_py)?))
            }
            (other, _) => {
                return Err(control_to_py(ControlError::UnknownPolicy(other.to_string())));
            }
        };
        Ok(Self {
            task,
            inner,
            config: resolved,
        })
    }

    /// The resolved configuration (every field, as a configuration file spells it), or None.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        config_to_py(py, &self.config)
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
            state: task.initial_state(),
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
        let (ns, nu) = (task.params().n_states(), task.params().n_cables());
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
            BuiltinPolicy::Reference(p) => Ok(p.as_mut()),
            other => Err(value_error(format!(
                "{method} needs the `reference-mpc` controller, this one is `{}`",
                other.policy().name()
            ))),
        }
    }
}

/// `controller_config(name, preset=None, config=None)`: the resolved configuration of a
/// built-in policy spec (`smoothing-mpc@acc2017`, `reference-mpc@my.toml`) as a dict, None for
/// a policy without one. ValueError naming the file, the key and the value for a bad one.
#[pyfunction]
#[pyo3(signature = (name, preset = None, config = None))]
pub fn controller_config<'py>(
    py: Python<'py>,
    name: &str,
    preset: Option<&str>,
    config: Option<&Bound<'_, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (_, resolved) = resolve_config(py, name, preset, config)?;
    config_to_py(py, &resolved)
}

/// `published_figures()`: the published figures of the original runs (one table, in the
/// controllers crate), as dicts with `task`, `policy`, `noise`, `metric`, `value` (SI) and
/// `source`.
#[pyfunction]
pub fn published_figures(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    ultraspine_controllers::published_figures()
        .iter()
        .map(|f| {
            let d = PyDict::new(py);
            d.set_item("task", f.task)?;
            d.set_item("policy", f.policy)?;
            d.set_item("noise", f.noise)?;
            d.set_item("metric", f.metric)?;
            d.set_item("value", f.value)?;
            d.set_item("source", f.source)?;
            Ok(d)
        })
        .collect()
}

/// `controller_presets()`: the preset names of every configurable controller.
#[pyfunction]
pub fn controller_presets() -> Vec<(&'static str, Vec<&'static str>)> {
    ultraspine_controllers::PRESETS
        .iter()
        .map(|(c, p)| (*c, p.to_vec()))
        .collect()
}
