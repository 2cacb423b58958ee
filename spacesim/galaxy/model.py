"""The Milky Way as a physical model in the world frame (ICRS parsecs, Sun at the origin) — GL-free.

Everything here takes and returns **world** coordinates (docs/design.md, "Frames and units"). The galactic
frame is only a rotation and an offset applied inside this module (the parameters: docs/galaxy.md):

* ICRS → galactic heliocentric: ``r_gal = N · r_icrs`` with the Hipparcos matrix N (ESA SP-1200 vol. 1
  §1.5.3): x toward the galactic centre (l = 0, b = 0), y toward l = 90°, z toward the north galactic pole;
* galactic heliocentric → galactocentric: ``X = x − R0``, ``Y = y``, ``Z = z + z⊙`` with R0 = 8178 pc
  (GRAVITY 2019) and z⊙ = 20.8 pc (Bennett & Bovy 2019). The Sun sits at (−R0, 0, z⊙); the ~0.15° tilt
  this offset implies is neglected (it is below every tolerance here).

**Stars** (number density, stars pc⁻³, all absolute magnitudes of the luminosity function):

==========================  =========================================================================
thin disc                   ``exp(−(R − R0)/2600) · exp(−|Z|/h)`` × spiral-arm contrast; the scale
                            height grows with age (Ng 1997; the Bahcall–Soneira idea of an M_V-
                            dependent height): 100 pc for M_V < 2 (young), 250 pc for 2 ≤ M_V < 5,
                            300 pc (Jurić et al. 2008) for M_V ≥ 5
thick disc                  900 pc, 3600 pc; 12 % of the thin disc's local density
halo                        ``r^−2.8``, c/a = 0.64 (1 kpc core, cut at 100 kpc); 0.5 % locally
bulge (boxy, triaxial)      ``exp(−r_s)``, r_s² = (x'/700)² + (y'/380)² + (Z/400)² pc; 30 % of the
                            disc light
long bar                    half-length 5 kpc (``exp(−(x'/5000)⁴ − (y'/600)²)``), scale height 180 pc
                            (Wegg 2015); 8 % of the disc light; angle 28° to the Sun–centre line,
                            near end at l > 0
==========================  =========================================================================

Every component draws on the local luminosity function Φ(M_V) (Allen's Astrophysical
Quantities): the old ones (thick disc, halo, bulge, bar) have no young bright stars (:data:`OLD_LF_NODES`),
the thin disc supplies the rest, and its young/intermediate/old split is by M_V, so the local total is
exactly Φ (and its integral, ≈ 0.1 stars pc⁻³, is the local density).

**Spiral arms**: four logarithmic spirals of Hou & Han (2014), ``ln(R/Ri) = (θ − θi)·tan ψi``, with θ
Hou & Han's galactocentric azimuth (the Sun at θ = 90°, see :func:`azimuth`). Density contrast
``1 + a·exp(−d²/2w²)`` with d the distance to the nearest arm, w = 400 pc; a = 3 (young),
1 (intermediate), 0.3 (old), 1 (dust).
The local arm (Orion spur) is not among Hou & Han's four.

**Dust** (extinction density A_V per parsec): a disc of scale height 103 pc and length 3200 pc with arm
contrast, normalised to A_V = 1 mag/kpc in the plane at the Sun, plus a handful of the
named nearby clouds that make the dark rifts (Aquila Rift, Great Cygnus Rift, ρ Ophiuchi, Taurus,
Coalsack, Orion, Lupus, Chamaeleon) as Gaussian blobs with rough published distances and columns.
Extinction in other bands: A_λ/A_V = 0.78, 1.00, 1.30 for the linear-sRGB R, G, B channels (a
Cardelli et al. 1989 R_V = 3.1 curve at ~610, 550 and 450 nm), i.e. E(B−V) = A_V/3.1.

>>> gc = galactic_centre_direction()
>>> ra, dec = np.degrees(np.arctan2(gc[1], gc[0])) % 360, np.degrees(np.arcsin(gc[2]))
>>> round(float(ra), 2), round(float(dec), 2)
(266.4, -28.94)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from spacesim.seed.coords import ICRS_TO_GAL, galactic_to_icrs, icrs_to_galactic

__all__ = [
    "BAR_ANGLE_DEG",
    "DUST_CLOUDS",
    "EXTINCTION_RGB",
    "ICRS_TO_GAL",
    "LF_NODES",
    "PLACE_ALIASES",
    "POPULATIONS",
    "R0_PC",
    "SPIRAL_ARMS",
    "Z_SUN_PC",
    "Population",
    "abs_mag_to_lum",
    "add_search_targets",
    "arm_distance",
    "arm_distance_fast",
    "azimuth",
    "direction_to_lb",
    "dust_density",
    "from_galactocentric",
    "galactic_centre_direction",
    "galactic_centre_position",
    "galactic_to_icrs",
    "galactocentric_distance",
    "icrs_to_galactic",
    "lb_to_direction",
    "lf",
    "local_density",
    "north_galactic_pole",
    "old_weight",
    "pop_lf",
    "pop_lf_integral",
    "pop_weight",
    "population_density",
    "population_shape",
    "sample_pop_lf",
    "search_targets",
    "star_density",
    "to_galactocentric",
]

#: names this version of the model's parameters (part of every cache key built on the model)
MODEL_NAME = "mw-2026-12-b"

# -- frames ---------------------------------------------------------------------------------------------
#: Sun–galactic-centre distance (GRAVITY 2019), pc.
R0_PC = 8178.0
#: Sun's height above the plane (Bennett & Bovy 2019), pc.
Z_SUN_PC = 20.8


def to_galactocentric(p: np.ndarray) -> np.ndarray:
    """World positions (pc) → galactocentric (X, Y, Z) pc: GC at 0, the Sun at (−R0, 0, z⊙).

    >>> to_galactocentric(np.zeros(3)).round(6).tolist()
    [-8178.0, 0.0, 20.8]
    """
    g = icrs_to_galactic(p)
    return g + np.array([-R0_PC, 0.0, Z_SUN_PC])


def from_galactocentric(q: np.ndarray) -> np.ndarray:
    """Galactocentric (X, Y, Z) pc → world (ICRS) positions, pc."""
    g = np.asarray(q, dtype=np.float64) - np.array([-R0_PC, 0.0, Z_SUN_PC])
    return galactic_to_icrs(g)


def galactic_centre_position() -> np.ndarray:
    """The galactic centre (Sgr A*) in the world frame, pc (≈ 8.18 kpc toward RA 266.4°, Dec −28.9°)."""
    return from_galactocentric(np.zeros(3))


def galactocentric_distance(position: np.ndarray | tuple[float, float, float]) -> float:
    """Distance (pc) of a world position from the galactic centre (the HUD's line).

    >>> round(galactocentric_distance((0.0, 0.0, 0.0)), 1)
    8178.0
    """
    return float(np.linalg.norm(to_galactocentric(np.asarray(position, dtype=np.float64))))


#: The galaxy's named places: name → the aliases the resolver also knows it by.
PLACE_ALIASES: dict[str, tuple[str, ...]] = {
    "Galactic Centre": ("Galactic Center", "Sgr A*", "Sagittarius A*"),
    "the Sun": ("Sun", "Sol"),
}


def search_targets() -> dict[str, np.ndarray]:
    """The galaxy's named places (the keys of :data:`PLACE_ALIASES`) → world position in pc.

    >>> sorted(search_targets())
    ['Galactic Centre', 'the Sun']
    """
    return {"Galactic Centre": galactic_centre_position(), "the Sun": np.zeros(3)}


def add_search_targets(resolver: Any) -> None:
    """Add the galaxy's named places, with their aliases, to a resolver with ``add(name, position=…,
    aliases=…)`` (``spacesim.nav.resolve.Resolver``; it registers this function in
    ``resolve.TARGET_PROVIDERS``).

    >>> class R:
    ...     def __init__(self): self.got = {}
    ...     def add(self, name, position=None, aliases=()): self.got[name] = (tuple(position), tuple(aliases))
    >>> r = R(); add_search_targets(r); sorted(r.got), r.got["the Sun"]
    (['Galactic Centre', 'the Sun'], ((0.0, 0.0, 0.0), ('Sun', 'Sol')))
    """
    for name, position in search_targets().items():
        resolver.add(name, position=tuple(float(v) for v in position), aliases=PLACE_ALIASES[name])


def galactic_centre_direction() -> np.ndarray:
    """Unit world vector toward l = 0, b = 0 (row 1 of N)."""
    return ICRS_TO_GAL[0].copy()


def north_galactic_pole() -> np.ndarray:
    """Unit world vector toward b = +90° (row 3 of N; RA 192.86°, Dec 27.13°)."""
    return ICRS_TO_GAL[2].copy()


def lb_to_direction(l_deg: np.ndarray | float, b_deg: np.ndarray | float) -> np.ndarray:
    """Galactic longitude/latitude (degrees) → unit world (ICRS) vectors (..., 3)."""
    lr, br = np.radians(l_deg), np.radians(b_deg)
    g = np.stack([np.cos(br) * np.cos(lr), np.cos(br) * np.sin(lr), np.sin(br)], axis=-1)
    return galactic_to_icrs(g)


def direction_to_lb(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World vectors (..., 3) → (l, b) in degrees, l in [0, 360)."""
    g = icrs_to_galactic(v)
    n = np.linalg.norm(g, axis=-1)
    l_deg = np.degrees(np.arctan2(g[..., 1], g[..., 0])) % 360.0
    b_deg = np.degrees(np.arcsin(np.clip(g[..., 2] / np.where(n > 0, n, 1.0), -1.0, 1.0)))
    return l_deg, b_deg


