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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="qsscontrol", description=__doc__)
    parser.add_argument("--version", action="version", version=f"qsscontrol {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="run the built-in QSS2 example and write its plot and summary")
    demo.add_argument("--out", default="out/demo", help="output directory (default: out/demo)")
    demo.set_defaults(handler=_demo)
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except (ValueError, OSError) as error:
        print(f"qsscontrol: error: {error}", file=sys.stderr)
        return 2
