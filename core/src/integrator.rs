//! Fixed-step integrators, generic over [`Real`] so the discrete map differentiates exactly.

use crate::model::{MAX_CABLES, MAX_STATES, SpineModel, Stack, zeros};
use crate::params::Integrator;
use crate::scalar::Real;

impl SpineModel {
    /// Advance `x` in place by `n_steps` internal steps of the model's integrator with the
    /// input `u` held constant (no disturbance: that belongs to the simulator). On plain `f64`
    /// with a kernel (see [`SpineModel::uses_kernel`]) the specialised kernel steps, otherwise
    /// [`Self::integrate_generic`].
    pub fn integrate<S: Real>(&self, x: &mut [S], u: &[S], n_steps: usize) {
        if let (Some(kernel), Some(up)) = (self.kernel(), S::as_plain(u))
            && let Some(xp) = S::as_plain_mut(x)
        {
            kernel.integrate(xp, up, n_steps);
            return;
        }
        self.integrate_generic(x, u, n_steps);
    }

    /// [`Self::integrate`] by the generic, differentiable code, whatever the scalar type: the
    /// reference the kernel is tested against.
    pub fn integrate_generic<S: Real>(&self, x: &mut [S], u: &[S], n_steps: usize) {
        self.integrate_stages(x, u, n_steps, false);
    }

    /// The integrator on dual numbers for the Jacobians: the generic code's derivatives, taken
    /// at the stage points the plant steps through. With a kernel every stage derivative's
    /// value is the kernel's (its tangents the generic code's), so the stage points, and the
    /// value of `x⁺`, are the kernel's bit for bit: what an FMU importer gets by pushing
    /// tangents through the stages with the FMU's derivatives and directional derivatives.
    pub(crate) fn integrate_tangents<S: Real>(&self, x: &mut [S], u: &[S], n_steps: usize) {
        self.integrate_stages(x, u, n_steps, self.uses_kernel());
    }

    /// ẋ by the generic code (the tangents the Jacobians take), its values replaced by the
    /// kernel's if `kernel_values`.
    pub(crate) fn derivative_tangents<S: Real>(&self, x: &[S], u: &[S], xdot: &mut [S], kernel_values: bool) {
        self.derivative_generic(x, u, xdot);
        if kernel_values {
            let xv: Stack<f64, MAX_STATES> = x.iter().map(|v| v.value()).collect();
            let uv: Stack<f64, MAX_CABLES> = u.iter().map(|v| v.value()).collect();
            let mut values: Stack<f64, MAX_STATES> = zeros(xdot.len());
            self.derivative(&xv[..], &uv[..], &mut values[..]);
            for (d, &v) in xdot.iter_mut().zip(values.iter()) {
                *d = d.with_value(v);
            }
        }
    }

    fn integrate_stages<S: Real>(&self, x: &mut [S], u: &[S], n_steps: usize, kernel_values: bool) {
        let h = self.params().internal_step;
        let ns = self.n_states();
        let mut k1: Stack<S, MAX_STATES> = zeros(ns);
        let mut k2: Stack<S, MAX_STATES> = zeros(ns);
        let mut k3: Stack<S, MAX_STATES> = zeros(ns);
        let mut k4: Stack<S, MAX_STATES> = zeros(ns);
        let mut stage: Stack<S, MAX_STATES> = zeros(ns);
        match self.params().integrator {
            Integrator::Euler => {
                for _ in 0..n_steps {
                    self.derivative_tangents(x, u, &mut k1[..ns], kernel_values);
                    for i in 0..ns {
                        x[i] += k1[i] * h;
                    }
                }
            }
            Integrator::Rk4 => {
                for _ in 0..n_steps {
                    self.derivative_tangents(x, u, &mut k1[..ns], kernel_values);
                    for i in 0..ns {
                        stage[i] = x[i] + k1[i] * (0.5 * h);
                    }
                    self.derivative_tangents(&stage[..ns], u, &mut k2[..ns], kernel_values);
                    for i in 0..ns {
                        stage[i] = x[i] + k2[i] * (0.5 * h);
                    }
                    self.derivative_tangents(&stage[..ns], u, &mut k3[..ns], kernel_values);
                    for i in 0..ns {
                        stage[i] = x[i] + k3[i] * h;
                    }
                    self.derivative_tangents(&stage[..ns], u, &mut k4[..ns], kernel_values);
                    for i in 0..ns {
                        x[i] += (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (h / 6.0);
                    }
                }
            }
            Integrator::LegacyStaging => {
                // §3.5, as the original ran it: tensions lag one stage, stage states accumulate.
                let nc = self.n_cables();
                let mut t: Stack<S, MAX_CABLES> = zeros(nc);
                for _ in 0..n_steps {
                    self.tensions(x, u, &mut t[..nc]);
                    self.derivative_with_tensions(x, &t[..nc], &mut k1[..ns]);
                    for i in 0..ns {
                        stage[i] = x[i] + k1[i] * (0.5 * h);
                    }
                    self.derivative_with_tensions(&stage[..ns], &t[..nc], &mut k2[..ns]);
                    self.tensions(&stage[..ns], u, &mut t[..nc]);
                    for i in 0..ns {
                        stage[i] += k2[i] * (0.5 * h);
                    }
                    self.derivative_with_tensions(&stage[..ns], &t[..nc], &mut k3[..ns]);
                    self.tensions(&stage[..ns], u, &mut t[..nc]);
                    for i in 0..ns {
                        stage[i] += k3[i] * h;
                    }
                    self.derivative_with_tensions(&stage[..ns], &t[..nc], &mut k4[..ns]);
                    for i in 0..ns {
                        x[i] += (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (h / 6.0);
                    }
                }
            }
        }
    }
}
