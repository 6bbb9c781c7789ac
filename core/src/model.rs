//! The equations of motion, written once over [`Real`] so they differentiate exactly.
//!
//! Every vertebra is a rigid set of point masses at its nodes (original-model.md §1). With
//! generalised coordinates q (translation, then angles) and node Jacobians `J_j = ∂r_j/∂q`:
//!
//! `M(q) q̈ = Q − b(q, q̇)`, `M = m Σ_j J_jᵀ J_j`, `b = m Σ_j J_jᵀ (J̇_j q̇) + m g Σ_j J_jᵀ e_z`,
//! `Q = Σ_nodes J_jᵀ F_j` with `F_j` the cable forces on node j.
//!
//! The node sums reduce to the body's first and second moments `S = Σ t_j`, `Π = Σ t_j t_jᵀ`
//! (body-frame node positions `t_j`) and, for the cable forces, to `ΣF_j` and `Φ = Σ F_j t_jᵀ`:
//! that is what makes one evaluation cheap without changing the mathematics.

use arrayvec::ArrayVec;

use crate::error::{DivergenceCause, SpineError};
use crate::kernel::PhysicalKernel;
use crate::layout::StateLayout;
use crate::math;
use crate::params::{CableKind, CableSpec, MAX_NODES, MAX_VERTEBRAE, ModelKind, NodeRef, SpineParams, Variant};
use crate::scalar::Real;

/// Largest state vector (10 vertebrae × 12 states).
pub const MAX_STATES: usize = 12 * MAX_VERTEBRAE;
/// Largest cable count.
pub const MAX_CABLES: usize = 8 * MAX_VERTEBRAE;
const MAX_BODIES: usize = MAX_VERTEBRAE + 1;

/// Scratch vectors live on the stack with their capacity unused and uninitialised: zeroing a
/// full 10-vertebra buffer of 13-lane duals on every evaluation cost more than the physics.
pub(crate) type Stack<T, const N: usize> = ArrayVec<T, N>;

/// A stack vector of `len` zeros.
#[inline]
pub(crate) fn zeros<S: Real, const N: usize>(len: usize) -> Stack<S, N> {
    (0..len).map(|_| S::zero()).collect()
}

type Poses<S> = Stack<BodyPose<S>, MAX_BODIES>;

type V3<S> = [S; 3];
type M3<S> = [[S; 3]; 3];

/// `b · c` for b with the sparsity of R2 (entries (0,0) (0,2) (1,1) (2,0) (2,2)) and c with
/// that of R1 ((0,0) (1,1) (1,2) (2,1) (2,2)).
#[inline]
fn mul_r2_r1<S: Real>(b: &M3<S>, c: &M3<S>) -> M3<S> {
    let z = S::zero();
    [
        [b[0][0] * c[0][0], b[0][2] * c[2][1], b[0][2] * c[2][2]],
        [z, b[1][1] * c[1][1], b[1][1] * c[1][2]],
        [b[2][0] * c[0][0], b[2][2] * c[2][1], b[2][2] * c[2][2]],
    ]
}

/// `a · x` for a with the sparsity of R3 (entries (0,0) (0,1) (1,0) (1,1) (2,2)).
#[inline]
fn mul_r3<S: Real>(a: &M3<S>, x: &M3<S>) -> M3<S> {
    let mut r = [[S::zero(); 3]; 3];
    for j in 0..3 {
        r[0][j] = a[0][0] * x[0][j] + a[0][1] * x[1][j];
        r[1][j] = a[1][0] * x[0][j] + a[1][1] * x[1][j];
        r[2][j] = a[2][2] * x[2][j];
    }
    r
}

#[inline]
fn m3_vec<S: Real>(a: &M3<S>, t: &[f64; 3]) -> V3<S> {
    [
        a[0][0] * t[0] + a[0][1] * t[1] + a[0][2] * t[2],
        a[1][0] * t[0] + a[1][1] * t[1] + a[1][2] * t[2],
        a[2][0] * t[0] + a[2][1] * t[1] + a[2][2] * t[2],
    ]
}

/// The pose of one body and its derivatives with respect to the angles, at (q, q̇).
#[derive(Clone, Copy)]
struct BodyPose<S: Real> {
    /// Position of the body-frame origin.
    p: V3<S>,
    /// Velocity of the origin.
    pdot: V3<S>,
    /// Rotation matrix.
    rot: M3<S>,
    /// ∂Rot/∂(angle a), a = 0..n_angles.
    drot: [M3<S>; 3],
    /// Σ_a q̇_a ∂Rot/∂a: node velocity relative to the origin is `omega · t`.
    omega: M3<S>,
    /// Σ_ab q̇_a q̇_b ∂²Rot/∂a∂b: the bias acceleration of a node is `w · t`.
    w: M3<S>,
}

