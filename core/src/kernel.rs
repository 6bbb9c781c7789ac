//! The specialised stepping kernel of the physical variant: plain `f64`, built once per model.
//!
//! The generic model ([`crate::model`]) is written once over [`crate::Real`] so that it
//! differentiates exactly; that generality (index lookups per node, dual-number-ready
//! temporaries, a 6×6 mass matrix assembled and eliminated per body) costs most of its time.
//! This kernel computes the same dynamics of the physical variant from tables prepared at
//! construction:
//!
//! * **node slots**: only the (body, node) pairs some cable touches get world kinematics; the
//!   fixed vertebra's slots hold their constant positions;
//! * **cable endpoints** as slot indices, so the cable loop is two loads per end;
//! * **mass-moment terms**: total mass, first moment `S = m Σ t_j`, the inertia about the body
//!   origin `I = m Σ (|t_j|² 1 − t_j t_jᵀ)`, and the inverse of the inertia about the centre
//!   of mass `I_c = I − (|S|² 1 − S Sᵀ)/M`.
//!
//! With these, each body's equations of motion are solved in Newton–Euler form instead of by
//! eliminating `M(q) q̈ = Q − b`. Both are the same equations: the Lagrangian form is `Jᵀ` times
//! the Newton–Euler form, with `J` the (invertible away from the Euler singularity) map from
//! `(ṗ, q̇_angles)` to `(ṗ, ω)`. In the body frame, with `a = Rᵀp̈`, `ω = E(q) q̇_angles`,
//! `α = E q̈_angles + Ė q̇_angles`, `f` and `τ` the cable force and torque about the origin:
//!
//! `M a + α × S + ω × (ω × S) = Rᵀf − M g Rᵀe_z`,   `S × a + I α + ω × (I ω) = Rᵀτ − g S × Rᵀe_z`,
//!
//! whose solution needs only the constant `I_c⁻¹` and the closed-form inverse of `E`:
//! `I_c α = Rᵀτ − ω × (I ω) − S × (Rᵀf − ω × (ω × S))/M` (gravity exerts no torque about the
//! centre of mass), then `p̈ = (f − R (α × S + ω × (ω × S)))/M − g e_z`. The planar body is
//! the same with a scalar inertia.
//!
//! Arithmetic: plain IEEE `f64` in a fixed order (Rust never contracts to FMA, and `mul_add`
//! is not used), sine and cosine from [`crate::trig`], so a state and input give the same bits
//! on every platform. It differs from the generic path by rounding only (per-step agreement
//! and trajectory drift are measured in `tests/kernel.rs`). The legacy variants, the legacy
//! staging, and the dual-number derivatives keep the generic path; the Jacobians of this
//! variant are the kernel's own tangent-linear code (`kernel_jacobian.rs`).
//!
//! Lanes: every evaluation and the integrator are generic over a lane scalar
//! ([`crate::lanes::Lane`]): `f64`, one environment, or [`F64x4`], four states of this model
//! side by side ([`PhysicalKernel::integrate_x4`]). The code is the same for both; what would
//! branch on a value (a slack cable, a cable without tension) is a mask, the accumulation a
//! select of the operand's IEEE identity (`acc − select(m, f, +0)`), and a cable is skipped
//! only when it is slack in every lane (for `f64`, the scalar branch as before). So each lane
//! gives the scalar kernel's bits (`tests/lanes.rs`). The lane code is compiled for AVX2 when
//! the CPU has it (runtime dispatch by `multiversion`, `integrate_x4_dispatched`) and for the
//! baseline target otherwise; every function on the way is `#[inline(always)]` so that the
//! AVX2 clone holds the whole integrator.

use arrayvec::ArrayVec;

use multiversion::multiversion;

use crate::lanes::{F64x4, LANES, Lane, LanePath};
use crate::model::Stack;
use crate::params::{Integrator, MAX_NODES, MAX_VERTEBRAE, ModelKind, SpineParams, Variant};

/// Largest number of node slots: every node of every body.
const MAX_SLOTS: usize = MAX_NODES * (MAX_VERTEBRAE + 1);
/// Largest state vector.
const MAX_STATES: usize = 12 * MAX_VERTEBRAE;
/// A body whose inertia about its centre of mass is this small relative to its inertia about
/// the origin (collinear or coincident nodes) has no well-posed rotational dynamics; such a
/// model keeps the generic path, which reports it the way it always has.
const DEGENERATE_INERTIA: f64 = 1e-12;

