"""Sweeps and Monte Carlo studies: many runs of one spec, serially, on local processes or on Dask.

`sweep(spec, out=DIR)` builds and validates every run's scenario (`sweep_spec.plan`), then
computes the runs not yet in DIR and writes each completed batch of rows as one Parquet file
in DIR/runs/ (written under a temporary name, then renamed: a file there is always whole).
A stopped sweep keeps what finished; the same call again computes only the missing runs.
DIR/sweep.json holds the spec and a fingerprint of every run's scenario, so a rerun with a
different spec is refused instead of mixing two studies in one table.

What goes to a worker is small and picklable: the run's index, seed and resolved scenario
TOML text; what comes back is one row of plain numbers and strings (`run_row`). The table
therefore does not depend on the backend, the number of workers or the order of completion
(only the `timing.*` columns, which measure the machine, differ between two sweeps).

`qsscontrol.sweep` is this module's `sweep` function; the module's other names are imported from
here (`from qsscontrol.studies.sweeps import load_sweep`).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import _core
from .sweep_spec import PlannedRun, SweepPlan, SweepSpec, SweepSpecError, dumps_document, plan

if TYPE_CHECKING:
    import pandas

FORMAT = "qsscontrol-sweep"
FORMAT_VERSION = 1
STATUSES = ("ok", "failed", "envelope_violated")
BACKENDS = ("serial", "processes", "threads", "dask")
# Stats keys a run may carry when it left its operating envelope (a later feature); absent = none.
ENVELOPE_KEYS = ("envelope_violation", "envelope_violations")
# Columns that measure the machine, not the run: the only ones two equal sweeps may differ in.
TIMING_PREFIX = "timing."
INTEGER_COLUMNS = ("index", "seed", "control_calculations", "events", "integrator_events", "input_events",
                   "f_evaluations")
Task = tuple[int, int, str]  # index, seed, scenario TOML


# ------------------------------------------------------------------------------ one run


def run_row(index: int, seed: int, scenario_toml: str, save_series: bool = False) -> dict[str, Any]:
    """Runs one scenario and returns its row: status, error text, metrics (and series bytes).

    Any exception of the run or of its analysis makes a "failed" row with the error's text:
    one bad case never stops the sweep. KeyboardInterrupt (Ctrl-C) is no failure and passes.
    """
    row: dict[str, Any] = {"index": index, "seed": seed}
    try:
        from ..runner import run
        from ..scenario.scenario import loads_scenario

        scenario = loads_scenario(scenario_toml, f"run {index}")
        result = run(scenario)
        row.update(run_metrics(result))
        violation = next((result.stats[k] for k in ENVELOPE_KEYS if result.stats.get(k)), None)
        row["status"] = "envelope_violated" if violation else "ok"
        row["envelope"] = _text(violation) if violation else None
        row["error"] = None
        if save_series:
            row["_series"] = _series_bytes(result)
    except Exception as error:  # noqa: BLE001 - a failed run is a result, recorded with its text
        row = {"index": index, "seed": seed, "status": "failed", "envelope": None,
               "error": f"{type(error).__name__}: {' '.join(str(error).split())}"}
    return row


def run_batch(tasks: Sequence[Task], save_series: bool = False) -> list[dict[str, Any]]:
    """The unit of work sent to a worker: a few runs, one row each."""
    return [run_row(index, seed, text, save_series) for index, seed, text in tasks]


def run_metrics(result: Any) -> dict[str, Any]:
    """The figures of merit of one run (qsscontrol.results.analysis), flat, by column name."""
    from ..results.analysis import actuator_usage, control_update_stats, term_response

    row: dict[str, Any] = {}
    for label in result.reference_labels:
        term = term_response(result, label)
        row[f"iae.{label}"] = term.iae
        row[f"overshoot.{label}"] = term.overshoot
        row[f"settling_time.{label}"] = term.settling_time
        row[f"final_error.{label}"] = term.final_error
    for name, usage in actuator_usage(result).items():
        row[f"travel.{name}"] = usage.travel
        row[f"time_at_limit.{name}"] = usage.time_at_limit
    updates = control_update_stats(result)
    row["update_rate_hz"] = updates["mean_update_rate_hz"]
    row["max_local_update_rate_hz"] = updates["max_local_update_rate_hz"]
    row["tau_median_s"] = updates["tau_median_s"]
    for key in ("control_calculations", "events", "f_evaluations"):
        row[key] = int(result.stats[key])
    row["timing.wall_time_s"] = float(result.stats["wall_time_s"])
    row["timing.real_time_factor"] = float(result.stats["real_time_factor"])
    # The run's verdict by its scenario's [outcome] bands (RunResult.outcome).
    outcome = result.outcome()
    row["settled"] = bool(all(t.settled for t in outcome.terms))
    for name in outcome.objectives:
        row[f"settled.{name}"] = outcome.settled(name)
    for t in outcome.terms:
        row[f"late_error.{t.label}"] = t.late_error
    return row


def _text(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value, default=str)


def _series_bytes(result: Any) -> dict[str, bytes]:
    """The run's RunResult files as bytes: a remote worker need not share the driver's disk."""
    with tempfile.TemporaryDirectory() as folder:
        npz, summary = result.save(Path(folder) / "result")
        return {"npz": npz.read_bytes(), "json": summary.read_bytes()}


# ------------------------------------------------------------------------------ the folder


class SweepFolder:
    """DIR/sweep.json (spec, fingerprint), DIR/spec.toml, DIR/runs/part-*.parquet, DIR/series/."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.runs = self.path / "runs"
        self.series = self.path / "series"
        self.meta_path = self.path / "sweep.json"

    def exists(self) -> bool:
        return self.meta_path.is_file()

    def meta(self) -> dict[str, Any]:
        try:
            meta = json.loads(self.meta_path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
            raise ValueError(f"{self.meta_path}: not a qsscontrol sweep ({error})") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            raise ValueError(f"{self.meta_path}: not a qsscontrol sweep (format {meta.get('format') if isinstance(meta, dict) else None!r})")
        if int(meta.get("format_version", 0)) > FORMAT_VERSION:
            raise ValueError(f"{self.meta_path}: written by a newer qsscontrol (format {meta['format_version']})")
        return meta

    def claim(self, sweep_plan: SweepPlan, spec_text: str | None) -> None:
        """Starts a new folder for this plan, or checks that an existing one holds the same sweep."""
        spec = sweep_plan.spec
        if self.exists():
            meta = self.meta()
            if meta.get("fingerprint") != sweep_plan.fingerprint:
                raise SweepSpecError(spec.source, None, f"{self.path} holds another sweep "
                                     f"({_difference(meta.get('spec', {}), spec.to_dict())}); give another output "
                                     f"folder, or delete {self.path} to start over")
            return
        if self.path.exists() and any(self.path.iterdir()):
            raise SweepSpecError(spec.source, None, f"{self.path} exists and is no sweep folder (no sweep.json); "
                                                    "give an empty or new output folder")
        self.runs.mkdir(parents=True, exist_ok=True)
        meta = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "fingerprint": sweep_plan.fingerprint,
            "total_runs": len(sweep_plan.runs),
            "varied_keys": spec.varied_keys,
            "column_types": sweep_plan.column_types,
            "spec": spec.to_dict(),
            "spec_source": spec.source,
        }
        text = spec_text if spec_text is not None else dumps_document(spec.to_dict())
        _atomic_write(self.path / "spec.toml", text.encode("utf-8"))
        (self.path / "base_scenario.toml").write_text(sweep_plan.base_toml, encoding="utf-8")
        # sweep.json last: its presence is what marks the folder as a sweep.
        _atomic_write(self.meta_path, (json.dumps(meta, indent=2) + "\n").encode("utf-8"))

    def part_files(self) -> list[Path]:
        return sorted(self.runs.glob("part-*.parquet"))

    def done(self) -> set[int]:
        import pyarrow.parquet as pq

        indices: set[int] = set()
        for part in self.part_files():
            indices.update(pq.read_table(part, columns=["index"]).column("index").to_pylist())
        return indices

    def write_batch(self, rows: list[dict[str, Any]], column_types: dict[str, str]) -> tuple[Path, Any]:
        """One Parquet file for the rows of a completed batch, renamed into place when whole.

        Returns the file and the batch as a pyarrow Table (what the file holds), so that the
        caller need not read back what it has just written.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        for row in rows:
            series = row.pop("_series", None)
            if series is not None:
                self.series.mkdir(parents=True, exist_ok=True)
                stem = f"run-{row['index']:08d}"
                _atomic_write(self.series / f"{stem}.npz", series["npz"])
                # The JSON names its arrays file; keep that name right after the rename.
                summary = json.loads(series["json"])
                summary["arrays"] = f"{stem}.npz"
                _atomic_write(self.series / f"{stem}.json", (json.dumps(summary, indent=2) + "\n").encode())
        names: list[str] = []
        for row in rows:
            names += [k for k in row if k not in names]
        fields = [pa.field(name, _arrow_type(name, column_types)) for name in names]
        table = pa.Table.from_pylist(rows, schema=pa.schema(fields))
        first, last = min(r["index"] for r in rows), max(r["index"] for r in rows)
        target = self.runs / f"part-{first:08d}-{last:08d}.parquet"
        temporary = self.runs / f".{target.name}.{os.getpid()}.tmp"  # pyarrow datasets skip dot files
        pq.write_table(table, temporary)
        os.replace(temporary, target)
        return target, table

    def table(self, written: dict[str, Any] | None = None) -> pandas.DataFrame:
        """Every stored row, sorted by index (one file per batch, their columns united).

        `written` maps part file names to the Tables this process wrote there (not read again).
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        written = written or {}
        parts = [written[p.name] if p.name in written else pq.read_table(p) for p in self.part_files()]
        if not parts:
            import pandas

            return pandas.DataFrame(columns=["index", "seed", "status", "error"])
        frame = pa.concat_tables(parts, promote_options="default").to_pandas()
        front = ["index", "seed", *self.meta().get("varied_keys", []), "status", "error", "envelope"]
        order = [c for c in front if c in frame.columns] + [c for c in frame.columns if c not in front]
        return frame[order].sort_values("index", kind="stable").reset_index(drop=True)


