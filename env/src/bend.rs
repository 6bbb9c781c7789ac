//! The bending task as a learning problem, in plain Rust: action mapping, observation, reward
//! terms and termination. No Python types here; `lib.rs` converts at the boundary.

use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::{Arc, Mutex, OnceLock};

use serde::{Deserialize, Serialize};
use ultraspine_core::{DivergenceCause, ModelKind, Spine, SpineError, SpineParams, StateLayout, Task, TaskName};

/// Limits of the state part of the observation box: positions (m), angles (rad), velocities
/// (m/s, rad/s). A state outside them ends the episode (`out_of_bounds`).
pub const POSITION_LIMIT: f64 = 1.0;
/// Angle limit, rad.
pub const ANGLE_LIMIT: f64 = PI;
/// Velocity limit, m/s and rad/s (or twice the reference's largest velocity, if larger).
pub const VELOCITY_LIMIT: f64 = 20.0;

/// The per-step info entries that are numbers of a [`StepReport`] ([`StepReport::metrics`]),
/// in that order: the reward terms and the tracking errors.
pub const METRIC_INFO_KEYS: [&str; 8] = [
    "reward_position",
    "reward_angle",
    "reward_action_rate",
    "reward_termination",
    "position_error",
    "angle_error",
    "top_position_error",
    "top_angle_error",
];
/// The info entry of the action components clipped in the step.
pub const CLIPPED_INFO_KEY: &str = "clipped_actions";
/// The vector env's info entry of the termination code ([`Termination::code`]); the single
/// environment has `termination_reason` ([`Termination::as_str`]) instead.
pub const TERMINATION_CODE_INFO_KEY: &str = "termination_code";

/// Every numeric per-step info entry, as the vector env returns them (one array each).
pub fn info_keys() -> Vec<&'static str> {
    METRIC_INFO_KEYS
        .into_iter()
        .chain([CLIPPED_INFO_KEY, TERMINATION_CODE_INFO_KEY])
        .collect()
}

/// Why an episode terminated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Termination {
    /// Still running.
    None,
    /// Two vertebrae came closer than the collision distance.
    Collision,
    /// A 3D vertebra reached the Euler-angle singularity.
    EulerSingularity,
    /// The integration produced a non-finite state.
    NonFiniteState,
    /// The state left the observation box.
    OutOfBounds,
}

impl Termination {
    /// The name used in `info["termination_reason"]`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::None => "",
            Self::Collision => "collision",
            Self::EulerSingularity => "euler_singularity",
            Self::NonFiniteState => "non_finite_state",
            Self::OutOfBounds => "out_of_bounds",
        }
    }
    /// Every termination, in the order of [`Self::code`].
    pub const ALL: [Self; 5] = [
        Self::None,
        Self::Collision,
        Self::EulerSingularity,
        Self::NonFiniteState,
        Self::OutOfBounds,
    ];

    /// A small integer code (0 = none), for batched infos.
    pub fn code(self) -> u8 {
        match self {
            Self::None => 0,
            Self::Collision => 1,
            Self::EulerSingularity => 2,
            Self::NonFiniteState => 3,
            Self::OutOfBounds => 4,
        }
    }
}

/// Everything the user chooses (the environment kwargs that reach Rust).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Task name (`bend2d`, `bend3d-paper`, ...).
    pub task: String,
    /// Moving vertebrae (3D tasks).
    pub vertebrae: usize,
    /// The §8 state disturbance.
    pub noise: bool,
    /// Units of the action.
    pub action_mode: ActionMode,
    /// Rest-length correction of a full residual action, m (`ActionMode::Residual`).
    pub residual_scale: f64,
    /// Half-width of the rest-length range around the reference inputs' span, m.
    pub action_margin: f64,
    /// Reference samples ahead of the current step included in the observation.
    pub lookahead: Vec<usize>,
    /// Reference inputs (inverse-statics rest lengths) ahead of the current step included in
    /// the observation, in the action box's units.
    pub input_lookahead: Vec<usize>,
    /// Weight of the mean position error, 1/m.
    pub position_weight: f64,
    /// Weight of the mean bending-angle error, 1/rad.
    pub angle_weight: f64,
    /// Weight of the mean squared change of the normalised action.
    pub action_rate_weight: f64,
    /// Reward subtracted once when an episode terminates.
    pub termination_penalty: f64,
    /// Minimum distance between the legs of two vertebrae, m.
    pub collision_distance: f64,
}

