"""Sweeps: specs, seeds, backends that agree bit for bit, no run lost, resume, failures recorded.

References: runs built by hand (qc.run of the scenario the key paths name, analysed with
qsscontrol.analysis), numpy's SeedSequence, itertools.product, the Latin hypercube's
definition (one draw per cell of every axis) and the scenario reader's own errors.
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import math
import os
import signal
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest

import qsscontrol as qc
from qsscontrol.results import analysis
from qsscontrol.cli import main
from qsscontrol.studies import sweeps as sweep_module
from qsscontrol.studies.sweeps import SweepFolder, SweepProgress, load_sweep
from qsscontrol.studies.sweep_spec import SweepSpec, SweepSpecError, plan, run_seed

REPO = Path(__file__).resolve().parent.parent

THETA, Q = 10, 4  # state indices

# 2 horizons x 2 zipped start states x 3 replicas = 12 runs with a random quantum each.
MIXED = """
base = "paper"
seed = 11
runs = 3
[set]
t_end = 40.0
[grid]
"horizon.length" = [1.7, 2.2]
[zip]
"states.z.initial" = [10.0, 14.0]
"inputs.n.P" = [0.001, 0.002]
[random]
"quantum.dq_rel" = { distribution = "log_uniform", low = 5e-4, high = 3e-3 }
"""


def spec_of(text: str, folder: Path | None = None) -> SweepSpec:
    return SweepSpec.from_toml_string(text, "test.toml", folder or REPO)


@contextlib.contextmanager
def time_limit(seconds: int) -> Iterator[None]:
    """Fails the test (instead of hanging the suite) if the block takes longer than `seconds`."""
    def expired(_signum: int, _frame: object) -> None:
        raise TimeoutError(f"took longer than {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@pytest.fixture(scope="module")
def dask_client() -> Iterator[object]:
    import distributed  # in the test extra: a missing install fails, it does not skip
    with time_limit(120):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=logging.ERROR)
        client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def raw_indices(out: Path) -> list[int]:
    """Every index in every stored Parquet file, duplicates kept."""
    return sorted(i for p in SweepFolder(out).part_files() for i in pq.read_table(p).column("index").to_pylist())


# ------------------------------------------------------------------------------ the spec


def test_run_seeds_come_from_the_base_seed_and_the_index_alone() -> None:
    for base, index in [(0, 0), (11, 5), (2026, 199)]:
        expected = np.random.SeedSequence([base, index]).generate_state(1, np.uint32)[0]
        assert run_seed(base, index) == int(expected)
    # The draws of run i do not depend on how many runs the sweep has.
    few = spec_of(MIXED.replace("runs = 3", "runs = 1"))
    many = spec_of(MIXED.replace("runs = 3", "runs = 7"))
    for index in range(4):
        assert few.values(index)["quantum.dq_rel"] == many.values(index)["quantum.dq_rel"]
    spec = spec_of(MIXED)
    for index in (0, 7, 11):
        rng = np.random.default_rng(np.random.SeedSequence([11, index]))
        expected = math.exp(rng.uniform(math.log(5e-4), math.log(3e-3)))
        assert spec.values(index)["quantum.dq_rel"] == expected


def test_grid_is_the_cartesian_product_and_zip_varies_together() -> None:
    spec = spec_of(MIXED)
    assert spec.total_runs == 12
    points = list(itertools.product([1.7, 2.2], [(10.0, 0.001), (14.0, 0.002)]))
    for index in range(12):
        horizon, (z, p) = points[index // 3]
        values = spec.values(index)
        assert (values["horizon.length"], values["states.z.initial"], values["inputs.n.P"]) == (horizon, z, p)


def test_latin_hypercube_puts_one_run_in_every_cell_of_every_axis() -> None:
    spec = spec_of("""
        seed = 3
        runs = 40
        sampling = "latin_hypercube"
        [random]
        "horizon.length" = { distribution = "uniform", low = 1.7, high = 2.5 }
        "states.z.initial" = { distribution = "normal", mean = 10.0, std = 1.0 }
    """)
    design = spec.latin_hypercube()
    assert design is not None and design.shape == (40, 2)
    for column in design.T:
        assert sorted(np.floor(column * 40).astype(int)) == list(range(40))
    horizons = np.array([spec.values(i, design)["horizon.length"] for i in range(40)])
    assert sorted(np.floor((horizons - 1.7) / 0.8 * 40).astype(int)) == list(range(40))
    from statistics import NormalDist

    z = spec.values(5, design)["states.z.initial"]
    assert z == NormalDist(10.0, 1.0).inv_cdf(design[5, 1])


def test_the_key_paths_set_the_scenario_fields_they_name() -> None:
    spec = spec_of("""
        [set]
        t_end = 20.0
        [grid]
        "objectives[1].references[0]" = [0.4]
        "states.u.initial" = [1.3]
        "inputs.delta_s.rate_limit" = [0.3]
        "horizon.policy" = ["fixed"]
        "controller.series_terms" = [8]
    """)
    (run,) = plan(spec).runs
    scenario = qc.Scenario.from_toml_string(run.scenario_toml)
    expected = qc.paper_scenario()
    expected.t_end = 20.0
    expected.objective("heading").references[0] = 0.4
    expected.x0[0] = 1.3
    expected.rate_limit[1] = 0.3
    expected.horizon.policy = "fixed"
    expected.controller.series_terms = 8
    assert scenario == expected


def test_the_dataclass_is_the_toml_spec() -> None:
    from_toml = spec_of(MIXED)
    in_python = qc.SweepSpec(
        base="paper", seed=11, runs=3, set={"t_end": 40.0},
        grid={"horizon.length": [1.7, 2.2]},
        zip={"states.z.initial": [10.0, 14.0], "inputs.n.P": [0.001, 0.002]},
        random={"quantum.dq_rel": qc.Distribution("log_uniform", {"low": 5e-4, "high": 3e-3})},
    )
    assert in_python.to_dict() == from_toml.to_dict()
    assert plan(in_python).fingerprint == plan(from_toml).fingerprint
    with pytest.raises(SweepSpecError, match="runs: expected a positive integer"):
        plan(qc.SweepSpec(runs=0))


def test_example_specs_plan() -> None:
    counts = {"quantum_horizon.toml": 20, "envelope_map.toml": 30, "monte_carlo_paper.toml": 200}
    for name, count in counts.items():
        sweep_plan = plan(SweepSpec.from_toml(REPO / "sweeps" / name))
        assert len(sweep_plan.runs) == count


BAD_SPECS = [
    ('[grid]\n"horizon.lenght" = [1.0]', 'grid."horizon.lenght"', "did you mean 'length'"),
    ('[grid]\n"disturbance.current.speed" = [0.1]', 'grid."disturbance.current.speed"', "unknown key 'disturbance'"),
    ('[grid]\n"states.tehta.initial" = [0.1]', 'grid."states.tehta.initial"', "unknown state 'tehta'"),
    ('[grid]\n"horizon.length" = [1.8, -1.0]', 'grid."horizon.length"', "horizon.length"),
    ('[grid]\n"objectives[5].references[0]" = [1.0]', 'grid."objectives[5].references[0]"', "has 3 entries, no [5]"),
    ('[grid]\n"horizon.length" = []', 'grid."horizon.length"', "non-empty array"),
    ('[set]\n"t_end" = "long"', 'set."t_end"', "expected a number"),
    ('[zip]\n"horizon.length" = [1.8, 2.0]\n"states.z.initial" = [10.0]', 'zip."states.z.initial"', "one length"),
    ('[random]\n"horizon.length" = { distribution = "uniform", low = 2.0, high = 1.0 }',
     'random."horizon.length"', "low must be below high"),
    ('[random]\n"horizon.length" = { distribution = "normal", mean = 2.0, std = 0.0 }',
     'random."horizon.length"', "std must be > 0"),
    ('[random]\n"quantum.dq_rel" = { distribution = "log_uniform", low = 0.0, high = 1e-3 }',
     'random."quantum.dq_rel"', "low > 0"),
    ('[random]\n"quantum.dq_rel" = { distribution = "beta", a = 1.0 }', 'random."quantum.dq_rel"', "unknown distribution"),
    ('[random]\n"quantum.dq_rel" = { distribution = "uniform", low = 1e-4 }', 'random."quantum.dq_rel"', "needs the parameter 'high'"),
    ('[random]\n"horizon.length" = { distribution = "uniform", low = 1.0, high = 2.0 }\n[grid]\n"horizon.length" = [1.0]',
     'random."horizon.length"', "also in [grid]"),
    ("runs = 0", "runs", "positive integer"),
    ("runs = -3", "runs", "positive integer"),
    ("runs = 2.5", "runs", "positive integer"),
    ("seed = -1", "seed", "integer >= 0"),
    ('sampling = "sobol"', "sampling", "latin_hypercube"),
    ('base = "nowhere.toml"', "base", "no scenario file"),
    ("rnus = 3", "rnus", "unknown key"),
    ('[grid]\n"horizon..length" = [1.0]', 'grid."horizon..length"', "no key path"),
]


@pytest.mark.parametrize(("text", "key", "problem"), BAD_SPECS)
def test_bad_specs_name_the_key_before_anything_runs(text: str, key: str, problem: str, tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    def no_run(*_args: object) -> None:
        raise AssertionError("a run started")

    monkeypatch.setattr(sweep_module, "run_row", no_run)
    spec_file = tmp_path / "bad.toml"
    spec_file.write_text(text + "\n[set]\nt_end = 20.0\n" if "[set]" not in text else text)
    with pytest.raises(SweepSpecError) as caught:
        qc.sweep(spec_file, out=tmp_path / "out")
    message = str(caught.value)
    assert message.startswith(f"{spec_file}: {key}: "), message
    assert problem in message
    assert not (tmp_path / "out").exists()


def test_a_bad_spec_on_the_command_line_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec_file = tmp_path / "bad.toml"
    spec_file.write_text('[grid]\n"horizon.lenght" = [1.0]\n')
    assert main(["sweep", str(spec_file), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert err.startswith(f'qsscontrol sweep: error: {spec_file}: grid."horizon.lenght": run 0')
    assert "did you mean 'length'" in err


# ------------------------------------------------------------------------------ the runs


def hand_built(index: int) -> qc.Scenario:
    """Run `index` of MIXED, built field by field from the preset."""
    horizon, (z, p) = list(itertools.product([1.7, 2.2], [(10.0, 0.001), (14.0, 0.002)]))[index // 3]
    rng = np.random.default_rng(np.random.SeedSequence([11, index]))
    s = qc.paper_scenario()
    s.t_end = 40.0
    s.horizon.length = horizon
    s.x0[8] = z
    s.P[5, 5] = p
    s.quantum.dq_rel = math.exp(rng.uniform(math.log(5e-4), math.log(3e-3)))
    return s


def same(stored: Any, expected: float | None) -> bool:
    """A table entry against the analysis's figure: None (a term that never settles) is stored as NaN."""
    if expected is None:
        return stored is None or (isinstance(stored, float) and math.isnan(stored))
    return bool(stored == expected)


