"""The layout of a scenario: its classes, and which TOML key holds which field.

Every key of the file is one `Field` in one of the tables here (SCALARS, STATE_KEYS, INPUT_KEYS,
MPC_KEYS, LISTS and the estimation tables), which serve the reader, the writer (its comments),
the validator (the key it names in an error), the conversion to and from the C++ core's
`_core.Scenario` (each entry names the core's attribute) and the README, so that none of them
can drift apart. The classes nest like the file: `plant`, `quantum`, `horizon`, `controller`,
`guidance` and `envelope` are its tables (the C++ structure keeps the ODC settings, dq_rel and
on_violation at its top level, which each field's core path says). This module imports nothing
of the package but the core, whose registry lists the controller kinds: it is the bottom of the
scenario layer (schema -> estimation, validation -> files -> scenario).
"""

from __future__ import annotations

import difflib
import functools
import operator
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, Protocol

from .. import _core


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
        alias = getattr(type(self), name, None)
        if isinstance(alias, Alias):
            warnings.warn(alias.deprecation(self), DeprecationWarning, stacklevel=2)  # at the caller's line
            set_path(self, alias.path, value)
            return
        object.__setattr__(self, name, value)


class Alias:
    """A deprecated flat name for a nested field (`s.horizon_length` for `s.horizon.length`).

    Kept readable and writable, with a DeprecationWarning naming the new place, because scripts
    written before the nesting use them.
    """

    def __init__(self, path: str) -> None:
        self.path = path
        self.name = path

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def deprecation(self, obj: Any) -> str:
        cls = type(obj).__name__
        return f"{cls}.{self.name} is deprecated: use {cls}.{self.path}, nested as in the scenario file"

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        warnings.warn(self.deprecation(obj), DeprecationWarning, stacklevel=2)
        return get_path(obj, self.path)

    def __set__(self, obj: Any, value: Any) -> None:
        # Reached by object.__setattr__ only: OnlyFields.__setattr__ sets an alias itself.
        warnings.warn(self.deprecation(obj), DeprecationWarning, stacklevel=2)
        set_path(obj, self.path, value)


# Compiled once per path: every run reads and writes each scenario field by its path (the
# type checks, to_core), and splitting the strings each time would cost a tenth of the Python side.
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
class QuantumSpec(OnlyFields):
    """The [quantum] table: the relative quantum (the minimum quantum per state is in [states])
    and the QSS method."""

    dq_rel: float = 1e-3
    method: str = "qss2"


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
    """Which controller flies the scenario ([controller] kind), the tables of the baselines and
    the settings of objective directed control.

    `kind`: one of the core's registry (`controller_kinds()`): "odc" (objective directed
    control, the default), "pid", "smc" (the C++ baselines, controllers/controller_registry.hpp),
    "mpc" (qsscontrol.control.mpc in Python) or a kind registered since. `pid` and `smc`
    hold the [controller.pid] / [controller.smc] gains a scenario sets (flat names such as
    "speed.kp", over the vehicle's tuned defaults); `mpc` the [controller.mpc] keys it sets
    (MPC_KEYS); `registered` the gain tables of the other registered kinds, by kind. Every
    table may be given whatever the kind: `qsscontrol.compare` flies each controller with its
    own table.
    """

    kind: str = "odc"
    pid: dict[str, float] = field(default_factory=dict)
    smc: dict[str, float] = field(default_factory=dict)
    mpc: dict[str, Any] = field(default_factory=dict)
    # Objective directed control's settings, in [controller] beside kind (see SCALARS); after
    # the tables, so that ControllerSpec(kind, pid, smc, mpc) keeps its meaning.
    series_terms: int = 0
    boundary_layer: float = 0.5
    gradient: str = "predicted"
    envelope_guard: bool = True
    guard_lookahead: float = 8.0  # the core's ControllerConfig::kDefaultGuardLookahead
    registered: dict[str, dict[str, float]] = field(default_factory=dict)

    @property
    def gains(self) -> dict[str, Any]:
        """The table of the chosen kind (empty for "odc"); the same dict, so writable."""
        if self.kind not in controller_tables():
            return {}
        if self.kind in _OWN_FIELDS:
            table = getattr(self, self.kind)
            return table if isinstance(table, dict) else {}
        return self.registered.setdefault(self.kind, {})

    def table(self, kind: str) -> Any:
        """The [controller.<kind>] table as held (a dict, unless a caller put something else)."""
        return getattr(self, kind) if kind in _OWN_FIELDS else self.registered.get(kind, {})

    def set_table(self, kind: str, table: dict[str, Any]) -> None:
        if kind in _OWN_FIELDS:
            setattr(self, kind, table)
        else:
            self.registered[kind] = table

    def tables(self) -> dict[str, dict[str, Any]]:
        """The non-empty tables by kind."""
        return {kind: dict(self.table(kind)) for kind in controller_tables() if self.table(kind)}


