"""The 88 constellations: stick figures between catalogue stars, names with label positions, IAU boundaries.

No GL. The data are the project's compact files ``assets/constellations.tsv`` and
``assets/constellation_bounds.tsv`` (made by ``scripts/make_sky_data.py`` from d3-celestial, BSD-3-Clause;
see ``assets/SKY_SOURCES.md``). A figure is a list of polylines of HIP numbers, so the lines are drawn
in 3-D between the real stars: seen from far from the Sun the figure comes apart. A boundary is a
polygon of J2000 directions (on the sky, at infinity).

>>> cons = load_constellations()
>>> len(cons), cons["Ori"].name, len(cons["Ori"].figure) > 0
(88, 'Orion', True)
"""
from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from spacesim.core import resources

if TYPE_CHECKING:
    from spacesim.sky.stars import StarField

__all__ = ["Constellation", "boundary_arcs", "figure_segments", "hip_indices", "load_boundaries", "load_constellations",
           ]


@dataclass(frozen=True)
class Constellation:
    id: str  # IAU three-letter abbreviation
    name: str
    label_ra: float  # degrees, J2000: where its name is written (as seen from the Sun)
    label_dec: float
    rank: int  # 1 = most prominent … 3
    figure: tuple[tuple[int, ...], ...]  # polylines of HIP numbers


def _rows(name: str) -> list[list[str]]:
    lines = resources.read_text("assets", name).splitlines()
    rows = [ln.split("\t") for ln in lines if ln and not ln.startswith("#")]
    return rows[1:]  # the header row


@lru_cache(maxsize=1)
def load_constellations() -> dict[str, Constellation]:
    """Every constellation by its IAU id, in the file's (alphabetical) order."""
    out = {}
    for cid, name, ra, dec, rank, figure in _rows("constellations.tsv"):
        polys = tuple(tuple(int(h) for h in poly.split("-")) for poly in figure.split(";") if poly)
        out[cid] = Constellation(cid, name, float(ra), float(dec), int(rank), polys)
    return out


@lru_cache(maxsize=1)
def boundary_arcs() -> tuple[np.ndarray, np.ndarray]:
    """Every boundary edge sampled at most ``skylayout.ARC_STEP_DEG`` apart, as (start, end) world unit
    vectors — computed once per process."""
    from spacesim.sky.layout import densify

    polys = [densify(poly) for _, poly in load_boundaries()]
    return np.vstack([p[:-1] for p in polys]), np.vstack([p[1:] for p in polys])


@lru_cache(maxsize=1)
def load_boundaries() -> tuple[tuple[str, np.ndarray], ...]:
    """(id, (k, 2) RA/Dec degrees) for each boundary polygon (Serpens has two), closed (last = first)."""
    out = []
    for cid, poly in _rows("constellation_bounds.tsv"):
        pts = np.array([[float(v) for v in p.split(",")] for p in poly.split()], dtype=np.float64)
        if not np.array_equal(pts[0], pts[-1]):
            pts = np.vstack([pts, pts[:1]])
        out.append((cid, pts))
    return tuple(out)


def hip_indices(field: StarField, hips: Sequence[int] | np.ndarray) -> np.ndarray:
    """Field index of each catalogue number in ``hips`` (−1 where the field lacks it): one vectorised
    lookup (``searchsorted`` over the field's HIP numbers), not a dict over 118k stars.

    >>> from spacesim.sky.stars import StarField
    >>> f = StarField(np.zeros((3, 3)), np.zeros(3, bool), np.zeros(3, np.float32), np.zeros((3, 3), np.float32),
    ...               np.array([0, 7, 3], np.int32), "test")
    >>> hip_indices(f, [3, 7, 5, 0]).tolist()
    [2, 1, -1, -1]
    """
    field_hips = np.asarray(field.hip)
    want = np.asarray(hips, dtype=np.int64).reshape(-1)
    if len(field_hips) < 2 or bool(np.all(field_hips[1:] >= field_hips[:-1])):  # the real sky: already sorted
        order = np.arange(len(field_hips))
        sorted_hips = field_hips
    else:
        order = np.argsort(field_hips, kind="stable")
        sorted_hips = field_hips[order]
    pos = np.clip(np.searchsorted(sorted_hips, want), 0, max(0, len(sorted_hips) - 1))
    if len(sorted_hips) == 0:
        return np.full(len(want), -1, dtype=np.int64)
    found = (sorted_hips[pos] == want) & (want > 0)
    return np.where(found, order[pos], -1).astype(np.int64)


def figure_segments(field: StarField, constellations: dict[str, Constellation] | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a, b, owner): field indices of both ends of every figure segment whose stars the field holds,
    and the index (in ``constellations`` order) of the constellation it belongs to."""
    cons = load_constellations() if constellations is None else constellations
    h1: list[int] = []
    h2: list[int] = []
    owner: list[int] = []
    for k, con in enumerate(cons.values()):
        for poly in con.figure:
            for x, y in itertools.pairwise(poly):
                if x != y:
                    h1.append(x)
                    h2.append(y)
                    owner.append(k)
    a, b = hip_indices(field, h1), hip_indices(field, h2)
    ok = (a >= 0) & (b >= 0)
    return a[ok], b[ok], np.array(owner, dtype=np.int64)[ok]
