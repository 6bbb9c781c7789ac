//! The benchmark's episodes as Python functions. Every kind of policy (built-in, C-ABI plugin,
//! Python object such as a stable-baselines3 model) runs through the controllers crate's
//! runner, so the plant, the timing of `act` and the metrics are the same code whichever face
//! runs the policy; Python only schedules and writes files.

use std::sync::Arc;
use std::time::Instant;

use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use ultraspine_controllers::{
    Action, ControlError, Diagnostics, Metrics, Observation, Policy, RunError, RunOptions, compute_metrics,
    policy_by_name, run_episode_on_plant, summarize,
};
use ultraspine_core::{SpineParams, Task, TaskName};
use ultraspine_plugin::PluginPolicy;

use crate::bend::{Parameter, Setup, params_with, shared_task_with};
use crate::errors::{control_to_py, plugin_to_py, to_py, value_error};
use crate::mlp::{Mlp, PyMlpPolicy};
use crate::{PyBendTask, rows};

/// The overrides of a `params` dict (parameter name → value, see [`Parameter`]); `what`
/// names the argument in errors.
fn overrides(what: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(Parameter, f64)>> {
    let mut out = Vec::new();
    if let Some(d) = params {
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let Some(&(parameter, _)) = Parameter::ALL.iter().find(|(_, n)| *n == key) else {
                let known: Vec<&str> = Parameter::ALL.iter().map(|(_, n)| *n).collect();
                return Err(value_error(format!(
                    "{what}: unknown model parameter `{key}` (known: {})",
                    known.join(", ")
                )));
            };
            let value: f64 = v
                .extract()
                .map_err(|_| value_error(format!("{what}: model parameter `{key}` must be a number")))?;
            out.push((parameter, value));
        }
    }
    Ok(out)
}

/// `base` with `extra` on top (an entry of `extra` replaces `base`'s for the same parameter).
fn merged(base: &[(Parameter, f64)], extra: &[(Parameter, f64)]) -> Vec<(Parameter, f64)> {
    let mut out: Vec<(Parameter, f64)> = base
        .iter()
        .filter(|(p, _)| !extra.iter().any(|(q, _)| q == p))
        .copied()
        .collect();
    out.extend_from_slice(extra);
    out.sort_by_key(|(p, _)| *p);
    out
}

/// The task `name` with `vertebrae` (3D) and the overrides of `params` (a dict of
/// parameter name → value, see [`Parameter`]), built once per process.
pub fn bench_task(name: &str, vertebrae: usize, params: Option<&Bound<'_, PyDict>>) -> PyResult<Arc<Task>> {
    let name: TaskName = name.parse().map_err(to_py)?;
    shared_task_with(name, vertebrae, &overrides("params", params)?).map_err(to_py)
}

/// Where an [`ObservingPolicy`]'s actions come from.
enum Actor {
    /// A Python object's `act(obs)`, called back with the GIL.
    Python(Py<PyAny>),
    /// A learned MLP evaluated in Rust ([`Mlp`]): no call back into Python, the same bits on
    /// every CPU.
    Mlp(Box<Mlp>),
}

/// A policy that sees the Gymnasium observation of `setup` (state, reference samples ahead,
/// previous action, as float32) and answers in the environment's action units: a Python
/// object with `reset(seed)` and `act(obs) -> action`, or a learned MLP evaluated in Rust.
/// The action is clipped into the action box exactly as `BendTask.step` does, so a policy
/// scores the same here as in the environment. An exception in a Python `reset` or `act` ends
/// the episode and is raised again, unchanged, to the caller.
struct ObservingPolicy {
    actor: Actor,
    name: String,
    setup: Arc<Setup>,
    prev_action: Vec<f64>,
    obs: Vec<f32>,
    rest_lengths: Vec<f64>,
    clipped: u64,
    error: Option<PyErr>,
}

impl ObservingPolicy {
    fn new(actor: Actor, name: String, setup: Arc<Setup>) -> Self {
        Self {
            actor,
            name,
            prev_action: vec![0.0; setup.n_cables],
            obs: vec![0.0; setup.obs_dim],
            rest_lengths: vec![0.0; setup.n_cables],
            setup,
            clipped: 0,
            error: None,
        }
    }

