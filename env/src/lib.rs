//! # ultraspine-env
//!
//! The Python extension module `ultraspine._core`, built by maturin into the `ultraspine`
//! package. It exposes the core the way MuJoCo's bindings expose model and data, and leaves
//! the Gymnasium classes (spaces, seeding, wrappers) to Python:
//!
//! * [`Simulator`]: one spine — step, state, tensions, node positions, Jacobians, inverse
//!   statics, the task's reference trajectory and reference inputs.
//! * [`PyBendTask`] (`BendTask`): one bending episode as a learning problem — action mapping
//!   and clipping, observation, reward terms, termination, rendering.
//! * [`PyBendTaskBatch`] (`BendTaskBatch`): N of them stepped in one call with the GIL
//!   released (the native vector environment).
//! * `Controller`: the controllers crate's built-in policies (`reference-mpc`, ...).
//! * `run_episode`, `summarize`, `compute_metrics` ([`bench`]): the benchmark's episodes,
//!   for every kind of policy, through the controllers crate's runner.
//! * `StateLayout` (`layout`): the core's state layout (which index is which vertebra's what).
//!
//! Every core error becomes a Python exception in one place (`errors::to_py`); nothing
//! here panics across the FFI boundary.

mod batch;
mod bench;
mod bend;
mod errors;
mod layout;
mod mlp;
mod options;
mod policies;
mod render;

use std::sync::Arc;

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::{Deserialize, Serialize};
use ultraspine_core::{Spine, SpineParams, StaticsOptions, Task, TaskName};

use batch::Workers;
use bend::{BendTask, Setup, Snapshot, StepReport};
use errors::{options_to_py, to_py, value_error};
use options::EnvOptions;

fn matrix<'py>(py: Python<'py>, rows: usize, cols: usize, data: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(Array2::from_shape_vec((rows, cols), data)
        .map_err(|e| value_error(e.to_string()))?
        .into_pyarray(py))
}

fn rows<'py>(py: Python<'py>, v: &[Vec<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let cols = v.first().map_or(0, Vec::len);
    matrix(py, v.len(), cols, v.iter().flatten().copied().collect())
}

fn nodes_array<'py>(py: Python<'py>, nodes: &[Vec<[f64; 3]>]) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let b = nodes.len();
    let n = nodes.first().map_or(0, Vec::len);
    let data: Vec<f64> = nodes.iter().flatten().flatten().copied().collect();
    Ok(Array3::from_shape_vec((b, n, 3), data)
        .map_err(|e| value_error(e.to_string()))?
        .into_pyarray(py))
}

fn parse_task(name: &str) -> PyResult<TaskName> {
    name.parse().map_err(to_py)
}

// ---------------------------------------------------------------------------------------------
// Simulator

#[derive(Serialize, Deserialize)]
struct SimulatorSnapshot {
    task: String,
    vertebrae: usize,
    params: SpineParams,
    state: Vec<f64>,
    clock_steps: u64,
    noise_position: u128,
}

/// One simulated spine of a task: the model, its state and clock, and the task's reference.
///
/// `Simulator(task="bend2d", vertebrae=3, noise=False, noise_seed=0)`. Inputs are absolute rest
/// lengths in metres; states use the core's layout (2D `[x, z, θ, ẋ, ż, θ̇]`, 3D twelve
/// entries per vertebra, bottom first).
#[pyclass(name = "Simulator", module = "ultraspine._core")]
#[derive(Clone)]
pub struct Simulator {
    task: Arc<Task>,
    spine: Spine,
}

impl Simulator {
    fn input(&self, u: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
        u.as_array().iter().copied().collect()
    }
}

#[pymethods]
impl Simulator {
    #[new]
    #[pyo3(signature = (task = "bend2d", vertebrae = 3, noise = false, noise_seed = 0))]
    fn new(task: &str, vertebrae: usize, noise: bool, noise_seed: u64) -> PyResult<Self> {
        let name = parse_task(task)?;
        let base = bend::shared_task(name, vertebrae).map_err(to_py)?;
        let mut params = base.params().clone();
        params.noise.enabled = noise;
        params.noise.seed = noise_seed;
        let spine = Spine::with_state(params, base.initial_state()).map_err(to_py)?;
        Ok(Self { task: base, spine })
    }

