"""A Python control law in the C++ QSS2 closed loop (CallbackController, run_with_python_law), and
the LTV MPC flown through it (mpc_loop.run_mpc).

References: the acceptance criteria on the paper-like manoeuvre (depth within 0.5 m from 150 s, heading
within 0.02 rad from 90 s, no surface breach); the C++ PID adapter (the same law through the
callback must give the same trajectory, bitwise); the rate-limited zero-order hold's exact
recursion for a constant command.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.studies.comparison import npsauv_manoeuvre, remus100_manoeuvre, run_controller
from qsscontrol.control.mpc_loop import MPC_TUNING

MANOEUVRES = {"npsauv": npsauv_manoeuvre, "remus100": remus100_manoeuvre}


class PidThroughPython:
    """The compiled PID law wrapped as a Python law object (what the callback sees)."""

    def __init__(self, config: Any) -> None:
        self.law = _core.PidAutopilot(config)
        self.calls = 0

    def set_references(self, depth: float, heading: float, speed: float) -> None:
        self.law.set_references(depth, heading, speed)

    def reset(self, x: np.ndarray) -> None:
        self.law.reset(x)

    def step(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        self.calls += 1
        return self.law.step(t, x, u)


def test_python_law_through_the_callback_equals_the_cpp_pid_adapter() -> None:
    s = remus100_manoeuvre(t_end=60.0)
    reference = run_controller(s, "pid")
    law = PidThroughPython(_core.pid_law_config(s))
    raw = _core.run_with_python_law(s, law, law.law.config.period)
    assert law.calls == reference.stats["control_calculations"] == int(raw["control_calculations"])
    np.testing.assert_array_equal(np.asarray(raw["t"]), reference.t)
    np.testing.assert_array_equal(np.asarray(raw["x"]), reference.x)
    np.testing.assert_array_equal(np.asarray(raw["u"]), reference.u)
    assert int(raw["timed_updates"]) == law.calls


class Constant:
    """Commands one rudder angle; the held value must follow the exact rate-limited hold."""

    def __init__(self, rudder: float) -> None:
        self.rudder = rudder
        self.held: list[float] = []
        self.references: list[tuple[float, float, float]] = []

    def set_references(self, depth: float, heading: float, speed: float) -> None:
        self.references.append((depth, heading, speed))

    def step(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        self.held.append(float(u[0]))
        out = u.copy()
        out[0] = self.rudder
        return out


def test_a_constant_command_follows_the_rate_limited_zero_order_hold() -> None:
    s = npsauv_manoeuvre(t_end=3.0)
    full = _core.complete_scenario(s)
    rate = float(full.rate_limit[0])  # rad/s, the rudder's
    period, command = 0.3, 0.25
    law = Constant(command)
    raw = _core.run_with_python_law(s, law, period, [0])
    # Sample k (t = k period) holds min(command, k+1 steps of rate * period) from 0.
    step = rate * period
    expected_held = [min(command, k * step) for k in range(len(law.held))]
    np.testing.assert_allclose(law.held, expected_held, rtol=0, atol=1e-15)
    t, u = np.asarray(raw["t"]), np.asarray(raw["u"])
    k = np.floor(t / period + 1e-9)
    np.testing.assert_allclose(u[:, 0], np.minimum(command, (k + 1) * step), rtol=0, atol=1e-15)
    # The other inputs are not driven: unchanged.
    np.testing.assert_array_equal(u[:, 1:], np.broadcast_to(np.asarray(full.u0)[1:], u[:, 1:].shape))
    # The scenario's objective references reach the law (depth 30 m, heading 0.9 rad, 1.5 m/s).
    assert law.references[0] == pytest.approx((30.0, 0.9, 1.5))


def test_reference_changes_and_faults_reach_the_law_as_for_the_adapters() -> None:
    s = npsauv_manoeuvre(t_end=3.0)
    change = _core.ReferenceChange()
    change.time, change.objective, change.state, change.value = 1.0, "depth", "z", 12.0
    fault = _core.InputFault()
    fault.time, fault.input, fault.value = 1.5, "delta_r", 0.01
    s.reference_changes, s.faults = [change], [fault]
    law = Constant(0.25)
    raw = _core.run_with_python_law(s, law, 0.3, [0])
    assert law.references[0] == pytest.approx((30.0, 0.9, 1.5))
    assert law.references[-1] == pytest.approx((12.0, 0.9, 1.5))  # the depth reference from t = 1 s
    t, u = np.asarray(raw["t"]), np.asarray(raw["u"])
    # Stuck at 0.01 rad from 1.5 s: the law's command for it is ignored from then on.
    np.testing.assert_array_equal(u[t >= 1.5, 0], 0.01)


def test_guided_references_reach_a_python_law_and_are_recorded() -> None:
    """The box's waypoint guidance sets the heading reference as the vehicle moves; the law gets
    each new one, and the run records the references the law followed (as for PID and SMC)."""
    from qsscontrol.studies.comparison import core_scenario

    s, _ = core_scenario("box")
    s.t_end = 30.0
    law = Constant(0.05)  # a steady turn off the leg: the line-of-sight heading follows
    raw = _core.run_with_python_law(s, law, 0.5)
    labels = list(raw["reference_labels"])
    psi_ref = np.asarray(raw["references"])[:, labels.index("heading.psi")]
    headings = sorted({round(h, 12) for _, h, _ in law.references})
    assert len(headings) > 2  # guidance moved it
    assert np.ptp(psi_ref) > 0.0
    # Every recorded value is one the law was given (on the state's branch: psi ref - 2 pi k).
    wrapped = (psi_ref + math.pi) % (2 * math.pi) - math.pi
    given = (np.asarray(headings) + math.pi) % (2 * math.pi) - math.pi
    assert np.all(np.min(np.abs(wrapped[:, None] - given[None, :]), axis=1) < 1e-9)
    # The first leg's depth (20 m), not the objective's initial 30 m, is what is recorded.
    z_ref = np.asarray(raw["references"])[:, labels.index("depth.z")]
    assert law.references[-1][0] == 20.0 and np.all(z_ref[1:] == 20.0), np.unique(z_ref)


class Raises:
    def step(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        if t > 1.0:
            raise ValueError("law broke")
        return u


class ReturnsNan:
    def step(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        out = u.copy()
        if t > 1.0:
            out[1] = math.nan
        return out


class WrongShape:
    def step(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return u[:3]


def test_an_exception_in_the_law_ends_the_run_naming_the_time() -> None:
    with pytest.raises(_core.ControlLawError, match=r"control law 'python' raised in step\(\) at t = 1\.2 s: "
                                                    r"ValueError: law broke") as info:
        _core.run_with_python_law(npsauv_manoeuvre(t_end=5.0), Raises(), 0.2)
    assert isinstance(info.value.__cause__, ValueError)
    assert issubclass(_core.ControlLawError, _core.SimulationError)


def test_a_nan_command_names_the_input_and_the_time() -> None:
    with pytest.raises(_core.ControlLawError, match=r"step\(\) at t = 1\.2 s commanded nan for input delta_s"):
        _core.run_with_python_law(npsauv_manoeuvre(t_end=5.0), ReturnsNan(), 0.2)


def test_a_command_of_the_wrong_shape_is_refused() -> None:
    with pytest.raises(_core.ControlLawError, match=r"step\(\) at t = 0 s returned shape \(3,\), expected 6 inputs"):
        _core.run_with_python_law(npsauv_manoeuvre(t_end=5.0), WrongShape(), 0.2)


def test_bad_law_arguments() -> None:
    with pytest.raises(TypeError, match="no step"):
        _core.run_with_python_law(npsauv_manoeuvre(t_end=1.0), object(), 0.2)
    with pytest.raises(ValueError, match="period must be > 0"):
        _core.run_with_python_law(npsauv_manoeuvre(t_end=1.0), Raises(), 0.0)
    with pytest.raises(ValueError, match="driven input 9 out of range"):
        _core.run_with_python_law(npsauv_manoeuvre(t_end=1.0), Raises(), 0.2, [9])


def test_progress_is_called_per_piece() -> None:
    seen: list[tuple[float, float]] = []
    _core.run_with_python_law(npsauv_manoeuvre(t_end=2.0), Constant(0.0), 0.2, [0],
                              progress=lambda t, end: seen.append((t, end)), chunks=4)
    assert seen == [(0.5, 2.0), (1.0, 2.0), (1.5, 2.0), (2.0, 2.0)]


# --- the MPC in the loop -------------------------------------------------------------------

@pytest.mark.parametrize("vehicle", sorted(MANOEUVRES))
def test_mpc_in_the_qss2_loop_meets_the_criteria(vehicle: str) -> None:
    pytest.importorskip("osqp")
    from qsscontrol.control.mpc_loop import run_mpc

    run = run_mpc(MANOEUVRES[vehicle]())
    t, z, psi = run.t, run.state("z"), run.state("psi")
    assert np.max(np.abs(z[t >= 150.0] - 30.0)) <= 0.5
    heading_error = (psi - 0.9 + math.pi) % (2 * math.pi) - math.pi
    assert np.max(np.abs(heading_error[t >= 90.0])) <= 0.02
    assert z.min() > 0.0 and not run.stats["envelope_violations"]
    # Sampled every plan step, each update timed.
    step = float(MPC_TUNING["step"])
    assert run.stats["control_calculations"] == run.stats["timed_updates"] == len(run.update_times)
    assert run.stats["control_calculations"] == pytest.approx(300.0 / step, abs=2)


def test_mpc_flies_the_papers_own_manoeuvre_from_its_file() -> None:
    """The paper's start (scenarios/paper.toml: 1.1 m/s, n ramping to the 1.5 m/s trim) under
    `[controller] kind = "mpc"` with the tuned design: the acceptance criteria. (A 2 s plan fails
    here, 8.8 m off from 150 s: the reason for the 5 s plan, scripts/tuning/mpc_design.py.)"""
    pytest.importorskip("osqp")
    s = qc.Scenario.from_toml(Path(__file__).resolve().parents[1] / "scenarios" / "paper.toml")
    s.controller.kind = "mpc"
    result = qc.run(s)
    t, z, psi = result.t, result.state("z"), result.state("psi")
    assert np.max(np.abs(z[t >= 150.0] - 30.0)) <= 0.5
    heading_error = (psi - 0.9 + math.pi) % (2 * math.pi) - math.pi
    assert np.max(np.abs(heading_error[t >= 90.0])) <= 0.02
    assert z.min() > 0.0 and not result.stats["envelope_violations"]


def test_mpc_relinearises_from_the_exact_jacobian() -> None:
    pytest.importorskip("osqp")
    from qsscontrol.control.mpc_loop import mpc_autopilot

    law = mpc_autopilot(npsauv_manoeuvre())
    assert law.plant.has_jacobian  # discretise's (A, B) are then the exact derivatives, not differences
    assert isinstance(law.plant, _core.NpsAuv)


def test_missing_osqp_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    from qsscontrol.control import mpc_loop

    monkeypatch.setitem(sys.modules, "osqp", None)
    with pytest.raises(ImportError, match=r"qsscontrol\[mpc\]"):
        mpc_loop.run_mpc(npsauv_manoeuvre())


def test_expm_small_agrees_with_scipy() -> None:
    scipy_linalg = pytest.importorskip("scipy.linalg")
    from qsscontrol.control.mpc import expm_small

    rng = np.random.default_rng(12)
    for scale in (0.01, 0.3, 2.0, 40.0):
        M = rng.standard_normal((19, 19)) * scale / 19
        exact = scipy_linalg.expm(M)
        np.testing.assert_allclose(expm_small(M), exact, rtol=0, atol=1e-13 * np.abs(exact).max())
    # The MPC's own augmented matrix: the NPS AUV II's exact Jacobian and f at 1.5 m/s, 0.2 s.
    plant = _core.NpsAuv()
    x = np.zeros(12)
    x[0], x[8] = 1.5, 10.0
    u = np.asarray(_core.plant_trim("npsauv", x.tolist()))
    A, B = (np.asarray(m) for m in plant.jacobian(x, u))
    M = np.zeros((19, 19))
    M[:12, :12], M[:12, 12:18], M[:12, -1] = A, B, plant.derivatives(x, u)
    exact = scipy_linalg.expm(0.2 * M)
    np.testing.assert_allclose(expm_small(0.2 * M), exact, rtol=0, atol=1e-14 * np.abs(exact).max())