def _arrow_type(name: str, column_types: dict[str, str]) -> Any:
    import pyarrow as pa

    if name in column_types:
        return {"float": pa.float64(), "int": pa.int64(), "bool": pa.bool_(), "str": pa.string()}[column_types[name]]
    if name in INTEGER_COLUMNS:
        return pa.int64()
    if name in ("status", "error", "envelope"):
        return pa.string()
    return pa.float64()


def _atomic_write(path: Path, data: bytes) -> None:
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    temporary.write_bytes(data)
    os.replace(temporary, path)


def _difference(stored: dict[str, Any], now: dict[str, Any]) -> str:
    for key in sorted(set(stored) | set(now)):
        if stored.get(key) != now.get(key):
            return f"{key} was {json.dumps(stored.get(key))}, now {json.dumps(now.get(key))}"
    return "same spec, but the base scenario's contents differ"


def is_sweep_folder(path: str | Path) -> bool:
    return SweepFolder(path).exists()


def load_sweep(path: str | Path) -> pandas.DataFrame:
    """The table of a sweep folder (what `sweep` returns), sorted by index."""
    folder = SweepFolder(path)
    if not folder.exists():
        raise ValueError(f"no sweep at {path}: expected {folder.meta_path} (as `qsscontrol sweep` writes it)")
    return folder.table()


