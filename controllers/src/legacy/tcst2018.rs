//! The 2018 reference-input MPC of the published 2D run, as coded (§6.1 of the
//! original-model spec; `ultra_spine_mpc_2d_alt_affine_new.m`, `linearize_dynamics_2d_affine.m`,
//! `run_yalmip_opt_XZT_one_step.m` at commit a4c4169), on clarabel.
//!
//! Every step t (0-based; the original's i = t + 1), with ξ the measured state, ξ⁺ the shadow
//! state and ū the last input (0 at the start):
//!
//! 1. f_d = four forward-Euler substeps over ε = dt. A(:, j) = [f_d(ξ + εδ_j e_j, ū) −
//!    f_d(ξ − εδ_j e_j, ū)]/(2ε) with δ = ξ⁺ − ξ (the column scaled by δ_j, as coded),
//!    B(:, j) = [f_d(ξ, ū + εe_j) − f_d(ξ, ū − εe_j)]/(2ε), c = f_d(ξ, ū) − Aξ − Bū.
//! 2. These discrete-map matrices are treated as continuous and discretised with a
//!    zero-order hold over ε: expm([[A, c, B], [0, 1, 0], [0, 0, 0]]·ε) gives A_k (top-left
//!    block), c_k (column 7) and b_k = the *first row* of the input block, so the prediction is
//!    ξ_{k+1} = A_k ξ_k + (b_k·u_k)·1₆ + c_k.
//! 3. min Σ_{k=1}^{N} ‖ξ_k − r_{t+k}‖²_{Q or P} + Σ_{k=0}^{N−1} ‖u_k − ur_{t+k}‖²_R over a
//!    symmetric U = [u_0 … u_3] (YALMIP's `sdpvar(4, 4)` is symmetric, so U(i, k) = U(k, i):
//!    10 free entries), with z(ξ_k) ≥ z_min (hard) and u ≥ u_min (u ≤ u_max only when
//!    enforced; the original defined 0.3 but did not apply it). ur is the original inverse
//!    statics ([`tcst2018_reference_inputs`]), not the task's physical one.
//! 4. Apply u_0; the shadow advances one plant step with it: ξ⁺ ← f(ξ⁺, u_0).
//!
//! Not reproduced: the disturbance the original also injected into the linearisation and the
//! shadow state (§2.4); this policy's linearisation and shadow are noise-free.

use nalgebra::{DMatrix, DVector};
use ultraspine_core::{ModelKind, SpineModel, SpineParams, Task, math};

use crate::error::ControlError;
use crate::policy::{Action, Diagnostics, Observation, SolveStatus, elapsed};
use crate::qp::{Assembly, QpSolver};
use crate::reference_mpc::ReferenceMpcConfig;

/// The original's 2D geometry and statics constants (§2.1, §4.1): half width, half height,
/// node mass, vertebra mass, gravity, stiffness, minimum tension.
const HALF_WIDTH: f64 = 0.129_903_810_567_665_8; // sqrt(0.15² − 0.075²)
const HALF_HEIGHT: f64 = 0.075;
const NODE_MASS: f64 = 0.034;
const VERTEBRA_MASS: f64 = 0.136;
const GRAVITY: f64 = 9.8;
const STIFFNESS: f64 = 2000.0;
const MIN_TENSION: f64 = 5.0;

/// The original's inverse statics of the published run (`getTensions_pseudoinv.m` at
/// a4c4169, §4.2 of the original-model spec: the relaxed pseudo-inverse form, gravity sign
/// and missing top moment included) at every 2D reference state `(x, z, θ, …)`: the rest
/// lengths u = L − T/k, T = L·q, q = the least-norm force densities in A⁺p + null(A) with
/// every tension ≥ 5 N.
pub fn tcst2018_reference_inputs(states: &[Vec<f64>]) -> Vec<Vec<f64>> {
    states.iter().map(|s| pinv_statics(s[0], s[1], s[2])).collect()
}

