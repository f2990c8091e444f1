"""The overlay figures of docs/controllers.md's vehicle comparison: the paper-like manoeuvre on the
NPS AUV II (studies.comparison.npsauv_manoeuvre, 1.5 m/s, 10 m -> 30 m, heading 0.9 rad, 300 s),
the runs whose cost bench/bench_compare.py measures, under odc, pid, smc and mpc (mpc when osqp
is installed). Writes compare_npsauv_states.png and compare_npsauv_inputs.png; the docs build
runs it (docs/hooks/generated.py):

    .venv/bin/python docs/comparison_figures.py --out DIR
"""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

from qsscontrol.studies.comparison import compare, npsauv_manoeuvre

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "comparison_figures")
    out = parser.parse_args().out
    controllers = ["odc", "pid", "smc"] + (["mpc"] if importlib.util.find_spec("osqp") is not None else [])
    result = compare(npsauv_manoeuvre(), controllers=controllers)
    for path in result.plot(out):
        path.replace(out / f"compare_npsauv_{path.name.removeprefix('compare_')}")


if __name__ == "__main__":
    main()
