//! Controller 1 of the seed (§II.B): MPC with smoothing terms and no reference input.
//!
//! At step t, with A, B, c the exact linearisation of one control period at (x_t, u_{t−1})
//! (u_{−1} = the task's initial rest lengths), horizon N, weights raised to the power of the
//! stage index and divided by W = max(w_pos, w_ang, w_chg)^N:
//!
//! ```text
//! min  Σ_{k=1}^{N} [ w_pos^k/W ‖p_k − p^ref_{t+k}‖² + w_ang^k/W ‖a_k − a^ref_{t+k}‖²
//!                  + w_chg^k/W (‖p_k − p_{k−1}‖² + ‖a_k − a_{k−1}‖²) ]
//!      + w8/W Σ_{k=0}^{N−1} τ_k + ε Σ_{k=0}^{N−1} ‖u_k − u_{t−1}‖² + ρ Σ_k (σ_k + γ_k)
//! s.t. x_{k+1} = A x_k + B u_k + c,  x_0 = x_t
//!      u_min ≤ u_k ≤ min(u_max, L(x_t) + (c/k) L̇(x_t) − T_min/k)   (taut cables)
//!      ±(u_k − u_{k−1}) ≤ τ_k·1        (epigraph of ‖u_k − u_{k−1}‖∞)
//!      τ_0 ≤ w1                         (‖u_0 − u_{t−1}‖∞ ≤ w1, merged into the epigraph)
//!      ‖u_k − u_0‖∞ ≤ w2 (k = 1..N−2),  ‖u_{N−1} − u_0‖∞ ≤ w3
//!      ‖p^i_k − p^i_{k−1}‖∞ ≤ δ_i + σ_k,  ‖a^i_k − a^i_{k−1}‖∞ ≤ δ_i + σ_k   (every vertebra i)
//!      z_i(x_k) − z_{i−1}(x_k) ≥ w7 − γ_k,  σ_k, γ_k ≥ 0                   (z_0 = 0)
//! ```
//!
//! p are the positions of every vertebra ((x, z) or (x, y, z)), a its angles (θ or T, G, P);
//! velocities are not tracked. The seed's objective is the published LP (absolute values);
//! this is its quadratic form, as the issue asks. The per-vertebra state-change limit δ_i
//! interpolates (w4, w5, w6) from the bottom to the top vertebra (0.02, 0.03, 0.04 for
//! n = 3), and is applied separately to positions (m) and angles (rad) instead of the seed's
//! mixed ∞-norm. The state constraints are soft with one ℓ∞ slack per stage and family, at
//! the linear price ρ per metre or radian of violation (an exact penalty: ρ is far above
//! the multipliers, which are of the order of the normalised tracking gradient). Dividing by W
//! leaves the optimum unchanged and keeps clarabel away from the spurious `DualInfeasible` of
//! the raw 25^10 range; the whole objective is further multiplied by `cost_scale`. clarabel
//! solves it in shifted and scaled variables (states from the reference, inputs from
//! u_{t−1}, slacks in units of their price; the same optimum, see `Scaling`), without which
//! its stopping tolerance left the applied inputs up to 3.6 mm from the optimum and the closed
//! loop changed by 2 mm under one-ulp perturbations of the state (issue 11), and the
//! interior point's solution is polished to the exact optimum of its active set
//! (`controllers/src/polish.rs`): the applied inputs are the QP's optimum to ~1e-8 m whatever the
//! solver's tolerance and refinement settings.
//!
//! Two additions to the seed, both needed on the physical model (measured on `bend3d-paper`:
//! without them the top vertebra's RMS error is 3.2 cm, with them 0.25 cm at T_min = 1 N and
//! 0.37 cm at the default 20 N, which is the robust choice under the §8 noise: 0.42-0.51 cm
//! against 1.3-2.2 cm with 1 N):
//! * after normalisation the w8 term weighs ~1e-14, so inputs that do not move x_N are free
//!   and the interior-point solution parks them mid-box. Worse, a slack cable has a zero
//!   column in B, so once slack it stays invisible and its rest length drifts to the centre of
//!   the box (0.15 m): most cables went slack and the spine sagged. The upper bound
//!   `L + (c/k) L̇ − T_min/k` at the measured state keeps every cable taut (tension ≥ T_min,
//!   [`SmoothingMpcConfig::taut_min_tension`]), and the tiny regulariser ε
//!   ([`SmoothingMpcConfig::input_regularization`]) makes the optimum unique.
//! * The bound is floored at u_{t−1} − w1 and at u_min, so it never makes the QP infeasible.
//! * With `shrink_at_end` (default), stages past the reference's last sample carry no cost,
//!   as the seed's shrinking horizons at the end of its run (§6.2); tracking the last pose
//!   held still instead made the vertebra brake early (final error 0.30 cm → 0.002 cm).
//! * [`SmoothingMpcConfig::weight_floor`] (default 0, the plain division by W) floors every
//!   normalised weight. Measured on `bend3d-paper`: weighting the early stages more (floors
//!   1e-4..1e-1) made the closed loop worse (0.26..3.2 cm RMS), because the prediction model
//!   (one linearisation at x_t for the whole horizon) is only good for the first stages and
//!   stronger early feedback drives cables slack; so the default keeps the seed's ratios.
//!
//! The issue's 0.05 cm top-vertebra RMS on `bend3d-paper` is out of reach with this
//! formulation: the task starts at rest (as the original runs) while the reference's top
//! vertebra moves at ≈ 1.5 m/s from the first sample; with ‖u_0 − u_{t−1}‖∞ ≤ w1 = 1 cm per step
//! (binding on each of the first steps) the vertebra lags by up to ≈ 0.6-0.9 cm for the
//! first ~20 steps, and the first five steps alone exceed the episode's error budget
//! (test `smoothing_mpc_3d_start_up_lag_is_set_by_the_input_step_limit`); relaxing w1 to
//! 0.1 shortens the lag but the one-point linearisation then fails (7.5 cm RMS).

