"""The `qsscontrol` command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import VanDerPol, __version__, simulate


def _demo(args: argparse.Namespace) -> int:
    """The built-in QSS2 example: Van der Pol, mu = 1, from (2, 0) over 20 s."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    times = np.linspace(0.0, 20.0, 2001)
    result = simulate(VanDerPol(1.0), [2.0, 0.0], 20.0, dq_rel=1e-4, dq_min=1e-7, sample_times=times)
    fig, ax = plt.subplots(figsize=(7, 4))
    for i, name in enumerate(result.state_names):
        ax.plot(result.t, result.x[:, i], label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("state [-]")
    ax.set_title(f"Van der Pol, QSS2, {result.requantizations} requantisations")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "van_der_pol.png", dpi=120)
    plt.close(fig)
    summary = {
        "example": "van_der_pol",
        "requantizations": result.requantizations,
        "events_per_state": result.events_per_state.tolist(),
        "wall_time_s": result.wall_time,
        "requantizations_per_second": result.requantizations / result.wall_time if result.wall_time > 0 else None,
        "x_end": result.x[-1].tolist(),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))
    return 0


def _run(args: argparse.Namespace) -> int:
    """Runs a scenario (only the built-in `paper` for now) and writes figures and summary.json."""
    from .analysis import gamma_z_stern
    from .plots import gamma_plot, paper_figures
    from .scenario import PAPER_STATS, paper_scenario, run

    if args.scenario != "paper":
        raise ValueError(f"unknown scenario {args.scenario!r}; available: paper")
    out = Path(args.out)
    result = run(paper_scenario())
    paper_figures(result, out)
    taus = np.logspace(-2, 1.5, 200)
    values, crossing = gamma_z_stern(taus)
    gamma_plot(taus, values, crossing, out / "gamma_z_stern.png")
    stats = result.stats
    summary = {"scenario": "paper", "stats": stats, "paper": PAPER_STATS, "gamma_z_stern_sign_change_s": crossing}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    rows = [
        ("control calculations", f"{stats['control_calculations']:d}", "15334"),
        ("mean update rate [Hz]", f"{stats['mean_update_rate_hz']:.1f}", "51"),
        ("real-time factor", f"{stats['real_time_factor']:.0f}x", "35x"),
        ("split qss2/control/executor [%]",
         f"{100 * stats['qss2']:.0f}/{100 * stats['control']:.0f}/{100 * stats['executor']:.0f}", "36/52/12"),
    ]
    print(f"{'':34s}{'ours':>14s}{'paper':>12s}")
    for name, ours, theirs in rows:
        print(f"{name:34s}{ours:>14s}{theirs:>12s}")
    print(f"figures and summary.json written to {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="qsscontrol", description=__doc__)
    parser.add_argument("--version", action="version", version=f"qsscontrol {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="run the built-in QSS2 example and write its plot and summary")
    demo.add_argument("--out", default="out/demo", help="output directory (default: out/demo)")
    demo.set_defaults(handler=_demo)
    run_parser = commands.add_parser("run", help="run a scenario, write its figures and summary.json")
    run_parser.add_argument("scenario", help="'paper' (the paper's manoeuvre)")
    run_parser.add_argument("--out", default="out/paper", help="output directory (default: out/paper)")
    run_parser.set_defaults(handler=_run)
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except (ValueError, OSError) as error:
        print(f"qsscontrol: error: {error}", file=sys.stderr)
        return 2
