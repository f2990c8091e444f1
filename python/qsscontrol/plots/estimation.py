"""Figures of a run with a separate truth: truth, the estimate the controller's model
runs on with its 3-sigma band, and the measurements; tracking against the perfect-state run.
Units on every axis (the plant's descriptor's), angles in degrees (the data stays in radians)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..results.run_result import RunResult
from .common import angle_states, descriptor, save

DPI = 110


def _panels(count: int, height: float) -> tuple[Any, Any]:
    """A figure of `count` panels one above the other on a shared time axis, and the panels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(count, 1, figsize=(8, height * count), sharex=True, squeeze=False)
    return fig, axes[:, 0]


def _shown(result: RunResult, state: str) -> tuple[float, str]:
    """The factor and unit a state is drawn in: an angle in degrees, any other in its own unit."""
    if state in angle_states(result):
        return 180.0 / np.pi, "deg"
    return 1.0, result.state_unit(state) or "-"


def _finish(fig: Any, axes: Any, path: str | Path | None) -> Any:
    """The panels' common frame (the legend in the top one, the time axis under the lowest),
    written to `path` if given; the figure stays open for the caller."""
    axes[0].legend(loc="best", fontsize=7)
    axes[-1].set_xlabel("t [s]")
    if path is None:
        fig.tight_layout()
    else:
        save(fig, path, DPI, close=False)
    return fig


def plot_estimate(result: RunResult, states: Sequence[str] | None = None, path: str | Path | None = None,
                  window: tuple[float, float] | None = None) -> Any:
    """One panel per state: the truth, the estimate (the controller's model) with its 3-sigma
    band (EKF runs) and the measurements of that state. `states`: default the plant's depth,
    heading and surge states (its descriptor's roles). Returns the figure; saves it to `path`."""
    e = result.estimation
    if e is None:
        raise ValueError("the run has no separate truth (no estimation tables): nothing to plot")
    if states is None:
        roles = descriptor(result)["roles"]
        states = [str(roles[r]) for r in ("depth", "heading", "surge") if roles.get(r) in result.state_names]
        states = states or list(result.state_names[:4])
    fig, axes = _panels(len(states), 2.2)
    t = result.t
    keep = np.ones_like(t, dtype=bool) if window is None else (t >= window[0]) & (t <= window[1])
    for ax, name in zip(axes, states):
        i = result.state_names.index(name)
        scale, unit = _shown(result, name)
        mt, mv = e.measurements(i)
        if window is not None:
            inside = (mt >= window[0]) & (mt <= window[1])
            mt, mv = mt[inside], mv[inside]
        if len(mt):
            ax.plot(mt, scale * mv, ".", ms=1.5, color="0.6", label="measurements")
        ax.plot(t[keep], scale * result.x[keep, i], color="k", lw=1.0, label="truth")
        estimate = scale * e.x_model[keep, i]
        ax.plot(t[keep], estimate, color="C0", lw=1.0, label="estimate (controller's model)")
        if e.sigma.shape[0] == len(t):
            band = 3 * scale * e.sigma[keep, i]
            ax.fill_between(t[keep], estimate - band, estimate + band, color="C0", alpha=0.25, lw=0, label="3 sigma")
        ax.set_ylabel(f"{name} [{unit}]")
    return _finish(fig, axes, path)


def plot_tracking(runs: dict[str, RunResult], path: str | Path | None = None,
                  labels: Sequence[tuple[str, str]] = (("depth.z", "z"), ("heading.psi", "psi")),
                  t_from: float = 0.0) -> Any:
    """Tracking errors (truth minus reference) of several runs of one scenario, e.g. perfect
    state, EKF and raw measurements, from t_from on."""
    fig, axes = _panels(len(labels), 2.6)
    for ax, (reference, state) in zip(axes, labels):
        unit = "-"
        for name, r in runs.items():
            error = r.state(state) - r.reference(reference)
            if state in angle_states(r):
                error = np.angle(np.exp(1j * error))  # the short way round
            scale, unit = _shown(r, state)
            keep = r.t >= t_from
            ax.plot(r.t[keep], scale * error[keep], lw=1.0, label=name)
        ax.set_ylabel(f"{state} - {state}_r [{unit}]")
        ax.axhline(0.0, color="0.7", lw=0.5)
    return _finish(fig, axes, path)
