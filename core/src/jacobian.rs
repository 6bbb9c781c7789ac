//! Exact Jacobians of the continuous dynamics and of the discrete map.
//!
//! * Where the specialised kernel applies ([`SpineModel::uses_kernel`]: the physical variant,
//!   Euler or RK4) [`SpineModel::continuous_jacobian`] and [`SpineModel::discrete_jacobian`]
//!   use the kernel's hand-written tangent-linear code: per stage the accelerations' Jacobian
//!   assembled body by body (slot kinematics, the cable law on the pulling cables, each body's
//!   Newton–Euler solve), then the chain rule through the stages, where only the acceleration
//!   rows need a product (the velocity rows of ẋ are copies). Plain `f64` in a fixed order,
//!   no FMA: the same bits on every CPU (the product loops have an AVX build chosen at run
//!   time, with the same operations). Five to eleven times faster than the dual numbers for the
//!   three-vertebra 3D spine (README, "Performance of the core").
//! * Everywhere else, and on request ([`SpineModel::continuous_jacobian_dual`],
//!   [`SpineModel::discrete_jacobian_dual`]), forward-mode automatic differentiation through
//!   the generic model code, exact for every variant and integrator, quirks included. With a
//!   kernel every stage derivative's value is the kernel's and its tangents the generic code's.
//!
//! Both are exact: they agree to rounding (≤ 4e-15 of the largest entry at random states,
//! `tests/kernel_jacobian.rs`), at a slack/taut kink both take the derivative of the branch
//! the plant takes, and the value (an MPC's affine offset) is the plant's ẋ or step bit for
//! bit. An FMU's directional derivatives of `der(state)` apply the kernel's stage Jacobian with
//! the same products ([`SpineModel::derivative_tangent`]), so an importer that pushes them
//! through the integrator's stages in the discrete Jacobian's order gets its A and B bit for
//! bit (`fmu/examples/mpc_through_fmu.py`).

use nalgebra::DMatrix;

use crate::kernel_jacobian::DerivativeTangent;
use crate::model::{MAX_CABLES, MAX_STATES, SpineModel};
use crate::scalar::{Dual, Real};

/// A linearisation `f(x, u) ≈ f0 + A (x − x̄) + B (u − ū)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// The function's value at (x̄, ū): ẋ for the continuous dynamics, x⁺ for the discrete map.
    pub value: Vec<f64>,
    /// ∂f/∂x, n_states × n_states.
    pub a: DMatrix<f64>,
    /// ∂f/∂u, n_states × n_cables.
    pub b: DMatrix<f64>,
}

impl Linearization {
    /// The affine offset `c = f0 − A x̄ − B ū`, so that `f ≈ A x + B u + c`.
    pub fn offset(&self, x: &[f64], u: &[f64]) -> Vec<f64> {
        let mut c = self.value.clone();
        for i in 0..c.len() {
            for j in 0..x.len() {
                c[i] -= self.a[(i, j)] * x[j];
            }
            for j in 0..u.len() {
                c[i] -= self.b[(i, j)] * u[j];
            }
        }
        c
    }
}

enum Map {
    Continuous,
    Discrete(usize),
}

impl SpineModel {
    /// Jacobians of the continuous dynamics ẋ = f(x, u) at (x, u). With a kernel (see
    /// [`SpineModel::uses_kernel`]) from the kernel's tangent-linear code, otherwise
    /// [`Self::continuous_jacobian_dual`]; the value is [`SpineModel::derivative`]'s.
    pub fn continuous_jacobian(&self, x: &[f64], u: &[f64]) -> Linearization {
        match self.kernel() {
            Some(kernel) => kernel.continuous_jacobian(x, u),
            None => self.continuous_jacobian_dual(x, u),
        }
    }

    /// Jacobians of the discrete map of `n_steps` internal steps at (x, u), no disturbance.
    /// With a kernel from the kernel's tangent-linear code chained through the stages,
    /// otherwise [`Self::discrete_jacobian_dual`]; the value is [`SpineModel::integrate`]'s.
    pub fn discrete_jacobian(&self, x: &[f64], u: &[f64], n_steps: usize) -> Linearization {
        match self.kernel() {
            Some(kernel) => kernel.discrete_jacobian(x, u, n_steps),
            None => self.discrete_jacobian_dual(x, u, n_steps),
        }
    }

    /// [`Self::continuous_jacobian`] by dual numbers through the generic code, for every
    /// variant (values from the kernel where it applies): the reference the kernel's
    /// Jacobians are tested against.
    pub fn continuous_jacobian_dual(&self, x: &[f64], u: &[f64]) -> Linearization {
        self.linearize(x, u, Map::Continuous)
    }

    /// [`Self::discrete_jacobian`] by dual numbers through the generic code (stage values
    /// from the kernel where it applies).
    pub fn discrete_jacobian_dual(&self, x: &[f64], u: &[f64], n_steps: usize) -> Linearization {
        self.linearize(x, u, Map::Discrete(n_steps))
    }

