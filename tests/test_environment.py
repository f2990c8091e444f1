"""The committed lock (requirements/*.txt) is the environment the Makefile builds, and it fits pyproject.toml."""

from __future__ import annotations

import re
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REQUIREMENTS = ROOT / "requirements"
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;#]+)")

if not (REQUIREMENTS / "requirements-test.txt").is_file():
    pytest.skip("needs the source checkout (requirements/)", allow_module_level=True)

from packaging.requirements import Requirement  # noqa: E402  (after the skip: packaging is a build tool)
from packaging.utils import canonicalize_name  # noqa: E402
from packaging.version import Version  # noqa: E402


def pins(path: Path) -> dict[str, str]:
    """Name (canonical) -> exact version of every line `name==version` of a lock file."""
    found: dict[str, str] = {}
    for line in path.read_text().splitlines():
        match = PIN.match(line.strip())
        if match:
            found[canonicalize_name(match.group(1))] = match.group(2)
    return found


def test_pins_parses_a_lock_line_and_ignores_comments(tmp_path: Path) -> None:
    lock = "# header\nNumPy==2.4.6\n    # via pandas\nscikit_build_core==1.2.1 ; python_version >= '3.11'\n"
    path = tmp_path / "lock.txt"
    path.write_text(lock)
    assert pins(path) == {"numpy": "2.4.6", "scikit-build-core": "1.2.1"}


def test_the_test_lock_holds_the_build_lock() -> None:
    build, test = pins(REQUIREMENTS / "requirements-build.txt"), pins(REQUIREMENTS / "requirements-test.txt")
    assert build, "requirements/requirements-build.txt pins nothing"
    differing = {name: (version, test.get(name)) for name, version in build.items() if test.get(name) != version}
    assert not differing, f"requirements-build.txt and requirements-test.txt disagree (build, test): {differing}; run `make lock`"


def test_every_requirement_of_pyproject_is_locked_inside_its_range() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    wanted = [
        *project["build-system"]["requires"],
        *project["project"]["dependencies"],
        *project["project"]["optional-dependencies"]["test"],
        *project["project"]["optional-dependencies"]["docs"],
    ]
    locked = pins(REQUIREMENTS / "requirements-test.txt")
    problems = []
    for text in wanted:
        requirement = Requirement(text)
        name = canonicalize_name(requirement.name)
        if name not in locked:
            problems.append(f"{text}: not in requirements/requirements-test.txt")
        elif not requirement.specifier.contains(Version(locked[name]), prereleases=True):
            problems.append(f"{text}: locked at {locked[name]}")
    assert not problems, "; ".join(problems) + " (run `make lock`)"


def test_the_makefile_venv_has_exactly_the_locked_versions() -> None:
    venv = (ROOT / ".venv").resolve()
    if Path(sys.prefix).resolve() != venv:
        pytest.skip(f"runs in the Makefile's locked venv ({venv}), not in {sys.prefix}")
    locked = pins(REQUIREMENTS / "requirements-test.txt")
    installed = {
        canonicalize_name(dist.metadata["Name"]): dist.version
        for dist in metadata.distributions()
        if canonicalize_name(dist.metadata["Name"]) != "qsscontrol"
    }
    wrong = {name: (installed.get(name), version) for name, version in locked.items() if installed.get(name) != version}
    extra = sorted(set(installed) - set(locked))
    assert not wrong, f"installed vs locked: {wrong}"
    assert not extra, f"installed but not in requirements/requirements-test.txt: {extra}"