/// Units of the action.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActionMode {
    /// [-1, 1] across each cable's rest-length range.
    #[default]
    Normalized,
    /// Rest lengths in metres.
    Metres,
    /// [-1, 1] scaling a correction of ±`residual_scale` around the task's inverse-statics
    /// reference input at the current step (a zero action is the feedforward policy).
    Residual,
}

impl ActionMode {
    /// Whether actions live in [-1, 1] (normalised and residual).
    pub fn unit_box(self) -> bool {
        self != Self::Metres
    }
}

/// What a configuration derives once: the task, the action bounds, the sizes.
#[derive(Debug)]
pub struct Setup {
    /// The configuration.
    pub config: Config,
    /// The task (its params carry the noise switch).
    pub task: Arc<Task>,
    /// Lowest rest length of every cable, m.
    pub low: Vec<f64>,
    /// Highest rest length of every cable, m.
    pub high: Vec<f64>,
    /// State length.
    pub n_states: usize,
    /// Cable count.
    pub n_cables: usize,
    /// Moving vertebrae.
    pub n_bodies: usize,
    /// Observation length.
    pub obs_dim: usize,
    /// |limit| of every state entry (see [`Setup::state_limits`]).
    limits: Vec<f64>,
}

/// Model parameters a task may be varied in (see [`shared_task_with`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Parameter {
    /// Cable stiffness, N/m.
    Stiffness,
    /// Cable damping, N·s/m.
    Damping,
    /// Mass of every node, kg.
    NodeMass,
}