    fn linearize(&self, x: &[f64], u: &[f64], map: Map) -> Linearization {
        // One pass when every direction fits in the lanes (2D: 6 + 4 = 10).
        if self.n_states() + self.n_cables() <= 10 {
            self.linearize_lanes::<10>(x, u, &map)
        } else {
            self.linearize_lanes::<12>(x, u, &map)
        }
    }

    fn linearize_lanes<const W: usize>(&self, x: &[f64], u: &[f64], map: &Map) -> Linearization {
        let (ns, nu) = (self.n_states(), self.n_cables());
        let mut a = DMatrix::zeros(ns, ns);
        let mut b = DMatrix::zeros(ns, nu);
        let mut value = vec![0.0; ns];
        let total = ns + nu;
        let mut xd = [Dual::<W>::cst(0.0); MAX_STATES];
        let mut ud = [Dual::<W>::cst(0.0); MAX_CABLES];
        let mut out = [Dual::<W>::cst(0.0); MAX_STATES];
        let mut first = 0;
        while first < total {
            for i in 0..ns {
                xd[i] = Dual::seeded(x[i], i.wrapping_sub(first));
            }
            for j in 0..nu {
                ud[j] = Dual::seeded(u[j], (ns + j).wrapping_sub(first));
            }
            match map {
                Map::Continuous => self.derivative_tangents(&xd[..ns], &ud[..nu], &mut out[..ns], self.uses_kernel()),
                Map::Discrete(n) => {
                    out[..ns].copy_from_slice(&xd[..ns]);
                    self.integrate_tangents(&mut out[..ns], &ud[..nu], *n);
                }
            }
            for i in 0..ns {
                value[i] = out[i].v;
                for lane in 0..W.min(total - first) {
                    let col = first + lane;
                    if col < ns {
                        a[(i, col)] = out[i].d[lane];
                    } else {
                        b[(i, col - ns)] = out[i].d[lane];
                    }
                }
            }
            first += W;
        }
        Linearization { value, a, b }
    }
}

/// Which outputs [`SpineModel::directional_derivatives`] computes (the others are left empty).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TangentOutputs {
    /// The cable tensions.
    pub tensions: bool,
    /// The cable lengths.
    pub cable_lengths: bool,
    /// The state derivative ẋ.
    pub derivative: bool,
}

/// Directional derivatives of a model's outputs along one tangent (dx, du): `d/dε f(x + ε dx,
/// u + ε du)` at ε = 0. A field is empty unless [`TangentOutputs`] asked for it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tangents {
    /// Of the tensions, one per cable.
    pub tensions: Vec<f64>,
    /// Of the cable lengths, one per cable.
    pub cable_lengths: Vec<f64>,
    /// Of ẋ, one per state.
    pub derivative: Vec<f64>,
}

impl SpineModel {
    /// The Jacobian of ẋ at (x, u) from the specialised kernel's tangent-linear code, to apply
    /// along many tangents with the discrete Jacobian's own products
    /// ([`DerivativeTangent::apply`]); `None` for a model without the kernel
    /// ([`Self::uses_kernel`]), whose tangents come from [`Self::directional_derivatives`].
    /// Panics if a vector is shorter than the model's.
    pub fn derivative_tangent(&self, x: &[f64], u: &[f64]) -> Option<DerivativeTangent> {
        self.kernel().map(|k| k.derivative_tangent(x, u))
    }

    /// One Jacobian-vector product at (x, u) along (dx, du), by forward-mode AD on `Dual<1>`
    /// numbers through the same generic code as the Jacobians (exact to rounding): what an
    /// FMU's directional derivatives return. Panics if a vector's length is not the model's.
    pub fn directional_derivatives(
        &self,
        x: &[f64],
        u: &[f64],
        dx: &[f64],
        du: &[f64],
        want: TangentOutputs,
    ) -> Tangents {
        let (ns, nc) = (self.n_states(), self.n_cables());
        assert!(
            x.len() == ns && dx.len() == ns && u.len() == nc && du.len() == nc,
            "directional_derivatives: x, dx need {ns} entries and u, du {nc}"
        );
        let seed =
            |v: &[f64], d: &[f64]| -> Vec<Dual<1>> { v.iter().zip(d).map(|(&v, &d)| Dual { v, d: [d] }).collect() };
        let (xs, us) = (seed(x, dx), seed(u, du));
        let zero = Dual { v: 0.0, d: [0.0] };
        let tangent = |v: &[Dual<1>]| v.iter().map(|q| q.d[0]).collect::<Vec<f64>>();
        let mut out = Tangents::default();
        if want.tensions {
            let mut t = vec![zero; nc];
            self.tensions(&xs, &us, &mut t);
            out.tensions = tangent(&t);
        }
        if want.cable_lengths {
            let mut l = vec![zero; nc];
            self.cable_lengths(&xs, &mut l);
            out.cable_lengths = tangent(&l);
        }
        if want.derivative {
            let mut xd = vec![zero; ns];
            self.derivative(&xs, &us, &mut xd);
            out.derivative = tangent(&xd);
        }
        out
    }
}
