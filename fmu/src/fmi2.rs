//! The FMI 2.0 C API: the 34 co-simulation and the 10 Model Exchange functions. Each function
//! is guarded (panic → Fatal/NULL), checks its pointers and counts, and checks the phase
//! through the instance.

#![allow(non_camel_case_types, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_uint, c_void};

use crate::ffi::{c_string, guard, in_slice, out_slice, text};
use crate::instance::{Instance, Logger, Status, mask};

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

fn code(s: Status) -> fmi2Status {
    s as c_int
}

fn status_of(r: Result<(), Status>) -> fmi2Status {
    match r {
        Ok(()) => FMI2_OK,
        Err(s) => code(s),
    }
}

struct Fmi2Instance {
    inst: Instance,
}

/// The instance behind a handle.
///
/// # Safety
/// `c` is null or a handle from `fmi2Instantiate` not yet freed.
unsafe fn get<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    // SAFETY: see above.
    unsafe { (c as *mut Fmi2Instance).as_mut() }.map(|f| &mut f.inst)
}

macro_rules! inst {
    ($c:expr) => {
        // SAFETY: the importer passes a handle from instantiation.
        match unsafe { get($c) } {
            Some(i) if i.is_poisoned() => {
                return code(i.error("the instance is unusable after an internal error: free it"));
            }
            Some(i) => i,
            None => return FMI2_ERROR,
        }
    };
}

/// Run a call on instance `c`: a panic becomes Fatal and poisons the instance (it never
/// unwinds into the importer).
fn guard_instance(c: fmi2Component, f: impl FnOnce() -> fmi2Status) -> fmi2Status {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(s) => s,
        Err(_) => {
            // SAFETY: the handle the call was made with; a panic does not free it.
            if let Some(i) = unsafe { get(c) } {
                i.poison();
            }
            FMI2_FATAL
        }
    }
}

macro_rules! arg {
    ($inst:expr, $fname:expr, $e:expr, $what:expr) => {
        match $e {
            Some(v) => v,
            None => return code($inst.error(&format!("{}: {} is NULL", $fname, $what))),
        }
    };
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
        match Instance::with_interface("fmi2Instantiate", &guid, &name, logger, loggingOn != 0, fmuType == 0) {
            Some(inst) => Box::into_raw(Box::new(Fmi2Instance { inst })) as fmi2Component,
            None => std::ptr::null_mut(),
        }
    })
}

/// fmi2FreeInstance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    guard((), || {
        if !c.is_null() {
            // SAFETY: a handle from fmi2Instantiate, freed once.
            drop(unsafe { Box::from_raw(c as *mut Fmi2Instance) });
        }
    })
}

/// fmi2SetDebugLogging.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: the importer passes nCategories strings.
        let cats = arg!(
            inst,
            "fmi2SetDebugLogging",
            unsafe { in_slice(categories, nCategories) },
            "categories"
        );
        for &cat in cats {
            // SAFETY: NUL-terminated strings.
            let name = unsafe { text(cat) };
            if !crate::instance::LOG_CATEGORIES.iter().any(|(n, _)| *n == name) {
                return code(inst.error(&format!("fmi2SetDebugLogging: unknown log category {name:?}")));
            }
        }
        inst.set_debug_logging(loggingOn != 0);
        FMI2_OK
    })
}

/// fmi2SetupExperiment.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let _ = (toleranceDefined, tolerance);
    guard_instance(c, || {
        let inst = inst!(c);
        if let Err(s) = inst.check_phase("fmi2SetupExperiment", mask::INSTANTIATED) {
            return code(s);
        }
        status_of(inst.setup_experiment(
            "fmi2SetupExperiment",
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        ))
    })
}

/// fmi2EnterInitializationMode.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guard_instance(c, || {
        status_of(inst!(c).enter_initialization("fmi2EnterInitializationMode"))
    })
}

/// fmi2ExitInitializationMode.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guard_instance(c, || {
        status_of(inst!(c).exit_initialization("fmi2ExitInitializationMode"))
    })
}

/// fmi2Terminate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guard_instance(c, || status_of(inst!(c).terminate("fmi2Terminate")))
}

/// fmi2Reset: back to exactly the state after fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guard_instance(c, || {
        inst!(c).reset("fmi2Reset");
        FMI2_OK
    })
}

/// fmi2GetReal.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nvr elements per the FMI contract.
        let vrs = arg!(inst, "fmi2GetReal", unsafe { in_slice(vr, nvr) }, "vr");
        // SAFETY: as above.
        let values = arg!(inst, "fmi2GetReal", unsafe { out_slice(value, nvr) }, "value");
        status_of(inst.get_real("fmi2GetReal", vrs, values))
    })
}