    fn fail(&mut self, step: usize, message: String, error: Option<PyErr>) -> ControlError {
        self.error = error;
        ControlError::External {
            policy: self.name.clone(),
            step,
            message,
        }
    }

    /// The actor's action for `self.obs`: the message and the Python exception, if any, on
    /// failure.
    fn call_actor(&self) -> Result<Vec<f32>, (String, Option<PyErr>)> {
        match &self.actor {
            Actor::Python(object) => Python::attach(|py| {
                let obs = PyArray1::from_slice(py, &self.obs);
                let out = object.bind(py).call_method1("act", (obs,))?;
                let np = py.import("numpy")?;
                let a = np
                    .call_method1("asarray", (out, "float32"))?
                    .call_method1("reshape", (-1,))?;
                let a = a.cast_into::<PyArray1<f32>>()?;
                Ok(a.readonly().as_array().to_vec())
            })
            .map_err(|e: PyErr| (format!("act raised {e}"), Some(e))),
            Actor::Mlp(mlp) => {
                let obs: Vec<f64> = self.obs.iter().map(|&o| f64::from(o)).collect();
                let mut action = vec![0.0; mlp.action_dim()];
                mlp.act(&obs, &mut action).map_err(|e| (e.to_string(), None))?;
                // Rounded once, as the Python object path rounds what `act` returns.
                Ok(action.iter().map(|&a| a as f32).collect())
            }
        }
    }
}

impl Policy for ObservingPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.setup.initial_action(&mut self.prev_action);
        self.clipped = 0;
        self.error = match &self.actor {
            Actor::Python(object) => Python::attach(|py| object.bind(py).call_method1("reset", (seed,)).err()),
            Actor::Mlp(_) => None,
        };
    }

    fn act(&mut self, obs: &Observation<'_>) -> Result<Action, ControlError> {
        let t0 = Instant::now();
        if let Some(e) = self.error.take() {
            let message = format!("reset raised {e}");
            return Err(self.fail(obs.step, message, Some(e)));
        }
        obs.validate()?;
        self.setup
            .observe(obs.state, obs.step, &self.prev_action, &mut self.obs);
        let action = match self.call_actor() {
            Ok(a) => a,
            Err((message, e)) => return Err(self.fail(obs.step, message, e)),
        };
        let m = self.setup.n_cables;
        if action.len() != m {
            let message = format!("act returned {} values, expected {m} (one per cable)", action.len());
            return Err(self.fail(obs.step, message, None));
        }
        if let Some(j) = action.iter().position(|a| !a.is_finite()) {
            let message = format!("act returned a non-finite action: entry {j} is {}", action[j]);
            return Err(self.fail(obs.step, message, None));
        }
        let (clipped, _) = self
            .setup
            .apply_action(obs.step, &action, &mut self.prev_action, &mut self.rest_lengths);
        self.clipped += u64::from(clipped);
        Ok(Action {
            rest_lengths: self.rest_lengths.clone(),
            diagnostics: Diagnostics::trivial(t0.elapsed().as_secs_f64()),
        })
    }
}

/// The policy behind a `policy` argument: a built-in name, `plugin:PATH`, or a policy that
/// observes like the environments (a Python object or an `MlpPolicy`).
enum EpisodePolicy {
    Native(Box<dyn Policy>),
    Observing(Box<ObservingPolicy>),
}

impl EpisodePolicy {
    fn policy(&mut self) -> &mut dyn Policy {
        match self {
            Self::Native(p) => p.as_mut(),
            Self::Observing(p) => p.as_mut(),
        }
    }
}

