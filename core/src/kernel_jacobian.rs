//! Exact Jacobians of the physical kernel ([`crate::kernel`]): hand-written tangent-linear
//! code of its operations, body by body, then the chain rule through the integrator's stages.
//!
//! Per stage, the continuous Jacobian of the accelerations is assembled from local pieces:
//!
//! * **slot kinematics**: a slot's position and velocity move only with its own body's state:
//!   `∂r/∂q = [1 | w_k × ρ]`, `∂v/∂q̇ = ∂r/∂q` and `∂v/∂q = [0 | ∂ω/∂q_k × ρ + ω × (w_k × ρ)]`,
//!   with `w_k = R E_k` the world axis of angle k and `ω = R E q̇_angles`;
//! * **the cable law**: a pulling cable's force `f = T d/L` changes as
//!   `δf = n (aᵀδd + c nᵀδḋ − (T/L) nᵀδd) + (T/L) δd`, `a = k n + c (ḋ − L̇ n)/L`, and with its
//!   rest length as `−k n`; a slack cable (or a taut one without tension) contributes nothing,
//!   decided by the kernel's own arithmetic, so the branch is the one the plant takes;
//! * **the body loads** (net force and torque about the origin, world frame) of the bodies at
//!   the cable's two ends, plus the torque's own-body term `δρ × f`;
//! * **the Newton–Euler solve**: a body's accelerations are a function of its angles, angle
//!   rates and loads only; its 6 × (angles, rates, loads) Jacobian comes from one evaluation of
//!   the kernel's equations on dual numbers (a few hundred operations per body).
//!
//! So a body's acceleration rows are non-zero only in the columns of the bodies its cables
//! reach. The discrete map's tangent `X = ∂x⁺/∂(x, u)` (n_states × (n_states + n_cables)) goes
//! through every stage as `K = A S + [0 B]`, where the rows of `q̇` in `ẋ` are copies of the
//! stage tangent's velocity rows and only the acceleration rows need the product. Plain `f64`
//! in a fixed order (no FMA): the same bits on every CPU; the product loops are compiled twice,
//! for the baseline target and with AVX (chosen at run time), which gives the same bits because
//! each entry's sum runs in the same order in both (vectorisation is across entries).

use nalgebra::DMatrix;

use crate::jacobian::Linearization;
use crate::kernel::{Geometry, M3, MassTerms, PhysicalKernel, Scratch, V3, cross, mat_vec};
use crate::scalar::{Dual, Real};

/// Dual lanes of the spatial body solve: 3 angles, 3 angle rates, force, torque.
const SPATIAL_LANES: usize = 12;
/// Dual lanes of the planar body solve: θ, θ̇, force, torque.
const PLANAR_LANES: usize = 8;
/// Rows of the tangent matrices are padded to a multiple of this many columns (the widest
/// chunk of the product loops).
const PAD: usize = 8;

/// Per-body and per-slot quantities of one stage's Jacobian, and the accelerations' Jacobian.
struct Workspace {
    /// Owning moving body (0-based) of every slot; None for the fixed vertebra's slots.
    owner: Vec<Option<usize>>,
    /// State columns `[start, end)` that body b's acceleration rows can be non-zero in: the
    /// blocks of the bodies its cables reach.
    cols: Vec<(usize, usize)>,
    /// Row stride of the tangent matrices: n_states + n_cables rounded up to [`PAD`].
    ld: usize,
    /// Whether the product loops run in their AVX build.
    avx: bool,
    /// `∂r/∂q` of every slot, 3 × dof (also `∂v/∂q̇`).
    kr: Vec<[[f64; 6]; 3]>,
    /// `∂v/∂q` of every slot, 3 × dof.
    kv: Vec<[[f64; 6]; 3]>,
    /// Per body: its accelerations' derivatives along (angles, angle rates, force, torque).
    body: Vec<[[f64; SPATIAL_LANES]; 6]>,
    /// Slot s's force derivative along its body's columns (3-vectors, column after column),
    /// from `slot_off[s]`.
    slot_force: Vec<f64>,
    slot_off: Vec<usize>,
    /// Body b's load (force, torque) derivative along its columns (6-vectors), from
    /// `load_off[b]`.
    loads: Vec<f64>,
    load_off: Vec<usize>,
    /// Body b's `∂q̈/∂x` along its columns (dof-vectors), from `acc_off[b]`.
    acc: Vec<f64>,
    acc_off: Vec<usize>,
    /// `∂q̈/∂u` in padded rows ((n_bodies · dof) × ld), at the input columns.
    acc_input: Vec<f64>,
    scratch: Scratch,
}

/// What a stage does with its tangent `K = A S + [0 B]`, row chunk by row chunk (RK4 in the
/// kernel's stage order; `t` is the step's starting tangent).
enum StageOut<'a> {
    /// First stage, `S = t`: `sum = K`, `next = t + c K`.
    Start {
        sum: &'a mut [f64],
        next: &'a mut [f64],
        c: f64,
    },
    /// Second and third: `sum += 2 K`, `next = t + c K`.
    Middle {
        t: &'a [f64],
        sum: &'a mut [f64],
        next: &'a mut [f64],
        c: f64,
    },
    /// Fourth: `t += c (sum + K)`.
    Finish { t: &'a mut [f64], sum: &'a [f64], c: f64 },
    /// Forward Euler, `S = t`: `next = t + c K`.
    Euler { next: &'a mut [f64], c: f64 },
}