/// fmi2GetInteger.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nvr elements per the FMI contract.
        let vrs = arg!(inst, "fmi2GetInteger", unsafe { in_slice(vr, nvr) }, "vr");
        // SAFETY: as above.
        let values = arg!(inst, "fmi2GetInteger", unsafe { out_slice(value, nvr) }, "value");
        status_of(inst.get_integer("fmi2GetInteger", vrs, values))
    })
}

/// fmi2GetBoolean.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nvr elements per the FMI contract.
        let vrs = arg!(inst, "fmi2GetBoolean", unsafe { in_slice(vr, nvr) }, "vr");
        // SAFETY: as above.
        let values = arg!(inst, "fmi2GetBoolean", unsafe { out_slice(value, nvr) }, "value");
        let mut b = vec![false; nvr];
        let r = inst.get_boolean("fmi2GetBoolean", vrs, &mut b);
        if r.is_ok() {
            for (o, v) in values.iter_mut().zip(b) {
                *o = c_int::from(v);
            }
        }
        status_of(r)
    })
}

/// fmi2GetString: the model has no String variables.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nvr elements per the FMI contract.
        let vrs = arg!(inst, "fmi2GetString", unsafe { in_slice(vr, nvr) }, "vr");
        // SAFETY: as above.
        let _ = arg!(inst, "fmi2GetString", unsafe { out_slice(value, nvr) }, "value");
        status_of(inst.no_such_type("fmi2GetString", mask::GET, vrs, "String"))
    })
}

/// fmi2SetReal.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nvr elements per the FMI contract.
        let vrs = arg!(inst, "fmi2SetReal", unsafe { in_slice(vr, nvr) }, "vr");
        // SAFETY: as above.
        let values = arg!(inst, "fmi2SetReal", unsafe { in_slice(value, nvr) }, "value");
        status_of(inst.set_real("fmi2SetReal", vrs, values))
    })
}

/// fmi2SetInteger.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nvr elements per the FMI contract.
        let vrs = arg!(inst, "fmi2SetInteger", unsafe { in_slice(vr, nvr) }, "vr");
        // SAFETY: as above.
        let values = arg!(inst, "fmi2SetInteger", unsafe { in_slice(value, nvr) }, "value");
        status_of(inst.set_integer("fmi2SetInteger", vrs, values))
    })
}

/// fmi2SetBoolean.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nvr elements per the FMI contract.
        let vrs = arg!(inst, "fmi2SetBoolean", unsafe { in_slice(vr, nvr) }, "vr");
        // SAFETY: as above.
        let values = arg!(inst, "fmi2SetBoolean", unsafe { in_slice(value, nvr) }, "value");
        let b: Vec<bool> = values.iter().map(|&v| v != 0).collect();
        status_of(inst.set_boolean("fmi2SetBoolean", vrs, &b))
    })
}

/// fmi2SetString: the model has no String variables.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nvr elements per the FMI contract.
        let vrs = arg!(inst, "fmi2SetString", unsafe { in_slice(vr, nvr) }, "vr");
        // SAFETY: as above.
        let _ = arg!(inst, "fmi2SetString", unsafe { in_slice(value, nvr) }, "value");
        status_of(inst.no_such_type("fmi2SetString", mask::ANY, vrs, "String"))
    })
}

/// fmi2GetFMUstate: a new state, or overwrite the one `*state` points to (one of this
/// instance's: every state lives in the instance's registry until freed, or until
/// fmi2FreeInstance frees it with the instance).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2GetFMUstate";
        // SAFETY: null or a writable pointer from the importer.
        let slot = arg!(inst, f, unsafe { state.as_mut() }, "FMUstate");
        if let Err(s) = inst.check_phase(f, mask::FMU_STATE) {
            return code(s);
        }
        match inst.get_fmu_state(f, *slot as usize) {
            Ok(h) => {
                *slot = h as fmi2FMUstate;
                FMI2_OK
            }
            Err(s) => code(s),
        }
    })
}

/// fmi2SetFMUstate: the state's simulator and phase (a fresh instance continues from it
/// without further calls).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2SetFMUstate";
        if state.is_null() {
            return code(inst.error(&format!("{f}: FMUstate is NULL")));
        }
        if let Err(s) = inst.check_phase(f, mask::FMU_STATE) {
            return code(s);
        }
        status_of(inst.set_fmu_state(f, state as usize))
    })
}

/// fmi2FreeFMUstate (NULL or `*state` NULL: nothing to do).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: null or a writable pointer from the importer.
        let Some(slot) = (unsafe { state.as_mut() }) else {
            return FMI2_OK;
        };
        match inst.free_fmu_state("fmi2FreeFMUstate", *slot as usize) {
            Ok(()) => {
                *slot = std::ptr::null_mut();
                FMI2_OK
            }
            Err(s) => code(s),
        }
    })
}

