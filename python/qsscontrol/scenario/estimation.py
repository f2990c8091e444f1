"""The estimation tables of a scenario file: [truth], [current], [sensors.<name>], [estimator].

They say how the truth differs from the controller's model, the ocean current the truth moves
in, the sensors that sample it and what corrects the controller's model (docs/estimation.md).
A scenario without any of them runs the paper's loop unchanged. This module reads and writes
the tables (types and shapes, naming the key: one set of rules for a file's tables and for a
spec built or changed in Python, check_estimation), fills the core's `Scenario.estimation`
(to_core) and reads it back (from_core); every
value rule is the core's (cpp/estimation/estimated_loop.cpp, validate_estimation), whose errors
name the key too.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .schema import (CHANNEL_KEYS, CURRENT_KEYS, ESTIMATION_TABLES, ESTIMATOR_KEYS, SENSOR_KEYS, TRUTH_KEYS, Field,
                     OnlyFields, ScenarioError, unknown)

# The tables' keys are declared with every other key of the file, in schema.py (one Field each:
# key, type and shape, help); this module holds their checks and their conversion to the core.
TABLES = tuple(ESTIMATION_TABLES)


@dataclass
class EstimationSpec(OnlyFields):
    """The estimation tables as read (None / empty: the table is absent)."""

    truth: dict[str, Any] | None = None
    current: dict[str, Any] | None = None
    sensors: dict[str, dict[str, Any]] = field(default_factory=dict)
    estimator: dict[str, Any] | None = None

    def enabled(self) -> bool:
        return any(t is not None for t in (self.truth, self.current, self.estimator)) or bool(self.sensors)


Fail = Callable[[str, str], None]

# The largest seed the core holds (std::uint64_t).
_MOST_SEED = 2**64 - 1


def _is_number(v: Any) -> bool:
    # numpy's numbers too (a Scenario built in Python may hold them); a bool is no number here.
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _is_sequence(v: Any) -> bool:
    # A list from TOML; a tuple or a 1-d array from Python. Not a string (a sequence of letters).
    return isinstance(v, (list, tuple)) or (isinstance(v, np.ndarray) and v.ndim == 1)


def _value(kind: str, value: Any, key: str, fail: Fail) -> Any:
    """One value of the tables, checked and in the form to_core sets: the one set of type and
    shape rules, for a file's tables and for tables built or changed in Python alike."""

    def number(v: Any, k: str) -> float:
        if not _is_number(v):
            fail(k, f"expected a number, got {v!r}")
        return float(v)

    if kind == "float":
        return number(value, key)
    if kind == "seed":
        if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)) \
                or not 0 <= int(value) <= _MOST_SEED:
            fail(key, f"expected a non-negative integer below 2**64, got {value!r}")
        return int(value)
    if kind == "str":
        if not isinstance(value, str):
            fail(key, f"expected a string, got {value!r}")
        return value
    if kind == "strs":
        if not _is_sequence(value) or not all(isinstance(v, str) for v in value):
            fail(key, f"expected a list of names, got {value!r}")
        return [str(v) for v in value]
    if kind == "floats":
        if _is_sequence(value):
            return [number(v, f"{key}[{i}]") for i, v in enumerate(value)]
        return [number(value, key)]
    if kind == "xyz":
        if not _is_sequence(value) or len(value) != 3:
            fail(key, f"expected 3 numbers [x, y, z], got {value!r}")
        return [number(v, f"{key}[{i}]") for i, v in enumerate(value)]
    if kind == "pairs":
        if not _is_sequence(value):
            fail(key, f"expected [[begin, end], ...], got {value!r}")
        pairs = []
        for i, pair in enumerate(value):
            if not _is_sequence(pair) or len(pair) != 2:
                fail(f"{key}[{i}]", f"expected [begin, end], got {pair!r}")
            pairs.append((number(pair[0], f"{key}[{i}]"), number(pair[1], f"{key}[{i}]")))
        return pairs
    if kind == "bias":
        if not isinstance(value, dict):
            fail(key, f"expected a table {{ input = value }}, got {value!r}")
        for name in value:
            if not isinstance(name, str):
                fail(key, f"expected input names as keys, got {name!r}")
        return {name: number(v, f"{key}.{name}") for name, v in value.items()}
    if kind == "channel":
        if isinstance(value, dict):
            for name in value:
                if name not in CHANNEL_KEYS:
                    fail(f"{key}.{name}", unknown("key", str(name), list(CHANNEL_KEYS)))
            return {name: number(v, f"{key}.{name}") for name, v in value.items()}
        return {"initial": number(value, key), "mean": number(value, key)}
    raise AssertionError(kind)


