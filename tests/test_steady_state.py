"""Steady state of the paper's run: no porpoising, no chattering planes.

The criteria: over [600 s, 3600 s] depth within 0.1 m and heading within
0.005 rad of their references, every plane within 1 deg of its mean and travelling less than
0.5 deg/s; the paper's 300 s outcomes and the stuck-stern-plane case keep theirs.
"""

from __future__ import annotations

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol.results import analysis

PLANES = ["delta_r", "delta_s", "delta_b", "delta_bs", "delta_bp"]


def _paper(t_end: float, rule: str = "default") -> qc.Scenario:
    s = qc.paper_scenario()
    s.t_end = t_end
    if rule == "bang_bang":  # the paper's eqs. (15)-(17) as written
        s.controller.boundary_layer, s.controller.gradient = 0.0, "current"
    return s


def _travel_per_second(result: qc.RunResult, name: str, start: float) -> float:
    """Sampled travel of an input from `start` to the end, per second (as actuator_usage counts it)."""
    late = result.t >= start
    return float(np.sum(np.abs(np.diff(result.input(name)[late]))) / (result.t[-1] - result.t[late][0]))


@pytest.fixture(scope="module")
def long_run() -> qc.RunResult:
    s = _paper(3600.0)
    # Fine samples, so that the sampled travel misses nothing a slope reversal could hide.
    s.sample_period = 0.02
    return qc.run(s)


@pytest.fixture(scope="module")
def paper_run() -> qc.RunResult:
    return qc.run(_paper(300.0))


def test_the_default_is_the_boundary_layer_with_the_predicted_gradient() -> None:
    s = qc.paper_scenario()
    assert s.controller.boundary_layer == 0.5 and s.controller.gradient == "predicted"


def test_depth_and_heading_hold_after_600_s(long_run: qc.RunResult) -> None:
    r, s = long_run, long_run.scenario
    late = r.t >= 600.0
    assert np.abs(r.state("z")[late] - s.objective("depth").reference("z")).max() < 0.1
    assert np.abs(r.state("psi")[late] - s.objective("heading").reference("psi")).max() < 0.005


def test_planes_hold_still_after_600_s(long_run: qc.RunResult) -> None:
    for name in PLANES:
        u = long_run.input(name)[long_run.t >= 600.0]
        assert np.abs(u - u.mean()).max() < np.radians(1.0), name
        assert _travel_per_second(long_run, name, 600.0) < np.radians(0.5), name


def test_the_summary_reports_the_travel_per_second(long_run: qc.RunResult) -> None:
    actuators = analysis.summarize(long_run)["actuators"]
    for name in long_run.input_names:
        entry = actuators[name]
        # Total travel over the record's length, in the input's unit per second.
        assert entry["travel_per_second"] == pytest.approx(entry["travel"] / 3600.0, rel=1e-12)


def test_the_papers_bang_bang_rule_porpoises_and_chatters() -> None:
    # Why the default rule has a boundary layer: with eq. (17) and E at x_bar the depth
    # loop settles into a limit cycle of about +-0.45 m, the depth planes swing by several
    # degrees and every plane moves by degrees per second.
    r = qc.run(_paper(900.0, "bang_bang"))
    late = r.t >= 600.0
    z_error = r.state("z")[late] - r.scenario.objective("depth").reference("z")
    assert 0.5 * (z_error.max() - z_error.min()) > 0.3
    for name in ["delta_s", "delta_bs", "delta_bp"]:
        u = r.input(name)[late]
        assert 0.5 * (u.max() - u.min()) > np.radians(5.0), name
    for name in ["delta_r", "delta_s", "delta_bs", "delta_bp"]:
        assert _travel_per_second(r, name, 600.0) > np.radians(1.0), name


