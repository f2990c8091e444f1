"""The estimation tables of a scenario file: [truth], [current], [sensors.<name>], [estimator].

They say how the truth differs from the controller's model, the ocean current the truth moves
in, the sensors that sample it and what corrects the controller's model (docs/estimation.md).
A scenario without any of them runs the paper's loop unchanged. This module reads and writes
the tables (types and shapes, naming the key) and fills the core's `Scenario.estimation`; every
value rule is the core's (cpp/estimation/estimated_loop.cpp, validate_estimation), whose errors
name the key too.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from .schema import OnlyFields, ScenarioError, unknown

TABLES = ("truth", "current", "sensors", "estimator")

# key -> (kind, help); kinds: "float", "int", "str", "floats" (a number or a list), "pairs".
TRUTH_KEYS: dict[str, tuple[str, str]] = {
    "damping_scale": ("float", "the sway/heave/rate (damping) forces of the truth scaled by this, > 0"),
    "ballast": ("float", "an extra weight [N] (an added mass) at ballast_position"),
    "ballast_position": ("floats", "where the ballast sits [m], body axes [x, y, z] (a CG shift)"),
    "input_bias": ("bias", "a fixed offset per input the truth adds: { name = value }"),
    "step": ("float", "the truth's RK4 step [s]"),
}
CURRENT_KEYS: dict[str, tuple[str, str]] = {
    "mode": ("str", '"constant" or "gauss_markov" (SIMremus100.m\'s first-order process)'),
    "discretisation": ("str", '"exact" (exp(-h/T), the toolbox\'s) or "euler"'),
    "step": ("float", "the current's sample time h [s]"),
    "speed": ("channel", "Vc [m/s]: a number, or { initial, mean, time_constant, noise_std, lower, upper }"),
    "direction": ("channel", "betaVc [rad], the direction it flows towards: as speed"),
    "vertical": ("float", "w_c [m/s], positive down"),
    "seed": ("int", "the current's random seed"),
}
CHANNEL_KEYS = ("initial", "mean", "time_constant", "noise_std", "lower", "upper")
SENSOR_KEYS: dict[str, tuple[str, str]] = {
    "kind": ("str", 'depth, ahrs, gyro, dvl or usbl (default: the table\'s name)'),
    "states": ("strs", "the states it measures (default: the kind's)"),
    "rate": ("float", "samples per second [Hz], > 0"),
    "offset": ("float", "time of the first sample [s]"),
    "noise_std": ("floats", "white-noise std, one or per state"),
    "bias_walk": ("floats", "bias random-walk density [unit/sqrt(s)], one or per state"),
    "dropouts": ("pairs", "[[begin, end], ...] intervals without samples [s]"),
}
ESTIMATOR_KEYS: dict[str, tuple[str, str]] = {
    "source": ("str", '"true" (the truth injected every true_period), "ekf" or "raw" (the measurements)'),
    "P0": ("floats", "the EKF's initial covariance diagonal, one or per state"),
    "Q": ("floats", "the EKF's process-noise density diagonal [unit^2/s], one or per state"),
    "max_step": ("float", "the EKF's RK4 substep [s]"),
    "true_period": ("float", 'source "true": how often the true state is injected [s]'),
    "seed": ("int", "the sensors' random seed"),
}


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


def _value(kind: str, value: Any, key: str, fail: Fail) -> Any:
    def number(v: Any, k: str) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            fail(k, f"expected a number, got {v!r}")
        return float(v)

    if kind == "float":
        return number(value, key)
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            fail(key, f"expected a non-negative integer, got {value!r}")
        return int(value)
    if kind == "str":
        if not isinstance(value, str):
            fail(key, f"expected a string, got {value!r}")
        return value
    if kind == "strs":
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            fail(key, f"expected a list of names, got {value!r}")
        return list(value)
    if kind == "floats":
        if isinstance(value, list):
            return [number(v, f"{key}[{i}]") for i, v in enumerate(value)]
        return [number(value, key)]
    if kind == "pairs":
        if not isinstance(value, list):
            fail(key, f"expected [[begin, end], ...], got {value!r}")
        pairs = []
        for i, pair in enumerate(value):
            if not isinstance(pair, list) or len(pair) != 2:
                fail(f"{key}[{i}]", f"expected [begin, end], got {pair!r}")
            pairs.append((number(pair[0], f"{key}[{i}]"), number(pair[1], f"{key}[{i}]")))
        return pairs
    if kind == "bias":
        if not isinstance(value, dict):
            fail(key, f"expected a table {{ input = value }}, got {value!r}")
        return {name: number(v, f"{key}.{name}") for name, v in value.items()}
    if kind == "channel":
        if isinstance(value, dict):
            for name in value:
                if name not in CHANNEL_KEYS:
                    fail(f"{key}.{name}", unknown("key", name, list(CHANNEL_KEYS)))
            return {name: number(v, f"{key}.{name}") for name, v in value.items()}
        return {"initial": number(value, key), "mean": number(value, key)}
    raise AssertionError(kind)


def _table(data: Any, keys: dict[str, tuple[str, str]], prefix: str, fail: Fail) -> dict[str, Any]:
    if not isinstance(data, dict):
        fail(prefix, f"expected a table with keys {', '.join(keys)}, got {data!r}")
    out = {}
    for name, value in data.items():
        if name not in keys:
            fail(f"{prefix}.{name}", unknown("key", name, list(keys)))
        out[name] = _value(keys[name][0], value, f"{prefix}.{name}", fail)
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
            fail("sensors", "expected [sensors.<name>] tables")
        spec.sensors = {name: _table(table, SENSOR_KEYS, f"sensors.{name}", fail) for name, table in sensors.items()}
    return spec


def to_core(spec: EstimationSpec, core: Any, core_module: Any) -> None:
    """Fills `core.estimation` (a `_core.EstimationSettings`) from the tables."""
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
    if spec.sensors:
        sensors = []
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
        e.sensors = core_module.SensorSuiteConfig(sensors, int((spec.estimator or {}).get("seed", 0)))
    if spec.estimator is not None:
        e.has_estimator = True
        est = core_module.EstimatorConfig()
        for name, value in spec.estimator.items():
            if name != "seed":
                setattr(est, name, value)
        e.estimator = est
    core.estimation = e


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
    """The tables as TOML lines (none when absent)."""
    out: list[str] = []

    def table(name: str, values: dict[str, Any] | None, keys: dict[str, tuple[str, str]]) -> None:
        if values is None:
            return
        out.extend(["", f"[{name}]"])
        for key, value in values.items():
            if key == "dropouts":
                value = [list(p) for p in value]
            out.append(f"{key} = {_toml(value)}  # {keys[key][1]}")

    table("truth", spec.truth, TRUTH_KEYS)
    table("current", spec.current, CURRENT_KEYS)
    for name, values in spec.sensors.items():
        table(f"sensors.{name}", values, SENSOR_KEYS)
    table("estimator", spec.estimator, ESTIMATOR_KEYS)
    return out
