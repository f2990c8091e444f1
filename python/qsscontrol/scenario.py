"""Closed-loop scenarios: the NPS AUV II under objective directed control."""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass, field, fields
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from .auv import INPUT_NAMES, STATE_NAMES  # noqa: F401  (re-exported: older imports use them from here)
from .validation import HORIZON_POLICIES, suggest, validate  # noqa: F401


@functools.cache
def _field_names(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in fields(cls))


class _OnlyFields:
    """Assigning a name that is no field raises AttributeError (with a did-you-mean).

    A typo such as `s.horizon_lenght = 2.0` would otherwise add a new attribute and leave the
    field unchanged, silently; the TOML reader refuses unknown keys the same way.
    """

    __slots__ = ()

    def __setattr__(self, name: str, value: Any) -> None:
        known = _field_names(type(self))
        if name not in known:
            error = AttributeError(f"{type(self).__name__} has no field {name!r}{suggest(name, known)}")
            error.name, error.obj = name, self
            raise error
        object.__setattr__(self, name, value)


@dataclass
class Objective(_OnlyFields):
    """v(x) = sum_i weights[i] (x[states[i]] - references[i])^2, driven by `actuators`."""

    name: str
    states: list[str]
    weights: list[float]
    references: list[float]
    actuators: list[str]

    def reference(self, state: str) -> float:
        """The reference of the term in `state` (ValueError if the objective has no such term)."""
        return self.references[self.states.index(state)]


@dataclass
class ReferenceChange(_OnlyFields):
    """At `time` the term of `objective` in `state` gets the reference `value`."""

    time: float
    objective: str
    state: str
    value: float


@dataclass
class InputFault(_OnlyFields):
    """At `time` the input sticks at `value` and leaves every actuator set."""

    time: float
    input: str
    value: float = 0.0


@dataclass
class Reallocation(_OnlyFields):
    """At `time` the objective is given a new actuator set."""

    time: float
    objective: str
    actuators: list[str]


@dataclass
class Waypoint(_OnlyFields):
    """A point to pass within the acceptance radius; `speed` is u_r on the leg towards it."""

    x: float
    y: float
    z: float
    speed: float


