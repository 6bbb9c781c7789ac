//! The FMI 3.0 C API (all 75 functions). Co-Simulation and Model Exchange are implemented;
//! Scheduled Execution, clocks, event mode in co-simulation, configuration mode and the types
//! the model has no variables of log the reason and return fmi3Error (NULL for instantiation). Every function
//! is guarded (panic → Fatal/NULL) and checks pointers, counts and the phase.

#![allow(non_camel_case_types, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void};

use crate::ffi::{c_string, guard, in_slice, out_slice, text};
use crate::instance::{Instance, Logger, Status, mask};

/// fmi3Instance.
pub type fmi3Instance = *mut c_void;
/// fmi3InstanceEnvironment.
pub type fmi3InstanceEnvironment = *mut c_void;
/// fmi3FMUState.
pub type fmi3FMUState = *mut c_void;
/// fmi3ValueReference.
pub type fmi3ValueReference = u32;
/// fmi3String.
pub type fmi3String = *const c_char;
/// fmi3Status.
pub type fmi3Status = i32;
/// fmi3LogMessageCallback.
pub type fmi3LogMessageCallback = unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

/// fmi3OK.
pub const FMI3_OK: fmi3Status = 0;
/// fmi3Error.
pub const FMI3_ERROR: fmi3Status = 3;
/// fmi3Fatal.
pub const FMI3_FATAL: fmi3Status = 4;

fn code(s: Status) -> fmi3Status {
    s as i32
}

fn status_of(r: Result<(), Status>) -> fmi3Status {
    match r {
        Ok(()) => FMI3_OK,
        Err(s) => code(s),
    }
}

struct Fmi3Instance {
    inst: Instance,
}

/// # Safety
/// `c` is null or a handle from `fmi3InstantiateCoSimulation` not yet freed.
unsafe fn get<'a>(c: fmi3Instance) -> Option<&'a mut Instance> {
    // SAFETY: see above.
    unsafe { (c as *mut Fmi3Instance).as_mut() }.map(|f| &mut f.inst)
}

macro_rules! inst {
    ($c:expr) => {
        // SAFETY: the importer passes a handle from instantiation.
        match unsafe { get($c) } {
            Some(i) if i.is_poisoned() => {
                return code(i.error("the instance is unusable after an internal error: free it"));
            }
            Some(i) => i,
            None => return FMI3_ERROR,
        }
    };
}

/// Run a call on instance `c`: a panic becomes Fatal and poisons the instance (it never
/// unwinds into the importer).
fn guard_instance(c: fmi3Instance, f: impl FnOnce() -> fmi3Status) -> fmi3Status {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(s) => s,
        Err(_) => {
            // SAFETY: the handle the call was made with; a panic does not free it.
            if let Some(i) = unsafe { get(c) } {
                i.poison();
            }
            FMI3_FATAL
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

fn logger_for(f: Option<fmi3LogMessageCallback>, env: fmi3InstanceEnvironment) -> Option<Logger> {
    let f = f?;
    let env = env as usize;
    Some(Box::new(move |status: Status, category: &str, msg: &str| {
        let (cat, m) = (c_string(category), c_string(msg));
        // SAFETY: the importer's callback with its own environment pointer.
        unsafe { f(env as *mut c_void, code(status), cat.as_ptr(), m.as_ptr()) }
    }))
}

fn check_n_values(inst: &Instance, f: &str, nvr: usize, n_values: usize) -> Result<(), Status> {
    if nvr == n_values {
        Ok(())
    } else {
        Err(inst.error(&format!(
            "{f}: nValues = {n_values} must equal nValueReferences = {nvr} (every variable is a scalar)"
        )))
    }
}

/// fmi3GetVersion.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// fmi3SetDebugLogging.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: bool,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        // SAFETY: nCategories strings.
        let cats = arg!(
            inst,
            "fmi3SetDebugLogging",
            unsafe { in_slice(categories, nCategories) },
            "categories"
        );
        for &cat in cats {
            // SAFETY: NUL-terminated strings.
            let name = unsafe { text(cat) };
            if !crate::instance::LOG_CATEGORIES.iter().any(|(n, _)| *n == name) {
                return code(inst.error(&format!("fmi3SetDebugLogging: unknown log category {name:?}")));
            }
        }
        inst.set_debug_logging(loggingOn);
        FMI3_OK
    })
}

