"""The estimation tables ([truth], [current], [sensors.<name>], [estimator]) from Python: the
type and shape checks of a file apply to a Scenario built or changed in Python (the same rules,
the same key), Scenario.from_core reads the tables back, and a RunResult keeps its estimation
record through save and load."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import qsscontrol
from qsscontrol.scenario.estimation import EstimationSpec
from qsscontrol.scenario.schema import ScenarioError

ROOT = Path(__file__).resolve().parent.parent

# Every key of every table away from the core's default, so that from_core gives all of them back.
FULL = """
t_end = 10.0

[truth]
damping_scale = 1.2
ballast = 5.0
ballast_position = [0.1, 0.0, 0.05]
input_bias = { delta_r = 0.01 }
step = 0.005

[current]
mode = "gauss_markov"
discretisation = "euler"
step = 0.05
speed = { initial = 0.2, mean = 0.25, time_constant = 50.0, noise_std = 0.01, lower = 0.0, upper = 0.5 }
direction = 1.0
vertical = 0.02
seed = 3

[sensors.depth]
rate = 2.0
[sensors.dvl]
noise_std = [0.02, 0.02, 0.03]
offset = 0.05
dropouts = [[3.0, 5.0]]
[sensors.fix]
kind = "usbl"
states = ["x", "y", "z"]

[estimator]
source = "ekf"
P0 = [0.5]
Q = [1e-4]
max_step = 0.01
seed = 11
"""

SHORT_EKF = """
t_end = 8.0

[current]
speed = 0.3
direction = 2.47

[sensors.depth]
[sensors.ahrs]
[sensors.gyro]
[sensors.dvl]
dropouts = [[3.0, 5.0]]

[estimator]
source = "ekf"
seed = 7
"""


def _read(text: str) -> qsscontrol.Scenario:
    return qsscontrol.Scenario.from_toml_string(text, "test.toml")


# (the file's table text, the same mistake made in Python, the key named, the problem's words)
BAD: list[tuple[str, Any, str, str]] = [
    # A list where a mapping belongs.
    ("[truth]\ninput_bias = [0.0, -0.1]", lambda e: setattr(e, "truth", {"input_bias": [0.0, -0.1]}),
     "truth.input_bias", "expected a table"),
    ("truth = [1.0]", lambda e: setattr(e, "truth", [1.0]), "truth", "expected a table"),
    ("[sensors.dvl]\nrate = \"fast\"", lambda e: e.sensors.update(dvl={"rate": "fast"}),
     "sensors.dvl.rate", "expected a number"),
    ("[current]\nspeed = { initial = \"slow\" }", lambda e: setattr(e, "current", {"speed": {"initial": "slow"}}),
     "current.speed.initial", "expected a number"),
    ("[estimator]\nseed = 1.5", lambda e: setattr(e, "estimator", {"seed": 1.5}),
     "estimator.seed", "non-negative integer"),
    ("[estimator]\nsauce = \"ekf\"", lambda e: setattr(e, "estimator", {"sauce": "ekf"}),
     "estimator.sauce", "unknown key"),
    ("[sensors.gyro]\nstates = \"q\"", lambda e: e.sensors.update(gyro={"states": "q"}),
     "sensors.gyro.states", "list of names"),
    # The core's rule (the plant's input names), reached the same way from both.
    ("[truth]\ninput_bias = { rudder = 0.1 }", lambda e: setattr(e, "truth", {"input_bias": {"rudder": 0.1}}),
     "truth.input_bias.rudder", "no input 'rudder'"),
    ("[truth]\nballast_position = [0.0, 0.1]", lambda e: setattr(e, "truth", {"ballast_position": [0.0, 0.1]}),
     "truth.ballast_position", "expected 3 numbers"),
    ("[truth]\nballast_position = 0.1", lambda e: setattr(e, "truth", {"ballast_position": 0.1}),
     "truth.ballast_position", "expected 3 numbers"),
]


@pytest.mark.parametrize(("text", "change", "key", "words"), BAD, ids=[b[2] + ":" + b[3] for b in BAD])
def test_a_bad_table_names_the_key_from_a_file_and_from_python(text: str, change: Any, key: str, words: str) -> None:
    with pytest.raises(ScenarioError, match=words) as from_file:
        _read("t_end = 10.0\n" + text).validate()
    assert from_file.value.key == key
    s = _read("t_end = 10.0\n")
    change(s.estimation)
    with pytest.raises(ScenarioError, match=words) as from_python:
        s.validate()
    assert from_python.value.key == key
    assert from_python.value.problem == from_file.value.problem


def test_the_issue_example_is_a_scenario_error_when_run() -> None:
    s = qsscontrol.Scenario.from_toml(ROOT / "scenarios" / "paper_disturbed.toml")
    s.estimation.truth["input_bias"] = [0.0, -0.1]
    with pytest.raises(ScenarioError, match=r"truth\.input_bias: expected a table") as error:
        qsscontrol.run(s)
    assert error.value.key == "truth.input_bias"


def test_estimation_that_is_no_spec_is_refused() -> None:
    s = _read("t_end = 10.0\n")
    s.estimation = {"truth": {}}  # type: ignore[assignment]
    with pytest.raises(ScenarioError, match="expected a qsscontrol EstimationSpec") as error:
        s.validate()
    assert error.value.key == "estimation"


def _settings(core: Any) -> dict[str, Any]:
    """Everything the core's EstimationSettings holds, as plain values."""
    e = core.estimation
    plain = lambda obj, names: {n: (lambda v: list(v) if isinstance(v, (list, np.ndarray)) else v)(getattr(obj, n))
                                for n in names}
    return {
        "flags": (e.has_truth, e.has_current, e.has_estimator),
        "truth": plain(e.truth, ["damping_scale", "ballast", "ballast_position", "input_bias", "step"]),
        "current": {**plain(e.current, ["mode", "discretisation", "step", "vertical", "seed"]),
                    **{f"{c}.{k}": getattr(getattr(e.current, c), k) for c in ("speed", "direction")
                       for k in ("initial", "mean", "time_constant", "noise_std", "lower", "upper")}},
        "sensors": [plain(c, ["kind", "name", "states", "rate", "offset", "noise_std", "bias_walk", "dropouts"])
                    for c in e.sensors.sensors],
        "seed": e.sensors.seed,
        "estimator": plain(e.estimator, ["source", "P0", "Q", "max_step", "true_period"]),
    }