use std::time::Instant;

use ultraspine_core::Task;

use crate::error::ControlError;
use crate::legacy::acc2017::Acc2017Lp;
use crate::mpc::{AffineModel, MpcCore};
use crate::policy::{Action, Diagnostics, Observation, Policy, SolveStatus, elapsed};
use crate::polish::PolishOutcome;
use crate::qp::{Assembly, QpProblem, QpSolver, SolverOptions};

/// Which optimisation problem the smoothing MPC solves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SmoothingFormulation {
    /// The QP of the module docs (the product's formulation). Default.
    #[default]
    Quadratic,
    /// The original code's LP (ACC 2017, §6.2 of the original-model spec, as coded): absolute
    /// values with power-law weights, constraints C1-C6 with C5's mixed m/rad ∞-norms, hard
    /// state constraints, no taut-cable bound (see [`crate::acc2017`]). Only the weights,
    /// limits, box and horizon of this configuration apply.
    Acc2017Lp,
}

/// Settings of [`SmoothingMpc`]; the defaults are the seed's (§6.2), for absolute rest lengths.
/// Loads from and saves to TOML / JSON ([`crate::ControllerConfig`]); presets `paper` (these
/// defaults) and `acc2017` ([`crate::acc2017`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmoothingMpcConfig {
    /// The problem solved. Default [`SmoothingFormulation::Quadratic`].
    pub formulation: SmoothingFormulation,
    /// Horizon N. Default 10.
    pub horizon: usize,
    /// w1: ‖u_0 − u_{t−1}‖∞ limit, m. Default 0.01.
    pub input_step_limit: f64,
    /// w2: ‖u_k − u_0‖∞ limit for k = 1..N−2, m. Default 0.01.
    pub input_spread_limit: f64,
    /// w3: ‖u_{N−1} − u_0‖∞ limit, m. Default 0.1.
    pub final_input_spread_limit: f64,
    /// (w4, w5, w6): state-change limits per stage of the bottom, middle and top vertebra
    /// (m for positions, rad for angles), interpolated for other n. Default (0.02, 0.03, 0.04).
    pub state_change_limits: [f64; 3],
    /// w7: smallest height of a vertebra's centre above the one below, m. Default 0.02.
    pub collision_gap: f64,
    /// w8: weight of ‖u_k − u_{k−1}‖∞. Default 1.
    pub input_change_weight: f64,
    /// Base of the position tracking weight. Default 25.
    pub position_weight: f64,
    /// Base of the angle tracking weight. Default 20.
    pub angle_weight: f64,
    /// Base of the state-change weight. Default 3.
    pub state_change_weight: f64,
    /// Weight of the quadratic regulariser Σ_k ‖u_k − u_{t−1}‖² (per m², in the normalised
    /// units where the terminal position weight is 1). Without it the inputs of slack cables,
    /// whose columns of B are zero, are free in the QP and drift to the centre of the box.
    pub input_regularization: f64,
    /// Smallest rest length, m. Default 5e-3 (rest lengths must stay > 0).
    pub u_min: f64,
    /// Largest rest length, m. Default 0.3.
    pub u_max: f64,
    /// `Some((retraction, extension))`: every rest length is also bounded to
    /// [r0 − retraction, r0 + extension], r0 its nominal rest length. The seed's box is
    /// retraction ∈ [0, 0.2], i.e. `(0.2, 0.0)`; the physical model's inverse statics needs up to
    /// 2.1 cm of extension at the end of the 3D bend. Default `None`.
    #[serde(with = "crate::config::optional")]
    pub nominal_box: Option<(f64, f64)>,
    /// `Some(T)`: keep every cable's tension at the measured state at least T newtons over the
    /// horizon (an upper bound on each rest length, see the module docs). Default `Some(20.0)`:
    /// a margin of 1 cm of stretch (k = 2000 N/m), so that the §8 state noise does not slacken
    /// cables the linearisation assumes taut (measured on `bend3d-paper`, top RMS, no noise /
    /// noise seeds 1, 2: T = 1 N 0.25 / 1.32 / 2.18 cm; T = 20 N 0.37 / 0.42 / 0.51 cm; measured
    /// before the active-set polish, which moved the noisy loops by millimetres, not the choice).
    #[serde(with = "crate::config::optional")]
    pub taut_min_tension: Option<f64>,
    /// Price of the state-constraint slacks per m or rad of violation (before `cost_scale`).
    /// Default 10: an exact penalty (far above the multipliers; on `bend3d-paper` without
    /// noise the closed loop is the one of 1e3 to 4 digits, in 13.5 instead of 15.1
    /// interior-point iterations per step), and under the §8 noise, where the soft
    /// constraints do bind, it gives 0.41 / 0.57 / 0.41 cm top RMS on seeds 1-3 against
    /// 0.41 / 0.63 / 0.41 cm with 1e3 (both before the polish; with it, 0.38 / 0.64 / 0.41 cm
    /// at 10). (1e3 was the default while the solver's inexactness,
    /// amplified by the closed loop, made the price look like it moved the loop; issue 11.)
    pub slack_penalty: f64,
    /// Factor on the whole (normalised) objective. Default 1e4.
    pub cost_scale: f64,
    /// Floor of every normalised power-law weight (w^k / W ≥ floor), relative to the largest
    /// (terminal) weight. 0 is the plain division by W = max(w)^N, which leaves only the last
    /// stages weighted (stage 1 weighs 25^−9 ≈ 4e-13). Default: see the module docs.
    pub weight_floor: f64,
    /// Shrink the horizon at the end of the reference as the seed's closed loop did (§6.2:
    /// horizons 9..2 for the last steps): stages past the reference's last sample carry no
    /// cost, instead of tracking the last pose held still. Default true.
    pub shrink_at_end: bool,
    /// Linearise-and-solve passes per step (SQP iterations): pass i > 1 re-linearises at
    /// (x_t, u_0 of pass i − 1) instead of (x_t, u_{t−1}); a pass that fails keeps the previous
    /// pass's plan ([`SmoothingMpc::last_solution`] and [`SmoothingMpc::problem`] are the last
    /// pass's). Default 1 (the seed's scheme). Measured on `bend3d-paper` (no noise / seed 1):
    /// 2 passes 0.40 / 0.51 cm against 0.37 / 0.42 cm, at twice the time: re-linearising at the
    /// new inputs, where cables are slacker, loses their gradients.
    pub sqp_iterations: usize,
    /// Polish every interior-point solution to the exact optimum of its active set
    /// (`controllers/src/polish.rs`; refused polishes keep the interior point and show as
    /// `Diagnostics::polished == false`). Default true: see the module docs.
    pub polish: bool,
    /// Solver options. Default: [`SolverOptions::default`] (5 s time limit) without clarabel's
    /// iterative refinement: with the polish the applied optimum does not depend on it (the
    /// interior point only has to find the active set), and off saves ~20 % of the solve
    /// time of a 3D step (measured on `bend3d-paper`, n = 3: 60 against 79 ms per step,
    /// polish 7 ms). Without the polish, keep it on: the solution then differs from the
    /// refined one by 5e-5 (test `updated_equals_fresh`). A `[solver]` table that omits the
    /// key takes [`SolverOptions::default`]'s (on): slower, the same optimum.
    pub solver: SolverOptions,
}