/// fmi2SerializedFMUstateSize.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2SerializedFMUstateSize";
        // SAFETY: null or writable.
        let out = arg!(inst, f, unsafe { size.as_mut() }, "size");
        match inst.serialize_fmu_state(f, state as usize) {
            Ok(b) => *out = b.len(),
            Err(s) => return code(s),
        }
        FMI2_OK
    })
}

/// fmi2SerializeFMUstate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2SerializeFMUstate";
        let bytes = match inst.serialize_fmu_state(f, state as usize) {
            Ok(b) => b,
            Err(s) => return code(s),
        };
        if size < bytes.len() {
            return code(inst.error(&format!(
                "{f}: size = {size} is smaller than the state ({} bytes)",
                bytes.len()
            )));
        }
        // SAFETY: `size` writable bytes per the FMI contract.
        let out = arg!(
            inst,
            f,
            unsafe { out_slice(serializedState as *mut u8, size) },
            "serializedState"
        );
        out[..bytes.len()].copy_from_slice(&bytes);
        FMI2_OK
    })
}

/// fmi2DeSerializeFMUstate (checked: format version, model, size, checksum, values).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2DeSerializeFMUstate";
        // SAFETY: `size` readable bytes.
        let bytes = arg!(
            inst,
            f,
            unsafe { in_slice(serializedState as *const u8, size) },
            "serializedState"
        );
        // SAFETY: null or writable.
        let slot = arg!(inst, f, unsafe { state.as_mut() }, "FMUstate");
        match inst.deserialize_fmu_state(f, bytes, *slot as usize) {
            Ok(h) => {
                *slot = h as fmi2FMUstate;
                FMI2_OK
            }
            Err(s) => code(s),
        }
    })
}

/// fmi2GetDirectionalDerivative: exact, knowns `rest_length[j]`/`state[i]`, unknowns
/// `state[i]`, `tension[j]`, `cable_length[j]`, `der(state[i])`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2GetDirectionalDerivative";
        // SAFETY: counts per the FMI contract.
        let (unknowns, knowns, seed, out) = unsafe {
            (
                arg!(inst, f, in_slice(vUnknown_ref, nUnknown), "vUnknown_ref"),
                arg!(inst, f, in_slice(vKnown_ref, nKnown), "vKnown_ref"),
                arg!(inst, f, in_slice(dvKnown, nKnown), "dvKnown"),
                arg!(inst, f, out_slice(dvUnknown, nUnknown), "dvUnknown"),
            )
        };
        status_of(inst.directional_derivative(f, unknowns, knowns, seed, out))
    })
}

/// fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, order, value);
    guard_instance(c, || {
        let inst = inst!(c);
        if nvr == 0 {
            return FMI2_OK;
        }
        code(inst.error("fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false): inputs are held constant over a step"))
    })
}

/// fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, order, value);
    guard_instance(c, || {
        let inst = inst!(c);
        if nvr == 0 {
            return FMI2_OK;
        }
        code(inst.error("fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)"))
    })
}

/// fmi2DoStep: whole internal steps up to the grid point nearest the end of the step;
/// a failing integration returns fmi2Discard with the state unchanged.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guard_instance(c, || {
        status_of(inst!(c).do_step("fmi2DoStep", currentCommunicationPoint, communicationStepSize))
    })
}

/// fmi2CancelStep: steps are synchronous, there is nothing to cancel.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guard_instance(c, || {
        code(inst!(c).error("fmi2CancelStep: not supported (canRunAsynchronuously = false)"))
    })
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
fn unsupported_status(inst: &Instance, f: &str, s: c_int, supported: &str) -> fmi2Status {
    inst.log(
        Status::Discard,
        "logStatusWarning",
        &format!(
            "{f}: status kind {} is not provided by this function ({supported})",
            status_kind_name(s)
        ),
    );
    FMI2_DISCARD
}

/// fmi2GetStatus (fmi2DoStepStatus: the last step's status; steps are synchronous, so
/// fmi2PendingStatus never applies).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: c_int, value: *mut fmi2Status) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2GetStatus";
        // SAFETY: null or writable.
        let out = arg!(inst, f, unsafe { value.as_mut() }, "value");
        if s == 0 {
            *out = if inst.last_step_discarded() {
                FMI2_DISCARD
            } else {
                FMI2_OK
            };
            FMI2_OK
        } else {
            unsupported_status(inst, f, s, "only fmi2DoStepStatus")
        }
    })
}

