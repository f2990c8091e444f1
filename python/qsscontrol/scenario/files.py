"""Scenario files in TOML: read with the standard library, written by a small writer of our own.

A file states only what differs from the preset of its plant (`paper_scenario()` for the
default NPS AUV II, `plant_scenario()` for another `[plant] model`): scalars and the per-state /
per-input entries override one by one, an array of tables ([[objectives]], [[waypoints]], ...)
replaces the preset's list. The layout is in `schema.py`; the writer puts every field out (of
the [controller.<kind>] tables the keys the scenario sets), so reading its output gives back an
equal scenario. The state and input names are the plant's
(its descriptor in the core). This module works on any Scenario it is given and imports no
module above it (scenario.py imports this one): it takes a ScenarioFields, which the Scenario class is.
"""

from __future__ import annotations

import datetime
import json
import math
import tomllib
import warnings
from collections.abc import Callable, Iterable
from typing import Any, TypeVar

import numpy as np

from .. import _core
from .._core import __version__
from ..plant_models import INPUT_MEANINGS, STATE_MEANINGS
from .estimation import dumps_estimation, read_estimation
from .schema import (
    FULL_P_PATH,
    INPUT_KEYS,
    LIST_PATHS,
    LISTS,
    MPC_KEYS,
    ODC_ONLY_PATHS,
    SCALAR_BY_PATH,
    SCALAR_TABLES,
    SCALARS,
    SECTIONS,
    STATE_KEYS,
    TOP_LEVEL_KEYS,
    controller_tables as controller_table_kinds,
    gain_tables,
    Field,
    Objective,
    PlantSpec,
    ScenarioError,
    ScenarioFields,
    get_path,
    set_path,
    unknown,
)
from .validation import plant_description, plant_models, core_errors

S = TypeVar("S", bound=ScenarioFields)

# ---------------------------------------------------------------------------------- reading


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"the number {value}"
    if isinstance(value, str):
        return f"the string {json.dumps(value)}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, (datetime.date, datetime.time)):
        return f"the date/time {value}"
    return type(value).__name__


