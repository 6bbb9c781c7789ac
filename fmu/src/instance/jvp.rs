//! The forward-mode AD kernel: one Jacobian-vector product of the outputs (`tension`,
//! `cable_length`, `der(state)`) along a tangent of the state and the inputs, by the core's
//! generic dynamics on `Dual<1>` numbers (the same code its Jacobians use).
//!
//! It belongs in `ultraspine-core` next to the Jacobians; it stays here until the core change
//! that would host it has landed.

use ultraspine_core::Dual;

use super::Instance;
use crate::vars::VariableId;

impl Instance {
    /// Jacobian-vector product along (dx, du) for the given unknowns.
    pub(super) fn jvp(&self, unknowns: &[VariableId], dx: &[f64], du: &[f64], out: &mut [f64]) {
        let s = &self.sim.spine;
        let m = s.model();
        let x: Vec<Dual<1>> = s.state().iter().zip(dx).map(|(&v, &d)| Dual { v, d: [d] }).collect();
        let u: Vec<Dual<1>> = self.sim.u.iter().zip(du).map(|(&v, &d)| Dual { v, d: [d] }).collect();
        let zero = Dual { v: 0.0, d: [0.0] };
        let need_t = unknowns.iter().any(|k| matches!(k, VariableId::Tension(_)));
        let need_l = unknowns.iter().any(|k| matches!(k, VariableId::CableLength(_)));
        let need_d = unknowns.iter().any(|k| matches!(k, VariableId::Derivative(_)));
        let mut t = vec![zero; self.nc];
        let mut l = vec![zero; self.nc];
        let mut xd = vec![zero; self.ns];
        if need_t {
            m.tensions(&x, &u, &mut t);
        }
        if need_l {
            m.cable_lengths(&x, &mut l);
        }
        if need_d {
            m.derivative(&x, &u, &mut xd);
        }
        for (k, o) in unknowns.iter().zip(out.iter_mut()) {
            *o = match *k {
                VariableId::State(i) => dx[i],
                VariableId::Tension(j) => t[j].d[0],
                VariableId::CableLength(j) => l[j].d[0],
                VariableId::Derivative(i) => xd[i].d[0],
                _ => 0.0,
            };
        }
    }
}
