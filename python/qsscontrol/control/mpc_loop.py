"""The LTV MPC (qsscontrol.control.mpc) as a sampled controller inside the C++ QSS2 closed loop.

    run = run_mpc(comparison.npsauv_manoeuvre())        # a ControllerRun
    run = run_mpc(scenario, MpcConfig(...), period=0.2)

The MPC is a Python law object (MpcAutopilot: set_references, reset, step,
set_speed_feedforward) run by `_core.run_with_python_law`: the C++ loop samples it every
`period` s (default: the plan's step), reading the state and the held inputs, and holds its
commands with the same rate limit and zero-order hold as the C++ PID and SMC. At each update the
plant is re-linearised at the current state and held input from its exact Jacobian
(`mpc.discretise`); a plant without an exact Jacobian is refused. Each update is timed in
process (Python call and GIL included). Needs the optional dependency osqp
(`pip install 'qsscontrol[mpc]'`).

The tuned weights (`MPC_TUNING`, the method in scripts/tuning/mpc_design.py): a plan of 10 steps
of 0.5 s (5 s), planned every 0.5 s; state weights surge 10, depth 0.2, heading 2, pitch 5, pitch
and yaw rates 1; planes 1 and 2 on their change per step, n 1e-6
with n free within +-300 rpm of its trim; planes boxed at the plant's limits; other inputs pinned
at their value at the start. Rate limits are the actuators' (the loop's rate limiter).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .. import _core
from .mpc import AutopilotRoles, MpcAutopilot, MpcConfig
from .runs import ControllerRun, run_from_raw

__all__ = ["MPC_TUNING", "mpc_config", "mpc_autopilot", "register_mpc_kind", "run_mpc", "require_osqp"]

# The tuned design (scripts/tuning/mpc_design.py documents the sweep behind the depth weight, the
# horizon and the pitch weight).
MPC_TUNING: Mapping[str, Any] = {
    "horizon": 10,
    "step": 0.5,
    "state_weights": {"u": 10.0, "z": 0.2, "psi": 2.0, "theta": 5.0, "q": 1.0, "r": 1.0},
    "plane_weight": 1.0,
    "plane_rate_weight": 2.0,  # on each plane's change per step: without it the 5 s plan chatters
    "propeller_weight": 1e-6,
    "propeller_span": 300.0,  # rpm either side of the trim
    "planes": ("delta_r", "delta_s"),
}


def require_osqp() -> None:
    """ImportError naming the extra when osqp is missing."""
    try:
        import osqp  # noqa: F401
    except ImportError as exc:
        raise ImportError("the mpc controller needs osqp, the optional dependency of the 'mpc' extra: "
                          "pip install 'qsscontrol[mpc]'") from exc


def _descriptor(scenario: Any) -> dict[str, Any]:
    p = scenario.plant
    return dict(_core.plant_descriptor(p.model, p.variant, dict(p.parameters)))


def _completed(scenario: Any) -> Any:
    """The scenario with the core's defaults filled in (u0 at the plant's trim, limits, u_f)."""
    return _core.complete_scenario(scenario)


def mpc_config(scenario: Any, settings: Mapping[str, Any] | None = None) -> MpcConfig:
    """The tuned MPC configuration (MPC_TUNING) for a `_core.Scenario`'s plant, from its descriptor:
    weights by state name, planes boxed at the scenario's limits, the thrust input within
    +-propeller_span of its initial value, every other input pinned at its initial value.
    `settings` (MpcConfig's fields, e.g. a scenario's [controller.mpc] table) replace the tuned
    values; with both weight vectors given, a plant without the tuned weights' states works too.
    Not checked here: MpcConfig.check (the caller's, with its key paths) or the law's own."""
    given: dict[str, Any] = {k: (list(v) if isinstance(v, (list, tuple, np.ndarray)) else v)
                             for k, v in (settings or {}).items()}
    if "state_weights" in given and "input_weights" in given:
        full = _completed(scenario)
        base = MpcConfig(horizon=int(MPC_TUNING["horizon"]), step=float(MPC_TUNING["step"]),
                         lower=list(full.lower), upper=list(full.upper))
    else:
        base = _tuned_config(scenario)
    return replace(base, **given)


def _tuned_config(scenario: Any) -> MpcConfig:
    d = _descriptor(scenario)
    full = _completed(scenario)
    states = [s["name"] for s in d["states"]]
    inputs = [i["name"] for i in d["inputs"]]
    lower, upper, u0 = np.asarray(full.lower, float), np.asarray(full.upper, float), np.asarray(full.u0, float)
    Q = np.zeros(len(states))
    for name, w in MPC_TUNING["state_weights"].items():
        if name not in states:
            raise ValueError(f"mpc: the plant {d['model']!r} has no state {name!r} (the tuned weights need "
                             f"{sorted(MPC_TUNING['state_weights'])}); give an MpcConfig")
        Q[states.index(name)] = w
    m = len(inputs)
    R, S, lo, hi = np.zeros(m), np.zeros(m), u0.copy(), u0.copy()
    for name in MPC_TUNING["planes"]:
        if name in inputs:
            i = inputs.index(name)
            R[i], lo[i], hi[i] = MPC_TUNING["plane_weight"], lower[i], upper[i]
            S[i] = MPC_TUNING["plane_rate_weight"]
    thrust = _thrust(d)
    if thrust is not None:
        span = MPC_TUNING["propeller_span"]
        R[thrust] = MPC_TUNING["propeller_weight"]
        lo[thrust] = max(lower[thrust], u0[thrust] - span)
        hi[thrust] = min(upper[thrust], u0[thrust] + span)
    return MpcConfig(horizon=int(MPC_TUNING["horizon"]), step=float(MPC_TUNING["step"]), state_weights=Q.tolist(),
                     input_weights=R.tolist(), rate_weights=S.tolist(), lower=lo.tolist(), upper=hi.tolist())


def _thrust(d: Mapping[str, Any]) -> int | None:
    name = d["roles"].get("thrust")
    inputs = [i["name"] for i in d["inputs"]]
    return inputs.index(name) if name in inputs else None


def _state_role(d: Mapping[str, Any], role: str) -> int:
    name = d["roles"].get(role)
    states = [s["name"] for s in d["states"]]
    if name not in states:
        raise ValueError(f"mpc: the plant {d['model']!r} has no {role} state (the MPC autopilot tracks depth, "
                         "heading and surge)")
    return states.index(name)


def mpc_autopilot(scenario: Any, config: MpcConfig | None = None) -> MpcAutopilot:
    """The MPC law for a `_core.Scenario`'s plant: the plant model from its PlantConfig (its exact
    Jacobian; ValueError without one), roles from its descriptor, input reference at the start's
    inputs (its thrust preset follows the speed reference through set_speed_feedforward)."""
    require_osqp()
    d = _descriptor(scenario)
    plant = _core.make_plant(scenario.plant)
    if not plant.has_jacobian:
        raise ValueError(f"mpc: the plant {d['model']!r} has no exact Jacobian; the LTV MPC re-linearises "
                         "from it at every update")
    cfg = mpc_config(scenario) if config is None else config
    roles = AutopilotRoles(surge=_state_role(d, "surge"), depth=_state_role(d, "depth"),
                           heading=_state_role(d, "heading"), thrust=_thrust(d))
    return MpcAutopilot(plant, cfg, roles, input_trim=np.asarray(_completed(scenario).u0, float))


def run_mpc(scenario: Any, config: MpcConfig | None = None, *, memory_budget: int = 0,
            progress: Callable[[float, float], None] | None = None, chunks: int = 100,
            period: float | None = None, driven: Sequence[int] | None = None) -> ControllerRun:
    """Flies a `_core.Scenario` under the LTV MPC in the QSS2 loop; a ControllerRun named
    "mpc". `config`: None for the tuned one (mpc_config). `period`: the sampling period (default
    config.step). `driven`: input indices (default: delta_r, delta_s and the thrust input).
    `memory_budget` in bytes (0: the default); `progress(t, t_end)` after each of `chunks` pieces."""
    law = mpc_autopilot(scenario, config)
    step = law.config.step if period is None else float(period)
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"mpc: period must be > 0, got {period!r}")
    raw = _core.run_with_python_law(scenario, law, step, list(driven or []), memory_budget, True, "mpc",
                                    progress, chunks)
    return run_from_raw("mpc", raw, scenario, timed=True)


def _make_mpc_law(scenario: Any, gains: Mapping[str, float]) -> tuple[MpcAutopilot, float]:
    """The core's factory of the "mpc" kind: the tuned design for the scenario's plant, sampled
    every step of its plan. The core's scenario holds no [controller.mpc] table (`qsscontrol.run`
    flies a scenario's own table from Python), so `gains` is empty here."""
    if scenario is None:
        raise ValueError("mpc: the MPC law is built for a scenario's plant; none was given")
    law = mpc_autopilot(scenario)
    return law, float(law.config.step)


def register_mpc_kind() -> None:
    """Supplies the core's "mpc" kind with its law (done at import), so that the core's registry
    can build it like any other kind (`_core.run_scenario`, a kind's flags say has_factory)."""
    _core.set_controller_kind_factory("mpc", _make_mpc_law)


register_mpc_kind()
