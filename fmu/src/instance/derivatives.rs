//! Directional (FMI 2 and 3) and adjoint (FMI 3) derivatives: the value references of the
//! knowns and unknowns decoded and checked, the seeds assembled into tangent directions, and
//! each direction pushed through the `jvp` kernel.

use super::{CallResult, FmuError, Instance, mask};
use crate::vars::VariableId;

impl Instance {
    /// Directional derivatives: `sensitivity = J · seed` with J = ∂unknowns/∂knowns at the
    /// current point, exact (see `jvp`: of `der(state)` the core's kernel Jacobian, applied
    /// with its discrete Jacobian's products; of the tensions and lengths forward-mode AD). Knowns: `rest_length[j]`, `state[i]`; unknowns: `state[i]`,
    /// `tension[j]`, `cable_length[j]`, `der(state[i])`.
    pub fn directional_derivative(
        &mut self,
        function: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> CallResult<()> {
        self.check_phase(function, mask::INIT | mask::RUNNING)?;
        let (known_kinds, unknown_kinds) = self.derivative_kinds(function, unknowns, knowns)?;
        let mut dx = vec![0.0; self.ns];
        let mut du = vec![0.0; self.nc];
        for (k, &s) in known_kinds.iter().zip(seed) {
            match *k {
                VariableId::State(i) => dx[i] += s,
                VariableId::RestLength(j) => du[j] += s,
                _ => unreachable!("checked by derivative_kinds"),
            }
        }
        self.jvp(&unknown_kinds, &dx, &du, sensitivity);
        Ok(())
    }

    /// Adjoint derivatives: `sensitivity = Jᵀ · seed` (FMI 3), by one forward pass per known.
    pub fn adjoint_derivative(
        &mut self,
        function: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> CallResult<()> {
        self.check_phase(function, mask::INIT | mask::RUNNING)?;
        let (known_kinds, unknown_kinds) = self.derivative_kinds(function, unknowns, knowns)?;
        let mut column = vec![0.0; unknown_kinds.len()];
        let (mut dx, mut du) = (vec![0.0; self.ns], vec![0.0; self.nc]);
        for (k, out) in known_kinds.iter().zip(sensitivity.iter_mut()) {
            dx.iter_mut().for_each(|v| *v = 0.0);
            du.iter_mut().for_each(|v| *v = 0.0);
            match *k {
                VariableId::State(i) => dx[i] = 1.0,
                VariableId::RestLength(j) => du[j] = 1.0,
                _ => unreachable!("checked by derivative_kinds"),
            }
            self.jvp(&unknown_kinds, &dx, &du, &mut column);
            *out = column.iter().zip(seed).map(|(a, b)| a * b).sum();
        }
        Ok(())
    }

    fn derivative_kinds(
        &self,
        function: &str,
        unknowns: &[u32],
        knowns: &[u32],
    ) -> CallResult<(Vec<VariableId>, Vec<VariableId>)> {
        let mut kk = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            match self.decode(function, vr)? {
                k @ (VariableId::State(_) | VariableId::RestLength(_)) => kk.push(k),
                k => {
                    return Err(FmuError::InvalidArgument(format!(
                        "{function}: {} is not a known of the directional derivatives (rest_length[j] or state[i])",
                        k.name()
                    )));
                }
            }
        }
        let mut uk = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            match self.decode(function, vr)? {
                k @ (VariableId::State(_)
                | VariableId::Tension(_)
                | VariableId::CableLength(_)
                | VariableId::Derivative(_)) => uk.push(k),
                k => {
                    return Err(FmuError::InvalidArgument(format!(
                        "{function}: {} is not an unknown of the directional derivatives \
                         (state[i], tension[j], cable_length[j] or der(state[i]))",
                        k.name()
                    )));
                }
            }
        }
        Ok((kk, uk))
    }
}