def _table(data: Any, keys: dict[str, Field], prefix: str, fail: Fail) -> dict[str, Any]:
    if not isinstance(data, dict):
        fail(prefix, f"expected a table with keys {', '.join(keys)}, got {data!r}")
    out = {}
    for name, value in data.items():
        if name not in keys:
            fail(f"{prefix}.{name}", unknown("key", str(name), list(keys)))
        out[name] = _value(str(keys[name].kind), value, f"{prefix}.{name}", fail)
    return out


def read_estimation(data: dict[str, Any], fail: Fail) -> EstimationSpec:
    """The four tables of a parsed TOML file; `fail(key, problem)` raises."""
    spec = EstimationSpec()
    if "truth" in data:
        spec.truth = _table(data["truth"], TRUTH_KEYS, "truth", fail)
    if "current" in data:
        spec.current = _table(data["current"], CURRENT_KEYS, "current", fail)
    if "estimator" in data:
        spec.estimator = _table(data["estimator"], ESTIMATOR_KEYS, "estimator", fail)
    if "sensors" in data:
        sensors = data["sensors"]
        if not isinstance(sensors, dict):
            fail("sensors", f"expected [sensors.<name>] tables (a dict of tables by name), got {sensors!r}")
        for name in sensors:
            if not isinstance(name, str):
                fail("sensors", f"expected sensor names as keys, got {name!r}")
        spec.sensors = {name: _table(table, SENSOR_KEYS, f"sensors.{name}", fail) for name, table in sensors.items()}
    return spec


def check_estimation(spec: Any, fail: Fail) -> EstimationSpec:
    """A Scenario's `estimation` (built or changed in Python, or read from a file) checked by the
    file reader's rules above, naming the key; returns it in the reader's form (a number for a
    channel as { initial, mean }, lists for one-or-per-state values)."""
    if not isinstance(spec, EstimationSpec):
        fail("estimation", f"expected a qsscontrol EstimationSpec (the [truth], [current], [sensors.<name>] and "
                           f"[estimator] tables), got {spec!r}")
    data = {name: getattr(spec, name) for name in TABLES if getattr(spec, name) is not None}
    return read_estimation(data, fail)


def _fail(key: str, problem: str) -> None:
    raise ScenarioError("scenario", key, problem)


def to_core(spec: EstimationSpec, core: Any, core_module: Any) -> None:
    """Fills `core.estimation` (a `_core.EstimationSettings`) from the tables, after the type and
    shape checks (check_estimation: a ScenarioError naming the key, not the binding's TypeError)."""
    spec = check_estimation(spec, _fail)
    e = core_module.EstimationSettings()
    if spec.truth is not None:
        e.has_truth = True
        t = core_module.TruthConfig()
        for name, value in spec.truth.items():
            setattr(t, name, value)
        e.truth = t
    if spec.current is not None:
        e.has_current = True
        c = core_module.OceanCurrentConfig()
        modes = {"constant": c.Mode.CONSTANT, "gauss_markov": c.Mode.GAUSS_MARKOV}
        kinds = {"exact": c.Discretisation.EXACT, "euler": c.Discretisation.EULER}
        for name, value in spec.current.items():
            if name == "mode":
                if value not in modes:
                    raise ScenarioError("scenario", "current.mode", unknown("current mode", value, list(modes)))
                c.mode = modes[value]
            elif name == "discretisation":
                if value not in kinds:
                    raise ScenarioError("scenario", "current.discretisation", unknown("discretisation", value, list(kinds)))
                c.discretisation = kinds[value]
            elif name in ("speed", "direction"):
                channel = core_module.GaussMarkovConfig()
                for key, v in value.items():
                    setattr(channel, key, v)
                setattr(c, name, channel)
            else:
                setattr(c, name, value)
        e.current = c
    sensors = []
    if spec.sensors:
        for name, table in spec.sensors.items():
            kind = table.get("kind", name)
            try:
                config = core_module.default_sensor(kind, f"sensors.{name}")
            except ValueError as error:
                raise ScenarioError("scenario", f"sensors.{name}", str(error).split(": ", 1)[-1]) from None
            config.name = name
            for key, value in table.items():
                if key != "kind":
                    setattr(config, key, value)
            sensors.append(config)
    # The seed is kept without sensors too, so that from_core gives it back.
    e.sensors = core_module.SensorSuiteConfig(sensors, int((spec.estimator or {}).get("seed", 0)))
    if spec.estimator is not None:
        e.has_estimator = True
        est = core_module.EstimatorConfig()
        for name, value in spec.estimator.items():
            if name != "seed":
                setattr(est, name, value)
        e.estimator = est
    core.estimation = e