impl Default for SmoothingMpcConfig {
    fn default() -> Self {
        Self {
            formulation: SmoothingFormulation::Quadratic,
            horizon: 10,
            input_step_limit: 0.01,
            input_spread_limit: 0.01,
            final_input_spread_limit: 0.1,
            state_change_limits: [0.02, 0.03, 0.04],
            collision_gap: 0.02,
            input_change_weight: 1.0,
            position_weight: 25.0,
            angle_weight: 20.0,
            state_change_weight: 3.0,
            input_regularization: 1e-6,
            u_min: 5e-3,
            u_max: 0.3,
            nominal_box: None,
            taut_min_tension: Some(20.0),
            slack_penalty: 10.0,
            cost_scale: 1e4,
            weight_floor: 0.0,
            shrink_at_end: true,
            sqp_iterations: 1,
            polish: true,
            solver: SolverOptions {
                iterative_refinement: false,
                ..SolverOptions::default()
            },
        }
    }
}

impl SmoothingMpcConfig {
    /// Check every value; the error names the key (`smoothing-mpc.horizon`) and the value.
    pub fn validate(&self) -> Result<(), ControlError> {
        let bad = |field: &str, message: String| ControlError::InvalidConfig {
            field: format!("smoothing-mpc.{field}"),
            message,
        };
        if self.horizon < 2 {
            // The smoothing constraints couple u_0 with u_{N−1}: N = 1 has no such pair.
            return Err(bad("horizon", format!("must be >= 2, got {}", self.horizon)));
        }
        if self.sqp_iterations == 0 {
            return Err(bad(
                "sqp_iterations",
                format!("must be >= 1, got {}", self.sqp_iterations),
            ));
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
        if let Some((d, e)) = self.nominal_box
            && !(d.is_finite() && e.is_finite() && d >= 0.0 && e >= 0.0 && d + e > 0.0)
        {
            return Err(bad(
                "nominal_box",
                format!("need finite retraction, extension >= 0 with a positive sum, got [{d}, {e}]"),
            ));
        }
        if let Some(t) = self.taut_min_tension
            && !(t.is_finite() && t >= 0.0)
        {
            return Err(bad("taut_min_tension", format!("must be finite and >= 0, got {t}")));
        }
        self.validate_weights().map_err(|e| match e {
            ControlError::InvalidConfig { field, message } => bad(&field, message),
            other => other,
        })?;
        self.solver.validate("smoothing-mpc")
    }

    fn validate_weights(&self) -> Result<(), ControlError> {
        let [w4, w5, w6] = self.state_change_limits;
        for (field, v) in [
            ("input_step_limit", self.input_step_limit),
            ("input_spread_limit", self.input_spread_limit),
            ("final_input_spread_limit", self.final_input_spread_limit),
            ("state_change_limits", w4.min(w5).min(w6)),
            ("position_weight", self.position_weight),
            ("angle_weight", self.angle_weight),
            ("state_change_weight", self.state_change_weight),
            ("cost_scale", self.cost_scale),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControlError::InvalidConfig {
                    field: field.into(),
                    message: format!("must be finite and > 0, got {v}"),
                });
            }
        }
        for (field, v) in [
            ("collision_gap", self.collision_gap),
            ("input_change_weight", self.input_change_weight),
            ("input_regularization", self.input_regularization),
            ("slack_penalty", self.slack_penalty),
            ("weight_floor", self.weight_floor),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControlError::InvalidConfig {
                    field: field.into(),
                    message: format!("must be finite and >= 0, got {v}"),
                });
            }
        }
        Ok(())
    }

    /// The state-change limit of vertebra `i` (0-based) of `n`.
    pub fn state_change_limit(&self, i: usize, n: usize) -> f64 {
        let [w4, w5, w6] = self.state_change_limits;
        let s = if n <= 1 { 0.0 } else { i as f64 / (n - 1) as f64 };
        if s <= 0.5 {
            w4 + (w5 - w4) * 2.0 * s
        } else {
            w5 + (w6 - w5) * (2.0 * s - 1.0)
        }
    }
}

