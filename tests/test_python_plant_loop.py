"""A plant written in Python in the closed loop.

A linear plant registered twice, as the C++ `LinearPlant` and as a `PythonPlant` with the same f
and exact Jacobian, runs the same ODC scenario to the same events and states; a nonlinear
`PythonPlant` (a cart with quadratic drag, whose trim the run calls inside the loop) converges to
its references; errors raised in Python inside a run keep their type and say when and where.
"""

from __future__ import annotations

import concurrent.futures
import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core

# ------------------------------------------------------------------------------ the linear plant
# A mass-spring-damper p'' = -K p - C p' + F (unit mass), written so that the Python f makes the
# C++ LinearPlant's floating-point operations in the same order: Eigen's column-major product
# A x + B u sums a_0 x_0, then a_1 x_1, then b u, and numpy's elementwise operations round each
# step the same way (no fused multiply-add in either, see test_linear_plant_f_is_bit_identical).
K, C = 2.0, 0.8
A = np.array([[0.0, 1.0], [-K, -C]])
B = np.array([[0.0], [1.0]])


def linear_f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
    return A[:, 0] * x[0] + A[:, 1] * x[1] + B[:, 0] * u[0]


def linear_jacobian(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return A, B


def linear_trim(x: np.ndarray) -> np.ndarray:
    # Held at rest at position p: F = K p (the speed state is 0 at rest).
    return np.array([K * x[0]])


LINEAR = qc.PlantDescription(
    states=[qc.StateInfo("p", "m", scale=1.0), qc.StateInfo("v", "m/s", scale=1.0)],
    inputs=[qc.InputInfo("F", "N", lower=-10.0, upper=10.0, rate_limit=5.0, penalty=0.1)],
    safe_envelope=[qc.EnvelopeRule("p", -5.0, 5.0, "the spring's travel")],
    trim=linear_trim,
)


def _register(name: str, make: Any, descriptor: Any, **kwargs: Any) -> None:
    # The registry lives for the process: a second pytest collection in the same interpreter
    # finds the model there already.
    if name not in _core.plant_models():
        qc.register_plant_model(name, make, descriptor, **kwargs)


@pytest.fixture(scope="module")
def linear_models() -> tuple[str, str]:
    _register("test_linear_cpp", lambda variant, parameters: qc.LinearPlant(A, B), LINEAR,
              description="mass-spring-damper, the C++ LinearPlant")
    _register("test_linear_py",
              lambda variant, parameters: qc.PythonPlant(linear_f, 2, 1, jacobian=linear_jacobian,
                                                         state_names=["p", "v"], input_names=["F"]),
              LINEAR, description="mass-spring-damper, a PythonPlant")
    return "test_linear_cpp", "test_linear_py"


def core_scenario(model: str, **values: Any) -> Any:
    """The paper scenario (the C++ definition, `_core.Scenario`) on another plant: the inputs,
    limits, penalties and quanta left to the plant's descriptor, then `values` set."""
    s = _core.paper_scenario()
    s.plant.model, s.plant.variant, s.plant.parameters = model, "", {}
    for name in ("u0", "u_f", "rate_limit", "lower", "upper", "dq_min"):
        setattr(s, name, np.zeros(0))
    s.P = np.zeros((0, 0))
    for name, value in values.items():
        setattr(s, name, value)
    return s


def core_items(kind: Any, items: Sequence[dict[str, Any]]) -> list[Any]:
    """The core's list items (`_core.ObjectiveSpec`, `_core.ReferenceChange`) from dicts of fields."""
    out = []
    for fields in items:
        item = kind()
        for key, value in fields.items():
            setattr(item, key, value)
        out.append(item)
    return out


def odc_scenario(model: str, x0: list[float], objectives: list[dict[str, Any]], *, t_end: float,
                 reference_changes: Sequence[dict[str, Any]] = (), dq_rel: float = 1e-3) -> Any:
    """The paper scenario's controller settings on another plant, a fixed 1 s horizon."""
    s = core_scenario(model, x0=np.asarray(x0, dtype=float), dq_rel=dq_rel, objectives=core_items(_core.ObjectiveSpec, objectives),
                      reference_changes=core_items(_core.ReferenceChange, reference_changes), faults=[], reallocations=[],
                      t_end=t_end, sample_period=0.5, gradient="predicted", on_violation="warn", profile=False)
    s.guidance.waypoints = []
    s.horizon.policy, s.horizon.length, s.horizon.max_length = "fixed", 1.0, 16.0
    return s


POSITION = [{"name": "position", "states": ["p", "v"], "weights": [10.0, 1.0], "references": [1.0, 0.0],
             "actuators": ["F"]}]
EVENT_COUNTS = ("control_calculations", "integrator_events", "input_events", "f_evaluations")


def test_linear_plant_f_is_bit_identical() -> None:
    """The premise of the bit-identical runs: the two f's agree to the last bit at many points."""
    rng = np.random.default_rng(11)
    cpp = qc.LinearPlant(A, B)
    for _ in range(1000):
        x, u = rng.normal(scale=3.0, size=2), rng.normal(scale=3.0, size=1)
        assert np.array_equal(cpp.derivatives(x, u), linear_f(x, u))


def test_python_plant_gives_the_cpp_plants_run(linear_models: tuple[str, str]) -> None:
    cpp_model, py_model = linear_models
    runs = {}
    for model in linear_models:
        scenario = odc_scenario(model, [0.0, 0.0], POSITION, t_end=40.0,
                                reference_changes=[{"time": 20.0, "objective": "position", "state": "p",
                                                    "value": -0.5}])
        runs[model] = _core.run_scenario(scenario)
    cpp, py = runs[cpp_model], runs[py_model]
    assert cpp["state_names"] == py["state_names"] == ["p", "v"]
    assert cpp["control_calculations"] > 100
    # Same events, in the same number, and the same states and inputs to the last bit: both plants
    # give the engine the same doubles (f above, Jacobian columns copied from the same A and B,
    # second derivatives A dx + B du summed in the same order), so nothing can differ.
    for key in EVENT_COUNTS:
        assert cpp[key] == py[key], key
    np.testing.assert_array_equal(cpp["events_per_state"], py["events_per_state"])
    for key in ("t", "x", "u", "u_dot", "horizon", "objective_values"):
        np.testing.assert_array_equal(cpp[key], py[key], err_msg=key)
    # And it is a controlled run: the position reaches its first reference (steady state p = 1 with
    # F = K p, the trim, which is also the preset u_f) over the 5 s before the reference changes.
    # After the change to -0.5 the preset stays at the first trim (p is no surge role, so no feed-forward)
    # and the penalty on F - u_f leaves an offset toward it: the position goes most of the way.
    t, x, u = cpp["t"], cpp["x"], cpp["u"]
    window = (t >= 15.0) & (t <= 20.0)
    assert np.max(np.abs(x[window, 0] - 1.0)) < 0.01
    assert np.max(np.abs(u[window, 0] - K * 1.0)) < 0.05
    assert -0.5 < x[-1, 0] < -0.4
    assert u[0, 0] == 0.0  # u0 = trim(x0)


def test_builtin_descriptor_as_a_dict_round_trips() -> None:
    """The dict `plant_descriptor` returns registers as it is: the NPS AUV II registered from Python
    with its own descriptor dict (and its trim through `plant_trim`) runs the paper's manoeuvre,
    with u0, u_f, limits, rate limits, P and dq_min left to the descriptor, exactly as the
    built-in does (same events, same samples)."""
    d = _core.plant_descriptor("npsauv")
    _register("test_npsauv_copy", lambda variant, parameters: qc.NpsAuv(variant), d, variants=d["variants"],
              trim=lambda x: np.array(_core.plant_trim("npsauv", x)))
    copied = _core.plant_descriptor("test_npsauv_copy")
    for key in ("states", "inputs", "reference_ranges", "safe_envelope", "roles", "variants"):
        assert copied[key] == d[key], key
    runs = []
    for model in ("npsauv", "test_npsauv_copy"):
        runs.append(_core.run_scenario(core_scenario(model, t_end=20.0)))
    builtin, copy = runs
    for key in EVENT_COUNTS:
        assert builtin[key] == copy[key], key
    for key in ("t", "x", "u"):
        np.testing.assert_array_equal(builtin[key], copy[key], err_msg=key)


# ------------------------------------------------------------------------------ a nonlinear plant
# A cart with quadratic drag (as the C++ test plant of tests/cpp/test_closed_loop.cpp), written in
# Python: v' = (F - c v |v|) / mass, p' = v; trim F = c v |v|.
MASS, DRAG, FORCE_LIMIT = 2.0, 0.5, 10.0


def cart_f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
    return np.array([(u[0] - DRAG * x[0] * abs(x[0])) / MASS, x[0]])


def cart_jacobian(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.array([[-2.0 * DRAG * abs(x[0]) / MASS, 0.0], [1.0, 0.0]]), np.array([[1.0 / MASS], [0.0]])


CART = {
    "states": [{"name": "v", "unit": "m/s", "scale": 1.0}, {"name": "p", "unit": "m", "scale": 10.0}],
    "inputs": [{"name": "F", "unit": "N", "lower": 0.0, "upper": FORCE_LIMIT, "rate_limit": 2.0, "penalty": 1.0}],
    "reference_ranges": [{"state": "v", "lower": 0.0, "upper": math.sqrt(FORCE_LIMIT / DRAG),
                          "reason": "what 10 N sustain"}],
    "roles": {"surge": "v", "thrust": "F"},
    "trim": lambda x: np.array([DRAG * x[0] * abs(x[0])]),
}


@pytest.fixture(scope="module")
def cart_model() -> str:
    _register("test_py_cart", lambda variant, parameters: qc.PythonPlant(cart_f, 2, 1, jacobian=cart_jacobian),
              CART, description="a cart with quadratic drag, in Python")
    return "test_py_cart"


def test_nonlinear_python_plant_converges_under_odc(cart_model: str) -> None:
    speed = [{"name": "speed", "states": ["v"], "weights": [10.0], "references": [2.0], "actuators": ["F"]}]
    # The change to 3 m/s moves the thrust preset through the trim, inside the run (the GIL
    # released by the run, taken by the trim).
    r = _core.run_scenario(odc_scenario(cart_model, [0.5, 0.0], speed, t_end=120.0,
                                        reference_changes=[{"time": 60.0, "objective": "speed", "state": "v",
                                                            "value": 3.0}]))
    t, x, u = r["t"], r["x"], r["u"]
    assert r["state_names"] == ["v", "p"]
    assert u[0, 0] == DRAG * 0.25  # the trim of x0
    before = np.searchsorted(t, 59.5)
    assert abs(x[before, 0] - 2.0) < 0.002 and abs(u[before, 0] - DRAG * 4.0) < 0.01
    assert abs(x[-1, 0] - 3.0) < 0.002 and abs(u[-1, 0] - DRAG * 9.0) < 0.01
    # The position is the integral of the speed (trapezoid over the samples, to its accuracy).
    assert abs(x[-1, 1] - np.trapezoid(x[:, 0], t)) < 0.05
    # The descriptor's reference range is the run's: a change beyond sqrt(10 / 0.5) m/s is refused.
    with pytest.raises(ValueError, match="what 10 N sustain"):
        _core.run_scenario(odc_scenario(cart_model, [0.5, 0.0], speed, t_end=20.0,
                                        reference_changes=[{"time": 10.0, "objective": "speed", "state": "v",
                                                            "value": 5.0}]))


def test_python_plant_runs_in_threads(cart_model: str) -> None:
    """Two runs of the Python cart at once: each run releases the GIL, its f, Jacobian and trim
    take it, so both finish and give the run made alone (the runs are deterministic)."""
    speed = [{"name": "speed", "states": ["v"], "weights": [10.0], "references": [2.0], "actuators": ["F"]}]
    scenario = odc_scenario(cart_model, [0.5, 0.0], speed, t_end=30.0,
                            reference_changes=[{"time": 10.0, "objective": "speed", "state": "v", "value": 3.0}])
    alone = _core.run_scenario(scenario)
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda _: _core.run_scenario(scenario), range(2)))
    for r in results:
        assert r["integrator_events"] == alone["integrator_events"]
        np.testing.assert_array_equal(r["x"], alone["x"])
        np.testing.assert_array_equal(r["u"], alone["u"])


