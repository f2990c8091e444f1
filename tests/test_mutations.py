"""Every mutation of scripts/mutations.py still applies: its text occurs exactly once in its file.

The mutation run itself (`make mutations`) builds and runs the whole suite once per mutation and
is too long for the test command; this check is what keeps a refactor from disarming one.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "mutations.py"

if not SCRIPT.is_file():
    pytest.skip("needs the source checkout (scripts/mutations.py)", allow_module_level=True)


def load() -> ModuleType:
    spec = importlib.util.spec_from_file_location("mutations_script", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


SCRIPT_MODULE = load()
MUTATIONS = SCRIPT_MODULE.MUTATIONS


def test_the_mutations_have_distinct_names() -> None:
    names = [m.name for m in MUTATIONS]
    assert len(names) == len(set(names))


@pytest.mark.parametrize("mutation", MUTATIONS, ids=lambda m: m.name)
def test_the_mutation_applies_to_exactly_one_place(mutation: object) -> None:
    path = ROOT / mutation.path  # type: ignore[attr-defined]
    assert path.is_file(), f"{mutation.name}: no file {mutation.path}"  # type: ignore[attr-defined]
    text = path.read_text()
    count = text.count(mutation.old)  # type: ignore[attr-defined]
    assert count == 1, f"{mutation.name}: its text occurs {count} times in {mutation.path}"  # type: ignore[attr-defined]
    assert mutation.new != mutation.old  # type: ignore[attr-defined]
    for first in mutation.first:  # type: ignore[attr-defined]
        assert (ROOT / first).is_file(), f"{mutation.name}: no test file {first}"  # type: ignore[attr-defined]


def test_the_markdown_table_has_one_row_per_mutation() -> None:
    lines = SCRIPT_MODULE.markdown_table().splitlines()
    assert lines[0] == "| mutation | way of being wrong | file |"
    rows = lines[2:]
    assert len(rows) == len(MUTATIONS)
    for row, mutation in zip(rows, MUTATIONS):
        assert row.startswith(f"| `{mutation.name}` | ") and row.endswith(f" | `{mutation.path}` |")
        assert row.count(" | ") == 2  # a | in a description is escaped, not a column of its own
