"""Install and run hints name commands that work from where spacesim is installed."""
from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from spacesim.core import hints


def _venv(root: Path, *scripts: str) -> Path:
    bin_dir = root / ".venv" / "bin"
    bin_dir.mkdir(parents=True)
    for name in ("python", *scripts):
        (bin_dir / name).write_text("#!/bin/sh\n")
        (bin_dir / name).chmod(0o755)
    return bin_dir


def test_hints_from_the_clone_of_the_readme(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``python3 -m venv .venv && .venv/bin/pip install .``: the venv is not on PATH, so the hints say
    ``.venv/bin/pip`` and ``.venv/bin/spacesim``; once PATH finds that spacesim, plain ``spacesim``."""
    bin_dir = _venv(tmp_path, "pip", "spacesim")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "executable", str(bin_dir / "python"))
    monkeypatch.setenv("PATH", "/nonexistent")
    assert hints.pip_install("imageio-ffmpeg") == ".venv/bin/pip install imageio-ffmpeg"
    assert hints.spacesim_command() == ".venv/bin/spacesim"
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}/nonexistent")
    assert hints.spacesim_command() == "spacesim"
    sub = tmp_path / "elsewhere"
    sub.mkdir()
    monkeypatch.chdir(sub)  # out of the clone: absolute paths
    monkeypatch.setenv("PATH", "/nonexistent")
    assert hints.pip_install("matplotlib") == f"{bin_dir / 'pip'} install matplotlib"


def test_hints_without_scripts(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    bin_dir = _venv(tmp_path)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "executable", str(bin_dir / "python"))
    assert hints.pip_install("a b") == ".venv/bin/python -m pip install 'a b'"
    assert hints.spacesim_command() == ".venv/bin/python -m spacesim"
