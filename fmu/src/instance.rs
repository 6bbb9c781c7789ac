//! The version-independent FMU instance: state machine, value-reference dispatch, parameter
//! handling, the communication step, FMU-state snapshots and their byte format, directional
//! derivatives. No C types here; `fmi2` and `fmi3` translate to and from it. The physics is
//! `ultraspine-core`'s.

use ultraspine_core::{Dual, Spine, SpineError, SpineParams};

use std::collections::HashMap;

use crate::vars::{
    Causality, DEFAULT_MAX_STEPS, Kind, MAX_TOTAL_STEPS, MIN_INTERNAL_STEP, ModelId, Variability, integrator_code,
    integrator_from_code, variables,
};

/// Status of a call, ordered by severity (FMI's order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// OK.
    Ok,
    /// Warning.
    Warning,
    /// Discard (the step failed; the state is unchanged).
    Discard,
    /// Error.
    Error,
    /// Fatal.
    Fatal,
}

/// The phase of the FMI state machine, as a bit so that allowed sets are masks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Phase {
    /// After instantiate (and reset).
    Instantiated = 1,
    /// Between enter and exit initialization mode.
    Initialization = 2,
    /// Step mode (FMI 2: stepComplete).
    Step = 4,
    /// After terminate.
    Terminated = 8,
    /// Model Exchange: event mode.
    Event = 16,
    /// Model Exchange: continuous-time mode.
    ContinuousTime = 32,
}

impl Phase {
    /// The phase's code in the serialized state (`serial.rs`); stable across versions.
    pub fn code(self) -> u8 {
        match self {
            Phase::Instantiated => 0,
            Phase::Initialization => 1,
            Phase::Step => 2,
            Phase::Terminated => 3,
            Phase::Event => 4,
            Phase::ContinuousTime => 5,
        }
    }

    /// The phase of a serialized code.
    pub fn from_code(code: u8) -> Option<Phase> {
        Some(match code {
            0 => Phase::Instantiated,
            1 => Phase::Initialization,
            2 => Phase::Step,
            3 => Phase::Terminated,
            4 => Phase::Event,
            5 => Phase::ContinuousTime,
            _ => return None,
        })
    }
}

/// Allowed-phase masks.
pub mod mask {
    use super::Phase;
    /// Instantiated.
    pub const INSTANTIATED: u32 = Phase::Instantiated as u32;
    /// Initialization mode.
    pub const INIT: u32 = Phase::Initialization as u32;
    /// Step mode.
    pub const STEP: u32 = Phase::Step as u32;
    /// Terminated.
    pub const TERMINATED: u32 = Phase::Terminated as u32;
    /// Event mode (Model Exchange).
    pub const EVENT: u32 = Phase::Event as u32;
    /// Continuous-time mode (Model Exchange).
    pub const CONT: u32 = Phase::ContinuousTime as u32;
    /// After initialization, either interface.
    pub const RUNNING: u32 = STEP | EVENT | CONT;
    /// Every phase.
    pub const ANY: u32 = INSTANTIATED | INIT | RUNNING | TERMINATED;
    /// Where values can be read.
    pub const GET: u32 = INIT | RUNNING | TERMINATED;
    /// Where FMU states can be taken and restored.
    pub const FMU_STATE: u32 = ANY;
}

/// Log categories (FMI 2 `LogCategories`, FMI 3 `LogCategories`).
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusError", "Errors: rejected calls and values (always logged)"),
    ("logStatusWarning", "Warnings"),
    (
        "logEvents",
        "Lifecycle events: instantiate, initialize, reset, state restore",
    ),
    ("logAll", "Everything above"),
];

/// The importer's logger, already adapted to Rust strings by the version layer.
pub type Logger = Box<dyn Fn(Status, &str, &str)>;

/// The parameters of an instance as the FMU exposes them.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// k, N/m.
    pub stiffness: f64,
    /// c, N s/m.
    pub damping: f64,
    /// g, m/s².
    pub gravity: f64,
    /// Node mass, kg.
    pub node_mass: f64,
    /// h, s.
    pub internal_step: f64,
    /// 0 physical, 1 legacy.
    pub variant: i32,
    /// 0 Euler, 1 RK4, 2 legacy staging.
    pub integrator: i32,
    /// Disturbance on.
    pub noise: bool,
    /// Disturbance seed (>= 0).
    pub noise_seed: i32,
    /// `max_internal_steps_per_communication_step` (>= 1).
    pub max_steps: i32,
    /// Initial state.
    pub initial_state: Vec<f64>,
}

impl Config {
    /// The start values of the variable table.
    pub fn start(model: ModelId) -> Config {
        let p = model.physical_params();
        Config {
            stiffness: p.stiffness,
            damping: p.damping,
            gravity: p.gravity,
            node_mass: p.node_mass,
            internal_step: p.internal_step,
            variant: crate::vars::variant_code(p.variant),
            integrator: integrator_code(p.integrator),
            noise: p.noise.enabled,
            noise_seed: p.noise.seed as i32,
            max_steps: DEFAULT_MAX_STEPS,
            initial_state: model.start_state(),
        }
    }

    /// The core parameters: the physical or legacy base of the model, with these values.
    /// Errors name the FMU variable and its value.
    pub fn params(&self, model: ModelId) -> Result<SpineParams, String> {
        let mut p = match self.variant {
            0 => model.physical_params(),
            1 => model.legacy_params(),
            v => return Err(format!("variant = {v}: must be 0 (physical) or 1 (legacy)")),
        };
        p.integrator = integrator_from_code(self.integrator).ok_or_else(|| {
            format!(
                "integrator = {}: must be 0 (Euler), 1 (RK4) or 2 (legacy staging)",
                self.integrator
            )
        })?;
        if self.noise_seed < 0 {
            return Err(format!("noise_seed = {}: must be >= 0", self.noise_seed));
        }
        if self.max_steps < 1 {
            return Err(format!(
                "max_internal_steps_per_communication_step = {}: must be >= 1",
                self.max_steps
            ));
        }
        // NaN is refused by the core's validate() below (as "not finite"), +inf too.
        if self.internal_step < MIN_INTERNAL_STEP {
            return Err(format!(
                "internal_step = {}: must be >= {MIN_INTERNAL_STEP:e} s (the documented floor: below it a \
                 second of simulated time needs more than 10^9 internal steps)",
                self.internal_step
            ));
        }
        p.stiffness = self.stiffness;
        p.damping = self.damping;
        p.gravity = self.gravity;
        p.node_mass = self.node_mass;
        p.internal_step = self.internal_step;
        p.noise.enabled = self.noise;
        p.noise.seed = self.noise_seed as u64;
        p.validate().map_err(|e| match e {
            SpineError::InvalidParameter { field, message } => format!("{field}: {message}"),
            e => e.to_string(),
        })?;
        Ok(p)
    }
}

