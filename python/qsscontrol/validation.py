"""Checks of a scenario before it reaches C++, with errors that name the file and the key.

The core checks most of this again; checking here first is what lets a message say
"objectives[2].actuators" instead of "controller: no input 7".
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core
from .auv import (
    INPUT_INDEX,
    INPUT_NAMES,
    MAX_SPEED,
    MIN_SURGE_SPEED,
    SATURATION_LOWER,
    SATURATION_UPPER,
    STATE_INDEX,
    STATE_NAMES,
    reference_problem,
)
from .schema import FULL_P_PATH, LISTS, SCALAR_BY_ATTR, SCALARS

if TYPE_CHECKING:
    from .scenario import Scenario

HORIZON_POLICIES = ("adaptive", "literal", "fixed", "at_least")
ENVELOPE_ACTIONS = ("warn", "stop", "ignore")
GRADIENT_POINTS = ("predicted", "current")
WIDEST_BOUNDARY_LAYER = 1000.0  # ControllerConfig::kWidestBoundaryLayer in cpp/controller.hpp

# Bounds the C++ core enforces with the same numbers (Horizon::kLongest and kLongestCap in
# cpp/controller.hpp, kLongestRun and kMostSamples in cpp/scenario.cpp): change them together.
# Gamma is exact for every horizon within them (scaling and squaring; tests/cpp/test_gamma.cpp);
# a run holds all its samples in memory.
HORIZON_LONGEST = 600.0  # [s], bound on horizon.length
HORIZON_LONGEST_CAP = 3600.0  # [s], bound on horizon.max_length
LONGEST_RUN = 1e7  # [s], bound on t_end
MOST_SAMPLES = 5e7  # bound on t_end / sample_period
# [s], floor of guidance.period (kShortestGuidancePeriod in cpp/scenario.cpp). Every guidance
# update is a control calculation; the references need not move faster than the controller
# acts (29 Hz here, 51 Hz in the paper), and 1 kHz is 20x beyond that. 1e-9 s would add 1e9
# calculations per simulated second: a 10 s scenario would run for minutes.
SHORTEST_GUIDANCE_PERIOD = 1e-3

# The item types of the lists, by the field of Scenario that holds them.
_ITEM_TYPES = {"objectives": "Objective", "reference_changes": "ReferenceChange", "faults": "InputFault",
               "reallocations": "Reallocation", "waypoints": "Waypoint"}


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


def _fmt(value: float) -> str:
    return f"{value:.6g}"


def _sci(value: float, digits: int = 3) -> str:
    """1e13 rather than 1e+13 or 10000000000000: large numbers as a person writes them."""
    if not math.isfinite(value):
        return str(value)
    mantissa, _, exponent = f"{value:.{digits - 1}e}".partition("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


def is_number(value: Any) -> bool:
    """A real number, numpy's included; not a bool (True is an int to Python, not a number here)."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def is_integer(value: Any) -> bool:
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


def _bytes(value: float) -> str:
    """'5.93 GB', as the core writes sizes (powers of 1000)."""
    for unit in ("bytes", "kB", "MB", "GB", "TB", "PB"):
        if abs(value) < 1000 or unit == "PB":
            return f"{value:.0f} {unit}" if unit == "bytes" else f"{value:.3f}".rstrip("0").rstrip(".") + f" {unit}"
        value /= 1000
    raise AssertionError("unreachable")