    /// Task name.
    #[getter]
    fn task(&self) -> &'static str {
        self.task.name().as_str()
    }
    /// State length.
    #[getter]
    fn n_states(&self) -> usize {
        self.spine.model().n_states()
    }
    /// Number of cables (= input length).
    #[getter]
    fn n_cables(&self) -> usize {
        self.spine.model().n_cables()
    }
    /// Moving vertebrae.
    #[getter]
    fn n_bodies(&self) -> usize {
        self.spine.model().n_bodies()
    }
    /// Control period, s.
    #[getter]
    fn control_period(&self) -> f64 {
        self.task.control_period()
    }
    /// Internal integration step, s.
    #[getter]
    fn internal_step(&self) -> f64 {
        self.spine.params().internal_step
    }
    /// Episode length in control steps.
    #[getter]
    fn episode_steps(&self) -> usize {
        self.task.steps()
    }
    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.spine.time()
    }
    /// The parameters as JSON.
    fn params_json(&self) -> String {
        self.spine.params().to_json_string()
    }

    /// The state vector (a fresh array).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.spine.state())
    }
    /// Replace the state (checked; ValueError if malformed).
    fn set_state(&mut self, x: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let x: Vec<f64> = x.as_array().iter().copied().collect();
        self.spine.set_state(&x).map_err(to_py)
    }
    /// Reset the state to the task's initial state and the clock to 0.
    fn reset(&mut self) -> PyResult<()> {
        self.spine.set_state(self.task.initial_state()).map_err(to_py)?;
        self.spine.set_clock(0.0, 0);
        Ok(())
    }
    /// Restart the noise stream with a seed (no effect without noise).
    fn reseed(&mut self, seed: u64) {
        if let Some(d) = self.spine.disturbance_mut() {
            d.reseed(seed);
        }
    }

    /// One control period with rest lengths `u` (m). Atomic: on error the state is unchanged.
    fn step(&mut self, py: Python<'_>, u: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let u = self.input(&u);
        let spine = &mut self.spine;
        py.detach(|| spine.control_step(&u)).map_err(to_py)
    }
    /// `n_steps` internal steps with rest lengths `u` held (GIL released).
    fn advance(&mut self, py: Python<'_>, u: PyReadonlyArray1<'_, f64>, n_steps: u64) -> PyResult<()> {
        let u = self.input(&u);
        let spine = &mut self.spine;
        py.detach(|| spine.advance(&u, n_steps)).map_err(to_py)
    }
    /// Cable tensions (N) at the current state under rest lengths `u`.
    fn tensions<'py>(&self, py: Python<'py>, u: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self.spine.tensions(&self.input(&u)).map_err(to_py)?;
        Ok(t.into_pyarray(py))
    }
    /// Cable lengths (m).
    fn cable_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.spine.cable_lengths().into_pyarray(py)
    }
    /// World node positions, shape (bodies, nodes, 3), fixed vertebra first (2D: y = 0).
    fn node_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        nodes_array(py, &self.spine.node_positions())
    }
    /// State derivative at the current state under `u`.
    fn derivative<'py>(&self, py: Python<'py>, u: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.spine.derivative(&self.input(&u)).map_err(to_py)?.into_pyarray(py))
    }

    /// Exact Jacobians of the discrete map of `n_steps` internal steps at (x, u), no noise:
    /// `(x_next, A, B)`.
    #[allow(clippy::type_complexity)]
    fn discrete_jacobian<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'_, f64>,
        u: PyReadonlyArray1<'_, f64>,
        n_steps: usize,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let (x, u) = (self.input(&x), self.input(&u));
        let model = self.spine.model();
        model.check_state(&x).map_err(to_py)?;
        model.check_input(&u).map_err(to_py)?;
        let lin = py.detach(|| model.discrete_jacobian(&x, &u, n_steps));
        linearization(py, lin)
    }
    /// Exact Jacobians of the continuous dynamics at (x, u): `(xdot, A, B)`.
    #[allow(clippy::type_complexity)]
    fn continuous_jacobian<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'_, f64>,
        u: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let (x, u) = (self.input(&x), self.input(&u));
        let model = self.spine.model();
        model.check_state(&x).map_err(to_py)?;
        model.check_input(&u).map_err(to_py)?;
        let lin = py.detach(|| model.continuous_jacobian(&x, &u));
        linearization(py, lin)
    }
    /// Inverse statics at pose `x`: `(rest_lengths, tensions)` with every tension at least
    /// `min_tension` N (InfeasiblePoseError otherwise).
    #[pyo3(signature = (x, min_tension = 5.0))]
    #[allow(clippy::type_complexity)]
    fn inverse_statics<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'_, f64>,
        min_tension: f64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let x = self.input(&x);
        let model = self.spine.model();
        let options = StaticsOptions {
            min_tension,
            ..StaticsOptions::default()
        };
        let s = py.detach(|| model.inverse_statics(&x, &options)).map_err(to_py)?;
        Ok((s.rest_lengths.into_pyarray(py), s.tensions.into_pyarray(py)))
    }

    /// The task's reference states, shape (samples, n_states).
    fn reference_states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.task.reference().states)
    }
    /// The inverse-statics rest lengths at every reference sample, shape (samples, n_cables).
    fn reference_inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.task.reference_inputs())
    }
    /// The task's initial state.
    fn initial_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.task.initial_state())
    }
    /// The rest lengths before the first action, m.
    fn initial_rest_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.task.initial_rest_lengths())
    }

    /// Snapshot as JSON (pickling).
    fn to_json(&self) -> PyResult<String> {
        let s = SimulatorSnapshot {
            task: self.task.name().as_str().into(),
            vertebrae: self.spine.model().n_bodies(),
            params: self.spine.params().clone(),
            state: self.spine.state().to_vec(),
            clock_steps: self.spine.steps(),
            noise_position: self.spine.disturbance().map_or(0, |d| d.stream_position()),
        };
        serde_json::to_string(&s).map_err(|e| value_error(e.to_string()))
    }
    /// Rebuild from [`Simulator::to_json`].
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let s: SimulatorSnapshot = serde_json::from_str(text).map_err(|e| value_error(e.to_string()))?;
        let task = bend::shared_task(parse_task(&s.task)?, s.vertebrae).map_err(to_py)?;
        let mut spine = Spine::with_state(s.params, &s.state).map_err(to_py)?;
        spine.set_clock(0.0, s.clock_steps);
        if let Some(d) = spine.disturbance_mut() {
            d.set_stream_position(s.noise_position);
        }
        Ok(Self { task, spine })
    }
    fn __copy__(&self) -> Self {
        self.clone()
    }
}