def _short(value: int) -> str:
    """A huge integer by its size: str() of one beyond 4300 digits even raises ValueError."""
    return f"{'-' if value < 0 else ''}~1e{int(abs(value).bit_length() * math.log10(2))}"


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source
        self.state_names: list[str] = []  # the plant's, once [plant] is read
        self.input_names: list[str] = []
        self.given: dict[str, set[str]] = {}  # per input: the keys the file gives in [inputs]
        self.data: dict[str, Any] = {}  # the parsed file
        self.preset: dict[str, Any] = {}  # the scalars before the file's values

    def fail(self, key: str | None, problem: str) -> None:
        raise ScenarioError(self.source, key, problem)

    # -- typed values --

    def number(self, value: Any, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"expected a number, got {_describe(value)}")
        try:
            return float(value)
        except OverflowError:  # TOML integers are unbounded; a double ends near 1.8e308
            self.fail(key, f"the integer {_short(value)} is too large for a floating-point number (at most 1.8e308)")
        raise AssertionError("unreachable")

    def integer(self, value: Any, key: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key, f"expected an integer, got {_describe(value)}")
        return int(value)

    def string(self, value: Any, key: str) -> str:
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {_describe(value)}")
        return value

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            self.fail(key, f"expected true or false, got {_describe(value)}")
        return value

    def strings(self, value: Any, key: str) -> list[str]:
        if not isinstance(value, list):
            self.fail(key, f'expected an array of strings like ["a", "b"], got {_describe(value)}')
        return [self.string(v, f"{key}[{i}]") for i, v in enumerate(value)]

    def numbers(self, value: Any, key: str) -> list[float]:
        if not isinstance(value, list):
            self.fail(key, f"expected an array of numbers like [1.0, 2.0], got {_describe(value)}")
        return [self.number(v, f"{key}[{i}]") for i, v in enumerate(value)]

    def typed(self, value: Any, kind: type | str, key: str) -> Any:
        readers = {float: self.number, int: self.integer, str: self.string, bool: self.boolean,
                   "float": self.number, "int": self.integer, "str": self.string, "str_list": self.strings, "float_list": self.numbers}
        return readers[kind](value, key)

    def table(self, value: Any, key: str, example: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            self.fail(key, f"expected a table ({example}), got {_describe(value)}")
        return value

    def known_keys(self, table: dict[str, Any], known: Iterable[str], prefix: str, what: str = "key") -> None:
        known = list(known)
        for name in table:
            if name not in known:
                self.fail(f"{prefix}{name}", unknown(what, name, known))

    # -- the file --

    def plant(self, data: dict[str, Any]) -> PlantSpec:
        """The [plant] table: its model first, since the model says which parameters it has."""
        value = data.get("plant", {})
        table = self.table(value, "plant", "[plant] with keys model, variant and the model's parameters")
        model = self.string(table.get("model", "npsauv"), "plant.model")
        models = {m["name"]: m for m in plant_models()}
        if model not in models:
            self.fail("plant.model", unknown("plant model", model, list(models)))
        entry = models[model]
        parameters = [p["name"] for p in entry["parameters"]]
        self.known_keys(table, ["model", "variant", *parameters], "plant.")
        variant = self.string(table.get("variant", entry["variants"][0] if entry["variants"] else ""), "plant.variant")
        values = {name: self.number(table[name], f"plant.{name}") for name in parameters if name in table}
        return PlantSpec(model, variant, values)

    def scenario(self, data: dict[str, Any], base_for: Callable[[PlantSpec], S]) -> S:
        self.data = data
        self.known_keys(data, TOP_LEVEL_KEYS, "")
        plant = self.plant(data)
        config = _core.PlantConfig()
        config.model, config.variant, config.parameters = plant.model, plant.variant, plant.parameters
        with core_errors(self.source):
            _core.validate_plant_config(config)  # plant.variant and the parameters' values
            s = base_for(plant)
            described = plant_description(s.plant_config())
        self.state_names = [x["name"] for x in described["states"]]
        self.input_names = [u["name"] for u in described["inputs"]]
        section_keys = {name: [x.key for x in SCALARS if x.section == name] for name in SECTIONS}
        section_keys["controller"] += ["P", *controller_table_kinds()]
        for name in SCALAR_TABLES[1:]:  # [plant] is read above
            if name in data:
                table = self.table(data[name], name, f"[{name}] with keys {', '.join(section_keys[name])}")
                self.known_keys(table, section_keys[name], f"{name}.")
        self.preset = {scalar.path: get_path(s, scalar.attr) for scalar in SCALARS}
        for scalar in SCALARS:
            if scalar.section == "plant":
                continue  # read above
            table = data if scalar.section is None else data.get(scalar.section, {})
            if scalar.key in table:
                set_path(s, scalar.attr, self.typed(table[scalar.key], scalar.kind, scalar.path))
        self.states(data.get("states"), s)
        self.inputs(data.get("inputs"), data.get("controller", {}).get("P"), s)
        self.lists(data, s)
        self.trim_inputs(s)
        self.controller_tables(data.get("controller", {}), s)
        s.estimation = read_estimation(data, self.fail)
        return s

    def controller_tables(self, table: dict[str, Any], s: ScenarioFields) -> None:
        """[controller.<kind>] of every kind with a gain table (pid, smc, any registered since;
        gains, flattened: a [controller.pid.speed] sub-table or a quoted "speed.kp" are the gain
        speed.kp) and [controller.mpc]."""
        for kind in gain_tables():
            if kind not in table:
                continue
            value = self.table(table[kind], f"controller.{kind}", f"[controller.{kind}] with gains such as "
                               f"{_core.controller_gain_names(kind)[0]} = ...")
            flat: dict[str, float] = {}
            self.flatten(value, f"controller.{kind}.", "", flat)
            names = list(_core.controller_gain_names(kind))
            for name in flat:
                if name not in names:
                    self.fail(f"controller.{kind}.{name}", unknown(f"{kind} gain", name, names))
            s.controller.set_table(kind, flat)
        if "mpc" in table:
            value = self.table(table["mpc"], "controller.mpc",
                               "[controller.mpc] with " + ", ".join(MPC_KEYS))
            self.known_keys(value, MPC_KEYS, "controller.mpc.")
            for key, info in MPC_KEYS.items():
                if info.required and key not in value:
                    self.fail("controller.mpc", f"missing key {key!r} ({info.help})")
            s.controller.mpc = {key: self.typed(v, MPC_KEYS[key].kind, f"controller.mpc.{key}") for key, v in value.items()}
        if s.controller.kind != "odc":
            # Kept (compare flies ODC with them), but a run of this kind does not use them.
            # Only values that differ from the preset: the writer puts every key out.
            given = [path for path in ODC_ONLY_PATHS
                     if path.split(".")[1] in _data_table(self.data, path.split(".")[0])
                     and get_path(s, SCALAR_BY_PATH[path].attr) != self.preset[path]]
            if given:
                warnings.warn(f"{self.source}: {', '.join(given)}: settings of objective directed control, "
                              f"without effect when controller.kind = {s.controller.kind!r} (kept for compare's "
                              "odc run)", UserWarning, stacklevel=4)

    def flatten(self, table: dict[str, Any], prefix: str, name: str, out: dict[str, float]) -> None:
        for key, value in table.items():
            full = f"{name}.{key}" if name else key
            if isinstance(value, dict):
                self.flatten(value, prefix, full, out)
                continue
            if full in out:
                self.fail(f"{prefix}{full}", "given twice (as a quoted name and in a sub-table)")
            out[full] = self.number(value, f"{prefix}{full}")

    def trim_inputs(self, s: ScenarioFields) -> None:
        """An input whose `initial` (or `u_f`) the file leaves out starts at the plant's trim for
        the initial state (its preset: the trim at the references), for any plant: the core's
        complete_scenario fills them. A file the core cannot complete yet (a wrong shape, an
        unknown state) is left as it is, for validation to report with its key."""
        missing_initial = [i for i, name in enumerate(self.input_names) if "initial" not in self.given.get(name, ())]
        missing_preset = [i for i, name in enumerate(self.input_names) if "u_f" not in self.given.get(name, ())]
        if not missing_initial and not missing_preset:
            return
        try:
            core = s.to_core()
            core.u0, core.u_f = np.zeros(0), np.zeros(0)
            completed = _core.complete_scenario(core)
        except (ValueError, TypeError, AttributeError):
            return
        u0, u_f = np.array(s.u0, dtype=float), np.array(s.u_f, dtype=float)
        trim_u0, trim_u_f = np.asarray(completed.u0, dtype=float), np.asarray(completed.u_f, dtype=float)
        if trim_u0.shape != u0.shape or trim_u_f.shape != u_f.shape:
            return
        u0[missing_initial], u_f[missing_preset] = trim_u0[missing_initial], trim_u_f[missing_preset]
        s.u0, s.u_f = u0, u_f

    def per_name(
        self, value: Any, section: str, names: list[str], keys: dict[str, Field], what: str
    ) -> dict[str, dict[str, float]]:
        """[states] / [inputs]: name = { key = number, ... } for known names and keys only."""
        if value is None:
            return {}
        example = "name = { " + ", ".join(f"{k} = ..." for k in keys) + " }"
        table = self.table(value, section, example)
        self.known_keys(table, names, f"{section}.", what)
        out: dict[str, dict[str, float]] = {}
        for name, entry in table.items():
            entry = self.table(entry, f"{section}.{name}", "{ " + ", ".join(f"{k} = ..." for k in keys) + " }")
            self.known_keys(entry, keys, f"{section}.{name}.")
            out[name] = {k: self.number(v, f"{section}.{name}.{k}") for k, v in entry.items()}
        return out

    def states(self, value: Any, s: ScenarioFields) -> None:
        x0, dq_min = np.array(s.x0, dtype=float), np.array(s.dq_min, dtype=float)
        for name, entry in self.per_name(value, "states", self.state_names, STATE_KEYS, "state").items():
            i = self.state_names.index(name)
            x0[i] = entry.get("initial", x0[i])
            dq_min[i] = entry.get("dq_min", dq_min[i])
        s.x0, s.dq_min = x0, dq_min

    def inputs(self, value: Any, full_P: Any, s: ScenarioFields) -> None:
        vectors = {attr: np.array(getattr(s, attr), dtype=float) for attr in ("u0", "lower", "upper", "rate_limit", "u_f")}
        P = np.array(s.P, dtype=float)
        entries = self.per_name(value, "inputs", self.input_names, INPUT_KEYS, "input")
        self.given = {name: set(entry) for name, entry in entries.items()}
        if full_P is not None:
            m = len(self.input_names)
            if not isinstance(full_P, list) or len(full_P) != m:
                self.fail(FULL_P_PATH, f"expected {m} rows of {m} numbers, got {_describe(full_P)}")
            rows = [self.numbers(row, f"{FULL_P_PATH}[{i}]") for i, row in enumerate(full_P)]
            if any(len(row) != m for row in rows):
                self.fail(FULL_P_PATH, f"expected {m} rows of {m} numbers")
            P = np.array(rows, dtype=float)
            for name, entry in entries.items():
                if "P" in entry:
                    self.fail(f"inputs.{name}.P", f"give P either per input or as the full matrix {FULL_P_PATH}, not both")
        for name, entry in entries.items():
            i = self.input_names.index(name)
            for key, value_ in entry.items():
                attr = INPUT_KEYS[key].attr
                if attr == "P":
                    P[i, i] = value_
                else:
                    vectors[attr][i] = value_
        for attr, vector in vectors.items():
            setattr(s, attr, vector)
        s.P = P

    def items(self, data: dict[str, Any], name: str) -> list[dict[str, Any]]:
        """An array of tables, each with known keys of the right type and its required ones."""
        value = data[name]
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            self.fail(name, f"expected an array of tables ([[{name}]] sections), got {_describe(value)}")
        spec: dict[str, Field] = LISTS[name]
        out = []
        for k, item in enumerate(value):
            prefix = f"{name}[{k}]"
            self.known_keys(item, spec, f"{prefix}.")
            for key, info in spec.items():
                if info.required and key not in item:
                    self.fail(prefix, f"missing key {key!r} ({info.help})")
            out.append({key: self.typed(v, spec[key].kind, f"{prefix}.{key}") for key, v in item.items()})
        return out

    def lists(self, data: dict[str, Any], s: ScenarioFields) -> None:
        if "objectives" in data:
            s.objectives = []
            for item in self.items(data, "objectives"):
                states = item["states"]
                # Unknown states get a placeholder; the validator names them.
                initial = [float(s.x0[self.state_names.index(x)]) if x in self.state_names else 0.0 for x in states]
                s.objectives.append(Objective(
                    name=item["name"], states=states,
                    weights=item.get("weights", [1.0] * len(states)),
                    references=item.get("references", initial),
                    actuators=item["actuators"],
                ))
        for name in ("reference_changes", "faults", "reallocations"):
            if name in data:
                path, item_type, _ = LIST_PATHS[name]
                set_path(s, path, [item_type(**item) for item in self.items(data, name)])
        if "waypoints" in data:
            speed = _speed_reference(s, self.state_names)
            path, item_type, _ = LIST_PATHS["waypoints"]
            set_path(s, path, [item_type(**{"speed": speed, **item}) for item in self.items(data, "waypoints")])


def _data_table(data: dict[str, Any], section: str) -> dict[str, Any]:
    value = data.get(section, {})
    return value if isinstance(value, dict) else {}


def _speed_reference(s: ScenarioFields, state_names: list[str]) -> float:
    """The default speed of a waypoint: the u reference of the objectives, else u's initial value.

    An objective whose references are fewer than its states has no u reference to give; the
    validator then names that objective's references, so the initial value stands in here.
    """
    for o in s.objectives:
        if "u" in o.states:
            k = o.states.index("u")
            if k < len(o.references):
                return float(o.references[k])
    return float(s.x0[state_names.index("u")]) if "u" in state_names else 0.0


def read_scenario(text: str, source: str, base_for: Callable[[PlantSpec], S]) -> S:
    """Parses TOML text into the scenario `base_for(plant)` with the file's keys put in.

    Types, shapes and names of keys are checked here (ScenarioError naming `source` and the
    key); the values are the core's to check (Scenario.validate).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(source, None, f"not valid TOML: {error}") from None
    except RecursionError:  # tomllib recurses into nested arrays and inline tables
        raise ScenarioError(source, None, "not a scenario: arrays or tables nested too deeply to read") from None
    return _Reader(source).scenario(data, base_for)


# ---------------------------------------------------------------------------------- writing


def _toml(value: Any) -> str:
    """One TOML value: floats exactly (shortest repr), strings JSON-escaped (valid TOML)."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as TOML")


