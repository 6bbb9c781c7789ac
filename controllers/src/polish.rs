//! Active-set polish of an interior-point solution (as OSQP's `polish`; issue 11).
//!
//! An interior point stops at a tolerance, and where the objective is only weakly curved its
//! iterate can be far from the optimum (the smoothing MPC's inputs that hardly move the
//! weighted states are held only by the tiny regulariser ε: a dual residual r leaves them
//! r / (2 ε · cost_scale) off, measured up to 1.2e-4 m at tolerance 1e-8). The interior
//! point's slacks s and multipliers z do tell which inequality rows are active at the
//! optimum (z_i > s_i). With those rows held as equalities the optimum solves one linear
//! (KKT) system,
//!
//! ```text
//! [ P  A_actᵀ ] [x]   [ −q    ]
//! [ A_act  0  ] [y] = [ b_act ],
//! ```
//!
//! factorised here quasi-definite (+δ on the primal, −δ on the dual block, clarabel's QDLDL
//! with AMD ordering) and solved to round-off by iterative refinement against the
//! unregularised system, starting from the interior point (see [`solve_kkt`]). A variable
//! without curvature that no active row touches (the smoothing MPC's epigraph variables τ_k,
//! whose rows have multipliers of ~1e-10, below any stopping tolerance) would leave the
//! system singular: the row of its column closest to active joins the set. The point is the
//! QP's optimum if it is primal feasible and the multipliers of its active inequality rows are
//! ≥ 0 (both within [`PRIMAL_TOL`], [`DUAL_TOL`]); otherwise the violated rows join the active
//! set, the row with the most negative multiplier leaves it, and the system is solved again,
//! up to [`MAX_ROUNDS`] times. If no round passes, the polish is refused and the caller keeps
//! the interior point. Measured on `bend3d-paper` (n = 3, 79 steps): 73 steps pass in the
//! first round, the rest in two or three; none refused.
//!
//! Everything runs in a fixed order on the same data (no hashing, no threads), so the result
//! is bit-identical across runs.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

/// Quasi-definite regularisation of the factorised KKT system (removed by the refinement).
/// Small against the smallest curvature that matters (2 ε · `cost_scale` = 2e-2 on the
/// smoothing MPC's inputs), so the refinement contracts by ~δ / 2e-2 per step.
const DELTA: f64 = 1e-9;
/// Iterative-refinement steps at most per round (it stops earlier at round-off).
const REFINE_STEPS: usize = 20;
/// Active-set rounds at most.
pub(crate) const MAX_ROUNDS: u32 = 5;
/// Largest accepted violation of a row, in its units (for the smoothing MPC's scaled QP: m,
/// rad, or slack units).
pub(crate) const PRIMAL_TOL: f64 = 1e-9;
/// Most negative accepted multiplier of an active inequality row (in cost units per row
/// unit). A multiplier y of a wrongly held row moves the smoothing MPC's inputs by about
/// y / (2 ε · `cost_scale`) = 5e-8 m at most, far inside the 1e-6 m it must reach.
pub(crate) const DUAL_TOL: f64 = 1e-9;

/// A borrowed CSC matrix.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CscRef<'a> {
    pub n_rows: usize,
    pub n_cols: usize,
    pub colptr: &'a [usize],
    pub rowval: &'a [usize],
    pub vals: &'a [f64],
}

impl<'a> CscRef<'a> {
    #[cfg(test)]
    pub fn of(m: &'a CscMatrix<f64>) -> Self {
        Self {
            n_rows: m.m,
            n_cols: m.n,
            colptr: &m.colptr,
            rowval: &m.rowval,
            vals: &m.nzval,
        }
    }

    fn col(&self, c: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        (self.colptr[c]..self.colptr[c + 1]).map(|k| (self.rowval[k], self.vals[k]))
    }
}

/// A QP in clarabel's form (min ½ xᵀPx + qᵀx s.t. Ax + s = b, s ∈ {0}^n_eq × ℝ₊^rest), P by
/// its upper triangle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct QpRef<'a> {
    pub p: CscRef<'a>,
    pub q: &'a [f64],
    pub a: CscRef<'a>,
    pub b: &'a [f64],
    pub n_eq: usize,
}

/// What the polish did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum PolishOutcome {
    /// The polished point passed the checks in round `rounds` (1 = the interior point's
    /// active set was right).
    Accepted { rounds: u32 },
    /// No round passed: the largest row violation and the most negative multiplier of the
    /// last round (or the factorisation failed: both NaN).
    Refused { violation: f64, min_multiplier: f64 },
}

