"""The memory budget of a run: refused before it starts, stopped when it outgrows it.

Without a bound, `simulate` with t_end = 1e12, or dq_min = 1e-300 with dq_rel = 0, would record
every event until the kernel killed the process. The budgets here are tiny and set by the
option, so each test runs in milliseconds.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core

VDP_ROW = 8 * 3  # bytes per sample of Van der Pol: t, x0, x1


def test_default_budget_is_a_quarter_of_physical_memory() -> None:
    env = {k: v for k, v in os.environ.items() if k != "QSSCONTROL_MEMORY_BUDGET"}
    code = "from qsscontrol import _core; print(_core.default_memory_budget(), _core.physical_memory())"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    budget, physical = map(int, out.split())
    # The kernel's own figure, independent of the core's sysconf call.
    with open("/proc/meminfo") as meminfo:
        total_kb = int(next(line for line in meminfo if line.startswith("MemTotal:")).split()[1])
    assert abs(physical - total_kb * 1024) <= 64 * 1024**2  # within 64 MiB of MemTotal (kernel reserve)
    assert budget == physical // 4


def test_environment_variable_sets_the_default() -> None:
    code = ("import qsscontrol as qc; import numpy as np\n"
            "try:\n"
            "    qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 10.0, dq_rel=0.0, dq_min=1e-3,"
            " sample_times=np.linspace(0, 10, 1000))\n"
            "except qc.MemoryBudgetError as e:\n"
            "    print(e)\n")
    env = {**os.environ, "QSSCONTROL_MEMORY_BUDGET": "10k"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert "sample_times: 1000 samples of 24 bytes need 24 kB, more than the memory budget of 10 kB" in out
    assert "set by QSSCONTROL_MEMORY_BUDGET" in out


def test_requested_samples_beyond_the_budget_are_refused_before_the_run() -> None:
    times = np.linspace(0.0, 10.0, 1000)
    with pytest.raises(qc.MemoryBudgetError, match=r"sample_times: 1000 samples of 24 bytes need 24 kB, more than "
                       r"the memory budget of 23\.999 kB \(memory_budget\)"):
        qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 10.0, dq_rel=1e-3, dq_min=1e-6, sample_times=times,
                    memory_budget=1000 * VDP_ROW - 1)
    r = qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 10.0, dq_rel=1e-3, dq_min=1e-6, sample_times=times,
                    memory_budget=1000 * VDP_ROW)
    assert r.x.shape == (1000, 2)


@pytest.mark.parametrize(("t_end", "dq_rel", "dq_min"), [(1e12, 1e-3, 1e-6), (10.0, 0.0, 1e-300)])
def test_a_record_that_outgrows_the_budget_stops_the_run(t_end: float, dq_rel: float, dq_min: float) -> None:
    """Two cases: an endless run, and a vanishing quantum, sampled at every event."""
    with pytest.raises(qc.MemoryBudgetError, match=r"outgrew its memory budget of 1 MB at t = .*sample_times"):
        qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], t_end, dq_rel=dq_rel, dq_min=dq_min, memory_budget=10**6)


def test_the_event_log_counts_against_the_budget() -> None:
    with pytest.raises(qc.MemoryBudgetError, match="16 bytes per logged event; give sample_times or log_events=False"):
        qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 1e12, dq_rel=1e-3, dq_min=1e-6, sample_times=[1.0],
                    log_events=True, memory_budget=10**5)


def test_memory_budget_error_is_a_simulation_error() -> None:
    assert issubclass(qc.MemoryBudgetError, qc.SimulationError)
    assert issubclass(qc.MemoryBudgetError, RuntimeError)


@pytest.mark.parametrize("bad", ["1G", 1.5, True, 0, -1])
def test_bad_budgets_are_rejected(bad: object) -> None:
    with pytest.raises((TypeError, ValueError), match="memory_budget"):
        qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 1.0, dq_rel=1e-3, dq_min=1e-6, memory_budget=bad)  # type: ignore[arg-type]


def test_scenario_beyond_the_budget_is_refused_naming_the_key() -> None:
    s = qc.paper_scenario()
    # 300 s every 0.1 s: 3002 samples of 300 bytes (t, 12 states, 6 inputs and slopes, tau,
    # 3 objective horizons and 3 values, 4 references, 8 for the control count, 4 for the
    # waypoint index).
    with pytest.raises(qc.ScenarioError, match=r"^scenario: sample_period: t_end / sample_period gives 3002 samples "
                       r"of 300 bytes, 900\.6 kB, more than the memory budget of 900\.599 kB \(memory_budget\)"):
        qc.run(s, memory_budget=3002 * 300 - 1)
    # The core refuses it too, with the same figures, for callers that skip the validation.
    with pytest.raises(qc.MemoryBudgetError, match="3002 samples of 300 bytes"):
        _core.ScenarioRun(s.to_core(), 3002 * 300 - 1)
    with pytest.raises(qc.MemoryBudgetError, match="3002 samples of 300 bytes"):
        _core.run_scenario(s.to_core(), 3002 * 300 - 1)


def test_scenario_within_the_budget_runs_and_its_arrays_are_not_copies() -> None:
    s = qc.paper_scenario()
    s.t_end = 2.0
    r = qc.run(s, memory_budget=22 * 300)  # 0, 0.1, ..., 2.0 and one spare
    assert r.x.shape == (21, 12)
    raw = _core.run_scenario(s.to_core(), 22 * 300)
    for key in ("t", "x", "u", "u_dot", "horizon", "objective_horizons", "control_counts", "objective_values",
                "references"):
        array = raw[key]
        # The arrays own no data: they view the C++ vector moved into a capsule, their base.
        assert not array.flags.owndata, key
        assert type(array.base).__name__ == "PyCapsule", key
    run = _core.ScenarioRun(s.to_core())
    run.advance(2.0)
    first = run.result()
    assert run.result() is first  # moved out once; the same dict afterwards
    with pytest.raises(RuntimeError, match="the result has been taken"):
        run.advance(3.0)
    np.testing.assert_array_equal(first["x"], raw["x"])


def test_simulate_arrays_are_not_copies() -> None:
    raw = _core.simulate(qc.VanDerPol(1.0), np.array([2.0, 0.0]), 1.0, np.full(2, 1e-3), np.full(2, 1e-6),
                         np.zeros(0), [])
    for key in ("t", "x"):
        assert not raw[key].flags.owndata
        assert type(raw[key].base).__name__ == "PyCapsule"