/// The smoothing MPC policy (`smoothing-mpc`).
pub struct SmoothingMpc {
    config: SmoothingMpcConfig,
    core: MpcCore,
    asm: Assembly,
    qp: QpSolver,
    /// The QP's change of variables x = D x̃ + o of the last assembly ([`Scaling`]).
    scaling: Scaling,
    /// The last solution in the original variables (u in m, x in m / rad, slacks in m / rad).
    solution: Vec<f64>,
    /// The original ACC 2017 LP (formulation `acc2017-lp`), which then acts instead.
    legacy: Option<Box<Acc2017Lp>>,
}

impl SmoothingMpc {
    /// Build the QP once for tasks shaped like `task` (its data is replaced every step).
    pub fn new(task: &Task, config: SmoothingMpcConfig) -> Result<Self, ControlError> {
        config.validate()?;
        let core = MpcCore::new(task, config.horizon, config.u_min, config.u_max, config.nominal_box)
            .map_err(|e| e.prefixed("smoothing-mpc"))?;
        let mut asm = Assembly::default();
        let m = core.linearize(task.initial_state());
        assemble(&config, &core, &mut asm, &m, task.initial_state(), task, 0);
        let mut scaling = Scaling::default();
        scaling.apply(&config, &core, &mut asm, task, 0);
        let qp = QpSolver::new(&asm, &config.solver)?;
        let legacy = match config.formulation {
            SmoothingFormulation::Quadratic => None,
            SmoothingFormulation::Acc2017Lp => Some(Box::new(Acc2017Lp::new(
                task,
                config,
                core.u_lo.clone(),
                core.u_hi.clone(),
            )?)),
        };
        Ok(Self {
            config,
            core,
            asm,
            qp,
            scaling,
            solution: Vec::new(),
            legacy,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SmoothingMpcConfig {
        &self.config
    }

    /// The QP as last updated (for a fresh solve or inspection), in its scaled variables
    /// x̃ (see the module docs; [`SmoothingMpc::applied_input`] maps a solution back).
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

    /// The primal solution of the last solve in the scaled variables of
    /// [`SmoothingMpc::problem`] (layout: `[u_0, x_1, …, u_{N−1}, x_N, extras]`; formulation
    /// `acc2017-lp`: N − 1 stages, then the epigraph variables).
    pub fn last_solution(&self) -> &[f64] {
        match &self.legacy {
            Some(l) => l.last_solution(),
            None => self.qp.x(),
        }
    }

    /// The input u_0 that `act` would apply from a solution `x` of [`SmoothingMpc::problem`]
    /// (e.g. a fresh solve at other tolerances), clamped to the box as `act` does.
    pub fn applied_input(&self, x: &[f64]) -> Vec<f64> {
        let l = self.core.layout;
        let x = self.scaling.unscale(x);
        (0..l.nu)
            .map(|j| x[l.u(0, j)].clamp(self.core.u_lo[j], self.core.u_hi[j]))
            .collect()
    }

    /// The last solve's plan: inputs u_0..u_{N−1} and predicted states x_1..x_N.
    pub fn last_plan(&self) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        self.core.split_plan(&self.solution)
    }
}

/// The change of variables x = D x̃ + o under which the smoothing MPC's QP is solved (the same
/// optimum, well scaled for the interior point; issue 11).
///
/// clarabel stops when its residuals are below `tolerance` relative to the largest of ‖q‖,
/// ‖Px‖, ‖Aᵀz‖ (dual) and ‖b‖, ‖Ax‖ (primal). In the original variables ‖q‖ is dominated by
/// the slack prices (`cost_scale · slack_penalty` = 1e7) and by the tracking gradients
/// −2 w r at the reference (r up to 0.3 m), while the inputs that hardly move the weighted
/// states have a curvature of only 2 ε · `cost_scale` = 2e-2: a dual residual of 1e-8 · 1e7
/// there is an input error of up to metres, bounded only by the constraints, and was
/// measured as 0.6-1 mm. So:
/// * states are measured from the reference, x = r_{t+k} + x̃, and inputs from the last
///   applied input, u = u_{t−1} + ũ: the linear costs are then the small state-change terms
///   and the right-hand sides are the one-step prediction mismatches, so both the residual
///   norms and the tolerance they are compared with are set by what is being optimised;
/// * each slack σ, γ is measured in units of 1 / (`cost_scale · slack_penalty`), so its price
///   is 1 instead of 1e7 (its constraint coefficients become 1e-7: the same rows).
///
/// With the implied bounds on the epigraph variables τ_k (see [`assemble`]) this is the whole
/// change of variables: measured on `bend3d-paper` (n = 3) against a fresh clarabel solve of
/// the same QP at tolerance 1e-12, the interior point's input was within 1.2e-4 m at every
/// step (3.6e-3 m before; median 5.7e-7 m), in 13.5 interior-point iterations per step (17.2
/// before, with the former slack price 1e3). The rest is the inputs' weak curvature (2 ε ·
/// `cost_scale`): the polish (`controllers/src/polish.rs`, [`SmoothingMpcConfig::polish`]) then solves
/// the interior point's active set exactly, and the applied input is within 5.7e-8 m of the
/// reference at every step (median 1.4e-8 m; two tight references of different clarabel
/// settings differ by up to 1.2e-7 m), and moving the state by one ulp after every control
/// period moves the closed loop's top RMS by 1e-15 m (1.8e-9 m without the polish, 2.2e-3 m
/// before the scaling; `controllers/tests/qp_accuracy.rs`). No term was dropped: the smallest, the w8 term of
/// ‖u_k − u_{k−1}‖∞ at a normalised price of 1e-14, moves the optimum by at most
/// 2 √N 1e-14 / (2 ε) ≈ 3e-8 m (its gradient over the regulariser's curvature), which is
/// above the double-precision round-off of the inputs (≈ 3e-17 m).
#[derive(Clone, Debug, Default)]
struct Scaling {
    d: Vec<f64>,
    o: Vec<f64>,
}

impl Scaling {
    /// Compute D and o for the assembly of step `t` and change its variables.
    fn apply(&mut self, cfg: &SmoothingMpcConfig, core: &MpcCore, asm: &mut Assembly, task: &Task, t: usize) {
        let l = core.layout;
        let e = Extras {
            base: l.n_core(),
            n: l.n,
        };
        self.d.clear();
        self.d.resize(e.total(), 1.0);
        self.o.clear();
        self.o.resize(e.total(), 0.0);
        for k in 0..l.n {
            for j in 0..l.nu {
                self.o[l.u(k, j)] = core.u_prev[j];
            }
            let r = task.reference().state(t + k + 1);
            for i in 0..l.ns {
                self.o[l.x(k + 1, i)] = r[i];
            }
        }
        let price = cfg.cost_scale * cfg.slack_penalty;
        if price > 0.0 {
            for k in 1..=l.n {
                self.d[e.sigma(k)] = 1.0 / price;
                self.d[e.gamma(k)] = 1.0 / price;
            }
        }
        asm.change_variables(&self.d, &self.o);
    }

    /// x = D x̃ + o.
    fn unscale(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(&self.d)
            .zip(&self.o)
            .map(|((x, d), o)| d * x + o)
            .collect()
    }
}

/// Extras after the horizon variables: τ_0..τ_{N−1}, σ_1..σ_N, γ_1..γ_N.
struct Extras {
    base: usize,
    n: usize,
}

impl Extras {
    fn tau(&self, k: usize) -> usize {
        self.base + k
    }
    fn sigma(&self, k: usize) -> usize {
        self.base + self.n + k - 1
    }
    fn gamma(&self, k: usize) -> usize {
        self.base + 2 * self.n + k - 1
    }
    fn total(&self) -> usize {
        self.base + 3 * self.n
    }
}

/// What every block of the smoothing MPC's QP is built from, at control step `t`.
struct QpContext<'a> {
    cfg: &'a SmoothingMpcConfig,
    core: &'a MpcCore,
    x0: &'a [f64],
    task: &'a Task,
    t: usize,
    /// The largest power-law weight over the horizon: every weight is divided by it.
    big: f64,
    extras: Extras,
}

impl QpContext<'_> {
    /// The positions (true) and angles (false) of vertebra `b` the cost tracks.
    fn tracked(&self, b: usize) -> impl Iterator<Item = (usize, bool)> + use<> {
        let ix = self.core.index;
        ix.positions(b)
            .map(|i| (i, true))
            .chain(ix.angles(b).map(|i| (i, false)))
    }