/// Name an error of the core in terms of FMU variables (`prefix` is `initial_state` or
/// `state`, the vector the state came from).
fn state_error(e: SpineError, prefix: &str, x: &[f64]) -> String {
    match e {
        SpineError::NonFiniteState { index, value } => format!("{prefix}[{}] = {value}: not finite", index + 1),
        SpineError::EulerSingularity { vertebra, angle } => {
            let i = 12 * (vertebra - 1) + 5;
            format!(
                "{prefix}[{i}] = {angle}: vertebra {vertebra}'s angle G is at the Euler-angle singularity \
                 (|G| must stay below pi/2 - margin)"
            )
        }
        SpineError::Dimension { expected, got, .. } => {
            format!("{prefix} has {got} entries, expected {expected} ({x:?})")
        }
        e => e.to_string(),
    }
}

fn input_error(e: SpineError) -> String {
    match e {
        SpineError::NonFiniteRestLength { index, value } => {
            format!("rest_length[{}] = {value}: not finite", index + 1)
        }
        SpineError::NonPositiveRestLength { index, value } => format!(
            "rest_length[{}] = {value}: must be > 0 in the physical variant (variant = 0)",
            index + 1
        ),
        e => e.to_string(),
    }
}

/// The setter's rule for one rest length (`SetReal`/`SetFloat64` and deserialization share it):
/// finite always, and > 0 in the physical variant.
fn check_rest_length(kind: Kind, v: f64, variant: i32) -> Result<(), String> {
    if !v.is_finite() {
        Err(format!("{} = {v}: not finite", kind.name()))
    } else if variant == 0 && v <= 0.0 {
        Err(format!(
            "{} = {v}: must be > 0 in the physical variant (variant = 0)",
            kind.name()
        ))
    } else {
        Ok(())
    }
}

/// The rule of setupExperiment / enterInitializationMode for the start and stop time.
fn check_experiment(start_time: f64, stop_time: Option<f64>) -> Result<(), String> {
    if !start_time.is_finite() {
        return Err(format!("startTime = {start_time}: not finite"));
    }
    if let Some(t) = stop_time
        && !(t.is_finite() && t >= start_time)
    {
        return Err(format!(
            "stopTime = {t}: must be finite and >= startTime = {start_time}"
        ));
    }
    Ok(())
}

/// Everything an FMU state holds.
#[derive(Clone, Debug)]
pub struct Sim {
    cfg: Config,
    u: Vec<f64>,
    spine: Spine,
    start_time: f64,
    stop_time: Option<f64>,
}

impl Sim {
    fn fresh(model: ModelId, cfg: Config, u: Vec<f64>, start_time: f64) -> Result<Sim, String> {
        let p = cfg.params(model)?;
        let mut spine = Spine::new(p).map_err(|e| e.to_string())?;
        spine
            .set_state(&cfg.initial_state)
            .map_err(|e| state_error(e, "initial_state", &cfg.initial_state))?;
        spine.set_clock(start_time, 0);
        Ok(Sim {
            cfg,
            u,
            spine,
            start_time,
            stop_time: None,
        })
    }

    /// A new simulator with `cfg` continuing this one's state, clock and noise stream.
    fn retuned(&self, model: ModelId, cfg: Config) -> Result<Sim, String> {
        let p = cfg.params(model)?;
        let mut spine = Spine::new(p).map_err(|e| e.to_string())?;
        spine
            .set_state(self.spine.state())
            .map_err(|e| state_error(e, "state", self.spine.state()))?;
        spine.set_clock(self.start_time, self.spine.steps());
        if let (Some(new), Some(old)) = (spine.disturbance_mut(), self.spine.disturbance()) {
            new.set_stream_position(old.stream_position());
        }
        Ok(Sim {
            cfg,
            u: self.u.clone(),
            spine,
            start_time: self.start_time,
            stop_time: self.stop_time,
        })
    }

    /// The current simulator.
    pub fn spine(&self) -> &Spine {
        &self.spine
    }
    /// The current inputs.
    pub fn inputs(&self) -> &[f64] {
        &self.u
    }
}

/// An opaque FMU state (what `GetFMUState` hands out): the simulator and the phase, so that
/// restoring it continues exactly where it was taken (FMI 3.0.2 §2.2.6.4: "without additional
/// FMI C-API calls").
#[derive(Clone, Debug)]
pub struct Snapshot {
    model: ModelId,
    sim: Sim,
    phase: Phase,
}

/// The handle of an FMU state as the importer sees it: the address of the boxed [`Snapshot`]
/// in its instance's registry.
pub type StateHandle = usize;

/// One FMU instance.
pub struct Instance {
    model: ModelId,
    name: String,
    logger: Option<Logger>,
    logging_on: bool,
    phase: Phase,
    sim: Sim,
    initial: Sim,
    /// Tensions then cable lengths at the current state and inputs, if up to date.
    outputs: Vec<f64>,
    outputs_valid: bool,
    /// The state derivative at the current state and inputs, if up to date.
    xdot: Vec<f64>,
    xdot_valid: bool,
    /// Whether the last step was discarded (for GetStatus).
    last_step_discarded: bool,
    ns: usize,
    nc: usize,
    /// Model Exchange instance (the importer integrates `der(state)`), else Co-Simulation.
    model_exchange: bool,
    /// Set when a panic was caught inside a call: the data may be inconsistent, so every
    /// further call but FreeInstance is refused.
    poisoned: bool,
    /// Every FMU state this instance handed out and the importer has not freed, by handle.
    /// FreeInstance drops them with the instance: the standard forbids FreeFMUState after
    /// FreeInstance, so an importer that still holds states at that point cannot free them
    /// (before issue 14 they leaked). Handles not in here are refused, never dereferenced.
    states: HashMap<StateHandle, Box<Snapshot>>,
    /// Whether a rounded communication step was already reported since the last
    /// initialization (the Warning is logged once per run, not on every step).
    rounding_reported: bool,
}