def _aligned(rows: list[tuple[str, str, str]]) -> list[str]:
    """key = value  # comment, with the '=' and the '#' in columns."""
    width = max(len(k) for k, _, _ in rows)
    lines = [f"{k.ljust(width)} = {v}" for k, v, _ in rows]
    comment_at = max(len(line) for line in lines) + 2
    return [f"{line.ljust(comment_at)}# {c}" if c else line for line, (_, _, c) in zip(lines, rows)]


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit and unit != "-" else ""


def dumps_scenario(s: ScenarioFields, header: str | None = None) -> str:
    out: list[str] = []
    if header is None:
        header = (f"qsscontrol {__version__} scenario. Units: m, s, rad, rpm. Every field is written;\n"
                  "a file needs only what differs from the paper preset (see scenarios/paper.toml).")
    out += [f"# {line}".rstrip() for line in header.splitlines()]

    models = {m["name"]: m for m in plant_models()}
    parameters = models[s.plant.model]["parameters"] if s.plant.model in models else []

    def scalars(section: str | None) -> None:
        rows = [(x.key, _toml(get_path(s, x.attr)), f"{x.help}{_unit(x.unit)}") for x in SCALARS if x.section == section]
        if section == "plant":  # the model's parameters the scenario gives
            rows += [(p["name"], _toml(float(s.plant.parameters[p["name"]])), f"{p['help']}{_unit(p['unit'])}")
                     for p in parameters if p["name"] in s.plant.parameters]
        out.extend(_aligned(rows))
        if section == "plant":  # the others as comments with their defaults (written, they would be given)
            out.extend(f"# {p['name']} = {_toml(float(p['default']))}  # {p['help']}{_unit(p['unit'])} (default)"
                       for p in parameters if p["name"] not in s.plant.parameters)

    out.append("")
    scalars(None)
    for section in SCALAR_TABLES:
        out += ["", f"[{section}]"]
        scalars(section)
        if section == "controller":
            P = np.asarray(s.P, dtype=float)
            if np.count_nonzero(P - np.diag(np.diag(P))):
                out.append("# P is not diagonal, so it is given in full (rows and columns in [inputs] order)")
                out.append("P = [")
                out += [f"  {_toml(row)}," for row in P]
                out.append("]")
            else:
                out.append("# P is diagonal: its entries are the P of each input in [inputs]")
            controller_tables(s, out)

    out += ["", "[states]  # name = { initial = x0, dq_min = minimum quantum (> 0) }, in the state's unit"]
    rows = []
    with core_errors("scenario"):
        described = plant_description(s.plant_config())
    state_names = [x["name"] for x in described["states"]]
    state_units = [x["unit"] for x in described["states"]]
    input_names = [u["name"] for u in described["inputs"]]
    input_units = [u["unit"] for u in described["inputs"]]
    for i, name in enumerate(state_names):
        entry = {"initial": s.x0[i], "dq_min": s.dq_min[i]}
        rows.append((name, "{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in entry.items()) + " }",
                     f"{STATE_MEANINGS.get(name, name)}{_unit(state_units[i])}"))
    out += _aligned(rows)

    diagonal_P = not np.count_nonzero(np.asarray(s.P) - np.diag(np.diag(s.P)))
    out += ["", "[inputs]  # name = { initial = u0, lower, upper limits, rate_limit (per s), u_f preset level, P penalty }"]
    rows = []
    for i, name in enumerate(input_names):
        fields: dict[str, Any] = {"initial": s.u0[i], "lower": s.lower[i], "upper": s.upper[i],
                                  "rate_limit": s.rate_limit[i], "u_f": s.u_f[i]}
        if diagonal_P:
            fields["P"] = s.P[i][i]
        rows.append((name, "{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in fields.items()) + " }",
                     f"{INPUT_MEANINGS.get(name, name)}{_unit(input_units[i])}"))
    out += _aligned(rows)

    def tables(name: str, items: list[Any], note: str) -> None:
        out.append("")
        if not items:
            out.append(f"# no {name.replace('_', ' ')}: {note}")
            return
        for item in items:
            out.append(f"[[{name}]]")
            out.extend(_aligned([(key, _toml(getattr(item, key)), "") for key in LISTS[name]]))
            out.append("")
        out.pop()

    out += ["", "# Objectives v = sum_i w_i (x_i - r_i)^2, each served by a disjoint set of actuators."]
    tables("objectives", s.objectives, "at least one is needed")
    tables("reference_changes", s.reference_changes, "add [[reference_changes]] with time, objective, state, value")
    tables("faults", s.faults, "add [[faults]] with time, input, value (the input sticks and leaves every set)")
    tables("reallocations", s.reallocations, "add [[reallocations]] with time, objective, actuators")
    tables("waypoints", s.guidance.waypoints, "add [[waypoints]] with x, y, z, speed to follow them")
    out += dumps_estimation(s.estimation)
    return "\n".join(out).rstrip() + "\n"