impl PhysicalKernel {
    fn dof(&self) -> usize {
        match self.geometry {
            Geometry::Planar => 3,
            Geometry::Spatial => 6,
        }
    }

    fn n_angles(&self) -> usize {
        match self.geometry {
            Geometry::Planar => 1,
            Geometry::Spatial => 3,
        }
    }

    fn workspace(&self, avx: bool) -> Workspace {
        let n_slots = self.slot_node.len();
        let mut owner = vec![None; n_slots];
        for b in 0..self.n_bodies {
            for o in &mut owner[self.body_slots[b]..self.body_slots[b + 1]] {
                *o = Some(b);
            }
        }
        let dof = self.dof();
        let mut reach: Vec<(usize, usize)> = (0..self.n_bodies).map(|b| (b, b)).collect();
        for &[lo, up] in &self.cable_ends {
            if let (Some(a), Some(b)) = (owner[lo], owner[up]) {
                for (m, o) in [(a, b), (b, a)] {
                    reach[m] = (reach[m].0.min(o), reach[m].1.max(o));
                }
            }
        }
        let cols: Vec<(usize, usize)> = reach
            .iter()
            .map(|&(lo, hi)| {
                let starts = (lo..=hi).map(|j| self.block_start[j]);
                let first = starts.clone().min().expect("a body");
                (first, starts.max().expect("a body") + 2 * dof)
            })
            .collect();
        let width = |b: usize| cols[b].1 - cols[b].0;
        let offsets = |per: &dyn Fn(usize) -> usize, n: usize| -> (Vec<usize>, usize) {
            let mut total = 0;
            let off = (0..n)
                .map(|i| {
                    let o = total;
                    total += per(i);
                    o
                })
                .collect();
            (off, total)
        };
        let (slot_off, n_slot_force) = offsets(&|s| owner[s].map_or(0, |m| 3 * width(m)), n_slots);
        let (load_off, n_loads) = offsets(&|b| 6 * width(b), self.n_bodies);
        let (acc_off, n_acc) = offsets(&|b| dof * width(b), self.n_bodies);
        let ld = (self.n_states + self.cable_ends.len()).div_ceil(PAD) * PAD;
        Workspace {
            owner,
            cols,
            ld,
            avx,
            kr: vec![[[0.0; 6]; 3]; n_slots],
            kv: vec![[[0.0; 6]; 3]; n_slots],
            body: vec![[[0.0; SPATIAL_LANES]; 6]; self.n_bodies],
            slot_force: vec![0.0; n_slot_force],
            slot_off,
            loads: vec![0.0; n_loads],
            load_off,
            acc: vec![0.0; n_acc],
            acc_off,
            acc_input: vec![0.0; self.n_bodies * dof * ld],
            scratch: Scratch::new(self),
        }
    }

    /// ẋ at (x, u) by the kernel (the plant's bits) and the accelerations' Jacobian there.
    fn stage_jacobian(&self, x: &[f64], u: &[f64], xdot: &mut [f64], ws: &mut Workspace) {
        self.eval(x, u, xdot, &mut ws.scratch);
        self.body_solves(x, ws);
        self.slot_kinematics(x, ws);
        ws.slot_force.fill(0.0);
        let (ns, nu, ld) = (self.n_states, self.cable_ends.len(), ws.ld);
        for row in ws.acc_input.chunks_exact_mut(ld) {
            row[ns..ns + nu].fill(0.0);
        }
        self.cable_tangents(u, ws);
        self.slot_loads(ws);
        self.assemble(ws);
    }

    /// Each body's accelerations differentiated along its angles, angle rates and loads, by
    /// dual numbers through the kernel's Newton–Euler equations.
    fn body_solves(&self, x: &[f64], ws: &mut Workspace) {
        let s = &ws.scratch;
        for b in 0..self.n_bodies {
            let (f, tau) = self.body_load(b, s);
            let bs = self.block_start[b];
            let out = &mut ws.body[b];
            match self.geometry {
                Geometry::Spatial => {
                    let seed = |v: f64, lane: usize| Dual::<SPATIAL_LANES>::seeded(v, lane);
                    let ang = [seed(x[bs + 3], 0), seed(x[bs + 4], 1), seed(x[bs + 5], 2)];
                    let rates = [seed(x[bs + 9], 3), seed(x[bs + 10], 4), seed(x[bs + 11], 5)];
                    let fd = [seed(f[0], 6), seed(f[1], 7), seed(f[2], 8)];
                    let td = [seed(tau[0], 9), seed(tau[1], 10), seed(tau[2], 11)];
                    let acc = spatial_accelerations(ang, rates, fd, td, &self.mass);
                    for (row, a) in out.iter_mut().zip(acc) {
                        *row = a.d;
                    }
                }
                Geometry::Planar => {
                    let seed = |v: f64, lane: usize| Dual::<PLANAR_LANES>::seeded(v, lane);
                    let fd = [seed(f[0], 2), seed(f[1], 3), seed(f[2], 4)];
                    let td = [seed(tau[0], 5), seed(tau[1], 6), seed(tau[2], 7)];
                    let acc = planar_accelerations(seed(x[bs + 2], 0), seed(x[bs + 5], 1), fd, td, &self.mass);
                    for (row, a) in out.iter_mut().zip(acc) {
                        row[..PLANAR_LANES].copy_from_slice(&a.d);
                    }
                }
            }
        }
    }

