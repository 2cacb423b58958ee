"""The code says what it does, not how it came to be: no file of the project names an issue number, cites a
design document by section number (docs/design.md is cited by section *name*), or points at a folder outside
the repository. The tutorial's own sections ("§2.2.3") are cited freely.
"""
from __future__ import annotations

import fnmatch
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: where the rule holds, and the kinds of file it reads
TREES = ("spacesim", "tests", "docs", "shaders", "scripts", "benchmarks")
TOP_FILES = ("README.md", "pyproject.toml")
SUFFIXES = {".py", ".md", ".vert", ".frag", ".glsl", ".sh", ".toml"}
#: files still being rewritten elsewhere while this test was written; empty this tuple once they are merged
NOT_YET: tuple[str, ...] = ()
HISTORY = {
    "an issue number": re.compile(r"\bissues? #?[0-9]+\b", re.IGNORECASE),
    "a design section number": re.compile(r"\bdesign §\s*[0-9]", re.IGNORECASE),
    "a folder outside the repository": re.compile(r"(?<![\w.-])shared[/]"),
}


def _files() -> list[str]:
    out = [name for name in TOP_FILES if (ROOT / name).is_file()]
    for tree in TREES:
        for p in sorted((ROOT / tree).rglob("*")):
            if p.is_file() and p.suffix in SUFFIXES and "__pycache__" not in p.parts:
                out.append(p.relative_to(ROOT).as_posix())
    return [f for f in out if not any(fnmatch.fnmatch(f, pattern) for pattern in NOT_YET)]


def test_the_rule_reads_the_project() -> None:
    files = _files()
    assert {"README.md", "docs/design.md", "spacesim/seed/camera.py", "tests/test_layers.py"} <= set(files)
    assert len(files) > 80


def test_the_patterns_catch_what_they_are_for() -> None:
    # the examples are built from parts, so that this file does not match its own patterns
    caught = [kind for kind, rx in HISTORY.items()
              for text in (f"as in Issue {12},", f"(design §{4})", f"see ../{'shared'}/notes/x.md")
              if rx.search(text)]
    assert sorted(caught) == sorted(HISTORY)
    clean = 'the tutorial\'s §2.2.3; docs/design.md, "Flight files"; issue_us; shared_floor_path'
    assert [k for k, rx in HISTORY.items() if rx.search(clean)] == []


@pytest.mark.parametrize("path", _files())
def test_no_history_in(path: str) -> None:
    text = (ROOT / path).read_text(encoding="utf-8")
    found = [f"{path}:{text.count(chr(10), 0, m.start()) + 1}: {kind} ({m.group(0)!r})"
             for kind, rx in HISTORY.items() for m in rx.finditer(text)]
    assert not found, "\n".join(found)