    /// The power-law tracking and smoothing cost, the slack prices and the input terms.
    fn push_cost(&self, asm: &mut Assembly) {
        let (cfg, core, x0, task, t, big, e) =
            (self.cfg, self.core, self.x0, self.task, self.t, self.big, &self.extras);
        let (l, ix, s) = (core.layout, core.index, cfg.cost_scale);
        for k in 1..=l.n {
            let kp = i32::try_from(k).unwrap_or(i32::MAX);
            // Stages past the reference's end weigh nothing with `shrink_at_end`.
            let live = if cfg.shrink_at_end && t + k >= task.reference().len() {
                0.0
            } else {
                1.0
            };
            let norm = |w: f64| live * (w.powi(kp) / big).max(cfg.weight_floor);
            let wp = norm(cfg.position_weight);
            let wa = norm(cfg.angle_weight);
            let wc = s * norm(cfg.state_change_weight);
            let r = task.reference().state(t + k);
            for b in 0..ix.vertebrae() {
                for (i, is_pos) in self.tracked(b) {
                    let w = s * if is_pos { wp } else { wa };
                    let xi = l.x(k, i);
                    asm.p_entry(xi, xi, 2.0 * w);
                    asm.q[xi] += -2.0 * w * r[i];
                    // (x_k − x_{k−1})²: x_0 is a parameter.
                    asm.p_entry(xi, xi, 2.0 * wc);
                    if k == 1 {
                        asm.q[xi] += -2.0 * wc * x0[i];
                    } else {
                        let xp = l.x(k - 1, i);
                        asm.p_entry(xp, xp, 2.0 * wc);
                        asm.p_entry(xp, xi, -2.0 * wc);
                    }
                }
            }
            asm.q[e.sigma(k)] = s * cfg.slack_penalty;
            asm.q[e.gamma(k)] = s * cfg.slack_penalty;
        }
        for k in 0..l.n {
            asm.q[e.tau(k)] = s * cfg.input_change_weight * (1.0 / big).max(cfg.weight_floor);
            let w = s * cfg.input_regularization;
            for j in 0..l.nu {
                asm.p_entry(l.u(k, j), l.u(k, j), 2.0 * w);
                asm.q[l.u(k, j)] = -2.0 * w * core.u_prev[j];
            }
        }
    }