def test_descriptor_angle_reaches_the_loop() -> None:
    """A PythonPlant cannot declare an angle; its descriptor's `angle=True` is the run's: a heading
    psi' = r from -3.0 rad to 3.0 rad turns the short way, through -pi (0.28 rad), and settles at
    3.0 - 2 pi. Declared a plain state, the same plant turns the long way, through 0."""
    runs = {}
    for angle in (True, False):
        name = f"test_py_heading_{'angle' if angle else 'plain'}"
        _register(name,
                  lambda variant, parameters: qc.PythonPlant(lambda x, u: np.array([u[0]]), 1, 1,
                                                             jacobian=lambda x, u: (np.zeros((1, 1)), np.ones((1, 1)))),
                  qc.PlantDescription([qc.StateInfo("psi", "rad", angle=angle)],
                                      [qc.InputInfo("r", "rad/s", -0.5, 0.5, rate_limit=1.0, penalty=0.1)],
                                      trim=lambda x: np.zeros(1)))
        heading = [{"name": "heading", "states": ["psi"], "weights": [1.0], "references": [3.0], "actuators": ["r"]}]
        runs[angle] = _core.run_scenario(odc_scenario(name, [-3.0], heading, t_end=40.0, dq_rel=1e-4))["x"][:, 0]
    short, long = runs[True], runs[False]
    assert short.max() <= -3.0 and abs(short[-1] - (3.0 - 2.0 * math.pi)) < 1e-3
    assert long.max() > 0.0


