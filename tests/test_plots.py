"""Figures are drawn without a display (Agg), one per file, each with something on it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import qsscontrol as qc

BOX = Path(__file__).resolve().parent.parent / "scenarios" / "box.toml"
FIGURES = ["fig5_speed_depth.png", "fig6_attitude.png", "fig7_planes.png", "propeller.png",
           "path.png", "horizon.png", "objectives.png"]


@pytest.fixture(scope="module")
def box_short() -> qc.RunResult:
    s = qc.Scenario.from_toml(BOX)
    s.t_end = 300.0  # two waypoints reached: enough for every element of the path plot
    return qc.run(s)


def test_all_figures_are_written(box_short: qc.RunResult, tmp_path: Path) -> None:
    from qsscontrol.plots import all_figures

    paths = all_figures(box_short, tmp_path)
    assert sorted(p.name for p in paths) == sorted(FIGURES)
    for path in paths:
        assert path.stat().st_size > 10_000, path.name


def test_figures_of_the_literal_horizon(tmp_path: Path) -> None:
    from qsscontrol.plots import horizon_plot

    s = qc.paper_scenario()
    s.horizon_policy, s.t_end = "literal", 30.0
    path = horizon_plot(qc.run(s), tmp_path / "horizon.png")
    assert path.stat().st_size > 10_000


def test_plots_need_no_display(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MPLBACKEND")}
    code = (
        "import sys, qsscontrol as qc, matplotlib\n"
        "from qsscontrol.plots import path_plot\n"
        "s = qc.paper_scenario(); s.t_end = 20.0\n"
        "path_plot(qc.run(s), __import__('pathlib').Path(sys.argv[1]))\n"
        "print(matplotlib.get_backend())\n"
    )
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path / "p.png")], env=env,
                          capture_output=True, text=True, check=True)
    assert done.stdout.strip().lower() == "agg"
    assert (tmp_path / "p.png").stat().st_size > 10_000