pub(crate) type V3<L = f64> = [L; 3];
pub(crate) type M3<L = f64> = [[L; 3]; 3];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Geometry {
    /// `(x, z, θ)` per body; node and slot coordinates are `(x, 0, z)` as in the generic model.
    Planar,
    /// `(x, y, z, T, G, P)` per body, `Rot = R3(P) R2(G) R1(T)`.
    Spatial,
}

/// Mass properties shared by every moving body (one node table for all vertebrae).
#[derive(Clone, Copy, Debug)]
pub(crate) struct MassTerms {
    /// 1 / (node mass × node count), 1/kg.
    pub(crate) inv_total_mass: f64,
    /// First moment `m Σ t_j`, body frame, kg m.
    pub(crate) first_moment: V3,
    /// Whether `Σ t_j` is exactly zero (then the translational and rotational equations
    /// decouple and the coupling terms are skipped, as the generic model does).
    pub(crate) decoupled: bool,
    /// Inertia about the body origin, body frame, kg m² (spatial).
    pub(crate) inertia: M3,
    /// Inverse inertia about the centre of mass, body frame, 1/(kg m²) (spatial).
    pub(crate) inv_inertia_com: M3,
    /// Planar: inverse of the scalar inertia about the centre of mass.
    pub(crate) inv_planar_inertia_com: f64,
    /// Gravitational acceleration along −z, m/s².
    pub(crate) gravity: f64,
}

/// The kernel: the tables of one model. Immutable; every evaluation uses its own scratch.
#[derive(Clone, Debug)]
pub(crate) struct PhysicalKernel {
    pub(crate) geometry: Geometry,
    /// RK4 (else forward Euler).
    pub(crate) rk4: bool,
    /// Internal step h, s.
    pub(crate) step: f64,
    pub(crate) n_bodies: usize,
    pub(crate) n_states: usize,
    /// First state index of each moving body's block ([`crate::StateLayout::block`]). Inside
    /// a block the kernel reads the layout's order, checked when the kernel is built:
    /// positions, angles, then their rates.
    pub(crate) block_start: ArrayVec<usize, MAX_VERTEBRAE>,
    pub(crate) stiffness: f64,
    pub(crate) damping: f64,
    /// Body-frame coordinates of every slot; the fixed vertebra's slots come first.
    pub(crate) slot_node: Vec<V3>,
    /// Slots of moving body b (0-based) are `body_slots[b]..body_slots[b + 1]`.
    pub(crate) body_slots: Vec<usize>,
    /// Slots of each cable's lower and upper end, in input order.
    pub(crate) cable_ends: Vec<[usize; 2]>,
    pub(crate) mass: MassTerms,
}

/// What the kinematic pass leaves for the body pass: one body's rotation and angle terms.
#[derive(Clone, Copy, Default)]
pub(crate) struct Frame<L = f64> {
    pub(crate) rot: M3<L>,
    /// Body-frame angular velocity `E q̇_angles` (planar: unused).
    pub(crate) omega_body: V3<L>,
    /// `(sin, cos)` of T and G (spatial) or of θ (planar, first pair).
    pub(crate) trig: [L; 4],
}

/// Per-evaluation work space, sized to the model (nothing beyond it is initialised).
pub(crate) struct Scratch<L = f64> {
    /// World position and velocity of every slot, `[x, y, z, ẋ, ẏ, ż]` (one load stream per
    /// cable end).
    pub(crate) kin: ArrayVec<[L; 6], MAX_SLOTS>,
    /// `R t` of the moving slots (lever arms about their body's origin).
    pub(crate) rho: ArrayVec<V3<L>, MAX_SLOTS>,
    /// Cable force on each slot.
    pub(crate) force: ArrayVec<V3<L>, MAX_SLOTS>,
    pub(crate) frames: ArrayVec<Frame<L>, MAX_VERTEBRAE>,
}

impl<L: Lane> Scratch<L> {
    #[inline(always)]
    pub(crate) fn new(kernel: &PhysicalKernel) -> Self {
        let mut s = Self::empty();
        s.fill(kernel);
        s
    }

    /// Empty arrays, nothing initialised. (A `const` of the same value is materialised as
    /// 39 KB of zeros in four lanes: a `memset` per call.)
    #[inline(always)]
    pub(crate) fn empty() -> Self {
        Self {
            kin: ArrayVec::new(),
            rho: ArrayVec::new(),
            force: ArrayVec::new(),
            frames: ArrayVec::new(),
        }
    }