#[allow(clippy::type_complexity)]
fn linearization<'py>(
    py: Python<'py>,
    lin: ultraspine_core::Linearization,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
)> {
    let to = |m: &nalgebra::DMatrix<f64>| {
        let (r, c) = m.shape();
        let mut data = Vec::with_capacity(r * c);
        for i in 0..r {
            for j in 0..c {
                data.push(m[(i, j)]);
            }
        }
        (r, c, data)
    };
    let (ra, ca, a) = to(&lin.a);
    let (rb, cb, b) = to(&lin.b);
    Ok((
        lin.value.into_pyarray(py),
        matrix(py, ra, ca, a)?,
        matrix(py, rb, cb, b)?,
    ))
}

// ---------------------------------------------------------------------------------------------
// BendTask and BendTaskBatch

/// The setup of a `BendTask` / `BendTaskBatch`: `model` (`"2d"` or `"3d"`) and the
/// environments' keyword arguments as a JSON object ([`EnvOptions`]).
fn setup_from_options(model: &str, options: &str) -> PyResult<Arc<Setup>> {
    let config = EnvOptions::from_json(options)
        .and_then(|o| o.config(model))
        .map_err(options_to_py)?;
    Ok(Arc::new(Setup::new(config).map_err(to_py)?))
}

fn bad_action(index: usize, value: f32, env: Option<usize>) -> PyErr {
    match env {
        Some(e) => value_error(format!(
            "action[{e}, {index}] is not finite ({value}); no environment was stepped"
        )),
        None => value_error(format!(
            "action[{index}] is not finite ({value}); the environment is unchanged"
        )),
    }
}

