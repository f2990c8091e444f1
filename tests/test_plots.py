"""Figures are drawn without a display (Agg), one per file, each with something on it."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure

import qsscontrol as qc
from qsscontrol.analysis import gamma_z_stern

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


UNIT = re.compile(r"\[[^\[\]]+\]\s*$")  # a label ending in its unit, "depth z [m]", "[-]" for none
# The figures with a reference in them (the box run has speed, heading and depth terms).
WITH_REFERENCES = ["fig5_speed_depth.png", "fig6_attitude.png", "propeller.png", "path.png", "horizon.png"]
# "z_r" (a state's reference, not the rudder delta_r), the normalised depth's "reference",
# the propeller's preset "u_f ..." and the horizon floor "T = ...".
REFERENCE_LABEL = re.compile(rf"^({'|'.join(qc.NpsAuv().state_names)})_r$|^reference$|^u_f|^T = ")


def _check_units_and_references(name: str, fig: Figure) -> None:
    for ax in fig.axes:
        # A shared time axis is labelled once, under the lowest plot: any label of the group counts.
        xlabels = [other.get_xlabel() for other in ax.get_shared_x_axes().get_siblings(ax)]
        assert any(UNIT.search(label) for label in xlabels), (name, xlabels)
        assert UNIT.search(ax.get_ylabel()), (name, ax.get_ylabel())
        for line in ax.get_lines():
            if REFERENCE_LABEL.search(str(line.get_label())):
                assert line.get_linestyle() == "--", (name, line.get_label(), line.get_linestyle())


def test_every_axis_has_units_and_references_are_dashed(box_short: qc.RunResult) -> None:
    from qsscontrol.plots import build_figures, gamma_figure

    figures = build_figures(box_short)
    taus = np.logspace(-2, 1.5, 50)
    values, crossing = gamma_z_stern(taus)
    figures["gamma_z_stern.png"] = gamma_figure(taus, values, crossing)
    try:
        assert sorted(figures) == sorted(FIGURES + ["gamma_z_stern.png"])
        for name, fig in figures.items():
            _check_units_and_references(name, fig)
        for name in WITH_REFERENCES:
            styles = [line.get_linestyle() for ax in figures[name].axes for line in ax.get_lines()]
            assert "--" in styles, (name, styles)
    finally:
        for fig in figures.values():
            plt.close(fig)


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
