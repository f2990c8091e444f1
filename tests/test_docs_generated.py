"""The documentation's generated files (docs/hooks/generated.py), without building the site:
every file a page links to is in docs/ or declared by a producer, no generated file is in docs/,
the producers' scripts exist, and a producer writes its folder whole and is reused until its
declaration or an input changes."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
HOOK = DOCS / "hooks" / "generated.py"

if not HOOK.is_file():
    pytest.skip("needs the source checkout", allow_module_level=True)

# A Markdown link or image with a relative target: [text](target) or ![text](target "title").
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s#]+)(?:#[^)\s]*)?(?:\s+\"[^\"]*\")?\)")


@pytest.fixture(scope="module")
def hook() -> ModuleType:
    spec = importlib.util.spec_from_file_location("docs_generated_hook", HOOK)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # the dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def _links(text: str) -> list[str]:
    return [target for target in LINK.findall(text) if "://" not in target and not target.startswith("mailto:")]


def test_every_file_a_page_links_to_is_in_docs_or_generated(hook: ModuleType) -> None:
    generated = hook.outputs()
    images = 0
    for page in sorted(DOCS.rglob("*.md")):
        for target in _links(page.read_text(encoding="utf-8")):
            path = (page.parent / target).resolve().relative_to(DOCS).as_posix()
            assert (DOCS / path).is_file() or path in generated, f"{page.name} links to {target}: no such file"
            if path.endswith(".png"):
                assert path in generated, f"{page.name} shows {target}, which no producer writes"
                images += 1
    assert images >= 18  # the pages do show the figures


def test_the_readme_links_only_to_committed_files() -> None:
    # The README is read on the repository's pages too, where the generated files do not exist.
    for target in _links((ROOT / "README.md").read_text(encoding="utf-8")):
        assert (ROOT / target).exists(), f"README.md links to {target}: not in the repository"


def test_no_generated_file_is_in_docs_and_every_producer_runs_repository_code(hook: ModuleType) -> None:
    for docs_path in hook.outputs():
        assert not (DOCS / docs_path).exists(), f"docs/{docs_path} is generated: not a file of docs/"
    for producer in hook.PRODUCERS:
        for command in producer.commands:
            assert command[0].endswith(".py") and (ROOT / command[0]).is_file() or command[:2] == ("-m", "qsscontrol")
        for path in (*hook.INPUTS, *producer.inputs):
            assert (ROOT / path).exists(), (producer.name, path)


def test_mkdocs_runs_the_hook() -> None:
    yaml = pytest.importorskip("yaml")
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    assert config["hooks"] == ["docs/hooks/generated.py"]


def test_a_producer_writes_its_folder_whole_and_is_reused_until_it_changes(hook: ModuleType, tmp_path: Path) -> None:
    pytest.importorskip("mkdocs")
    from mkdocs.exceptions import PluginError

    writes = hook.Producer("demo", (("-c", "open(r'{out}/a.txt', 'w').write('a')"),), {"a.txt": "a.txt"})
    package = hook._package()
    assert not hook.is_fresh(writes, package, tmp_path)
    hook.produce(writes, tmp_path)
    assert (tmp_path / "demo" / "a.txt").read_text() == "a"
    assert hook.is_fresh(writes, package, tmp_path)
    other = hook.Producer("demo", (("-c", "open(r'{out}/a.txt', 'w').write('b')"),), {"a.txt": "a.txt"})
    assert not hook.is_fresh(other, package, tmp_path)  # its command changed

    silent = hook.Producer("demo", (("-c", "pass"),), {"a.txt": "a.txt"})
    with pytest.raises(PluginError, match="demo did not write a.txt"):
        hook.produce(silent, tmp_path)
    failing = hook.Producer("demo", (("-c", "raise SystemExit(3)"),), {"a.txt": "a.txt"})
    with pytest.raises(PluginError, match="exited with status 3"):
        hook.produce(failing, tmp_path)
    assert (tmp_path / "demo" / "a.txt").read_text() == "a"  # the last good run's files stay
