"""Scenario files: paper.toml is the preset, TOML round-trips losslessly, bad files say where."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import ScenarioError

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def test_paper_toml_is_the_preset() -> None:
    from qsscontrol.scenario.files import PAPER_TOML_HEADER, dumps_scenario

    assert qc.Scenario.from_toml(SCENARIOS / "paper.toml") == qc.paper_scenario(), (
        "the preset changed: regenerate scenarios/paper.toml with qsscontrol.scenario.files.write_paper_toml")
    # Byte for byte what the writer gives, so its comments stay those of the schema.
    assert (SCENARIOS / "paper.toml").read_text() == dumps_scenario(qc.paper_scenario(), header=PAPER_TOML_HEADER)


def test_paper_toml_and_the_preset_give_identical_results() -> None:
    a = qc.run(qc.Scenario.from_toml(SCENARIOS / "paper.toml"))
    b = qc.run(qc.paper_scenario())
    for name in ["t", "x", "u", "u_dot", "horizon", "objective_values", "references", "waypoint_index"]:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for key in ["control_calculations", "integrator_events", "input_events", "f_evaluations"]:
        assert a.stats[key] == b.stats[key]


def _everything_changed() -> qc.Scenario:
    """A scenario in which every field differs from the preset, with every kind of event."""
    s = qc.paper_scenario()
    s.plant.variant = "corrected_crossflow"
    s.x0 = s.x0 + np.linspace(0.01, 0.12, 12)
    s.u0 = np.array([0.01, -0.02, 0.0, 0.03, -0.04, 900.0])
    s.objectives = [
        qc.Objective("speed", ["u"], [7.5], [1.3], ["n"]),
        qc.Objective("heading", ["psi", "r"], [2.0, 0.5], [-0.4, 0.0], ["delta_r"]),
        qc.Objective("depth \"deep\"", ["z", "theta"], [1.0, 3.0], [25.0, 0.0], ["delta_s", "delta_bs", "delta_bp", "delta_b"]),
    ]
    s.rate_limit = s.rate_limit * 1.5
    s.lower = s.lower * 0.9
    s.upper = s.upper * 0.95
    s.u_f = np.array([0.0, 0.01, 0.0, 0.0, 0.0, 1100.0])
    s.P = np.diag([0.3, 0.2, 0.1, 0.2, 0.2, 0.002])
    s.P[3, 4] = s.P[4, 3] = 0.05  # not diagonal: written as the full matrix
    s.quantum.dq_rel = 2.5e-3
    s.dq_min = s.dq_min * 1.7
    s.horizon.policy = "fixed"
    s.horizon.length = 2.2
    s.horizon.max_length = 30.0
    s.controller.series_terms = 9
    s.t_end = 250.0
    s.sample_period = 0.25
    s.reference_changes = [qc.ReferenceChange(100.0, "depth \"deep\"", "z", 28.0), qc.ReferenceChange(120.0, "speed", "u", 1.1)]
    s.faults = [qc.InputFault(150.0, "delta_s", 0.05)]
    s.reallocations = [qc.Reallocation(150.0, "depth \"deep\"", ["delta_bs", "delta_bp"])]
    s.guidance.waypoints = [qc.Waypoint(100.0, 0.0, 20.0, 1.4), qc.Waypoint(100.0, 80.0, 22.5, 1.2)]
    s.guidance.acceptance_radius = 6.5
    s.guidance.lookahead = 15.0
    s.guidance.period = 0.25
    s.profile = False
    return s


def test_toml_round_trip_is_lossless(tmp_path: Path) -> None:
    s = _everything_changed()
    s.validate()
    path = s.to_toml(tmp_path / "all.toml")
    back = qc.Scenario.from_toml(path)
    assert back == s
    assert not np.array_equal(back.P, np.diag(np.diag(back.P)))
    # The writer's output is stable: writing what was read gives the same text.
    assert back.to_toml_string() == path.read_text()


def test_round_trip_keeps_floats_exactly() -> None:
    s = qc.paper_scenario()
    s.x0[8] = 0.1 + 0.2  # 0.30000000000000004
    s.dq_min[0] = 1e-300
    s.horizon.length = 1.0 / 3.0
    assert qc.Scenario.from_toml_string(s.to_toml_string()) == s


def test_a_file_states_only_what_differs() -> None:
    s = qc.Scenario.from_toml_string(
        "t_end = 120\n"
        "[horizon]\nlength = 2.0\n"
        "[inputs]\nn = { rate_limit = 2.0 }\n"
        "[states]\nz = { initial = 15.0 }\n"
    )
    expected = qc.paper_scenario()
    expected.t_end = 120.0
    expected.horizon.length = 2.0
    expected.rate_limit[5] = 2.0
    expected.x0[8] = 15.0
    assert s == expected
    assert isinstance(s.t_end, float)


def test_objective_defaults_weights_one_and_references_the_initial_state() -> None:
    s = qc.Scenario.from_toml_string(
        '[[objectives]]\nname = "hold"\nstates = ["z", "psi"]\nactuators = ["delta_s", "delta_r"]\n'
    )
    assert s.objectives == [qc.Objective("hold", ["z", "psi"], [1.0, 1.0], [10.0, 0.0], ["delta_s", "delta_r"])]


def test_waypoint_speed_defaults_to_the_speed_reference() -> None:
    s = qc.Scenario.from_toml_string("[[waypoints]]\nx = 50.0\ny = 0.0\nz = 20.0\n")
    assert s.guidance.waypoints == [qc.Waypoint(50.0, 0.0, 20.0, 1.5)]


def test_show_output_is_valid_toml_of_the_same_scenario() -> None:
    text = qc.paper_scenario().to_toml_string()
    tomllib.loads(text)
    assert qc.Scenario.from_toml_string(text) == qc.paper_scenario()


def test_run_validates_python_built_scenarios_with_the_toml_key() -> None:
    s = qc.paper_scenario()
    s.objectives[2].actuators = ["delta_s", "delta_x"]
    with pytest.raises(ScenarioError) as error:
        qc.run(s)
    assert str(error.value) == "scenario: objectives[2].actuators: unknown input 'delta_x' (did you mean 'delta_s'?)"


# ------------------------------------------------------------------------- bad files
#
# Each case: the file's text, the key the error must name, and what it must say.

BAD_FILES = {
    "unknown_top_level_key": ("t_ned = 100.0\n", "t_ned", "unknown key 't_ned' (did you mean 't_end'?)"),
    "unknown_section_key": ("[horizon]\nlenght = 2.0\n", "horizon.lenght", "(did you mean 'length'?)"),
    "unknown_section": ("[guidence]\nlookahead = 10.0\n", "guidence", "(did you mean 'guidance'?)"),
    "unknown_state_table": ("[states]\npsy = { initial = 0.1 }\n", "states.psy", "unknown state 'psy' (did you mean 'psi'?)"),
    "unknown_state_key": ("[states]\nz = { inital = 12.0 }\n", "states.z.inital", "(did you mean 'initial'?)"),
    "unknown_input_table": ("[inputs]\ndelta_x = { P = 0.1 }\n", "inputs.delta_x", "unknown input 'delta_x'"),
    "unknown_objective_key": (
        '[[objectives]]\nname = "a"\nstates = ["u"]\nactuators = ["n"]\nweight = [1.0]\n',
        "objectives[0].weight", "(did you mean 'weights'?)"),
    "unknown_input_in_actuators": (
        '[[objectives]]\nname = "speed"\nstates = ["u"]\nactuators = ["n"]\n'
        '[[objectives]]\nname = "heading"\nstates = ["psi"]\nactuators = ["delta_r"]\n'
        '[[objectives]]\nname = "depth"\nstates = ["z"]\nactuators = ["delta_x"]\n',
        "objectives[2].actuators", "unknown input 'delta_x' (did you mean 'delta_s'?)"),
    "unknown_state_in_objective": (
        '[[objectives]]\nname = "speed"\nstates = ["speed"]\nactuators = ["n"]\n',
        "objectives[0].states", "unknown state 'speed'"),
    "missing_objective_key": ('[[objectives]]\nname = "speed"\nstates = ["u"]\n', "objectives[0]", "missing key 'actuators'"),
    "wrong_type_string_for_number": ('t_end = "300"\n', "t_end", 'expected a number, got the string "300"'),
    "wrong_type_bool_for_number": ("[quantum]\ndq_rel = true\n", "quantum.dq_rel", "expected a number, got the boolean true"),
    "wrong_type_number_for_table": ("[states]\nu = 1.1\n", "states.u", "expected a table"),
    "wrong_type_table_for_array": ('[objectives]\nname = "x"\n', "objectives", "expected an array of tables ([[objectives]]"),
    "wrong_type_string_for_list": ('[[objectives]]\nname = "s"\nstates = "u"\nactuators = ["n"]\n', "objectives[0].states", "expected an array of strings"),
    "wrong_type_float_for_integer": ("[controller]\nseries_terms = 12.5\n", "controller.series_terms", "expected an integer"),
    "wrong_type_number_for_string": ("[horizon]\npolicy = 1\n", "horizon.policy", "expected a string"),
    "overlapping_actuator_sets": (
        '[[objectives]]\nname = "speed"\nstates = ["u"]\nactuators = ["n", "delta_s"]\n'
        '[[objectives]]\nname = "depth"\nstates = ["z"]\nactuators = ["delta_s"]\n',
        "objectives[1].actuators", "actuator sets overlap: delta_s is in the sets of 'speed' and 'depth'"),
    "objective_without_actuator": ('[[objectives]]\nname = "speed"\nstates = ["u"]\nactuators = []\n', "objectives[0].actuators", "has no actuator"),
    "negative_quantum": ("[states]\nz = { dq_min = -0.003 }\n", "states.z.dq_min", "the quantum must be > 0, got -0.003"),
    "zero_quantum": ("[states]\nq = { dq_min = 0.0 }\n", "states.q.dq_min", "the quantum must be > 0, got 0"),
    "negative_relative_quantum": ("[quantum]\ndq_rel = -1e-3\n", "quantum.dq_rel", "must be >= 0"),
    "depth_reference_above_the_surface": (
        '[[objectives]]\nname = "depth"\nstates = ["z"]\nreferences = [-5.0]\nactuators = ["delta_s"]\n',
        "objectives[0].references", "z < 0 is above the surface"),
    "pitch_reference_at_the_singularity": (
        '[[objectives]]\nname = "pitch"\nstates = ["theta"]\nreferences = [1.6]\nactuators = ["delta_s"]\n',
        "objectives[0].references", "|theta| < pi/2"),
    "speed_reference_beyond_the_propeller": (
        '[[objectives]]\nname = "speed"\nstates = ["u"]\nreferences = [2.5]\nactuators = ["n"]\n',
        "objectives[0].references", "1500 rpm sustains 1.885 m/s"),
    "speed_reference_not_positive": (
        '[[objectives]]\nname = "speed"\nstates = ["u"]\nreferences = [0.0]\nactuators = ["n"]\n',
        "objectives[0].references", "outside the model's range"),
    "reference_change_above_the_surface": (
        '[[reference_changes]]\ntime = 100.0\nobjective = "depth"\nstate = "z"\nvalue = -1.0\n',
        "reference_changes[0].value", "above the surface"),
    "reference_change_unknown_objective": (
        '[[reference_changes]]\ntime = 100.0\nobjective = "dept"\nstate = "z"\nvalue = 12.0\n',
        "reference_changes[0].objective", "unknown objective 'dept' (did you mean 'depth'?)"),
    "reference_change_state_not_a_term": (
        '[[reference_changes]]\ntime = 100.0\nobjective = "speed"\nstate = "z"\nvalue = 12.0\n',
        "reference_changes[0].state", "objective 'speed' has no term in 'z'"),
    "waypoint_above_the_surface": ("[[waypoints]]\nx = 10.0\ny = 0.0\nz = -2.0\n", "waypoints[0].z", "above the surface"),
    "waypoint_too_fast": ("[[waypoints]]\nx = 10.0\ny = 0.0\nz = 5.0\nspeed = 2.0\n", "waypoints[0].speed", "1500 rpm sustains"),
    "initial_input_outside_its_limits": ("[inputs]\ndelta_s = { initial = 0.5 }\n", "inputs.delta_s.initial", "lies outside its limits"),
    "limit_beyond_the_model": ("[inputs]\nn = { upper = 2000.0 }\n", "inputs.n.upper", "outside the model's range [-1500, 1500]"),
    "preset_outside_its_limits": ("[inputs]\nn = { u_f = 1600.0 }\n", "inputs.n.u_f", "lies outside its limits"),
    "zero_rate_limit": ("[inputs]\ndelta_r = { rate_limit = 0.0 }\n", "inputs.delta_r.rate_limit", "the rate limit must be > 0"),
    "penalty_not_positive": ("[inputs]\ndelta_b = { P = -0.1 }\n", "inputs.delta_b.P", "positive definite"),
    "penalty_given_twice": (
        "[controller]\nP = [[1.0, 0, 0, 0, 0, 0], [0, 1.0, 0, 0, 0, 0], [0, 0, 1.0, 0, 0, 0], [0, 0, 0, 1.0, 0, 0], [0, 0, 0, 0, 1.0, 0], [0, 0, 0, 0, 0, 1.0]]\n"
        "[inputs]\nn = { P = 0.01 }\n",
        "inputs.n.P", "not both"),
    "penalty_not_symmetric": (
        "[controller]\nP = [[1.0, 0.5, 0, 0, 0, 0], [0, 1.0, 0, 0, 0, 0], [0, 0, 1.0, 0, 0, 0], [0, 0, 0, 1.0, 0, 0], [0, 0, 0, 0, 1.0, 0], [0, 0, 0, 0, 0, 1.0]]\n",
        "controller.P", "symmetric"),
    "unknown_horizon_policy": ('[horizon]\npolicy = "atleast"\n', "horizon.policy", "unknown horizon policy 'atleast' (did you mean 'at_least'?)"),
    "unknown_plant_variant": ('[plant]\nvariant = "tolbox"\n', "plant.variant", "(did you mean 'toolbox'?)"),
    "start_above_the_surface": ("[states]\nz = { initial = -1.0 }\n", "states.z.initial", "above the surface"),
    "fault_after_the_run": ('[[faults]]\ntime = 400.0\ninput = "delta_s"\n', "faults[0].time", "outside the run [0, 300] s"),
    "fault_unknown_input": ('[[faults]]\ntime = 100.0\ninput = "delta_sx"\n', "faults[0].input", "(did you mean 'delta_s'?)"),
    "reallocation_of_a_failed_input": (
        '[[faults]]\ntime = 100.0\ninput = "delta_s"\n'
        '[[reallocations]]\ntime = 150.0\nobjective = "depth"\nactuators = ["delta_s", "delta_bs"]\n',
        "reallocations[0].actuators", "delta_s has failed by t = 150 s"),
    "reallocation_overlapping_another_set": (
        '[[reallocations]]\ntime = 50.0\nobjective = "depth"\nactuators = ["delta_bs", "delta_r"]\n',
        "reallocations[0].actuators", "delta_r still serves 'heading'"),
    "sample_period_longer_than_the_run": ("t_end = 1.0\nsample_period = 2.0\n", "sample_period", "longer than the run"),
    "horizon_cap_below_the_horizon": ("[horizon]\nlength = 5.0\nmax_length = 2.0\n", "horizon.max_length", "must be >= horizon.length"),
    "horizon_too_long": ("[horizon]\nlength = 900.0\nmax_length = 1000.0\n", "horizon.length", "must lie in (0, 600] s"),
    "horizon_cap_too_long": ("[horizon]\nmax_length = 7200.0\n", "horizon.max_length", "[horizon.length, 3600] s"),
    "run_too_long": ("t_end = 3e7\nsample_period = 10.0\n", "t_end", "t_end = 3e7 s; at most 1e7 s"),
    "too_many_samples": ("sample_period = 1e-6\n", "sample_period", "t_end / sample_period = 3e8 samples; at most 5e7"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_file_names_the_file_and_the_key(tmp_path: Path, case: str) -> None:
    text, key, expected = BAD_FILES[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as error:
        qc.Scenario.from_toml(path)
    message = str(error.value)
    assert message.startswith(f"{path}: {key}: "), message
    assert expected in message, message
    assert error.value.key == key and error.value.source == str(path)
    assert isinstance(error.value, ValueError)


def test_invalid_toml_syntax_names_the_file_and_the_line(tmp_path: Path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("t_end = 300.0\n[horizon\nlength = 2.0\n")
    with pytest.raises(ScenarioError, match=r"broken\.toml: not valid TOML: .*line 2"):
        qc.Scenario.from_toml(path)


def test_file_that_is_not_utf8_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes('# r\u00e9glage\nt_end = 100.0\n'.encode("latin-1"))
    with pytest.raises(ScenarioError) as error:
        qc.Scenario.from_toml(path)
    assert str(error.value).startswith(f"{path}: not UTF-8 text"), str(error.value)
    assert error.value.source == str(path) and error.value.key is None


def test_example_message_from_the_documentation(tmp_path: Path) -> None:
    text = (SCENARIOS / "paper.toml").read_text().replace('actuators  = ["delta_s", "delta_bs", "delta_bp"]',
                                                          'actuators  = ["delta_x", "delta_bs", "delta_bp"]')
    path = tmp_path / "paper.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as error:
        qc.Scenario.from_toml(path)
    assert str(error.value) == f"{path}: objectives[2].actuators: unknown input 'delta_x' (did you mean 'delta_s'?)"