impl Parameter {
    /// Every parameter, with its name.
    pub const ALL: [(Self, &'static str); 3] = [
        (Self::Stiffness, "stiffness"),
        (Self::Damping, "damping"),
        (Self::NodeMass, "node_mass"),
    ];

    /// Set this parameter of `params` to `value` (validated later, with the params).
    pub fn set(self, params: &mut SpineParams, value: f64) {
        match self {
            Self::Stiffness => params.stiffness = value,
            Self::Damping => params.damping = value,
            Self::NodeMass => params.node_mass = value,
        }
    }
}

/// The model of task `name` with `overrides` applied, validated (the plant of a run whose
/// robot differs from the controllers' model; no task, so no inverse statics, is built).
pub fn params_with(
    name: TaskName,
    vertebrae: usize,
    overrides: &[(Parameter, f64)],
) -> Result<SpineParams, SpineError> {
    let mut p = shared_task(name, vertebrae)?.params().clone();
    for &(parameter, value) in overrides {
        parameter.set(&mut p, value);
    }
    p.validate()?;
    Ok(p)
}

/// Tasks by (name, moving vertebrae, parameter overrides as bit patterns, sorted).
type TaskKey = (TaskName, usize, Vec<(Parameter, u64)>);
type TaskCache = Mutex<HashMap<TaskKey, Arc<Task>>>;

fn task_cache() -> &'static TaskCache {
    static CACHE: OnceLock<TaskCache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The task of a name, built once per process (the inverse statics along the reference is
/// the expensive part) and shared.
pub fn shared_task(name: TaskName, vertebrae: usize) -> Result<Arc<Task>, SpineError> {
    shared_task_with(name, vertebrae, &[])
}

/// [`shared_task`] on a robot with some parameters changed (plant, reference inputs and the
/// controllers' model all use them), built once per process per distinct set of values.
pub fn shared_task_with(
    name: TaskName,
    vertebrae: usize,
    overrides: &[(Parameter, f64)],
) -> Result<Arc<Task>, SpineError> {
    let vertebrae = if name.model() == ModelKind::Spine2d {
        1
    } else {
        vertebrae
    };
    let mut bits: Vec<(Parameter, u64)> = overrides.iter().map(|(p, v)| (*p, v.to_bits())).collect();
    bits.sort_unstable();
    bits.dedup_by_key(|(p, _)| *p);
    let key = (name, vertebrae, bits);
    if let Some(t) = task_cache().lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return Ok(t.clone());
    }
    let task = if overrides.is_empty() {
        Task::new(name, vertebrae)?
    } else {
        let mut p = shared_task(name, vertebrae)?.params().clone();
        for &(parameter, value) in overrides {
            parameter.set(&mut p, value);
        }
        Task::with_params(name, p)?
    };
    let task = Arc::new(task);
    task_cache()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(key, task.clone());
    Ok(task)
}

impl Setup {
    /// Validate a configuration and derive the setup.
    pub fn new(config: Config) -> Result<Self, SpineError> {
        let bad = |field: &str, message: String| SpineError::InvalidParameter {
            field: field.into(),
            message,
        };
        let name: TaskName = config.task.parse()?;
        for (field, v) in [
            ("position_weight", config.position_weight),
            ("angle_weight", config.angle_weight),
            ("action_rate_weight", config.action_rate_weight),
            ("termination_penalty", config.termination_penalty),
            ("collision_distance", config.collision_distance),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, format!("must be finite and >= 0, got {v}")));
            }
        }
        if !(config.residual_scale.is_finite() && config.residual_scale > 0.0) {
            return Err(bad(
                "residual_scale",
                format!("must be finite and > 0, got {}", config.residual_scale),
            ));
        }
        if !(config.action_margin.is_finite() && config.action_margin > 0.0) {
            return Err(bad(
                "action_margin",
                format!("must be finite and > 0, got {}", config.action_margin),
            ));
        }
        let base = shared_task(name, config.vertebrae)?;
        Ok(Self::for_task(config, base))
    }

    /// The setup of a validated configuration on a given task (e.g. one of other model
    /// parameters, see [`crate::bench`]); `config.task` names it.
    pub fn for_task(config: Config, base: Arc<Task>) -> Self {
        let task = if config.noise {
            Arc::new((*base).clone().with_noise(true))
        } else {
            base
        };
        let n_cables = task.params().n_cables();
        let n_states = task.params().n_states();
        let mut low = vec![f64::INFINITY; n_cables];
        let mut high = vec![f64::NEG_INFINITY; n_cables];
        for u in task
            .reference_inputs()
            .iter()
            .map(Vec::as_slice)
            .chain(std::iter::once(task.initial_rest_lengths()))
        {
            for j in 0..n_cables {
                low[j] = low[j].min(u[j]);
                high[j] = high[j].max(u[j]);
            }
        }
        for j in 0..n_cables {
            low[j] -= config.action_margin;
            high[j] += config.action_margin;
            // The physical variant refuses rest lengths <= 0: keep a millimetre.
            low[j] = low[j].max(1e-3);
        }
        let layout = task.params().layout();
        let obs_dim = n_states * (1 + config.lookahead.len()) + n_cables * (1 + config.input_lookahead.len());
        let mut limits = state_limits(&layout);
        // Fast references (the paper timings turn at up to 49 rad/s) widen the velocity limits
        // to twice the reference's largest value.
        for (i, lim) in limits.iter_mut().enumerate() {
            if layout.is_velocity(i) {
                let peak = task.reference().states.iter().map(|x| x[i].abs()).fold(0.0, f64::max);
                *lim = lim.max(2.0 * peak);
            }
        }
        Self {
            limits,
            n_bodies: task.params().vertebrae,
            config,
            task,
            low,
            high,
            n_states,
            n_cables,
            obs_dim,
        }
    }

    /// Per-component bounds of the observation (state, reference samples, previous action).
    pub fn observation_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        let mut hi = Vec::with_capacity(self.obs_dim);
        for _ in 0..=self.config.lookahead.len() {
            hi.extend(self.state_limits().iter().map(|&v| v as f32));
        }
        let mut lo: Vec<f32> = hi.iter().map(|v| -v).collect();
        // Reference inputs ahead, then the previous action: each in the action box's units.
        for _ in 0..=self.config.input_lookahead.len() {
            if self.config.action_mode.unit_box() {
                lo.extend(std::iter::repeat_n(-1.0f32, self.n_cables));
                hi.extend(std::iter::repeat_n(1.0f32, self.n_cables));
            } else {
                lo.extend(self.low.iter().map(|&v| v as f32));
                hi.extend(self.high.iter().map(|&v| v as f32));
            }
        }
        (lo, hi)
    }

    /// Bounds of the action box in the configured units.
    pub fn action_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        if self.config.action_mode.unit_box() {
            (vec![-1.0; self.n_cables], vec![1.0; self.n_cables])
        } else {
            (
                self.low.iter().map(|&v| v as f32).collect(),
                self.high.iter().map(|&v| v as f32).collect(),
            )
        }
    }

    /// |limit| of every state entry: positions, angles, velocities.
    pub fn state_limits(&self) -> &[f64] {
        &self.limits
    }

    /// Rest lengths (m) of a normalised action component.
    fn to_metres(&self, j: usize, a: f64) -> f64 {
        let (lo, hi) = (self.low[j], self.high[j]);
        0.5 * (lo + hi) + 0.5 * (hi - lo) * a
    }

    /// Normalised value of a rest length (m).
    pub fn to_normalized(&self, j: usize, u: f64) -> f64 {
        let (lo, hi) = (self.low[j], self.high[j]);
        (2.0 * u - lo - hi) / (hi - lo)
    }

    /// The previous action at a reset: the task's initial rest lengths in the action units
    /// (residual: their offset from the reference input at step 0).
    pub fn initial_action(&self, prev_action: &mut [f64]) {
        let reference = self.task.reference_input(0);
        for (j, a) in prev_action.iter_mut().enumerate().take(self.n_cables) {
            let u = self.task.initial_rest_lengths()[j];
            *a = match self.config.action_mode {
                ActionMode::Normalized => self.to_normalized(j, u).clamp(-1.0, 1.0),
                ActionMode::Metres => u.clamp(self.low[j], self.high[j]),
                ActionMode::Residual => ((u - reference[j]) / self.config.residual_scale).clamp(-1.0, 1.0),
            };
        }
    }

    /// Turn a finite action for control step `k` (the configured units, length `n_cables`)
    /// into rest lengths (m): out-of-range entries are clipped into the action box (residual:
    /// into [-1, 1], then the rest length into the rest-length box). `prev_action` becomes
    /// the clipped action. Returns the clipped count (an entry clipped at either stage counts
    /// once) and the mean squared change of the normalised (residual: residual) action.
    pub fn apply_action(
        &self,
        k: usize,
        action: &[f32],
        prev_action: &mut [f64],
        rest_lengths: &mut [f64],
    ) -> (u32, f64) {
        let m = self.n_cables;
        let mode = self.config.action_mode;
        let reference = self.task.reference_input(k);
        let mut clipped = 0u32;
        let mut rate = 0.0;
        for j in 0..m {
            let a = f64::from(action[j]);
            let (lo, hi) = if mode.unit_box() {
                (-1.0, 1.0)
            } else {
                (self.low[j], self.high[j])
            };
            let c = a.clamp(lo, hi);
            let mut was_clipped = c != a;
            rest_lengths[j] = match mode {
                ActionMode::Normalized => self.to_metres(j, c),
                ActionMode::Metres => c,
                ActionMode::Residual => {
                    let u = reference[j] + self.config.residual_scale * c;
                    let inside = u.clamp(self.low[j], self.high[j]);
                    was_clipped |= inside != u;
                    inside
                }
            };
            clipped += u32::from(was_clipped);
            let (now, before) = match mode {
                ActionMode::Normalized | ActionMode::Residual => (c, prev_action[j]),
                ActionMode::Metres => (self.to_normalized(j, c), self.to_normalized(j, prev_action[j])),
            };
            rate += (now - before) * (now - before);
            prev_action[j] = c;
        }
        (clipped, rate / m as f64)
    }

    /// Write the observation of state `x` at step `k` after `prev_action` into `out` (length
    /// `obs_dim`): state, reference samples ahead, reference inputs ahead (normalised to the
    /// rest-length box, metres in metres mode), previous action; the state clipped into the
    /// observation box.
    pub fn observe(&self, x: &[f64], k: usize, prev_action: &[f64], out: &mut [f32]) {
        let limits = self.state_limits();
        let n = self.n_states;
        for i in 0..n {
            out[i] = x[i].clamp(-limits[i], limits[i]) as f32;
        }
        for (slot, &ahead) in self.config.lookahead.iter().enumerate() {
            let r = self.task.reference().state(k + ahead);
            let o = &mut out[n * (slot + 1)..n * (slot + 2)];
            for i in 0..n {
                o[i] = r[i].clamp(-limits[i], limits[i]) as f32;
            }
        }
        let m = self.n_cables;
        let mut at = n * (1 + self.config.lookahead.len());
        for &ahead in &self.config.input_lookahead {
            let u = self.task.reference_input(k + ahead);
            for j in 0..m {
                out[at + j] = if self.config.action_mode.unit_box() {
                    self.to_normalized(j, u[j]).clamp(-1.0, 1.0) as f32
                } else {
                    u[j] as f32
                };
            }
            at += m;
        }
        for j in 0..m {
            out[at + j] = prev_action[j] as f32;
        }
    }
}

