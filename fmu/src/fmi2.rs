//! The FMI 2.0 C API: the 34 co-simulation and the 10 Model Exchange functions. Each function
//! is guarded (panic → Fatal/NULL), checks its pointers and counts, and checks the phase
//! through the instance.

#![allow(non_camel_case_types, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_uint, c_void};

use crate::ffi::{c_string, call, code, free_handle, guard, into_handle, out_ref, text};
use crate::instance::{CallResult, FmuError, Instance, Logger, Status, mask};
use crate::shims::{self, DerivativeArgs, FMI2};

/// fmi2Component.
pub type fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment.
pub type fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate.
pub type fmi2FMUstate = *mut c_void;
/// fmi2ValueReference.
pub type fmi2ValueReference = c_uint;
/// fmi2Real.
pub type fmi2Real = f64;
/// fmi2Integer.
pub type fmi2Integer = c_int;
/// fmi2Boolean.
pub type fmi2Boolean = c_int;
/// fmi2String.
pub type fmi2String = *const c_char;
/// fmi2Byte.
pub type fmi2Byte = c_char;
/// fmi2Status.
pub type fmi2Status = c_int;

/// fmi2OK.
pub const FMI2_OK: fmi2Status = 0;
/// fmi2Discard.
pub const FMI2_DISCARD: fmi2Status = 2;
/// fmi2Error.
pub const FMI2_ERROR: fmi2Status = 3;
/// fmi2Fatal.
pub const FMI2_FATAL: fmi2Status = 4;

/// The importer's variadic logger.
pub type fmi2CallbackLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    /// logger
    pub logger: Option<fmi2CallbackLogger>,
    /// allocateMemory (unused: canNotUseMemoryManagementFunctions)
    pub allocateMemory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory (unused)
    pub freeMemory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (unused: no asynchronous steps)
    pub stepFinished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>,
    /// componentEnvironment
    pub componentEnvironment: fmi2ComponentEnvironment,
}

fn logger_for(functions: &fmi2CallbackFunctions, name: &str) -> Option<Logger> {
    let f = functions.logger?;
    let env = functions.componentEnvironment as usize;
    let cname = c_string(name);
    Some(Box::new(move |status: Status, category: &str, msg: &str| {
        // The message is passed as the format string with '%' escaped, so importers that
        // format it (printf) and importers that print it as is (fmpy) both show the text.
        let m = c_string(&msg.replace('%', "%%"));
        let cat = c_string(category);
        // SAFETY: the importer's logger with its own environment pointer.
        unsafe {
            f(
                env as *mut c_void,
                cname.as_ptr(),
                code(status),
                cat.as_ptr(),
                m.as_ptr(),
            )
        }
    }))
}

/// fmi2GetTypesPlatform.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate (fmuType 0 = Model Exchange, 1 = Co-Simulation): NULL (after logging why)
/// for a wrong GUID, an unknown fmuType or missing callbacks.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: c_int,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = (fmuResourceLocation, visible);
    guard(std::ptr::null_mut(), || {
        // SAFETY: null or the importer's callback struct.
        let Some(functions) = (unsafe { functions.as_ref() }) else {
            return std::ptr::null_mut();
        };
        // SAFETY: null or NUL-terminated strings from the importer.
        let (name, guid) = unsafe { (text(instanceName), text(fmuGUID)) };
        let logger = logger_for(functions, &name);
        if fmuType != 0 && fmuType != 1 {
            if let Some(l) = &logger {
                l(
                    Status::Error,
                    "logStatusError",
                    &format!("fmi2Instantiate: fmuType = {fmuType}: must be ModelExchange (0) or CoSimulation (1)"),
                );
            }
            return std::ptr::null_mut();
        }
        if instanceName.is_null() {
            if let Some(l) = &logger {
                l(Status::Error, "logStatusError", "fmi2Instantiate: instanceName is NULL");
            }
            return std::ptr::null_mut();
        }
        into_handle(Instance::with_interface(
            "fmi2Instantiate",
            &guid,
            &name,
            logger,
            loggingOn != 0,
            fmuType == 0,
        ))
    })
}