fn bounds<'py>(py: Python<'py>, b: (Vec<f32>, Vec<f32>)) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
    (b.0.into_pyarray(py), b.1.into_pyarray(py))
}

/// Common read-only accessors of a setup.
fn setup_info<'py>(py: Python<'py>, s: &Setup) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("task", s.task.name().as_str())?;
    d.set_item("n_states", s.n_states)?;
    d.set_item("n_cables", s.n_cables)?;
    d.set_item("n_bodies", s.n_bodies)?;
    d.set_item("state_layout", layout::PyStateLayout::from(s.task.params().layout()))?;
    d.set_item("obs_dim", s.obs_dim)?;
    d.set_item("control_period", s.task.control_period())?;
    d.set_item("reference_dt", s.task.reference().dt)?;
    d.set_item("internal_step", s.task.params().internal_step)?;
    d.set_item("control_substeps", s.task.params().control_substeps)?;
    d.set_item("episode_steps", s.task.steps())?;
    d.set_item("rest_length_low", s.low.clone().into_pyarray(py))?;
    d.set_item("rest_length_high", s.high.clone().into_pyarray(py))?;
    d.set_item("initial_state", PyArray1::from_slice(py, s.task.initial_state()))?;
    d.set_item(
        "initial_rest_lengths",
        PyArray1::from_slice(py, s.task.initial_rest_lengths()),
    )?;
    Ok(d)
}

/// One task's RGB frame, (height, width, 3) uint8, drawn with the GIL released.
fn frame<'py>(
    py: Python<'py>,
    task: &BendTask,
    width: usize,
    height: usize,
    inset: Option<bool>,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    if width == 0 || height == 0 || width > 4096 || height > 4096 {
        return Err(value_error(format!("frame size {width}x{height} outside 1..=4096")));
    }
    let options = render::FrameOptions {
        inset: inset.unwrap_or(EnvOptions::default().render_inset),
    };
    let px = py.detach(|| render::render(task, width, height, options));
    Ok(Array3::from_shape_vec((height, width, 3), px)
        .map_err(|e| value_error(e.to_string()))?
        .into_pyarray(py))
}

fn report_dict<'py>(py: Python<'py>, r: &StepReport, t: &BendTask) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (key, value) in bend::METRIC_INFO_KEYS.into_iter().zip(r.metrics()) {
        d.set_item(key, value)?;
    }
    d.set_item(bend::CLIPPED_INFO_KEY, r.clipped)?;
    d.set_item(intern!(py, "clipped_actions_total"), t.clipped_total())?;
    d.set_item(intern!(py, "step"), t.step_index())?;
    d.set_item(
        intern!(py, "termination_reason"),
        r.reason.map_or("", bend::Termination::as_str),
    )?;
    Ok(d)
}

/// One bending episode as a learning problem (the core of `Bend2DEnv` / `Bend3DEnv`).
#[pyclass(name = "BendTask", module = "ultraspine._core")]
#[derive(Clone)]
pub struct PyBendTask {
    inner: BendTask,
}

#[pymethods]
impl PyBendTask {
    /// `BendTask(model, options="{}")`: `model` `"2d"` or `"3d"`, `options` the environments'
    /// keyword arguments as a JSON object (unknown or mistyped ones are a TypeError, values
    /// out of range a ValueError, each naming the argument; see `ENV_DEFAULTS`).
    #[new]
    #[pyo3(signature = (model, options = "{}"))]
    fn new(model: &str, options: &str) -> PyResult<Self> {
        let setup = setup_from_options(model, options)?;
        Ok(Self {
            inner: BendTask::new(setup).map_err(to_py)?,
        })
    }

