//! What both MPC policies share: the variable layout of the sparse horizon, the exact
//! linearisation, the affine dynamics rows, the input box, and the plan/fallback memory.

use nalgebra::DMatrix;
use ultraspine_core::{Linearization, SpineModel, StateLayout, Task};

use crate::error::ControlError;
use crate::policy::check_task_shape;
use crate::qp::Assembly;

/// Variable layout of a horizon of `n` stages, interleaved `[u_0, x_1, u_1, x_2, …, u_{N−1},
/// x_N]` (x_0 is the measured state, a parameter), followed by controller-specific extras.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    pub ns: usize,
    pub nu: usize,
    pub n: usize,
}

impl Layout {
    /// Index of input `j` of stage `k` (0 ≤ k < N).
    pub fn u(&self, k: usize, j: usize) -> usize {
        debug_assert!(k < self.n && j < self.nu);
        k * (self.nu + self.ns) + j
    }

    /// Index of state entry `i` at stage `k` (1 ≤ k ≤ N).
    pub fn x(&self, k: usize, i: usize) -> usize {
        debug_assert!(k >= 1 && k <= self.n && i < self.ns);
        (k - 1) * (self.nu + self.ns) + self.nu + i
    }

    /// Number of horizon variables (before the extras).
    pub fn n_core(&self) -> usize {
        self.n * (self.nu + self.ns)
    }

    /// Number of dynamics (equality) rows.
    pub fn n_dynamics_rows(&self) -> usize {
        self.n * self.ns
    }
}

/// The affine model x⁺ ≈ A x + B u + c of one control period, the prediction model of the
/// MPCs (built by them from the core's exact discrete Jacobian at (x_t, u_{t−1}), or given
/// from outside, e.g. from an FMU's directional derivatives, to
/// [`crate::ReferenceMpc::act_with_model`]).
#[derive(Clone, Debug, PartialEq)]
pub struct AffineModel {
    /// ∂x⁺/∂x, n_states × n_states.
    pub a: DMatrix<f64>,
    /// ∂x⁺/∂u, n_states × n_cables.
    pub b: DMatrix<f64>,
    /// The offset, n_states.
    pub c: Vec<f64>,
}

impl AffineModel {
    /// The model of a linearisation at (x̄, ū) given as the map's value x̄⁺ = F(x̄, ū) and its
    /// Jacobians A = ∂F/∂x, B = ∂F/∂u: c = x̄⁺ − A x̄ − B ū, in the same arithmetic (the same
    /// code) as the MPCs' own linearisation, so equal inputs give a bit-identical model.
    /// Every shape is checked (typed [`ControlError::Shape`] / [`ControlError::Dimension`],
    /// never a panic); values are checked by [`AffineModel::check`].
    pub fn from_linearization(lin: Linearization, x: &[f64], u: &[f64]) -> Result<Self, ControlError> {
        let (ns, nu) = (x.len(), u.len());
        check_len("value", ns, lin.value.len())?;
        check_shape("A", &lin.a, ns, ns)?;
        check_shape("B", &lin.b, ns, nu)?;
        let c = lin.offset(x, u);
        Ok(Self { a: lin.a, b: lin.b, c })
    }

    /// Check the shapes against `n_states` × `n_cables` and that every entry is finite.
    pub fn check(&self, n_states: usize, n_cables: usize) -> Result<(), ControlError> {
        check_shape("A", &self.a, n_states, n_states)?;
        check_shape("B", &self.b, n_states, n_cables)?;
        check_len("c", n_states, self.c.len())?;
        let bad = first_non_finite(&self.a)
            .map(|(i, j, v)| ("A", i, j, v))
            .or_else(|| first_non_finite(&self.b).map(|(i, j, v)| ("B", i, j, v)))
            .or_else(|| {
                self.c
                    .iter()
                    .position(|v| !v.is_finite())
                    .map(|i| ("c", i, 0, self.c[i]))
            });
        if let Some((what, row, col, value)) = bad {
            return Err(ControlError::NonFiniteModel { what, row, col, value });
        }
        Ok(())
    }

    /// Whether every entry is finite.
    pub(crate) fn is_finite(&self) -> bool {
        self.a
            .iter()
            .chain(self.b.iter())
            .chain(self.c.iter())
            .all(|v| v.is_finite())
    }
}

/// The first NaN or infinite entry in reading (row-major) order.
fn first_non_finite(m: &DMatrix<f64>) -> Option<(usize, usize, f64)> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| (i, j, m[(i, j)]))
        .find(|e| !e.2.is_finite())
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), ControlError> {
    if expected == got {
        Ok(())
    } else {
        Err(ControlError::Dimension { what, expected, got })
    }
}