# The kinds whose table is a field of ControllerSpec; any other kind's is in `registered`.
_OWN_FIELDS = ("pid", "smc", "mpc")


@dataclass
class EnvelopeSpec(OnlyFields):
    """The [envelope] table: what a run does when it leaves the plant's safe envelope."""

    on_violation: str = "warn"


@dataclass
class OutcomeSpec(OnlyFields):
    """The [outcome] table: when a run counts as having reached its objectives.

    An objective term (a state and its reference) has settled when its error stays within its
    band over the last `hold` seconds of the run. The band follows the state's unit in the plant
    descriptor: `length_band` for m, `angle_band` for rad (on the wrapped error), `speed_band`
    for m/s, `rate_band` for rad/s and `band` for any other unit. RunResult.outcome() applies it.
    """

    hold: float = 100.0
    length_band: float = 0.1
    angle_band: float = 0.01
    speed_band: float = 0.05
    rate_band: float = 0.01
    band: float = 0.01


class ScenarioFields(Protocol):
    """What the reader, the writer and the checks (files.py, validation.py) use of a scenario:
    the fields of the Scenario class (scenario.py) and its two conversions to the core. Named
    here, below those modules, so that they type their argument without importing scenario.py,
    which imports them. Arrays and the estimation tables are Any here; Scenario's own
    annotations say what they hold."""

    plant: PlantSpec
    x0: Any
    u0: Any
    objectives: list[Objective]
    rate_limit: Any
    lower: Any
    upper: Any
    u_f: Any
    P: Any
    quantum: QuantumSpec
    dq_min: Any
    horizon: HorizonSpec
    t_end: float
    sample_period: float
    reference_changes: list[ReferenceChange]
    faults: list[InputFault]
    reallocations: list[Reallocation]
    guidance: GuidanceSpec
    envelope: EnvelopeSpec
    outcome: OutcomeSpec
    profile: bool
    controller: ControllerSpec
    estimation: Any

    def plant_config(self) -> Any: ...

    def to_core(self) -> Any: ...


# The controller kinds and the sub-tables of [controller] come from the core's registry, read at
# each call, so that a kind registered after import (`_core.register_controller_kind`) is seen.
def controller_kinds() -> tuple[str, ...]:
    """The kinds a scenario may choose, in the registry's order."""
    return tuple(_core.controller_kinds())


def gain_tables() -> tuple[str, ...]:
    """The kinds with a gain table the core checks and resolves ([controller.<kind>] of numbers)."""
    return tuple(kind for kind in _core.controller_kinds() if _core.controller_gain_table(kind))


def python_table(kind: str) -> bool:
    """Whether a kind's settings are a Python table the core scenario cannot carry (the MPC's
    [controller.mpc]: lists, OSQP's settings): such a kind runs from Python with that table."""
    return kind in PYTHON_TABLES and bool(_core.controller_kind_info(kind)["needs_python"])


def controller_tables() -> tuple[str, ...]:
    """Every [controller.<kind>] sub-table a file may have: the gain tables, then Python's."""
    return (*gain_tables(), *(kind for kind in PYTHON_TABLES if kind in _core.controller_kinds()))


def __getattr__(name: str) -> tuple[str, ...]:
    # GAIN_TABLES, CONTROLLER_TABLES and CONTROLLER_KINDS, importable as constants, computed when read.
    computed = {"GAIN_TABLES": gain_tables, "CONTROLLER_TABLES": controller_tables,
                "CONTROLLER_KINDS": controller_kinds}
    if name in computed:
        return computed[name]()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# The ODC settings of [controller] and [horizon]: kept with another kind (compare flies ODC with