    /// Sizes, timing and bounds of the task.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        setup_info(py, self.inner.setup())
    }
    /// `(low, high)` of the observation box.
    fn observation_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        bounds(py, self.inner.setup().observation_bounds())
    }
    /// `(low, high)` of the action box in the configured units.
    fn action_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        bounds(py, self.inner.setup().action_bounds())
    }

    /// Reset to `initial_state` (default: the task's) with the noise restarted from
    /// `noise_seed`; returns the observation.
    #[pyo3(signature = (initial_state = None, noise_seed = 0))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        initial_state: Option<PyReadonlyArray1<'_, f64>>,
        noise_seed: u64,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let x0: Option<Vec<f64>> = initial_state.map(|a| a.as_array().iter().copied().collect());
        self.inner.reset(x0.as_deref(), noise_seed).map_err(to_py)?;
        Ok(self.inner.observation().into_pyarray(py))
    }

    /// One control step: `(obs, reward, terminated, info)`. NaN or infinite entries raise
    /// ValueError naming the index (nothing changes); out-of-range entries are clipped.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'_, f32>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, Bound<'py, PyDict>)> {
        let m = self.inner.setup().n_cables;
        let a = action.as_array();
        if a.len() != m {
            return Err(value_error(format!("action has length {}, expected {m}", a.len())));
        }
        let report = match action.as_slice() {
            Ok(s) => {
                BendTask::check_action(s).map_err(|b| bad_action(b.index, b.value, None))?;
                self.inner.step(s)
            }
            Err(_) => {
                let v: Vec<f32> = a.iter().copied().collect();
                BendTask::check_action(&v).map_err(|b| bad_action(b.index, b.value, None))?;
                self.inner.step(&v)
            }
        };
        let obs = self.inner.observation().into_pyarray(py);
        let info = report_dict(py, &report, &self.inner)?;
        Ok((obs, report.reward, report.terminated, info))
    }

    /// The current observation (a fresh array).
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        self.inner.observation().into_pyarray(py)
    }
    /// The spine's state (a fresh array).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.spine().state())
    }
    /// Rest lengths applied last, m.
    fn rest_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.rest_lengths())
    }
    /// Tensions under the last rest lengths, N.
    fn tensions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self.inner.spine().tensions(self.inner.rest_lengths()).map_err(to_py)?;
        Ok(t.into_pyarray(py))
    }
    /// World node positions, (bodies, nodes, 3).
    fn node_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        nodes_array(py, &self.inner.spine().node_positions())
    }
    /// Control steps since the reset.
    #[getter]
    fn step_index(&self) -> usize {
        self.inner.step_index()
    }
    /// `(position_error, angle_error, top_position_error, top_angle_error)` now.
    fn errors(&self) -> (f64, f64, f64, f64) {
        self.inner.errors()
    }
    /// The reference states, (samples, n_states).
    fn reference_states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.inner.setup().task.reference().states)
    }
    /// The reference inputs (inverse statics), (samples, n_cables), m.
    fn reference_inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.inner.setup().task.reference_inputs())
    }
    /// An RGB frame, (height, width, 3) uint8; `inset` as the `render_inset` option
    /// (default: its default).
    #[pyo3(signature = (width = 480, height = 480, inset = None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        height: usize,
        inset: Option<bool>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        frame(py, &self.inner, width, height, inset)
    }
    /// Snapshot as JSON (pickling).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner.snapshot()).map_err(|e| value_error(e.to_string()))
    }
    /// Rebuild from [`PyBendTask::to_json`].
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let s: Snapshot = serde_json::from_str(text).map_err(|e| value_error(e.to_string()))?;
        Ok(Self {
            inner: BendTask::from_snapshot(s, None).map_err(to_py)?,
        })
    }
}