    /// `∂r/∂q` and `∂v/∂q` of every moving slot (`∂v/∂q̇ = ∂r/∂q`).
    fn slot_kinematics(&self, x: &[f64], ws: &mut Workspace) {
        let s = &ws.scratch;
        for b in 0..self.n_bodies {
            let bs = self.block_start[b];
            let slots = self.body_slots[b]..self.body_slots[b + 1];
            match self.geometry {
                Geometry::Spatial => {
                    let fr = &s.frames[b];
                    let [st, ct, sg, cg] = fr.trig;
                    let (gd, pd) = (x[bs + 10], x[bs + 11]);
                    // E's columns (see the kernel) and ∂(E q̇)/∂(T, G); E does not depend on P.
                    let e = [[-1.0, 0.0, 0.0], [0.0, ct, st], [sg, st * cg, -(ct * cg)]];
                    let de = [
                        [0.0, -(st * gd) + (ct * cg) * pd, ct * gd + (st * cg) * pd],
                        [cg * pd, -(st * sg) * pd, (ct * sg) * pd],
                        [0.0; 3],
                    ];
                    let omega = mat_vec(&fr.rot, &fr.omega_body);
                    let w: [V3; 3] = std::array::from_fn(|k| mat_vec(&fr.rot, &e[k]));
                    let dw: [V3; 3] = std::array::from_fn(|k| {
                        let a = cross(&w[k], &omega);
                        let r = mat_vec(&fr.rot, &de[k]);
                        [a[0] + r[0], a[1] + r[1], a[2] + r[2]]
                    });
                    for sl in slots {
                        let rho = &s.rho[sl];
                        let (kr, kv) = (&mut ws.kr[sl], &mut ws.kv[sl]);
                        for i in 0..3 {
                            for c in 0..3 {
                                kr[i][c] = if i == c { 1.0 } else { 0.0 };
                                kv[i][c] = 0.0;
                            }
                        }
                        for k in 0..3 {
                            let wr = cross(&w[k], rho);
                            let a = cross(&dw[k], rho);
                            let bb = cross(&omega, &wr);
                            for i in 0..3 {
                                kr[i][3 + k] = wr[i];
                                kv[i][3 + k] = a[i] + bb[i];
                            }
                        }
                    }
                }
                Geometry::Planar => {
                    let thd = x[bs + 5];
                    for sl in slots {
                        let rho = &s.rho[sl];
                        ws.kr[sl] = [
                            [1.0, 0.0, -rho[2], 0.0, 0.0, 0.0],
                            [0.0; 6],
                            [0.0, 1.0, rho[0], 0.0, 0.0, 0.0],
                        ];
                        ws.kv[sl] = [
                            [0.0, 0.0, -(thd * rho[0]), 0.0, 0.0, 0.0],
                            [0.0; 6],
                            [0.0, 0.0, -(thd * rho[2]), 0.0, 0.0, 0.0],
                        ];
                    }
                }
            }
        }
    }

