"""Figures of a run: the paper's figs 5-7 and the propeller, the path, the horizon and the
objectives; and Gamma[z, delta_s](tau) at trim. One figure per file, units on every axis,
references dashed, angles in degrees (the data stays in radians). Uses the Agg backend, so no
display is needed.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from .. import _core  # noqa: E402
from ..results.analysis import local_update_rate  # noqa: E402
from ..plant_models import STATE_MEANINGS  # noqa: E402
from ..results.run_result import RunResult  # noqa: E402
from .common import angle_states, descriptor, save  # noqa: E402

REFERENCE: dict[str, Any] = {"ls": "--", "color": "k", "lw": 0.9}
LIMIT: dict[str, Any] = {"ls": ":", "color": "0.5", "lw": 0.8}
DPI = 120


def _reference_of(result: RunResult, state: str) -> NDArray[np.float64] | None:
    """The reference series of the first objective term in `state`, if any."""
    for label in result.reference_labels:
        if label.rsplit(".", 1)[1] == state:
            return result.reference(label)
    return None


def _with_reference(ax: Any, result: RunResult, state: str) -> None:
    """The state's samples, and its reference dashed where an objective term has one."""
    ax.plot(result.t, result.state(state), label=state)
    reference = _reference_of(result, state)
    if reference is not None:
        ax.plot(result.t, reference, **REFERENCE, label=f"{state}_r")


def _role(result: RunResult, role: str) -> str | None:
    """The state (or, for "thrust", the input) that plays `role` in the run's plant, or None."""
    name = descriptor(result)["roles"].get(role)
    names = result.input_names if role == "thrust" else result.state_names
    return str(name) if name in names else None


def _none(ax: Any, what: str) -> None:
    """An empty panel that says what the plant does not have."""
    ax.text(0.5, 0.5, what, ha="center", va="center", transform=ax.transAxes)
    ax.set_xticks([])
    ax.set_yticks([])


def speed_depth_figure(result: RunResult) -> Figure:
    """Fig. 5: surge speed, and depth (normalised for a single depth step): the plant's surge and
    depth states (its roles)."""
    t = result.t
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    surge, depth = _role(result, "surge"), _role(result, "depth")
    if surge is None:
        _none(ax1, "the plant has no surge state")
    else:
        _with_reference(ax1, result, surge)
        ax1.set_ylabel(f"surge speed {surge} [{result.state_unit(surge)}]")
        ax1.legend()
    if depth is None:
        _none(ax2, "the plant has no depth state")
        fig.suptitle("Fig. 5: surge speed and depth")
        return fig
    unit = result.state_unit(depth)
    z, z_ref = result.state(depth), _reference_of(result, depth)
    z0 = float(result.scenario.x0[result.state_names.index(depth)])
    # The paper normalises a single depth step; a moving reference is shown as it is.
    if z_ref is not None and np.all(z_ref == z_ref[0]) and z_ref[0] != z0:
        ax2.plot(t, (z - z0) / (z_ref[0] - z0), label=f"({depth} - {depth}0)/({depth}_r - {depth}0)")
        ax2.axhline(1.0, **REFERENCE, label="reference")
        ax2.set_ylabel("normalised depth [-]")
        title = "Fig. 5: surge speed and normalised depth"
    else:
        _with_reference(ax2, result, depth)
        ax2.invert_yaxis()
        ax2.set_ylabel(f"depth {depth} [{unit}]")
        title = "Fig. 5: surge speed and depth"
    ax2.set_xlabel("time [s]")
    ax2.legend()
    fig.suptitle(title)
    return fig


def attitude_figure(result: RunResult) -> Figure:
    """Fig. 6: the plant's angles (roll, pitch and yaw on a 6-DOF vehicle: the states its
    descriptor marks as angles), each reference dashed in its colour."""
    t = result.t
    fig, ax = plt.subplots(figsize=(7, 4))
    angles = angle_states(result)
    if not angles:
        _none(ax, "the plant has no angle states")
    for name in angles:
        label = f"{STATE_MEANINGS[name]} {name}" if name in STATE_MEANINGS else name
        line = ax.plot(t, np.degrees(result.state(name)), label=label)[0]
        reference = _reference_of(result, name)
        if reference is not None:
            ax.plot(t, np.degrees(reference), ls="--", lw=0.9, color=line.get_color(), label=f"{name}_r")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle [deg]")
    if angles:
        ax.legend()
    ax.set_title("Fig. 6: angular position")
    return fig


