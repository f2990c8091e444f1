"""The controller-kind registry through the bindings: the gain tables, a kind registered from
Python and flown by the C++ callback controller, the factory hook of the core's "mpc", and a
plant descriptor dict that carries its tuned gains and rigid-body data."""

from __future__ import annotations

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core


class Hold:
    """A law that keeps the held inputs."""

    def step(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return u


def _short_paper(kind: str, t_end: float = 5.0) -> _core.Scenario:
    s = _core.paper_scenario()
    s.t_end = t_end
    s.controller.kind = kind
    return s


def test_gain_tables_are_the_gain_names_with_rules_defaults_and_docs() -> None:
    for kind in ("pid", "smc"):
        rows = _core.controller_gain_table(kind)
        assert [r["name"] for r in rows] == list(_core.controller_gain_names(kind))
        assert all(r["doc"] and r["rule"] and r["rule_text"] for r in rows)
    pid = {r["name"]: r for r in _core.controller_gain_table("pid")}
    assert pid["period"]["default"] == 0.05 and pid["period"]["rule"] == "positive"
    assert pid["pitch_kp"]["default"] is None  # the vehicle's, from its descriptor
    assert pid["pitch_kp"]["rule_text"] == ">= 0 and finite"
    assert _core.controller_gain_table("odc") == []
    with pytest.raises(ValueError, match="unknown controller 'lqr'"):
        _core.controller_gain_table("lqr")


def test_kind_flags() -> None:
    assert _core.controller_kinds()[:4] == ["odc", "pid", "smc", "mpc"]
    assert not _core.controller_kind_info("odc")["sampled"]
    assert _core.controller_kind_info("pid")["has_factory"]
    assert _core.controller_kind_info("mpc")["needs_python"]


def test_a_kind_registered_from_python_flies_in_the_core() -> None:
    seen = {}

    def make(scenario: _core.Scenario, gains: dict[str, float]) -> tuple[Hold, float]:
        seen["plant"] = scenario.plant.model
        return Hold(), gains["period"]

    _core.register_controller_kind("test_hold", make, "keeps the inputs (tests only)",
                                   [{"name": "period", "rule": "positive", "default": 0.5, "doc": "s"}])
    assert "test_hold" in _core.controller_kinds()
    raw = _core.run_scenario(_short_paper("test_hold"))
    assert seen["plant"] == "npsauv"
    assert raw["control_calculations"] == 11  # every 0.5 s over 5 s
    s = _short_paper("test_hold")
    s.controller.gains = {"period": 0.25}
    assert _core.run_scenario(s)["control_calculations"] == 21
    s.controller.gains = {"period": -1.0}
    with pytest.raises(ValueError, match=r"controller\.test_hold\.period: must be > 0"):
        _core.run_scenario(s)


def test_the_mpc_kind_takes_its_factory_from_python() -> None:
    from qsscontrol.control.mpc_loop import register_mpc_kind

    # qsscontrol.control.mpc_loop supplies it at import.
    assert _core.controller_kind_info("mpc")["has_factory"]
    s = _short_paper("mpc")
    try:
        _core.set_controller_kind_factory("mpc", None)
        assert not _core.controller_kind_info("mpc")["has_factory"]
        with pytest.raises(ValueError, match="runs in Python"):
            _core.run_scenario(s)
        _core.set_controller_kind_factory("mpc", lambda scenario, gains: (Hold(), 1.0))
        assert _core.run_scenario(s)["control_calculations"] == 6
    finally:
        register_mpc_kind()
    assert _core.controller_kind_info("mpc")["has_factory"]


def test_the_core_builds_the_tuned_mpc_from_its_registry() -> None:
    pytest.importorskip("osqp")
    import qsscontrol.control.mpc_loop  # noqa: F401  (supplies the factory at import)

    raw = _core.run_scenario(_short_paper("mpc", t_end=2.0))
    assert raw["control_calculations"] == 5  # every 0.5 s (the plan's step) over 2 s


def test_a_descriptor_dict_carries_tuned_gains_and_rigid_body_data() -> None:
    name = "test_kinds_remus_copy"
    descriptor = dict(_core.plant_descriptor("remus100"))
    states = [s["name"] for s in descriptor["states"]]
    if name not in _core.plant_models():
        qc.register_plant_model(name, lambda variant, parameters: _core.Remus100(), {
            **descriptor,
            "baseline_gains": {"pid": {**_core.controller_default_gains("pid", "remus100"), "pitch_kp": 0.5}},
            "rigid_body": {"six_dof_states": states, "inverse_mass_matrix": np.eye(6).tolist()},
        })
    gains = _core.controller_default_gains("pid", name)
    assert gains["pitch_kp"] == 0.5 and gains["nomoto_gain"] == 0.793331580879207
    with pytest.raises(ValueError, match="no tuned gains for plant"):
        _core.controller_default_gains("smc", name)
    with pytest.raises(ValueError, match=r"descriptor\.rigid_body\.six_dof_states needs the 12 states"):
        qc.register_plant_model(name + "_bad", lambda variant, parameters: _core.Remus100(),
                                {**descriptor, "rigid_body": {"six_dof_states": states[:11]}})
