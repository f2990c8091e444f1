"""Regenerates docs/estimation_*.png: `.venv/bin/python docs/estimation_figures.py`."""

from __future__ import annotations

from pathlib import Path

import qsscontrol as qc
from qsscontrol.plots.estimation import plot_estimate, plot_tracking

DOCS = Path(__file__).resolve().parent
SCENARIOS = DOCS.parent / "scenarios"


def runs(name: str) -> dict[str, qc.RunResult]:
    base = qc.Scenario.from_toml(SCENARIOS / f"{name}.toml")
    out = {}
    for source, label in (("true", "perfect state"), ("ekf", "EKF"), ("raw", "raw measurements")):
        s = base.copy()
        s.estimation.estimator = {**(s.estimation.estimator or {}), "source": source}
        out[label] = qc.run(s)
    return out


def main() -> None:
    for name, short in (("paper_disturbed", "paper"), ("remus100_current", "remus100")):
        r = runs(name)
        plot_estimate(r["EKF"], ("z", "psi", "u", "v"), DOCS / f"estimation_{short}_estimate.png", window=(130.0, 240.0))
        plot_tracking(r, DOCS / f"estimation_{short}_tracking.png", t_from=100.0)


if __name__ == "__main__":
    main()
