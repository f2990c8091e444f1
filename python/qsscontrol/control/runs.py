"""One controller's run of a `_core.Scenario` in the QSS2 closed loop, as arrays and timing.

The C++ baselines (run_controller) and the Python laws flown by the C++ callback controller
(mpc_loop.run_mpc) give the core's result dict; run_from_raw makes the ControllerRun of it that
the comparison (qsscontrol.studies.comparison) tabulates. It lives with the controllers, below
the scenario files and the studies, so that a controller's loop needs nothing from above it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from .. import _core

__all__ = ["ControllerRun", "run_controller", "run_from_raw"]


@dataclass
class ControllerRun:
    """One controller's run: the raw result arrays and its timing."""

    name: str
    t: NDArray[np.float64]
    x: NDArray[np.float64]
    u: NDArray[np.float64]
    references: NDArray[np.float64]
    reference_labels: list[str]
    state_names: list[str]
    input_names: list[str]
    update_times: NDArray[np.float64]  # [s] per timed control calculation
    stats: dict[str, Any]

    def state(self, name: str) -> NDArray[np.float64]:
        """The samples of one state, by name."""
        return self.x[:, self.state_names.index(name)]

    def input(self, name: str) -> NDArray[np.float64]:
        """The samples of one input, by name."""
        return self.u[:, self.input_names.index(name)]



def run_controller(scenario: Any, kind: str, gains: Mapping[str, float] | None = None,
                   memory_budget: int = 0) -> ControllerRun:
    """One run of a `_core.Scenario` under controller `kind` (any kind of the core's registry).

    Each control calculation is timed, except for ODC in a scenario with reallocations: these
    need the scenario's own ODC (not the timing wrapper), and its cost is then the profile's
    control share per calculation only."""
    timed = not (kind == "odc" and len(scenario.reallocations) > 0)
    raw = _core.run_with_controller(scenario, kind, dict(gains or {}), memory_budget, timed)
    return run_from_raw(kind, raw, scenario, timed)


def run_from_raw(kind: str, raw: Mapping[str, Any], scenario: Any, timed: bool) -> ControllerRun:
    """A ControllerRun of a core run's result dict (run_with_controller's or run_with_python_law's)
    for the `_core.Scenario` it flew."""
    wall = float(raw["wall_time"])
    t_end = float(scenario.t_end)
    stats = {
        "control_calculations": int(raw["control_calculations"]),
        "integrator_events": int(raw["integrator_events"]),
        "input_events": int(raw["input_events"]),
        "wall_time_s": wall,
        "real_time_factor": t_end / wall if wall > 0 else math.inf,
        "control_fraction": float(raw["control_fraction"]),
        "timed_updates": int(raw["timed_updates"]),
        "update_time_total_s": float(raw["update_time_total"]),
        "envelope_violations": [v["message"] for v in raw["envelope_violations"]],
        "timed": timed,
        "waypoints": len(scenario.guidance.waypoints),
        "waypoint_reached_times": [float(v) for v in raw["waypoint_reached_times"]],
        # The plant flown, so that a reader of the run finds its descriptor (units, angles, roles).
        "plant": {"model": scenario.plant.model, "variant": scenario.plant.variant,
                  "parameters": dict(scenario.plant.parameters)},
    }
    return ControllerRun(kind, np.asarray(raw["t"]), np.asarray(raw["x"]), np.asarray(raw["u"]),
                         np.asarray(raw["references"]), list(raw["reference_labels"]), list(raw["state_names"]),
                         list(raw["input_names"]), np.asarray(raw["update_times"]), stats)