fn resolve(
    policy: &Bound<'_, PyAny>,
    task: &Arc<Task>,
    observer: Option<PyRef<'_, PyBendTask>>,
    name: Option<String>,
) -> PyResult<EpisodePolicy> {
    if let Ok(spec) = policy.cast::<PyString>() {
        let spec = spec.to_str()?;
        if let Some(path) = spec.strip_prefix("plugin:") {
            let p = PluginPolicy::load(std::path::Path::new(path), task).map_err(plugin_to_py)?;
            return Ok(EpisodePolicy::Native(Box::new(p)));
        }
        return Ok(EpisodePolicy::Native(
            policy_by_name(spec, task).map_err(control_to_py)?,
        ));
    }
    let mlp = policy.cast::<PyMlpPolicy>().ok().map(|p| p.get());
    if mlp.is_none() {
        for method in ["reset", "act"] {
            if !policy.hasattr(method)? {
                return Err(value_error(format!(
                    "a policy object needs reset(seed) and act(obs); {} has no `{method}`",
                    policy.get_type().name()?
                )));
            }
        }
    }
    let observer = observer.ok_or_else(|| {
        value_error("a Python or MlpPolicy policy needs `observer`: a BendTask giving its observation and action units")
    })?;
    let base = observer.inner.setup();
    if base.config.task != task.name().as_str() {
        return Err(value_error(format!(
            "the observer is a `{}` task, the episode runs `{}`",
            base.config.task,
            task.name().as_str()
        )));
    }
    let setup = Arc::new(Setup::for_task(base.config.clone(), task.clone()));
    let (actor, default_name) = match mlp {
        Some(m) => {
            if m.inner.observation_dim() != setup.obs_dim || m.inner.action_dim() != setup.n_cables {
                return Err(value_error(format!(
                    "MlpPolicy `{}` takes observations ({},) and gives actions ({},); task {} has observations \
                     ({},) and actions ({},)",
                    m.name,
                    m.inner.observation_dim(),
                    m.inner.action_dim(),
                    task.name().as_str(),
                    setup.obs_dim,
                    setup.n_cables
                )));
            }
            (Actor::Mlp(Box::new(m.inner.clone())), m.name.clone())
        }
        None => (
            Actor::Python(policy.clone().unbind()),
            policy.get_type().name()?.to_string(),
        ),
    };
    let name = name.unwrap_or(default_name);
    Ok(EpisodePolicy::Observing(Box::new(ObservingPolicy::new(
        actor, name, setup,
    ))))
}

/// Raise the Python exception behind a failed episode, with a note saying where it happened.
fn episode_error(py: Python<'_>, e: RunError, stored: Option<PyErr>) -> PyErr {
    let (err, note) = match e {
        RunError::Policy { step, source } => {
            let policy_name = match &source {
                ControlError::External { policy, .. } => policy.clone(),
                _ => String::new(),
            };
            match stored {
                Some(original) => (
                    original,
                    format!("raised by policy `{policy_name}` at control step {step}"),
                ),
                None => (control_to_py(source), format!("at control step {step}")),
            }
        }
        RunError::Plant { step, source } => (to_py(source), format!("the plant failed at control step {step}")),
        RunError::Stopped { step } => (
            stored.unwrap_or_else(|| PyKeyboardInterrupt::new_err("episode interrupted")),
            format!("stopped after control step {step}"),
        ),
    };
    // add_note exists from Python 3.11; older interpreters just get the exception as it is.
    let _ = err.value(py).call_method1("add_note", (note,));
    err
}

