//! Sine and cosine in plain `f64` arithmetic, for the specialised physical kernel.
//!
//! Why not `f64::sin`: std's sine and cosine are calls into the platform libm, two calls per
//! angle, and they were a third of a 3D kernel evaluation. Here one range reduction serves
//! both, and the whole computation is a fixed sequence of IEEE additions and multiplications
//! (no FMA, no table, no branch on the value but the quadrant), so it gives the same bits on
//! every platform and is evaluated lane by lane in SIMD registers with the same results
//! ([`sin_cos_x4`], for the kernel's four-environment lanes). Accuracy: within 2 ulp of the correctly rounded value for |x| ≤ 2^19 (tested
//! against std); larger or non-finite angles go to the `libm` crate, a pure-Rust port of
//! musl's (they never occur in a valid state, but must still give a finite sine, or NaN for
//! NaN, and the same one on every machine: the platform libm's sine rounds differently from
//! one CPU to the next, see [`crate::math`]).

use crate::lanes::{F64x4, LANES, Lane, lanes};

/// π/2 split into three parts (Cody–Waite): the first two have short mantissas (their
/// trailing 22 and 21 bits are zero), so `k · PIO2_HI` and `k · PIO2_MID` are exact for
/// |k| < 2^20 and the reduction `x − k π/2` loses nothing to cancellation.
const PIO2_HI: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_MID: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_LO: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
/// 2/π, rounded.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// Adding and subtracting 1.5 · 2^52 rounds a double of magnitude < 2^51 to the nearest
/// integer (ties to even) with two additions: no `round` call, which is a libm call on the
/// baseline x86-64 target.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
/// Above this magnitude the three-part reduction is no longer exact enough; `libm` takes over.
const REDUCTION_LIMIT: f64 = 524_288.0;

/// Taylor coefficients (−1)^k / (2k+1)! of sin r / r in r², from k = 1; the first omitted
/// term, r^19/19!, is below 1e-19 on |r| ≤ π/4.
const SIN_COEFFS: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];
/// Taylor coefficients (−1)^k / (2k)! of cos r in r², from k = 2 (the first omitted term,
/// r^18/18!, is below 3e-18 on |r| ≤ π/4).
const COS_COEFFS: [f64; 7] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// `(sin x, cos x)`.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    // Written so that NaN takes the fallback too.
    let reducible = x.abs() <= REDUCTION_LIMIT;
    if !reducible {
        return (libm::sin(x), libm::cos(x));
    }
    let (k, s, c) = reduced(x);
    let k = k - ROUND_MAGIC;
    // k is an exact integer of magnitude < 2^19: the cast is exact.
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// [`sin_cos`] of four lanes: the same operations per lane, the quadrant chosen by selects on
/// bit patterns instead of a branch; a lane that is not reducible (large or non-finite) is
/// recomputed by [`sin_cos`] itself.
#[inline(always)]
pub(crate) fn sin_cos_x4(x: F64x4) -> (F64x4, F64x4) {
    let (shifted, s, c) = reduced(x);
    // `shifted` = 1.5 · 2^52 + k has a unit last place: its mantissa is 2^51 + k, whose two
    // low bits are k mod 4, the quadrant [`sin_cos`] matches on.
    let q = shifted.to_bits();
    let (s, c) = (s.to_bits(), c.to_bits());
    const SIGN: u64 = 1 << 63;
    // Quadrants 1 and 3 swap sine and cosine; the sine is negated in 2 and 3, the cosine in
    // 1 and 2 (negation flips the sign bit, as `-s` does).
    let swap = lanes!(i => 0u64.wrapping_sub(q[i] & 1));
    let sin = lanes!(i => ((c[i] & swap[i]) | (s[i] & !swap[i])) ^ ((q[i] << 62) & SIGN));
    let cos = lanes!(i => ((s[i] & swap[i]) | (c[i] & !swap[i])) ^ ((q[i].wrapping_add(1) << 62) & SIGN));
    let (mut sin, mut cos) = (F64x4::from_bits(sin), F64x4::from_bits(cos));
    // Written so that NaN is not reducible, as in [`sin_cos`].
    let reducible = lanes!(i => x.0[i].abs() <= REDUCTION_LIMIT);
    if reducible != [true; LANES] {
        for i in 0..LANES {
            if !reducible[i] {
                (sin.0[i], cos.0[i]) = sin_cos(x.0[i]);
            }
        }
    }
    (sin, cos)
}

