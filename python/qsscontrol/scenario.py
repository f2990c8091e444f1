"""Closed-loop scenarios: the NPS AUV II under objective directed control."""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core

STATE_NAMES = ["u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"]
INPUT_NAMES = ["delta_r", "delta_s", "delta_b", "delta_bs", "delta_bp", "n"]
HORIZON_POLICIES = ("literal", "fixed", "at_least")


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
    (rad) and n (rpm). The horizon policy is "literal" (time to the next integrator event),
    "fixed" (horizon_length) or "at_least" (the larger of the two).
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


# The paper's own statistics (section 4.2), shown next to ours.
PAPER_STATS = {
    "control_calculations": 15334,
    "mean_update_rate_hz": 51.0,
    "real_time_factor": 35.0,
    "qss2": 0.36,
    "control": 0.52,
    "executor": 0.12,
}


@dataclass
class RunResult:
    """A closed-loop run sampled every `scenario.sample_period` (exact QSS2 polynomials)."""

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    u: NDArray[np.float64]
    u_dot: NDArray[np.float64]
    horizon: NDArray[np.float64]
    objective_values: NDArray[np.float64]
    references: NDArray[np.float64]
    reference_labels: list[str]
    waypoint_index: NDArray[np.int32]
    waypoint_reached_times: list[float]
    waypoint_reached_distances: list[float]
    state_names: list[str]
    input_names: list[str]
    stats: dict[str, float]
    scenario: Scenario

    def state(self, name: str) -> NDArray[np.float64]:
        return self.x[:, self.state_names.index(name)]

    def input(self, name: str) -> NDArray[np.float64]:
        return self.u[:, self.input_names.index(name)]

    def reference(self, label: str) -> NDArray[np.float64]:
        """The reference of an objective term over time, e.g. reference("depth.z")."""
        return self.references[:, self.reference_labels.index(label)]


ProgressCallback = Callable[[float, float], None]


def run(scenario: Scenario, progress: ProgressCallback | None = None, chunks: int = 100) -> RunResult:
    """Runs the scenario in C++ (the hot loop never calls into Python).

    With `progress`, the run advances in `chunks` pieces and calls progress(t, t_end) after
    each; the pieces do not change the result.
    """
    if progress is None:
        raw = _core.run_scenario(scenario.to_core())
    else:
        runner = _core.ScenarioRun(scenario.to_core())
        for k in range(1, chunks + 1):
            reached = runner.advance(scenario.t_end * k / chunks)
            progress(reached, scenario.t_end)
        raw = runner.result()
    wall = float(raw["wall_time"])
    calculations = int(raw["control_calculations"])
    stats = {
        "control_calculations": calculations,
        "events": int(raw["integrator_events"]) + int(raw["input_events"]),
        "integrator_events": int(raw["integrator_events"]),
        "input_events": int(raw["input_events"]),
        "f_evaluations": int(raw["f_evaluations"]),
        "mean_update_rate_hz": calculations / scenario.t_end,
        "wall_time_s": wall,
        "real_time_factor": scenario.t_end / wall if wall > 0 else float("inf"),
        "qss2": float(raw["qss2_fraction"]),
        "control": float(raw["control_fraction"]),
        "executor": float(raw["executor_fraction"]),
    }
    return RunResult(
        t=np.asarray(raw["t"]),
        x=np.asarray(raw["x"]),
        u=np.asarray(raw["u"]),
        u_dot=np.asarray(raw["u_dot"]),
        horizon=np.asarray(raw["horizon"]),
        objective_values=np.asarray(raw["objective_values"]),
        references=np.asarray(raw["references"]),
        reference_labels=list(raw["reference_labels"]),
        waypoint_index=np.asarray(raw["waypoint_index"]),
        waypoint_reached_times=list(raw["waypoint_reached_times"]),
        waypoint_reached_distances=list(raw["waypoint_reached_distances"]),
        state_names=list(STATE_NAMES),
        input_names=list(INPUT_NAMES),
        stats=stats,
        scenario=scenario.copy(),
    )


def gamma(A: NDArray[np.float64], B: NDArray[np.float64], tau: float, terms: int | None = None) -> NDArray[np.float64]:
    """Gamma(tau) = sum_{k<terms} A^k tau^(k+1)/(k+1)! B (eq. 13 truncated); terms defaults to n."""
    return np.asarray(_core.gamma(A, B, tau, A.shape[0] if terms is None else terms))
