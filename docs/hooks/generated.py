"""The figures and the generated page of the documentation, made while the site is built.

An MkDocs hook (mkdocs.yml, `hooks:`). Every figure the pages show, and the comparison matrix
page, comes from a producer below: a command of the repository (a script under docs/ or
scripts/, or the `qsscontrol` command line) that runs into a folder of its own under
build/docs-generated/. Its outputs join the site at the docs-relative paths the pages link to,
so the pages' Markdown names them as if they were files in docs/; none is in git.

A producer runs again only when one of its outputs is missing, one of its inputs changed after
its last run began (its scripts, the scenario files, a sweep's spec, the qsscontrol package the
build imports) or its declaration below changed, so a second build of an unchanged tree reuses
the figures of the first. Producers run side by side, one per core.

A producer that fails, or does not write an output it declares, stops the build; a page that
links to an image no producer declares fails the strict build (mkdocs' link validation), and
tests/test_docs_generated.py checks the same without a build.
"""

from __future__ import annotations

import logging
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from importlib.util import find_spec
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "build" / "docs-generated"
# In a producer's folder: its commands and outputs as declared when it ran, and, as its mtime, when
# that run began.
STAMP = ".produced"

log = logging.getLogger("mkdocs.hooks.generated")


@dataclass(frozen=True)
class Producer:
    """One command line of the repository (or several in sequence) and the files it writes.

    `commands`: each the arguments after the Python interpreter, run from the repository's
    root; "{out}" stands for the producer's folder. `outputs`: docs-relative path -> the path
    the commands write it to, inside that folder. `inputs`: repository files or folders whose
    change makes it run again, besides those every producer has (INPUTS)."""

    name: str
    commands: tuple[tuple[str, ...], ...]
    outputs: Mapping[str, str]
    inputs: tuple[str, ...] = field(default=())

    def folder(self, out: Path = OUT) -> Path:
        return out / self.name

    def declaration(self) -> str:
        return repr((self.commands, sorted(self.outputs.items())))


def _same(*names: str) -> dict[str, str]:
    return {name: name for name in names}


# Longest first: they start in this order.
PRODUCERS: tuple[Producer, ...] = (
    Producer("compare_matrix",
             (("scripts/compare_matrix.py", "--out", "{out}", "--figures", "box,paper_stuck_stern"),),
             {"compare_matrix.md": "matrix.md",
              "compare_box_states.png": "box/compare_states.png",
              "compare_stuck_stern_inputs.png": "paper_stuck_stern/compare_inputs.png"},
             ("scripts/compare_matrix.py",)),
    Producer("steady_state", (("scripts/steady_state_figures.py", "--out", "{out}"),),
             _same("limit_cycle_vs_quantum.png", "steady_state_3600s.png"),
             ("scripts/steady_state_figures.py",)),
    Producer("sweep_monte_carlo",
             (("-m", "qsscontrol", "sweep", "sweeps/monte_carlo_paper.toml", "--out", "{out}/sweep"),
              ("-m", "qsscontrol", "plot", "{out}/sweep", "--out", "{out}/figures")),
             {"sweep_monte_carlo_vs_horizon.png": "figures/vs_horizon.length.png"},
             ("sweeps/monte_carlo_paper.toml",)),
    Producer("horizon_envelope", (("docs/horizon_envelope_figures.py", "--out", "{out}"),),
             _same("horizon_paper.png", "horizon_slow.png", "envelope.png"),
             ("docs/horizon_envelope_figures.py", "tests/test_envelope.py")),
    Producer("estimation", (("docs/estimation_figures.py", "--out", "{out}"),),
             _same(*(f"estimation_{case}_{kind}.png" for case in ("paper", "remus100")
                     for kind in ("estimate", "tracking"))),
             ("docs/estimation_figures.py",)),
    Producer("run_box", (("-m", "qsscontrol", "run", "box", "--out", "{out}"),), {"box_path.png": "path.png"}),
    Producer("run_remus100", (("-m", "qsscontrol", "run", "remus100", "--out", "{out}"),),
             {"remus100_speed_depth.png": "fig5_speed_depth.png", "remus100_attitude.png": "fig6_attitude.png",
              "remus100_planes.png": "fig7_planes.png"}),
    Producer("compare_npsauv", (("docs/comparison_figures.py", "--out", "{out}"),),
             _same("compare_npsauv_states.png", "compare_npsauv_inputs.png"), ("docs/comparison_figures.py",)),
    Producer("run_paper", (("-m", "qsscontrol", "run", "paper", "--out", "{out}"),),
             _same("fig5_speed_depth.png", "gamma_z_stern.png")),
)
# What every producer reads besides the qsscontrol package (`_inputs` adds it): the scenario files.
INPUTS = ("scenarios",)