/// |limit| of every state entry of `layout`: positions, angles, velocities.
fn state_limits(layout: &StateLayout) -> Vec<f64> {
    let mut limits = vec![VELOCITY_LIMIT; layout.state_len()];
    for b in 0..layout.vertebrae() {
        for i in layout.positions(b) {
            limits[i] = POSITION_LIMIT;
        }
        for i in layout.angles(b) {
            limits[i] = ANGLE_LIMIT;
        }
    }
    limits
}

/// A bad action entry (NaN or infinite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BadAction {
    /// Which component.
    pub index: usize,
    /// Its value.
    pub value: f32,
}

/// What one step reports besides the observation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// The total reward (sum of the four components).
    pub reward: f64,
    /// −w_p · mean position error.
    pub reward_position: f64,
    /// −w_a · mean angle error.
    pub reward_angle: f64,
    /// −w_r · mean squared change of the normalised action.
    pub reward_action_rate: f64,
    /// −penalty on the terminating step, else 0.
    pub reward_termination: f64,
    /// Mean over vertebrae of the centre's distance from the reference, m.
    pub position_error: f64,
    /// Mean over vertebrae of the bending-angle error, rad.
    pub angle_error: f64,
    /// The top vertebra's position error, m.
    pub top_position_error: f64,
    /// The top vertebra's angle error, rad.
    pub top_angle_error: f64,
    /// Action components clipped in this step.
    pub clipped: u32,
    /// Whether the episode terminated.
    pub terminated: bool,
    /// Why.
    pub reason: Option<Termination>,
}

