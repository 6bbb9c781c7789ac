//! Inverse statics: the rest lengths that hold a pose in static equilibrium.
//!
//! At zero velocity the physical model is in equilibrium when, for every moving vertebra,
//! `Σ_c T_c G_c = g`, with `G_c` the generalised force of a unit tension in cable c (unit
//! direction, both ends) and `g = m g Σ_j J_jᵀ e_z` the generalised weight. With tensions
//! bounded below by `T_min` (and above so every rest length stays positive), the QP
//!
//! `min Σ T_c²  s.t.  G T = g,  T_min ≤ T_c ≤ k (L_c − L0_min)`
//!
//! is solved with clarabel, then polished on its active set by a least-norm solve, so the
//! equilibrium holds to rounding (accelerations ≈ 1e-12) rather than to the solver tolerance.
//! The rest lengths follow as `L0_c = L_c − T_c / k`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

use crate::error::SpineError;
use crate::model::{MAX_CABLES, SpineModel};

/// Options of the inverse statics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticsOptions {
    /// Smallest tension allowed in any cable, N. Default 5 (the original's pretension).
    pub min_tension: f64,
    /// Smallest rest length allowed, m. Default 1e-3.
    pub min_rest_length: f64,
}

impl Default for StaticsOptions {
    fn default() -> Self {
        Self {
            min_tension: 5.0,
            min_rest_length: 1e-3,
        }
    }
}

impl StaticsOptions {
    /// Check the options.
    pub fn validate(&self) -> Result<(), SpineError> {
        for (field, v) in [
            ("min_tension", self.min_tension),
            ("min_rest_length", self.min_rest_length),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SpineError::InvalidParameter {
                    field: field.into(),
                    message: format!("must be finite and >= 0, got {v}"),
                });
            }
        }
        Ok(())
    }
}

/// An equilibrium found by [`SpineModel::inverse_statics`].
#[derive(Clone, Debug, PartialEq)]
pub struct StaticSolution {
    /// Rest lengths, m, in input order.
    pub rest_lengths: Vec<f64>,
    /// Tensions at equilibrium, N.
    pub tensions: Vec<f64>,
    /// Largest |G T − g| of the returned tensions (N or N m).
    pub residual: f64,
}

impl SpineModel {
    /// The equilibrium matrix `G` (generalised forces of unit tensions, rows = dof of every
    /// moving vertebra, columns = cables) and the generalised weight `g`, at the pose of `x`
    /// (velocities ignored), for the physical cable law.
    pub fn equilibrium_system(&self, x: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let d = self.dof();
        let n = self.n_bodies();
        let nc = self.n_cables();
        let mut x0 = x.to_vec();
        for b in 0..n {
            x0[self.layout().velocities(b)].fill(0.0);
        }
        let mut g_mat = DMatrix::zeros(d * n, nc);
        // Column c: the generalised force of a unit tension in cable c, from the geometry.
        let nodes = self.body_nodes();
        let positions = self.node_positions(&x0);
        for (c, cable) in self.params().cables.iter().enumerate() {
            let rl = positions[cable.lower.body][cable.lower.node];
            let ru = positions[cable.upper.body][cable.upper.node];
            let dvec = [ru[0] - rl[0], ru[1] - rl[1], ru[2] - rl[2]];
            let len = (dvec[0] * dvec[0] + dvec[1] * dvec[1] + dvec[2] * dvec[2]).sqrt();
            let unit = [dvec[0] / len, dvec[1] / len, dvec[2] / len];
            // Unit tension: −unit on the upper node, +unit on the lower node.
            for (body, node, sign) in [
                (cable.upper.body, cable.upper.node, -1.0),
                (cable.lower.body, cable.lower.node, 1.0),
            ] {
                if body == 0 {
                    continue;
                }
                let f = [sign * unit[0], sign * unit[1], sign * unit[2]];
                let q = self.generalized_force(&x0, body - 1, &nodes[node], &f);
                for i in 0..d {
                    g_mat[(d * (body - 1) + i, c)] += q[i];
                }
            }
        }
        let mut weight = DVector::zeros(d * n);
        let mg = self.params().node_mass * self.params().gravity;
        for b in 0..n {
            for t in nodes {
                let q = self.generalized_force(&x0, b, t, &[0.0, 0.0, mg]);
                for i in 0..d {
                    weight[d * b + i] += q[i];
                }
            }
        }
        (g_mat, weight)
    }

    /// `J_jᵀ f` for a force `f` on body-frame point `t` of moving body `b` (0-based).
    fn generalized_force(&self, x: &[f64], b: usize, t: &[f64; 3], f: &[f64; 3]) -> [f64; 6] {
        // J columns by exact differentiation of the node position (forward-mode, one lane per dof).
        use crate::scalar::{Dual, Real};
        let d = self.dof();
        let mut xd = [Dual::<6>::cst(0.0); crate::model::MAX_STATES];
        for (i, v) in x.iter().enumerate() {
            xd[i] = Dual::cst(*v);
        }
        for (i, k) in self.layout().coordinates(b).enumerate() {
            xd[k] = Dual::seeded(x[k], i);
        }
        let positions = self.node_positions_generic(&xd[..x.len()], b + 1, t);
        let mut q = [0.0; 6];
        for i in 0..d {
            q[i] = positions[0].d[i] * f[0] + positions[1].d[i] * f[1] + positions[2].d[i] * f[2];
        }
        q
    }

