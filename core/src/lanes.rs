//! The kernel's number type: one environment's `f64`, or four environments' in SIMD lanes.
//!
//! The specialised kernel ([`crate::SpineModel::uses_kernel`]) is written once over [`Lane`];
//! `f64` is today's scalar kernel, [`F64x4`] steps four states of one model side by side, lane
//! `i` computing exactly what the scalar kernel computes for environment `i`: the same IEEE
//! operations in the same order (elementwise, so no reassociation, and no FMA: Rust never
//! contracts `a * b + c`), the value branches of the scalar code turned into selects that give
//! the same bits (see [`Lane::select`]). The lane code is compiled twice, for the build's
//! baseline target and, chosen at run time by `multiversion`, for AVX2 on x86-64 (NEON is
//! aarch64's baseline); elementwise IEEE arithmetic rounds the same in every instruction set,
//! so both give the scalar kernel's bits ([`LanePath`] picks one, for tests and benches).

use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::model::{MAX_CABLES, MAX_STATES, SpineModel, Stack};
use crate::trig;

/// A lane scalar: `f64`, or four `f64` in lanes ([`F64x4`]). Arithmetic with an `f64` on the
/// right applies it to every lane.
pub(crate) trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// One boolean per lane.
    type Mask: Copy;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Square root, per lane.
    fn sqrt(self) -> Self;
    /// `!(self <= 0)` per lane: true for a positive value and for NaN, as the scalar kernel's
    /// `if v <= 0.0 { skip }` goes on with a NaN.
    fn not_le_zero(self) -> Self::Mask;
    /// Both masks.
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Whether any lane is set (the scalar kernel's branch: no lane set, nothing to do).
    fn any(m: Self::Mask) -> bool;
    /// `a` where `m` is set, else `b`. An update that a scalar branch skips must leave the
    /// skipped lane's bits: `acc − select(m, f, +0)` and `acc + select(m, f, −0)` do (those
    /// zeros are the exact identities of IEEE subtraction and addition, `−0` included),
    /// `acc + select(m, f, +0)` does not (`−0 + +0` is `+0`).
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `(sin x, cos x)` of [`crate::trig`], per lane.
    fn sin_cos(self) -> (Self, Self);
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn not_le_zero(self) -> bool {
        let skipped = self <= 0.0;
        !skipped
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        trig::sin_cos(self)
    }
}

/// Environments per pass of the kernel's SIMD lanes ([`SpineModel::integrate_lanes`],
/// [`crate::Spine::advance_all`]).
pub const LANES: usize = 4;

/// Four `f64` lanes, one environment each. Aligned to 32 bytes so that a lane vector is one
/// AVX2 register load; the elementwise operations are plain array loops that LLVM turns into
/// vector instructions of the target the calling code is compiled for.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct F64x4(pub(crate) [f64; LANES]);

/// Four lane masks, all ones or all zeros, aligned as [`F64x4`].
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct Mask4([u64; LANES]);

/// `F64x4([f(0), f(1), f(2), f(3)])` written out: explicit lanes, which LLVM's SLP
/// vectoriser packs into one vector instruction (`array::map` and `array::from_fn` closures
/// were left as scalar code).
macro_rules! lanes {
    ($i:ident => $e:expr) => {
        [
            {
                let $i = 0usize;
                $e
            },
            {
                let $i = 1usize;
                $e
            },
            {
                let $i = 2usize;
                $e
            },
            {
                let $i = 3usize;
                $e
            },
        ]
    };
}
pub(crate) use lanes;

impl F64x4 {
    /// The bit patterns.
    #[inline(always)]
    pub(crate) fn to_bits(self) -> [u64; LANES] {
        lanes!(i => self.0[i].to_bits())
    }
    /// Lanes from bit patterns.
    #[inline(always)]
    pub(crate) fn from_bits(b: [u64; LANES]) -> Self {
        Self(lanes!(i => f64::from_bits(b[i])))
    }
}

macro_rules! lane_ops {
    ($($tr:ident $method:ident $op:tt),*) => {$(
        impl $tr for F64x4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, b: Self) -> Self {
                let (a, b) = (self.0, b.0);
                Self([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
        impl $tr<f64> for F64x4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, b: f64) -> Self {
                let a = self.0;
                Self([a[0] $op b, a[1] $op b, a[2] $op b, a[3] $op b])
            }
        }
    )*};
}
lane_ops!(Add add +, Sub sub -, Mul mul *, Div div /);

impl Neg for F64x4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let a = self.0;
        Self([-a[0], -a[1], -a[2], -a[3]])
    }
}

impl Lane for F64x4 {
    type Mask = Mask4;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let a = self.0;
        Self([a[0].sqrt(), a[1].sqrt(), a[2].sqrt(), a[3].sqrt()])
    }
    #[inline(always)]
    fn not_le_zero(self) -> Mask4 {
        Mask4(lanes!(i => if self.0[i] <= 0.0 { 0 } else { u64::MAX }))
    }
    #[inline(always)]
    fn and(a: Mask4, b: Mask4) -> Mask4 {
        Mask4(lanes!(i => a.0[i] & b.0[i]))
    }
    #[inline(always)]
    fn any(m: Mask4) -> bool {
        (m.0[0] | m.0[1] | m.0[2] | m.0[3]) != 0
    }
    #[inline(always)]
    fn select(m: Mask4, a: Self, b: Self) -> Self {
        let (a, b) = (a.to_bits(), b.to_bits());
        Self::from_bits(lanes!(i => (a[i] & m.0[i]) | (b[i] & !m.0[i])))
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        trig::sin_cos_x4(self)
    }
}

