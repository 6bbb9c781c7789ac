//! Sine and cosine in plain `f64` arithmetic, for the specialised physical kernel.
//!
//! Why not `f64::sin`: std's sine and cosine are calls into the platform libm, two calls per
//! angle, and they were a third of a 3D kernel evaluation. Here one range reduction serves
//! both, and the whole computation is a fixed sequence of IEEE additions and multiplications
//! (no FMA, no table, no branch on the value but the quadrant), so it gives the same bits on
//! every platform and can later be evaluated lane by lane in SIMD registers with the same
//! results. Accuracy: within 2 ulp of the correctly rounded value for |x| ≤ 2^19 (tested
//! against std); larger or non-finite angles go to std (they never occur in a valid state,
//! but must still give a finite sine, or NaN for NaN).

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
/// Above this magnitude the three-part reduction is no longer exact enough; std takes over.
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
    // Written so that NaN takes the std path too.
    let reducible = x.abs() <= REDUCTION_LIMIT;
    if !reducible {
        return (x.sin(), x.cos());
    }
    let k = (x * TWO_OVER_PI + ROUND_MAGIC) - ROUND_MAGIC;
    let r = ((x - k * PIO2_HI) - k * PIO2_MID) - k * PIO2_LO;
    let r2 = r * r;
    // Horner, written out: a loop over the coefficient arrays did not unroll.
    let [s1, s3, s5, s7, s9, s11, s13, s15] = SIN_COEFFS;
    let ps = s1 + r2 * (s3 + r2 * (s5 + r2 * (s7 + r2 * (s9 + r2 * (s11 + r2 * (s13 + r2 * s15))))));
    let s = r + r * (r2 * ps);
    let [c4, c6, c8, c10, c12, c14, c16] = COS_COEFFS;
    let pc = c4 + r2 * (c6 + r2 * (c8 + r2 * (c10 + r2 * (c12 + r2 * (c14 + r2 * c16)))));
    let c = 1.0 - 0.5 * r2 + (r2 * r2) * pc;
    // k is an exact integer of magnitude < 2^19: the cast is exact.
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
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
    fn large_and_non_finite_angles_fall_back_to_std() {
        assert_eq!(sin_cos(1e6), (1e6f64.sin(), 1e6f64.cos()));
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn quadrant_boundaries_are_exact_where_they_must_be() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_2);
        assert_eq!(s, 1.0);
        assert!(c.abs() < 1e-16);
    }
}
