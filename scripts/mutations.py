#!/usr/bin/env python3
"""Break the code on purpose, one change at a time, and report which test catches each.

    .venv/bin/python scripts/mutations.py            # every mutation, a table at the end
    .venv/bin/python scripts/mutations.py --list     # the mutations, without running anything
    .venv/bin/python scripts/mutations.py --only weights_ignored --keep

The current commit (HEAD; uncommitted changes are not included) is cloned into a scratch
folder, built once with CMake (the Python module, the GoogleTest executable and
qsscontrol_paper in one build folder), and the whole suite is run: the GoogleTest executable,
`qsscontrol_paper --check` and pytest (with the clone's package on PYTHONPATH, ahead of any
installed copy, and the repository's .venv interpreter for numpy, scipy and pytest; a checkout
without a .venv, such as a git worktree, uses the interpreter that runs this script). That
baseline must pass. Then each mutation, a small textual patch of one source file (C++ or
Python) defined below, is applied, the build folder is rebuilt (incrementally: one or two
objects and the links), the suite is run again and the file restored. The two C++ stages
cannot see a Python file, so a Python mutation runs pytest alone. A mutation that no test
catches is reported as SURVIVED.

By default a mutation's run stops at the first test that fails (`--all` runs everything and
lists every failing test). Not part of `make test` or CI: a run takes about 20 minutes on two
shared cores, 5 of them the first build (ccache warm) and the baseline (`make mutations` runs
it). Use it when a file named below changes, and add a mutation here for any new way of being
wrong that the tests should notice; tests/test_mutations.py checks that every mutation's text
still occurs exactly once in its file, so that a refactor cannot silently disarm one.
`markdown_table()` is the list as the documentation shows it.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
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
    # Test files pytest runs first, where a catching test is expected: a stopping run then need
    # not wait for the files before them. The rest of pytest still runs when these pass.
    first: tuple[str, ...] = ()


MUTATIONS = [
    # The ODC controller and its assembly.
    Mutation(
        "reallocation_noop",
        "reallocation made a no-op",
        "cpp/closed_loop.cpp",
        "      odc->set_actuator_sets(sets);\n",
        "      (void)sets;  // mutation: the new allocation is dropped\n",
        first=("tests/test_controller.py",),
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
        first=("tests/test_controller.py",),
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
    # Estimation: the EKF and the loop that injects its estimate.
    Mutation(
        "covariance_one_sided",
        "the EKF's covariance propagated as A P + Q (the P A^T half dropped)",
        "cpp/estimation/ekf.cpp",
        "  Pdot += Pdot.transpose().eval();\n",
        "",
    ),
    Mutation(
        "joseph_without_gain_noise",
        "the Joseph-form update without its K R K^T term",
        "cpp/estimation/ekf.cpp",
        "  P_ = IKH * P_ * IKH.transpose() + K * m.r.asDiagonal() * K.transpose();\n",
        "  P_ = IKH * P_ * IKH.transpose();\n",
    ),
    Mutation(
        "first_channel_not_in_h",
        "a measurement's first channel left out of H (the update skipped for it)",
        "cpp/estimation/sensors.cpp",
        "  for (int i = 0; i < size(); ++i) {\n    out(i, states[i]) = 1.0;\n",
        "  for (int i = 1; i < size(); ++i) {\n    out(i, states[i]) = 1.0;\n",
    ),
    Mutation(
        "estimate_not_injected",
        "the EKF's correction not injected (the model keeps its own prediction)",
        "cpp/estimation/estimated_loop.cpp",
        "      inject_ = ekf_->state();\n",
        "      inject_ = x_model_;\n",
        first=("tests/test_estimation_loop.py",),
    ),
    # The baselines: the PID and sliding-mode autopilots.
    Mutation(
        "pid_pitch_integral_dropped",
        "the pitch PID's integral term dropped",
        "cpp/controllers/pid_autopilot.cpp",
        "  const double stern_raw = -c.pitch_kp * ssa(theta - theta_d_) - c.pitch_kd * q - c.pitch_ki * theta_int_;\n",
        "  const double stern_raw = -c.pitch_kp * ssa(theta - theta_d_) - c.pitch_kd * q;\n",
    ),
    Mutation(
        "pid_heading_windup_reversed",
        "the heading integrator's anti-windup holding the wrong way (it winds up at the rudder limit)",
        "cpp/controllers/pid_autopilot.cpp",
        "  if (!hold_integrator(c.anti_windup, rudder_raw, c.rudder_limit, -e_psi)) psi_int_ = psi_int_ + h * e_psi;\n",
        "  if (!hold_integrator(c.anti_windup, rudder_raw, c.rudder_limit, e_psi)) psi_int_ = psi_int_ + h * e_psi;\n",
    ),
    Mutation(
        "smc_boundary_layer_ignored",
        "the SMC boundary layer ignored: sign(sigma) instead of tanh(sigma / phi)",
        "cpp/controllers/smc_autopilot.cpp",
        "std::tanh(s / ch.phi)",
        "(s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0))",
    ),
    Mutation(
        "smc_feedback_sign",
        "the SMC state feedback k^T x_tilde added instead of subtracted",
        "cpp/controllers/smc_autopilot.cpp",
        "ch.input_trim - feedback",
        "ch.input_trim + feedback",
    ),
    # Waypoint guidance.
    Mutation(
        "acceptance_radius_ignored",
        "the acceptance radius ignored (a leg ends only once its waypoint is passed)",
        "cpp/guidance.cpp",
        "    if (!waypoint_reached(leg, distance, config_.acceptance_radius)) break;\n",
        "    if (!waypoint_reached(leg, distance, 0.0)) break;\n",
        first=("tests/test_waypoints.py",),
    ),
    Mutation(
        "lookahead_is_acceptance_radius",
        "the line of sight's look-ahead distance taken from the acceptance radius",
        "cpp/guidance.cpp",
        "      alos_(config_.lookahead, config_.crab_gain) {\n",
        "      alos_(config_.acceptance_radius, config_.crab_gain) {\n",
        first=("tests/test_waypoints.py",),
    ),
    Mutation(
        "switching_distance_level",
        "the distance to the waypoint taken level (its depth left out)",
        "cpp/guidance.cpp",
        "    const double distance = std::sqrt((w.x - x) * (w.x - x) + (w.y - y) * (w.y - y) + (w.z - z) * (w.z - z));\n",
        "    const double distance = std::hypot(w.x - x, w.y - y);\n",
        first=("tests/test_waypoints.py",),
    ),
    # Sweeps: the plan of the runs and the table's columns.
    Mutation(
        "run_seed_reused",
        "every run of a sweep given run 0's seed",
        "python/qsscontrol/studies/sweep_spec.py",
        "        seed = run_seed(spec.seed, index)\n",
        "        seed = run_seed(spec.seed, 0)\n",
        first=("tests/test_sweep.py",),
    ),
    Mutation(
        "replicas_share_draws",
        "the replicas of a grid point drawing the same random values (seeded by the point, not the run)",
        "python/qsscontrol/studies/sweep_spec.py",
        "                rng = np.random.default_rng(run_seed_sequence(self.seed, index))\n",
        "                rng = np.random.default_rng(run_seed_sequence(self.seed, index // self.runs))\n",
        first=("tests/test_sweep.py",),
    ),
    Mutation(
        "grid_axis_dropped",
        "the number of grid points from the last grid key alone (the other axes dropped)",
        "python/qsscontrol/studies/sweep_spec.py",
        "            count *= len(values)\n",
        "            count = len(values)\n",
        first=("tests/test_sweep.py",),
    ),
    Mutation(
        "metric_columns_swapped",
        "the settling time and the final error stored in each other's columns",
        "python/qsscontrol/studies/sweeps.py",
        '        row[f"settling_time.{label}"] = term.settling_time\n        row[f"final_error.{label}"] = term.final_error\n',
        '        row[f"settling_time.{label}"] = term.final_error\n        row[f"final_error.{label}"] = term.settling_time\n',
        first=("tests/test_sweep.py",),
    ),
    Mutation(
        "correction_requantises_every_state",
        "an estimate's correction requantises every state, in its band or not",
        "cpp/qss/qss2.cpp",
        "    if (std::abs(x[i] - q) >= dq_[i] * kBandTolerance) {\n",
        "    if (std::abs(x[i] - q) >= 0.0) {  // mutation: every state requantised\n",
        first=("tests/test_estimation_loop.py",),
    ),
    Mutation(
        "guard_looks_one_horizon_ahead",
        "the envelope guard's lookahead ignored (one horizon ahead)",
        "cpp/controllers/odc/odc_solve.cpp",
        "        const double ahead = config_.guard_lookahead * static_cast<double>(multiples_[i]);\n",
        "        const double ahead = static_cast<double>(multiples_[i]);  // mutation\n",
        first=("tests/test_safe_envelope.py",),
    ),
    Mutation(
        "outcome_angle_not_wrapped",
        "a run's verdict on an angle taken without wrapping its error",
        "python/qsscontrol/results/outcome.py",
        "        if unit == \"rad\":\n            error = _wrapped(error)\n",
        "",
        first=("tests/test_outcome.py",),
    ),
]


def markdown_table() -> str:
    """The mutations as a Markdown table (name, way of being wrong, file), for the docs."""
    lines = ["| mutation | way of being wrong | file |", "| --- | --- | --- |"]
    for m in MUTATIONS:
        lines.append(f"| `{m.name}` | {m.description.replace('|', chr(92) + '|')} | `{m.path}` |")
    return "\n".join(lines)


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

    def suite(self, every: bool = True, cpp: bool = True, first: tuple[str, ...] = ()) -> list[str]:
        """Names of the tests that fail, in the order they ran (GoogleTest, paper, pytest).

        With every=False the run stops at the first stage that fails, and pytest at its first
        failure: the first catching test is the same, the run much shorter; pytest then runs the
        files `first` before the others. With cpp=False only pytest runs (a mutated Python file
        is invisible to the two C++ stages).
        """
        failed: list[str] = []
        if cpp:
            failed += self.cpp_stages(every)
        if failed and not every:
            return failed
        if every or not first:
            return failed + self.pytest(["tests"], every)
        failed += self.pytest(list(first), every)
        if failed:
            return failed
        return self.pytest([f"--ignore={path}" for path in first] + ["tests"], every)

    def pytest(self, targets: list[str], every: bool) -> list[str]:
        options = [] if every else ["-x"]
        # The packaging tests check an installed wheel; the clone's package is only on
        # PYTHONPATH, and they test nothing of the controller.
        options.append("--ignore=tests/test_packaging.py")
        try:
            pytest = run([str(self.python), "-m", "pytest", "-q", "-rfE", "-p", "no:cacheprovider", *options, *targets],
                         self.clone, self.test_env, TIMEOUT["pytest"])
        except subprocess.TimeoutExpired:
            return ["pytest (timed out)"]
        names = re.findall(r"^(?:FAILED|ERROR) (\S+)", pytest.stdout, re.MULTILINE)
        failed = [f"pytest: {n}" for n in dict.fromkeys(names)]
        # 5: no test collected (every test of `targets` deselected) is no failure.
        if pytest.returncode not in (0, 1, 5) and not names:
            failed.append(f"pytest (exit {pytest.returncode}): {pytest.stdout[-500:]}{pytest.stderr[-500:]}")
        return failed

    def cpp_stages(self, every: bool) -> list[str]:
        """The GoogleTest executable, then `qsscontrol_paper --check` (skipped after a failure unless every)."""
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
    # The Ctrl-C tests send SIGINT to their subprocesses; started in the background (`&`, nohup)
    # this process would hand them SIGINT ignored, and they would fail on an unmutated tree.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    if args.list:
        for m in MUTATIONS:
            print(f"{m.name:32} {m.path:40} {m.description}")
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
        # A git worktree without a venv of its own: the interpreter that runs this script.
        python = Path(sys.executable)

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
                    failed = scratch.suite(every=args.all, cpp=not m.path.endswith(".py"), first=m.first)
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