# ------------------------------------------------------------------------------ errors in a run


class Boom(Exception):
    pass


def test_python_exception_in_f_names_time_and_state(linear_models: tuple[str, str]) -> None:
    def f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        if x[0] > 0.5:
            raise Boom("the spring broke")
        return linear_f(x, u)

    _register("test_linear_py_boom",
              lambda variant, parameters: qc.PythonPlant(f, 2, 1, jacobian=linear_jacobian, name="Spring"), LINEAR)
    scenario = odc_scenario("test_linear_py_boom", [0.0, 0.0], POSITION, t_end=40.0)
    for runner in ("run_scenario", "ScenarioRun"):
        with pytest.raises(Boom, match="the spring broke") as info:
            if runner == "run_scenario":
                _core.run_scenario(scenario)
            else:
                _core.ScenarioRun(scenario).advance(40.0)
        notes = info.value.__notes__
        assert any(re.match(r"Spring\.f raised at x = \[0\.5\d*", n) for n in notes), notes
        (when,) = [float(m.group(1)) for n in notes if (m := re.match(r"in the closed-loop run at t = (\S+) s", n))]
        # The same run with the C++ plant crosses p = 0.5 between these two samples.
        reference = _core.run_scenario(odc_scenario("test_linear_cpp", [0.0, 0.0], POSITION, t_end=40.0))
        k = int(np.argmax(reference["x"][:, 0] > 0.5))
        assert reference["t"][k - 1] <= when <= reference["t"][k]


