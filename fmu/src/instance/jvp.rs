//! Directional derivatives for the FMI adapters: the core's Jacobian-vector product
//! ([`SpineModel::directional_derivatives`](ultraspine_core::SpineModel::directional_derivatives))
//! mapped onto the FMU's unknowns.

use ultraspine_core::TangentOutputs;

use super::Instance;
use crate::vars::VariableId;

impl Instance {
    /// Jacobian-vector product along (dx, du) for the given unknowns.
    pub(super) fn jvp(&self, unknowns: &[VariableId], dx: &[f64], du: &[f64], out: &mut [f64]) {
        let s = &self.sim.spine;
        let want = TangentOutputs {
            tensions: unknowns.iter().any(|k| matches!(k, VariableId::Tension(_))),
            cable_lengths: unknowns.iter().any(|k| matches!(k, VariableId::CableLength(_))),
            derivative: unknowns.iter().any(|k| matches!(k, VariableId::Derivative(_))),
        };
        let t = s.model().directional_derivatives(s.state(), &self.sim.u, dx, du, want);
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