fn pinv_statics(x: f64, z: f64, theta: f64) -> Vec<f64> {
    let body = [
        (0.0, 0.0),
        (-HALF_WIDTH, -HALF_HEIGHT),
        (HALF_WIDTH, -HALF_HEIGHT),
        (0.0, HALF_HEIGHT),
    ];
    let (s, c) = math::sin_cos(theta);
    // Nodes n1..n4 (fixed vertebra) and n5..n8 (moving), 1-based as in the original.
    let mut nx = [0.0; 9];
    let mut nz = [0.0; 9];
    for (j, &(bx, bz)) in body.iter().enumerate() {
        nx[j + 1] = bx;
        nz[j + 1] = bz;
        nx[j + 5] = c * bx - s * bz + x;
        nz[j + 5] = s * bx + c * bz + z;
    }
    // Cables (lower node, upper node): n2→n6, n3→n7, n4→n6, n4→n7.
    let cables = [(2, 6), (3, 7), (4, 6), (4, 7)];
    let mom = |a: usize, b: usize, cc: usize| (nx[b] - nx[a]) * (nz[cc] - nz[b]) - (nz[b] - nz[a]) * (nx[cc] - nx[b]);
    let mut a = DMatrix::<f64>::zeros(6, 4);
    let mut len = [0.0; 4];
    for (k, &(lo, up)) in cables.iter().enumerate() {
        let dx = nx[lo] - nx[up];
        let dz = nz[lo] - nz[up];
        len[k] = math::hypot(dx, dz);
        a[(0, k)] = -dx;
        a[(1, k)] = dx;
        a[(2, k)] = -dz;
        a[(3, k)] = dz;
    }
    let row5 = [mom(1, 2, 6), mom(1, 3, 7), mom(1, 4, 6), mom(1, 4, 7)];
    let row6 = [mom(5, 6, 2), mom(5, 7, 3), mom(5, 6, 4), mom(5, 7, 4)];
    for k in 0..4 {
        a[(4, k)] = row5[k];
        a[(5, k)] = row6[k];
    }
    let mg = VERTEBRA_MASS * GRAVITY;
    let r3 = (mg * (nx[1] - nx[2]) + mg * (nx[5] - nx[2])) / (nx[3] - nx[2]);
    let r2 = 2.0 * mg - r3;
    let g4 = 4.0 * NODE_MASS * GRAVITY;
    let p = DVector::from_column_slice(&[0.0, 0.0, -g4 + r2 + r3, -g4, -nx[2] * r2 + nx[3] * r3, 0.0]);
    // MATLAB's pinv: singular values below max(m, n)·eps(σ_max) count as zero.
    let svd = a.clone().svd(true, true);
    let v_t = svd.v_t.as_ref().expect("computed");
    let u = svd.u.as_ref().expect("computed");
    let smax = svd.singular_values.max();
    let tol = 6.0 * smax * f64::EPSILON;
    let mut pinv = DMatrix::<f64>::zeros(4, 6);
    let mut null: Vec<DVector<f64>> = Vec::new();
    for (i, &sv) in svd.singular_values.iter().enumerate() {
        let vi = v_t.row(i).transpose();
        if sv > tol {
            pinv += &vi * u.column(i).transpose() / sv;
        } else {
            null.push(vi);
        }
    }
    let q0 = &pinv * &p;
    let qmin: Vec<f64> = (0..4).map(|k| MIN_TENSION / len[k]).collect();
    let w = least_norm_above(&null, &q0, &qmin);
    let mut q = q0;
    for (n, wi) in null.iter().zip(&w) {
        q += n * *wi;
    }
    (0..4).map(|k| len[k] - len[k] * q[k] / STIFFNESS).collect()
}

