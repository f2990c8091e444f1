"""The package as shipped: committed reference data, package data, metadata, sdist, build hints.

References: the table in tests/data/README.md (row and column counts and SHA-256 sums of the
files as copied from the toolbox runs), the repository's own LICENSE and scenarios/ (the installed
copies must equal them), and the MIT licence text.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import importlib.resources
import re
import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest

from conftest import REFERENCE_DIR, REPO

DATA_README = REFERENCE_DIR / "README.md"


def _data_table() -> dict[str, tuple[int, int, str]]:
    """file -> (data rows, columns, sha256) from the table at the top of tests/data/README.md."""
    rows = re.findall(r"^\| `([\w.]+\.csv)` \| (\d+) \| (\d+) \| `([0-9a-f]{64})` \|$",
                      DATA_README.read_text(encoding="utf-8"), flags=re.MULTILINE)
    return {name: (int(n_rows), int(n_cols), digest) for name, n_rows, n_cols, digest in rows}


def test_data_readme_lists_every_committed_csv() -> None:
    table = _data_table()
    assert set(table) == {"npsauv_xdot.csv", "npsauv_openloop.csv", "remus100_xdot.csv", "remus100_openloop.csv",
                          "simremus100_euler.csv", "simremus100_quaternion.csv"}
    assert {p.name for p in REFERENCE_DIR.glob("*.csv")} == set(table)


@pytest.mark.parametrize("name", ["npsauv_xdot.csv", "npsauv_openloop.csv", "remus100_xdot.csv",
                                  "remus100_openloop.csv", "simremus100_euler.csv", "simremus100_quaternion.csv"])
def test_committed_data_file_matches_its_readme_entry(name: str) -> None:
    n_rows, n_cols, digest = _data_table()[name]
    raw = (REFERENCE_DIR / name).read_bytes()
    assert hashlib.sha256(raw).hexdigest() == digest, f"{name} differs from the copied original"
    lines = raw.decode("ascii").splitlines()
    header, data = lines[0], lines[1:]
    assert not header[0].isdigit() and not header.startswith("-"), f"{name}: first line is not a header"
    assert len(data) == n_rows
    assert all(len(line.split(",")) == n_cols for line in lines)


def test_no_test_reads_outside_the_repository() -> None:
    # No test reads reference data from a shared folder beside the checkout: a clone has
    # none. (The path is assembled so that this file does not name it.)
    outside = "../" + "shared"
    offenders = [str(p.relative_to(REPO)) for folder in ("tests", "cpp") for p in (REPO / folder).rglob("*")
                 if p.suffix in {".py", ".cpp", ".hpp", ".txt"} and outside in p.read_text(encoding="utf-8")]
    assert offenders == []


def test_installed_package_holds_every_scenario_file() -> None:
    installed = importlib.resources.files("qsscontrol") / "scenarios"
    for name in ("paper.toml", "box.toml"):
        assert (installed / name).is_file(), f"qsscontrol/scenarios/{name} is not in the installed package"
    # Every file of scenarios/ (subfolders included) is installed, byte for byte.
    for source in (REPO / "scenarios").rglob("*.toml"):
        relative = source.relative_to(REPO / "scenarios").parts
        copy = installed.joinpath(*relative)
        assert copy.is_file(), f"scenarios/{'/'.join(relative)} is not installed"
        assert copy.read_bytes() == source.read_bytes(), f"installed scenarios/{'/'.join(relative)} is stale"


def test_metadata_has_the_spdx_licence_and_the_licence_file() -> None:
    meta = importlib.metadata.metadata("qsscontrol")
    assert meta["License-Expression"] == "MIT"
    assert meta.get_all("License-File") == ["LICENSE"]
    assert "License" not in meta  # not the table form
    files = importlib.metadata.distribution("qsscontrol").files or []
    licence = [f for f in files if f.name == "LICENSE"]
    assert len(licence) == 1
    text = licence[0].read_text(encoding="utf-8")
    assert text == (REPO / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License\n\nCopyright (c) 2026 the qsscontrol developers\n")
    assert "Permission is hereby granted, free of charge" in text


def test_metadata_names_authors_urls_classifiers_and_extras() -> None:
    meta = importlib.metadata.metadata("qsscontrol")
    assert meta["Author"] == "the qsscontrol developers"
    urls = dict(entry.split(", ", 1) for entry in meta.get_all("Project-URL"))
    assert urls["Homepage"] == "https://github.com/qsscontrol/qsscontrol"
    assert "Programming Language :: C++" in meta.get_all("Classifier")
    assert set(meta.get_all("Provides-Extra")) >= {"test", "xarray", "fuzz"}
    test_requirements = [r for r in meta.get_all("Requires-Dist") if 'extra == "test"' in r]
    for package in ("pytest", "scipy", "hypothesis", "xarray"):
        assert any(r.startswith(package) for r in test_requirements), f"test extra lacks {package}"


def _tracked_files() -> list[str]:
    if not (REPO / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout: the tracked files are unknown")
    listing = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True)
    return [name for name in listing.stdout.decode().split("\0") if name]


def test_sdist_holds_tracked_files_only_and_all_sources(tmp_path: Path) -> None:
    """An sdist built from a tree with stray files (the README's `mine.toml`, build output)
    contains the LICENSE and every tracked source, and nothing untracked."""
    tracked = _tracked_files()
    tree = tmp_path / "tree"
    for name in tracked:
        if (REPO / name).is_file():  # a tracked file deleted in the work tree is not copied
            (tree / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, tree / name)
    for stray in ("mine.toml", "notes.txt", "build/cp311/CMakeCache.txt", "out/paper/summary.json",
                  "python/qsscontrol/__pycache__/cli.cpython-311.pyc"):
        (tree / stray).parent.mkdir(parents=True, exist_ok=True)
        (tree / stray).write_text("not part of the package\n")
    out = tmp_path / "dist"
    out.mkdir()
    built = subprocess.run([sys.executable, "-c",
                            "import sys; from scikit_build_core.build import build_sdist; build_sdist(sys.argv[1])",
                            str(out)], cwd=tree, capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    (sdist,) = out.glob("qsscontrol-*.tar.gz")
    with tarfile.open(sdist) as archive:
        members = {m.name.split("/", 1)[1] for m in archive.getmembers() if m.isfile()}
    members.discard("PKG-INFO")
    assert members <= set(tracked), f"untracked files in the sdist: {sorted(members - set(tracked))}"
    assert "LICENSE" in members
    shipped = [n for n in tracked if n.split("/")[0] in {"cpp", "bindings", "python", "scenarios", "sweeps", "tests"}
               or n in {"CMakeLists.txt", "pyproject.toml", "README.md"}]
    assert sorted(set(shipped) - members) == []


def test_missing_eigen_stops_the_configure_with_the_debian_package(tmp_path: Path) -> None:
    cmake = shutil.which("cmake", path=str(Path(sys.executable).parent)) or shutil.which("cmake")
    if cmake is None:
        pytest.skip("cmake is not installed")
    result = subprocess.run([cmake, "-S", str(REPO), "-B", str(tmp_path / "build"),
                             "-DQSSCONTROL_BUILD_PYTHON=OFF", "-DQSSCONTROL_BUILD_TESTS=OFF",
                             "-DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON"],
                            capture_output=True, text=True)
    assert result.returncode != 0
    message = " ".join(result.stderr.split())  # CMake wraps long messages
    assert "libeigen3-dev" in message
    assert "apt-get install libeigen3-dev" in message
