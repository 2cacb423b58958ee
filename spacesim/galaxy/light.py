"""The diffuse light of the galaxy's unresolved stars, dimmed and reddened by dust, as a sky map — GL-free.

**Method** (chosen to hold frame rate on llvmpipe): the light is ray-marched *on the CPU, in numpy,
once per camera position* into a low-resolution sky map, which the renderer draws as one full-screen
pass into its HDR buffer before tone mapping (``spacesim.render.galaxy``). The map is re-made only when
the camera has moved far enough for the picture to change (:func:`remake_distance`: 3 % of the
distance to the nearest structure, 5 pc at least) and old and new maps are cross-faded, so a frame
never pays for the ray march; the map at the Sun is cached on disk (``paths.cache_dir()``).

**Map projection.** Directions are mapped around the axis ``a`` from the camera toward the galactic
centre: polar angle θ from ``a`` and azimuth φ about it (zero toward the galactic north pole). The
rows are uniform in θ inside the galaxy; from outside it (beyond 19 kpc from its centre) 85 % of the
rows cover the disc's angular radius α uniformly and the rest of the sky is squeezed into the last
15 % (quadratically, the slope continuous at α, so the disc's edge shows no seam) — from 30 kpc above,
the barred spiral gets 136 rows (≈ 110 pc each) instead of ~25.

**Ray march.** Along each ray the samples are the union of three sets: log-spaced in distance from
the camera (local dust clouds, the Sun's neighbourhood), dense around the ray's crossing of the
galactic plane (thin discs seen face-on) and dense around its closest approach to the galactic centre
(bulge and bar); and, for rays from outside the disc that run through it for kiloparsecs (the disc seen
edge-on), samples spread evenly along that chord (:data:`N_CHORD`: its arms and dust lanes would otherwise
fall between samples and the lane show as beads); trapezoidal integration of ``∫ j(s)·U·e^(−τ(s)) ds``
per colour channel with the cumulative optical depth τ of the dust (A_λ/A_V per channel from
:data:`galaxy.EXTINCTION_RGB`).

**One light budget.** ``U`` is the fraction of a population's light at that point that is *not* drawn
as points: a star at distance d behind A_V magnitudes of dust is drawn by the renderer with the flux
fraction ``g(m) = √(1 − 10^(0.8·p·(m − m_lim)))`` (its visibility gate, p the faint slope of
``spacesim.sky.photometry``'s core peak, zero for m ≥ m_lim), so the
diffuse map carries exactly ``1 − g`` of it. With ``μ = m_lim − 5·log10(d) + 5 − A_V`` (the absolute
magnitude that is just at the limit there), ``U_pop(μ) = 1 − ∫Φ L g(M − μ + m_lim) dM / ∫Φ L dM`` is a
1-D table per population. The procedural stars (:mod:`spacesim.galaxy.stars`) are drawn with the
same dust (their magnitudes carry the A_V this map's ray march found toward them), so diffuse + points
is the model's whole light whatever is loaded; the catalogue stands in for the model's stars where it
is complete.

**Units.** The map holds surface brightness in "magnitude-0 stars per steradian" (linear sRGB whose
luminance is the V flux): a star of V = m has flux 10^(−0.4 m), the renderer's unit. A luminosity
density j (L⊙ pc⁻³) seen through a path ds gives ``1.1695·j·ds`` of it (10^(−0.4·4.83)·100).
"""
from __future__ import annotations

import hashlib
import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np

from spacesim.galaxy import model as g

__all__ = [
    "FLUX_PER_LSUN",
    "MAP_COLS",
    "MAP_ROWS",
    "SkyMap",
    "gate_fraction",
    "make_sky_map",
    "make_sky_maps",
    "remake_distance",
]

MAP_ROWS = 160
MAP_COLS = 320
#: flux (m = 0 units) of 1 L⊙ (V) at 1 pc: 10^(−0.4·4.83)·100
FLUX_PER_LSUN = 10.0 ** (-0.4 * 4.83) * 100.0
#: the galaxy's bounding sphere around its centre (pc): light beyond is ignored
BOUND_PC = 60_000.0
#: radius (pc) of the disc used to size the map's row warp from far away
DISC_RADIUS_PC = 16_000.0
MODEL_VERSION = 7