# them) but without effect on a run of that kind, so a file that sets them with kind != "odc"
# gets a warning.
ODC_ONLY_PATHS = ("controller.series_terms", "controller.boundary_layer", "controller.gradient",
                  "controller.envelope_guard", "controller.guard_lookahead", "horizon.policy", "horizon.length", "horizon.max_length")


# ------------------------------------------------------------------------------ the table


@dataclass(frozen=True)
class Field:
    """One key of the file, declared once for the reader, the writer (its comment), the checks
    (the key an error names), the conversion to and from the core and the README.

    `key` in `[section]` (top level when section is None; "objectives" for an item of
    [[objectives]], "sensors.<name>" for a key of any sensor) is the Python path `attr` (on the
    Scenario, or on the item of an array of tables; "" for a key of a table that Python keeps
    as a dict: [controller.mpc], the estimation tables) and the core's `_core.Scenario` path
    `core` (when it differs from attr). `kind` is its type and shape: float, int, str, bool, or
    "float_list", "str_list"; the estimation tables' "floats" (one number or one per state),
    "strs", "xyz" (3 numbers), "pairs" ([[begin, end], ...]), "bias" ({ input = value }),
    "channel" (a number or a table of CHANNEL_KEYS) and "seed" (an integer in [0, 2**64)).
    `help` says what it means and its value rule (the core checks the values); `required`: an
    item of an array of tables must give it."""

    section: str | None
    key: str
    attr: str
    kind: type | str
    unit: str
    help: str
    core: str = ""
    required: bool = False
    in_core: bool = True  # False: a setting of the Python layer only, which the core scenario lacks

    @property
    def core_path(self) -> str:
        return self.core or self.attr

    @property
    def path(self) -> str:
        return self.key if self.section is None else f"{self.section}.{self.key}"


# The fields of single values (the scalars of the top level and of [plant], [quantum], ...): the
# same class, under the name the list of them has.
Scalar = Field


def keyed(*fields: Field) -> dict[str, Field]:
    """The fields of one table by their key, in the file's order."""
    return {f.key: f for f in fields}


