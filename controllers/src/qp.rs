//! Sparse QP assembly for clarabel with a fixed sparsity pattern.
//!
//! An MPC assembles its QP as triplets in the same order every step (explicit zeros
//! included), so the pattern computed at construction maps every triplet to its slot in the
//! CSC value array; each later step only scatters the new values and calls clarabel's
//! `update_P/q/A/b` (presolve off, no zero dropping, so updates are always accepted).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};

use crate::error::ControlError;
use crate::policy::SolveStatus;
use crate::polish::{CscRef, PolishOutcome, QpRef, polish};

/// Solver options shared by the MPC policies (the `[solver]` table of a configuration file).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverOptions {
    /// Interior-point iteration limit. Default 50 (these QPs need 9-25).
    pub max_iter: u32,
    /// Wall-clock limit per solve, s; on expiry the status is `MaxTime` and the policy falls
    /// back. A limit that is hit makes a run depend on the machine's speed.
    pub time_limit_s: f64,
    /// Absolute and relative gap and feasibility tolerance. Default 1e-8 (clarabel's).
    pub tolerance: f64,
    /// clarabel's iterative refinement of each KKT solve. Default true (clarabel's); off
    /// roughly halves the time of the small 2D QP.
    pub iterative_refinement: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            max_iter: 50,
            time_limit_s: 5.0,
            tolerance: 1e-8,
            iterative_refinement: true,
        }
    }
}

impl SolverOptions {
    /// Check every value; errors name the key `PREFIX.solver.FIELD` and the value.
    pub fn validate(&self, prefix: &str) -> Result<(), ControlError> {
        self.validate_fields().map_err(|e| match e {
            ControlError::InvalidConfig { field, message } => ControlError::InvalidConfig {
                field: format!("{prefix}.{field}"),
                message,
            },
            other => other,
        })
    }

    fn validate_fields(&self) -> Result<(), ControlError> {
        if self.max_iter == 0 {
            return Err(ControlError::InvalidConfig {
                field: "solver.max_iter".into(),
                message: format!("must be >= 1, got {}", self.max_iter),
            });
        }
        if self.time_limit_s.is_nan() || self.time_limit_s <= 0.0 {
            return Err(ControlError::InvalidConfig {
                field: "solver.time_limit_s".into(),
                message: format!("must be > 0, got {}", self.time_limit_s),
            });
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(ControlError::InvalidConfig {
                field: "solver.tolerance".into(),
                message: format!("must be in (0, 1), got {}", self.tolerance),
            });
        }
        Ok(())
    }

    pub(crate) fn settings(&self) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(self.max_iter)
            .time_limit(self.time_limit_s)
            .tol_gap_abs(self.tolerance)
            .tol_gap_rel(self.tolerance)
            .tol_feas(self.tolerance)
            .iterative_refinement_enable(self.iterative_refinement)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .direct_solve_method("qdldl".to_string())
            .build()
            .expect("the settings above are valid")
    }
}

/// Triplets of a sparse matrix, pushed in a fixed order; duplicates are summed.
#[derive(Clone, Debug, Default)]
pub(crate) struct Triplets {
    pub rows: Vec<usize>,
    pub cols: Vec<usize>,
    pub vals: Vec<f64>,
}

impl Triplets {
    pub fn push(&mut self, r: usize, c: usize, v: f64) {
        self.rows.push(r);
        self.cols.push(c);
        self.vals.push(v);
    }

    fn clear(&mut self) {
        self.rows.clear();
        self.cols.clear();
        self.vals.clear();
    }
}

/// One QP in clarabel's form: min ½ xᵀPx + qᵀx s.t. Ax + s = b, s ∈ {0}^n_eq × ℝ₊^n_ineq.
/// P is given by its upper triangle.
#[derive(Clone, Debug, Default)]
pub(crate) struct Assembly {
    pub n_vars: usize,
    pub p: Triplets,
    pub q: Vec<f64>,
    pub a: Triplets,
    pub b: Vec<f64>,
    pub n_eq: usize,
    n_ineq: usize,
}

