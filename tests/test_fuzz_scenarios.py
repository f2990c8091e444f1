"""Fuzzing the scenario reader: any document either reads or raises ScenarioError.

Valid documents (the scenario files of the repository and a short one) are mutated: values
replaced by wrong types, huge integers, NaN and infinities, nested garbage; keys removed or
added; arrays cut short or repeated; and the TOML text itself truncated or spliced. Reading
must succeed or raise `ScenarioError`, never another exception (the CLI would print a
traceback). `QSSCONTROL_FUZZ_EXAMPLES` sets the examples per test (default 200, a few
seconds); the inputs that found bugs are kept below as explicit cases.
"""

from __future__ import annotations

import copy
import datetime
import json
import math
import os
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qsscontrol import ScenarioError
from qsscontrol.scenario.scenario import loads_scenario

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
EXAMPLES = int(os.environ.get("QSSCONTROL_FUZZ_EXAMPLES", "200"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

SHORT = """\
t_end = 20.0
sample_period = 0.5

[states]
z = { initial = 12.0 }

[[objectives]]
name = "depth"
states = ["z", "u"]
references = [15.0, 1.2]
actuators = ["delta_s", "n"]

[[reference_changes]]
time = 5.0
objective = "depth"
state = "z"
value = 18.0

[[faults]]
time = 10.0
input = "delta_s"

[[reallocations]]
time = 10.0
objective = "depth"
actuators = ["delta_bs", "n"]
"""
BASES: dict[str, dict[str, Any]] = {
    "paper": tomllib.loads((SCENARIOS / "paper.toml").read_text()),
    "box": tomllib.loads((SCENARIOS / "box.toml").read_text()),
    "short": tomllib.loads(SHORT),
}
TEXTS = [(SCENARIOS / "paper.toml").read_text(), (SCENARIOS / "box.toml").read_text(), SHORT]


# ---------------------------------------------------------------------------- a TOML writer

def _key(name: str) -> str:
    return _string(name)


def _string(text: str) -> str:
    # JSON's escapes are TOML's, but not its surrogate pairs: keep non-ASCII characters as they
    # are (TOML is UTF-8) and escape DEL, which TOML requires and JSON does not.
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _value(value: Any) -> str:
    """Any TOML value, inline: tables as { }, arrays of tables as [{ }, ...] (the same to tomllib)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, (datetime.datetime, datetime.date, datetime.time)):
        return value.isoformat()
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(type(value).__name__)


def dumps(document: dict[str, Any]) -> str:
    return "\n".join(f"{_key(k)} = {_value(v)}" for k, v in document.items()) + "\n"


def test_the_writer_round_trips_the_bases() -> None:
    for name, document in BASES.items():
        assert tomllib.loads(dumps(document)) == document, name


# ---------------------------------------------------------------------------- mutations

names = st.sampled_from(["t_end", "z", "u", "n", "delta_s", "initial", "dq_min", "P", "name", "states",
                         "references", "weights", "actuators", "time", "speed", "x", "period", "policy",
                         "", "extra", "objectives", "waypoints", "guidance"]) | st.text(max_size=8)
huge_ints = st.sampled_from([2**63, -(2**63) - 1, 10**309, -(10**309), 2**1024, 10**400])
scalars = st.one_of(
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    huge_ints,
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-300, 5e-324, 1e308, -1.0]),
    st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=12),
    st.sampled_from(["u", "z", "psi", "delta_s", "n", "at_least", "toolbox", "300"]),
    st.datetimes(min_value=datetime.datetime(1, 1, 1), max_value=datetime.datetime(9999, 12, 31)),
    st.dates(),
)
garbage = st.recursive(
    scalars,
    lambda children: st.lists(children, max_size=4) | st.dictionaries(names, children, max_size=4),
    max_leaves=12,
)


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every place in the document: keys of tables and indices of arrays."""
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, prefix + (i,))
    return out


def _get(node: Any, path: tuple[Any, ...]) -> Any:
    for step in path:
        node = node[step]
    return node


@st.composite
def mutated(draw: st.DrawFn) -> dict[str, Any]:
    document = copy.deepcopy(BASES[draw(st.sampled_from(sorted(BASES)))])  # mutated in place below
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        path = draw(st.sampled_from(_paths(document)))
        if not path:
            document[draw(names)] = draw(garbage)
            continue
        parent, last = _get(document, path[:-1]), path[-1]
        action = draw(st.sampled_from(["replace", "replace", "delete", "extra", "cut", "repeat", "wrap"]))
        target = parent[last]
        if action == "replace":
            parent[last] = draw(garbage)
        elif action == "delete":
            del parent[last]
        elif action == "extra" and isinstance(target, dict):
            target[draw(names)] = draw(garbage)
        elif action == "cut" and isinstance(target, list):
            del target[draw(st.integers(min_value=0, max_value=len(target))):]
        elif action == "repeat" and isinstance(target, list) and target:
            target.append(copy.deepcopy(target[draw(st.integers(0, len(target) - 1))]))
        elif action == "wrap":
            parent[last] = [target] if draw(st.booleans()) else {"value": target}
        else:
            parent[last] = draw(garbage)
    return document


def _read(text: str) -> None:
    try:
        loads_scenario(text, "fuzz.toml")
    except ScenarioError as error:
        assert str(error).startswith("fuzz.toml: ")


@FUZZ
@given(mutated())
def test_mutated_documents_read_or_raise_scenario_error(document: dict[str, Any]) -> None:
    _read(dumps(document))


@FUZZ
@given(st.sampled_from(TEXTS), st.integers(min_value=0, max_value=10**6), st.text(max_size=20),
       st.integers(min_value=0, max_value=40))
def test_spliced_text_reads_or_raises_scenario_error(text: str, at: int, insert: str, cut: int) -> None:
    at %= len(text) + 1
    _read(text[:at] + insert + text[at + cut:])


@FUZZ
@given(st.dictionaries(names, garbage, max_size=6))
def test_garbage_documents_read_or_raise_scenario_error(document: dict[str, Any]) -> None:
    _read(dumps(document))


# --------------------------------------------------------------- the inputs that found bugs

BUGS = {
    # OverflowError from float(int) in the reader, one key of each kind.
    "huge_int_t_end": ("t_end = " + str(10**400), "t_end: the integer ~1e400 is too large for a floating-point number"),
    "huge_int_state": ("[states]\nz = { initial = " + str(2**1024) + " }", "states.z.initial: the integer ~1e308"),
    "huge_negative_int_input": ("[inputs]\nn = { lower = -" + str(10**309) + " }", "inputs.n.lower: the integer -~1e309"),
    "huge_int_in_list": ('[[objectives]]\nname = "d"\nstates = ["z"]\nweights = [' + str(10**400) + ']\nactuators = ["n"]',
                         "objectives[0].weights[0]: the integer ~1e400"),
    "huge_int_in_P": ("[controller]\nP = [" + ", ".join(["[" + ", ".join([str(10**400)] * 6) + "]"] * 6) + "]",
                      "controller.P[0][0]: the integer ~1e400"),
    "huge_int_waypoint": ("[[waypoints]]\nx = " + str(10**400) + "\ny = 0.0\nz = 20.0", "waypoints[0].x: the integer ~1e400"),
    # IndexError: with [[waypoints]], the default speed read u's reference from an objective
    # whose references array is shorter than its states.
    "u_after_short_references": ('[[objectives]]\nname = "all"\nstates = ["z", "psi", "u"]\nreferences = [20.0]\n'
                                 'actuators = ["delta_s", "delta_r", "n"]\n\n[[waypoints]]\nx = 100.0\ny = 0.0\nz = 20.0',
                                 "objectives[0].references: expected 3 values (one per state in states), got 1"),
    # RecursionError from tomllib on deeply nested arrays and inline tables.
    "nested_arrays": ("t_end = " + "[" * 5000 + "]" * 5000, "nested too deeply"),
    "nested_tables": ("t_end = " + "{a = " * 5000 + "1" + "}" * 5000, "nested too deeply"),
}


@pytest.mark.parametrize("case", sorted(BUGS))
def test_inputs_that_found_bugs(case: str) -> None:
    text, message = BUGS[case]
    with pytest.raises(ScenarioError) as caught:
        loads_scenario(text, "bug.toml")
    assert str(caught.value).startswith("bug.toml: ")
    assert message in str(caught.value), str(caught.value)