impl<S: Real> BodyPose<S> {
    fn fixed() -> Self {
        let z = S::zero();
        let o = S::cst(1.0);
        let zm = [[z; 3]; 3];
        Self {
            p: [z; 3],
            pdot: [z; 3],
            rot: [[o, z, z], [z, o, z], [z, z, o]],
            drot: [zm; 3],
            omega: zm,
            w: zm,
        }
    }

    /// The planar rotation R(θ) of [`Self::planar`], from its sine and cosine.
    fn planar_rotation(s: S, c: S) -> M3<S> {
        let z = S::zero();
        [[c, z, -s], [z, S::cst(1.0), z], [s, z, c]]
    }

    /// The spatial rotation `R3(P) R2(G) R1(T)` of [`Self::spatial`] from its factors.
    fn spatial_rotation(r1: &M3<S>, r2: &M3<S>, r3: &M3<S>) -> M3<S> {
        mul_r3(r3, &mul_r2_r1(r2, r1))
    }

    /// The rotation factors `R1(T)`, `R2(G)`, `R3(P)` of the angles' sines and cosines.
    fn spatial_factors(st: S, ct: S, sg: S, cg: S, sp: S, cp: S) -> [M3<S>; 3] {
        let z = S::zero();
        let one = S::cst(1.0);
        [
            [[one, z, z], [z, ct, st], [z, -st, ct]],
            [[cg, z, sg], [z, one, z], [-sg, z, cg]],
            [[cp, sp, z], [-sp, cp, z], [z, z, one]],
        ]
    }

    /// Planar body, q = (x, z, θ): `r = p + R(θ) t` in the x–z plane, R = [[c, −s], [s, c]].
    fn planar(q: &[S], qd: &[S]) -> Self {
        let z = S::zero();
        let (s, c) = (q[2].sin(), q[2].cos());
        let rot = Self::planar_rotation(s, c);
        let d = [[-s, z, -c], [z, z, z], [c, z, -s]];
        let th = qd[2];
        let mut omega = d;
        let mut w = [[-c, z, s], [z, z, z], [-s, z, -c]];
        for i in 0..3 {
            for j in 0..3 {
                omega[i][j] *= th;
                w[i][j] *= th * th;
            }
        }
        let zm = [[z; 3]; 3];
        Self {
            p: [q[0], z, q[1]],
            pdot: [qd[0], z, qd[1]],
            rot,
            drot: [d, zm, zm],
            omega,
            w,
        }
    }

    /// Spatial body, q = (x, y, z, T, G, P): `Rot = R3(P) R2(G) R1(T)` (§3.2).
    fn spatial(q: &[S], qd: &[S]) -> Self {
        let z = S::zero();
        let (st, ct) = (q[3].sin(), q[3].cos());
        let (sg, cg) = (q[4].sin(), q[4].cos());
        let (sp, cp) = (q[5].sin(), q[5].cos());
        // Factors and their first and second derivatives.
        let [r1, r2, r3] = Self::spatial_factors(st, ct, sg, cg, sp, cp);
        let r1d = [[z, z, z], [z, -st, ct], [z, -ct, -st]];
        let r1dd = [[z, z, z], [z, -ct, -st], [z, st, -ct]];
        let r2d = [[-sg, z, cg], [z, z, z], [-cg, z, -sg]];
        let r2dd = [[-cg, z, -sg], [z, z, z], [sg, z, -cg]];
        let r3d = [[-sp, cp, z], [-cp, -sp, z], [z, z, z]];
        let r3dd = [[-cp, -sp, z], [sp, -cp, z], [z, z, z]];
        // Products of the factors through their sparsity (R2-type × R1-type needs 8 products,
        // R3-type × dense 15), a third of the cost of dense 3×3 products.
        let bc00 = mul_r2_r1(&r2, &r1);
        let bc01 = mul_r2_r1(&r2, &r1d);
        let bc10 = mul_r2_r1(&r2d, &r1);
        let bc02 = mul_r2_r1(&r2, &r1dd);
        let bc20 = mul_r2_r1(&r2dd, &r1);
        let bc11 = mul_r2_r1(&r2d, &r1d);
        let rot = Self::spatial_rotation(&r1, &r2, &r3);
        let d_t = mul_r3(&r3, &bc01);
        let d_g = mul_r3(&r3, &bc10);
        let d_p = mul_r3(&r3d, &bc00);
        let d_tt = mul_r3(&r3, &bc02);
        let d_gg = mul_r3(&r3, &bc20);
        let d_pp = mul_r3(&r3dd, &bc00);
        let d_tg = mul_r3(&r3, &bc11);
        let d_tp = mul_r3(&r3d, &bc01);
        let d_gp = mul_r3(&r3d, &bc10);
        let (a, b, c) = (qd[3], qd[4], qd[5]);
        let mut omega = [[z; 3]; 3];
        let mut w = [[z; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                omega[i][j] = d_t[i][j] * a + d_g[i][j] * b + d_p[i][j] * c;
                w[i][j] = d_tt[i][j] * (a * a)
                    + d_gg[i][j] * (b * b)
                    + d_pp[i][j] * (c * c)
                    + (d_tg[i][j] * (a * b) + d_tp[i][j] * (a * c) + d_gp[i][j] * (b * c)) * 2.0;
            }
        }
        Self {
            p: [q[0], q[1], q[2]],
            pdot: [qd[0], qd[1], qd[2]],
            rot,
            drot: [d_t, d_g, d_p],
            omega,
            w,
        }
    }