fn refuse_instantiation(
    logMessage: Option<fmi3LogMessageCallback>,
    env: fmi3InstanceEnvironment,
    what: &str,
) -> fmi3Instance {
    if let Some(l) = logger_for(logMessage, env) {
        l(
            Status::Error,
            "logStatusError",
            &format!("{what}: not supported: UltraSpine FMUs provide Co-Simulation and Model Exchange"),
        );
    }
    std::ptr::null_mut()
}

/// fmi3InstantiateModelExchange: NULL (after logging why) for a wrong token.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: bool,
    loggingOn: bool,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    let _ = (resourcePath, visible);
    guard(std::ptr::null_mut(), || {
        if instanceName.is_null() {
            if let Some(l) = logger_for(logMessage, instanceEnvironment) {
                l(
                    Status::Error,
                    "logStatusError",
                    "fmi3InstantiateModelExchange: instanceName is NULL",
                );
            }
            return std::ptr::null_mut();
        }
        // SAFETY: NUL-terminated strings or null.
        let (name, token) = unsafe { (text(instanceName), text(instantiationToken)) };
        let logger = logger_for(logMessage, instanceEnvironment);
        match Instance::with_interface("fmi3InstantiateModelExchange", &token, &name, logger, loggingOn, true) {
            Some(inst) => Box::into_raw(Box::new(Fmi3Instance { inst })) as fmi3Instance,
            None => std::ptr::null_mut(),
        }
    })
}

/// fmi3InstantiateScheduledExecution: not supported (NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: bool,
    loggingOn: bool,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    clockUpdate: *const c_void,
    lockPreemption: *const c_void,
    unlockPreemption: *const c_void,
) -> fmi3Instance {
    let _ = (
        instanceName,
        instantiationToken,
        resourcePath,
        visible,
        loggingOn,
        clockUpdate,
        lockPreemption,
        unlockPreemption,
    );
    guard(std::ptr::null_mut(), || {
        refuse_instantiation(logMessage, instanceEnvironment, "fmi3InstantiateScheduledExecution")
    })
}

/// fmi3InstantiateCoSimulation: NULL (after logging why) for a wrong token or an unsupported
/// mode (event mode, early return).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: bool,
    loggingOn: bool,
    eventModeUsed: bool,
    earlyReturnAllowed: bool,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    intermediateUpdate: *const c_void,
) -> fmi3Instance {
    let _ = (
        resourcePath,
        visible,
        earlyReturnAllowed,
        requiredIntermediateVariables,
        intermediateUpdate,
    );
    guard(std::ptr::null_mut(), || {
        let logger = logger_for(logMessage, instanceEnvironment);
        let fail = |msg: &str| {
            if let Some(l) = &logger {
                l(Status::Error, "logStatusError", msg);
            }
            std::ptr::null_mut()
        };
        if instanceName.is_null() {
            return fail("fmi3InstantiateCoSimulation: instanceName is NULL");
        }
        if eventModeUsed {
            return fail(
                "fmi3InstantiateCoSimulation: eventModeUsed = true, but the FMU has no event mode (hasEventMode = false)",
            );
        }
        if nRequiredIntermediateVariables != 0 {
            return fail(
                "fmi3InstantiateCoSimulation: intermediate variables are not provided (providesIntermediateUpdate = false)",
            );
        }
        // SAFETY: NUL-terminated strings or null.
        let (name, token) = unsafe { (text(instanceName), text(instantiationToken)) };
        match Instance::with_interface(
            "fmi3InstantiateCoSimulation",
            &token,
            &name,
            logger_for(logMessage, instanceEnvironment),
            loggingOn,
            false,
        ) {
            Some(inst) => Box::into_raw(Box::new(Fmi3Instance { inst })) as fmi3Instance,
            None => std::ptr::null_mut(),
        }
    })
}

/// fmi3FreeInstance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    guard((), || {
        if !instance.is_null() {
            // SAFETY: a handle from fmi3InstantiateCoSimulation, freed once.
            drop(unsafe { Box::from_raw(instance as *mut Fmi3Instance) });
        }
    })
}

/// fmi3EnterInitializationMode.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: bool,
    tolerance: f64,
    startTime: f64,
    stopTimeDefined: bool,
    stopTime: f64,
) -> fmi3Status {
    let _ = (toleranceDefined, tolerance);
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3EnterInitializationMode";
        if let Err(s) = inst.check_phase(f, mask::INSTANTIATED) {
            return code(s);
        }
        if let Err(s) = inst.setup_experiment(f, startTime, stopTimeDefined.then_some(stopTime)) {
            return code(s);
        }
        status_of(inst.enter_initialization(f))
    })
}

