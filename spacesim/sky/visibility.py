"""Which stars can light a pixel: a visibility index over a :class:`~spacesim.sky.stars.StarField` (GL-free).

The renderer uploads the stars once, in the index's order (:attr:`VisibilityIndex.order`), so that every
**cell** of the index owns one contiguous range of the buffer, its stars sorted from bright to faint.
A frame then draws, per cell that can be seen, the prefix of its range that is brighter than the
limit — a handful of (first, count) ranges submitted in one multi-draw call — instead of every star.
Per frame the work is a few vectorised numpy operations per *cell* (and per octree level), never per
star, and the result is cached across frames while the view stays inside a widened region
(:class:`Culler`).

Two kinds of cell:

* **Sky zones** for stars at infinity (their apparent magnitude is fixed): a cube-sphere grid,
  ``6 × ZONE_SIDE²`` zones (faces of the cube x, −x, y, −y, z, −z; equal-angle cells on each face,
  as in Stellarium's zone arrays or a HEALPix-like grid). Each zone knows a bounding cone (centre,
  angular radius, taken from its own stars) and draws the prefix with m < limit.
* **Octree nodes** for finite stars (absolute magnitude M, position in pc): a *linear* octree whose
  node ``(level, i, j, k)`` is the cube ``origin + size/2^level · ([i, i+1] × [j, j+1] × [k, k+1])``
  of a root cube of edge ``size``. As in Celestia's star octree, a star is stored in the shallowest
  node that is small enough for it: a bright star, visible from far, sits in a big node near the root;
  a faint one in a small deep node (node edge ≤ its visibility distance at :data:`REFERENCE_LIMIT` /
  :data:`NODE_FACTOR`), and a node with at most :data:`SPLIT` stars keeps them all (no deeper split).
  Each node knows the tight bounds and the brightest M of its own stars and of its whole subtree; a
  subtree is skipped when its brightest star, placed at the subtree's nearest point, would be fainter
  than the limit (``M + 5·log10(d_min) − 5 ≥ limit``), or when its box lies outside the view; a visible
  node draws the prefix with ``M < limit − 5·log10(d_min) + 5``.

Culling is *conservative*: a star left out could not have lit a pixel. The view used for the test is
the image's frustum widened by the largest sprite radius (a sprite centred just outside still reaches
in), the limit is the shader's own gate (stars at or fainter than it are not drawn at all), with a
margin of :data:`MAG_MARGIN` magnitudes and :data:`ANGLE_MARGIN` radians for float32 rounding.

For other users of the octree (procedural stars per cell): :class:`StarOctree` exposes
``level``, ``ijk`` (integer cell coordinates at that level), :meth:`StarOctree.cell_bounds`, the tight
``lo``/``hi`` bounds, the per-node own-star range ``first``/``count`` (in :attr:`VisibilityIndex.order`),
``children(i)`` and ``parent``; nodes are stored level by level, Morton-ordered within a level, so the
children of a node are one contiguous run of the next level.
"""
from __future__ import annotations

import hashlib
import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from spacesim.sky.stars import StarField

__all__ = [
    "ANGLE_MARGIN",
    "INDEX_VERSION",
    "MAG_MARGIN",
    "Culler",
    "SkyZones",
    "StarOctree",
    "View",
    "VisibilityIndex",
    "frustum_planes",
    "index_for",
    "merge_ranges",
    "range_indices",
    "relativistic_view",
]

#: Bump when the index layout or the build rules change (part of the on-disk cache key).
INDEX_VERSION = 2
#: Cells per cube-face edge of the sky zones (6 × 8² = 384 zones of ~11°).
ZONE_SIDE = 8
#: Deepest octree level (16 bits per axis: 48-bit Morton codes).
MAX_LEVEL = 16
#: A node with at most this many stars is not split further.
SPLIT = 64
#: The limiting magnitude the octree's levels are laid out for (any limit works; this one is cheapest).
REFERENCE_LIMIT = 8.0
#: A star goes to the shallowest node whose edge is ≤ (its visibility distance at REFERENCE_LIMIT) / this.
NODE_FACTOR = 3.0
#: The octree's top levels are tested in one flat pass while they hold at most this many nodes.
FLAT_NODES = 1500
#: Magnitude headroom of the cull for the shader's float32 arithmetic (a star this much fainter than the
#: gate is certainly not drawn).
MAG_MARGIN = 0.01
#: Angular headroom (radians) of the frustum tests.
ANGLE_MARGIN = 1e-4
_F_SCALE = 1.0 / 200.0  # magnitudes −50 … 50 map to [0, 0.5) of a cell's key interval


def _mag_key(m: np.ndarray | float) -> np.ndarray:
    """Position of magnitude ``m`` inside a cell's key interval [c, c + 1): monotonic, in [0, 0.5]."""
    return (np.clip(np.asarray(m, dtype=np.float64), -50.0, 50.0) + 50.0) * _F_SCALE


