"""Benchmark (not a test): this build against another build of qsscontrol, alternating.

    .venv/bin/python bench/bench_against.py --baseline DIR [--this DIR] [--rounds 7] [--runs 3]

DIR holds another build's `qsscontrol` package (e.g. one installed with
`pip install --no-deps --target DIR .` from another commit). Each round runs, in fresh
processes and one build after the other, the paper's manoeuvre (ODC on the NPS AUV II), the
REMUS 100 scenario and the Lotka-Volterra QSS2 run of bench_qss2.py, `--runs` times each; the
figures are the medians of CPU time per run (per transition for Lotka-Volterra) and their
ratios this / baseline. Alternating in the same minutes lets the load of a shared machine fall on
both builds alike. It also reports whether both builds give the same result bit for bit (the
SHA-256 of the result arrays, as scripts/result_hashes.py computes it).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

# One case's runs in a fresh process: argv[1] a folder to import qsscontrol from ("" for this
# build), argv[2] the case, argv[3] the runs.
_CHILD = """
import hashlib, json, sys, time
if sys.argv[1]:
    sys.path.insert(0, sys.argv[1])
import numpy as np
import qsscontrol as qc
case, runs = sys.argv[2], int(sys.argv[3])
out = []
for _ in range(runs):
    start = time.process_time()
    if case == "lotka_volterra":
        r = qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 30000.0, dq_rel=1e-5, dq_min=1e-6, sample_times=[30000.0])
        cpu = (time.process_time() - start) / r.requantizations
        digest = hashlib.sha256(np.ascontiguousarray(r.x).tobytes()).hexdigest()
    else:
        r = qc.run(case)
        cpu = time.process_time() - start
        h = hashlib.sha256()
        for name in ("t", "x", "u", "u_dot", "horizon", "objective_values", "references"):
            h.update(np.ascontiguousarray(getattr(r, name)).tobytes())
        digest = h.hexdigest()
    out.append([cpu, digest])
print(json.dumps(out))
"""

CASES = ("paper", "remus100", "lotka_volterra")


def measure(this: str, baseline: str, rounds: int, runs: int) -> dict[str, dict[str, list[list]]]:
    figures: dict[str, dict[str, list[list]]] = {case: {"this": [], "baseline": []} for case in CASES}
    for _ in range(rounds):
        for case in CASES:
            for name, path in (("this", this), ("baseline", baseline)):
                out = subprocess.run([sys.executable, "-c", _CHILD, path, case, str(runs)], check=True,
                                     capture_output=True, text=True).stdout
                figures[case][name] += json.loads(out)
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, help="folder holding another build's qsscontrol package")
    parser.add_argument("--this", default="", help="folder to import this build from (default: the installed package)")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    figures = measure(args.this, args.baseline, args.rounds, args.runs)
    print(f"this build against {args.baseline}: medians of {args.rounds * args.runs} runs in {args.rounds} alternations")
    for case, by in figures.items():
        medians = {name: statistics.median(row[0] for row in rows) for name, rows in by.items()}
        same = {row[1] for row in by["this"]} == {row[1] for row in by["baseline"]}
        unit, scale = ("ns per transition", 1e9) if case == "lotka_volterra" else ("ms per run", 1e3)
        print(f"  {case:15s} this {scale * medians['this']:8.2f}  baseline {scale * medians['baseline']:8.2f} {unit}"
              f"  ratio {medians['this'] / medians['baseline']:.3f}  same result bit for bit: {same}")


if __name__ == "__main__":
    main()