/// A's rows (CSR) of a CSC matrix; columns ascending within a row.
struct Rows {
    ptr: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl Rows {
    fn of(a: &CscRef<'_>) -> Self {
        let mut ptr = vec![0usize; a.n_rows + 1];
        for &r in a.rowval {
            ptr[r + 1] += 1;
        }
        for r in 0..a.n_rows {
            ptr[r + 1] += ptr[r];
        }
        let mut next = ptr.clone();
        let mut col = vec![0usize; a.rowval.len()];
        let mut val = vec![0.0; a.rowval.len()];
        for c in 0..a.n_cols {
            for (r, v) in a.col(c) {
                col[next[r]] = c;
                val[next[r]] = v;
                next[r] += 1;
            }
        }
        Self { ptr, col, val }
    }

    fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        (self.ptr[r]..self.ptr[r + 1]).map(|k| (self.col[k], self.val[k]))
    }

    fn dot(&self, r: usize, x: &[f64]) -> f64 {
        self.row(r).map(|(c, v)| v * x[c]).sum()
    }
}

/// Polish the interior-point solution (x, s, z) of `qp`; on success the optimum is written to
/// `out` (length n), else `out` is left unchanged.
pub(crate) fn polish(qp: &QpRef<'_>, x: &[f64], s: &[f64], z: &[f64], out: &mut Vec<f64>) -> PolishOutcome {
    let n = qp.p.n_cols;
    let m = qp.b.len();
    let rows = Rows::of(&qp.a);
    let mut active: Vec<bool> = (0..m).map(|i| i < qp.n_eq || z[i] > s[i]).collect();
    pin_free_variables(qp, &rows, s, z, &mut active);
    let mut last = PolishOutcome::Refused {
        violation: f64::NAN,
        min_multiplier: f64::NAN,
    };
    for round in 1..=MAX_ROUNDS {
        let act: Vec<usize> = (0..m).filter(|&i| active[i]).collect();
        let Some(sol) = solve_kkt(qp, &rows, &act, x, z) else {
            return last;
        };
        let (xp, y) = sol.split_at(n);
        // Row violations (equality rows both ways) and the active rows' multipliers.
        let mut violation = 0.0f64;
        let mut min_multiplier = f64::INFINITY;
        // The active row with the most negative multiplier.
        let mut worst: Option<usize> = None;
        let mut changed = false;
        let mut k = 0;
        for i in 0..m {
            let r = rows.dot(i, xp) - qp.b[i];
            let is_active = active[i];
            let yi = if is_active {
                k += 1;
                y[k - 1]
            } else {
                0.0
            };
            if i < qp.n_eq {
                violation = violation.max(r.abs());
                continue;
            }
            violation = violation.max(r);
            if is_active {
                if yi < min_multiplier {
                    min_multiplier = yi;
                    worst = Some(i);
                }
            } else if r > PRIMAL_TOL {
                active[i] = true;
                changed = true;
            }
        }
        // Release one row at a time: rows with negative multipliers are often dependent on
        // each other (releasing them all at once released constraints that do bind).
        if min_multiplier < -DUAL_TOL
            && let Some(i) = worst
        {
            active[i] = false;
            changed = true;
        }
        if violation <= PRIMAL_TOL && min_multiplier >= -DUAL_TOL && xp.iter().all(|v| v.is_finite()) {
            out.clear();
            out.extend_from_slice(xp);
            return PolishOutcome::Accepted { rounds: round };
        }
        last = PolishOutcome::Refused {
            violation,
            min_multiplier,
        };
        if !changed {
            break;
        }
    }
    last
}

/// A variable without curvature (P_cc = 0) that no active row touches makes the KKT system
/// singular: activate the row of its column closest to active (largest z_i − s_i).
fn pin_free_variables(qp: &QpRef<'_>, rows: &Rows, s: &[f64], z: &[f64], active: &mut [bool]) {
    let n = qp.p.n_cols;
    let m = qp.b.len();
    let mut curved = vec![false; n];
    for c in 0..n {
        for (r, v) in qp.p.col(c) {
            if r == c && v != 0.0 {
                curved[c] = true;
            }
        }
    }
    let mut pinned = curved;
    for i in 0..m {
        if active[i] {
            for (c, v) in rows.row(i) {
                if v != 0.0 {
                    pinned[c] = true;
                }
            }
        }
    }
    // Best candidate row per unpinned column.
    let mut best: Vec<Option<(usize, f64)>> = vec![None; n];
    for i in qp.n_eq..m {
        if active[i] {
            continue;
        }
        let score = z[i] - s[i];
        for (c, v) in rows.row(i) {
            if v != 0.0 && !pinned[c] && best[c].is_none_or(|(_, b)| score > b) {
                best[c] = Some((i, score));
            }
        }
    }
    for c in 0..n {
        if !pinned[c]
            && let Some((i, _)) = best[c]
        {
            active[i] = true;
        }
    }
}

