"""Directional (and FMI 3 adjoint) derivatives through fmpy agree with central differences
of the outputs, computed through the FMU's own interface."""

import numpy as np
import pytest
from fmu_helpers import CASES, Slave


@pytest.mark.parametrize("version,model", CASES)
def test_directional_derivatives_match_central_differences(version, model):
    s = Slave(version, model)
    s.enter_init()
    ns = len(s.names("state"))
    x0 = [
        float(s.md.modelVariables[[v.name for v in s.md.modelVariables].index(f"initial_state[{i + 1}]")].start)
        for i in range(ns)
    ]
    x0 = [x + 1e-3 * np.sin(0.7 * i) for i, x in enumerate(x0)]
    s.set({f"initial_state[{i + 1}]": x for i, x in enumerate(x0)})
    u_vrs = s.vr_list("rest_length")
    u0 = [v * 0.97 for v in s.get_vr(u_vrs)]
    s.set_vr(u_vrs, u0)
    unknowns = s.vr_list("state") + s.vr_list("tension") + s.vr_list("cable_length")
    unknowns += [s.vrs[f"der(state[{i + 1}])"] for i in range(ns)]
    knowns = s.vr_list("state") + u_vrs
    # Check a subset of columns (all inputs, a few states) to keep the test quick.
    columns = list(range(0, ns, max(1, ns // 6))) + list(range(ns, ns + len(u_vrs)))
    eps = 1e-7
    jac = np.zeros((len(unknowns), len(knowns)))
    for c in range(len(knowns)):
        seed = [0.0] * len(knowns)
        seed[c] = 1.0
        jac[:, c] = s.directional(unknowns, knowns, seed)
    for c in columns:
        vr, base = (s.vrs[f"initial_state[{c + 1}]"], x0[c]) if c < ns else (knowns[c], u0[c - ns])
        s.set_vr([vr], [base + eps])
        plus = np.array(s.get_vr(unknowns))
        s.set_vr([vr], [base - eps])
        minus = np.array(s.get_vr(unknowns))
        s.set_vr([vr], [base])
        fd = (plus - minus) / (2 * eps)
        np.testing.assert_allclose(jac[:, c], fd, rtol=1e-5, atol=1e-5, err_msg=f"column {c}")
    if version == "fmi3":
        w = np.cos(1.3 * np.arange(len(unknowns)))
        # fmpy 0.3.32 sizes the adjoint result by len(unknowns) unless told: pass nSensitivity.
        adj = np.array(s.fmu.getAdjointDerivative(unknowns, knowns, list(w), nSensitivity=len(knowns)))
        np.testing.assert_allclose(adj, jac.T @ w, rtol=1e-10, atol=1e-10)
    # A linear combination of knowns in one call equals the combination of columns.
    seed = np.sin(np.arange(len(knowns)))
    np.testing.assert_allclose(s.directional(unknowns, knowns, list(seed)), jac @ seed, rtol=1e-10, atol=1e-9)
    s.exit_init()
    s.free()