# -- luminosity function ------------------------------------------------------------------------------
#: (M_V, Φ in stars pc⁻³ mag⁻¹): Allen's Astrophysical Quantities. Between nodes log Φ is
#: interpolated linearly; brighter than −2 it continues the −2…0 slope down to M_V = −8; from 14 it stays
#: flat to M_V = 16, where the table ends (the faint M dwarfs beyond add little light and are never seen).
LF_NODES = (
    (-8.0, 0.05e-4 * 10 ** (-0.5 * 6 * math.log10(1.0 / 0.05))),
    (-2.0, 0.05e-4),
    (0.0, 1e-4),
    (2.0, 6e-4),
    (4.0, 19e-4),
    (6.0, 42e-4),
    (8.0, 42e-4),
    (10.0, 78e-4),
    (12.0, 107e-4),
    (14.0, 129e-4),
    (16.0, 129e-4),
)
M_MIN, M_MAX = LF_NODES[0][0], LF_NODES[-1][0]
_LF_M = np.array([m for m, _ in LF_NODES])
_LF_LOG = np.log10(np.array([p for _, p in LF_NODES]))


def lf(m_v: np.ndarray | float) -> np.ndarray:
    """Local luminosity function Φ(M_V), stars pc⁻³ mag⁻¹ (0 outside [−8, 16]).

    >>> round(float(lf(4.0)), 8), float(lf(20.0))
    (0.0019, 0.0)
    """
    m = np.asarray(m_v, dtype=np.float64)
    out = 10.0 ** np.interp(m, _LF_M, _LF_LOG)
    return np.where((m >= M_MIN) & (m <= M_MAX), out, 0.0)


