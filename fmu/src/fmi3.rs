//! The FMI 3.0 C API (all 75 functions). Co-Simulation and Model Exchange are implemented;
//! Scheduled Execution, clocks, event mode in co-simulation, configuration mode and the types
//! the model has no variables of log the reason and return fmi3Error (NULL for instantiation). Every function
//! is guarded (panic → Fatal/NULL) and checks pointers, counts and the phase.

#![allow(non_camel_case_types, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void};

use crate::ffi::{c_string, call, check_n_values, code, free_handle, guard, input, into_handle, out_ref, text};
use crate::instance::{FmuError, Instance, Logger, Status, mask};
use crate::shims::{self, DerivativeArgs, FMI3};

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

fn logger_for(f: Option<fmi3LogMessageCallback>, env: fmi3InstanceEnvironment) -> Option<Logger> {
    let f = f?;
    let env = env as usize;
    Some(Box::new(move |status: Status, category: &str, msg: &str| {
        let (cat, m) = (c_string(category), c_string(msg));
        // SAFETY: the importer's callback with its own environment pointer.
        unsafe { f(env as *mut c_void, code(status), cat.as_ptr(), m.as_ptr()) }
    }))
}

/// An export over `shims`/`ffi`: `$body` is the call of the shared code (an `unsafe` call on
/// the importer's arguments, which the FMI 3 standard makes valid for their counts).
macro_rules! export {
    ($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$doc])*
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($arg: $ty),*) -> fmi3Status {
            // SAFETY: the importer's handle and arrays, valid for their counts (FMI 3 contract);
            // every body runs inside `ffi::call` (catch_unwind, handle and poison checks).
            unsafe { $body }
        }
    };
}

/// fmi3GetVersion.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

export! {
    /// fmi3SetDebugLogging.
    fn fmi3SetDebugLogging(instance: fmi3Instance, loggingOn: bool, nCategories: usize, categories: *const fmi3String) {
        shims::set_debug_logging(instance, "fmi3SetDebugLogging", loggingOn, nCategories, categories)
    }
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
        into_handle(Instance::with_interface(
            "fmi3InstantiateModelExchange",
            &token,
            &name,
            logger,
            loggingOn,
            true,
        ))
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
        into_handle(Instance::with_interface(
            "fmi3InstantiateCoSimulation",
            &token,
            &name,
            logger_for(logMessage, instanceEnvironment),
            loggingOn,
            false,
        ))
    })
}

/// fmi3FreeInstance (with every FMU state the instance still holds).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: a handle from fmi3Instantiate*, freed once (FMI 3 contract); guarded inside.
    unsafe { free_handle(instance) }
}

export! {
    /// fmi3EnterInitializationMode.
    fn fmi3EnterInitializationMode(
        instance: fmi3Instance,
        toleranceDefined: bool,
        tolerance: f64,
        startTime: f64,
        stopTimeDefined: bool,
        stopTime: f64,
    ) {
        let _ = (toleranceDefined, tolerance);
        call(instance, |i| {
            let f = "fmi3EnterInitializationMode";
            i.check_phase(f, mask::INSTANTIATED)?;
            i.setup_experiment(f, startTime, stopTimeDefined.then_some(stopTime))?;
            i.enter_initialization(f)
        })
    }
}

export! {
    /// fmi3ExitInitializationMode (the FMU goes straight to step mode: no event mode).
    fn fmi3ExitInitializationMode(instance: fmi3Instance) {
        call(instance, |i| i.exit_initialization("fmi3ExitInitializationMode"))
    }
}

export! {
    /// fmi3Terminate.
    fn fmi3Terminate(instance: fmi3Instance) {
        call(instance, |i| i.terminate("fmi3Terminate"))
    }
}

export! {
    /// fmi3Reset: back to exactly the state after instantiation.
    fn fmi3Reset(instance: fmi3Instance) {
        call(instance, |i| {
            i.reset("fmi3Reset");
            Ok(())
        })
    }
}

/// The typed get/set functions of the variable types the model has.
macro_rules! values {
    ($name:ident, get, $ty:ty, $method:expr) => {
        export! {
            #[doc = concat!(stringify!($name), ".")]
            fn $name(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut $ty,
                nValues: usize,
            ) {
                shims::get(instance, stringify!($name), &FMI3, valueReferences, nValueReferences, values, nValues, $method)
            }
        }
    };
    ($name:ident, set, $ty:ty, $method:expr) => {
        export! {
            #[doc = concat!(stringify!($name), ".")]
            fn $name(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const $ty,
                nValues: usize,
            ) {
                shims::set(instance, stringify!($name), &FMI3, valueReferences, nValueReferences, values, nValues, $method)
            }
        }
    };
}

