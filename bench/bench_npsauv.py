"""Benchmark (not a test): ns per f evaluation and per Jacobian of the NPS AUV II plant.

C++ natively (bench/bench_npsauv.cpp, built here if needed), the C++ plant called from Python
(one point per call, and vectorised over N points), and a plain numpy implementation of the
same equations (bench/npsauv_numpy.py; its Jacobian by central differences), all in the same
run on the 200 random points of tests/data/npsauv_xdot.csv (tiled for N > 200).
First checks that numpy, qsscontrol and the CSV agree, so that the comparison is of equal work.

    .venv/bin/python bench/bench_npsauv.py [--samples S]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import qsscontrol as qc

sys.path.insert(0, str(Path(__file__).resolve().parent))
import npsauv_numpy  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CSV = REPO / "tests" / "data" / "npsauv_xdot.csv"
BINARY = "qsscontrol_bench_npsauv"
RANDOM_ROWS = 200
SIZES = (1, 100, 10_000)
TOLERANCE = 1e-12  # |a - b| / max(1, |b|)


def load_reference() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x (216, 12), u (216, 6) in the paper's order, xdot (216, 12) from the toolbox."""
    data = np.loadtxt(CSV, delimiter=",", skiprows=1)
    x = np.ascontiguousarray(data[:, :12])
    u = np.ascontiguousarray(data[:, [12, 13, 14, 16, 15, 17]])  # CSV: r, s, b, bp, bs, n
    return x, u, data[:, 18:30]


