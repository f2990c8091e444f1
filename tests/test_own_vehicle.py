"""A vehicle registered from Python, flown and plotted by the package with no edit to it.

`test_own_auv` is a PythonPlant (every f and Jacobian call crosses into Python) whose dynamics
are the REMUS 100's, with its own description: names, units, limits, roles, trim, safe
envelope, the tuned PID and SMC gains it carries (baseline_gains) and its 6-DOF layout
(rigid_body). Its scenarios are TOML files written here: one manoeuvre (hold 1.5 m/s, turn to
0.3 rad, dive from 10 m to 15 m) under objective directed control, PID, sliding mode and ODC on
an EKF's estimate from depth, AHRS, gyro and DVL sensors; each run is judged by the references
it reaches, and every run's figures are drawn. `test_own_cart`, a 2-state LinearPlant without
surge, depth or angles, flies ODC and is plotted too; a baseline that needs states it lacks is
refused naming the state.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.plots.figures import all_figures

AUV = "test_own_auv"
CART = "test_own_cart"
REMUS = _core.Remus100()
STATES = ["u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"]
INPUTS = ["delta_r", "delta_s", "n"]
PLANE = math.radians(20.0)


def auv_f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
    return np.asarray(REMUS.derivatives(x, u))


def auv_jacobian(x: np.ndarray, u: np.ndarray) -> tuple[Any, Any]:
    return REMUS.jacobian(x, u)


def auv_trim(x: np.ndarray) -> list[float]:
    return _core.plant_trim("remus100", list(x))


def _auv_description() -> qc.PlantDescription:
    units = ["m/s"] * 3 + ["rad/s"] * 3 + ["m"] * 3 + ["rad"] * 3
    scales = [1.0] * 3 + [0.1] * 3 + [10.0] * 3 + [1.0] * 3
    return qc.PlantDescription(
        states=[qc.StateInfo(n, unit, scale, angle=unit == "rad") for n, unit, scale in zip(STATES, units, scales)],
        inputs=[qc.InputInfo("delta_r", "rad", -PLANE, PLANE, rate_limit=0.4, penalty=0.2,
                             model_lower=-PLANE, model_upper=PLANE),
                qc.InputInfo("delta_s", "rad", -PLANE, PLANE, rate_limit=0.4, penalty=0.1,
                             model_lower=-PLANE, model_upper=PLANE),
                qc.InputInfo("n", "rpm", 0.0, 1500.0, rate_limit=10.0, penalty=0.001,
                             model_lower=-1525.0, model_upper=1525.0)],
        reference_ranges=[qc.ReferenceRange("u", 0.3, 2.4, "a surge speed in [0.3, 2.4] m/s"),
                          qc.ReferenceRange("z", 0.0, 1e300, "a depth >= 0 m")],
        safe_envelope=[qc.EnvelopeRule("z", 0.0, math.inf, "no surface breach"),
                       qc.EnvelopeRule("theta", -0.6, 0.6, "pitch within +-0.6 rad")],
        roles=qc.PlantRoles(surge="u", heading="psi", north="x", east="y", depth="z", thrust="n"),
        trim=auv_trim,
        # The vehicle's tuned sets (the REMUS 100's tuning fits its dynamics), one per baseline
        # whose table has gains without a default.
        baseline_gains={kind: dict(_core.controller_default_gains(kind, "remus100")) for kind in ("pid", "smc")},
        rigid_body=qc.RigidBody(STATES),
    )


def _cart_description(with_pid_gains: bool) -> qc.PlantDescription:
    return qc.PlantDescription(
        states=[qc.StateInfo("p", "m"), qc.StateInfo("v", "m/s")],
        inputs=[qc.InputInfo("F", "N", -10.0, 10.0, rate_limit=5.0, penalty=0.1)],
        trim=lambda x: np.array([2.0 * x[0]]),
        baseline_gains={"pid": dict(_core.controller_default_gains("pid", "remus100"))} if with_pid_gains else None,
    )


@pytest.fixture(scope="module", autouse=True)
def registered() -> None:
    # The registry lives for the process: a second collection in one interpreter finds them.
    if AUV not in _core.plant_models():
        qc.register_plant_model(
            AUV, lambda variant, parameters: qc.PythonPlant(auv_f, 12, 3, jacobian=auv_jacobian,
                                                            state_names=STATES, input_names=INPUTS),
            _auv_description(), description="a REMUS 100-class vehicle described in Python (tests only)")
    if CART not in _core.plant_models():
        qc.register_plant_model(CART, lambda variant, parameters: qc.LinearPlant([[0.0, 1.0], [-2.0, -0.8]], [[0.0], [1.0]]),
                                _cart_description(with_pid_gains=True), description="mass-spring-damper (tests only)")


MANOEUVRE = """\
t_end = 100.0

[plant]
model = "test_own_auv"

[controller]
kind = "{kind}"