_FINE_M = np.linspace(M_MIN, M_MAX, 2401)


#: share of the local luminosity function an *old* population (thick disc, halo, bulge, bar) has at each
#: M_V: all of it fainter than the old turn-off (M_V ≈ 3.5), a rough 40 % of it (subgiants and giants,
#: the red clump) from 0 to 3.5, falling to nothing at M_V = −3 (no young massive stars). The thin disc
#: takes the rest, so the local total stays exactly Φ.
OLD_LF_NODES = ((-3.0, 0.0), (-1.0, 0.2), (0.0, 0.4), (3.0, 0.4), (3.5, 1.0), (16.0, 1.0))


def old_weight(m_v: np.ndarray | float) -> np.ndarray:
    """The old populations' share of Φ at M_V (see :data:`OLD_LF_NODES`).

    >>> old_weight(np.array([-5.0, 1.0, 10.0])).tolist()
    [0.0, 0.4, 1.0]
    """
    xs, ys = zip(*OLD_LF_NODES, strict=True)
    return np.interp(np.asarray(m_v, dtype=np.float64), xs, ys)


def abs_mag_to_lum(m_v: np.ndarray | float) -> np.ndarray:
    """V-band luminosity in solar units (M_V⊙ = 4.83)."""
    return np.asarray(10.0 ** (-0.4 * (np.asarray(m_v, dtype=np.float64) - 4.83)))


