"""The committed stubs describe the compiled module: same public names, py.typed shipped."""

from __future__ import annotations

import ast
from pathlib import Path

import qsscontrol
from qsscontrol import _core


def test_stub_lists_every_public_name_of_the_core() -> None:
    stub = Path(qsscontrol.__file__).with_name("_core.pyi")
    tree = ast.parse(stub.read_text())
    declared = {node.name for node in tree.body if isinstance(node, (ast.ClassDef, ast.FunctionDef))}
    public = {name for name in dir(_core) if not name.startswith("_")}
    assert public == declared, "regenerate python/qsscontrol/_core.pyi with scripts/generate-stubs.sh"
    assert Path(qsscontrol.__file__).with_name("py.typed").exists()


def test_the_package_type_checks_with_mypy() -> None:
    # The one type checker, configured in pyproject.toml ([tool.mypy]); about 15 s of CPU from
    # a cold cache. Skipped where mypy is not installed (it is in the test extras).
    import subprocess
    import sys

    import pytest

    pytest.importorskip("mypy")
    root = Path(__file__).resolve().parents[1]
    if not (root / "python" / "qsscontrol").is_dir():
        pytest.skip("needs the source checkout")
    done = subprocess.run([sys.executable, "-m", "mypy", "--no-error-summary"], cwd=root, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
