"""The figures of the README's "Steady state" section.

docs/limit_cycle_vs_quantum.png: over [600 s, 3600 s] of the paper's run extended, the depth
error's amplitude and the planes' motion against the quantum, for the paper's slope rule
(bang-bang, E at x_bar) and the default one (boundary layer, predicted gradient).
docs/steady_state_3600s.png: the two rules over the whole hour and a 100 s close-up of the planes.
It also prints the least damped eigenvalues of the loop linearised at the run's end point with
the slope rule inside its layer, u_dot = -c / kappa, for the gradient at x_bar and predicted.

    .venv/bin/python scripts/steady_state_figures.py [--out DIR]   (about half a minute)

The docs build runs it (docs/hooks/generated.py).
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import qsscontrol as qc

PLANES = ["delta_r", "delta_s", "delta_bs", "delta_bp"]  # delta_b never moves
RULES = {"paper's rule (bang-bang, E at x_bar)": (0.0, "current"),
         "default (boundary layer 0.5, predicted E)": (0.5, "predicted")}
# Quantum scale k: dq_rel = k 1e-3 and dq_min = k x the preset's (the preset's floor is 0.3 x
# 1e-3 x the state scales, so k = 10/3, 1, 1/3 give floors of 1x, 0.3x, 0.1x). At 30 m depth
# the relative part sets the depth quantum: dQ_z = k 3 cm.
SCALES = [10.0 / 3.0, 1.0, 1.0 / 3.0, 0.1]
T_END, SETTLED = 3600.0, 600.0


def run(boundary_layer: float, gradient: str, scale: float = 1.0) -> qc.RunResult:
    return _run(boundary_layer, gradient, scale)


# The quantum figure, the hour-long figure and the eigenvalues share runs: each is flown once.
@functools.cache
def _run(boundary_layer: float, gradient: str, scale: float) -> qc.RunResult:
    s = qc.paper_scenario()
    s.t_end = T_END
    s.controller.boundary_layer, s.controller.gradient = boundary_layer, gradient
    s.quantum.dq_rel *= scale
    s.dq_min = s.dq_min * scale
    s.profile = False
    return qc.run(s)


def settled_figures(r: qc.RunResult) -> dict[str, float]:
    late = r.t >= SETTLED
    z_ref = r.scenario.objective("depth").reference("z")
    planes = [r.input(name)[late] for name in PLANES]
    return {
        "depth": float(np.abs(r.state("z")[late] - z_ref).max()),
        "plane_deviation": float(np.degrees(max(np.abs(u - u.mean()).max() for u in planes))),
        "plane_travel": float(np.degrees(max(np.sum(np.abs(np.diff(u))) for u in planes) / (T_END - SETTLED))),
        "rate": float(r.stats["mean_update_rate_hz"]),
    }


def quantum_figure(out: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    depth_quantum = [0.03 * k for k in SCALES]  # [m] at z = 30 m
    for (label, (layer, gradient)), marker in zip(RULES.items(), ["o", "s"]):
        rows = [settled_figures(run(layer, gradient, k)) for k in SCALES]
        for k, row in zip(SCALES, rows):
            print(f"{label:44s} k = {k:5.3f}: |z - z_r| <= {row['depth']:.3f} m, planes +-{row['plane_deviation']:.2f} deg, "
                  f"travel {row['plane_travel']:.3f} deg/s, {row['rate']:.1f} Hz")
        axes[0].loglog(depth_quantum, [row["depth"] for row in rows], marker=marker, label=label)
        axes[1].loglog(depth_quantum, [row["plane_deviation"] for row in rows], marker=marker, label=f"{label}: +- about the mean")
        axes[1].loglog(depth_quantum, [row["plane_travel"] for row in rows], marker=marker, linestyle=":",
                       label=f"{label}: travel")
    axes[0].axhline(0.1, color="k", linestyle="--", linewidth=1, label="criterion 0.1 m")
    axes[0].loglog(depth_quantum, depth_quantum, color="0.6", linestyle="--", linewidth=1, label="one depth quantum")
    axes[1].axhline(1.0, color="k", linestyle="--", linewidth=1, label="criteria: 1 deg, 0.5 deg/s")
    axes[1].axhline(0.5, color="k", linestyle="--", linewidth=1)
    axes[0].set_ylabel("max |z - z_r| over 600-3600 s [m]")
    axes[1].set_ylabel("largest plane: max |u - mean| [deg], travel [deg/s]")
    for ax in axes:
        ax.set_xlabel("depth quantum dQ_z at 30 m [m] (all quanta scaled together)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_title("depth: limit cycle against the quantum")
    axes[1].set_title("planes over 600-3600 s")
    fig.tight_layout()
    fig.savefig(out / "limit_cycle_vs_quantum.png", dpi=110)
    plt.close(fig)


def time_figure(out: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex="row")
    for column, (label, (layer, gradient)) in enumerate(RULES.items()):
        r = run(layer, gradient)
        z_ref = r.scenario.objective("depth").reference("z")
        top, bottom = axes[0, column], axes[1, column]
        top.plot(r.t, r.state("z") - z_ref, linewidth=0.6)
        top.axhline(0.0, color="k", linestyle="--", linewidth=1)
        top.set_ylim(-1.0, 1.0)
        top.set_ylabel("z - z_r [m]")
        top.set_xlabel("t [s]")
        top.set_title(label, fontsize=9)
        window = (r.t >= 800.0) & (r.t <= 900.0)
        for name in PLANES:
            bottom.plot(r.t[window], np.degrees(r.input(name)[window]), linewidth=0.8, label=name)
        bottom.set_title("the planes over 800-900 s (note the scales)", fontsize=9)
        bottom.set_ylabel("deflection [deg]")
        bottom.set_xlabel("t [s]")
        bottom.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "steady_state_3600s.png", dpi=110)
    plt.close(fig)


def linear_loop_eigenvalues(boundary_layer: float = 0.5, tau: float = 1.8) -> None:
    """The closed loop [x; u]' = [[A, B], [K, D]] [x; u] of u_dot = -c / kappa at the settled point.

    c_i = (H_k e)^T Gamma[:, i] + tau P_ii u_i with the gradient at x_bar (e = x - x_eq), or at the
    free response's state after tau (e -> Phi(tau) e + Gamma(tau) u: x_dot = A e + B u), and
    kappa_i = b tau^2 P_ii; the exact Gamma and Phi from scipy.linalg.expm of the augmented matrix.
    """
    from scipy.linalg import expm

    r = run(boundary_layer, "predicted")
    settled = r.t >= T_END - 600.0
    A, B = qc.NpsAuv().jacobian(r.x[settled].mean(axis=0), r.u[settled].mean(axis=0))
    n, m = B.shape
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n], augmented[:n, n:] = A, B
    Gamma = expm(augmented * tau)[:n, n:]
    Phi = expm(A * tau)
    s = r.scenario
    for predicted in (False, True):
        K, D = np.zeros((m, n)), np.zeros((m, m))
        for objective in s.objectives:
            H = np.zeros((n, n))
            for state, weight in zip(objective.states, objective.weights):
                j = r.state_names.index(state)
                H[j, j] = 2.0 * weight
            for name in objective.actuators:
                i = r.input_names.index(name)
                gain = 1.0 / (boundary_layer * tau * tau * s.P[i, i])
                row = Gamma[:, i] @ H
                if predicted:
                    K[i], D[i] = -gain * (row @ Phi), -gain * (row @ Gamma)
                else:
                    K[i] = -gain * row
                D[i, i] -= gain * tau * s.P[i, i]
        loop = np.block([[A, B], [K, D]])
        eigenvalues = np.linalg.eigvals(loop)
        eigenvalues = eigenvalues[np.abs(eigenvalues) > 1e-9]  # the free integrators x, y
        least = eigenvalues[np.argsort(-eigenvalues.real)][:3]
        print(f"gradient {'predicted' if predicted else 'at x_bar'}, b = {boundary_layer}: least damped eigenvalues "
              + ", ".join(f"{e.real:+.4f}{e.imag:+.4f}j" for e in least) + " 1/s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent.parent / "out" / "steady_state")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    linear_loop_eigenvalues()
    quantum_figure(args.out)
    time_figure(args.out)


if __name__ == "__main__":
    main()