# -- populations ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Population:
    """One stellar population: where it lives, which absolute magnitudes, what colour its light has."""

    name: str
    kind: str  # "disc", "halo", "bulge", "bar"
    m_lo: float  # absolute-magnitude range of Φ this population takes
    m_hi: float
    scale_height: float  # pc (discs, bar)
    scale_length: float  # pc (discs)
    local_fraction: float  # share of the local density (discs, halo); 0 for bulge and bar
    arm_contrast: float  # a in 1 + a·exp(−d²/2w²)
    light_bv: float  # light-weighted B−V of the population's integrated light
    old: bool  # no main-sequence stars brighter than the old turn-off (M_V ≈ 3.5): those are giants


_F_THIN = 1.0 / (1.0 + 0.12 + 0.005)
_F_OLD_LOCAL = (0.12 + 0.005) * _F_THIN
POPULATIONS: tuple[Population, ...] = (
    Population("thin-young", "disc", M_MIN, 2.0, 100.0, 2600.0, _F_THIN, 3.0, 0.30, False),
    Population("thin-intermediate", "disc", 2.0, 5.0, 250.0, 2600.0, _F_THIN, 1.0, 0.60, False),
    Population("thin-old", "disc", 5.0, M_MAX, 300.0, 2600.0, _F_THIN, 0.3, 1.00, False),
    Population("thick", "disc", M_MIN, M_MAX, 900.0, 3600.0, 0.12 * _F_THIN, 0.0, 0.85, True),
    Population("halo", "halo", M_MIN, M_MAX, 0.0, 0.0, 0.005 * _F_THIN, 0.0, 0.70, True),
    Population("bulge", "bulge", M_MIN, M_MAX, 250.0, 0.0, 0.0, 0.0, 1.05, True),
    Population("bar", "bar", M_MIN, M_MAX, 180.0, 0.0, 0.0, 0.0, 1.00, True),
)
#: share of the whole disc's (thin + thick) V light carried by the bulge and by the long bar
BULGE_LIGHT_FRACTION = 0.30
BAR_LIGHT_FRACTION = 0.08
BAR_ANGLE_DEG = 28.0
HALO_FLATTENING = 0.64
HALO_CORE_PC = 1000.0
HALO_CUT_PC = 100_000.0


def pop_weight(pop: Population, m_v: np.ndarray) -> np.ndarray:
    """The population's luminosity function relative to the local Φ at M_V (0 outside its range)."""
    m = np.asarray(m_v, dtype=np.float64)
    inside = (m >= pop.m_lo) & (m <= pop.m_hi)
    # the thin disc supplies what the old populations lack locally
    w = old_weight(m) if pop.old else (1.0 - _F_OLD_LOCAL * old_weight(m)) / (1.0 - _F_OLD_LOCAL)
    return np.where(inside, w, 0.0)