# -- the view ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class View:
    """What a frame can see: camera position (pc), rotation A (world → camera, docs/design.md, "Frames and units"), the
    half-extents of the widened frustum as tangents (x right, y up; forward is −z), the apparent
    magnitude limit, and the shader's minimum distance (pc)."""

    position: np.ndarray
    rotation: np.ndarray
    tan_x: float
    tan_y: float
    limit: float
    min_distance: float = 1e-6
    #: every direction can be seen (a relativistic view whose galaxy-frame cone is wider than a frustum)
    all_sky: bool = False


def frustum_planes(rotation: np.ndarray, tan_x: float, tan_y: float) -> np.ndarray:
    """Inward unit normals (4, 3), in world coordinates, of the side planes of the view cone through the
    camera: a direction d is inside iff ``planes @ d ≥ 0`` for all four.

    >>> p = frustum_planes(np.eye(3), 1.0, 1.0)
    >>> bool(np.all(p @ np.array([0.0, 0.0, -1.0]) > 0)), bool(np.any(p @ np.array([0.0, 0.0, 1.0]) < 0))
    (True, True)
    """
    eye = np.array([[-1.0, 0.0, -tan_x], [1.0, 0.0, -tan_x], [0.0, -1.0, -tan_y], [0.0, 1.0, -tan_y]])
    eye /= np.linalg.norm(eye, axis=1, keepdims=True)
    return np.asarray(eye @ np.asarray(rotation, dtype=np.float64))  # n_eye · (A d) = (n_eye A) · d


