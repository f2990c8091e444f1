"""Closed-loop scenarios: a plant (the NPS AUV II by default) under objective directed control.

The fields are defined by the C++ structure (cpp/scenario.hpp, bound as `_core.Scenario`) and
by one table in schema.py that says where each lives in the file, here and in the core.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import importlib.resources
from dataclasses import dataclass, field
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from .estimation import EstimationSpec
from .estimation import from_core as _estimation_from_core
from .estimation import to_core as _estimation_to_core
from .files import PAPER_TOML_HEADER, dumps_scenario, read_scenario
from .schema import (
    FLAT_ALIASES,
    LIST_PATHS,
    LISTS,
    SCALARS,
    Alias,
    ControllerSpec,
    EnvelopeSpec,
    OutcomeSpec,
    GuidanceSpec,
    HorizonSpec,
    InputFault,
    Objective,
    OnlyFields,
    PlantSpec,
    QuantumSpec,
    Reallocation,
    ReferenceChange,
    ScenarioError,
    Waypoint,
    gain_tables,
    get_path,
    set_path,
    suggest,
)
from .validation import validate, plant_description, plant_models

__all__ = ["ControllerSpec", "EnvelopeSpec", "OutcomeSpec", "GuidanceSpec", "HorizonSpec", "InputFault", "Objective", "PlantSpec",
           "QuantumSpec", "Reallocation", "ReferenceChange", "Scenario", "ScenarioSpec", "Waypoint", "load_scenario", "loads_scenario", "paper_scenario",
           "plant_scenario", "resolve_scenario", "scenario_names", "shipped_scenarios", "suggest"]

# The paper preset's state and input names (older imports take them from here).
_PAPER_PLANT = _core.paper_scenario().plant
STATE_NAMES: list[str] = [str(x["name"]) for x in _core.plant_descriptor(_PAPER_PLANT.model, _PAPER_PLANT.variant)["states"]]
INPUT_NAMES: list[str] = [str(u["name"]) for u in _core.plant_descriptor(_PAPER_PLANT.model, _PAPER_PLANT.variant)["inputs"]]
HORIZON_POLICIES = ("adaptive", "literal", "fixed", "at_least")  # re-exported for older imports

# The per-state and per-input vectors, as the core names them too.
_VECTORS = ("x0", "u0", "rate_limit", "lower", "upper", "u_f", "dq_min")


def _empty() -> NDArray[np.float64]:
    return np.zeros(0)


_CONVERT: dict[type | str, Any] = {float: float, int: int, bool: bool, str: str}  # by a scalar Field's kind


_IMMUTABLE = (str, int, float, bool, type(None), np.generic, Path)


def _deep_copy(value: Any) -> Any:
    """copy.deepcopy for what a scenario holds (its dataclasses, lists, dicts, arrays, numbers,
    strings), five times faster: `run` copies every scenario it is given, and the generic
    deepcopy's memo and reduce protocol were a third of the Python side of a run. Anything else
    goes to copy.deepcopy. Unlike deepcopy it does not keep one object shared by two fields
    shared in the copy; a scenario never relies on that."""
    if isinstance(value, _IMMUTABLE):
        return value
    kind = type(value)
    if kind is list:
        return [_deep_copy(item) for item in value]
    if kind is dict:
        return {key: _deep_copy(item) for key, item in value.items()}
    if kind is tuple:
        return tuple(_deep_copy(item) for item in value)
    if kind is np.ndarray:
        return value.copy()
    if dataclasses.is_dataclass(value) and hasattr(value, "__dict__"):
        duplicate = object.__new__(kind)
        # Straight into __dict__: OnlyFields' __setattr__ (and a frozen dataclass's) would refuse
        # or re-check names that are the original's own.
        duplicate.__dict__.update({name: _deep_copy(item) for name, item in value.__dict__.items()})
        return duplicate
    return copy.deepcopy(value)


@dataclass
class Scenario(OnlyFields):
    """Everything that defines a run; every field may be changed before `run`.

    It nests like the scenario file: `plant` ([plant]: model, variant, parameters), `quantum`
    ([quantum]: dq_rel), `horizon` ([horizon]: policy, length, max_length), `controller`
    ([controller]: kind, series_terms, boundary_layer, gradient, envelope_guard and the
    [controller.<kind>] tables), `guidance` ([guidance] and [[waypoints]]: waypoints,
    acceptance_radius, lookahead, period, crab_gain), `envelope` ([envelope]: on_violation) and
    `outcome` ([outcome]: the bands and the hold time by which RunResult.outcome() judges a run).
    The per-state and per-input arrays (x0, dq_min from [states]; u0, lower, upper, rate_limit,
    u_f, P from [inputs]) and the arrays of tables are its own fields. The deprecated flat names
    (schema.FLAT_ALIASES: horizon_length, waypoints, dq_rel, boundary_layer,
    envelope_on_violation, ...) still read and write the nested fields, with a
    DeprecationWarning.

    For the NPS AUV II the inputs are in the paper's order (eq. 22): delta_r, delta_s,
    delta_b, delta_bs, delta_bp (rad) and n (rpm). The horizon policy is "adaptive" (the
    default: per actuator, from the local linear model, at least horizon.length), "literal"
    (time to the next integrator event), "fixed" (horizon.length) or "at_least" (the larger of
    the two). Angles (phi, theta, psi) and their references may lie outside (-pi, pi]: the run
    normalises them. envelope.on_violation says what a run does when it leaves the plant's
    safe envelope: "warn" (record it in stats["envelope_violations"]), "stop" (raise
    SimulationError there) or "ignore".

    `controller` ([controller] kind and its [controller.<kind>] tables) says who flies it:
    `controller.kind` "odc" (the default), "pid" or "smc" (the C++ baselines, their gains in
    `controller.pid` / `controller.smc` over the vehicle's tuned defaults), "mpc"
    (qsscontrol.control.mpc, its settings in `controller.mpc`) or a kind registered since
    (`_core.controller_kinds()`, its gains in `controller.registered[kind]`);
    `controller.gains` is the chosen kind's.
    """

    plant: PlantSpec = field(default_factory=PlantSpec)
    x0: NDArray[np.float64] = field(default_factory=_empty)
    u0: NDArray[np.float64] = field(default_factory=_empty)
    objectives: list[Objective] = field(default_factory=list)
    rate_limit: NDArray[np.float64] = field(default_factory=_empty)
    lower: NDArray[np.float64] = field(default_factory=_empty)
    upper: NDArray[np.float64] = field(default_factory=_empty)
    u_f: NDArray[np.float64] = field(default_factory=_empty)
    P: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 0)))
    quantum: QuantumSpec = field(default_factory=QuantumSpec)
    dq_min: NDArray[np.float64] = field(default_factory=_empty)
    horizon: HorizonSpec = field(default_factory=HorizonSpec)
    t_end: float = 300.0
    sample_period: float = 0.1
    reference_changes: list[ReferenceChange] = field(default_factory=list)
    faults: list[InputFault] = field(default_factory=list)
    reallocations: list[Reallocation] = field(default_factory=list)
    guidance: GuidanceSpec = field(default_factory=GuidanceSpec)
    envelope: EnvelopeSpec = field(default_factory=EnvelopeSpec)
    outcome: OutcomeSpec = field(default_factory=OutcomeSpec)
    profile: bool = True
    # [controller]: kind, the ODC settings and the [controller.pid], [controller.smc],
    # [controller.mpc] tables.
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    # [truth], [current], [sensors.<name>], [estimator] (estimation.py); absent: the paper's loop.
    estimation: EstimationSpec = field(default_factory=EstimationSpec)

    # Deprecated flat names (schema.FLAT_ALIASES); not fields.
    plant_variant = Alias(FLAT_ALIASES["plant_variant"])
    horizon_policy = Alias(FLAT_ALIASES["horizon_policy"])
    horizon_length = Alias(FLAT_ALIASES["horizon_length"])
    horizon_max_length = Alias(FLAT_ALIASES["horizon_max_length"])
    waypoints = Alias(FLAT_ALIASES["waypoints"])
    acceptance_radius = Alias(FLAT_ALIASES["acceptance_radius"])
    lookahead = Alias(FLAT_ALIASES["lookahead"])
    guidance_period = Alias(FLAT_ALIASES["guidance_period"])
    crab_gain = Alias(FLAT_ALIASES["crab_gain"])
    dq_rel = Alias(FLAT_ALIASES["dq_rel"])
    series_terms = Alias(FLAT_ALIASES["series_terms"])
    boundary_layer = Alias(FLAT_ALIASES["boundary_layer"])
    gradient = Alias(FLAT_ALIASES["gradient"])
    envelope_guard = Alias(FLAT_ALIASES["envelope_guard"])
    envelope_on_violation = Alias(FLAT_ALIASES["envelope_on_violation"])

    def objective(self, name: str) -> Objective:
        """The objective called `name` (KeyError listing the names if there is none)."""
        for objective in self.objectives:
            if objective.name == name:
                return objective
        raise KeyError(f"no objective named {name!r}; have {[o.name for o in self.objectives]}")

    def copy(self) -> Scenario:
        """A deep copy: changing it leaves this scenario as it is."""
        return _deep_copy(self)

    def __deepcopy__(self, memo: dict[int, Any]) -> Scenario:
        return _deep_copy(self)

    def __eq__(self, other: object) -> bool:
        # Field by field, arrays exactly: the dataclass default would ask numpy for one bool.
        if not isinstance(other, Scenario):
            return NotImplemented
        return _same(dataclasses.asdict(self), dataclasses.asdict(other))

    def validate(self, source: str = "scenario", memory_budget: int | None = None) -> None:
        """Raises ScenarioError naming `source` and the TOML key of the first problem."""
        validate(self, source, memory_budget)

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Reads a scenario file: what it leaves out is the paper preset's (see scenarios/paper.toml)."""
        return load_scenario(path)

    @classmethod
    def from_toml_string(cls, text: str, source: str = "<string>") -> Scenario:
        """Reads scenario TOML text; `source` names it in error messages."""
        return loads_scenario(text, source)

    def to_toml_string(self) -> str:
        """Every field, commented; reading it back gives an equal scenario."""
        return dumps_scenario(self)

    def to_toml(self, path: str | Path) -> Path:
        """Writes `to_toml_string()` to `path`; returns the path."""
        path = Path(path)
        path.write_text(self.to_toml_string(), encoding="utf-8")
        return path

    def plant_config(self) -> Any:
        """The [plant] table as the core's `_core.PlantConfig`."""
        config = _core.PlantConfig()
        config.model = self.plant.model
        config.variant = self.plant.variant
        config.parameters = {str(k): float(v) for k, v in self.plant.parameters.items()}
        return config

    def to_core(self) -> Any:
        """The scenario as the C++ core's `_core.Scenario` (cpp/scenario.hpp), by the table in schema.py.

        A name the core does not know (an unknown horizon policy) raises ScenarioError with its key.
        """
        core = _core.Scenario()
        core.plant = self.plant_config()
        for name in _VECTORS:
            setattr(core, name, np.asarray(getattr(self, name), dtype=float))
        core.P = np.asarray(self.P, dtype=float)
        # Each nested table of the core (core.horizon, ...) fetched once: pybind11 makes a new
        # wrapper, with a keep-alive, at every attribute read.
        tables: dict[str, Any] = {"": core}
        for scalar in SCALARS:
            if scalar.attr.startswith("plant.") or not scalar.in_core:
                continue  # plant_config() above; the Python layer's own settings
            table_path, _, name = scalar.core_path.rpartition(".")
            table = tables.get(table_path)
            if table is None:
                table = tables[table_path] = get_path(core, table_path)
            try:
                setattr(table, name, _CONVERT[scalar.kind](get_path(self, scalar.attr)))
            except ValueError as error:
                raise ScenarioError("scenario", scalar.path, str(error)) from None
        for name, keys in LISTS.items():
            path, _, core_class = LIST_PATHS[name]
            items = []
            for item in get_path(self, path):
                converted = getattr(_core, core_class)()
                for key, spec in keys.items():
                    value = getattr(item, key)
                    setattr(converted, key, list(value) if spec.kind in ("str_list", "float_list") else value)
                items.append(converted)
            set_path(core, path, items)
        # The core holds the chosen kind's gains only (the MPC's table stays in Python).
        gains = self.controller.table(self.controller.kind) if self.controller.kind in gain_tables() else {}
        core.controller.gains = {str(k): float(v) for k, v in gains.items()}
        # Anything but an empty EstimationSpec goes through to_core's checks (a wrong type named there).
        if not isinstance(self.estimation, EstimationSpec) or self.estimation.enabled():
            _estimation_to_core(self.estimation, core, _core)
        return core

    @classmethod
    def from_core(cls, core: Any) -> Scenario:
        """The inverse of `to_core`; also takes a plain dict with the flat keys ("plant_variant", ...)."""
        if isinstance(core, dict):
            return cls._from_flat_dict(core)
        s = cls()
        variant = core.plant.variant or _default_variant(core.plant.model)
        s.plant = PlantSpec(core.plant.model, variant, dict(core.plant.parameters))
        for name in _VECTORS:
            setattr(s, name, np.array(getattr(core, name), dtype=float))
        s.P = np.array(core.P, dtype=float)
        for scalar in SCALARS:
            if not scalar.attr.startswith("plant.") and scalar.in_core:
                set_path(s, scalar.attr, _CONVERT[scalar.kind](get_path(core, scalar.core_path)))
        for name, keys in LISTS.items():
            path, item_type, _ = LIST_PATHS[name]
            set_path(s, path, [item_type(**{key: getattr(item, key) for key in keys}) for item in get_path(core, path)])
        if core.controller.kind in gain_tables():
            s.controller.set_table(core.controller.kind, dict(core.controller.gains))
        if core.estimation.enabled():
            s.estimation = _estimation_from_core(core.estimation, _core)
        return s


    @classmethod
    def _from_flat_dict(cls, d: dict[str, Any]) -> Scenario:
        """A scenario from the dict `to_core` returned before the core's structure was bound."""
        s = cls()
        items = {name: item_type for name, (_, item_type, _) in LIST_PATHS.items()}
        for key, value in d.items():
            if key in items:
                value = [items[key](**item) for item in value]
            elif isinstance(value, np.ndarray) or key in _VECTORS:
                value = np.array(value, dtype=float)
            # The dict's flat names are the deprecated aliases: straight to the nested field, without
            # the deprecation warning (the caller did not use a flat attribute).
            set_path(s, FLAT_ALIASES.get(key, key), value)  # an unknown key raises AttributeError
        return s


def _default_variant(model: str) -> str:
    for entry in plant_models():
        if entry["name"] == model:
            return str(entry["variants"][0]) if entry["variants"] else ""
    return ""


def paper_scenario() -> Scenario:
    """The paper's section 4 manoeuvre: dive 20 m, turn 0.9 rad, speed up to 1.5 m/s, 300 s."""
    return Scenario.from_core(_core.paper_scenario())


def plant_scenario(plant: PlantSpec) -> Scenario:
    """What a scenario file for `plant` starts from: the paper preset for the NPS AUV II; for
    another model the preset's run settings with the plant's own limits, rates, penalties and
    quanta (0.3 dq_rel times the state scales), the state at rest and no objectives (a file
    must give them) or events."""
    s = paper_scenario()
    if plant.model == s.plant.model:  # the preset's own vehicle: the preset, with this variant
        s.plant = copy.deepcopy(plant)
        return s
    s.plant = PlantSpec(plant.model, plant.variant, dict(plant.parameters))
    described = plant_description(s.plant_config())
    states, inputs = described["states"], described["inputs"]
    s.x0 = np.zeros(len(states))
    # Rounded, so that the file shows 0.003 and not 0.0029999999999999996.
    s.dq_min = np.array([float(f"{0.3 * s.quantum.dq_rel * x['scale']:.12g}") for x in states])
    s.u0 = np.zeros(len(inputs))
    s.u_f = np.zeros(len(inputs))
    s.lower = np.array([u["lower"] for u in inputs], dtype=float)
    s.upper = np.array([u["upper"] for u in inputs], dtype=float)
    s.rate_limit = np.array([u["rate_limit"] for u in inputs], dtype=float)
    s.P = np.diag([u["penalty"] for u in inputs]).astype(float)
    s.objectives, s.reference_changes, s.faults, s.reallocations = [], [], [], []
    s.guidance.waypoints = []
    return s


def loads_scenario(text: str, source: str = "<string>") -> Scenario:
    """Parses and validates TOML text; errors are ScenarioError naming `source` and the key."""
    scenario = read_scenario(text, source, plant_scenario)
    scenario.validate(source)
    return scenario


def load_scenario(path: str | Path) -> Scenario:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        # TOML is UTF-8 by definition; a file in another encoding (or no text at all) is no scenario.
        raise ScenarioError(str(path), None, f"not UTF-8 text ({error.reason} at byte {error.start}); "
                            "a scenario file is TOML, which is UTF-8") from None
    return loads_scenario(text, str(path))


def write_paper_toml(path: str | Path) -> Path:
    """Writes scenarios/paper.toml: the preset with the schema notes on top.

    The file must equal the C++ preset field for field; after a change of the preset,
    regenerate it with `python -c "from qsscontrol.scenario import write_paper_toml;
    write_paper_toml('scenarios/paper.toml')"`.
    """
    path = Path(path)
    path.write_text(dumps_scenario(paper_scenario(), header=PAPER_TOML_HEADER), encoding="utf-8")
    return path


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
    """Name -> what it is (the first sentence of its file's opening comment), for every name `run` takes."""
    files = shipped_scenarios()
    described = {PRESET_NAME: _PRESET_DESCRIPTION}
    for name, entry in files.items():
        if name != PRESET_NAME:
            described[name] = _first_comment(entry)
    return described


def _first_comment(entry: Traversable) -> str:
    """The comment before the first key, as a title: its first line when that line stands alone
    (the next one begins a sentence of its own, or is an empty comment), else its first sentence
    over as many lines as it runs."""
    try:
        text = entry.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        return f"(unreadable: {error})"
    words: list[str] = []
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped.startswith("#"):
            if stripped or words:
                break  # the comment must come before the first key; a blank line ends it
            continue
        comment = stripped.lstrip("#").strip()
        if not comment:
            if words:
                break
            continue
        if words and comment[0].isupper() and not words[-1].endswith((",", ";", ":")):
            break  # a title line, the text below it begins anew
        words.append(comment)
    paragraph = " ".join(words)
    end = paragraph.find(". ")
    return paragraph[: end + 1] if end >= 0 else paragraph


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
        close = difflib.get_close_matches(spec, names, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(f"unknown scenario {spec!r}{hint}: give a name ({listed}) or a scenario .toml file")
    problem = "no such file" if not path.exists() else "not a file"
    raise ValueError(f"unknown scenario {str(spec)!r}: {problem} (give a name: {listed}; or a scenario .toml file)")