fn check_shape(what: &'static str, m: &DMatrix<f64>, rows: usize, cols: usize) -> Result<(), ControlError> {
    if m.shape() == (rows, cols) {
        Ok(())
    } else {
        Err(ControlError::Shape {
            what,
            expected: (rows, cols),
            got: m.shape(),
        })
    }
}

/// Shared state of an MPC policy.
pub(crate) struct MpcCore {
    pub model: SpineModel,
    pub substeps: usize,
    pub layout: Layout,
    pub index: StateLayout,
    /// Per-cable input bounds.
    pub u_lo: Vec<f64>,
    pub u_hi: Vec<f64>,
    pub u_prev: Vec<f64>,
    /// The task's initial rest lengths (u_{−1} of a new episode).
    initial_u: Vec<f64>,
    /// Last accepted plan u_0..u_{N−1} and how many of its inputs were applied.
    plan: Vec<Vec<f64>>,
    plan_used: usize,
}

impl MpcCore {
    /// `nominal_box = Some((retraction, extension))`: also bound every rest length to
    /// [r0 − retraction, r0 + extension] (r0 the nominal rest length), intersected with
    /// [u_min, u_max].
    pub fn new(
        task: &Task,
        horizon: usize,
        u_min: f64,
        u_max: f64,
        nominal_box: Option<(f64, f64)>,
    ) -> Result<Self, ControlError> {
        if horizon == 0 {
            return Err(ControlError::InvalidConfig {
                field: "horizon".into(),
                message: "must be >= 1".into(),
            });
        }
        if !(u_min.is_finite() && u_max.is_finite() && u_min < u_max) {
            return Err(ControlError::InvalidConfig {
                field: "u_min/u_max".into(),
                message: format!("need finite u_min < u_max, got [{u_min}, {u_max}]"),
            });
        }
        if task.params().variant == ultraspine_core::Variant::Physical && u_min <= 0.0 {
            return Err(ControlError::InvalidConfig {
                field: "u_min".into(),
                message: format!("the physical variant needs rest lengths > 0, got u_min = {u_min}"),
            });
        }
        let model = SpineModel::new(task.params().clone())?;
        let (u_lo, u_hi): (Vec<f64>, Vec<f64>) = match nominal_box {
            None => (vec![u_min; model.n_cables()], vec![u_max; model.n_cables()]),
            Some((d, e)) => {
                if !(d.is_finite() && e.is_finite() && d + e > 0.0) {
                    return Err(ControlError::InvalidConfig {
                        field: "nominal_box".into(),
                        message: format!("need finite retraction + extension > 0, got ({d}, {e})"),
                    });
                }
                task.params()
                    .nominal_rest_lengths()
                    .iter()
                    .map(|&r0| ((r0 - d).max(u_min), (r0 + e).min(u_max)))
                    .unzip()
            }
        };
        if let Some(j) = (0..u_lo.len()).find(|&j| u_lo[j] >= u_hi[j]) {
            return Err(ControlError::InvalidConfig {
                field: "u_min/u_max".into(),
                message: format!("cable {j} has an empty input box [{}, {}]", u_lo[j], u_hi[j]),
            });
        }
        let layout = Layout {
            ns: model.n_states(),
            nu: model.n_cables(),
            n: horizon,
        };
        Ok(Self {
            index: model.layout(),
            substeps: task.params().control_substeps as usize,
            layout,
            u_lo,
            u_hi,
            u_prev: task.initial_rest_lengths().to_vec(),
            initial_u: task.initial_rest_lengths().to_vec(),
            plan: Vec::new(),
            plan_used: 0,
            model,
        })
    }

    pub fn check_task(&self, task: &Task) -> Result<(), ControlError> {
        check_task_shape(task, self.layout.ns, self.layout.nu)
    }

    /// Forget the episode: last input = the task's initial rest lengths, no plan.
    pub fn restart(&mut self, task: &Task) {
        self.u_prev = task.initial_rest_lengths().to_vec();
        self.plan.clear();
        self.plan_used = 0;
    }

    /// Forget the episode (the task it was built for): last input = its initial rest lengths.
    pub fn reset(&mut self) {
        self.u_prev.clone_from(&self.initial_u);
        self.plan.clear();
        self.plan_used = 0;
    }

    /// Exact linearisation of one control period at (x, u_prev).
    pub fn linearize(&self, x: &[f64]) -> AffineModel {
        self.linearize_at(x, &self.u_prev)
    }