/// min ‖w‖² s.t. q0 + Σ_i w_i n_i ≥ qmin (the n_i orthonormal and orthogonal to q0, so this
/// is min ‖q‖²), by enumerating the active sets: the optimum is the least-norm point of the
/// face it lies on, and with ≤ 4 constraints every face is tried. Exact (no tolerance), which
/// the reproduction needs (the original's quadprog reaches 1e-12).
fn least_norm_above(null: &[DVector<f64>], q0: &DVector<f64>, qmin: &[f64]) -> Vec<f64> {
    let d = null.len();
    if d == 0 {
        return Vec::new();
    }
    let m = qmin.len();
    let n = DMatrix::from_fn(m, d, |r, c| null[c][r]);
    let b: Vec<f64> = (0..m).map(|r| qmin[r] - q0[r]).collect();
    let feasible = |w: &DVector<f64>| (0..m).all(|r| (n.row(r) * w)[0] >= b[r] - 1e-12 * (1.0 + b[r].abs()));
    let mut best: Option<DVector<f64>> = None;
    for mask in 0u32..(1 << m) {
        let rows: Vec<usize> = (0..m).filter(|r| mask & (1 << r) != 0).collect();
        if rows.len() > d {
            continue;
        }
        let w = if rows.is_empty() {
            DVector::zeros(d)
        } else {
            let ns = DMatrix::from_fn(rows.len(), d, |i, c| n[(rows[i], c)]);
            let bs = DVector::from_iterator(rows.len(), rows.iter().map(|&r| b[r]));
            let gram = &ns * ns.transpose();
            let Some(y) = gram.lu().solve(&bs) else { continue };
            ns.transpose() * y
        };
        if feasible(&w) && best.as_ref().is_none_or(|bw| w.norm_squared() < bw.norm_squared()) {
            best = Some(w);
        }
    }
    best.map_or_else(|| vec![0.0; d], |w| w.iter().copied().collect())
}

/// The as-coded prediction model of one step: ξ⁺ = A ξ + (b·u)·1 + c.
#[derive(Clone, Debug, PartialEq)]
pub struct Tcst2018Model {
    /// A_k, 6 × 6.
    pub a: DMatrix<f64>,
    /// b_k, the first row of the discretised input matrix, 4 entries.
    pub b: Vec<f64>,
    /// c_k, 6 entries.
    pub c: Vec<f64>,
}

/// The legacy reference MPC's state (see the module docs).
pub(crate) struct Tcst2018Mpc {
    cfg: ReferenceMpcConfig,
    plant: SpineModel,
    /// The linearisation's map: the plant's model at a quarter of its step.
    quarter: SpineModel,
    substeps: usize,
    eps: f64,
    shadow: Vec<f64>,
    u_bar: Vec<f64>,
    reference_inputs: Vec<Vec<f64>>,
    asm: Assembly,
    qp: QpSolver,
    last: Vec<f64>,
}

const NU: usize = 4;
const NS: usize = 6;
/// Free entries of the symmetric 4 × 4 input matrix.
const NV: usize = NU * (NU + 1) / 2;

/// Index of the free variable behind U(i, k) = U(k, i).
fn sym(i: usize, k: usize) -> usize {
    let (a, b) = if i <= k { (i, k) } else { (k, i) };
    a * NU - a * (a + 1) / 2 + b
}

impl Tcst2018Mpc {
    pub fn new(task: &Task, cfg: ReferenceMpcConfig) -> Result<Self, ControlError> {
        if task.params().model != ModelKind::Spine2d || task.params().n_cables() != NU {
            return Err(ControlError::TaskMismatch(
                "formulation tcst2018 is the original 2D controller: it needs a 2D task".into(),
            ));
        }
        if cfg.horizon != NU {
            return Err(ControlError::InvalidConfig {
                field: "reference-mpc.horizon".into(),
                message: format!(
                    "formulation tcst2018 needs N = 4 (its symmetric input matrix is 4 x 4), got {}",
                    cfg.horizon
                ),
            });
        }
        let plant = SpineModel::new(task.params().clone())?;
        let substeps = task.params().control_substeps as usize;
        let eps = task.control_period();
        let quarter = SpineModel::new(SpineParams {
            internal_step: eps / 4.0,
            control_substeps: 4,
            ..task.params().clone()
        })?;
        let reference_inputs = tcst2018_reference_inputs(&task.reference().states);
        let shadow = task.reference().state(1).to_vec();
        let u_bar = vec![0.0; NU];
        let m = linearize(&quarter, eps, &shadow, &u_bar, task.initial_state());
        let mut asm = Assembly::default();
        assemble(&cfg, &reference_inputs, &mut asm, &m, task.initial_state(), task, 0);
        let qp = QpSolver::new(&asm, &cfg.solver)?;
        Ok(Self {
            reference_inputs,
            cfg,
            plant,
            quarter,
            substeps,
            eps,
            shadow,
            u_bar,
            asm,
            qp,
            last: vec![0.0; NU],
        })
    }

