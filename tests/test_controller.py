"""Objective directed control of the NPS AUV II: the paper's manoeuvre and its variations."""

from __future__ import annotations

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol.analysis import gamma_z_stern


@pytest.fixture(scope="module")
def paper_run() -> qc.RunResult:
    return qc.run(qc.paper_scenario())


def test_paper_manoeuvre_meets_the_acceptance_criteria(paper_run: qc.RunResult) -> None:
    r, s = paper_run, paper_run.scenario
    t = r.t
    z_ref = s.objective("depth").reference("z")
    psi_ref = s.objective("heading").reference("psi")
    assert np.abs(r.state("z")[t >= 150] - z_ref).max() < 1.0
    assert np.abs(r.state("z")[t >= s.t_end - 100] - z_ref).max() < 0.3
    assert np.abs(r.state("psi")[t >= 60] - psi_ref).max() < 0.02
    assert np.abs(r.state("phi")).max() < np.radians(5)
    assert r.state("u")[-1] > 1.45
    assert np.all(r.u >= s.lower - 1e-12) and np.all(r.u <= s.upper + 1e-12)


def test_top_bottom_bow_plane_stays_at_zero(paper_run: qc.RunResult) -> None:
    # delta_b only adds drag in this model: any deflection raises the heading objective's cost.
    assert np.abs(paper_run.input("delta_b")).max() < 1e-9


def test_an_input_in_no_actuator_set_keeps_a_zero_slope() -> None:
    i = qc.NpsAuv().input_names.index("delta_b")
    # Started off zero, so that an owned delta_b would visibly be moved (the penalty pulls it to u_f = 0).
    owned = qc.paper_scenario()
    owned.u0[i] = 0.05
    assert "delta_b" in owned.objective("heading").actuators
    assert np.abs(qc.run(owned).u[:, i] - 0.05).max() > 0.01
    free = owned.copy()
    free.objective("heading").actuators.remove("delta_b")
    r = qc.run(free)
    assert np.all(r.u_dot[:, i] == 0.0)
    assert np.all(r.u[:, i] == 0.05)


def test_stern_plane_deflects_first_then_settles(paper_run: qc.RunResult) -> None:
    r = paper_run
    ds = np.abs(r.input("delta_s"))
    early, late = ds[r.t <= 60].max(), ds[r.t >= 200].max()
    assert early > np.radians(5)
    assert late < 0.25 * early


def test_statistics_are_reported_with_a_rate_of_tens_of_hz(paper_run: qc.RunResult) -> None:
    stats = paper_run.stats
    for key in ["control_calculations", "events", "mean_update_rate_hz", "wall_time_s", "real_time_factor", "qss2", "control", "executor"]:
        assert key in stats
    assert 10 <= stats["mean_update_rate_hz"] <= 100
    # One control calculation per integrator event, and the one at the start (the paper's
    # scenario has no fault, reallocation or waypoint that would add one).
    assert stats["control_calculations"] == stats["integrator_events"] + 1
    assert stats["qss2"] + stats["control"] + stats["executor"] == pytest.approx(1.0)


def test_literal_horizon_climbs_instead_of_diving() -> None:
    s = qc.paper_scenario()
    s.horizon_policy = "literal"
    r = qc.run(s)
    z0 = s.x0[8]
    # The vehicle rises (z decreases) although the reference is 20 m deeper.
    assert r.state("z")[-1] < z0 - 5


def test_gamma_z_stern_changes_sign_near_1_6_s() -> None:
    taus = np.logspace(-2, 1.5, 120)
    values, crossing = gamma_z_stern(taus)
    assert values[0] < 0 < values[-1] or values[0] > 0 > values[-1]
    # A positive stern plane (nose down) should increase z: Gamma[z, ds] > 0 only for long horizons.
    assert values[-1] > 0 > values[0]
    assert 1.4 < crossing < 1.8


def test_horizon_at_least_shorter_than_the_crossing_fails_to_hold_depth() -> None:
    s = qc.paper_scenario()
    s.horizon_policy = "at_least"
    s.horizon_length = 1.0
    r = qc.run(s)
    assert np.abs(r.state("z")[r.t >= 150] - s.objective("depth").reference("z")).max() > 1.0


def test_reallocation_after_stern_plane_failure(paper_run: qc.RunResult) -> None:
    s = qc.paper_scenario()
    s.faults = [qc.InputFault(time=100.0, input="delta_s", value=0.0)]
    s.reallocations = [qc.Reallocation(time=100.0, objective="depth", actuators=["delta_bs", "delta_bp"])]
    r = qc.run(s)
    assert np.all(r.input("delta_s")[r.t >= 100.0] == 0.0)
    z_ref = s.objective("depth").reference("z")
    # The bow planes alone have about a seventh of the stern plane's pitch authority: the
    # vehicle is pushed off depth by the fault and then held, within 1.25 m over the last
    # 100 s and closing (0.8 m at the end).
    depth_error = np.abs(r.state("z") - z_ref)
    assert depth_error[r.t >= 200].max() < 1.25
    assert depth_error[-1] < 0.8
    assert depth_error[-1] < depth_error[r.t >= 200][0]
    # The reallocation is a change of sets, not extra work: the model passes per event and the
    # control calculations per integrator event are those of the run without the fault (the
    # wall time per event is in bench/bench_paper.py, not asserted in a test).
    passes = r.stats["f_evaluations"] / r.stats["events"]
    baseline_passes = paper_run.stats["f_evaluations"] / paper_run.stats["events"]
    assert passes <= baseline_passes * 1.02
    assert r.stats["control_calculations"] <= r.stats["integrator_events"] + 1 + 2  # + start, fault, reallocation


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda s: s.objectives[1].actuators.append("n"), "overlap"),
        (lambda s: setattr(s.objectives[0], "actuators", []), "has no actuator"),
        (lambda s: setattr(s.objectives[0], "states", ["speed"]), "unknown state 'speed'"),
        (lambda s: setattr(s.objectives[0], "actuators", ["thruster"]), "unknown input 'thruster'"),
        (lambda s: s.P.__setitem__((0, 1), 0.3), "symmetric"),
        (lambda s: s.P.__setitem__((2, 2), -0.1), "positive definite"),
        (lambda s: s.rate_limit.__setitem__(0, 0.0), "rate limit"),
        (lambda s: s.u0.__setitem__(1, 0.5), "outside its limits"),
        (lambda s: setattr(s, "horizon_length", 0.0), "horizon"),
        (lambda s: setattr(s, "horizon_policy", "forever"), "horizon policy"),
        (lambda s: setattr(s, "plant_variant", "nps"), "variant"),
    ],
)
def test_bad_configuration_raises_value_error(change, message: str) -> None:
    s = qc.paper_scenario()
    change(s)
    with pytest.raises(ValueError, match=message):
        qc.run(s)


def test_cli_run_paper_writes_figures_and_summary(tmp_path) -> None:
    import json
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "qsscontrol", "run", "paper", "--out", str(tmp_path)],
                          capture_output=True, text=True, check=True)
    assert "control calculations" in done.stdout
    for name in ["fig5_speed_depth.png", "fig6_attitude.png", "fig7_planes.png", "propeller.png", "gamma_z_stern.png"]:
        assert (tmp_path / name).stat().st_size > 10_000
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["stats"]["control_calculations"] > 0
    bad = subprocess.run([sys.executable, "-m", "qsscontrol", "run", "nowhere.toml"], capture_output=True, text=True)
    assert bad.returncode != 0 and "unknown scenario" in bad.stderr