/// N bending episodes stepped together in Rust (the native vector environment's core), large
/// batches split across cores (`batch`). Truncation after `max_episode_steps` is counted
/// here; the autoreset is driven from Python.
#[pyclass(name = "BendTaskBatch", module = "ultraspine._core")]
pub struct PyBendTaskBatch {
    envs: Vec<BendTask>,
    max_episode_steps: Option<u64>,
    workers: Workers,
}

/// The workers of a batch of `setup`'s environments on `num_threads` threads (see
/// [`Workers::new`]).
fn batch_workers(setup: &Setup, num_threads: Option<isize>) -> PyResult<Workers> {
    let work = setup.task.params().control_substeps as usize * setup.n_states;
    Workers::new(num_threads, work).map_err(value_error)
}

#[pymethods]
impl PyBendTaskBatch {
    /// `BendTaskBatch(num_envs, max_episode_steps, model, options="{}", num_threads=None)`,
    /// the options as for `BendTask`. `num_threads`: None steps large batches on rayon's
    /// global pool (one thread per core, or `RAYON_NUM_THREADS`), 1 on the calling thread
    /// only, n on a pool of n threads of the batch's own. The results are the same bits
    /// whatever the thread count.
    #[new]
    #[pyo3(signature = (num_envs, max_episode_steps, model, options = "{}", num_threads = None))]
    fn new(
        num_envs: usize,
        max_episode_steps: Option<u64>,
        model: &str,
        options: &str,
        num_threads: Option<isize>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(value_error("num_envs must be at least 1"));
        }
        let setup = setup_from_options(model, options)?;
        let workers = batch_workers(&setup, num_threads)?;
        let first = BendTask::new(setup).map_err(to_py)?;
        Ok(Self {
            envs: vec![first; num_envs],
            max_episode_steps,
            workers,
        })
    }

    /// The thread count asked for at construction (None: rayon's global pool).
    #[getter]
    fn num_threads(&self) -> Option<usize> {
        self.workers.requested()
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }
    /// Sizes, timing and bounds of the task.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        setup_info(py, self.envs[0].setup())
    }
    /// `(low, high)` of one environment's observation box.
    fn observation_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        bounds(py, self.envs[0].setup().observation_bounds())
    }
    /// `(low, high)` of one environment's action box.
    fn action_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        bounds(py, self.envs[0].setup().action_bounds())
    }

    /// Reset the environments where `mask` is true (all without a mask) to the rows of
    /// `initial_states` (default: the task's) with noise seeds `noise_seeds`; returns every
    /// environment's observation, (num_envs, obs_dim).
    #[pyo3(signature = (noise_seeds, mask = None, initial_states = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        noise_seeds: PyReadonlyArray1<'_, u64>,
        mask: Option<PyReadonlyArray1<'_, bool>>,
        initial_states: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.envs.len();
        let seeds: Vec<u64> = noise_seeds.as_array().iter().copied().collect();
        if seeds.len() != n {
            return Err(value_error(format!(
                "noise_seeds has length {}, expected {n}",
                seeds.len()
            )));
        }
        let mask: Vec<bool> = match mask {
            Some(m) => m.as_array().iter().copied().collect(),
            None => vec![true; n],
        };
        if mask.len() != n {
            return Err(value_error(format!("mask has length {}, expected {n}", mask.len())));
        }
        let states = initial_states.map(|a| a.as_array().to_owned());
        if let Some(s) = &states
            && s.shape() != [n, self.envs[0].setup().n_states]
        {
            return Err(value_error(format!("initial_states has shape {:?}", s.shape())));
        }
        // Check everything before changing anything.
        if let Some(s) = &states {
            let model = self.envs[0].spine().model();
            for i in (0..n).filter(|&i| mask[i]) {
                let row: Vec<f64> = s.row(i).iter().copied().collect();
                model.check_state(&row).map_err(to_py)?;
            }
        }
        for i in (0..n).filter(|&i| mask[i]) {
            let row: Option<Vec<f64>> = states.as_ref().map(|s| s.row(i).iter().copied().collect());
            self.envs[i].reset(row.as_deref(), seeds[i]).map_err(to_py)?;
        }
        self.observations(py)
    }

    /// Every environment's observation, (num_envs, obs_dim).
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let d = self.envs[0].setup().obs_dim;
        let mut obs = vec![0.0f32; self.envs.len() * d];
        for (i, e) in self.envs.iter().enumerate() {
            e.observe(&mut obs[i * d..(i + 1) * d]);
        }
        Ok(Array2::from_shape_vec((self.envs.len(), d), obs)
            .map_err(|e| value_error(e.to_string()))?
            .into_pyarray(py))
    }

    /// Step every environment not in `skip` with its row of `actions` (num_envs, n_cables),
    /// the GIL released. Returns `(obs, rewards, terminated, truncated, components)` where
    /// components is a dict of arrays (reward terms, errors, clipped counts, termination codes);
    /// skipped environments report zeros and False.
    #[pyo3(signature = (actions, skip = None))]
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'_, f32>,
        skip: Option<PyReadonlyArray1<'_, bool>>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let n = self.envs.len();
        let setup = self.envs[0].setup().clone();
        let (m, d) = (setup.n_cables, setup.obs_dim);
        let a = actions.as_array();
        if a.shape() != [n, m] {
            return Err(value_error(format!(
                "actions have shape {:?}, expected ({n}, {m})",
                a.shape()
            )));
        }
        let flat: Vec<f32> = match actions.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => a.iter().copied().collect(),
        };
        let skip: Vec<bool> = match skip {
            Some(s) => s.as_array().iter().copied().collect(),
            None => vec![false; n],
        };
        if skip.len() != n {
            return Err(value_error(format!("skip has length {}, expected {n}", skip.len())));
        }
        for i in (0..n).filter(|&i| !skip[i]) {
            BendTask::check_action(&flat[i * m..(i + 1) * m]).map_err(|b| bad_action(b.index, b.value, Some(i)))?;
        }
        let limit = self.max_episode_steps;
        let (envs, workers) = (&mut self.envs, &self.workers);
        let out = py.detach(move || {
            let mut o = BatchOut::new(n, d);
            let outcomes = workers.step(envs, &flat, m, &skip, limit, &mut o.obs, d);
            for (i, outcome) in outcomes.iter().enumerate() {
                if let Some((r, truncated)) = outcome {
                    o.record(i, r, *truncated);
                }
            }
            o
        });
        out.into_py(py, n, d)
    }

    /// One environment's RGB frame, (height, width, 3) uint8; `inset` as for `BendTask`.
    #[pyo3(signature = (index = 0, width = 480, height = 480, inset = None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        width: usize,
        height: usize,
        inset: Option<bool>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let e = self
            .envs
            .get(index)
            .ok_or_else(|| value_error(format!("index {index} out of range")))?;
        frame(py, e, width, height, inset)
    }

    /// Snapshot of every environment as JSON (pickling).
    fn to_json(&self) -> PyResult<String> {
        let s = BatchSnapshot {
            max_episode_steps: self.max_episode_steps,
            num_threads: self.workers.requested(),
            envs: self.envs.iter().map(BendTask::snapshot).collect(),
        };
        serde_json::to_string(&s).map_err(|e| value_error(e.to_string()))
    }
    /// Rebuild from [`PyBendTaskBatch::to_json`].
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let s: BatchSnapshot = serde_json::from_str(text).map_err(|e| value_error(e.to_string()))?;
        let mut envs = Vec::with_capacity(s.envs.len());
        let mut setup: Option<Arc<Setup>> = None;
        for snap in s.envs {
            let e = BendTask::from_snapshot(snap, setup.clone()).map_err(to_py)?;
            setup = Some(e.setup().clone());
            envs.push(e);
        }
        if envs.is_empty() {
            return Err(value_error("empty batch snapshot"));
        }
        let workers = batch_workers(envs[0].setup(), s.num_threads.map(|n| n as isize))?;
        Ok(Self {
            envs,
            max_episode_steps: s.max_episode_steps,
            workers,
        })
    }
}