/// fmi2GetRealStatus (fmi2LastSuccessfulTime).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: c_int, value: *mut fmi2Real) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2GetRealStatus";
        // SAFETY: null or writable.
        let out = arg!(inst, f, unsafe { value.as_mut() }, "value");
        if s == 2 {
            *out = inst.time();
            FMI2_OK
        } else {
            unsupported_status(inst, f, s, "only fmi2LastSuccessfulTime")
        }
    })
}

/// fmi2GetIntegerStatus: no integer status.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, s: c_int, value: *mut fmi2Integer) -> fmi2Status {
    let _ = value;
    guard_instance(c, || {
        let inst = inst!(c);
        unsupported_status(inst, "fmi2GetIntegerStatus", s, "the FMU has no integer status")
    })
}

/// fmi2GetBooleanStatus (fmi2Terminated: never).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, s: c_int, value: *mut fmi2Boolean) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2GetBooleanStatus";
        // SAFETY: null or writable.
        let out = arg!(inst, f, unsafe { value.as_mut() }, "value");
        if s == 3 {
            *out = 0;
            FMI2_OK
        } else {
            unsupported_status(inst, f, s, "only fmi2Terminated")
        }
    })
}

/// fmi2GetStringStatus: no string status (fmi2PendingStatus never applies).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, s: c_int, value: *mut fmi2String) -> fmi2Status {
    let _ = value;
    guard_instance(c, || {
        let inst = inst!(c);
        unsupported_status(
            inst,
            "fmi2GetStringStatus",
            s,
            "steps are synchronous, there is no pending-step text",
        )
    })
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

/// fmi2EnterEventMode (Model Exchange).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    guard_instance(c, || status_of(inst!(c).enter_event_mode("fmi2EnterEventMode")))
}

/// fmi2NewDiscreteStates (Model Exchange): no discrete states, no time events.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: null or writable.
        let info = arg!(
            inst,
            "fmi2NewDiscreteStates",
            unsafe { eventInfo.as_mut() },
            "eventInfo"
        );
        if let Err(s) = inst.update_discrete_states("fmi2NewDiscreteStates") {
            return code(s);
        }
        *info = fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        FMI2_OK
    })
}

/// fmi2EnterContinuousTimeMode (Model Exchange).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    guard_instance(c, || {
        status_of(inst!(c).enter_continuous_time_mode("fmi2EnterContinuousTimeMode"))
    })
}

/// fmi2CompletedIntegratorStep (Model Exchange): never asks for event mode or termination.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guard_instance(c, || {
        let inst = inst!(c);
        let f = "fmi2CompletedIntegratorStep";
        // SAFETY: null or writable.
        let (ev, term) = unsafe {
            (
                arg!(inst, f, enterEventMode.as_mut(), "enterEventMode"),
                arg!(inst, f, terminateSimulation.as_mut(), "terminateSimulation"),
            )
        };
        if let Err(s) = inst.completed_integrator_step(f) {
            return code(s);
        }
        *ev = 0;
        *term = 0;
        FMI2_OK
    })
}

/// fmi2SetTime (Model Exchange).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    guard_instance(c, || status_of(inst!(c).set_time("fmi2SetTime", time)))
}

/// fmi2SetContinuousStates (Model Exchange): the whole `state` vector, checked.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nx readable values.
        let x = arg!(inst, "fmi2SetContinuousStates", unsafe { in_slice(x, nx) }, "x");
        status_of(inst.set_continuous_states("fmi2SetContinuousStates", x))
    })
}

/// fmi2GetDerivatives (Model Exchange): `der(state)`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nx writable values.
        let out = arg!(
            inst,
            "fmi2GetDerivatives",
            unsafe { out_slice(derivatives, nx) },
            "derivatives"
        );
        status_of(inst.get_derivatives("fmi2GetDerivatives", out))
    })
}

/// fmi2GetEventIndicators (Model Exchange): there are none (ni must be 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    let _ = eventIndicators;
    guard_instance(c, || {
        status_of(inst!(c).get_event_indicators("fmi2GetEventIndicators", ni))
    })
}

/// fmi2GetContinuousStates (Model Exchange).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nx writable values.
        let out = arg!(inst, "fmi2GetContinuousStates", unsafe { out_slice(x, nx) }, "x");
        status_of(inst.get_continuous_states("fmi2GetContinuousStates", out))
    })
}

/// fmi2GetNominalsOfContinuousStates (Model Exchange): all 1.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard_instance(c, || {
        let inst = inst!(c);
        // SAFETY: nx writable values.
        let out = arg!(
            inst,
            "fmi2GetNominalsOfContinuousStates",
            unsafe { out_slice(x_nominal, nx) },
            "x_nominal"
        );
        status_of(inst.get_nominals("fmi2GetNominalsOfContinuousStates", out))
    })
}
