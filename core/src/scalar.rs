//! The number type the dynamics are written over.
//!
//! Every force, tension and acceleration function is generic over [`Real`], so the same code
//! runs on `f64` (simulation) and on [`Dual`] numbers (forward-mode automatic differentiation).
//! That is how the Jacobians are exact for every variant and integrator, quirks included,
//! without a second hand-derived copy of the physics that could drift from the first.

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number as the dynamics need it: field operations, a few elementary functions, and
/// access to the plain value (branches such as "is this cable slack" are decided on it).
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (zero derivative).
    fn cst(v: f64) -> Self;
    /// The value, derivatives dropped.
    fn value(self) -> f64;
    /// The same derivatives with the value `v` (for `f64`: `v`).
    fn with_value(self, v: f64) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Zero.
    #[inline]
    fn zero() -> Self {
        Self::cst(0.0)
    }
    /// The slice as plain `f64` values if `Self` is `f64`, else None: how the model hands
    /// plain simulation to its specialised kernel without giving up the generic signature.
    #[inline]
    fn as_plain(x: &[Self]) -> Option<&[f64]> {
        let _ = x;
        None
    }
    /// Mutable form of [`Real::as_plain`].
    #[inline]
    fn as_plain_mut(x: &mut [Self]) -> Option<&mut [f64]> {
        let _ = x;
        None
    }
}

impl Real for f64 {
    #[inline]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
    #[inline]
    fn with_value(self, v: f64) -> Self {
        v
    }
    #[inline]
    fn sin(self) -> Self {
        crate::trig::sin_cos(self).0
    }
    #[inline]
    fn cos(self) -> Self {
        crate::trig::sin_cos(self).1
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn as_plain(x: &[Self]) -> Option<&[f64]> {
        Some(x)
    }
    #[inline]
    fn as_plain_mut(x: &mut [Self]) -> Option<&mut [f64]> {
        Some(x)
    }
}

/// A dual number with `W` derivative lanes: `v + Σ d_i ε_i` with `ε_i ε_j = 0`.
///
/// `W` lanes push `W` tangent directions through one evaluation, so a Jacobian with `m`
/// columns costs `ceil(m / W)` evaluations; the lane loops are fixed-length and vectorise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const W: usize> {
    /// The value.
    pub v: f64,
    /// The derivative along each of the `W` seeded directions.
    pub d: [f64; W],
}

impl<const W: usize> Dual<W> {
    /// A variable seeded with derivative 1 in `lane` (or a constant if `lane >= W`).
    #[inline]
    pub fn seeded(v: f64, lane: usize) -> Self {
        let mut d = [0.0; W];
        if lane < W {
            d[lane] = 1.0;
        }
        Self { v, d }
    }

    #[inline]
    fn chain(self, v: f64, dv: f64) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x *= dv;
        }
        Self { v, d }
    }
}

impl<const W: usize> Add for Dual<W> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut d = self.d;
        for i in 0..W {
            d[i] += o.d[i];
        }
        Self { v: self.v + o.v, d }
    }
}
impl<const W: usize> Sub for Dual<W> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        let mut d = self.d;
        for i in 0..W {
            d[i] -= o.d[i];
        }
        Self { v: self.v - o.v, d }
    }
}
impl<const W: usize> Mul for Dual<W> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut d = [0.0; W];
        for i in 0..W {
            d[i] = self.d[i] * o.v + self.v * o.d[i];
        }
        Self { v: self.v * o.v, d }
    }
}
impl<const W: usize> Div for Dual<W> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        // The value is computed exactly as f64 division does, so a dual evaluation's value
        // is bit-identical to the plain one.
        let inv = 1.0 / o.v;
        let q = self.v / o.v;
        let mut d = [0.0; W];
        for i in 0..W {
            d[i] = (self.d[i] - q * o.d[i]) * inv;
        }
        Self { v: q, d }
    }
}
impl<const W: usize> Neg for Dual<W> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x = -*x;
        }
        Self { v: -self.v, d }
    }
}
impl<const W: usize> AddAssign for Dual<W> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<const W: usize> SubAssign for Dual<W> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl<const W: usize> MulAssign for Dual<W> {
    #[inline]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}
impl<const W: usize> Add<f64> for Dual<W> {
    type Output = Self;
    #[inline]
    fn add(self, o: f64) -> Self {
        Self {
            v: self.v + o,
            d: self.d,
        }
    }
}
impl<const W: usize> Sub<f64> for Dual<W> {
    type Output = Self;
    #[inline]
    fn sub(self, o: f64) -> Self {
        Self {
            v: self.v - o,
            d: self.d,
        }
    }
}
impl<const W: usize> Mul<f64> for Dual<W> {
    type Output = Self;
    #[inline]
    fn mul(self, o: f64) -> Self {
        self.chain(self.v * o, o)
    }
}
impl<const W: usize> Div<f64> for Dual<W> {
    type Output = Self;
    #[inline]
    fn div(self, o: f64) -> Self {
        self.chain(self.v / o, 1.0 / o)
    }
}

impl<const W: usize> Real for Dual<W> {
    #[inline]
    fn cst(v: f64) -> Self {
        Self { v, d: [0.0; W] }
    }
    #[inline]
    fn value(self) -> f64 {
        self.v
    }
    #[inline]
    fn with_value(self, v: f64) -> Self {
        Self { v, ..self }
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = crate::trig::sin_cos(self.v);
        self.chain(s, c)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = crate::trig::sin_cos(self.v);
        self.chain(c, -s)
    }
    #[inline]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    // The expected values from std's functions: an independent implementation.
    #[allow(clippy::disallowed_methods)]
    fn dual_derivatives_match_calculus() {
        let x = Dual::<2>::seeded(0.7, 0);
        let y = Dual::<2>::seeded(1.3, 1);
        let f = (x * y).sin() + x.sqrt() / y - y.cos() * 3.0;
        let dfdx = (0.7f64 * 1.3).cos() * 1.3 + 0.5 / 0.7f64.sqrt() / 1.3;
        let dfdy = (0.7f64 * 1.3).cos() * 0.7 - 0.7f64.sqrt() / (1.3 * 1.3) + 3.0 * 1.3f64.sin();
        assert!((f.d[0] - dfdx).abs() < 1e-14);
        assert!((f.d[1] - dfdy).abs() < 1e-14);
    }
}