# Fig. 7's planes, each in its own style: the bow planes often move together (or not at all),
# so a wide line under a dashed one keeps both visible where they coincide.
PLANE_STYLES: dict[str, dict[str, Any]] = {
    "delta_r": {"color": "C0", "ls": "-", "lw": 1.0},
    "delta_s": {"color": "C1", "ls": "-", "lw": 1.0},
    "delta_b": {"color": "C2", "ls": "-.", "lw": 1.4},
    "delta_bs": {"color": "C3", "ls": "-", "lw": 3.0, "alpha": 0.55},
    "delta_bp": {"color": "C4", "ls": "--", "lw": 1.1},
}


def _planes(result: RunResult) -> list[str]:
    """The plant's control surfaces: its inputs in rad (all but the propeller on both AUVs)."""
    return [name for name in result.input_names if result.input_unit(name) == "rad"]


def _plane_style(k: int, name: str) -> dict[str, Any]:
    return PLANE_STYLES.get(name, {"color": f"C{k}", "ls": "-", "lw": 1.0})


def _plane_labels(result: RunResult) -> dict[str, str]:
    """Each plane's legend entry, noting a series that is constant or equal to an earlier one."""
    labels = {}
    names = _planes(result)
    for k, name in enumerate(names):
        values = result.input(name)
        same = [other for other in names[:k] if np.array_equal(result.input(other), values)]
        if same:
            labels[name] = f"{name} (= {same[0]} throughout)"
        elif len(values) and np.all(values == values[0]):
            labels[name] = f"{name} (constant {np.degrees(values[0]):g} deg)"
        else:
            labels[name] = name
    return labels


