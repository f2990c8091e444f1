"""Shared test helpers: where the reference data lies."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
# The toolbox reference values are committed with the tests (tests/data/README.md says where
# each file came from), so a clone needs nothing beside it.
REFERENCE_DIR = REPO / "tests" / "data"


@pytest.fixture
def reference_dir() -> Path:
    if not REFERENCE_DIR.is_dir():
        pytest.fail(f"reference data not found at {REFERENCE_DIR} (tests/data of the checkout)")
    return REFERENCE_DIR
