//! The controllers crate's built-in policies as Python objects.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ultraspine_controllers::{
    Feedforward, Policy, ReferenceMpc, ReferenceMpcConfig, SmoothingMpc, SmoothingMpcConfig, ZeroChange,
};
use ultraspine_core::Task;
use ultraspine_plugin::PluginPolicy;

use crate::bend::shared_task;
use crate::errors::{control_to_py, plugin_to_py, to_py};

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
/// `(rest_lengths_m, diagnostics)`. `act` releases the GIL.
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
}
