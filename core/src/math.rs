//! The elementary functions every crate of the product computes with: the same bits on every
//! machine.
//!
//! Why not std's: `f64::sin`, `cos`, `exp`, `ln`, `hypot` and the rest call the platform's
//! libm, and glibc picks its implementation when the library loads, by CPU. Its FMA variants
//! round differently from the SSE2 ones: about one sine, cosine, exponential or power in a
//! thousand changes when the FMA variants are masked (`GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA`,
//! what a CPU without FMA runs; `python tests/glibc_variants.py` counts them on the machine at
//! hand), and the shipped closed-loop results changed with them. Other glibc
//! versions, musl, macOS and Windows differ again. So the product's own code calls these:
//! sine and cosine in plain IEEE arithmetic ([`sin_cos`], the kernel's own), everything else
//! from the `libm` crate, a pure-Rust port of musl's, compiled into the binary like the rest
//! of the code. `clippy.toml` refuses the std functions in the workspace, and the Python
//! suites check that the built extension and FMUs call no platform libm function from the
//! product's code (`env/tests/test_portable_math.py`).

/// `(sin x, cos x)` (within 2 ulp of the correctly rounded values for |x| ≤ 2^19, `libm`'s
/// beyond).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    crate::trig::sin_cos(x)
}

/// Sine, as [`sin_cos`]`(x).0`.
#[inline]
pub fn sin(x: f64) -> f64 {
    crate::trig::sin_cos(x).0
}

/// Cosine, as [`sin_cos`]`(x).1`.
#[inline]
pub fn cos(x: f64) -> f64 {
    crate::trig::sin_cos(x).1
}

/// e^x.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// Base-10 logarithm.
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

/// √(x² + y²) without undue overflow or underflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}