    /// Every pulling cable's force derivative, accumulated on the slots at its ends (state
    /// columns of the bodies at both ends) and, through the end bodies' solves, into `∂q̈/∂u`.
    fn cable_tangents(&self, u: &[f64], ws: &mut Workspace) {
        let (k, c) = (self.stiffness, self.damping);
        let (dof, ns, ld) = (self.dof(), self.n_states, ws.ld);
        let lanes_load = 2 * self.n_angles();
        let s = &ws.scratch;
        for (cable, (&[lo, up], &rest)) in self.cable_ends.iter().zip(u).enumerate() {
            // The kernel's cable law, operation for operation, so the branch is the plant's.
            let (el, eu) = (&s.kin[lo], &s.kin[up]);
            let d = [eu[0] - el[0], eu[1] - el[1], eu[2] - el[2]];
            let dv = [eu[3] - el[3], eu[4] - el[4], eu[5] - el[5]];
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let stretch = len - rest;
            if stretch <= 0.0 {
                continue;
            }
            let inv_len = 1.0 / len;
            let rate = (d[0] * dv[0] + d[1] * dv[1] + d[2] * dv[2]) * inv_len;
            let tension = stretch * k + rate * c;
            if tension <= 0.0 {
                continue;
            }
            let n = [d[0] * inv_len, d[1] * inv_len, d[2] * inv_len];
            let tl = tension * inv_len;
            let a: V3 = std::array::from_fn(|i| n[i] * k + (dv[i] - rate * n[i]) * (c * inv_len));
            // W = ∂f/∂(q, q̇) of the body at each end (3-vectors, column after column), with
            // the sign of δd = δr_up − δr_lo.
            let mut w = [[0.0; 36]; 2];
            for (e, (&slot, sign)) in [lo, up].iter().zip([-1.0, 1.0]).enumerate() {
                if ws.owner[slot].is_none() {
                    continue;
                }
                let (kr, kv) = (&ws.kr[slot], &ws.kv[slot]);
                for col in 0..dof {
                    let nkr = n[0] * kr[0][col] + n[1] * kr[1][col] + n[2] * kr[2][col];
                    let nkv = n[0] * kv[0][col] + n[1] * kv[1][col] + n[2] * kv[2][col];
                    let akr = a[0] * kr[0][col] + a[1] * kr[1][col] + a[2] * kr[2][col];
                    let alpha = (akr + c * nkv - tl * nkr) * sign;
                    let beta = (c * nkr) * sign;
                    for i in 0..3 {
                        w[e][3 * col + i] = n[i] * alpha + (tl * kr[i][col]) * sign;
                        w[e][3 * (dof + col) + i] = n[i] * beta;
                    }
                }
            }
            let du: V3 = [-(k * n[0]), -(k * n[1]), -(k * n[2])];
            // The force on the lower slot is +f, on the upper one −f.
            for (&slot, load_sign) in [lo, up].iter().zip([1.0, -1.0]) {
                let Some(m) = ws.owner[slot] else { continue };
                let c0 = ws.cols[m].0;
                for (e, &other) in [lo, up].iter().enumerate() {
                    let Some(j) = ws.owner[other] else { continue };
                    let start = ws.slot_off[slot] + 3 * (self.block_start[j] - c0);
                    let dst = &mut ws.slot_force[start..start + 6 * dof];
                    let src = &w[e][..6 * dof];
                    if load_sign > 0.0 {
                        for (o, &v) in dst.iter_mut().zip(src) {
                            *o += v;
                        }
                    } else {
                        for (o, &v) in dst.iter_mut().zip(src) {
                            *o -= v;
                        }
                    }
                }
                // ∂q̈/∂L0 through this body's solve.
                let fu = [du[0] * load_sign, du[1] * load_sign, du[2] * load_sign];
                let tu = cross(&s.rho[slot], &fu);
                let g = &ws.body[m];
                for i in 0..dof {
                    let gl = &g[i][lanes_load..lanes_load + 6];
                    let v =
                        gl[0] * fu[0] + gl[1] * fu[1] + gl[2] * fu[2] + gl[3] * tu[0] + gl[4] * tu[1] + gl[5] * tu[2];
                    ws.acc_input[(m * dof + i) * ld + ns + cable] += v;
                }
            }
        }
    }

    /// Each body's load derivatives from its slots' force derivatives (`δτ = Σ ρ × δf`), plus
    /// the torque's own-body term: the lever arms turn with the body, `δτ = Σ δρ × f`.
    fn slot_loads(&self, ws: &mut Workspace) {
        let (dof, na) = (self.dof(), self.n_angles());
        let n_pos = dof - na;
        let s = &ws.scratch;
        for b in 0..self.n_bodies {
            let (c0, c1) = ws.cols[b];
            let w = c1 - c0;
            let own = self.block_start[b] - c0;
            let loads = &mut ws.loads[ws.load_off[b]..ws.load_off[b] + 6 * w];
            loads.fill(0.0);
            for sl in self.body_slots[b]..self.body_slots[b + 1] {
                let rho = &s.rho[sl];
                let df = &ws.slot_force[ws.slot_off[sl]..ws.slot_off[sl] + 3 * w];
                for (l, f) in loads.chunks_exact_mut(6).zip(df.chunks_exact(3)) {
                    let f = [f[0], f[1], f[2]];
                    let t = cross(rho, &f);
                    for i in 0..3 {
                        l[i] += f[i];
                        l[3 + i] += t[i];
                    }
                }
                let kr = &ws.kr[sl];
                for k in 0..na {
                    let col = n_pos + k;
                    let t = cross(&[kr[0][col], kr[1][col], kr[2][col]], &s.force[sl]);
                    for i in 0..3 {
                        loads[6 * (own + col) + 3 + i] += t[i];
                    }
                }
            }
        }
    }

    /// `∂q̈/∂x`: each body's solve applied to its load derivatives, plus the solve's own
    /// dependence on the body's angles and rates.
    fn assemble(&self, ws: &mut Workspace) {
        let (dof, na) = (self.dof(), self.n_angles());
        let n_pos = dof - na;
        for b in 0..self.n_bodies {
            let (c0, c1) = ws.cols[b];
            let w = c1 - c0;
            let own = self.block_start[b] - c0;
            let loads = &ws.loads[ws.load_off[b]..ws.load_off[b] + 6 * w];
            let acc = &mut ws.acc[ws.acc_off[b]..ws.acc_off[b] + dof * w];
            let g = &ws.body[b];
            for (out, l) in acc.chunks_exact_mut(dof).zip(loads.chunks_exact(6)) {
                for i in 0..dof {
                    let gl = &g[i][2 * na..2 * na + 6];
                    out[i] = gl[0] * l[0] + gl[1] * l[1] + gl[2] * l[2] + gl[3] * l[3] + gl[4] * l[4] + gl[5] * l[5];
                }
            }
            for i in 0..dof {
                for k in 0..na {
                    acc[dof * (own + n_pos + k) + i] += g[i][k];
                    acc[dof * (own + dof + n_pos + k) + i] += g[i][na + k];
                }
            }
        }
    }