/// Run one episode of `policy` on `task` through the controllers crate's runner and return
/// its metrics (JSON of `Metrics`) and trajectories.
///
/// `policy`: a built-in name (`smoothing-mpc`, `reference-mpc`, `feedforward`,
/// `zero-change`), `"plugin:PATH"`, an `MlpPolicy` (evaluated in Rust, without calling back
/// into Python), or an object with `reset(seed)` and `act(obs)` (for these two,
/// `observer`, a `BendTask` of the same task, defines its observation and action units, and
/// `name` its reported name). `noise_seed`: the §8 noise with that seed (None: none).
/// `params`: model parameters to vary (`stiffness`, `damping`, `node_mass`) in the plant and
/// in the model the policies and reference inputs are built on; `plant_params` only in the
/// plant (a robot that is not the model), `model_params` only in the model (each on top of
/// `params`). `progress`:
/// called with the number of control steps done every `progress_every` steps (and at the
/// end), with the GIL, outside the timed `act`; Ctrl-C stops the episode there.
///
/// Returns a dict: `metrics_json`, `states` (T+1, n), `inputs` (T, m), `references` (T+1, n),
/// `reference_inputs` (T, m), `act_times_s` (T,), `iterations` (T,), `fallback` (T,),
/// `status` (T strings), `clipped_actions`, `control_period_s`.
#[pyfunction]
#[pyo3(signature = (task, policy, *, vertebrae = 3, noise_seed = None, policy_seed = 0, steps = None,
    params = None, observer = None, name = None, progress = None, progress_every = 10, plant_params = None,
    model_params = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_episode<'py>(
    py: Python<'py>,
    task: &str,
    policy: &Bound<'py, PyAny>,
    vertebrae: usize,
    noise_seed: Option<u64>,
    policy_seed: u64,
    steps: Option<usize>,
    params: Option<&Bound<'py, PyDict>>,
    observer: Option<PyRef<'py, PyBendTask>>,
    name: Option<String>,
    progress: Option<Py<PyAny>>,
    progress_every: usize,
    plant_params: Option<&Bound<'py, PyDict>>,
    model_params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let task_name: TaskName = task.parse().map_err(to_py)?;
    let both = overrides("params", params)?;
    let model_over = merged(&both, &overrides("model_params", model_params)?);
    let plant_over = merged(&both, &overrides("plant_params", plant_params)?);
    let task = shared_task_with(task_name, vertebrae, &model_over).map_err(to_py)?;
    // The plant is the task's model unless its parameters differ from the model's.
    let plant: SpineParams = if plant_over == model_over {
        task.params().clone()
    } else {
        params_with(task_name, vertebrae, &plant_over).map_err(to_py)?
    };
    if let Some(s) = steps
        && (s == 0 || s > task.steps())
    {
        return Err(value_error(format!("steps must be in 1..={}, got {s}", task.steps())));
    }
    let mut any = resolve(policy, &task, observer, name)?;
    let options = RunOptions {
        noise_seed,
        policy_seed,
        steps,
        ..Default::default()
    };
    let every = progress_every.max(1);
    let total = steps.unwrap_or(task.steps());
    let mut hook_error: Option<PyErr> = None;
    let (result, mut any) = py.detach(|| {
        let mut after_step = |done: usize| {
            if !done.is_multiple_of(every) && done != total {
                return true;
            }
            Python::attach(|py| {
                let r = py.check_signals().and_then(|()| match &progress {
                    Some(cb) => cb.bind(py).call1((done,)).map(drop),
                    None => Ok(()),
                });
                match r {
                    Ok(()) => true,
                    Err(e) => {
                        hook_error = Some(e);
                        false
                    }
                }
            })
        };
        let r = run_episode_on_plant(&task, &plant, any.policy(), &options, &mut after_step);
        (r, any)
    });
    let (stored, clipped) = match &mut any {
        EpisodePolicy::Observing(p) => (p.error.take(), p.clipped),
        EpisodePolicy::Native(_) => (None, 0),
    };
    let episode = result.map_err(|e| episode_error(py, e, hook_error.or(stored)))?;
    let t = episode.inputs.len();
    let d = PyDict::new(py);
    let metrics = serde_json::to_string(&episode.metrics).map_err(|e| value_error(e.to_string()))?;
    d.set_item("metrics_json", metrics)?;
    d.set_item("states", rows(py, &episode.states)?)?;
    d.set_item("inputs", rows(py, &episode.inputs)?)?;
    d.set_item("position_errors_m", rows(py, &episode.errors.position_m)?)?;
    d.set_item("angle_errors_rad", rows(py, &episode.errors.angle_rad)?)?;
    d.set_item("references", rows(py, &task.reference().states[..=t])?)?;
    let ref_inputs: Vec<Vec<f64>> = (0..t).map(|k| task.reference_input(k).to_vec()).collect();
    d.set_item("reference_inputs", rows(py, &ref_inputs)?)?;
    d.set_item("act_times_s", episode.act_times_s.clone().into_pyarray(py))?;
    let it: Vec<u32> = episode.diagnostics.iter().map(|g| g.iterations).collect();
    d.set_item("iterations", it.into_pyarray(py))?;
    let fb: Vec<bool> = episode.diagnostics.iter().map(|g| g.fallback).collect();
    d.set_item("fallback", fb.into_pyarray(py))?;
    let status: Vec<String> = episode
        .diagnostics
        .iter()
        .map(|g| serde_json::to_value(g.status).map_or_else(|_| String::new(), |v| v.as_str().unwrap_or("").into()))
        .collect();
    d.set_item("status", status)?;
    d.set_item("clipped_actions", clipped)?;
    d.set_item("control_period_s", task.control_period())?;
    Ok(d)
}

