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
from qsscontrol.results.analysis import gamma_z_stern

BOX = Path(__file__).resolve().parent.parent / "scenarios" / "box.toml"
FIGURES = ["fig5_speed_depth.png", "fig6_attitude.png", "fig7_planes.png", "propeller.png",
           "path.png", "horizon.png", "objectives.png"]


@pytest.fixture(scope="module")
def box_short() -> qc.RunResult:
    s = qc.Scenario.from_toml(BOX)
    s.t_end = 300.0  # two waypoints reached: enough for every element of the path plot
    return qc.run(s)


def test_all_figures_are_written(box_short: qc.RunResult, tmp_path: Path) -> None:
    from qsscontrol.plots.figures import all_figures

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
    from qsscontrol.plots.figures import build_figures, gamma_figure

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
    from qsscontrol.plots.figures import horizon_plot

    s = qc.paper_scenario()
    s.horizon.policy, s.t_end = "literal", 30.0
    path = horizon_plot(qc.run(s), tmp_path / "horizon.png")
    assert path.stat().st_size > 10_000


def test_plots_need_no_display(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MPLBACKEND")}
    code = (
        "import sys, qsscontrol as qc, matplotlib\n"
        "from qsscontrol.plots.figures import path_plot\n"
        "s = qc.paper_scenario(); s.t_end = 20.0\n"
        "path_plot(qc.run(s), __import__('pathlib').Path(sys.argv[1]))\n"
        "print(matplotlib.get_backend())\n"
    )
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path / "p.png")], env=env,
                          capture_output=True, text=True, check=True)
    assert done.stdout.strip().lower() == "agg"
    assert (tmp_path / "p.png").stat().st_size > 10_000


@pytest.fixture(scope="module")
def paper_run() -> qc.RunResult:
    return qc.run(qc.paper_scenario())


def test_fig7_shows_every_plane_and_says_which_coincide(paper_run: qc.RunResult) -> None:
    """Fig. 7 shows every plane, though delta_bs runs exactly under delta_bp. In the paper's
    run the two side bow planes move together and the top-bottom plane never moves: the legend
    says so, and every plane has its own style."""
    from qsscontrol.plots.figures import planes_figure

    assert np.array_equal(paper_run.input("delta_bs"), paper_run.input("delta_bp"))  # the case in point
    fig = planes_figure(paper_run)
    try:
        ax = fig.axes[0]
        planes = [line for line in ax.get_lines() if str(line.get_label()).startswith("delta_") and
                  "limits" not in str(line.get_label())]
        assert [str(line.get_label()) for line in planes] == [
            "delta_r", "delta_s", "delta_b (constant 0 deg)", "delta_bs", "delta_bp (= delta_bs throughout)"]
        styles = {(line.get_linestyle(), line.get_linewidth()) for line in planes[2:]}
        assert len(styles) == 3  # the three bow planes cannot hide one another
        assert not any(line.get_linestyle() in ("--", ":") for line in planes[:2])  # not like references or limits
    finally:
        plt.close(fig)


def test_fig7_legend_is_off_the_data(paper_run: qc.RunResult) -> None:
    """Fig. 7's legend covers no data (it is outside the axes, off the lines)."""
    from qsscontrol.plots.figures import planes_figure

    fig = planes_figure(paper_run)
    try:
        fig.tight_layout()
        fig.canvas.draw()
        ax = fig.axes[0]
        legend = ax.get_legend().get_window_extent()
        axes = ax.get_window_extent()
        assert legend.x0 >= axes.x1  # entirely to the right of the axes
        assert legend.x1 <= fig.bbox.x1  # and still on the figure
    finally:
        plt.close(fig)


def test_every_angle_in_the_figures_is_in_degrees(box_short: qc.RunResult) -> None:
    """Figs. 6 and 7 both show degrees. No axis or legend of any figure
    says rad; fig. 6 draws the states converted (the result keeps radians)."""
    from qsscontrol.plots.figures import build_figures, gamma_figure

    figures = build_figures(box_short)
    taus = np.logspace(-2, 1.5, 50)
    values, crossing = gamma_z_stern(taus)
    figures["gamma_z_stern.png"] = gamma_figure(taus, values, crossing)
    try:
        for name, fig in figures.items():
            for ax in fig.axes:
                texts = [ax.get_xlabel(), ax.get_ylabel(), *(str(line.get_label()) for line in ax.get_lines())]
                assert not any("rad" in text for text in texts), (name, texts)
        attitude = figures["fig6_attitude.png"].axes[0]
        assert attitude.get_ylabel() == "angle [deg]"
        yaw = next(line for line in attitude.get_lines() if line.get_label() == "yaw psi")
        assert np.array_equal(yaw.get_ydata(), box_short.state("psi") * (180.0 / np.pi))
        assert figures["fig7_planes.png"].axes[0].get_ylabel() == "deflection [deg]"
    finally:
        for fig in figures.values():
            plt.close(fig)


