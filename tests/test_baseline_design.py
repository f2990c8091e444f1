"""The tuning scripts' designs: poles where they were placed, checked with numpy's eig on the
closed-loop matrices built here from the exact linearisation (not from the scripts' own
formulas), and the sliding surface's defining property s^T (A - b k^T) = 0."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts" / "tuning"))
import baseline_common as common  # noqa: E402
import pid_design  # noqa: E402
import smc_design  # noqa: E402

VEHICLES = ["npsauv", "remus100"]


def test_trim_is_a_surge_equilibrium_and_matches_the_nps_closed_form() -> None:
    v = common.vehicle("npsauv")
    x0, u0 = common.trim(v, 1.5)
    assert u0[v.propeller] == pytest.approx(v.plant.trim_rpm(1.5), rel=1e-12)
    r = common.vehicle("remus100")
    x0, u0 = common.trim(r, 1.5)
    assert abs(r.plant.derivatives(x0, u0)[0]) < 1e-12


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_smc_poles_are_where_placed(vehicle: str) -> None:
    d = smc_design.design(vehicle)
    v = common.vehicle(vehicle)
    A, B = v.plant.jacobian(d.x0, d.u0)
    for c in (d.steering, d.diving):
        idx = [common.STATE[n] for n in c.states]
        Ass, b = A[np.ix_(idx, idx)], B[idx, c.input_index]
        Ac = Ass - np.outer(b, c.k)
        np.testing.assert_allclose(np.sort(np.linalg.eigvals(Ac).real), np.sort(c.poles), atol=1e-8)
        assert np.abs(np.linalg.eigvals(Ac).imag).max() < 1e-8
        # s is the left null vector: sigma_dot = s^T b u_bar, whatever the state.
        np.testing.assert_allclose(c.s @ Ac, 0.0, atol=1e-10)
        assert c.s_dot_b == pytest.approx(float(c.s @ b), rel=1e-12)
        # In the boundary layer the zero pole moves to -eta / phi, the others stay.
        inside = Ac - np.outer(b, c.s) * c.eta / (c.phi * c.s_dot_b)
        expected = np.sort([p for p in c.poles if p != 0.0] + [-c.eta / c.phi])
        np.testing.assert_allclose(np.sort(np.linalg.eigvals(inside).real), expected, atol=1e-8)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_pid_pitch_poles_are_where_placed(vehicle: str) -> None:
    d = pid_design.design(vehicle)
    v = common.vehicle(vehicle)
    x0, u0 = common.trim(v, 1.5)
    A, B = v.plant.jacobian(x0, u0)
    q, th = common.STATE["q"], common.STATE["theta"]
    b = B[q, v.stern] * d.stern_sign  # the plant input is stern_sign times the PID output
    # States (int e, theta, q) with theta_d = 0: c = -Kp theta - Kd q - Ki int e.
    M = np.array([[0.0, 1.0, 0.0],
                  [0.0, 0.0, 1.0],
                  [-b * d.pitch_ki, A[q, th] - b * d.pitch_kp, A[q, q] - b * d.pitch_kd]])
    w, z = pid_design.PITCH_OMEGA[vehicle], pid_design.PITCH_ZETA
    placed = np.roots(np.polymul([1.0, 2 * z * w, w * w], [1.0, w / 10]))
    got = np.linalg.eigvals(M)
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(placed), atol=1e-9)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_pid_nomoto_model_from_the_transfer_function(vehicle: str) -> None:
    d = pid_design.design(vehicle)
    v = common.vehicle(vehicle)
    x0, u0 = common.trim(v, 1.5)
    A2, b2 = common.subsystem(v, x0, u0, ("v", "r"), v.rudder)
    num, den = signal.ss2tf(A2, b2.reshape(2, 1), np.array([[0.0, 1.0]]), np.zeros((1, 1)))
    num = np.trim_zeros(num[0], "f")
    # r/delta = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s)): K = num(0)/den(0), T = T1 + T2 - T3.
    K = num[-1] / den[-1]
    T = den[-2] / den[-1] - (num[-2] / num[-1] if len(num) > 1 else 0.0)
    assert d.nomoto_gain == pytest.approx(K, rel=1e-9)
    assert d.nomoto_time == pytest.approx(T, rel=1e-9)