def _changed(config: Any, default: Any, keys: dict[str, Field], skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """The fields of a core config that differ from the core's default, in the reader's form."""
    out: dict[str, Any] = {}
    for name in keys:
        if name in skip:
            continue
        value, base = getattr(config, name), getattr(default, name)
        if isinstance(value, dict):
            value, base = dict(value), dict(base)
        elif isinstance(value, (list, tuple, np.ndarray)):
            value, base = [tuple(v) if isinstance(v, tuple) else v for v in value], list(base)
            if keys[name].kind in ("floats", "xyz"):
                value, base = [float(v) for v in value], [float(v) for v in base]
        if value != base:
            out[name] = value
    return out


def from_core(e: Any, core_module: Any) -> EstimationSpec:
    """The tables of a `_core.EstimationSettings` (the inverse of to_core): each table the core has,
    with the values that differ from the core's defaults (the TOML reader leaves the others to the
    core too), so that a scenario read from a file comes back equal."""
    spec = EstimationSpec()
    if e.has_truth:
        spec.truth = _changed(e.truth, core_module.TruthConfig(), TRUTH_KEYS)
    if e.has_current:
        c, base = e.current, core_module.OceanCurrentConfig()
        table = _changed(c, base, CURRENT_KEYS, skip=("mode", "discretisation", "speed", "direction"))
        modes = {c.Mode.CONSTANT: "constant", c.Mode.GAUSS_MARKOV: "gauss_markov"}
        kinds = {c.Discretisation.EXACT: "exact", c.Discretisation.EULER: "euler"}
        if c.mode != base.mode:
            table["mode"] = modes[c.mode]
        if c.discretisation != base.discretisation:
            table["discretisation"] = kinds[c.discretisation]
        for name in ("speed", "direction"):
            channel = {k: float(getattr(getattr(c, name), k)) for k in CHANNEL_KEYS
                       if getattr(getattr(c, name), k) != getattr(getattr(base, name), k)}
            if channel:
                table[name] = channel
        spec.current = dict(sorted(table.items(), key=lambda item: list(CURRENT_KEYS).index(item[0])))
    for config in e.sensors.sensors:
        table = {"kind": config.kind} if config.kind != config.name else {}
        table.update(_changed(config, core_module.default_sensor(config.kind, f"sensors.{config.name}"),
                              SENSOR_KEYS, skip=("kind",)))
        spec.sensors[config.name] = table
    seed = int(e.sensors.seed)
    if e.has_estimator or seed:
        spec.estimator = _changed(e.estimator, core_module.EstimatorConfig(), ESTIMATOR_KEYS, skip=("seed",))
        if seed:
            spec.estimator["seed"] = seed
    return spec


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return repr(value) if math.isfinite(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, int):
        return str(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


def dumps_estimation(spec: EstimationSpec) -> list[str]:
    """The tables as TOML lines (none when absent), in the reader's form (check_estimation), so
    that a spec built in Python (tuples, numpy values) writes as plain TOML values."""
    spec = check_estimation(spec, _fail)
    out: list[str] = []

    def table(name: str, values: dict[str, Any] | None, keys: dict[str, Field]) -> None:
        if values is None:
            return
        out.extend(["", f"[{name}]"])
        for key, value in values.items():
            if key == "dropouts":
                value = [list(p) for p in value]
            out.append(f"{key} = {_toml(value)}  # {keys[key].help}")

    table("truth", spec.truth, TRUTH_KEYS)
    table("current", spec.current, CURRENT_KEYS)
    for name, values in spec.sensors.items():
        table(f"sensors.{name}", values, SENSOR_KEYS)
    table("estimator", spec.estimator, ESTIMATOR_KEYS)
    return out
