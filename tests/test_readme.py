"""The README is short, its Python example runs as written, and the commands it names exist."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

if not README.is_file():
    pytest.skip("needs the source checkout", allow_module_level=True)


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_is_at_most_200_lines_and_opens_with_the_two_commands() -> None:
    text = README.read_text()
    assert len(text.splitlines()) <= 200
    first = blocks("sh")[0].splitlines()
    assert [line.split("#")[0].strip() for line in first] == ["make demo", "make test"]


def test_the_python_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("osqp")  # the comparison's MPC; the example compares odc, pid and smc only
    monkeypatch.chdir(tmp_path)
    (example,) = blocks("python")
    namespace: dict[str, object] = {}
    exec(compile(example, "README.md", "exec"), namespace)
    res = namespace["res"]
    assert res.t.size > 1  # type: ignore[attr-defined]
    cmp = namespace["cmp"]
    assert cmp is not None


def test_every_make_target_the_readme_names_exists() -> None:
    named = set(re.findall(r"^make ([a-z-]+)", "\n".join(blocks("sh")), flags=re.M))
    named |= {word for line in blocks("sh") for word in re.findall(r"make clean ([a-z-]+)", line)}
    done = subprocess.run(["make", "-n", "-p", "-f", "Makefile", "--no-builtin-rules", "help-nothing"],
                          cwd=ROOT, capture_output=True, text=True)
    targets = set(re.findall(r"^([a-z][a-z-]*):", done.stdout, flags=re.M))
    assert named and named <= targets, f"not Makefile targets: {sorted(named - targets)}"
