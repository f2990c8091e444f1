"""Sweep throughput: runs per second serially, with 2 local processes and on a 2-worker Dask
LocalCluster, the same spec in one run; and the per-run overhead of the Dask path.

    .venv/bin/python bench/bench_sweep.py [--runs 120]

Each sweep is timed end to end as `qc.sweep` does it (every run's scenario planned and
checked, the runs, their metrics, the Parquet batches), into a fresh folder. The process pool
is started inside the timed call (as `qsscontrol sweep --workers 2` does); the Dask cluster is
started before (a cluster is normally up already) and its workers have imported qsscontrol.
The overhead of the Dask path is measured on very short runs (t_end = 1 s) with one task per
run on a 1-worker cluster against the serial loop: (T_dask - T_serial) / runs.
The machine's load average is printed before and after: other work on the cores moves every
figure here.
"""

from __future__ import annotations

import argparse
import logging
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import qsscontrol as qc
from qsscontrol.sweep_spec import SweepSpec, plan

# The paper's manoeuvre (300 s), the quantum and the horizon floor drawn near the preset so
# that every run costs about the same.
PAPER_SPEC = """
base = "paper"
seed = 1
runs = {runs}
[random]
"quantum.dq_rel" = {{ distribution = "log_uniform", low = 8e-4, high = 1.25e-3 }}
"horizon.length" = {{ distribution = "uniform", low = 1.75, high = 1.9 }}
"""
SHORT_SPEC = """
base = "paper"
seed = 1
runs = {runs}
[set]
t_end = 1.0
[random]
"horizon.length" = {{ distribution = "uniform", low = 1.75, high = 1.9 }}
"""


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"{one:.2f} / {five:.2f} / {fifteen:.2f} (1 / 5 / 15 min) on {os.cpu_count()} cores"


def timed(spec: SweepSpec, folder: Path, **kwargs: Any) -> tuple[float, Any]:
    started = time.perf_counter()
    frame = qc.sweep(spec, out=folder, **kwargs)
    return time.perf_counter() - started, frame


def numeric_bits(frame: object) -> dict[str, np.ndarray]:
    return {c: frame[c].to_numpy().view(np.int64) for c in frame.columns  # type: ignore[attr-defined,index]
            if not c.startswith("timing.") and frame[c].dtype.kind in "fiu"}  # type: ignore[index]


def main() -> None:
    from distributed import Client, LocalCluster

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100, help="runs of the paper's manoeuvre per sweep")
    parser.add_argument("--rounds", type=int, default=3, help="sweeps per backend, in turn; the best counts")
    parser.add_argument("--short-runs", type=int, default=300, help="1 s runs for the Dask overhead")
    args = parser.parse_args()
    spec = SweepSpec.from_toml_string(PAPER_SPEC.format(runs=args.runs), "bench")
    short = SweepSpec.from_toml_string(SHORT_SPEC.format(runs=args.short_runs), "bench-short")
    print(f"load before: {load()}")
    qc.run(qc.paper_scenario())  # warm-up: page in the code

    with tempfile.TemporaryDirectory() as tmp, \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                         silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        root = Path(tmp)
        client.run(lambda: __import__("qsscontrol.sweep"))
        # Rounds in turn, the best of each backend: load from other work on the machine comes and
        # goes, and it only ever slows a sweep down.
        times: dict[str, list[float]] = {"serial": [], "processes": [], "dask": []}
        tables: dict[str, object] = {}
        for k in range(args.rounds):
            for name, kwargs in (("serial", {}), ("processes", {"workers": 2}), ("dask", {"client": client})):
                seconds, tables[name] = timed(spec, root / f"{name}-{k}", **kwargs)
                times[name].append(seconds)
        for name in ("processes", "dask"):
            expected, got = numeric_bits(tables["serial"]), numeric_bits(tables[name])
            if expected.keys() != got.keys() or not all(np.array_equal(a, got[c]) for c, a in expected.items()):
                raise SystemExit(f"the {name} table differs from the serial one")
        core_s = float(tables["serial"]["timing.wall_time_s"].sum())  # type: ignore[index]
        started = time.perf_counter()
        plan(spec)  # the part every backend does serially, in the driver, before the first run
        plan_s = time.perf_counter() - started
    serial_s, processes_s, dask_s = (min(times[name]) for name in ("serial", "processes", "dask"))

    with tempfile.TemporaryDirectory() as tmp, \
            LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                         silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        root = Path(tmp)
        client.run(lambda: __import__("qsscontrol.sweep"))
        short_serial, short_dask = [], []
        for k in range(args.rounds):
            short_serial.append(timed(short, root / f"serial-{k}", batch_size=1)[0])
            short_dask.append(timed(short, root / f"dask-{k}", client=client, batch_size=1)[0])
    short_serial_s, short_dask_s = min(short_serial), min(short_dask)

    n = args.runs
    print(f"\n{n} runs of the paper's manoeuvre (300 s simulated each), the same spec on every backend, "
          f"best of {args.rounds} rounds")
    print(f"{'backend':30s}{'wall [s]':>10s}{'runs/s':>10s}{'x serial':>10s}")
    for name, seconds in (("serial", serial_s), ("2 processes", processes_s), ("Dask LocalCluster, 2 workers", dask_s)):
        print(f"{name:30s}{seconds:10.2f}{n / seconds:10.1f}{serial_s / seconds:10.2f}")
    print(f"serial, last round: the core's own time is {core_s:.2f} s ({1e3 * core_s / n:.1f} ms per run; the rest "
          "of the wall time: planning and checking every run, reading the scenario, metrics, Parquet)")
    print(f"planning and checking every run (serial, in the driver, on every backend): {plan_s:.2f} s, "
          f"{1e3 * plan_s / n:.1f} ms per run")
    for name, seconds in (("2 processes", processes_s), ("Dask, 2 workers", dask_s)):
        ratio = serial_s / seconds
        print(f"{name} reach 1.8x serial: {'yes' if ratio >= 1.8 else 'no'} ({ratio:.2f}x)")
    per_run = (short_dask_s - short_serial_s) / args.short_runs
    print("all rounds [s]: " + "; ".join(f"{k} " + ", ".join(f"{t:.2f}" for t in v) for k, v in times.items()))
    print(f"Dask path overhead: {1e3 * per_run:.2f} ms per run (one task per run, {args.short_runs} runs of 1 s "
          f"simulated on a 1-worker cluster: {short_dask_s:.2f} s against {short_serial_s:.2f} s serially)")
    print("tables: processes and Dask equal to serial bit for bit (timing columns aside)")
    print(f"load after: {load()}")


if __name__ == "__main__":
    main()
