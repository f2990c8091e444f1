"""Checks of a scenario, with errors that name the file and the key.

Python checks only what the C++ core cannot be handed: the types and shapes of the fields
(a string where a number belongs, a list of the wrong length). Every value rule (limits,
ranges, names, overlapping actuator sets, the events' order, the memory budget) is checked
once, in the core (cpp/scenario_validation.cpp), against the plant's descriptor; its
ScenarioValueError carries the key path and is re-raised here as ScenarioError with the
scenario's source.
"""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from .. import _core
from ..control.mpc import MpcConfigError
from ..control.mpc_loop import mpc_config as tuned_mpc_config
from ..simulation import memory_budget_bytes
from .schema import (
    FULL_P_PATH,
    MPC_KEYS,
    LIST_PATHS,
    LISTS,
    PLANT_PARAMETERS_ATTR,
    SCALARS,
    controller_tables,
    gain_tables,
    python_table,
    ControllerSpec,
    ScenarioError,
    ScenarioFields,
    get_path,
    suggest,
    unknown,
)

__all__ = ["ScenarioError", "core_errors", "core_scenario", "describe", "is_integer", "is_number", "mpc_config",
           "suggest", "unknown", "validate"]

# Re-exported for importers of this module: the bounds live in the core (Horizon::kLongest and
# kLongestCap in cpp/controller.hpp, ScenarioLimits in cpp/scenario_validation.hpp), which
# publishes them; nothing here checks against them.
_LIMITS = _core.scenario_limits()


def plant_models() -> list[dict[str, Any]]:
    """Every registered plant model's descriptor (`_core.plant_descriptor`, with its defaults)
    and its `name`. Read from the core's registry at each call, so that a model registered at run
    time (`register_plant_model`) is known to the scenario layer at once."""
    return [dict(_core.plant_descriptor(name), name=name) for name in _core.plant_models()]


def plant_description(config: Any) -> dict[str, Any]:
    """The descriptor of the plant a `_core.PlantConfig` names: names, units, limits, scales."""
    described: dict[str, Any] = _core.plant_descriptor(config.model, config.variant, dict(config.parameters))
    return described
HORIZON_LONGEST: float = _LIMITS["horizon_longest"]
HORIZON_LONGEST_CAP: float = _LIMITS["horizon_longest_cap"]
LONGEST_RUN: float = _LIMITS["longest_run"]
MOST_SAMPLES: float = _LIMITS["most_samples"]
SHORTEST_GUIDANCE_PERIOD: float = _LIMITS["shortest_guidance_period"]

# The prefix of the core's memory budget refusal (scenario_validation.cpp): its key.
_MEMORY_PREFIX = "scenario: sample_period: "


def is_number(value: Any) -> bool:
    """A real number, numpy's included; not a bool (True is an int to Python, not a number here)."""
    # float and int first: the ABC check costs ten times as much, on every field of every run.
    kind = type(value)
    if kind is float or kind is int:
        return True
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def is_integer(value: Any) -> bool:
    if type(value) is int:
        return True
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def describe(value: Any) -> str:
    """A value as a Python user would name it in an error message."""
    if value is None:
        return "None"
    if isinstance(value, (bool, np.bool_)):
        return f"the boolean {bool(value)}"
    if is_number(value):
        return f"the number {value}"
    if isinstance(value, str):
        return f"the string {json.dumps(value)}"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} and dtype {value.dtype}"
    if isinstance(value, (list, tuple)):
        return f"a {type(value).__name__} of {len(value)} items"
    return f"a {type(value).__name__}"


@contextmanager
def core_errors(source: str) -> Iterator[None]:
    """The core's refusals of a scenario as ScenarioError naming `source` and the key."""
    try:
        yield
    except _core.ScenarioValueError as error:
        key = getattr(error, "key_path", "") or None
        raise ScenarioError(source, key, getattr(error, "problem", str(error))) from None
    except _core.MemoryBudgetError as error:
        message = str(error)
        if not message.startswith(_MEMORY_PREFIX):
            raise  # a run that outgrew its budget while running, not a refused scenario
        raise ScenarioError(source, "sample_period", message.removeprefix(_MEMORY_PREFIX)) from None