def test_python_forms_give_the_core_what_the_file_gives() -> None:
    # Tuples, numpy arrays and numpy numbers where the file has lists and floats; a number for a
    # current channel; the same core settings.
    from_file = _read(FULL)
    s = _read("t_end = 10.0\n")
    s.estimation = EstimationSpec(
        truth={"damping_scale": np.float32(1.2).item(), "ballast": np.int64(5), "ballast_position": np.array([0.1, 0.0, 0.05]),
               "input_bias": {"delta_r": 0.01}, "step": 0.005},
        current={"mode": "gauss_markov", "discretisation": "euler", "step": 0.05,
                 "speed": {"initial": 0.2, "mean": 0.25, "time_constant": 50.0, "noise_std": 0.01, "lower": 0.0,
                           "upper": 0.5},
                 "direction": 1.0, "vertical": 0.02, "seed": np.uint8(3)},
        sensors={"depth": {"rate": 2.0}, "dvl": {"noise_std": (0.02, 0.02, 0.03), "offset": 0.05, "dropouts": [(3.0, 5.0)]},
                 "fix": {"kind": "usbl", "states": ("x", "y", "z")}},
        estimator={"source": "ekf", "P0": 0.5, "Q": np.array([1e-4]), "max_step": 0.01, "seed": 11},
    )
    s.estimation.truth["damping_scale"] = 1.2  # float32's 1.2 is another double
    s.validate()
    assert _settings(s.to_core()) == _settings(from_file.to_core())
    # Written as TOML (RunResult.save does), it reads back as the file's tables.
    assert _read(s.to_toml_string()).estimation == from_file.estimation


def test_from_core_reads_the_tables_back() -> None:
    s = _read(FULL)
    back = qsscontrol.Scenario.from_core(s.to_core())
    assert back.estimation == s.estimation
    assert back == s
    # A key at the core's default is the core's either way: from_core leaves it out.
    disturbed = qsscontrol.Scenario.from_toml(ROOT / "scenarios" / "paper_disturbed.toml")
    again = qsscontrol.Scenario.from_core(disturbed.to_core())
    assert again.estimation.truth == {"damping_scale": 1.2}  # step = 0.01 is the default
    assert again.estimation.sensors == {"depth": {}, "ahrs": {}, "gyro": {}, "dvl": {"dropouts": [(150.0, 210.0)]}}
    assert _settings(again.to_core()) == _settings(disturbed.to_core())
    # Without the tables: none come back.
    plain = qsscontrol.Scenario.from_core(_read("t_end = 10.0\n").to_core())
    assert plain.estimation == EstimationSpec()


def test_from_core_keeps_a_seed_without_sensors() -> None:
    s = _read("t_end = 10.0\n[estimator]\ntrue_period = 0.1\nseed = 5\n")
    assert qsscontrol.Scenario.from_core(s.to_core()).estimation == s.estimation


@pytest.fixture(scope="module")
def ekf_run() -> qsscontrol.RunResult:
    return qsscontrol.run(_read(SHORT_EKF))


def test_save_and_load_keep_the_estimation_record(ekf_run: qsscontrol.RunResult, tmp_path: Path) -> None:
    e = ekf_run.estimation
    assert e is not None and e.source == "ekf" and len(e.nis) > 0 and e.sigma.shape == ekf_run.x.shape
    ekf_run.save(tmp_path / "run")
    loaded = qsscontrol.RunResult.load(tmp_path / "run")
    assert loaded.estimation is not None
    assert loaded.estimation == e
    for name in ("x_model", "sigma", "measurement_sensors", "nis_dimension", "innovations"):
        assert getattr(loaded.estimation, name).dtype == getattr(e, name).dtype
        assert getattr(loaded.estimation, name).shape == getattr(e, name).shape
    assert loaded == ekf_run


def test_a_result_without_the_record_is_saved_as_before(tmp_path: Path) -> None:
    result = qsscontrol.run(_read("t_end = 2.0\n"))
    assert result.estimation is None
    npz, summary = result.save(tmp_path / "plain")
    assert "estimation" not in json.loads(summary.read_text())
    with np.load(npz) as data:
        assert sorted(data.files) == sorted(["t", "x", "u", "u_dot", "horizon", "control_counts", "objective_values",
                                             "references", "waypoint_index"])
    loaded = qsscontrol.RunResult.load(tmp_path / "plain")
    assert loaded.estimation is None and loaded == result


def test_a_damaged_record_is_refused_naming_the_field(ekf_run: qsscontrol.RunResult, tmp_path: Path) -> None:
    _, summary = ekf_run.save(tmp_path / "run")
    meta = json.loads(summary.read_text())
    meta["estimation"]["source"] = "oracle"
    summary.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"estimation\.source must be one of true, ekf, raw"):
        qsscontrol.RunResult.load(tmp_path / "run")
    meta["estimation"]["source"] = "ekf"
    meta["estimation"]["sensor_names"] = ["depth"]  # the measurements name four sensors
    summary.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"'estimation\.measurement_sensors' holds an index outside 0\.\.0"):
        qsscontrol.RunResult.load(tmp_path / "run")