    /// Inverse statics at the pose of `x` (velocities ignored) for the physical cable law.
    /// For legacy models the result is still the physical equilibrium (as the original's
    /// inverse statics was; see original-model.md §4.3).
    pub fn inverse_statics(&self, x: &[f64], options: &StaticsOptions) -> Result<StaticSolution, SpineError> {
        options.validate()?;
        self.check_state(x)?;
        let (g_mat, weight) = self.equilibrium_system(x);
        let nc = self.n_cables();
        let neq = g_mat.nrows();
        let k = self.params().stiffness;
        let mut lengths = [0.0; MAX_CABLES];
        self.cable_lengths(x, &mut lengths[..nc]);
        let infeasible = |status: String| SpineError::InfeasiblePose {
            pose: 0,
            min_tension: options.min_tension,
            status,
        };
        if k <= 0.0 {
            return Err(infeasible("zero stiffness: no rest length gives a tension".into()));
        }
        let upper: Vec<f64> = (0..nc).map(|c| k * (lengths[c] - options.min_rest_length)).collect();
        if let Some(c) = (0..nc).find(|&c| upper[c] < options.min_tension) {
            return Err(infeasible(format!(
                "cable {c} is too short to carry the minimum tension"
            )));
        }
        // Constraint rows: G T = g (zero cone), −T ≤ −T_min, T ≤ T_max (nonnegative cone).
        let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
        for c in 0..nc {
            for r in 0..neq {
                if g_mat[(r, c)] != 0.0 {
                    rows.push(r);
                    cols.push(c);
                    vals.push(g_mat[(r, c)]);
                }
            }
            rows.push(neq + c);
            cols.push(c);
            vals.push(-1.0);
            rows.push(neq + nc + c);
            cols.push(c);
            vals.push(1.0);
        }
        let a = CscMatrix::new_from_triplets(neq + 2 * nc, nc, rows, cols, vals);
        let mut b: Vec<f64> = weight.iter().copied().collect();
        b.extend(std::iter::repeat_n(-options.min_tension, nc));
        b.extend(upper.iter().copied());
        let p = CscMatrix::new_from_triplets(nc, nc, (0..nc).collect(), (0..nc).collect(), vec![2.0; nc]);
        let q = vec![0.0; nc];
        let cones = [SupportedConeT::ZeroConeT(neq), SupportedConeT::NonnegativeConeT(2 * nc)];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(200)
            .tol_gap_abs(1e-10)
            .tol_gap_rel(1e-10)
            .tol_feas(1e-10)
            .build()
            .map_err(|e| infeasible(format!("solver settings: {e}")))?;
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
            .map_err(|e| infeasible(format!("solver setup: {e}")))?;
        solver.solve();
        let status = solver.solution.status;
        if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            return Err(infeasible(format!("{status:?}")));
        }
        let t_qp: Vec<f64> = solver.solution.x.clone();
        let tensions = polish(&g_mat, &weight, &t_qp, options.min_tension, &upper).unwrap_or(t_qp);
        let t_vec = DVector::from_column_slice(&tensions);
        let residual = (&g_mat * &t_vec - &weight).amax();
        let rest_lengths = (0..nc).map(|c| lengths[c] - tensions[c] / k).collect();
        Ok(StaticSolution {
            rest_lengths,
            tensions,
            residual,
        })
    }

    /// Inverse statics along a sequence of states; an infeasible one is reported by index.
    pub fn inverse_statics_along(
        &self,
        states: &[Vec<f64>],
        options: &StaticsOptions,
    ) -> Result<Vec<StaticSolution>, SpineError> {
        states
            .iter()
            .enumerate()
            .map(|(i, x)| {
                self.inverse_statics(x, options).map_err(|e| match e {
                    SpineError::InfeasiblePose {
                        min_tension, status, ..
                    } => SpineError::InfeasiblePose {
                        pose: i,
                        min_tension,
                        status,
                    },
                    other => other,
                })
            })
            .collect()
    }
}

