"""QSS1 (`simulate(..., method="qss1")`) against closed forms, and the method key.

QSS1 holds each quantised state constant between its requantisations, so every state moves on
a straight line and its error on a stable linear system stays within the quantum (Kofman's
bound; for a scalar x' = -a x exactly dQ). Its event count grows as 1/dQ, QSS2's as 1/sqrt(dQ):
halving the quantum doubles QSS1's events and multiplies QSS2's by about 1.41.
"""

from __future__ import annotations

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.control.runs import run_controller
from qsscontrol.studies.comparison import npsauv_manoeuvre
from qsscontrol.scenario.schema import ScenarioError

MODES = ["plant", "numerical"]


def _decay(a: float) -> qc.LinearPlant:
    return qc.LinearPlant(np.array([[-a]]), np.zeros((1, 0)))


def _oscillator() -> qc.LinearPlant:
    return qc.LinearPlant(np.array([[0.0, 1.0], [-1.0, 0.0]]), np.zeros((2, 0)))


def test_the_registered_methods() -> None:
    assert _core.qss_methods() == ["qss1", "qss2"]


def test_an_unknown_method_names_the_known_ones() -> None:
    with pytest.raises(ValueError, match=r"unknown QSS method 'rk4'; the known methods are qss1, qss2"):
        qc.simulate(_decay(1.0), [1.0], 1.0, dq_rel=0.0, dq_min=1e-3, method="rk4")


@pytest.mark.parametrize("jacobian", MODES)
def test_decay_stays_within_one_quantum_of_the_exponential(jacobian: str) -> None:
    a, times = 2.0, np.linspace(0.0, 4.0, 401)
    for dq in (1e-2, 1e-3, 1e-4):
        r = qc.simulate(_decay(a), [1.0], 4.0, dq_rel=0.0, dq_min=dq, sample_times=times,
                        jacobian=jacobian, method="qss1")
        error = np.abs(r.x[:, 0] - np.exp(-a * r.t)).max()
        assert error <= dq, (dq, error)
        # Not exact either: the error is of the quantum's size (about 0.55 dq here).
        assert error >= 0.3 * dq, (dq, error)
        # The held Jacobian is the plant's matrix whichever way it is found.
        assert r.jacobian[0, 0] == pytest.approx(-a, rel=1e-6)


def test_the_trajectory_is_linear_between_events() -> None:
    # Sampled at every event: between two consecutive events x moves at the constant slope
    # -a q, with q the value x had at the earlier event (hysteresis: q = x there).
    a, dq = 1.0, 1e-2
    r = qc.simulate(_decay(a), [1.0], 2.0, dq_rel=0.0, dq_min=dq, method="qss1")
    t, x = r.t, r.x[:, 0]
    slopes = np.diff(x)[1:-1] / np.diff(t)[1:-1]
    np.testing.assert_allclose(slopes, -a * x[1:-2], rtol=1e-9)
    np.testing.assert_allclose(np.diff(x)[1:-1], -dq, rtol=1e-9)


def test_constant_input_ramps_exactly() -> None:
    plant = qc.LinearPlant(np.zeros((1, 1)), np.ones((1, 1)))
    r = qc.simulate(plant, [0.25], 10.0, dq_rel=0.0, dq_min=1e-2, u0=[0.5], sample_times=[0.0, 1.7, 6.1, 10.0],
                    method="qss1")
    np.testing.assert_allclose(r.x[:, 0], 0.25 + 0.5 * r.t, rtol=0, atol=1e-12)
    assert abs(r.requantizations - 0.5 * 10.0 / 1e-2) <= 1


def test_oscillator_follows_cosine_and_sine() -> None:
    period = 2 * np.pi
    times = np.linspace(0.0, period, 201)
    errors = []
    for dq in (1e-3, 5e-4):
        r = qc.simulate(_oscillator(), [1.0, 0.0], period, dq_rel=0.0, dq_min=dq, sample_times=times, method="qss1")
        exact = np.column_stack([np.cos(times), -np.sin(times)])
        errors.append(np.abs(r.x - exact).max())
        assert errors[-1] <= 10 * dq
    assert 1.5 < errors[0] / errors[1] < 2.5


def _events(method: str, dq: float) -> int:
    r = qc.simulate(_oscillator(), [1.0, 0.0], 2 * np.pi, dq_rel=0.0, dq_min=dq, sample_times=[2 * np.pi],
                    method=method)
    return r.requantizations


