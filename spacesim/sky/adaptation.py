"""The eye's adaptation to the brightest star in view — deterministic, per simulation tick.

As the camera approaches a star the star's glare grows and the rest of the sky dims, as an eye
adapts: the view's exposure state (``Simulation.view_stops``) gets an *adaptation* term in stops,
which every star shares (``spacesim.sky.photometry``: μ = m − shift, shift ∋ STOP_MAG·stops).

* **Target.** With m_b the apparent magnitude of the brightest star seen from the camera position
  (:func:`brightest_apparent_magnitude`), the target is
  ``−min(ADAPT_MAX_MAG, ADAPT_FRACTION·max(0, ADAPT_FROM_MAG − m_b)) / STOP_MAG`` stops: nothing from
  the Solar System (Sirius, −1.46, is fainter than ADAPT_FROM_MAG = −2), and for a brighter star the sky
  dims by ADAPT_FRACTION (½) of every magnitude the star gains, by at most 4 magnitudes — so the star
  itself still brightens by the rest, its glare keeps growing, and the brightest stars stay in view.
* **Dynamics.** The level moves toward the target exponentially (time constant ADAPT_TAU_S), and by
  at most :data:`MAX_FRACTION_PER_FRAME` (10 %) of brightness per frame at 30 fps — ``MAX_STOPS_PER_S``
  stops per simulated second — so nothing jumps from one frame to the next at ≥ 30 fps.
* **Determinism.** :meth:`Adaptation.step` is called once per simulation tick with the tick length; the
  target is re-evaluated every :data:`EVERY_TICKS` ticks (and at the first) from the pose alone — never
  from a clock or a frame count — so a replay reproduces it bit for bit.

The brightest star comes from a small spatial index (:class:`BrightIndex`: the most luminous stars always,
the rest through a uniform grid within the distance where they could still win; exact, numpy only),
built once per field; the visibility octree (``spacesim.sky.visibility``) could serve the same function.

>>> import numpy as np
>>> from spacesim.sky.stars import single_star
>>> f = single_star((0.0, 0.0, 10.0), 1.0, at_infinity=False)     # M = 1 at 10 pc: m = 1
>>> round(brightest_apparent_magnitude(f, np.zeros(3)), 6), round(brightest_apparent_magnitude(f, (0, 0, 9.0)), 3)
(1.0, -4.0)
>>> a = Adaptation()
>>> for _ in range(120 * 20): a.step(f, (0.0, 0.0, 9.9), 1 / 120)   # 0.1 pc away: m = −9
>>> round(a.level, 3) == round(target_stops(-9.0), 3)
True
"""
from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from spacesim.seed.coords import apparent_magnitude
from spacesim.sky.photometry import STOP_MAG
from spacesim.sky.visibility import range_indices

if TYPE_CHECKING:
    from spacesim.sky.stars import StarField

__all__ = [
    "ADAPT_FRACTION",
    "ADAPT_FROM_MAG",
    "ADAPT_MAX_MAG",
    "EVERY_TICKS",
    "MAX_FRACTION_PER_FRAME",
    "MAX_STOPS_PER_S",
    "Adaptation",
    "BrightIndex",
    "brightest_apparent_magnitude",
    "target_stops",
]

#: Adaptation starts for a star brighter than this apparent magnitude (Sirius −1.46 is not).
ADAPT_FROM_MAG = -2.0
#: Of every magnitude the brightest star gains beyond ADAPT_FROM_MAG, the sky dims by this fraction ...
ADAPT_FRACTION = 0.5
#: ... by at most this many magnitudes: beside a star the brightest constellations stay (an eye beside the
#: Sun sees none; a flight demo that goes black is no use).
ADAPT_MAX_MAG = 4.0
#: Time constant of the approach to the target (simulated seconds).
ADAPT_TAU_S = 0.5
#: At most this fraction of brightness change per frame at 30 frames per second ...
MAX_FRACTION_PER_FRAME = 0.10
#: ... i.e. this many stops per simulated second.
MAX_STOPS_PER_S = 30.0 * math.log2(1.0 + MAX_FRACTION_PER_FRAME)
#: The target is re-evaluated every this many ticks (10 Hz at 120 Hz ticks).
EVERY_TICKS = 12
#: A star closer than this (pc) to the camera has no direction: the renderer cannot draw it, so it is
#: not "seen" (the camera at the Sun's centre, the start pose).
MIN_SEEN_PC = 1e-9