/// fmi3ExitInitializationMode (the FMU goes straight to step mode: no event mode).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    guard_instance(instance, || {
        status_of(inst!(instance).exit_initialization("fmi3ExitInitializationMode"))
    })
}

/// fmi3Terminate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    guard_instance(instance, || status_of(inst!(instance).terminate("fmi3Terminate")))
}

/// fmi3Reset: back to exactly the state after instantiation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    guard_instance(instance, || {
        inst!(instance).reset("fmi3Reset");
        FMI3_OK
    })
}

/// fmi3GetFloat64.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut f64,
    nValues: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetFloat64";
        if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
            return code(s);
        }
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            f,
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        // SAFETY: as above.
        let out = arg!(inst, f, unsafe { out_slice(values, nValues) }, "values");
        status_of(inst.get_real(f, vrs, out))
    })
}

/// fmi3SetFloat64.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const f64,
    nValues: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3SetFloat64";
        if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
            return code(s);
        }
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            f,
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        // SAFETY: as above.
        let vals = arg!(inst, f, unsafe { in_slice(values, nValues) }, "values");
        status_of(inst.set_real(f, vrs, vals))
    })
}

/// fmi3GetInt32.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut i32,
    nValues: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetInt32";
        if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
            return code(s);
        }
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            f,
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        // SAFETY: as above.
        let out = arg!(inst, f, unsafe { out_slice(values, nValues) }, "values");
        status_of(inst.get_integer(f, vrs, out))
    })
}

/// fmi3SetInt32.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const i32,
    nValues: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3SetInt32";
        if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
            return code(s);
        }
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            f,
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        // SAFETY: as above.
        let vals = arg!(inst, f, unsafe { in_slice(values, nValues) }, "values");
        status_of(inst.set_integer(f, vrs, vals))
    })
}

/// fmi3GetBoolean.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut bool,
    nValues: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetBoolean";
        if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
            return code(s);
        }
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            f,
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        // SAFETY: as above.
        let out = arg!(inst, f, unsafe { out_slice(values, nValues) }, "values");
        status_of(inst.get_boolean(f, vrs, out))
    })
}

/// fmi3SetBoolean.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const bool,
    nValues: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3SetBoolean";
        if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
            return code(s);
        }
        // SAFETY: counts per the FMI contract; read as bytes so any non-zero value is true.
        let vals = arg!(inst, f, unsafe { in_slice(values as *const u8, nValues) }, "values");
        // SAFETY: as above.
        let vrs = arg!(
            inst,
            f,
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        let b: Vec<bool> = vals.iter().map(|&v| v != 0).collect();
        status_of(inst.set_boolean(f, vrs, &b))
    })
}

/// Get/set functions of types the model has no variables of: n = 0 is OK, anything else is
/// an error naming the value reference.
macro_rules! no_variables_of_type {
    ($name:ident, $ty:ty, $type_name:literal, $mask:expr) => {
        #[doc = concat!(stringify!($name), ": the model has no ", $type_name, " variables.")]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: $ty,
            nValues: usize,
        ) -> fmi3Status {
            let _ = values;
            guard_instance(instance, || {
                let inst = inst!(instance);
                let f = stringify!($name);
                if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
                    return code(s);
                }
                // SAFETY: counts per the FMI contract.
                let vrs = arg!(
                    inst,
                    f,
                    unsafe { in_slice(valueReferences, nValueReferences) },
                    "valueReferences"
                );
                status_of(inst.no_such_type(f, $mask, vrs, $type_name))
            })
        }
    };
}

