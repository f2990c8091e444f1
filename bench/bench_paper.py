"""Benchmark (not a test): the paper's manoeuvre and REMUS 100, from C++ and from Python.

Every figure is a ratio against a baseline measured in the same process, so that the load of
a shared machine cancels as far as it can:
- f-equivalents: (wall time / events) / (time of one plain f at the states the run visited,
  vectorised), per integrator event and per event of either kind (issue 15's target: 8 per
  integrator event on the paper's manoeuvre);
- the profile split QSS2 model updates / controller / executor (the in-process Profile clocks);
- Python against the core: `qsscontrol.run` end to end (scenario in, arrays out) against the
  core's own wall time of the same run, and against the C++ program `qsscontrol_paper`.
Each figure is the median over `runs` runs (the f baseline is re-timed after every run; its
minimum over passes is the least disturbed).

Usage: bench_paper.py [RUNS] [--python-only]
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import qsscontrol as qc
from qsscontrol.scenario import resolve_scenario

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = [("paper", "paper"), ("REMUS 100", str(REPO / "scenarios/remus100.toml"))]


def cpp_program() -> Path:
    for candidate in [REPO / "build/cpp/qsscontrol_paper", REPO / "build/bench/qsscontrol_paper"]:
        if candidate.exists():
            return candidate
    build = REPO / "build/bench"
    cmake = Path(sys.executable).with_name("cmake")
    subprocess.run([str(cmake), "-S", str(REPO), "-B", str(build), "-G", "Ninja", "-DQSSCONTROL_BUILD_PYTHON=OFF",
                    "-DQSSCONTROL_BUILD_TESTS=OFF", "-DCMAKE_BUILD_TYPE=Release"], check=True, capture_output=True)
    subprocess.run([str(cmake), "--build", str(build), "--target", "qsscontrol_paper"], check=True, capture_output=True)
    return build / "qsscontrol_paper"


def plant_of(scenario: qc.Scenario) -> qc.Plant:
    model = scenario.plant.model
    if model == "npsauv":
        return qc.NpsAuv(scenario.plant.variant) if scenario.plant.variant else qc.NpsAuv()
    if model == "remus100":
        p = scenario.plant.parameters
        return qc.Remus100(p.get("current_speed", 0.0), p.get("current_direction", 0.0), p.get("current_vertical", 0.0))
    raise ValueError(f"no f baseline for plant model {model!r}")


def per_f(plant: qc.Plant, x: np.ndarray, u: np.ndarray, passes: int = 5) -> float:
    """Seconds per plain f at the visited states (x, u: one row per sample), fastest pass."""
    best = np.inf
    for _ in range(passes):
        started = time.perf_counter()
        plant.derivatives(x, u)
        best = min(best, time.perf_counter() - started)
    return best / len(x)


def bench_scenario(label: str, name: str, runs: int) -> dict[str, Any]:
    scenario = resolve_scenario(name).scenario
    scenario.profile = True
    plant = plant_of(scenario)
    qc.run(scenario)  # warm-up: page in the code, fill the caches
    rows: list[dict[str, float]] = []
    for _ in range(runs):
        started = time.perf_counter()
        result = qc.run(scenario)
        end_to_end = time.perf_counter() - started
        s = result.stats
        f = per_f(plant, result.x, result.u)
        wall = s["wall_time_s"]
        rows.append({
            "rtf": s["real_time_factor"], "wall": wall, "end_to_end": end_to_end, "per_f": f,
            "feq_integrator": wall / s["integrator_events"] / f, "feq_event": wall / s["events"] / f,
            "qss2": s["qss2"], "control": s["control"], "executor": s["executor"],
            "python_over_core": end_to_end / wall,
        })
    med = {key: statistics.median(r[key] for r in rows) for key in rows[0]}
    lo = {key: min(r[key] for r in rows) for key in rows[0]}
    hi = {key: max(r[key] for r in rows) for key in rows[0]}
    print(f"{label}: {runs} runs of {scenario.t_end:g} s from Python (median, min..max)")
    print(f"  events                         {s['events']} ({s['integrator_events']} integrator, "
          f"{s['input_events']} input), {s['control_calculations']} control calculations, "
          f"{s['f_evaluations']} plant passes")
    print(f"  real-time factor (core clock)  {med['rtf']:8.0f}  ({lo['rtf']:.0f}..{hi['rtf']:.0f})")
    print(f"  plain f at the visited states  {1e9 * med['per_f']:8.0f} ns")
    print(f"  f-equivalents per integrator event {med['feq_integrator']:6.1f}  "
          f"({lo['feq_integrator']:.1f}..{hi['feq_integrator']:.1f})")
    print(f"  f-equivalents per event        {med['feq_event']:8.1f}  ({lo['feq_event']:.1f}..{hi['feq_event']:.1f})")
    print(f"  split qss2/control/executor    {100 * med['qss2']:.0f}/{100 * med['control']:.0f}/"
          f"{100 * med['executor']:.0f} %")
    print(f"  Python end to end / core wall  {med['python_over_core']:8.3f}  "
          f"({lo['python_over_core']:.3f}..{hi['python_over_core']:.3f})  (qsscontrol.run, conversions included)")
    return {"median": med, "min": lo, "max": hi, "stats": s}


def main(runs: int = 9, python_only: bool = False) -> None:
    results = {label: bench_scenario(label, name, runs) for label, name in SCENARIOS}
    if python_only:
        return
    program = cpp_program()
    out = subprocess.run([str(program), "--bench", str(runs)], check=True, capture_output=True, text=True).stdout
    print(f"the C++ program ({program.relative_to(REPO)} --bench {runs}):")
    print(out.rstrip())
    # Python against the C++ program: both medians, the program's unprofiled and ours profiled
    # both ways measured in this one script, a minute apart at most.
    for line in out.splitlines():
        if "real-time factor, profiled" in line:
            cpp_rtf = float(line.split()[3])
            py = results["paper"]["median"]
            py_rtf = qc.paper_scenario().t_end / py["end_to_end"]
            print(f"paper: Python end to end {py_rtf:.0f}x real time against the C++ program's {cpp_rtf:.0f}x "
                  f"(profiled both): ratio {cpp_rtf / py_rtf:.3f}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 9, python_only="--python-only" in sys.argv)