values!(fmi3GetFloat64, get, f64, Instance::get_real);
values!(fmi3SetFloat64, set, f64, Instance::set_real);
values!(fmi3GetInt32, get, i32, Instance::get_integer);
values!(fmi3SetInt32, set, i32, Instance::set_integer);
values!(fmi3GetBoolean, get, bool, Instance::get_boolean);

export! {
    /// fmi3SetBoolean (the values are read as bytes, so any non-zero value is true).
    fn fmi3SetBoolean(
        instance: fmi3Instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *const bool,
        nValues: usize,
    ) {
        call(instance, |i| {
            let f = "fmi3SetBoolean";
            check_n_values(f, nValueReferences, nValues)?;
            let vals = input(f, values as *const u8, nValues, "values")?;
            let vrs = input(f, valueReferences, nValueReferences, "valueReferences")?;
            let b: Vec<bool> = vals.iter().map(|&v| v != 0).collect();
            i.set_boolean(f, vrs, &b)
        })
    }
}

/// A get/set of a type the model has no variables of (the values are never read or written).
///
/// # Safety
/// `c` is null or a live handle; `vr` is null or `nvr` readable value references.
unsafe fn none_of(
    c: fmi3Instance,
    f: &str,
    vr: *const u32,
    nvr: usize,
    n_values: usize,
    allowed: u32,
    ty: &str,
) -> fmi3Status {
    // SAFETY: the caller's contract; the values pointer is not used.
    unsafe { shims::no_such_type(c, f, &FMI3, vr, nvr, std::ptr::null(), n_values, false, allowed, ty) }
}

