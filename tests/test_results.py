"""Results: labelled pandas frame, exact save/load, and the analysis helpers."""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol.results.analysis import (
    actuator_usage,
    control_update_stats,
    iae_per_term,
    integrated_absolute_error,
    overshoot,
    settling_time,
    summarize,
    term_response,
)

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


@pytest.fixture(scope="module")
def paper_run() -> qc.RunResult:
    return qc.run(qc.paper_scenario())


@pytest.fixture(scope="module")
def eventful_run() -> qc.RunResult:
    """Short, with a fault, a reallocation and waypoints: every part of a result is non-trivial."""
    s = qc.Scenario.from_toml(SCENARIOS / "box.toml")
    s.t_end = 200.0
    s.faults = [qc.InputFault(150.0, "delta_s", 0.0)]
    s.reallocations = [qc.Reallocation(150.0, "depth", ["delta_bs", "delta_bp"])]
    return qc.run(s)


def test_to_pandas_has_plain_column_names_and_units_in_attrs(paper_run: qc.RunResult) -> None:
    """Plain column names (not "z [m]"), the units in attrs."""
    frame = paper_run.to_pandas()
    assert frame.index.name == "t"
    assert np.array_equal(frame.index.to_numpy(), paper_run.t)
    expected_units = {
        "t": "s", "u": "m/s", "q": "rad/s", "z": "m", "psi": "rad", "delta_s": "rad", "n": "rpm",
        "delta_s_dot": "rad/s", "n_dot": "rpm/s", "depth.z reference": "m", "speed.u reference": "m/s",
        "depth objective": "-", "tau": "s", "waypoint": "-",
    }
    units = frame.attrs["units"]
    for column, unit in expected_units.items():
        assert column == "t" or column in frame.columns, column
        assert units[column] == unit, column
    assert set(units) == {"t", *frame.columns}
    assert np.array_equal(frame["z"].to_numpy(), paper_run.state("z"))
    assert np.array_equal(frame["n_dot"].to_numpy(), paper_run.u_dot[:, 5])
    assert np.array_equal(frame["depth.z reference"].to_numpy(), paper_run.reference("depth.z"))
    assert np.array_equal(frame["heading objective"].to_numpy(), paper_run.objective_value("heading"))
    assert len(frame.columns) == 12 + 6 + 6 + 4 + 3 + 2
    assert frame.attrs["stats"]["control_calculations"] == paper_run.stats["control_calculations"]


def test_save_and_load_round_trip_exactly(eventful_run: qc.RunResult, tmp_path: Path) -> None:
    npz, summary = eventful_run.save(tmp_path / "run.npz")
    assert npz.name == "run.npz" and summary.name == "run.json"
    for path in (npz, tmp_path / "run.json", tmp_path / "run"):
        back = qc.RunResult.load(path)
        for name in ["t", "x", "u", "u_dot", "horizon", "objective_values", "references", "waypoint_index"]:
            a, b = getattr(eventful_run, name), getattr(back, name)
            assert a.dtype == b.dtype and np.array_equal(a, b), name
        assert back.reference_labels == eventful_run.reference_labels
        assert back.waypoint_reached_times == eventful_run.waypoint_reached_times
        assert back.waypoint_reached_distances == eventful_run.waypoint_reached_distances
        assert back.state_names == eventful_run.state_names and back.input_names == eventful_run.input_names
        assert back.stats == eventful_run.stats
        assert back.scenario == eventful_run.scenario
        assert (back == eventful_run) is True  # every field at once
    assert back.to_pandas().equals(eventful_run.to_pandas())


def test_saved_files_are_open_formats(eventful_run: qc.RunResult, tmp_path: Path) -> None:
    import json

    eventful_run.save(tmp_path)  # a directory: result.npz and result.json inside
    meta = json.loads((tmp_path / "result.json").read_text())
    assert meta["format"] == "qsscontrol-result" and meta["arrays"] == "result.npz"
    assert "[[waypoints]]" in meta["scenario_toml"]
    with np.load(tmp_path / "result.npz", allow_pickle=False) as data:
        assert data["x"].shape == eventful_run.x.shape


