//! The version-independent FMU instance. No C types here: `fmi2` and `fmi3` translate to and
//! from it (through `ffi`), and the physics is `ultraspine-core`'s.
//!
//! This module owns the [`Instance`] struct, its [`Status`] and typed errors ([`FmuError`],
//! mapped to a status and logged once, at the C-API edge), the FMI state machine ([`Phase`] and
//! the allowed-phase [`mask`]s), logging, the simulator data ([`Sim`]) and the lifecycle calls
//! (instantiate, setup, enter/exit initialization, terminate, reset). Each facet of the FMI
//! interface is a submodule with its own `impl Instance` block:
//!
//! * `config`: the parameters ([`Config`]) and the value rules whose messages name FMU
//!   variables;
//! * `values`: value-reference dispatch, get/set of Real/Integer/Boolean, settability;
//! * `cosim`: the co-simulation communication step (grid rounding, limits, `doStep`);
//! * `model_exchange`: the Model Exchange calls (event/continuous-time mode, states,
//!   derivatives);
//! * `snapshot`: FMU states (the per-instance registry, get/set/free, serialize/deserialize);
//! * `derivatives`: directional and adjoint derivatives (value references to seeds), over
//!   `jvp`, the forward-mode AD kernel.

mod config;
mod cosim;
mod derivatives;
mod jvp;
mod model_exchange;
mod snapshot;
mod values;

use ultraspine_core::{DerivativeTangent, Spine};

use std::collections::HashMap;

use crate::vars::{ModelId, VariableId};

pub use config::Config;
use config::{check_experiment, input_error, state_error};
pub use snapshot::{Snapshot, StateHandle};
pub use values::settable_rules_match_table;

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
    /// ẋ's Jacobian at the point of the last directional derivative of `der(state)` (the
    /// kernel's, see `jvp`): an importer asks for one direction per call at the same point.
    derivative_tangent: Option<DerivativeTangent>,
}

/// Why a call failed. The instance returns these without logging; the C-API edge
/// (`ffi::call`) maps each, once, to its FMI status and logs its message
/// ([`Instance::report`]). Messages start with the FMI function's name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FmuError {
    /// The call is not allowed in the current phase, or not for this interface (Error).
    IllegalCall(String),
    /// A bad argument or value: NULL, a count, an unknown value reference or FMU state, a value
    /// or parameter set the model refuses, a malformed serialized state (Error; nothing changed).
    InvalidArgument(String),
    /// A function or mode the FMU does not provide (Error).
    Unsupported(String),
    /// The model cannot be evaluated here (a non-finite result), the integration failed, or a
    /// status kind is not provided: the state is unchanged (Discard).
    Discarded(String),
    /// A panic was caught in an earlier call: only FreeInstance is allowed (Error).
    Poisoned,
}

impl FmuError {
    /// The FMI status and the log category of this error.
    pub fn status(&self) -> (Status, &'static str) {
        match self {
            FmuError::Discarded(_) => (Status::Discard, "logStatusWarning"),
            _ => (Status::Error, "logStatusError"),
        }
    }
}

impl std::fmt::Display for FmuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FmuError::IllegalCall(m)
            | FmuError::InvalidArgument(m)
            | FmuError::Unsupported(m)
            | FmuError::Discarded(m) => f.write_str(m),
            FmuError::Poisoned => f.write_str("the instance is unusable after an internal error: free it"),
        }
    }
}

impl std::error::Error for FmuError {}

/// The result of a call: the value, or why it failed (not yet logged).
pub type CallResult<T> = Result<T, FmuError>;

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
            derivative_tangent: None,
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

    /// Log a failed call's message (always: its status is Discard or Error) and return its
    /// status: the one place an [`FmuError`] becomes an FMI status.
    pub fn report(&self, e: FmuError) -> Status {
        let (status, category) = e.status();
        self.log(status, category, &e.to_string());
        status
    }

    /// Check the phase against `allowed`; an illegal call order logs and returns Error.
    pub fn check_phase(&self, function: &str, allowed: u32) -> CallResult<()> {
        if self.phase as u32 & allowed != 0 {
            Ok(())
        } else {
            Err(FmuError::IllegalCall(format!(
                "{function}: illegal call sequence: not allowed in phase {:?}",
                self.phase
            )))
        }
    }

    fn decode(&self, function: &str, vr: u32) -> CallResult<VariableId> {
        VariableId::from_vr(self.model, vr, self.ns, self.nc)
            .ok_or_else(|| FmuError::InvalidArgument(format!("{function}: unknown value reference {vr}")))
    }

    /// Record the start time (FMI 2 setupExperiment / FMI 3 enterInitializationMode).
    pub fn setup_experiment(&mut self, function: &str, start_time: f64, stop_time: Option<f64>) -> CallResult<()> {
        check_experiment(start_time, stop_time).map_err(|e| FmuError::InvalidArgument(format!("{function}: {e}")))?;
        let mut sim = match Sim::fresh(self.model, self.sim.cfg.clone(), self.sim.u.clone(), start_time) {
            Ok(s) => s,
            Err(e) => return Err(FmuError::InvalidArgument(format!("{function}: {e}"))),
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
            return Err(FmuError::InvalidArgument(format!("{function}: {}", input_error(e))));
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
}