    /// The epigraph τ_k ≥ ‖u_k − u_{k−1}‖∞ (u_{−1} the last applied input), the input step
    /// limit on τ_0 and the implied bounds on the later τ_k.
    fn push_input_changes(&self, asm: &mut Assembly) {
        let (cfg, core, e) = (self.cfg, self.core, &self.extras);
        let l = core.layout;
        // Epigraph of ‖u_k − u_{k−1}‖∞, with u_{−1} the last applied input.
        for k in 0..l.n {
            for j in 0..l.nu {
                let uk = l.u(k, j);
                if k == 0 {
                    let up = core.u_prev[j];
                    asm.ineq(&[(uk, 1.0), (e.tau(0), -1.0)], up);
                    asm.ineq(&[(uk, -1.0), (e.tau(0), -1.0)], -up);
                } else {
                    let um = l.u(k - 1, j);
                    asm.ineq(&[(uk, 1.0), (um, -1.0), (e.tau(k), -1.0)], 0.0);
                    asm.ineq(&[(uk, -1.0), (um, 1.0), (e.tau(k), -1.0)], 0.0);
                }
            }
        }
        asm.ineq(&[(e.tau(0), 1.0)], cfg.input_step_limit);
        // The spread limits bound every later input change, ‖u_k − u_{k−1}‖∞ ≤ lim_k + lim_{k−1}
        // (lim_0 = 0): implied rows, which leave the optimum unchanged (τ_k is priced, so it is
        // the ‖·‖∞ at the optimum) but stop the near-free τ_k (price ~1e-14 after normalisation)
        // from drifting to ~700 in the interior point.
        let spread = |k: usize| match k {
            0 => 0.0,
            k if k + 1 == l.n => cfg.final_input_spread_limit,
            _ => cfg.input_spread_limit,
        };
        for k in 1..l.n {
            asm.ineq(&[(e.tau(k), 1.0)], spread(k) + spread(k - 1));
        }
    }