def test_paper_run_keeps_its_outcomes(paper_run: qc.RunResult) -> None:
    r, s = paper_run, paper_run.scenario
    z_error = np.abs(r.state("z") - s.objective("depth").reference("z"))
    assert z_error[r.t >= 150.0].max() < 0.3
    assert z_error[r.t >= s.t_end - 100.0].max() < 0.16
    assert np.abs(r.state("psi")[r.t >= 60.0] - s.objective("heading").reference("psi")).max() < 0.005
    assert np.abs(r.input("delta_b")).max() < 1e-9
    assert r.state("u")[-1] > 1.45
    assert np.all(r.u >= s.lower - 1e-12) and np.all(r.u <= s.upper + 1e-12)


def test_the_at_least_horizon_keeps_the_roll_below_2_1_deg() -> None:
    # The roll with at_least T = 1.8 s: there the stern plane's
    # predicted effect on depth has the wrong sign below about 0.95 m/s, so it eases off in the
    # dive (5-8 deg instead of 20), the vehicle pitches to 15 deg and rolls 2.0 deg in the turn.
    s = _paper(300.0)
    s.horizon.policy = "at_least"
    assert np.abs(qc.run(s).state("phi")).max() < np.radians(2.1)


def test_paper_run_rolls_3_75_deg_in_the_turn(paper_run: qc.RunResult) -> None:
    # The accepted roll of the default controller: with the adaptive horizon the stern plane's
    # predicted effect on depth has its long-run sign, so the plane keeps diving at 20 deg, the
    # vehicle pitches to 27.6 deg and rolls 3.75 deg in the turn (any horizon with that sign does
    # the same: fixed 2.4 s gives 3.74 deg, 3.0 s 4.00 deg). A change in that roll is a change
    # in the controller, to be looked at.
    assert np.degrees(np.abs(paper_run.state("phi")).max()) == pytest.approx(3.75, abs=0.05)


def test_the_papers_rule_rolls_less_than_2_1_deg() -> None:
    # The paper's own rule (eqs. 15-17 with E at x_bar, at_least T = 1.8 s) eases the stern
    # plane off in the dive and rolls about 2.0 deg.
    s = _paper(300.0, "bang_bang")
    s.horizon.policy = "at_least"
    assert np.abs(qc.run(s).state("phi")).max() < np.radians(2.1)


def test_stuck_stern_plane_still_holds_depth() -> None:
    s = _paper(300.0)
    s.faults = [qc.InputFault(time=100.0, input="delta_s", value=0.0)]
    s.reallocations = [qc.Reallocation(time=100.0, objective="depth", actuators=["delta_bs", "delta_bp"])]
    r = qc.run(s)
    assert np.all(r.input("delta_s")[r.t >= 100.0] == 0.0)
    z_error = np.abs(r.state("z") - s.objective("depth").reference("z"))
    assert z_error[r.t >= 200.0].max() < 1.1
    assert z_error[-1] < z_error[r.t >= 200.0][0]  # closing


@pytest.mark.parametrize(
    ("text", "key", "message"),
    [
        ("[controller]\nboundary_layer = -0.5\n", "controller.boundary_layer", "expected 0 (bang-bang) to 1000"),
        ("[controller]\nboundary_layer = nan\n", "controller.boundary_layer", "finite"),
        ("[controller]\nboundary_layer = \"wide\"\n", "controller.boundary_layer", "expected a number"),
        ("[controller]\ngradient = \"future\"\n", "controller.gradient", "unknown gradient point 'future'"),
        ("[controller]\ngradient = \"predictd\"\n", "controller.gradient", "did you mean 'predicted'"),
    ],
)
def test_bad_slope_rule_keys_name_the_key(text: str, key: str, message: str) -> None:
    with pytest.raises(qc.ScenarioError) as error:
        qc.Scenario.from_toml_string(text, "rule.toml").validate("rule.toml")
    assert error.value.key == key
    assert message in str(error.value)


def test_slope_rule_keys_read_and_round_trip() -> None:
    s = qc.Scenario.from_toml_string("[controller]\nboundary_layer = 0\ngradient = \"current\"\n")
    assert s.controller.boundary_layer == 0.0 and s.controller.gradient == "current"
    assert qc.Scenario.from_toml_string(s.to_toml_string()) == s