    /// `K = A S + [0 B]` of a stage tangent `S` (n_states × ld, row-major), chunk of `C`
    /// columns by chunk, each chunk applied to `out` at once (K is never stored). `R` is the
    /// dof. Each entry is one sum in a fixed order (over the state columns, then the input
    /// term), so the chunk width changes no bit.
    #[inline(always)]
    fn stage_update<const C: usize, const R: usize>(&self, ws: &Workspace, s: &[f64], mut out: StageOut) {
        let ld = ws.ld;
        for b in 0..self.n_bodies {
            let bs = self.block_start[b];
            // Velocity rows: dq/dt = q̇.
            for i in 0..R {
                let (src, dst) = ((bs + R + i) * ld, (bs + i) * ld);
                for j in (0..ld).step_by(C) {
                    let k: &[f64; C] = s[src + j..src + j + C].try_into().expect("a chunk");
                    apply(&mut out, s, dst + j, k);
                }
            }
            let (c0, c1) = ws.cols[b];
            let a = &ws.acc[ws.acc_off[b]..ws.acc_off[b] + R * (c1 - c0)];
            // Three rows at a time: 2 × 3 accumulators of a chunk stay in registers.
            for g in (0..R).step_by(3) {
                for j in (0..ld).step_by(C) {
                    let mut acc = [[0.0; C]; 3];
                    for (ak, srow) in a.chunks_exact(R).zip(s[c0 * ld..c1 * ld].chunks_exact(ld)) {
                        let ak: &[f64; 3] = ak[g..g + 3].try_into().expect("three rows");
                        let srow: &[f64; C] = srow[j..j + C].try_into().expect("a chunk");
                        for i in 0..3 {
                            for q in 0..C {
                                acc[i][q] += ak[i] * srow[q];
                            }
                        }
                    }
                    for (i, row) in acc.iter_mut().enumerate() {
                        let at = (b * R + g + i) * ld + j;
                        let input: &[f64; C] = ws.acc_input[at..at + C].try_into().expect("a chunk");
                        for q in 0..C {
                            row[q] += input[q];
                        }
                        apply(&mut out, s, (bs + R + g + i) * ld + j, row);
                    }
                }
            }
        }
    }

    /// One stage's tangent product and update, in the AVX build where the CPU has it.
    fn update(&self, ws: &Workspace, s: &[f64], out: StageOut) {
        #[cfg(target_arch = "x86_64")]
        if ws.avx {
            // SAFETY: `ws.avx` is set only where the CPU reports AVX, the one requirement of
            // `update_avx`.
            unsafe { self.update_avx(ws, s, out) };
            return;
        }
        match self.geometry {
            Geometry::Spatial => self.stage_update::<4, 6>(ws, s, out),
            Geometry::Planar => self.stage_update::<4, 3>(ws, s, out),
        }
    }

