"""The comparison matrix (scripts/compare_matrix.py) on a selection of its cases: three envelope
cases and the box under the PID and sliding-mode baselines in the QSS2 loop.

The runs complete with the table's metrics; the cases found to fly meet the criteria (the paper-like
manoeuvre's and the envelope cases': depth within 0.5 m and heading within 0.02 rad over the last 100 s, no
surface breach, |theta| <= 40 deg, |phi| <= 10 deg; the box: every waypoint reached); the
documented failures fail in the documented way (README "Controllers side by side"), so that a
change to either shows. The overlay figures have one line per controller in every panel.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from qsscontrol import _core
from qsscontrol.studies.comparison import ComparisonResult, compare, run_outcome
from qsscontrol.studies.comparison_metrics import ENVELOPE_CRITERIA, hold_outcome, wrap_angle

ROOT = Path(__file__).resolve().parents[1]


def _load_matrix() -> Any:
    spec = importlib.util.spec_from_file_location("compare_matrix", ROOT / "scripts" / "compare_matrix.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    sys.modules["compare_matrix"] = module
    spec.loader.exec_module(module)
    return module


matrix = _load_matrix()
CASES = {c.name: c for c in matrix.cases()}
SELECTION = ("heading_+3.0", "depth_+40", "speed_1.8", "speed_0.6", "box")
BASELINES = ("pid", "smc")
# What the baselines do on the selection (measured; README "Controllers side by side"): the
# failed criteria per case and controller; an empty set flies. The one failure: at 0.6 m/s the
# sliding mode's 3 m depth-error clamp commands a shallow dive (5.7 deg) with a fifth of the
# planes' authority at 1.5 m/s, so it arrives late: 0.58 m short when the last 100 s begin.
EXPECTED: dict[tuple[str, str], set[str]] = {(case, kind): set() for case in SELECTION for kind in BASELINES}
EXPECTED[("speed_0.6", "smc")] = {"depth"}


@pytest.fixture(scope="module")
def flown() -> dict[str, tuple[ComparisonResult, list[dict[str, Any]]]]:
    out = {}
    for name in SELECTION:
        result, rows, _ = matrix.run_case(CASES[name], BASELINES)
        out[name] = (result, rows)
    return out


def test_the_matrix_has_every_scenario_of_the_harness() -> None:
    names = set(CASES)
    envelope = {p.stem for p in (ROOT / "scenarios" / "envelope").glob("*.toml")}
    assert len(envelope) == 21 and envelope <= names
    assert {"paper", "box", "remus100", "paper_stuck_stern"} <= names
    stuck = CASES["paper_stuck_stern"].scenario()
    assert [(f.time, f.input, f.value) for f in stuck.faults] == [(matrix.STUCK_TIME, "delta_s", 0.0)]


def test_runs_complete_with_the_metrics(flown: dict) -> None:
    for name, (result, rows) in flown.items():
        assert [r["controller"] for r in rows] == list(BASELINES), name
        for r in rows:
            run = result.runs[r["controller"]]
            assert np.all(np.isfinite(run.x)), name
            # The baselines sample at 20 Hz from 0 to t_end: one timed update per sample.
            t_end = float(run.t[-1])
            assert r["updates"] == round(t_end / 0.05) + 1 == run.update_times.size, name
            assert 0 < r["cpu_median_us"] <= r["cpu_p99_us"]
            for key in ("depth_iae_ms", "heading_iae_rads", "max_pitch_deg", "max_roll_deg", "delta_s_travel_rad",
                        "delta_r_travel_rad"):
                assert isinstance(r[key], float) and math.isfinite(r[key]), (name, key)
            # The table's figures against the samples.
            assert r["max_pitch_deg"] == pytest.approx(math.degrees(np.abs(run.state("theta")).max()), rel=1e-12)
            assert r["delta_s_travel_rad"] == pytest.approx(float(np.abs(np.diff(run.input("delta_s"))).sum()),
                                                            rel=1e-12)
            assert r["envelope_violations"] == len(run.stats["envelope_violations"])


def test_outcomes_against_the_criteria(flown: dict) -> None:
    for name, (result, rows) in flown.items():
        for r in rows:
            run = result.runs[r["controller"]]
            expected = EXPECTED[(name, r["controller"])]
            assert set(filter(None, r["failed"].split(","))) == expected, (name, r["controller"], r)
            assert r["flies"] == (not expected)
            if name == "box":
                continue
            # The envelope rule recomputed here from the samples: the last 100 s against the final references.
            last = run.t >= run.t[-1] - 100.0
            z_ref = run.references[-1, run.reference_labels.index("depth.z")]
            psi_ref = run.references[-1, run.reference_labels.index("heading.psi")]
            depth = float(np.abs(run.state("z")[last] - z_ref).max())
            heading = float(np.abs(np.angle(np.exp(1j * (run.state("psi")[last] - psi_ref)))).max())
            assert ("depth" in expected) == (depth > 0.5), (name, depth)
            assert ("heading" in expected) == (heading > 0.02), (name, heading)


def test_the_slow_sliding_mode_dive_is_late_not_unstable(flown: dict) -> None:
    result, rows = flown["speed_0.6"]
    run = result.runs["smc"]
    row = next(r for r in rows if r["controller"] == "smc")
    assert 0.5 < row["depth_error_m"] < 0.7
    error = np.abs(run.state("z") - 30.0)
    last = run.t >= run.t[-1] - 100.0
    assert error[-1] < 0.2 and np.all(np.diff(error[last]) <= 1e-9)  # closing monotonically
    assert row["max_pitch_deg"] < 6.0 and row["envelope_violations"] == 0


def test_the_box_reaches_every_waypoint_under_the_baselines(flown: dict) -> None:
    result, rows = flown["box"]
    for r in rows:
        run = result.runs[r["controller"]]
        assert r["waypoints"] == "4/4"
        times = run.stats["waypoint_reached_times"]
        assert times == sorted(times) and times[-1] < float(run.t[-1])
        # Guidance moves the references: the heading reference is not the scenario's constant.
        psi_ref = run.references[:, run.reference_labels.index("heading.psi")]
        assert np.ptp(psi_ref) > 1.0


def test_figures_one_line_per_controller(flown: dict, tmp_path: Path) -> None:
    result, _ = flown["heading_+3.0"]
    figures = result.figures()
    assert set(figures) == {"compare_states.png", "compare_inputs.png"}
    states = figures["compare_states.png"].axes
    assert [ax.get_ylabel().split()[0] for ax in states] == ["depth", "heading", "speed", "pitch", "roll"]
    for ax in states:
        labels = [line.get_label() for line in ax.get_lines()]
        assert [lab for lab in labels if lab in BASELINES] == list(BASELINES), ax.get_ylabel()
    # The references: dashed, one (black) where every controller had the same.
    for ax in states[:3]:
        refs = [line for line in ax.get_lines() if "reference" in line.get_label()]
        assert len(refs) == 1 and refs[0].get_linestyle() == "--", ax.get_ylabel()
    inputs = figures["compare_inputs.png"].axes
    assert [ax.get_ylabel().split()[0] for ax in inputs] == result.runs["pid"].input_names
    for ax in inputs:
        assert [line.get_label() for line in ax.get_lines()] == list(BASELINES)
    paths = result.plot(tmp_path)
    assert [p.name for p in paths] == ["compare_states.png", "compare_inputs.png"]
    assert all(p.stat().st_size > 1000 for p in paths)


def test_guided_references_are_drawn_per_controller(flown: dict) -> None:
    # Each vehicle's guidance aims from its own position: a dashed reference per controller.
    result, _ = flown["box"]
    heading = result.figures()["compare_states.png"].axes[1]
    refs = [line.get_label() for line in heading.get_lines() if line.get_linestyle() == "--"]
    assert refs == [f"{k} reference" for k in BASELINES]


def test_matrix_tables_are_written(flown: dict, tmp_path: Path) -> None:
    rows = [r for name in SELECTION for r in flown[name][1]]
    paths = matrix.write(tmp_path, rows)
    assert [p.name for p in paths] == ["matrix.csv", "matrix.md"]
    text = paths[1].read_text()
    assert text.count("| box |") == len(BASELINES)
    assert "| pid | " in text  # the envelope summary's rows


def test_hold_outcome_on_a_constructed_record() -> None:
    # A settled depth 0.4 m off and a heading error wrapping through pi: both within their bands.
    t = np.linspace(0.0, 200.0, 2001)
    z = np.full_like(t, 30.4)
    psi = np.full_like(t, -np.pi + 0.01)
    out = hold_outcome(t, z, psi, np.zeros_like(t), np.zeros_like(t), 30.0, np.pi - 0.005, ENVELOPE_CRITERIA)
    assert out.ok and out.depth_error == pytest.approx(0.4) and out.heading_error == pytest.approx(0.015)
    z[-1] = 31.0  # the last sample leaves the band
    theta = np.radians(np.linspace(0.0, 41.0, t.size))
    out = hold_outcome(t, z, psi, theta, np.zeros_like(t), 30.0, np.pi - 0.005, ENVELOPE_CRITERIA)
    assert out.failed == ("depth", "pitch")
    assert wrap_angle(np.array([np.pi, -np.pi, 3 * np.pi / 2])) == pytest.approx([-np.pi, -np.pi, -np.pi / 2])


def test_run_outcome_flags_envelope_violations(flown: dict) -> None:
    result, _ = flown["depth_+40"]
    run = result.runs["pid"]
    saved = run.stats["envelope_violations"]
    try:
        run.stats["envelope_violations"] = ["z >= 0: left at t = 1 s"]
        assert "envelope" in run_outcome(run).failed
    finally:
        run.stats["envelope_violations"] = saved


def test_a_reference_change_reaches_the_baselines_and_is_recorded() -> None:
    # speed_up: u_r 0.9 -> 1.8 m/s at 20 s, u_f to the trim rpm of 1.8 m/s (1432 rpm). The
    # baselines follow it and the recorded reference is the one they followed.
    result, rows, _ = matrix.run_case(CASES["speed_up"], BASELINES)
    for kind in BASELINES:
        run = result.runs[kind]
        u_ref = run.references[:, run.reference_labels.index("speed.u")]
        assert np.all(u_ref[run.t < 20.0] == 0.9) and np.all(u_ref[run.t >= 20.0] == 1.8)
        # The propeller ramps from the 0.9 m/s trim at its 1.2 rpm/s rate limit from 20 s on
        # (the first sample at 20 s holds the new command one period later).
        n = run.input("n")
        assert np.all(n[run.t <= 20.0] == n[0])
        assert n[-1] == pytest.approx(n[0] + 1.2 * (run.t[-1] - 20.0), abs=1.2 * 0.05 + 1e-9), kind
        assert np.all(np.diff(run.state("u")[run.t >= 40.0]) > 0)  # speeding up throughout
    assert all(r["flies"] for r in rows)


def test_a_controller_that_cannot_fly_is_reported_not_raised() -> None:
    # The stern plane stuck at +0.3 rad (dive) with the envelope's "stop": every controller pitches
    # past 40 deg (the bow planes cannot hold it); each row says so, and the matrix marks it failed.
    case = matrix.Case("stuck_dive", "fault", CASES["paper"].file, CASES["paper"].criteria)
    core = case.scenario()
    fault = _core.InputFault()
    fault.time, fault.input, fault.value = 5.0, "delta_s", 0.3
    core.faults, core.on_violation = [fault], "stop"
    result = compare(core, controllers=["pid", "smc"])
    assert result.runs == {}
    for row in result.rows:
        assert "safe envelope left" in row["error"] and "pitch within +-40 deg" in row["error"], row
    rows = matrix.matrix_rows(case, result)
    assert [r["flies"] for r in rows] == [False, False]
    assert all(r["failed"].startswith("error: safe envelope left") for r in rows)