# ------------------------------------------------------------------------------ backends


@dataclass
class SweepProgress:
    """Where a sweep stands, after each completed batch."""

    done: int  # runs stored, including those of earlier calls
    failed: int  # of them, failed
    total: int
    computed: int  # runs computed by this call
    elapsed_s: float


ProgressCallback = Callable[[SweepProgress], None]
Completed = Iterator[tuple[list[Task], list[dict[str, Any]]]]


def _serial(batches: list[list[Task]], save_series: bool) -> Completed:
    for batch in batches:
        yield batch, run_batch(batch, save_series)


@contextmanager
def _process_pool(workers: int) -> Iterator[Any]:
    """A pool of `workers` processes, already starting (and importing qsscontrol).

    Not forked from the driver, which may hold threads (a progress bar, a Dask client): forked
    from a fork server that has imported qsscontrol once (where there is one; else spawned,
    each importing it). The workers leave Ctrl-C to the driver, which stops them once it has
    kept what finished.
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    context: Any
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["qsscontrol.studies.sweeps", "qsscontrol.runner", "qsscontrol.results.analysis"])
    else:
        context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_start_worker)
    for _ in range(workers):  # start them now: they import while the driver plans the runs
        pool.submit(_start_worker)
    try:
        yield pool
    except BaseException:
        # Interrupted, a bad spec, or the progress callback raised: runs going on are not waited for.
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        raise
    pool.shutdown(wait=True)


@contextmanager
def _thread_pool(workers: int) -> Iterator[Any]:
    """Threads in the driver: the core releases the GIL while it runs (the reading of the
    scenario, the metrics and the Parquet batches hold it)."""
    from concurrent.futures import ThreadPoolExecutor

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="qsscontrol-sweep")
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)  # the runs going on end by themselves
        raise
    pool.shutdown(wait=True)


def _processes(batches: list[list[Task]], save_series: bool, pool: Any) -> Completed:
    """Batches on a concurrent.futures pool: processes, or threads (the core releases the GIL)."""
    from concurrent.futures import as_completed
    from concurrent.futures.process import BrokenProcessPool

    futures = {pool.submit(run_batch, batch, save_series): batch for batch in batches}
    for future in as_completed(futures):
        try:
            rows = future.result()
        except BrokenProcessPool:
            raise RuntimeError("a worker process died (killed, or out of memory); the runs that finished are "
                               "kept: run the sweep again to compute the rest") from None
        yield futures[future], rows


def _start_worker() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from .. import runner  # noqa: F401 - imported once, before the first task
    from ..scenario import files as scenario_files  # noqa: F401


def _dask(batches: list[list[Task]], save_series: bool, client: Any) -> Completed:
    from distributed import as_completed

    # pure=False: the same task twice is two runs; Dask reruns a task whose worker died.
    futures = [client.submit(run_batch, batch, save_series, pure=False) for batch in batches]
    where = {future.key: batch for future, batch in zip(futures, batches)}
    try:
        for future in as_completed(futures):
            yield where[future.key], future.result()
    finally:
        client.cancel([f for f in futures if not f.done()])


@contextmanager
def _dask_client(client: Any, scheduler: str | None, workers: int | None) -> Iterator[Any]:
    """The given client; one connected to `scheduler`; or a LocalCluster of `workers` processes."""
    if client is not None:
        yield client
        return
    from distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler, timeout="20s") as connected:
            yield connected
        return
    with LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as local:
        yield local


# ------------------------------------------------------------------------------ the sweep


def sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    workers: int | None = None,
    client: Any = None,
    scheduler: str | None = None,
    backend: str | None = None,
    progress: ProgressCallback | None = None,
    save_series: bool = False,
    batch_size: int | None = None,
) -> pandas.DataFrame:
    """Runs every run of `spec` not yet stored in `out`; returns the whole table, sorted by index.

    Backends: serial (workers None or 1), local processes (workers N > 1), threads
    (backend="threads": the core releases the GIL), Dask: a `distributed.Client` (`client`),
    a scheduler address (`scheduler`, "tcp://HOST:8786"), or backend="dask" alone for a
    LocalCluster of `workers` processes. `progress` is called
    after every stored batch; an exception it raises (KeyboardInterrupt) stops the sweep with
    that batch kept. With `save_series`, DIR/series/run-NNNNNNNN.npz/.json hold each run's
    RunResult (`RunResult.load` reads them). The frame's attrs["computed"] is the number of
    runs this call computed.
    """
    spec_text = None
    if not isinstance(spec, SweepSpec):
        spec_text = Path(spec).read_text(encoding="utf-8") if Path(spec).is_file() else None
        spec = SweepSpec.from_toml(spec)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise ValueError(f"batch_size must be a positive integer, got {batch_size!r}")
    if backend is None:
        backend = "dask" if (client is not None or scheduler is not None) else "processes" if (workers or 1) > 1 else "serial"
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(map(repr, BACKENDS))}, got {backend!r}")

    with contextlib.ExitStack() as resources:
        pool = client_ = None
        parallel = 1
        if backend == "processes":
            parallel = workers or os.cpu_count() or 1
            pool = resources.enter_context(_process_pool(parallel))
        elif backend == "threads":
            parallel = workers or os.cpu_count() or 1
            pool = resources.enter_context(_thread_pool(parallel))
        elif backend == "dask":
            client_ = resources.enter_context(_dask_client(client, scheduler, workers))
            parallel = max(1, len(client_.scheduler_info()["workers"]))
        return _sweep(spec, spec_text, Path(out), backend, pool, client_, parallel, progress, save_series, batch_size)


def _sweep(spec: SweepSpec, spec_text: str | None, out: Path, backend: str, pool: Any, client: Any, parallel: int,
           progress: ProgressCallback | None, save_series: bool, batch_size: int | None) -> pandas.DataFrame:
    sweep_plan = plan(spec)  # every scenario built and checked: a bad key stops here
    folder = SweepFolder(out)
    folder.claim(sweep_plan, spec_text)
    done = folder.done()
    missing = [run for run in sweep_plan.runs if run.index not in done]
    failed = _count_failed(folder) if done else 0
    # Small enough that the workers finish together (the last batches balance the load) and a
    # stop loses little; large enough that one task's overhead and one file per batch stay small.
    size = batch_size or max(1, min(32, math.ceil(len(missing) / (12 * parallel))))
    batches = [[_task(r) for r in missing[k:k + size]] for k in range(0, len(missing), size)]

    started = time.perf_counter()
    computed = 0
    written: dict[str, Any] = {}  # part file name -> the Table written there

    by_index = {r.index: r for r in missing}

    def store(completed: Completed) -> None:
        nonlocal computed, failed
        for batch, rows in completed:
            for row in rows:
                row.update(by_index[row["index"]].values)
            part, table = folder.write_batch(rows, sweep_plan.column_types)
            written[part.name] = table
            computed += len(batch)
            failed += sum(row["status"] == "failed" for row in rows)
            if progress is not None:
                progress(SweepProgress(len(done) + computed, failed, len(sweep_plan.runs), computed,
                                       time.perf_counter() - started))

    if progress is not None:
        progress(SweepProgress(len(done), failed, len(sweep_plan.runs), 0, 0.0))
    if batches:
        if backend == "serial":
            store(_serial(batches, save_series))
        elif backend in ("processes", "threads"):
            store(_processes(batches, save_series, pool))
        else:
            store(_dask(batches, save_series, client))
    frame = folder.table(written)
    frame.attrs["computed"] = computed
    return frame


def _task(run: PlannedRun) -> Task:
    return (run.index, run.seed, run.scenario_toml)


def _count_failed(folder: SweepFolder) -> int:
    import pyarrow.parquet as pq

    return sum(pq.read_table(p, columns=["status"]).column("status").to_pylist().count("failed")
               for p in folder.part_files())


# ------------------------------------------------------------------------------ command line


def add_sweep_command(commands: Any) -> None:
    """Registers `qsscontrol sweep` on the CLI's subparsers."""
    p = commands.add_parser(
        "sweep", help="run a sweep or Monte Carlo study (a spec .toml) into a Parquet table",
        description="Runs every run of a sweep spec (see sweeps/*.toml) and writes one row per run (index, seed, "
                    "varied keys, status, metrics) to DIR/runs/*.parquet as batches finish. Run the same command "
                    "again to compute only the runs that are missing (after Ctrl-C, say).")
    p.add_argument("spec", help="a sweep spec .toml file")
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/sweep-NAME, NAME the spec's)")
    p.add_argument("--workers", type=int, metavar="N", help="local processes (default 1: serial); with "
                                                           "--backend dask, the LocalCluster's workers")
    p.add_argument("--scheduler", metavar="ADDR", help="a Dask scheduler, tcp://HOST:8786 (started with `dask scheduler`)")
    p.add_argument("--backend", choices=BACKENDS, help="threads: the core releases the GIL; default: dask with --scheduler, "
                                                                              "processes with --workers > 1, else serial")
    p.add_argument("--series", action="store_true", help="also keep each run's time series (DIR/series/*.npz)")
    p.add_argument("--batch-size", type=int, metavar="N", help="runs per stored batch (default: automatic)")
    p.set_defaults(handler=cmd_sweep)