impl StepReport {
    /// The values of [`METRIC_INFO_KEYS`], in its order.
    pub fn metrics(&self) -> [f64; METRIC_INFO_KEYS.len()] {
        [
            self.reward_position,
            self.reward_angle,
            self.reward_action_rate,
            self.reward_termination,
            self.position_error,
            self.angle_error,
            self.top_position_error,
            self.top_angle_error,
        ]
    }
}

/// What [`BendTask::begin_step`] leaves for [`BendTask::finish_step`].
#[derive(Clone, Copy, Debug)]
pub struct PendingStep {
    /// The step's rest lengths, m (the first `n_cables`).
    rest_lengths: [f64; ultraspine_core::MAX_CABLES],
    n_cables: usize,
    /// Action components clipped.
    clipped: u32,
    /// Mean squared change of the normalised action.
    rate: f64,
}

impl PendingStep {
    /// The rest lengths the spine steps under, m.
    pub fn rest_lengths(&self) -> &[f64] {
        &self.rest_lengths[..self.n_cables]
    }
}

/// Serialisable snapshot of a [`BendTask`] (pickling).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Snapshot {
    config: Config,
    state: Vec<f64>,
    clock_steps: u64,
    k: usize,
    prev_action: Vec<f64>,
    rest_lengths: Vec<f64>,
    clipped_total: u64,
    noise_seed: u64,
    noise_position: u128,
    elapsed: u64,
    done: bool,
}