/// An export over `shims`/`ffi`: `$body` is the call of the shared code (an `unsafe` call on
/// the importer's arguments, which the FMI 2 standard makes valid for their counts).
macro_rules! export {
    ($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$doc])*
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($arg: $ty),*) -> fmi2Status {
            // SAFETY: the importer's handle and arrays, valid for their counts (FMI 2 contract);
            // every body runs inside `ffi::call` (catch_unwind, handle and poison checks).
            unsafe { $body }
        }
    };
}

/// fmi2FreeInstance (with every FMU state the instance still holds).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: a handle from fmi2Instantiate, freed once (FMI 2 contract); guarded inside.
    unsafe { free_handle(c) }
}

export! {
    /// fmi2SetDebugLogging.
    fn fmi2SetDebugLogging(c: fmi2Component, loggingOn: fmi2Boolean, nCategories: usize, categories: *const fmi2String) {
        shims::set_debug_logging(c, "fmi2SetDebugLogging", loggingOn != 0, nCategories, categories)
    }
}

export! {
    /// fmi2SetupExperiment.
    fn fmi2SetupExperiment(
        c: fmi2Component,
        toleranceDefined: fmi2Boolean,
        tolerance: fmi2Real,
        startTime: fmi2Real,
        stopTimeDefined: fmi2Boolean,
        stopTime: fmi2Real,
    ) {
        let _ = (toleranceDefined, tolerance);
        call(c, |i| {
            let f = "fmi2SetupExperiment";
            i.check_phase(f, mask::INSTANTIATED)?;
            i.setup_experiment(f, startTime, (stopTimeDefined != 0).then_some(stopTime))
        })
    }
}

export! {
    /// fmi2EnterInitializationMode.
    fn fmi2EnterInitializationMode(c: fmi2Component) {
        call(c, |i| i.enter_initialization("fmi2EnterInitializationMode"))
    }
}

export! {
    /// fmi2ExitInitializationMode.
    fn fmi2ExitInitializationMode(c: fmi2Component) {
        call(c, |i| i.exit_initialization("fmi2ExitInitializationMode"))
    }
}

export! {
    /// fmi2Terminate.
    fn fmi2Terminate(c: fmi2Component) {
        call(c, |i| i.terminate("fmi2Terminate"))
    }
}

export! {
    /// fmi2Reset: back to exactly the state after fmi2Instantiate.
    fn fmi2Reset(c: fmi2Component) {
        call(c, |i| {
            i.reset("fmi2Reset");
            Ok(())
        })
    }
}

export! {
    /// fmi2GetReal.
    fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) {
        shims::get(c, "fmi2GetReal", &FMI2, vr, nvr, value, nvr, Instance::get_real)
    }
}

export! {
    /// fmi2GetInteger.
    fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) {
        shims::get(c, "fmi2GetInteger", &FMI2, vr, nvr, value, nvr, Instance::get_integer)
    }
}

/// fmi2Boolean results: the values are converted only when the whole get succeeded.
fn get_boolean(inst: &mut Instance, f: &str, vrs: &[u32], values: &mut [fmi2Boolean]) -> CallResult<()> {
    let mut b = vec![false; vrs.len()];
    inst.get_boolean(f, vrs, &mut b)?;
    for (o, v) in values.iter_mut().zip(b) {
        *o = c_int::from(v);
    }
    Ok(())
}

/// fmi2Boolean arguments: any non-zero value is true.
fn set_boolean(inst: &mut Instance, f: &str, vrs: &[u32], values: &[fmi2Boolean]) -> CallResult<()> {
    let b: Vec<bool> = values.iter().map(|&v| v != 0).collect();
    inst.set_boolean(f, vrs, &b)
}

export! {
    /// fmi2GetBoolean.
    fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) {
        shims::get(c, "fmi2GetBoolean", &FMI2, vr, nvr, value, nvr, get_boolean)
    }
}