def pop_lf(pop: Population, m_v: np.ndarray) -> np.ndarray:
    """Φ_pop(M_V): the population's luminosity function, stars pc⁻³ mag⁻¹ *where its shape is 1 at the Sun*
    (times its local fraction: ``Σ_pop local_fraction·pop_lf = Φ`` there)."""
    return lf(m_v) * pop_weight(pop, m_v)


_POP_CUM: dict[str, np.ndarray] = {}


def _pop_cum(pop: Population) -> np.ndarray:
    c = _POP_CUM.get(pop.name)
    if c is None:
        f = pop_lf(pop, _FINE_M)
        c = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(_FINE_M))])
        _POP_CUM[pop.name] = c
    return c


def pop_lf_integral(pop: Population, m_lo: float, m_hi: float) -> float:
    """∫ Φ_pop dM over [m_lo, m_hi)."""
    c = _pop_cum(pop)
    return float(np.interp(m_hi, _FINE_M, c) - np.interp(m_lo, _FINE_M, c))


def sample_pop_lf(pop: Population, rng: np.random.Generator, n: int, m_lo: float, m_hi: float) -> np.ndarray:
    """N absolute magnitudes drawn from Φ_pop restricted to [m_lo, m_hi)."""
    c = _pop_cum(pop)
    c_lo, c_hi = float(np.interp(m_lo, _FINE_M, c)), float(np.interp(m_hi, _FINE_M, c))
    u = c_lo + rng.random(n) * (c_hi - c_lo)
    keep = np.concatenate([[True], np.diff(c) > 0])  # np.interp needs increasing x
    return np.interp(u, c[keep], _FINE_M[keep])


def azimuth(q: np.ndarray) -> np.ndarray:
    """Hou & Han's (2014) galactocentric azimuth (radians) of galactocentric points: the Sun at 90°,
    increasing clockwise seen from the north galactic pole (toward −Y from the Sun)."""
    return _ARM_SIGN * np.arctan2(q[..., 1], -q[..., 0]) + _ARM_THETA0


#: Hou & Han (2014) four-arm log spirals: (name, Ri pc, pitch ψ deg, θi deg), θ as in :func:`azimuth`.
#: The orientation of their angle is checked by a test on the arms' tangent longitudes from the Sun
#: (observed: Scutum ≈ 31° / Centaurus ≈ 310°, Sagittarius ≈ 50° / Carina ≈ 283°, Norma ≈ 328°).
SPIRAL_ARMS = (
    ("Norma", 3270.0, 9.87, 38.5),
    ("Perseus", 4290.0, 10.51, 189.0),
    ("Sagittarius-Carina", 3580.0, 10.01, 215.2),
    ("Scutum-Centaurus", 3980.0, 8.14, 320.1),
)
ARM_WIDTH_PC = 400.0
#: the Hou & Han azimuth of the Sun: their θ = (our θ) + _ARM_THETA0
_ARM_THETA0 = math.radians(90.0)
_ARM_SIGN = -1.0


def arm_distance(q: np.ndarray) -> np.ndarray:
    """Distance (pc, in the plane) from galactocentric points to the nearest of the four spiral arms."""
    x, y = q[..., 0], q[..., 1]
    r = np.sqrt(x * x + y * y)
    rs = np.maximum(r, 1.0)
    theta = azimuth(q)
    best = np.full(r.shape, np.inf)
    for _, ri, psi, thi in SPIRAL_ARMS:
        k = math.tan(math.radians(psi))
        th0 = math.radians(thi)
        # windings n: R_arm = Ri·exp((θ + 2πn − θi)·k), n chosen nearest in ln R
        base = (theta - th0) % (2.0 * math.pi)  # ≥ 0: the arm starts at θi
        nf = (np.log(rs / ri) / k - base) / (2.0 * math.pi)
        for dn in (0.0, 1.0):
            n = np.maximum(np.floor(nf) + dn, 0.0)
            r_arm = ri * np.exp((base + 2.0 * math.pi * n) * k)
            d = np.abs(r - r_arm) * math.cos(math.radians(psi))
            best = np.minimum(best, d)
        # inside Ri the arm has not started: distance grows from its start
        best = np.where(r < ri * 0.9, np.maximum(best, ri * 0.9 - r), best)
    return best


