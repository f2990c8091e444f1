"""The command line, through subprocess: what it writes, what it prints, how it refuses."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import qsscontrol as qc

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "qsscontrol", *args], capture_output=True, text=True, cwd=cwd)


def assert_one_line_error(done: subprocess.CompletedProcess[str], *expected: str) -> None:
    assert done.returncode == 2  # EXIT_BAD_INPUT, for every kind of bad input
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    for text in expected:
        assert text in lines[0], lines[0]


def test_run_a_file_writes_results_figures_and_summary(tmp_path: Path) -> None:
    scenario = tmp_path / "short_box.toml"
    scenario.write_text((SCENARIOS / "box.toml").read_text().replace("t_end = 560.0", "t_end = 300.0"))
    done = cli("run", str(scenario), "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # no progress bar when not on a terminal
    out = tmp_path / "out"
    for name in ["result.npz", "result.json", "scenario.toml", "summary.json", "gamma_z_stern.png",
                 "fig5_speed_depth.png", "fig6_attitude.png", "fig7_planes.png", "propeller.png",
                 "path.png", "horizon.png", "objectives.png"]:
        assert (out / name).stat().st_size > 1000, name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "short_box"
    assert summary["stats"]["control_calculations"] > 0
    assert summary["analysis"]["waypoints"][0]["reached"]
    assert sorted(summary["files"]) == sorted(p.name for p in out.iterdir())
    # The statistics, but not the paper's: this is not the paper's scenario.
    assert "paper" not in summary
    for text in ["control calculations", "mean update rate [Hz]", "real-time factor",
                 "split qss2/control/executor [%]", "waypoints reached: 2 of 4"]:
        assert text in done.stdout, text
    # (The paper's split and real-time factor are left out of this check: a measured split can
    # equal the paper's 36/52/12 by chance; the "paper" column header is what must be absent.)
    for text in ["15334", "paper"]:
        assert text not in done.stdout, text
    assert f"written to {out}: result.npz, result.json, scenario.toml, summary.json and 8 figures" in done.stdout
    # What it wrote reads back.
    assert qc.Scenario.from_toml(out / "scenario.toml") == qc.Scenario.from_toml(scenario)
    assert qc.RunResult.load(out).stats == summary["stats"]


def test_plot_a_saved_result(tmp_path: Path) -> None:
    s = qc.paper_scenario()
    s.t_end = 30.0
    qc.run(s).save(tmp_path / "run")
    done = cli("plot", str(tmp_path / "run.npz"), "--out", str(tmp_path / "figures"))
    assert done.returncode == 0, done.stderr
    assert "7 figures written" in done.stdout
    assert (tmp_path / "figures" / "path.png").stat().st_size > 10_000


def test_bench_prints_the_table() -> None:
    done = cli("bench", "paper", "--repeat", "2")
    assert done.returncode == 0, done.stderr
    for text in ["2 runs of 300 s", "real-time factor (median)", "spread min .. max", "split qss2/control/executor [%]",
                 "36/52/12", "time per event [us]", "time per f evaluation, in the run [us]",
                 "time per f evaluation, alone [us]", "15334"]:
        assert text in done.stdout, text


def test_show_prints_the_resolved_scenario(tmp_path: Path) -> None:
    short = tmp_path / "short.toml"
    short.write_text("t_end = 42.0\n[inputs]\nn = { rate_limit = 2.0 }\n")
    done = cli("show", str(short))
    assert done.returncode == 0, done.stderr
    assert "t_end         = 42.0" in done.stdout and "[[objectives]]" in done.stdout
    shown = tmp_path / "shown.toml"
    shown.write_text(done.stdout)
    assert qc.Scenario.from_toml(shown) == qc.Scenario.from_toml(short)
    paper = cli("show", "paper")
    assert qc.Scenario.from_toml_string(paper.stdout) == qc.paper_scenario()


@pytest.mark.parametrize("command", [[], ["run"], ["bench"], ["plot"], ["show"], ["scenarios"], ["demo"]])
def test_help_on_every_command(command: list[str]) -> None:
    done = cli(*command, "--help")
    assert done.returncode == 0 and "usage: qsscontrol" in done.stdout


def test_bad_scenario_file_exits_with_one_line_naming_the_key(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[[objectives]]\nname = "depth"\nstates = ["z"]\nactuators = ["delta_x"]\n')
    for command in ("run", "show", "bench"):
        assert_one_line_error(cli(command, str(bad)), f"{bad}: objectives[0].actuators: unknown input 'delta_x'")


def test_missing_scenario_file() -> None:
    assert_one_line_error(cli("run", "nowhere.toml"), "unknown scenario 'nowhere.toml'", "no such file")


def test_bad_arguments_exit_with_one_line() -> None:
    assert_one_line_error(cli("fly"), "invalid choice: 'fly'")
    assert_one_line_error(cli("run"), "the following arguments are required: scenario")
    assert_one_line_error(cli("bench", "paper", "--repeat", "many"), "invalid int value: 'many'")
    assert_one_line_error(cli("bench", "paper", "--repeat", "0"), "--repeat must be >= 1")
    assert_one_line_error(cli("plot", "nothing_here", "--out", "x"), "no result at nothing_here")


def test_scenario_file_that_is_not_utf8(tmp_path: Path) -> None:
    bad = tmp_path / "latin1.toml"
    bad.write_bytes("# r\u00e9glage\nt_end = 100.0\n".encode("latin-1"))
    for command in ("run", "show"):
        assert_one_line_error(cli(command, str(bad)), f"{bad}: not UTF-8 text")


def test_plot_of_a_damaged_result(tmp_path: Path) -> None:
    """`qsscontrol plot` on a damaged result is a one-line error naming the file."""
    s = qc.paper_scenario()
    s.t_end = 5.0
    npz, summary = qc.run(s).save(tmp_path / "run")
    original = summary.read_text()
    meta = json.loads(original)
    del meta["stats"]
    summary.write_text(json.dumps(meta))
    assert_one_line_error(cli("plot", str(npz), "--out", str(tmp_path / "f")), f"{summary}: missing key 'stats'")
    summary.write_text("{ not json")
    assert_one_line_error(cli("plot", str(npz), "--out", str(tmp_path / "f")), f"{summary}: not a qsscontrol result")
    meta["stats"] = {"control_calculations": 1}
    summary.write_text(json.dumps(meta))
    assert_one_line_error(cli("plot", str(npz), "--out", str(tmp_path / "f")), f"{summary}: stats: missing 'events'")
    summary.write_text(original)
    npz.write_bytes(b"")
    assert_one_line_error(cli("plot", str(npz)), f"{npz}: does not match run.json")


def test_out_of_memory_is_one_line_suggesting_a_longer_sample_period(tmp_path: Path) -> None:
    # 4.8e7 samples pass validation (at most 5e7) but need gigabytes; with the address space
    # capped at 3 GB the core's allocation fails for certain, and the run never starts.
    import resource

    scenario = tmp_path / "dense.toml"
    scenario.write_text("t_end = 6e6\nsample_period = 0.125\n")
    limit = 3 * 2**30

    def cap_memory() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}  # thread buffers would count against the cap
    # A memory budget above the cap, so that the allocation itself fails (test_memory_budget
    # checks the budget's refusal, which comes first under the default budget).
    env["QSSCONTROL_MEMORY_BUDGET"] = "1T"
    done = subprocess.run([sys.executable, "-m", "qsscontrol", "run", str(scenario), "--no-figures",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True, preexec_fn=cap_memory,
                          env=env, timeout=120)
    assert_one_line_error(done, "out of memory", "choose a longer sample_period")


@pytest.mark.parametrize(
    "error",
    [
        qc.ScenarioError("a.toml", "t_end", "expected a number"),
        qc.ModelDomainError("NpsAuv: surge speed u = 0"),
        qc.SimulationError("at t = 3 s: the state is not finite"),
        MemoryError(),
        OSError("disk full"),
    ],
    ids=lambda e: type(e).__name__,
)
def test_documented_errors_are_one_line_with_status_2(monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture[str], error: Exception) -> None:
    from qsscontrol import cli as module

    def fail(args: object) -> int:
        raise error

    monkeypatch.setattr(module, "_cmd_show", fail)
    assert module.main(["show", "paper"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("qsscontrol show: error: "), lines
    if isinstance(error, MemoryError):
        assert "longer sample_period" in lines[0]


def test_a_genuine_bug_is_one_line_with_a_hint_and_debug_shows_the_traceback(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """An unexpected exception is one line with status 2 and a hint to report it, not a
    traceback; the traceback comes only with --debug."""
    from qsscontrol import cli as module

    def bug(args: object) -> int:
        raise TypeError("unsupported operand")

    monkeypatch.setattr(module, "_cmd_show", bug)
    assert module.main(["show", "paper"]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("qsscontrol show: internal error: TypeError: unsupported operand")
    assert "please report it" in lines[0] and "--debug" in lines[0]
    for argv in (["--debug", "show", "paper"], ["show", "paper", "--debug"]):
        assert module.main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("Traceback (most recent call last):") and 'raise TypeError("unsupported operand")' in err
        assert err.strip().splitlines()[-1].startswith("qsscontrol show: internal error: TypeError")


def test_installed_entry_point() -> None:
    script = Path(sys.executable).parent / "qsscontrol"
    done = subprocess.run([str(script), "--version"], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == f"qsscontrol {qc.__version__}"


def test_progress_bar_only_on_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    from qsscontrol.progress import interactive, progress_bar

    assert not interactive()  # pytest captures the output
    with progress_bar(300.0) as progress:
        assert progress is None  # and run() is then not even split into pieces
    with progress_bar(300.0, enabled=True) as progress:
        assert progress is not None
        s = qc.paper_scenario()
        s.t_end = 20.0
        chunked = qc.run(s, progress=progress, chunks=7)
    plain = qc.run(s)
    assert (chunked.x == plain.x).all()  # the pieces change nothing


def _main(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    from qsscontrol.cli import main

    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_no_figures_prints_only_what_it_wrote(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`--no-figures` names only the files it wrote, no figures."""
    status, out, err = _main(capsys, "run", "paper", "--no-figures", "--out", str(tmp_path))
    assert status == 0 and err == ""
    assert out.strip().splitlines()[-1] == f"written to {tmp_path}: result.npz, result.json, scenario.toml, summary.json"
    assert "figure" not in out.replace(str(tmp_path), "")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json", "result.npz", "scenario.toml", "summary.json"]