class _Checker:
    def __init__(self, scenario: Scenario, source: str, memory_budget: int | None = None) -> None:
        self.s = scenario
        self.source = source
        self.memory_budget = memory_budget

    def fail(self, key: str | None, problem: str) -> None:
        raise ScenarioError(self.source, key, problem)

    def finite(self, key: str, value: float) -> None:
        if not math.isfinite(value):
            self.fail(key, f"expected a finite number, got {value}")

    def positive(self, key: str, value: float, what: str = "value") -> None:
        self.finite(key, value)
        if not value > 0:
            self.fail(key, f"the {what} must be > 0, got {_fmt(value)}")

    def numeric_array(self, key: str, value: Any, expected: str) -> np.ndarray:
        """`value` as a float array, or a ScenarioError saying what `key` holds instead."""
        try:
            array = np.asarray(value)
        except (TypeError, ValueError):  # ragged nesting
            array = np.asarray(None)
        if array.dtype.kind not in "iuf":  # not bool, str or object: each of those is a mistake
            self.fail(key, f"expected {expected}, got {describe(value)}")
        return array.astype(float)

    def vector(self, attr: str, n: int, per: str) -> np.ndarray:
        v = self.numeric_array(attr, getattr(self.s, attr), f"{n} numbers (one per {per})")
        if v.shape != (n,):
            self.fail(attr, f"needs {n} values (one per {per}), got shape {v.shape}")
        return v

    # -- types, all of them before any value: the value checks compare and do arithmetic --

    def typed(self, key: str, value: Any, kind: type | str) -> None:
        if kind in (float, "float"):
            if not is_number(value):
                self.fail(key, f"expected a number, got {describe(value)}")
        elif kind is int:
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
                self.typed(f"{key}[{i}]", item, str)
        elif kind == "float_list":
            if not (isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.ndim == 1)):
                self.fail(key, f"expected a list of numbers like [1.0, 2.0], got {describe(value)}")
            for i, item in enumerate(value):
                self.typed(f"{key}[{i}]", item, float)
        else:
            raise AssertionError(f"no type check for {kind!r}")

    def types(self) -> None:
        from . import scenario as classes  # imported here, not above: scenario.py imports this module

        s = self.s
        for scalar in SCALARS:
            self.typed(scalar.path, getattr(s, scalar.attr), scalar.kind)
        for attr in ("x0", "dq_min"):
            self.vector(attr, len(STATE_NAMES), "state")
        for attr in ("u0", "lower", "upper", "rate_limit", "u_f"):
            self.vector(attr, len(INPUT_NAMES), "input")
        m = len(INPUT_NAMES)
        self.numeric_array(FULL_P_PATH, s.P, f"a {m}x{m} matrix of numbers")
        for name, spec in LISTS.items():
            items = getattr(s, name)
            if not isinstance(items, (list, tuple)):
                self.fail(name, f"expected a list of {_ITEM_TYPES[name]}, got {describe(items)}")
            item_type = getattr(classes, _ITEM_TYPES[name])
            for k, item in enumerate(items):
                if not isinstance(item, item_type):
                    self.fail(f"{name}[{k}]", f"expected a qsscontrol.{_ITEM_TYPES[name]}, got {describe(item)}")
                for field, key in spec.items():
                    self.typed(f"{name}[{k}].{field}", getattr(item, field), key.kind)

    # -- the checks, in the order a reader of the file meets the keys --

    def run(self) -> None:
        self.types()
        self.scalars()
        self.states()
        self.inputs()
        self.penalty()
        self.objectives()
        self.events()
        self.guidance()

    def scalars(self) -> None:
        s = self.s
        variants = list(_core.NpsAuv.variant_names)
        if s.plant_variant not in variants:
            self.fail("plant.variant", unknown("plant variant", s.plant_variant, variants))
        self.positive("t_end", s.t_end, "run length")
        if s.t_end > LONGEST_RUN:
            self.fail("t_end", f"t_end = {_sci(s.t_end, 12)} s; at most {_sci(LONGEST_RUN)} s")
        self.positive("sample_period", s.sample_period, "sample period")
        if s.sample_period > s.t_end:
            self.fail("sample_period", f"{_fmt(s.sample_period)} s is longer than the run (t_end = {_fmt(s.t_end)} s)")
        samples = s.t_end / s.sample_period
        if samples > MOST_SAMPLES:
            # Every sample is held in memory (a few hundred bytes each): refuse before allocating.
            self.fail("sample_period", f"t_end / sample_period = {_sci(samples)} samples; at most "
                      f"{_sci(MOST_SAMPLES)} (choose a longer sample_period)")
        self.memory()
        self.finite("quantum.dq_rel", s.dq_rel)
        if s.dq_rel < 0:
            self.fail("quantum.dq_rel", f"the relative quantum must be >= 0, got {_fmt(s.dq_rel)}")
        if s.envelope_on_violation not in ENVELOPE_ACTIONS:
            self.fail("envelope.on_violation", unknown("envelope action", s.envelope_on_violation, ENVELOPE_ACTIONS))
        if s.horizon_policy not in HORIZON_POLICIES:
            self.fail("horizon.policy", unknown("horizon policy", s.horizon_policy, HORIZON_POLICIES))
        why = "far beyond the vehicle's time constants"
        self.finite("horizon.length", s.horizon_length)
        if not 0 < s.horizon_length <= HORIZON_LONGEST:
            self.fail("horizon.length", f"the horizon length must lie in (0, {HORIZON_LONGEST:g}] s ({why}), "
                      f"got {_fmt(s.horizon_length)}")
        self.finite("horizon.max_length", s.horizon_max_length)
        if not s.horizon_max_length >= s.horizon_length:
            self.fail("horizon.max_length", f"the horizon cap {_fmt(s.horizon_max_length)} s must be "
                      f">= horizon.length = {_fmt(s.horizon_length)} s")
        if s.horizon_max_length > HORIZON_LONGEST_CAP:
            self.fail("horizon.max_length", f"the horizon cap must lie in [horizon.length, {HORIZON_LONGEST_CAP:g}] s "
                      f"({why}), got {_fmt(s.horizon_max_length)}")
        if not (s.series_terms == 0 or 1 <= s.series_terms <= 200):
            self.fail("controller.series_terms", f"expected 0 (the exact Gamma) or 1..200 terms of the paper's series, "
                      f"got {s.series_terms}")
        if s.horizon_policy == "adaptive" and s.horizon_max_length > 2.0**40 * s.horizon_length:
            self.fail("horizon.length", f"the adaptive horizon's grid doubles from length to max_length at most 40 "
                      f"times: length must be >= max_length / 2^40 = {_fmt(s.horizon_max_length / 2.0**40)} s, "
                      f"got {_fmt(s.horizon_length)}")
        if s.series_terms > 0 and s.horizon_policy == "adaptive":
            self.fail("controller.series_terms", "the adaptive horizon needs the exact Gamma: set series_terms = 0 "
                      "or choose another horizon.policy")
        self.finite("controller.boundary_layer", s.boundary_layer)
        if not 0 <= s.boundary_layer <= WIDEST_BOUNDARY_LAYER:
            self.fail("controller.boundary_layer", f"expected 0 (bang-bang) to {WIDEST_BOUNDARY_LAYER:g} "
                      f"(in units of tau^2 P_ii), got {_fmt(s.boundary_layer)}")
        if s.gradient not in GRADIENT_POINTS:
            self.fail("controller.gradient", unknown("gradient point", s.gradient, GRADIENT_POINTS))

    def memory(self) -> None:
        """The samples of the run against the memory budget, with the core's own figures."""
        s = self.s
        terms = sum(len(o.states) for o in s.objectives)
        samples, per_sample = _core.scenario_record(s.t_end, s.sample_period, len(s.objectives), terms)
        if self.memory_budget is None:
            budget, origin = _core.default_memory_budget(), memory_budget_origin()
        else:
            budget, origin = self.memory_budget, "memory_budget"
        if samples * per_sample > budget:
            self.fail("sample_period", f"t_end / sample_period gives {samples} samples of {per_sample} bytes, "
                      f"{_bytes(samples * per_sample)}, more than the memory budget of {_bytes(budget)} ({origin}); "
                      "choose a longer sample_period or a shorter t_end, or raise memory_budget")

    def states(self) -> None:
        x0 = self.vector("x0", len(STATE_NAMES), "state")
        dq_min = self.vector("dq_min", len(STATE_NAMES), "state")
        for i, name in enumerate(STATE_NAMES):
            self.finite(f"states.{name}.initial", x0[i])
            self.finite(f"states.{name}.dq_min", dq_min[i])
            if not dq_min[i] > 0:
                self.fail(f"states.{name}.dq_min", f"the quantum must be > 0, got {_fmt(dq_min[i])}")
        if not x0[STATE_INDEX["u"]] >= MIN_SURGE_SPEED:
            self.fail("states.u.initial", f"the vehicle must start moving forward (u >= {MIN_SURGE_SPEED} m/s; "
                      f"the thrust model is singular at u = 0), got {_fmt(x0[STATE_INDEX['u']])}")
        for name in ("z", "theta", "phi"):
            problem = reference_problem(name, x0[STATE_INDEX[name]])
            if problem:
                self.fail(f"states.{name}.initial", problem.replace("reference", "initial value"))

    def inputs(self) -> None:
        m = len(INPUT_NAMES)
        u0, lower, upper = self.vector("u0", m, "input"), self.vector("lower", m, "input"), self.vector("upper", m, "input")
        rate, u_f = self.vector("rate_limit", m, "input"), self.vector("u_f", m, "input")
        for i, name in enumerate(INPUT_NAMES):
            key = f"inputs.{name}"
            for field, values in (("initial", u0), ("lower", lower), ("upper", upper), ("rate_limit", rate), ("u_f", u_f)):
                self.finite(f"{key}.{field}", values[i])
            if not rate[i] > 0:
                self.fail(f"{key}.rate_limit", f"the rate limit must be > 0, got {_fmt(rate[i])}")
            if not lower[i] < upper[i]:
                self.fail(f"{key}.lower", f"the lower limit {_fmt(lower[i])} must lie below the upper limit {_fmt(upper[i])}")
            model = f"[{_fmt(SATURATION_LOWER[i])}, {_fmt(SATURATION_UPPER[i])}]"
            if lower[i] < SATURATION_LOWER[i]:
                self.fail(f"{key}.lower", f"{_fmt(lower[i])} is outside the model's range {model} (the model clips there)")
            if upper[i] > SATURATION_UPPER[i]:
                self.fail(f"{key}.upper", f"{_fmt(upper[i])} is outside the model's range {model} (the model clips there)")
            limits = f"[{_fmt(lower[i])}, {_fmt(upper[i])}]"
            if not lower[i] <= u0[i] <= upper[i]:
                self.fail(f"{key}.initial", f"{_fmt(u0[i])} lies outside its limits {limits}")
            if not lower[i] <= u_f[i] <= upper[i]:
                self.fail(f"{key}.u_f", f"the preset level {_fmt(u_f[i])} lies outside its limits {limits}")

    def penalty(self) -> None:
        m = len(INPUT_NAMES)
        P = np.asarray(self.s.P, dtype=float)
        if P.shape != (m, m):
            self.fail(FULL_P_PATH, f"P must be {m}x{m}, got shape {P.shape}")
        if not np.all(np.isfinite(P)):
            self.fail(FULL_P_PATH, "P has non-finite entries")
        if not np.allclose(P, P.T, rtol=1e-12, atol=0.0):
            self.fail(FULL_P_PATH, "P must be symmetric")
        diagonal = np.count_nonzero(P - np.diag(np.diag(P))) == 0
        if diagonal:
            for i, name in enumerate(INPUT_NAMES):
                if not P[i, i] > 0:
                    self.fail(f"inputs.{name}.P", f"P must be positive definite: its entry must be > 0, got {_fmt(P[i, i])}")
        else:
            try:
                np.linalg.cholesky(P)
            except np.linalg.LinAlgError:
                self.fail(FULL_P_PATH, "P must be positive definite")

    def objectives(self) -> None:
        s = self.s
        if not s.objectives:
            self.fail("objectives", "no objectives: expected at least one [[objectives]] table")
        seen: dict[str, int] = {}
        owner: dict[str, str] = {}
        for k, o in enumerate(s.objectives):
            key = f"objectives[{k}]"
            if not o.name:
                self.fail(f"{key}.name", "expected a non-empty name")
            if o.name in seen:
                self.fail(f"{key}.name", f"two objectives named {o.name!r} (objectives[{seen[o.name]}] too)")
            seen[o.name] = k
            if not o.states:
                self.fail(f"{key}.states", f"objective {o.name!r} has no states")
            for state in o.states:
                if state not in STATE_INDEX:
                    self.fail(f"{key}.states", unknown("state", state, STATE_NAMES))
            if len(set(o.states)) != len(o.states):
                self.fail(f"{key}.states", "a state appears twice")
            for field in ("weights", "references"):
                if len(getattr(o, field)) != len(o.states):
                    self.fail(f"{key}.{field}", f"expected {len(o.states)} values (one per state in states), "
                              f"got {len(getattr(o, field))}")
            for w in o.weights:
                self.positive(f"{key}.weights", w, "weight")
            for state, r in zip(o.states, o.references):
                problem = reference_problem(state, r)
                if problem:
                    self.fail(f"{key}.references", f"{state}: {problem}")
            if not o.actuators:
                self.fail(f"{key}.actuators", f"objective {o.name!r} has no actuator")
            for name in o.actuators:
                if name not in INPUT_INDEX:
                    self.fail(f"{key}.actuators", unknown("input", name, INPUT_NAMES))
                if name in owner:
                    self.fail(f"{key}.actuators", f"actuator sets overlap: {name} is in the sets of {owner[name]!r} "
                              f"and {o.name!r} (eq. 19)")
                owner[name] = o.name

    def event_time(self, key: str, time: float) -> None:
        self.finite(f"{key}.time", time)
        if not 0 <= time <= self.s.t_end:
            self.fail(f"{key}.time", f"{_fmt(time)} s lies outside the run [0, {_fmt(self.s.t_end)}] s")

    def objective_named(self, key: str, name: str) -> int:
        names = [o.name for o in self.s.objectives]
        if name not in names:
            self.fail(key, unknown("objective", name, names))
        return names.index(name)

    def events(self) -> None:
        s = self.s
        for k, e in enumerate(s.reference_changes):
            key = f"reference_changes[{k}]"
            self.event_time(key, e.time)
            o = s.objectives[self.objective_named(f"{key}.objective", e.objective)]
            if e.state not in o.states:
                known = o.states if e.state in STATE_INDEX else STATE_NAMES
                self.fail(f"{key}.state", f"objective {o.name!r} has no term in {e.state!r}{suggest(e.state, known)}")
            problem = reference_problem(e.state, e.value)
            if problem:
                self.fail(f"{key}.value", problem)
        limits = {name: (float(np.asarray(s.lower)[i]), float(np.asarray(s.upper)[i])) for name, i in INPUT_INDEX.items()}
        for k, f in enumerate(s.faults):
            key = f"faults[{k}]"
            self.event_time(key, f.time)
            if f.input not in INPUT_INDEX:
                self.fail(f"{key}.input", unknown("input", f.input, INPUT_NAMES))
            self.finite(f"{key}.value", f.value)
            low, high = limits[f.input]
            if not low <= f.value <= high:
                self.fail(f"{key}.value", f"{_fmt(f.value)} lies outside the limits of {f.input} [{_fmt(low)}, {_fmt(high)}]")
        for k, r in enumerate(s.reallocations):
            key = f"reallocations[{k}]"
            self.event_time(key, r.time)
            self.objective_named(f"{key}.objective", r.objective)
            if not r.actuators:
                self.fail(f"{key}.actuators", f"objective {r.objective!r} would have no actuator")
            for name in r.actuators:
                if name not in INPUT_INDEX:
                    self.fail(f"{key}.actuators", unknown("input", name, INPUT_NAMES))
        self.replay_allocations()

    def replay_allocations(self) -> None:
        """Applies faults and reallocations in time order and checks every allocation on the way."""
        s = self.s
        sets = {o.name: list(o.actuators) for o in s.objectives}
        failed: set[str] = set()
        # At equal times the core runs faults before reallocations (the order it adds them).
        timeline = [(f.time, 0, k) for k, f in enumerate(s.faults)] + [(r.time, 1, k) for k, r in enumerate(s.reallocations)]
        for _, kind, k in sorted(timeline):
            if kind == 0:
                failed.add(s.faults[k].input)
                sets = {name: [a for a in acts if a != s.faults[k].input] for name, acts in sets.items()}
                continue
            r = s.reallocations[k]
            key = f"reallocations[{k}].actuators"
            for name in r.actuators:
                if name in failed:
                    self.fail(key, f"{name} has failed by t = {_fmt(r.time)} s and cannot be allocated")
                for other, acts in sets.items():
                    if other != r.objective and name in acts:
                        self.fail(key, f"actuator sets overlap: {name} still serves {other!r} at t = {_fmt(r.time)} s (eq. 19)")
            sets[r.objective] = list(r.actuators)

    def guidance(self) -> None:
        s = self.s
        if not s.waypoints:
            return
        for attr in ("acceptance_radius", "lookahead", "guidance_period"):
            self.positive(SCALAR_BY_ATTR[attr].path, getattr(s, attr), SCALAR_BY_ATTR[attr].key.replace("_", " "))
        self.finite("guidance.crab_gain", s.crab_gain)
        if s.crab_gain < 0:
            self.fail("guidance.crab_gain", f"the ALOS adaptation gain must be >= 0, got {_fmt(s.crab_gain)}")
        if s.guidance_period < SHORTEST_GUIDANCE_PERIOD:
            self.fail("guidance.period", f"{_fmt(s.guidance_period)} s is shorter than {SHORTEST_GUIDANCE_PERIOD:g} s: "
                      "every guidance update is a control calculation, and references that move faster than "
                      "the controller acts (tens of Hz) only cost time")
        terms = {state for o in s.objectives for state in o.states}
        missing = [state for state in ("u", "psi", "z") if state not in terms]
        if missing:
            self.fail("waypoints", "guidance sets the references of terms in u, psi and z; "
                      f"no objective has a term in {', '.join(missing)}")
        for k, w in enumerate(s.waypoints):
            key = f"waypoints[{k}]"
            for field in ("x", "y", "z", "speed"):
                self.finite(f"{key}.{field}", getattr(w, field))
            problem = reference_problem("z", w.z)
            if problem:
                self.fail(f"{key}.z", problem)
            if not 0 < w.speed <= MAX_SPEED:
                self.fail(f"{key}.speed", reference_problem("u", w.speed) or f"expected (0, {MAX_SPEED:.3f}] m/s")


def memory_budget_origin() -> str:
    """Where the default memory budget comes from, for messages."""
    if os.environ.get("QSSCONTROL_MEMORY_BUDGET"):
        return "set by QSSCONTROL_MEMORY_BUDGET"
    return "a quarter of the physical memory"


def validate(scenario: Scenario, source: str = "scenario", memory_budget: int | None = None) -> None:
    """Raises ScenarioError for the first problem found, naming `source` and the key.

    `memory_budget` (bytes) bounds the run's samples; None: QSSCONTROL_MEMORY_BUDGET, else a
    quarter of the physical memory, as in the core.
    """
    _Checker(scenario, source, memory_budget).run()
