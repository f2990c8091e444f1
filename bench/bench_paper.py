"""Benchmark (not a test): the paper's manoeuvre and REMUS 100, from C++ and from Python.

Every figure is a ratio against a baseline measured in the same process, so that the load of
a shared machine cancels as far as it can:
- f-equivalents: (wall time / events) / (time of one plain f at the states the run visited,
  vectorised), per integrator event and per event of either kind (the target: 8 per
  integrator event on the paper's manoeuvre);
- the profile split QSS2 model updates / controller / executor (the in-process Profile clocks);
- Python against the core: `qsscontrol.run` end to end (scenario in, arrays out) against the
  core's own wall time of the same run;
- the paper's manoeuvre under the controller's other configurations (fixed horizon, bang-bang,
  the paper's truncated series): f-equivalents per integrator event and the split, to show how
  much of the cost is the default controller's (exact Gamma, adaptive horizon) and how much any
  configuration pays (the QSS2 pass with the input columns, the executor);
- the two builds of the core (this extension, built by scikit-build-core, and the C++ program
  `qsscontrol_paper` of `make test-cpp`): the program's `--bench` prints the same figures,
  defined the same way, for the paper's run; then both run the preset alternately, CPU time
  per run (they compile the core with the same flags and run the same code: the ratio is 1
  within the noise of a shared machine).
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
from qsscontrol import _core
from qsscontrol.scenario.scenario import resolve_scenario
from qsscontrol.scenario.schema import set_path
from qsscontrol.simulation import memory_budget_bytes
from qsscontrol.scenario.validation import core_scenario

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


# The paper's manoeuvre under other controller settings (Python attribute paths of Scenario).
CONFIGURATIONS: list[tuple[str, dict[str, Any]]] = [
    ("default: exact Gamma, adaptive horizon, boundary layer", {}),
    ("exact Gamma, fixed 2.4 s horizon", {"horizon.policy": "fixed", "horizon.length": 2.4}),
    ("exact Gamma, fixed 2.4 s, bang-bang",
     {"horizon.policy": "fixed", "horizon.length": 2.4, "controller.boundary_layer": 0.0}),
    ("series of 4 terms, fixed 2.4 s, bang-bang",
     {"horizon.policy": "fixed", "horizon.length": 2.4, "controller.boundary_layer": 0.0,
      "controller.series_terms": 4}),
    ("series of 4 terms, literal horizon, bang-bang",
     {"horizon.policy": "literal", "controller.boundary_layer": 0.0, "controller.series_terms": 4}),
    # The reference configuration the 8 f target is set against (the same 17,355 events): the
    # series of 12 terms at a fixed 1.8 s, bang-bang, E at x_bar.
    ("reference: series 12, fixed 1.8 s, bang-bang, E at x_bar",
     {"horizon.policy": "fixed", "horizon.length": 1.8, "controller.boundary_layer": 0.0,
      "controller.series_terms": 12, "controller.gradient": "current", "controller.envelope_guard": False}),
]


def configurations(runs: int) -> list[dict[str, Any]]:
    """f-equivalents per integrator event of the paper's manoeuvre under CONFIGURATIONS; printed,
    and returned as one dict per configuration (label, medians, the last run's stats)."""
    print(f"paper under other controller settings ({runs} runs each, median; wall time):")
    out: list[dict[str, Any]] = []
    for label, changes in CONFIGURATIONS:
        scenario = resolve_scenario("paper").scenario
        for path, value in changes.items():
            set_path(scenario, path, value)
        scenario.profile = True
        plant = plant_of(scenario)
        qc.run(scenario)
        rows = []
        for _ in range(runs):
            result = qc.run(scenario)
            s = result.stats
            f_wall, _ = per_f(plant, result.x, result.u)
            rows.append((s["wall_time_s"] / s["integrator_events"] / f_wall, s["qss2"], s["control"]))
        feq, qss2, control = (statistics.median(r[k] for r in rows) for k in range(3))
        print(f"  {label:58s} {feq:5.1f} f per integrator event ({s['integrator_events']} of them), "
              f"qss2/control {100 * qss2:.0f}/{100 * control:.0f} %")
        out.append({"label": label, "feq_integrator": feq, "qss2": qss2, "control": control, "stats": s})
    return out


def main(runs: int = 9, python_only: bool = False) -> None:
    results = {label: bench_scenario(label, name, runs) for label, name in SCENARIOS}
    configurations(max(3, runs // 2))
    if python_only:
        return
    program = cpp_program()
    out = subprocess.run([str(program), "--bench", str(runs)], check=True, capture_output=True, text=True).stdout
    print(f"the C++ program ({program.relative_to(REPO)} --bench {runs}):")
    print(out.rstrip())
    # The two builds of the core, interleaved so that both see the same load: the C++
    # program's median CPU time per run of the preset (`--cpu-runs`: after a warm-up run,
    # each run timed from the scenario in to the result out, start-up excluded) against the
    # same runs of the extension's `_core.run_scenario` in this process, and against
    # `qsscontrol.run` end to end (the Python side's conversions included); a ratio per pair.
    scenario = qc.paper_scenario()
    core = core_scenario(scenario, "scenario")
    cpp_ms, ext_ms, py_ms = [], [], []
    for _ in range(runs):
        out = subprocess.run([str(program), "--cpu-runs", "5"], check=True, capture_output=True, text=True).stdout
        cpp_ms.append(float(out.split()[-1]))
        ext_ms.append(1e3 * median_cpu(lambda: _core.run_scenario(core, 0), 5))
        py_ms.append(1e3 * median_cpu(lambda: qc.run(scenario), 5))
    ext_ratio = [e / c for e, c in zip(ext_ms, cpp_ms)]
    py_ratio = [p / c for p, c in zip(py_ms, cpp_ms)]
    print(f"paper, interleaved ({runs} x 5 runs each, CPU time per run, median): the C++ program "
          f"{statistics.median(cpp_ms):.2f} ms, the extension's core {statistics.median(ext_ms):.2f} ms, "
          f"qsscontrol.run {statistics.median(py_ms):.2f} ms")
    print(f"  extension / program {statistics.median(ext_ratio):.3f} ({min(ext_ratio):.3f}..{max(ext_ratio):.3f}); "
          f"qsscontrol.run / program {statistics.median(py_ratio):.3f} ({min(py_ratio):.3f}..{max(py_ratio):.3f})")


def median_cpu(call: Any, runs: int) -> float:
    """Median CPU seconds of `call` over `runs` calls, after one untimed call (as --cpu-runs)."""
    call()
    times = []
    for _ in range(runs):
        started = time.process_time()
        call()
        times.append(time.process_time() - started)
    return statistics.median(times)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 9, python_only="--python-only" in sys.argv)