def test_the_paper_comparison_is_for_the_paper_scenario_by_content(tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """The paper's statistics appear beside a run's own only
    for a scenario equal to the preset whatever its name, and not for one called "paper" that
    differs from it."""
    same = tmp_path / "same_as_paper.toml"
    same.write_text("# the preset, spelled out in part\nt_end = 300.0\n")
    changed = tmp_path / "paper.toml"
    changed.write_text("t_end = 30.0\n")
    for spec, expected in (("paper", True), (str(same), True), (str(changed), False)):
        out_dir = tmp_path / Path(spec).stem / "out"
        status, out, _ = _main(capsys, "run", spec, "--no-figures", "--out", str(out_dir))
        assert status == 0
        summary = json.loads((out_dir / "summary.json").read_text())
        assert ("paper" in summary) is expected, spec
        for text in ("15334", "36/52/12", "35x", "ours"):
            assert (text in out.split("written to")[0]) is expected, (spec, text, out)
        if expected:
            assert summary["paper"]["control_calculations"] == 15334


def test_plot_writes_beside_the_result_by_default(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`qsscontrol plot DIR` writes beside the result without --out."""
    s = qc.paper_scenario()
    s.t_end = 20.0
    qc.run(s).save(tmp_path / "run")
    status, out, err = _main(capsys, "plot", str(tmp_path / "run.json"))
    assert status == 0, err
    assert out.startswith(f"7 figures written to {tmp_path}: ")
    assert (tmp_path / "fig7_planes.png").stat().st_size > 10_000


@pytest.mark.parametrize("where", ["a_file", "inside_a_file", "unwritable"])
def test_out_is_checked_before_the_run(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                       monkeypatch: pytest.MonkeyPatch, where: str) -> None:
    """`run --out` is checked before the run, so a bad one throws no run away. A
    file, a path under a file or a folder that takes no file is refused before anything runs
    (an unwritable folder is simulated: root may write anywhere)."""
    from qsscontrol import cli as module

    def no_run(*args: object) -> None:
        raise AssertionError("the run started")

    monkeypatch.setattr(module, "_run_with_progress", no_run)
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    out = {"a_file": blocker, "inside_a_file": blocker / "sub" / "dir", "unwritable": tmp_path / "new" / "dir"}[where]
    if where == "unwritable":
        def refuse(*args: object, **kwargs: object) -> None:
            raise PermissionError(13, "Permission denied")

        monkeypatch.setattr(module.tempfile, "TemporaryFile", refuse)
    status, _, err = _main(capsys, "run", "paper", "--out", str(out))
    expected = {"a_file": f"--out {out}: is a file, not a folder",
                "inside_a_file": f"--out {out}: is inside {blocker}, which is a file, not a folder",
                "unwritable": f"--out {out}: cannot write there (Permission denied)"}[where]
    assert status == 2 and err.strip() == f"qsscontrol run: error: {expected}"
    assert not (tmp_path / "new").exists()  # the check leaves no folder behind


def test_scenarios_lists_the_shipped_ones_and_run_takes_their_names(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """`qsscontrol run box` needs the shipped files; `qsscontrol
    scenarios` lists them with their first comment line. The package's folder is stood in
    for by a temporary one (the packaging puts the real files there)."""
    from qsscontrol.scenario import scenario as scenario_module

    root = tmp_path / "scenarios"
    (root / "envelope").mkdir(parents=True)
    (root / "box.toml").write_text("# Four legs of a box.\nt_end = 30.0\n")
    (root / "envelope" / "slow_start.toml").write_text("# Slow start.\nt_end = 20.0\n")
    monkeypatch.setattr(scenario_module, "_scenarios_root", lambda: root)
    status, out, _ = _main(capsys, "scenarios")
    assert status == 0
    lines = out.strip().splitlines()
    assert [line.split()[0] for line in lines] == ["paper", "box", "envelope/slow_start"]
    assert lines[1].endswith("Four legs of a box.") and lines[2].endswith("Slow start.")
    monkeypatch.chdir(tmp_path)
    status, out, _ = _main(capsys, "run", "envelope/slow_start", "--no-figures")
    assert status == 0 and out.startswith("envelope/slow_start: 20 s simulated")
    assert qc.RunResult.load(tmp_path / "out" / "envelope" / "slow_start").t[-1] == 20.0
    status, _, err = _main(capsys, "run", "boxx")
    assert status == 2 and "unknown scenario 'boxx' (did you mean 'box'?)" in err and "paper, box, envelope/slow_start" in err