    /// [`Self::update`] compiled for AVX: 8-column chunks in 4-wide registers. No FMA, so the
    /// same operations as the baseline build and the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn update_avx(&self, ws: &Workspace, s: &[f64], out: StageOut) {
        match self.geometry {
            Geometry::Spatial => self.stage_update::<8, 6>(ws, s, out),
            Geometry::Planar => self.stage_update::<8, 3>(ws, s, out),
        }
    }

    /// `[A B]` of ẋ (n_states × ld): the stage tangent of the identity.
    fn full_rows(&self, ws: &Workspace, out: &mut [f64]) {
        let (dof, ns, nu, ld) = (self.dof(), self.n_states, self.cable_ends.len(), ws.ld);
        out.fill(0.0);
        for b in 0..self.n_bodies {
            let bs = self.block_start[b];
            let (c0, c1) = ws.cols[b];
            let acc = &ws.acc[ws.acc_off[b]..ws.acc_off[b] + dof * (c1 - c0)];
            for i in 0..dof {
                out[(bs + i) * ld + bs + dof + i] = 1.0;
                let row = &mut out[(bs + dof + i) * ld..(bs + dof + i + 1) * ld];
                for (o, col) in row[c0..c1].iter_mut().zip(acc.chunks_exact(dof)) {
                    *o = col[i];
                }
                let at = (b * dof + i) * ld + ns;
                row[ns..ns + nu].copy_from_slice(&ws.acc_input[at..at + nu]);
            }
        }
    }

    fn linearization(&self, value: Vec<f64>, m: &[f64], ld: usize) -> Linearization {
        let (ns, nu) = (self.n_states, self.cable_ends.len());
        Linearization {
            value,
            a: DMatrix::from_fn(ns, ns, |i, j| m[i * ld + j]),
            b: DMatrix::from_fn(ns, nu, |i, j| m[i * ld + ns + j]),
        }
    }

    /// Jacobians of ẋ = f(x, u); the value is the kernel's ẋ bit for bit.
    pub(crate) fn continuous_jacobian(&self, x: &[f64], u: &[f64]) -> Linearization {
        self.check_lengths(x, u);
        let (ns, nu) = (self.n_states, self.cable_ends.len());
        let mut ws = self.workspace(false);
        let mut value = vec![0.0; ns];
        self.stage_jacobian(&x[..ns], &u[..nu], &mut value, &mut ws);
        let mut m = vec![0.0; ns * ws.ld];
        self.full_rows(&ws, &mut m);
        self.linearization(value, &m, ws.ld)
    }

    /// Jacobians of `n_steps` internal steps with `u` held; the value is the kernel's
    /// [`PhysicalKernel::integrate`] bit for bit (the same stage arithmetic).
    pub(crate) fn discrete_jacobian(&self, x: &[f64], u: &[f64], n_steps: usize) -> Linearization {
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        self.discrete_jacobian_in(x, u, n_steps, avx)
    }

    fn discrete_jacobian_in(&self, x: &[f64], u: &[f64], n_steps: usize, avx: bool) -> Linearization {
        self.check_lengths(x, u);
        let (ns, nu) = (self.n_states, self.cable_ends.len());
        let u = &u[..nu];
        let h = self.step;
        let (half_h, sixth_h) = (0.5 * h, h / 6.0);
        let mut ws = self.workspace(avx);
        let ld = ws.ld;
        let mut xv = x[..ns].to_vec();
        // The tangent ∂x/∂(x0, u): the identity and no input dependence at the start.
        let mut t = vec![0.0; ns * ld];
        for i in 0..ns {
            t[i * ld + i] = 1.0;
        }
        let mut s1 = vec![0.0; ns * ld];
        let mut kv = [vec![0.0; ns], vec![0.0; ns], vec![0.0; ns], vec![0.0; ns]];
        let mut stage = vec![0.0; ns];
        if !self.rk4 {
            for step in 0..n_steps {
                self.stage_jacobian(&xv, u, &mut kv[0], &mut ws);
                if step == 0 {
                    // The first step's tangent is the identity: K = [A B].
                    self.full_rows(&ws, &mut s1);
                    for (o, &ti) in s1.iter_mut().zip(&t) {
                        *o = ti + *o * h;
                    }
                } else {
                    self.update(&ws, &t, StageOut::Euler { next: &mut s1, c: h });
                }
                std::mem::swap(&mut t, &mut s1);
                for (xi, &d) in xv.iter_mut().zip(&kv[0]) {
                    *xi += d * h;
                }
            }
            return self.linearization(xv, &t, ld);
        }
        let mut s2 = vec![0.0; ns * ld];
        let mut sum = vec![0.0; ns * ld];
        let advance = |stage: &mut [f64], x: &[f64], k: &[f64], dt: f64| {
            for ((si, &xi), &ki) in stage.iter_mut().zip(x).zip(k) {
                *si = xi + ki * dt;
            }
        };
        for step in 0..n_steps {
            let [k1, k2, k3, k4] = &mut kv;
            self.stage_jacobian(&xv, u, k1, &mut ws);
            if step == 0 {
                // The first stage of the first step has the identity as its tangent: K = [A B].
                self.full_rows(&ws, &mut sum);
                for ((o, &ki), &ti) in s1.iter_mut().zip(&sum).zip(&t) {
                    *o = ti + ki * half_h;
                }
            } else {
                let out = StageOut::Start {
                    sum: &mut sum,
                    next: &mut s1,
                    c: half_h,
                };
                self.update(&ws, &t, out);
            }
            advance(&mut stage, &xv, k1, half_h);
            self.stage_jacobian(&stage, u, k2, &mut ws);
            let out = StageOut::Middle {
                t: &t,
                sum: &mut sum,
                next: &mut s2,
                c: half_h,
            };
            self.update(&ws, &s1, out);
            advance(&mut stage, &xv, k2, half_h);
            self.stage_jacobian(&stage, u, k3, &mut ws);
            let out = StageOut::Middle {
                t: &t,
                sum: &mut sum,
                next: &mut s1,
                c: h,
            };
            self.update(&ws, &s2, out);
            advance(&mut stage, &xv, k3, h);
            self.stage_jacobian(&stage, u, k4, &mut ws);
            let out = StageOut::Finish {
                t: &mut t,
                sum: &sum,
                c: sixth_h,
            };
            self.update(&ws, &s1, out);
            for ((((xi, &a), &b), &c), &d) in xv
                .iter_mut()
                .zip(k1.iter())
                .zip(k2.iter())
                .zip(k3.iter())
                .zip(k4.iter())
            {
                *xi += (a + (b + c) * 2.0 + d) * sixth_h;
            }
        }
        self.linearization(xv, &t, ld)
    }
}

/// The Jacobian of ẋ = f(x, u) at one point, from the kernel's tangent-linear code, kept to be
/// applied along many tangents ([`crate::SpineModel::derivative_tangent`]): what an FMU's
/// directional derivatives of `der(state)` return.
///
/// [`DerivativeTangent::apply`] forms each entry of `A dx + B du` as the discrete Jacobian's
/// products form an entry of `K = A S + [0 B]`: the velocity rows copied from `dx`, an
/// acceleration row one sum over its body's state columns in order, from `0.0`, then the input
/// term added. So tangents pushed through the integrator's stages in the discrete Jacobian's
/// order (`sum = K1`, `sum += 2 K2`, `sum += 2 K3`, `X += (sum + K4) h/6`; `X + K c` for the
/// stage points) give [`crate::SpineModel::discrete_jacobian`]'s columns bit for bit, up to the
/// sign of zero entries: the input term's sum adds exact zeros the product does not.
pub struct DerivativeTangent {
    state: Vec<f64>,
    inputs: Vec<f64>,
    value: Vec<f64>,
    block_start: Vec<usize>,
    dof: usize,
    ws: Workspace,
}