/// One environment's simulation: the spine, the step index into the reference, the previous
/// action and the last rest lengths.
#[derive(Clone, Debug)]
pub struct BendTask {
    setup: Arc<Setup>,
    spine: Spine,
    /// Control steps since the reset (the index of the current reference sample).
    k: usize,
    /// Previous action, in the action space's units.
    prev_action: Vec<f64>,
    /// Rest lengths applied last, m.
    rest_lengths: Vec<f64>,
    /// Clipped components since the reset.
    clipped_total: u64,
    noise_seed: u64,
    /// Steps since the reset that counted (for the batch's time limit).
    elapsed: u64,
    /// Terminated or truncated, waiting for a reset (batch autoreset).
    done: bool,
}

impl BendTask {
    /// A task at its initial state.
    pub fn new(setup: Arc<Setup>) -> Result<Self, SpineError> {
        let spine = Spine::with_state(setup.task.params().clone(), setup.task.initial_state())?;
        let rest_lengths = setup.task.initial_rest_lengths().to_vec();
        let mut s = Self {
            prev_action: vec![0.0; setup.n_cables],
            setup,
            spine,
            k: 0,
            rest_lengths,
            clipped_total: 0,
            noise_seed: 0,
            elapsed: 0,
            done: false,
        };
        s.reset(None, 0)?;
        Ok(s)
    }

    /// The setup.
    pub fn setup(&self) -> &Arc<Setup> {
        &self.setup
    }
    /// The spine.
    pub fn spine(&self) -> &Spine {
        &self.spine
    }
    /// Rest lengths applied last, m.
    pub fn rest_lengths(&self) -> &[f64] {
        &self.rest_lengths
    }
    /// Current step index.
    pub fn step_index(&self) -> usize {
        self.k
    }
    /// Clipped components since the reset.
    pub fn clipped_total(&self) -> u64 {
        self.clipped_total
    }

    /// Back to the task's start: `initial_state` (default: the task's), noise restarted
    /// with `noise_seed`, previous action = the initial rest lengths.
    pub fn reset(&mut self, initial_state: Option<&[f64]>, noise_seed: u64) -> Result<(), SpineError> {
        let x0 = initial_state.unwrap_or(self.setup.task.initial_state());
        self.spine.set_state(x0)?;
        self.spine.set_clock(0.0, 0);
        if let Some(d) = self.spine.disturbance_mut() {
            d.reseed(noise_seed);
        }
        self.noise_seed = noise_seed;
        self.k = 0;
        self.rest_lengths
            .copy_from_slice(self.setup.task.initial_rest_lengths());
        self.setup.initial_action(&mut self.prev_action);
        self.clipped_total = 0;
        self.elapsed = 0;
        self.done = false;
        Ok(())
    }

    /// The first non-finite action entry, if any.
    pub fn check_action(action: &[f32]) -> Result<(), BadAction> {
        match action.iter().position(|a| !a.is_finite()) {
            Some(index) => Err(BadAction {
                index,
                value: action[index],
            }),
            None => Ok(()),
        }
    }