impl Assembly {
    /// Start an assembly of `n_vars` variables with `n_eq` equality rows (rows `0..n_eq`,
    /// written with [`Assembly::eq`]); inequality rows follow with [`Assembly::ineq`].
    pub fn reset(&mut self, n_vars: usize, n_eq: usize) {
        self.n_vars = n_vars;
        self.p.clear();
        self.a.clear();
        self.q.clear();
        self.q.resize(n_vars, 0.0);
        self.b.clear();
        self.b.resize(n_eq, 0.0);
        self.n_eq = n_eq;
        self.n_ineq = 0;
    }

    /// Add `v` to P(i, j) and P(j, i) in the quadratic form ½ xᵀPx (upper triangle stored).
    pub fn p_entry(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        self.p.push(r, c, v);
    }

    /// Coefficient of equality row `row`.
    pub fn eq(&mut self, row: usize, col: usize, v: f64) {
        debug_assert!(row < self.n_eq);
        self.a.push(row, col, v);
    }

    /// Append the inequality row `Σ v·x[col] ≤ rhs`; returns its row index.
    pub fn ineq(&mut self, entries: &[(usize, f64)], rhs: f64) -> usize {
        let row = self.n_eq + self.n_ineq;
        for &(c, v) in entries {
            self.a.push(row, c, v);
        }
        self.b.push(rhs);
        self.n_ineq += 1;
        row
    }

    pub fn n_rows(&self) -> usize {
        self.n_eq + self.n_ineq
    }

    /// Change variables to x = D x̃ + o (D = diag(`d`)): the same optimum in variables whose
    /// magnitudes and costs are of order one. P̃ = D P D, q̃ = D (q + P o), Ã = A D,
    /// b̃ = b − A o; the pattern is unchanged (every triplet is rescaled in place).
    pub fn change_variables(&mut self, d: &[f64], o: &[f64]) {
        debug_assert!(d.len() == self.n_vars && o.len() == self.n_vars);
        // q + P o with P symmetric, given by its upper-triangle triplets (duplicates summed).
        for ((&r, &c), &v) in self.p.rows.iter().zip(&self.p.cols).zip(&self.p.vals) {
            self.q[r] += v * o[c];
            if r != c {
                self.q[c] += v * o[r];
            }
        }
        for ((&r, &c), v) in self.p.rows.iter().zip(&self.p.cols).zip(self.p.vals.iter_mut()) {
            *v *= d[r] * d[c];
        }
        for (q, &di) in self.q.iter_mut().zip(d) {
            *q *= di;
        }
        for ((&r, &c), v) in self.a.rows.iter().zip(&self.a.cols).zip(self.a.vals.iter_mut()) {
            self.b[r] -= *v * o[c];
            *v *= d[c];
        }
    }

    pub fn cones(&self) -> Vec<SupportedConeT<f64>> {
        let mut cones = Vec::new();
        if self.n_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(self.n_eq));
        }
        if self.n_ineq > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(self.n_ineq));
        }
        cones
    }
}

/// A CSC pattern and the map from triplet position to value slot.
#[derive(Clone, Debug)]
struct Pattern {
    m: usize,
    n: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    slot: Vec<usize>,
    rows: Vec<usize>,
    cols: Vec<usize>,
}