def test_events_scale_as_one_over_the_quantum_for_qss1_and_its_square_root_for_qss2() -> None:
    quanta = [1e-3, 5e-4, 2.5e-4, 1.25e-4]
    qss1 = [_events("qss1", dq) for dq in quanta]
    qss2 = [_events("qss2", dq) for dq in quanta]
    for k in range(1, len(quanta)):
        assert 1.9 < qss1[k] / qss1[k - 1] < 2.1, qss1
        assert 1.3 < qss2[k] / qss2[k - 1] < 1.55, qss2
    assert qss1[-1] > 10 * qss2[-1]


def _auv_start(plant: qc.Plant) -> tuple[np.ndarray, np.ndarray]:
    x0 = np.zeros(plant.n_states)
    x0[0] = 1.0
    u0 = np.zeros(plant.n_inputs)
    u0[-1] = 2500 * 1.0 / np.pi if plant.name.startswith("NPS") else 1000.0
    return x0, u0


PLANTS = {
    "VanDerPol": lambda: (qc.VanDerPol(1.0), np.array([2.0, 0.0]), None),
    "LotkaVolterra": lambda: (qc.LotkaVolterra(), np.array([0.5, 0.5]), None),
    "LinearPlant": lambda: (_oscillator(), np.array([1.0, 0.0]), None),
    "PythonPlant": lambda: (qc.PythonPlant(lambda x, u: np.array([x[1], -x[0]]), 2), np.array([1.0, 0.0]), None),
    "NpsAuv": lambda: (qc.NpsAuv(), *_auv_start(qc.NpsAuv())),
    "Remus100": lambda: (qc.Remus100(), *_auv_start(qc.Remus100())),
}


@pytest.mark.parametrize("name", sorted(PLANTS))
def test_every_plant_runs_under_qss1_close_to_qss2(name: str) -> None:
    plant, x0, u0 = PLANTS[name]()
    t_end = 5.0
    runs = {method: qc.simulate(plant, x0, t_end, dq_rel=1e-4, dq_min=1e-6, u0=u0, sample_times=[t_end],
                                method=method) for method in ("qss1", "qss2")}
    assert runs["qss1"].requantizations > runs["qss2"].requantizations > 0
    scale = np.maximum(np.abs(runs["qss2"].x[-1]), 1.0)
    assert np.abs(runs["qss1"].x[-1] - runs["qss2"].x[-1]).max() / scale.max() < 1e-2


def test_scenario_key_takes_a_registered_method() -> None:
    s = qc.paper_scenario()
    assert s.quantum.method == "qss2"
    s.quantum.method = "rk4"
    with pytest.raises(ScenarioError) as error:
        s.validate()
    assert error.value.key == "quantum.method"
    assert "the known methods are qss1, qss2" in str(error.value)


def test_odc_under_qss1_is_refused_with_the_reason() -> None:
    s = qc.paper_scenario()
    s.quantum.method = "qss1"
    with pytest.raises(ScenarioError) as error:
        qc.run(s)
    assert error.value.key == "quantum.method"
    assert "cannot run the objective directed controller" in str(error.value)


@pytest.mark.parametrize("kind", ["pid", "smc"])
def test_a_sampled_controller_flies_the_manoeuvre_under_qss1_as_under_qss2(kind: str) -> None:
    # PID and SMC hold their commands (zero-order hold): piecewise-constant inputs, which QSS1
    # follows. The two methods' runs differ by their integration errors only.
    runs = {}
    for method in ("qss1", "qss2"):
        scenario = npsauv_manoeuvre()
        scenario.t_end = 60.0
        scenario.method = method  # a core scenario: the key is flat there
        runs[method] = run_controller(scenario, kind)
    x1, x2 = runs["qss1"].x, runs["qss2"].x
    assert x1.shape == x2.shape and np.all(np.isfinite(x1))
    names = list(runs["qss2"].state_names)
    for state, tolerance in (("u", 0.02), ("z", 0.05), ("psi", 0.01)):
        k = names.index(state)
        assert np.abs(x1[:, k] - x2[:, k]).max() < tolerance, state


def test_the_method_key_reads_from_toml() -> None:
    text = qc.paper_scenario().to_toml_string()
    assert 'method = "qss2"' in text
    s = qc.paper_scenario()
    s.controller.kind = "pid"
    s.quantum.method = "qss1"
    assert qc.Scenario.from_toml_string(s.to_toml_string()).quantum.method == "qss1"
    with pytest.raises(ScenarioError, match="quantum.method"):
        qc.Scenario.from_toml_string(text.replace('method = "qss2"', 'method = "qss1"'))
