#!/usr/bin/env python3
"""Break the controller on purpose, one change at a time, and report which test catches each.

    .venv/bin/python scripts/mutations.py            # every mutation, a table at the end
    .venv/bin/python scripts/mutations.py --list     # the mutations, without running anything
    .venv/bin/python scripts/mutations.py --only weights_ignored --keep

The current commit (HEAD; uncommitted changes are not included) is cloned into a scratch
folder, built once with CMake (the Python module, the GoogleTest executable and
qsscontrol_paper in one build folder), and the whole suite is run: the GoogleTest executable,
`qsscontrol_paper --check` and pytest (with the clone's package on PYTHONPATH, the worktree's
.venv interpreter for numpy, scipy and pytest). That baseline must pass. Then each mutation,
a small textual patch of one source file defined below, is applied, the build folder is
rebuilt (incrementally: one or two objects and the links), the suite is run again and the
file restored. A mutation that no test catches is reported as SURVIVED.

By default a mutation's run stops at the first test that fails (`--all` runs everything and
lists every failing test). Not part of `make test` or CI: a run takes about 15 minutes on
two shared cores, most of it the first build and the baseline (`make mutations` runs it). Use it
when a file named below changes, and add a mutation here for any new way of being wrong that the
tests should notice; tests/test_mutations.py checks that every mutation's text still occurs
exactly once in its file, so that a refactor cannot silently disarm one.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Mutation:
    name: str
    description: str  # the way of being wrong, as the table names it
    path: str  # source file, relative to the repository
    old: str  # must occur exactly once
    new: str


MUTATIONS = [
    Mutation(
        "reallocation_noop",
        "reallocation made a no-op",
        "cpp/closed_loop.cpp",
        "      odc->set_actuator_sets(sets);\n",
        "      (void)sets;  // mutation: the new allocation is dropped\n",
    ),
    Mutation(
        "at_least_is_fixed",
        "`at_least` horizon replaced by `fixed`",
        "cpp/controllers/odc/odc_controller.cpp",
        "  if (h.policy == Horizon::Policy::Fixed) return h.length;\n",
        "  if (h.policy == Horizon::Policy::Fixed || h.policy == Horizon::Policy::AtLeast) return h.length;\n",
    ),
    Mutation(
        "p_off_diagonal_dropped",
        "off-diagonal entries of P dropped from the law",
        "cpp/controllers/odc/odc_solve.cpp",
        "      for (int b : set) penalty += (values_[b] - config_.u_f[b]) * config_.P(b, i);\n",
        "      penalty = (values_[i] - config_.u_f[i]) * config_.P(i, i);\n",
    ),
    Mutation(
        "waypoint_speed_keeps_u_f",
        "a waypoint's speed no longer moving n's u_f",
        "cpp/guidance.cpp",
        "    controller_.set_preset(roles_.thrust, preset_);\n",
        "",
    ),
    Mutation(
        "factorial_wrong_from_third_term",
        "a wrong factorial from the third series term on",
        "cpp/controllers/odc/series.cpp",
        "    const double scale = tau / (j + 1);\n",
        "    const double scale = j >= 2 ? tau / j : tau / (j + 1);\n",
    ),
    Mutation(
        "three_taylor_terms",
        "the exact Gamma's Taylor series cut at 3 terms",
        "cpp/controllers/odc/gamma_ladder.cpp",
        "  while (left_out > 1e-17 && terms < 29) {\n",
        "  while (left_out > 1e-17 && terms < 3) {\n",
    ),
    Mutation(
        "weights_ignored",
        "the objective weights ignored",
        "cpp/controllers/odc/objective.cpp",
        "  for (std::size_t i = 0; i < states_.size(); ++i) E[states_[i]] += 2.0 * weights_[i] * error(i, x);\n",
        "  for (std::size_t i = 0; i < states_.size(); ++i) E[states_[i]] += 2.0 * error(i, x);\n",
    ),
]

BUILD_TARGETS = ["_core", "qsscontrol_tests", "qsscontrol_paper"]
TIMEOUT = {"gtest": 600, "paper": 600, "pytest": 1200}  # [s]; a hang counts as caught


@dataclass
class Outcome:
    mutation: str
    description: str
    status: str  # "caught", "SURVIVED", "not applied", "build failed", "baseline"
    failed: list[str] = field(default_factory=list)
    seconds: float = 0.0


def run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None, timeout: float | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def must(cmd: list[str], cwd: Path, env: dict[str, str] | None = None) -> str:
    done = run(cmd, cwd, env)
    if done.returncode != 0:
        sys.exit(f"mutations: {' '.join(cmd)} failed (exit {done.returncode}):\n{done.stdout[-3000:]}{done.stderr[-3000:]}")
    return done.stdout


class Scratch:
    """A clone of one commit with one build folder, reused by every mutation."""

    def __init__(self, repo: Path, folder: Path, python: Path, shared: Path | None) -> None:
        self.repo, self.folder, self.python, self.shared = repo, folder, python, shared
        self.clone = folder / "qsscontrol"
        self.build = self.clone / "build" / "mutations"
        bin_dir = str(python.parent)
        self.env = dict(os.environ, PATH=bin_dir + os.pathsep + os.environ.get("PATH", ""))
        self.test_env = dict(self.env, PYTHONPATH=str(self.clone / "python"), MPLBACKEND="Agg")

    def create(self, commit: str) -> None:
        must(["git", "clone", "--quiet", "--no-checkout", str(self.repo), str(self.clone)], self.folder)
        must(["git", "checkout", "--quiet", commit], self.clone)
        # The installed package carries the scenario files as qsscontrol/scenarios/ (CMake's
        # install step); the clone's package on PYTHONPATH finds them at the same place.
        (self.clone / "python" / "qsscontrol" / "scenarios").symlink_to(self.clone / "scenarios", target_is_directory=True)
        # Tests that compare against the toolbox's own files read ../shared/reference when it exists.
        if self.shared is not None:
            (self.folder / "shared").symlink_to(self.shared.resolve())
        pybind11_dir = must([str(self.python), "-m", "pybind11", "--cmakedir"], self.folder).strip()
        must(["cmake", "-S", str(self.clone), "-B", str(self.build), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
              "-DQSSCONTROL_BUILD_PYTHON=ON", "-DQSSCONTROL_BUILD_TESTS=ON", f"-DPython_EXECUTABLE={self.python}",
              f"-Dpybind11_DIR={pybind11_dir}"], self.folder, self.env)

    def compile(self) -> subprocess.CompletedProcess[str]:
        done = run(["cmake", "--build", str(self.build), "-j2", "--target", *BUILD_TARGETS], self.folder, self.env)
        if done.returncode == 0:
            module = next(self.build.glob("_core*.so"))
            link = self.clone / "python" / "qsscontrol" / module.name
            if not link.exists():
                link.symlink_to(module)
        return done

    def suite(self, every: bool = True) -> list[str]:
        """Names of the tests that fail, in the order they ran (GoogleTest, paper, pytest).

        With every=False the run stops at the first stage that fails, and pytest at its first
        failure: the first catching test is the same, the run much shorter.
        """
        failed: list[str] = []
        try:
            gtest = run([str(self.build / "tests" / "cpp" / "qsscontrol_tests"), "--gtest_brief=1"], self.clone,
                        self.env, TIMEOUT["gtest"])
            names = re.findall(r"^\[  FAILED  \] ([\w/.]+)", gtest.stdout, re.MULTILINE)
            failed += [f"ctest: {n}" for n in dict.fromkeys(names)]
            if gtest.returncode != 0 and not names:
                failed.append(f"ctest: qsscontrol_tests (exit {gtest.returncode})")
        except subprocess.TimeoutExpired:
            failed.append("ctest: qsscontrol_tests (timed out)")
        if failed and not every:
            return failed
        try:
            paper = run([str(self.build / "qsscontrol_paper"), "--check"], self.clone, self.env, TIMEOUT["paper"])
            if paper.returncode != 0:
                failed.append("ctest: qsscontrol_paper --check")
        except subprocess.TimeoutExpired:
            failed.append("ctest: qsscontrol_paper --check (timed out)")
        if failed and not every:
            return failed
        try:
            options = [] if every else ["-x"]
            # The packaging tests check an installed wheel; the clone's package is only on
            # PYTHONPATH, and they test nothing of the controller.
            options.append("--ignore=tests/test_packaging.py")
            pytest = run([str(self.python), "-m", "pytest", "-q", "-rfE", "-p", "no:cacheprovider", *options, "tests"],
                         self.clone, self.test_env, TIMEOUT["pytest"])
            names = re.findall(r"^(?:FAILED|ERROR) (\S+)", pytest.stdout, re.MULTILINE)
            failed += [f"pytest: {n}" for n in dict.fromkeys(names)]
            if pytest.returncode not in (0, 1) and not names:
                failed.append(f"pytest (exit {pytest.returncode}): {pytest.stdout[-500:]}{pytest.stderr[-500:]}")
        except subprocess.TimeoutExpired:
            failed.append("pytest (timed out)")
        return failed

    def check_imports_the_clone(self) -> None:
        where = must([str(self.python), "-c", "import qsscontrol, qsscontrol._core as c; print(qsscontrol.__file__, c.__file__)"],
                     self.clone, self.test_env)
        if str(self.clone) not in where:
            sys.exit(f"mutations: the tests would import another qsscontrol: {where}")


def apply(scratch: Scratch, mutation: Mutation) -> str | None:
    path = scratch.clone / mutation.path
    text = path.read_text()
    count = text.count(mutation.old)
    if count != 1:
        return f"the text to replace occurs {count} times in {mutation.path}"
    path.write_text(text.replace(mutation.old, mutation.new))
    return None


def restore(scratch: Scratch, mutation: Mutation) -> None:
    must(["git", "checkout", "--quiet", "--", mutation.path], scratch.clone)


def table(outcomes: list[Outcome], every: bool) -> str:
    """Markdown: the mutation and its first failing test (and, with --all, how many fail)."""
    lines = ["| mutation | first test that fails |" + (" tests failing |" if every else ""),
             "| --- | --- |" + (" --- |" if every else "")]
    for o in outcomes:
        first = f"`{o.failed[0]}`" if o.status == "caught" else f"**{o.status}**"
        lines.append(f"| {o.description} | {first} |" + (f" {len(o.failed)} |" if every else ""))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutations")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--keep", action="store_true", help="keep the scratch folder")
    parser.add_argument("--all", action="store_true",
                        help="run every stage for every mutation and list every failing test (slower); "
                             "by default a mutation's run stops at its first failing test")
    parser.add_argument("--json", type=Path, metavar="FILE", help="also write the outcome as JSON")
    parser.add_argument("--shared", type=Path, metavar="DIR",
                        help="a folder with reference/ for the tests that read it (default: ../shared beside the "
                             "repository, when it exists; the suite's own data is in tests/data)")
    args = parser.parse_args(argv)
    if args.list:
        for m in MUTATIONS:
            print(f"{m.name:34} {m.path:20} {m.description}")
        return 0
    chosen = MUTATIONS
    if args.only:
        known = {m.name for m in MUTATIONS}
        unknown = [n for n in args.only if n not in known]
        if unknown:
            parser.error(f"unknown mutation(s) {unknown}; --list shows them")
        chosen = [m for m in MUTATIONS if m.name in args.only]

    repo = Path(must(["git", "rev-parse", "--show-toplevel"], Path.cwd()).strip())
    commit = must(["git", "rev-parse", "HEAD"], repo).strip()
    if must(["git", "status", "--porcelain", "--untracked-files=no"], repo).strip():
        print("mutations: uncommitted changes are not included (the clone is of HEAD)", file=sys.stderr)
    python = repo / ".venv" / "bin" / "python"
    if not python.exists():
        sys.exit("mutations: no .venv in the repository; run `make install` first")

    shared: Path | None = args.shared or repo.parent / "shared"
    if args.shared is not None and not (args.shared / "reference").is_dir():
        sys.exit(f"mutations: no reference data at {args.shared / 'reference'}")
    if shared is not None and not (shared / "reference").is_dir():
        shared = None

    folder = Path(tempfile.mkdtemp(prefix="qsscontrol-mutations-"))
    scratch = Scratch(repo, folder, python, shared)
    outcomes: list[Outcome] = []
    try:
        started = time.monotonic()
        print(f"commit {commit[:10]}, scratch {folder}", flush=True)
        scratch.create(commit)
        built = scratch.compile()
        if built.returncode != 0:
            sys.exit(f"mutations: the unmutated build fails:\n{built.stdout[-3000:]}")
        scratch.check_imports_the_clone()
        baseline = scratch.suite()
        print(f"baseline: {len(baseline)} failing ({time.monotonic() - started:.0f} s)", flush=True)
        if baseline:
            print("\n".join(f"  {name}" for name in baseline))
            sys.exit("mutations: the unmutated suite must pass first")
        for m in chosen:
            t0 = time.monotonic()
            problem = apply(scratch, m)
            if problem:
                outcome = Outcome(m.name, m.description, "not applied", [problem])
            else:
                built = scratch.compile()
                if built.returncode != 0:
                    outcome = Outcome(m.name, m.description, "build failed", [built.stdout[-300:]])
                else:
                    failed = scratch.suite(every=args.all)
                    outcome = Outcome(m.name, m.description, "caught" if failed else "SURVIVED", failed)
                restore(scratch, m)
            outcome.seconds = time.monotonic() - t0
            outcomes.append(outcome)
            head = outcome.failed[0] if outcome.status == "caught" else outcome.status
            print(f"{m.name}: {len(outcome.failed)} failing, first {head} ({outcome.seconds:.0f} s)", flush=True)
            for name in outcome.failed[1:]:
                print(f"    {name}", flush=True)
        print(f"\ncommit {commit[:10]}, {time.monotonic() - started:.0f} s in all\n")
        print(table(outcomes, args.all))
        if args.json:
            args.json.write_text(json.dumps({"commit": commit, "outcomes": [o.__dict__ for o in outcomes]}, indent=2))
    finally:
        if args.keep:
            print(f"kept {folder}")
        else:
            shutil.rmtree(folder, ignore_errors=True)
    return 0 if all(o.status == "caught" for o in outcomes) else 1


if __name__ == "__main__":
    sys.exit(main())
