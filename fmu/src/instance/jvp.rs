//! Directional derivatives for the FMI adapters, mapped onto the FMU's unknowns. Of
//! `der(state)`: on the physical variant the kernel's stage Jacobian applied along the seed
//! ([`SpineModel::derivative_tangent`](ultraspine_core::SpineModel::derivative_tangent)), with
//! the discrete Jacobian's own products, so an importer pushing the seeds through the
//! integrator's stages gets the core's A and B bit for bit; otherwise, and for the tensions and
//! cable lengths, the core's forward-mode AD
//! ([`SpineModel::directional_derivatives`](ultraspine_core::SpineModel::directional_derivatives)).

use ultraspine_core::TangentOutputs;

use super::Instance;
use crate::vars::VariableId;

impl Instance {
    /// Jacobian-vector product along (dx, du) for the given unknowns.
    pub(super) fn jvp(&mut self, unknowns: &[VariableId], dx: &[f64], du: &[f64], out: &mut [f64]) {
        let wants_derivative = unknowns.iter().any(|k| matches!(k, VariableId::Derivative(_)));
        let mut kernel_derivative = None;
        if wants_derivative {
            let s = &self.sim.spine;
            let (x, u) = (s.state(), &self.sim.u[..]);
            if !self.derivative_tangent.as_ref().is_some_and(|t| t.is_at(x, u)) {
                self.derivative_tangent = s.model().derivative_tangent(x, u);
            }
            if let Some(t) = &self.derivative_tangent {
                let mut d = vec![0.0; dx.len()];
                t.apply(dx, du, &mut d);
                kernel_derivative = Some(d);
            }
        }
        let want = TangentOutputs {
            tensions: unknowns.iter().any(|k| matches!(k, VariableId::Tension(_))),
            cable_lengths: unknowns.iter().any(|k| matches!(k, VariableId::CableLength(_))),
            derivative: wants_derivative && kernel_derivative.is_none(),
        };
        let s = &self.sim.spine;
        let mut t = if want == TangentOutputs::default() {
            Default::default()
        } else {
            s.model().directional_derivatives(s.state(), &self.sim.u, dx, du, want)
        };
        if let Some(d) = kernel_derivative {
            t.derivative = d;
        }
        for (k, o) in unknowns.iter().zip(out.iter_mut()) {
            *o = match *k {
                VariableId::State(i) => dx[i],
                VariableId::Tension(j) => t.tensions[j],
                VariableId::CableLength(j) => t.cable_lengths[j],
                VariableId::Derivative(i) => t.derivative[i],
                _ => 0.0,
            };
        }
    }
}