def test_load_refuses_other_json(tmp_path: Path) -> None:
    (tmp_path / "other.json").write_text('{"format": "something"}')
    (tmp_path / "other.npz").write_bytes(b"")
    with pytest.raises(ValueError, match="not a qsscontrol result"):
        qc.RunResult.load(tmp_path / "other.json")


@pytest.fixture(scope="module")
def short_run() -> qc.RunResult:
    s = qc.paper_scenario()
    s.t_end = 10.0
    return qc.run(s)


def _without(mapping: dict, key: str) -> dict:
    return {k: v for k, v in mapping.items() if k != key}


@pytest.mark.parametrize("key", ["scenario_toml", "stats", "state_names", "reference_labels", "waypoint_reached_times"])
def test_load_names_the_file_and_a_missing_key(short_run: qc.RunResult, tmp_path: Path, key: str) -> None:
    import json

    _, summary = short_run.save(tmp_path / "run")
    summary.write_text(json.dumps(_without(json.loads(summary.read_text()), key)))
    with pytest.raises(ValueError, match=rf"^{re.escape(str(summary))}: missing key '{key}'") as error:
        qc.RunResult.load(tmp_path / "run")
    assert not isinstance(error.value, KeyError)


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"not json at all", "not a qsscontrol result (not JSON"),
        (b"[1, 2, 3]", "not a qsscontrol result (format None)"),
        (b'{"format": "qsscontrol-result", "format_version": "1"}', "'format_version' must be an integer"),
        (b'{"format": "qsscontrol-result", "format_version": 2, "stats": {}}', "missing key 'scenario_toml'"),
        (b'{"format": "qsscontrol-result", "format_version": 1}', "written by an older qsscontrol (format 1"),
        ("\u00e9t\u00e9".encode("latin-1"), "not UTF-8 text"),
    ],
    ids=["not_json", "a_list", "version_a_string", "missing_scenario", "format_1", "latin1"],
)
def test_load_refuses_foreign_or_damaged_json(short_run: qc.RunResult, tmp_path: Path, content: bytes, expected: str) -> None:
    _, summary = short_run.save(tmp_path / "run")
    summary.write_bytes(content)
    with pytest.raises(ValueError) as error:
        qc.RunResult.load(summary)
    assert str(error.value).startswith(f"{summary}: ") and expected in str(error.value), str(error.value)


def test_load_names_a_wrong_key_type(short_run: qc.RunResult, tmp_path: Path) -> None:
    import json

    _, summary = short_run.save(tmp_path / "run")
    meta = json.loads(summary.read_text())
    meta["stats"] = "fast"
    summary.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=rf"^{re.escape(str(summary))}: 'stats' must be an object, got a string"):
        qc.RunResult.load(summary)


def _write_one_array(npz: Path) -> None:
    with npz.open("wb") as file:  # .npy content under the .npz name
        np.save(file, np.zeros(3))


