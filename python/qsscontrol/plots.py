"""Figures like the paper's figs 5-7, the propeller speed and Gamma[z, delta_s](tau) at trim."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .scenario import RunResult  # noqa: E402


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def paper_figures(result: RunResult, out: Path) -> list[Path]:
    """Writes fig5_speed_depth.png, fig6_attitude.png, fig7_planes.png, propeller.png."""
    out.mkdir(parents=True, exist_ok=True)
    s = result.scenario
    t = result.t
    paths = []

    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    ax1.plot(t, result.state("u"), label="u")
    ax1.axhline(s.objective("speed").reference("u"), ls="--", color="k", lw=0.8, label="u_r")
    ax1.set_ylabel("surge speed u [m/s]")
    ax1.legend()
    z0, zr = s.x0[STATE_INDEX["z"]], s.objective("depth").reference("z")
    ax2.plot(t, (result.state("z") - z0) / (zr - z0), label="(z - z0)/(z_r - z0)")
    ax2.axhline(1.0, ls="--", color="k", lw=0.8, label="reference")
    ax2.set_ylabel("normalised depth [-]")
    ax2.set_xlabel("time [s]")
    ax2.legend()
    fig.suptitle("Fig. 5: surge speed and normalised depth")
    paths.append(_save(fig, out / "fig5_speed_depth.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, label in [("phi", "roll phi"), ("theta", "pitch theta"), ("psi", "yaw psi")]:
        ax.plot(t, result.state(name), label=label)
    ax.axhline(s.objective("heading").reference("psi"), ls="--", color="k", lw=0.8, label="psi_r")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle [rad]")
    ax.legend()
    ax.set_title("Fig. 6: angular position")
    paths.append(_save(fig, out / "fig6_attitude.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    for name in ["delta_r", "delta_s", "delta_b", "delta_bs", "delta_bp"]:
        ax.plot(t, np.degrees(result.input(name)), label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("deflection [deg]")
    ax.legend(ncol=3)
    ax.set_title("Fig. 7: control surface deflections")
    paths.append(_save(fig, out / "fig7_planes.png"))

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, result.input("n"), label="n")
    ax.axhline(s.u_f[INPUT_INDEX["n"]], ls="--", color="k", lw=0.8, label="u_f (trim rpm for u_r)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("propeller speed n [rpm]")
    ax.legend()
    ax.set_title("Propeller speed")
    paths.append(_save(fig, out / "propeller.png"))
    return paths


def gamma_plot(taus: np.ndarray, gamma_z_ds: np.ndarray, crossing: float | None, out: Path) -> Path:
    """Gamma[z, delta_s](tau) at trim: its sign decides whether the stern plane dives."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(taus, gamma_z_ds)
    ax.axhline(0.0, color="k", lw=0.8)
    if crossing is not None:
        ax.axvline(crossing, ls="--", color="r", lw=0.8, label=f"sign change at {crossing:.2f} s")
        ax.legend()
    ax.set_xscale("log")
    ax.set_xlabel("horizon tau [s]")
    ax.set_ylabel("Gamma[z, delta_s] [m s / rad]")
    ax.set_title("Depth response to a stern-plane ramp at trim (u = 1.1 m/s)")
    return _save(fig, out)


STATE_INDEX = {name: i for i, name in enumerate(["u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"])}
INPUT_INDEX = {name: i for i, name in enumerate(["delta_r", "delta_s", "delta_b", "delta_bs", "delta_bp", "n"])}