no_variables_of_type!(fmi3GetFloat32, *mut f32, "Float32", mask::GET);
no_variables_of_type!(fmi3GetInt8, *mut i8, "Int8", mask::GET);
no_variables_of_type!(fmi3GetUInt8, *mut u8, "UInt8", mask::GET);
no_variables_of_type!(fmi3GetInt16, *mut i16, "Int16", mask::GET);
no_variables_of_type!(fmi3GetUInt16, *mut u16, "UInt16", mask::GET);
no_variables_of_type!(fmi3GetUInt32, *mut u32, "UInt32", mask::GET);
no_variables_of_type!(fmi3GetInt64, *mut i64, "Int64", mask::GET);
no_variables_of_type!(fmi3GetUInt64, *mut u64, "UInt64", mask::GET);
no_variables_of_type!(fmi3GetString, *mut fmi3String, "String", mask::GET);
no_variables_of_type!(fmi3SetFloat32, *const f32, "Float32", mask::ANY);
no_variables_of_type!(fmi3SetInt8, *const i8, "Int8", mask::ANY);
no_variables_of_type!(fmi3SetUInt8, *const u8, "UInt8", mask::ANY);
no_variables_of_type!(fmi3SetInt16, *const i16, "Int16", mask::ANY);
no_variables_of_type!(fmi3SetUInt16, *const u16, "UInt16", mask::ANY);
no_variables_of_type!(fmi3SetUInt32, *const u32, "UInt32", mask::ANY);
no_variables_of_type!(fmi3SetInt64, *const i64, "Int64", mask::ANY);
no_variables_of_type!(fmi3SetUInt64, *const u64, "UInt64", mask::ANY);
no_variables_of_type!(fmi3SetString, *const fmi3String, "String", mask::ANY);

/// fmi3GetBinary: the model has no Binary variables.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut *const u8,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueSizes, values);
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetBinary";
        if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
            return code(s);
        }
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            f,
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        status_of(inst.no_such_type(f, mask::GET, vrs, "Binary"))
    })
}

/// fmi3SetBinary: the model has no Binary variables.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const *const u8,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueSizes, values);
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3SetBinary";
        if let Err(s) = check_n_values(inst, f, nValueReferences, nValues) {
            return code(s);
        }
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            f,
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        status_of(inst.no_such_type(f, mask::ANY, vrs, "Binary"))
    })
}

/// fmi3GetClock: the model has no clocks.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut bool,
) -> fmi3Status {
    let _ = values;
    guard_instance(instance, || {
        let inst = inst!(instance);
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            "fmi3GetClock",
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        status_of(inst.no_such_type("fmi3GetClock", mask::ANY, vrs, "Clock"))
    })
}

/// fmi3SetClock: the model has no clocks.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const bool,
) -> fmi3Status {
    let _ = values;
    guard_instance(instance, || {
        let inst = inst!(instance);
        // SAFETY: counts per the FMI contract.
        let vrs = arg!(
            inst,
            "fmi3SetClock",
            unsafe { in_slice(valueReferences, nValueReferences) },
            "valueReferences"
        );
        status_of(inst.no_such_type("fmi3SetClock", mask::ANY, vrs, "Clock"))
    })
}

/// An unsupported function: log the reason, return fmi3Error.
macro_rules! unsupported {
    ($name:ident, $reason:literal $(, $arg:ident : $ty:ty)*) => {
        #[doc = concat!(stringify!($name), ": not supported (", $reason, ").")]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(instance: fmi3Instance $(, $arg: $ty)*) -> fmi3Status {
            $(let _ = $arg;)*
            guard_instance(instance, || {
                let inst = inst!(instance);
                code(inst.error(concat!(stringify!($name), ": not supported (", $reason, ")")))
            })
        }
    };
}

unsupported!(
    fmi3GetNumberOfVariableDependencies,
    "providesPerElementDependencies = false; the ModelStructure lists the dependencies",
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize
);
unsupported!(
    fmi3GetVariableDependencies,
    "providesPerElementDependencies = false; the ModelStructure lists the dependencies",
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut i32,
    nDependencies: usize
);
unsupported!(fmi3EnterConfigurationMode, "the model has no structural parameters");
unsupported!(fmi3ExitConfigurationMode, "the model has no structural parameters");
unsupported!(
    fmi3GetIntervalDecimal,
    "the model has no clocks",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *mut f64,
    qualifiers: *mut i32
);
unsupported!(
    fmi3GetIntervalFraction,
    "the model has no clocks",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut u64,
    resolutions: *mut u64,
    qualifiers: *mut i32
);
unsupported!(
    fmi3GetShiftDecimal,
    "the model has no clocks",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *mut f64
);
unsupported!(
    fmi3GetShiftFraction,
    "the model has no clocks",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut u64,
    resolutions: *mut u64
);
unsupported!(
    fmi3SetIntervalDecimal,
    "the model has no clocks",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *const f64
);
unsupported!(
    fmi3SetIntervalFraction,
    "the model has no clocks",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const u64,
    resolutions: *const u64
);
unsupported!(
    fmi3SetShiftDecimal,
    "the model has no clocks",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *const f64
);
unsupported!(
    fmi3SetShiftFraction,
    "the model has no clocks",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const u64,
    resolutions: *const u64
);
unsupported!(
    fmi3EvaluateDiscreteStates,
    "the model has no discrete states; no event mode"
);
unsupported!(
    fmi3EnterStepMode,
    "no event mode: the FMU enters step mode at fmi3ExitInitializationMode"
);
unsupported!(
    fmi3GetOutputDerivatives,
    "maxOutputDerivativeOrder = 0",
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const i32,
    values: *mut f64,
    nValues: usize
);
unsupported!(
    fmi3ActivateModelPartition,
    "Scheduled Execution is not provided",
    clockReference: fmi3ValueReference,
    activationTime: f64
);