def planes_figure(result: RunResult) -> Figure:
    """Fig. 7: the plane deflections (the inputs in rad) in degrees, with one plane's limits
    dotted (the stern plane's where the plant has one).

    Every plane has its own line style, and the legend (outside the axes, on the right) says
    when one series equals another or stays constant, so none is hidden under another.
    """
    s = result.scenario
    t = result.t
    fig, ax = plt.subplots(figsize=(8.5, 4))
    labels = _plane_labels(result)
    planes = _planes(result)
    if not planes:
        _none(ax, "the plant has no inputs in rad")
        return fig
    for k, name in enumerate(planes):
        ax.plot(t, np.degrees(result.input(name)), label=labels[name], **_plane_style(k, name))
    limited = "delta_s" if "delta_s" in planes else planes[0]
    i = result.input_names.index(limited)
    for k, limit in enumerate((s.lower[i], s.upper[i])):
        ax.axhline(np.degrees(limit), **LIMIT, label=f"{limited} limits" if k == 0 else None)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("deflection [deg]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0.0)
    ax.set_title("Fig. 7: control surface deflections")
    return fig


def propeller_figure(result: RunResult) -> Figure:
    """The thrust input (the propeller's shaft speed) and the level the penalty pulls it towards."""
    s = result.scenario
    t = result.t
    fig, ax = plt.subplots(figsize=(7, 3.5))
    thrust, surge = _role(result, "thrust"), _role(result, "surge")
    if thrust is None:
        _none(ax, "the plant has no thrust input")
        return fig
    u_ref = _reference_of(result, surge) if surge is not None else None
    ax.plot(t, result.input(thrust), label=thrust)
    i = result.input_names.index(thrust)
    if s.guidance.waypoints and u_ref is not None and surge is not None:
        # The guidance presets the thrust to its trim for each leg's speed: the plant's trim at
        # the start state with that surge speed, once per distinct speed.
        p, x = s.plant, np.array(result.x[0], dtype=float)
        trims = {}
        for speed in np.unique(u_ref):
            x[result.state_names.index(surge)] = speed
            trims[float(speed)] = _core.plant_trim(p.model, x.tolist(), p.variant, dict(p.parameters))[i]
        ax.plot(t, [trims[float(v)] for v in u_ref], **REFERENCE, label=f"u_f (trim {thrust} for {surge}_r)")
    else:
        ax.axhline(s.u_f[i], **REFERENCE, label="u_f (preset level)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{thrust} [{result.input_unit(thrust)}]")
    ax.legend()
    ax.set_title("Propeller speed")
    return fig


def _writer(build: Callable[[RunResult], Figure]) -> Callable[..., Path]:
    """The function `NAME_plot(result, path, dpi=DPI)` of a builder `NAME_figure(result)`: it
    writes the figure to `path` (PNG) and returns the path."""
    def write(result: RunResult, path: Path, dpi: int = DPI) -> Path:
        return save(build(result), path, dpi)

    write.__name__ = write.__qualname__ = build.__name__.removesuffix("_figure") + "_plot"
    write.__doc__ = f"Writes {build.__name__}(result) to `path` (PNG); returns the path."
    return write


def _write_figures(result: RunResult, out: Path, builders: dict[str, Callable[[RunResult], Figure]]) -> list[Path]:
    return [save(build(result), Path(out) / name, DPI) for name, build in builders.items()]


def paper_figures(result: RunResult, out: Path) -> list[Path]:
    """Writes fig5_speed_depth.png, fig6_attitude.png, fig7_planes.png, propeller.png."""
    return _write_figures(result, out, PAPER_FIGURES)


def path_figure(result: RunResult) -> Figure:
    """North-east plan view with waypoints and acceptance circles, and depth over time (the
    plant's north, east and depth states, its roles)."""
    s = result.scenario
    fig, (plan, side) = plt.subplots(1, 2, figsize=(10, 4.5), gridspec_kw={"width_ratios": [1, 1.2]})
    roles = {role: _role(result, role) for role in ("north", "east", "depth")}
    if None in roles.values():
        missing = ", ".join(role for role, name in roles.items() if name is None)
        _none(plan, f"the plant has no {missing} state")
        _none(side, "no path")
        return fig
    z_name = str(roles["depth"])
    north, east = (result.state(str(roles[r])) for r in ("north", "east"))
    plan.plot(east, north, label="path")
    if s.guidance.waypoints:  # the legs the guidance follows, from the start position
        plan.plot([east[0]] + [w.y for w in s.guidance.waypoints], [north[0]] + [w.x for w in s.guidance.waypoints],
                  ":", color="0.4", lw=1, label="legs")
    for k, w in enumerate(s.guidance.waypoints):
        plan.add_patch(Circle((w.y, w.x), s.guidance.acceptance_radius, fill=False, **REFERENCE))
        plan.plot(w.y, w.x, "s", color="C3", ms=5, label="waypoint" if k == 0 else None)
        plan.annotate(f"{k + 1}", (w.y, w.x), textcoords="offset points", xytext=(6, 6))
    reached = np.searchsorted(result.t, result.waypoint_reached_times)
    if len(reached):
        reached = np.minimum(reached, len(result.t) - 1)
        plan.plot(east[reached], north[reached], "x", color="k", label="reached")
    plan.plot(east[0], north[0], "^", color="C2", zorder=3, label="start")
    plan.set_aspect("equal", adjustable="datalim")
    plan.set_xlabel("east y [m]")
    plan.set_ylabel("north x [m]")
    title = f"switching circles {s.guidance.acceptance_radius:g} m (dashed)" if s.guidance.waypoints else "no waypoints"
    plan.set_title(f"Plan view, {title}")
    plan.legend(fontsize="small")

    _with_reference(side, result, z_name)
    for k, time in enumerate(result.waypoint_reached_times):
        side.axvline(time, **LIMIT, label="waypoint reached" if k == 0 else None)
    side.invert_yaxis()
    side.set_xlabel("time [s]")
    side.set_ylabel(f"depth {z_name} [{result.state_unit(z_name)}]")
    side.set_title("Depth")
    side.legend(fontsize="small")
    return fig


path_plot = _writer(path_figure)


def horizon_figure(result: RunResult) -> Figure:
    """The horizon tau of each sample, and the control-update rate over the last 2 s.

    The rate at each sample is the number of control calculations in the 2 s before it (the
    core counts them per sample, `control_counts`) divided by that window: one sample interval
    holds too few calculations to read. The mean over the run is drawn as a horizontal line.
    1/tau is not the update rate (tau is a look-ahead, and with "at_least" it is mostly the
    floor T).
    """
    s = result.scenario
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    top.step(result.t, result.horizon, where="post", label="tau")
    if s.horizon.policy in ("fixed", "at_least", "adaptive"):
        top.axhline(s.horizon.length, **REFERENCE, label=f"T = {s.horizon.length:g} s ({s.horizon.policy})")
    tau = result.horizon[result.horizon > 0]
    if len(tau) and tau.max() > 20 * tau.min():  # literal horizons span decades
        top.set_yscale("log")
    else:
        top.set_ylim(0, 1.25 * (tau.max() if len(tau) else 1.0))
    top.set_ylabel("horizon tau [s]")
    top.legend()
    top.set_title(f"Horizon ({s.horizon.policy}) and control updates")
    bottom.plot(result.t[1:], local_update_rate(result, window_s=2.0), lw=0.8, label="over the last 2 s")
    mean = result.stats["mean_update_rate_hz"]
    bottom.axhline(mean, color="C1", label=f"mean {mean:.1f} Hz ({result.stats['control_calculations']} calculations)")
    bottom.set_xlabel("time [s]")
    bottom.set_ylabel("control-update rate [Hz]")
    bottom.legend()
    return fig


horizon_plot = _writer(horizon_figure)


def objectives_figure(result: RunResult) -> Figure:
    """Every objective's value v(x(t)) on a log scale (they fall by decades)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, name in enumerate(result.objective_names):
        values = result.objective_values[:, k]
        ax.plot(result.t, np.where(values > 0, values, np.nan), label=name)
    ax.set_yscale("log")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("objective value v [-]")
    ax.set_title("Objectives v = sum w (x - r)^2")
    ax.legend()
    return fig


objectives_plot = _writer(objectives_figure)


def gamma_figure(taus: np.ndarray, gamma_z_ds: np.ndarray, crossing: float | None,
                 series_limit: float | None = None, exact: np.ndarray | None = None) -> Figure:
    """Gamma[z, delta_s](tau) at trim, in m/deg: its sign decides whether the stern plane dives.

    `gamma_z_ds` is the paper's 12-term series (in m/rad, as computed), `exact` the untruncated
    Gamma (dashed), which the default law uses (`controller.series_terms = 0`), `series_limit` the longest tau for which the series holds
    (analysis.gamma_series_limit: the valid range is shaded). The y axis is symmetric-log, so
    the values of about 1e-4 m/deg around the sign change show beside the large ones.
    """
    per_degree = np.pi / 180.0  # m/rad -> m/deg
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if series_limit is not None:
        ax.axvspan(float(taus[0]), min(series_limit, float(taus[-1])), color="C2", alpha=0.12, lw=0,
                   label=f"valid tau: the 12-term series within 1 % of exact (tau <= {series_limit:.1f} s)")
    ax.plot(taus, np.asarray(gamma_z_ds) * per_degree, color="C0", label="the paper's 12-term series")
    if exact is not None:
        ax.plot(taus, np.asarray(exact) * per_degree, color="k", ls="--", lw=0.9, label="exact (what the default law uses)")
    ax.axhline(0.0, color="k", lw=0.6)
    if crossing is not None:
        ax.axvline(crossing, ls=":", color="r", lw=1.2,
                   label=f"sign change at {crossing:.2f} s: the stern plane dives only for longer tau")
    ax.set_xscale("log")
    # Linear within +-1e-5 m/deg (the values near the sign change), logarithmic beyond.
    ax.set_yscale("symlog", linthresh=1e-5, linscale=1.0)
    shown = np.concatenate([np.asarray(gamma_z_ds), [] if exact is None else np.asarray(exact)]) * per_degree
    ax.set_ylim(3.0 * min(float(shown.min()), -1e-5), 3.0 * max(float(shown.max()), 1e-5))  # no empty decades
    ax.set_xlabel("horizon tau [s]")
    ax.set_ylabel("Gamma[z, delta_s] [m/deg]")
    ax.set_title("Gamma[z, delta_s](tau) at trim, u = 1.1 m/s")
    ax.legend(loc="upper left", fontsize="small")
    return fig


def gamma_plot(taus: np.ndarray, gamma_z_ds: np.ndarray, crossing: float | None, out: Path,
               series_limit: float | None = None, exact: np.ndarray | None = None) -> Path:
    """Writes gamma_figure(...) to `out` (PNG); returns the path."""
    return save(gamma_figure(taus, gamma_z_ds, crossing, series_limit, exact), out, DPI)


# File name -> builder, in the order the files are written.
PAPER_FIGURES: dict[str, Callable[[RunResult], Figure]] = {
    "fig5_speed_depth.png": speed_depth_figure,
    "fig6_attitude.png": attitude_figure,
    "fig7_planes.png": planes_figure,
    "propeller.png": propeller_figure,
}
FIGURES: dict[str, Callable[[RunResult], Figure]] = {
    **PAPER_FIGURES,
    "path.png": path_figure,
    "horizon.png": horizon_figure,
    "objectives.png": objectives_figure,
}


def build_figures(result: RunResult) -> dict[str, Figure]:
    """Every figure of a run, by file name, not saved (close them with plt.close)."""
    return {name: build(result) for name, build in FIGURES.items()}


def all_figures(result: RunResult, out: Path) -> list[Path]:
    """Every figure of a run into `out`: figs 5-7, propeller, path, horizon, objectives."""
    return _write_figures(result, out, FIGURES)
