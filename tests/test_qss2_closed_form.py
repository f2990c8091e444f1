"""QSS2 on plants whose states depend on no variable, or on inputs only, against closed forms.

A state whose derivative depends on nothing (an empty row of the dependency pattern) still gets
its slope, from t = 0 and in every Jacobian mode: an engine that missed it would leave `xdot = 1`
at x = 0 and a falling body hung in the air, with no error. Each test below catches that.

The error bounds are those of QSS on an integrator chain: a state whose derivative is
piecewise constant is followed exactly (to rounding); a state whose derivative is another
state v sees v's quantised trajectory, which never leaves v by more than dQ_v, so its error
stays within dQ_v t.
"""

from __future__ import annotations

import numpy as np
import pytest

import qsscontrol as qc

G = 9.81
# Every way the function block can get its Jacobian and second derivative.
MODES = [
    ("plant", "directional"),
    ("plant", "held_jacobian"),
    ("numerical", "directional"),
    ("numerical", "held_jacobian"),
]


def _falling_body_jacobian(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.array([[0.0, 1.0], [0.0, 0.0]]), np.zeros((2, 0))


@pytest.mark.parametrize(("jacobian", "second"), MODES)
def test_constant_rate_reaches_t(jacobian: str, second: str) -> None:
    """x' = 1 from 0: x(t) = t (x(10) = 0 if the slope is missed)."""
    plant = qc.PythonPlant(lambda x, u: np.array([1.0]), 1)
    r = qc.simulate(plant, [0.0], 10.0, dq_rel=0.0, dq_min=1e-3, sample_times=[0.0, 2.5, 10.0],
                    jacobian=jacobian, second_derivative=second)
    np.testing.assert_allclose(r.x[:, 0], [0.0, 2.5, 10.0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("python_jacobian", [False, True])
@pytest.mark.parametrize(("jacobian", "second"), MODES)
def test_falling_body_matches_closed_form(jacobian: str, second: str, python_jacobian: bool) -> None:
    """[x, v]' = [v, -g] from [100, 0]: x = 100 - g t^2 / 2, v = -g t; [21.52, -39.24] at t = 4 s."""
    dq = 1e-3
    plant = qc.PythonPlant(lambda x, u: np.array([x[1], -G]), 2,
                           jacobian=_falling_body_jacobian if python_jacobian else None)
    times = np.linspace(0.0, 4.0, 9)
    r = qc.simulate(plant, [100.0, 0.0], 4.0, dq_rel=0.0, dq_min=dq, sample_times=times,
                    jacobian=jacobian, second_derivative=second)
    np.testing.assert_allclose(r.x[:, 1], -G * times, rtol=0, atol=1e-12)
    assert np.all(np.abs(r.x[:, 0] - (100.0 - 0.5 * G * times**2)) <= dq * times + 1e-12)
    np.testing.assert_allclose(r.x[-1], [21.52, -39.24], atol=0.005)


@pytest.mark.parametrize(("jacobian", "second"), MODES)
def test_falling_body_sampled_at_every_event(jacobian: str, second: str) -> None:
    """Without sample_times (a sample per requantisation) the last row is t_end, on the closed form."""
    plant = qc.PythonPlant(lambda x, u: np.array([x[1], -G]), 2)
    r = qc.simulate(plant, [100.0, 0.0], 4.0, dq_rel=0.0, dq_min=1e-3, jacobian=jacobian, second_derivative=second)
    assert r.t[-1] == 4.0
    assert r.requantizations > 0  # v crosses its quantum 39 times: 0 events if its slope is missed
    np.testing.assert_allclose(r.x[-1, 1], -G * 4.0, atol=1e-12)
    assert abs(r.x[-1, 0] - (100.0 - 8.0 * G)) <= 4e-3


@pytest.mark.parametrize(("jacobian", "second"), MODES)
def test_double_integrator_driven_by_an_input(jacobian: str, second: str) -> None:
    """LinearPlant with a zero row of A: x' = v, v' = u = 2 from [1, -3]: v = -3 + 2 t, x = 1 - 3 t + t^2."""
    dq = 1e-3
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    times = np.linspace(0.0, 10.0, 11)
    r = qc.simulate(qc.LinearPlant(A, B), [1.0, -3.0], 10.0, dq_rel=0.0, dq_min=dq, u0=[2.0],
                    sample_times=times, jacobian=jacobian, second_derivative=second)
    np.testing.assert_allclose(r.x[:, 1], -3.0 + 2.0 * times, rtol=0, atol=1e-12)
    assert np.all(np.abs(r.x[:, 0] - (1.0 - 3.0 * times + times**2)) <= dq * times + 1e-12)


@pytest.mark.parametrize(("jacobian", "second"), MODES)
def test_linear_plant_with_an_empty_row_is_the_matrix_exponential(jacobian: str, second: str) -> None:
    """A = [[-1, 1], [0, 0]]: v is constant and x relaxes towards it; x = v0 + (x0 - v0) e^-t."""
    dq = 1e-4
    A = np.array([[-1.0, 1.0], [0.0, 0.0]])
    times = np.linspace(0.0, 8.0, 17)
    r = qc.simulate(qc.LinearPlant(A), [0.0, 2.0], 8.0, dq_rel=0.0, dq_min=dq, sample_times=times,
                    jacobian=jacobian, second_derivative=second)
    np.testing.assert_allclose(r.x[:, 1], 2.0, rtol=0, atol=1e-15)
    # Kofman's bound for the stable x-mode with v exact: |e_x| <= dQ_x (A_xx = -1).
    assert np.all(np.abs(r.x[:, 0] - (2.0 - 2.0 * np.exp(-times))) <= dq + 1e-12)