/// Solve the KKT system of `qp` with the rows `act` (ascending, equality rows included) held
/// as equalities, by refinement from the interior point (x, z); returns (x, y) stacked, or
/// None if the factorisation fails.
///
/// Starting from the interior point matters where the active rows are linearly dependent
/// (e.g. both epigraph rows of a zero input change): the multipliers are then not unique,
/// and the corrections, which lie in the range of the KKT matrix, keep the interior point's
/// nonnegative split instead of a minimum-norm one with negative entries.
fn solve_kkt(qp: &QpRef<'_>, rows: &Rows, act: &[usize], x: &[f64], z: &[f64]) -> Option<Vec<f64>> {
    let n = qp.p.n_cols;
    let nk = n + act.len();
    // Upper triangle of [P + δI, A_actᵀ; A_act, −δI], column by column, rows ascending.
    let mut colptr = Vec::with_capacity(nk + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for c in 0..n {
        let mut diag = DELTA;
        for (r, v) in qp.p.col(c) {
            if r < c {
                rowval.push(r);
                nzval.push(v);
            } else if r == c {
                diag += v;
            }
        }
        rowval.push(c);
        nzval.push(diag);
        colptr.push(rowval.len());
    }
    for (k, &i) in act.iter().enumerate() {
        for (c, v) in rows.row(i) {
            rowval.push(c);
            nzval.push(v);
        }
        rowval.push(n + k);
        nzval.push(-DELTA);
        colptr.push(rowval.len());
    }
    let kkt = CscMatrix::new(nk, nk, colptr, rowval, nzval);
    let signs: Vec<i8> = (0..nk).map(|i| if i < n { 1 } else { -1 }).collect();
    let settings = QDLDLSettingsBuilder::default().Dsigns(signs).build().ok()?;
    let mut f = QDLDLFactorisation::new(&kkt, Some(settings)).ok()?;
    let rhs: Vec<f64> = qp.q.iter().map(|q| -q).chain(act.iter().map(|&i| qp.b[i])).collect();
    let scale = rhs.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    let mut sol: Vec<f64> = x.iter().copied().chain(act.iter().map(|&i| z[i])).collect();
    // Iterative refinement against the unregularised system, kept while the residual falls.
    let mut res = vec![0.0; nk];
    let mut best = sol.clone();
    let mut best_norm = f64::INFINITY;
    for _ in 0..=REFINE_STEPS {
        residual(qp, rows, act, &rhs, &sol, &mut res);
        let norm = res.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // A NaN residual stops too.
        if norm.is_nan() || norm >= best_norm {
            break;
        }
        best_norm = norm;
        best.copy_from_slice(&sol);
        if norm <= 1e-15 * scale {
            break;
        }
        f.solve(&mut res);
        for (s, d) in sol.iter_mut().zip(&res) {
            *s += d;
        }
    }
    Some(best)
}

/// res = rhs − K (x, y) with K = [P, A_actᵀ; A_act, 0] (P symmetric from its upper triangle).
fn residual(qp: &QpRef<'_>, rows: &Rows, act: &[usize], rhs: &[f64], sol: &[f64], res: &mut [f64]) {
    let n = qp.p.n_cols;
    let (x, y) = sol.split_at(n);
    res.copy_from_slice(rhs);
    for c in 0..n {
        for (r, v) in qp.p.col(c) {
            res[r] -= v * x[c];
            if r != c {
                res[c] -= v * x[r];
            }
        }
    }
    for (k, &i) in act.iter().enumerate() {
        let mut ax = 0.0;
        for (c, v) in rows.row(i) {
            res[c] -= v * y[k];
            ax += v * x[c];
        }
        res[n + k] -= ax;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};

    /// A QP in clarabel's form, P given by its upper triangle as (row, col, value).
    struct Qp {
        p: CscMatrix<f64>,
        q: Vec<f64>,
        a: CscMatrix<f64>,
        b: Vec<f64>,
        n_eq: usize,
    }

    impl Qp {
        fn new(
            n: usize,
            p: &[(usize, usize, f64)],
            q: Vec<f64>,
            a: &[(usize, usize, f64)],
            b: Vec<f64>,
            n_eq: usize,
        ) -> Self {
            let tri = |t: &[(usize, usize, f64)], m: usize| {
                CscMatrix::new_from_triplets(
                    m,
                    n,
                    t.iter().map(|e| e.0).collect(),
                    t.iter().map(|e| e.1).collect(),
                    t.iter().map(|e| e.2).collect(),
                )
            };
            let m = b.len();
            Self {
                p: tri(p, n),
                q,
                a: tri(a, m),
                b,
                n_eq,
            }
        }

        fn view(&self) -> QpRef<'_> {
            QpRef {
                p: CscRef::of(&self.p),
                q: &self.q,
                a: CscRef::of(&self.a),
                b: &self.b,
                n_eq: self.n_eq,
            }
        }

        /// clarabel's (x, s, z) at tolerance `tol`.
        fn interior_point(&self, tol: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
            let cones = [
                SupportedConeT::ZeroConeT(self.n_eq),
                SupportedConeT::NonnegativeConeT(self.b.len() - self.n_eq),
            ];
            let settings = DefaultSettingsBuilder::default()
                .verbose(false)
                .tol_gap_abs(tol)
                .tol_gap_rel(tol)
                .tol_feas(tol)
                .build()
                .unwrap();
            let mut s = DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &cones, settings).unwrap();
            s.solve();
            (s.solution.x.clone(), s.solution.s.clone(), s.solution.z.clone())
        }
    }

    fn max_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn polish_reaches_the_known_optimum_from_a_loose_interior_point() {
        // min (x0 − 2)² + (x1 − 1)² + 1e-6 (x2 − 3)² + 1e-9 x3
        //   s.t. x2 = 0.5, x0 + x1 ≤ 1, −x0 ≤ 0, 0 ≤ x3 ≤ x0 (x3, priced at 1e-9 and without
        //   curvature, is like the smoothing MPC's epigraph variables: x3 ≥ 0 binds with a
        //   multiplier of 1e-9).
        // Optimum: x = (1, 0, 0.5, 0), the multiplier of x0 + x1 ≤ 1 is 2.
        let qp = Qp::new(
            4,
            &[(0, 0, 2.0), (1, 1, 2.0), (2, 2, 2e-6)],
            vec![-4.0, -2.0, -6e-6, 1e-9],
            &[
                (0, 2, 1.0),
                (1, 0, 1.0),
                (1, 1, 1.0),
                (2, 0, -1.0),
                (3, 3, -1.0),
                (4, 3, 1.0),
                (4, 0, -1.0),
            ],
            vec![0.5, 1.0, 0.0, 0.0, 0.0],
            1,
        );
        let optimum = [1.0, 0.0, 0.5, 0.0];
        let (x, s, z) = qp.interior_point(1e-4);
        let ip_error = max_diff(&x, &optimum);
        let mut out = Vec::new();
        let outcome = polish(&qp.view(), &x, &s, &z, &mut out);
        assert!(matches!(outcome, PolishOutcome::Accepted { .. }), "{outcome:?}");
        let error = max_diff(&out, &optimum);
        assert!(error <= 1e-14, "polished error {error:e} (interior point {ip_error:e})");
        assert!(
            ip_error > 1e-8,
            "the interior point at 1e-4 is already exact: {ip_error:e}"
        );
    }

    #[test]
    fn polish_releases_rows_with_negative_multipliers_and_is_refused_past_its_rounds() {
        // min Σ (x_i + 1)² s.t. x_i ≤ 0 (i < k): the optimum x = −1 has no active row.
        let run = |k: usize| {
            let p: Vec<_> = (0..k).map(|i| (i, i, 2.0)).collect();
            let a: Vec<_> = (0..k).map(|i| (i, i, 1.0)).collect();
            let qp = Qp::new(k, &p, vec![2.0; k], &a, vec![0.0; k], 0);
            // A wrong interior point claiming every row active (z > s): each round releases
            // the row with the most negative multiplier.
            let (x, s, z) = (vec![0.0; k], vec![0.0; k], vec![1.0; k]);
            let mut out = vec![7.0];
            let outcome = polish(&qp.view(), &x, &s, &z, &mut out);
            (outcome, out)
        };
        let k = MAX_ROUNDS as usize - 1;
        let (outcome, out) = run(k);
        assert_eq!(outcome, PolishOutcome::Accepted { rounds: MAX_ROUNDS });
        assert!(max_diff(&out, &vec![-1.0; k]) <= 1e-14, "{out:?}");
        // One row more than the rounds can release: refused, `out` left as it was.
        let (outcome, out) = run(MAX_ROUNDS as usize);
        match outcome {
            PolishOutcome::Refused { min_multiplier, .. } => assert!(min_multiplier < -1.0, "{outcome:?}"),
            PolishOutcome::Accepted { .. } => panic!("accepted: {outcome:?}"),
        }
        assert_eq!(out, vec![7.0]);
    }
}