def relativistic_view(view: View, beta: np.ndarray, t_lo: float, t_hi: float) -> View:
    """The galaxy-frame view that holds every star an observer moving at ``beta`` (world vector, fraction of c)
    can see in ``view`` (the ship-frame frustum): the cone circumscribing the frustum, taken back by the
    inverse aberration (:func:`spacesim.sky.relativity.galaxy_cone`, exact for a cone), as a square frustum
    around it — or every direction (``all_sky``) once it is wider than 89° — and the limit deepened by the
    most a black body with T in [t_lo, t_hi] can brighten in V at the Doppler factors of that cone
    (:func:`spacesim.sky.relativity.brightening_bound`). β = 0 returns ``view`` itself.

    >>> v = View(np.zeros(3), np.eye(3), 0.5, 0.5, 6.0)
    >>> w = relativistic_view(v, np.array([0.0, 0.0, -0.5]), 3000.0, 3000.0)   # flying toward the view
    >>> bool(w.tan_x > 0.5 and w.limit > 6.0), relativistic_view(v, np.zeros(3), 3000.0, 3000.0) is v
    (True, True)
    """
    from spacesim.sky.relativity import brightening_bound, galaxy_cone  # (sky.relativity imports sky.colour)

    b = np.asarray(beta, dtype=np.float64).reshape(3)
    speed = float(np.linalg.norm(b))
    if speed == 0.0:
        return view
    rot = np.asarray(view.rotation, dtype=np.float64)
    half = math.atan(math.hypot(view.tan_x, view.tan_y)) + ANGLE_MARGIN
    centre, radius = galaxy_cone(-rot[2], min(half, math.pi - 1e-9), b)
    psi = math.acos(max(-1.0, min(1.0, float(centre @ b) / speed)))
    g = 1.0 / math.sqrt((1.0 - speed) * (1.0 + speed))
    d_hi = g * (1.0 + speed * math.cos(max(psi - radius, 0.0)))
    d_lo = g * (1.0 + speed * math.cos(min(psi + radius, math.pi)))
    limit = view.limit + brightening_bound(d_lo, d_hi, t_lo, t_hi)
    wide = radius + ANGLE_MARGIN
    if wide >= math.radians(89.0):
        return View(view.position, rot, view.tan_x, view.tan_y, limit, view.min_distance, all_sky=True)
    # a rotation whose forward (−row 2) is the cone's axis
    z = -centre
    x = np.cross([0.0, 0.0, 1.0] if abs(z[2]) < 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    t = math.tan(wide)
    return View(view.position, np.stack([x, y, z]), t, t, limit, view.min_distance)


def range_indices(first: np.ndarray, count: np.ndarray) -> np.ndarray:
    """The indices the ranges ``first[i] … first[i] + count[i]`` hold, range after range (int64).

    >>> range_indices(np.array([3, 10, 0]), np.array([2, 0, 3])).tolist()
    [3, 4, 0, 1, 2]
    """
    first = np.asarray(first, dtype=np.int64)
    count = np.asarray(count, dtype=np.int64)
    return np.arange(int(count.sum()), dtype=np.int64) + np.repeat(first - (np.cumsum(count) - count), count)


def merge_ranges(first: np.ndarray, count: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop empty ranges and join ranges that touch (sorted by ``first``, non-overlapping).

    >>> f, c = merge_ranges(np.array([0, 5, 8, 20]), np.array([5, 3, 0, 2]))
    >>> f.tolist(), c.tolist()
    ([0, 20], [8, 2])
    """
    keep = count > 0
    first, count = first[keep], count[keep]
    if first.size < 2:
        return first, count
    start = np.ones(first.size, dtype=bool)
    start[1:] = first[1:] != first[:-1] + count[:-1]
    idx = np.flatnonzero(start)
    ends = np.add.reduceat(count, idx)
    return first[idx], ends


# -- sky zones ---------------------------------------------------------------------------------------
def zone_of(directions: np.ndarray, side: int = ZONE_SIDE) -> np.ndarray:
    """Zone number of each direction (N, 3): face·side² + row·side + column (equal-angle cube sphere).

    >>> zone_of(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]), 8).tolist()
    [36, 356]
    """
    d = np.asarray(directions, dtype=np.float64)
    a = np.abs(d)
    axis = np.argmax(a, axis=1)
    rows = np.arange(len(d))
    major = d[rows, axis]
    face = 2 * axis + (major < 0)
    u_axis = (axis + 1) % 3
    v_axis = (axis + 2) % 3
    inv = 1.0 / np.where(a[rows, axis] > 0, a[rows, axis], 1.0)
    u = d[rows, u_axis] * inv
    v = d[rows, v_axis] * inv
    scale = side / (0.5 * math.pi)
    i = np.clip(np.floor((np.arctan(u) + 0.25 * math.pi) * scale), 0, side - 1).astype(np.int64)
    j = np.clip(np.floor((np.arctan(v) + 0.25 * math.pi) * scale), 0, side - 1).astype(np.int64)
    return np.asarray(face * side * side + i * side + j)


@dataclass(frozen=True)
class SkyZones:
    """The sky zones of the stars at infinity: zone z owns slots ``first[z] … first[z] + count[z]`` of the
    index order, sorted by apparent magnitude, inside the cone (``centre[z]``, ``radius[z]`` rad)."""

    side: int
    centre: np.ndarray  # (Z, 3) unit vectors
    neg_sin_radius: np.ndarray  # (Z,) −sin of the cone's angular radius (radius ≥ 90°: −2, never culled)
    first: np.ndarray  # (Z,) int64
    count: np.ndarray  # (Z,) int64
    brightest: np.ndarray  # (Z,) float64 (inf when empty)

    def __len__(self) -> int:
        return len(self.first)


# -- the octree --------------------------------------------------------------------------------------
def _part1by2(x: np.ndarray) -> np.ndarray:
    """Spread the low 16 bits of x to every third bit (Morton encoding)."""
    x = x.astype(np.uint64) & np.uint64(0xFFFF)
    x = (x | (x << np.uint64(32))) & np.uint64(0x1F00000000FFFF)
    x = (x | (x << np.uint64(16))) & np.uint64(0x1F0000FF0000FF)
    x = (x | (x << np.uint64(8))) & np.uint64(0x100F00F00F00F00F)
    x = (x | (x << np.uint64(4))) & np.uint64(0x10C30C30C30C30C3)
    x = (x | (x << np.uint64(2))) & np.uint64(0x1249249249249249)
    return x


def _compact1by2(x: np.ndarray) -> np.ndarray:
    x = x.astype(np.uint64) & np.uint64(0x1249249249249249)
    x = (x ^ (x >> np.uint64(2))) & np.uint64(0x10C30C30C30C30C3)
    x = (x ^ (x >> np.uint64(4))) & np.uint64(0x100F00F00F00F00F)
    x = (x ^ (x >> np.uint64(8))) & np.uint64(0x1F0000FF0000FF)
    x = (x ^ (x >> np.uint64(16))) & np.uint64(0x1F00000000FFFF)
    x = (x ^ (x >> np.uint64(32))) & np.uint64(0xFFFF)
    return x


def morton(ijk: np.ndarray) -> np.ndarray:
    """48-bit Morton code of integer cell coordinates (N, 3), each < 2^16.

    >>> morton(np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [3, 3, 3]])).tolist()
    [1, 2, 4, 63]
    """
    ijk = np.asarray(ijk)
    return np.asarray(_part1by2(ijk[:, 0]) | (_part1by2(ijk[:, 1]) << np.uint64(1))
                      | (_part1by2(ijk[:, 2]) << np.uint64(2)))


def unmorton(code: np.ndarray) -> np.ndarray:
    """Inverse of :func:`morton`: (N, 3) int64."""
    code = np.asarray(code, dtype=np.uint64)
    return np.stack([_compact1by2(code), _compact1by2(code >> np.uint64(1)),
                     _compact1by2(code >> np.uint64(2))], axis=1).astype(np.int64)


@dataclass(frozen=True)
class StarOctree:
    """Finite stars in a linear octree (see the module docstring). Node arrays are indexed by node number;
    nodes are stored level by level (``level_start[k] … level_start[k + 1]``), Morton-ordered within a
    level. Empty arrays when the field has no finite stars."""

    origin: np.ndarray  # (3,) corner of the root cube (pc)
    size: float  # edge of the root cube (pc)
    level: np.ndarray  # (K,) int8
    ijk: np.ndarray  # (K, 3) int64 cell coordinates at the node's level
    first: np.ndarray  # (K,) int64 own stars: slots first … first + count of the index order
    count: np.ndarray  # (K,) int64
    brightest: np.ndarray  # (K,) float64 brightest own absolute magnitude (inf: none)
    lo: np.ndarray  # (K, 3) tight bounds of the own stars (inf / −inf: none)
    hi: np.ndarray  # (K, 3)
    sub_brightest: np.ndarray  # (K,) brightest absolute magnitude in the subtree (node and below)
    sub_lo: np.ndarray  # (K, 3) tight bounds of the subtree's stars
    sub_hi: np.ndarray  # (K, 3)
    sub_centre: np.ndarray  # (K, 3) centre of the subtree's bounds
    sub_half: np.ndarray  # (K, 3) half-extent of the subtree's bounds, rounded up (the test stays conservative)
    parent: np.ndarray  # (K,) int64, −1 for the root
    child_first: np.ndarray  # (K,) int64 first child's node number
    child_count: np.ndarray  # (K,) int64 number of children (0 … 8), contiguous from child_first
    level_start: np.ndarray  # (MAX_LEVEL + 2,) int64

    def __len__(self) -> int:
        return len(self.level)

    def cell_bounds(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """The cube of node ``i`` (not the tight bounds): (lower corner, upper corner) in pc."""
        edge = self.size / 2.0 ** int(self.level[i])
        lo = self.origin + self.ijk[i] * edge
        return lo, lo + edge

    def children(self, i: int) -> range:
        """Node numbers of the children of node ``i``."""
        return range(int(self.child_first[i]), int(self.child_first[i] + self.child_count[i]))

    def nodes_at(self, level: int) -> range:
        return range(int(self.level_start[level]), int(self.level_start[level + 1]))


def _star_levels(abs_mag: np.ndarray, size: float) -> np.ndarray:
    """The shallowest level whose node edge is ≤ the star's visibility distance / NODE_FACTOR."""
    with np.errstate(over="ignore", invalid="ignore"):
        dist = 10.0 ** ((REFERENCE_LIMIT - np.clip(abs_mag, -40.0, 60.0) + 5.0) / 5.0)
        k = np.ceil(np.log2(size * NODE_FACTOR / dist))
    return np.clip(np.nan_to_num(k, nan=MAX_LEVEL), 0, MAX_LEVEL).astype(np.int64)


