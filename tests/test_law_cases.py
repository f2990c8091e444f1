"""The control law (eqs. 15-17) at the paper's starting point, recomputed here without the core.

c_k = E_k Gamma(tau)[:, a_k] + tau (u - u_f)[a_k]^T P[a_k, a_k] for the three objectives of
section 4.1, from the plant's exact Jacobian at the start, with Gamma from the exponential of
the augmented matrix [[A, B], [0, 0]] (scipy) and from its first n = 12 series terms (numpy
matrix powers), and the weights, sets and P typed from the paper. The slopes the controller
picks at t = 0 must be the ones eq. (17) gives for these c.
(The values of c themselves, on linear plants and on the 12-term kernel, are checked to
rounding in tests/cpp/test_controller.cpp.)
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

import qsscontrol as qc

STATES = ["u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"]
INPUTS = ["delta_r", "delta_s", "delta_b", "delta_bs", "delta_bp", "n"]


def _gradient(x: np.ndarray, terms: dict[str, tuple[float, float]]) -> np.ndarray:
    """E = dv/dx of v = sum w (x_s - r)^2, for {state: (weight, reference)}."""
    E = np.zeros(12)
    for state, (weight, reference) in terms.items():
        E[STATES.index(state)] = 2 * weight * (x[STATES.index(state)] - reference)
    return E


def _gamma_series(A: np.ndarray, B: np.ndarray, tau: float, terms: int) -> np.ndarray:
    total, power, factor = np.zeros_like(B), np.eye(len(A)), 1.0
    for k in range(terms):
        factor *= tau / (k + 1)
        total += factor * power @ B
        power = power @ A
    return total


def test_first_slopes_of_the_paper_run_follow_eq_17() -> None:
    s = qc.paper_scenario()
    s.t_end, s.sample_period = 0.01, 0.001  # the first calculation, before the first event
    r = qc.run(s)
    x0, u0 = s.x0, s.u0
    # Section 4.1, typed from the paper (u_f and the references as in tests/test_preset_paper.py).
    z_ref = x0[STATES.index("z")] + 20.0
    objectives = [
        ({"u": (10.0, 1.5)}, ["n"]),
        ({"psi": (2.0, 0.9)}, ["delta_r", "delta_b"]),
        ({"z": (1.0, z_ref), "q": (3.0, 0.0)}, ["delta_s", "delta_bs", "delta_bp"]),
    ]
    P = np.diag([0.2, 0.1, 0.2, 0.1, 0.1, 0.001])
    rate = np.array([0.2, 0.4, 0.2, 0.4, 0.4, 1.2])
    lower = np.array([-np.deg2rad(20)] * 5 + [0.0])
    upper = np.array([np.deg2rad(20)] * 5 + [1500.0])
    u_f = np.array([0, 0, 0, 0, 0, 2500 * 1.5 / np.pi])
    tau = 1.8  # at_least with T = 1.8 s; the first integrator event is due within ms, so tau = T
    assert r.horizon[0] == tau
    A, B = qc.NpsAuv().jacobian(x0, u0)
    augmented = np.zeros((18, 18))
    augmented[:12, :12], augmented[:12, 12:] = A, B
    gamma_exact = expm(augmented * tau)[:12, 12:]
    gamma_12 = _gamma_series(A, B, tau, 12)
    expected = np.zeros(6)
    for terms, actuators in objectives:
        E = _gradient(x0, terms)
        a = [INPUTS.index(name) for name in actuators]
        penalty = tau * (u0 - u_f)[a] @ P[np.ix_(a, a)]
        c_12 = E @ gamma_12[:, a] + penalty
        c_exact = E @ gamma_exact[:, a] + penalty
        for i, c_series, c_true in zip(a, c_12, c_exact):
            if B[:, i].any() or (u0 - u_f)[i] != 0:
                # The 12-term series and the exact integral agree on the sign here, so the
                # choice does not hinge on the truncation.
                assert np.sign(c_series) == np.sign(c_true) != 0, INPUTS[i]
                up = min(rate[i], (upper[i] - u0[i]) / tau)
                down = max(-rate[i], (lower[i] - u0[i]) / tau)
                expected[i] = down if c_series > 0 else up
            else:
                # delta_b at zero: no first-order effect (its drag is even in the angle) and no
                # penalty, so c = 0 and the slope stays 0.
                expected[i] = 0.0
    np.testing.assert_allclose(r.u_dot[0], expected, rtol=1e-14, atol=0)
    # The dive starts nose down (delta_s > 0 needs Gamma[z, delta_s](1.8 s) > 0: past the
    # 1.597 s sign change), and the propeller ramps up at its rate limit.
    assert expected[INPUTS.index("delta_s")] > 0 and expected[INPUTS.index("n")] == pytest.approx(1.2)
