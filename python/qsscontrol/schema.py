"""The layout of a scenario: its classes, and which TOML key holds which field.

One table here (SCALARS, STATE_KEYS, INPUT_KEYS, LISTS) serves the reader, the writer (its
comments), the validator (the key it names in an error), the conversion to and from the C++
core's `_core.Scenario` (each entry names the core's attribute) and the README, so that none of
them can drift apart. The classes nest like the file and the C++ structure: `plant`, `horizon`
and `guidance` are tables of their own in both. This module imports nothing of the package: it
is the bottom of the import graph (schema -> validation -> scenario_files -> scenario).
"""

from __future__ import annotations

import difflib
import functools
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from typing import Any


class ScenarioError(ValueError):
    """A scenario that cannot run: `source` (file), `key` (TOML path) and what was expected."""

    def __init__(self, source: str, key: str | None, problem: str) -> None:
        self.source, self.key, self.problem = source, key, problem
        super().__init__(f"{source}: {key}: {problem}" if key else f"{source}: {problem}")


def suggest(name: str, known: Sequence[str]) -> str:
    """' (did you mean 'x'?)' for a near miss, otherwise the list of what exists."""
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    if close:
        return f" (did you mean {close[0]!r}?)"
    return "; expected one of: " + ", ".join(known)


def unknown(what: str, name: str, known: Sequence[str]) -> str:
    return f"unknown {what} {name!r}{suggest(name, known)}"


# ------------------------------------------------------------------------------ classes


_FIELD_NAMES: dict[type, tuple[str, ...]] = {}


def _field_names(cls: type) -> tuple[str, ...]:
    """The fields in their order, then the deprecated flat aliases (computed once per class)."""
    if cls not in _FIELD_NAMES:
        aliases = [name for klass in cls.__mro__ for name, value in vars(klass).items() if isinstance(value, Alias)]
        _FIELD_NAMES[cls] = tuple(f.name for f in fields(cls)) + tuple(aliases)
    return _FIELD_NAMES[cls]


