"""Procedural stars of the galaxy model, generated deterministically per octree cell — GL-free.

**Levels.** Absolute magnitude is cut into levels of 1.5 mag (5·log10 2 ≈ 1.505: one level fainter, half
the distance at which a star reaches the same apparent magnitude): level k holds the stars with
``M_V ∈ [−8 + 1.5k, −6.5 + 1.5k)`` in world-axis-aligned cubic cells of side ``CELL0_PC / 2^k`` (5 kpc …
0.15 pc). A level's cells are loaded while they are within ``D_k`` of the camera, where ``D_k`` is the
distance at which the level's *brightest* star falls to the renderer's limiting magnitude,
``D_k = 10^((m_lim − M_lo,k + 5)/5)`` pc. So a star with m < m_lim as seen from the camera is always in
a loaded cell; a cell comes and goes only while every star in it is below the gate, and each star fades
in with the renderer's own gate (:func:`spacesim.galaxy.light.gate_fraction`): nothing pops.

**Cells.** A cell's stars are a pure function of ``(seed, level, ix, iy, iz)``: the generator is
``numpy.random.default_rng([seed, level, ix, iy, iz, population])`` (offset to non-negative integers) —
no global state, the same stars in every run and process, whichever other cells are loaded. Positions
are drawn from each population's density (:mod:`spacesim.galaxy.model`) by rejection against an exact upper
bound of the density over the cell; magnitudes from Φ(M_V) within the level's range.

**Consistent with Hipparcos** (the catalogue keeps the real stars): a procedural star is dropped when,
seen from the Sun, it would be at least as bright as the Hipparcos Survey's completeness limit at its
latitude (ESA 1997, SP-1200 vol. 1 §1.2: ``V ≤ 7.9 + 1.1·|sin b|`` for spectral types earlier than G5,
``V ≤ 7.3 + 1.1·|sin b|`` for later ones; here B−V < 0.8 counts as earlier than G5). The rule uses the
apparent magnitude the renderer draws (distance only), so from the Sun no procedural star is ever
drawn brighter than V 7.3–9. Fainter than that the catalogue is incomplete and the procedural stars add
to it (a small double count between V_c and the catalogue's V ≈ 12 limit, noted in the README).

**Not modelled**: extinction of *points* (the renderer's star shader has no dust; the diffuse light
has); binaries; proper motions.

**Colours from the population**: main-sequence B−V from M_V (a smooth dwarf sequence), red giants
(B−V 0.9–1.6) for a fraction of stars of M_V −1 … 2, and for the old populations (thick disc, halo,
bulge, bar) every star brighter than the old turn-off (M_V ≈ 3.5) is a giant.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from spacesim.galaxy import model as g
from spacesim.seed.coords import apparent_magnitude

__all__ = [
    "CELL0_PC",
    "LEVELS",
    "LEVEL_STEP",
    "M_FIRST",
    "CellStars",
    "cell_stars",
    "cells_for_box",
    "cells_in_range",
    "cells_stars",
    "completeness_limit",
    "concat",
    "level_radius",
    "main_sequence_bv",
]

#: bumped when the generator changes (part of the disk-cache key)
STARS_VERSION = 1
M_FIRST = -8.0
LEVEL_STEP = 1.5
LEVELS = 16
CELL0_PC = 5000.0
_HALF = 1 << 31


def level_range(level: int) -> tuple[float, float]:
    """The absolute-magnitude range [lo, hi) of a level.

    >>> level_range(0), level_range(15)
    ((-8.0, -6.5), (14.5, 16.0))
    """
    lo = M_FIRST + LEVEL_STEP * level
    return lo, lo + LEVEL_STEP


def cell_size(level: int) -> float:
    return CELL0_PC / (1 << level)


def level_radius(level: int, m_lim: float) -> float:
    """Distance (pc) beyond which even the level's brightest star is fainter than ``m_lim``.

    >>> round(level_radius(0, 7.0))
    10000
    """
    lo, _ = level_range(level)
    return float(10.0 ** ((m_lim - lo + 5.0) / 5.0))


# -- colours ------------------------------------------------------------------------------------------
_MS_M = np.array([-8.0, -5.0, -3.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 4.8, 5.5, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0,
                  16.0])
_MS_BV = np.array([-0.32, -0.30, -0.25, -0.15, -0.05, 0.05, 0.25, 0.40, 0.55, 0.65, 0.75, 0.85, 1.05, 1.25, 1.40,
                   1.48, 1.55, 1.70, 1.90])
OLD_TURNOFF_M = 3.5


def main_sequence_bv(m_v: np.ndarray) -> np.ndarray:
    """B−V of a dwarf of absolute magnitude M_V (smooth main sequence, O … M).

    >>> main_sequence_bv(np.array([4.8])).round(2).tolist()
    [0.65]
    """
    return np.interp(m_v, _MS_M, _MS_BV)


def _colours(rng: np.random.Generator, m: np.ndarray, old: bool) -> np.ndarray:
    u_giant = rng.random(len(m))
    return _colours_from(m, u_giant, rng.random(len(m)), old)


def _colours_from(m: np.ndarray, u_giant: np.ndarray, u_bv: np.ndarray, old: bool) -> np.ndarray:
    """B−V of stars of M_V ``m`` from their two uniform draws: is it a giant, and its giant colour."""
    bv = main_sequence_bv(m)
    p_giant = 0.55 * np.exp(-(((m - 0.5) / 1.3) ** 2))
    if old:
        p_giant = np.where(m < OLD_TURNOFF_M, 1.0, 0.0)
    return np.where(u_giant < p_giant, 0.9 + 0.7 * u_bv, bv)


# -- completeness -------------------------------------------------------------------------------------
def completeness_limit(b_deg: np.ndarray, bv: np.ndarray) -> np.ndarray:
    """Hipparcos Survey completeness V (ESA SP-1200 vol. 1 §1.2) at galactic latitude b for colour B−V.

    >>> completeness_limit(np.array([0.0, 90.0]), np.array([0.3, 1.2])).round(2).tolist()
    [7.9, 8.4]
    """
    early = np.asarray(bv) < 0.8
    return np.where(early, 7.9, 7.3) + 1.1 * np.abs(np.sin(np.radians(b_deg)))


# -- cells --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CellStars:
    """The stars of one or more cells: world positions (pc), M_V, B−V, population index."""

    positions: np.ndarray  # (n, 3) float64
    abs_mag: np.ndarray  # (n,) float32
    bv: np.ndarray  # (n,) float32
    population: np.ndarray  # (n,) int8 index into galaxy.POPULATIONS

    def __len__(self) -> int:
        return len(self.abs_mag)


def _empty() -> CellStars:
    return CellStars(np.zeros((0, 3)), np.zeros(0, np.float32), np.zeros(0, np.float32), np.zeros(0, np.int8))


def concat(parts: Iterable[CellStars]) -> CellStars:
    ps = [p for p in parts if len(p)]
    if not ps:
        return _empty()
    return CellStars(np.concatenate([p.positions for p in ps]), np.concatenate([p.abs_mag for p in ps]),
                     np.concatenate([p.bv for p in ps]), np.concatenate([p.population for p in ps]))


_CORNERS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=np.float64)


@dataclass(frozen=True)
class _Box:
    """What the density bounds need to know about a world box, in galactocentric terms."""

    zmin: float  # smallest |Z| in the box
    r_plane_min: float  # smallest cylindrical radius (a lower bound)
    rmin: float  # smallest spherical radius (a lower bound)


def _box(lo: np.ndarray, size: float) -> _Box:
    corners = g.to_galactocentric(lo + _CORNERS * size)
    zs = corners[:, 2]
    zmin = 0.0 if zs.min() <= 0.0 <= zs.max() else float(np.abs(zs).min())
    centre = corners.mean(axis=0)
    half_diag = size * math.sqrt(3.0) / 2.0
    return _Box(zmin, max(0.0, math.hypot(centre[0], centre[1]) - half_diag),
                max(0.0, math.sqrt(float(centre @ centre)) - half_diag))


def _bound(pop: g.Population, box: _Box) -> float:
    """An upper bound of the population's shape (× its norm) over the box."""
    zmin, r_plane_min, rmin = box.zmin, box.r_plane_min, box.rmin
    norm = g._norm(pop)
    if pop.kind == "disc":
        return norm * math.exp(-(r_plane_min - g.R0_PC) / pop.scale_length - zmin / pop.scale_height) * (
            1.0 + pop.arm_contrast)
    if pop.kind == "halo":
        # the flattened radius is ≥ the spherical one, so the spherical minimum bounds the density
        return norm * ((rmin * rmin + g.HALO_CORE_PC**2) / g.R0_PC**2) ** -1.4
    if pop.kind == "bulge":
        return norm * g.bulge_bound(rmin)
    # bar: x'² + y'² = R², so |x'| or |y'| is at least R/√2 (and the shape is below each factor)
    xm = r_plane_min / math.sqrt(2.0)
    return norm * math.exp(-zmin / pop.scale_height) * max(
        math.exp(-xm / g.BAR_SCALE_PC - (xm / g.BAR_HALF_LENGTH_PC) ** 4),
        math.exp(-((xm / g.BAR_WIDTH_PC) ** 2)))


