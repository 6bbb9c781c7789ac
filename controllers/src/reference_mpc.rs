//! Controller 2 of the seed (§II.C): MPC tracking the state reference *and* the
//! inverse-statics reference input.
//!
//! At step t, with A, B, c the exact linearisation of one control period at (x_t, u_{t−1}):
//!
//! ```text
//! min  Σ_{k=1}^{N−1} ‖x_k − r_{t+k}‖²_Q + ‖x_N − r_{t+N}‖²_P + Σ_{k=0}^{N−1} ‖u_k − ū_{t+k}‖²_R + ρ Σ_k σ_k
//! s.t. x_{k+1} = A x_k + B u_k + c,  x_0 = x_t
//!      u_min ≤ u_k ≤ u_max
//!      z_i(x_k) − z_{i−1}(x_k) ≥ h/2 − σ_k,  σ_k ≥ 0      (k = 1..N, every vertebra; z_0 = 0)
//! ```
//!
//! r is the state reference, ū the inverse-statics rest lengths (`task.reference_input`).
//! The collision bound is soft with one ℓ∞ slack σ_k per stage at the linear price ρ
//! ([`ReferenceMpcConfig::slack_penalty`], per metre of violation): an exact penalty, so
//! the solution is the hard-constrained one whenever that exists (ρ is orders of magnitude
//! above the constraint's multipliers, which are of the order of the tracking gradient
//! 2·Q·e ≈ 1e-2 per metre), and a least-violation solution otherwise. The cost carries no
//! term on x_0 (it is fixed). The whole objective is multiplied by
//! [`ReferenceMpcConfig::cost_scale`], which leaves the optimum unchanged and brings errors of
//! millimetres to O(1) for the solver's tolerances.
//!
//! By default the QP is condensed ([`ReferenceMpcConfig::condensed`]): the states are
//! eliminated through the dynamics (x_k = s_k + M_k u), so only the inputs and slacks remain;
//! the optimum is the sparse form's (tested).
//!
//! On `bend2d-paper` the issue's target (converge, final error ≤ 0.01 cm) is out of reach on
//! the physical model, for any controller: the reference turns the vertebra on its 0.1 m arc
//! at 4.9 m/s, which needs ≈ 237 m/s² of centripetal acceleration, but the vertical cables
//! change length at ±6.3 m/s, so with c = 50 N s/m a shortening cable is slack for every rest
//! length ≥ 5 mm and a lengthening one pulls nothing or at least c L̇ ≈ 320 N; no rest lengths
//! in the box come within 150 m/s² of the reference acceleration (test
//! `bend2d_paper_reference_is_not_physically_trackable`). This MPC, with the seed's Q = I
//! (velocities included) and a 40 µs horizon, chases the centripetal term with the one saddle
//! cable that can pull (held at u_min), which also brakes the vertebra's x motion.

use std::time::Instant;

use ultraspine_core::{HALF_HEIGHT, Task};

use crate::error::ControlError;
use crate::legacy::tcst2018::Tcst2018Mpc;
use crate::mpc::{AffineModel, MpcCore};
use crate::policy::{Action, Diagnostics, Observation, Policy, elapsed};
use crate::qp::{Assembly, QpProblem, QpSolver, SolverOptions};

/// Which optimisation problem the reference MPC solves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReferenceFormulation {
    /// The QP of the module docs on the exact linearisation (the product's). Default.
    #[default]
    Exact,
    /// The original 2018 code as it ran (§6.1 of the original-model spec): the as-coded
    /// linearisation (scaled columns, the zero-order hold over ε, B's first row added to every
    /// state), the shadow state, the symmetric 4×4 input matrix, hard z ≥ `min_height`, the
    /// original inverse statics as reference input (`crate::legacy`). 2D, N = 4 only.
    Tcst2018,
}

