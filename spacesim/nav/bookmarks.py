"""Bookmarks: nine saved poses (Ctrl+1…9 saves, 1…9 returns), kept in the user data directory. No GL.

The file is ``paths.data_dir() / "bookmarks.json"``: ``{"version": 1, "slots": {"3": {"position": [x, y, z],
"orientation": [a, b, c, d], "fov": 60.0}}}``, written atomically on every save. A missing file is no
bookmarks; a file that cannot be read or parsed is reported once (:attr:`Bookmarks.problem`) and treated
as empty, and the next save replaces it — a bad bookmarks file never stops the flight.

Recalling a bookmark changes the flight, so the window hands the pose to the simulation
(``Simulation.set_pose``), which records it as a ``pose`` event: a replay needs no bookmarks file.

>>> import tempfile, pathlib
>>> b = Bookmarks(pathlib.Path(tempfile.mkdtemp()) / "bookmarks.json")
>>> b.save(3, (1.0, 2.0, 3.0), (1.0, 0.0, 0.0, 0.0), 45.0)
>>> Bookmarks(b.path).get(3)
Bookmark(position=(1.0, 2.0, 3.0), orientation=(1.0, 0.0, 0.0, 0.0), fov=45.0)
"""
from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from spacesim.core import paths
from spacesim.core.vocabulary import LIMITS

__all__ = ["SLOTS", "Bookmark", "Bookmarks", "default_path"]

SLOTS = range(1, 10)
VERSION = 1


@dataclass(frozen=True)
class Bookmark:
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]  # scalar first
    fov: float | None = None


def default_path() -> Path:
    return paths.data_dir() / "bookmarks.json"


def _finite(v: object, n: int) -> bool:
    return (isinstance(v, list) and len(v) == n
            and all(isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x) for x in v))


class Bookmarks:
    def __init__(self, path: str | os.PathLike[str] | None = None) -> None:
        self.path = Path(path) if path is not None else default_path()
        self.problem: str | None = None
        self._slots: dict[int, Bookmark] = {}
        self._load()

    def _load(self) -> None:
        try:
            raw = self.path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return
        except (OSError, UnicodeDecodeError) as e:
            self.problem = f"cannot read bookmarks {self.path}: {e}"
            return
        try:
            data = json.loads(raw)
            slots = data["slots"] if isinstance(data, dict) and data.get("version") == VERSION else None
            if not isinstance(slots, dict):
                raise ValueError("not a version-1 bookmarks file")
            for key, b in slots.items():
                k = int(key)
                if k not in SLOTS or not isinstance(b, dict):
                    raise ValueError(f"bad slot {key!r}")
                if not _finite(b.get("position"), 3) or not _finite(b.get("orientation"), 4):
                    raise ValueError(f"slot {k}: position and orientation must be finite numbers")
                if not any(b["orientation"]):
                    raise ValueError(f"slot {k}: zero quaternion")
                fov = b.get("fov")
                if fov is not None and not (isinstance(fov, int | float) and LIMITS["fov"].contains(fov)):
                    raise ValueError(f"slot {k}: bad fov {fov!r}")
                self._slots[k] = Bookmark(tuple(float(v) for v in b["position"]),  # type: ignore[arg-type]
                                          tuple(float(v) for v in b["orientation"]),  # type: ignore[arg-type]
                                          None if fov is None else float(fov))
        except (ValueError, KeyError, TypeError) as e:
            self._slots = {}
            self.problem = f"bookmarks {self.path} ignored ({e})"

    def get(self, slot: int) -> Bookmark | None:
        return self._slots.get(slot)

    def __contains__(self, slot: int) -> bool:
        return slot in self._slots

    def save(self, slot: int, position: Sequence[float], orientation: Sequence[float],
             fov: float | None = None) -> None:
        """Store a pose in ``slot`` (1…9) and write the file atomically (``UsageError`` if it cannot)."""
        if slot not in SLOTS:
            raise ValueError(f"bookmark slot must be 1..9, got {slot}")
        b = Bookmark(tuple(float(v) for v in position), tuple(float(v) for v in orientation),  # type: ignore[arg-type]
                     None if fov is None else float(fov))
        if not (_finite(list(b.position), 3) and _finite(list(b.orientation), 4)):
            raise ValueError("a bookmark needs a finite pose")
        self._slots[slot] = b
        data = {"version": VERSION, "slots": {
            str(k): {"position": list(v.position), "orientation": list(v.orientation),
                     **({"fov": v.fov} if v.fov is not None else {})}
            for k, v in sorted(self._slots.items())}}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with paths.atomic_write(self.path, "w") as f:
            json.dump(data, f, indent=1)
        self.problem = None
