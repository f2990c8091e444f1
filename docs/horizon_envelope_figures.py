"""The adaptive horizon over the paper's run and a slow run (horizon_paper.png, horizon_slow.png)
and the envelope grid (envelope.png) of docs/paper-results.md; prints the page's envelope table.
The docs build runs it (docs/hooks/generated.py):

    .venv/bin/python docs/horizon_envelope_figures.py --out DIR
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import qsscontrol as qc  # noqa: E402
from qsscontrol import _core  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from test_envelope import CASES, DEPTH_BAND, HEADING_BAND, KNOWN_LIMITS, fly, wrapped  # noqa: E402

OBJECTIVES = ["speed", "heading", "depth"]


def horizon_figure(scenario: qc.Scenario, title: str, path: Path) -> None:
    r = _core.run_scenario(scenario.to_core())
    t, tau, x = r["t"], r["objective_horizons"], r["x"]
    at_least = scenario.copy()
    at_least.horizon.policy = "at_least"
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for k, name in enumerate(OBJECTIVES):
        top.step(t[1:], tau[1:, k], where="post", lw=1.0, label=f"{name} (longest over its actuators)")
    top.axhline(scenario.horizon.length, ls="--", color="k", lw=0.9, label=f"T = {scenario.horizon.length:g} s")
    top.set_ylabel("horizon tau [s]")
    top.set_ylim(0, max(5.0, 1.1 * float(np.percentile(tau[1:, 2], 99.5))))
    top.legend(fontsize=8)
    top.set_title(title)
    bottom.plot(t, x[:, 8], label=f"adaptive (u from {x[:, 0].min():.2f} to {x[-1, 0]:.2f} m/s)")
    ra = qc.run(at_least)
    bottom.plot(ra.t, ra.state("z"), lw=0.8,
                label=f"at_least, T = 1.8 s (u from {ra.state('u').min():.2f} to {ra.state('u')[-1]:.2f} m/s)")
    bottom.axhline(scenario.objective("depth").reference("z"), ls="--", color="k", lw=0.9, label="z_r")
    bottom.axhline(0.0, color="0.5", lw=0.6)
    bottom.invert_yaxis()
    bottom.set_ylabel("depth z (down) [m]")
    bottom.set_xlabel("t [s]")
    bottom.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def envelope_figure(path: Path) -> list[tuple[str, float | None, float | None, float, object]]:
    rows = []
    cols = 4
    fig, axes = plt.subplots(int(np.ceil(len(CASES) / cols)), cols, figsize=(13, 14), sharex=False)
    for ax, case in zip(axes.flat, CASES):
        s, r, outcome = fly(case)
        z_ref = r.references[-1, r.reference_labels.index("depth.z")]
        psi_ref = r.references[-1, r.reference_labels.index("heading.psi")]
        dz = r.state("z") - z_ref
        dpsi = wrapped(r.state("psi") - psi_ref)
        inside = (np.abs(dz) <= DEPTH_BAND) & (np.abs(dpsi) <= HEADING_BAND)
        outside = np.nonzero(~inside)[0]
        settled = 0.0 if len(outside) == 0 else (float(r.t[outside[-1] + 1]) if outside[-1] + 1 < len(r.t) else None)
        ax.plot(r.t, dz, lw=0.9, label="z - z_r [m]")
        ax.plot(r.t, np.degrees(dpsi), lw=0.9, label="psi - psi_r [deg]")
        ax.axhspan(-DEPTH_BAND, DEPTH_BAND, color="0.85")
        ax.axvline(r.t[-1] - 100.0, ls="--", color="k", lw=0.7)
        ax.set_ylim(-6, 6)
        failed = outcome.failed()
        ax.set_title(f"{case}" + (f"  [limit: {', '.join(sorted(failed))}]" if failed else ""), fontsize=9,
                     color="firebrick" if failed else "k")
        ax.tick_params(labelsize=7)
        ax.set_xlabel("t [s]", fontsize=7)
        ax.set_ylabel("error [m], [deg]", fontsize=7)
        rows.append((case, settled, r.t[-1], outcome, failed))
    for ax in list(axes.flat)[len(CASES):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"Envelope: depth and heading errors (shaded: the depth band {DEPTH_BAND:g} m; heading band "
                 f"{np.degrees(HEADING_BAND):.2f} deg; dashed: the last 100 s, which must hold)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "horizon_envelope_figures")
    out = parser.parse_args().out
    out.mkdir(parents=True, exist_ok=True)
    horizon_figure(qc.paper_scenario(), "Adaptive horizon over the paper's run", out / "horizon_paper.png")
    slow = qc.Scenario.from_toml(ROOT / "scenarios/envelope/slow_dive_turn.toml")
    horizon_figure(slow, "Adaptive horizon over a slow run (0.7 m/s, u_r 0.8 m/s, dive and turn)", out / "horizon_slow.png")
    rows = envelope_figure(out / "envelope.png")
    print("| case | settled (depth 0.5 m, heading 0.02 rad) | run | max pitch / roll | min z | outcome |")
    print("| --- | --- | --- | --- | --- | --- |")
    for case, settled, t_end, o, failed in rows:
        outcome = "limit: " + ", ".join(sorted(failed)) if failed else "holds"
        when = "never" if settled is None else f"{settled:.0f} s"
        print(f"| `{case}` | {when} | {t_end:.0f} s | {np.degrees(o.pitch):.0f} / {np.degrees(o.roll):.1f} deg "
              f"| {o.shallowest:.1f} m | {outcome} |")
    assert set(KNOWN_LIMITS) == {c for c, _, _, _, f in rows if f}


if __name__ == "__main__":
    main()