/// fmi3GetFMUState: a new state, or overwrite the one `*FMUState` points to (one of this
/// instance's: every state lives in the instance's registry until freed, or until
/// fmi3FreeInstance frees it with the instance).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetFMUState";
        // SAFETY: null or a writable pointer from the importer.
        let slot = arg!(inst, f, unsafe { FMUState.as_mut() }, "FMUState");
        if let Err(s) = inst.check_phase(f, mask::FMU_STATE) {
            return code(s);
        }
        match inst.get_fmu_state(f, *slot as usize) {
            Ok(h) => {
                *slot = h as fmi3FMUState;
                FMI3_OK
            }
            Err(s) => code(s),
        }
    })
}

/// fmi3SetFMUState: the state's simulator and phase (a fresh instance continues from it
/// without further calls).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3SetFMUState";
        if FMUState.is_null() {
            return code(inst.error(&format!("{f}: FMUState is NULL")));
        }
        if let Err(s) = inst.check_phase(f, mask::FMU_STATE) {
            return code(s);
        }
        status_of(inst.set_fmu_state(f, FMUState as usize))
    })
}

/// fmi3FreeFMUState (NULL or `*FMUState` NULL: nothing to do).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        // SAFETY: null or a writable pointer from the importer.
        let Some(slot) = (unsafe { FMUState.as_mut() }) else {
            return FMI3_OK;
        };
        match inst.free_fmu_state("fmi3FreeFMUState", *slot as usize) {
            Ok(()) => {
                *slot = std::ptr::null_mut();
                FMI3_OK
            }
            Err(s) => code(s),
        }
    })
}

/// fmi3SerializedFMUStateSize.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3SerializedFMUStateSize";
        // SAFETY: null or writable.
        let out = arg!(inst, f, unsafe { size.as_mut() }, "size");
        match inst.serialize_fmu_state(f, FMUState as usize) {
            Ok(b) => *out = b.len(),
            Err(s) => return code(s),
        }
        FMI3_OK
    })
}

/// fmi3SerializeFMUState.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut u8,
    size: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3SerializeFMUState";
        let bytes = match inst.serialize_fmu_state(f, FMUState as usize) {
            Ok(b) => b,
            Err(s) => return code(s),
        };
        if size < bytes.len() {
            return code(inst.error(&format!(
                "{f}: size = {size} is smaller than the state ({} bytes)",
                bytes.len()
            )));
        }
        // SAFETY: `size` writable bytes.
        let out = arg!(inst, f, unsafe { out_slice(serializedState, size) }, "serializedState");
        out[..bytes.len()].copy_from_slice(&bytes);
        FMI3_OK
    })
}

/// fmi3DeserializeFMUState (checked: format version, model, size, checksum, values).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const u8,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3DeserializeFMUState";
        // SAFETY: `size` readable bytes.
        let bytes = arg!(inst, f, unsafe { in_slice(serializedState, size) }, "serializedState");
        // SAFETY: null or writable.
        let slot = arg!(inst, f, unsafe { FMUState.as_mut() }, "FMUState");
        match inst.deserialize_fmu_state(f, bytes, *slot as usize) {
            Ok(h) => {
                *slot = h as fmi3FMUState;
                FMI3_OK
            }
            Err(s) => code(s),
        }
    })
}