/// The reduction and both polynomials: `(x · 2/π + 1.5 · 2^52, sin r, cos r)` with
/// `r = x − k π/2`, `k` the nearest integer to `x · 2/π`. Meaningful for reducible `x`.
#[inline(always)]
fn reduced<L: Lane>(x: L) -> (L, L, L) {
    let shifted = x * TWO_OVER_PI + ROUND_MAGIC;
    let k = shifted - ROUND_MAGIC;
    let r = ((x - k * PIO2_HI) - k * PIO2_MID) - k * PIO2_LO;
    let r2 = r * r;
    let c = L::splat;
    // Horner, written out: a loop over the coefficient arrays did not unroll.
    let [s1, s3, s5, s7, s9, s11, s13, s15] = SIN_COEFFS;
    let ps =
        c(s1) + r2 * (c(s3) + r2 * (c(s5) + r2 * (c(s7) + r2 * (c(s9) + r2 * (c(s11) + r2 * (c(s13) + r2 * s15))))));
    let s = r + r * (r2 * ps);
    let [c4, c6, c8, c10, c12, c14, c16] = COS_COEFFS;
    let pc = c(c4) + r2 * (c(c6) + r2 * (c(c8) + r2 * (c(c10) + r2 * (c(c12) + r2 * (c(c14) + r2 * c16)))));
    let cs = c(1.0) - r2 * 0.5 + (r2 * r2) * pc;
    (shifted, s, cs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite doubles of the same sign, or
    /// an absolute measure near zero (where ulps shrink without bound).
    fn ulps(a: f64, b: f64) -> f64 {
        let scale = b.abs().max(f64::MIN_POSITIVE);
        (a - b).abs() / (scale * f64::EPSILON)
    }

    #[test]
    fn the_three_parts_of_pi_over_2_round_to_it_and_have_short_mantissas() {
        // Checked once in exact rational arithmetic: HI + MID + LO − π/2 = −6.4e-38 · π/2.
        assert_eq!(PIO2_HI + PIO2_MID, std::f64::consts::FRAC_PI_2);
        assert_eq!((PIO2_HI + PIO2_MID) + PIO2_LO, std::f64::consts::FRAC_PI_2);
        assert!(PIO2_LO.abs() < 1e-20 && PIO2_MID.abs() < 1e-10);
        // The short mantissas: k · HI and k · MID exact for |k| < 2^20.
        assert_eq!(PIO2_HI.to_bits() & ((1 << 22) - 1), 0);
        assert_eq!(PIO2_MID.to_bits() & ((1 << 21) - 1), 0);
    }

    #[test]
    // std's functions as the independent reference.
    #[allow(clippy::disallowed_methods)]
    fn sine_and_cosine_are_within_two_ulp_of_std_on_a_dense_grid() {
        let mut worst: f64 = 0.0;
        for i in -400_000..=400_000 {
            let x = f64::from(i) * 2.5e-5 * std::f64::consts::PI;
            let (s, c) = sin_cos(x);
            worst = worst.max(ulps(s, x.sin())).max(ulps(c, x.cos()));
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
    }

    #[test]
    #[allow(clippy::disallowed_methods)]
    fn large_and_non_finite_angles_fall_back_to_the_portable_libm() {
        assert_eq!(sin_cos(1e6), (libm::sin(1e6), libm::cos(1e6)));
        // Still sine and cosine: within an ulp of std's (a different implementation).
        assert!(ulps(sin_cos(1e6).0, 1e6f64.sin()) <= 1.0 && ulps(sin_cos(-1e300).1, (-1e300f64).cos()) <= 1.0);
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn the_four_lane_form_gives_the_scalar_bits_in_every_lane() {
        let special = [
            0.0,
            -0.0,
            REDUCTION_LIMIT,
            -REDUCTION_LIMIT,
            1e6,
            -1e300,
            f64::INFINITY,
            f64::NAN,
        ];
        let grid = (-20_000..=20_000).map(|i| f64::from(i) * 1.3e-3 * std::f64::consts::PI);
        let xs: Vec<f64> = grid.chain(special).collect();
        for (j, quad) in xs.chunks(LANES).enumerate() {
            // Rotate the values through the lanes so that every lane sees every kind.
            let x = F64x4(std::array::from_fn(|l| quad[(l + j) % quad.len()]));
            let (s, c) = sin_cos_x4(x);
            for l in 0..LANES {
                let (es, ec) = sin_cos(x.0[l]);
                let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
                assert!(same(s.0[l], es) && same(c.0[l], ec), "x = {:e}", x.0[l]);
            }
        }
    }

    #[test]
    fn quadrant_boundaries_are_exact_where_they_must_be() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_2);
        assert_eq!(s, 1.0);
        assert!(c.abs() < 1e-16);
    }
}