impl Pattern {
    fn new(m: usize, n: usize, t: &Triplets) -> Self {
        let mut order: Vec<usize> = (0..t.rows.len()).collect();
        order.sort_by_key(|&i| (t.cols[i], t.rows[i]));
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::with_capacity(order.len());
        let mut slot = vec![0usize; order.len()];
        let mut last: Option<(usize, usize)> = None;
        for &i in &order {
            let key = (t.cols[i], t.rows[i]);
            if last != Some(key) {
                rowval.push(key.1);
                colptr[key.0 + 1] += 1;
                last = Some(key);
            }
            slot[i] = rowval.len() - 1;
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        Self {
            m,
            n,
            colptr,
            rowval,
            slot,
            rows: t.rows.clone(),
            cols: t.cols.clone(),
        }
    }

    fn values(&self, t: &Triplets, out: &mut Vec<f64>) {
        debug_assert!(
            t.rows == self.rows && t.cols == self.cols,
            "QP pattern changed between steps"
        );
        out.clear();
        out.resize(self.rowval.len(), 0.0);
        for (i, &v) in t.vals.iter().enumerate() {
            out[self.slot[i]] += v;
        }
    }

    fn matrix(&self, nzval: Vec<f64>) -> CscMatrix<f64> {
        CscMatrix::new(self.m, self.n, self.colptr.clone(), self.rowval.clone(), nzval)
    }

    fn view<'a>(&'a self, vals: &'a [f64]) -> CscRef<'a> {
        CscRef {
            n_rows: self.m,
            n_cols: self.n,
            colptr: &self.colptr,
            rowval: &self.rowval,
            vals,
        }
    }
}

/// A QP as clarabel data (for fresh solves and inspection).
#[derive(Clone, Debug)]
pub struct QpProblem {
    /// Upper triangle of P.
    pub p: CscMatrix<f64>,
    /// Linear cost.
    pub q: Vec<f64>,
    /// Constraint matrix.
    pub a: CscMatrix<f64>,
    /// Right-hand side.
    pub b: Vec<f64>,
    /// Number of equality rows (first), the rest are `≤` rows.
    pub n_eq: usize,
}

impl QpProblem {
    /// Solve with a freshly built clarabel solver; returns (status, x).
    pub fn solve_fresh(&self, options: &SolverOptions) -> Result<(SolveStatus, Vec<f64>), ControlError> {
        let m = self.b.len();
        let mut cones = Vec::new();
        if self.n_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(self.n_eq));
        }
        if m > self.n_eq {
            cones.push(SupportedConeT::NonnegativeConeT(m - self.n_eq));
        }
        let mut solver = DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &cones, options.settings())
            .map_err(|e| ControlError::QpSetup(e.to_string()))?;
        solver.solve();
        Ok((
            SolveStatus::from_clarabel(solver.solution.status),
            solver.solution.x.clone(),
        ))
    }
}

/// Result of one solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SolveInfo {
    pub status: SolveStatus,
    pub iterations: u32,
    pub solve_time_s: f64,
    /// Time of the data's setup before this solve: clarabel's `DefaultSolver::new` for a new
    /// solver, else the last in-place update.
    pub setup_time_s: f64,
}

/// A clarabel solver built once and updated in place.
pub(crate) struct QpSolver {
    p_pattern: Pattern,
    a_pattern: Pattern,
    p_vals: Vec<f64>,
    a_vals: Vec<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    n_eq: usize,
    solver: DefaultSolver<f64>,
    /// Setup time of the data the next solve sees (construction or last update), s.
    setup_time_s: f64,
    /// The last solution: clarabel's, or its polish if one was accepted.
    x: Vec<f64>,
}

/// Result of [`QpSolver::polish`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct PolishInfo {
    pub outcome: PolishOutcome,
    pub time_s: f64,
}

impl QpSolver {
    pub fn new(asm: &Assembly, options: &SolverOptions) -> Result<Self, ControlError> {
        let t0 = std::time::Instant::now();
        let n = asm.n_vars;
        let m = asm.n_rows();
        let p_pattern = Pattern::new(n, n, &asm.p);
        let a_pattern = Pattern::new(m, n, &asm.a);
        let mut p_vals = Vec::new();
        let mut a_vals = Vec::new();
        p_pattern.values(&asm.p, &mut p_vals);
        a_pattern.values(&asm.a, &mut a_vals);
        let p = p_pattern.matrix(p_vals.clone());
        let a = a_pattern.matrix(a_vals.clone());
        let solver = DefaultSolver::new(&p, &asm.q, &a, &asm.b, &asm.cones(), options.settings())
            .map_err(|e| ControlError::QpSetup(e.to_string()))?;
        Ok(Self {
            p_pattern,
            a_pattern,
            p_vals,
            a_vals,
            q: asm.q.clone(),
            b: asm.b.clone(),
            n_eq: asm.n_eq,
            solver,
            setup_time_s: t0.elapsed().as_secs_f64(),
            x: Vec::new(),
        })
    }