/// Settings of [`ReferenceMpc`]; the defaults are the seed's. Loads from and saves to TOML /
/// JSON ([`crate::ControllerConfig`]); presets `paper` (these defaults) and `tcst2018`
/// ([`crate::tcst2018`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReferenceMpcConfig {
    /// The problem solved. Default [`ReferenceFormulation::Exact`].
    pub formulation: ReferenceFormulation,
    /// Horizon N (control steps). Default 4.
    pub horizon: usize,
    /// Stage state weight, Q = q·I (velocities included). Default 1.
    pub q: f64,
    /// Terminal state weight, P = p·I. Default 1.
    pub p: f64,
    /// Input weight, R = r·I. Default 2.
    pub r: f64,
    /// Optional per-state scaling of Q and P (Q = q·diag(w), P = p·diag(w)), one entry per
    /// state. Default `None` (the identity, the seed's choice).
    #[serde(with = "crate::config::optional")]
    pub state_weights: Option<Vec<f64>>,
    /// Smallest rest length, m. Default 5e-3: the seed's 0 is not allowed by the physical
    /// model (rest lengths must stay > 0).
    pub u_min: f64,
    /// Largest rest length, m. Default 0.3.
    pub u_max: f64,
    /// Apply `u_max`. Default true; the 2018 code defined 0.3 but never applied it.
    pub enforce_u_max: bool,
    /// Smallest height of a vertebra's centre above the one below, m. Default h/2 = 0.075.
    pub min_height: f64,
    /// Price of the collision slack per metre of violation (before `cost_scale`). Default 10,
    /// still about 1e3 times the constraint's multipliers, so the penalty stays exact; the
    /// earlier 1e3 put a 1e7 linear cost on the slacks, which made clarabel's starting point
    /// far off and cost two to three interior-point iterations (9.4 → 7.0 on `bend2d`, same
    /// closed loop to 5e-10 m; on `bend3d-paper` to 5e-6 m).
    pub slack_penalty: f64,
    /// Factor on the whole objective. Default 1e4 (errors in cm are O(1)).
    pub cost_scale: f64,
    /// Condense the QP: eliminate the states through the dynamics, leaving the inputs and the
    /// slacks as variables (dense Hessian, dense collision rows). Same optimum as the sparse
    /// form; for N = 4 it is the smaller problem (2D: 20 variables and 40 rows instead of 44
    /// and 64) and faster, see the bench. Default true.
    pub condensed: bool,
    /// Solver options. Default: [`SolverOptions::default`] with a 1 s time limit and
    /// clarabel's iterative refinement off: it cost a third of the 2D step (a residual
    /// product and extra triangular solves per KKT solve) and changed the closed loop by
    /// < 2e-8 m on `bend2d`, `bend2d-paper`, `bend3d` and `bend3d-paper`. (Tolerance 1e-6
    /// saves one more iteration but moves `bend3d-paper` by 2e-3 m, so the default stays 1e-8.)
    pub solver: SolverOptions,
}

impl Default for ReferenceMpcConfig {
    fn default() -> Self {
        Self {
            formulation: ReferenceFormulation::Exact,
            horizon: 4,
            q: 1.0,
            p: 1.0,
            r: 2.0,
            state_weights: None,
            u_min: 5e-3,
            u_max: 0.3,
            enforce_u_max: true,
            min_height: HALF_HEIGHT,
            slack_penalty: 10.0,
            cost_scale: 1e4,
            condensed: true,
            solver: SolverOptions {
                time_limit_s: 1.0,
                iterative_refinement: false,
                ..SolverOptions::default()
            },
        }
    }
}

impl ReferenceMpcConfig {
    /// Check every value; the error names the key (`reference-mpc.horizon`) and the value.
    pub fn validate(&self) -> Result<(), ControlError> {
        let bad = |field: &str, message: String| ControlError::InvalidConfig {
            field: format!("reference-mpc.{field}"),
            message,
        };
        if self.horizon == 0 {
            return Err(bad("horizon", "must be >= 1, got 0".into()));
        }
        if !(self.u_min.is_finite() && self.u_max.is_finite() && self.u_min < self.u_max) {
            return Err(bad(
                "u_min",
                format!(
                    "need finite u_min < u_max, got u_min = {}, u_max = {}",
                    self.u_min, self.u_max
                ),
            ));
        }
        self.validate_weights().map_err(|e| match e {
            ControlError::InvalidConfig { field, message } => bad(&field, message),
            other => other,
        })?;
        self.solver.validate("reference-mpc")
    }

