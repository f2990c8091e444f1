"""Closed-loop scenarios: the NPS AUV II under objective directed control."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from .auv import INPUT_NAMES, STATE_NAMES  # noqa: F401  (re-exported: older imports use them from here)
from .validation import HORIZON_POLICIES, validate  # noqa: F401


@dataclass
class Objective:
    """v(x) = sum_i weights[i] (x[states[i]] - references[i])^2, driven by `actuators`."""

    name: str
    states: list[str]
    weights: list[float]
    references: list[float]
    actuators: list[str]

    def reference(self, state: str) -> float:
        return self.references[self.states.index(state)]


@dataclass
class ReferenceChange:
    time: float
    objective: str
    state: str
    value: float


@dataclass
class InputFault:
    """At `time` the input sticks at `value` and leaves every actuator set."""

    time: float
    input: str
    value: float = 0.0


@dataclass
class Reallocation:
    """At `time` the objective is given a new actuator set."""

    time: float
    objective: str
    actuators: list[str]


@dataclass
class Waypoint:
    """A point to pass within the acceptance radius; `speed` is u_r on the leg towards it."""

    x: float
    y: float
    z: float
    speed: float


@dataclass
class Scenario:
    """Everything that defines a run; every field may be changed before `run`.

    Inputs are in the paper's order (eq. 22): delta_r, delta_s, delta_b, delta_bs, delta_bp
    (rad) and n (rpm). The horizon policy is "adaptive" (the default: per objective, from the
    local linear model, at least horizon_length), "literal" (time to the next integrator
    event), "fixed" (horizon_length) or "at_least" (the larger of the two). Angles (phi, theta,
    psi) and their references may lie outside (-pi, pi]: the run normalises them.
    """

    plant_variant: str
    x0: NDArray[np.float64]
    u0: NDArray[np.float64]
    objectives: list[Objective]
    rate_limit: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    u_f: NDArray[np.float64]
    P: NDArray[np.float64]
    dq_rel: float
    dq_min: NDArray[np.float64]
    horizon_policy: str
    horizon_length: float
    horizon_max_length: float
    series_terms: int
    t_end: float
    sample_period: float
    reference_changes: list[ReferenceChange] = field(default_factory=list)
    faults: list[InputFault] = field(default_factory=list)
    reallocations: list[Reallocation] = field(default_factory=list)
    waypoints: list[Waypoint] = field(default_factory=list)
    acceptance_radius: float = 5.0
    lookahead: float = 20.0
    guidance_period: float = 0.5
    profile: bool = True

    def objective(self, name: str) -> Objective:
        for objective in self.objectives:
            if objective.name == name:
                return objective
        raise KeyError(f"no objective named {name!r}; have {[o.name for o in self.objectives]}")

    def copy(self) -> Scenario:
        return copy.deepcopy(self)

    def __eq__(self, other: object) -> bool:
        # Field by field, arrays exactly: the dataclass default would ask numpy for one bool.
        if not isinstance(other, Scenario):
            return NotImplemented
        return _same(self.to_core(), other.to_core())

    def validate(self, source: str = "scenario") -> None:
        """Raises ScenarioError naming `source` and the TOML key of the first problem."""
        validate(self, source)

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Reads a scenario file: what it leaves out is the paper preset's (see scenarios/paper.toml)."""
        from .scenario_files import load_scenario

        return load_scenario(path)

    @classmethod
    def from_toml_string(cls, text: str, source: str = "<string>") -> Scenario:
        from .scenario_files import loads_scenario

        return loads_scenario(text, source)

    def to_toml_string(self) -> str:
        """Every field, commented; reading it back gives an equal scenario."""
        from .scenario_files import dumps_scenario

        return dumps_scenario(self)

    def to_toml(self, path: str | Path) -> Path:
        path = Path(path)
        path.write_text(self.to_toml_string(), encoding="utf-8")
        return path

    def to_core(self) -> dict[str, Any]:
        return {
            "plant_variant": self.plant_variant,
            "x0": np.asarray(self.x0, dtype=float),
            "u0": np.asarray(self.u0, dtype=float),
            "objectives": [
                {
                    "name": o.name,
                    "states": list(o.states),
                    "weights": [float(w) for w in o.weights],
                    "references": [float(r) for r in o.references],
                    "actuators": list(o.actuators),
                }
                for o in self.objectives
            ],
            "rate_limit": np.asarray(self.rate_limit, dtype=float),
            "lower": np.asarray(self.lower, dtype=float),
            "upper": np.asarray(self.upper, dtype=float),
            "u_f": np.asarray(self.u_f, dtype=float),
            "P": np.asarray(self.P, dtype=float),
            "dq_rel": float(self.dq_rel),
            "dq_min": np.asarray(self.dq_min, dtype=float),
            "horizon_policy": self.horizon_policy,
            "horizon_length": float(self.horizon_length),
            "horizon_max_length": float(self.horizon_max_length),
            "series_terms": int(self.series_terms),
            "t_end": float(self.t_end),
            "sample_period": float(self.sample_period),
            "reference_changes": [vars(e) for e in self.reference_changes],
            "faults": [vars(e) for e in self.faults],
            "reallocations": [vars(e) for e in self.reallocations],
            "waypoints": [{k: float(v) for k, v in vars(w).items()} for w in self.waypoints],
            "acceptance_radius": float(self.acceptance_radius),
            "lookahead": float(self.lookahead),
            "guidance_period": float(self.guidance_period),
            "profile": bool(self.profile),
        }

    @classmethod
    def from_core(cls, d: dict[str, Any]) -> Scenario:
        return cls(
            plant_variant=d["plant_variant"],
            x0=np.asarray(d["x0"], dtype=float),
            u0=np.asarray(d["u0"], dtype=float),
            objectives=[Objective(**o) for o in d["objectives"]],
            rate_limit=np.asarray(d["rate_limit"], dtype=float),
            lower=np.asarray(d["lower"], dtype=float),
            upper=np.asarray(d["upper"], dtype=float),
            u_f=np.asarray(d["u_f"], dtype=float),
            P=np.asarray(d["P"], dtype=float),
            dq_rel=float(d["dq_rel"]),
            dq_min=np.asarray(d["dq_min"], dtype=float),
            horizon_policy=d["horizon_policy"],
            horizon_length=float(d["horizon_length"]),
            horizon_max_length=float(d["horizon_max_length"]),
            series_terms=int(d["series_terms"]),
            t_end=float(d["t_end"]),
            sample_period=float(d["sample_period"]),
            reference_changes=[ReferenceChange(**e) for e in d["reference_changes"]],
            faults=[InputFault(**e) for e in d["faults"]],
            reallocations=[Reallocation(**e) for e in d["reallocations"]],
            waypoints=[Waypoint(**w) for w in d["waypoints"]],
            acceptance_radius=float(d["acceptance_radius"]),
            lookahead=float(d["lookahead"]),
            guidance_period=float(d["guidance_period"]),
            profile=bool(d["profile"]),
        )


def paper_scenario() -> Scenario:
    """The paper's section 4 manoeuvre: dive 20 m, turn 0.9 rad, speed up to 1.5 m/s, 300 s."""
    return Scenario.from_core(_core.paper_scenario())


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.shape(a) == np.shape(b) and bool(np.array_equal(a, b, equal_nan=True))
    return bool(a == b) or (isinstance(a, float) and isinstance(b, float) and a != a and b != b)
