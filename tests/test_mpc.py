"""The LTV MPC against closed forms: the unconstrained plan is the finite-horizon LQR of the
backward Riccati recursion; with a bound or a rate limit active, the first input sits on it."""

from __future__ import annotations

import math

import numpy as np
import pytest

osqp = pytest.importorskip("osqp")

from qsscontrol import _core  # noqa: E402
from qsscontrol.control.mpc import LtvMpc, MpcConfig, MpcConfigError, discretise  # noqa: E402

# A damped double integrator (position, velocity) with one force input, dt = 0.1 s.
DT = 0.1
A = np.array([[1.0, DT], [0.0, 0.98]])
B = np.array([[0.5 * DT**2], [DT]])


def _config(**kw: object) -> MpcConfig:
    base: dict[str, object] = dict(horizon=15, step=DT, state_weights=[4.0, 0.5], input_weights=[0.2],
                                   lower=[-1e6], upper=[1e6], eps=1e-9, max_iter=100000)
    base.update(kw)
    return MpcConfig(**base)  # type: ignore[arg-type]


def _riccati_first_gain(N: int, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    P = Q.copy()  # terminal weight Q_N = Q
    K = np.zeros((1, 2))
    for _ in range(N):
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P = Q + A.T @ P @ (A - B @ K)
    return K


def test_unconstrained_plan_is_the_finite_horizon_lqr() -> None:
    c = _config()
    mpc = LtvMpc(c, 2, 1)
    K = _riccati_first_gain(c.horizon, np.diag([4.0, 0.5]), np.array([[0.2]]))
    for x0 in (np.array([1.0, 0.0]), np.array([-0.3, 0.7])):
        u = mpc.solve(x0, [0.0], A, B)
        assert u[0] == pytest.approx(float(-(K @ x0)[0]), rel=1e-6, abs=1e-8)


def test_box_bound_is_active() -> None:
    # 10 m away with a heavy position weight: the unconstrained first force is far beyond 1.
    c = _config(lower=[-1.0], upper=[1.0], state_weights=[100.0, 0.0], input_weights=[1e-3])
    u = LtvMpc(c, 2, 1).solve([10.0, 0.0], [0.0], A, B)
    assert u[0] == pytest.approx(-1.0, abs=1e-6)


def test_rate_limit_is_active_and_the_plan_keeps_to_it() -> None:
    c = _config(lower=[-1.0], upper=[1.0], rate_limit=[2.0], horizon=20,
                state_weights=[100.0, 0.0], input_weights=[1e-3])
    mpc = LtvMpc(c, 2, 1)
    u = mpc.solve([10.0, 0.0], [0.0], A, B)
    assert u[0] == pytest.approx(-2.0 * DT, abs=1e-6)  # |u_0 - u_prev| <= 2 /s * 0.1 s
    assert mpc.plan is not None
    steps = np.diff(np.concatenate([[0.0], mpc.plan[:, 0]]))
    assert np.abs(steps).max() <= 2.0 * DT + 1e-6
    # Warm-started second call from the next state, with the input just applied.
    u2 = mpc.solve(A @ np.array([10.0, 0.0]) + B[:, 0] * u[0], u, A, B)
    assert u2[0] == pytest.approx(-4.0 * DT, abs=1e-6)


def test_bad_configuration_names_the_field() -> None:
    with pytest.raises(MpcConfigError, match=r"mpc\.state_weights\[1\] must be a finite weight >= 0"):
        LtvMpc(_config(state_weights=[1.0, -1.0]), 2, 1)
    with pytest.raises(MpcConfigError, match=r"mpc\.horizon: 15 steps of 0\.1 s \(1\.5 s\) do not fit the rate limit"):
        LtvMpc(_config(lower=[-1.0], upper=[1.0], rate_limit=[1.0]), 2, 1)  # crossing 2 at 1/s takes 2 s
    with pytest.raises(MpcConfigError, match=r"mpc\.input_weights must have 1 entries"):
        LtvMpc(_config(input_weights=[1.0, 1.0]), 2, 1)
    with pytest.raises(MpcConfigError, match=r"mpc\.horizon must be an integer >= 1"):
        LtvMpc(_config(horizon=0), 2, 1)


def test_discretise_is_exact_on_a_linear_plant() -> None:
    Ac = np.array([[0.0, 1.0], [-2.0, -0.5]])
    Bc = np.array([[0.0], [1.0]])
    plant = _core.LinearPlant(Ac, Bc)
    Ad, Bd, c = discretise(plant, [0.3, -0.1], [0.2], 0.1)
    from scipy.linalg import expm

    np.testing.assert_allclose(Ad, expm(Ac * 0.1), rtol=1e-12, atol=1e-14)
    Bexact = np.linalg.solve(Ac, (expm(Ac * 0.1) - np.eye(2))) @ Bc
    np.testing.assert_allclose(Bd, Bexact, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(c, 0.0, atol=1e-14)  # a linear plant has no affine term
    assert math.isfinite(float(Ad.sum()))