    #[inline]
    fn node_position(&self, t: &[f64; 3]) -> V3<S> {
        let r = m3_vec(&self.rot, t);
        [self.p[0] + r[0], self.p[1] + r[1], self.p[2] + r[2]]
    }

    #[inline]
    fn node_velocity(&self, t: &[f64; 3]) -> V3<S> {
        let v = m3_vec(&self.omega, t);
        [self.pdot[0] + v[0], self.pdot[1] + v[1], self.pdot[2] + v[2]]
    }
}

/// A validated model: parameters plus what is derived from them once. Holds no state.
#[derive(Clone, Debug)]
pub struct SpineModel {
    params: SpineParams,
    /// Body-frame node positions as 3-vectors (planar `(x, z)` maps to `(x, 0, z)`).
    nodes: Vec<[f64; 3]>,
    /// First moment Σ t_j.
    first_moment: [f64; 3],
    /// Second moment Σ t_j t_jᵀ.
    second_moment: [[f64; 3]; 3],
    /// Which axis each translational coordinate moves along (2D: x, z; 3D: x, y, z).
    axes: &'static [usize],
    /// Where each quantity sits in the state.
    layout: StateLayout,
    /// Degrees of freedom per moving body (`layout.dof_per_vertebra()`, kept at hand).
    dof: usize,
    /// Whether the node table's first moment vanishes (translation and rotation decouple).
    decoupled: bool,
    /// The specialised plain-`f64` kernel that [`Self::derivative`] and [`Self::integrate`]
    /// use on `f64` for the physical variant with Euler or RK4; None for everything else.
    kernel: Option<PhysicalKernel>,
}

