"""Benchmark (not a test): the cost of truth and model apart, in one run of this script.

The paper's manoeuvre as the preset runs it (one QSS2 simulation, no estimator) and as
scenarios/paper_disturbed.toml runs it with each state source ("true": the truth injected every
0.05 s, "ekf", "raw"), alternated `runs` times; prints the median wall time, the real-time
factor, the integrator and input events per simulated second and the ratios to the preset run.
The docs build (docs/macros_guides.py) calls `measure` with a few runs.
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path
from typing import Any

import qsscontrol as qc

REPO = Path(__file__).resolve().parent.parent
PRESET = "preset (no estimator)"


def cases() -> dict[str, qc.Scenario]:
    """The preset and the disturbed manoeuvre under each state source, profiling off."""
    base = qc.paper_scenario()
    disturbed = qc.Scenario.from_toml(REPO / "scenarios" / "paper_disturbed.toml")
    out: dict[str, qc.Scenario] = {PRESET: base}
    for source in ("true", "ekf", "raw"):
        s = disturbed.copy()
        s.estimation.estimator = {**(s.estimation.estimator or {}), "source": source}
        out[f"disturbed, {source}"] = s
    for s in out.values():
        s.profile = False
    return out


def measure(runs: int) -> list[dict[str, Any]]:
    """One row per case: median wall time [s] over `runs` alternated runs, real-time factor,
    events per simulated second and the ratios of both to the preset's."""
    scenarios = cases()
    walls: dict[str, list[float]] = {name: [] for name in scenarios}
    events: dict[str, float] = {}
    for _ in range(runs):
        for name, s in scenarios.items():
            r = qc.run(s)
            walls[name].append(r.stats["wall_time_s"])
            events[name] = r.stats["events"] / s.t_end
    ref_wall = statistics.median(walls[PRESET])
    rows = []
    for name, s in scenarios.items():
        wall = statistics.median(walls[name])
        rows.append({"case": name, "wall_s": wall, "real_time_factor": s.t_end / wall, "events_per_s": events[name],
                     "wall_ratio": wall / ref_wall, "events_ratio": events[name] / events[PRESET]})
    return rows


def main(runs: int = 5) -> None:
    print(f"{'case':28s} {'wall [ms]':>10s} {'RTF':>9s} {'events/s':>9s} {'wall ratio':>10s} {'events ratio':>12s}")
    for row in measure(runs):
        print(f"{row['case']:28s} {1e3 * row['wall_s']:10.1f} {row['real_time_factor']:9.0f} "
              f"{row['events_per_s']:9.1f} {row['wall_ratio']:10.2f} {row['events_ratio']:12.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