/// fmi3GetDirectionalDerivative: sensitivity = J seed, exact.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const f64,
    nSeed: usize,
    sensitivity: *mut f64,
    nSensitivity: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetDirectionalDerivative";
        if nSeed != nKnowns || nSensitivity != nUnknowns {
            return code(inst.error(&format!(
                "{f}: nSeed = {nSeed} must equal nKnowns = {nKnowns} and nSensitivity = {nSensitivity} must equal nUnknowns = {nUnknowns}"
            )));
        }
        // SAFETY: counts per the FMI contract.
        let (u, k, s, out) = unsafe {
            (
                arg!(inst, f, in_slice(unknowns, nUnknowns), "unknowns"),
                arg!(inst, f, in_slice(knowns, nKnowns), "knowns"),
                arg!(inst, f, in_slice(seed, nSeed), "seed"),
                arg!(inst, f, out_slice(sensitivity, nSensitivity), "sensitivity"),
            )
        };
        status_of(inst.directional_derivative(f, u, k, s, out))
    })
}

/// fmi3GetAdjointDerivative: sensitivity = Jᵀ seed, exact.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const f64,
    nSeed: usize,
    sensitivity: *mut f64,
    nSensitivity: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetAdjointDerivative";
        if nSeed != nUnknowns || nSensitivity != nKnowns {
            return code(inst.error(&format!(
                "{f}: nSeed = {nSeed} must equal nUnknowns = {nUnknowns} and nSensitivity = {nSensitivity} must equal nKnowns = {nKnowns}"
            )));
        }
        // SAFETY: counts per the FMI contract.
        let (u, k, s, out) = unsafe {
            (
                arg!(inst, f, in_slice(unknowns, nUnknowns), "unknowns"),
                arg!(inst, f, in_slice(knowns, nKnowns), "knowns"),
                arg!(inst, f, in_slice(seed, nSeed), "seed"),
                arg!(inst, f, out_slice(sensitivity, nSensitivity), "sensitivity"),
            )
        };
        status_of(inst.adjoint_derivative(f, u, k, s, out))
    })
}

/// fmi3DoStep: whole internal steps up to the grid point nearest the end of the step; never
/// returns early; a failing integration returns fmi3Discard with the state unchanged.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: f64,
    communicationStepSize: f64,
    noSetFMUStatePriorToCurrentPoint: bool,
    eventHandlingNeeded: *mut bool,
    terminateSimulation: *mut bool,
    earlyReturn: *mut bool,
    lastSuccessfulTime: *mut f64,
) -> fmi3Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3DoStep";
        // SAFETY: null or writable, per the FMI contract.
        let (ev, term, early, last) = unsafe {
            (
                arg!(inst, f, eventHandlingNeeded.as_mut(), "eventHandlingNeeded"),
                arg!(inst, f, terminateSimulation.as_mut(), "terminateSimulation"),
                arg!(inst, f, earlyReturn.as_mut(), "earlyReturn"),
                arg!(inst, f, lastSuccessfulTime.as_mut(), "lastSuccessfulTime"),
            )
        };
        let r = inst.do_step(f, currentCommunicationPoint, communicationStepSize);
        *ev = false;
        *term = false;
        *early = false;
        *last = inst.time();
        status_of(r)
    })
}

/// fmi3EnterEventMode (Model Exchange; a Co-Simulation instance has no event mode).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    guard_instance(instance, || {
        status_of(inst!(instance).enter_event_mode("fmi3EnterEventMode"))
    })
}

/// fmi3UpdateDiscreteStates (Model Exchange): no discrete states, no time events.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut bool,
    terminateSimulation: *mut bool,
    nominalsOfContinuousStatesChanged: *mut bool,
    valuesOfContinuousStatesChanged: *mut bool,
    nextEventTimeDefined: *mut bool,
    nextEventTime: *mut f64,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3UpdateDiscreteStates";
        // SAFETY: null or writable, per the FMI contract.
        let outs = unsafe {
            [
                arg!(inst, f, discreteStatesNeedUpdate.as_mut(), "discreteStatesNeedUpdate"),
                arg!(inst, f, terminateSimulation.as_mut(), "terminateSimulation"),
                arg!(
                    inst,
                    f,
                    nominalsOfContinuousStatesChanged.as_mut(),
                    "nominalsOfContinuousStatesChanged"
                ),
                arg!(
                    inst,
                    f,
                    valuesOfContinuousStatesChanged.as_mut(),
                    "valuesOfContinuousStatesChanged"
                ),
                arg!(inst, f, nextEventTimeDefined.as_mut(), "nextEventTimeDefined"),
            ]
        };
        // SAFETY: null or writable.
        let next = arg!(inst, f, unsafe { nextEventTime.as_mut() }, "nextEventTime");
        if let Err(s) = inst.update_discrete_states(f) {
            return code(s);
        }
        for o in outs {
            *o = false;
        }
        *next = 0.0;
        FMI3_OK
    })
}

