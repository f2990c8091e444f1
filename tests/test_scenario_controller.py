"""The controller is part of the scenario: `[controller] kind = "pid"` with its own gains table
flies from a file through `run`, the command line and `compare`; bad configuration is named by
its key path; the tables round-trip. The criteria are those of tests/test_baseline_loop.py:
depth within 0.5 m of 30 m from 150 s, heading within 0.02 rad of 0.9 rad from 90 s, no surface
breach."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import ScenarioError, _core
from qsscontrol.studies.comparison import npsauv_manoeuvre, run_controller
from qsscontrol.control.mpc_loop import MPC_TUNING

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def _meets_issue_12(run: qc.RunResult) -> None:
    t, z, psi = run.t, run.state("z"), run.state("psi")
    assert np.all(np.isfinite(run.x))
    assert np.abs(z[t >= 150.0] - 30.0).max() <= 0.5
    assert np.abs(_wrap(psi[t >= 90.0] - 0.9)).max() <= 0.02
    assert z.min() > 0.0
    assert run.stats["envelope_violations"] == []


# ------------------------------------------------------------------------------ flying from a file


@pytest.mark.parametrize("name, kind", [("paper_pid", "pid"), ("remus100_smc", "smc")])
def test_shipped_file_flies_its_controller_and_meets_the_criteria(name: str, kind: str) -> None:
    s = qc.Scenario.from_toml(SCENARIOS / f"{name}.toml")
    assert s.controller.kind == kind
    run = qc.run(SCENARIOS / f"{name}.toml")
    _meets_issue_12(run)
    # The baselines sample at 20 Hz from t = 0 to 300 s: 6001 calculations (ODC's count is event
    # driven and differs), and drive only rudder, stern plane and propeller.
    assert run.stats["control_calculations"] == 6001
    for bow in ("delta_b", "delta_bs", "delta_bp"):
        if bow in run.input_names:
            assert np.all(run.input(bow) == 0.0)


def test_the_file_flies_what_the_registry_flies_with_the_files_gains() -> None:
    # The same scenario, the controller once from the file's [controller] table and once given
    # explicitly to the core: identical trajectories, and a changed gain changes them.
    s = qc.Scenario.from_toml(SCENARIOS / "paper_pid.toml")
    s.t_end = 60.0
    s.controller.pid["pitch_kp"] = 3.0
    from_file = qc.run(s)
    core = s.to_core()
    core.controller.kind, core.controller.gains = "odc", {}
    given = run_controller(core, "pid", {"period": 0.05, "anti_windup": 1.0, "speed.kp": 0.0, "pitch_kp": 3.0})
    assert np.array_equal(from_file.x, given.x)
    assert np.array_equal(from_file.u, given.u)
    s.controller.pid.pop("pitch_kp")
    assert not np.array_equal(qc.run(s).x, from_file.x)


def test_command_line_runs_the_pid_file(tmp_path: Path) -> None:
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "qsscontrol", "run", str(SCENARIOS / "paper_pid.toml"),
                           "--out", str(out), "--no-figures"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stats"]["control_calculations"] == 6001
    written = qc.Scenario.from_toml(out / "scenario.toml")
    assert written == qc.Scenario.from_toml(SCENARIOS / "paper_pid.toml")
    assert written.controller.kind == "pid"


def test_compare_takes_each_kinds_gains_from_the_scenario() -> None:
    s = qc.Scenario.from_toml(SCENARIOS / "paper_pid.toml")
    s.t_end = 60.0
    s.controller.kind = "odc"
    s.controller.pid = {"pitch_kp": 3.0}
    s.controller.smc = {"diving.eta": 0.05}
    compared = qc.compare(s, controllers=["pid", "smc"])
    core = s.to_core()
    assert np.array_equal(compared.runs["pid"].x, run_controller(core, "pid", {"pitch_kp": 3.0}).x)
    assert np.array_equal(compared.runs["smc"].x, run_controller(core, "smc", {"diving.eta": 0.05}).x)
    assert not np.array_equal(compared.runs["pid"].x, run_controller(core, "pid").x)
    # `gains` goes over the scenario's table.
    over = qc.compare(s, controllers=["pid"], gains={"pid": {"pitch_kp": 2.0}})
    assert np.array_equal(over.runs["pid"].x, run_controller(core, "pid", {"pitch_kp": 2.0}).x)


def test_compare_odc_run_is_odc_whatever_the_scenarios_kind() -> None:
    s = qc.Scenario.from_toml(SCENARIOS / "paper_pid.toml")
    s.t_end = 30.0
    odc = qc.compare(s, controllers=["odc"]).runs["odc"]
    s.controller.kind = "odc"
    assert np.array_equal(odc.x, qc.run(s).x)


# ------------------------------------------------------------------------------ errors by key


def _error(text: str) -> ScenarioError:
    with pytest.raises(ScenarioError) as caught:
        qc.Scenario.from_toml_string(text, "f.toml")
    return caught.value


@pytest.mark.parametrize("text, key, problem", [
    ('[controller]\nkind = "lqr"\n', "controller.kind", "unknown controller 'lqr'"),
    ('[controller]\nkind = "pid"\n[controller.pid]\npitch_kq = 1.0\n', "controller.pid.pitch_kq",
     "did you mean 'pitch_kp'"),
    ('[controller]\nkind = "pid"\n[controller.pid]\npitch_kp = -1.0\n', "controller.pid.pitch_kp",
     "must be >= 0 and finite, got -1"),
    ('[controller]\nkind = "smc"\n[controller.smc]\nsteering = { phi = 0.0 }\n', "controller.smc.steering.phi",
     "must be > 0 and finite, got 0"),
    ('[controller]\nkind = "pid"\n[controller.pid]\nrudder_sign = 0.5\n', "controller.pid.rudder_sign",
     "must be 1 or -1"),
    ('[controller]\nkind = "pid"\n[controller.pid]\npitch_kp = "big"\n', "controller.pid.pitch_kp",
     "expected a number"),
    # A table of a kind not chosen is checked too (compare flies it).
    ('[controller.smc]\n"diving.phi" = 0.0\n', "controller.smc.diving.phi", "must be > 0"),
    ('[controller.pid]\n"speed.kp" = 1.0\nspeed = { kp = 2.0 }\n', "controller.pid.speed.kp", "given twice"),
])
def test_bad_controller_is_named_by_its_key(text: str, key: str, problem: str) -> None:
    error = _error(text)
    assert error.key == key, str(error)
    assert problem in error.problem, str(error)


def _linear_model() -> str:
    name = "test_controller_linear"
    if name not in _core.plant_models():
        A, B = np.array([[0.0, 1.0], [-2.0, -0.8]]), np.array([[0.0], [1.0]])
        qc.register_plant_model(name, lambda variant, parameters: qc.LinearPlant(A, B), qc.PlantDescription(
            states=[qc.StateInfo("p", "m", scale=1.0), qc.StateInfo("v", "m/s", scale=1.0)],
            inputs=[qc.InputInfo("F", "N", lower=-10.0, upper=10.0, rate_limit=5.0, penalty=0.1)]))
    return name


def test_missing_gain_on_a_plant_without_tuned_defaults() -> None:
    text = (f'[plant]\nmodel = "{_linear_model()}"\n[[objectives]]\nname = "hold"\nstates = ["p"]\n'
            'actuators = ["F"]\n[controller]\nkind = "pid"\n[controller.pid]\nperiod = 0.05\n')
    error = _error(text)
    assert error.key == "controller.pid.heading_ref_omega", str(error)
    assert "missing gain (no tuned default for plant 'test_controller_linear')" in error.problem


MPC = '[controller]\nkind = "mpc"\n[controller.mpc]\nhorizon = 20\nstep = 0.1\n'
MPC_WEIGHTS = "state_weights = [0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 2]\ninput_weights = [1, 1, 1, 1, 1, 1e-6]\n"


def test_mpc_table_is_stored_and_checked_by_mpc_config() -> None:
    s = qc.Scenario.from_toml_string(MPC + MPC_WEIGHTS)
    assert s.controller.kind == "mpc"
    assert s.controller.mpc["horizon"] == 20 and s.controller.gains is s.controller.mpc
    config = qc.scenario.validation.mpc_config(s)
    assert config.horizon == 20 and list(config.upper) == list(s.upper)
    error = _error(MPC + MPC_WEIGHTS.replace("1, 0, 0, 2]", "1, 0, 0, -2]"))
    assert error.key == "controller.mpc.state_weights[11]", str(error)
    assert "must be a finite weight >= 0, got -2" in error.problem
    # 20 steps of 0.1 s = 2 s; the rudder needs 0.6981 rad / 0.2 rad/s = 3.5 s to cross its box.
    error = _error(MPC + MPC_WEIGHTS + "rate_limit = [0.2, 0.4, 0.4, 0.4, 0.4, inf]\n")
    assert error.key == "controller.mpc.horizon", str(error)
    assert "do not fit the rate limit of input 0" in error.problem
    # Weights left out are the tuned design's (qsscontrol.control.mpc_loop.MPC_TUNING, by state name).
    tuned = qc.scenario.validation.mpc_config(qc.Scenario.from_toml_string(MPC))
    names = list(_core.NpsAuv().state_names)
    assert tuned.state_weights[names.index("z")] == MPC_TUNING["state_weights"]["z"]
    assert tuned.horizon == 20 and tuned.step == 0.1
    error = _error(MPC + MPC_WEIGHTS + "horizon_steps = 3\n")
    assert error.key == "controller.mpc.horizon_steps", str(error)


def test_mpc_scenario_flies_in_the_qss2_loop() -> None:
    pytest.importorskip("osqp")
    s = qc.Scenario.from_toml_string(MPC.replace("horizon = 20\nstep = 0.1", "horizon = 10\nstep = 0.2"))
    s.t_end = 20.0
    result = qc.run(s)
    # One plan every 0.2 s (the table's step), a command held between: 101 updates over 20 s.
    assert result.stats["control_calculations"] == 101
    assert result.t[-1] == 20.0 and np.all(np.isfinite(result.x))
    # The core alone builds the kind from its registry (the factory qsscontrol supplies), with
    # the tuned design: the core scenario carries no [controller.mpc] table, so its plan is
    # the tuned one of 0.5 s steps, 5 updates over 2 s.
    core = s.to_core()
    core.t_end = 2.0
    assert _core.run_scenario(core)["control_calculations"] == 5


def test_odc_settings_with_another_kind_warn() -> None:
    with pytest.warns(UserWarning, match=r"controller.boundary_layer, horizon.length: settings of objective "
                                          r"directed control, without effect when controller.kind = 'pid'"):
        s = qc.Scenario.from_toml_string('[controller]\nkind = "pid"\nboundary_layer = 0.2\n[horizon]\nlength = 2.5\n')
    assert s.controller.boundary_layer == 0.2  # kept, for compare's ODC run
    # The writer puts every key out: the preset's values read back without a warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        qc.Scenario.from_toml_string(qc.Scenario.from_toml(SCENARIOS / "paper_pid.toml").to_toml_string())


# ------------------------------------------------------------------------------ round trips


def test_tables_round_trip_and_only_given_gains_are_written() -> None:
    s = qc.paper_scenario()
    s.controller.kind = "pid"
    s.controller.pid = {"pitch_kp": 3.25, "speed.kp": 0.5, "depth_integral_time": float("inf")}
    s.controller.smc = {"steering.error_limit2": 0.25}
    s.controller.mpc = {"horizon": 40, "step": 0.1, "state_weights": [0.0] * 8 + [1.0, 0.0, 0.0, 2.0],
                        "input_weights": [1.0] * 6, "rate_limit": [0.2, 0.4, 0.4, 0.4, 0.4, float("inf")]}
    s.validate()
    text = s.to_toml_string()
    controller = tomllib.loads(text)["controller"]
    assert controller["kind"] == "pid"
    assert controller["pid"] == {"pitch_kp": 3.25, "speed.kp": 0.5, "depth_integral_time": float("inf")}
    assert controller["smc"] == {"steering.error_limit2": 0.25}
    assert controller["mpc"]["horizon"] == 40
    back = qc.Scenario.from_toml_string(text)
    assert back == s
    assert back.to_toml_string() == text
    # Through the core: the chosen kind's gains.
    core = s.to_core()
    assert core.controller.kind == "pid" and core.controller.gains == s.controller.pid
    again = qc.Scenario.from_core(core)
    assert again.controller.kind == "pid" and again.controller.pid == s.controller.pid


@pytest.mark.parametrize("name", ["paper_pid", "remus100_smc"])
def test_shipped_files_round_trip(name: str) -> None:
    s = qc.Scenario.from_toml(SCENARIOS / f"{name}.toml")
    assert qc.Scenario.from_toml_string(s.to_toml_string()) == s
    assert s.controller.gains  # the file's table, flattened
    if name == "remus100_smc":
        assert s.controller.smc == {"period": 0.05, "steering.eta": 0.03, "steering.phi": 0.1, "diving.eta": 0.03}


def test_the_core_structure_copies_its_gains() -> None:
    core = _core.Scenario()
    gains = core.controller.gains
    gains["pitch_kp"] = 1.0  # a copy: the core's map is unchanged
    assert core.controller.gains == {}
    core.controller.gains = {"pitch_kp": 2.0}
    assert core.controller.gains == {"pitch_kp": 2.0}
    assert core.controller.kind == "odc"


def test_a_sweep_varies_the_controller(tmp_path: Path) -> None:
    from qsscontrol.studies.sweep_spec import SweepSpec

    spec = SweepSpec.from_toml_string('base = "paper"\n[set]\nt_end = 20.0\n[grid]\n'
                                      '"controller.kind" = ["odc", "pid", "smc"]\n"controller.pid.pitch_kp" = [3.0]\n')
    frame = qc.sweep(spec, out=tmp_path / "sweep")
    assert list(frame["controller.kind"]) == ["odc", "pid", "smc"]
    # The baselines sample at 20 Hz (401 calculations in 20 s); ODC's count follows its events.
    counts = list(frame["control_calculations"])
    assert counts[1:] == [401, 401] and counts[0] != 401
    s = qc.paper_scenario()
    s.t_end, s.controller.kind, s.controller.pid = 20.0, "pid", {"pitch_kp": 3.0}
    assert frame["control_calculations"][1] == qc.run(s).stats["control_calculations"]