impl SpineModel {
    /// Validate the parameters and derive the model.
    pub fn new(params: SpineParams) -> Result<Self, SpineError> {
        params.validate()?;
        let nodes: Vec<[f64; 3]> = params
            .nodes
            .iter()
            .map(|n| {
                if n.len() == 2 {
                    [n[0], 0.0, n[1]]
                } else {
                    [n[0], n[1], n[2]]
                }
            })
            .collect();
        let mut first_moment = [0.0; 3];
        let mut second_moment = [[0.0; 3]; 3];
        for t in &nodes {
            for i in 0..3 {
                first_moment[i] += t[i];
                for j in 0..3 {
                    second_moment[i][j] += t[i] * t[j];
                }
            }
        }
        let layout = StateLayout::of(&params);
        let axes: &'static [usize] = match params.model {
            ModelKind::Spine2d => &[0, 2],
            ModelKind::Spine3d => &[0, 1, 2],
        };
        let dof = layout.dof_per_vertebra();
        debug_assert!(nodes.len() <= MAX_NODES);
        let decoupled = first_moment.iter().all(|&v| v == 0.0);
        let kernel = PhysicalKernel::build(&params, &nodes);
        Ok(Self {
            params,
            nodes,
            first_moment,
            second_moment,
            axes,
            layout,
            dof,
            decoupled,
            kernel,
        })
    }

    /// Whether plain-`f64` simulation ([`Self::derivative`], [`Self::integrate`] on `f64`)
    /// runs on the specialised kernel: the physical variant with Euler or RK4 (and a node table
    /// with well-posed rotational dynamics). Every face of the product steps through those two
    /// functions, so they all get the kernel's numbers.
    pub fn uses_kernel(&self) -> bool {
        self.kernel.is_some()
    }

    pub(crate) fn kernel(&self) -> Option<&PhysicalKernel> {
        self.kernel.as_ref()
    }

    /// The parameters the model was built from.
    pub fn params(&self) -> &SpineParams {
        &self.params
    }
    /// Moving vertebrae.
    pub fn n_bodies(&self) -> usize {
        self.params.vertebrae
    }
    /// Degrees of freedom per moving vertebra (3 or 6).
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// State length.
    pub fn n_states(&self) -> usize {
        self.layout.state_len()
    }
    /// Where each quantity (positions, angles, height, bending angle, their rates) sits in
    /// the state.
    pub fn layout(&self) -> StateLayout {
        self.layout
    }
    /// Cable count (= input length).
    pub fn n_cables(&self) -> usize {
        self.params.cables.len()
    }

    /// Body-frame node positions (planar nodes as `(x, 0, z)`).
    pub fn body_nodes(&self) -> &[[f64; 3]] {
        &self.nodes
    }

    /// The rest pose: vertebra k's centre at z = 0.1 k, angles and velocities zero.
    pub fn rest_state(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.n_states()];
        for b in 0..self.n_bodies() {
            x[self.layout.height(b)] = 0.1 * (b + 1) as f64;
        }
        x
    }

    /// Check a state: length, finiteness, and (3D) distance from the Euler singularity.
    pub fn check_state(&self, x: &[f64]) -> Result<(), SpineError> {
        if x.len() != self.n_states() {
            return Err(SpineError::Dimension {
                what: "state",
                expected: self.n_states(),
                got: x.len(),
            });
        }
        self.state_fault(x).map_err(SpineError::from)
    }

    /// The finiteness and singularity part of [`Self::check_state`], for a state of the
    /// right length: what makes a step diverge.
    pub(crate) fn state_fault(&self, x: &[f64]) -> Result<(), DivergenceCause> {
        if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DivergenceCause::NonFinite { index, value });
        }
        if self.params.model == ModelKind::Spine3d {
            let limit = std::f64::consts::FRAC_PI_2 - self.params.euler_margin;
            for b in 0..self.n_bodies() {
                let g = x[self.layout.bend_angle(b)];
                // Compare the cosine, not the angle: G and G + 2π are the same singularity.
                if math::cos(g).abs() <= math::cos(limit) {
                    return Err(DivergenceCause::EulerSingularity {
                        vertebra: b + 1,
                        angle: g,
                    });
                }
            }
        }
        Ok(())
    }

    /// Check an input: length, finiteness, and (physical variant) positivity.
    pub fn check_input(&self, u: &[f64]) -> Result<(), SpineError> {
        if u.len() != self.n_cables() {
            return Err(SpineError::Dimension {
                what: "rest lengths",
                expected: self.n_cables(),
                got: u.len(),
            });
        }
        for (index, &value) in u.iter().enumerate() {
            if !value.is_finite() {
                return Err(SpineError::NonFiniteRestLength { index, value });
            }
            if self.params.variant == Variant::Physical && value <= 0.0 {
                return Err(SpineError::NonPositiveRestLength { index, value });
            }
        }
        Ok(())
    }

    /// Fill `kin` with the pose of every body and the world position and velocity of every
    /// node at state `x`. Filled in place: an `ArrayVec` moves its whole capacity.
    fn fill_kinematics<S: Real>(&self, x: &[S], shift_for_legacy_tension: bool, kin: &mut Kinematics<S>) {
        kin.poses.clear();
        kin.poses.push(BodyPose::fixed());
        let n = self.n_bodies();
        let d = self.dof;
        for b in 0..n {
            let (q, qd) = (&x[self.layout.coordinates(b)], &x[self.layout.velocities(b)]);
            if shift_for_legacy_tension && b + 1 < n {
                // §3.3 pre-processing: coordinates of every vertebra but the top one with
                // |value| < 1e-8 are raised by 1e-6 before lengths and rates are computed.
                let mut qs = [S::zero(); 6];
                for i in 0..d {
                    qs[i] = if q[i].value().abs() < 1e-8 { q[i] + 1e-6 } else { q[i] };
                }
                kin.poses.push(BodyPose::spatial(&qs[..d], qd));
            } else {
                kin.poses.push(if d == 3 {
                    BodyPose::planar(q, qd)
                } else {
                    BodyPose::spatial(q, qd)
                });
            }
        }
        kin.r.clear();
        kin.v.clear();
        kin.nodes_per_body = self.nodes.len();
        for pose in kin.poses.iter() {
            for t in &self.nodes {
                kin.r.push(pose.node_position(t));
                kin.v.push(pose.node_velocity(t));
            }
        }
    }

    fn kinematics<S: Real>(&self, x: &[S], shift_for_legacy_tension: bool) -> Kinematics<S> {
        let mut kin = Kinematics::new();
        self.fill_kinematics(x, shift_for_legacy_tension, &mut kin);
        kin
    }

    /// Cable lengths L, m, at state `x`.
    pub fn cable_lengths<S: Real>(&self, x: &[S], out: &mut [S]) {
        let kin = self.kinematics(x, false);
        for (c, cable) in self.params.cables.iter().enumerate() {
            let d = kin.chord(cable);
            out[c] = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        }
    }

    /// Cable length rates L̇, m/s, at state `x` (both ends' velocities: `d·(v_u − v_l)/L`).
    pub fn cable_length_rates<S: Real>(&self, x: &[S], out: &mut [S]) {
        let kin = self.kinematics(x, false);
        for (c, cable) in self.params.cables.iter().enumerate() {
            let d = kin.chord(cable);
            let (vl, vu) = (kin.v[kin.at(&cable.lower)], kin.v[kin.at(&cable.upper)]);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            out[c] = (d[0] * (vu[0] - vl[0]) + d[1] * (vu[1] - vl[1]) + d[2] * (vu[2] - vl[2])) / len;
        }
    }

    /// World position of body-frame point `t` of body `body` (0 = fixed), generic for AD.
    pub fn node_positions_generic<S: Real>(&self, x: &[S], body: usize, t: &[f64; 3]) -> [S; 3] {
        let kin = self.kinematics(x, false);
        kin.poses[body].node_position(t)
    }

    /// Total mechanical energy of the physical model at (x, u), J: kinetic `Σ ½ m |ṙ_j|²`,
    /// gravitational `Σ m g z_j`, elastic `Σ ½ k (L − L0)²` over taut cables. With c = 0 the
    /// physical variant conserves it (the legacy variants do not: §9 items 1-2).
    pub fn energy(&self, x: &[f64], u: &[f64]) -> f64 {
        let kin = self.kinematics(x, false);
        let m = self.params.node_mass;
        let mut e = 0.0;
        for b in 1..=self.n_bodies() {
            for j in 0..self.nodes.len() {
                let (r, v) = (kin.r[b * self.nodes.len() + j], kin.v[b * self.nodes.len() + j]);
                e += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + m * self.params.gravity * r[2];
            }
        }
        for (c, cable) in self.params.cables.iter().enumerate() {
            let d = kin.chord(cable);
            let stretch = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - u[c];
            if stretch > 0.0 {
                e += 0.5 * self.params.stiffness * stretch * stretch;
            }
        }
        e
    }

    /// Node positions in the world frame, body by body (the fixed vertebra first), m
    /// ([`Self::node_positions_into`], nested).
    pub fn node_positions(&self, x: &[f64]) -> Vec<Vec<[f64; 3]>> {
        let mut flat = Vec::with_capacity((self.n_bodies() + 1) * self.nodes.len());
        self.node_positions_into(x, &mut flat);
        flat.chunks(self.nodes.len()).map(<[_]>::to_vec).collect()
    }

    /// The node positions flat into `out` (`(n_bodies + 1) · body_nodes().len()` entries, the
    /// fixed vertebra's first), the same numbers as the dynamics' kinematics
    /// ([`Self::node_positions_generic`]): from each body's rotation alone, without the
    /// velocities and the rotation derivatives the dynamics need, and without allocating once
    /// `out` has its capacity (the environments' collision test runs it every control step).
    /// Panics if `x` is shorter than the state.
    pub fn node_positions_into(&self, x: &[f64], out: &mut Vec<[f64; 3]>) {
        assert!(x.len() >= self.n_states(), "state shorter than the model's");
        out.clear();
        let fixed = BodyPose::<f64>::fixed();
        out.extend(self.nodes.iter().map(|t| fixed.node_position(t)));
        for b in 0..self.n_bodies() {
            let q = &x[self.layout.coordinates(b)];
            let (p, rot) = if self.dof == 3 {
                let (s, c) = math::sin_cos(q[2]);
                ([q[0], 0.0, q[1]], BodyPose::<f64>::planar_rotation(s, c))
            } else {
                let (st, ct) = math::sin_cos(q[3]);
                let (sg, cg) = math::sin_cos(q[4]);
                let (sp, cp) = math::sin_cos(q[5]);
                let [r1, r2, r3] = BodyPose::<f64>::spatial_factors(st, ct, sg, cg, sp, cp);
                ([q[0], q[1], q[2]], BodyPose::spatial_rotation(&r1, &r2, &r3))
            };
            out.extend(self.nodes.iter().map(|t| {
                let r = m3_vec(&rot, t);
                [p[0] + r[0], p[1] + r[1], p[2] + r[2]]
            }));
        }
    }

    /// Cable tensions at (x, u) by the variant's rule. Physical: N. Legacy variants: the
    /// original's `k(L − L0) + c L̇` values, which act as force densities (N/m).
    pub fn tensions<S: Real>(&self, x: &[S], u: &[S], out: &mut [S]) {
        let legacy3d = self.params.variant == Variant::Acc2017;
        let kin = self.kinematics(x, legacy3d);
        for (i, cable) in self.params.cables.iter().enumerate() {
            let d = kin.chord(cable);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            out[i] = self.tension_law(&kin, cable, i, &d, len, u);
        }
    }

    /// The variant's tension of cable `i` with chord `d` and length `len`.
    #[inline]
    fn tension_law<S: Real>(&self, kin: &Kinematics<S>, cable: &CableSpec, i: usize, d: &V3<S>, len: S, u: &[S]) -> S {
        let (k, c) = (self.params.stiffness, self.params.damping);
        let stretch = len - u[i];
        let vu = kin.v[kin.at(&cable.upper)];
        match self.params.variant {
            Variant::Physical => {
                if positive_or_nan(stretch.value()) {
                    let vl = kin.v[kin.at(&cable.lower)];
                    let rate = (d[0] * (vu[0] - vl[0]) + d[1] * (vu[1] - vl[1]) + d[2] * (vu[2] - vl[2])) / len;
                    let t = stretch * k + rate * c;
                    if positive_or_nan(t.value()) { t } else { S::zero() }
                } else {
                    S::zero()
                }
            }
            Variant::Tcst2018 => {
                // Rectified on the total (§2.2): a slack cable extending fast still pulls.
                let rate = (d[0] * vu[0] + d[1] * vu[1] + d[2] * vu[2]) / len;
                let t = stretch * k + rate * c;
                if non_negative_or_nan(t.value()) { t } else { S::zero() }
            }
            Variant::Acc2017 => {
                // Slack variable first, damping from the upper vertebra only (§3.3).
                if non_negative_or_nan(stretch.value()) {
                    // The generated L̇ (`dlengths_dt.m`) differentiates through |d_i| and so
                    // divides by sign(d_i)²: with a chord component exactly 0.0 it gives 0, not
                    // d·v/L (§3.3). That happens only at exactly symmetric states (vertebrae 2
                    // and 3 at the rest pose, both shifted by the 1e-6 hack), i.e. in the first
                    // step and the first linearisation of the published runs, which come out as
                    // they did only with it (controllers/tests/acc2017_reproduction.rs).
                    let rate = if d.iter().any(|c| c.value() == 0.0) {
                        S::zero()
                    } else {
                        (d[0] * vu[0] + d[1] * vu[1] + d[2] * vu[2]) / len
                    };
                    let t = stretch * k + rate * c;
                    if positive_or_nan(t.value()) { t } else { S::zero() }
                } else {
                    S::zero()
                }
            }
        }
    }

    /// Accelerations q̈ of every body under given cable tensions, written to `qdd`
    /// (`dof` entries per body, bottom first).
    pub fn accelerations_from_tensions<S: Real>(&self, x: &[S], tension: &[S], qdd: &mut [S]) {
        let mut kin = Kinematics::new();
        self.fill_kinematics(x, false, &mut kin);
        let mut loads = Loads::new(self.n_bodies());
        for (i, cable) in self.params.cables.iter().enumerate() {
            let d = kin.chord(cable);
            let scale = if self.params.variant == Variant::Physical {
                tension[i] / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            } else {
                tension[i]
            };
            self.apply_cable(&mut loads, cable, &d, scale);
        }
        self.body_accelerations(&kin, &loads, qdd);
    }

    /// Add a cable's force `scale · d` (d = chord from lower to upper node) to both bodies:
    /// `−scale·d` on the upper node, `+scale·d` on the lower one.
    #[inline]
    fn apply_cable<S: Real>(&self, loads: &mut Loads<S>, cable: &CableSpec, d: &V3<S>, scale: S) {
        let f = [d[0] * scale, d[1] * scale, d[2] * scale];
        let (bu, bl) = (cable.upper.body, cable.lower.body);
        let (tl, tu) = (&self.nodes[cable.lower.node], &self.nodes[cable.upper.node]);
        for a in 0..3 {
            loads.f_sum[bu][a] -= f[a];
            for b in 0..3 {
                loads.phi[bu][a][b] -= f[a] * tu[b];
            }
        }
        // acc2017 omits the saddle cables' reaction on the lower vertebra (§3.4).
        let reacts = !(self.params.variant == Variant::Acc2017 && cable.kind == CableKind::Saddle);
        if bl > 0 && reacts {
            for a in 0..3 {
                loads.f_sum[bl][a] += f[a];
                for b in 0..3 {
                    loads.phi[bl][a][b] += f[a] * tl[b];
                }
            }
        }
    }

    /// Solve every body's `M q̈ = Q − b` given its cable loads.
    fn body_accelerations<S: Real>(&self, kin: &Kinematics<S>, loads: &Loads<S>, qdd: &mut [S]) {
        let z = S::zero();
        let m = self.params.node_mass;
        let mg = m * self.params.gravity;
        let n_nodes = self.nodes.len() as f64;
        let s1 = &self.first_moment;
        let s2 = &self.second_moment;
        let d = self.dof;
        let n_tr = self.axes.len();
        let n_ang = d - n_tr;
        for b in 0..self.n_bodies() {
            let pose = &kin.poses[b + 1];
            let (f_sum, phi) = (&loads.f_sum[b + 1], &loads.phi[b + 1]);
            // Mass matrix and right-hand side Q − b, dof × dof.
            let mut mm = [[z; 6]; 6];
            let mut rhs = [z; 6];
            let ds: [V3<S>; 3] = [
                m3_vec(&pose.drot[0], s1),
                m3_vec(&pose.drot[1], s1),
                m3_vec(&pose.drot[2], s1),
            ];
            let ws = m3_vec(&pose.w, s1);
            for (i, &ax) in self.axes.iter().enumerate() {
                mm[i][i] = S::cst(m * n_nodes);
                for a in 0..n_ang {
                    let v = ds[a][ax] * m;
                    mm[i][n_tr + a] = v;
                    mm[n_tr + a][i] = v;
                }
                rhs[i] = f_sum[ax] - ws[ax] * m;
                if ax == 2 {
                    rhs[i] -= S::cst(mg * n_nodes);
                }
            }
            // ∂_a Rot · Π and W · Π, shared by the mass matrix and the bias terms.
            let mut w_pi = [[z; 3]; 3];
            for i in 0..3 {
                for kk in 0..3 {
                    w_pi[i][kk] = pose.w[i][0] * s2[kk][0] + pose.w[i][1] * s2[kk][1] + pose.w[i][2] * s2[kk][2];
                }
            }
            for a in 0..n_ang {
                let da = &pose.drot[a];
                for bb in a..n_ang {
                    let db = &pose.drot[bb];
                    // m Σ_j (∂_a t_j)·(∂_b t_j) = m Σ_{i,k,l} ∂_a[i][k] ∂_b[i][l] Π[k][l]
                    let mut acc = z;
                    for i in 0..3 {
                        for kk in 0..3 {
                            let row = db[i][0] * s2[kk][0] + db[i][1] * s2[kk][1] + db[i][2] * s2[kk][2];
                            acc += da[i][kk] * row;
                        }
                    }
                    mm[n_tr + a][n_tr + bb] = acc * m;
                    mm[n_tr + bb][n_tr + a] = acc * m;
                }
                // Generalised cable force Σ_j (∂_a t_j)·F_j and bias m Σ_j (∂_a t_j)·(W t_j).
                let mut q_a = z;
                let mut bias = z;
                for i in 0..3 {
                    for kk in 0..3 {
                        q_a += da[i][kk] * phi[i][kk];
                        bias += da[i][kk] * w_pi[i][kk];
                    }
                }
                rhs[n_tr + a] = q_a - bias * m - ds[a][2] * mg;
            }
            if self.decoupled {
                // Σ t_j = 0: translation and rotation decouple, so the translational rows are a
                // division by the total mass and only the angular block needs a solve.
                for i in 0..n_tr {
                    qdd[b * d + i] = rhs[i] * (1.0 / (m * n_nodes));
                }
                let mut ma = [[z; 6]; 6];
                let mut ra = [z; 6];
                for a in 0..n_ang {
                    ra[a] = rhs[n_tr + a];
                    for bb in 0..n_ang {
                        ma[a][bb] = mm[n_tr + a][n_tr + bb];
                    }
                }
                solve_in_place(&mut ma, &mut ra, n_ang);
                qdd[b * d + n_tr..(b + 1) * d].copy_from_slice(&ra[..n_ang]);
            } else {
                solve_in_place(&mut mm, &mut rhs, d);
                qdd[b * d..(b + 1) * d].copy_from_slice(&rhs[..d]);
            }
        }
    }

    /// The continuous dynamics ẋ = f(x, u): on plain `f64` with a kernel (see
    /// [`Self::uses_kernel`]) the specialised kernel, otherwise [`Self::derivative_generic`].
    pub fn derivative<S: Real>(&self, x: &[S], u: &[S], xdot: &mut [S]) {
        if let (Some(kernel), Some(xp), Some(up)) = (&self.kernel, S::as_plain(x), S::as_plain(u))
            && let Some(out) = S::as_plain_mut(xdot)
        {
            kernel.derivative(xp, up, out);
            return;
        }
        self.derivative_generic(x, u, xdot);
    }

    /// The continuous dynamics by the generic, differentiable code, whatever the scalar type:
    /// what the dual-number Jacobians evaluate, and the reference the kernel is tested against.
    pub fn derivative_generic<S: Real>(&self, x: &[S], u: &[S], xdot: &mut [S]) {
        let mut qdd: Stack<S, { MAX_STATES / 2 }> = zeros(self.n_states() / 2);
        if self.params.variant == Variant::Acc2017 {
            // The tensions see the shifted coordinates (§3.3): a second set of poses.
            let mut t: Stack<S, MAX_CABLES> = zeros(self.n_cables());
            self.tensions(x, u, &mut t);
            self.accelerations_from_tensions(x, &t, &mut qdd);
        } else {
            // One pass over the cables gives each tension and its force.
            let mut kin = Kinematics::new();
            self.fill_kinematics(x, false, &mut kin);
            let mut loads = Loads::new(self.n_bodies());
            let physical = self.params.variant == Variant::Physical;
            for (i, cable) in self.params.cables.iter().enumerate() {
                let d = kin.chord(cable);
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let t = self.tension_law(&kin, cable, i, &d, len, u);
                let scale = if physical { t / len } else { t };
                self.apply_cable(&mut loads, cable, &d, scale);
            }
            self.body_accelerations(&kin, &loads, &mut qdd);
        }
        self.write_derivative(x, &qdd, xdot);
    }

    fn write_derivative<S: Real>(&self, x: &[S], qdd: &[S], xdot: &mut [S]) {
        let d = self.dof;
        for b in 0..self.n_bodies() {
            let (q, qd) = (self.layout.coordinates(b).start, self.layout.velocities(b).start);
            for i in 0..d {
                xdot[q + i] = x[qd + i];
                xdot[qd + i] = qdd[b * d + i];
            }
        }
    }

    /// ẋ under given tensions (the legacy staging evaluates tensions at another state).
    pub fn derivative_with_tensions<S: Real>(&self, x: &[S], tension: &[S], xdot: &mut [S]) {
        let mut qdd: Stack<S, { MAX_STATES / 2 }> = zeros(self.n_states() / 2);
        self.accelerations_from_tensions(x, tension, &mut qdd);
        self.write_derivative(x, &qdd, xdot);
    }
}