    /// Fill in place, the model's entries only. The arrays are sized for the largest model
    /// (58 KB in four lanes); building them by `collect` and moving them copied every byte of
    /// that capacity, several times per call (94 % of a one-step 2D lane call's instructions,
    /// callgrind), so the hot callers start from [`Self::empty`] in their own frame.
    #[inline(always)]
    pub(crate) fn fill(&mut self, kernel: &PhysicalKernel) {
        let n = kernel.slot_node.len();
        let zero = L::splat(0.0);
        let zero3 = [zero; 3];
        // The fixed vertebra's slots keep these positions (and zero velocity) for good.
        self.kin.clear();
        self.kin.extend(
            kernel
                .slot_node
                .iter()
                .map(|t| [L::splat(t[0]), L::splat(t[1]), L::splat(t[2]), zero, zero, zero]),
        );
        self.rho.clear();
        self.rho.extend((0..n).map(|_| zero3));
        self.force.clear();
        self.force.extend((0..n).map(|_| zero3));
        self.frames.clear();
        self.frames.extend((0..kernel.n_bodies).map(|_| Frame {
            rot: [zero3; 3],
            omega_body: zero3,
            trig: [zero; 4],
        }));
    }
}

/// A constant in every lane (for `f64`, the constant itself).
#[inline(always)]
fn splat3<L: Lane>(t: &V3) -> V3<L> {
    t.map(L::splat)
}

/// [`splat3`] of a matrix.
#[inline(always)]
fn splat33<L: Lane>(a: &M3) -> M3<L> {
    a.map(|row| row.map(L::splat))
}

#[inline(always)]
pub(crate) fn mat_vec<L: Lane>(a: &M3<L>, t: &V3<L>) -> V3<L> {
    [
        a[0][0] * t[0] + a[0][1] * t[1] + a[0][2] * t[2],
        a[1][0] * t[0] + a[1][1] * t[1] + a[1][2] * t[2],
        a[2][0] * t[0] + a[2][1] * t[1] + a[2][2] * t[2],
    ]
}

#[inline(always)]
fn mat_t_vec<L: Lane>(a: &M3<L>, t: &V3<L>) -> V3<L> {
    [
        a[0][0] * t[0] + a[1][0] * t[1] + a[2][0] * t[2],
        a[0][1] * t[0] + a[1][1] * t[1] + a[2][1] * t[2],
        a[0][2] * t[0] + a[1][2] * t[1] + a[2][2] * t[2],
    ]
}

#[inline(always)]
pub(crate) fn cross<L: Lane>(a: &V3<L>, b: &V3<L>) -> V3<L> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn sub<L: Lane>(a: &V3<L>, b: &V3<L>) -> V3<L> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `len` zeros in place (see [`Scratch::fill`]: no copy of the capacity).
#[inline(always)]
fn zero_fill<L: Lane>(v: &mut Stack<L, MAX_STATES>, len: usize) {
    v.clear();
    v.extend((0..len).map(|_| L::splat(0.0)));
}

/// The lane integrator compiled for AVX2 (x86-64) or NEON (aarch64) when the CPU has it,
/// detected once, else for the baseline target: the kernel's generic code inlined into each
/// clone, so every clone is the same operations in other instructions.
#[multiversion(targets("x86_64+avx2", "aarch64+neon"))]
fn integrate_x4_dispatched(kernel: &PhysicalKernel, x: &mut [F64x4], u: &[F64x4], n_steps: usize) {
    kernel.integrate_in(x, u, n_steps);
}

/// Inverse of a 3×3 matrix by its adjugate, or None if it is (numerically) singular
/// relative to `scale³`.
fn inverse(a: &M3, scale: f64) -> Option<M3> {
    let cof = |i: usize, j: usize| {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
        a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1]
    };
    let det = a[0][0] * cof(0, 0) + a[0][1] * cof(0, 1) + a[0][2] * cof(0, 2);
    let well_posed = det.abs() > DEGENERATE_INERTIA * scale * scale * scale;
    if !well_posed {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            inv[i][j] = cof(j, i) / det;
        }
    }
    Some(inv)
}