/// The result of a call that failed: the status and the message already logged.
pub type CallResult<T> = Result<T, Status>;

impl Instance {
    /// A new instance of the model whose token is `token`; `None` (after logging why) if the
    /// token is wrong or empty.
    pub fn new(token: &str, name: &str, logger: Option<Logger>, logging_on: bool) -> Option<Instance> {
        Self::with_interface("instantiate", token, name, logger, logging_on, false)
    }

    /// A new Co-Simulation (`model_exchange = false`) or Model Exchange instance; `function`
    /// (the FMI function called) prefixes the messages.
    pub fn with_interface(
        function: &str,
        token: &str,
        name: &str,
        logger: Option<Logger>,
        logging_on: bool,
        model_exchange: bool,
    ) -> Option<Instance> {
        let log_err = |msg: &str| {
            if let Some(l) = &logger {
                l(Status::Error, "logStatusError", msg);
            }
        };
        let Some(model) = ModelId::from_token(token) else {
            if token.is_empty() {
                log_err(&format!("{function}: missing GUID / instantiation token"));
            } else {
                log_err(&format!(
                    "{function}: wrong GUID / instantiation token {token:?}: expected {:?} (UltraSpine2D) or {:?} (UltraSpine3D)",
                    ModelId::Spine2D.token(),
                    ModelId::Spine3D.token()
                ));
            }
            return None;
        };
        let sim = match Sim::fresh(model, Config::start(model), model.start_rest_lengths(), 0.0) {
            Ok(s) => s,
            Err(e) => {
                log_err(&format!("{function}: the start values are not a valid model: {e}"));
                return None;
            }
        };
        let (ns, nc) = (model.n_states(), model.n_cables());
        let inst = Instance {
            model,
            name: name.to_string(),
            logger,
            logging_on,
            phase: Phase::Instantiated,
            initial: sim.clone(),
            sim,
            outputs: vec![0.0; 2 * nc],
            outputs_valid: false,
            xdot: vec![0.0; ns],
            xdot_valid: false,
            last_step_discarded: false,
            ns,
            nc,
            model_exchange,
            poisoned: false,
            states: HashMap::new(),
            rounding_reported: false,
        };
        inst.log_event(&format!(
            "{function}: instantiated {} ({})",
            model.identifier(),
            inst.name
        ));
        Some(inst)
    }