def outputs() -> dict[str, tuple[Producer, str]]:
    """Every generated docs-relative path -> its producer and the path inside its folder."""
    found: dict[str, tuple[Producer, str]] = {}
    for producer in PRODUCERS:
        for docs_path, path in producer.outputs.items():
            if docs_path in found:
                raise ValueError(f"{docs_path} is declared by both {found[docs_path][0].name} and {producer.name}")
            found[docs_path] = (producer, path)
    return found


def _files(path: Path) -> Iterator[Path]:
    if path.is_file():
        yield path
    for folder, folders, names in os.walk(path):
        folders[:] = [f for f in folders if f != "__pycache__"]
        for name in names:
            yield Path(folder) / name


def _package() -> Path:
    """The folder of the qsscontrol package that the producers import (the build's interpreter
    and environment are theirs)."""
    spec = find_spec("qsscontrol")
    if spec is None or spec.origin is None:
        raise RuntimeError("the docs build needs the qsscontrol package: `make install`, or PYTHONPATH=python")
    return Path(spec.origin).parent


def _inputs(producer: Producer, package: Path) -> float:
    """The newest modification time among the producer's inputs."""
    paths = [package, *(ROOT / p for p in (*INPUTS, *producer.inputs))]
    return max((f.stat().st_mtime for path in paths for f in _files(path)), default=0.0)


def is_fresh(producer: Producer, package: Path, out: Path = OUT) -> bool:
    folder = producer.folder(out)
    stamp = folder / STAMP
    if not stamp.is_file() or not all((folder / path).is_file() for path in producer.outputs.values()):
        return False
    return stamp.read_text(encoding="utf-8") == producer.declaration() and stamp.stat().st_mtime >= _inputs(
        producer, package)


def produce(producer: Producer, out: Path = OUT) -> float:
    """Runs the producer into a fresh folder, which replaces its folder once every command has
    succeeded and every output is there; returns the seconds it took."""
    from mkdocs.exceptions import PluginError

    started = time.time()
    folder = producer.folder(out)
    scratch = folder.with_name(folder.name + ".partial")
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    env = {**os.environ, "MPLBACKEND": "Agg"}
    with open(scratch / "log.txt", "w", encoding="utf-8") as log_file:
        for command in producer.commands:
            argv = [sys.executable, *(part.replace("{out}", str(scratch)) for part in command)]
            log_file.write(f"$ {' '.join(argv)}\n")
            log_file.flush()
            done = subprocess.run(argv, cwd=ROOT, env=env, stdout=log_file, stderr=subprocess.STDOUT,
                                  stdin=subprocess.DEVNULL)
            if done.returncode != 0:
                tail = (scratch / "log.txt").read_text(encoding="utf-8").splitlines()[-20:]
                raise PluginError(f"docs/hooks/generated.py: {producer.name}: `{' '.join(argv)}` exited with "
                                  f"status {done.returncode}; the end of its output:\n" + "\n".join(tail))
    missing = [path for path in producer.outputs.values() if not (scratch / path).is_file()]
    if missing:
        raise PluginError(f"docs/hooks/generated.py: {producer.name} did not write {', '.join(missing)} "
                          f"(its output: {scratch / 'log.txt'})")
    stamp = scratch / STAMP
    stamp.write_text(producer.declaration(), encoding="utf-8")
    os.utime(stamp, (started, started))
    shutil.rmtree(folder, ignore_errors=True)
    scratch.rename(folder)
    return time.time() - started


def generate(out: Path = OUT, jobs: int | None = None) -> dict[str, Path]:
    """Runs every producer that is not fresh, `jobs` at a time (default: one per core); returns
    every generated docs-relative path -> its file."""
    package = _package()
    stale = [p for p in PRODUCERS if not is_fresh(p, package, out)]
    if stale:
        started = time.time()
        workers = max(1, min(len(stale), jobs or os.cpu_count() or 1))
        log.info(f"generating the docs' figures: {', '.join(p.name for p in stale)} ({workers} at a time)")
        with ThreadPoolExecutor(max_workers=workers) as pool:
            for producer, seconds in zip(stale, pool.map(lambda p: produce(p, out), stale)):
                log.info(f"  {producer.name}: {seconds:.1f} s")
        log.info(f"generated in {time.time() - started:.1f} s into {out}")
    return {docs_path: producer.folder(out) / path for docs_path, (producer, path) in outputs().items()}


def on_files(files: Any, config: Any) -> Any:
    """The MkDocs event: the generated files join the site's files."""
    from mkdocs.exceptions import PluginError
    from mkdocs.structure.files import File

    for docs_path, path in generate().items():
        if files.get_file_from_path(docs_path) is not None:
            raise PluginError(f"docs/{docs_path} is generated by the docs build (docs/hooks/generated.py): "
                              "delete the copy in docs/")
        files.append(File.generated(config, docs_path, abs_src_path=str(path)))
    return files