_POP_RGB: np.ndarray | None = None


def _pop_rgb() -> np.ndarray:
    """Linear sRGB per population with luminance 1 (so the V flux is the luminance)."""
    global _POP_RGB
    if _POP_RGB is None:
        from spacesim.sky.colour import bv_to_rgb

        rgb = bv_to_rgb(np.array([p.light_bv for p in g.POPULATIONS])).astype(np.float64)
        lum = rgb @ np.array([0.2126, 0.7152, 0.0722])
        _POP_RGB = rgb / lum[:, None]
    return _POP_RGB


def gate_fraction(dm: np.ndarray) -> np.ndarray:
    """Fraction of a star's light drawn as a point, ``dm = m − m_lim`` magnitudes from the limit: the star
    model's gate ``√(1 − (A(m_lim)/A(m))²)`` with the core peak A ∝ 10^(−0.4·p·m) near the limit
    (``photometry.CORE_SLOPE_FAINT``), zero at and beyond the limit.

    >>> gate_fraction(np.array([-10.0, 0.0, 1.0])).round(6).tolist()
    [1.0, 0.0, 0.0]
    """
    from spacesim.sky.photometry import CORE_SLOPE_FAINT

    x = 10.0 ** (0.8 * CORE_SLOPE_FAINT * np.minimum(dm, 0.0))
    return np.sqrt(np.clip(1.0 - x, 0.0, 1.0))


_MU = np.linspace(-40.0, 40.0, 1601)
_U_TABLES: np.ndarray | None = None


def _u_tables() -> np.ndarray:
    global _U_TABLES
    if _U_TABLES is None:
        out = np.empty((len(g.POPULATIONS), len(_MU)))
        m = np.linspace(g.M_MIN, g.M_MAX, 1201)
        for i, p in enumerate(g.POPULATIONS):
            w = g.pop_lf(p, m) * g.abs_mag_to_lum(m)
            tot = np.trapezoid(w, m)
            drawn = np.trapezoid(w[None, :] * gate_fraction(m[None, :] - _MU[:, None]), m, axis=1)
            out[i] = 1.0 - drawn / tot
        _U_TABLES = out
    return _U_TABLES


def _u_groups() -> list[tuple[list[int], np.ndarray]]:
    """Populations that share a magnitude range share their U table: (member indices, table)."""
    out: dict[tuple[float, float, bool], list[int]] = {}
    for i, p in enumerate(g.POPULATIONS):
        out.setdefault((p.m_lo, p.m_hi, p.old), []).append(i)
    return [(members, _u_tables()[members[0]]) for members in out.values()]


_MU_STEP = float(_MU[1] - _MU[0])