    fn validate_weights(&self) -> Result<(), ControlError> {
        for (field, v) in [
            ("q", self.q),
            ("p", self.p),
            ("slack_penalty", self.slack_penalty),
            ("min_height", self.min_height),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControlError::InvalidConfig {
                    field: field.into(),
                    message: format!("must be finite and >= 0, got {v}"),
                });
            }
        }
        for (field, v) in [("r", self.r), ("cost_scale", self.cost_scale)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControlError::InvalidConfig {
                    field: field.into(),
                    message: format!("must be finite and > 0, got {v}"),
                });
            }
        }
        if let Some(w) = &self.state_weights
            && w.iter().any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(ControlError::InvalidConfig {
                field: "state_weights".into(),
                message: format!("every weight must be finite and >= 0, got {w:?}"),
            });
        }
        Ok(())
    }
}

/// The reference-input MPC policy (`reference-mpc`).
pub struct ReferenceMpc {
    config: ReferenceMpcConfig,
    core: MpcCore,
    asm: Assembly,
    qp: QpSolver,
    /// The last solution in the sparse layout (for the condensed QP: rebuilt through the
    /// affine model).
    full: Vec<f64>,
    /// The original 2018 controller (formulation `tcst2018`), which then acts instead.
    legacy: Option<Box<Tcst2018Mpc>>,
}

impl ReferenceMpc {
    /// Build the QP once for tasks shaped like `task` (its data is replaced every step).
    pub fn new(task: &Task, config: ReferenceMpcConfig) -> Result<Self, ControlError> {
        config.validate()?;
        // No upper bound: a kilometre of rest length is none for any spine.
        let u_max = if config.enforce_u_max { config.u_max } else { 1e3 };
        let core =
            MpcCore::new(task, config.horizon, config.u_min, u_max, None).map_err(|e| e.prefixed("reference-mpc"))?;
        if let Some(w) = &config.state_weights
            && w.len() != core.layout.ns
        {
            return Err(ControlError::Dimension {
                what: "state_weights",
                expected: core.layout.ns,
                got: w.len(),
            });
        }
        let mut asm = Assembly::default();
        let m = core.linearize(task.initial_state());
        assemble(&config, &core, &mut asm, &m, task.initial_state(), task, 0);
        let qp = QpSolver::new(&asm, &config.solver)?;
        let full = vec![0.0; core.layout.n_core() + core.layout.n];
        let legacy = match config.formulation {
            ReferenceFormulation::Exact => None,
            ReferenceFormulation::Tcst2018 => Some(Box::new(Tcst2018Mpc::new(task, config.clone())?)),
        };
        Ok(Self {
            config,
            core,
            asm,
            qp,
            full,
            legacy,
        })
    }

    /// The raw primal solution of the last solve, in the QP's own layout (condensed:
    /// `[u_0, …, u_{N−1}, σ_1, …, σ_N]`; sparse: as [`ReferenceMpc::last_solution`]).
    pub fn last_qp_solution(&self) -> &[f64] {
        self.qp.x()
    }

    /// Rebuild the sparse-layout solution from the QP's (identity for the sparse form).
    fn expand(&mut self, m: &AffineModel, x0: &[f64]) {
        let l = self.core.layout;
        let x = self.qp.x();
        if !self.config.condensed {
            self.full.copy_from_slice(x);
            return;
        }
        let mut prev = x0.to_vec();
        for k in 0..l.n {
            for j in 0..l.nu {
                self.full[l.u(k, j)] = x[k * l.nu + j];
            }
            for i in 0..l.ns {
                let mut v = m.c[i];
                for j in 0..l.ns {
                    v += m.a[(i, j)] * prev[j];
                }
                for j in 0..l.nu {
                    v += m.b[(i, j)] * x[k * l.nu + j];
                }
                self.full[l.x(k + 1, i)] = v;
            }
            for i in 0..l.ns {
                prev[i] = self.full[l.x(k + 1, i)];
            }
        }
        for k in 0..l.n {
            self.full[l.n_core() + k] = x[l.n * l.nu + k];
        }
    }

    /// The configuration.
    pub fn config(&self) -> &ReferenceMpcConfig {
        &self.config
    }

