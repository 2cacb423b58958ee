"""One way to find the shaders and assets, from the source tree and from an installed wheel.

In the source tree they live beside the package (``shaders/``, ``assets/``); the wheel carries them
inside it (``spacesim/shaders``, ``spacesim/assets``, see pyproject's force-include).

>>> resource_path("shaders").is_dir()
True
"""
from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parents[1]  # spacesim/
_KINDS = ("shaders", "assets")


def resource_path(kind: str, name: str = "") -> Path:
    """Path of ``name`` under ``shaders`` or ``assets``; raises ``FileNotFoundError`` when absent."""
    if kind not in _KINDS:
        raise ValueError(f"unknown resource kind {kind!r}; valid: {', '.join(_KINDS)}")
    for base in (_PACKAGE / kind, _PACKAGE.parent / kind):  # installed wheel, then source tree
        path = base / name if name else base
        if path.exists():
            return path
    raise FileNotFoundError(f"spacesim resource {kind}/{name} not found (broken installation?)")


def read_text(kind: str, name: str) -> str:
    return resource_path(kind, name).read_text(encoding="utf-8")
