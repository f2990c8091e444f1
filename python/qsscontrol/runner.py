"""Running a scenario in the C++ core and collecting its result."""

from __future__ import annotations

import math
import numbers
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .control.mpc_loop import mpc_autopilot
from .progress import ProgressCallback
from .results.estimation import estimation_result
from .results.run_result import RunResult
from .scenario.scenario import Scenario, resolve_scenario
from .scenario.schema import python_table
from .scenario.validation import core_errors, core_scenario, mpc_config, validate
from .simulation import memory_budget_bytes

# The paper's own statistics (section 4.2), shown next to ours.
PAPER_STATS = {
    "control_calculations": 15334,
    "mean_update_rate_hz": 51.0,
    "real_time_factor": 35.0,
    "qss2": 0.36,
    "control": 0.52,
    "executor": 0.12,
}

def run(
    scenario: Scenario | str | Path,
    progress: ProgressCallback | None = None,
    chunks: int = 100,
    *,
    memory_budget: int | None = None,
) -> RunResult:
    """Runs a scenario in C++ (the hot loop never calls into Python) and returns its RunResult.

    `scenario` is a Scenario, a name ("paper", the built-in preset, or a scenario file shipped
    with the package such as "box"; `qsscontrol scenarios` lists them) or the path of a TOML
    file (a str or pathlib.Path). An unknown name raises ValueError listing the names.
    The scenario is validated first (ScenarioError names the key of a problem), its samples
    against `memory_budget` (bytes; default: QSSCONTROL_MEMORY_BUDGET, else a quarter of the
    physical memory). With
    `progress`, the run advances in `chunks` pieces (an integer >= 1, else ValueError) and
    calls progress(t, t_end) after each; the pieces do not change the result.
    """
    # Checked with or without `progress`: a wrong argument should not wait for a terminal.
    if isinstance(chunks, bool) or not isinstance(chunks, numbers.Integral) or chunks < 1:
        raise ValueError(f"chunks must be a positive integer, got {chunks!r}")
    scenario = resolve_scenario(scenario).scenario
    budget = memory_budget_bytes(memory_budget)
    # A kind whose settings are a Python table (the MPC's [controller.mpc]: lists the core
    # scenario cannot carry) is built here from that table; every other kind, Python's
    # registered laws included, the core builds from its registry.
    if python_table(scenario.controller.kind):
        return _run_mpc(scenario, progress, chunks, memory_budget)
    # Python checks the types and shapes; the core checks every value once, as it builds the
    # run (before anything runs), and its refusal names the key.
    core = core_scenario(scenario, "scenario")
    if progress is None:
        with core_errors("scenario"):
            raw = _core.run_scenario(core, budget)
    else:
        with core_errors("scenario"):
            runner = _core.ScenarioRun(core, budget)
        for k in range(1, chunks + 1):
            reached = runner.advance(scenario.t_end * k / chunks)
            progress(reached, scenario.t_end)
        raw = runner.result()
    return _result(scenario, raw)


def _result(scenario: Scenario, raw: dict[str, Any]) -> RunResult:
    """The RunResult of a core run's samples and counters (any controller)."""
    wall = float(raw["wall_time"])
    calculations = int(raw["control_calculations"])
    stats = {
        "control_calculations": calculations,
        "events": int(raw["integrator_events"]) + int(raw["input_events"]),
        "integrator_events": int(raw["integrator_events"]),
        "input_events": int(raw["input_events"]),
        "f_evaluations": int(raw["f_evaluations"]),
        "mean_update_rate_hz": calculations / scenario.t_end,
        "wall_time_s": wall,
        "real_time_factor": scenario.t_end / wall if wall > 0 else float("inf"),
        "qss2": float(raw["qss2_fraction"]),
        "control": float(raw["control_fraction"]),
        "executor": float(raw["executor_fraction"]),
        # The first time and full state of each rule of the plant's safe envelope that was left;
        # a bound that is not there (infinite) is None, so that summary.json stays plain JSON.
        "envelope_violations": [
            {**v, **{side: v[side] if math.isfinite(v[side]) else None for side in ("lower", "upper")}}
            for v in raw["envelope_violations"]
        ],
    }
    return RunResult(
        t=np.asarray(raw["t"]),
        x=np.asarray(raw["x"]),
        u=np.asarray(raw["u"]),
        u_dot=np.asarray(raw["u_dot"]),
        horizon=np.asarray(raw["horizon"]),
        control_counts=np.asarray(raw["control_counts"], dtype=np.int64),
        objective_values=np.asarray(raw["objective_values"]),
        references=np.asarray(raw["references"]),
        reference_labels=list(raw["reference_labels"]),
        waypoint_index=np.asarray(raw["waypoint_index"]),
        waypoint_reached_times=list(raw["waypoint_reached_times"]),
        waypoint_reached_distances=list(raw["waypoint_reached_distances"]),
        state_names=list(raw["state_names"]),  # the plant's, from its descriptor
        input_names=list(raw["input_names"]),
        stats=stats,
        scenario=scenario,  # resolve_scenario made it a copy
        estimation=estimation_result(raw.get("estimation")),
    )


def _run_mpc(scenario: Scenario, progress: ProgressCallback | None, chunks: int,
             memory_budget: int | None) -> RunResult:
    """controller.kind = "mpc": the MPC is Python's (qsscontrol.control.mpc, OSQP), a law object that a C++
    callback controller samples in the QSS2 loop every `step` of its plan (mpc_loop). The scenario,
    its [controller.mpc] table included, is validated first, so a bad table is named by its key."""
    validate(scenario, "scenario", memory_budget)
    config = mpc_config(scenario, "scenario")
    core = core_scenario(scenario, "scenario")
    law = mpc_autopilot(core, config)  # ImportError naming the mpc extra without osqp
    with core_errors("scenario"):
        raw = _core.run_with_python_law(core, law, float(config.step), [], memory_budget_bytes(memory_budget),
                                        True, "mpc", progress, chunks)
    return _result(scenario, raw)
