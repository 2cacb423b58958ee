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
halo                        ``r^−2.8``, c/a = 0.64 (1 kpc core; Jurić et al. 2008), ``r^−4.6`` beyond
                            27 kpc (Deason et al. 2011), cut at 100 kpc; normalised to its whole light,
                            7.9 × 10⁸ L⊙ (Deason et al. 2019), which makes it ≈ 0.2 % of the stars locally
bulge (boxy/peanut)         ``exp(−½ r_s²)``, r_s⁴ = ((x_X/1000)² + (y'/630)²)² + (Z/350)⁴ pc, the X's
                            lobes moving out along the bar with height (in-plane axis ratio of Wegg &
                            Gerhard 2013); 30 % of the disc light
long bar                    half-length 5 kpc (``exp(−(x'/5000)⁴ − (y'/600)²)``), scale height 180 pc
                            (Wegg 2015); 8 % of the disc light; angle 28° to the Sun–centre line,
                            near end at l > 0
==========================  =========================================================================

Every component draws on the local luminosity function Φ(M_V) (Allen's Astrophysical
Quantities): the old ones (thick disc, halo, bulge, bar) have no young bright stars (:data:`OLD_LF_NODES`),
the thin disc supplies the rest, and its young/intermediate/old split is by M_V, so the local total is
exactly Φ (and its integral, ≈ 0.1 stars pc⁻³, is the local density).

**Spiral arms**: four logarithmic spirals of Hou & Han (2014), ``ln(R/Ri) = (θ − θi)·tan ψi``, with θ
Hou & Han's galactocentric azimuth (the Sun at θ = 90°, see :func:`azimuth`), each growing in over its first
60°; the two major arms (Perseus, Scutum–Centaurus) traced inward along their own spirals to 2.5 kpc
(:data:`ARM_START_PC`), so that all four begin near 3 kpc, around the bulge. Density contrast
``1 + a·P`` with P a Gaussian across the nearest arm: the young stars follow all four (σ 250 pc, a = 6, in
knots), the intermediate and old stars the two major arms (σ 900 pc, a = 1.5 and 1), the dust lanes lie
300 pc inside each arm (σ 170 pc, a = 3).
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
from collections.abc import Iterator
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
    "arm_factor",
    "arm_fields",
    "arm_fields_fast",
    "azimuth",
    "bulge_bound",
    "direction_to_lb",
    "dust_density",
    "dust_disc",
    "from_galactocentric",
    "galactic_centre_direction",
    "galactic_centre_position",
    "galactic_to_icrs",
    "galactocentric_distance",
    "icrs_to_galactic",
    "knots",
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
    "sample_pop_lf_from",
    "search_targets",
    "star_density",
    "to_galactocentric",
]

#: names this version of the model's parameters (part of every cache key built on the model)
MODEL_NAME = "mw-2026-12-d"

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
    arm_contrast: float  # a in 1 + a·P, P ∈ [0, 1] the arm field of ``arms``
    light_bv: float  # light-weighted B−V of the population's integrated light
    old: bool  # no main-sequence stars brighter than the old turn-off (M_V ≈ 3.5): those are giants
    arms: str = ""  # "young": all four arms, narrow, in knots; "major": the two major arms, broad; "": none


#: the stellar halo's shape: ``r^−2.8`` in the flattened radius (c/a = 0.64; Jurić et al. 2008) with a 1 kpc
#: core, ``r^−4.6`` beyond the break at 27 kpc (Deason et al. 2011), nothing beyond 100 kpc
HALO_FLATTENING = 0.64
HALO_CORE_PC = 1000.0
HALO_CUT_PC = 100_000.0
HALO_BREAK_PC = 27_000.0
#: the stellar halo's whole V light out to 100 kpc, L⊙: 7.9 ± 2.0 × 10⁸ (Deason, Belokurov & Sanders 2019,
#: without the Sagittarius stream; at their M/L = 1.5 its stellar mass is 1.4 × 10⁹ M⊙, ≈ 1 % of the
#: Galaxy's stars' mass and less of their light). The halo is normalised to it; its local density follows
#: (:data:`HALO_LOCAL_FRACTION`)
HALO_LIGHT_LSUN = 7.9e8


def _halo_profile(re: np.ndarray) -> np.ndarray:
    """The halo's density at flattened radius ``re`` (pc) relative to the Sun's (``re = R0``), without the
    core's 1.5 % correction there (the shape is normalised where it is used)."""
    s = np.power((re * re + HALO_CORE_PC**2) / R0_PC**2, -1.4)
    # beyond the break the halo falls as r^−4.6 (Deason et al. 2011), continuous at the break
    sb = ((HALO_BREAK_PC**2 + HALO_CORE_PC**2) / R0_PC**2) ** -1.4
    s = np.where(re > HALO_BREAK_PC, sb * np.power(np.maximum(re, 1.0) / HALO_BREAK_PC, -4.6), s)
    return np.asarray(np.where(re < HALO_CUT_PC, s, 0.0))


def _halo_local_fraction() -> float:
    """The halo's share of the local stars that gives it :data:`HALO_LIGHT_LSUN` in all: the total is the
    local light density (that share × ∫Φ·old share·L dM) times the volume ∫ shape/shape(Sun) dV of the
    flattened profile (shells 4π·(c/a)·r_e² dr_e)."""
    re = np.geomspace(1.0, HALO_CUT_PC, 2001)  # smooth in log r: 1e-4 of the 40,001-point sum
    vol = float(np.trapezoid(_halo_profile(re) * 4.0 * math.pi * HALO_FLATTENING * re * re, re))
    vol /= float(_halo_profile(np.array([R0_PC]))[0])
    m = _FINE_M
    light = float(np.trapezoid(lf(m) * old_weight(m) * abs_mag_to_lum(m), m))  # L⊙ pc⁻³ per unit share
    return HALO_LIGHT_LSUN / (light * vol)


#: the halo's share of the stars at the Sun (≈ 0.2 %; Jurić et al. 2008 fit 0.5 % of the thin disc's
#: number density, a normalisation degenerate with their profile's inner slope and flattening — with
#: their profile it would give the halo twice the light Deason et al. 2019 measure)
HALO_LOCAL_FRACTION = _halo_local_fraction()
#: thin and thick disc locally: the thick disc 12 % of the thin disc's density (Jurić et al. 2008)
_F_THIN = (1.0 - HALO_LOCAL_FRACTION) / 1.12
_F_OLD_LOCAL = 0.12 * _F_THIN + HALO_LOCAL_FRACTION
POPULATIONS: tuple[Population, ...] = (
    Population("thin-young", "disc", M_MIN, 2.0, 100.0, 2600.0, _F_THIN, 6.0, 0.10, False, "young"),
    Population("thin-intermediate", "disc", 2.0, 5.0, 250.0, 2600.0, _F_THIN, 1.5, 0.60, False, "major"),
    Population("thin-old", "disc", 5.0, M_MAX, 300.0, 2600.0, _F_THIN, 1.0, 1.00, False, "major"),
    Population("thick", "disc", M_MIN, M_MAX, 900.0, 3600.0, 0.12 * _F_THIN, 0.0, 0.85, True),
    Population("halo", "halo", M_MIN, M_MAX, 0.0, 0.0, HALO_LOCAL_FRACTION, 0.0, 0.70, True),
    Population("bulge", "bulge", M_MIN, M_MAX, 350.0, 0.0, 0.0, 0.0, 1.05, True),
    Population("bar", "bar", M_MIN, M_MAX, 180.0, 0.0, 0.0, 0.0, 1.00, True),
)
#: share of the whole disc's (thin + thick) V light carried by the bulge and by the long bar
BULGE_LIGHT_FRACTION = 0.30
BAR_LIGHT_FRACTION = 0.08
BAR_ANGLE_DEG = 28.0
#: the long bar: its half-length (Wegg et al. 2015), the exponential fall of its light along it, its
#: Gaussian half-width across (pc)
BAR_HALF_LENGTH_PC = 5000.0
BAR_SCALE_PC = 800.0
BAR_WIDTH_PC = 600.0
#: the boxy/peanut bulge (the bar's thick inner part): its Gaussian scales along and across the bar and
#: vertically (pc). In the plane Wegg & Gerhard's (2013) axis ratio 10 : 6.3, each scale √2 × their
#: exponential scale length (0.70 : 0.44 kpc: the same second moments), so the bulk of its light lies within
#: their ±2.2 × 1.4 kpc box; vertically 350 pc, taller than their 2.6/10 (260 pc): with 260 pc the bulge
#: seen from the Sun at b ≈ −4° (Baade's window) is 3× fainter and the band's brightest 10° of longitude
#: moves from the centre to l ≈ −20°, where the all-sky photographs do not have it. Then the slope of its X
#: (the lobes move out along the bar by BULGE_X_SLOPE·|Z|)
BULGE_SCALES_PC = (1000.0, 630.0, 350.0)
BULGE_X_SLOPE = 0.8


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
    return sample_pop_lf_from(pop, rng.random(n), m_lo, m_hi)


def sample_pop_lf_from(pop: Population, u: np.ndarray, m_lo: float, m_hi: float) -> np.ndarray:
    """The absolute magnitudes of Φ_pop restricted to [m_lo, m_hi) at uniform draws ``u`` ∈ [0, 1) (the
    inverse of its cumulative distribution)."""
    c = _pop_cum(pop)
    c_lo, c_hi = float(np.interp(m_lo, _FINE_M, c)), float(np.interp(m_hi, _FINE_M, c))
    keep = np.concatenate([[True], np.diff(c) > 0])  # np.interp needs increasing x
    return np.interp(c_lo + u * (c_hi - c_lo), c[keep], _FINE_M[keep])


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
#: the two major arms, which the old stars follow too (Churchwell et al. 2009; Benjamin 2008); they pass the
#: long bar's ends (5 kpc from the centre) at 5.1 kpc
MAJOR_ARMS = ("Perseus", "Scutum-Centaurus")
#: where an arm begins when not at Hou & Han's first point (pc): the two major arms are traced inward along
#: their own spirals to 2.5 kpc, so they are at full strength (after :data:`ARM_RAMP_RAD`) from ≈ 3 kpc, where
#: the arms of the young stars and gas begin (the 3-kpc arms around the boxy bulge, Dame & Thaddeus 2008;
#: Reid et al. 2019's arm fits start there); Hou & Han's fits start at their first HII regions, 4.0 and
#: 4.3 kpc from the centre, where the inner Galaxy's confusion ends
ARM_START_PC = {"Perseus": 2500.0, "Scutum-Centaurus": 2500.0}
#: Gaussian σ (pc) across an arm: of the young stars' and gas arms, of the old stars' major arms
YOUNG_ARM_WIDTH_PC = 250.0
MAJOR_ARM_WIDTH_PC = 900.0
#: the dust lanes: σ across (pc) and the offset of their ridge inward of the stellar arm's (the inner,
#: concave edge of a trailing arm)
DUST_LANE_WIDTH_PC = 170.0
DUST_LANE_OFFSET_PC = 300.0
#: an arm grows in over this much azimuth past its start θi (a smooth start, no cut edge)
ARM_RAMP_RAD = math.radians(60.0)
#: OB associations and HII regions: the young arms' light in knots, a value-noise field on this lattice (pc)
KNOT_SPACING_PC = 320.0
#: the Hou & Han azimuth of the Sun: their θ = (our θ) + _ARM_THETA0
_ARM_THETA0 = math.radians(90.0)
_ARM_SIGN = -1.0


def _arm_windings(q: np.ndarray, arm: tuple[str, float, float, float]) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """For the two windings of ``arm`` nearest in ln R to each point: (signed distance across the arm, pc,
    positive outward; the arm's strength ∈ [0, 1], 0 at its start)."""
    name, ri, psi, thi = arm
    x, y = q[..., 0], q[..., 1]
    r = np.sqrt(x * x + y * y)
    rs = np.maximum(r, 1.0)
    k = math.tan(math.radians(psi))
    th0 = math.radians(thi)
    if name in ARM_START_PC and ARM_START_PC[name] < ri:  # the same spiral, begun further in
        th0 += math.log(ARM_START_PC[name] / ri) / k
        ri = ARM_START_PC[name]
    base = (azimuth(q) - th0) % (2.0 * math.pi)  # ≥ 0: the arm starts at θ0
    nf = (np.log(rs / ri) / k - base) / (2.0 * math.pi)
    for dn in (0.0, 1.0):
        n = np.maximum(np.floor(nf) + dn, 0.0)
        wind = base + 2.0 * math.pi * n
        r_arm = ri * np.exp(wind * k)
        ramp = np.clip(wind / ARM_RAMP_RAD, 0.0, 1.0)
        yield (r - r_arm) * math.cos(math.radians(psi)), ramp * ramp * (3.0 - 2.0 * ramp)


def arm_distance(q: np.ndarray) -> np.ndarray:
    """Distance (pc, in the plane) from galactocentric points to the nearest of the four spiral arms."""
    best = np.full(q.shape[:-1], np.inf)
    for arm in SPIRAL_ARMS:
        for d, _ in _arm_windings(q, arm):
            best = np.minimum(best, np.abs(d))
    return best


def arm_fields(q: np.ndarray) -> np.ndarray:
    """The arm fields at galactocentric points (..., 3), each in [0, 1], stacked on the last axis:
    0 the young arms (all four, σ :data:`YOUNG_ARM_WIDTH_PC`), 1 the major arms (:data:`MAJOR_ARMS`, σ
    :data:`MAJOR_ARM_WIDTH_PC`), 2 the dust lanes (all four, σ :data:`DUST_LANE_WIDTH_PC`, their ridge
    :data:`DUST_LANE_OFFSET_PC` inward of the arm's). Knots are not included (:func:`knots`)."""
    out = np.zeros((*q.shape[:-1], 3))
    for arm in SPIRAL_ARMS:
        major = arm[0] in MAJOR_ARMS
        for d, s in _arm_windings(q, arm):
            out[..., 0] = np.maximum(out[..., 0], s * np.exp(-0.5 * (d / YOUNG_ARM_WIDTH_PC) ** 2))
            if major:
                out[..., 1] = np.maximum(out[..., 1], s * np.exp(-0.5 * (d / MAJOR_ARM_WIDTH_PC) ** 2))
            dl = (d + DUST_LANE_OFFSET_PC) / DUST_LANE_WIDTH_PC
            out[..., 2] = np.maximum(out[..., 2], s * np.exp(-0.5 * dl * dl))
    return out


#: the arm fields are tabulated once on a plane grid (bilinear lookups: ~20× faster than the spirals)
ARM_TABLE_HALF_PC = 25_000.0
ARM_TABLE_N = 501
_ARM_TABLE: np.ndarray | None = None
_KNOT_TABLE: np.ndarray | None = None


_PLANES: dict[int, tuple[np.ndarray, list[np.ndarray]]] = {}


def _planes(t: np.ndarray) -> list[np.ndarray]:
    """A plane table's channels as flat float64 arrays (the exact values of ``t``), made once per table."""
    got = _PLANES.get(id(t))
    if got is None or got[0] is not t:
        flat = t.reshape(t.shape[0] * t.shape[1], -1)
        got = (t, [np.ascontiguousarray(flat[:, c], dtype=np.float64) for c in range(flat.shape[1])])
        _PLANES[id(t)] = got
    return got[1]


def _table_lookup(t: np.ndarray, q: np.ndarray, half: float) -> np.ndarray:
    """Bilinear lookup of a plane table (n, n, ...) spanning ±half in X and Y; 0 beyond its edge.

    Each channel is gathered from a flat float64 copy of the table by one index (the same values and the same
    arithmetic, element by element, as indexing ``t[ix, iy]`` and weighting the four corners in turn).

    >>> t = np.arange(27, dtype=np.float32).reshape(3, 3, 3)
    >>> _table_lookup(t, np.array([[0.0, 0.0, 0.0], [0.5, -0.25, 0.0], [2.0, 0.0, 0.0]]), 1.0).tolist()
    [[12.0, 13.0, 14.0], [15.75, 16.75, 17.75], [0.0, 0.0, 0.0]]
    """
    n = t.shape[0]
    step = 2.0 * half / (n - 1)
    fx = (q[..., 0] + half) / step
    fy = (q[..., 1] + half) / step
    ix = np.clip(np.floor(fx).astype(np.int64), 0, n - 2)
    iy = np.clip(np.floor(fy).astype(np.int64), 0, n - 2)
    ux = np.clip(fx - ix, 0.0, 1.0)
    uy = np.clip(fy - iy, 0.0, 1.0)
    vx, vy = 1 - ux, 1 - uy
    k = ix * n + iy
    k1, kn, kn1 = k + 1, k + n, k + (n + 1)
    outside = (np.abs(q[..., 0]) > half) | (np.abs(q[..., 1]) > half)
    planes = _planes(t)
    out = np.empty((*q.shape[:-1], len(planes))) if t.ndim == 3 else None
    for c, p in enumerate(planes):
        d = p.take(k) * vx * vy + p.take(kn) * ux * vy + p.take(k1) * vx * uy + p.take(kn1) * ux * uy
        d = np.where(outside, 0.0, d)
        if out is None:
            return d
        out[..., c] = d
    assert out is not None
    return out


def arm_fields_fast(q: np.ndarray) -> np.ndarray:
    """:func:`arm_fields` from a 100 pc plane table, bilinear (0 beyond the table's edge, where the
    disc has faded)."""
    global _ARM_TABLE
    if _ARM_TABLE is None:
        ax = np.linspace(-ARM_TABLE_HALF_PC, ARM_TABLE_HALF_PC, ARM_TABLE_N)
        gx, gy = np.meshgrid(ax, ax, indexing="ij")
        _ARM_TABLE = arm_fields(np.stack([gx, gy, np.zeros_like(gx)], axis=-1)).astype(np.float32)
    return _table_lookup(_ARM_TABLE, q, ARM_TABLE_HALF_PC)


def knots(q: np.ndarray) -> np.ndarray:
    """The young arms' knots (OB associations, HII regions) in [0, 1] at galactocentric points: the cube
    of a value-noise field (uniform values on a :data:`KNOT_SPACING_PC` lattice with a fixed seed,
    bilinear), so a few bright clumps stand out of a fainter arm; mean ≈ 0.25."""
    global _KNOT_TABLE
    if _KNOT_TABLE is None:
        n = int(2.0 * ARM_TABLE_HALF_PC / KNOT_SPACING_PC) + 1
        _KNOT_TABLE = np.random.default_rng(20141).random((n, n)).astype(np.float32)
    half = (_KNOT_TABLE.shape[0] - 1) * KNOT_SPACING_PC / 2.0
    return _table_lookup(_KNOT_TABLE, q, half) ** 3


def arm_factor(pop: Population, q: np.ndarray, fields: np.ndarray | None = None) -> np.ndarray:
    """The population's density contrast ``1 + a·P`` at galactocentric points (P: its arm field; the
    young arms' carries the knots, ``0.3 + 0.7·knots``). ``fields``: :func:`arm_fields_fast` of q, if at hand."""
    if pop.arm_contrast == 0.0 or not pop.arms:
        return np.ones(q.shape[:-1])
    f = arm_fields_fast(q) if fields is None else fields
    if pop.arms == "young":
        return 1.0 + pop.arm_contrast * f[..., 0] * (0.3 + 0.7 * knots(q))
    return 1.0 + pop.arm_contrast * f[..., 1]


_SUN_Q = np.array([-R0_PC, 0.0, Z_SUN_PC])


def _bar_coords(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x', y') along and across the bar: major axis at BAR_ANGLE_DEG to the GC→Sun line, near end at Y > 0."""
    a = math.radians(BAR_ANGLE_DEG)
    ux, uy = -math.cos(a), math.sin(a)  # toward the near end
    xp = q[..., 0] * ux + q[..., 1] * uy
    yp = -q[..., 0] * uy + q[..., 1] * ux
    return xp, yp


def _bulge_shape(xp: np.ndarray, yp: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The boxy/peanut bulge: ``exp(−½ r_s²)``, ``r_s⁴ = ((x_X/x0)² + (y'/y0)²)² + (z/z0)⁴`` with
    ``x_X = |x'| − BULGE_X_SLOPE·|z|`` — a boxy Gaussian (Dwek et al. 1995's G2 form) whose lobes move out
    along the bar with height (the X seen edge-on). Below 2 % of its central density at |z| = 1 kpc."""
    x0, y0, z0 = BULGE_SCALES_PC
    xx = (np.abs(xp) - BULGE_X_SLOPE * np.abs(z)) / x0
    a = xx * xx + (yp / y0) ** 2
    b = (z / z0) ** 2
    return np.exp(-0.5 * np.sqrt(a * a + b * b))


def bulge_bound(r: float) -> float:
    """An upper bound of the bulge's shape at distance ≥ r (pc) from the centre:
    ``r_s² ≥ (a + b)/√2`` and ``a + b ≥ r²/(2·x0²)`` for these scales, so the shape ≤ exp(−r²/(2^(5/2)·x0²)).

    >>> bulge_bound(0.0)
    1.0
    """
    x0 = BULGE_SCALES_PC[0]
    return math.exp(-r * r / (2.0 ** 2.5 * x0 * x0))


def _shape(pop: Population, q: np.ndarray, bar: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """Unnormalised spatial shape of a population at galactocentric points q (..., 3); ``bar``: the points'
    :func:`_bar_coords`, if at hand (the bulge and the bar share them)."""
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    if pop.kind == "disc":
        r = np.sqrt(x * x + y * y)
        return np.exp(-(r - R0_PC) / pop.scale_length - np.abs(z) / pop.scale_height) * arm_factor(pop, q)
    if pop.kind == "halo":
        return _halo_profile(np.sqrt(x * x + y * y + (z / HALO_FLATTENING) ** 2))
    xp, yp = _bar_coords(q) if bar is None else bar
    if pop.kind == "bulge":
        return _bulge_shape(xp, yp, z)
    # long bar
    return np.exp(-np.abs(xp) / BAR_SCALE_PC - (xp / BAR_HALF_LENGTH_PC) ** 4 - (yp / BAR_WIDTH_PC) ** 2
                  - np.abs(z) / pop.scale_height)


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


def _bulge_volume() -> float:
    """∫ of the bulge's shape over all space, pc³ (a midpoint sum on a 25 pc grid over one octant)."""
    x0, y0, z0 = BULGE_SCALES_PC
    h = 25.0
    x = (np.arange(int(6 * x0 / h)) + 0.5) * h
    y = (np.arange(int(6 * y0 / h)) + 0.5) * h
    z = (np.arange(int(6 * max(z0, 1.2 * x0 / BULGE_X_SLOPE) / h)) + 0.5) * h
    tot = 0.0
    for zi in z:
        xx, yy = np.meshgrid(x, y, indexing="ij")
        tot += float(_bulge_shape(xx, yy, np.full_like(xx, zi)).sum())
    return 8.0 * tot * h**3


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
            vol = _bulge_volume()
        else:
            x = (np.arange(4000) + 0.5) * 2.0
            along = 2.0 * float(np.exp(-x / BAR_SCALE_PC - (x / BAR_HALF_LENGTH_PC) ** 4).sum()) * 2.0
            vol = along * BAR_WIDTH_PC * math.sqrt(math.pi) * 2.0 * p.scale_height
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
#: contrast of the dust lanes (on the arms' inner edges) over the smooth dust disc
DUST_ARM_CONTRAST = 3.0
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
# normalised with the exact dust-lane field at the Sun (the plane table is built only when first needed)
_DUST_NORM = DUST_LOCAL_AV_PER_PC / (1.0 + DUST_ARM_CONTRAST * float(arm_fields(np.array([-R0_PC, 0.0, 0.0]))[2]))


def dust_disc(q: np.ndarray, fields: np.ndarray | None = None, r: np.ndarray | None = None) -> np.ndarray:
    """The smooth dust disc with its lanes, A_V per pc at galactocentric points (..., 3) (no named clouds);
    ``fields``: :func:`arm_fields_fast` of q, ``r``: ``np.hypot(q[..., 0], q[..., 1])``, if at hand."""
    r = np.hypot(q[..., 0], q[..., 1]) if r is None else r
    f = arm_fields_fast(q) if fields is None else fields
    disc = _DUST_NORM * np.exp(-(r - R0_PC) / DUST_SCALE_LENGTH_PC - np.abs(q[..., 2]) / DUST_SCALE_HEIGHT_PC)
    # the inner disc is largely cleared of dust inside ~3 kpc (except the bar's lanes): soft hole
    return disc * (1.0 + DUST_ARM_CONTRAST * f[..., 2]) * (1.0 - 0.7 * np.exp(-((r / 2500.0) ** 2)))


def dust_density(p_world: np.ndarray) -> np.ndarray:
    """Extinction density A_V per parsec at world positions (..., 3)."""
    p = np.asarray(p_world, dtype=np.float64)
    out = dust_disc(to_galactocentric(p))
    for c, s, a in zip(_CLOUD_C, _CLOUD_S, _CLOUD_P, strict=True):
        d2 = np.sum((p - c) ** 2, axis=-1)
        out = out + a * np.exp(-0.5 * d2 / (s * s))
    return out