    /// Exact linearisation of one control period at (x, u).
    pub fn linearize_at(&self, x: &[f64], u: &[f64]) -> AffineModel {
        let lin = self.model.discrete_jacobian(x, u, self.substeps);
        let c = lin.offset(x, u);
        AffineModel { a: lin.a, b: lin.b, c }
    }

    /// The dynamics rows x_{k+1} − A x_k − B u_k = c (k = 0: A x_0 moves to the right-hand
    /// side). Every entry of A and B is written, zeros included, so the pattern is fixed.
    pub fn push_dynamics(&self, asm: &mut Assembly, m: &AffineModel, x0: &[f64]) {
        let l = self.layout;
        for k in 0..l.n {
            for i in 0..l.ns {
                let row = k * l.ns + i;
                asm.eq(row, l.x(k + 1, i), 1.0);
                if k == 0 {
                    let mut ax0 = 0.0;
                    for j in 0..l.ns {
                        ax0 += m.a[(i, j)] * x0[j];
                    }
                    asm.b[row] = m.c[i] + ax0;
                } else {
                    for j in 0..l.ns {
                        asm.eq(row, l.x(k, j), -m.a[(i, j)]);
                    }
                    asm.b[row] = m.c[i];
                }
                for j in 0..l.nu {
                    asm.eq(row, l.u(k, j), -m.b[(i, j)]);
                }
            }
        }
    }

    /// Upper bounds that keep every cable taut at the measured state x_t: the tension
    /// k (L − u) + c L̇ stays at least `min_tension` for u ≤ L + (c/k) L̇ − min_tension/k. The
    /// linearisation only sees taut cables (a slack cable's column of B is zero, so its input
    /// would be free in the QP); the bound is kept ≥ `floor` (e.g. u_{t−1} − w1), so it never
    /// makes the QP infeasible by itself, and inside the configured box.
    pub fn taut_bounds(&self, x: &[f64], min_tension: f64, floor: &[f64]) -> Vec<f64> {
        let nu = self.layout.nu;
        let mut len = vec![0.0; nu];
        let mut rate = vec![0.0; nu];
        self.model.cable_lengths(x, &mut len);
        self.model.cable_length_rates(x, &mut rate);
        let p = self.model.params();
        (0..nu)
            .map(|j| {
                let taut = len[j] + p.damping / p.stiffness * rate[j] - min_tension / p.stiffness;
                taut.max(floor[j]).min(self.u_hi[j]).max(self.u_lo[j])
            })
            .collect()
    }

    /// The input box u_lo ≤ u_k ≤ u_hi for every stage (`hi` replaces u_hi if given).
    pub fn push_input_box(&self, asm: &mut Assembly, hi: Option<&[f64]>) {
        let l = self.layout;
        let hi = hi.unwrap_or(&self.u_hi);
        for k in 0..l.n {
            for j in 0..l.nu {
                asm.ineq(&[(l.u(k, j), 1.0)], hi[j]);
                asm.ineq(&[(l.u(k, j), -1.0)], -self.u_lo[j]);
            }
        }
    }

    /// Inputs u_0..u_{N−1} and predicted states x_1..x_N of a QP solution vector.
    pub fn split_plan(&self, x: &[f64]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let l = self.layout;
        let u = (0..l.n).map(|k| (0..l.nu).map(|j| x[l.u(k, j)]).collect()).collect();
        let s = (1..=l.n).map(|k| (0..l.ns).map(|i| x[l.x(k, i)]).collect()).collect();
        (u, s)
    }

    fn clamp(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .enumerate()
            .map(|(j, &v)| v.clamp(self.u_lo[j], self.u_hi[j]))
            .collect()
    }

    /// Accept a solved plan: store it, return u_0 (clamped to the box against round-off).
    pub fn accept(&mut self, x: &[f64]) -> Vec<f64> {
        let l = self.layout;
        self.plan = (0..l.n).map(|k| (0..l.nu).map(|j| x[l.u(k, j)]).collect()).collect();
        self.plan_used = 1;
        let u = self.clamp(&self.plan[0]);
        self.u_prev.clone_from(&u);
        u
    }

    /// The fallback when the QP was not solved: the next input of the previous plan if one is
    /// left, else hold the last input.
    pub fn fallback(&mut self) -> Vec<f64> {
        let u = if self.plan_used < self.plan.len() {
            let u = self.plan[self.plan_used].clone();
            self.plan_used += 1;
            u
        } else {
            self.u_prev.clone()
        };
        let u = self.clamp(&u);
        self.u_prev.clone_from(&u);
        u
    }
}