def cmd_sweep(args: Any) -> int:
    from ..progress import interactive

    spec_path = Path(args.spec)
    if not spec_path.is_file():
        raise ValueError(f"no sweep spec {args.spec!r}: {'no such file' if not spec_path.exists() else 'not a file'}")
    spec = SweepSpec.from_toml(spec_path)
    out = Path(args.out) if args.out else Path("out") / f"sweep-{spec_path.stem}"
    backend = args.backend
    if backend == "dask" and args.scheduler is None and args.workers is None:
        args.workers = os.cpu_count() or 1
    seen: list[SweepProgress] = []
    with _progress_bar(interactive()) as bar:
        def report(state: SweepProgress) -> None:
            seen.append(state)
            if bar is not None:
                bar(state)

        try:
            frame = sweep(spec_path, out, workers=args.workers, scheduler=args.scheduler, backend=backend,
                          progress=report, save_series=args.series, batch_size=args.batch_size)
        except KeyboardInterrupt:
            kept = seen[-1].done if seen else "the earlier"
            print(f"qsscontrol sweep: stopped; {kept} runs are kept in {out}: run the same command to compute the rest",
                  file=sys.stderr)
            raise
    counts = frame["status"].value_counts()
    print(f"{spec_path.stem}: {len(frame)} runs ({frame.attrs['computed']} computed now): "
          + ", ".join(f"{counts.get(s, 0)} {s}" for s in STATUSES))
    print(f"table: {out / 'runs'} (qsscontrol.load_sweep or one Parquet file per batch); "
          f"figures: qsscontrol plot {out} --out {out / 'figures'}")
    return 0