impl DerivativeTangent {
    /// The state the Jacobian was taken at.
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// The rest lengths it was taken at.
    pub fn inputs(&self) -> &[f64] {
        &self.inputs
    }

    /// ẋ at that point: the kernel's, bit for bit.
    pub fn value(&self) -> &[f64] {
        &self.value
    }

    /// Whether it was taken at exactly (`x`, `u`) (the same bits).
    pub fn is_at(&self, x: &[f64], u: &[f64]) -> bool {
        let same =
            |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits());
        same(&self.state, x) && same(&self.inputs, u)
    }

    /// `out = A dx + B du`, the derivative of ẋ along (dx, du). Panics if a length is not the
    /// model's.
    pub fn apply(&self, dx: &[f64], du: &[f64], out: &mut [f64]) {
        let (ns, nu, r, ld) = (self.state.len(), self.inputs.len(), self.dof, self.ws.ld);
        assert!(
            dx.len() == ns && out.len() == ns && du.len() == nu,
            "DerivativeTangent::apply: dx and out need {ns} entries and du {nu}"
        );
        for (b, &bs) in self.block_start.iter().enumerate() {
            out[bs..bs + r].copy_from_slice(&dx[bs + r..bs + 2 * r]);
            let (c0, c1) = self.ws.cols[b];
            let a = &self.ws.acc[self.ws.acc_off[b]..self.ws.acc_off[b] + r * (c1 - c0)];
            for i in 0..r {
                let mut acc = 0.0;
                for (ak, &sk) in a.chunks_exact(r).zip(&dx[c0..c1]) {
                    acc += ak[i] * sk;
                }
                let at = (b * r + i) * ld + ns;
                let mut input = 0.0;
                for (&bj, &dj) in self.ws.acc_input[at..at + nu].iter().zip(du) {
                    input += bj * dj;
                }
                out[bs + r + i] = acc + input;
            }
        }
    }
}

impl PhysicalKernel {
    /// ẋ's Jacobian at (x, u), kept for [`DerivativeTangent::apply`].
    pub(crate) fn derivative_tangent(&self, x: &[f64], u: &[f64]) -> DerivativeTangent {
        self.check_lengths(x, u);
        let (ns, nu) = (self.n_states, self.cable_ends.len());
        let mut ws = self.workspace(false);
        let mut value = vec![0.0; ns];
        self.stage_jacobian(&x[..ns], &u[..nu], &mut value, &mut ws);
        DerivativeTangent {
            state: x[..ns].to_vec(),
            inputs: u[..nu].to_vec(),
            value,
            block_start: self.block_start.to_vec(),
            dof: self.dof(),
            ws,
        }
    }
}

/// Applies one chunk `k` of a stage tangent at index `at` (`s` is the stage's input tangent).
#[inline(always)]
fn apply<const C: usize>(out: &mut StageOut, s: &[f64], at: usize, k: &[f64; C]) {
    let chunk = at..at + C;
    match out {
        StageOut::Start { sum, next, c } => {
            let (sum, next, t) = (&mut sum[chunk.clone()], &mut next[chunk.clone()], &s[chunk]);
            for q in 0..C {
                sum[q] = k[q];
                next[q] = t[q] + k[q] * *c;
            }
        }
        StageOut::Middle { t, sum, next, c } => {
            let (sum, next, t) = (&mut sum[chunk.clone()], &mut next[chunk.clone()], &t[chunk]);
            for q in 0..C {
                sum[q] += k[q] * 2.0;
                next[q] = t[q] + k[q] * *c;
            }
        }
        StageOut::Finish { t, sum, c } => {
            let (t, sum) = (&mut t[chunk.clone()], &sum[chunk]);
            for q in 0..C {
                t[q] += (sum[q] + k[q]) * *c;
            }
        }
        StageOut::Euler { next, c } => {
            let (next, t) = (&mut next[chunk.clone()], &s[chunk]);
            for q in 0..C {
                next[q] = t[q] + k[q] * *c;
            }
        }
    }
}

