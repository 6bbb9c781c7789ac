//! The ACC 2017 smoothing MPC's LP, as coded (branch `acc2017`, §6.2 of the original-model
//! spec: `get_yalmip_controller_XYZTGP.m`, `simulate_mpc_traj.m`, `linearize_dynamics.m`),
//! solved with clarabel.
//!
//! At step t with horizon h = min(N, samples left) (the original's shrinking controllers over
//! the last eight steps), states s_1 = x_t, s_2..s_h and inputs u_1..u_{h−1} (rest lengths
//! here; the original's retractions are r0 − u):
//!
//! ```text
//! min  Σ_i Σ_{k=2..h} ( w_i^k |s_k(i) − r_{t+k−1}(i)| + w_c^k |s_k(i) − s_{k−1}(i)| ) + Σ_{k=2..h−1} w_u ‖u_k − u_{k−1}‖∞
//! s.t. s_{k+1} = A s_k + B u_k + c                                   (C2)
//!      ‖u_1 − u_{t−1}‖∞ ≤ w1                                         (C1)
//!      r0 − 0.2 ≤ u_k ≤ r0  (retraction box [0, 0.2])                (C3)
//!      ‖u_k − u_1‖∞ ≤ w2 (k ≤ h−2),  ‖u_{h−1} − u_1‖∞ ≤ w3            (C4)
//!      ‖s_j(v) − s_{j+1}(v)‖∞ ≤ δ_v  over (x, y, z, T, G, P) of v      (C5, m and rad mixed)
//!      z_v + gap ≤ z_{v+1} between moving vertebrae, k = 2..h          (C6)
//! ```
//!
//! i runs over the positions (w_i = `position_weight`, 25) and angles (`angle_weight`, 20)
//! of every vertebra (velocities are not tracked), w_c = `state_change_weight` (3) and w_u
//! = `input_change_weight` (1). The power-law weights span 25^10 ≈ 9.5e13 to 1, so the
//! objective is divided by its largest coefficient (as the spec's HiGHS re-implementation
//! did; clarabel then sees O(1) costs). A, B, c: central differences (ε = 1e-3, every state
//! and input) of one control period of the plant's map at (x_t, u_{t−1}), the first at the
//! rest pose with the nominal rest lengths (retraction 0), as `linearize_dynamics.m`. The
//! absolute values are epigraph variables; everything is hard (the original had no slacks).
//!
//! The model's acc2017 variant carries the generated code's L̇ artefact at exactly symmetric
//! states (§3.3: L̇ = 0 on a chord with an exactly zero component), which touches only the
//! very first linearisation, at the rest pose; with it the per-vertebra e_x come within 5 % and
//! the e_G within 0.3 % of the published ones (without it, e_G was up to 13 % off).

use std::time::Instant;

use nalgebra::DMatrix;
use ultraspine_core::{SpineModel, StateLayout, Task};

use crate::error::ControlError;
use crate::mpc::Layout;
use crate::policy::{Action, Diagnostics, Observation, SolveStatus, elapsed};
use crate::qp::{Assembly, QpSolver};
use crate::smoothing_mpc::SmoothingMpcConfig;

/// The original's finite-difference step for states and inputs.
const EPS: f64 = 1e-3;

pub(crate) struct Acc2017Lp {
    cfg: SmoothingMpcConfig,
    model: SpineModel,
    substeps: usize,
    index: StateLayout,
    u_lo: Vec<f64>,
    u_hi: Vec<f64>,
    u_prev: Vec<f64>,
    plan: Vec<Vec<f64>>,
    plan_used: usize,
    asm: Assembly,
    last_solution: Vec<f64>,
}

/// The linear model of one step, from central differences.
struct Model {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: Vec<f64>,
}

impl Acc2017Lp {
    pub fn new(task: &Task, cfg: SmoothingMpcConfig, u_lo: Vec<f64>, u_hi: Vec<f64>) -> Result<Self, ControlError> {
        let model = SpineModel::new(task.params().clone())?;
        Ok(Self {
            index: model.layout(),
            substeps: task.params().control_substeps as usize,
            model,
            cfg,
            u_lo,
            u_hi,
            u_prev: task.initial_rest_lengths().to_vec(),
            plan: Vec::new(),
            plan_used: 0,
            asm: Assembly::default(),
            last_solution: Vec::new(),
        })
    }

    pub fn restart(&mut self, task: &Task) {
        self.u_prev = task.initial_rest_lengths().to_vec();
        self.plan.clear();
        self.plan_used = 0;
    }

    pub fn last_solution(&self) -> &[f64] {
        &self.last_solution
    }

    fn step(&self, x: &[f64], u: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        self.model.integrate(&mut y, u, self.substeps);
        y
    }