/// Poses and world node kinematics of every body at one state.
struct Kinematics<S: Real> {
    poses: Poses<S>,
    /// World node positions, body-major (fixed body first): index `body · nodes_per_body + node`.
    r: Stack<V3<S>, { MAX_BODIES * MAX_NODES }>,
    /// World node velocities, same layout.
    v: Stack<V3<S>, { MAX_BODIES * MAX_NODES }>,
    nodes_per_body: usize,
}

impl<S: Real> Kinematics<S> {
    fn new() -> Self {
        Self {
            poses: Poses::new(),
            r: Stack::new(),
            v: Stack::new(),
            nodes_per_body: 0,
        }
    }

    #[inline]
    fn at(&self, node: &NodeRef) -> usize {
        node.body * self.nodes_per_body + node.node
    }

    /// The chord `r_upper − r_lower` of a cable.
    #[inline]
    fn chord(&self, cable: &CableSpec) -> V3<S> {
        let rl = self.r[self.at(&cable.lower)];
        let ru = self.r[self.at(&cable.upper)];
        [ru[0] - rl[0], ru[1] - rl[1], ru[2] - rl[2]]
    }
}

/// Cable loads on every body: `Σ F_j` and `Φ = Σ F_j t_jᵀ` over its nodes.
struct Loads<S: Real> {
    f_sum: Stack<V3<S>, MAX_BODIES>,
    phi: Stack<M3<S>, MAX_BODIES>,
}