@dataclass
class Scenario(_OnlyFields):
    """Everything that defines a run; every field may be changed before `run`.

    Inputs are in the paper's order (eq. 22): delta_r, delta_s, delta_b, delta_bs, delta_bp
    (rad) and n (rpm). The horizon policy is "adaptive" (the default: per actuator, from the
    local linear model, at least horizon_length), "literal" (time to the next integrator
    event), "fixed" (horizon_length) or "at_least" (the larger of the two). Angles (phi, theta,
    psi) and their references may lie outside (-pi, pi]: the run normalises them.
    envelope_on_violation says what a run does when it leaves the plant's safe envelope:
    "warn" (record it in stats["envelope_violations"]), "stop" (raise SimulationError there)
    or "ignore".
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
    crab_gain: float = 0.0
    envelope_on_violation: str = "warn"
    profile: bool = True
    boundary_layer: float = 0.5
    gradient: str = "predicted"
    envelope_guard: bool = True

    def objective(self, name: str) -> Objective:
        """The objective called `name` (KeyError listing the names if there is none)."""
        for objective in self.objectives:
            if objective.name == name:
                return objective
        raise KeyError(f"no objective named {name!r}; have {[o.name for o in self.objectives]}")

    def copy(self) -> Scenario:
        """A deep copy: changing it leaves this scenario as it is."""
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
        """Reads scenario TOML text; `source` names it in error messages."""
        from .scenario_files import loads_scenario

        return loads_scenario(text, source)

    def to_toml_string(self) -> str:
        """Every field, commented; reading it back gives an equal scenario."""
        from .scenario_files import dumps_scenario

        return dumps_scenario(self)

    def to_toml(self, path: str | Path) -> Path:
        """Writes `to_toml_string()` to `path`; returns the path."""
        path = Path(path)
        path.write_text(self.to_toml_string(), encoding="utf-8")
        return path

    def to_core(self) -> dict[str, Any]:
        """The plain dict the C++ core takes (numpy arrays, lists, floats)."""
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
            "boundary_layer": float(self.boundary_layer),
            "gradient": self.gradient,
            "envelope_guard": bool(self.envelope_guard),
            "t_end": float(self.t_end),
            "sample_period": float(self.sample_period),
            "reference_changes": [vars(e) for e in self.reference_changes],
            "faults": [vars(e) for e in self.faults],
            "reallocations": [vars(e) for e in self.reallocations],
            "waypoints": [{k: float(v) for k, v in vars(w).items()} for w in self.waypoints],
            "acceptance_radius": float(self.acceptance_radius),
            "lookahead": float(self.lookahead),
            "guidance_period": float(self.guidance_period),
            "crab_gain": float(self.crab_gain),
            "envelope_on_violation": self.envelope_on_violation,
            "profile": bool(self.profile),
        }

    @classmethod
    def from_core(cls, d: dict[str, Any]) -> Scenario:
        """The inverse of `to_core`."""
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
            boundary_layer=float(d["boundary_layer"]),
            gradient=d["gradient"],
            envelope_guard=bool(d["envelope_guard"]),
            t_end=float(d["t_end"]),
            sample_period=float(d["sample_period"]),
            reference_changes=[ReferenceChange(**e) for e in d["reference_changes"]],
            faults=[InputFault(**e) for e in d["faults"]],
            reallocations=[Reallocation(**e) for e in d["reallocations"]],
            waypoints=[Waypoint(**w) for w in d["waypoints"]],
            acceptance_radius=float(d["acceptance_radius"]),
            lookahead=float(d["lookahead"]),
            guidance_period=float(d["guidance_period"]),
            crab_gain=float(d["crab_gain"]),
            envelope_on_violation=d["envelope_on_violation"],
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


# ------------------------------------------------------------------------------ by name

PRESET_NAME = "paper"
_PRESET_DESCRIPTION = "the paper's manoeuvre: dive 20 m, turn 0.9 rad, speed up to 1.5 m/s (built-in preset)"


def _scenarios_root() -> Traversable | None:
    """The folder of scenario files shipped inside the package (qsscontrol/scenarios/), if any."""
    import importlib.resources

    root = importlib.resources.files("qsscontrol") / "scenarios"
    return root if root.is_dir() else None


def shipped_scenarios() -> dict[str, Traversable]:
    """The scenario files shipped with the package, by name: "box", "envelope/slow_start", ...

    The name is the file's path inside the package's `scenarios/` folder, without ".toml".
    Empty when the package ships none (a source checkout: there the files are in scenarios/).
    """
    found: dict[str, Traversable] = {}

    def walk(folder: Traversable, prefix: str) -> None:
        for entry in sorted(folder.iterdir(), key=lambda e: e.name):
            if entry.name.startswith((".", "_")):
                continue
            if entry.is_dir():
                walk(entry, f"{prefix}{entry.name}/")
            elif entry.name.endswith(".toml"):
                found[prefix + entry.name.removesuffix(".toml")] = entry

    root = _scenarios_root()
    if root is not None:
        walk(root, "")
    return found


def scenario_names() -> list[str]:
    """Every name `run` and the command line take: "paper" (the preset) and the shipped files."""
    return [PRESET_NAME, *(name for name in shipped_scenarios() if name != PRESET_NAME)]


def describe_scenarios() -> dict[str, str]:
    """Name -> what it is (the first comment line of its file), for every name `run` takes."""
    files = shipped_scenarios()
    described = {PRESET_NAME: _PRESET_DESCRIPTION}
    for name, entry in files.items():
        if name != PRESET_NAME:
            described[name] = _first_comment(entry)
    return described


def _first_comment(entry: Traversable) -> str:
    try:
        text = entry.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        return f"(unreadable: {error})"
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("#"):
            comment = stripped.lstrip("#").strip()
            if comment:
                return comment
        elif stripped:
            break  # the first comment must come before the first key
    return ""


@dataclass(frozen=True)
class ScenarioSpec:
    """A resolved scenario argument: the scenario, a short label and where it came from."""

    scenario: Scenario
    label: str  # "paper", "box", "envelope/slow_start", or a file's stem
    source: str  # "built-in preset", "shipped scenario 'box'", or the file's path


def resolve_scenario(spec: Scenario | str | Path) -> ScenarioSpec:
    """What `run` and the command line make of a scenario argument.

    A Scenario is taken as it is (copied). A string is "paper" (the built-in preset), then the
    name of a shipped scenario file ("box"), then a path to a TOML file; a pathlib.Path is
    always a path. Anything else raises ValueError listing the names there are.
    """
    if isinstance(spec, Scenario):
        return ScenarioSpec(spec.copy(), "scenario", "scenario")
    if isinstance(spec, str):
        if spec == PRESET_NAME:
            return ScenarioSpec(paper_scenario(), PRESET_NAME, "built-in preset")
        files = shipped_scenarios()
        if spec in files:
            from .scenario_files import loads_scenario

            source = str(files[spec])
            return ScenarioSpec(loads_scenario(files[spec].read_text(encoding="utf-8"), source), spec,
                                f"shipped scenario {spec!r}")
    elif not isinstance(spec, Path):
        raise TypeError(f"a scenario is a Scenario, a name ({', '.join(map(repr, scenario_names()))}) or a "
                        f"path to a .toml file; got {type(spec).__name__}")
    path = Path(spec)
    if path.is_file():
        return ScenarioSpec(Scenario.from_toml(path), path.stem, str(path))
    names = scenario_names()
    listed = ", ".join(names)
    if isinstance(spec, str) and not spec.endswith(".toml") and not path.exists():
        import difflib

        close = difflib.get_close_matches(spec, names, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(f"unknown scenario {spec!r}{hint}: give a name ({listed}) or a scenario .toml file")
    problem = "no such file" if not path.exists() else "not a file"
    raise ValueError(f"unknown scenario {str(spec)!r}: {problem} (give a name: {listed}; or a scenario .toml file)")