[states]
u = {{ initial = 1.5 }}
z = {{ initial = 10.0 }}

[[objectives]]
name = "speed"
states = ["u"]
weights = [10.0]
references = [1.5]
actuators = ["n"]

[[objectives]]
name = "heading"
states = ["psi"]
weights = [2.0]
references = [0.3]
actuators = ["delta_r"]

[[objectives]]
name = "depth"
states = ["z", "q"]
weights = [1.0, 3.0]
references = [15.0, 0.0]
actuators = ["delta_s"]
"""

ESTIMATION = """
[sensors.depth]
[sensors.ahrs]
[sensors.gyro]
[sensors.dvl]

[estimator]
source = "ekf"
seed = 7
"""


def _fly(tmp_path: Path, kind: str, extra: str = "") -> qc.RunResult:
    path = tmp_path / f"own_{kind}.toml"
    path.write_text(MANOEUVRE.format(kind=kind) + extra)
    return qc.run(path)


def _assert_reached(result: qc.RunResult, depth: float, heading: float, speed: float) -> None:
    """Within `depth` m of 15 m, `heading` rad of 0.3 rad and `speed` m/s of 1.5 m/s at the end."""
    assert abs(result.state("z")[-1] - 15.0) < depth, result.state("z")[-1]
    assert abs(result.state("psi")[-1] - 0.3) < heading, result.state("psi")[-1]
    assert abs(result.state("u")[-1] - 1.5) < speed, result.state("u")[-1]
    assert result.state_names == STATES and result.input_names == INPUTS
    assert result.stats["envelope_violations"] == []


def _assert_plots(result: qc.RunResult, out: Path) -> None:
    paths = all_figures(result, out)
    assert [p.name for p in paths] == ["fig5_speed_depth.png", "fig6_attitude.png", "fig7_planes.png",
                                       "propeller.png", "path.png", "horizon.png", "objectives.png"]
    assert all(p.stat().st_size > 0 for p in paths)


@pytest.mark.parametrize("kind, depth, heading, speed, updates", [
    ("odc", 0.01, 0.001, 0.001, None),
    ("pid", 0.02, 0.001, 0.001, 2001),  # the table's 20 Hz over 100 s
    ("smc", 0.01, 0.001, 0.001, 2001),
])
def test_each_controller_flies_the_vehicle_to_its_references(tmp_path: Path, kind: str, depth: float, heading: float,
                                                              speed: float, updates: int | None) -> None:
    result = _fly(tmp_path, kind)
    _assert_reached(result, depth, heading, speed)
    if updates is not None:
        assert result.stats["control_calculations"] == updates
    _assert_plots(result, tmp_path / "figures")


def test_the_vehicle_s_own_gains_are_the_baselines_defaults() -> None:
    own, remus = _core.controller_default_gains("pid", AUV), _core.controller_default_gains("pid", "remus100")
    assert set(own) == set(remus)
    # An infinite integral time (no integral action) arrives as 1e300 through the descriptor dict.
    assert all(own[k] == v or (math.isinf(v) and own[k] >= 1e300) for k, v in remus.items())
    # A gain the scenario sets still goes over the vehicle's set.
    s = qc.Scenario.from_toml_string(MANOEUVRE.format(kind="pid") + "\n[controller.pid]\nperiod = 0.1\n")
    assert s.controller.gains == {"period": 0.1}


def test_odc_on_an_ekf_estimate_reaches_the_references(tmp_path: Path) -> None:
    result = _fly(tmp_path, "odc", ESTIMATION)
    assert result.estimation is not None
    # The controller's model runs on the estimate: the truth ends within the sensors' noise.
    _assert_reached(result, depth=0.05, heading=0.005, speed=0.002)
    _assert_plots(result, tmp_path / "figures")


def test_a_vehicle_without_angles_or_roles_is_plotted(tmp_path: Path) -> None:
    path = tmp_path / "cart.toml"
    path.write_text(f't_end = 10.0\n\n[plant]\nmodel = "{CART}"\n\n[states]\np = {{ initial = 1.0 }}\n\n'
                    '[[objectives]]\nname = "position"\nstates = ["p"]\nreferences = [0.0]\nactuators = ["F"]\n')
    result = qc.run(path)
    assert abs(result.state("p")[-1]) < 0.01
    _assert_plots(result, tmp_path / "figures")


def test_a_law_says_which_state_the_vehicle_lacks(tmp_path: Path) -> None:
    path = tmp_path / "cart_pid.toml"
    path.write_text(f't_end = 10.0\n\n[plant]\nmodel = "{CART}"\n\n[controller]\nkind = "pid"\n\n'
                    '[[objectives]]\nname = "position"\nstates = ["p"]\nreferences = [0.0]\nactuators = ["F"]\n')
    with pytest.raises(qc.ScenarioError, match=rf"controller\.pid: plant '{CART}' has no state 'u'"):
        qc.run(path)
