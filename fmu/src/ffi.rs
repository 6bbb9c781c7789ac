//! Helpers shared by the two C APIs: panic guard, checked slices, C strings.

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Run `f`, turning a panic into `on_panic` (a Rust panic never unwinds into the importer).
#[inline]
pub fn guard<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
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