    /// One control step. The action must be finite and of the right length (checked by the
    /// caller with [`BendTask::check_action`]); out-of-range entries are clipped and counted.
    /// The three parts of [`Self::begin_step`], the spine's control step and
    /// [`Self::finish_step`], which the batch runs with the spines of several environments
    /// stepped together in between.
    pub fn step(&mut self, action: &[f32]) -> StepReport {
        let pending = self.begin_step(action);
        let result = self.spine.control_step(pending.rest_lengths());
        self.finish_step(&pending, result)
    }

    /// The first part of [`Self::step`]: map the action to rest lengths and count the step.
    pub fn begin_step(&mut self, action: &[f32]) -> PendingStep {
        // A borrow, not an Arc clone: every environment of a batch shares this Arc, and its
        // reference count is one cache line that parallel batch threads would fight over.
        let setup = &*self.setup;
        let m = setup.n_cables;
        let mut u = [0.0f64; ultraspine_core::MAX_CABLES];
        let (clipped, rate) = setup.apply_action(self.k, action, &mut self.prev_action, &mut u[..m]);
        self.rest_lengths.copy_from_slice(&u[..m]);
        self.clipped_total += u64::from(clipped);
        self.k += 1;
        self.elapsed += 1;
        PendingStep {
            rest_lengths: u,
            n_cables: m,
            clipped,
            rate,
        }
    }

    /// The last part of [`Self::step`], after the spine's control step under
    /// `pending.rest_lengths()` returned `result`: termination, errors and reward.
    pub fn finish_step(&self, pending: &PendingStep, result: Result<(), SpineError>) -> StepReport {
        let cfg = &self.setup.config;
        let mut reason = match result {
            Ok(()) => None,
            Err(SpineError::Diverged {
                cause: DivergenceCause::EulerSingularity { .. },
                ..
            }) => Some(Termination::EulerSingularity),
            Err(_) => Some(Termination::NonFiniteState),
        };
        let x = self.spine.state();
        if reason.is_none() && self.out_of_bounds(x) {
            reason = Some(Termination::OutOfBounds);
        }
        if reason.is_none() && self.collides() {
            reason = Some(Termination::Collision);
        }
        let (pos, ang, top_pos, top_ang) = self.errors();
        let terminated = reason.is_some();
        let mut r = StepReport {
            reward_position: -cfg.position_weight * pos,
            reward_angle: -cfg.angle_weight * ang,
            reward_action_rate: -cfg.action_rate_weight * pending.rate,
            reward_termination: if terminated { -cfg.termination_penalty } else { 0.0 },
            position_error: pos,
            angle_error: ang,
            top_position_error: top_pos,
            top_angle_error: top_ang,
            clipped: pending.clipped,
            terminated,
            reason,
            reward: 0.0,
        };
        r.reward = r.reward_position + r.reward_angle + r.reward_action_rate + r.reward_termination;
        r
    }

    /// The spine, for the batch to step several environments' spines together between
    /// [`Self::begin_step`] and [`Self::finish_step`].
    pub(crate) fn spine_mut(&mut self) -> &mut Spine {
        &mut self.spine
    }

    /// Mean and top position and angle errors against the reference at the current step.
    pub fn errors(&self) -> (f64, f64, f64, f64) {
        let x = self.spine.state();
        let reference = self.setup.task.reference().state(self.k);
        let layout = self.setup.task.params().layout();
        let n = self.setup.n_bodies;
        let (mut pos, mut ang, mut top_pos, mut top_ang) = (0.0, 0.0, 0.0, 0.0);
        for b in 0..n {
            let e = layout.tracking_error(b, x, reference);
            pos += e.position_m;
            ang += e.angle_rad;
            top_pos = e.position_m;
            top_ang = e.angle_rad;
        }
        (pos / n as f64, ang / n as f64, top_pos, top_ang)
    }

    fn out_of_bounds(&self, x: &[f64]) -> bool {
        x.iter().zip(self.setup.state_limits()).any(|(v, lim)| v.abs() > *lim)
    }

