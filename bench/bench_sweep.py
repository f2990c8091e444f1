"""Sweep throughput: runs per second serially, with 2 local processes, 2 threads and on a
2-worker Dask LocalCluster, the same spec in one run; and the per-run overhead of the Dask path.

    .venv/bin/python bench/bench_sweep.py [--runs 100] [--rounds 3] [--budget 240]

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
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import qsscontrol as qc
from qsscontrol.studies.sweep_spec import SweepSpec, plan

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


def machine_busy_seconds() -> float:
    """CPU seconds all cores of the machine have been busy (anyone's work, and time stolen by
    the hypervisor), from /proc/stat."""
    fields = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    user, nice, system, _idle, _iowait, irq, softirq, steal = fields[:8]
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


class ProcessTreeCpu:
    """CPU seconds of this process and of every process below it (pool workers forked by a fork
    server are grandchildren that the kernel's child accounting never sees; LocalCluster
    workers are children): sampled every 20 ms, the last sample of each process counts."""

    def __init__(self) -> None:
        import psutil

        self.root = psutil.Process()
        self.last: dict[int, float] = {}
        self.start: dict[int, float] = {}
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.sample_until_stopped, daemon=True)

    def sample(self) -> None:
        import psutil

        for process in [self.root, *self.root.children(recursive=True)]:
            try:
                times = process.cpu_times()
            except psutil.Error:
                continue  # gone between the listing and the reading
            self.last[process.pid] = float(times.user + times.system)

    def sample_until_stopped(self) -> None:
        while not self.stop.wait(0.02):
            self.sample()

    def __enter__(self) -> ProcessTreeCpu:
        self.sample()
        self.start = dict(self.last)
        self.thread.start()
        return self

    def __exit__(self, *_exc: object) -> None:
        self.stop.set()
        self.thread.join()
        self.sample()

    @property
    def seconds(self) -> float:
        return sum(cpu - self.start.get(pid, 0.0) for pid, cpu in self.last.items())


@dataclass
class Sweep:
    wall_s: float
    others: float  # the share of the machine's cores that other work took meanwhile (0 .. 1)
    frame: Any


def timed(spec: SweepSpec, folder: Path, **kwargs: Any) -> Sweep:
    busy = machine_busy_seconds()
    with ProcessTreeCpu() as ours:
        started = time.perf_counter()
        frame = qc.sweep(spec, out=folder, **kwargs)
        wall = time.perf_counter() - started
    others = (machine_busy_seconds() - busy - ours.seconds) / ((os.cpu_count() or 1) * wall)
    return Sweep(wall, min(1.0, max(0.0, others)), frame)


def numeric_bits(frame: object) -> dict[str, np.ndarray]:
    return {c: frame[c].to_numpy().view(np.int64) for c in frame.columns  # type: ignore[attr-defined,index]
            if not c.startswith("timing.") and frame[c].dtype.kind in "fiu"}  # type: ignore[index]


def best(sweeps: list[Sweep], quiet: float) -> Sweep:
    """The fastest of the quiet rounds (others took less than `quiet` of the cores), else of all."""
    calm = [sweep for sweep in sweeps if sweep.others < quiet]
    return min(calm or sweeps, key=lambda sweep: sweep.wall_s)


def main() -> None:
    from distributed import Client, LocalCluster

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100, help="runs of the paper's manoeuvre per sweep")
    parser.add_argument("--rounds", type=int, default=3, help="rounds at least (a round: each backend once, in turn)")
    parser.add_argument("--budget", type=float, default=240.0,
                        help="more rounds until every backend had a quiet one, within this many seconds")
    parser.add_argument("--quiet", type=float, default=0.05, help="a quiet round: others took less than this share")
    parser.add_argument("--short-runs", type=int, default=300, help="1 s runs for the Dask overhead")
    args = parser.parse_args()
    spec = SweepSpec.from_toml_string(PAPER_SPEC.format(runs=args.runs), "bench")
    short = SweepSpec.from_toml_string(SHORT_SPEC.format(runs=args.short_runs), "bench-short")
    print(f"load before: {load()}")
    qc.run(qc.paper_scenario())  # page in the code
    names = ("serial", "processes", "threads", "dask")

    with tempfile.TemporaryDirectory() as tmp, \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                         silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        root = Path(tmp)
        client.run(lambda: __import__("qsscontrol.studies.sweeps"))
        timed(short, root / "warm-up")  # imports pyarrow and pandas, which the first sweep would pay for
        # Rounds in turn: load from other work on the machine comes and goes, and it only ever
        # slows a sweep down; each sweep measures how much of the cores others took meanwhile.
        sweeps: dict[str, list[Sweep]] = {name: [] for name in names}
        began = time.monotonic()
        k = 0
        while k < args.rounds or (time.monotonic() - began < args.budget
                                  and not all(any(x.others < args.quiet for x in sweeps[n]) for n in names)):
            for name, kwargs in (("serial", {}), ("processes", {"workers": 2}),
                                 ("threads", {"workers": 2, "backend": "threads"}), ("dask", {"client": client})):
                sweeps[name].append(timed(spec, root / f"{name}-{k}", **kwargs))
            k += 1
        serial_table = sweeps["serial"][-1].frame
        for name in ("processes", "threads", "dask"):
            expected, got = numeric_bits(serial_table), numeric_bits(sweeps[name][-1].frame)
            if expected.keys() != got.keys() or not all(np.array_equal(a, got[c]) for c, a in expected.items()):
                raise SystemExit(f"the {name} table differs from the serial one")
        started = time.perf_counter()
        plan(spec)  # the part every backend does serially, in the driver, before the first run
        plan_s = time.perf_counter() - started

    with tempfile.TemporaryDirectory() as tmp, \
            LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                         silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        root = Path(tmp)
        client.run(lambda: __import__("qsscontrol.studies.sweeps"))
        timed(short, root / "warm-up", client=client)
        short_serial, short_dask = [], []
        for j in range(args.rounds):
            short_serial.append(timed(short, root / f"serial-{j}", batch_size=1))
            short_dask.append(timed(short, root / f"dask-{j}", client=client, batch_size=1))
    short_serial_best, short_dask_best = best(short_serial, args.quiet), best(short_dask, args.quiet)

    n = args.runs
    chosen = {name: best(sweeps[name], args.quiet) for name in names}
    serial = chosen["serial"]
    print(f"\n{n} runs of the paper's manoeuvre (300 s simulated each), the same spec on every backend; "
          f"{k} rounds, the best quiet one of each (others < {100 * args.quiet:.0f} % of the cores)")
    print(f"{'backend':30s}{'wall [s]':>10s}{'runs/s':>10s}{'x serial':>10s}{'others':>9s}")
    labels = {"serial": "serial", "processes": "2 processes", "threads": "2 threads",
              "dask": "Dask LocalCluster, 2 workers"}
    for name in names:
        x = chosen[name]
        print(f"{labels[name]:30s}{x.wall_s:10.2f}{n / x.wall_s:10.1f}{serial.wall_s / x.wall_s:10.2f}"
              f"{100 * x.others:8.0f}%")
    core_s = float(serial.frame["timing.wall_time_s"].sum())
    print(f"serial: the core's own time is {core_s:.2f} s ({1e3 * core_s / n:.1f} ms per run; the rest of the wall "
          "time: planning and checking every run, reading the scenario, metrics, Parquet)")
    print(f"planning and checking every run (serial, in the driver, on every backend): {plan_s:.2f} s, "
          f"{1e3 * plan_s / n:.1f} ms per run")
    all_quiet = all(chosen[name].others < args.quiet for name in names)
    for name in ("processes", "threads", "dask"):
        ratio = serial.wall_s / chosen[name].wall_s
        verdict = "yes" if ratio >= 1.8 else "no"
        print(f"{labels[name]} reach 1.8x serial: {verdict} ({ratio:.2f}x)"
              + ("" if all_quiet else " (not all rounds compared were quiet: see 'others')"))
    print("all rounds, wall [s] (others' share): " + "; ".join(
        f"{name} " + ", ".join(f"{x.wall_s:.2f} ({100 * x.others:.0f}%)" for x in sweeps[name]) for name in names))
    per_run = (short_dask_best.wall_s - short_serial_best.wall_s) / args.short_runs
    print(f"Dask path overhead: {1e3 * per_run:.2f} ms per run (one task per run, {args.short_runs} runs of 1 s "
          f"simulated on a 1-worker cluster: {short_dask_best.wall_s:.2f} s against {short_serial_best.wall_s:.2f} s "
          f"serially; others {100 * short_dask_best.others:.0f} % / {100 * short_serial_best.others:.0f} %)")
    print("tables: processes, threads and Dask equal to serial bit for bit (timing columns aside)")
    print(f"load after: {load()}")


if __name__ == "__main__":
    main()