def _key(name: str) -> str:
    """A bare TOML key, or a quoted one for a dotted gain name ("speed.kp")."""
    return name if name.replace("_", "").isalnum() else json.dumps(name)


def controller_tables(s: ScenarioFields, out: list[str]) -> None:
    """[controller.<kind>] (pid, smc, mpc, registered kinds): only the keys the scenario sets."""
    for kind in controller_table_kinds():
        table = s.controller.table(kind)
        if not table:
            continue
        out += ["", f"[controller.{kind}]"]
        if kind == "mpc":
            rows = [(_key(k), _toml(table[k]), MPC_KEYS[k].help) for k in MPC_KEYS if k in table]
            rows += [(_key(k), _toml(v), "") for k, v in table.items() if k not in MPC_KEYS]
        else:
            docs = gain_rows(kind)
            rows = [(_key(k), _toml(float(v)), gain_help(docs[k]) if k in docs else "") for k, v in table.items()]
        out.extend(_aligned(rows))
    if not s.controller.tables():
        # The same text whatever is registered, so that a file written reads the same later.
        out.append("# [controller.<kind>]: the gains of a kind (pid, smc, ...) over the vehicle's tuned defaults "
                   "(qsscontrol.scenario.files.gain_key_reference(kind) lists them); [controller.mpc]: "
                   "qsscontrol.mpc settings")


