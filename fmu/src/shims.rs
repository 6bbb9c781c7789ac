//! The bodies of the exports FMI 2 and FMI 3 have in common: debug logging, get/set of values,
//! the FMU-state calls (the instance's registry owns every state; handles are only looked up),
//! directional/adjoint derivatives and the Model Exchange vector calls. Each `fmi2*`/`fmi3*`
//! export is one call of these with its function name and the argument names of its version
//! (for the messages); all of them run inside [`call`] (guarded, handle and poison checked).

use std::ffi::{c_char, c_void};

use crate::ffi::{RawStatus, call, check_n_values, input, out_ref, output, text};
use crate::instance::{CallResult, FmuError, Instance, LOG_CATEGORIES, mask};

/// The argument names a version's messages use.
pub struct Names {
    /// The value-reference array (`vr` / `valueReferences`).
    pub vr: &'static str,
    /// The value array (`value` / `values`).
    pub values: &'static str,
    /// The FMU state (`FMUstate` / `FMUState`).
    pub fmu_state: &'static str,
}

/// FMI 2's argument names.
pub const FMI2: Names = Names {
    vr: "vr",
    values: "value",
    fmu_state: "FMUstate",
};

/// FMI 3's argument names.
pub const FMI3: Names = Names {
    vr: "valueReferences",
    values: "values",
    fmu_state: "FMUState",
};

/// A typed getter or setter of the instance.
type Get<T> = fn(&mut Instance, &str, &[u32], &mut [T]) -> CallResult<()>;
/// A typed setter of the instance.
type Set<T> = fn(&mut Instance, &str, &[u32], &[T]) -> CallResult<()>;