    /// Central differences of the one-step map at (x, u), ε on every state and input.
    fn linearize(&self, x: &[f64], u: &[f64]) -> Model {
        let (ns, nu) = (x.len(), u.len());
        let mut a = DMatrix::<f64>::zeros(ns, ns);
        let mut b = DMatrix::<f64>::zeros(ns, nu);
        for j in 0..ns {
            let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
            xp[j] += EPS;
            xm[j] -= EPS;
            let (fp, fm) = (self.step(&xp, u), self.step(&xm, u));
            for i in 0..ns {
                a[(i, j)] = (fp[i] - fm[i]) / (2.0 * EPS);
            }
        }
        for j in 0..nu {
            let (mut up, mut um) = (u.to_vec(), u.to_vec());
            up[j] += EPS;
            um[j] -= EPS;
            let (fp, fm) = (self.step(x, &up), self.step(x, &um));
            for i in 0..ns {
                b[(i, j)] = (fp[i] - fm[i]) / (2.0 * EPS);
            }
        }
        let f0 = self.step(x, u);
        let c = (0..ns)
            .map(|i| {
                let ax: f64 = (0..ns).map(|j| a[(i, j)] * x[j]).sum();
                let bu: f64 = (0..nu).map(|j| b[(i, j)] * u[j]).sum();
                f0[i] - ax - bu
            })
            .collect();
        Model { a, b, c }
    }

    /// The tracked coordinates (positions, then angles, of every vertebra) with their base
    /// weight.
    fn tracked(&self) -> Vec<(usize, f64)> {
        let ix = self.index;
        (0..ix.vertebrae())
            .flat_map(|b| {
                ix.positions(b)
                    .map(|i| (i, self.cfg.position_weight))
                    .chain(ix.angles(b).map(|i| (i, self.cfg.angle_weight)))
            })
            .collect()
    }

    /// Assemble the LP of horizon `h` (h − 1 inputs) at x0.
    fn assemble(&mut self, m: &Model, x0: &[f64], task: &Task, t: usize, h: usize) -> Layout {
        let cfg = self.cfg;
        let ns = x0.len();
        let nu = self.u_prev.len();
        let l = Layout { ns, nu, n: h - 1 };
        let tracked = self.tracked();
        let nt = tracked.len();
        // Extras: tracking epigraphs e(k, i), smoothing epigraphs d(k, i) for the states
        // s_{k+1}, k = 1..n, then τ_k (k = 2..n) of ‖u_k − u_{k−1}‖∞.
        let e = |k: usize, i: usize| l.n_core() + (k - 1) * nt + i;
        let d = |k: usize, i: usize| l.n_core() + l.n * nt + (k - 1) * nt + i;
        let tau = |k: usize| l.n_core() + 2 * l.n * nt + (k - 2);
        let n_vars = l.n_core() + 2 * l.n * nt + l.n.saturating_sub(1);
        let asm = &mut self.asm;
        asm.reset(n_vars, l.n_dynamics_rows());
        let hp = i32::try_from(h).unwrap_or(i32::MAX);
        let big = cfg
            .position_weight
            .max(cfg.angle_weight)
            .max(cfg.state_change_weight)
            .powi(hp)
            .max(cfg.input_change_weight);
        for k in 1..=l.n {
            // State s_{k+1} of the original's numbering: weight exponent k + 1.
            let kp = i32::try_from(k + 1).unwrap_or(i32::MAX);
            for (ti, &(_, w)) in tracked.iter().enumerate() {
                asm.q[e(k, ti)] = w.powi(kp) / big;
                asm.q[d(k, ti)] = cfg.state_change_weight.powi(kp) / big;
            }
        }
        for k in 2..=l.n {
            asm.q[tau(k)] = cfg.input_change_weight / big;
        }
        // C2: x_{k} − A x_{k−1} − B u_{k−1} = c (x_0 = x0 on the right-hand side).
        for k in 0..l.n {
            for i in 0..ns {
                let row = k * ns + i;
                asm.eq(row, l.x(k + 1, i), 1.0);
                if k == 0 {
                    let ax0: f64 = (0..ns).map(|j| m.a[(i, j)] * x0[j]).sum();
                    asm.b[row] = m.c[i] + ax0;
                } else {
                    for j in 0..ns {
                        if m.a[(i, j)] != 0.0 {
                            asm.eq(row, l.x(k, j), -m.a[(i, j)]);
                        }
                    }
                    asm.b[row] = m.c[i];
                }
                for j in 0..nu {
                    if m.b[(i, j)] != 0.0 {
                        asm.eq(row, l.u(k, j), -m.b[(i, j)]);
                    }
                }
            }
        }
        // Objective epigraphs: |s − r| ≤ e, |s_k − s_{k−1}| ≤ d.
        for k in 1..=l.n {
            let r = task.reference().state(t + k);
            for (ti, &(i, _)) in tracked.iter().enumerate() {
                asm.ineq(&[(l.x(k, i), 1.0), (e(k, ti), -1.0)], r[i]);
                asm.ineq(&[(l.x(k, i), -1.0), (e(k, ti), -1.0)], -r[i]);
                if k == 1 {
                    asm.ineq(&[(l.x(k, i), 1.0), (d(k, ti), -1.0)], x0[i]);
                    asm.ineq(&[(l.x(k, i), -1.0), (d(k, ti), -1.0)], -x0[i]);
                } else {
                    asm.ineq(&[(l.x(k, i), 1.0), (l.x(k - 1, i), -1.0), (d(k, ti), -1.0)], 0.0);
                    asm.ineq(&[(l.x(k, i), -1.0), (l.x(k - 1, i), 1.0), (d(k, ti), -1.0)], 0.0);
                }
            }
        }
        // C3 and C1.
        for k in 0..l.n {
            for j in 0..nu {
                asm.ineq(&[(l.u(k, j), 1.0)], self.u_hi[j]);
                asm.ineq(&[(l.u(k, j), -1.0)], -self.u_lo[j]);
            }
        }
        for j in 0..nu {
            asm.ineq(&[(l.u(0, j), 1.0)], self.u_prev[j] + cfg.input_step_limit);
            asm.ineq(&[(l.u(0, j), -1.0)], -self.u_prev[j] + cfg.input_step_limit);
        }
        // C4 (u_k of the original is stage k − 1 here).
        for k in 1..l.n {
            let lim = if k + 1 == l.n {
                cfg.final_input_spread_limit
            } else {
                cfg.input_spread_limit
            };
            for j in 0..nu {
                asm.ineq(&[(l.u(k, j), 1.0), (l.u(0, j), -1.0)], lim);
                asm.ineq(&[(l.u(k, j), -1.0), (l.u(0, j), 1.0)], lim);
            }
        }
        // Input-change epigraphs.
        for k in 2..=l.n {
            for j in 0..nu {
                asm.ineq(&[(l.u(k - 1, j), 1.0), (l.u(k - 2, j), -1.0), (tau(k), -1.0)], 0.0);
                asm.ineq(&[(l.u(k - 1, j), -1.0), (l.u(k - 2, j), 1.0), (tau(k), -1.0)], 0.0);
            }
        }
        // C5: one ∞-norm over the positions and angles of each vertebra (m and rad mixed).
        let ix = self.index;
        for k in 1..=l.n {
            for b in 0..ix.vertebrae() {
                let lim = cfg.state_change_limit(b, ix.vertebrae());
                for i in ix.positions(b).chain(ix.angles(b)) {
                    if k == 1 {
                        asm.ineq(&[(l.x(1, i), 1.0)], x0[i] + lim);
                        asm.ineq(&[(l.x(1, i), -1.0)], -x0[i] + lim);
                    } else {
                        asm.ineq(&[(l.x(k, i), 1.0), (l.x(k - 1, i), -1.0)], lim);
                        asm.ineq(&[(l.x(k, i), -1.0), (l.x(k - 1, i), 1.0)], lim);
                    }
                }
            }
        }
        // C6: z_{b−1} + gap ≤ z_b between moving vertebrae (not against the fixed one).
        for k in 1..=l.n {
            for b in 1..ix.vertebrae() {
                asm.ineq(
                    &[(l.x(k, ix.height(b - 1)), 1.0), (l.x(k, ix.height(b)), -1.0)],
                    -cfg.collision_gap,
                );
            }
        }
        l
    }