def _exact_gamma(A: np.ndarray, B: np.ndarray, tau: float) -> np.ndarray:
    """integral_0^tau exp(A s) ds B from scipy's expm of the block matrix [[A, B], [0, 0]] tau."""
    from scipy.linalg import expm

    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    return expm(block * tau)[:n, n:]


def test_gamma_exact_agrees_with_scipy() -> None:
    from qsscontrol.results.analysis import gamma_exact, trim_point

    A, B = qc.NpsAuv().jacobian(*trim_point())
    for tau in (0.01, 1.597, 7.0, 30.0, 300.0):
        reference = _exact_gamma(A, B, tau)
        assert np.max(np.abs(gamma_exact(A, B, tau) - reference)) <= 1e-12 * np.max(np.abs(reference)), tau


def test_gamma_series_limit_is_where_the_12_term_series_leaves_1_percent() -> None:
    """The valid tau range the Gamma figure marks: the 12-term series' relative error (whole
    matrix, against scipy's expm) is at most 1 % just below the limit and above it just past
    it (0.1 % either side: the bisection finds the crossing of 1 % to rounding)."""
    from qsscontrol.results.analysis import gamma_series_limit, trim_point

    A, B = qc.NpsAuv().jacobian(*trim_point())
    limit = gamma_series_limit()

    def error(tau: float) -> float:
        exact = _exact_gamma(A, B, tau)
        return float(np.linalg.norm(qc.gamma(A, B, tau, terms=12) - exact) / np.linalg.norm(exact))

    assert error(0.999 * limit) <= 0.01 < error(1.001 * limit)
    assert 1.6 < limit  # the sign change lies inside the valid range


def test_gamma_figure_shows_the_sign_change_and_the_valid_range() -> None:
    """gamma_z_stern.png shows the sign change at 1.6 s (values of about 1e-4 m/deg), which a
    linear y axis to 27,000 would flatten to a line: the values at 1 s and 2 s lie far apart on
    the axis, the crossing is drawn, and the valid tau range is shaded."""
    from qsscontrol.results.analysis import gamma_series_limit, gamma_z_stern_exact
    from qsscontrol.plots.figures import gamma_figure

    taus = np.logspace(-2, 1.5, 400)
    values, crossing = gamma_z_stern(taus)
    limit = gamma_series_limit()
    fig = gamma_figure(taus, values, crossing, series_limit=limit, exact=gamma_z_stern_exact(taus))
    try:
        fig.tight_layout()
        fig.canvas.draw()
        ax = fig.axes[0]
        assert ax.get_ylabel() == "Gamma[z, delta_s] [m/deg]"
        one, two = (np.interp(tau, taus, values) * np.pi / 180 for tau in (1.0, 2.0))
        assert one < 0 < two
        low, high = ax.transData.transform([(1.0, one), (2.0, two)])[:, 1]
        assert high - low > 0.25 * ax.get_window_extent().height
        crossing_lines = [line for line in ax.get_lines() if str(line.get_label()).startswith("sign change at 1.60 s")]
        assert len(crossing_lines) == 1 and crossing_lines[0].get_xdata()[0] == crossing
        spans = [patch for patch in ax.patches if str(patch.get_label()).startswith("valid tau")]
        assert len(spans) == 1
        x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
        assert x0 == taus[0] and x1 == pytest.approx(limit, rel=1e-12)
    finally:
        plt.close(fig)


def test_estimation_figures_have_units_and_show_angles_in_degrees(tmp_path: Path) -> None:
    """plot_estimate and plot_tracking label every axis with its unit (the plant's descriptor's)
    and draw the heading in degrees, the truth as it is otherwise."""
    from test_estimation_python import SHORT_EKF  # 8 s of the preset in a current, EKF, a DVL dropout

    from qsscontrol.plots.estimation import plot_estimate, plot_tracking

    ekf = qc.run(qc.Scenario.from_toml_string(SHORT_EKF, "estimated.toml"))
    perfect = ekf.scenario.copy()
    perfect.estimation.estimator = {**(perfect.estimation.estimator or {}), "source": "true"}
    figures = [plot_estimate(ekf, ("z", "psi", "u"), tmp_path / "estimate.png"),
               plot_tracking({"EKF": ekf, "perfect state": qc.run(perfect)}, tmp_path / "tracking.png")]
    try:
        estimate, tracking = figures
        assert [ax.get_ylabel() for ax in estimate.axes] == ["z [m]", "psi [deg]", "u [m/s]"]
        assert [ax.get_ylabel() for ax in tracking.axes] == ["z - z_r [m]", "psi - psi_r [deg]"]
        truth = {ax.get_ylabel(): next(line for line in ax.get_lines() if line.get_label() == "truth")
                 for ax in estimate.axes}
        assert np.array_equal(truth["psi [deg]"].get_ydata(), np.degrees(ekf.state("psi")))
        assert np.array_equal(truth["z [m]"].get_ydata(), ekf.state("z"))
        for fig in figures:
            _check_units_and_references("estimation", fig)
        assert (tmp_path / "estimate.png").stat().st_size > 10_000
        assert (tmp_path / "tracking.png").stat().st_size > 10_000
    finally:
        for fig in figures:
            plt.close(fig)