def _lookup(table: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Linear interpolation of a table on the uniform μ grid (clamped at the ends)."""
    return _lookup_with(table, *_lookup_at(mu))


def _lookup_at(mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where μ falls on the uniform grid: (index of the node below, fraction to the next), shared by tables."""
    f = np.clip((mu - _MU[0]) / _MU_STEP, 0.0, len(_MU) - 1.000001)
    i = f.astype(np.int64)
    return i, f - i


def _lookup_with(table: np.ndarray, i: np.ndarray, w: np.ndarray) -> np.ndarray:
    return table[i] * (1.0 - w) + table[i + 1] * w


def _lum_per_shape(p: g.Population) -> float:
    """L⊙ pc⁻³ per unit of ``population_shape``: ∫Φ L over the population's magnitudes."""
    m = np.linspace(p.m_lo, p.m_hi, 600)
    return float(np.trapezoid(g.pop_lf(p, m) * g.abs_mag_to_lum(m), m))


# -- map geometry -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MapFrame:
    """The map's axes in the world frame and its row warp."""

    axis: np.ndarray  # toward the galactic centre
    e1: np.ndarray  # φ = 0 (toward the galactic north pole, projected)
    e2: np.ndarray
    alpha: float  # polar angle (rad) covered linearly by the first s0 of the rows
    s0: float

    def _outer(self) -> tuple[float, float]:
        """(b, c) of the outer rows' θ = α + b·u + c·u² (u = s − s0): slope continuous at s0, θ(1) = π."""
        b = self.alpha / self.s0
        w = 1.0 - self.s0
        return b, (math.pi - self.alpha - b * w) / (w * w)

    def theta(self, s: np.ndarray) -> np.ndarray:
        """Row coordinate s ∈ [0, 1] → polar angle θ from the axis (rad)."""
        s = np.asarray(s, dtype=np.float64)
        inner = self.alpha * s / self.s0
        if self.s0 >= 1.0:
            return inner
        b, c = self._outer()
        u = s - self.s0
        return np.where(s <= self.s0, inner, self.alpha + b * u + c * u * u)

    def row(self, theta: np.ndarray) -> np.ndarray:
        """Polar angle θ (rad) → row coordinate s (the inverse of :meth:`theta`).

        >>> f = MapFrame(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 1.0]), 0.5, 0.85)
        >>> bool(np.allclose(f.row(f.theta(np.linspace(0, 1, 11))), np.linspace(0, 1, 11)))
        True
        """
        th = np.asarray(theta, dtype=np.float64)
        inner = th / self.alpha * self.s0
        if self.s0 >= 1.0:
            return inner
        b, c = self._outer()
        d = np.maximum(th - self.alpha, 0.0)
        u = 2.0 * d / (b + np.sqrt(b * b + 4.0 * c * d))  # the quadratic's positive root, stable form
        return np.where(th <= self.alpha, inner, self.s0 + u)


def map_frame(camera: np.ndarray) -> MapFrame:
    c = np.asarray(camera, dtype=np.float64)
    to_gc = g.galactic_centre_position() - c
    dist = float(np.linalg.norm(to_gc))
    ngp = g.north_galactic_pole()
    a = to_gc / dist if dist > 1.0 else g.galactic_centre_direction()
    e1 = ngp - a * float(ngp @ a)
    if float(np.linalg.norm(e1)) < 1e-6:  # looking straight down the pole: any perpendicular will do
        e1 = g.galactic_centre_direction() - a * float(g.galactic_centre_direction() @ a)
    e1 = e1 / np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    alpha, s0 = math.pi, 1.0
    if dist > DISC_RADIUS_PC * 1.2:
        alpha, s0 = math.asin(DISC_RADIUS_PC / dist), 0.85
    return MapFrame(a, e1, e2, alpha, s0)


def map_directions(frame: MapFrame, rows: int, cols: int) -> np.ndarray:
    """World unit vectors of the pixel centres, shape (rows, cols, 3)."""
    s = (np.arange(rows) + 0.5) / rows
    phi = (np.arange(cols) + 0.5) / cols * 2.0 * math.pi
    theta = frame.theta(s)
    st, ct = np.sin(theta)[:, None, None], np.cos(theta)[:, None, None]
    cp, sp = np.cos(phi)[None, :, None], np.sin(phi)[None, :, None]
    return ct * frame.axis + st * (cp * frame.e1 + sp * frame.e2)


def direction_to_map(frame: MapFrame, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World unit vectors (..., 3) → map coordinates (u = φ/2π, v = s) in [0, 1)."""
    ca = np.clip(d @ frame.axis, -1.0, 1.0)
    theta = np.arccos(ca)
    phi = np.arctan2(d @ frame.e2, d @ frame.e1) % (2.0 * math.pi)
    return phi / (2.0 * math.pi), frame.row(theta)


# -- the ray march ----------------------------------------------------------------------------------
_N_LOG, _N_PLANE, _N_CORE = 52, 32, 24


def _geom(lo: float, hi: float, n: int) -> np.ndarray:
    return np.geomspace(lo, hi, n)


_PLANE_OFFS = np.concatenate([-_geom(4.0, 6000.0, _N_PLANE // 2)[::-1], _geom(4.0, 6000.0, _N_PLANE // 2)])
_CORE_OFFS = np.concatenate([-_geom(15.0, 25000.0, _N_CORE // 2)[::-1], _geom(15.0, 25000.0, _N_CORE // 2)])


#: the disc's region for the chord samples: a slab |Z| < DISC_SLAB_PC inside R < DISC_RADIUS_PC·1.15
DISC_SLAB_PC = 1200.0
#: rays from outside that region whose chord through it is longer than this get N_CHORD uniform samples on it
CHORD_MIN_PC = 3000.0
N_CHORD = 360


def disc_chords(c: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(entry, exit) distances along rays from ``c`` (world) in directions ``u`` (n, 3) through the disc's
    region (the slab |Z| < DISC_SLAB_PC inside the cylinder R < 1.15·DISC_RADIUS_PC); exit ≤ entry: a miss."""
    qc = g.to_galactocentric(c)
    ug = g.icrs_to_galactic(u)
    uz = np.where(np.abs(ug[:, 2]) > 1e-12, ug[:, 2], 1e-12)
    za, zb = (-DISC_SLAB_PC - qc[2]) / uz, (DISC_SLAB_PC - qc[2]) / uz
    t0, t1 = np.minimum(za, zb), np.maximum(za, zb)
    rr = 1.15 * DISC_RADIUS_PC
    a = ug[:, 0] ** 2 + ug[:, 1] ** 2
    b = 2.0 * (qc[0] * ug[:, 0] + qc[1] * ug[:, 1])
    cc = qc[0] ** 2 + qc[1] ** 2 - rr * rr
    disc = b * b - 4.0 * a * cc
    sq = np.sqrt(np.maximum(disc, 0.0))
    a_s = np.maximum(a, 1e-12)
    c0, c1 = (-b - sq) / (2.0 * a_s), (-b + sq) / (2.0 * a_s)
    c0 = np.where(disc > 0, c0, np.inf)
    c1 = np.where(disc > 0, c1, -np.inf)
    return np.maximum(np.maximum(t0, c0), 0.0), np.minimum(t1, c1)


def _dense_rays(c: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Which rays get chord samples: those from a camera outside the disc's region that cross it for more
    than CHORD_MIN_PC (seen edge-on, a ray's path through the thin disc is long and its arms and dust
    lanes would otherwise fall between samples)."""
    qc = g.to_galactocentric(c)
    if abs(float(qc[2])) < DISC_SLAB_PC and math.hypot(float(qc[0]), float(qc[1])) < 1.15 * DISC_RADIUS_PC:
        return np.zeros(len(u), dtype=bool)
    t0, t1 = disc_chords(c, u)
    return (t1 - t0) > CHORD_MIN_PC


def _samples(c: np.ndarray, u: np.ndarray, chords: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Sample distances (n_rays, n) sorted along each ray and a validity mask (inside the bound); with
    ``chords``, N_CHORD more spread evenly along each ray's chord through the disc's region."""
    gc = g.galactic_centre_position()
    w = c - gc
    bq = u @ w
    cq = float(w @ w) - BOUND_PC**2
    disc = bq * bq - cq
    hit = disc > 0
    sq = np.sqrt(np.where(hit, disc, 0.0))
    t_in = np.maximum(-bq - sq, 0.0)
    t_out = np.maximum(-bq + sq, 0.0)
    span = np.maximum(t_out - t_in, 1e-3)
    # uniform in ln(1 + t) from the camera (or the bound's entry point) to the ray's exit
    t_log = t_in[:, None] + np.expm1(np.linspace(0.0, 1.0, _N_LOG)[None, :] * np.log1p(span[:, None]))
    ngp = g.north_galactic_pole()
    zc = float(g.to_galactocentric(c)[2])
    uz = u @ ngp
    uz_safe = np.where(np.abs(uz) > 1e-4, uz, 1e-4)
    t_plane = (-zc / uz_safe)[:, None] + _PLANE_OFFS[None, :] / np.abs(uz_safe)[:, None]
    t_core = (-bq)[:, None] + _CORE_OFFS[None, :]
    parts = [t_log, t_plane, t_core]
    if chords:
        t0, t1 = disc_chords(c, u)
        t1 = np.maximum(t1, t0)
        parts.append(t0[:, None] + (t1 - t0)[:, None] * ((np.arange(N_CHORD) + 0.5) / N_CHORD)[None, :])
    t = np.concatenate(parts, axis=1)
    t = np.clip(t, t_in[:, None], t_out[:, None])
    t.sort(axis=1)
    return t, hit


class _Evaluator:
    """Emission (per population) and dust at many points at once, sharing the arm lookup."""

    def __init__(self, populations: Collection[str] | None = None) -> None:
        self.lum = np.array([_lum_per_shape(p) * g._norm(p) if populations is None or p.name in populations else 0.0
                             for p in g.POPULATIONS])

    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Galactocentric points (n, 3) → (luminosity density per population (7, n) in L⊙ pc⁻³, the disc's
        A_V pc⁻¹; the named clouds are added by the caller)."""
        r = np.hypot(q[:, 0], q[:, 1])
        az = np.abs(q[:, 2])
        fields = g.arm_fields_fast(q)
        out = np.empty((len(g.POPULATIONS), len(q)))
        radial: dict[float, np.ndarray] = {}  # (r − R0)/L, shared by the discs of one scale length
        bar = None
        for i, p in enumerate(g.POPULATIONS):
            if p.kind == "disc":
                if p.scale_length not in radial:
                    radial[p.scale_length] = (r - g.R0_PC) / p.scale_length
                out[i] = np.exp(-radial[p.scale_length] - az / p.scale_height)
                if p.arm_contrast != 0.0 and p.arms:  # (without arms the factor is 1)
                    out[i] *= g.arm_factor(p, q, fields)
            else:
                if p.kind in ("bulge", "bar") and bar is None:
                    bar = g._bar_coords(q)
                out[i] = g._shape(p, q, bar)
        out *= self.lum[:, None]
        return out, g.dust_disc(q, fields, r)


@dataclass(frozen=True)
class SkyMap:
    """Surface brightness around one camera position, and the dust toward every direction and distance."""

    camera: np.ndarray  # (3,) world pc
    frame: MapFrame
    m_lim: float
    radiance: np.ndarray  # (rows, cols, 3) float32: m = 0 stars per steradian, linear sRGB
    extinction_r: np.ndarray  # (n_r,) distances (pc) of the cumulative-extinction shells
    extinction: np.ndarray  # (rows, cols, n_r) float32: A_V from the camera to that distance

    def extinction_to(self, points: np.ndarray) -> np.ndarray:
        """A_V from the map's camera to world points (n, 3) (nearest pixel, linear in log distance)."""
        rel = np.asarray(points, dtype=np.float64) - self.camera
        d = np.linalg.norm(rel, axis=1)
        u, v = direction_to_map(self.frame, rel / np.maximum(d, 1e-9)[:, None])
        rows, cols = self.radiance.shape[:2]
        i = np.clip((v * rows).astype(np.int64), 0, rows - 1)
        j = np.clip((u * cols).astype(np.int64), 0, cols - 1)
        lr = np.log(self.extinction_r)
        f = np.interp(np.log(np.maximum(d, self.extinction_r[0])), lr, np.arange(len(lr)))
        k0 = np.clip(np.floor(f).astype(np.int64), 0, len(lr) - 2)
        w = f - k0
        e = self.extinction
        return (1.0 - w) * e[i, j, k0] + w * e[i, j, k0 + 1]

    def total_flux(self) -> float:
        """∫ luminance dΩ over the whole sky (m = 0 units): the diffuse part of the light budget."""
        rows, cols = self.radiance.shape[:2]
        s_edges = np.linspace(0.0, 1.0, rows + 1)
        th = self.frame.theta(s_edges)
        band = (np.cos(th[:-1]) - np.cos(th[1:])) * 2.0 * math.pi / cols  # solid angle per pixel, by row
        lum = self.radiance @ np.array([0.2126, 0.7152, 0.0722])
        return float((lum * band[:, None]).sum())


EXT_SHELLS = np.geomspace(1.0, 2.0 * BOUND_PC * 1.5, 40)


def make_sky_map(camera: np.ndarray, m_lim: float = 7.0, rows: int = MAP_ROWS, cols: int = MAP_COLS,
                 chunk: int = 4096, populations: Collection[str] | None = None) -> SkyMap:
    """Ray-march the galaxy's diffuse light (minus what is drawn as points) around ``camera``.
    ``populations``: the names of the populations whose light the map holds (all by default); the dust is
    always all of it, so the maps of disjoint sets of populations add up to the whole map."""
    return make_sky_maps(camera, [populations], m_lim, rows, cols, chunk)[0]


def make_sky_maps(camera: np.ndarray, population_sets: Sequence[Collection[str] | None], m_lim: float = 7.0,
                  rows: int = MAP_ROWS, cols: int = MAP_COLS, chunk: int = 4096) -> list[SkyMap]:
    """:func:`make_sky_map` for each set of populations (None: all), from one ray march: the samples, the model
    and the dust are evaluated once; each map is the one ``make_sky_map`` makes for its set, bit for bit."""
    names = {p.name for p in g.POPULATIONS}
    for populations in population_sets:
        if populations is not None and not set(populations) <= names:
            raise ValueError(f"unknown populations: {sorted(set(populations) - names)}")
    members = [[populations is None or p.name in populations for p in g.POPULATIONS] for populations in population_sets]
    wanted = [p.name for i, p in enumerate(g.POPULATIONS) if any(m[i] for m in members)]
    c = np.asarray(camera, dtype=np.float64)
    frame = map_frame(c)
    dirs = map_directions(frame, rows, cols).reshape(-1, 3)
    ev = _Evaluator(wanted)
    rgb = _pop_rgb()  # (7, 3)
    ext = g.EXTINCTION_RGB
    tau_per_av = 1.0 / (2.5 * math.log10(math.e))
    n = len(dirs)
    rads = [np.zeros((n, 3)) for _ in population_sets]
    a_shell = np.zeros((n, len(EXT_SHELLS)), dtype=np.float32)
    clouds = (g._CLOUD_C, g._CLOUD_S, g._CLOUD_P)
    groups = _u_groups()
    qc = g.to_galactocentric(c)
    dense = _dense_rays(c, dirs)
    order = np.concatenate([np.flatnonzero(~dense), np.flatnonzero(dense)])
    n_plain = int((~dense).sum())
    starts = [*range(0, n_plain, chunk), *range(n_plain, n, max(1, chunk // 4))]
    ends = [*starts[1:], n]
    for s0, s1 in zip(starts, ends, strict=True):
        if s1 <= s0:
            continue
        idx = order[s0:s1]
        u = dirs[idx]
        t, hit = _samples(c, u, chords=s0 >= n_plain)
        m = t.shape[1]
        # a sample at the same distance as the one before it (the sets clipped to the camera or the bound) is
        # the same point: the model is evaluated once per distinct point, its values copied to the repeats
        # (whose segments have zero length)
        first = np.ones(t.shape, dtype=bool)
        first[:, 1:] = t[:, 1:] != t[:, :-1]
        at = np.flatnonzero(first)
        inv = np.cumsum(first.ravel()) - 1
        ray = at // m
        t_at = t.ravel()[at]
        q = qc[None, :] + t_at[:, None] * g.icrs_to_galactic(u)[ray]  # galactocentric samples
        emis, dust_at = ev(q)
        for cc, sig, peak in zip(*clouds, strict=True):
            w = c - cc
            bq = u @ w
            closest2 = float(w @ w) - bq * bq
            near = closest2 < (4.0 * sig) ** 2
            if near.any():
                # the samples within 40 σ of the ray's closest approach (farther, exp(−½ d²/σ²) < e^−800 is 0.0)
                sel = np.flatnonzero(near[ray] & (np.abs(t_at + bq[ray]) < 40.0 * sig))
                x = c[None, :] + t_at[sel][:, None] * u[ray[sel]]
                d2 = np.sum((x - cc) ** 2, axis=-1)
                dust_at[sel] += peak * np.exp(-0.5 * d2 / (sig * sig))
        dust = dust_at[inv].reshape(len(u), m)
        dt = np.diff(t, axis=1)
        a_cum = np.concatenate([np.zeros((len(u), 1)), np.cumsum(0.5 * (dust[:, 1:] + dust[:, :-1]) * dt, axis=1)],
                               axis=1)
        a_at = a_cum.ravel()[at]
        mu = (m_lim + 5.0) - 5.0 * np.log10(np.maximum(t_at, 1e-3)) - a_at
        cell, frac = _lookup_at(mu)
        tau = tau_per_av * ext
        dim = [np.exp(-(a_at * tau[ch])).astype(np.float32) for ch in range(3)]
        u_tables = [_lookup_with(table, cell, frac) for _, table in groups]
        for member, rad in zip(members, rads, strict=True):
            src_at = np.empty((len(at), 3), dtype=np.float32)
            for ch in range(3):  # a channel at a time: contiguous arrays, the same arithmetic per element
                acc = np.zeros(len(at), dtype=np.float32)
                for (group, _), u_table in zip(groups, u_tables, strict=True):
                    # a population outside the set adds exactly nothing (its emission would be 0.0)
                    lit = [i for i in group if member[i]]
                    if not lit:
                        continue
                    e = emis[lit[0]] * rgb[lit[0], ch]
                    for i in lit[1:]:
                        e += emis[i] * rgb[i, ch]
                    acc += (e * u_table).astype(np.float32)
                acc *= dim[ch]
                src_at[:, ch] = acc
            src = src_at[inv].reshape(len(u), m, 3)
            seg = 0.5 * (src[:, 1:] + src[:, :-1]) * dt[:, :, None]
            rad[idx] = np.where(hit[:, None], seg.sum(axis=1), 0.0) * FLUX_PER_LSUN
        a_shell[idx] = _interp_shells(EXT_SHELLS, t, a_cum)
    return [SkyMap(c, frame, float(m_lim), rad.reshape(rows, cols, 3).astype(np.float32), EXT_SHELLS.copy(),
                   a_shell.reshape(rows, cols, -1).copy()) for rad in rads]


def _interp_shells(xs: np.ndarray, t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per row, y interpolated at each t = xs[k] (xs ascending, t sorted per row; beyond the last sample: the
    last value), shape (rows, len(xs)) float32.

    >>> t = np.array([[0.0, 1.0, 3.0], [0.0, 2.0, 2.0]])
    >>> _interp_shells(np.array([0.5, 2.0, 9.0]), t, 10.0 * t).tolist()
    [[5.0, 20.0, 30.0], [5.0, 20.0, 20.0]]
    """
    n, m = t.shape
    k = len(xs)
    # the number of samples below xs[j] in each row: samples with np.searchsorted(xs, t, "right") ≤ j
    p = np.searchsorted(xs, t, side="right")
    below = np.bincount((np.arange(n)[:, None] * (k + 1) + p).ravel(), minlength=n * (k + 1))
    idx = np.clip(below.reshape(n, k + 1).cumsum(axis=1)[:, :k], 1, m - 1)
    t0, t1 = np.take_along_axis(t, idx - 1, axis=1), np.take_along_axis(t, idx, axis=1)
    y0, y1 = np.take_along_axis(y, idx - 1, axis=1), np.take_along_axis(y, idx, axis=1)
    w = np.clip((xs[None, :] - t0) / np.maximum(t1 - t0, 1e-9), 0.0, 1.0)
    return (y0 + w * (y1 - y0)).astype(np.float32)


def remake_distance(camera: np.ndarray) -> float:
    """How far (pc) the camera may move before its sky map is re-made: 3 % of the distance to the nearest
    structure (a named dust cloud, the galactic plane's dust layer, the galaxy's centre), at least 5 pc."""
    c = np.asarray(camera, dtype=np.float64)
    d_cloud = float(np.min(np.linalg.norm(g._CLOUD_C - c, axis=1) - 2.0 * g._CLOUD_S))
    q = g.to_galactocentric(c)
    d_plane = abs(float(q[2])) + 100.0
    d_gc = float(np.linalg.norm(q))
    return max(5.0, 0.03 * max(min(d_cloud, d_gc), min(d_plane, d_gc)) if d_cloud > 0 else 5.0)


def cache_key(camera: np.ndarray, m_lim: float, rows: int, cols: int) -> str:
    c = np.round(np.asarray(camera, dtype=np.float64), 3)
    text = f"{MODEL_VERSION}|{g.MODEL_NAME}|{c.tolist()}|{m_lim:.4f}|{rows}|{cols}"
    h = hashlib.sha256(text.encode()).hexdigest()
    return h[:20]