def comparable(frame: object) -> dict[str, np.ndarray]:
    """Every column but the wall-clock ones; numbers as their bits, so equality is bit for bit."""
    out = {}
    for name in frame.columns:  # type: ignore[attr-defined]
        if name.startswith("timing."):
            continue
        column = frame[name].to_numpy()  # type: ignore[index]
        if column.dtype.kind in "fiu":
            out[name] = column.view(np.int64)
        else:  # text: a missing entry as None (NaN != NaN would fail any comparison)
            out[name] = np.array([None if not isinstance(v, str) and v != v else v for v in column], dtype=object)
    return out


@pytest.fixture(scope="module")
def serial_table(tmp_path_factory: pytest.TempPathFactory) -> object:
    return qc.sweep(spec_of(MIXED), out=tmp_path_factory.mktemp("serial"))


def test_rows_are_the_runs_they_name(serial_table: object) -> None:
    frame = serial_table
    assert list(frame["index"]) == list(range(12))  # type: ignore[index]
    assert set(frame["status"]) == {"ok"}  # type: ignore[index]
    for index in (0, 5, 10):
        row = frame.iloc[index]  # type: ignore[attr-defined]
        result = qc.run(hand_built(index))
        assert row["seed"] == run_seed(11, index)
        assert row["quantum.dq_rel"] == hand_built(index).quantum.dq_rel
        # Every metric column holds the figure its name gives, from the analysis of the run.
        for label in result.reference_labels:
            term = analysis.term_response(result, label)
            assert row[f"iae.{label}"] == term.iae
            assert row[f"overshoot.{label}"] == term.overshoot
            assert same(row[f"settling_time.{label}"], term.settling_time), label
            assert row[f"final_error.{label}"] == term.final_error
        for name, usage in analysis.actuator_usage(result).items():
            assert row[f"travel.{name}"] == usage.travel
            assert row[f"time_at_limit.{name}"] == usage.time_at_limit
        updates = analysis.control_update_stats(result)
        assert row["update_rate_hz"] == result.stats["mean_update_rate_hz"] == updates["mean_update_rate_hz"]
        assert row["max_local_update_rate_hz"] == updates["max_local_update_rate_hz"]
        assert row["tau_median_s"] == updates["tau_median_s"]
        for key in ("control_calculations", "events", "f_evaluations"):
            assert row[key] == result.stats[key], key