@contextmanager
def _progress_bar(enabled: bool) -> Iterator[ProgressCallback | None]:
    """tqdm over runs (done, failed, rate, time left); nothing when not on a terminal.

    The bar starts at the sweep's first report, with the runs of earlier calls as its initial
    count, so that its rate and time left count this call's runs only.
    """
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    bars: list[Any] = []

    def update(state: SweepProgress) -> None:
        if not bars:
            bars.append(tqdm(total=state.total, initial=state.done - state.computed, desc="sweep", unit="run",
                             file=sys.stderr, dynamic_ncols=True, postfix=f"{state.failed} failed"))
        bar = bars[0]
        bar.set_postfix_str(f"{state.failed} failed", refresh=False)
        bar.update(state.done - bar.n)

    try:
        yield update
    finally:
        for bar in bars:
            bar.close()


# ------------------------------------------------------------------------------ figures


def plot_command(args: Any) -> int:
    """`qsscontrol plot DIR` on a sweep folder: the figures go to --out, else to DIR/figures."""
    out = Path(args.out) if args.out else Path(args.result) / "figures"
    paths = plot_sweep(args.result, out)
    print(f"{len(paths)} figures written to {out}: {', '.join(p.name for p in paths)}")
    return 0


# The metrics a figure shows (the table has more: final errors, time at limits, counts).
PLOTTED_PREFIXES = ("iae.", "settling_time.", "overshoot.", "travel.")
PLOTTED_COLUMNS = ("update_rate_hz", "timing.real_time_factor")