def _build_octree(pos: np.ndarray, mag: np.ndarray, base: int) -> tuple[StarOctree, np.ndarray]:
    """The octree of finite stars ``pos`` (n, 3) pc with absolute magnitudes ``mag``; returns it and the
    order of the n stars (node by node, bright to faint), whose slots start at ``base``."""
    n = len(pos)
    if n == 0:
        z3 = np.zeros((0, 3))
        zi = np.zeros(0, dtype=np.int64)
        empty = StarOctree(np.zeros(3), 1.0, zi.astype(np.int8), zi.reshape(0, 3), zi, zi, zi.astype(float),
                           z3, z3, zi.astype(float), z3, z3, z3, z3, zi, zi, zi, np.zeros(MAX_LEVEL + 2, np.int64))
        return empty, zi
    lo_all, hi_all = pos.min(axis=0), pos.max(axis=0)
    size = float(max((hi_all - lo_all).max(), 1e-9)) * (1.0 + 1e-9) + 1e-9
    origin = (lo_all + hi_all) / 2.0 - size / 2.0
    cells = 1 << MAX_LEVEL
    q = np.clip(np.floor((pos - origin) / size * cells), 0, cells - 1).astype(np.int64)
    code = morton(q).astype(np.int64)
    by_code = np.argsort(code, kind="stable")
    code = code[by_code]
    want = _star_levels(mag, size)[by_code]
    level = np.full(n, MAX_LEVEL, dtype=np.int64)
    pending = np.ones(n, dtype=bool)
    for k in range(MAX_LEVEL):
        idx = np.flatnonzero(pending)
        if idx.size == 0:
            break
        ck = code[idx] >> (3 * (MAX_LEVEL - k))
        starts = np.flatnonzero(np.r_[True, ck[1:] != ck[:-1]])
        counts = np.diff(np.r_[starts, idx.size])
        small = np.repeat(counts <= SPLIT, counts)
        settle = small | (want[idx] <= k)
        level[idx[settle]] = k
        pending[idx[settle]] = False
    node_code = code >> (3 * (MAX_LEVEL - level))
    node_key = (level << 48) | node_code  # level-major, Morton within a level
    order_local = np.lexsort((mag[by_code], node_key))
    node_key = node_key[order_local]
    star_order = by_code[order_local]
    starts = np.flatnonzero(np.r_[True, node_key[1:] != node_key[:-1]])
    own_keys = node_key[starts]
    own_first = starts
    own_count = np.diff(np.r_[starts, n])
    # every ancestor of a node is a node (an empty one where all its stars went deeper)
    keys = [own_keys]
    lv = own_keys >> 48
    cd = own_keys & ((1 << 48) - 1)
    for k in range(MAX_LEVEL, 0, -1):
        sel = lv == k
        if sel.any():
            par = np.unique(cd[sel] >> 3)
            keys.append(((k - 1) << 48) | par)
            lv = np.r_[lv, np.full(par.size, k - 1)]
            cd = np.r_[cd, par]
    all_keys = np.unique(np.concatenate(keys))
    nk = all_keys.size
    nlevel = all_keys >> 48
    ncode = all_keys & ((1 << 48) - 1)
    at = np.searchsorted(all_keys, own_keys)
    first = np.zeros(nk, dtype=np.int64)
    count = np.zeros(nk, dtype=np.int64)
    first[at] = own_first + base
    count[at] = own_count
    # empty nodes: first = where their range would start (keeps `first` sorted; count 0)
    nxt = np.searchsorted(at, np.arange(nk))  # next own node at or after i
    fill = np.where(nxt < at.size, own_first[np.minimum(nxt, at.size - 1)] + base, n + base)
    first = np.where(count > 0, first, fill)
    spos = pos[star_order]
    smag = mag[star_order].astype(np.float64)
    brightest = np.full(nk, np.inf)
    lo = np.full((nk, 3), np.inf)
    hi = np.full((nk, 3), -np.inf)
    brightest[at] = smag[own_first]
    lo[at] = np.minimum.reduceat(spos, own_first, axis=0)
    hi[at] = np.maximum.reduceat(spos, own_first, axis=0)
    level_start = np.searchsorted(nlevel, np.arange(MAX_LEVEL + 2)).astype(np.int64)
    parent = np.full(nk, -1, dtype=np.int64)
    child_first = np.zeros(nk, dtype=np.int64)
    child_count = np.zeros(nk, dtype=np.int64)
    for k in range(1, MAX_LEVEL + 1):
        a, b = level_start[k], level_start[k + 1]
        if a == b:
            continue
        pa, pb = level_start[k - 1], level_start[k]
        pcodes = ncode[pa:pb]
        parent[a:b] = pa + np.searchsorted(pcodes, ncode[a:b] >> 3)
        lo_c = np.searchsorted(ncode[a:b], pcodes << 3)
        hi_c = np.searchsorted(ncode[a:b], (pcodes + 1) << 3)
        child_first[pa:pb] = a + lo_c
        child_count[pa:pb] = hi_c - lo_c
    sub_b, sub_lo, sub_hi = brightest.copy(), lo.copy(), hi.copy()
    for k in range(MAX_LEVEL, 0, -1):  # children into parents, deepest level first
        a, b = level_start[k], level_start[k + 1]
        if a == b:
            continue
        p = parent[a:b]
        np.minimum.at(sub_b, p, sub_b[a:b])
        np.minimum.at(sub_lo, p, sub_lo[a:b])
        np.maximum.at(sub_hi, p, sub_hi[a:b])
    ijk = unmorton(ncode)
    sub_centre = 0.5 * (sub_lo + sub_hi)
    # |x − centre| ≤ half for every star x of the subtree, with room for the rounding of both
    sub_half = 0.5 * (sub_hi - sub_lo) * (1.0 + 1e-12) + 1e-12 * (np.abs(sub_centre) + 1.0)
    tree = StarOctree(origin=origin, size=size, level=nlevel.astype(np.int8), ijk=ijk, first=first, count=count,
                      brightest=brightest, lo=lo, hi=hi, sub_brightest=sub_b, sub_lo=sub_lo, sub_hi=sub_hi,
                      sub_centre=sub_centre, sub_half=sub_half, parent=parent, child_first=child_first,
                      child_count=child_count, level_start=level_start)
    return tree, star_order