#[derive(Serialize, Deserialize)]
struct BatchSnapshot {
    max_episode_steps: Option<u64>,
    /// Absent in snapshots from before threads could be chosen: the global pool.
    #[serde(default)]
    num_threads: Option<usize>,
    envs: Vec<Snapshot>,
}

struct BatchOut {
    obs: Vec<f32>,
    reward: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    /// One column per [`bend::METRIC_INFO_KEYS`] entry.
    metrics: [Vec<f64>; bend::METRIC_INFO_KEYS.len()],
    clipped: Vec<u32>,
    reason: Vec<u8>,
}

impl BatchOut {
    fn new(n: usize, d: usize) -> Self {
        Self {
            obs: vec![0.0; n * d],
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            metrics: std::array::from_fn(|_| vec![0.0; n]),
            clipped: vec![0; n],
            reason: vec![0; n],
        }
    }

    fn record(&mut self, i: usize, r: &StepReport, truncated: bool) {
        self.reward[i] = r.reward;
        self.terminated[i] = r.terminated;
        self.truncated[i] = truncated;
        for (column, value) in self.metrics.iter_mut().zip(r.metrics()) {
            column[i] = value;
        }
        self.clipped[i] = r.clipped;
        self.reason[i] = r.reason.map_or(0, bend::Termination::code);
    }