def worst(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


def check_equal_work(auv: qc.NpsAuv, x: np.ndarray, u: np.ndarray, xdot: np.ndarray) -> None:
    f_np, f_qc = npsauv_numpy.derivatives(x, u), auv.derivatives(x, u)
    errors = {"numpy vs CSV": worst(f_np, xdot), "numpy vs qsscontrol": worst(f_np, f_qc),
              "qsscontrol vs CSV": worst(f_qc, xdot)}
    print("check on all", len(x), "reference rows: " +
          ", ".join(f"{k} {v:.1e}" for k, v in errors.items()))
    bad = {k: v for k, v in errors.items() if not v <= TOLERANCE}
    if bad:
        sys.exit(f"ABORT: the implementations disagree beyond {TOLERANCE:g}: {bad}")
    n = RANDOM_ROWS
    J_np = npsauv_numpy.jacobian(x[:n], u[:n])
    J_qc = np.array([np.hstack(auv.jacobian(x[i], u[i])) for i in range(n)])
    print(f"numpy central-difference Jacobian vs exact (random rows): {worst(J_np, J_qc):.1e}")


def cpp_binary() -> Path | None:
    """build/cpp's binary if it is newer than the sources, else an incremental build in
    build/bench (configured on first use)."""
    sources = [*REPO.glob("cpp/**/*.[ch]pp"), REPO / "bench" / "bench_npsauv.cpp", REPO / "CMakeLists.txt"]
    newest = max(p.stat().st_mtime for p in sources)
    existing = REPO / "build" / "cpp" / BINARY
    if existing.exists() and existing.stat().st_mtime >= newest:
        return existing
    build = REPO / "build" / "bench"
    env = dict(os.environ, PATH=f"{REPO / '.venv' / 'bin'}{os.pathsep}{os.environ['PATH']}")
    commands = [["cmake", "--build", str(build), "--target", BINARY, "-j2"]]
    if not (build / "CMakeCache.txt").exists():
        commands.insert(0, ["cmake", "-S", str(REPO), "-B", str(build), "-G", "Ninja",
                            "-DCMAKE_BUILD_TYPE=Release", "-DQSSCONTROL_BUILD_PYTHON=OFF",
                            "-DQSSCONTROL_BUILD_TESTS=OFF"])
    for command in commands:
        done = subprocess.run(command, env=env, capture_output=True, text=True)
        if done.returncode != 0:
            print(f"(C++ benchmark not built: {' '.join(command)} failed)\n{done.stdout}{done.stderr}")
            return None
    return build / BINARY


def run_cpp(binary: Path, samples: int) -> dict[str, float]:
    """Median ns per call of each C++ operation, by name."""
    out = subprocess.run([str(binary), str(CSV), "--samples", str(samples)],
                         capture_output=True, text=True, check=True).stdout
    return {m[1]: float(m[2]) for m in re.finditer(r"^(\w+)\s+([\d.]+) ns/call", out, re.M)}


def ns_per_point(fn: Callable[[], object], points: int, samples: int,
                 min_seconds: float = 0.05) -> float:
    """Median over samples of the time of fn() / points, each sample looping fn long enough."""
    def run(loops: int) -> float:
        start = time.perf_counter()
        for _ in range(loops):
            fn()
        return time.perf_counter() - start

    loops = 1
    while run(loops) < min_seconds:
        loops *= 2
    return float(np.median([run(loops) for _ in range(samples)])) * 1e9 / (loops * points)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=7, help="repeats per measurement (median)")
    samples = parser.parse_args().samples

    auv = qc.NpsAuv()
    x_all, u_all, xdot_all = load_reference()
    check_equal_work(auv, x_all, u_all, xdot_all)
    x, u = x_all[:RANDOM_ROWS], u_all[:RANDOM_ROWS]
    rows = [(x[i], u[i]) for i in range(RANDOM_ROWS)]
    rows2d = [(x[i : i + 1], u[i : i + 1]) for i in range(RANDOM_ROWS)]

    binary = cpp_binary()
    cpp = run_cpp(binary, samples) if binary else {}

    def each(fn: Callable[[np.ndarray, np.ndarray], object], pairs: list) -> Callable[[], None]:
        def loop() -> None:
            for a, b in pairs:
                fn(a, b)
        return loop

    f: dict[str, float] = {}    # ns per point, by row of the table (insertion order)
    jac: dict[str, float] = {}
    one_py, one_np = "Python -> C++, one point per call", "numpy, one point per call (N=1)"
    f[one_py] = ns_per_point(each(auv.derivatives, rows), RANDOM_ROWS, samples)
    jac[one_py] = ns_per_point(each(auv.jacobian, rows), RANDOM_ROWS, samples)
    for n in SIZES:
        idx = np.arange(n) % RANDOM_ROWS
        xn, un = np.ascontiguousarray(x[idx]), np.ascontiguousarray(u[idx])
        f[f"Python -> C++, vectorised N={n}"] = ns_per_point(lambda: auv.derivatives(xn, un), n, samples)
    f[one_np] = ns_per_point(each(npsauv_numpy.derivatives, rows2d), RANDOM_ROWS, samples)
    jac[one_np] = ns_per_point(each(npsauv_numpy.jacobian, rows2d), RANDOM_ROWS, samples)
    for n in SIZES[1:]:
        idx = np.arange(n) % RANDOM_ROWS
        xn, un = np.ascontiguousarray(x[idx]), np.ascontiguousarray(u[idx])
        f[f"numpy, vectorised N={n}"] = ns_per_point(lambda: npsauv_numpy.derivatives(xn, un), n, samples)
        jac[f"numpy, vectorised N={n}"] = ns_per_point(lambda: npsauv_numpy.jacobian(xn, un), n, samples)

    def cell(value: float | None) -> str:
        return f"{value:10.0f}" if value is not None else f"{'-':>10s}"

    table: list[tuple[str, float | None, float | None]] = []
    if cpp:
        table += [("C++ native, f / 18 jacobian_column calls", cpp["derivatives"], cpp["jacobian_18_columns"]),
                  ("C++ native, Plant::jacobian wrapper", None, cpp["plant_jacobian_wrapper"]),
                  ("C++ native, one jacobian_column", None, cpp["jacobian_column"]),
                  ("C++ native, directional_derivative", None, cpp["directional_derivative"])]
    table += [(name, f.get(name), jac.get(name)) for name in dict.fromkeys([*f, *jac])]
    print(f"\nNPS AUV II (toolbox), ns per point, median of {samples}; Jacobian = 12 x 18 unless noted")
    print(f"{'':44s} {'f':>10s} {'Jacobian':>10s}")
    for name, fv, jv in table:
        print(f"{name:44s} {cell(fv)} {cell(jv)}")

    vec_py = {n: f[f"Python -> C++, vectorised N={n}"] for n in SIZES}
    vec_np = {n: f[f"numpy, vectorised N={n}"] for n in SIZES[1:]}
    big = SIZES[-1]
    ratios = [(f"f: numpy / C++ vectorised, N={n}", vec_np[n] / vec_py[n]) for n in SIZES[1:]]
    ratios += [("f: numpy one point / Python -> C++ one point", f[one_np] / f[one_py]),
               (f"Jacobian: numpy N={big} / Python -> C++ one point", jac[f"numpy, vectorised N={big}"] / jac[one_py]),
               ("Jacobian: numpy one point / Python -> C++ one point", jac[one_np] / jac[one_py])]
    if cpp:
        ratios += [(f"f: numpy N={big} / C++ native", vec_np[big] / cpp["derivatives"]),
                   ("f: Python -> C++ one point / C++ native", f[one_py] / cpp["derivatives"]),
                   (f"f: Python -> C++ vectorised N={big} / C++ native", vec_py[big] / cpp["derivatives"]),
                   ("Jacobian: Python -> C++ one point / C++ native wrapper", jac[one_py] / cpp["plant_jacobian_wrapper"]),
                   *[(f"Jacobian: numpy N={n} / C++ native (18 columns)",
                      jac[f"numpy, vectorised N={n}"] / cpp["jacobian_18_columns"]) for n in SIZES[1:]],
                   ("C++ native: Jacobian (18 columns) / f", cpp["jacobian_18_columns"] / cpp["derivatives"])]
    print("\nratios")
    for label, value in ratios:
        print(f"  {label:60s} {value:8.1f}x")


if __name__ == "__main__":
    main()