# -- the index ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class VisibilityIndex:
    """Zones + octree over one star field, and the upload order that makes every cell contiguous.

    Slots of :attr:`order`: first the stars at infinity zone by zone, then the finite stars node by
    node, then (:attr:`never_first` …) stars the shader can never draw (a non-finite position or
    magnitude, or a zero direction)."""

    order: np.ndarray  # (N,) int64: slot → field index
    zones: SkyZones
    octree: StarOctree
    key: np.ndarray  # (never_first,) float64: cell number + _mag_key(magnitude), ascending
    never_first: int

    def __len__(self) -> int:
        return len(self.order)

    @property
    def cells(self) -> int:
        return len(self.zones) + len(self.octree)

    @classmethod
    def build(cls, field: StarField) -> VisibilityIndex:
        pos = np.asarray(field.positions, dtype=np.float64)
        mag = np.asarray(field.magnitude, dtype=np.float64)
        inf = np.asarray(field.at_infinity, dtype=bool)
        n = len(inf)
        ok = np.isfinite(pos).all(axis=1) & np.isfinite(mag)
        norm = np.linalg.norm(pos, axis=1)
        ok &= ~inf | (norm > 0)
        # stars at infinity: zones
        zi = np.flatnonzero(inf & ok)
        dirs = pos[zi] / norm[zi, None]
        zone = zone_of(dirs)
        zord = np.lexsort((mag[zi], zone))
        zi, zone, dirs = zi[zord], zone[zord], dirs[zord]
        nz = 6 * ZONE_SIDE * ZONE_SIDE
        zcount = np.bincount(zone, minlength=nz).astype(np.int64)
        zfirst = np.r_[0, np.cumsum(zcount)[:-1]].astype(np.int64)
        centre = np.zeros((nz, 3))
        sin_r = np.zeros(nz)
        brightest = np.full(nz, np.inf)
        occupied = np.flatnonzero(zcount)
        if occupied.size:
            sums = np.add.reduceat(dirs, zfirst[occupied], axis=0)
            c = sums / np.maximum(np.linalg.norm(sums, axis=1, keepdims=True), 1e-300)
            centre[occupied] = c
            dots = np.einsum("ij,ij->i", dirs, np.repeat(c, zcount[occupied], axis=0))
            mind = np.minimum.reduceat(dots, zfirst[occupied])
            rad = np.arccos(np.clip(mind, -1.0, 1.0)) + 1e-7
            sin_r[occupied] = np.where(rad < 0.5 * math.pi, np.sin(rad), 2.0)
            brightest[occupied] = mag[zi][zfirst[occupied]]
        zones = SkyZones(ZONE_SIDE, centre, -sin_r, zfirst, zcount, brightest)
        # finite stars: the octree
        fi = np.flatnonzero(~inf & ok)
        tree, ford = _build_octree(pos[fi], mag[fi], base=zi.size)
        fi = fi[ford]
        never = np.flatnonzero(~ok)
        order = np.concatenate([zi, fi, never]).astype(np.int64)
        cell = np.concatenate([zone, np.repeat(np.arange(len(tree)) + nz, tree.count)])
        key = cell + _mag_key(mag[order[: zi.size + fi.size]])
        del n
        return cls(order=order, zones=zones, octree=tree, key=key, never_first=int(zi.size + fi.size))

    # -- selection ----------------------------------------------------------------------------------
    def select(self, view: View, slack: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(first, count) of every range to draw for ``view``, sorted, merged. ``slack`` (pc) makes the
        result valid for any camera within that distance of ``view.position``."""
        # the planes of a cone ANGLE_MARGIN wider: room for the float32 rounding of the shader's clip test
        tx = math.tan(min(math.atan(view.tan_x) + ANGLE_MARGIN, 0.5 * math.pi - 1e-6))
        ty = math.tan(min(math.atan(view.tan_y) + ANGLE_MARGIN, 0.5 * math.pi - 1e-6))
        planes = np.zeros((0, 3)) if view.all_sky else frustum_planes(view.rotation, tx, ty)
        lim = view.limit + MAG_MARGIN
        parts_f: list[np.ndarray] = []
        parts_c: list[np.ndarray] = []
        z = self.zones
        if len(z):
            # a cone (c, r) lies outside a plane iff n·c < −sin(r)
            inside = ((z.centre @ planes.T) >= z.neg_sin_radius[:, None]).all(axis=1) & (z.brightest < lim)
            zs = np.flatnonzero(inside)
            if zs.size:
                ends = np.searchsorted(self.key, zs + _mag_key(lim))
                parts_f.append(z.first[zs])
                parts_c.append(ends - z.first[zs])
        t = self.octree
        if len(t):
            f, c = self._select_nodes(view, planes, lim, slack)
            parts_f.append(f)
            parts_c.append(c)
        if not parts_f:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        first = np.concatenate(parts_f)
        count = np.concatenate(parts_c)
        srt = np.argsort(first, kind="stable")
        return merge_ranges(first[srt], count[srt])

    def _select_nodes(self, view: View, planes: np.ndarray, lim: float,
                      slack: float) -> tuple[np.ndarray, np.ndarray]:
        """Top-down over the octree, one level per step, vectorised over the level's candidate nodes."""
        t = self.octree
        p = np.asarray(view.position, dtype=np.float64)
        cell0 = float(len(self.zones))
        two_log_min = 2.0 * math.log10(max(view.min_distance, 1e-300))
        planes_t = planes.T
        abs_t = np.abs(planes).T
        centre_all, half_all = t.sub_centre, t.sub_half
        bright_all = t.sub_brightest
        key = self.key
        base = lim + 5.0
        # the top levels (up to FLAT_NODES nodes) in one flat pass: a node whose parent fails fails too (its
        # box is inside the parent's, its brightest star no brighter), so testing them all at once selects
        # the same nodes as descending level by level; then one level per step below them
        ls = t.level_start
        flat_level = max(int(np.searchsorted(ls, FLAT_NODES, side="right")) - 2, 0)
        ids = np.arange(ls[0], ls[flat_level + 1])
        out_f: list[np.ndarray] = []
        out_c: list[np.ndarray] = []
        first_pass = True
        while ids.size:
            c = centre_all[ids] - p
            h = half_all[ids] + slack
            gap = np.maximum(np.abs(c) - h, 0.0)
            # M_lim = lim + 5 − 5·log10(max(d_min, min_distance)), with d_min² = |gap|²
            mlim = base - 2.5 * np.maximum(np.log10(np.einsum("ij,ij->i", gap, gap) + 1e-300), two_log_min)
            # box outside a side plane through the camera iff n·c + |n|·h < 0
            keep = (bright_all[ids] < mlim) & ((c @ planes_t + h @ abs_t) >= 0.0).all(axis=1)
            ids = ids[keep]
            if not ids.size:
                break
            mlim = mlim[keep]
            # own stars brighter than the node's limit (an empty node's range comes out empty)
            out_f.append(ids)
            out_c.append(np.searchsorted(key, ids + cell0 + (np.minimum(mlim, 50.0) + 50.0) * _F_SCALE))
            if first_pass:  # only the deepest flat level's nodes have children outside the flat pass
                ids = ids[ids >= ls[flat_level]]
                first_pass = False
            cc = t.child_count[ids]
            total = int(cc.sum())
            if not total:
                break
            cf = t.child_first[ids]
            starts = np.cumsum(cc) - cc
            ids = np.repeat(cf - starts, cc) + np.arange(total)
        if not out_f:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        nodes = np.concatenate(out_f)
        first = t.first[nodes]
        return first, np.concatenate(out_c) - first

    # -- persistence --------------------------------------------------------------------------------
    def arrays(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {"order": self.order, "key": self.key,
                                      "never_first": np.array(self.never_first)}
        for part, obj in (("zones", self.zones), ("octree", self.octree)):
            for f in fields(obj):
                out[f"{part}.{f.name}"] = np.asarray(getattr(obj, f.name))
        return out

    @classmethod
    def from_arrays(cls, a: Any) -> VisibilityIndex:
        def part(kind: type[Any], name: str) -> Any:
            vals = {f.name: a[f"{name}.{f.name}"] for f in fields(kind)}
            for f in fields(kind):
                if f.type in ("int", "float"):
                    vals[f.name] = (int if f.type == "int" else float)(vals[f.name])
            return kind(**vals)

        return cls(order=a["order"], zones=part(SkyZones, "zones"), octree=part(StarOctree, "octree"),
                   key=a["key"], never_first=int(a["never_first"]))

    # -- invariants (tests) --------------------------------------------------------------------------
    def cell_ranges(self) -> Iterator[tuple[str, int, int, int]]:
        """(kind, cell number, first, count) of every cell."""
        for i in range(len(self.zones)):
            yield "zone", i, int(self.zones.first[i]), int(self.zones.count[i])
        for i in range(len(self.octree)):
            yield "node", i, int(self.octree.first[i]), int(self.octree.count[i])


# -- the per-frame cache -----------------------------------------------------------------------------
#: Extra angle (rad) the cached selection's frustum is widened by: a rotation up to this keeps it valid.
CACHE_ANGLE = math.radians(6.0)
#: A cached selection stays valid while the camera is within this distance (pc) of where it was made.
CACHE_SLACK_PC = 0.1


_VERSIONS = itertools.count()


class Culler:
    """The index plus a cache: :meth:`ranges` recomputes the selection only when the view has left the
    widened region the last selection was made for (a rotation beyond :data:`CACHE_ANGLE`, a move beyond
    :data:`CACHE_SLACK_PC`, a brighter-to-fainter limit change or another min distance); otherwise it
    returns the same ranges (a superset of what the current view needs, so the image is the same)."""

    def __init__(self, index: VisibilityIndex) -> None:
        self.index = index
        self._planes: np.ndarray | None = None
        self._pos = np.zeros(3)
        self._limit = -math.inf
        self._mind = -1.0
        self._motion = 0.0
        self._all_sky = False
        self._ranges: tuple[np.ndarray, np.ndarray] = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        self.version = next(_VERSIONS)  # changes whenever the ranges change (unique across cullers)
        self.recomputes = 0

    def _valid(self, view: View) -> bool:
        planes = self._planes
        if planes is None or view.limit > self._limit or view.min_distance != self._mind:
            return False
        if view.all_sky != self._all_sky:  # an all-sky selection is no cheap superset of a cone's
            return False
        d = view.position - self._pos
        if float(d @ d) > CACHE_SLACK_PC * CACHE_SLACK_PC:
            return False
        # the current cone ⊂ the cached one iff its 4 corner rays are inside the cached planes
        tx, ty = view.tan_x, view.tan_y
        corners = np.array([[-tx, -ty, -1.0], [tx, -ty, -1.0], [-tx, ty, -1.0], [tx, ty, -1.0]]) @ view.rotation
        return bool((corners @ planes.T >= 0.0).all())

    def ranges(self, view: View, motion: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The ranges to draw for ``view``; ``motion`` (pc) is how far any star may have moved from where
        the index has it (the stars' space motion to the frame's date): the selection allows for it as
        for a camera that far off, so it stays conservative."""
        if self._valid(view) and motion <= self._motion:
            return self._ranges
        # room to grow: the ranges stay valid while the motion doubles (a clock running forward)
        budget = 2.0 * motion
        widen = CACHE_ANGLE
        tx = math.tan(min(math.atan(view.tan_x) + widen, 0.5 * math.pi - 1e-3))
        ty = math.tan(min(math.atan(view.tan_y) + widen, 0.5 * math.pi - 1e-3))
        wide = View(view.position, view.rotation, tx, ty, view.limit, view.min_distance, view.all_sky)
        self._ranges = self.index.select(wide, slack=CACHE_SLACK_PC + budget)
        self._motion = budget
        # the planes of the cached cone, shrunk by the angular margin the selection allowed for nothing:
        # containment is tested against the exact planes the selection used
        self._planes = np.zeros((0, 3)) if view.all_sky else frustum_planes(view.rotation, tx, ty)
        self._all_sky = view.all_sky
        self._pos = np.array(view.position, dtype=np.float64)
        self._limit = view.limit
        self._mind = view.min_distance
        self.version = next(_VERSIONS)
        self.recomputes += 1
        return self._ranges


# -- building with the on-disk cache -----------------------------------------------------------------
def field_digest(field: StarField) -> str:
    """A digest of what the index depends on (positions, magnitudes, at-infinity flags)."""
    h = hashlib.blake2b(digest_size=16)
    h.update(f"v{INDEX_VERSION}|{ZONE_SIDE}|{MAX_LEVEL}|{SPLIT}|{REFERENCE_LIMIT}|{NODE_FACTOR}|".encode())
    for arr in (field.positions, field.magnitude, field.at_infinity):
        a = np.ascontiguousarray(arr)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def index_for(field: StarField, cache_dir: str | Path | None = None) -> VisibilityIndex:
    """The visibility index of ``field``; for the real sky it is cached in ``paths.cache_dir()`` (keyed by
    a digest of the field and :data:`INDEX_VERSION`, written atomically; a bad cache is rebuilt)."""
    if field.source != "hipparcos":
        return VisibilityIndex.build(field)
    import contextlib
    import zipfile

    from spacesim.core import arraycache, paths
    from spacesim.core.errors import SpacesimError

    digest = field_digest(field)
    cache = Path(cache_dir if cache_dir is not None else paths.cache_dir()) / f"visibility-v{INDEX_VERSION}.npz"

    def cached() -> VisibilityIndex | None:
        with (contextlib.suppress(OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile),
              np.load(cache, allow_pickle=False) as z):
            if str(z["digest"]) == digest:
                index = VisibilityIndex.from_arrays(z)
                if len(index) == len(field):
                    return index
        return None

    def make() -> VisibilityIndex:
        index = VisibilityIndex.build(field)
        with contextlib.suppress(OSError, SpacesimError):
            cache.parent.mkdir(parents=True, exist_ok=True)
            with paths.atomic_write(cache, "wb") as f:
                np.savez(f, digest=np.array(digest), **index.arrays())  # type: ignore[arg-type]
        return index

    # another process building it: wait for its file, then read that
    return arraycache.read_or_make(cache, cached, make)