/// Which code [`crate::SpineModel::integrate_lanes_on`] steps a batch with. Every path gives
/// the same bits; they differ in speed only.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LanePath {
    /// Four environments per pass, in the lane code compiled for the best instruction set
    /// this CPU has (detected once, at the first call): AVX2 on x86-64, else the baseline.
    #[default]
    Dispatched,
    /// Four environments per pass, in the lane code compiled for the build's baseline target
    /// (SSE2 on x86-64): the fallback [`Self::Dispatched`] takes on a CPU without AVX2.
    Baseline,
    /// One environment at a time on the scalar kernel, as [`crate::SpineModel::integrate`].
    Scalar,
}

/// Up to four environments' states and rest lengths of one model in lanes; lanes past the
/// last environment repeat it (their results are dropped).
pub(crate) struct LaneBlock {
    pub(crate) x: Stack<F64x4, MAX_STATES>,
    pub(crate) u: Stack<F64x4, MAX_CABLES>,
}

impl LaneBlock {
    /// Environments `0..envs` (1 to 4) from `state(i)` and `input(i)`.
    pub(crate) fn gather<'a>(
        envs: usize,
        n_states: usize,
        n_cables: usize,
        state: impl Fn(usize) -> &'a [f64],
        input: impl Fn(usize) -> &'a [f64],
    ) -> Self {
        let last = envs - 1;
        let xs: [&[f64]; LANES] = std::array::from_fn(|l| state(l.min(last)));
        let us: [&[f64]; LANES] = std::array::from_fn(|l| input(l.min(last)));
        Self {
            x: (0..n_states)
                .map(|i| F64x4(std::array::from_fn(|l| xs[l][i])))
                .collect(),
            u: (0..n_cables)
                .map(|j| F64x4(std::array::from_fn(|l| us[l][j])))
                .collect(),
        }
    }

    /// Lane `lane`'s state into `out`.
    pub(crate) fn state(&self, lane: usize, out: &mut [f64]) {
        for (o, v) in out.iter_mut().zip(&self.x) {
            *o = v.0[lane];
        }
    }

    /// Replace lane `lane`'s state.
    pub(crate) fn set_state(&mut self, lane: usize, x: &[f64]) {
        for (v, &xi) in self.x.iter_mut().zip(x) {
            v.0[lane] = xi;
        }
    }
}

impl SpineModel {
    /// [`Self::integrate`] of a batch of environments of this model: `xs` holds their states
    /// one after the other (environment `e`'s is `xs[e·n..(e + 1)·n]`, `n` =
    /// [`Self::n_states`]) and `us` their rest lengths likewise, and each state ends exactly,
    /// bit for bit, where [`Self::integrate`] would take it. With the specialised kernel
    /// ([`Self::uses_kernel`]) the environments are stepped four at a time in SIMD lanes
    /// ([`LanePath::Dispatched`]); a last group of two or three fills its spare lanes with
    /// copies, a last single environment takes the scalar kernel. Without the kernel each
    /// environment is integrated in turn.
    ///
    /// # Panics
    /// If `xs` is not a whole number of states or `us` not as many inputs: a caller's bug, as
    /// for [`Self::integrate`].
    pub fn integrate_lanes(&self, xs: &mut [f64], us: &[f64], n_steps: usize) {
        self.integrate_lanes_on(xs, us, n_steps, LanePath::Dispatched);
    }

    /// [`Self::integrate_lanes`] on a chosen path (tests and benches compare them; the bits
    /// are the same on all).
    pub fn integrate_lanes_on(&self, xs: &mut [f64], us: &[f64], n_steps: usize, path: LanePath) {
        let (ns, nc) = (self.n_states(), self.n_cables());
        assert!(
            xs.len().is_multiple_of(ns),
            "the states are not a whole number of states"
        );
        let envs = xs.len() / ns;
        assert_eq!(us.len(), envs * nc, "one input per state");
        let Some(kernel) = self.kernel() else {
            for (x, u) in xs.chunks_mut(ns).zip(us.chunks(nc)) {
                self.integrate(x, u, n_steps);
            }
            return;
        };
        for (xg, ug) in xs.chunks_mut(LANES * ns).zip(us.chunks(LANES * nc)) {
            let group = xg.len() / ns;
            if group == 1 {
                kernel.integrate(xg, ug, n_steps);
                continue;
            }
            let mut block = {
                let (xg, ug) = (&*xg, ug);
                LaneBlock::gather(
                    group,
                    ns,
                    nc,
                    |e| &xg[e * ns..(e + 1) * ns],
                    |e| &ug[e * nc..(e + 1) * nc],
                )
            };
            kernel.integrate_x4(&mut block.x, &block.u, n_steps, path);
            for (e, x) in xg.chunks_mut(ns).enumerate() {
                block.state(e, x);
            }
        }
    }
}
