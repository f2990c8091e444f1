"""Results: labelled pandas frame, exact save/load, and the analysis helpers."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol.analysis import (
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


def test_to_pandas_is_indexed_by_time_with_units(paper_run: qc.RunResult) -> None:
    frame = paper_run.to_pandas()
    assert frame.index.name == "t [s]"
    assert np.array_equal(frame.index.to_numpy(), paper_run.t)
    for column in ["u [m/s]", "q [rad/s]", "z [m]", "psi [rad]", "delta_s [rad]", "n [rpm]",
                   "delta_s_dot [rad/s]", "n_dot [rpm/s]", "depth.z reference [m]", "speed.u reference [m/s]",
                   "depth objective [-]", "tau [s]", "waypoint [-]"]:
        assert column in frame.columns, column
    assert np.array_equal(frame["z [m]"].to_numpy(), paper_run.state("z"))
    assert np.array_equal(frame["n_dot [rpm/s]"].to_numpy(), paper_run.u_dot[:, 5])
    assert np.array_equal(frame["depth.z reference [m]"].to_numpy(), paper_run.reference("depth.z"))
    assert np.array_equal(frame["heading objective [-]"].to_numpy(), paper_run.objective_value("heading"))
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
        (b'{"format": "qsscontrol-result", "stats": {}}', "missing key 'scenario_toml'"),
        ("\u00e9t\u00e9".encode("latin-1"), "not UTF-8 text"),
    ],
    ids=["not_json", "a_list", "version_a_string", "missing_scenario", "latin1"],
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
    with pytest.raises(ValueError, match=rf"^{re.escape(str(summary))}: 'stats' must be an object, got str"):
        qc.RunResult.load(summary)


def _write_one_array(npz: Path) -> None:
    with npz.open("wb") as file:  # .npy content under the .npz name
        np.save(file, np.zeros(3))


def _rewrite_npz(npz: Path, change) -> None:
    with np.load(npz, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    change(arrays)
    np.savez(npz, **arrays)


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
    ],
    ids=["empty", "cut_zip", "text", "npy", "missing_array", "short_array", "t_2d"],
)
def test_load_refuses_damaged_arrays(short_run: qc.RunResult, tmp_path: Path, damage, expected: str) -> None:
    npz, _ = short_run.save(tmp_path / "run")
    damage(npz)
    with pytest.raises(ValueError) as error:
        qc.RunResult.load(npz)
    assert str(error.value).startswith(f"{npz}: ") and expected in str(error.value), str(error.value)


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
    assert 80.0 < depth.settling_time < 150.0  # within 1 m by 150 s (the acceptance criterion)
    # The adaptive horizon keeps the stern plane's sign right while the dive slows the vehicle,
    # so it dives harder than the fixed 1.8 s did (2.4 m, 12 %, against 1.2 m).
    assert 0.0 < depth.overshoot < 2.5
    assert depth.overshoot_percent == pytest.approx(100 * depth.overshoot / 20.0)
    assert abs(depth.final_error) < 0.3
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
    for u in usage.values():
        assert 0.0 <= u.fraction_at_limit <= 1.0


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
    from qsscontrol.analysis import local_update_rate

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