SCALARS: list[Field] = [
    Scalar(None, "t_end", "t_end", float, "s", "length of the run"),
    Scalar(None, "sample_period", "sample_period", float, "s", "the results are sampled this often (exact QSS2 polynomials)"),
    Scalar(None, "profile", "profile", bool, "", "time the QSS2 / control / executor split (costs a little)"),
    Scalar("plant", "model", "plant.model", str, "", 'the plant: "npsauv" (NPS AUV II) or "remus100" (REMUS 100)'),
    Scalar("plant", "variant", "plant.variant", str, "",
           'npsauv: "toolbox" (npsauv.m as it is) or "corrected_crossflow"; "" for a model without variants'),
    Scalar("quantum", "dq_rel", "quantum.dq_rel", float, "-", "relative quantum: dQ_i = max(dq_min_i, dq_rel |x_i|); >= 0",
           "dq_rel"),
    Scalar("quantum", "method", "quantum.method", str, "",
           '"qss2" (second order) or "qss1" (first order, inputs piecewise constant: not with odc)', "method"),
    Scalar("horizon", "policy", "horizon.policy", str, "",
           '"adaptive" (per actuator, from the local model), "literal" (time to the next event), '
           '"fixed" (length) or "at_least" (the larger)'),
    Scalar("horizon", "length", "horizon.length", float, "s", "T of fixed and at_least; the shortest adaptive horizon"),
    Scalar("horizon", "max_length", "horizon.max_length", float, "s", "cap of the adaptive, literal and at_least horizons"),
    Scalar("controller", "kind", "controller.kind", str, "",
           '"odc" (objective directed control), "pid", "smc" (C++ baselines), "mpc" (qsscontrol.mpc) '
           "or a kind registered since (qsscontrol._core.controller_kinds()); gains in [controller.<kind>]"),
    Scalar("controller", "series_terms", "controller.series_terms", int, "-",
           "0: Gamma exact; N: the paper's series truncated at N terms (for comparison; not with adaptive)",
           "series_terms"),
    Scalar("controller", "boundary_layer", "controller.boundary_layer", float, "-",
           "slope u_dot_i = -c_i / (b tau_i^2 P_ii) within its bounds; 0: the paper's bang-bang (eq. 17)",
           "boundary_layer"),
    Scalar("controller", "gradient", "controller.gradient", str, "",
           '"predicted" (E where the free response is after tau) or "current" (at x_bar, eq. 10)', "gradient"),
    Scalar("controller", "envelope_guard", "controller.envelope_guard", bool, "",
           "an input turns back toward the plant's safe envelope when the prediction leaves it", "envelope_guard"),
    Scalar("controller", "guard_lookahead", "controller.guard_lookahead", float, "-",
           "how far ahead the guard predicts, in multiples of each input's horizon (>= 1; adaptive horizon)",
           "guard_lookahead"),
    Scalar("guidance", "acceptance_radius", "guidance.acceptance_radius", float, "m", "switching circle (3-D): the next leg begins inside it, or once past the waypoint"),
    Scalar("guidance", "lookahead", "guidance.lookahead", float, "m", "ALOS look-ahead distance Delta along the leg"),
    Scalar("guidance", "period", "guidance.period", float, "s", "the references are updated this often"),
    Scalar("guidance", "crab_gain", "guidance.crab_gain", float, "1/(m s)",
           "ALOS adaptation gain of the crab-angle estimate; 0 is plain line of sight"),
    Scalar("envelope", "on_violation", "envelope.on_violation", str, "",
           '"warn" (record; the command line warns), "stop" (error at the first violation) or "ignore"',
           "on_violation"),
    Scalar("outcome", "hold", "outcome.hold", float, "s",
           "an objective term has settled when its error stays within its band over the run's last hold seconds",
           in_core=False),
    Scalar("outcome", "length_band", "outcome.length_band", float, "m", "the band of a state in m (depth, ...)",
           in_core=False),
    Scalar("outcome", "angle_band", "outcome.angle_band", float, "rad",
           "the band of a state in rad (heading, ...), on the wrapped error", in_core=False),
    Scalar("outcome", "speed_band", "outcome.speed_band", float, "m/s", "the band of a state in m/s (speed, ...)",
           in_core=False),
    Scalar("outcome", "rate_band", "outcome.rate_band", float, "rad/s", "the band of a state in rad/s", in_core=False),
    Scalar("outcome", "band", "outcome.band", float, "", "the band of a state in any other unit", in_core=False),
]
# The tables of single values in the file's order.
SCALAR_TABLES = ("plant", "quantum", "horizon", "controller", "guidance", "envelope", "outcome")
SCALAR_BY_PATH = {s.path: s for s in SCALARS}

# The deprecated flat attribute names of the fields that nest (Scenario.horizon_length is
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
    "dq_rel": "quantum.dq_rel",
    "series_terms": "controller.series_terms",
    "boundary_layer": "controller.boundary_layer",
    "gradient": "controller.gradient",
    "envelope_guard": "controller.envelope_guard",
    "envelope_on_violation": "envelope.on_violation",
}

# [plant] holds model and variant, and the model's named parameters beside them (REMUS 100:
# current_speed = 0.5); the core's registry lists them (validation.plant_models(), from _core.plant_models()).
PLANT_PARAMETERS_ATTR = "plant.parameters"

# Per state, in [states]: name = { initial = ..., dq_min = ... }; attr is the Scenario's array.
STATE_KEYS: dict[str, Field] = keyed(
    Field("states", "initial", "x0", float, "", "initial value x0"),
    Field("states", "dq_min", "dq_min", float, "", "minimum quantum, > 0"),
)
# Per input, in [inputs]: name = { initial = ..., lower = ..., ... }; "P" is the diagonal of s.P.
INPUT_KEYS: dict[str, Field] = keyed(
    Field("inputs", "initial", "u0", float, "", "initial value u0"),
    Field("inputs", "lower", "lower", float, "", "lower limit the controller keeps"),
    Field("inputs", "upper", "upper", float, "", "upper limit"),
    Field("inputs", "rate_limit", "rate_limit", float, "", "|du/dt| <= rate_limit, > 0, per second"),
    Field("inputs", "u_f", "u_f", float, "", "preset level u_f the penalty pulls towards"),
    Field("inputs", "P", "P", float, "", "diagonal entry of the penalty matrix P"),
)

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