impl<S: Real> Loads<S> {
    fn new(n_bodies: usize) -> Self {
        let z = S::zero();
        Self {
            f_sum: (0..=n_bodies).map(|_| [z; 3]).collect(),
            phi: (0..=n_bodies).map(|_| [[z; 3]; 3]).collect(),
        }
    }
}

/// `v > 0`, letting a NaN through: a diverging step must surface as a non-finite state
/// (and be rejected), never be hidden as a slack cable.
#[inline]
fn positive_or_nan(v: f64) -> bool {
    v > 0.0 || v.is_nan()
}

/// `v >= 0`, letting a NaN through (see [`positive_or_nan`]).
#[inline]
fn non_negative_or_nan(v: f64) -> bool {
    v >= 0.0 || v.is_nan()
}

/// Solve the symmetric positive definite `m · x = rhs` (n ≤ 6) in place by Gaussian elimination.
/// The mass matrix of point masses is SPD away from the Euler singularity, so no pivoting is
/// needed; at the singularity the division produces a non-finite state that the caller rejects.
#[inline]
fn solve_in_place<S: Real>(m: &mut [[S; 6]; 6], rhs: &mut [S; 6], n: usize) {
    let mut inv_pivot = [S::zero(); 6];
    for k in 0..n {
        let inv = S::cst(1.0) / m[k][k];
        inv_pivot[k] = inv;
        for i in k + 1..n {
            let f = m[i][k] * inv;
            for j in k + 1..n {
                let mkj = m[k][j];
                m[i][j] -= f * mkj;
            }
            let rk = rhs[k];
            rhs[i] -= f * rk;
        }
    }
    for k in (0..n).rev() {
        let mut acc = rhs[k];
        for j in k + 1..n {
            acc -= m[k][j] * rhs[j];
        }
        rhs[k] = acc * inv_pivot[k];
    }
}