    /// Overwrite the data with a new assembly of the same pattern (P only if it changed).
    pub fn update(&mut self, asm: &Assembly) -> Result<(), ControlError> {
        let t0 = std::time::Instant::now();
        let mut p_new = Vec::with_capacity(self.p_vals.len());
        self.p_pattern.values(&asm.p, &mut p_new);
        let map = |e: clarabel::solver::DataUpdateError| ControlError::QpSetup(e.to_string());
        if p_new != self.p_vals {
            self.solver.update_P(&p_new).map_err(map)?;
            self.p_vals = p_new;
        }
        self.a_pattern.values(&asm.a, &mut self.a_vals);
        self.solver.update_A(&self.a_vals).map_err(map)?;
        self.q.copy_from_slice(&asm.q);
        self.b.copy_from_slice(&asm.b);
        self.solver.update_q(&self.q).map_err(map)?;
        self.solver.update_b(&self.b).map_err(map)?;
        self.setup_time_s = t0.elapsed().as_secs_f64();
        Ok(())
    }

    pub fn solve(&mut self) -> SolveInfo {
        // clarabel's `solve_time` counts its setup (the `DefaultSolver::new` of the first step)
        // in every solve: time the solve itself.
        let t0 = std::time::Instant::now();
        self.solver.solve();
        let solve_time_s = t0.elapsed().as_secs_f64();
        let s = &self.solver.solution;
        self.x.clone_from(&s.x);
        SolveInfo {
            status: SolveStatus::from_clarabel(s.status),
            iterations: s.iterations,
            solve_time_s,
            setup_time_s: self.setup_time_s,
        }
    }

    /// The last solution (polished if [`QpSolver::polish`] accepted its polish).
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Polish the last solve's solution to the exact optimum of its active set (see
    /// `controllers/src/polish.rs`); if accepted, [`QpSolver::x`] is the polished point.
    pub fn polish(&mut self) -> PolishInfo {
        let t0 = std::time::Instant::now();
        let s = &self.solver.solution;
        let qp = QpRef {
            p: self.p_pattern.view(&self.p_vals),
            q: &self.q,
            a: self.a_pattern.view(&self.a_vals),
            b: &self.b,
            n_eq: self.n_eq,
        };
        let outcome = polish(&qp, &s.x, &s.s, &s.z, &mut self.x);
        PolishInfo {
            outcome,
            time_s: t0.elapsed().as_secs_f64(),
        }
    }

    pub fn problem(&self) -> QpProblem {
        QpProblem {
            p: self.p_pattern.matrix(self.p_vals.clone()),
            q: self.q.clone(),
            a: self.a_pattern.matrix(self.a_vals.clone()),
            b: self.b.clone(),
            n_eq: self.n_eq,
        }
    }

    pub fn n_vars(&self) -> usize {
        self.q.len()
    }

    pub fn n_rows(&self) -> usize {
        self.b.len()
    }

    /// Size of the factorised KKT system.
    pub fn stats(&self) -> QpStats {
        let li = &self.solver.info.linsolver;
        QpStats {
            n_vars: self.q.len(),
            n_rows: self.b.len(),
            nnz_p: self.p_vals.len(),
            nnz_a: self.a_vals.len(),
            nnz_kkt: li.nnzA,
            nnz_l: li.nnzL,
        }
    }
}

/// Size of a policy's QP and of the KKT system clarabel factorises every interior-point
/// iteration (`nnz_kkt`: its upper triangle; `nnz_l`: the LDLᵀ factor after AMD ordering).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QpStats {
    /// Variables.
    pub n_vars: usize,
    /// Constraint rows (equalities and inequalities).
    pub n_rows: usize,
    /// Stored entries of P (upper triangle).
    pub nnz_p: usize,
    /// Stored entries of A.
    pub nnz_a: usize,
    /// Entries of the KKT matrix (upper triangle).
    pub nnz_kkt: usize,
    /// Entries of its LDLᵀ factor L.
    pub nnz_l: usize,
}