    /// Start an episode: shadow = the reference's second sample, ū = 0.
    pub fn restart(&mut self, task: &Task) {
        self.shadow = task.reference().state(1).to_vec();
        self.u_bar = vec![0.0; NU];
        self.last = vec![0.0; NU];
    }

    /// The as-coded linearisation at the measured state `xi` (steps 1-2 of the module docs).
    pub fn model(&self, xi: &[f64]) -> Tcst2018Model {
        linearize(&self.quarter, self.eps, &self.shadow, &self.u_bar, xi)
    }

    /// One control step (checked observation).
    pub fn act(&mut self, obs: &Observation<'_>, t0: std::time::Instant) -> Result<Action, ControlError> {
        if obs.step == 0 {
            self.restart(obs.task);
        }
        let m = self.model(obs.state);
        let finite = m.a.iter().chain(&m.b).chain(&m.c).all(|v| v.is_finite());
        let (info, solved) = if finite {
            assemble(
                &self.cfg,
                &self.reference_inputs,
                &mut self.asm,
                &m,
                obs.state,
                obs.task,
                obs.step,
            );
            self.qp.update(&self.asm)?;
            let info = self.qp.solve();
            let ok = info.status.is_usable() && self.qp.x().iter().all(|v| v.is_finite());
            (Some(info), ok)
        } else {
            (None, false)
        };
        let u: Vec<f64> = if solved {
            let v = self.qp.x();
            (0..NU).map(|j| v[sym(j, 0)]).collect()
        } else {
            // Hold the last input (the original had no fallback: Gurobi always solved).
            self.last.clone()
        };
        let mut shadow = self.shadow.clone();
        self.plant.integrate(&mut shadow, &u, self.substeps);
        self.shadow = shadow;
        self.u_bar.clone_from(&u);
        self.last.clone_from(&u);
        Ok(Action {
            rest_lengths: u,
            diagnostics: Diagnostics {
                status: info.map_or(SolveStatus::NumericalTrouble, |i| i.status),
                iterations: info.map_or(0, |i| i.iterations),
                solve_time_s: info.map_or(0.0, |i| i.solve_time_s),
                setup_time_s: info.map_or(0.0, |i| i.setup_time_s),
                act_time_s: elapsed(t0),
                fallback: !solved,
                max_slack: 0.0,
                polished: false,
            },
        })
    }
}

/// Four forward-Euler substeps over ε (`quarter` steps at ε/4).
fn f_d(quarter: &SpineModel, x: &[f64], u: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    quarter.integrate(&mut y, u, 4);
    y
}

/// The as-coded linearisation at `xi` with the shadow state and the last input.
fn linearize(quarter: &SpineModel, e: f64, shadow: &[f64], u_bar: &[f64], xi: &[f64]) -> Tcst2018Model {
    let mut a = DMatrix::<f64>::zeros(NS, NS);
    for j in 0..NS {
        let d = shadow[j] - xi[j];
        let (mut xp, mut xm) = (xi.to_vec(), xi.to_vec());
        xp[j] += e * d;
        xm[j] -= e * d;
        let (fp, fm) = (f_d(quarter, &xp, u_bar), f_d(quarter, &xm, u_bar));
        for i in 0..NS {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * e);
        }
    }
    let mut b = DMatrix::<f64>::zeros(NS, NU);
    for j in 0..NU {
        let (mut up, mut um) = (u_bar.to_vec(), u_bar.to_vec());
        up[j] += e;
        um[j] -= e;
        let (fp, fm) = (f_d(quarter, xi, &up), f_d(quarter, xi, &um));
        for i in 0..NS {
            b[(i, j)] = (fp[i] - fm[i]) / (2.0 * e);
        }
    }
    let f0 = f_d(quarter, xi, u_bar);
    let c: Vec<f64> = (0..NS)
        .map(|i| {
            let ax: f64 = (0..NS).map(|j| a[(i, j)] * xi[j]).sum();
            let bu: f64 = (0..NU).map(|j| b[(i, j)] * u_bar[j]).sum();
            f0[i] - ax - bu
        })
        .collect();
    // MATLAB's c2d (zero-order hold) of the augmented "continuous" system over ε.
    let n = NS + 1 + NU;
    let mut big = DMatrix::<f64>::zeros(n, n);
    big.view_mut((0, 0), (NS, NS)).copy_from(&a);
    for i in 0..NS {
        big[(i, NS)] = c[i];
    }
    big[(NS, NS)] = 1.0;
    big.view_mut((0, NS + 1), (NS, NU)).copy_from(&b);
    let ex = (big * e).exp();
    Tcst2018Model {
        a: ex.view((0, 0), (NS, NS)).into_owned(),
        b: (0..NU).map(|j| ex[(0, NS + 1 + j)]).collect(),
        c: (0..NS).map(|i| ex[(i, NS)]).collect(),
    }
}