def _rewrite_npz(npz: Path, change) -> None:
    with np.load(npz, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    change(arrays)
    np.savez(npz, **arrays)


def _record(npz: Path) -> None:
    """Makes the .json beside `npz` record the .npz as it is now (checksum, and shapes and
    dtypes where it still loads): a damaged pair that passes the checksum, as a tool that
    rewrites both files might leave it. What `load` finds then is its own check's doing."""
    import hashlib
    import json

    summary = npz.with_suffix(".json")
    meta = json.loads(summary.read_text())
    meta["arrays_sha256"] = hashlib.sha256(npz.read_bytes()).hexdigest()
    try:
        with np.load(npz, allow_pickle=False) as data:
            for name in data.files:
                meta["array_shapes"][name] = list(data[name].shape)
                meta["array_dtypes"][name] = data[name].dtype.str
    except Exception:  # noqa: BLE001  (damaged beyond reading: keep what it recorded)
        pass
    summary.write_text(json.dumps(meta))


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        (lambda npz: npz.write_bytes(b""), "not a qsscontrol result's arrays (No data left in file)"),
        (lambda npz: npz.write_bytes(b"PK\x03\x04 cut short"), "not a qsscontrol result's arrays"),
        (lambda npz: npz.write_bytes(b"some text"), "not a qsscontrol result's arrays"),
        (_write_one_array, "one array, not an .npz archive"),
        (lambda npz: _rewrite_npz(npz, lambda a: a.pop("u_dot")), "missing array 'u_dot'"),
        (lambda npz: _rewrite_npz(npz, lambda a: a.update(x=a["x"][:-1])), "array 'x' has shape"),
        (lambda npz: _rewrite_npz(npz, lambda a: a.update(t=a["t"][:, None])), "array 't' has shape"),
        (lambda npz: _rewrite_npz(npz, lambda a: a.update(u=a["u"][:, :5])), "one column per entry of 'input_names'"),
        (lambda npz: _rewrite_npz(npz, lambda a: a.update(horizon=np.stack([a["horizon"]] * 2, axis=1))),
         "array 'horizon' has shape"),
        (lambda npz: _rewrite_npz(npz, lambda a: a.update(control_counts=a["control_counts"].astype(float))),
         "array 'control_counts' has dtype float64, expected integer numbers"),
        (lambda npz: _rewrite_npz(npz, lambda a: a.update(objective_values=a["objective_values"][:, :2])),
         "expected one column per objective of the scenario (3)"),
    ],
    ids=["empty", "cut_zip", "text", "npy", "missing_array", "short_array", "t_2d", "narrow_u", "horizon_2d",
         "counts_float", "objective_dropped"],
)
def test_load_refuses_damaged_arrays(short_run: qc.RunResult, tmp_path: Path, damage, expected: str) -> None:
    """Damaged arrays that still pass the .json's checksum (it is recorded
    again after the damage) are refused by their own checks, naming the .npz; without the
    recorded checksum the same damage is refused as a mismatched pair."""
    npz, summary = short_run.save(tmp_path / "run")
    damage(npz)
    with pytest.raises(ValueError, match=rf"^{re.escape(str(npz))}: does not match run.json \(its SHA-256 differs"):
        qc.RunResult.load(npz)
    _record(npz)
    with pytest.raises(ValueError) as error:
        qc.RunResult.load(npz)
    assert str(error.value).startswith((f"{npz}: ", f"{summary}: ")) and expected in str(error.value), str(error.value)


def _edit_json(summary: Path, change) -> None:
    import json

    meta = json.loads(summary.read_text())
    change(meta)
    summary.write_text(json.dumps(meta))


def _nested(depth: int) -> list:
    value: list = [1]
    for _ in range(depth - 1):
        value = [value]
    return value