    /// The spread limits ‖u_k − u_0‖∞ over the horizon.
    fn push_input_spread(&self, asm: &mut Assembly) {
        let (cfg, l) = (self.cfg, self.core.layout);
        // ‖u_k − u_0‖∞ ≤ w2 (k < N−1), ≤ w3 (k = N−1).
        for k in 1..l.n {
            let lim = if k + 1 == l.n {
                cfg.final_input_spread_limit
            } else {
                cfg.input_spread_limit
            };
            for j in 0..l.nu {
                asm.ineq(&[(l.u(k, j), 1.0), (l.u(0, j), -1.0)], lim);
                asm.ineq(&[(l.u(k, j), -1.0), (l.u(0, j), 1.0)], lim);
            }
        }
    }

    /// The soft state-change limits (slack σ_k) and collision gaps (slack γ_k).
    fn push_state_changes_and_gaps(&self, asm: &mut Assembly) {
        let (cfg, core, x0, e) = (self.cfg, self.core, self.x0, &self.extras);
        let (l, ix) = (core.layout, core.index);
        // Soft state-change limits and collision gaps.
        for k in 1..=l.n {
            for b in 0..ix.vertebrae() {
                let lim = cfg.state_change_limit(b, ix.vertebrae());
                for (i, _) in self.tracked(b) {
                    let xi = l.x(k, i);
                    if k == 1 {
                        asm.ineq(&[(xi, 1.0), (e.sigma(k), -1.0)], lim + x0[i]);
                        asm.ineq(&[(xi, -1.0), (e.sigma(k), -1.0)], lim - x0[i]);
                    } else {
                        let xp = l.x(k - 1, i);
                        asm.ineq(&[(xi, 1.0), (xp, -1.0), (e.sigma(k), -1.0)], lim);
                        asm.ineq(&[(xi, -1.0), (xp, 1.0), (e.sigma(k), -1.0)], lim);
                    }
                }
                let zb = l.x(k, ix.height(b));
                if b == 0 {
                    asm.ineq(&[(zb, -1.0), (e.gamma(k), -1.0)], -cfg.collision_gap);
                } else {
                    let zl = l.x(k, ix.height(b - 1));
                    asm.ineq(&[(zb, -1.0), (zl, 1.0), (e.gamma(k), -1.0)], -cfg.collision_gap);
                }
            }
            asm.ineq(&[(e.sigma(k), -1.0)], 0.0);
            asm.ineq(&[(e.gamma(k), -1.0)], 0.0);
        }
    }
}

