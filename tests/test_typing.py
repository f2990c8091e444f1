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