/// SetDebugLogging: every category must be one of [`LOG_CATEGORIES`].
///
/// # Safety
/// `c` is null or a live handle; `categories` is null or points to `n` C strings.
pub unsafe fn set_debug_logging(
    c: *mut c_void,
    f: &str,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> RawStatus {
    // SAFETY: the caller's contract on `c` and `categories`.
    unsafe {
        call(c, |inst| {
            for &cat in input(f, categories, n, "categories")? {
                let name = text(cat);
                if !LOG_CATEGORIES.iter().any(|(n, _)| *n == name) {
                    return Err(FmuError::InvalidArgument(format!("{f}: unknown log category {name:?}")));
                }
            }
            inst.set_debug_logging(on);
            Ok(())
        })
    }
}

/// Get values of one type: the counts (FMI 2 passes `n_values = nvr`), the value references,
/// then the result array, then `get` writes into it.
///
/// # Safety
/// `c` is null or a live handle; `vr` is null or `nvr` readable, `values` null or `n_values`
/// writable elements.
pub unsafe fn get<T>(
    c: *mut c_void,
    f: &str,
    names: &Names,
    vr: *const u32,
    nvr: usize,
    values: *mut T,
    n_values: usize,
    get: Get<T>,
) -> RawStatus {
    // SAFETY: the caller's contract on the arguments.
    unsafe {
        call(c, |inst| {
            check_n_values(f, nvr, n_values)?;
            let vrs = input(f, vr, nvr, names.vr)?;
            let out = output(f, values, n_values, names.values)?;
            get(inst, f, vrs, out)
        })
    }
}

/// Set values of one type, checked like [`get`].
///
/// # Safety
/// As [`get`], with `values` readable.
pub unsafe fn set<T>(
    c: *mut c_void,
    f: &str,
    names: &Names,
    vr: *const u32,
    nvr: usize,
    values: *const T,
    n_values: usize,
    set: Set<T>,
) -> RawStatus {
    // SAFETY: the caller's contract on the arguments.
    unsafe {
        call(c, |inst| {
            check_n_values(f, nvr, n_values)?;
            let vrs = input(f, vr, nvr, names.vr)?;
            let vals = input(f, values, n_values, names.values)?;
            set(inst, f, vrs, vals)
        })
    }
}

/// Get or set of a type the model has no variables of: n = 0 is OK, any value reference is an
/// Error naming it. `values` is checked for NULL only if `check_values` (FMI 2 does).
///
/// # Safety
/// `c` is null or a live handle; `vr` is null or `nvr` readable elements.
pub unsafe fn no_such_type(
    c: *mut c_void,
    f: &str,
    names: &Names,
    vr: *const u32,
    nvr: usize,
    values: *const c_void,
    n_values: usize,
    check_values: bool,
    allowed: u32,
    type_name: &str,
) -> RawStatus {
    // SAFETY: the caller's contract on the arguments.
    unsafe {
        call(c, |inst| {
            check_n_values(f, nvr, n_values)?;
            let vrs = input(f, vr, nvr, names.vr)?;
            if check_values && n_values > 0 && values.is_null() {
                return Err(FmuError::InvalidArgument(format!("{f}: {} is NULL", names.values)));
            }
            inst.no_such_type(f, allowed, vrs, type_name)
        })
    }
}

/// GetFMUState: a new state (`*slot` NULL), or one of this instance's overwritten in place.
///
/// # Safety
/// `c` is null or a live handle; `slot` is null or writable.
pub unsafe fn get_fmu_state(c: *mut c_void, f: &str, names: &Names, slot: *mut *mut c_void) -> RawStatus {
    // SAFETY: the caller's contract on `c` and `slot`.
    unsafe {
        call(c, |inst| {
            let slot = out_ref(f, slot, names.fmu_state)?;
            inst.check_phase(f, mask::FMU_STATE)?;
            *slot = inst.get_fmu_state(f, *slot as usize)? as *mut c_void;
            Ok(())
        })
    }
}

/// SetFMUState: the state's simulator and phase (the handle is looked up, never dereferenced).
///
/// # Safety
/// `c` is null or a live handle.
pub unsafe fn set_fmu_state(c: *mut c_void, f: &str, names: &Names, state: *mut c_void) -> RawStatus {
    // SAFETY: the caller's contract on `c`.
    unsafe {
        call(c, |inst| {
            if state.is_null() {
                return Err(FmuError::InvalidArgument(format!("{f}: {} is NULL", names.fmu_state)));
            }
            inst.check_phase(f, mask::FMU_STATE)?;
            inst.set_fmu_state(f, state as usize)
        })
    }
}

/// FreeFMUState (`slot` or `*slot` NULL: nothing to do); `*slot` becomes NULL.
///
/// # Safety
/// `c` is null or a live handle; `slot` is null or writable.
pub unsafe fn free_fmu_state(c: *mut c_void, f: &str, slot: *mut *mut c_void) -> RawStatus {
    // SAFETY: the caller's contract on `c` and `slot`.
    unsafe {
        call(c, |inst| {
            let Some(slot) = slot.as_mut() else {
                return Ok(());
            };
            inst.free_fmu_state(f, *slot as usize)?;
            *slot = std::ptr::null_mut();
            Ok(())
        })
    }
}

/// SerializedFMUStateSize.
///
/// # Safety
/// `c` is null or a live handle; `size` is null or writable.
pub unsafe fn serialized_size(c: *mut c_void, f: &str, state: *mut c_void, size: *mut usize) -> RawStatus {
    // SAFETY: the caller's contract on `c` and `size`.
    unsafe {
        call(c, |inst| {
            let out = out_ref(f, size, "size")?;
            *out = inst.serialize_fmu_state(f, state as usize)?.len();
            Ok(())
        })
    }
}

/// SerializeFMUState into `size` bytes at `buffer` (at least the state's size).
///
/// # Safety
/// `c` is null or a live handle; `buffer` is null or `size` writable bytes.
pub unsafe fn serialize(c: *mut c_void, f: &str, state: *mut c_void, buffer: *mut u8, size: usize) -> RawStatus {
    // SAFETY: the caller's contract on `c` and `buffer`.
    unsafe {
        call(c, |inst| {
            let bytes = inst.serialize_fmu_state(f, state as usize)?;
            if size < bytes.len() {
                return Err(FmuError::InvalidArgument(format!(
                    "{f}: size = {size} is smaller than the state ({} bytes)",
                    bytes.len()
                )));
            }
            let out = output(f, buffer, size, "serializedState")?;
            out[..bytes.len()].copy_from_slice(&bytes);
            Ok(())
        })
    }
}

/// DeserializeFMUState (checked: format version, model, size, checksum, values) into `*slot`.
///
/// # Safety
/// `c` is null or a live handle; `bytes` is null or `size` readable bytes; `slot` is null or
/// writable.
pub unsafe fn deserialize(
    c: *mut c_void,
    f: &str,
    names: &Names,
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
) -> RawStatus {
    // SAFETY: the caller's contract on the arguments.
    unsafe {
        call(c, |inst| {
            let bytes = input(f, bytes, size, "serializedState")?;
            let slot = out_ref(f, slot, names.fmu_state)?;
            *slot = inst.deserialize_fmu_state(f, bytes, *slot as usize)? as *mut c_void;
            Ok(())
        })
    }
}

/// The arrays of a derivative call and their names (unknowns, knowns, seed, sensitivity).
pub struct DerivativeArgs {
    /// Value references of the unknowns.
    pub unknowns: (*const u32, usize),
    /// Value references of the knowns.
    pub knowns: (*const u32, usize),
    /// The seed.
    pub seed: (*const f64, usize),
    /// The result.
    pub sensitivity: (*mut f64, usize),
    /// The four argument names, in that order.
    pub names: [&'static str; 4],
}

/// Directional (`adjoint = false`: sensitivity = J seed) or adjoint (sensitivity = Jᵀ seed)
/// derivatives. The seed and sensitivity counts must match the knowns and unknowns (FMI 2
/// passes them equal by construction).
///
/// # Safety
/// `c` is null or a live handle; every array is null or has its count of elements (readable,
/// `sensitivity` writable).
pub unsafe fn derivative(c: *mut c_void, f: &str, a: DerivativeArgs, adjoint: bool) -> RawStatus {
    let (nu, nk, ns, nsens) = (a.unknowns.1, a.knowns.1, a.seed.1, a.sensitivity.1);
    // SAFETY: the caller's contract on the arguments.
    unsafe {
        call(c, |inst| {
            if !adjoint && (ns != nk || nsens != nu) {
                return Err(FmuError::InvalidArgument(format!(
                    "{f}: nSeed = {ns} must equal nKnowns = {nk} and nSensitivity = {nsens} must equal nUnknowns = {nu}"
                )));
            }
            if adjoint && (ns != nu || nsens != nk) {
                return Err(FmuError::InvalidArgument(format!(
                    "{f}: nSeed = {ns} must equal nUnknowns = {nu} and nSensitivity = {nsens} must equal nKnowns = {nk}"
                )));
            }
            let [n_unknowns, n_knowns, n_seed, n_sensitivity] = a.names;
            let unknowns = input(f, a.unknowns.0, nu, n_unknowns)?;
            let knowns = input(f, a.knowns.0, nk, n_knowns)?;
            let seed = input(f, a.seed.0, ns, n_seed)?;
            let out = output(f, a.sensitivity.0, nsens, n_sensitivity)?;
            if adjoint {
                inst.adjoint_derivative(f, unknowns, knowns, seed, out)
            } else {
                inst.directional_derivative(f, unknowns, knowns, seed, out)
            }
        })
    }
}

/// A Model Exchange call reading `n` values at `x` (`what` names the array).
///
/// # Safety
/// `c` is null or a live handle; `x` is null or `n` readable values.
pub unsafe fn me_in(
    c: *mut c_void,
    f: &str,
    what: &str,
    x: *const f64,
    n: usize,
    body: fn(&mut Instance, &str, &[f64]) -> CallResult<()>,
) -> RawStatus {
    // SAFETY: the caller's contract on `c` and `x`.
    unsafe {
        call(c, |inst| {
            let x = input(f, x, n, what)?;
            body(inst, f, x)
        })
    }
}

/// A Model Exchange call writing `n` values to `out` (`what` names the array).
///
/// # Safety
/// `c` is null or a live handle; `out` is null or `n` writable values.
pub unsafe fn me_out(
    c: *mut c_void,
    f: &str,
    what: &str,
    out: *mut f64,
    n: usize,
    body: fn(&mut Instance, &str, &mut [f64]) -> CallResult<()>,
) -> RawStatus {
    // SAFETY: the caller's contract on `c` and `out`.
    unsafe {
        call(c, |inst| {
            let out = output(f, out, n, what)?;
            body(inst, f, out)
        })
    }
}

/// CompletedIntegratorStep: never asks for event mode or termination (both results set to
/// false / 0).
///
/// # Safety
/// `c` is null or a live handle; `enter_event_mode` and `terminate` are null or writable.
pub unsafe fn completed_integrator_step<T: Default>(
    c: *mut c_void,
    f: &str,
    enter_event_mode: *mut T,
    terminate: *mut T,
) -> RawStatus {
    // SAFETY: the caller's contract on the arguments.
    unsafe {
        call(c, |inst| {
            let ev = out_ref(f, enter_event_mode, "enterEventMode")?;
            let term = out_ref(f, terminate, "terminateSimulation")?;
            inst.completed_integrator_step(f)?;
            *ev = T::default();
            *term = T::default();
            Ok(())
        })
    }
}