class OnlyFields:
    """Assigning a name that is no field raises AttributeError (with a did-you-mean).

    A typo such as `s.horizon.lenght = 2.0` would otherwise add a new attribute and leave the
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


class Alias:
    """A deprecated flat name for a nested field (`s.horizon_length` for `s.horizon.length`).

    Kept readable and writable because scripts and tests written before the nesting use them.
    """

    def __init__(self, path: str) -> None:
        self.path = path

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        return get_path(obj, self.path)

    def __set__(self, obj: Any, value: Any) -> None:
        set_path(obj, self.path, value)


# Compiled once per path: every run reads and writes each scenario field by its path (the
# type checks, to_core), and splitting the strings each time was a tenth of the Python side.
@functools.lru_cache(maxsize=None)
def _getter(path: str) -> Callable[[Any], Any]:
    return operator.attrgetter(path)


@functools.lru_cache(maxsize=None)
def _parent_and_name(path: str) -> tuple[Callable[[Any], Any] | None, str]:
    parent, _, name = path.rpartition(".")
    return (operator.attrgetter(parent) if parent else None), name


def get_path(obj: Any, path: str) -> Any:
    """obj.a.b for the path "a.b"."""
    return _getter(path)(obj)


def set_path(obj: Any, path: str, value: Any) -> None:
    """obj.a.b = value for the path "a.b"."""
    parent, name = _parent_and_name(path)
    setattr(obj if parent is None else parent(obj), name, value)


@dataclass
class Objective(OnlyFields):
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
class ReferenceChange(OnlyFields):
    """At `time` the term of `objective` in `state` gets the reference `value`."""

    time: float
    objective: str
    state: str
    value: float


@dataclass
class InputFault(OnlyFields):
    """At `time` the input sticks at `value` and leaves every actuator set."""

    time: float
    input: str
    value: float = 0.0


@dataclass
class Reallocation(OnlyFields):
    """At `time` the objective is given a new actuator set."""

    time: float
    objective: str
    actuators: list[str]


@dataclass
class Waypoint(OnlyFields):
    """A point to pass within the acceptance radius; `speed` is u_r on the leg towards it."""

    x: float
    y: float
    z: float
    speed: float


@dataclass
class PlantSpec(OnlyFields):
    """The [plant] table: the registered model, its variant and its named parameters.

    "npsauv" (the NPS AUV II, variants "toolbox" and "corrected_crossflow") or "remus100"
    (parameters current_speed [m/s], current_direction [rad], current_vertical [m/s]).
    """

    model: str = "npsauv"
    variant: str = "toolbox"
    parameters: dict[str, float] = field(default_factory=dict)


@dataclass
class HorizonSpec(OnlyFields):
    """The [horizon] table: the policy and its lengths (see Scenario)."""

    policy: str = "adaptive"
    length: float = 1.8
    max_length: float = 60.0


@dataclass
class GuidanceSpec(OnlyFields):
    """Waypoint guidance ([[waypoints]] and the [guidance] table); none when `waypoints` is empty."""

    waypoints: list[Waypoint] = field(default_factory=list)
    acceptance_radius: float = 5.0
    lookahead: float = 20.0
    period: float = 0.5
    crab_gain: float = 0.0


@dataclass
class ControllerSpec(OnlyFields):
    """Which controller flies the scenario ([controller] kind) and the tables of the baselines.

    `kind`: "odc" (objective directed control, the default), "pid", "smc" (the C++ baselines,
    controllers/controller_registry.hpp) or "mpc" (qsscontrol.mpc in Python). `pid` and `smc`
    hold the [controller.pid] / [controller.smc] gains a scenario sets (flat names such as
    "speed.kp", over the vehicle's tuned defaults); `mpc` the [controller.mpc] keys it sets
    (MPC_KEYS). Every table may be given whatever the kind: `qsscontrol.compare` flies each
    controller with its own table.
    """

    kind: str = "odc"
    pid: dict[str, float] = field(default_factory=dict)
    smc: dict[str, float] = field(default_factory=dict)
    mpc: dict[str, Any] = field(default_factory=dict)

    @property
    def gains(self) -> dict[str, Any]:
        """The table of the chosen kind (empty for "odc"); the same dict, so writable."""
        table = getattr(self, self.kind, None) if self.kind in CONTROLLER_TABLES else None
        return table if isinstance(table, dict) else {}

    def tables(self) -> dict[str, dict[str, Any]]:
        """The non-empty tables by kind."""
        return {kind: dict(getattr(self, kind)) for kind in CONTROLLER_TABLES if getattr(self, kind)}


# The sub-tables of [controller]: the baselines' gains (names from _core.controller_gain_names)
# and the MPC's settings.
GAIN_TABLES = ("pid", "smc")
CONTROLLER_TABLES = (*GAIN_TABLES, "mpc")
CONTROLLER_KINDS = ("odc", "pid", "smc", "mpc")

# The ODC settings of [controller] and [horizon]: kept with another kind (compare flies ODC with
# them) but without effect on a run of that kind, so a file that sets them with kind != "odc"
# gets a warning.
ODC_ONLY_PATHS = ("controller.series_terms", "controller.boundary_layer", "controller.gradient",
                  "controller.envelope_guard", "horizon.policy", "horizon.length", "horizon.max_length")


# ------------------------------------------------------------------------------ the table


@dataclass(frozen=True)
class Scalar:
    """A single value: `key` in `[section]` (top level when section is None) is the Scenario's
    attribute path `attr` and the core's `_core.Scenario` attribute path `core`."""

    section: str | None
    key: str
    attr: str
    kind: type
    unit: str
    help: str
    core: str = ""

    @property
    def core_path(self) -> str:
        return self.core or self.attr

    @property
    def path(self) -> str:
        return self.key if self.section is None else f"{self.section}.{self.key}"


SCALARS: list[Scalar] = [
    Scalar(None, "t_end", "t_end", float, "s", "length of the run"),
    Scalar(None, "sample_period", "sample_period", float, "s", "the results are sampled this often (exact QSS2 polynomials)"),
    Scalar(None, "profile", "profile", bool, "", "time the QSS2 / control / executor split (costs a little)"),
    Scalar("plant", "model", "plant.model", str, "", 'the plant: "npsauv" (NPS AUV II) or "remus100" (REMUS 100)'),
    Scalar("plant", "variant", "plant.variant", str, "",
           'npsauv: "toolbox" (npsauv.m as it is) or "corrected_crossflow"; "" for a model without variants'),
    Scalar("quantum", "dq_rel", "dq_rel", float, "-", "relative quantum: dQ_i = max(dq_min_i, dq_rel |x_i|); >= 0"),
    Scalar("quantum", "method", "method", str, "", '"qss2" (second order) or "qss1" (first order, inputs piecewise constant: not with odc)'),
    Scalar("horizon", "policy", "horizon.policy", str, "",
           '"adaptive" (per actuator, from the local model), "literal" (time to the next event), '
           '"fixed" (length) or "at_least" (the larger)'),
    Scalar("horizon", "length", "horizon.length", float, "s", "T of fixed and at_least; the shortest adaptive horizon"),
    Scalar("horizon", "max_length", "horizon.max_length", float, "s", "cap of the adaptive, literal and at_least horizons"),
    Scalar("controller", "kind", "controller.kind", str, "",
           '"odc" (objective directed control), "pid", "smc" (C++ baselines) or "mpc" (qsscontrol.mpc); '
           "gains in [controller.<kind>]"),
    Scalar("controller", "series_terms", "series_terms", int, "-",
           "0: Gamma exact; N: the paper's series truncated at N terms (for comparison; not with adaptive)"),
    Scalar("controller", "boundary_layer", "boundary_layer", float, "-",
           "slope u_dot_i = -c_i / (b tau_i^2 P_ii) within its bounds; 0: the paper's bang-bang (eq. 17)"),
    Scalar("controller", "gradient", "gradient", str, "",
           '"predicted" (E where the free response is after tau) or "current" (at x_bar, eq. 10)'),
    Scalar("controller", "envelope_guard", "envelope_guard", bool, "",
           "an input turns back toward the plant's safe envelope when the prediction leaves it"),
    Scalar("guidance", "acceptance_radius", "guidance.acceptance_radius", float, "m", "switching circle (3-D): the next leg begins inside it, or once past the waypoint"),
    Scalar("guidance", "lookahead", "guidance.lookahead", float, "m", "ALOS look-ahead distance Delta along the leg"),
    Scalar("guidance", "period", "guidance.period", float, "s", "the references are updated this often"),
    Scalar("guidance", "crab_gain", "guidance.crab_gain", float, "1/(m s)",
           "ALOS adaptation gain of the crab-angle estimate; 0 is plain line of sight"),
    Scalar("envelope", "on_violation", "envelope_on_violation", str, "",
           '"warn" (record; the command line warns), "stop" (error at the first violation) or "ignore"',
           "on_violation"),
]
SCALAR_BY_PATH = {s.path: s for s in SCALARS}

# The deprecated flat attribute names of the fields that now nest (Scenario.horizon_length is
# Scenario.horizon.length).
FLAT_ALIASES: dict[str, str] = {
    "plant_variant": "plant.variant",
    "horizon_policy": "horizon.policy",
    "horizon_length": "horizon.length",
    "horizon_max_length": "horizon.max_length",
    "waypoints": "guidance.waypoints",
    "acceptance_radius": "guidance.acceptance_radius",
    "lookahead": "guidance.lookahead",
    "guidance_period": "guidance.period",
    "crab_gain": "guidance.crab_gain",
}

# [plant] holds model and variant, and the model's named parameters beside them (REMUS 100:
# current_speed = 0.5); the core's registry lists them (validation.plant_models(), from _core.plant_models()).
PLANT_PARAMETERS_ATTR = "plant.parameters"

# Per state, in [states]: name = { initial = ..., dq_min = ... }.
STATE_KEYS: dict[str, tuple[str, str]] = {
    "initial": ("x0", "initial value x0"),
    "dq_min": ("dq_min", "minimum quantum, > 0"),
}
# Per input, in [inputs]: name = { initial = ..., lower = ..., ... }.
INPUT_KEYS: dict[str, tuple[str, str]] = {
    "initial": ("u0", "initial value u0"),
    "lower": ("lower", "lower limit the controller keeps"),
    "upper": ("upper", "upper limit"),
    "rate_limit": ("rate_limit", "|du/dt| <= rate_limit, > 0, per second"),
    "u_f": ("u_f", "preset level u_f the penalty pulls towards"),
    "P": ("P", "diagonal entry of the penalty matrix P"),
}

# [controller] P = [[...]] holds a full P; it is written only when P is not diagonal.
FULL_P_PATH = "controller.P"


# The arrays of tables: the Scenario's attribute path, the Python class and the core's class.
LIST_PATHS: dict[str, tuple[str, type, str]] = {
    "objectives": ("objectives", Objective, "ObjectiveSpec"),
    "reference_changes": ("reference_changes", ReferenceChange, "ReferenceChange"),
    "faults": ("faults", InputFault, "InputFault"),
    "reallocations": ("reallocations", Reallocation, "Reallocation"),
    "waypoints": ("guidance.waypoints", Waypoint, "Waypoint"),
}


@dataclass(frozen=True)
class ItemKey:
    kind: str  # "float", "int", "str", "str_list", "float_list"
    required: bool
    help: str


# [controller.mpc]: qsscontrol.mpc.MpcConfig's fields (its `settings` dict is OSQP's, not a
# scenario's). lower, upper default to the scenario's [inputs] limits; rate_limit to none in the
# QP (the actuators still keep the scenario's rates in the loop), since a propeller at 1.2 rpm/s
# would need a horizon of minutes to cross its range.
MPC_KEYS: dict[str, ItemKey] = {
    "horizon": ItemKey("int", False, "N steps of the plan, >= 1"),
    "step": ItemKey("float", False, "dt of a step [s], > 0; the update period"),
    "state_weights": ItemKey("float_list", False, "diag Q, one per state, >= 0 (default: the tuned design's)"),
    "input_weights": ItemKey("float_list", False, "diag R, one per input, >= 0 (default: the tuned design's)"),
    "rate_weights": ItemKey("float_list", False, "diag S on input steps, one per input (default 0)"),
    "terminal_weights": ItemKey("float_list", False, "diag Q_N, one per state (default Q)"),
    "lower": ItemKey("float_list", False, "input box of the QP (default: the [inputs] lower limits)"),
    "upper": ItemKey("float_list", False, "(default: the [inputs] upper limits)"),
    "rate_limit": ItemKey("float_list", False,
                          "per second, one per input, inf: none (default: none in the QP); the plan "
                          "must be long enough to cross each box at its rate"),
    "eps": ItemKey("float", False, "OSQP eps_abs = eps_rel, > 0"),
    "max_iter": ItemKey("int", False, "OSQP iterations per update"),
}


# Arrays of tables ([[objectives]], ...). A file that has one replaces the preset's list.
LISTS: dict[str, dict[str, ItemKey]] = {
    "objectives": {
        "name": ItemKey("str", True, "unique name"),
        "states": ItemKey("str_list", True, "the states of the terms w (x - r)^2"),
        "weights": ItemKey("float_list", False, "w per term, > 0 (default 1)"),
        "references": ItemKey("float_list", False, "r per term (default: the state's initial value)"),
        "actuators": ItemKey("str_list", True, "the inputs that serve this objective; sets are disjoint"),
    },
    "reference_changes": {
        "time": ItemKey("float", True, "when [s]"),
        "objective": ItemKey("str", True, "whose term"),
        "state": ItemKey("str", True, "which term"),
        "value": ItemKey("float", True, "the new reference"),
    },
    "faults": {
        "time": ItemKey("float", True, "when [s]"),
        "input": ItemKey("str", True, "the input that sticks"),
        "value": ItemKey("float", False, "where it sticks (default 0)"),
    },
    "reallocations": {
        "time": ItemKey("float", True, "when [s]"),
        "objective": ItemKey("str", True, "which objective"),
        "actuators": ItemKey("str_list", True, "its new actuator set"),
    },
    "waypoints": {
        "x": ItemKey("float", True, "north [m]"),
        "y": ItemKey("float", True, "east [m]"),
        "z": ItemKey("float", True, "depth [m], >= 0"),
        "speed": ItemKey("float", False, "u_r on the leg towards it [m/s] (default: the u reference of the objectives)"),
    },
}

SECTIONS = sorted({s.section for s in SCALARS if s.section is not None} | {"states", "inputs"})
TOP_LEVEL_KEYS = [s.key for s in SCALARS if s.section is None] + SECTIONS + list(LISTS)
# The estimation tables (estimation_config.py reads and writes them).
TOP_LEVEL_KEYS += ["truth", "current", "sensors", "estimator"]