    /// Whether the legs (centre-to-node segments) of two vertebrae come closer than the
    /// collision distance.
    pub fn collides(&self) -> bool {
        let dmin = self.setup.config.collision_distance;
        if dmin <= 0.0 {
            return false;
        }
        // The positions alone (`node_positions_into`: the same numbers as `node_positions`
        // at a fraction of the cost; this runs every control step).
        let model = self.spine.model();
        let per = model.body_nodes().len();
        let mut flat = Vec::with_capacity((model.n_bodies() + 1) * per);
        model.node_positions_into(self.spine.state(), &mut flat);
        let bodies: Vec<&[[f64; 3]]> = flat.chunks_exact(per).collect();
        for a in 0..bodies.len() {
            for b in a + 1..bodies.len() {
                for pa in &bodies[a][1..] {
                    for pb in &bodies[b][1..] {
                        if segment_distance(&bodies[a][0], pa, &bodies[b][0], pb) < dmin {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }

    /// Write the observation into `out` (length `obs_dim`): state, reference samples ahead,
    /// previous action; the state clipped into the observation box.
    pub fn observe(&self, out: &mut [f32]) {
        self.setup.observe(self.spine.state(), self.k, &self.prev_action, out);
    }

    /// A fresh observation vector.
    pub fn observation(&self) -> Vec<f32> {
        let mut v = vec![0.0; self.setup.obs_dim];
        self.observe(&mut v);
        v
    }

    /// Snapshot for pickling.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            config: self.setup.config.clone(),
            state: self.spine.state().to_vec(),
            clock_steps: self.spine.steps(),
            k: self.k,
            prev_action: self.prev_action.clone(),
            rest_lengths: self.rest_lengths.clone(),
            clipped_total: self.clipped_total,
            noise_seed: self.noise_seed,
            noise_position: self.spine.disturbance().map_or(0, |d| d.stream_position()),
            elapsed: self.elapsed,
            done: self.done,
        }
    }

    /// Rebuild from a snapshot.
    pub fn from_snapshot(s: Snapshot, setup: Option<Arc<Setup>>) -> Result<Self, SpineError> {
        let setup = match setup {
            Some(x) => x,
            None => Arc::new(Setup::new(s.config.clone())?),
        };
        let mut t = Self::new(setup)?;
        t.reset(Some(&s.state), s.noise_seed)?;
        t.spine.set_clock(0.0, s.clock_steps);
        if let Some(d) = t.spine.disturbance_mut() {
            d.set_stream_position(s.noise_position);
        }
        t.k = s.k;
        t.prev_action = s.prev_action;
        t.rest_lengths = s.rest_lengths;
        t.clipped_total = s.clipped_total;
        t.elapsed = s.elapsed;
        t.done = s.done;
        Ok(t)
    }

    /// Batch bookkeeping: steps since reset.
    pub fn elapsed(&self) -> u64 {
        self.elapsed
    }
    /// Batch bookkeeping: mark as waiting for an autoreset.
    pub fn set_done(&mut self, done: bool) {
        self.done = done;
    }
}

/// Distance between segments p0–p1 and q0–q1 in 3D (closest points, clamped parameters).
pub fn segment_distance(p0: &[f64; 3], p1: &[f64; 3], q0: &[f64; 3], q1: &[f64; 3]) -> f64 {
    let sub = |a: &[f64; 3], b: &[f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let d1 = sub(p1, p0);
    let d2 = sub(q1, q0);
    let r = sub(p0, q0);
    let a = dot(&d1, &d1);
    let e = dot(&d2, &d2);
    let f = dot(&d2, &r);
    let eps = 1e-15;
    let (s, t);
    if a <= eps && e <= eps {
        return dot(&r, &r).sqrt();
    }
    if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = dot(&d1, &r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = dot(&d1, &d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let cp = [p0[0] + d1[0] * s, p0[1] + d1[1] * s, p0[2] + d1[2] * s];
    let cq = [q0[0] + d2[0] * t, q0[1] + d2[1] * t, q0[2] + d2[2] * t];
    let w = sub(&cp, &cq);
    dot(&w, &w).sqrt()
}