def _cut_scenario(meta: dict) -> None:
    """Cuts scenario_toml after its first objective (it still parses, with one objective) and
    records its new checksum."""
    import hashlib

    text = meta["scenario_toml"]
    meta["scenario_toml"] = text[: text.index("[[objectives]]", text.index("[[objectives]]") + 1)]
    meta["scenario_sha256"] = hashlib.sha256(meta["scenario_toml"].encode()).hexdigest()


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (lambda m: m.update(state_names=m["state_names"][:-1]), "one column per entry of 'state_names'"),
        (lambda m: m.update(input_names=m["input_names"][::-1]), "'input_names' must be the plant's"),
        (lambda m: m.update(state_names=[1] * 12), "state_names[0] must be a string, got an integer"),
        (lambda m: m.update(reference_labels=m["reference_labels"][:-1]),
         "one column per entry of 'reference_labels'"),
        (lambda m: m["reference_labels"].reverse(), "do not match the scenario's objective terms"),
        (lambda m: m.update(waypoint_reached_times=["soon"]), "waypoint_reached_times[0] must be a number, got a string"),
        (lambda m: m.update(waypoint_reached_times=[1.0]), "'waypoint_reached_times' has 1 entries, "
                                                           "'waypoint_reached_distances' 0"),
        (lambda m: m.update(waypoint_reached_times=[1.0], waypoint_reached_distances=[2.0]),
         "1 waypoints reached, but the scenario has 0"),
        (lambda m: m["stats"].pop("integrator_events"), "stats: missing 'integrator_events'"),
        (lambda m: m["stats"].update(qss2=None), "stats.qss2 must be a number, got null"),
        (lambda m: m.update(scenario_toml=m["scenario_toml"][:-200]), "'scenario_toml' does not match its checksum"),
        (_cut_scenario, "'objective_names' ['speed', 'heading', 'depth'] do not match the scenario's ['speed']"),
        (lambda m: m["stats"].update(deep=_nested(25)), "JSON nested deeper than 20 levels"),
        (lambda m: m["array_shapes"].update(x=[-1, 12]), "array_shapes.x must be an array of sizes"),
        (lambda m: m.update(samples=201), "t has 101 samples, run.json says 201"),
        (lambda m: m.update(state_units=["m"] * 12), "'state_units' must be"),
        (lambda m: m.update(objective_names=["speed"]), "'objective_names' ['speed'] do not match"),
    ],
    ids=["short_state_names", "inputs_reordered", "names_not_strings", "short_labels", "labels_reordered",
         "time_a_string", "times_without_distances", "more_reached_than_waypoints", "stat_missing", "stat_null",
         "cut_scenario", "cut_scenario_rechecksummed", "nested", "negative_size", "samples", "units",
         "objective_names"],
)
def test_load_refuses_a_damaged_json_that_still_parses(short_run: qc.RunResult, tmp_path: Path, change,
                                                       expected: str) -> None:
    """A .json that parses but does not describe its arrays is refused (rather than loaded, for
    `qsscontrol plot` to crash on): every field's type and shape is checked, and the error
    names the file."""
    npz, summary = short_run.save(tmp_path / "run")
    _edit_json(summary, change)
    with pytest.raises(ValueError) as error:
        qc.RunResult.load(summary)
    message = str(error.value)
    assert message.startswith((f"{summary}: ", f"{npz}: ")) and expected in message, message