    /// The QP as last updated (for a fresh solve or inspection).
    pub fn problem(&self) -> QpProblem {
        self.qp.problem()
    }

    /// (variables, constraint rows) of the QP.
    pub fn size(&self) -> (usize, usize) {
        (self.qp.n_vars(), self.qp.n_rows())
    }

    /// Sizes of the QP and of the KKT system clarabel factorises.
    pub fn qp_stats(&self) -> crate::QpStats {
        self.qp.stats()
    }

    /// The primal solution of the last solve (layout: `[u_0, x_1, …, u_{N−1}, x_N, extras]`).
    pub fn last_solution(&self) -> &[f64] {
        &self.full
    }

    /// The last solve's plan: inputs u_0..u_{N−1} and predicted states x_1..x_N.
    pub fn last_plan(&self) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        self.core.split_plan(&self.full)
    }
}

/// Slack variables follow the horizon variables: σ_k at `n_core + k − 1`.
fn assemble(
    cfg: &ReferenceMpcConfig,
    core: &MpcCore,
    asm: &mut Assembly,
    m: &AffineModel,
    x0: &[f64],
    task: &Task,
    t: usize,
) {
    if cfg.condensed {
        return assemble_condensed(cfg, core, asm, m, x0, task, t);
    }
    let l = core.layout;
    let sigma = |k: usize| l.n_core() + k - 1;
    asm.reset(l.n_core() + l.n, l.n_dynamics_rows());
    let s = cfg.cost_scale;
    // Cost: ‖x − r‖²_W = xᵀWx − 2 rᵀW x + const, i.e. P += 2W, q −= 2 W r in ½xᵀPx + qᵀx.
    for k in 1..=l.n {
        let w = s * if k < l.n { cfg.q } else { cfg.p };
        let r = task.reference().state(t + k);
        for i in 0..l.ns {
            let w = w * cfg.state_weights.as_ref().map_or(1.0, |v| v[i]);
            asm.p_entry(l.x(k, i), l.x(k, i), 2.0 * w);
            asm.q[l.x(k, i)] = -2.0 * w * r[i];
        }
        asm.q[sigma(k)] = s * cfg.slack_penalty;
    }
    for k in 0..l.n {
        let ur = task.reference_input(t + k);
        for j in 0..l.nu {
            asm.p_entry(l.u(k, j), l.u(k, j), 2.0 * s * cfg.r);
            asm.q[l.u(k, j)] = -2.0 * s * cfg.r * ur[j];
        }
    }
    core.push_dynamics(asm, m, x0);
    core.push_input_box(asm, None);
    let ix = core.index;
    for k in 1..=l.n {
        for b in 0..ix.vertebrae() {
            // −z_b + z_{b−1} − σ_k ≤ −h_min
            let zb = l.x(k, ix.height(b));
            if b == 0 {
                asm.ineq(&[(zb, -1.0), (sigma(k), -1.0)], -cfg.min_height);
            } else {
                let zl = l.x(k, ix.height(b - 1));
                asm.ineq(&[(zb, -1.0), (zl, 1.0), (sigma(k), -1.0)], -cfg.min_height);
            }
        }
        asm.ineq(&[(sigma(k), -1.0)], 0.0);
    }
}