/// The QP of control step `t` into `asm`, block by block in a fixed order (the row order is
/// part of what the solver sees, so it must not change between fresh and updated solves).
fn assemble(
    cfg: &SmoothingMpcConfig,
    core: &MpcCore,
    asm: &mut Assembly,
    m: &AffineModel,
    x0: &[f64],
    task: &Task,
    t: usize,
) {
    let l = core.layout;
    let extras = Extras {
        base: l.n_core(),
        n: l.n,
    };
    asm.reset(extras.total(), l.n_dynamics_rows());
    let n_pow = i32::try_from(l.n).unwrap_or(i32::MAX);
    let big = cfg
        .position_weight
        .max(cfg.angle_weight)
        .max(cfg.state_change_weight)
        .powi(n_pow);
    let qp = QpContext {
        cfg,
        core,
        x0,
        task,
        t,
        big,
        extras,
    };
    qp.push_cost(asm);
    core.push_dynamics(asm, m, x0);
    let hi = cfg.taut_min_tension.map(|t| {
        let floor: Vec<f64> = core.u_prev.iter().map(|u| u - cfg.input_step_limit).collect();
        core.taut_bounds(x0, t, &floor)
    });
    core.push_input_box(asm, hi.as_deref());
    qp.push_input_changes(asm);
    qp.push_input_spread(asm);
    qp.push_state_changes_and_gaps(asm);
}

impl Policy for SmoothingMpc {
    fn name(&self) -> &str {
        "smoothing-mpc"
    }

    fn reset(&mut self, _seed: u64) {
        // Deterministic: the seed is unused. Step 0 of `act` also restarts, from its task.
        self.core.reset();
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
        let mut info = None;
        let mut solved = false;
        let mut polished = false;
        let mut lin_u = self.core.u_prev.clone();
        // The solution of the last pass that solved (a later failing pass does not spoil it).
        let mut sol: Vec<f64> = Vec::new();
        for pass in 0..self.config.sqp_iterations.max(1) {
            let m = self.core.linearize_at(obs.state, &lin_u);
            let model_ok = m.a.iter().chain(m.b.iter()).chain(m.c.iter()).all(|v| v.is_finite());
            if !model_ok {
                break;
            }
            assemble(
                &self.config,
                &self.core,
                &mut self.asm,
                &m,
                obs.state,
                obs.task,
                obs.step,
            );
            self.scaling
                .apply(&self.config, &self.core, &mut self.asm, obs.task, obs.step);
            self.qp.update(&self.asm)?;
            let mut i = self.qp.solve();
            let mut pass_polished = false;
            if self.config.polish && i.status.is_usable() {
                let p = self.qp.polish();
                i.solve_time_s += p.time_s;
                pass_polished = matches!(p.outcome, PolishOutcome::Accepted { .. });
            }
            let ok = i.status.is_usable() && self.qp.x().iter().all(|v| v.is_finite());
            if pass > 0 && !ok {
                // Keep the previous pass's solution.
                break;
            }
            solved = ok;
            polished = pass_polished;
            info = Some(i);
            if !ok {
                break;
            }
            sol = self.scaling.unscale(self.qp.x());
            let l = self.core.layout;
            lin_u = (0..l.nu).map(|j| sol[l.u(0, j)]).collect();
        }
        let l = self.core.layout;
        let e = Extras {
            base: l.n_core(),
            n: l.n,
        };
        let (rest_lengths, max_slack) = if solved {
            let x = &sol;
            let slack = (1..=l.n).map(|k| x[e.sigma(k)].max(x[e.gamma(k)])).fold(0.0, f64::max);
            let u = self.core.accept(x);
            self.solution.clone_from(&sol);
            (u, slack)
        } else {
            (self.core.fallback(), 0.0)
        };
        let (status, iterations, solve_time_s, setup_time_s) = match info {
            Some(i) => (i.status, i.iterations, i.solve_time_s, i.setup_time_s),
            None => (SolveStatus::NumericalTrouble, 0, 0.0, 0.0),
        };
        Ok(Action {
            rest_lengths,
            diagnostics: Diagnostics {
                status,
                iterations,
                solve_time_s,
                setup_time_s,
                act_time_s: elapsed(t0),
                fallback: !solved,
                max_slack,
                polished: polished && solved,
            },
        })
    }
}