#: the arm-distance field is tabulated once on a plane grid (bilinear lookups: ~20× faster than the spirals)
ARM_TABLE_HALF_PC = 25_000.0
ARM_TABLE_N = 501
_ARM_TABLE: np.ndarray | None = None


def arm_distance_fast(q: np.ndarray) -> np.ndarray:
    """:func:`arm_distance` from a 100 pc plane table, bilinear (exact beyond the table's edge)."""
    global _ARM_TABLE
    if _ARM_TABLE is None:
        ax = np.linspace(-ARM_TABLE_HALF_PC, ARM_TABLE_HALF_PC, ARM_TABLE_N)
        gx, gy = np.meshgrid(ax, ax, indexing="ij")
        _ARM_TABLE = arm_distance(np.stack([gx, gy, np.zeros_like(gx)], axis=-1)).astype(np.float32)
    t = _ARM_TABLE
    step = 2.0 * ARM_TABLE_HALF_PC / (ARM_TABLE_N - 1)
    fx = (q[..., 0] + ARM_TABLE_HALF_PC) / step
    fy = (q[..., 1] + ARM_TABLE_HALF_PC) / step
    ix = np.clip(np.floor(fx).astype(np.int64), 0, ARM_TABLE_N - 2)
    iy = np.clip(np.floor(fy).astype(np.int64), 0, ARM_TABLE_N - 2)
    ux = np.clip(fx - ix, 0.0, 1.0)
    uy = np.clip(fy - iy, 0.0, 1.0)
    d = (t[ix, iy] * (1 - ux) * (1 - uy) + t[ix + 1, iy] * ux * (1 - uy)
         + t[ix, iy + 1] * (1 - ux) * uy + t[ix + 1, iy + 1] * ux * uy)
    outside = (np.abs(q[..., 0]) > ARM_TABLE_HALF_PC) | (np.abs(q[..., 1]) > ARM_TABLE_HALF_PC)
    return np.where(outside, 1e6, d)


def _arm_factor(q: np.ndarray, contrast: float) -> np.ndarray:
    if contrast == 0.0:
        return np.ones(q.shape[:-1])
    d = arm_distance_fast(q)
    return 1.0 + contrast * np.exp(-0.5 * (d / ARM_WIDTH_PC) ** 2)


_SUN_Q = np.array([-R0_PC, 0.0, Z_SUN_PC])