# [controller.mpc]: qsscontrol.control.mpc.MpcConfig's fields (its `settings` dict is OSQP's, not a
# scenario's). lower, upper default to the scenario's [inputs] limits; rate_limit to none in the
# QP (the actuators still keep the scenario's rates in the loop), since a propeller at 1.2 rpm/s
# would need a horizon of minutes to cross its range.
MPC_KEYS: dict[str, Field] = keyed(
    Field("controller.mpc", "horizon", "", "int", "", "N steps of the plan, >= 1"),
    Field("controller.mpc", "step", "", "float", "", "dt of a step [s], > 0; the update period"),
    Field("controller.mpc", "state_weights", "", "float_list", "", "diag Q, one per state, >= 0 (default: the tuned design's)"),
    Field("controller.mpc", "input_weights", "", "float_list", "", "diag R, one per input, >= 0 (default: the tuned design's)"),
    Field("controller.mpc", "rate_weights", "", "float_list", "", "diag S on input steps, one per input (default 0)"),
    Field("controller.mpc", "terminal_weights", "", "float_list", "", "diag Q_N, one per state (default Q)"),
    Field("controller.mpc", "lower", "", "float_list", "", "input box of the QP (default: the [inputs] lower limits)"),
    Field("controller.mpc", "upper", "", "float_list", "", "(default: the [inputs] upper limits)"),
    Field("controller.mpc", "rate_limit", "", "float_list", "",
          "per second, one per input, inf: none (default: none in the QP); the plan "
          "must be long enough to cross each box at its rate"),
    Field("controller.mpc", "eps", "", "float", "", "OSQP eps_abs = eps_rel, > 0"),
    Field("controller.mpc", "max_iter", "", "int", "", "OSQP iterations per update"),
)


# The kinds whose settings table is Python's, with its keys.
PYTHON_TABLES: dict[str, dict[str, Field]] = {"mpc": MPC_KEYS}


# Arrays of tables ([[objectives]], ...). A file that has one replaces the preset's list. attr
# is the item's field (Objective.name, ...), which is also the core's.
LISTS: dict[str, dict[str, Field]] = {
    "objectives": keyed(
        Field("objectives", "name", "name", "str", "", "unique name", required=True),
        Field("objectives", "states", "states", "str_list", "", "the states of the terms w (x - r)^2", required=True),
        Field("objectives", "weights", "weights", "float_list", "", "w per term, > 0 (default 1)"),
        Field("objectives", "references", "references", "float_list", "", "r per term (default: the state's initial value)"),
        Field("objectives", "actuators", "actuators", "str_list", "",
              "the inputs that serve this objective; sets are disjoint", required=True),
    ),
    "reference_changes": keyed(
        Field("reference_changes", "time", "time", "float", "", "when [s]", required=True),
        Field("reference_changes", "objective", "objective", "str", "", "whose term", required=True),
        Field("reference_changes", "state", "state", "str", "", "which term", required=True),
        Field("reference_changes", "value", "value", "float", "", "the new reference", required=True),
    ),
    "faults": keyed(
        Field("faults", "time", "time", "float", "", "when [s]", required=True),
        Field("faults", "input", "input", "str", "", "the input that sticks", required=True),
        Field("faults", "value", "value", "float", "", "where it sticks (default 0)"),
    ),
    "reallocations": keyed(
        Field("reallocations", "time", "time", "float", "", "when [s]", required=True),
        Field("reallocations", "objective", "objective", "str", "", "which objective", required=True),
        Field("reallocations", "actuators", "actuators", "str_list", "", "its new actuator set", required=True),
    ),
    "waypoints": keyed(
        Field("waypoints", "x", "x", "float", "", "north [m]", required=True),
        Field("waypoints", "y", "y", "float", "", "east [m]", required=True),
        Field("waypoints", "z", "z", "float", "", "depth [m], >= 0", required=True),
        Field("waypoints", "speed", "speed", "float", "",
              "u_r on the leg towards it [m/s] (default: the u reference of the objectives)"),
    ),
}