export! {
    /// fmi2GetString: the model has no String variables.
    fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) {
        shims::no_such_type(c, "fmi2GetString", &FMI2, vr, nvr, value as *const c_void, nvr, true, mask::GET, "String")
    }
}

export! {
    /// fmi2SetReal.
    fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) {
        shims::set(c, "fmi2SetReal", &FMI2, vr, nvr, value, nvr, Instance::set_real)
    }
}

export! {
    /// fmi2SetInteger.
    fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) {
        shims::set(c, "fmi2SetInteger", &FMI2, vr, nvr, value, nvr, Instance::set_integer)
    }
}

export! {
    /// fmi2SetBoolean.
    fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) {
        shims::set(c, "fmi2SetBoolean", &FMI2, vr, nvr, value, nvr, set_boolean)
    }
}

export! {
    /// fmi2SetString: the model has no String variables.
    fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) {
        shims::no_such_type(c, "fmi2SetString", &FMI2, vr, nvr, value as *const c_void, nvr, true, mask::ANY, "String")
    }
}

export! {
    /// fmi2GetFMUstate: a new state, or overwrite the one `*state` points to (one of this
    /// instance's: every state lives in the instance's registry until freed, or until
    /// fmi2FreeInstance frees it with the instance).
    fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) {
        shims::get_fmu_state(c, "fmi2GetFMUstate", &FMI2, state)
    }
}

export! {
    /// fmi2SetFMUstate: the state's simulator and phase (a fresh instance continues from it
    /// without further calls).
    fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) {
        shims::set_fmu_state(c, "fmi2SetFMUstate", &FMI2, state)
    }
}

export! {
    /// fmi2FreeFMUstate (NULL or `*state` NULL: nothing to do).
    fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) {
        shims::free_fmu_state(c, "fmi2FreeFMUstate", state)
    }
}

export! {
    /// fmi2SerializedFMUstateSize.
    fn fmi2SerializedFMUstateSize(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) {
        shims::serialized_size(c, "fmi2SerializedFMUstateSize", state, size)
    }
}

export! {
    /// fmi2SerializeFMUstate.
    fn fmi2SerializeFMUstate(c: fmi2Component, state: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize) {
        shims::serialize(c, "fmi2SerializeFMUstate", state, serializedState as *mut u8, size)
    }
}

export! {
    /// fmi2DeSerializeFMUstate (checked: format version, model, size, checksum, values).
    fn fmi2DeSerializeFMUstate(c: fmi2Component, serializedState: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) {
        shims::deserialize(c, "fmi2DeSerializeFMUstate", &FMI2, serializedState as *const u8, size, state)
    }
}

export! {
    /// fmi2GetDirectionalDerivative: exact, knowns `rest_length[j]`/`state[i]`, unknowns
    /// `state[i]`, `tension[j]`, `cable_length[j]`, `der(state[i])`.
    fn fmi2GetDirectionalDerivative(
        c: fmi2Component,
        vUnknown_ref: *const fmi2ValueReference,
        nUnknown: usize,
        vKnown_ref: *const fmi2ValueReference,
        nKnown: usize,
        dvKnown: *const fmi2Real,
        dvUnknown: *mut fmi2Real,
    ) {
        let args = DerivativeArgs {
            unknowns: (vUnknown_ref, nUnknown),
            knowns: (vKnown_ref, nKnown),
            seed: (dvKnown, nKnown),
            sensitivity: (dvUnknown, nUnknown),
            names: ["vUnknown_ref", "vKnown_ref", "dvKnown", "dvUnknown"],
        };
        shims::derivative(c, "fmi2GetDirectionalDerivative", args, false)
    }
}

export! {
    /// fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false).
    fn fmi2SetRealInputDerivatives(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        order: *const fmi2Integer,
        value: *const fmi2Real,
    ) {
        let _ = (vr, order, value);
        call(c, |_| match nvr {
            0 => Ok(()),
            _ => Err(FmuError::Unsupported(String::from(
                "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false): inputs are held constant over a step",
            ))),
        })
    }
}