def test_load_of_a_deeply_nested_json_is_a_clear_error(tmp_path: Path) -> None:
    """JSON nested 100,000 deep is a ValueError naming the file, not a RecursionError out of `load`."""
    summary = tmp_path / "run.json"
    summary.write_text("[" * 100_000 + "]" * 100_000)
    (tmp_path / "run.npz").write_bytes(b"")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(summary))}: not a qsscontrol result \(JSON nested too deeply"):
        qc.RunResult.load(summary)


def test_load_of_a_deeply_nested_scenario_is_a_clear_error(short_run: qc.RunResult, tmp_path: Path) -> None:
    """A scenario_toml nested 100,000 deep (with its checksum recorded) made the TOML reader
    raise RecursionError out of `load`."""
    import hashlib

    npz, summary = short_run.save(tmp_path / "run")
    deep = "t_end = " + "[" * 100_000 + "]" * 100_000 + "\n"
    _edit_json(summary, lambda m: m.update(scenario_toml=deep, scenario_sha256=hashlib.sha256(deep.encode()).hexdigest()))
    with pytest.raises(ValueError, match=rf"^{re.escape(str(summary))} \(scenario_toml\): not a scenario: arrays or tables nested too deeply"):
        qc.RunResult.load(npz)


def test_saved_json_records_every_array_and_the_npz_checksum(short_run: qc.RunResult, tmp_path: Path) -> None:
    """The .json names each array's shape and dtype and the SHA-256 of the .npz bytes (hashlib
    over the file as written: the reference), and of the scenario text."""
    import hashlib
    import json

    npz, summary = short_run.save(tmp_path / "run")
    meta = json.loads(summary.read_text())
    assert meta["format_version"] == 2
    assert meta["arrays_sha256"] == hashlib.sha256(npz.read_bytes()).hexdigest()
    assert meta["scenario_sha256"] == hashlib.sha256(meta["scenario_toml"].encode("utf-8")).hexdigest()
    n = len(short_run.t)
    assert meta["array_shapes"] == {"t": [n], "x": [n, 12], "u": [n, 6], "u_dot": [n, 6], "horizon": [n],
                                    "control_counts": [n], "objective_values": [n, 3], "references": [n, 4],
                                    "waypoint_index": [n]}
    assert meta["array_dtypes"] == {name: ("<i4" if name == "waypoint_index" else "<i8" if name == "control_counts"
                                           else "<f8") for name in meta["array_shapes"]}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json", "run.npz"]  # no temporaries left


@pytest.fixture(scope="module")
def other_run() -> qc.RunResult:
    s = qc.paper_scenario()
    s.t_end = 20.0  # a different number of samples from short_run's 101
    return qc.run(s)


def test_a_crash_between_the_two_renames_leaves_a_pair_load_refuses(short_run: qc.RunResult, other_run: qc.RunResult,
                                                                    tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """`save` replaces result.npz and then result.json; a crash in between leaves new arrays
    beside the old JSON, which `load` refuses rather than take as one result (201 samples
    against a JSON saying 101). The crash is simulated by an os.replace that fails on
    its second call (the .json's rename)."""
    from qsscontrol.results import run_result as results

    npz, summary = short_run.save(tmp_path)
    replace, calls = results.os.replace, []

    def crash_on_second(source: str, target: str) -> None:
        calls.append(Path(target).name)
        if len(calls) == 2:
            raise KeyboardInterrupt  # the process dies here
        replace(source, target)

    monkeypatch.setattr(results.os, "replace", crash_on_second)
    with pytest.raises(KeyboardInterrupt):
        other_run.save(tmp_path)
    monkeypatch.undo()
    assert calls == ["result.npz", "result.json"]  # the arrays first, the JSON last
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json", "result.npz"]  # temporaries removed
    with pytest.raises(ValueError, match=rf"^{re.escape(str(npz))}: does not match result.json"):
        qc.RunResult.load(tmp_path)


def test_a_save_killed_while_writing_leaves_the_previous_result(short_run: qc.RunResult, other_run: qc.RunResult,
                                                                tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A save killed mid-write leaves the previous result, not one at 0 bytes: the arrays go to
    a temporary first, so the old pair stays whole and loads equal to what was saved."""
    from qsscontrol.results import run_result as results

    short_run.save(tmp_path)

    def dies_half_way(file, **arrays) -> None:
        file.write(b"PK\x03\x04 half an archive")
        raise KeyboardInterrupt

    monkeypatch.setattr(results.np, "savez_compressed", dies_half_way)
    with pytest.raises(KeyboardInterrupt):
        other_run.save(tmp_path)
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json", "result.npz"]
    assert qc.RunResult.load(tmp_path) == short_run


def test_saved_files_get_the_usual_permissions(short_run: qc.RunResult, tmp_path: Path) -> None:
    """The temporaries behind the atomic save are made private (mode 0600 by mkstemp); the
    renamed files must still get the mode any new file gets under the umask (0644 under 022),
    like the scenario.toml and figures written beside them."""
    previous = os.umask(0o022)
    try:
        npz, summary = short_run.save(tmp_path / "run")
    finally:
        os.umask(previous)
    assert [stat.S_IMODE(p.stat().st_mode) for p in (npz, summary)] == [0o644, 0o644]


def test_a_truncated_npz_is_refused(short_run: qc.RunResult, tmp_path: Path) -> None:
    """A .npz cut short (a copy or a download stopped half way) is refused by
    the checksum, naming the file."""
    npz, _ = short_run.save(tmp_path / "run")
    npz.write_bytes(npz.read_bytes()[: npz.stat().st_size // 2])
    with pytest.raises(ValueError, match=rf"^{re.escape(str(npz))}: does not match run.json"):
        qc.RunResult.load(npz)


def test_a_swapped_json_is_refused(short_run: qc.RunResult, other_run: qc.RunResult, tmp_path: Path) -> None:
    """The .json of another result beside an .npz (copied over it) is refused,
    although both files are whole and of the same format."""
    npz, _ = short_run.save(tmp_path / "a" / "run")
    _, other_summary = other_run.save(tmp_path / "b" / "run")
    (tmp_path / "a" / "run.json").write_bytes(other_summary.read_bytes())
    with pytest.raises(ValueError, match=rf"^{re.escape(str(npz))}: does not match run.json"):
        qc.RunResult.load(npz)


def test_settling_time_overshoot_and_iae_on_a_known_signal() -> None:
    t = np.linspace(0.0, 10.0, 1001)
    y = 1.0 - np.exp(-t) * np.cos(2.0 * t)  # a damped step to 1
    # |e^-t cos 2t| leaves 0.05 for good on its way down from the peak at t = pi/2.
    from scipy.optimize import brentq

    last_exit = brentq(lambda s: np.exp(-s) * abs(np.cos(2 * s)) - 0.05, np.pi / 2, 3 * np.pi / 4)
    assert settling_time(t, y, 1.0, 0.05) == pytest.approx(last_exit, abs=0.011)
    assert settling_time(t, y, 1.0, 2.0) == 0.0
    assert settling_time(t, np.where(t < 9.995, 1.0, 3.0), 1.0, 0.1) is None  # leaves the band at the end
    # Peak of 1 - e^-t cos 2t past 1: at t = (pi - atan(1/2)) / 2.
    t_peak = (np.pi - np.arctan(0.5)) / 2
    assert overshoot(y, 0.0, 1.0) == pytest.approx(-np.exp(-t_peak) * np.cos(2 * t_peak), abs=1e-4)
    assert overshoot(1.0 - y, 1.0, 0.0) == pytest.approx(overshoot(y, 0.0, 1.0))  # a step down
    assert integrated_absolute_error(t, np.ones_like(t) * 3.0, 1.0) == pytest.approx(20.0)


def test_term_response_of_the_paper_depth_step(paper_run: qc.RunResult) -> None:
    depth = term_response(paper_run, "depth.z", band=1.0)
    assert depth.start == 10.0 and depth.target == 30.0 and depth.unit == "m"
    # Lower bound from physics, not from the run: the last 19 m of the dive (to within the 1 m
    # band) cannot go faster than u sin(theta) with u <= 1.5 m/s and |theta| <= 40 deg (the safe
    # envelope), 19.7 s. Upper: within 1 m by 150 s, implied by the paper run's outcome
    # (within 0.3 m from 150 s).
    assert 19.0 / (1.5 * np.sin(np.radians(40.0))) < depth.settling_time < 150.0
    # A regression guard, not a reference: the default dives past the reference by 2.13 m
    # (10.7 % of the step; 1.03 m with the fixed 1.8 s horizon, README's outcome table); 2.5 m
    # flags a change of the dive of more than about 0.4 m.
    assert 0.0 < depth.overshoot < 2.5
    assert depth.overshoot_percent == pytest.approx(100 * depth.overshoot / 20.0)
    # The paper run's outcome (README's outcome table): within 0.16 m over the last 100 s, so at 300 s too.
    assert abs(depth.final_error) < 0.16
    assert depth.iae == pytest.approx(iae_per_term(paper_run)["depth.z"])
    heading = term_response(paper_run, "heading.psi", band=0.02)
    assert heading.settling_time < 60.0


def test_actuator_usage(paper_run: qc.RunResult) -> None:
    usage = actuator_usage(paper_run)
    assert set(usage) == set(paper_run.input_names)
    assert usage["delta_b"].travel == 0.0 and usage["delta_b"].time_at_limit == 0.0
    assert usage["n"].unit == "rpm" and usage["n"].travel == pytest.approx(paper_run.input("n")[-1] - paper_run.input("n")[0], rel=0.05)
    stern = usage["delta_s"]
    assert stern.travel >= stern.max - stern.min > 0
    assert usage["n"].fraction_at_limit == 0.0  # 875 -> 1194 rpm, never at 0 or 1500 rpm


def test_control_update_stats(paper_run: qc.RunResult) -> None:
    stats = control_update_stats(paper_run)
    assert stats["control_calculations"] == paper_run.stats["control_calculations"]
    assert stats["mean_update_rate_hz"] == pytest.approx(paper_run.stats["mean_update_rate_hz"])
    assert stats["mean_interval_s"] == pytest.approx(1.0 / stats["mean_update_rate_hz"])
    # Adaptive: never below T = 1.8 s; longer while the dive slows the vehicle, never past the
    # largest T 2^j within the 60 s cap.
    assert stats["tau_min_s"] == 1.8 and 1.8 < stats["tau_max_s"] <= 57.6
    assert 0.5 < stats["tau_at_floor_fraction"] < 1.0


def test_summarize_is_json_ready(eventful_run: qc.RunResult) -> None:
    import json

    summary = json.loads(json.dumps(summarize(eventful_run)))
    assert set(summary["terms"]) == set(eventful_run.reference_labels)
    assert [w["reached"] for w in summary["waypoints"]][:1] == [True]


def test_local_update_rate_counts_the_core_calculations(paper_run: qc.RunResult) -> None:
    from qsscontrol.results.analysis import local_update_rate

    r = paper_run
    per_interval = local_update_rate(r, window_s=0.0)
    # Integrated over the run, the per-interval rate gives back every calculation after t = 0.
    total = np.sum(per_interval * np.diff(r.t))
    assert total == pytest.approx(r.control_counts[-1] - r.control_counts[0])
    assert r.control_counts[-1] == r.stats["control_calculations"]
    # A window as long as the run gives the mean rate at its end.
    whole = local_update_rate(r, window_s=r.t[-1])
    assert whole[-1] == pytest.approx((r.control_counts[-1] - r.control_counts[0]) / r.t[-1])
    assert np.all(local_update_rate(r) >= 0)


def _paths(value, prefix=()):
    """Every path into a JSON tree (keys and list indices), the root excluded."""
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, child in items:
        yield (*prefix, key)
        yield from _paths(child, (*prefix, key))


def test_load_of_randomly_damaged_json_raises_only_value_error(short_run: qc.RunResult, tmp_path: Path) -> None:
    """A sweep beside the targeted cases above: whatever one value of the .json is
    replaced by (or removed), `load` raises ValueError naming the file, never TypeError,
    KeyError, IndexError or anything from deeper down. The only damage it cannot see is a
    statistic replaced by another number (the statistics are not checksummed; entries beyond
    the counts and times, lists of records, are kept as they are) and another
    string in the two notes "qsscontrol" (the writer's version) and "arrays" (the .npz's name
    when saved: a pair may be renamed). 300 seeded cases over every path of the tree."""
    import json
    import random

    npz, summary = short_run.save(tmp_path / "run")
    original = json.loads(summary.read_text())
    paths = list(_paths(original))
    replacements = [None, True, 0, -1, 2**70, 1e308, float("nan"), "", "x", [], {}, [1, "a"], {"k": None}]
    rng = random.Random(9)
    for _ in range(300):
        meta = json.loads(json.dumps(original))
        path = rng.choice(paths)
        parent = meta
        for key in path[:-1]:
            parent = parent[key]
        if rng.random() < 0.2:
            del parent[path[-1]]
        else:
            parent[path[-1]] = rng.choice(replacements)
        if json.dumps(meta) == json.dumps(original):
            continue  # replaced by what was there
        summary.write_text(json.dumps(meta))
        try:
            qc.RunResult.load(npz)
        except ValueError as error:
            assert str(error).startswith((f"{summary}", f"{npz}")), (path, str(error))
        else:
            value = parent.get(path[-1]) if isinstance(parent, dict) else parent[path[-1]]
            from qsscontrol.results.run_result import STATS_KEYS

            number = isinstance(value, (int, float)) and not isinstance(value, bool)
            note = path in (("qsscontrol",), ("arrays",)) and isinstance(value, str)
            counted = path[0] == "stats" and len(path) == 2 and path[1] in STATS_KEYS and number
            other_stat = path[0] == "stats" and len(path) >= 2 and path[1] not in STATS_KEYS  # kept as it is
            assert counted or other_stat or note, (path, value)


def test_statistics_beyond_the_counts_round_trip(short_run: qc.RunResult, tmp_path: Path) -> None:
    """A statistic that is a list of records (with nulls) saves and loads equal: `load` checks
    the counts and times it needs and keeps the rest as written."""
    import copy

    other = copy.deepcopy(short_run)
    other.stats["envelope_violations"] = [{"time": 1.5, "rule": "depth", "state": "z", "value": -0.2,
                                          "lower": 0.0, "upper": None}]
    other.save(tmp_path)
    assert (qc.RunResult.load(tmp_path) == other) is True
