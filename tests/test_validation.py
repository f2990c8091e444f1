"""Scenarios built in Python: wrong types and out-of-range settings give ScenarioError naming the key."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.scenario.schema import set_path
from qsscontrol.scenario.validation import (
    HORIZON_LONGEST,
    HORIZON_LONGEST_CAP,
    LONGEST_RUN,
    MOST_SAMPLES,
    SHORTEST_GUIDANCE_PERIOD,
    ScenarioError,
    validate,
)


def _set(path: str, value: object) -> Callable[[qc.Scenario], None]:
    return lambda s: set_path(s, path, value)


def _set_objective(k: int, attr: str, value: object) -> Callable[[qc.Scenario], None]:
    return lambda s: setattr(s.objectives[k], attr, value)


# Each case: the change, the key the error must name, and what it must say. Without the type
# checks each of these raised TypeError (or ValueError without a key) from inside the checks.
WRONG_TYPES: dict[str, tuple[Callable[[qc.Scenario], None], str, str]] = {
    "variant_none": (_set("plant.variant", None), "plant.variant", "expected a string, got None"),
    "t_end_string": (_set("t_end", "300"), "t_end", 'expected a number, got the string "300"'),
    "t_end_bool": (_set("t_end", True), "t_end", "expected a number, got the boolean True"),
    "sample_period_none": (_set("sample_period", None), "sample_period", "expected a number, got None"),
    "policy_number": (_set("horizon.policy", 1), "horizon.policy", "expected a string, got the number 1"),
    "horizon_string": (_set("horizon.length", "1.8"), "horizon.length", "expected a number"),
    "series_terms_float": (_set("controller.series_terms", 12.5), "controller.series_terms", "expected an integer, got the number 12.5"),
    "profile_string": (_set("profile", "yes"), "profile", "expected True or False"),
    "lookahead_string": (_set("guidance.lookahead", "20"), "guidance.lookahead", "expected a number"),
    "x0_none": (_set("x0", None), "x0", "expected 12 numbers (one per state), got None"),
    "u0_strings": (_set("u0", ["0"] * 6), "u0", "expected 6 numbers (one per input)"),
    "dq_min_ragged": (_set("dq_min", [[1e-7], 1e-7]), "dq_min", "expected 12 numbers"),
    "P_string": (_set("P", "eye"), "controller.P", "expected a 6x6 matrix of numbers"),
    "weights_strings": (_set_objective(1, "weights", ["a"]), "objectives[1].weights[0]",
                        'expected a number, got the string "a"'),
    "weights_number": (_set_objective(0, "weights", 2.0), "objectives[0].weights", "expected a list of numbers"),
    "references_none": (_set_objective(2, "references", None), "objectives[2].references",
                        "expected a list of numbers like [1.0, 2.0], got None"),
    "references_strings": (_set_objective(2, "references", ["30"]), "objectives[2].references[0]",
                           'expected a number, got the string "30"'),
    "references_dict": (_set_objective(2, "references", {"z": 30.0}), "objectives[2].references",
                        "expected a list of numbers"),
    "states_bare_string": (_set_objective(0, "states", "u"), "objectives[0].states",
                           'expected a list of strings like ["a", "b"], got the string "u"'),
    "actuators_numbers": (_set_objective(0, "actuators", [5]), "objectives[0].actuators[0]",
                          "expected a string, got the number 5"),
    "name_none": (_set_objective(0, "name", None), "objectives[0].name", "expected a string, got None"),
    "objective_as_dict": (_set("objectives", [{"name": "speed"}]), "objectives[0]",
                          "expected a qsscontrol.Objective, got a dict"),
    "objectives_none": (_set("objectives", None), "objectives", "expected a list of Objective, got None"),
    "waypoint_x_string": (_set("guidance.waypoints", [qc.Waypoint("10", 0.0, 20.0, 1.5)]), "waypoints[0].x",  # type: ignore[arg-type]
                          'expected a number, got the string "10"'),
    "waypoint_z_none": (_set("guidance.waypoints", [qc.Waypoint(10.0, 0.0, None, 1.5)]), "waypoints[0].z",  # type: ignore[arg-type]
                        "expected a number, got None"),
    "waypoint_speed_string": (_set("guidance.waypoints", [qc.Waypoint(10.0, 0.0, 20.0, "fast")]),  # type: ignore[arg-type]
                              "waypoints[0].speed", "expected a number"),
    "waypoints_tuple_items": (_set("guidance.waypoints", [(10.0, 0.0, 20.0, 1.5)]), "waypoints[0]",
                              "expected a qsscontrol.Waypoint, got a tuple of 4 items"),
    "reference_change_time": (_set("reference_changes", [qc.ReferenceChange("100", "depth", "z", 25.0)]),  # type: ignore[arg-type]
                              "reference_changes[0].time", "expected a number"),
    "fault_value_none": (_set("faults", [qc.InputFault(100.0, "delta_s", None)]), "faults[0].value",  # type: ignore[arg-type]
                         "expected a number, got None"),
    "reallocation_bare_string": (_set("reallocations", [qc.Reallocation(100.0, "depth", "delta_bs")]),  # type: ignore[arg-type]
                                 "reallocations[0].actuators", "expected a list of strings"),
}


@pytest.mark.parametrize("case", sorted(WRONG_TYPES))
def test_wrong_types_name_the_key(case: str) -> None:
    change, key, expected = WRONG_TYPES[case]
    s = qc.paper_scenario()
    change(s)
    with pytest.raises(ScenarioError) as error:
        s.validate()
    assert error.value.key == key, str(error.value)
    assert str(error.value).startswith(f"scenario: {key}: "), str(error.value)
    assert expected in str(error.value), str(error.value)
    with pytest.raises(ScenarioError):  # run() validates first
        qc.run(s)


def test_types_are_checked_before_values() -> None:
    # A bad value (t_end < 0) earlier in the file and a bad type later: the type is reported.
    s = qc.paper_scenario()
    s.t_end = -1.0
    s.guidance.waypoints = [qc.Waypoint(10.0, 0.0, "deep", 1.5)]  # type: ignore[arg-type]
    with pytest.raises(ScenarioError, match=r"waypoints\[0\]\.z: expected a number"):
        s.validate()


def test_numpy_numbers_ints_and_arrays_are_fine() -> None:
    s = qc.paper_scenario()
    s.t_end = 20  # an int
    s.sample_period = np.float64(0.5)
    s.horizon.policy = "at_least"  # the series is for the fixed-length policies
    s.controller.series_terms = np.int64(12)
    s.horizon.length = np.float32(2.0)
    s.objectives[0].weights = np.array([1.0])
    s.objectives[2].references = (30.0, 0.0)
    s.x0 = list(s.x0)
    s.validate()
    r = qc.run(s)
    assert r.t[-1] == 20.0


# ------------------------------------------------------------------------------ ranges

OUT_OF_RANGE: dict[str, tuple[dict[str, float], str, str]] = {
    "horizon_zero": ({"horizon.length": 0.0}, "horizon.length", "the horizon length must lie in (0, 600] s"),
    "horizon_too_long": ({"horizon.length": 600.5, "horizon.max_length": 700.0}, "horizon.length",
                         "must lie in (0, 600] s (far beyond the vehicle's time constants), got 600.5"),
    "cap_below_length": ({"horizon.length": 5.0, "horizon.max_length": 2.0}, "horizon.max_length",
                         "must be >= horizon.length = 5 s"),
    "cap_too_long": ({"horizon.max_length": 3601.0}, "horizon.max_length",
                     "the horizon cap must lie in [horizon.length, 3600] s"),
    "run_too_long": ({"t_end": 2e7, "sample_period": 100.0}, "t_end", "t_end = 2e7 s; at most 1e7 s"),
    "too_many_samples": ({"t_end": 1e7, "sample_period": 1e-6}, "sample_period",
                         "t_end / sample_period = 1e13 samples; at most 5e7"),
    "too_many_samples_short_run": ({"sample_period": 1e-6}, "sample_period", "= 3e8 samples; at most 5e7"),
}


@pytest.mark.parametrize("case", sorted(OUT_OF_RANGE))
def test_out_of_range_settings_name_the_key(case: str) -> None:
    changes, key, expected = OUT_OF_RANGE[case]
    s = qc.paper_scenario()
    for path, value in changes.items():
        set_path(s, path, value)
    with pytest.raises(ScenarioError) as error:
        s.validate()
    assert error.value.key == key, str(error.value)
    assert expected in str(error.value), str(error.value)


def _core_accepts(s: qc.Scenario) -> bool:
    """Whether the C++ core takes the scenario (constructing a run checks it; nothing is run)."""
    try:
        _core.ScenarioRun(s.to_core())
    except ValueError:
        return False
    return True


@pytest.mark.parametrize(
    ("changes", "accepted"),
    [
        ({"horizon.length": HORIZON_LONGEST, "horizon.max_length": HORIZON_LONGEST_CAP}, True),
        ({"horizon.length": np.nextafter(HORIZON_LONGEST, np.inf), "horizon.max_length": HORIZON_LONGEST_CAP}, False),
        ({"horizon.max_length": np.nextafter(HORIZON_LONGEST_CAP, np.inf)}, False),
        ({"t_end": LONGEST_RUN, "sample_period": 1e6}, True),
        ({"t_end": np.nextafter(LONGEST_RUN, np.inf), "sample_period": 1e6}, False),
        # Exactly MOST_SAMPLES is not constructed here: the core reserves memory for every sample.
        ({"t_end": 300.0, "sample_period": np.nextafter(300.0 / MOST_SAMPLES, 0.0)}, False),
    ],
)
def test_python_and_the_core_draw_the_same_bounds(changes: dict[str, float], accepted: bool) -> None:
    s = qc.paper_scenario()
    for path, value in changes.items():
        set_path(s, path, float(value))
    assert _core_accepts(s) == accepted
    if accepted:
        s.validate()
    else:
        with pytest.raises(ScenarioError):
            s.validate()


def test_exactly_the_most_samples_pass_validation() -> None:
    # The count bound alone: 4.8e7 samples need 13 GB, so the memory budget is set above that.
    s = qc.paper_scenario()
    s.t_end, s.sample_period = 6e6, 0.125  # 4.8e7 samples, exactly
    validate(s, "scenario", memory_budget=2**60)
    s.sample_period = s.t_end / MOST_SAMPLES
    validate(s, "scenario", memory_budget=2**60)


@pytest.mark.parametrize("chunks", [0, -3, 2.5, True])
@pytest.mark.parametrize("with_progress", [False, True])
def test_run_refuses_chunks_that_are_not_a_positive_count(chunks: object, with_progress: bool) -> None:
    s = qc.paper_scenario()
    s.t_end = 5.0
    progress = (lambda t, t_end: None) if with_progress else None
    with pytest.raises(ValueError, match=r"chunks must be a positive integer, got"):
        qc.run(s, progress=progress, chunks=chunks)  # type: ignore[arg-type]


def test_run_takes_any_integer_count_of_chunks() -> None:
    s = qc.paper_scenario()
    s.t_end = 5.0
    reached: list[float] = []
    qc.run(s, progress=lambda t, t_end: reached.append(t), chunks=np.int64(3))
    assert reached == pytest.approx([5.0 / 3, 10.0 / 3, 5.0])


# -------------------------------------------------------------- bounds on a run's cost

def _with_waypoints(period: float) -> qc.Scenario:
    s = qc.paper_scenario()
    s.t_end = 10.0
    s.guidance.waypoints = [qc.Waypoint(100.0, 0.0, 20.0, 1.5)]
    s.guidance.period = period
    return s


def test_guidance_period_has_a_floor() -> None:
    # 1e-9 s passed before and made a 10 s scenario run for minutes (1e10 guidance updates,
    # each a control calculation). Refused before anything runs, by Python and by the core.
    s = _with_waypoints(1e-9)
    with pytest.raises(ScenarioError, match=r"^scenario: guidance\.period: 1e-09 s is shorter than 0\.001 s: every "
                       "guidance update is a control calculation"):
        s.validate()
    # The core's own refusal is the same rule with the same key (it is the one definition).
    with pytest.raises(_core.ScenarioValueError, match=r"^scenario: guidance\.period: 1e-09 s is shorter than 0\.001 s") as error:
        _core.ScenarioRun(s.to_core())
    assert error.value.key_path == "guidance.period"
    with_floor = _with_waypoints(SHORTEST_GUIDANCE_PERIOD)
    with_floor.validate()
    assert _core_accepts(with_floor)
    below = _with_waypoints(float(np.nextafter(SHORTEST_GUIDANCE_PERIOD, 0.0)))
    assert not _core_accepts(below)
    # Without waypoints there is no guidance, and its period is not read.
    s.guidance.waypoints = []
    s.validate()


def test_guidance_period_floor_in_a_file() -> None:
    text = "[guidance]\nperiod = 1e-9\n\n[[waypoints]]\nx = 100.0\ny = 0.0\nz = 20.0\n"
    with pytest.raises(ScenarioError, match=r"^box\.toml: guidance\.period: 1e-09 s is shorter than 0\.001 s"):
        qc.Scenario.from_toml_string(text, "box.toml")


def test_memory_is_checked_with_the_file_name() -> None:
    # 1e7 s every 0.2 s: 5e7 samples (within the count bound) of 300 bytes, 15 GB.
    with pytest.raises(ScenarioError, match=r"^long\.toml: sample_period: t_end / sample_period gives 50000002 "
                       r"samples of 300 bytes, 15 GB, more than the memory budget of 1 MB \(memory_budget\)"):
        validate(_long(), "long.toml", memory_budget=10**6)


def _long() -> qc.Scenario:
    s = qc.paper_scenario()
    s.t_end, s.sample_period = 1e7, 0.2
    return s


class _Counting:
    """A Python plant that counts its evaluations: nothing may run before the checks."""

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        self.calls += 1
        return -x


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"t_end": "10"}, TypeError, "t_end must be a number, got the string '10'"),
        ({"t_end": True}, TypeError, "t_end must be a number, got a bool"),
        ({"t_end": None}, TypeError, "t_end must be a number, got None"),
        ({"t_end": -1.0}, ValueError, "t_end must be a finite time > 0, got -1.0"),
        ({"t_end": float("nan")}, ValueError, "t_end must be a finite time > 0, got nan"),
        ({"sample_times": np.zeros((3, 2))}, ValueError, r"sample_times must be a 1-D sequence of times, got shape \(3, 2\)"),
        ({"sample_times": [[0.0, 1.0]]}, ValueError, r"sample_times must be a 1-D sequence of times, got shape \(1, 2\)"),
        ({"dq_rel": "small"}, TypeError, "dq_rel must be a float or 1 number \\(one per state\\)"),
        ({"memory_budget": "1G"}, TypeError, "memory_budget must be a number of bytes"),
        ({"sample_times": ["a", "b"]}, TypeError, "sample_times must be a 1-D sequence of times, got a list"),
        ({"x0": ["one"]}, TypeError, r"x0 must be 1 number \(one per state\), got a list"),
    ],
)
def test_simulate_rejects_bad_arguments_before_running(kwargs: dict[str, object], error: type[Exception],
                                                       message: str) -> None:
    f = _Counting()
    plant = qc.PythonPlant(f, 1)
    calls_to_build = f.calls
    arguments: dict[str, object] = {"t_end": 10.0, "dq_rel": 1e-3, "dq_min": 1e-6, **kwargs}
    t_end = arguments.pop("t_end")
    x0 = arguments.pop("x0", [1.0])
    with pytest.raises(error, match=message):
        qc.simulate(plant, x0, t_end, **arguments)  # type: ignore[arg-type]
    assert f.calls == calls_to_build


@pytest.mark.parametrize("plant", [None, "VanDerPol", qc.VanDerPol])
def test_simulate_needs_a_plant(plant: object) -> None:
    with pytest.raises(TypeError, match=r"^plant must be a qsscontrol plant \(VanDerPol, LinearPlant, NpsAuv, PythonPlant, "
                       r"\.\.\.\), got "):
        qc.simulate(plant, [2.0, 0.0], 1.0, dq_rel=1e-3, dq_min=1e-6)  # type: ignore[arg-type]
