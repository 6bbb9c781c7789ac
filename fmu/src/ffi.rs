//! The argument marshalling both C APIs share: panic guards, instance handles, checked slices
//! and pointers from raw arguments, C strings, and the one mapping of a call's result to a C
//! status. `fmi2` and `fmi3` (and the bodies in `shims`) are built on these; nothing here knows
//! an FMI version.

use std::ffi::{CStr, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::instance::{CallResult, FmuError, Instance, Status};

/// A C status code: `fmi2Status` and `fmi3Status` are both C `int`s with the same values
/// (OK 0, Warning 1, Discard 2, Error 3, Fatal 4).
pub type RawStatus = i32;

/// OK.
pub const OK: RawStatus = 0;
/// Error.
pub const ERROR: RawStatus = 3;
/// Fatal.
pub const FATAL: RawStatus = 4;

/// The C code of a status.
#[inline]
pub fn code(s: Status) -> RawStatus {
    s as RawStatus
}

/// Run `f`, turning a panic into `on_panic` (a Rust panic never unwinds into the importer).
#[inline]
pub fn guard<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
}

/// The handle (`fmi2Component`, `fmi3Instance`) of a new instance: the boxed instance, or NULL.
pub fn into_handle(inst: Option<Instance>) -> *mut c_void {
    match inst {
        Some(inst) => Box::into_raw(Box::new(inst)) as *mut c_void,
        None => std::ptr::null_mut(),
    }
}

/// FreeInstance: drop the instance behind `c` (NULL: nothing to do), with every FMU state it
/// still holds. Guarded.
///
/// # Safety
/// `c` is null or a handle from [`into_handle`] not yet freed; it is not used afterwards.
pub unsafe fn free_handle(c: *mut c_void) {
    guard((), || {
        if !c.is_null() {
            // SAFETY: a handle from `into_handle` (a leaked `Box<Instance>`), freed once.
            drop(unsafe { Box::from_raw(c as *mut Instance) });
        }
    })
}

/// The instance behind a handle.
///
/// # Safety
/// `c` is null or a handle from [`into_handle`] not yet freed.
unsafe fn instance<'a>(c: *mut c_void) -> Option<&'a mut Instance> {
    // SAFETY: null or a live `Box<Instance>` (the caller's contract).
    unsafe { (c as *mut Instance).as_mut() }
}

/// Run a call on instance `c`: a panic becomes Fatal and poisons the instance (it never
/// unwinds into the importer).
///
/// # Safety
/// `c` is null or a handle from [`into_handle`] not yet freed.
pub unsafe fn guard_instance(c: *mut c_void, f: impl FnOnce() -> RawStatus) -> RawStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(s) => s,
        Err(_) => {
            // SAFETY: the handle the call was made with (the caller's contract); a panic does
            // not free it.
            if let Some(i) = unsafe { instance(c) } {
                i.poison();
            }
            FATAL
        }
    }
}

/// The common frame of every call on an instance: guarded ([`guard_instance`]); a NULL handle
/// is Error, a poisoned instance Error with a message; then `body`. This is the edge where a
/// call's [`FmuError`] is mapped, once, to its FMI status and logged message
/// ([`Instance::report`]).
///
/// # Safety
/// `c` is null or a handle from [`into_handle`] not yet freed.
pub unsafe fn call(c: *mut c_void, body: impl FnOnce(&mut Instance) -> CallResult<()>) -> RawStatus {
    // SAFETY: the caller's contract on `c`.
    unsafe {
        guard_instance(c, || match instance(c) {
            Some(i) if i.is_poisoned() => code(i.report(FmuError::Poisoned)),
            Some(i) => match body(i) {
                Ok(()) => OK,
                Err(e) => code(i.report(e)),
            },
            None => ERROR,
        })
    }
}

/// An input slice: empty when `n == 0` (the pointer may then be null), `None` if null with n > 0.
///
/// # Safety
/// If non-null, `p` must point to `n` readable `T`.
#[inline]
pub unsafe fn in_slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the caller guarantees `n` readable elements.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// An output slice, like [`in_slice`].
///
/// # Safety
/// If non-null, `p` must point to `n` writable `T`.
#[inline]
pub unsafe fn out_slice<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the caller guarantees `n` writable elements.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// `Some(v)`, or Error with "`function`: `what` is NULL" logged.
fn non_null<T>(function: &str, v: Option<T>, what: &str) -> CallResult<T> {
    v.ok_or_else(|| FmuError::InvalidArgument(format!("{function}: {what} is NULL")))
}

/// The argument array `p` of `n` elements ([`in_slice`]); NULL with n > 0 is an Error naming it.
///
/// # Safety
/// If non-null, `p` must point to `n` readable `T`.
pub unsafe fn input<'a, T>(function: &str, p: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    // SAFETY: the caller's contract on `p`.
    non_null(function, unsafe { in_slice(p, n) }, what)
}

/// The result array `p` of `n` elements ([`out_slice`]); NULL with n > 0 is an Error naming it.
///
/// # Safety
/// If non-null, `p` must point to `n` writable `T`.
pub unsafe fn output<'a, T>(function: &str, p: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    // SAFETY: the caller's contract on `p`.
    non_null(function, unsafe { out_slice(p, n) }, what)
}

/// The single result `*p`; NULL is an Error naming it.
///
/// # Safety
/// If non-null, `p` must be valid for writes of one `T`.
pub unsafe fn out_ref<'a, T>(function: &str, p: *mut T, what: &str) -> CallResult<&'a mut T> {
    // SAFETY: the caller's contract on `p`.
    non_null(function, unsafe { p.as_mut() }, what)
}

/// FMI 3's `nValues` must equal `nValueReferences` (every variable is a scalar).
pub fn check_n_values(function: &str, nvr: usize, n_values: usize) -> CallResult<()> {
    if nvr == n_values {
        Ok(())
    } else {
        Err(FmuError::InvalidArgument(format!(
            "{function}: nValues = {n_values} must equal nValueReferences = {nvr} (every variable is a scalar)"
        )))
    }
}

/// A C string as Rust text ("" for null).
///
/// # Safety
/// If non-null, `p` must be a NUL-terminated string.
pub unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the caller guarantees a NUL-terminated string.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// A C string for a message (interior NULs dropped).
pub fn c_string(s: &str) -> std::ffi::CString {
    std::ffi::CString::new(s.replace('\0', "")).unwrap_or_default()
}
