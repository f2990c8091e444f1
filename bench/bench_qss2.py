"""Benchmark (not a test): QSS2 requantisations per second on Van der Pol, dQrel = 1e-4, and
the cost of one transition on Lotka-Volterra, dQrel = 1e-5 over 30,000 s (issue 15's figure
against qss-solver: about 70 ns per transition there on this machine, 60 ns the target).

C++ plant called from Python, the Python-callable plant, and scipy's DOP853 tuned to the same
final error, all in the same run; prints the ratios of wall times.
"""

from __future__ import annotations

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


def main() -> None:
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

    # scipy tuned so its final error matches QSS2's: loosen rtol until the error reaches it.
    rtol = 1e-12
    while True:
        sol = solve_ivp(rhs, [0, T_END], X0, method="DOP853", rtol=rtol, atol=rtol * 1e-2)
        if np.abs(sol.y[:, -1] - reference).max() >= error or rtol > 1e-2:
            break
        rtol *= 2
    def scipy_run():
        start = time.perf_counter()
        solve_ivp(rhs, [0, T_END], X0, method="DOP853", rtol=rtol, atol=rtol * 1e-2)
        return time.perf_counter() - start, None

    wall_scipy, _ = best_of(5, scipy_run)
    n = r_cpp.requantizations
    print(f"Van der Pol mu=1, t_end={T_END}, dq_rel={DQ}: {n} requantisations, final error {error:.2e}")
    print(f"  C++ plant from Python : {n / wall_cpp:12.3e} requantisations/s  ({wall_cpp * 1e3:8.2f} ms)")
    print(f"  Python plant          : {r_py.requantizations / wall_py:12.3e} requantisations/s  ({wall_py * 1e3:8.2f} ms)")
    print(f"  scipy DOP853 rtol={rtol:.1e}: {wall_scipy * 1e3:8.2f} ms for the same final error")
    print(f"  ratios: Python plant / C++ = {wall_py / wall_cpp:.0f}x, scipy / C++ = {wall_scipy / wall_cpp:.1f}x")


def lotka_volterra(runs: int = 7) -> None:
    """ns per transition (the core's own wall time / requantisations), median and minimum."""
    dq = 1e-5
    per: list[float] = []
    for _ in range(runs):
        r = qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 30000.0, dq_rel=dq, dq_min=1e-6, sample_times=[30000.0])
        per.append(r.wall_time / r.requantizations)
    per.sort()
    print(f"Lotka-Volterra, t_end=30000, dq_rel={dq}: {r.requantizations} transitions, "
          f"{1e9 * per[len(per) // 2]:.1f} ns per transition (median of {runs}; fastest {1e9 * per[0]:.1f} ns)")


if __name__ == "__main__":
    main()
    lotka_volterra()