    pub fn act(&mut self, obs: &Observation<'_>, t0: Instant) -> Result<Action, ControlError> {
        if obs.step == 0 {
            self.restart(obs.task);
        }
        let len = obs.task.reference().len();
        let h = self.cfg.horizon.min(len.saturating_sub(obs.step)).max(2);
        let m = self.linearize(obs.state, &self.u_prev);
        let finite = m.a.iter().chain(m.b.iter()).chain(m.c.iter()).all(|v| v.is_finite());
        let mut info = None;
        let mut solved = false;
        let mut layout = None;
        if finite {
            let l = self.assemble(&m, obs.state, obs.task, obs.step, h);
            // The horizon shrinks at the end: a fresh solver per step (its setup is a small
            // part of the solve).
            let mut qp = QpSolver::new(&self.asm, &self.cfg.solver)?;
            let i = qp.solve();
            solved = i.status.is_usable() && qp.x().iter().all(|v| v.is_finite());
            if solved {
                self.last_solution = qp.x().to_vec();
                layout = Some(l);
            }
            info = Some(i);
        }
        let u = match (solved, layout) {
            (true, Some(l)) => {
                let x = &self.last_solution;
                self.plan = (0..l.n).map(|k| (0..l.nu).map(|j| x[l.u(k, j)]).collect()).collect();
                self.plan_used = 1;
                self.plan[0].clone()
            }
            _ if self.plan_used < self.plan.len() => {
                self.plan_used += 1;
                self.plan[self.plan_used - 1].clone()
            }
            _ => self.u_prev.clone(),
        };
        // Round-off of the interior point: keep the box exactly.
        let u: Vec<f64> = u
            .iter()
            .enumerate()
            .map(|(j, &v)| v.clamp(self.u_lo[j], self.u_hi[j]))
            .collect();
        self.u_prev.clone_from(&u);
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
