"""Benchmark (not a test): QSS2 requantisations per second on Van der Pol, dQrel = 1e-4, and
the cost of one transition on Lotka-Volterra, dQrel = 1e-5 over 30,000 s (the target:
below qss-solver's cost on the same run; `bench/bench_qss_solver.sh` builds qss-solver and
alternates the two on this machine).

C++ plant called from Python, the Python-callable plant, and scipy's DOP853 tuned to the same
final error, all in the same run; prints the ratios of wall times.

`--baseline DIR` (a folder holding another build's `qsscontrol` package, e.g. one installed with
`pip install --target DIR`) also times the Lotka-Volterra run alternately in fresh processes of
this package and of that one, and prints the medians of the core's clock and of CPU time per
transition, their ratio, and whether both runs end in the same state bit for bit.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

import qsscontrol as qc

T_END, X0, DQ = 100.0, [2.0, 0.0], 1e-4


def rhs(_t: float, x: np.ndarray) -> list[float]:
    return [x[1], (1 - x[0] ** 2) * x[1] - x[0]]


def best_of(runs: int, fn):
    results = [fn() for _ in range(runs)]
    return min(results, key=lambda r: r[0])


def van_der_pol() -> dict[str, float]:
    """The Van der Pol figures: requantisations, final error, the best wall times of the C++
    plant, of the Python plant and of DOP853 tuned to the same final error, and that rtol."""
    reference = solve_ivp(rhs, [0, T_END], X0, method="DOP853", rtol=1e-13, atol=1e-15).y[:, -1]

    def cpp():
        r = qc.simulate(qc.VanDerPol(1.0), X0, T_END, dq_rel=DQ, dq_min=1e-3 * DQ, sample_times=[T_END])
        return r.wall_time, r

    wall_cpp, r_cpp = best_of(5, cpp)
    error = np.abs(r_cpp.x[-1] - reference).max()

    plant = qc.PythonPlant(lambda x, u: np.array([x[1], (1 - x[0] ** 2) * x[1] - x[0]]), 2)

    def python_plant():
        r = qc.simulate(plant, X0, T_END, dq_rel=DQ, dq_min=1e-3 * DQ, sample_times=[T_END])
        return r.wall_time, r

    wall_py, r_py = best_of(1, python_plant)

    # scipy tuned to QSS2's final error: rtol tightened by halves from 1e-2 until its final
    # error is no larger (from the loose end: the loose solves are the cheap ones).
    rtol = 1e-2
    while rtol > 1e-13:
        sol = solve_ivp(rhs, [0, T_END], X0, method="DOP853", rtol=rtol, atol=rtol * 1e-2)
        if np.abs(sol.y[:, -1] - reference).max() <= error:
            break
        rtol /= 2
    def scipy_run():
        start = time.perf_counter()
        solve_ivp(rhs, [0, T_END], X0, method="DOP853", rtol=rtol, atol=rtol * 1e-2)
        return time.perf_counter() - start, None

    wall_scipy, _ = best_of(5, scipy_run)
    return {"requantizations": r_cpp.requantizations, "python_requantizations": r_py.requantizations,
            "error": float(error), "wall_cpp": wall_cpp, "wall_python": wall_py, "wall_scipy": wall_scipy,
            "rtol": rtol}


def main() -> None:
    v = van_der_pol()
    n, wall_cpp, wall_py, wall_scipy = v["requantizations"], v["wall_cpp"], v["wall_python"], v["wall_scipy"]
    print(f"Van der Pol mu=1, t_end={T_END}, dq_rel={DQ}: {n} requantisations, final error {v['error']:.2e}")
    print(f"  C++ plant from Python : {n / wall_cpp:12.3e} requantisations/s  ({wall_cpp * 1e3:8.2f} ms)")
    print(f"  Python plant          : {v['python_requantizations'] / wall_py:12.3e} requantisations/s  ({wall_py * 1e3:8.2f} ms)")
    print(f"  scipy DOP853 rtol={v['rtol']:.1e}: {wall_scipy * 1e3:8.2f} ms for the same final error")
    print(f"  ratios: Python plant / C++ = {wall_py / wall_cpp:.0f}x, scipy / C++ = {wall_scipy / wall_cpp:.1f}x")


def lotka_volterra(runs: int = 7) -> tuple[int, float, float]:
    """ns per transition (the core's own wall time / requantisations), median and minimum: printed,
    and returned as (transitions, median, fastest) with the times in seconds."""
    dq = 1e-5
    per: list[float] = []
    for _ in range(runs):
        r = qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 30000.0, dq_rel=dq, dq_min=1e-6, sample_times=[30000.0])
        per.append(r.wall_time / r.requantizations)
    per.sort()
    print(f"Lotka-Volterra, t_end=30000, dq_rel={dq}: {r.requantizations} transitions, "
          f"{1e9 * per[len(per) // 2]:.1f} ns per transition (median of {runs}; fastest {1e9 * per[0]:.1f} ns)")
    return r.requantizations, per[len(per) // 2], per[0]


# One Lotka-Volterra run in a fresh process (argv[1]: a folder to import qsscontrol from, or "").
_CHILD = """
import json, sys, time
if sys.argv[1]:
    sys.path.insert(0, sys.argv[1])
import qsscontrol as qc
out = []
for _ in range(int(sys.argv[2])):
    start = time.process_time()
    r = qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 30000.0, dq_rel=1e-5, dq_min=1e-6, sample_times=[30000.0])
    cpu = time.process_time() - start
    out.append([r.wall_time / r.requantizations, cpu / r.requantizations, r.requantizations, [float(v).hex() for v in r.x[-1]]])
print(json.dumps(out))
"""


def against_baseline(baseline: str, rounds: int = 5, runs: int = 3) -> None:
    """Alternates fresh processes of this package and of `baseline`; medians per transition."""
    figures: dict[str, list[list]] = {"this": [], "baseline": []}
    for _ in range(rounds):
        for name, path in (("this", ""), ("baseline", baseline)):
            out = subprocess.run([sys.executable, "-c", _CHILD, path, str(runs)], check=True,
                                 capture_output=True, text=True).stdout
            figures[name] += json.loads(out)
    ends = {name: {(row[2], str(row[3])) for row in rows} for name, rows in figures.items()}
    for name in ("this", "baseline"):
        rows = figures[name]
        print(f"  {name:8s}: core clock {1e9 * statistics.median(r[0] for r in rows):6.1f} ns, "
              f"CPU {1e9 * statistics.median(r[1] for r in rows):6.1f} ns per transition "
              f"(medians of {len(rows)} runs in {rounds} alternations; fastest {1e9 * min(r[0] for r in rows):.1f} ns)")
    ratio = statistics.median(r[0] for r in figures["this"]) / statistics.median(r[0] for r in figures["baseline"])
    cpu_ratio = statistics.median(r[1] for r in figures["this"]) / statistics.median(r[1] for r in figures["baseline"])
    print(f"  this / baseline: {ratio:.2f} (core clock), {cpu_ratio:.2f} (CPU); "
          f"same transitions and final state bit for bit: {ends['this'] == ends['baseline']}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", help="folder holding another build's qsscontrol package")
    args = parser.parse_args()
    main()
    lotka_volterra()
    if args.baseline:
        print(f"Lotka-Volterra against the package in {args.baseline}:")
        against_baseline(args.baseline)