export! {
    /// fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0).
    fn fmi2GetRealOutputDerivatives(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        order: *const fmi2Integer,
        value: *mut fmi2Real,
    ) {
        let _ = (vr, order, value);
        call(c, |_| match nvr {
            0 => Ok(()),
            _ => Err(FmuError::Unsupported(String::from("fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)"))),
        })
    }
}

export! {
    /// fmi2DoStep: whole internal steps up to the grid point nearest the end of the step;
    /// a failing integration returns fmi2Discard with the state unchanged.
    fn fmi2DoStep(
        c: fmi2Component,
        currentCommunicationPoint: fmi2Real,
        communicationStepSize: fmi2Real,
        noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    ) {
        let _ = noSetFMUStatePriorToCurrentPoint;
        call(c, |i| i.do_step("fmi2DoStep", currentCommunicationPoint, communicationStepSize))
    }
}

export! {
    /// fmi2CancelStep: steps are synchronous, there is nothing to cancel.
    fn fmi2CancelStep(c: fmi2Component) {
        call(c, |_| Err(FmuError::Unsupported(String::from("fmi2CancelStep: not supported (canRunAsynchronuously = false)"))))
    }
}

/// The status kinds of fmi2StatusKind, by name (for messages).
fn status_kind_name(s: c_int) -> String {
    match s {
        0 => "fmi2DoStepStatus".into(),
        1 => "fmi2PendingStatus".into(),
        2 => "fmi2LastSuccessfulTime".into(),
        3 => "fmi2Terminated".into(),
        s => format!("{s} (not an fmi2StatusKind)"),
    }
}

/// Discard for a status kind the function does not provide, with a message saying which
/// kinds it does (a Discard without a message leaves the importer guessing).
fn unsupported_status(f: &str, s: c_int, supported: &str) -> FmuError {
    FmuError::Discarded(format!(
        "{f}: status kind {} is not provided by this function ({supported})",
        status_kind_name(s)
    ))
}

export! {
    /// fmi2GetStatus (fmi2DoStepStatus: the last step's status; steps are synchronous, so
    /// fmi2PendingStatus never applies).
    fn fmi2GetStatus(c: fmi2Component, s: c_int, value: *mut fmi2Status) {
        call(c, |i| {
            let f = "fmi2GetStatus";
            let out = out_ref(f, value, "value")?;
            if s != 0 {
                return Err(unsupported_status(f, s, "only fmi2DoStepStatus"));
            }
            *out = if i.last_step_discarded() { FMI2_DISCARD } else { FMI2_OK };
            Ok(())
        })
    }
}

export! {
    /// fmi2GetRealStatus (fmi2LastSuccessfulTime).
    fn fmi2GetRealStatus(c: fmi2Component, s: c_int, value: *mut fmi2Real) {
        call(c, |i| {
            let f = "fmi2GetRealStatus";
            let out = out_ref(f, value, "value")?;
            if s != 2 {
                return Err(unsupported_status(f, s, "only fmi2LastSuccessfulTime"));
            }
            *out = i.time();
            Ok(())
        })
    }
}

export! {
    /// fmi2GetIntegerStatus: no integer status.
    fn fmi2GetIntegerStatus(c: fmi2Component, s: c_int, value: *mut fmi2Integer) {
        let _ = value;
        call(c, |_| Err(unsupported_status("fmi2GetIntegerStatus", s, "the FMU has no integer status")))
    }
}

export! {
    /// fmi2GetBooleanStatus (fmi2Terminated: never).
    fn fmi2GetBooleanStatus(c: fmi2Component, s: c_int, value: *mut fmi2Boolean) {
        call(c, |_| {
            let f = "fmi2GetBooleanStatus";
            let out = out_ref(f, value, "value")?;
            if s != 3 {
                return Err(unsupported_status(f, s, "only fmi2Terminated"));
            }
            *out = 0;
            Ok(())
        })
    }
}