impl PhysicalKernel {
    /// The kernel of a validated model, or None where the generic path must be used: a legacy
    /// variant, the legacy staging, or a node table without well-posed rotational dynamics.
    /// `nodes` are the body-frame nodes as 3-vectors (planar `(x, 0, z)`).
    pub(crate) fn build(params: &SpineParams, nodes: &[V3]) -> Option<Self> {
        if params.variant != Variant::Physical {
            return None;
        }
        let rk4 = match params.integrator {
            Integrator::Euler => false,
            Integrator::Rk4 => true,
            Integrator::LegacyStaging => return None,
        };
        let geometry = match params.model {
            ModelKind::Spine2d => Geometry::Planar,
            ModelKind::Spine3d => Geometry::Spatial,
        };
        let n = params.vertebrae;
        let layout = params.layout();
        let (dof, n_pos) = (layout.dof_per_vertebra(), layout.positions_per_vertebra());
        let block_start: ArrayVec<usize, MAX_VERTEBRAE> = (0..n).map(|b| layout.block(b).start).collect();
        for (b, &s) in block_start.iter().enumerate() {
            assert!(
                layout.positions(b) == (s..s + n_pos)
                    && layout.angles(b) == (s + n_pos..s + dof)
                    && layout.velocities(b) == (s + dof..s + 2 * dof),
                "the kernel's block order is the state layout's"
            );
        }
        let mut used = vec![[false; MAX_NODES]; n + 1];
        for c in &params.cables {
            used[c.lower.body][c.lower.node] = true;
            used[c.upper.body][c.upper.node] = true;
        }
        let mut slot_of = vec![[usize::MAX; MAX_NODES]; n + 1];
        let mut slot_node = Vec::new();
        let mut body_slots = Vec::with_capacity(n + 1);
        for b in 0..=n {
            if b > 0 {
                body_slots.push(slot_node.len());
            }
            for (j, t) in nodes.iter().enumerate() {
                if used[b][j] {
                    slot_of[b][j] = slot_node.len();
                    slot_node.push(*t);
                }
            }
        }
        body_slots.push(slot_node.len());
        let cable_ends = params
            .cables
            .iter()
            .map(|c| [slot_of[c.lower.body][c.lower.node], slot_of[c.upper.body][c.upper.node]])
            .collect();

        let m = params.node_mass;
        let total_mass = m * nodes.len() as f64;
        let mut sum = [0.0; 3];
        let mut second = [[0.0; 3]; 3];
        for t in nodes {
            for i in 0..3 {
                sum[i] += t[i];
                for j in 0..3 {
                    second[i][j] += t[i] * t[j];
                }
            }
        }
        let first_moment = [m * sum[0], m * sum[1], m * sum[2]];
        let decoupled = sum.iter().all(|&v| v == 0.0);
        let trace = second[0][0] + second[1][1] + second[2][2];
        let mut inertia = [[0.0; 3]; 3];
        let mut inertia_com = [[0.0; 3]; 3];
        let s2 =
            first_moment[0] * first_moment[0] + first_moment[1] * first_moment[1] + first_moment[2] * first_moment[2];
        for i in 0..3 {
            for j in 0..3 {
                let delta = if i == j { 1.0 } else { 0.0 };
                inertia[i][j] = m * (delta * trace - second[i][j]);
                inertia_com[i][j] = inertia[i][j] - (delta * s2 - first_moment[i] * first_moment[j]) / total_mass;
            }
        }
        let (inv_inertia_com, inv_planar_inertia_com) = match geometry {
            Geometry::Spatial => (inverse(&inertia_com, m * trace)?, 0.0),
            Geometry::Planar => {
                // Rotation about y: the inertia is Σ m (x² + z²), less M |c|² about the centre c.
                let about_origin = m * (second[0][0] + second[2][2]);
                let s_xz = first_moment[0] * first_moment[0] + first_moment[2] * first_moment[2];
                let about_com = about_origin - s_xz / total_mass;
                let well_posed = about_com > DEGENERATE_INERTIA * about_origin;
                if !well_posed {
                    return None;
                }
                ([[0.0; 3]; 3], 1.0 / about_com)
            }
        };
        Some(Self {
            geometry,
            rk4,
            step: params.internal_step,
            n_bodies: n,
            n_states: layout.state_len(),
            block_start,
            stiffness: params.stiffness,
            damping: params.damping,
            slot_node,
            body_slots,
            cable_ends,
            mass: MassTerms {
                inv_total_mass: 1.0 / total_mass,
                first_moment,
                decoupled,
                inertia,
                inv_inertia_com,
                inv_planar_inertia_com,
                gravity: params.gravity,
            },
        })
    }

    /// ẋ = f(x, u). `x`, `u` and `xdot` have the model's lengths (checked by the caller).
    pub(crate) fn derivative(&self, x: &[f64], u: &[f64], xdot: &mut [f64]) {
        self.check_lengths(x, u);
        assert!(xdot.len() >= self.n_states, "ẋ buffer shorter than the state");
        let mut scratch = Scratch::new(self);
        self.eval(x, u, xdot, &mut scratch);
    }