/// Re-solve the QP on the active set found by the interior-point solver: bounds within 1e-7
/// of active are fixed, the rest is the least-norm solution of the equalities
/// ([`least_norm_solution`]). Returns `None`
/// when the polished point leaves the bounds (then the solver's point is kept).
fn polish(g_mat: &DMatrix<f64>, weight: &DVector<f64>, t: &[f64], t_min: f64, t_max: &[f64]) -> Option<Vec<f64>> {
    let nc = t.len();
    let tol = 1e-7 * (1.0 + t_min.abs());
    let fixed: Vec<Option<f64>> = (0..nc)
        .map(|c| {
            if t[c] - t_min < tol {
                Some(t_min)
            } else if t_max[c] - t[c] < tol {
                Some(t_max[c])
            } else {
                None
            }
        })
        .collect();
    let free: Vec<usize> = (0..nc).filter(|&c| fixed[c].is_none()).collect();
    let mut rhs = weight.clone();
    for c in 0..nc {
        if let Some(v) = fixed[c] {
            rhs -= g_mat.column(c) * v;
        }
    }
    let mut out: Vec<f64> = fixed.iter().map(|f| f.unwrap_or(0.0)).collect();
    if !free.is_empty() {
        let g_free = DMatrix::from_fn(g_mat.nrows(), free.len(), |r, j| g_mat[(r, free[j])]);
        let t_free = least_norm_solution(&g_free, &rhs)?;
        for (j, &c) in free.iter().enumerate() {
            out[c] = t_free[j];
        }
    }
    let ok_bounds = (0..nc).all(|c| out[c] >= t_min - 1e-9 && out[c] <= t_max[c] + 1e-9);
    let residual = (g_mat * DVector::from_column_slice(&out) - weight).amax();
    let qp_residual = (g_mat * DVector::from_column_slice(t) - weight).amax();
    (ok_bounds && residual <= qp_residual.max(1e-12)).then_some(out)
}

/// The least-norm least-squares solution of `a t = b`, by Householder QR: `None` when `a` is
/// rank-deficient (a diagonal entry of R at or below 1e-12 of the largest).
///
/// Why not nalgebra's `pseudo_inverse`: its SVD calls the platform libm's `hypot`, whose
/// results depend on the glibc version (see [`crate::math`]); Householder reflections need
/// only square roots and IEEE arithmetic. On a full-rank `a` the two are the same solution,
/// to rounding.
pub(crate) fn least_norm_solution(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let full_rank = |r: &DMatrix<f64>| {
        let diag = r.diagonal().map(f64::abs);
        let largest = diag.max();
        largest > 0.0 && diag.iter().all(|&d| d > 1e-12 * largest)
    };
    if a.ncols() >= a.nrows() {
        // Underdetermined or square: a = Rᵀ Qᵀ from the QR of aᵀ, so t = Q R⁻ᵀ b is the
        // solution in the row space of a, the least-norm one.
        let qr = a.transpose().qr();
        let r = qr.r();
        if !full_rank(&r) {
            return None;
        }
        let y = r.transpose().solve_lower_triangular(b)?;
        Some(qr.q() * y)
    } else {
        // Overdetermined: the least-squares solution R⁻¹ Qᵀ b.
        let qr = a.clone().qr();
        let r = qr.r();
        if !full_rank(&r) {
            return None;
        }
        r.solve_upper_triangular(&(qr.q().transpose() * b))
    }
}

#[cfg(test)]
mod least_norm_tests {
    use super::*;

    /// A deterministic matrix with entries in (−1, 1).
    fn matrix(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        DMatrix::from_fn(rows, cols, |_, _| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
    }

    #[test]
    fn the_qr_solution_is_the_pseudo_inverse_one_on_full_rank_systems() {
        for (rows, cols, seed) in [(6, 16, 1), (3, 4, 2), (12, 32, 3), (5, 5, 4), (9, 4, 5)] {
            let a = matrix(rows, cols, seed);
            let b = matrix(rows, 1, seed + 100).column(0).into_owned();
            let t = least_norm_solution(&a, &b).expect("full rank");
            let reference = a.clone().pseudo_inverse(1e-12).unwrap() * &b;
            let err = (&t - &reference).amax() / reference.amax();
            assert!(err < 1e-12, "{rows}x{cols}: {err:e}");
        }
    }

    #[test]
    fn an_underdetermined_solution_solves_the_system_with_the_least_norm() {
        let a = matrix(6, 16, 7);
        let b = matrix(6, 1, 8).column(0).into_owned();
        let t = least_norm_solution(&a, &b).unwrap();
        assert!((&a * &t - &b).amax() < 1e-13);
        // Any other solution t + z (z in the null space) is longer: t is orthogonal to it.
        let z = matrix(16, 1, 9).column(0).into_owned();
        let z_null = &z - a.transpose() * least_norm_solution(&(&a * a.transpose()), &(&a * &z)).unwrap();
        assert!((&a * &z_null).amax() < 1e-12);
        assert!(t.dot(&z_null).abs() < 1e-12 * t.norm() * z_null.norm());
    }

    #[test]
    fn a_rank_deficient_system_is_refused() {
        let mut a = matrix(4, 8, 10);
        let row = a.row(0).into_owned();
        a.set_row(3, &(row * 2.0));
        assert!(least_norm_solution(&a, &DVector::from_element(4, 1.0)).is_none());
        assert!(least_norm_solution(&DMatrix::zeros(3, 5), &DVector::from_element(3, 1.0)).is_none());
    }
}