@pytest.mark.parametrize("backend", ["processes", "threads"])
def test_processes_and_threads_give_the_serial_table_bit_for_bit(serial_table: object, tmp_path: Path,
                                                                 backend: str) -> None:
    with time_limit(120):
        frame = qc.sweep(spec_of(MIXED), out=tmp_path / "p", workers=2, backend=backend, batch_size=1)
    expected, got = comparable(serial_table), comparable(frame)
    assert expected.keys() == got.keys()
    for name in expected:
        assert np.array_equal(expected[name], got[name]), name


def test_dask_local_cluster_gives_the_serial_table_bit_for_bit(serial_table: object, dask_client: object,
                                                               tmp_path: Path) -> None:
    with time_limit(120):
        frame = qc.sweep(spec_of(MIXED), out=tmp_path / "d", client=dask_client, batch_size=1)
    expected, got = comparable(serial_table), comparable(frame)
    assert expected.keys() == got.keys()
    for name in expected:
        assert np.array_equal(expected[name], got[name]), name


def test_a_killed_worker_loses_no_run(dask_client: object, tmp_path: Path) -> None:
    spec = spec_of('[set]\nt_end = 150.0\n[grid]\n"horizon.length" = '
                   + str([round(1.7 + 0.05 * k, 2) for k in range(16)]))
    killed: list[tuple[int, int]] = []

    def kill_a_worker(state: SweepProgress) -> None:
        if not killed:
            pids = dask_client.run(os.getpid)  # type: ignore[attr-defined]
            pid = sorted(pids.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append((pid, state.done))

    started = time.monotonic()
    with time_limit(120):
        frame = qc.sweep(spec, out=tmp_path / "k", client=dask_client, progress=kill_a_worker, batch_size=1)
    assert killed and killed[0][1] < 16, "the worker must die while runs are outstanding"
    assert raw_indices(tmp_path / "k") == list(range(16))  # each run stored exactly once
    assert list(frame["index"]) == list(range(16))
    assert set(frame["status"]) == {"ok"}
    assert time.monotonic() - started < 120


def test_an_interrupted_sweep_computes_only_the_missing_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    executed: list[int] = []
    original = sweep_module.run_row

    def counting(index: int, *args: Any) -> dict[str, Any]:
        executed.append(index)
        return original(index, *args)

    monkeypatch.setattr(sweep_module, "run_row", counting)
    spec = spec_of('[set]\nt_end = 20.0\n[grid]\n"horizon.length" = [1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3, 2.4, 2.5]')

    def ctrl_c_after_four(state: SweepProgress) -> None:
        if state.computed >= 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        qc.sweep(spec, out=tmp_path / "i", batch_size=2, progress=ctrl_c_after_four)
    assert executed == [0, 1, 2, 3]
    assert raw_indices(tmp_path / "i") == [0, 1, 2, 3]
    executed.clear()
    frame = qc.sweep(spec, out=tmp_path / "i", batch_size=2)
    assert sorted(executed) == [4, 5, 6, 7, 8]
    assert frame.attrs["computed"] == 5
    assert raw_indices(tmp_path / "i") == list(range(9))
    executed.clear()
    assert qc.sweep(spec, out=tmp_path / "i").attrs["computed"] == 0 and executed == []


def test_a_failing_run_is_recorded_and_the_others_finish(tmp_path: Path) -> None:
    # Pitched up to 1.2 rad and pitching at 1 rad/s, run 1 passes theta = pi/2 within half a second.
    spec = spec_of('[set]\nt_end = 20.0\n[zip]\n"states.theta.initial" = [0.0, 1.2, 0.3]\n'
                   '"states.q.initial" = [0.0, 1.0, 0.0]')
    frame = qc.sweep(spec, out=tmp_path / "f", batch_size=3)
    assert list(frame["status"]) == ["ok", "failed", "ok"]
    bad = qc.paper_scenario()
    bad.t_end, bad.x0[THETA], bad.x0[Q] = 20.0, 1.2, 1.0
    # Near theta = pi/2 the run stops with a domain error of the model or, when the controller's
    # prediction through the exploding Jacobian overflows first, a SimulationError naming the time.
    with pytest.raises((qc.ModelDomainError, qc.SimulationError)) as caught:
        qc.run(bad)
    assert frame["error"][1] == f"{type(caught.value).__name__}: {' '.join(str(caught.value).split())}"
    assert "t = " in frame["error"][1]
    assert frame["error"].isna()[[0, 2]].all()
    assert np.isnan(frame["iae.depth.z"][1]) and np.isfinite(frame["iae.depth.z"][[0, 2]]).all()


def test_an_envelope_violation_in_the_stats_marks_the_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import qsscontrol.runner

    original = qsscontrol.runner.run

    def with_violation(scenario: qc.Scenario, *args: Any, **kwargs: Any) -> qc.RunResult:
        result = original(scenario, *args, **kwargs)
        if scenario.horizon.length == 2.0:
            stats: dict[str, Any] = result.stats
            stats["envelope_violation"] = "z > 35 m at t = 12 s"  # what a later feature's run reports
        return result

    monkeypatch.setattr(qsscontrol.runner, "run", with_violation)
    frame = qc.sweep(spec_of('[set]\nt_end = 20.0\n[grid]\n"horizon.length" = [1.8, 2.0]'), out=tmp_path / "e")
    assert list(frame["status"]) == ["ok", "envelope_violated"]
    assert frame["envelope"][1] == "z > 35 m at t = 12 s"


def test_a_rerun_with_another_spec_is_refused(tmp_path: Path) -> None:
    qc.sweep(spec_of('[set]\nt_end = 20.0\n[grid]\n"horizon.length" = [1.8]'), out=tmp_path / "r")
    with pytest.raises(SweepSpecError, match=r"holds another sweep \(grid was"):
        qc.sweep(spec_of('[set]\nt_end = 20.0\n[grid]\n"horizon.length" = [1.9]'), out=tmp_path / "r")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    with pytest.raises(SweepSpecError, match="is no sweep folder"):
        qc.sweep(spec_of('[grid]\n"horizon.length" = [1.8]'), out=tmp_path / "other")


def test_time_series_are_kept_on_request(tmp_path: Path) -> None:
    spec = spec_of(MIXED.replace("runs = 3", "runs = 1"))
    qc.sweep(spec, out=tmp_path / "s", save_series=True)
    stored = qc.RunResult.load(tmp_path / "s" / "series" / "run-00000003")
    expected = hand_built(0)  # runs = 1: run 3 is point 3 with the draw of index 3
    expected.horizon.length, expected.x0[8], expected.P[5, 5] = 2.2, 14.0, 0.002
    rng = np.random.default_rng(np.random.SeedSequence([11, 3]))
    expected.quantum.dq_rel = math.exp(rng.uniform(math.log(5e-4), math.log(3e-3)))
    direct = qc.run(expected)
    assert stored.scenario == expected
    assert np.array_equal(stored.x, direct.x) and np.array_equal(stored.u, direct.u)
    qc.sweep(spec, out=tmp_path / "none")
    assert not (tmp_path / "none" / "series").exists()


def test_command_line_sweep_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec_file = tmp_path / "hz.toml"
    spec_file.write_text('base = "paper"\n[set]\nt_end = 30.0\n[grid]\n"quantum.dq_rel" = [5e-4, 1e-3, 3e-3]\n'
                         '"horizon.policy" = ["fixed", "at_least"]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(spec_file), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "6 runs (6 computed now): 6 ok, 0 failed, 0 envelope_violated" in printed
    assert len(load_sweep(out)) == 6
    assert (out / "spec.toml").read_text() == spec_file.read_text()
    assert main(["plot", str(out), "--out", str(tmp_path / "figures")]) == 0
    names = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert names == ["distributions.png", "vs_horizon.policy.png", "vs_quantum.dq_rel.png"]
    assert all((tmp_path / "figures" / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names)
    # Without --out the figures go beside the table, where the sweep's own message says.
    assert main(["plot", str(out)]) == 0
    assert sorted(p.name for p in (out / "figures").iterdir()) == names


def test_a_varied_keys_axis_names_its_unit() -> None:
    """The vs_KEY figures' x axis: the schema's unit of a scenario key, the plant's of a state's
    or input's, none where neither says (an objective's reference)."""
    from qsscontrol.studies.sweeps import _key_label, _plant_units

    units = _plant_units(Path("no such base.toml"))  # the preset's plant
    assert [_key_label(key, units) for key in ("horizon.length", "quantum.dq_rel", "t_end", "states.z.initial",
                                               "inputs.delta_s.rate_limit", "objectives[1].references[0]")] == [
        "horizon.length [s]", "quantum.dq_rel [-]", "t_end [s]", "states.z.initial [m]",
        "inputs.delta_s.rate_limit [rad/s]", "objectives[1].references[0]"]


def test_ctrl_c_on_the_command_line_keeps_whole_batches_and_the_rerun_finishes(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import subprocess

    spec_file = tmp_path / "many.toml"
    spec_file.write_text("runs = 200\n[set]\nt_end = 10.0\n[random]\n"
                         '"horizon.length" = { distribution = "uniform", low = 1.7, high = 2.0 }\n')
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "qsscontrol", "sweep", str(spec_file), "--out", str(out),
                                "--batch-size", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not list((out / "runs").glob("part-*.parquet")) and time.monotonic() < deadline:
            assert process.poll() is None, process.communicate()
            time.sleep(0.005)
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 130, stderr
    assert "qsscontrol sweep: stopped;" in stderr and "run the same command to compute the rest" in stderr
    kept = raw_indices(out)  # every stored file reads whole
    assert 1 <= len(kept) < 200 and len(set(kept)) == len(kept)

    executed: list[int] = []
    original = sweep_module.run_row
    def counting(index: int, *args: Any) -> dict[str, Any]:
        executed.append(index)
        return original(index, *args)

    monkeypatch.setattr(sweep_module, "run_row", counting)
    frame = qc.sweep(spec_file, out=out)
    assert sorted(executed + kept) == list(range(200))
    assert list(frame["index"]) == list(range(200))
