"""The eye's adaptation to the brightest star in view — deterministic, per simulation tick (issue 12).

As the camera approaches a star the star's glare grows and the rest of the sky dims, as an eye
adapts: the view's exposure state (``Simulation.view_stops``) gets an *adaptation* term in stops,
which every star shares (``spacesim.photometry``: μ = m − shift, shift ∋ STOP_MAG·stops).

* **Target.** With m_b the apparent magnitude of the brightest star seen from the camera position
  (:func:`brightest_apparent_magnitude`), the target is
  ``−ADAPT_FRACTION·max(0, ADAPT_FROM_MAG − m_b) / STOP_MAG`` stops: nothing from the Solar System
  (Sirius, −1.46, is fainter than ADAPT_FROM_MAG = −2), and for a brighter star the sky dims by
  ADAPT_FRACTION of every magnitude the star gains — so the star itself still brightens by the rest,
  and its glare keeps growing.
* **Dynamics.** The level moves toward the target exponentially (time constant ADAPT_TAU_S), and by
  at most :data:`MAX_FRACTION_PER_FRAME` (10 %) of brightness per frame at 30 fps — ``MAX_STOPS_PER_S``
  stops per simulated second — so nothing jumps from one frame to the next at ≥ 30 fps.
* **Determinism.** :meth:`Adaptation.step` is called once per simulation tick with the tick length; the
  target is re-evaluated every :data:`EVERY_TICKS` ticks (and at the first) from the pose alone — never
  from a clock or a frame count — so a replay reproduces it bit for bit.

The brightest star comes from a small spatial index (:class:`BrightIndex`: stars binned by absolute
magnitude, one k-d tree per bin, exact by bounding), built once per field; issue 14's visibility
octree (``spacesim.visibility``) may later serve the same function.

>>> import numpy as np
>>> from spacesim.stars import single_star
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

from spacesim.photometry import STOP_MAG

if TYPE_CHECKING:
    from spacesim.stars import StarField

__all__ = [
    "ADAPT_FRACTION",
    "ADAPT_FROM_MAG",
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
#: Of every magnitude the brightest star gains beyond ADAPT_FROM_MAG, the sky dims by this fraction.
ADAPT_FRACTION = 0.6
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

    >>> target_stops(-1.46), round(target_stops(-12.0) * STOP_MAG, 6)
    (0.0, -6.0)
    """
    if not math.isfinite(brightest_mag):
        return 0.0
    gain = ADAPT_FROM_MAG - brightest_mag
    return -ADAPT_FRACTION * gain / STOP_MAG if gain > 0.0 else 0.0


class BrightIndex:
    """Finite stars binned by absolute magnitude (1-magnitude bins), a k-d tree per bin; stars at infinity
    reduced to their brightest apparent magnitude. Query cost: a few k-d tree look-ups, no per-star work.
    """

    BIN_MAG = 1.0
    K = 8

    def __init__(self, field: StarField) -> None:
        from scipy.spatial import cKDTree

        inf = np.asarray(field.at_infinity, dtype=bool)
        mags = np.asarray(field.magnitude, dtype=np.float64)
        self.at_infinity_min = float(mags[inf].min()) if inf.any() else math.inf
        fin = np.flatnonzero(~inf)
        self.bins: list[tuple[float, np.ndarray, np.ndarray, object]] = []
        if fin.size:
            m = mags[fin]
            b = np.floor(m / self.BIN_MAG).astype(np.int64)
            for key in np.unique(b):
                sel = fin[b == key]
                pos = np.asarray(field.positions, dtype=np.float64)[sel]
                self.bins.append((float(mags[sel].min()), mags[sel], pos, cKDTree(pos)))
            self.bins.sort(key=lambda t: t[0])

    def brightest(self, position: Sequence[float] | np.ndarray) -> float:
        p = np.asarray(position, dtype=np.float64).reshape(3)
        best = self.at_infinity_min
        for m_min, mags, _pos, tree in self.bins:
            n = len(mags)
            k = min(self.K, n)
            while True:
                dist, idx = tree.query(p, k=k)  # type: ignore[attr-defined]
                dist, idx = np.atleast_1d(dist), np.atleast_1d(idx)
                seen = dist > MIN_SEEN_PC
                if seen.any():
                    m = mags[idx[seen]] + 5.0 * np.log10(dist[seen]) - 5.0
                    best = min(best, float(m.min()))
                if k >= n:
                    break
                # every star beyond the k-th nearest is at least this faint: stop when it cannot win
                far = float(dist[-1])
                if far > MIN_SEEN_PC and m_min + 5.0 * math.log10(far) - 5.0 >= best:
                    break
                k = min(4 * k, n)
        return best


_INDEXES: dict[int, tuple[weakref.ref[StarField], BrightIndex]] = {}


def brightest_apparent_magnitude(field: StarField, position: Sequence[float] | np.ndarray) -> float:
    """The apparent magnitude of the brightest star seen from ``position`` (pc), all directions; +inf for an
    empty field. Exact (bounded search). The index is built on first use per field and kept while the field
    lives."""
    key = id(field)
    entry = _INDEXES.get(key)
    if entry is None or entry[0]() is not field:
        index = BrightIndex(field)
        _INDEXES[key] = (weakref.ref(field, lambda _r, k=key: _INDEXES.pop(k, None)), index)  # type: ignore[misc]
    else:
        index = entry[1]
    return index.brightest(position)


class Adaptation:
    """The adaptation level in stops (≤ 0), advanced once per simulation tick (module docstring)."""

    def __init__(self) -> None:
        self.level = 0.0
        self.target = 0.0
        self._ticks = 0

    def settle(self, field: StarField | None, position: Sequence[float] | np.ndarray) -> float:
        """Jump to the steady state for ``position`` (a still frame: ``spacesim shot``); returns the level."""
        self.target = 0.0 if field is None or len(field) == 0 else target_stops(
            brightest_apparent_magnitude(field, position))
        self.level = self.target
        return self.level

    def step(self, field: StarField | None, position: Sequence[float] | np.ndarray, dt: float) -> None:
        """One tick of ``dt`` seconds: re-evaluate the target every EVERY_TICKS ticks, then move toward it."""
        if self._ticks % EVERY_TICKS == 0:
            p = np.asarray(position, dtype=np.float64)
            if field is not None and len(field) and np.all(np.isfinite(p)):
                self.target = target_stops(brightest_apparent_magnitude(field, p))
        self._ticks += 1
        gap = self.target - self.level
        if gap == 0.0:
            return
        move = gap * -math.expm1(-dt / ADAPT_TAU_S)
        cap = MAX_STOPS_PER_S * dt
        self.level += max(-cap, min(cap, move))
        if abs(self.target - self.level) < 1e-9:
            self.level = self.target