_PHI: dict[tuple[int, int], float] = {}


def _phi(pop_index: int, level: int) -> float:
    """∫Φ_pop over the level's magnitudes (cached)."""
    key = (pop_index, level)
    v = _PHI.get(key)
    if v is None:
        pop = g.POPULATIONS[pop_index]
        m_lo, m_hi = level_range(level)
        a, b = max(m_lo, pop.m_lo), min(m_hi, pop.m_hi)
        v = g.pop_lf_integral(pop, a, b) if b > a else 0.0
        _PHI[key] = v
    return v


def _boxes(level: int, keys: np.ndarray) -> list[_Box]:
    """:func:`_box` of many cells of one level at once (the same values: the corners rotated together, their
    centre summed corner by corner in the same order as ``corners.mean(axis=0)``)."""
    size = cell_size(level)
    lo = keys.astype(np.float64) * size
    corners = g.to_galactocentric(lo[:, None, :] + _CORNERS[None, :, :] * size)  # (n, 8, 3)
    zs = corners[:, :, 2]
    zlo, zhi, zabs = zs.min(axis=1), zs.max(axis=1), np.abs(zs).min(axis=1)
    total = corners[:, 0]
    for k in range(1, len(_CORNERS)):
        total = total + corners[:, k]
    centres = total / len(_CORNERS)
    half_diag = size * math.sqrt(3.0) / 2.0
    out = []
    for i in range(len(keys)):
        centre = centres[i]
        zmin = 0.0 if zlo[i] <= 0.0 <= zhi[i] else float(zabs[i])
        out.append(_Box(zmin, max(0.0, math.hypot(centre[0], centre[1]) - half_diag),
                        max(0.0, math.sqrt(float(centre @ centre)) - half_diag)))
    return out