def _metric_columns(frame: pandas.DataFrame, varied: list[str]) -> list[str]:
    chosen = [c for c in frame.columns if c not in varied and (c.startswith(PLOTTED_PREFIXES) or c in PLOTTED_COLUMNS)]
    # Columns that never change (an actuator that never moves) say nothing in a figure.
    return [c for c in chosen if frame[c].dtype.kind in "fiu" and frame[c].nunique(dropna=True) > 1]


def plot_sweep(path: str | Path, out: str | Path) -> list[Path]:
    """distributions.png (a histogram per metric) and vs_KEY.png (every metric against KEY)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    folder = SweepFolder(path)
    meta = folder.meta()
    frame = folder.table()
    varied: list[str] = list(meta.get("varied_keys", []))
    ok = frame[frame["status"] != "failed"]
    metrics = _metric_columns(ok, varied)
    units = _plant_units(folder.path / "base_scenario.toml")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    if not metrics:
        return written
    columns = min(4, len(metrics))
    rows = math.ceil(len(metrics) / columns)
    failed = int((frame["status"] == "failed").sum())
    note = f"{len(frame)} runs, {failed} failed (not drawn)"

    fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 2.4 * rows), squeeze=False)
    for ax, metric in zip(axes.flat, metrics):
        values = ok[metric].dropna().to_numpy(dtype=float)
        ax.hist(values, bins=min(30, max(5, int(np.sqrt(len(values))))), color="tab:blue")
        ax.set_xlabel(_label(metric, units), fontsize=8)
        ax.set_ylabel("runs", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(metrics):]:
        ax.axis("off")
    fig.suptitle(f"metric distributions: {note}", fontsize=10)
    _space(fig)
    written.append(out / "distributions.png")
    fig.savefig(written[-1], dpi=100)
    plt.close(fig)

    for key in varied:
        fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 2.4 * rows), squeeze=False)
        x = ok[key]
        categorical = x.dtype.kind not in "fiu"
        if categorical:
            levels = sorted(x.astype(str).unique())
            positions = x.astype(str).map({v: i for i, v in enumerate(levels)}).to_numpy(dtype=float)
        else:
            positions = x.to_numpy(dtype=float)
        for ax, metric in zip(axes.flat, metrics):
            ax.plot(positions, ok[metric].to_numpy(dtype=float), ".", markersize=4, alpha=0.7)
            ax.set_xlabel(_key_label(key, units), fontsize=8)
            ax.set_ylabel(_label(metric, units), fontsize=8)
            ax.tick_params(labelsize=7)
            if categorical:
                ax.set_xticks(range(len(levels)), levels)
            elif (x > 0).all() and x.max() / x.min() > 20:
                ax.set_xscale("log")
        for ax in list(axes.flat)[len(metrics):]:
            ax.axis("off")
        fig.suptitle(f"metrics against {key}: {note}", fontsize=10)
        _space(fig)
        name = "vs_" + "".join(c if c.isalnum() or c in "._-" else "_" for c in key) + ".png"
        written.append(out / name)
        fig.savefig(written[-1], dpi=100)
        plt.close(fig)
    return written


def _space(fig: Any) -> None:
    # Fixed spacing: tight_layout takes seconds on figures of twenty panels.
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.06, top=0.93, wspace=0.45, hspace=0.55)


_UNITS = {"iae.": "unit s", "overshoot.": "unit", "settling_time.": "s", "final_error.": "unit",
          "travel.": "unit", "time_at_limit.": "s"}


def _plant_units(base: Path) -> dict[str, str]:
    """The unit of each state and input of the sweep's plant (its base scenario's, from the
    plant's descriptor; the preset's plant when the file names none or cannot be read)."""
    import tomllib

    plant = _core.paper_scenario().plant
    model, variant = plant.model, plant.variant
    try:
        table = tomllib.loads(base.read_text(encoding="utf-8")).get("plant", {})
        if isinstance(table, dict) and table.get("model", model) != model:
            model, variant = str(table["model"]), str(table.get("variant", ""))
        elif isinstance(table, dict):
            variant = str(table.get("variant", variant))
        d = _core.plant_descriptor(model, variant)
    except (OSError, ValueError, KeyError):
        d = _core.plant_descriptor(plant.model, plant.variant)
    return {str(e["name"]): str(e["unit"]) for e in [*d["states"], *d["inputs"]]}


# The per-state and per-input keys whose unit is the state's or input's own ("rate_limit": per second).
_ITEM_UNITS = {"initial": "unit", "dq_min": "unit", "lower": "unit", "upper": "unit", "u_f": "unit",
               "rate_limit": "unit/s"}


def _key_label(key: str, units: Mapping[str, str]) -> str:
    """A varied key's axis label with its unit where the schema or the plant gives one:
    "horizon.length [s]", "states.z.initial [m]"; any other key as it is."""
    from ..scenario import schema

    parts = key.split(".")
    unit = ""
    if len(parts) == 3 and parts[0] in ("states", "inputs") and parts[2] in _ITEM_UNITS:
        unit = _ITEM_UNITS[parts[2]].replace("unit", units.get(parts[1]) or "-") if parts[1] in units else ""
    elif len(parts) <= 2:
        section, name = (None, parts[0]) if len(parts) == 1 else (parts[0], parts[1])
        unit = next((f.unit for f in schema.SCALARS if f.section == section and f.key == name), "")
    return f"{key} [{unit}]" if unit else key


def _label(metric: str, units: Mapping[str, str]) -> str:
    """A metric's axis label with its unit: the state's or input's unit (`units`) where it has one."""
    fixed = {"update_rate_hz": "Hz", "max_local_update_rate_hz": "Hz", "tau_median_s": "s",
             "control_calculations": "-", "events": "-", "f_evaluations": "-",
             "timing.wall_time_s": "s", "timing.real_time_factor": "-"}
    if metric in fixed:
        return f"{metric} [{fixed[metric]}]"
    for prefix, unit in _UNITS.items():
        if metric.startswith(prefix):
            name = metric.rsplit(".", 1)[1]
            base = units.get(name) or "-"
            return f"{metric} [{unit.replace('unit', base)}]"
    return metric