fn cross_s<S: Real>(a: &[S; 3], b: &[S; 3]) -> [S; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn const_mat_vec<S: Real>(m: &M3, v: &[S; 3]) -> [S; 3] {
    std::array::from_fn(|i| v[0] * m[i][0] + v[1] * m[i][1] + v[2] * m[i][2])
}

fn consts<S: Real>(v: &V3) -> [S; 3] {
    v.map(S::cst)
}

/// The kernel's spatial Newton–Euler solve as a function of the body's angles, angle rates and
/// loads (force and torque about the origin, world frame): `[p̈, T̈, G̈, P̈]`.
fn spatial_accelerations<S: Real>(ang: [S; 3], rates: [S; 3], f: [S; 3], tau: [S; 3], mt: &MassTerms) -> [S; 6] {
    let (st, ct) = (ang[0].sin(), ang[0].cos());
    let (sg, cg) = (ang[1].sin(), ang[1].cos());
    let (sp, cp) = (ang[2].sin(), ang[2].cos());
    let zero = S::zero();
    let a0 = [cg, -(sg * st), sg * ct];
    let a1 = [zero, ct, st];
    let a2 = [-sg, -(cg * st), cg * ct];
    let rot: [[S; 3]; 3] = [
        std::array::from_fn(|j| cp * a0[j] + sp * a1[j]),
        std::array::from_fn(|j| cp * a1[j] - sp * a0[j]),
        a2,
    ];
    let rot_vec =
        |v: &[S; 3]| -> [S; 3] { std::array::from_fn(|i| rot[i][0] * v[0] + rot[i][1] * v[1] + rot[i][2] * v[2]) };
    let rot_t_vec =
        |v: &[S; 3]| -> [S; 3] { std::array::from_fn(|i| rot[0][i] * v[0] + rot[1][i] * v[1] + rot[2][i] * v[2]) };
    let [td, gd, pd] = rates;
    let w = [sg * pd - td, ct * gd + (st * cg) * pd, st * gd - (ct * cg) * pd];
    let inv_m = mt.inv_total_mass;
    let tau_body = rot_t_vec(&tau);
    let gyro = cross_s(&w, &const_mat_vec(&mt.inertia, &w));
    let (alpha, pdd) = if mt.decoupled {
        let r = [tau_body[0] - gyro[0], tau_body[1] - gyro[1], tau_body[2] - gyro[2]];
        (
            const_mat_vec(&mt.inv_inertia_com, &r),
            [f[0] * inv_m, f[1] * inv_m, f[2] * inv_m - mt.gravity],
        )
    } else {
        let sm = consts::<S>(&mt.first_moment);
        let centripetal = cross_s(&w, &cross_s(&w, &sm));
        let fb = rot_t_vec(&f);
        let linear = [fb[0] - centripetal[0], fb[1] - centripetal[1], fb[2] - centripetal[2]];
        let coupling = cross_s(&sm, &linear);
        let rhs: [S; 3] = std::array::from_fn(|i| tau_body[i] - gyro[i] - coupling[i] * inv_m);
        let alpha = const_mat_vec(&mt.inv_inertia_com, &rhs);
        let axs = cross_s(&alpha, &sm);
        let a_body: [S; 3] = std::array::from_fn(|i| (linear[i] - axs[i]) * inv_m);
        let a = rot_vec(&a_body);
        (alpha, [a[0], a[1], a[2] - mt.gravity])
    };
    let edot = [
        (gd * cg) * pd,
        -(st * td) * gd + (ct * cg) * (td * pd) - (st * sg) * (gd * pd),
        (ct * td) * gd + (st * cg) * (td * pd) + (ct * sg) * (gd * pd),
    ];
    let y = [alpha[0] - edot[0], alpha[1] - edot[1], alpha[2] - edot[2]];
    let p_acc = (st * y[1] - ct * y[2]) / cg;
    let g_acc = ct * y[1] + st * y[2];
    let t_acc = sg * p_acc - y[0];
    [pdd[0], pdd[1], pdd[2], t_acc, g_acc, p_acc]
}

/// The kernel's planar solve as a function of θ, θ̇ and the loads: `[ẍ, z̈, θ̈]`.
fn planar_accelerations<S: Real>(th: S, thd: S, f: [S; 3], tau: [S; 3], mt: &MassTerms) -> [S; 3] {
    let inv_m = mt.inv_total_mass;
    let tau = -tau[1];
    let (fx, fz) = (f[0], f[2]);
    let (th_acc, ax, az) = if mt.decoupled {
        (tau * mt.inv_planar_inertia_com, fx * inv_m, fz * inv_m)
    } else {
        let (sn, cs) = (th.sin(), th.cos());
        let sm = &mt.first_moment;
        let (swx, swz) = (cs * sm[0] - sn * sm[2], sn * sm[0] + cs * sm[2]);
        let th_acc = (tau - (swx * fz - swz * fx) * inv_m) * mt.inv_planar_inertia_com;
        let thd2 = thd * thd;
        (
            th_acc,
            (fx + thd2 * swx + th_acc * swz) * inv_m,
            (fz + thd2 * swz - th_acc * swx) * inv_m,
        )
    };
    [ax, az - mt.gravity, th_acc]
}

#[cfg(test)]
mod tests {
    use crate::{SpineModel, SpineParams};

    #[test]
    fn the_avx_build_of_the_product_loops_gives_the_baseline_builds_bits() {
        for params in [SpineParams::spine2d(), SpineParams::spine3d(3)] {
            let model = SpineModel::new(params).unwrap();
            let kernel = model.kernel().expect("the physical variant has a kernel");
            let mut x = model.rest_state();
            for (i, v) in x.iter_mut().enumerate() {
                *v += 1e-3 * ((i * 7 % 5) as f64 - 2.0);
            }
            let mut lengths = vec![0.0; model.n_cables()];
            model.cable_lengths(&x, &mut lengths);
            let u: Vec<f64> = lengths
                .iter()
                .enumerate()
                .map(|(j, l)| l * (0.97 + 0.01 * (j % 5) as f64))
                .collect();
            let base = kernel.discrete_jacobian_in(&x, &u, 3, false);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx") {
                let wide = kernel.discrete_jacobian_in(&x, &u, 3, true);
                let bits = |m: &nalgebra::DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
                assert_eq!(bits(&base.a), bits(&wide.a));
                assert_eq!(bits(&base.b), bits(&wide.b));
                assert_eq!(base.value, wide.value);
            }
            assert_eq!(base, model.discrete_jacobian(&x, &u, 3));
        }
    }
}