def _generator(words: list[int]) -> np.random.Generator:
    """``numpy.random.default_rng(words)``. When every word fits 32 bits its seed sequence is given them as one
    uint32 array: numpy splits each int of a list into 32-bit words (one word for 0), so the entropy and the
    stream are the same, without converting the ints one by one.

    >>> words = ([0, 7, 1 << 31], [1 << 40])
    >>> [bool((_generator(w).random(3) == np.random.default_rng(w).random(3)).all()) for w in words]
    [True, True]
    """
    if all(0 <= w < 1 << 32 for w in words):
        return np.random.default_rng(np.array(words, dtype=np.uint32))
    return np.random.default_rng(words)


def cell_stars(seed: int, level: int, key: tuple[int, int, int]) -> CellStars:
    """The stars of cell ``key`` = (ix, iy, iz) of ``level``: a pure function of its arguments."""
    return cells_stars(seed, level, [key])[0]


def cells_stars(seed: int, level: int, keys: Sequence[tuple[int, int, int]]) -> list[CellStars]:
    """:func:`cell_stars` of many cells of one level, the same stars bit for bit: each cell and population
    draws from its own generator as before, but the candidates of every cell are tested against a
    population's density in one evaluation."""
    if not len(keys):
        return []
    size = cell_size(level)
    m_lo, m_hi = level_range(level)
    vol = size**3
    karr = np.array(keys, dtype=np.int64).reshape(-1, 3)
    # (cell, population, generator, candidates, acceptance draws, acceptance scale, magnitude range)
    drawn: list[tuple[int, int, np.random.Generator, np.ndarray, np.ndarray, float, float, float]] = []
    for ci, box in enumerate(_boxes(level, karr)):
        key = keys[ci]
        lo = np.array(key, dtype=np.float64) * size
        for pi, pop in enumerate(g.POPULATIONS):
            phi = _phi(pi, level)
            if phi <= 0.0:
                continue
            a, b = max(m_lo, pop.m_lo), min(m_hi, pop.m_hi)
            lam = _bound(pop, box) * vol * phi
            if lam < 1e-9:
                continue
            rng = _generator([seed, level, key[0] + _HALF, key[1] + _HALF, key[2] + _HALF, pi])
            n = int(rng.poisson(lam))
            if n == 0:
                continue
            pos = lo + rng.random((n, 3)) * size
            accept_u = rng.random(n)
            drawn.append((ci, pi, rng, pos, accept_u, lam / (vol * phi), a, b))
    dens: list[np.ndarray] = [np.zeros(0)] * len(drawn)  # every entry set below, by population
    for pi, pop in enumerate(g.POPULATIONS):
        mine = [j for j, d in enumerate(drawn) if d[1] == pi]
        if not mine:
            continue
        q = g.to_galactocentric(np.concatenate([drawn[j][3] for j in mine]))
        values = np.zeros(len(q))
        # a disc's density without its arms, times the arms' largest contrast, bounds it: a candidate that bound
        # rejects is rejected by the density too (a margin of 1e-9 covers the rounding), and the arm fields are
        # looked up only for the others
        need = np.ones(len(q), dtype=bool)
        if pop.kind == "disc" and pop.arms and pop.arm_contrast > 0.0:
            r = np.sqrt(q[:, 0] * q[:, 0] + q[:, 1] * q[:, 1])
            smooth = np.exp(-(r - g.R0_PC) / pop.scale_length - np.abs(q[:, 2]) / pop.scale_height)
            draws = np.concatenate([drawn[j][4] * drawn[j][5] for j in mine])
            need = draws < g._norm(pop) * smooth * (1.0 + pop.arm_contrast) * (1.0 + 1e-9)
        values[need] = g.population_shape(pop, q[need])
        cuts = np.cumsum([len(drawn[j][3]) for j in mine])[:-1]
        for j, v in zip(mine, np.split(values, cuts), strict=True):
            dens[j] = v
    # the accepted stars' three draws each, from their cell's generator in the order sample_pop_lf and
    # _colours take them (magnitude, giant or not, giant colour); the arithmetic then for all cells at once
    kept: list[tuple[int, int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
    for (ci, pi, rng, pos, accept_u, scale, _a, _b), d in zip(drawn, dens, strict=True):
        keep = accept_u * scale < d
        if keep.any():
            n = int(keep.sum())
            u_m = rng.random(n)
            u_giant = rng.random(n)
            kept.append((ci, pi, pos[keep], u_m, u_giant, rng.random(n)))
    mags: dict[int, np.ndarray] = {}
    colours: dict[int, np.ndarray] = {}
    for pi, pop in enumerate(g.POPULATIONS):
        mine = [j for j, k in enumerate(kept) if k[1] == pi]
        if not mine:
            continue
        a, b = max(m_lo, pop.m_lo), min(m_hi, pop.m_hi)
        m = g.sample_pop_lf_from(pop, np.concatenate([kept[j][3] for j in mine]), a, b)
        bv = _colours_from(m, np.concatenate([kept[j][4] for j in mine]), np.concatenate([kept[j][5] for j in mine]),
                           pop.old)
        cuts = np.cumsum([len(kept[j][3]) for j in mine])[:-1]
        for j, mj, bj in zip(mine, np.split(m, cuts), np.split(bv, cuts), strict=True):
            mags[j], colours[j] = mj, bj
    parts: list[list[CellStars]] = [[] for _ in keys]
    for j, (ci, pi, pos, *_) in enumerate(kept):
        parts[ci].append(CellStars(pos, mags[j].astype(np.float32), colours[j].astype(np.float32),
                                   np.full(len(pos), pi, dtype=np.int8)))
    return [concat(p) for p in parts]


def suppress_catalogued(stars: CellStars) -> CellStars:
    """Drop the stars that the Sun would see at least as bright as Hipparcos's completeness limit."""
    if not len(stars):
        return stars
    d = np.maximum(np.linalg.norm(stars.positions, axis=1), 1e-6)
    v = apparent_magnitude(stars.abs_mag, d)
    _, b = g.direction_to_lb(stars.positions)
    keep = v > completeness_limit(b, stars.bv)
    return CellStars(stars.positions[keep], stars.abs_mag[keep], stars.bv[keep], stars.population[keep])


def cells_in_range(level: int, centre: np.ndarray, radius: float) -> list[tuple[int, int, int]]:
    """Keys of the level's cells whose box comes within ``radius`` of ``centre``."""
    size = cell_size(level)
    c = np.asarray(centre, dtype=np.float64)
    lo = np.floor((c - radius) / size).astype(np.int64)
    hi = np.floor((c + radius) / size).astype(np.int64)
    ax = [np.arange(lo[i], hi[i] + 1) for i in range(3)]
    gx, gy, gz = np.meshgrid(*ax, indexing="ij")
    keys = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
    boxlo = keys * size
    nearest = np.clip(c, boxlo, boxlo + size)
    inside = np.linalg.norm(nearest - c, axis=1) <= radius
    return [tuple(int(v) for v in k) for k in keys[inside]]  # type: ignore[misc]


def cells_for_box(level: int, lo: np.ndarray, hi: np.ndarray) -> list[tuple[int, int, int]]:
    """Keys of the level's cells that overlap the world box [lo, hi]."""
    size = cell_size(level)
    a = np.floor(np.asarray(lo) / size).astype(np.int64)
    b = np.floor(np.asarray(hi) / size).astype(np.int64)
    return [(int(i), int(j), int(k)) for i in range(a[0], b[0] + 1) for j in range(a[1], b[1] + 1)
            for k in range(a[2], b[2] + 1)]


class ProceduralSky:
    """The loaded cells around a camera: which cells, their stars (cached by key), as one array set."""

    def __init__(self, seed: int = 1, m_lim: float = 7.0, suppress: bool = True) -> None:
        self.seed = int(seed)
        self.m_lim = float(m_lim)
        self.suppress = suppress
        self._cache: dict[tuple[int, int, int, int], CellStars] = {}
        self.keys: list[tuple[int, int, int, int]] = []

    def cells(self, camera: np.ndarray) -> list[tuple[int, int, int, int]]:
        """(level, ix, iy, iz) of every cell that can hold a star brighter than m_lim seen from ``camera``."""
        out: list[tuple[int, int, int, int]] = []
        for level in range(LEVELS):
            r = level_radius(level, self.m_lim)
            out.extend((level, *k) for k in cells_in_range(level, camera, r))
        return out

    def stars(self, camera: np.ndarray) -> CellStars:
        """The stars of every loaded cell around ``camera`` (cells are generated once, then cached)."""
        keys = self.cells(np.asarray(camera, dtype=np.float64))
        missing: dict[int, list[tuple[int, int, int]]] = {}
        for k in keys:
            if k not in self._cache:
                missing.setdefault(k[0], []).append((k[1], k[2], k[3]))
        for level, level_keys in missing.items():  # generated a level at a time
            for key, s in zip(level_keys, cells_stars(self.seed, level, level_keys), strict=True):
                self._cache[(level, *key)] = suppress_catalogued(s) if self.suppress else s
        parts = [self._cache[k] for k in keys]
        live = set(keys)
        for k in list(self._cache):
            if k not in live:
                del self._cache[k]
        self.keys = keys
        return concat(parts)

    # -- disk cache (a warm start reads the start pose's cells instead of generating them) --------------
    def cache_name(self, camera: np.ndarray) -> str:
        import hashlib

        c = np.round(np.asarray(camera, dtype=np.float64), 3).tolist()
        text = f"{STARS_VERSION}|{g.MODEL_NAME}|{self.seed}|{self.m_lim:.4f}|{self.suppress}|{c}"
        return "stars-" + hashlib.sha256(text.encode()).hexdigest()[:20] + ".npz"

    def save(self, path: Path) -> None:
        """Write the cached cells (atomically) so that :meth:`load` can restore them."""
        import io

        from spacesim.core.paths import atomic_write

        keys = list(self._cache)
        parts = [self._cache[k] for k in keys]
        counts = np.array([len(p) for p in parts], dtype=np.int64)
        allst = concat(parts)
        buf = io.BytesIO()
        np.savez(buf, keys=np.array(keys, dtype=np.int64).reshape(-1, 4), counts=counts, pos=allst.positions,
                 mag=allst.abs_mag, bv=allst.bv, pop=allst.population)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(path) as f:
            f.write(buf.getvalue())

    def load(self, path: Path) -> bool:
        """Restore cells written by :meth:`save`; False (and nothing changed) if the file is unusable."""
        try:
            with np.load(path, allow_pickle=False) as z:
                keys, counts = z["keys"], z["counts"]
                pos, mag, bv, pop = z["pos"], z["mag"], z["bv"], z["pop"]
        except (OSError, ValueError, KeyError):
            return False
        off = np.concatenate([[0], np.cumsum(counts)])
        if off[-1] != len(mag):
            return False
        for i, k in enumerate(keys.tolist()):
            a, b = int(off[i]), int(off[i + 1])
            self._cache[(int(k[0]), int(k[1]), int(k[2]), int(k[3]))] = CellStars(pos[a:b], mag[a:b], bv[a:b], pop[a:b])
        return True