export! {
    /// fmi2GetStringStatus: no string status (fmi2PendingStatus never applies).
    fn fmi2GetStringStatus(c: fmi2Component, s: c_int, value: *mut fmi2String) {
        let _ = value;
        call(c, |_| {
            Err(unsupported_status(
                "fmi2GetStringStatus",
                s,
                "steps are synchronous, there is no pending-step text",
            ))
        })
    }
}

/// fmi2EventInfo.
#[repr(C)]
pub struct fmi2EventInfo {
    /// newDiscreteStatesNeeded
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// terminateSimulation
    pub terminateSimulation: fmi2Boolean,
    /// nominalsOfContinuousStatesChanged
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// valuesOfContinuousStatesChanged
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// nextEventTimeDefined
    pub nextEventTimeDefined: fmi2Boolean,
    /// nextEventTime
    pub nextEventTime: fmi2Real,
}

export! {
    /// fmi2EnterEventMode (Model Exchange).
    fn fmi2EnterEventMode(c: fmi2Component) {
        call(c, |i| i.enter_event_mode("fmi2EnterEventMode"))
    }
}

export! {
    /// fmi2NewDiscreteStates (Model Exchange): no discrete states, no time events.
    fn fmi2NewDiscreteStates(c: fmi2Component, eventInfo: *mut fmi2EventInfo) {
        call(c, |i| {
            let f = "fmi2NewDiscreteStates";
            let info = out_ref(f, eventInfo, "eventInfo")?;
            i.update_discrete_states(f)?;
            *info = fmi2EventInfo {
                newDiscreteStatesNeeded: 0,
                terminateSimulation: 0,
                nominalsOfContinuousStatesChanged: 0,
                valuesOfContinuousStatesChanged: 0,
                nextEventTimeDefined: 0,
                nextEventTime: 0.0,
            };
            Ok(())
        })
    }
}

export! {
    /// fmi2EnterContinuousTimeMode (Model Exchange).
    fn fmi2EnterContinuousTimeMode(c: fmi2Component) {
        call(c, |i| i.enter_continuous_time_mode("fmi2EnterContinuousTimeMode"))
    }
}

export! {
    /// fmi2CompletedIntegratorStep (Model Exchange): never asks for event mode or termination.
    fn fmi2CompletedIntegratorStep(
        c: fmi2Component,
        noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
        enterEventMode: *mut fmi2Boolean,
        terminateSimulation: *mut fmi2Boolean,
    ) {
        let _ = noSetFMUStatePriorToCurrentPoint;
        shims::completed_integrator_step(c, "fmi2CompletedIntegratorStep", enterEventMode, terminateSimulation)
    }
}

export! {
    /// fmi2SetTime (Model Exchange).
    fn fmi2SetTime(c: fmi2Component, time: fmi2Real) {
        call(c, |i| i.set_time("fmi2SetTime", time))
    }
}

export! {
    /// fmi2SetContinuousStates (Model Exchange): the whole `state` vector, checked.
    fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) {
        shims::me_in(c, "fmi2SetContinuousStates", "x", x, nx, Instance::set_continuous_states)
    }
}

export! {
    /// fmi2GetDerivatives (Model Exchange): `der(state)`.
    fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) {
        shims::me_out(c, "fmi2GetDerivatives", "derivatives", derivatives, nx, Instance::get_derivatives)
    }
}

export! {
    /// fmi2GetEventIndicators (Model Exchange): there are none (ni must be 0).
    fn fmi2GetEventIndicators(c: fmi2Component, eventIndicators: *mut fmi2Real, ni: usize) {
        let _ = eventIndicators;
        call(c, |i| i.get_event_indicators("fmi2GetEventIndicators", ni))
    }
}

export! {
    /// fmi2GetContinuousStates (Model Exchange).
    fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) {
        shims::me_out(c, "fmi2GetContinuousStates", "x", x, nx, Instance::get_continuous_states)
    }
}

export! {
    /// fmi2GetNominalsOfContinuousStates (Model Exchange): all 1.
    fn fmi2GetNominalsOfContinuousStates(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) {
        shims::me_out(c, "fmi2GetNominalsOfContinuousStates", "x_nominal", x_nominal, nx, Instance::get_nominals)
    }
}