    /// Which model.
    pub fn model(&self) -> ModelId {
        self.model
    }
    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }
    /// The simulator data.
    pub fn sim(&self) -> &Sim {
        &self.sim
    }
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.ns
    }
    /// Number of cables.
    pub fn n_cables(&self) -> usize {
        self.nc
    }
    /// Mark the instance unusable after a caught panic (logged as Fatal).
    pub fn poison(&mut self) {
        self.poisoned = true;
        self.log(
            Status::Fatal,
            "logStatusError",
            "internal error (a panic was caught at the FMI boundary): the instance is unusable, free it",
        );
    }

    /// Whether a panic was caught in an earlier call.
    pub fn is_poisoned(&self) -> bool {
        self.poisoned
    }

    /// Whether the last doStep was discarded.
    pub fn last_step_discarded(&self) -> bool {
        self.last_step_discarded
    }
    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.sim.spine.time()
    }

    /// Switch debug logging (errors are always logged).
    pub fn set_debug_logging(&mut self, on: bool) {
        self.logging_on = on;
    }

    /// Log through the importer's callback.
    pub fn log(&self, status: Status, category: &str, msg: &str) {
        if status < Status::Warning && !self.logging_on {
            return;
        }
        if let Some(l) = &self.logger {
            l(status, category, msg);
        }
    }

    fn log_event(&self, msg: &str) {
        self.log(Status::Ok, "logEvents", msg);
    }

    /// Log an error and return its status.
    pub fn error(&self, msg: &str) -> Status {
        self.log(Status::Error, "logStatusError", msg);
        Status::Error
    }

    /// Check the phase against `allowed`; an illegal call order logs and returns Error.
    pub fn check_phase(&self, function: &str, allowed: u32) -> CallResult<()> {
        if self.phase as u32 & allowed != 0 {
            Ok(())
        } else {
            Err(self.error(&format!(
                "{function}: illegal call sequence: not allowed in phase {:?}",
                self.phase
            )))
        }
    }

    fn decode(&self, function: &str, vr: u32) -> CallResult<Kind> {
        Kind::from_vr(self.model, vr, self.ns, self.nc)
            .ok_or_else(|| self.error(&format!("{function}: unknown value reference {vr}")))
    }

    /// Record the start time (FMI 2 setupExperiment / FMI 3 enterInitializationMode).
    pub fn setup_experiment(&mut self, function: &str, start_time: f64, stop_time: Option<f64>) -> CallResult<()> {
        check_experiment(start_time, stop_time).map_err(|e| self.error(&format!("{function}: {e}")))?;
        let mut sim = match Sim::fresh(self.model, self.sim.cfg.clone(), self.sim.u.clone(), start_time) {
            Ok(s) => s,
            Err(e) => return Err(self.error(&format!("{function}: {e}"))),
        };
        sim.stop_time = stop_time;
        self.sim = sim;
        self.invalidate();
        Ok(())
    }

    /// Enter initialization mode.
    pub fn enter_initialization(&mut self, function: &str) -> CallResult<()> {
        self.check_phase(function, mask::INSTANTIATED)?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// Exit initialization mode: the inputs are checked against the chosen variant.
    pub fn exit_initialization(&mut self, function: &str) -> CallResult<()> {
        self.check_phase(function, mask::INIT)?;
        if let Err(e) = self.sim.spine.model().check_input(&self.sim.u) {
            return Err(self.error(&format!("{function}: {}", input_error(e))));
        }
        self.phase = if self.model_exchange { Phase::Event } else { Phase::Step };
        self.rounding_reported = false;
        if self.model_exchange {
            // The importer integrates: the internal step is not used.
            self.log_event(&format!("{function}: initialized at t = {}", self.time()));
        } else {
            self.log_event(&format!(
                "{function}: initialized at t = {} with h = {} s",
                self.time(),
                self.sim.cfg.internal_step
            ));
        }
        Ok(())
    }

    /// Terminate.
    pub fn terminate(&mut self, function: &str) -> CallResult<()> {
        self.check_phase(function, mask::RUNNING)?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// Reset to exactly the post-instantiation state.
    pub fn reset(&mut self, function: &str) {
        self.sim.clone_from(&self.initial);
        self.phase = Phase::Instantiated;
        self.invalidate();
        self.last_step_discarded = false;
        self.rounding_reported = false;
        self.log_event(&format!("{function}: reset"));
    }

    fn invalidate(&mut self) {
        self.outputs_valid = false;
        self.xdot_valid = false;
    }

    fn refresh_outputs(&mut self) {
        if !self.outputs_valid {
            let m = self.sim.spine.model();
            let x = self.sim.spine.state();
            let (t, l) = self.outputs.split_at_mut(self.nc);
            m.tensions(x, &self.sim.u, t);
            m.cable_lengths(x, l);
            self.outputs_valid = true;
        }
    }

    /// Get Real (Float64) values.
    pub fn get_real(&mut self, function: &str, vrs: &[u32], values: &mut [f64]) -> CallResult<()> {
        self.check_phase(function, mask::GET)?;
        for (k, &vr) in vrs.iter().enumerate() {
            let kind = self.decode(function, vr)?;
            let c = &self.sim.cfg;
            values[k] = match kind {
                Kind::Time => self.time(),
                Kind::Stiffness => c.stiffness,
                Kind::Damping => c.damping,
                Kind::Gravity => c.gravity,
                Kind::NodeMass => c.node_mass,
                Kind::InternalStep => c.internal_step,
                Kind::RestLength(j) => self.sim.u[j],
                Kind::State(i) => self.sim.spine.state()[i],
                Kind::InitialState(i) => c.initial_state[i],
                Kind::Tension(j) => {
                    self.refresh_outputs();
                    self.outputs[j]
                }
                Kind::CableLength(j) => {
                    self.refresh_outputs();
                    self.outputs[self.nc + j]
                }
                Kind::Derivative(i) => {
                    if !self.xdot_valid {
                        let s = &self.sim.spine;
                        s.model().derivative(s.state(), &self.sim.u, &mut self.xdot);
                        self.xdot_valid = true;
                    }
                    self.xdot[i]
                }
                other => return Err(self.error(&format!("{function}: {} is not a Real variable", other.name()))),
            };
            if !values[k].is_finite() {
                return Err(self.not_finite(function, kind, values[k]));
            }
        }
        Ok(())
    }

    /// A computed value that is not finite (an extreme state or input overflows the cable law):
    /// Discard, as the standard has it for a model that cannot be evaluated at this point (an
    /// importer's solver may retry with a smaller step or roll back with SetFMUState).
    fn not_finite(&self, function: &str, kind: Kind, v: f64) -> Status {
        self.log(
            Status::Discard,
            "logStatusWarning",
            &format!(
                "{function}: {} = {v} is not finite at t = {} (the state or inputs are out of the model's range)",
                kind.name(),
                self.time()
            ),
        );
        Status::Discard
    }

    /// Get Integer (Int32) values.
    pub fn get_integer(&mut self, function: &str, vrs: &[u32], values: &mut [i32]) -> CallResult<()> {
        self.check_phase(function, mask::GET)?;
        for (k, &vr) in vrs.iter().enumerate() {
            values[k] = match self.decode(function, vr)? {
                Kind::Variant => self.sim.cfg.variant,
                Kind::Integrator => self.sim.cfg.integrator,
                Kind::NoiseSeed => self.sim.cfg.noise_seed,
                Kind::MaxSteps => self.sim.cfg.max_steps,
                other => {
                    return Err(self.error(&format!("{function}: {} is not an Integer variable", other.name())));
                }
            };
        }
        Ok(())
    }

    /// Get Boolean values.
    pub fn get_boolean(&mut self, function: &str, vrs: &[u32], values: &mut [bool]) -> CallResult<()> {
        self.check_phase(function, mask::GET)?;
        for (k, &vr) in vrs.iter().enumerate() {
            values[k] = match self.decode(function, vr)? {
                Kind::Noise => self.sim.cfg.noise,
                other => {
                    return Err(self.error(&format!("{function}: {} is not a Boolean variable", other.name())));
                }
            };
        }
        Ok(())
    }

    /// Whether `kind` may be set in the current phase (the error names the variable).
    fn check_settable(&self, function: &str, kind: Kind) -> CallResult<()> {
        let table_row = variables_row(self.model, kind);
        let allowed = match (table_row.0, table_row.1) {
            (Causality::Input, _) => mask::INSTANTIATED | mask::INIT | mask::RUNNING,
            (Causality::Parameter, Variability::Tunable) => mask::INSTANTIATED | mask::INIT | mask::STEP | mask::EVENT,
            (Causality::Parameter, _) => mask::INSTANTIATED | mask::INIT,
            _ => 0,
        };
        if allowed == 0 {
            return Err(self.error(&format!(
                "{function}: {} cannot be set (causality {:?})",
                kind.name(),
                table_row.0
            )));
        }
        if self.phase as u32 & allowed == 0 {
            return Err(self.error(&format!(
                "{function}: {} cannot be set in phase {:?}",
                kind.name(),
                self.phase
            )));
        }
        Ok(())
    }

    /// Apply a set of parameter/input changes atomically: on error nothing changes.
    fn commit(&mut self, function: &str, cfg: Config, u: Vec<f64>, params_changed: bool) -> CallResult<()> {
        let running = self.phase as u32 & mask::RUNNING != 0;
        // Build everything first, then commit: a failing call changes nothing.
        let new_sim = if params_changed {
            let result = if running {
                self.sim.retuned(self.model, cfg)
            } else {
                Sim::fresh(self.model, cfg, self.sim.u.clone(), self.sim.start_time).map(|mut s| {
                    s.stop_time = self.sim.stop_time;
                    s
                })
            };
            match result {
                Ok(s) => Some(s),
                Err(e) => return Err(self.error(&format!("{function}: {e}"))),
            }
        } else {
            None
        };
        if running {
            let model = new_sim.as_ref().unwrap_or(&self.sim).spine.model();
            if let Err(e) = model.check_input(&u) {
                return Err(self.error(&format!("{function}: {}", input_error(e))));
            }
        }
        if let Some(s) = new_sim {
            self.sim = s;
        }
        self.sim.u = u;
        self.invalidate();
        Ok(())
    }

    /// Set Real (Float64) values.
    pub fn set_real(&mut self, function: &str, vrs: &[u32], values: &[f64]) -> CallResult<()> {
        // Fast path: inputs only (the per-step call), validated first, then written.
        let mut inputs_only = true;
        for (&vr, &v) in vrs.iter().zip(values) {
            let kind = self.decode(function, vr)?;
            if let Kind::RestLength(_) = kind {
                self.check_settable(function, kind)?;
                check_rest_length(kind, v, self.sim.cfg.variant)
                    .map_err(|e| self.error(&format!("{function}: {e}")))?;
            } else {
                inputs_only = false;
                break;
            }
        }
        if inputs_only {
            for (&vr, &v) in vrs.iter().zip(values) {
                if let Some(Kind::RestLength(j)) = Kind::from_vr(self.model, vr, self.ns, self.nc) {
                    self.sim.u[j] = v;
                }
            }
            self.invalidate();
            return Ok(());
        }
        let mut cfg = self.sim.cfg.clone();
        let mut u = self.sim.u.clone();
        let mut params_changed = false;
        for (&vr, &v) in vrs.iter().zip(values) {
            let kind = self.decode(function, vr)?;
            self.check_settable(function, kind)?;
            if !v.is_finite() {
                return Err(self.error(&format!("{function}: {} = {v}: not finite", kind.name())));
            }
            match kind {
                Kind::RestLength(j) => {
                    check_rest_length(kind, v, cfg.variant).map_err(|e| self.error(&format!("{function}: {e}")))?;
                    u[j] = v;
                }
                _ => {
                    params_changed = true;
                    match kind {
                        Kind::Stiffness => cfg.stiffness = v,
                        Kind::Damping => cfg.damping = v,
                        Kind::Gravity => cfg.gravity = v,
                        Kind::NodeMass => cfg.node_mass = v,
                        Kind::InternalStep => cfg.internal_step = v,
                        Kind::InitialState(i) => cfg.initial_state[i] = v,
                        other => {
                            return Err(self.error(&format!("{function}: {} is not a Real variable", other.name())));
                        }
                    }
                }
            }
        }
        self.commit(function, cfg, u, params_changed)
    }

    /// Set Integer (Int32) values.
    pub fn set_integer(&mut self, function: &str, vrs: &[u32], values: &[i32]) -> CallResult<()> {
        let mut cfg = self.sim.cfg.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            let kind = self.decode(function, vr)?;
            self.check_settable(function, kind)?;
            match kind {
                Kind::Variant => cfg.variant = v,
                Kind::Integrator => cfg.integrator = v,
                Kind::NoiseSeed => cfg.noise_seed = v,
                Kind::MaxSteps => cfg.max_steps = v,
                other => {
                    return Err(self.error(&format!("{function}: {} is not an Integer variable", other.name())));
                }
            }
        }
        let u = self.sim.u.clone();
        self.commit(function, cfg, u, !vrs.is_empty())
    }

    /// Set Boolean values.
    pub fn set_boolean(&mut self, function: &str, vrs: &[u32], values: &[bool]) -> CallResult<()> {
        let mut cfg = self.sim.cfg.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            let kind = self.decode(function, vr)?;
            self.check_settable(function, kind)?;
            match kind {
                Kind::Noise => cfg.noise = v,
                other => {
                    return Err(self.error(&format!("{function}: {} is not a Boolean variable", other.name())));
                }
            }
        }
        let u = self.sim.u.clone();
        self.commit(function, cfg, u, !vrs.is_empty())
    }

    /// Reject a get/set of a type the model has no variables of (any vr is unknown).
    pub fn no_such_type(&self, function: &str, allowed: u32, vrs: &[u32], type_name: &str) -> CallResult<()> {
        self.check_phase(function, allowed)?;
        match vrs.first() {
            None => Ok(()),
            Some(&vr) => match Kind::from_vr(self.model, vr, self.ns, self.nc) {
                Some(k) => Err(self.error(&format!("{function}: {} is not a {type_name} variable", k.name()))),
                None => Err(self.error(&format!("{function}: unknown value reference {vr}"))),
            },
        }
    }

    /// The number of internal steps a communication step from `t` of length `dt` takes: up to
    /// the internal-step grid point nearest `t + dt` (time is `t0 + n h`, never accumulated).
    /// Refused (Error, nothing done): a bad `dt`, a `t` more than h/2 off the FMU's time, an end
    /// past a defined stop time, more internal steps than
    /// `max_internal_steps_per_communication_step`. A step that is not a whole number of
    /// internal steps is rounded to the grid and reported once per run with a Warning message
    /// (the call still returns OK: the result is exact on the grid, see `fmu/README.md`).
    pub fn steps_for(&mut self, function: &str, t: f64, dt: f64) -> CallResult<u64> {
        let h = self.sim.cfg.internal_step;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(self.error(&format!(
                "{function}: communicationStepSize = {dt}: must be finite and > 0"
            )));
        }
        let now = self.time();
        if !t.is_finite() || (t - now).abs() > 0.5 * h * (1.0 + 1e-9) + 1e-12 * now.abs().max(1.0) {
            return Err(self.error(&format!(
                "{function}: currentCommunicationPoint = {t} does not match the FMU time {now} (internal step h = {h} s)"
            )));
        }
        let end = t + dt;
        if let Some(stop) = self.sim.stop_time
            // The tolerance absorbs a master's accumulated rounding of t, not a real overshoot.
            && end - stop > 1e-9 * h + 1e-12 * stop.abs().max(1.0)
        {
            return Err(self.error(&format!(
                "{function}: currentCommunicationPoint + communicationStepSize = {end} is past the stop time \
                 {stop} (stopTimeDefined at initialization)"
            )));
        }
        let exact = (end - self.sim.start_time) / h;
        let target = exact.round();
        if !(target.is_finite() && target <= MAX_TOTAL_STEPS as f64) {
            return Err(self.error(&format!(
                "{function}: communicationStepSize = {dt}: the end time {end} is beyond {MAX_TOTAL_STEPS} internal \
                 steps of h = {h} s from the start (step counts must stay exact)"
            )));
        }
        let n = (target as u64).saturating_sub(self.sim.spine.steps());
        let max = self.sim.cfg.max_steps;
        if n > max as u64 {
            return Err(self.error(&format!(
                "{function}: communicationStepSize = {dt} needs {n} internal steps of h = {h} s, more than \
                 max_internal_steps_per_communication_step = {max} (split the step or raise the parameter)"
            )));
        }
        // 1e-6 of an internal step: far above a master's floating-point error in t + dt, far
        // below any intended fraction.
        if (exact - target).abs() > 1e-6 && !self.rounding_reported {
            self.rounding_reported = true;
            let grid = self.sim.start_time + target * h;
            self.log(
                Status::Warning,
                "logStatusWarning",
                &format!(
                    "{function}: the step to t = {end} is not a whole number of internal steps (h = {h} s): it \
                     ends at the nearest grid point t = {grid}; further rounded steps of this run are not reported"
                ),
            );
        }
        Ok(n)
    }

    /// One communication step. A failing integration returns Discard with the state unchanged.
    pub fn do_step(&mut self, function: &str, t: f64, dt: f64) -> CallResult<()> {
        self.check_phase(function, mask::STEP)?;
        let n = self.steps_for(function, t, dt)?;
        self.invalidate();
        match self.sim.spine.advance(&self.sim.u, n) {
            Ok(()) => {
                self.last_step_discarded = false;
                Ok(())
            }
            Err(e) => {
                self.last_step_discarded = true;
                let msg = match e {
                    SpineError::Diverged { .. } => e.to_string(),
                    e => input_error(e),
                };
                self.log(Status::Discard, "logStatusWarning", &format!("{function}: {msg}"));
                Err(Status::Discard)
            }
        }
    }

    /// Whether this is a Model Exchange instance.
    pub fn is_model_exchange(&self) -> bool {
        self.model_exchange
    }

    fn check_me(&self, function: &str, allowed: u32) -> CallResult<()> {
        if !self.model_exchange {
            return Err(self.error(&format!(
                "{function}: a Model Exchange function, but this is a Co-Simulation instance"
            )));
        }
        self.check_phase(function, allowed)
    }

    fn check_len(&self, function: &str, what: &str, n: usize, expected: usize) -> CallResult<()> {
        if n == expected {
            Ok(())
        } else {
            Err(self.error(&format!("{function}: {what} = {n}, expected {expected}")))
        }
    }

    /// ME: enter event mode.
    pub fn enter_event_mode(&mut self, function: &str) -> CallResult<()> {
        self.check_me(function, mask::EVENT | mask::CONT)?;
        self.phase = Phase::Event;
        Ok(())
    }

    /// ME: the discrete-state update of event mode (there are no discrete states or events).
    pub fn update_discrete_states(&mut self, function: &str) -> CallResult<()> {
        self.check_me(function, mask::EVENT)
    }

    /// ME: enter continuous-time mode.
    pub fn enter_continuous_time_mode(&mut self, function: &str) -> CallResult<()> {
        self.check_me(function, mask::EVENT)?;
        self.phase = Phase::ContinuousTime;
        Ok(())
    }

    /// ME: an integrator step was completed (nothing to do: no step events).
    pub fn completed_integrator_step(&mut self, function: &str) -> CallResult<()> {
        self.check_me(function, mask::CONT)
    }

    /// ME: set the time.
    pub fn set_time(&mut self, function: &str, t: f64) -> CallResult<()> {
        self.check_me(function, mask::EVENT | mask::CONT)?;
        if !t.is_finite() {
            return Err(self.error(&format!("{function}: time = {t}: not finite")));
        }
        self.sim.start_time = t;
        self.sim.spine.set_clock(t, 0);
        Ok(())
    }

    /// ME: set the continuous states (the whole `state` vector, checked).
    pub fn set_continuous_states(&mut self, function: &str, x: &[f64]) -> CallResult<()> {
        self.check_me(function, mask::EVENT | mask::CONT)?;
        self.check_len(function, "nContinuousStates", x.len(), self.ns)?;
        if let Err(e) = self.sim.spine.set_state(x) {
            return Err(self.error(&format!("{function}: {}", state_error(e, "state", x))));
        }
        self.invalidate();
        Ok(())
    }

    /// ME: the continuous states.
    pub fn get_continuous_states(&mut self, function: &str, out: &mut [f64]) -> CallResult<()> {
        self.check_me(function, mask::GET)?;
        self.check_len(function, "nContinuousStates", out.len(), self.ns)?;
        out.copy_from_slice(self.sim.spine.state());
        Ok(())
    }

    /// ME: the state derivatives.
    pub fn get_derivatives(&mut self, function: &str, out: &mut [f64]) -> CallResult<()> {
        self.check_me(function, mask::GET)?;
        self.check_len(function, "nContinuousStates", out.len(), self.ns)?;
        let s = &self.sim.spine;
        s.model().derivative(s.state(), &self.sim.u, out);
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return Err(self.not_finite(function, Kind::Derivative(i), out[i]));
        }
        Ok(())
    }

    /// ME: nominal values of the states (1).
    pub fn get_nominals(&mut self, function: &str, out: &mut [f64]) -> CallResult<()> {
        self.check_me(function, mask::GET | mask::INSTANTIATED)?;
        self.check_len(function, "nContinuousStates", out.len(), self.ns)?;
        out.fill(1.0);
        Ok(())
    }

    /// ME: event indicators (there are none).
    pub fn get_event_indicators(&mut self, function: &str, n: usize) -> CallResult<()> {
        self.check_me(function, mask::GET)?;
        self.check_len(function, "nEventIndicators", n, 0)
    }

    /// ME: the number of continuous states.
    pub fn number_of_states(&self, function: &str) -> CallResult<usize> {
        self.check_me(function, mask::ANY)?;
        Ok(self.ns)
    }

    /// The number of FMU states this instance holds (handed out and not freed).
    pub fn n_fmu_states(&self) -> usize {
        self.states.len()
    }

    fn unknown_state(&self, function: &str, handle: StateHandle) -> Status {
        self.error(&format!(
            "{function}: FMUState {handle:#x} is not a state of this instance (already freed, or from another instance)"
        ))
    }

    /// GetFMUState: a new state (`existing` = 0) or `existing` (one of this instance's)
    /// overwritten in place, reusing its allocations.
    pub fn get_fmu_state(&mut self, function: &str, existing: StateHandle) -> CallResult<StateHandle> {
        if existing == 0 {
            let snap = Box::new(Snapshot {
                model: self.model,
                sim: self.sim.clone(),
                phase: self.phase,
            });
            let handle = &*snap as *const Snapshot as StateHandle;
            self.states.insert(handle, snap);
            return Ok(handle);
        }
        match self.states.get_mut(&existing) {
            Some(s) => {
                s.sim.clone_from(&self.sim);
                s.phase = self.phase;
                Ok(existing)
            }
            None => Err(self.unknown_state(function, existing)),
        }
    }

    /// Whether an instance of this interface can be in `phase` (a Co-Simulation state cannot
    /// be restored into a Model Exchange instance in step mode, and the reverse).
    fn phase_fits_interface(&self, function: &str, phase: Phase) -> Result<(), String> {
        let fits = match phase {
            Phase::Step => !self.model_exchange,
            Phase::Event | Phase::ContinuousTime => self.model_exchange,
            _ => true,
        };
        if fits {
            Ok(())
        } else {
            Err(format!(
                "{function}: the FMU state is in phase {phase:?}, which a {} instance does not have",
                if self.model_exchange {
                    "Model Exchange"
                } else {
                    "Co-Simulation"
                }
            ))
        }
    }

    /// SetFMUState: the simulator and the phase of the state (FMI 3.0.2 §2.2.6.4: the importer
    /// continues "without additional FMI C-API calls", e.g. a fresh instance after
    /// DeserializeFMUState goes straight on with doStep).
    pub fn set_fmu_state(&mut self, function: &str, handle: StateHandle) -> CallResult<()> {
        let Some(s) = self.states.get(&handle) else {
            return Err(self.unknown_state(function, handle));
        };
        if let Err(e) = self.phase_fits_interface(function, s.phase) {
            return Err(self.error(&e));
        }
        self.sim.clone_from(&s.sim);
        self.phase = s.phase;
        self.invalidate();
        self.last_step_discarded = false;
        self.log_event(&format!(
            "{function}: restored an FMU state at t = {} ({:?})",
            self.time(),
            self.phase
        ));
        Ok(())
    }

    /// FreeFMUState (a null handle is a no-op, as the standard allows).
    pub fn free_fmu_state(&mut self, function: &str, handle: StateHandle) -> CallResult<()> {
        if handle == 0 || self.states.remove(&handle).is_some() {
            Ok(())
        } else {
            Err(self.unknown_state(function, handle))
        }
    }

    /// The versioned byte form of one of this instance's states.
    pub fn serialize_fmu_state(&self, function: &str, handle: StateHandle) -> CallResult<Vec<u8>> {
        let Some(s) = self.states.get(&handle) else {
            return Err(self.unknown_state(function, handle));
        };
        let (start_time, stop_time, steps, state, stream) = serial_access::parts(&s.sim);
        Ok(crate::serial::encode(&crate::serial::Decoded {
            model: s.model,
            phase: s.phase,
            cfg: s.sim.cfg.clone(),
            u: s.sim.u.clone(),
            start_time,
            stop_time,
            steps,
            state: state.to_vec(),
            stream_position: stream,
        }))
    }

    /// DeserializeFMUState: parse and check (format, then every value as the setters and a
    /// fresh instance check it), then store as a new state (`existing` = 0) or overwrite
    /// `existing` if it is one of this instance's states. On error nothing changes.
    pub fn deserialize_fmu_state(
        &mut self,
        function: &str,
        bytes: &[u8],
        existing: StateHandle,
    ) -> CallResult<StateHandle> {
        let snap = self
            .decode_state(function, bytes)
            .map_err(|e| self.error(&format!("{function}: {e}")))?;
        // The standard has DeserializeFMUState construct a new state; reusing one of this
        // instance's that the slot already names avoids an allocation. Anything else in the
        // slot (NULL, or an importer's uninitialised pointer) is never dereferenced.
        if let Some(s) = self.states.get_mut(&existing) {
            *s.as_mut() = snap;
            return Ok(existing);
        }
        let snap = Box::new(snap);
        let handle = &*snap as *const Snapshot as StateHandle;
        self.states.insert(handle, snap);
        Ok(handle)
    }

    fn decode_state(&self, function: &str, bytes: &[u8]) -> Result<Snapshot, String> {
        let d = crate::serial::decode(bytes, self.model)?;
        let rejected = |e: String| format!("serialized state rejected: {e}");
        check_experiment(d.start_time, d.stop_time).map_err(rejected)?;
        for (j, &v) in d.u.iter().enumerate() {
            check_rest_length(Kind::RestLength(j), v, d.cfg.variant).map_err(rejected)?;
        }
        self.phase_fits_interface(function, d.phase).map_err(rejected)?;
        let h = d.cfg.internal_step;
        let mut sim = Sim::fresh(self.model, d.cfg, d.u, d.start_time).map_err(rejected)?;
        // The clock: as many steps as a run from startTime can take (exact in f64, within
        // h/2 of a defined stop time, i.e. a grid point a doStep could have reached).
        let n = d.steps;
        let t = d.start_time + n as f64 * h;
        if n > MAX_TOTAL_STEPS || !t.is_finite() {
            return Err(rejected(format!(
                "internal steps taken = {n}: time t0 + n h = {t} is out of range (at most {MAX_TOTAL_STEPS} steps)"
            )));
        }
        if let Some(stop) = d.stop_time
            && t - stop > 0.5 * h * (1.0 + 1e-9) + 1e-12 * stop.abs().max(1.0)
        {
            return Err(rejected(format!(
                "internal steps taken = {n}: time t0 + n h = {t} is past stopTime = {stop}"
            )));
        }
        sim.stop_time = d.stop_time;
        sim.spine
            .set_state(&d.state)
            .map_err(|e| rejected(state_error(e, "state", &d.state)))?;
        sim.spine.set_clock(d.start_time, n);
        match (sim.spine.disturbance_mut(), d.stream_position) {
            (Some(dist), Some(pos)) => dist.set_stream_position(pos),
            (None, None) => {}
            _ => return Err(rejected("noise stream position does not match noise".into())),
        }
        Ok(Snapshot {
            model: self.model,
            sim,
            phase: d.phase,
        })
    }

    /// Directional derivatives: `sensitivity = J · seed` with J = ∂unknowns/∂knowns at the
    /// current point, exact (forward-mode AD through the core's generic dynamics, the same
    /// code its Jacobians use). Knowns: `rest_length[j]`, `state[i]`; unknowns: `state[i]`,
    /// `tension[j]`, `cable_length[j]`, `der(state[i])`.
    pub fn directional_derivative(
        &mut self,
        function: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> CallResult<()> {
        self.check_phase(function, mask::INIT | mask::RUNNING)?;
        let (known_kinds, unknown_kinds) = self.derivative_kinds(function, unknowns, knowns)?;
        let mut dx = vec![0.0; self.ns];
        let mut du = vec![0.0; self.nc];
        for (k, &s) in known_kinds.iter().zip(seed) {
            match *k {
                Kind::State(i) => dx[i] += s,
                Kind::RestLength(j) => du[j] += s,
                _ => unreachable!("checked by derivative_kinds"),
            }
        }
        self.jvp(&unknown_kinds, &dx, &du, sensitivity);
        Ok(())
    }

    /// Adjoint derivatives: `sensitivity = Jᵀ · seed` (FMI 3), by one forward pass per known.
    pub fn adjoint_derivative(
        &mut self,
        function: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> CallResult<()> {
        self.check_phase(function, mask::INIT | mask::RUNNING)?;
        let (known_kinds, unknown_kinds) = self.derivative_kinds(function, unknowns, knowns)?;
        let mut column = vec![0.0; unknown_kinds.len()];
        let (mut dx, mut du) = (vec![0.0; self.ns], vec![0.0; self.nc]);
        for (k, out) in known_kinds.iter().zip(sensitivity.iter_mut()) {
            dx.iter_mut().for_each(|v| *v = 0.0);
            du.iter_mut().for_each(|v| *v = 0.0);
            match *k {
                Kind::State(i) => dx[i] = 1.0,
                Kind::RestLength(j) => du[j] = 1.0,
                _ => unreachable!("checked by derivative_kinds"),
            }
            self.jvp(&unknown_kinds, &dx, &du, &mut column);
            *out = column.iter().zip(seed).map(|(a, b)| a * b).sum();
        }
        Ok(())
    }

    fn derivative_kinds(&self, function: &str, unknowns: &[u32], knowns: &[u32]) -> CallResult<(Vec<Kind>, Vec<Kind>)> {
        let mut kk = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            match self.decode(function, vr)? {
                k @ (Kind::State(_) | Kind::RestLength(_)) => kk.push(k),
                k => {
                    return Err(self.error(&format!(
                        "{function}: {} is not a known of the directional derivatives (rest_length[j] or state[i])",
                        k.name()
                    )));
                }
            }
        }
        let mut uk = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            match self.decode(function, vr)? {
                k @ (Kind::State(_) | Kind::Tension(_) | Kind::CableLength(_) | Kind::Derivative(_)) => uk.push(k),
                k => {
                    return Err(self.error(&format!(
                        "{function}: {} is not an unknown of the directional derivatives \
                         (state[i], tension[j], cable_length[j] or der(state[i]))",
                        k.name()
                    )));
                }
            }
        }
        Ok((kk, uk))
    }

    /// Jacobian-vector product along (dx, du) for the given unknowns.
    fn jvp(&self, unknowns: &[Kind], dx: &[f64], du: &[f64], out: &mut [f64]) {
        let s = &self.sim.spine;
        let m = s.model();
        let x: Vec<Dual<1>> = s.state().iter().zip(dx).map(|(&v, &d)| Dual { v, d: [d] }).collect();
        let u: Vec<Dual<1>> = self.sim.u.iter().zip(du).map(|(&v, &d)| Dual { v, d: [d] }).collect();
        let zero = Dual { v: 0.0, d: [0.0] };
        let need_t = unknowns.iter().any(|k| matches!(k, Kind::Tension(_)));
        let need_l = unknowns.iter().any(|k| matches!(k, Kind::CableLength(_)));
        let need_d = unknowns.iter().any(|k| matches!(k, Kind::Derivative(_)));
        let mut t = vec![zero; self.nc];
        let mut l = vec![zero; self.nc];
        let mut xd = vec![zero; self.ns];
        if need_t {
            m.tensions(&x, &u, &mut t);
        }
        if need_l {
            m.cable_lengths(&x, &mut l);
        }
        if need_d {
            m.derivative(&x, &u, &mut xd);
        }
        for (k, o) in unknowns.iter().zip(out.iter_mut()) {
            *o = match *k {
                Kind::State(i) => dx[i],
                Kind::Tension(j) => t[j].d[0],
                Kind::CableLength(j) => l[j].d[0],
                Kind::Derivative(i) => xd[i].d[0],
                _ => 0.0,
            };
        }
    }
}