class _Types:
    """The type and shape checks, all of them before the core sees a value."""

    def __init__(self, scenario: ScenarioFields, source: str) -> None:
        self.s = scenario
        self.source = source

    def fail(self, key: str | None, problem: str) -> None:
        raise ScenarioError(self.source, key, problem)

    def numeric_array(self, key: str, value: Any, expected: str) -> np.ndarray:
        """`value` as a float array, or a ScenarioError saying what `key` holds instead."""
        try:
            array = np.asarray(value)
        except (TypeError, ValueError):  # ragged nesting
            array = np.asarray(None)
        if array.dtype.kind not in "iuf":  # not bool, str or object: each of those is a mistake
            self.fail(key, f"expected {expected}, got {describe(value)}")
        return array.astype(float)

    def vector(self, attr: str, n: int, per: str) -> None:
        v = self.numeric_array(attr, getattr(self.s, attr), f"{n} numbers (one per {per})")
        if v.shape != (n,):
            self.fail(attr, f"needs {n} values (one per {per}), got shape {v.shape}")

    def typed(self, key: str, value: Any, kind: type | str) -> None:
        if kind in (float, "float"):
            if not is_number(value):
                self.fail(key, f"expected a number, got {describe(value)}")
        elif kind in (int, "int"):
            if not is_integer(value):
                self.fail(key, f"expected an integer, got {describe(value)}")
        elif kind in (str, "str"):
            if not isinstance(value, str):
                self.fail(key, f"expected a string, got {describe(value)}")
        elif kind is bool:
            if not isinstance(value, (bool, np.bool_)):
                self.fail(key, f"expected True or False, got {describe(value)}")
        elif kind == "str_list":
            # A bare string is a sequence of strings too: "psi" would read as ["p", "s", "i"].
            if not isinstance(value, (list, tuple)):
                self.fail(key, f'expected a list of strings like ["a", "b"], got {describe(value)}')
            for i, item in enumerate(value):
                if not isinstance(item, str):  # the key is formatted only for the error
                    self.typed(f"{key}[{i}]", item, str)
        elif kind == "float_list":
            if not (isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.ndim == 1)):
                self.fail(key, f"expected a list of numbers like [1.0, 2.0], got {describe(value)}")
            for i, item in enumerate(value):
                if not is_number(item):
                    self.typed(f"{key}[{i}]", item, float)
        else:
            raise AssertionError(f"no type check for {kind!r}")

    def run(self) -> None:
        """Checks everything."""
        s = self.s
        for scalar in SCALARS:
            self.typed(scalar.path, get_path(s, scalar.attr), scalar.kind)
            if scalar.section == "outcome":
                # The core never sees [outcome] (bands and hold time), so its value rule is checked
                # here: each is a positive length of time or band.
                value = float(get_path(s, scalar.attr))
                if not (math.isfinite(value) and value > 0.0):
                    self.fail(scalar.path, f"must be a finite number > 0{_unit_suffix(scalar.unit)}, got {value!r}")
        parameters = get_path(s, PLANT_PARAMETERS_ATTR)
        if not isinstance(parameters, dict):
            self.fail("plant", f"expected the plant's parameters as a dict of numbers, got {describe(parameters)}")
        for name, value in parameters.items():
            self.typed(f"plant.{name}", name, str)
            self.typed(f"plant.{name}", value, float)
        # The plant's sizes come from its descriptor, so the model must be known first.
        with core_errors(self.source):
            n, m = _core.validate_plant_config(s.plant_config())
        for attr in ("x0", "dq_min"):
            self.vector(attr, n, "state")
        for attr in ("u0", "lower", "upper", "rate_limit", "u_f"):
            self.vector(attr, m, "input")
        P = self.numeric_array(FULL_P_PATH, s.P, f"a {m}x{m} matrix of numbers")
        if P.shape != (m, m):
            self.fail(FULL_P_PATH, f"P must be {m}x{m}, got shape {P.shape}")
        for name, spec in LISTS.items():
            path, item_type, _ = LIST_PATHS[name]
            items = get_path(s, path)
            if not isinstance(items, (list, tuple)):
                self.fail(name, f"expected a list of {item_type.__name__}, got {describe(items)}")
            for k, item in enumerate(items):
                if not isinstance(item, item_type):
                    self.fail(f"{name}[{k}]", f"expected a qsscontrol.{item_type.__name__}, got {describe(item)}")
                for field, key in spec.items():
                    self.typed(f"{name}[{k}].{field}", getattr(item, field), key.kind)
        self.controller()

    def controller(self) -> None:
        """The [controller.<kind>] tables: dicts of numbers by name; the MPC's by MPC_KEYS."""
        c = self.s.controller
        if not isinstance(c, ControllerSpec):
            self.fail("controller", f"expected a qsscontrol.ControllerSpec, got {describe(c)}")
        if not isinstance(c.registered, dict):
            self.fail("controller.registered", f"expected a dict of gain tables by kind, got {describe(c.registered)}")
        gains = gain_tables()
        for kind in c.registered:
            if kind not in gains:
                self.fail(f"controller.{kind}", unknown("controller kind with a gain table", str(kind), list(gains)))
        for kind in controller_tables():
            table = c.table(kind)
            if not isinstance(table, dict):
                self.fail(f"controller.{kind}", f"expected a dict of settings by name, got {describe(table)}")
            for name, value in table.items():
                self.typed(f"controller.{kind}", name, str)
                if kind in gains:
                    self.typed(f"controller.{kind}.{name}", value, float)
                elif name not in MPC_KEYS:
                    self.fail(f"controller.mpc.{name}", unknown("MPC setting", name, list(MPC_KEYS)))
                elif value is not None:
                    self.typed(f"controller.mpc.{name}", value, MPC_KEYS[name].kind)


