"""The safe envelope: a run that leaves it says so (stats, summary.json, the command line), or
stops there with an error naming the time, the rule and the state."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import cli

# The literal horizon drives the paper's manoeuvre up through the surface (the README's
# finding, kept true by test_controller.py): a run known to breach it.
LITERAL = 'horizon = { policy = "literal" }\n'


def _literal(action: str | None = None) -> qc.Scenario:
    s = qc.paper_scenario()
    s.horizon.policy = "literal"
    if action is not None:
        s.envelope.on_violation = action
    return s


@pytest.fixture(scope="module")
def literal_run() -> qc.RunResult:
    return qc.run(_literal())


def test_the_auv_declares_its_envelope() -> None:
    rules = {state: (lower, upper) for state, lower, upper, _ in qc.NpsAuv().safe_envelope()}
    assert rules == {
        "z": (0.0, math.inf),  # z is depth: z < 0 is above the surface
        "theta": (-math.radians(40), math.radians(40)),
        "phi": (-math.radians(10), math.radians(10)),
        "u": (0.3, math.inf),
    }
    # Plants without a declared envelope have none.
    assert qc.VanDerPol(1.0).safe_envelope() == []


def test_the_paper_run_stays_inside() -> None:
    # Its published outcome: depth settles at 30 m, roll below 2.1 deg, u from 1.1 up to 1.5 m/s.
    assert qc.run(qc.paper_scenario()).stats["envelope_violations"] == []


def test_surface_breach_is_recorded_with_its_time_and_state(literal_run: qc.RunResult) -> None:
    r = literal_run
    violations = {v["state"]: v for v in r.stats["envelope_violations"]}
    assert "z" in violations
    v = violations["z"]
    assert v["rule"].startswith("no surface breach")
    assert v["lower"] == 0.0 and v["upper"] is None  # no bound: None, so summary.json is plain JSON
    assert v["value"] < 0 and v["x"][8] == v["value"] and len(v["x"]) == 12
    # Checked at every event and every sample: no sample before that time is above the
    # surface, and the first one above it comes within one sample period.
    z = r.state("z")
    assert np.all(z[r.t < v["time"]] >= 0)
    first_above = r.t[np.argmax(z < 0)]
    assert v["time"] <= first_above <= v["time"] + r.scenario.sample_period + 1e-9
    # So it is seen at most one sample period late: at most 0.1 m above the surface for a
    # climb slower than 1 m/s (the vehicle flies at 1.1-1.5 m/s).
    assert -0.1 < v["value"] < 0
    # The recorded state is the run's state at that time: the next sample is 0.1 s later.
    k = int(np.searchsorted(r.t, v["time"]))
    assert np.allclose(v["x"][6:9], r.x[k, 6:9], atol=0.2)


def test_every_rule_matches_the_samples(literal_run: qc.RunResult) -> None:
    """A rule is recorded when a sample leaves it, and never after a sample that did."""
    r = literal_run
    recorded = {v["state"]: v for v in r.stats["envelope_violations"]}
    names = list(r.state_names)
    for state, lower, upper, _ in qc.NpsAuv().safe_envelope():
        if state in recorded:
            assert recorded[state]["lower"] == (lower if math.isfinite(lower) else None)
            assert recorded[state]["upper"] == (upper if math.isfinite(upper) else None)
        x = r.x[:, names.index(state)]
        beyond = (x < lower) | (x > upper)
        if beyond.any():
            assert state in recorded, state
            assert recorded[state]["time"] <= r.t[np.argmax(beyond)], state
        if state in recorded:
            assert not beyond[r.t < recorded[state]["time"]].any(), state
            value = recorded[state]["value"]
            assert value < lower or value > upper, state


def test_stop_raises_naming_time_rule_and_state(literal_run: qc.RunResult) -> None:
    first = literal_run.stats["envelope_violations"][0]
    with pytest.raises(qc.SimulationError) as error:
        qc.run(_literal("stop"))
    message = str(error.value)
    assert f"t = {first['time']:.6g} s" in message
    assert first["rule"] in message
    assert f"{first['state']} = {first['value']:.6g}" in message
    assert "state: u = " in message and "psi = " in message  # the full state


def test_ignore_records_nothing() -> None:
    assert qc.run(_literal("ignore")).stats["envelope_violations"] == []


def test_scenario_file_key_and_its_errors() -> None:
    s = qc.Scenario.from_toml_string('[envelope]\non_violation = "stop"\n')
    assert s.envelope.on_violation == "stop"
    assert qc.Scenario.from_toml_string(s.to_toml_string()) == s
    assert qc.paper_scenario().envelope.on_violation == "warn"
    with pytest.raises(qc.ScenarioError, match=r"envelope.on_violation: unknown envelope action 'stp' \(did you mean 'stop'\?\)"):
        qc.Scenario.from_toml_string('[envelope]\non_violation = "stp"\n')
    with pytest.raises(qc.ScenarioError, match="envelope.on_violation: expected a string"):
        qc.Scenario.from_toml_string("[envelope]\non_violation = 1\n")


def test_command_line_warns_once_per_rule_and_writes_the_summary(tmp_path: Path, capsys) -> None:
    scenario = tmp_path / "literal.toml"
    scenario.write_text(LITERAL, encoding="utf-8")
    out = tmp_path / "out"
    assert cli.main(["run", str(scenario), "--out", str(out), "--no-figures"]) == 0
    captured = capsys.readouterr()
    summary = json.loads((out / "summary.json").read_text())
    violations = summary["stats"]["envelope_violations"]
    json.dumps(violations, allow_nan=False)  # plain JSON: no Infinity for a missing bound
    warnings = [line for line in captured.err.splitlines() if line.startswith("warning: safe envelope left")]
    assert len(warnings) == len(violations) >= 1
    for line, v in zip(warnings, violations):
        assert f"t = {v['time']:.2f} s" in line and v["rule"] in line and f"{v['state']} = " in line
    assert any(v["state"] == "z" for v in violations)


def test_command_line_stop_exits_with_the_error(tmp_path: Path, capsys) -> None:
    scenario = tmp_path / "literal.toml"
    scenario.write_text(LITERAL + '\n[envelope]\non_violation = "stop"\n', encoding="utf-8")
    status = cli.main(["run", str(scenario), "--out", str(tmp_path / "out"), "--no-figures"])
    err = capsys.readouterr().err
    assert status == cli.EXIT_BAD_INPUT
    assert "error: safe envelope left at t = " in err and "state: u = " in err
    assert len(err.strip().splitlines()) == 1


def test_the_checks_change_nothing_in_the_run(literal_run: qc.RunResult) -> None:
    quiet = qc.run(_literal("ignore"))
    assert np.array_equal(quiet.x, literal_run.x) and np.array_equal(quiet.u, literal_run.u)
    assert quiet.stats["control_calculations"] == literal_run.stats["control_calculations"]


# Climbs to 1 m below the surface and fast starts into deep dives, at speeds up to each vehicle's
# fastest manoeuvre, under the default settings: the run must stay inside the plant's safe
# envelope (no surface breach, |theta| <= 40 deg, |phi| <= 10 deg) by the run's own record and
# by the samples.
def _nps_manoeuvre(z0: float, z_r: float, speed: float) -> qc.Scenario:
    s = qc.paper_scenario()
    s.x0[0] = speed
    s.x0[8] = z0
    s.u0[5] = s.u_f[5] = qc._core.NpsAuv.trim_rpm(speed)
    s.objective("speed").references = [speed]
    s.objective("heading").references = [0.0]
    s.objective("depth").references = [z_r, 0.0]
    s.t_end = 150.0
    return s


def _remus_manoeuvre(z0: float, z_r: float, speed: float) -> qc.Scenario:
    from qsscontrol.scenario.scenario import load_scenario, shipped_scenarios

    s = load_scenario(shipped_scenarios()["remus100"])
    s.x0[0] = speed
    s.x0[8] = z0
    s.objective("speed").references = [speed]
    s.objective("depth").references = [z_r, 0.0]
    s.t_end = 150.0
    return s


GUARD_CASES = [("npsauv", z0, 1.0, u) for z0 in (6.0, 20.0, 40.0) for u in (1.2, 1.5, 1.88)] + \
              [("npsauv", 1.0, 60.0, 1.88), ("remus100", 1.0, 80.0, 2.0)] + \
              [("remus100", z0, 1.0, u) for z0 in (5.0, 40.0) for u in (1.0, 2.0)]


@pytest.mark.parametrize(("vehicle", "z0", "z_r", "speed"), GUARD_CASES)
def test_the_guard_keeps_climbs_and_fast_dives_inside_the_envelope(vehicle: str, z0: float, z_r: float,
                                                                  speed: float) -> None:
    make = _nps_manoeuvre if vehicle == "npsauv" else _remus_manoeuvre
    r = qc.run(make(z0, z_r, speed))
    assert r.stats["envelope_violations"] == []
    assert r.state("z").min() >= 0.0
    assert np.abs(r.state("theta")).max() <= math.radians(40.0)
    assert np.abs(r.state("phi")).max() <= math.radians(10.0)


def test_a_guard_that_looks_one_horizon_ahead_lets_a_fast_climb_break_the_surface() -> None:
    # What the lookahead is for: predicting only over the stern plane's own horizon, the turn
    # back comes too late to stop a 1.5 m/s climb from 20 m to 1 m below the surface.
    s = _nps_manoeuvre(20.0, 1.0, 1.5)
    s.controller.guard_lookahead = 1.0
    r = qc.run(s)
    assert r.state("z").min() < 0.0
    assert any("surface" in v["rule"] for v in r.stats["envelope_violations"])


def test_guard_lookahead_below_one_names_its_key() -> None:
    s = qc.paper_scenario()
    s.controller.guard_lookahead = 0.5
    with pytest.raises(qc.ScenarioError, match="expected 1 to 1e6") as error:
        s.validate()
    assert error.value.key == "controller.guard_lookahead"
