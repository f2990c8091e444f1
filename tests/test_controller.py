"""Objective directed control of the NPS AUV II: the paper's manoeuvre and its variations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

import qsscontrol as qc
from qsscontrol.results.analysis import gamma_z_stern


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


def test_statistics_are_reported_with_the_papers_definitions(paper_run: qc.RunResult) -> None:
    stats = paper_run.stats
    for key in ["control_calculations", "events", "mean_update_rate_hz", "wall_time_s", "real_time_factor", "qss2", "control", "executor"]:
        assert key in stats
    # The paper's mean update rate is calculations per simulated second: "15334 control
    # calculations corresponding to a mean update rate of 51 Hz" over its 300 s (section 4.2).
    assert stats["mean_update_rate_hz"] == pytest.approx(stats["control_calculations"] / paper_run.scenario.t_end, rel=1e-12)
    # One control calculation per integrator event, and the one at the start (the paper's
    # scenario has no fault, reallocation or waypoint that would add one).
    assert stats["control_calculations"] == stats["integrator_events"] + 1
    # The executor's share is the rest, so only the two measured shares can be wrong: a model
    # update counted both as QSS2 and as control time would push their sum past 1.
    assert stats["qss2"] > 0 and stats["control"] > 0
    assert stats["qss2"] + stats["control"] <= 1.0


def test_literal_horizon_climbs_instead_of_diving() -> None:
    s = qc.paper_scenario()
    s.horizon.policy = "literal"
    r = qc.run(s)
    z0 = s.x0[8]
    # The vehicle rises (z decreases) although the reference is 20 m deeper.
    assert r.state("z")[-1] < z0 - 5


def _exact_gamma_z_stern(tau: float) -> float:
    """Gamma[z, delta_s](tau) = [int_0^tau exp(A s) ds B][z, delta_s], from the exponential of the
    augmented matrix [[A, B], [0, 0]] at trim (u = 1.1 m/s, the paper's start), with the plant's
    exact (dual-number) Jacobian: no truncated series."""
    x = np.zeros(12)
    x[0], x[8] = 1.1, 10.0
    inputs = np.zeros(6)
    inputs[5] = 2500 * 1.1 / np.pi  # trim rpm: u = pi n / 2500 in steady straight flight
    A, B = qc.NpsAuv().jacobian(x, inputs)
    augmented = np.zeros((18, 18))
    augmented[:12, :12], augmented[:12, 12:] = A, B
    return float(expm(augmented * tau)[8, 12 + 1])


def test_gamma_z_stern_changes_sign_at_the_exact_crossing() -> None:
    exact = brentq(_exact_gamma_z_stern, 1.0, 2.5, xtol=1e-12)
    # 1.59702 s: the exact crossing (an analysis of the linearised model gives "about 1.6 s").
    assert exact == pytest.approx(1.59702, abs=1e-4)
    # A positive stern plane (nose down) increases z (dives) only over horizons past it.
    assert _exact_gamma_z_stern(0.5 * exact) < 0 < _exact_gamma_z_stern(1.5 * exact)
    taus = np.logspace(-2, 1.5, 120)
    values, crossing = gamma_z_stern(taus)
    assert values[-1] > 0 > values[0]
    # The analysis bisects the law's 12-term series to rounding; at 1.6 s the truncation moves
    # the root by 1.7e-11 s (measured), 1e-9 s leaves a margin of 60.
    assert crossing == pytest.approx(exact, abs=1e-9)


def test_horizon_at_least_shorter_than_the_crossing_fails_to_hold_depth() -> None:
    s = qc.paper_scenario()
    s.horizon.policy = "at_least"
    s.horizon.length = 1.0
    r = qc.run(s)
    assert np.abs(r.state("z")[r.t >= 150] - s.objective("depth").reference("z")).max() > 1.0


def test_reallocation_after_stern_plane_failure(paper_run: qc.RunResult) -> None:
    """The stern plane fails at 100 s and the depth objective is given the bow planes.

    Catches reallocation made a no-op (cpp/scenario.cpp, the reallocation's time event): the
    depth objective starts with the stern plane alone, so the fault leaves it with no actuator
    and only the reallocation brings the bow planes in (the paper's section 3.3:
    "Control set allocation ... can be changed dynamically with no overhead").
    """
    s = qc.paper_scenario()
    s.objective("depth").actuators = ["delta_s"]
    s.faults = [qc.InputFault(time=100.0, input="delta_s", value=0.0)]
    s.reallocations = [qc.Reallocation(time=100.0, objective="depth", actuators=["delta_bs", "delta_bp"])]
    r = qc.run(s)
    bow = [r.input_names.index("delta_bs"), r.input_names.index("delta_bp")]
    before, after = r.t < 100.0, r.t > 100.0
    # In no set before the fault: held at 0 with a zero slope; moved once they are allocated.
    assert np.all(r.u[before][:, bow] == 0.0) and np.all(r.u_dot[before][:, bow] == 0.0)
    assert np.abs(r.u[after][:, bow]).max(axis=0).min() > np.radians(5)
    assert np.all(r.input("delta_s")[r.t >= 100.0] == 0.0)
    # Depth is held with the bow planes alone to the paper run's criterion, 0.3 m
    # over the last 100 s (measured 0.02-0.05 m over rounding-level changes of the start).
    z_ref = s.objective("depth").reference("z")
    assert np.abs(r.state("z") - z_ref)[r.t >= s.t_end - 100].max() < 0.3
    # The reallocation costs nothing per event: one plant pass per integrator event and none for
    # the controller's slope changes, i.e. 0.5 passes per event in both runs (measured 0.50000
    # and 0.50003); 2 % covers the passes of the fault, the reallocation and limit events.
    # Exactly one control calculation per integrator event, plus the start, the fault and the
    # reallocation (the wall time per event is in bench/bench_paper.py, not asserted in a test).
    passes = r.stats["f_evaluations"] / r.stats["events"]
    baseline_passes = paper_run.stats["f_evaluations"] / paper_run.stats["events"]
    assert passes <= baseline_passes * 1.02
    assert r.stats["control_calculations"] == r.stats["integrator_events"] + 3


def test_reallocation_without_a_fault_frees_the_input_it_removes() -> None:
    """Catches reallocation made a no-op: the stern plane leaves the depth set at 100 s without
    failing, so from then on it is in no set and keeps a zero slope at the value it had."""
    s = qc.paper_scenario()
    s.reallocations = [qc.Reallocation(time=100.0, objective="depth", actuators=["delta_bs", "delta_bp"])]
    r = qc.run(s)
    stern = r.input_names.index("delta_s")
    after = r.t > 100.0
    held = r.u[after][0, stern]
    assert held != 0.0  # not the value of a failed input
    assert np.all(r.u_dot[after][:, stern] == 0.0)
    assert np.all(r.u[after][:, stern] == held)
    # Before it, the stern plane moved right up to the reallocation.
    assert np.any(r.u_dot[(r.t > 90.0) & (r.t < 100.0)][:, stern] != 0.0)


def test_a_waypoint_speed_moves_the_propellers_preset_level() -> None:
    """Catches a waypoint's speed that does not move n's u_f (cpp/guidance.cpp).

    With the paper's P = 0.001 for n the penalty outweighs the speed objective and the
    propeller settles at its preset level u_f, so the vehicle keeps the leg's speed only if u_f
    follows it: the trim rpm 2500 u / pi of 1.2 m/s (the steady-flight relation),
    954.93 rpm. Left at the preset's 1193.7 rpm (1.5 m/s) the vehicle would reach 1.47 m/s.
    """
    s = qc.paper_scenario()
    s.guidance.waypoints = [qc.Waypoint(x=2000.0, y=0.0, z=10.0, speed=1.2)]  # straight ahead, not reached in 300 s
    r = qc.run(s)
    assert r.waypoint_index[-1] == 0
    # The ramp from 875 rpm at the 1.2 rpm/s rate limit takes 67 s; after 300 s n is within
    # 0.1 rpm of the trim rpm (measured 0.06: the bang-bang ripple at 1.2 rpm/s and ~30 Hz) and
    # u within 1 mm/s of 1.2 m/s (measured 0.26 mm/s; 1 mm/s is 0.4 rpm of trim).
    assert r.input("n")[-1] == pytest.approx(2500 * 1.2 / np.pi, abs=0.1)
    assert r.state("u")[-1] == pytest.approx(1.2, abs=1e-3)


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
        (lambda s: setattr(s.horizon, "length", 0.0), "horizon"),
        (lambda s: setattr(s.horizon, "policy", "forever"), "horizon policy"),
        (lambda s: setattr(s.plant, "variant", "nps"), "variant"),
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