/// (causality, variability) of a kind, from the table's rules.
fn variables_row(model: ModelId, kind: Kind) -> (Causality, Variability) {
    let _ = model;
    match kind {
        Kind::Time => (Causality::Independent, Variability::Continuous),
        Kind::Stiffness | Kind::Damping => (Causality::Parameter, Variability::Tunable),
        Kind::Gravity
        | Kind::NodeMass
        | Kind::InternalStep
        | Kind::Variant
        | Kind::Integrator
        | Kind::NoiseSeed
        | Kind::Noise
        | Kind::MaxSteps
        | Kind::InitialState(_) => (Causality::Parameter, Variability::Fixed),
        Kind::RestLength(_) => (Causality::Input, Variability::Continuous),
        Kind::State(_) | Kind::Tension(_) | Kind::CableLength(_) => (Causality::Output, Variability::Continuous),
        Kind::Derivative(_) => (Causality::Local, Variability::Continuous),
    }
}

/// Check that the fast rule above agrees with the table (used by tests).
pub fn settable_rules_match_table(model: ModelId) -> bool {
    variables(model)
        .iter()
        .all(|v| variables_row(model, v.kind) == (v.causality, v.variability))
}

pub(crate) mod serial_access {
    use super::*;
    pub fn parts(sim: &Sim) -> (f64, Option<f64>, u64, &[f64], Option<u128>) {
        (
            sim.start_time,
            sim.stop_time,
            sim.spine.steps(),
            sim.spine.state(),
            sim.spine.disturbance().map(|d| d.stream_position()),
        )
    }
}
