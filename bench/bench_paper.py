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

import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.scenario import resolve_scenario
from qsscontrol.simulation import memory_budget_bytes
from qsscontrol.validation import core_scenario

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


def per_f(plant: qc.Plant, x: np.ndarray, u: np.ndarray, passes: int = 5) -> tuple[float, float]:
    """(wall, CPU) seconds per plain f at the visited states (x, u: one row per sample), fastest pass."""
    wall = cpu = np.inf
    for _ in range(passes):
        started, started_cpu = time.perf_counter(), time.process_time()
        plant.derivatives(x, u)
        cpu = min(cpu, time.process_time() - started_cpu)
        wall = min(wall, time.perf_counter() - started)
    return wall / len(x), cpu / len(x)


def bench_scenario(label: str, name: str, runs: int) -> dict[str, Any]:
    scenario = resolve_scenario(name).scenario
    scenario.profile = True
    plant = plant_of(scenario)
    budget = memory_budget_bytes(None)
    qc.run(scenario)  # warm-up: page in the code, fill the caches
    rows: list[dict[str, float]] = []
    for _ in range(runs):
        # The core alone (the scenario converted beforehand; the raw dict it returns), then the
        # whole Python run: CPU time as well as wall time, since on a machine shared with
        # other jobs the wall time of a 20 ms run is mostly time spent waiting for a core.
        core = core_scenario(scenario, "scenario")
        started_cpu = time.process_time()
        _core.run_scenario(core, budget)
        core_cpu = time.process_time() - started_cpu
        started, started_cpu = time.perf_counter(), time.process_time()
        result = qc.run(scenario)
        end_to_end, end_to_end_cpu = time.perf_counter() - started, time.process_time() - started_cpu
        s = result.stats
        f_wall, f_cpu = per_f(plant, result.x, result.u)
        wall = s["wall_time_s"]
        rows.append({
            "rtf": s["real_time_factor"], "rtf_cpu": scenario.t_end / core_cpu, "wall": wall, "per_f": f_wall,
            "per_f_cpu": f_cpu,
            "feq_integrator": wall / s["integrator_events"] / f_wall, "feq_event": wall / s["events"] / f_wall,
            "feq_integrator_cpu": core_cpu / s["integrator_events"] / f_cpu,
            "feq_event_cpu": core_cpu / s["events"] / f_cpu,
            "qss2": s["qss2"], "control": s["control"], "executor": s["executor"],
            "python_over_core": end_to_end / wall, "python_over_core_cpu": end_to_end_cpu / core_cpu,
            "end_to_end_cpu": end_to_end_cpu,
        })
    med = {key: statistics.median(r[key] for r in rows) for key in rows[0]}
    lo = {key: min(r[key] for r in rows) for key in rows[0]}
    hi = {key: max(r[key] for r in rows) for key in rows[0]}

    def line(what: str, key: str, fmt: str) -> None:
        print(f"  {what:38s} {med[key]:{fmt}}  ({lo[key]:{fmt}}..{hi[key]:{fmt}})")

    print(f"{label}: {runs} runs of {scenario.t_end:g} s from Python (median, min..max); wall time / CPU time")
    print(f"  events: {s['events']} ({s['integrator_events']} integrator, {s['input_events']} input), "
          f"{s['control_calculations']} control calculations, {s['f_evaluations']} plant passes")
    line("real-time factor, core wall clock", "rtf", ".0f")
    line("real-time factor, core CPU time", "rtf_cpu", ".0f")
    print(f"  {'plain f at the visited states':38s} {1e9 * med['per_f']:.0f} ns wall, {1e9 * med['per_f_cpu']:.0f} ns CPU")
    line("f-equivalents per integrator event", "feq_integrator", ".1f")
    line("  the same in CPU time", "feq_integrator_cpu", ".1f")
    line("f-equivalents per event", "feq_event", ".1f")
    line("  the same in CPU time", "feq_event_cpu", ".1f")
    print(f"  {'split qss2/control/executor':38s} {100 * med['qss2']:.0f}/{100 * med['control']:.0f}/"
          f"{100 * med['executor']:.0f} %")
    line("qsscontrol.run / the core run, wall", "python_over_core", ".3f")
    line("qsscontrol.run / the core run, CPU", "python_over_core_cpu", ".3f")
    return {"median": med, "min": lo, "max": hi, "stats": s}


def main(runs: int = 9, python_only: bool = False) -> None:
    results = {label: bench_scenario(label, name, runs) for label, name in SCENARIOS}
    if python_only:
        return
    program = cpp_program()
    out = subprocess.run([str(program), "--bench", str(runs)], check=True, capture_output=True, text=True).stdout
    print(f"the C++ program ({program.relative_to(REPO)} --bench {runs}):")
    print(out.rstrip())
    # Python against the C++ program, interleaved so that both see the same load: the
    # program's CPU time for 5 runs (resource usage of the child, its start-up included)
    # against 5 runs of qsscontrol.run in this process, per pair.
    scenario = qc.paper_scenario()
    ratios, cpp_ms, py_ms = [], [], []
    for _ in range(runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([str(program), "--runs", "5"], check=True, capture_output=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpp = (after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime) / 5
        started = time.process_time()
        for _ in range(5):
            qc.run(scenario)
        py = (time.process_time() - started) / 5
        ratios.append(py / cpp)
        cpp_ms.append(1e3 * cpp)
        py_ms.append(1e3 * py)
    print(f"paper, interleaved: qsscontrol.run {statistics.median(py_ms):.2f} ms CPU per run, the C++ program "
          f"{statistics.median(cpp_ms):.2f} ms; ratio {statistics.median(ratios):.3f} "
          f"({min(ratios):.3f}..{max(ratios):.3f})")

if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 9, python_only="--python-only" in sys.argv)