def _unit_suffix(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def core_scenario(scenario: ScenarioFields, source: str = "scenario") -> Any:
    """The scenario as the core's `_core.Scenario`, after the type and shape checks.

    A name the core does not know (horizon.policy = "forever") is refused on the way, with
    its key. The values are not checked here: the core checks them when it validates or runs.
    """
    _Types(scenario, source).run()
    try:
        return scenario.to_core()
    except ScenarioError as error:
        raise ScenarioError(source, error.key, error.problem) from None


def validate(scenario: ScenarioFields, source: str = "scenario", memory_budget: int | None = None) -> None:
    """Raises ScenarioError for the first problem found, naming `source` and the key.

    `memory_budget` (bytes) bounds the run's samples; None: QSSCONTROL_MEMORY_BUDGET, else a
    quarter of the physical memory, as in the core.
    """
    core = core_scenario(scenario, source)
    budget = memory_budget_bytes(memory_budget)
    with core_errors(source):
        _core.validate_scenario(core, budget)
        # The tables of the kinds not chosen (compare flies them): the same rules, by the core.
        for kind in gain_tables():
            table = scenario.controller.table(kind)
            if table and kind != scenario.controller.kind:
                core.controller.kind, core.controller.gains = kind, {k: float(v) for k, v in table.items()}
                _core.validate_scenario(core, budget)
    if python_table(scenario.controller.kind) or scenario.controller.mpc:
        mpc_config(scenario, source)


def mpc_config(scenario: ScenarioFields, source: str = "scenario") -> Any:
    """The scenario's [controller.mpc] as a checked `qsscontrol.control.mpc.MpcConfig`: the table's fields
    over the tuned design (qsscontrol.control.mpc_loop.MPC_TUNING: its weights by state name, the planes
    boxed at the scenario's input limits, rate limits none in the QP). MpcConfig.check's problems,
    and a plant the tuned weights do not fit, are ScenarioError naming controller.mpc[.<field>]."""
    core = core_scenario(scenario, source)
    try:
        config = tuned_mpc_config(core, scenario.controller.mpc)
    except ValueError as error:  # the tuned weights name states the plant does not have
        raise ScenarioError(source, "controller.mpc", f"{error}: give state_weights and input_weights") from None
    except TypeError as error:  # a key MpcConfig has not (the reader refuses those first)
        raise ScenarioError(source, "controller.mpc", str(error)) from None
    try:
        config.check(len(core.x0), len(config.lower))
    except MpcConfigError as error:
        message = str(error)
        field, _, rest = message.partition(" ")
        field = field.rstrip(":")
        problem = rest if not rest.startswith("=") else message.replace("mpc.", "controller.mpc.")
        raise ScenarioError(source, f"controller.{field}", problem) from None
    return config


def memory_budget_origin() -> str:
    """Where the default memory budget comes from, for messages (the core's wording)."""
    return str(_core.memory_budget_origin())