/// fmi3EnterContinuousTimeMode (Model Exchange).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    guard_instance(instance, || {
        status_of(inst!(instance).enter_continuous_time_mode("fmi3EnterContinuousTimeMode"))
    })
}

/// fmi3CompletedIntegratorStep (Model Exchange): never asks for event mode or termination.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: bool,
    enterEventMode: *mut bool,
    terminateSimulation: *mut bool,
) -> fmi3Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3CompletedIntegratorStep";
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
        *ev = false;
        *term = false;
        FMI3_OK
    })
}

/// fmi3SetTime (Model Exchange).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: f64) -> fmi3Status {
    guard_instance(instance, || status_of(inst!(instance).set_time("fmi3SetTime", time)))
}

/// fmi3SetContinuousStates (Model Exchange): the whole `state` vector, checked.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const f64,
    nContinuousStates: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3SetContinuousStates";
        // SAFETY: nContinuousStates readable values.
        let x = arg!(
            inst,
            f,
            unsafe { in_slice(continuousStates, nContinuousStates) },
            "continuousStates"
        );
        status_of(inst.set_continuous_states(f, x))
    })
}

/// fmi3GetContinuousStateDerivatives (Model Exchange): `der(state)`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut f64,
    nContinuousStates: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetContinuousStateDerivatives";
        // SAFETY: nContinuousStates writable values.
        let out = arg!(
            inst,
            f,
            unsafe { out_slice(derivatives, nContinuousStates) },
            "derivatives"
        );
        status_of(inst.get_derivatives(f, out))
    })
}

/// fmi3GetEventIndicators (Model Exchange): there are none.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut f64,
    nEventIndicators: usize,
) -> fmi3Status {
    let _ = eventIndicators;
    guard_instance(instance, || {
        status_of(inst!(instance).get_event_indicators("fmi3GetEventIndicators", nEventIndicators))
    })
}

/// fmi3GetContinuousStates (Model Exchange).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut f64,
    nContinuousStates: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetContinuousStates";
        // SAFETY: nContinuousStates writable values.
        let out = arg!(
            inst,
            f,
            unsafe { out_slice(continuousStates, nContinuousStates) },
            "continuousStates"
        );
        status_of(inst.get_continuous_states(f, out))
    })
}

/// fmi3GetNominalsOfContinuousStates (Model Exchange): all 1.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut f64,
    nContinuousStates: usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetNominalsOfContinuousStates";
        // SAFETY: nContinuousStates writable values.
        let out = arg!(inst, f, unsafe { out_slice(nominals, nContinuousStates) }, "nominals");
        status_of(inst.get_nominals(f, out))
    })
}

/// fmi3GetNumberOfEventIndicators (Model Exchange): 0.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetNumberOfEventIndicators";
        // SAFETY: null or writable.
        let out = arg!(inst, f, unsafe { nEventIndicators.as_mut() }, "nEventIndicators");
        match inst.number_of_states(f) {
            Ok(_) => {
                *out = 0;
                FMI3_OK
            }
            Err(s) => code(s),
        }
    })
}

/// fmi3GetNumberOfContinuousStates (Model Exchange).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    guard_instance(instance, || {
        let inst = inst!(instance);
        let f = "fmi3GetNumberOfContinuousStates";
        // SAFETY: null or writable.
        let out = arg!(inst, f, unsafe { nContinuousStates.as_mut() }, "nContinuousStates");
        match inst.number_of_states(f) {
            Ok(n) => {
                *out = n;
                FMI3_OK
            }
            Err(s) => code(s),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_caught_panic_is_fatal_and_poisons_the_instance() {
        let name = c"t";
        let token = crate::ffi::c_string(crate::vars::ModelId::Spine2D.token());
        // SAFETY: valid arguments; freed below.
        unsafe {
            let h = fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                std::ptr::null(),
            );
            assert!(!h.is_null());
            let status = guard_instance(h, || panic!("simulated internal error"));
            assert_eq!(status, FMI3_FATAL);
            assert_eq!(fmi3EnterInitializationMode(h, false, 0.0, 0.0, false, 0.0), FMI3_ERROR);
            assert_eq!(fmi3Reset(h), FMI3_ERROR);
            fmi3FreeInstance(h);
        }
    }
}