def test_python_exception_in_trim_inside_the_run() -> None:
    """The trim runs inside the run when a speed reference changes (the thrust preset): its error
    keeps its type, with the state it was asked for and the time of the change."""
    def trim(x: np.ndarray) -> np.ndarray:
        if x[0] > 2.5:
            raise Boom("no trim table above 2.5 m/s")
        return np.array([DRAG * x[0] * abs(x[0])])

    _register("test_py_cart_trim", lambda variant, parameters: qc.PythonPlant(cart_f, 2, 1, jacobian=cart_jacobian),
              dict(CART, trim=trim))
    speed = [{"name": "speed", "states": ["v"], "weights": [10.0], "references": [2.0], "actuators": ["F"]}]
    run = _core.ScenarioRun(odc_scenario("test_py_cart_trim", [0.5, 0.0], speed, t_end=20.0,
                                         reference_changes=[{"time": 7.25, "objective": "speed", "state": "v",
                                                             "value": 3.0}]))
    with pytest.raises(Boom) as info:
        run.advance(20.0)
    notes = info.value.__notes__
    assert any(n.startswith("plant model 'test_py_cart_trim': trim(x) raised at x = [3, ") for n in notes), notes
    assert "in the closed-loop run at t = 7.25 s" in notes


def test_registration_errors_name_the_key(linear_models: tuple[str, str]) -> None:
    make = lambda variant, parameters: qc.LinearPlant(A, B)  # noqa: E731
    with pytest.raises(ValueError, match="'test_linear_cpp' is registered already"):
        qc.register_plant_model("test_linear_cpp", make, LINEAR)
    with pytest.raises(ValueError, match="'npsauv' is registered already"):
        qc.register_plant_model("npsauv", make, LINEAR)
    with pytest.raises(ValueError, match=r"descriptor: missing key 'inputs'"):
        qc.register_plant_model("test_bad", make, {"states": [{"name": "p"}, {"name": "v"}]})
    with pytest.raises(ValueError, match=r"descriptor\.inputs\[0\]: missing key 'name'"):
        qc.register_plant_model("test_bad", make, {"states": [{"name": "p"}, {"name": "v"}], "inputs": [{}]})
    with pytest.raises(ValueError, match=r"descriptor\.roles\.surge: unknown state 'u'; known: p, v"):
        qc.register_plant_model("test_bad", make, qc.PlantDescription(LINEAR.states, LINEAR.inputs,
                                                                      roles=qc.PlantRoles(surge="u")))
    with pytest.raises(ValueError, match=r"descriptor\.inputs\[0\]\.rate_limit must be > 0"):
        qc.register_plant_model("test_bad", make, qc.PlantDescription(LINEAR.states, [qc.InputInfo("F", rate_limit=0)]))
    # Sizes that disagree with the plant: found at registration, on the default plant.
    with pytest.raises(ValueError,
                       match=r"the plant has 2 states and 1 inputs, its descriptor 3 \(descriptor\.states\)"):
        qc.register_plant_model("test_bad", make, qc.PlantDescription([*LINEAR.states, qc.StateInfo("q")],
                                                                      LINEAR.inputs))
    with pytest.raises(ValueError, match="must return a qsscontrol Plant .*got a str"):
        qc.register_plant_model("test_bad", lambda variant, parameters: "plant", LINEAR)
    # A trim of the wrong shape is found when it is called.
    _register("test_py_bad_trim", make, qc.PlantDescription(LINEAR.states, LINEAR.inputs, trim=lambda x: np.zeros(2)))
    with pytest.raises(ValueError, match=r"trim\(x\) must return an array of shape \(1,\), got 1 dimension\(s\) and 2"):
        _core.plant_trim("test_py_bad_trim", [0.0, 0.0])
    assert "test_bad" not in _core.plant_models()
    # A registered model's descriptor reads back as the built-ins' do.
    d = _core.plant_descriptor("test_linear_py")
    assert [s["name"] for s in d["states"]] == ["p", "v"]
    assert d["inputs"][0] == {"name": "F", "unit": "N", "lower": -10.0, "upper": 10.0, "rate_limit": 5.0,
                              "penalty": 0.1, "model_lower": -np.inf, "model_upper": np.inf}
    assert _core.plant_trim("test_linear_py", [0.75, 0.0]) == [K * 0.75]


def test_variants_and_parameters_reach_make() -> None:
    seen: list[tuple[str, dict[str, float]]] = []

    def make(variant: str, parameters: dict[str, float]) -> qc.Plant:
        seen.append((variant, dict(parameters)))
        return qc.LinearPlant(np.array([[0.0, 1.0], [-parameters["k"], -C]]), B)

    _register("test_linear_variants", make, LINEAR, variants=("soft", "stiff"),
              parameters=[qc.PlantParameter("k", 2.0, "N/m", "spring constant")])
    scenario = odc_scenario("test_linear_variants", [0.0, 0.0], POSITION, t_end=1.0)
    scenario.plant.variant, scenario.plant.parameters = "stiff", {"k": 3.0}
    _core.run_scenario(scenario)
    assert seen[-1] == ("stiff", {"k": 3.0})
    scenario.plant.variant = "hard"
    with pytest.raises(ValueError, match=r"plant\.variant: unknown plant variant 'hard'; expected one of: soft, stiff"):
        _core.run_scenario(scenario)