/// The condensed QP: x_k = s_k + M_k u with s_k = A s_{k−1} + c (s_0 = x_t) and the block
/// M_k[:, j] = A^{k−1−j} B (j < k); variables u_0..u_{N−1} at `k·nu + j`, then σ_1..σ_N.
/// Every Hessian entry of the input block and every input coefficient of the collision rows
/// is written (zeros included), so the pattern is fixed.
fn assemble_condensed(
    cfg: &ReferenceMpcConfig,
    core: &MpcCore,
    asm: &mut Assembly,
    m: &AffineModel,
    x0: &[f64],
    task: &Task,
    t: usize,
) {
    use nalgebra::{DMatrix, DVector};
    let l = core.layout;
    let (ns, nu, n) = (l.ns, l.nu, l.n);
    let nv = n * nu;
    let sigma = |k: usize| nv + k - 1;
    asm.reset(nv + n, 0);
    let s = cfg.cost_scale;
    // G_i = A^i B.
    let mut g = Vec::with_capacity(n);
    g.push(m.b.clone());
    for i in 1..n {
        let next = &m.a * &g[i - 1];
        g.push(next);
    }
    let c = DVector::from_column_slice(&m.c);
    let mut sk = DVector::from_column_slice(x0);
    let mut h = DMatrix::<f64>::zeros(nv, nv);
    let mut lin = DVector::<f64>::zeros(nv);
    let mut mk = DMatrix::<f64>::zeros(ns, nv);
    // Offsets s_k and input maps M_k of every stage, kept for the collision rows.
    let mut stages = Vec::with_capacity(n);
    for k in 1..=n {
        sk = &m.a * &sk + &c;
        for j in 0..k {
            mk.view_mut((0, j * nu), (ns, nu)).copy_from(&g[k - 1 - j]);
        }
        let w0 = s * if k < n { cfg.q } else { cfg.p };
        let r = task.reference().state(t + k);
        let wdiag = DVector::from_iterator(
            ns,
            (0..ns).map(|i| w0 * cfg.state_weights.as_ref().map_or(1.0, |v| v[i])),
        );
        // ‖s_k + M_k u − r‖²_W: H += 2 M_kᵀ W M_k, lin += 2 M_kᵀ W (s_k − r).
        let mut wm = mk.clone();
        for i in 0..ns {
            wm.row_mut(i).scale_mut(wdiag[i]);
        }
        h.gemm_tr(2.0, &mk, &wm, 1.0);
        let e = DVector::from_iterator(ns, (0..ns).map(|i| sk[i] - r[i]));
        lin.gemv_tr(2.0, &wm, &e, 1.0);
        stages.push((sk.clone(), mk.clone()));
        asm.q[sigma(k)] = s * cfg.slack_penalty;
    }
    for k in 0..n {
        let ur = task.reference_input(t + k);
        for j in 0..nu {
            let v = k * nu + j;
            h[(v, v)] += 2.0 * s * cfg.r;
            lin[v] -= 2.0 * s * cfg.r * ur[j];
        }
    }
    for c in 0..nv {
        for r in 0..=c {
            asm.p_entry(r, c, h[(r, c)]);
        }
        asm.q[c] = lin[c];
    }
    for k in 0..n {
        for j in 0..nu {
            asm.ineq(&[(k * nu + j, 1.0)], core.u_hi[j]);
            asm.ineq(&[(k * nu + j, -1.0)], -core.u_lo[j]);
        }
    }
    let ix = core.index;
    let mut row: Vec<(usize, f64)> = Vec::with_capacity(nv + 1);
    for (k, (sk, mk)) in stages.iter().enumerate() {
        let k = k + 1;
        for b in 0..ix.vertebrae() {
            // −(z_b − z_{b−1})(s_k + M_k u) − σ_k ≤ −h_min
            let zb = ix.height(b);
            let zl = (b > 0).then(|| ix.height(b - 1));
            row.clear();
            for v in 0..nv {
                let coef = -mk[(zb, v)] + zl.map_or(0.0, |zl| mk[(zl, v)]);
                row.push((v, coef));
            }
            row.push((sigma(k), -1.0));
            let gap = sk[zb] - zl.map_or(0.0, |zl| sk[zl]);
            asm.ineq(&row, -cfg.min_height + gap);
        }
        asm.ineq(&[(sigma(k), -1.0)], 0.0);
    }
}

impl Policy for ReferenceMpc {
    fn name(&self) -> &str {
        "reference-mpc"
    }

    fn reset(&mut self, _seed: u64) {
        // Deterministic: the seed is unused. Step 0 of `act` also restarts, from its task.
        self.core.reset();
        // (The legacy controller restarts at step 0 of `act`: its shadow needs the task.)
    }

    fn act(&mut self, obs: &Observation<'_>) -> Result<Action, ControlError> {
        let t0 = Instant::now();
        self.core.check_task(obs.task)?;
        obs.validate()?;
        if let Some(legacy) = &mut self.legacy {
            return legacy.act(obs, t0);
        }
        if obs.step == 0 {
            self.core.restart(obs.task);
        }
        let m = self.core.linearize(obs.state);
        self.solve_with(obs, &m, t0)
    }
}

