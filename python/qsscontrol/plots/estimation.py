"""Figures of a run with a separate truth: truth, the estimate the controller's model
runs on with its 3-sigma band, and the measurements; tracking against the perfect-state run."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from ..results.run_result import RunResult


def _descriptor(result: RunResult) -> dict[str, Any]:
    p = result.scenario.plant
    return dict(_core.plant_descriptor(p.model, p.variant, dict(p.parameters)))


def _angles(result: RunResult) -> set[str]:
    """The run's plant's angle states (their errors wrap), from its descriptor."""
    return {str(x["name"]) for x in _descriptor(result)["states"] if x["angle"]}


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_estimate(result: RunResult, states: Sequence[str] | None = None, path: str | Path | None = None,
                  window: tuple[float, float] | None = None) -> Any:
    """One panel per state: the truth, the estimate (the controller's model) with its 3-sigma
    band (EKF runs) and the measurements of that state. `states`: default the plant's depth,
    heading and surge states (its descriptor's roles). Returns the figure; saves it to `path`."""
    e = result.estimation
    if e is None:
        raise ValueError("the run has no separate truth (no estimation tables): nothing to plot")
    if states is None:
        roles = _descriptor(result)["roles"]
        states = [str(roles[r]) for r in ("depth", "heading", "surge") if roles.get(r) in result.state_names]
        states = states or list(result.state_names[:4])
    plt = _pyplot()
    fig, axes = plt.subplots(len(states), 1, figsize=(8, 2.2 * len(states)), sharex=True)
    axes = np.atleast_1d(axes)
    t = result.t
    keep = np.ones_like(t, dtype=bool) if window is None else (t >= window[0]) & (t <= window[1])
    for ax, name in zip(axes, states):
        i = result.state_names.index(name)
        mt, mv = e.measurements(i)
        if window is not None:
            inside = (mt >= window[0]) & (mt <= window[1])
            mt, mv = mt[inside], mv[inside]
        if len(mt):
            ax.plot(mt, mv, ".", ms=1.5, color="0.6", label="measurements")
        ax.plot(t[keep], result.x[keep, i], color="k", lw=1.0, label="truth")
        ax.plot(t[keep], e.x_model[keep, i], color="C0", lw=1.0, label="estimate (controller's model)")
        if e.sigma.shape[0] == len(t):
            lo = e.x_model[keep, i] - 3 * e.sigma[keep, i]
            hi = e.x_model[keep, i] + 3 * e.sigma[keep, i]
            ax.fill_between(t[keep], lo, hi, color="C0", alpha=0.25, lw=0, label="3 sigma")
        ax.set_ylabel(name)
    axes[0].legend(loc="best", fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def plot_tracking(runs: dict[str, RunResult], path: str | Path | None = None,
                  labels: Sequence[tuple[str, str]] = (("depth.z", "z"), ("heading.psi", "psi")),
                  t_from: float = 0.0) -> Any:
    """Tracking errors (truth minus reference) of several runs of one scenario, e.g. perfect
    state, EKF and raw measurements, from t_from on."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(labels), 1, figsize=(8, 2.6 * len(labels)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (reference, state) in zip(axes, labels):
        for name, r in runs.items():
            error = r.state(state) - r.reference(reference)
            if state in _angles(r):
                error = np.angle(np.exp(1j * error))
            keep = r.t >= t_from
            ax.plot(r.t[keep], error[keep], lw=1.0, label=name)
        ax.set_ylabel(f"{state} - {state}_r")
        ax.axhline(0.0, color="0.7", lw=0.5)
    axes[0].legend(loc="best", fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