/// Summarise episodes of one policy on one task (the controllers crate's `summarize`): each
/// episode's `metrics_json` and `act_times_s`, run with seeds `seed`, `seed + 1`, ...
/// Returns the summary as JSON.
#[pyfunction]
#[pyo3(name = "summarize")]
pub fn summarize_episodes(
    seed: u64,
    metrics_json: Vec<String>,
    act_times_s: Vec<PyReadonlyArray1<'_, f64>>,
) -> PyResult<String> {
    if metrics_json.len() != act_times_s.len() {
        return Err(value_error(format!(
            "{} metrics for {} act-time arrays",
            metrics_json.len(),
            act_times_s.len()
        )));
    }
    let metrics: Vec<Metrics> = metrics_json
        .iter()
        .enumerate()
        .map(|(i, s)| serde_json::from_str(s).map_err(|e| value_error(format!("metrics of episode {i}: {e}"))))
        .collect::<PyResult<_>>()?;
    let times: Vec<Vec<f64>> = act_times_s.iter().map(|a| a.as_array().to_vec()).collect();
    let pairs: Vec<(&Metrics, &[f64])> = metrics.iter().zip(&times).map(|(m, t)| (m, t.as_slice())).collect();
    let summary = summarize(seed, &pairs).map_err(|e| PyValueError::new_err(e.to_string()))?;
    serde_json::to_string(&summary).map_err(|e| value_error(e.to_string()))
}

/// Metrics (JSON) of a trajectory recorded elsewhere (another simulator, an FMU, a robot
/// log): `states` (T+1, n) from the task's initial state, `inputs` (T, m) the applied rest
/// lengths, `act_times_s` (T,) — the controllers crate's `compute_metrics`.
#[pyfunction]
#[pyo3(name = "compute_metrics", signature = (task, policy, states, inputs, act_times_s, *, vertebrae = 3,
    noise_seed = None, params = None))]
#[allow(clippy::too_many_arguments)]
pub fn metrics_of_trajectory(
    task: &str,
    policy: &str,
    states: PyReadonlyArray2<'_, f64>,
    inputs: PyReadonlyArray2<'_, f64>,
    act_times_s: PyReadonlyArray1<'_, f64>,
    vertebrae: usize,
    noise_seed: Option<u64>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let task = bench_task(task, vertebrae, params)?;
    let (n, m) = (task.params().n_states(), task.params().n_cables());
    let s = states.as_array();
    let u = inputs.as_array();
    let t = u.shape()[0];
    if s.shape() != [t + 1, n] || u.shape()[1] != m || act_times_s.len()? != t {
        return Err(value_error(format!(
            "expected states ({}, {n}), inputs ({t}, {m}) and act_times_s ({t},); got {:?}, {:?}, ({},)",
            t + 1,
            s.shape(),
            u.shape(),
            act_times_s.len()?
        )));
    }
    if t == 0 || t > task.steps() {
        return Err(value_error(format!(
            "the trajectory must have 1..={} steps, got {t}",
            task.steps()
        )));
    }
    let states: Vec<Vec<f64>> = s.rows().into_iter().map(|r| r.to_vec()).collect();
    let inputs: Vec<Vec<f64>> = u.rows().into_iter().map(|r| r.to_vec()).collect();
    if let Some((i, _)) = states
        .iter()
        .flatten()
        .chain(inputs.iter().flatten())
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Err(value_error(format!(
            "the trajectory has a non-finite value (flat index {i})"
        )));
    }
    let times = act_times_s.as_array().to_vec();
    let diagnostics: Vec<Diagnostics> = times.iter().map(|&a| Diagnostics::trivial(a)).collect();
    let options = RunOptions {
        noise_seed,
        steps: Some(t),
        ..Default::default()
    };
    let m = compute_metrics(&task, policy, &options, &states, &inputs, &diagnostics, &times);
    serde_json::to_string(&m).map_err(|e| value_error(e.to_string()))
}
