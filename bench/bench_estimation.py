"""Benchmark (not a test): the cost of truth and model apart, in one run of this script.

The paper's manoeuvre as the preset runs it (one QSS2 simulation, no estimator) and as
scenarios/paper_disturbed.toml runs it with each state source ("true": the truth injected every
0.05 s, "ekf", "raw"), alternated `runs` times; prints the median wall time, the real-time
factor, the integrator and input events per simulated second and the ratios to the preset run.
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

import qsscontrol as qc

REPO = Path(__file__).resolve().parent.parent


def main(runs: int = 5) -> None:
    base = qc.paper_scenario()
    disturbed = qc.Scenario.from_toml(REPO / "scenarios" / "paper_disturbed.toml")
    cases: dict[str, qc.Scenario] = {"preset (no estimator)": base}
    for source in ("true", "ekf", "raw"):
        s = disturbed.copy()
        s.profile = False
        s.estimation.estimator = {**(s.estimation.estimator or {}), "source": source}
        cases[f"disturbed, {source}"] = s
    base.profile = False
    walls: dict[str, list[float]] = {name: [] for name in cases}
    events: dict[str, float] = {}
    for _ in range(runs):
        for name, s in cases.items():
            r = qc.run(s)
            walls[name].append(r.stats["wall_time_s"])
            events[name] = r.stats["events"] / s.t_end
    ref_wall = statistics.median(walls["preset (no estimator)"])
    ref_events = events["preset (no estimator)"]
    print(f"{'case':28s} {'wall [ms]':>10s} {'RTF':>9s} {'events/s':>9s} {'wall ratio':>10s} {'events ratio':>12s}")
    for name, s in cases.items():
        wall = statistics.median(walls[name])
        print(f"{name:28s} {1e3 * wall:10.1f} {s.t_end / wall:9.0f} {events[name]:9.1f} {wall / ref_wall:10.2f} "
              f"{events[name] / ref_events:12.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