impl ReferenceMpc {
    /// The input ū at which [`Policy::act`] linearises for `obs` (the point is
    /// (x_t, ū) with x_t = `obs.state`): the task's initial rest lengths at step 0, otherwise
    /// the rest lengths this policy returned last (which the plant is still holding). An
    /// outside model for [`ReferenceMpc::act_with_model`] is meant to be taken there.
    pub fn linearization_input<'a>(&'a self, obs: &Observation<'a>) -> &'a [f64] {
        if obs.step == 0 {
            obs.task.initial_rest_lengths()
        } else {
            &self.core.u_prev
        }
    }

    /// [`Policy::act`] with the prediction model given by the caller instead of the core's
    /// exact linearisation, e.g. one taken from an FMU's directional derivatives: the same QP
    /// update, solve, fallback and plan memory, so `act_with_model(obs, m)` with `m` the model
    /// `act` would build ([`AffineModel::from_linearization`] of the core's discrete Jacobian
    /// over one control period at (x_t, [`ReferenceMpc::linearization_input`])) returns the
    /// same action bit for bit.
    ///
    /// Errors (the policy is then unchanged): the observation's as for `act`, a model of the
    /// wrong shape ([`ControlError::Shape`], [`ControlError::Dimension`]) or with a NaN or
    /// infinite entry ([`ControlError::NonFiniteModel`]). A QP that is not solved falls back
    /// as in `act`.
    pub fn act_with_model(&mut self, obs: &Observation<'_>, model: &AffineModel) -> Result<Action, ControlError> {
        let t0 = Instant::now();
        self.core.check_task(obs.task)?;
        obs.validate()?;
        model.check(self.core.layout.ns, self.core.layout.nu)?;
        if self.legacy.is_some() {
            return Err(ControlError::InvalidConfig {
                field: "reference-mpc.formulation".into(),
                message: "act_with_model needs formulation \"exact\", got \"tcst2018\" (it builds its own model)"
                    .into(),
            });
        }
        if obs.step == 0 {
            self.core.restart(obs.task);
        }
        self.solve_with(obs, model, t0)
    }

    /// One step on the model `m` (checked observation; restarted at step 0): update and solve
    /// the QP, accept its plan or fall back (also when `m` is not finite). Both `act` and
    /// `act_with_model` end here.
    fn solve_with(&mut self, obs: &Observation<'_>, m: &AffineModel, t0: Instant) -> Result<Action, ControlError> {
        let model_ok = m.is_finite();
        let (info, solved) = if model_ok {
            assemble(
                &self.config,
                &self.core,
                &mut self.asm,
                m,
                obs.state,
                obs.task,
                obs.step,
            );
            self.qp.update(&self.asm)?;
            let info = self.qp.solve();
            let ok = info.status.is_usable() && self.qp.x().iter().all(|v| v.is_finite());
            if ok {
                self.expand(m, obs.state);
            }
            (Some(info), ok)
        } else {
            (None, false)
        };
        let l = self.core.layout;
        let (rest_lengths, max_slack) = if solved {
            let x = &self.full;
            let slack = (1..=l.n).map(|k| x[l.n_core() + k - 1]).fold(0.0, f64::max);
            (self.core.accept(x), slack)
        } else {
            (self.core.fallback(), 0.0)
        };
        let diagnostics = match info {
            Some(info) => Diagnostics {
                status: info.status,
                iterations: info.iterations,
                solve_time_s: info.solve_time_s,
                setup_time_s: info.setup_time_s,
                act_time_s: elapsed(t0),
                fallback: !solved,
                max_slack,
                polished: false,
            },
            None => Diagnostics {
                status: crate::policy::SolveStatus::NumericalTrouble,
                iterations: 0,
                solve_time_s: 0.0,
                setup_time_s: 0.0,
                act_time_s: elapsed(t0),
                fallback: true,
                max_slack: 0.0,
                polished: false,
            },
        };
        Ok(Action {
            rest_lengths,
            diagnostics,
        })
    }
}
