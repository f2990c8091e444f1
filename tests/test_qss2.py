"""QSS2 engine: accuracy and step counts against theory, a tight ODE reference and qss-solver."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import qsscontrol as qc


def loglog_slope(x: list[float], y: list[float]) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


# 1. Kofman's global error bound for a stable linear system.
@pytest.mark.parametrize("quantum", [1e-2, 1e-3, 1e-4])
def test_linear_error_within_kofman_bound(quantum: float) -> None:
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    x0 = np.array([1.0, 0.0])
    result = qc.simulate(qc.LinearPlant(A), x0, 10.0, dq_rel=0.0, dq_min=quantum)
    exact = np.array([expm(A * t) @ x0 for t in result.t])
    error = np.abs(result.x - exact)
    # |e(t)| <= |V| |Re(L)^-1 L| |V^-1| dQ (Kofman 2002), componentwise.
    eigenvalues, V = np.linalg.eig(A)
    amplification = np.abs(np.diag(eigenvalues / eigenvalues.real))
    bound = (np.abs(V) @ amplification @ np.abs(np.linalg.inv(V)) @ np.full(2, quantum)).real
    assert len(result.t) > 10
    assert np.all(error <= bound), (error.max(axis=0), bound)
    # The bound is not vacuous here: the error is of the quantum's order.
    assert error.max() > 0.05 * quantum


# 2. Van der Pol: first-order accuracy, events growing as dQ^(-1/2).
def test_van_der_pol_convergence() -> None:
    def f(_t: float, x: np.ndarray) -> list[float]:
        return [x[1], (1 - x[0] ** 2) * x[1] - x[0]]

    reference = solve_ivp(f, [0, 100], [2.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
    quanta = [1e-2, 1e-3, 1e-4, 1e-5]
    errors, counts = [], []
    for dq in quanta:
        r = qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 100.0, dq_rel=dq, dq_min=1e-3 * dq, sample_times=[100.0])
        errors.append(np.abs(r.x[-1] - reference).max())
        counts.append(r.requantizations)
    assert all(a > b for a, b in zip(errors, errors[1:])), errors
    assert loglog_slope(quanta, errors) == pytest.approx(1.0, abs=0.2), errors
    assert loglog_slope(quanta, counts) == pytest.approx(-0.5, abs=0.05), counts


# 3. Lotka-Volterra against the public qss-solver engine (QSS2, numerical derivatives).
# The numbers are qss-solver's requantisations (both states together) and its maximum errors
# over the run against a tight reference, for
# x' = 0.1 x1 - 0.1 x1 x2, 0.1 x1 x2 - 0.1 x2 from (0.5, 0.5), t_end = 300, dQmin = 1e-6.
QSS_SOLVER_LV = {
    # dq_rel: (requantisations, max error x1, max error x2)
    1e-3: (1077, 3.2e-3, 4.5e-3),
    1e-4: (3416, 4.7e-4, 6.0e-4),
    1e-5: (10814, 5.0e-5, 6.4e-5),
}
# Measured (both Jacobian modes): 1077 / 3416 / 10812 requantisations, 0.00 / 0.00 / 0.02 %
# from qss-solver's; error ratios 0.996-1.017 (x1) and 1.001-1.031 (x2).
# Counts: 0.1 % (11 events at 1e-5) is five times the largest difference measured; an event
# more or less is the rounding of an event time in one implementation or the other. A wrong
# quantum moves them by more; a wrong curvature need not (the held-Jacobian scheme below gives
# 3418, inside this tolerance), so the error ratios below are what catch it.
COUNT_TOLERANCE = 1e-3
# Errors: qss-solver's are given to two significant digits (rounding up to 1.6 % of 3.2e-3),
# and the maximum over a run depends on where it is sampled (ours at every event); 0.95-1.10x
# takes both, and three times the measured 3 % excess. The held-Jacobian scheme (1.64-1.66x)
# falls outside.
ERROR_RATIO_RANGE = (0.95, 1.10)


@pytest.fixture(scope="module")
def lotka_volterra_reference():
    def f(_t: float, x: np.ndarray) -> list[float]:
        return [0.1 * x[0] - 0.1 * x[0] * x[1], 0.1 * x[0] * x[1] - 0.1 * x[1]]

    return solve_ivp(f, [0, 300], [0.5, 0.5], method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True).sol


@pytest.mark.parametrize("jacobian", ["plant", "numerical"])
@pytest.mark.parametrize("dq_rel", sorted(QSS_SOLVER_LV))
def test_lotka_volterra_matches_qss_solver(lotka_volterra_reference, dq_rel: float, jacobian: str) -> None:
    count, error1, error2 = QSS_SOLVER_LV[dq_rel]
    r = qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 300.0, dq_rel=dq_rel, dq_min=1e-6, jacobian=jacobian)
    assert r.requantizations == pytest.approx(count, rel=COUNT_TOLERANCE)
    error = np.abs(r.x - lotka_volterra_reference(r.t).T).max(axis=0)
    low, high = ERROR_RATIO_RANGE
    assert low * error1 <= error[0] <= high * error1
    assert low * error2 <= error[1] <= high * error2


def test_held_jacobian_second_derivative_is_the_papers_literal_scheme(lotka_volterra_reference) -> None:
    """The literal eq. (6) reading (stale columns) still converges, with a larger error."""
    r = qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 300.0, dq_rel=1e-4, dq_min=1e-6, second_derivative="held_jacobian")
    error = np.abs(r.x - lotka_volterra_reference(r.t).T).max(axis=0)
    # The same number of events as qss-solver (3416; measured 3418) within the tolerance above...
    assert r.requantizations == pytest.approx(3416, rel=COUNT_TOLERANCE)
    # ...but past qss-solver's errors by more than 1.5x (measured 1.66x, 1.64x: the
    # finding that made the current-point curvature the default), and still of their order.
    ratio = error / np.array([4.7e-4, 6.0e-4])
    assert np.all(ratio > 1.5) and np.all(ratio < 2.0), ratio


# 4. The Jacobian held by the function block.
@pytest.mark.parametrize("t_end", [0.7, 7.3, 31.0])
def test_jacobian_readout_van_der_pol(t_end: float) -> None:
    plant = qc.VanDerPol(1.0)
    r = qc.simulate(plant, [2.0, 0.0], t_end, dq_rel=1e-5, dq_min=1e-8, jacobian="numerical")
    # Each column is the forward difference at its own variable's last event (eq. 6).
    for k in range(2):
        A_exact, _ = plant.jacobian(r.jacobian_points[:2, k])
        np.testing.assert_allclose(r.A[:, k], A_exact[:, k], rtol=1e-6, atol=1e-7)
    # Against the Jacobian at the final operating point, the columns are as stale as the
    # quanta the other variables have moved since: close, not equal.
    A_now, _ = plant.jacobian(r.quantised_state)
    np.testing.assert_allclose(r.A, A_now, atol=0.05)


def test_jacobian_readout_linear_plant() -> None:
    A = np.array([[0.0, 1.0, 0.0], [-2.0, -3.0, 0.5], [0.0, 0.2, -1.0]])
    B = np.array([[0.0], [1.0], [0.3]])
    r = qc.simulate(qc.LinearPlant(A, B), [1.0, 0.0, -1.0], 5.0, dq_rel=1e-4, dq_min=1e-6, u0=[0.7], jacobian="numerical")
    np.testing.assert_allclose(r.A, A, atol=1e-7)
    np.testing.assert_allclose(r.B, B, atol=1e-7)


# 5. Determinism, and a Python plant that matches the C++ one.
def test_runs_are_bit_identical() -> None:
    runs = [qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 20.0, dq_rel=1e-4, dq_min=1e-7) for _ in range(2)]
    assert np.array_equal(runs[0].t, runs[1].t)
    assert np.array_equal(runs[0].x, runs[1].x)
    assert np.array_equal(runs[0].events_per_state, runs[1].events_per_state)


def test_python_plant_matches_cpp_plant() -> None:
    def vdp(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return np.array([x[1], 1.0 * (1.0 - x[0] * x[0]) * x[1] - x[0]])

    times = np.linspace(0.0, 20.0, 201)
    kwargs = dict(dq_rel=1e-4, dq_min=1e-7, sample_times=times, jacobian="numerical")
    cpp = qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 20.0, **kwargs)
    py = qc.simulate(qc.PythonPlant(vdp, 2), [2.0, 0.0], 20.0, **kwargs)
    assert np.array_equal(cpp.events_per_state, py.events_per_state)
    np.testing.assert_allclose(py.x, cpp.x, rtol=0, atol=1e-12)


def test_python_plant_with_jacobian_matches_cpp_plant() -> None:
    def vdp(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return np.array([x[1], (1.0 - x[0] * x[0]) * x[1] - x[0]])

    def jac(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.array([[0.0, 1.0], [-2.0 * x[0] * x[1] - 1.0, 1.0 - x[0] ** 2]]), np.zeros((2, 0))

    kwargs = dict(dq_rel=1e-3, dq_min=1e-6, sample_times=[5.0])
    cpp = qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 5.0, **kwargs)
    py = qc.simulate(qc.PythonPlant(vdp, 2, jacobian=jac), [2.0, 0.0], 5.0, **kwargs)
    assert np.array_equal(cpp.events_per_state, py.events_per_state)
    np.testing.assert_allclose(py.x, cpp.x, rtol=0, atol=1e-9)


def test_samples_without_sample_times_are_at_every_requantisation() -> None:
    r = qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 3.0, dq_rel=1e-3, dq_min=1e-6)
    assert len(r.t) == r.requantizations + 2  # t = 0, every event, t_end
    assert r.t[0] == 0.0 and r.t[-1] == 3.0
    assert np.all(np.diff(r.t) >= 0)
    assert r.x.shape == (len(r.t), 2)


def test_sampled_states_are_the_exact_polynomials() -> None:
    """Samples between events lie on the QSS2 parabola, not on a chord between events.

    On x' = -x the derivative between two events is -q(t), linear in t, so x is a parabola that
    starts at x_k with the slope f(q_k) = -x_k (q jumps to x at the requantisation) and ends at
    x_{k+1}: three facts that fix it. The chord through the events misses it by up to 0.02
    here (dQ = 0.05), a tolerance of 1e-12 leaves only rounding.
    """
    A = np.array([[-1.0]])
    times = np.linspace(0, 2, 401)
    sampled = qc.simulate(qc.LinearPlant(A), [1.0], 2.0, dq_rel=0.0, dq_min=0.05, sample_times=times)
    events = qc.simulate(qc.LinearPlant(A), [1.0], 2.0, dq_rel=0.0, dq_min=0.05)  # t = 0, every event, t_end
    t_k, x_k = events.t, events.x[:, 0]
    assert len(t_k) >= 5  # at least three intervals between events
    parabola = np.empty_like(times)
    chord = np.interp(times, t_k, x_k)
    for k in range(len(t_k) - 1):
        tau = t_k[k + 1] - t_k[k]
        slope = -x_k[k]  # f(q) at the interval's start, where q = x_k
        curvature = 2.0 * (x_k[k + 1] - x_k[k] - slope * tau) / tau**2
        inside = (times >= t_k[k]) & (times <= t_k[k + 1])
        s = times[inside] - t_k[k]
        parabola[inside] = x_k[k] + slope * s + 0.5 * curvature * s**2
    np.testing.assert_allclose(sampled.x[:, 0], parabola, rtol=0, atol=1e-12)
    assert np.abs(chord - parabola).max() > 0.01  # the check tells a chord from the parabola
    # And the trajectory stays within Kofman's bound dQ of exp(-t) (scalar, real eigenvalue).
    assert np.abs(sampled.x[:, 0] - np.exp(-times)).max() <= 0.05


def test_event_log_records_every_requantisation() -> None:
    r = qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 2.0, dq_rel=1e-3, dq_min=1e-6, log_events=True)
    times, kinds, indices = r.event_log
    assert len(times) == r.requantizations
    assert np.all(kinds == int(qc._core.EventKind.integrator))
    assert np.array_equal(np.bincount(indices, minlength=2), r.events_per_state)
    assert r.event_counts["integrator"] == r.requantizations


# Bad input: clear errors, never a crash.
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(x0=[1.0]), "x0 must have shape"),
        (dict(x0=[np.nan, 0.0]), "not finite"),
        (dict(dq_min=0.0), "dq_min"),
        (dict(dq_min=-1e-3), "dq_min"),
        (dict(dq_min=[1e-3, 1e-3, 1e-3]), "one per state"),
        (dict(dq_rel=-1.0), "dq_rel"),
        (dict(t_end=0.0), "t_end"),
        (dict(t_end=-1.0), "t_end"),
        (dict(t_end=np.inf), "t_end"),
        (dict(sample_times=[0.5, 0.2]), "sorted"),
        (dict(sample_times=[2.0]), "outside"),
        (dict(jacobian="magic"), "jacobian must be"),
        (dict(u0=[1.0]), "u0 must have shape"),
    ],
)
def test_bad_input_raises_value_error(kwargs: dict, message: str) -> None:
    args = dict(x0=[2.0, 0.0], t_end=1.0, dq_rel=1e-3, dq_min=1e-6)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        qc.simulate(qc.VanDerPol(), args.pop("x0"), args.pop("t_end"), **args)


def test_python_plant_error_keeps_its_type_with_context() -> None:
    class Boom(Exception):
        pass

    def f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        if x[0] < 1.5:
            raise Boom("model left its domain")
        return np.array([x[1], -x[0]])

    with pytest.raises(Boom) as info:
        qc.simulate(qc.PythonPlant(f, 2), [2.0, 0.0], 10.0, dq_rel=1e-3, dq_min=1e-6)
    assert any("PythonPlant.f raised at x" in note for note in info.value.__notes__)


def test_python_plant_wrong_shape() -> None:
    plant = qc.PythonPlant(lambda x, u: np.zeros(3), 2)
    with pytest.raises(ValueError, match=r"must return an array of shape \(2,\), got shape \(3,\)"):
        qc.simulate(plant, [1.0, 0.0], 1.0, dq_rel=1e-3, dq_min=1e-6)


def test_python_plant_non_finite_derivative_stops_with_time_and_state() -> None:
    plant = qc.PythonPlant(lambda x, u: np.array([x[1], np.nan if x[0] < 0.9 else -x[0]]), 2)
    with pytest.raises(qc.SimulationError, match=r"t = [0-9.]+ s.*not finite.*x0="):
        qc.simulate(plant, [1.0, 0.0], 10.0, dq_rel=1e-3, dq_min=1e-6)


def test_bad_plants() -> None:
    with pytest.raises(ValueError, match="square"):
        qc.LinearPlant(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="rows"):
        qc.LinearPlant(np.eye(2), np.zeros((3, 1)))
    with pytest.raises(ValueError, match="n_states"):
        qc.PythonPlant(lambda x, u: x, 0)
    with pytest.raises(ValueError, match="expected 2"):
        qc.VanDerPol().derivatives(np.zeros(3))
