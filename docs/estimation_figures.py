"""The estimation figures of docs/estimation.md: truth, estimate and measurements of the EKF run,
and the tracking errors with perfect state, the EKF and raw measurements, for the disturbed
paper manoeuvre and REMUS 100 in a current. The docs build runs it (docs/hooks/generated.py):

    .venv/bin/python docs/estimation_figures.py --out DIR
"""

from __future__ import annotations

import argparse
from pathlib import Path

import qsscontrol as qc
from qsscontrol.plots.estimation import plot_estimate, plot_tracking

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
# Scenario file -> the figures' name ("estimation_<name>_estimate.png", "..._tracking.png").
CASES = {"paper_disturbed": "paper", "remus100_current": "remus100"}


def runs(name: str) -> dict[str, qc.RunResult]:
    base = qc.Scenario.from_toml(SCENARIOS / f"{name}.toml")
    out = {}
    for source, label in (("true", "perfect state"), ("ekf", "EKF"), ("raw", "raw measurements")):
        s = base.copy()
        s.estimation.estimator = {**(s.estimation.estimator or {}), "source": source}
        out[label] = qc.run(s)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "estimation_figures")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name, short in CASES.items():
        r = runs(name)
        plot_estimate(r["EKF"], ("z", "psi", "u", "v"), args.out / f"estimation_{short}_estimate.png",
                      window=(130.0, 240.0))
        plot_tracking(r, args.out / f"estimation_{short}_tracking.png", t_from=100.0)


if __name__ == "__main__":
    main()