def target_stops(brightest_mag: float) -> float:
    """The adaptation level (stops, ≤ 0) the eye settles at with the brightest star at ``brightest_mag``.

    >>> target_stops(-1.46), round(target_stops(-6.0) * STOP_MAG, 6), round(target_stops(-30.0) * STOP_MAG, 6)
    (0.0, -2.0, -4.0)
    """
    if not math.isfinite(brightest_mag):
        return 0.0
    gain = ADAPT_FROM_MAG - brightest_mag
    return -min(ADAPT_MAX_MAG, ADAPT_FRACTION * gain) / STOP_MAG if gain > 0.0 else 0.0


class BrightIndex:
    """A small index for the brightest apparent magnitude (numpy only: a still frame imports no scipy).

    * the LUMINOUS most luminous finite stars (brightest absolute magnitude) are evaluated exactly, always;
    * every other finite star is at least M_rest (the brightest absolute magnitude among them), so it can beat
      the best m* so far only closer than ``R = 10^((m* − M_rest + 5)/5)``: those are found through a uniform
      grid of CELL_PC cells (sorted int64 cell keys, one ``searchsorted`` over the cells of the cube around
      the camera) and evaluated exactly. Only when that cube would hold more than MAX_CELLS cells (far from
      every star) are the rest evaluated directly;
    * stars at infinity are reduced to their brightest apparent magnitude.
    Exact: the same minimum as evaluating every star, by the same formula.
    """

    LUMINOUS = 4096
    CELL_PC = 16.0
    MAX_CELLS = 4096
    _SPAN = 1 << 20  # cell coordinates are offset into [0, 2^20) per axis for one int64 key

    def __init__(self, field: StarField) -> None:
        inf = np.asarray(field.at_infinity, dtype=bool)
        mags = np.asarray(field.magnitude, dtype=np.float64)
        self.at_infinity_min = float(mags[inf].min()) if inf.any() else math.inf
        fin = np.flatnonzero(~inf)
        pos = np.asarray(field.positions, dtype=np.float64)[fin]
        m = mags[fin]
        by_m = np.argsort(m, kind="stable")
        top, rest = by_m[: self.LUMINOUS], by_m[self.LUMINOUS:]
        self.top_pos, self.top_mag = pos[top], m[top]
        self.rest_min = float(m[rest].min()) if rest.size else math.inf
        cell = np.floor(pos[rest] / self.CELL_PC).astype(np.int64)
        keys = self._key(cell)
        order = np.argsort(keys, kind="stable")
        self.rest_pos, self.rest_mag, keys = pos[rest][order], m[rest][order], keys[order]
        self.cells, first = np.unique(keys, return_index=True)
        self.start = np.concatenate([first, [len(keys)]]).astype(np.int64)
        # the rest again, by distance from the origin: far from every star the grid's cube is too large, and the
        # stars that can win lie in a shell around the camera's distance from the origin
        by_r = np.argsort(np.sqrt((self.rest_pos ** 2).sum(axis=1)), kind="stable")
        self.shell_pos, self.shell_mag = self.rest_pos[by_r], self.rest_mag[by_r]
        self.shell_r = np.sqrt((self.shell_pos ** 2).sum(axis=1))

    def _key(self, cell: np.ndarray) -> np.ndarray:
        c = np.clip(cell + self._SPAN // 2, 0, self._SPAN - 1)
        return np.asarray((c[..., 0] * self._SPAN + c[..., 1]) * self._SPAN + c[..., 2])

    @staticmethod
    def _eval(pos: np.ndarray, mag: np.ndarray, p: np.ndarray, best: float) -> float:
        if not len(mag):
            return best
        d = np.sqrt(((pos - p) ** 2).sum(axis=1))
        seen = d > MIN_SEEN_PC
        if seen.any():
            best = min(best, float(apparent_magnitude(mag[seen], d[seen]).min()))
        return best

    def _eval_shell(self, p: np.ndarray, best: float, reach: float) -> float:
        """The rest's stars whose distance r from the origin is within ``reach`` of the camera's ``|p|``
        (a star can be no nearer than ``| |p| − r |``; a relative margin of 1e-9 covers the rounding of
        both), evaluated exactly: those beyond cannot beat ``best``."""
        pr = math.sqrt(float(p @ p))
        slack = 1e-9 * (pr + reach) + 1e-9
        a = int(np.searchsorted(self.shell_r, pr - reach - slack, side="left"))
        b = int(np.searchsorted(self.shell_r, pr + reach + slack, side="right"))
        return self._eval(self.shell_pos[a:b], self.shell_mag[a:b], p, best)

    def brightest(self, position: Sequence[float] | np.ndarray) -> float:
        p = np.asarray(position, dtype=np.float64).reshape(3)
        best = self._eval(self.top_pos, self.top_mag, p, self.at_infinity_min)
        if not len(self.rest_mag):
            return best
        if not math.isfinite(best):
            return self._eval(self.rest_pos, self.rest_mag, p, best)
        reach = 10.0 ** ((best - self.rest_min + 5.0) / 5.0)  # nothing of the rest beyond this can win
        lo = np.floor((p - reach) / self.CELL_PC).astype(np.int64)
        hi = np.floor((p + reach) / self.CELL_PC).astype(np.int64)
        n = hi - lo + 1
        if int(n.prod()) > self.MAX_CELLS:
            return self._eval_shell(p, best, reach)
        grid = np.stack(np.meshgrid(*(np.arange(a, b + 1) for a, b in zip(lo, hi, strict=True)),
                                    indexing="ij"), axis=-1).reshape(-1, 3)
        want = self._key(grid)
        at = np.searchsorted(self.cells, want)
        at = at[(at < len(self.cells)) & (self.cells[np.minimum(at, len(self.cells) - 1)] == want)]
        if at.size:  # the stars of those cells: concatenated ranges start[c] … start[c + 1]
            idx = range_indices(self.start[at], self.start[at + 1] - self.start[at])
            best = self._eval(self.rest_pos[idx], self.rest_mag[idx], p, best)
        return best


_INDEXES: dict[int, tuple[weakref.ref[StarField], BrightIndex]] = {}


_ASKED: dict[int, weakref.ref[StarField]] = {}


def brightest_apparent_magnitude(field: StarField, position: Sequence[float] | np.ndarray) -> float:
    """The apparent magnitude of the brightest star seen from ``position`` (pc), all directions; +inf for an
    empty field. Exact. The first question about a field is answered directly (one vectorised pass: a still
    frame needs no index); from the second on, a :class:`BrightIndex` built once and kept while the field
    lives answers (same formula per star, so the same value either way)."""
    key = id(field)
    entry = _INDEXES.get(key)
    if entry is not None and entry[0]() is field:
        return entry[1].brightest(position)
    asked = _ASKED.get(key)
    if asked is None or asked() is not field:
        _ASKED[key] = weakref.ref(field, lambda _r, k=key: _ASKED.pop(k, None))  # type: ignore[misc]
        return _brute(field, np.asarray(position, dtype=np.float64).reshape(3))
    index = BrightIndex(field)
    _INDEXES[key] = (weakref.ref(field, lambda _r, k=key: _INDEXES.pop(k, None)), index)  # type: ignore[misc]
    return index.brightest(position)


def _brute(field: StarField, p: np.ndarray) -> float:
    inf = np.asarray(field.at_infinity, dtype=bool)
    mags = np.asarray(field.magnitude, dtype=np.float64)
    best = float(mags[inf].min()) if inf.any() else math.inf
    return BrightIndex._eval(np.asarray(field.positions, dtype=np.float64)[~inf], mags[~inf], p, best)


class Adaptation:
    """The adaptation level in stops (≤ 0), advanced once per simulation tick (module docstring)."""

    def __init__(self) -> None:
        self.level = 0.0
        self.target = 0.0
        self._ticks = 0
        #: the field and position (bytes) the target was last evaluated for: an unmoved camera keeps it
        self._asked: tuple[StarField, bytes] | None = None

    def settle(self, field: StarField | None, position: Sequence[float] | np.ndarray) -> float:
        """Jump to the steady state for ``position`` (a still frame: ``spacesim shot``); returns the level."""
        self.target = 0.0 if field is None or len(field) == 0 else target_stops(
            brightest_apparent_magnitude(field, position))
        self.level = self.target
        self._asked = None  # (a target :meth:`step` did not evaluate)
        return self.level

    def step(self, field: StarField | None, position: Sequence[float] | np.ndarray, dt: float) -> None:
        """One tick of ``dt`` seconds: re-evaluate the target every EVERY_TICKS ticks, then move toward it.
        The target depends on the field and the position alone: at the position it was last evaluated at, in the
        same field, it is kept, not searched for again (the same value)."""
        if self._ticks % EVERY_TICKS == 0:
            p = np.asarray(position, dtype=np.float64).reshape(3)
            if field is not None and len(field) and np.all(np.isfinite(p)):
                key = p.tobytes()
                asked = self._asked
                if asked is None or asked[0] is not field or asked[1] != key:
                    self.target = target_stops(brightest_apparent_magnitude(field, p))
                    self._asked = (field, key)
        self._ticks += 1
        gap = self.target - self.level
        if gap == 0.0:
            return
        move = gap * -math.expm1(-dt / ADAPT_TAU_S)
        cap = MAX_STOPS_PER_S * dt
        self.level += max(-cap, min(cap, move))
        if abs(self.target - self.level) < 1e-9:
            self.level = self.target