def _bar_coords(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x', y') along and across the bar: major axis at BAR_ANGLE_DEG to the GC→Sun line, near end at Y > 0."""
    a = math.radians(BAR_ANGLE_DEG)
    ux, uy = -math.cos(a), math.sin(a)  # toward the near end
    xp = q[..., 0] * ux + q[..., 1] * uy
    yp = -q[..., 0] * uy + q[..., 1] * ux
    return xp, yp


def _shape(pop: Population, q: np.ndarray) -> np.ndarray:
    """Unnormalised spatial shape of a population at galactocentric points q (..., 3)."""
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    if pop.kind == "disc":
        r = np.sqrt(x * x + y * y)
        return np.exp(-(r - R0_PC) / pop.scale_length - np.abs(z) / pop.scale_height) * _arm_factor(
            q, pop.arm_contrast)
    if pop.kind == "halo":
        re = np.sqrt(x * x + y * y + (z / HALO_FLATTENING) ** 2)
        s = np.power((re * re + HALO_CORE_PC**2) / R0_PC**2, -1.4)
        return np.where(re < HALO_CUT_PC, s, 0.0)
    xp, yp = _bar_coords(q)
    if pop.kind == "bulge":
        rs2 = (xp / 700.0) ** 2 + (yp / 380.0) ** 2 + (z / 400.0) ** 2
        return np.exp(-np.sqrt(rs2))
    # long bar
    return np.exp(-((xp / 5000.0) ** 4) - (yp / 600.0) ** 2 - np.abs(z) / pop.scale_height)


def _disc_total_light() -> float:
    """∫ (thin + thick disc V light) dV in L⊙ (analytic, arms ignored: exp discs)."""
    tot = 0.0
    for p in POPULATIONS:
        if p.kind != "disc":
            continue
        norm = _norm(p)
        l_per_star = _mean_lum(p)
        vol = 2.0 * math.pi * p.scale_length**2 * math.exp(R0_PC / p.scale_length) * 2.0 * p.scale_height
        tot += norm * vol * pop_lf_integral(p, p.m_lo, p.m_hi) * l_per_star
    return tot


def _mean_lum(p: Population) -> float:
    m = _FINE_M[(p.m_lo <= _FINE_M) & (p.m_hi >= _FINE_M)]
    phi = pop_lf(p, m)
    return float(np.trapezoid(phi * abs_mag_to_lum(m), m) / np.trapezoid(phi, m))


_NORMS: dict[str, float] = {}


def _norm(p: Population) -> float:
    """Factor that turns the population's shape × Φ into stars pc⁻³ (local normalisation at the Sun)."""
    if p.name in _NORMS:
        return _NORMS[p.name]
    if p.kind in ("disc", "halo"):
        v = p.local_fraction / float(_shape(p, _SUN_Q))
    else:
        frac = BULGE_LIGHT_FRACTION if p.kind == "bulge" else BAR_LIGHT_FRACTION
        if p.kind == "bulge":
            vol = 8.0 * math.pi * 700.0 * 380.0 * 400.0
        else:
            vol = 2.0 * 5000.0 * math.gamma(1.25) * 600.0 * math.sqrt(math.pi) * 2.0 * p.scale_height
        v = frac * _disc_total_light() / (vol * pop_lf_integral(p, p.m_lo, p.m_hi) * _mean_lum(p))
    _NORMS[p.name] = v
    return v


def population_density(pop: Population, q: np.ndarray) -> np.ndarray:
    """Stars pc⁻³ of ``pop`` (all its magnitudes) at galactocentric points q (..., 3)."""
    return _norm(pop) * pop_lf_integral(pop, pop.m_lo, pop.m_hi) * _shape(pop, q)


def population_shape(pop: Population, q: np.ndarray) -> np.ndarray:
    """Stars pc⁻³ per unit of Φ_pop: multiply by :func:`pop_lf_integral` over a magnitude range."""
    return _norm(pop) * _shape(pop, q)


def star_density(p_world: np.ndarray, m_lo: float = M_MIN, m_hi: float = M_MAX) -> np.ndarray:
    """Stars pc⁻³ with M_V in [m_lo, m_hi) at world positions (..., 3)."""
    q = to_galactocentric(p_world)
    out = np.zeros(q.shape[:-1])
    for pop in POPULATIONS:
        lo, hi = max(m_lo, pop.m_lo), min(m_hi, pop.m_hi)
        if hi > lo:
            out = out + population_shape(pop, q) * pop_lf_integral(pop, lo, hi)
    return out


def local_density(m_lo: float = M_MIN, m_hi: float = M_MAX) -> float:
    """The model's stellar density at the Sun, stars pc⁻³ (= ∫Φ over the range, by construction)."""
    return float(star_density(np.zeros(3), m_lo, m_hi))


# -- dust -------------------------------------------------------------------------------------------
DUST_SCALE_HEIGHT_PC = 103.0
DUST_SCALE_LENGTH_PC = 3200.0
DUST_ARM_CONTRAST = 1.0
#: A_V per pc in the plane at the Sun (1 mag/kpc)
DUST_LOCAL_AV_PER_PC = 1.0e-3
#: A_λ / A_V for the linear-sRGB R, G, B channels (Cardelli et al. 1989, R_V = 3.1, ~610/550/450 nm)
EXTINCTION_RGB = np.array([0.78, 1.00, 1.30])