/// The condensed QP in the 10 free entries of U: x_k = s_k + M_k u (u = [u_0 … u_3]).
fn assemble(
    cfg: &ReferenceMpcConfig,
    reference_inputs: &[Vec<f64>],
    asm: &mut Assembly,
    m: &Tcst2018Model,
    xi: &[f64],
    task: &Task,
    t: usize,
) {
    let n = NU;
    let nu_all = n * NU;
    asm.reset(NV, 0);
    let s = cfg.cost_scale;
    // Input-to-state map of one stage: the scalar b·u added to every state.
    let g0 = DMatrix::from_fn(NS, NU, |_, j| m.b[j]);
    let mut g = vec![g0];
    for i in 1..n {
        let next = &m.a * &g[i - 1];
        g.push(next);
    }
    let c = DVector::from_column_slice(&m.c);
    let mut sk = DVector::from_column_slice(xi);
    let mut mk = DMatrix::<f64>::zeros(NS, nu_all);
    let mut h = DMatrix::<f64>::zeros(nu_all, nu_all);
    let mut lin = DVector::<f64>::zeros(nu_all);
    let mut stages = Vec::with_capacity(n);
    for k in 1..=n {
        sk = &m.a * &sk + &c;
        for j in 0..k {
            mk.view_mut((0, j * NU), (NS, NU)).copy_from(&g[k - 1 - j]);
        }
        let w = s * if k < n { cfg.q } else { cfg.p };
        let r = task.reference().state(t + k);
        let wi = |i: usize| w * cfg.state_weights.as_ref().map_or(1.0, |v| v[i]);
        let mut wm = mk.clone();
        for i in 0..NS {
            wm.row_mut(i).scale_mut(wi(i));
        }
        h.gemm_tr(2.0, &mk, &wm, 1.0);
        let e = DVector::from_iterator(NS, (0..NS).map(|i| sk[i] - r[i]));
        lin.gemv_tr(2.0, &wm, &e, 1.0);
        stages.push((sk.clone(), mk.clone()));
    }
    for k in 0..n {
        let ur = &reference_inputs[(t + k).min(reference_inputs.len() - 1)];
        for j in 0..NU {
            let v = k * NU + j;
            h[(v, v)] += 2.0 * s * cfg.r;
            lin[v] -= 2.0 * s * cfg.r * ur[j];
        }
    }
    // u = S v: u_k(j) = U(j, k) = v[sym(j, k)].
    let col = |v: usize| v / NU;
    let row = |v: usize| v % NU;
    let mut hv = DMatrix::<f64>::zeros(NV, NV);
    let mut lv = DVector::<f64>::zeros(NV);
    for a in 0..nu_all {
        let ia = sym(row(a), col(a));
        lv[ia] += lin[a];
        for b in 0..nu_all {
            hv[(ia, sym(row(b), col(b)))] += h[(a, b)];
        }
    }
    for cc in 0..NV {
        for r in 0..=cc {
            asm.p_entry(r, cc, hv[(r, cc)]);
        }
        asm.q[cc] = lv[cc];
    }
    for v in 0..NV {
        asm.ineq(&[(v, -1.0)], -cfg.u_min);
        if cfg.enforce_u_max {
            asm.ineq(&[(v, 1.0)], cfg.u_max);
        }
    }
    // z(s_k + M_k S v) ≥ z_min, every stage after the current state.
    let z = 1;
    for (sk, mk) in &stages {
        let mut coef = vec![0.0; NV];
        for a in 0..nu_all {
            coef[sym(row(a), col(a))] -= mk[(z, a)];
        }
        let entries: Vec<(usize, f64)> = coef.into_iter().enumerate().collect();
        asm.ineq(&entries, -cfg.min_height + sk[z]);
    }
}