def gain_rows(kind: str) -> dict[str, dict[str, Any]]:
    """The rows of a kind's gain table (the core's registry) by gain name, in the table's order."""
    return {str(row["name"]): dict(row) for row in _core.controller_gain_table(kind)}


def gain_help(row: dict[str, Any]) -> str:
    """A gain's comment: what it is, its rule and its default (the vehicle's when the table has none)."""
    default = "the vehicle's" if row["default"] is None else f"{float(row['default']):g}"
    return f"{row['doc']}; {row['rule_text']}; default {default}"


def gain_key_reference(kind: str) -> str:
    """The keys of [controller.<kind>] as TOML comments, one a line, from the core's gain table of
    the kind (any registered kind; ValueError for an unknown one)."""
    rows = gain_rows(kind)
    width = max((len(_key(name)) for name in rows), default=0)
    lines = [f"#   {_key(name).ljust(width)}  {gain_help(row)}" for name, row in rows.items()]
    return "\n".join([f"# [controller.{kind}]: {_core.controller_kind_info(kind)['description']}", *lines])


PAPER_TOML_HEADER = """\
The paper's manoeuvre (section 4): from 1.1 m/s straight and level at 10 m depth, dive
20 m, turn to 0.9 rad and speed up to 1.5 m/s, over 300 s. This file is the built-in preset
`qsscontrol.paper_scenario()`, field for field (a test keeps the two equal), so it also
documents every key a scenario file may have and its default.

How a file is read (Scenario.from_toml, `qsscontrol show FILE` prints the outcome):
- Anything a file leaves out takes the value below. A file can be as short as `t_end = 600.0`.
- Scalars and the entries of [states] and [inputs] override one by one: under [inputs],
  `n = { rate_limit = 2.0 }` changes only the propeller's rate limit.
- An array of tables ([[objectives]], [[reference_changes]], [[faults]], [[reallocations]],
  [[waypoints]]) replaces the list below as a whole. In [[objectives]], weights default
  to 1 and references to the states' initial values.
- Units: m, s, rad (not degrees), rpm; z is depth, positive down.
- n's u_f is the trim rpm of the speed reference, 2500 u_r / pi: change the two together
  (with waypoints the guidance sets it for each leg).
- Errors name the file and the key: unknown keys (with a did-you-mean), wrong types, unknown
  state or input names, overlapping actuator sets, quanta <= 0, limits beyond the model's
  clip, references outside the model's range (z < 0, |theta| >= pi/2, u not in (0, 1.885] m/s:
  1500 rpm sustains 1.885 m/s), inputs or presets outside their limits, events outside the run.
Keys of the tables that start empty:
  [[reference_changes]] time [s], objective, state, value: a new reference for one term
  [[faults]]            time [s], input, value (default 0): the input sticks there and
                        leaves every actuator set
  [[reallocations]]     time [s], objective, actuators: a new actuator set
  [[waypoints]]         x, y, z [m], speed [m/s] (default: the u reference): guidance sets
                        the u, psi and z references leg by leg (see scenarios/box.toml)
"""