#: nearby dark clouds: (name, l°, b°, distance pc, σ pc, A_V through the centre). Distances roughly as
#: in Zucker et al. (2019, 2020); columns a few magnitudes (rough values: what makes the rifts visible).
DUST_CLOUDS = (
    # the Great Rift: a chain of clouds just north of the plane from Aquila (≈ 230 pc) to Cygnus (≈ 800 pc)
    ("Aquila Rift", 12.0, 3.0, 200.0, 12.0, 1.5),
    ("Aquila Rift", 18.0, 4.0, 215.0, 14.0, 2.0),
    ("Aquila Rift", 24.0, 5.0, 230.0, 14.0, 2.0),
    ("Aquila Rift", 30.0, 5.0, 245.0, 14.0, 2.0),
    ("Aquila Rift", 36.0, 4.0, 260.0, 14.0, 1.5),
    ("Serpens", 42.0, 3.0, 400.0, 22.0, 1.5),
    ("Great Cygnus Rift", 50.0, 2.0, 500.0, 26.0, 1.5),
    ("Great Cygnus Rift", 58.0, 2.0, 600.0, 30.0, 2.0),
    ("Great Cygnus Rift", 66.0, 3.0, 700.0, 35.0, 2.5),
    ("Great Cygnus Rift", 74.0, 3.0, 800.0, 40.0, 2.5),
    ("Great Cygnus Rift", 82.0, 2.0, 850.0, 40.0, 2.0),
    ("rho Ophiuchi", 354.0, 16.0, 135.0, 8.0, 3.0),
    ("Pipe", 0.0, 5.0, 145.0, 6.0, 1.5),
    ("Lupus", 340.0, 14.0, 160.0, 9.0, 1.0),
    ("Taurus", 172.0, -15.0, 140.0, 10.0, 2.0),
    ("Coalsack", 301.0, -1.0, 185.0, 7.0, 2.0),
    ("Chamaeleon", 300.0, -16.0, 190.0, 8.0, 1.5),
    ("Orion", 210.0, -19.0, 410.0, 22.0, 2.0),
)


def _cloud_arrays() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    centres = np.array([lb_to_direction(c[1], c[2]) * c[3] for c in DUST_CLOUDS])
    sig = np.array([c[4] for c in DUST_CLOUDS])
    peak = np.array([c[5] / (c[4] * math.sqrt(2.0 * math.pi)) for c in DUST_CLOUDS])  # A_V per pc at centre
    return centres, sig, peak


_CLOUD_C, _CLOUD_S, _CLOUD_P = _cloud_arrays()
# normalised with the exact arm distance at the Sun (the plane table is built only when first needed)
_DUST_NORM = DUST_LOCAL_AV_PER_PC / (
    1.0 + DUST_ARM_CONTRAST * math.exp(-0.5 * (float(arm_distance(np.array([-R0_PC, 0.0, 0.0]))) / ARM_WIDTH_PC) ** 2))


def dust_density(p_world: np.ndarray) -> np.ndarray:
    """Extinction density A_V per parsec at world positions (..., 3)."""
    p = np.asarray(p_world, dtype=np.float64)
    q = to_galactocentric(p)
    r = np.hypot(q[..., 0], q[..., 1])
    disc = _DUST_NORM * np.exp(-(r - R0_PC) / DUST_SCALE_LENGTH_PC - np.abs(q[..., 2]) / DUST_SCALE_HEIGHT_PC)
    disc = disc * _arm_factor(q, DUST_ARM_CONTRAST)
    # the inner disc is largely cleared of dust inside ~3 kpc (except the bar's lanes): soft hole
    disc = disc * (1.0 - 0.7 * np.exp(-((r / 2500.0) ** 2)))
    out = disc
    for c, s, a in zip(_CLOUD_C, _CLOUD_S, _CLOUD_P, strict=True):
        d2 = np.sum((p - c) ** 2, axis=-1)
        out = out + a * np.exp(-0.5 * d2 / (s * s))
    return out