/// Get/set functions of types the model has no variables of: n = 0 is OK, anything else is
/// an error naming the value reference.
macro_rules! no_variables_of_type {
    ($name:ident, $ty:ty, $type_name:literal, $mask:expr) => {
        export! {
            #[doc = concat!(stringify!($name), ": the model has no ", $type_name, " variables.")]
            fn $name(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: $ty,
                nValues: usize,
            ) {
                let _ = values;
                none_of(instance, stringify!($name), valueReferences, nValueReferences, nValues, $mask, $type_name)
            }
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

export! {
    /// fmi3GetBinary: the model has no Binary variables.
    fn fmi3GetBinary(
        instance: fmi3Instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        valueSizes: *mut usize,
        values: *mut *const u8,
        nValues: usize,
    ) {
        let _ = (valueSizes, values);
        none_of(instance, "fmi3GetBinary", valueReferences, nValueReferences, nValues, mask::GET, "Binary")
    }
}

export! {
    /// fmi3SetBinary: the model has no Binary variables.
    fn fmi3SetBinary(
        instance: fmi3Instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        valueSizes: *const usize,
        values: *const *const u8,
        nValues: usize,
    ) {
        let _ = (valueSizes, values);
        none_of(instance, "fmi3SetBinary", valueReferences, nValueReferences, nValues, mask::ANY, "Binary")
    }
}

export! {
    /// fmi3GetClock: the model has no clocks.
    fn fmi3GetClock(
        instance: fmi3Instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *mut bool,
    ) {
        let _ = values;
        none_of(instance, "fmi3GetClock", valueReferences, nValueReferences, nValueReferences, mask::ANY, "Clock")
    }
}

export! {
    /// fmi3SetClock: the model has no clocks.
    fn fmi3SetClock(
        instance: fmi3Instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *const bool,
    ) {
        let _ = values;
        none_of(instance, "fmi3SetClock", valueReferences, nValueReferences, nValueReferences, mask::ANY, "Clock")
    }
}

/// An unsupported function: log the reason, return fmi3Error.
macro_rules! unsupported {
    ($name:ident, $reason:literal $(, $arg:ident : $ty:ty)*) => {
        export! {
            #[doc = concat!(stringify!($name), ": not supported (", $reason, ").")]
            fn $name(instance: fmi3Instance $(, $arg: $ty)*) {
                $(let _ = $arg;)*
                call(instance, |_| Err(FmuError::Unsupported(concat!(stringify!($name), ": not supported (", $reason, ")").into())))
            }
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

export! {
    /// fmi3GetFMUState: a new state, or overwrite the one `*FMUState` points to (one of this
    /// instance's: every state lives in the instance's registry until freed, or until
    /// fmi3FreeInstance frees it with the instance).
    fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) {
        shims::get_fmu_state(instance, "fmi3GetFMUState", &FMI3, FMUState)
    }
}

export! {
    /// fmi3SetFMUState: the state's simulator and phase (a fresh instance continues from it
    /// without further calls).
    fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) {
        shims::set_fmu_state(instance, "fmi3SetFMUState", &FMI3, FMUState)
    }
}

export! {
    /// fmi3FreeFMUState (NULL or `*FMUState` NULL: nothing to do).
    fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) {
        shims::free_fmu_state(instance, "fmi3FreeFMUState", FMUState)
    }
}

export! {
    /// fmi3SerializedFMUStateSize.
    fn fmi3SerializedFMUStateSize(instance: fmi3Instance, FMUState: fmi3FMUState, size: *mut usize) {
        shims::serialized_size(instance, "fmi3SerializedFMUStateSize", FMUState, size)
    }
}

export! {
    /// fmi3SerializeFMUState.
    fn fmi3SerializeFMUState(instance: fmi3Instance, FMUState: fmi3FMUState, serializedState: *mut u8, size: usize) {
        shims::serialize(instance, "fmi3SerializeFMUState", FMUState, serializedState, size)
    }
}

export! {
    /// fmi3DeserializeFMUState (checked: format version, model, size, checksum, values).
    fn fmi3DeserializeFMUState(instance: fmi3Instance, serializedState: *const u8, size: usize, FMUState: *mut fmi3FMUState) {
        shims::deserialize(instance, "fmi3DeserializeFMUState", &FMI3, serializedState, size, FMUState)
    }
}

/// The derivative exports (`$adjoint`: sensitivity = Jᵀ seed, else J seed), exact.
macro_rules! derivative {
    ($name:ident, $adjoint:expr, $doc:literal) => {
        export! {
            #[doc = $doc]
            fn $name(
                instance: fmi3Instance,
                unknowns: *const fmi3ValueReference,
                nUnknowns: usize,
                knowns: *const fmi3ValueReference,
                nKnowns: usize,
                seed: *const f64,
                nSeed: usize,
                sensitivity: *mut f64,
                nSensitivity: usize,
            ) {
                let args = DerivativeArgs {
                    unknowns: (unknowns, nUnknowns),
                    knowns: (knowns, nKnowns),
                    seed: (seed, nSeed),
                    sensitivity: (sensitivity, nSensitivity),
                    names: ["unknowns", "knowns", "seed", "sensitivity"],
                };
                shims::derivative(instance, stringify!($name), args, $adjoint)
            }
        }
    };
}

derivative!(
    fmi3GetDirectionalDerivative,
    false,
    "fmi3GetDirectionalDerivative: sensitivity = J seed, exact."
);
derivative!(
    fmi3GetAdjointDerivative,
    true,
    "fmi3GetAdjointDerivative: sensitivity = Jᵀ seed, exact."
);

export! {
    /// fmi3DoStep: whole internal steps up to the grid point nearest the end of the step; never
    /// returns early; a failing integration returns fmi3Discard with the state unchanged.
    fn fmi3DoStep(
        instance: fmi3Instance,
        currentCommunicationPoint: f64,
        communicationStepSize: f64,
        noSetFMUStatePriorToCurrentPoint: bool,
        eventHandlingNeeded: *mut bool,
        terminateSimulation: *mut bool,
        earlyReturn: *mut bool,
        lastSuccessfulTime: *mut f64,
    ) {
        let _ = noSetFMUStatePriorToCurrentPoint;
        call(instance, |i| {
            let f = "fmi3DoStep";
            let ev = out_ref(f, eventHandlingNeeded, "eventHandlingNeeded")?;
            let term = out_ref(f, terminateSimulation, "terminateSimulation")?;
            let early = out_ref(f, earlyReturn, "earlyReturn")?;
            let last = out_ref(f, lastSuccessfulTime, "lastSuccessfulTime")?;
            let r = i.do_step(f, currentCommunicationPoint, communicationStepSize);
            *ev = false;
            *term = false;
            *early = false;
            *last = i.time();
            r
        })
    }
}

export! {
    /// fmi3EnterEventMode (Model Exchange; a Co-Simulation instance has no event mode).
    fn fmi3EnterEventMode(instance: fmi3Instance) {
        call(instance, |i| i.enter_event_mode("fmi3EnterEventMode"))
    }
}

export! {
    /// fmi3UpdateDiscreteStates (Model Exchange): no discrete states, no time events.
    fn fmi3UpdateDiscreteStates(
        instance: fmi3Instance,
        discreteStatesNeedUpdate: *mut bool,
        terminateSimulation: *mut bool,
        nominalsOfContinuousStatesChanged: *mut bool,
        valuesOfContinuousStatesChanged: *mut bool,
        nextEventTimeDefined: *mut bool,
        nextEventTime: *mut f64,
    ) {
        call(instance, |i| {
            let f = "fmi3UpdateDiscreteStates";
            let outs = [
                out_ref(f, discreteStatesNeedUpdate, "discreteStatesNeedUpdate")?,
                out_ref(f, terminateSimulation, "terminateSimulation")?,
                out_ref(f, nominalsOfContinuousStatesChanged, "nominalsOfContinuousStatesChanged")?,
                out_ref(f, valuesOfContinuousStatesChanged, "valuesOfContinuousStatesChanged")?,
                out_ref(f, nextEventTimeDefined, "nextEventTimeDefined")?,
            ];
            let next = out_ref(f, nextEventTime, "nextEventTime")?;
            i.update_discrete_states(f)?;
            for o in outs {
                *o = false;
            }
            *next = 0.0;
            Ok(())
        })
    }
}

export! {
    /// fmi3EnterContinuousTimeMode (Model Exchange).
    fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) {
        call(instance, |i| i.enter_continuous_time_mode("fmi3EnterContinuousTimeMode"))
    }
}

export! {
    /// fmi3CompletedIntegratorStep (Model Exchange): never asks for event mode or termination.
    fn fmi3CompletedIntegratorStep(
        instance: fmi3Instance,
        noSetFMUStatePriorToCurrentPoint: bool,
        enterEventMode: *mut bool,
        terminateSimulation: *mut bool,
    ) {
        let _ = noSetFMUStatePriorToCurrentPoint;
        shims::completed_integrator_step(instance, "fmi3CompletedIntegratorStep", enterEventMode, terminateSimulation)
    }
}

export! {
    /// fmi3SetTime (Model Exchange).
    fn fmi3SetTime(instance: fmi3Instance, time: f64) {
        call(instance, |i| i.set_time("fmi3SetTime", time))
    }
}

export! {
    /// fmi3SetContinuousStates (Model Exchange): the whole `state` vector, checked.
    fn fmi3SetContinuousStates(instance: fmi3Instance, continuousStates: *const f64, nContinuousStates: usize) {
        let f = "fmi3SetContinuousStates";
        shims::me_in(instance, f, "continuousStates", continuousStates, nContinuousStates, Instance::set_continuous_states)
    }
}

export! {
    /// fmi3GetContinuousStateDerivatives (Model Exchange): `der(state)`.
    fn fmi3GetContinuousStateDerivatives(instance: fmi3Instance, derivatives: *mut f64, nContinuousStates: usize) {
        let f = "fmi3GetContinuousStateDerivatives";
        shims::me_out(instance, f, "derivatives", derivatives, nContinuousStates, Instance::get_derivatives)
    }
}

export! {
    /// fmi3GetEventIndicators (Model Exchange): there are none.
    fn fmi3GetEventIndicators(instance: fmi3Instance, eventIndicators: *mut f64, nEventIndicators: usize) {
        let _ = eventIndicators;
        call(instance, |i| i.get_event_indicators("fmi3GetEventIndicators", nEventIndicators))
    }
}

export! {
    /// fmi3GetContinuousStates (Model Exchange).
    fn fmi3GetContinuousStates(instance: fmi3Instance, continuousStates: *mut f64, nContinuousStates: usize) {
        let f = "fmi3GetContinuousStates";
        shims::me_out(instance, f, "continuousStates", continuousStates, nContinuousStates, Instance::get_continuous_states)
    }
}

export! {
    /// fmi3GetNominalsOfContinuousStates (Model Exchange): all 1.
    fn fmi3GetNominalsOfContinuousStates(instance: fmi3Instance, nominals: *mut f64, nContinuousStates: usize) {
        let f = "fmi3GetNominalsOfContinuousStates";
        shims::me_out(instance, f, "nominals", nominals, nContinuousStates, Instance::get_nominals)
    }
}

export! {
    /// fmi3GetNumberOfEventIndicators (Model Exchange): 0.
    fn fmi3GetNumberOfEventIndicators(instance: fmi3Instance, nEventIndicators: *mut usize) {
        call(instance, |i| {
            let f = "fmi3GetNumberOfEventIndicators";
            let out = out_ref(f, nEventIndicators, "nEventIndicators")?;
            i.number_of_states(f)?;
            *out = 0;
            Ok(())
        })
    }
}

export! {
    /// fmi3GetNumberOfContinuousStates (Model Exchange).
    fn fmi3GetNumberOfContinuousStates(instance: fmi3Instance, nContinuousStates: *mut usize) {
        call(instance, |i| {
            let f = "fmi3GetNumberOfContinuousStates";
            let out = out_ref(f, nContinuousStates, "nContinuousStates")?;
            *out = i.number_of_states(f)?;
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::guard_instance;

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
