"""Commands to print in a hint, spelled so that they work from where spacesim is installed.

spacesim is not on a package index and its virtual environment need not be on ``PATH`` (the README
installs it into ``.venv`` and runs ``.venv/bin/spacesim``): a hint that says ``pip install 'spacesim[x]'``
or ``spacesim replay …`` fails there. :func:`pip_install` names the pip of the Python that runs spacesim,
:func:`spacesim_command` the ``spacesim`` that runs now, each as a path relative to the working directory
when it lies below it (``.venv/bin/pip``), else absolute, and just ``spacesim`` where that is what ``PATH``
finds anyway.
"""
from __future__ import annotations

import os
import shlex
import shutil
import sys
from pathlib import Path

__all__ = ["pip_install", "shown_path", "spacesim_command"]


def shown_path(path: str | os.PathLike[str], cwd: str | os.PathLike[str] | None = None) -> str:
    """``path`` as a shell word: relative to ``cwd`` (default: the working directory) when below it.

    >>> shown_path("/srv/app/.venv/bin/pip", cwd="/srv/app"), shown_path("/usr/bin/pip", cwd="/srv/app")
    ('.venv/bin/pip', '/usr/bin/pip')
    >>> shown_path("/home/a b/.venv/bin/pip", cwd="/tmp")
    "'/home/a b/.venv/bin/pip'"
    """
    p = Path(os.path.abspath(path))
    here = Path(os.path.abspath(cwd if cwd is not None else os.getcwd()))
    try:
        text = str(p.relative_to(here))
    except ValueError:
        text = str(p)
    return shlex.quote(text)


def _bin_dir() -> Path:
    return Path(os.path.abspath(sys.executable)).parent  # not resolved: a venv's python is a symlink


def pip_install(*packages: str) -> str:
    """The command that installs ``packages`` into the Python running spacesim: its ``pip`` beside it
    (``.venv/bin/pip install imageio-ffmpeg``), or ``python -m pip`` where there is none."""
    names = " ".join(shlex.quote(p) for p in packages)
    pip = _bin_dir() / "pip"
    if pip.is_file():
        return f"{shown_path(pip)} install {names}"
    return f"{shown_path(sys.executable)} -m pip install {names}"


def spacesim_command() -> str:
    """How to run this spacesim from the working directory: ``spacesim`` when ``PATH`` finds this one,
    else the script beside the interpreter (``.venv/bin/spacesim``), else ``python -m spacesim``."""
    script = _bin_dir() / "spacesim"
    found = shutil.which("spacesim")
    if script.is_file():
        if found is not None and os.path.samefile(found, script):
            return "spacesim"
        return shown_path(script)
    return f"{shown_path(sys.executable)} -m spacesim"