    /// Advance `x` by `n_steps` internal steps with `u` held: the same stage arithmetic as the
    /// generic integrator.
    pub(crate) fn integrate(&self, x: &mut [f64], u: &[f64], n_steps: usize) {
        self.check_lengths(x, u);
        self.integrate_in(x, u, n_steps);
    }

    /// [`Self::integrate`] of four states at once: lane `i` of every entry of `x` and `u` is
    /// environment `i`'s state and rest lengths, and ends as [`Self::integrate`] would leave
    /// it, bit for bit, whichever `path` steps it.
    pub(crate) fn integrate_x4(&self, x: &mut [F64x4], u: &[F64x4], n_steps: usize, path: LanePath) {
        self.check_lengths(x, u);
        match path {
            LanePath::Dispatched => integrate_x4_dispatched(self, x, u, n_steps),
            LanePath::Baseline => self.integrate_in(x, u, n_steps),
            LanePath::Scalar => {
                let (ns, nc) = (self.n_states, self.cable_ends.len());
                for lane in 0..LANES {
                    let mut xl: Stack<f64, MAX_STATES> = x[..ns].iter().map(|v| v.0[lane]).collect();
                    let ul: Stack<f64, { crate::model::MAX_CABLES }> = u[..nc].iter().map(|v| v.0[lane]).collect();
                    self.integrate_in(&mut xl, &ul, n_steps);
                    for (xi, v) in x.iter_mut().zip(&xl) {
                        xi.0[lane] = *v;
                    }
                }
            }
        }
    }

    /// The integrator over any lane type (lengths checked by the caller). Stage loops as
    /// zipped iterators over equal-length slices: no per-element bounds checks, same
    /// operations in the same order as the generic integrator.
    #[inline(always)]
    fn integrate_in<L: Lane>(&self, x: &mut [L], u: &[L], n_steps: usize) {
        let ns = self.n_states;
        let x = &mut x[..ns];
        let h = self.step;
        let (half_h, sixth_h) = (0.5 * h, h / 6.0);
        let mut scratch = Scratch::empty();
        scratch.fill(self);
        let mut k1 = Stack::new_const();
        zero_fill(&mut k1, ns);
        if !self.rk4 {
            for _ in 0..n_steps {
                self.eval(x, u, &mut k1, &mut scratch);
                for (xi, &d) in x.iter_mut().zip(k1.iter()) {
                    *xi = *xi + d * h;
                }
            }
            return;
        }
        let (mut k2, mut k3, mut k4, mut stage) = (
            Stack::new_const(),
            Stack::new_const(),
            Stack::new_const(),
            Stack::new_const(),
        );
        for v in [&mut k2, &mut k3, &mut k4, &mut stage] {
            zero_fill(v, ns);
        }
        let advance = |stage: &mut [L], x: &[L], k: &[L], dt: f64| {
            for ((si, &xi), &ki) in stage.iter_mut().zip(x).zip(k) {
                *si = xi + ki * dt;
            }
        };
        for _ in 0..n_steps {
            self.eval(x, u, &mut k1, &mut scratch);
            advance(&mut stage, x, &k1, half_h);
            self.eval(&stage, u, &mut k2, &mut scratch);
            advance(&mut stage, x, &k2, half_h);
            self.eval(&stage, u, &mut k3, &mut scratch);
            advance(&mut stage, x, &k3, h);
            self.eval(&stage, u, &mut k4, &mut scratch);
            for ((((xi, &a), &b), &c), &d) in x.iter_mut().zip(k1.iter()).zip(k2.iter()).zip(k3.iter()).zip(k4.iter()) {
                *xi = *xi + (a + (b + c) * 2.0 + d) * sixth_h;
            }
        }
    }

    /// A too-short vector is a caller's bug: fail loudly, as the generic path's indexing does,
    /// rather than let the cable loop (which zips cables with rest lengths) drop cables.
    /// Longer vectors are read up to the model's lengths, as the generic path reads them.
    pub(crate) fn check_lengths<L>(&self, x: &[L], u: &[L]) {
        assert!(x.len() >= self.n_states, "state shorter than the model's");
        assert!(u.len() >= self.cable_ends.len(), "fewer rest lengths than cables");
    }