    #[allow(clippy::type_complexity)]
    fn into_py<'py>(
        self,
        py: Python<'py>,
        n: usize,
        d: usize,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let c = PyDict::new(py);
        for (key, column) in bend::METRIC_INFO_KEYS.into_iter().zip(self.metrics) {
            c.set_item(key, column.into_pyarray(py))?;
        }
        c.set_item(bend::CLIPPED_INFO_KEY, self.clipped.into_pyarray(py))?;
        c.set_item(bend::TERMINATION_CODE_INFO_KEY, self.reason.into_pyarray(py))?;
        let obs = Array2::from_shape_vec((n, d), self.obs)
            .map_err(|e| value_error(e.to_string()))?
            .into_pyarray(py);
        Ok((
            obs,
            self.reward.into_pyarray(py),
            self.terminated.into_pyarray(py),
            self.truncated.into_pyarray(py),
            c,
        ))
    }
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Simulator>()?;
    m.add_class::<PyBendTask>()?;
    m.add_class::<PyBendTaskBatch>()?;
    m.add_class::<policies::Controller>()?;
    m.add_class::<mlp::PyMlpPolicy>()?;
    m.add_class::<layout::PyStateLayout>()?;
    m.add_function(wrap_pyfunction!(policies::controller_config, m)?)?;
    m.add_function(wrap_pyfunction!(policies::published_figures, m)?)?;
    m.add_function(wrap_pyfunction!(policies::controller_presets, m)?)?;
    m.add_function(wrap_pyfunction!(bench::run_episode, m)?)?;
    m.add_function(wrap_pyfunction!(bench::summarize_episodes, m)?)?;
    m.add_function(wrap_pyfunction!(bench::metrics_of_trajectory, m)?)?;
    errors::register(m)?;
    m.add("TENSION_SCALE", render::TENSION_SCALE)?;
    m.add("ENV_DEFAULTS", EnvOptions::defaults_json())?;
    m.add("MAX_TASK_VERTEBRAE", options::MAX_TASK_VERTEBRAE)?;
    m.add("POLICY_NAMES", ultraspine_controllers::POLICY_NAMES.to_vec())?;
    m.add(
        "TERMINATION_REASONS",
        bend::Termination::ALL.map(bend::Termination::as_str).to_vec(),
    )?;
    m.add("INFO_KEYS", bend::info_keys())?;
    // The default timing's episode length (the registered environments' `max_episode_steps`).
    m.add("EPISODE_STEPS", TaskName::Bend2d.episode_steps(1).map_err(to_py)?)?;
    m.add("TASKS", TaskName::ALL.iter().map(|t| t.as_str()).collect::<Vec<_>>())?;
    m.add(
        "PARAMETERS",
        bend::Parameter::ALL.iter().map(|(_, n)| *n).collect::<Vec<_>>(),
    )?;
    Ok(())
}
