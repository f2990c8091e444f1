"""The package's layers hold: `lint-imports` keeps the contracts of pyproject.toml
([tool.importlinter]), and no module reaches the package root for anything but `_core` (the
contracts ignore the root's own imports, which are its lazy public names, not a layer's)."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

import qsscontrol

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path(qsscontrol.__file__).parent


def _lint_imports() -> list[str]:
    """The command that runs import-linter with this interpreter's packages. The console script
    where pip put it; else its entry point (`python -m importlinter.cli` runs nothing: the module
    has no main guard)."""
    script = Path(sys.executable).with_name("lint-imports")
    if script.is_file():
        return [str(script)]
    return [sys.executable, "-c", "import sys; from importlinter.cli import lint_imports_command; "
                                  "sys.exit(lint_imports_command())"]


def test_the_layers_contract_is_kept() -> None:
    try:
        import importlinter  # noqa: F401
    except ImportError:
        pytest.skip("needs import-linter, in the test extra: pip install 'qsscontrol[test]'")
    if not (ROOT / "python" / "qsscontrol").is_dir():
        pytest.skip("needs the source checkout (pyproject.toml holds the contracts)")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(PACKAGE.parent), os.environ.get("PYTHONPATH")])))
    done = subprocess.run([*_lint_imports(), "--no-cache"], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 broken" in done.stdout, done.stdout


def _root_imports(path: Path) -> list[tuple[int, str]]:
    """(line, name) of every name a module imports from the package root."""
    module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    package = module.rpartition(".")[0] if path.name != "__init__.py" else module.removesuffix(".__init__")
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target == "qsscontrol":
                found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names if alias.name == "qsscontrol"]
    return found


def _is_submodule(name: str) -> bool:
    return (PACKAGE / f"{name}.py").is_file() or (PACKAGE / name / "__init__.py").is_file()


def test_modules_take_only_the_core_from_the_package_root() -> None:
    # A name from the root (`from qsscontrol import Scenario`) would import whatever layer
    # defines it, past the contracts, which ignore the root's imports. A submodule
    # (`from .. import runner`) is an import of that module, which the contracts see.
    offending = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path == PACKAGE / "__init__.py":
            continue
        for line, name in _root_imports(path):
            if name != "_core" and not _is_submodule(name):
                offending.append(f"{path.relative_to(PACKAGE)}:{line}: {name}")
    assert offending == [], offending