    /// Moving body b's state block as an array (one bounds check per body instead of one per
    /// access); `N` is the block length, 12 (spatial) or 6 (planar).
    #[inline(always)]
    fn block<'a, L, const N: usize>(&self, x: &'a [L], b: usize) -> &'a [L; N] {
        let s = self.block_start[b];
        x[s..s + N].try_into().expect("a whole block")
    }

    /// Mutable form of [`Self::block`].
    #[inline(always)]
    fn block_mut<'a, L, const N: usize>(&self, x: &'a mut [L], b: usize) -> &'a mut [L; N] {
        let s = self.block_start[b];
        (&mut x[s..s + N]).try_into().expect("a whole block")
    }

    #[inline(always)]
    pub(crate) fn eval<L: Lane>(&self, x: &[L], u: &[L], xdot: &mut [L], s: &mut Scratch<L>) {
        match self.geometry {
            Geometry::Planar => {
                self.planar_kinematics(x, s);
                self.cable_forces::<L, true>(u, s);
                self.planar_accelerations(x, xdot, s);
            }
            Geometry::Spatial => {
                self.spatial_kinematics(x, s);
                self.cable_forces::<L, false>(u, s);
                self.spatial_accelerations(x, xdot, s);
            }
        }
    }

    /// Positions, velocities and lever arms of the moving slots; rotation terms per body.
    #[inline(always)]
    fn spatial_kinematics<L: Lane>(&self, x: &[L], s: &mut Scratch<L>) {
        let zero = L::splat(0.0);
        for b in 0..self.n_bodies {
            let xb: &[L; 12] = self.block(x, b);
            let (st, ct) = xb[3].sin_cos();
            let (sg, cg) = xb[4].sin_cos();
            let (sp, cp) = xb[5].sin_cos();
            // Rot = R3(P) · (R2(G) · R1(T)), the inner product written out through its zeros.
            let a0 = [cg, -(sg * st), sg * ct];
            let a1 = [zero, ct, st];
            let a2 = [-sg, -(cg * st), cg * ct];
            let mut rot = [[zero; 3]; 3];
            for j in 0..3 {
                rot[0][j] = cp * a0[j] + sp * a1[j];
                rot[1][j] = cp * a1[j] - sp * a0[j];
                rot[2][j] = a2[j];
            }
            // ω_body = E q̇_angles; E's columns are the axial vectors of Rotᵀ ∂Rot/∂(T, G, P):
            // (−1, 0, 0), (0, cos T, sin T), (sin G, sin T cos G, −cos T cos G).
            let (td, gd, pd) = (xb[9], xb[10], xb[11]);
            let omega_body = [sg * pd - td, ct * gd + (st * cg) * pd, st * gd - (ct * cg) * pd];
            let omega = mat_vec(&rot, &omega_body);
            let slots = self.body_slots[b]..self.body_slots[b + 1];
            let rows = self.slot_node[slots.clone()]
                .iter()
                .zip(&mut s.rho[slots.clone()])
                .zip(&mut s.kin[slots]);
            for ((t, rho_out), kin) in rows {
                let rho = mat_vec(&rot, &splat3(t));
                let w = cross(&omega, &rho);
                *rho_out = rho;
                *kin = [
                    xb[0] + rho[0],
                    xb[1] + rho[1],
                    xb[2] + rho[2],
                    xb[6] + w[0],
                    xb[7] + w[1],
                    xb[8] + w[2],
                ];
            }
            let frame = &mut s.frames[b];
            frame.rot = rot;
            frame.omega_body = omega_body;
            frame.trig = [st, ct, sg, cg];
        }
    }

    /// The planar kinematics: `ρ = R(θ) t`, `v = ṗ + θ̇ (−ρ_z, ρ_x)`, in the x–z plane.
    #[inline(always)]
    fn planar_kinematics<L: Lane>(&self, x: &[L], s: &mut Scratch<L>) {
        let zero = L::splat(0.0);
        for b in 0..self.n_bodies {
            let xb: &[L; 6] = self.block(x, b);
            let (sn, cs) = xb[2].sin_cos();
            let thd = xb[5];
            let slots = self.body_slots[b]..self.body_slots[b + 1];
            let rows = self.slot_node[slots.clone()]
                .iter()
                .zip(&mut s.rho[slots.clone()])
                .zip(&mut s.kin[slots]);
            for ((t, rho_out), kin) in rows {
                let rho = [cs * t[0] - sn * t[2], zero, sn * t[0] + cs * t[2]];
                *rho_out = rho;
                *kin = [
                    xb[0] + rho[0],
                    zero,
                    xb[1] + rho[2],
                    xb[3] - thd * rho[2],
                    zero,
                    xb[4] + thd * rho[0],
                ];
            }
            s.frames[b].trig = [sn, cs, zero, zero];
        }
    }

    /// The physical cable law on every cable, forces accumulated on the slots:
    /// `T = max(0, k (L − L0) + c L̇)` if `L > L0`, `−T d/L` on the upper end, `+T d/L` on the
    /// lower one. A NaN stretch or tension is passed on (a diverging step must surface as a
    /// non-finite state, never be hidden as a slack cable), as in the generic law.
    /// `PLANAR` drops the y components, which are zero in the planar model (the sums are the
    /// same bits: adding an exact zero changes nothing). In lanes, a cable slack or without
    /// tension in some lanes leaves those lanes' accumulators' bits as they are, and is
    /// skipped only when it is so in every lane (for `f64`: the scalar branch).
    #[inline(always)]
    fn cable_forces<L: Lane, const PLANAR: bool>(&self, u: &[L], s: &mut Scratch<L>) {
        let (zero, negative_zero) = (L::splat(0.0), L::splat(-0.0));
        for f in s.force.iter_mut() {
            *f = [zero; 3];
        }
        let (k, c) = (self.stiffness, self.damping);
        for (&[lo, up], &rest) in self.cable_ends.iter().zip(u) {
            let (el, eu) = (&s.kin[lo], &s.kin[up]);
            let d = [eu[0] - el[0], eu[1] - el[1], eu[2] - el[2]];
            let dv = [eu[3] - el[3], eu[4] - el[4], eu[5] - el[5]];
            let len = if PLANAR {
                (d[0] * d[0] + d[2] * d[2]).sqrt()
            } else {
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            };
            let stretch = len - rest;
            let taut = stretch.not_le_zero();
            if !L::any(taut) {
                continue;
            }
            let inv_len = L::splat(1.0) / len;
            let rate = if PLANAR {
                (d[0] * dv[0] + d[2] * dv[2]) * inv_len
            } else {
                (d[0] * dv[0] + d[1] * dv[1] + d[2] * dv[2]) * inv_len
            };
            let tension = stretch * k + rate * c;
            let pulling = L::and(taut, tension.not_le_zero());
            if !L::any(pulling) {
                continue;
            }
            let scale = tension * inv_len;
            let f = [d[0] * scale, d[1] * scale, d[2] * scale];
            // A lane without tension subtracts +0 and adds −0: the identities of IEEE
            // subtraction and addition for every value, −0 included, so its accumulators keep
            // their bits. (Selecting between `acc ± f` and `acc` instead compiles to masked
            // stores, microcoded and slow on AMD.)
            // Planar: the y components stay +0 (a +0 chord times the scale, accumulated, is
            // +0; a NaN there would feed nothing the planar bodies read), so they are not
            // computed: 2D's cable loop does a fifth fewer operations.
            let axes: &[usize] = if PLANAR { &[0, 2] } else { &[0, 1, 2] };
            let fu = &mut s.force[up];
            for &a in axes {
                fu[a] = fu[a] - L::select(pulling, f[a], zero);
            }
            let fl = &mut s.force[lo];
            for &a in axes {
                fl[a] = fl[a] + L::select(pulling, f[a], negative_zero);
            }
        }
    }

    /// Net force (x, z) and torque about the y axis through the origin of moving body b, in
    /// the planar model: [`Self::body_load`]'s x, z and y components, the same operations in
    /// the same order, without the components the planar model keeps at zero.
    #[inline(always)]
    fn planar_body_load<L: Lane>(&self, b: usize, s: &Scratch<L>) -> (L, L, L) {
        let zero = L::splat(0.0);
        let (mut fx, mut fz, mut tau_y) = (zero, zero, zero);
        let slots = self.body_slots[b]..self.body_slots[b + 1];
        for (fs, rho) in s.force[slots.clone()].iter().zip(&s.rho[slots]) {
            fx = fx + fs[0];
            fz = fz + fs[2];
            tau_y = tau_y + (rho[2] * fs[0] - rho[0] * fs[2]);
        }
        (fx, fz, tau_y)
    }

    /// Net force and torque about the origin of moving body b, world frame.
    #[inline(always)]
    pub(crate) fn body_load<L: Lane>(&self, b: usize, s: &Scratch<L>) -> (V3<L>, V3<L>) {
        let zero = L::splat(0.0);
        let mut f = [zero; 3];
        let mut tau = [zero; 3];
        let slots = self.body_slots[b]..self.body_slots[b + 1];
        for (fs, rho) in s.force[slots.clone()].iter().zip(&s.rho[slots]) {
            let t = cross(rho, fs);
            for a in 0..3 {
                f[a] = f[a] + fs[a];
                tau[a] = tau[a] + t[a];
            }
        }
        (f, tau)
    }

    #[inline(always)]
    fn spatial_accelerations<L: Lane>(&self, x: &[L], xdot: &mut [L], s: &Scratch<L>) {
        let mt = &self.mass;
        let inv_m = mt.inv_total_mass;
        let (inertia, inv_inertia_com) = (splat33(&mt.inertia), splat33(&mt.inv_inertia_com));
        let sm = &splat3(&mt.first_moment);
        for b in 0..self.n_bodies {
            let xb: &[L; 12] = self.block(x, b);
            let out: &mut [L; 12] = self.block_mut(xdot, b);
            let (f, tau) = self.body_load(b, s);
            let fr = &s.frames[b];
            let tau_body = mat_t_vec(&fr.rot, &tau);
            let w = &fr.omega_body;
            let gyro = cross(w, &mat_vec(&inertia, w));
            let (alpha, pdd) = if mt.decoupled {
                let alpha = mat_vec(&inv_inertia_com, &sub(&tau_body, &gyro));
                (alpha, [f[0] * inv_m, f[1] * inv_m, f[2] * inv_m - mt.gravity])
            } else {
                let centripetal = cross(w, &cross(w, sm));
                let linear = sub(&mat_t_vec(&fr.rot, &f), &centripetal);
                let coupling = cross(sm, &linear);
                let rhs = [
                    tau_body[0] - gyro[0] - coupling[0] * inv_m,
                    tau_body[1] - gyro[1] - coupling[1] * inv_m,
                    tau_body[2] - gyro[2] - coupling[2] * inv_m,
                ];
                let alpha = mat_vec(&inv_inertia_com, &rhs);
                let a_body = sub(&linear, &cross(&alpha, sm));
                let a = mat_vec(&fr.rot, &[a_body[0] * inv_m, a_body[1] * inv_m, a_body[2] * inv_m]);
                (alpha, [a[0], a[1], a[2] - mt.gravity])
            };
            // q̈_angles = E⁻¹ (α − Ė q̇_angles), E⁻¹ in closed form (det E = cos G).
            let [st, ct, sg, cg] = fr.trig;
            let (td, gd, pd) = (xb[9], xb[10], xb[11]);
            let edot = [
                (gd * cg) * pd,
                -(st * td) * gd + (ct * cg) * (td * pd) - (st * sg) * (gd * pd),
                (ct * td) * gd + (st * cg) * (td * pd) + (ct * sg) * (gd * pd),
            ];
            let y = sub(&alpha, &edot);
            let p_acc = (st * y[1] - ct * y[2]) / cg;
            let g_acc = ct * y[1] + st * y[2];
            let t_acc = sg * p_acc - y[0];
            out[..6].copy_from_slice(&xb[6..]);
            out[6..9].copy_from_slice(&pdd);
            out[9] = t_acc;
            out[10] = g_acc;
            out[11] = p_acc;
        }
    }

    #[inline(always)]
    fn planar_accelerations<L: Lane>(&self, x: &[L], xdot: &mut [L], s: &Scratch<L>) {
        let mt = &self.mass;
        let inv_m = mt.inv_total_mass;
        for b in 0..self.n_bodies {
            let xb: &[L; 6] = self.block(x, b);
            let out: &mut [L; 6] = self.block_mut(xdot, b);
            let (fx, fz, tau_y) = self.planar_body_load(b, s);
            // The x–z plane's torque is the y component of ρ × F with the sign of θ (x toward z).
            let tau = -tau_y;
            let (th_acc, ax, az) = if mt.decoupled {
                (tau * mt.inv_planar_inertia_com, fx * inv_m, fz * inv_m)
            } else {
                let [sn, cs, _, _] = s.frames[b].trig;
                let sm = &mt.first_moment;
                let (swx, swz) = (cs * sm[0] - sn * sm[2], sn * sm[0] + cs * sm[2]);
                let th_acc = (tau - (swx * fz - swz * fx) * inv_m) * mt.inv_planar_inertia_com;
                let thd2 = xb[5] * xb[5];
                (
                    th_acc,
                    (fx + thd2 * swx + th_acc * swz) * inv_m,
                    (fz + thd2 * swz - th_acc * swx) * inv_m,
                )
            };
            out[..3].copy_from_slice(&xb[3..]);
            out[3] = ax;
            out[4] = az - mt.gravity;
            out[5] = th_acc;
        }
    }
}