# The estimation tables (docs/estimation.md): how the truth differs from the controller's model,
# the ocean current, the sensors and the estimator. Python keeps each as a dict (attr ""); the
# core's config of the table has an attribute of the key's name (estimation.py fills them).
TRUTH_KEYS: dict[str, Field] = keyed(
    Field("truth", "damping_scale", "", "float", "", "the sway/heave/rate (damping) forces of the truth scaled by this, > 0"),
    Field("truth", "ballast", "", "float", "", "an extra weight [N] (an added mass) at ballast_position"),
    Field("truth", "ballast_position", "", "xyz", "", "where the ballast sits [m], body axes [x, y, z] (a CG shift)"),
    Field("truth", "input_bias", "", "bias", "", "a fixed offset per input the truth adds: { name = value }"),
    Field("truth", "step", "", "float", "", "the truth's RK4 step [s]"),
)
CURRENT_KEYS: dict[str, Field] = keyed(
    Field("current", "mode", "", "str", "", '"constant" or "gauss_markov" (SIMremus100.m\'s first-order process)'),
    Field("current", "discretisation", "", "str", "", '"exact" (exp(-h/T), the toolbox\'s) or "euler"'),
    Field("current", "step", "", "float", "", "the current's sample time h [s]"),
    Field("current", "speed", "", "channel", "",
          "Vc [m/s]: a number, or { initial, mean, time_constant, noise_std, lower, upper }"),
    Field("current", "direction", "", "channel", "", "betaVc [rad], the direction it flows towards: as speed"),
    Field("current", "vertical", "", "float", "", "w_c [m/s], positive down"),
    Field("current", "seed", "", "seed", "", "the current's random seed"),
)
# The keys of a current channel given as a table (a Gauss-Markov process).
CHANNEL_KEYS = ("initial", "mean", "time_constant", "noise_std", "lower", "upper")
SENSOR_KEYS: dict[str, Field] = keyed(
    Field("sensors.<name>", "kind", "", "str", "", 'depth, ahrs, gyro, dvl or usbl (default: the table\'s name)'),
    Field("sensors.<name>", "states", "", "strs", "", "the states it measures (default: the kind's)"),
    Field("sensors.<name>", "rate", "", "float", "", "samples per second [Hz], > 0"),
    Field("sensors.<name>", "offset", "", "float", "", "time of the first sample [s]"),
    Field("sensors.<name>", "noise_std", "", "floats", "", "white-noise std, one or per state"),
    Field("sensors.<name>", "bias_walk", "", "floats", "", "bias random-walk density [unit/sqrt(s)], one or per state"),
    Field("sensors.<name>", "dropouts", "", "pairs", "", "[[begin, end], ...] intervals without samples [s]"),
)
ESTIMATOR_KEYS: dict[str, Field] = keyed(
    Field("estimator", "source", "", "str", "",
          '"true" (the truth injected every true_period), "ekf" or "raw" (the measurements)'),
    Field("estimator", "P0", "", "floats", "", "the EKF's initial covariance diagonal, one or per state"),
    Field("estimator", "Q", "", "floats", "", "the EKF's process-noise density diagonal [unit^2/s], one or per state"),
    Field("estimator", "max_step", "", "float", "", "the EKF's RK4 substep [s]"),
    Field("estimator", "true_period", "", "float", "", 'source "true": how often the true state is injected [s]'),
    Field("estimator", "injection", "", "str", "",
          '"correct" (requantise only the states an injection takes out of their quantum band) or '
          '"reset" (requantise every state, refresh the whole Jacobian)'),
    Field("estimator", "seed", "", "seed", "", "the sensors' random seed"),
)
# The estimation tables in the file's order; [sensors.<name>] holds one SENSOR_KEYS table per sensor.
ESTIMATION_TABLES: dict[str, dict[str, Field]] = {
    "truth": TRUTH_KEYS, "current": CURRENT_KEYS, "sensors": SENSOR_KEYS, "estimator": ESTIMATOR_KEYS,
}

SECTIONS = sorted({s.section for s in SCALARS if s.section is not None} | {"states", "inputs"})
TOP_LEVEL_KEYS = [s.key for s in SCALARS if s.section is None] + SECTIONS + list(LISTS) + list(ESTIMATION_TABLES)
