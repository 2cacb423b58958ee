"""A star's information card: what the catalogue says about one star, and what follows from it. No GL.

For a Hipparcos star: its name and designations (Bayer, Flamsteed, HIP), the constellation it lies in (by
the IAU boundaries, :func:`constellation_at`), its distance in pc and ly (from the Sun and from where the
camera is), its apparent V (from there) and absolute magnitude M_V, B−V, and what follows from them:

* the effective temperature T_eff (Ballesteros 2012, from B−V, as the renderer colours the star);
* the luminosity L/L☉ = 10^(−0.4·(M_V + BC_V − M_bol,☉)), with the bolometric correction BC_V(T_eff) of
  Flower (1996) in the coefficients of Torres (2010, AJ 140, 1158, Table 1) and M_bol,☉ = 4.74 (IAU 2015
  B2);
* the radius R/R☉ = √(L/L☉)·(T☉/T_eff)², T☉ = 5772 K (Stefan–Boltzmann).

Where the catalogue has no colour (B−V and V−I both 0) the three are not known and the card says so.

>>> round(bolometric_correction(5772.0), 2), round(bolometric_correction(10000.0), 2)
(-0.08, -0.25)
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from spacesim.core.units import LY_PER_PC, format_in

if TYPE_CHECKING:
    from spacesim.sky.catalog import HipparcosCatalog

__all__ = ["MBOL_SUN", "StarCard", "bolometric_correction", "card_lines", "constellation_at", "constellations_at",
           "star_card"]

#: IAU 2015 Resolution B2: the nominal absolute bolometric magnitude of the Sun.
MBOL_SUN = 4.74
T_SUN = 5772.0
# Torres (2010), Table 1: BC_V = Σ c_i (log T_eff)^i, three ranges of log T_eff.
_BC = (
    (3.70, (-0.190537291496456e05, 0.155144866764412e05, -0.421278819301717e04, 0.381476328422343e03)),
    (3.90, (-0.370510203809015e05, 0.385672629965804e05, -0.150651486316025e05, 0.261724637119416e04,
            -0.170623810323864e03)),
    (math.inf, (-0.118115450538963e06, 0.137145973583929e06, -0.636233812100225e05, 0.147412923562646e05,
                -0.170587278406872e04, 0.788731721804990e02)),
)


def bolometric_correction(teff_k: float) -> float:
    """BC_V (magnitudes) of a star of effective temperature ``teff_k`` (Flower 1996 / Torres 2010)."""
    lt = math.log10(max(float(teff_k), 1.0))
    coeffs = next(c for top, c in _BC if lt < top)
    return float(sum(c * lt**i for i, c in enumerate(coeffs)))


@lru_cache(maxsize=1)
def _boundaries() -> tuple[tuple[str, np.ndarray, bool], ...]:
    """(id, vertices, contains the north pole) per boundary polygon."""
    from spacesim.sky.constellations import load_boundaries

    out = []
    for cid, pts in load_boundaries():
        d_ra = np.diff(pts[:, 0])
        d_ra = (d_ra + 180.0) % 360.0 - 180.0
        winds = abs(float(d_ra.sum())) > 180.0  # the ring goes once round the pole
        out.append((cid, pts, winds and float(pts[:, 1].mean()) > 0.0))
    return tuple(out)


def constellation_at(ra_deg: float, dec_deg: float) -> str | None:
    """The IAU id of the constellation a J2000 direction lies in (:func:`constellations_at`).

    >>> constellation_at(88.79, 7.41), constellation_at(37.95, 89.26), constellation_at(0.0, -89.0)
    ('Ori', 'UMi', 'Oct')
    """
    found = constellations_at(np.array([ra_deg]), np.array([dec_deg]))[0]
    return found or None


def constellations_at(ra_deg: np.ndarray, dec_deg: np.ndarray) -> np.ndarray:
    """The IAU id of the constellation each J2000 direction lies in ("" for none): a ray from it toward
    the north celestial pole crosses the boundary polygon an odd number of times (an even number for the
    polygon round the north pole itself); the edges are taken straight in RA/Dec between the vertices."""
    ra = np.asarray(ra_deg, dtype=np.float64).ravel() % 360.0
    dec = np.asarray(dec_deg, dtype=np.float64).ravel()
    out = np.full(ra.shape, "", dtype=object)
    left = np.ones(ra.shape, dtype=bool)
    for cid, pts, north_polar in _boundaries():
        ra0, dec0 = pts[:-1, 0][None, :], pts[:-1, 1][None, :]
        span = ((pts[1:, 0] - pts[:-1, 0] + 180.0) % 360.0 - 180.0)[None, :]  # each edge's RA extent, short way
        rise = (pts[1:, 1] - pts[:-1, 1])[None, :]
        r = ra[left][:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(span > 0, ((r - ra0) % 360.0) / span, -((ra0 - r) % 360.0) / span)
            crosses = (span != 0) & (t >= 0.0) & (t < 1.0) & (dec0 + t * rise > dec[left][:, None])
        inside = (crosses.sum(axis=1) % 2 == 1) != north_polar
        idx = np.flatnonzero(left)[inside]
        out[idx] = cid
        left[idx] = False
    return out


@dataclass(frozen=True)
class StarCard:
    """What the card shows (module docstring); None where the catalogue does not say."""

    hip: int
    name: str
    designations: tuple[str, ...]  # "α Ori", "58 Ori", "HIP 27989"
    constellation: str | None  # the name ("Orion")
    distance_pc: float  # from the observer
    distance_sun_pc: float
    apparent_mag: float  # V from the observer
    abs_mag: float
    bv: float | None
    teff_k: float | None
    luminosity_sun: float | None
    radius_sun: float | None
    distance_from_prior: bool  # the distance is the prior's mode (the parallax is too uncertain)


@lru_cache(maxsize=1)
def _tables() -> tuple[HipparcosCatalog, dict[int, list[str]], dict[int, str], dict[int, str]]:
    """The catalogue and the name tables, read once (a card is redrawn several times a second)."""
    from spacesim.sky.catalog import bayer_flamsteed, load_catalog, star_designations, star_names

    return load_catalog(), bayer_flamsteed(), star_designations(), star_names()


def star_card(hip: int, observer: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0)) -> StarCard:
    """The card of catalogue star ``hip`` seen from ``observer`` (pc); ``KeyError`` if there is none."""
    from spacesim.sky.constellations import load_constellations

    cat, bayer, csn_table, names = _tables()
    i = cat.index_of(int(hip))
    pos = cat.positions[i]
    rel = pos - np.asarray(observer, dtype=np.float64)
    d = float(np.linalg.norm(rel))
    abs_mag = float(cat.abs_mag[i])
    desig = list(bayer.get(int(hip), []))
    csn = csn_table.get(int(hip))
    if csn and csn not in desig and not any(x.split()[0].rstrip("0123456789") == csn.split()[0] for x in desig):
        desig.append(csn)
    name = names.get(int(hip)) or (desig[0] if desig else f"HIP {hip}")
    ra, dec = math.degrees(float(cat.ra[i])), math.degrees(float(cat.dec[i]))
    cid = constellation_at(ra, dec)
    known = bool(cat.bv_known[i])
    teff = float(cat.teff[i]) if known else None
    lum = rad = None
    if teff is not None:
        lum = 10.0 ** (-0.4 * (abs_mag + bolometric_correction(teff) - MBOL_SUN))
        rad = math.sqrt(lum) * (T_SUN / teff) ** 2
    return StarCard(
        hip=int(hip), name=name, designations=(*desig, f"HIP {hip}"),
        constellation=load_constellations()[cid].name if cid else None,
        distance_pc=d, distance_sun_pc=float(cat.distance[i]),
        apparent_mag=abs_mag + 5.0 * math.log10(max(d, 1e-300)) - 5.0, abs_mag=abs_mag,
        bv=float(cat.bv[i]) if known else None, teff_k=teff, luminosity_sun=lum, radius_sun=rad,
        distance_from_prior=bool(cat.distance_method[i] == 1))


def _sig(v: float) -> str:
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:,.0f}"


def card_lines(card: StarCard) -> list[str]:
    """The card as lines of text (the HUD's panel and ``spacesim info``).

    >>> c = StarCard(32349, "Sirius", ("α CMa", "9 CMa", "HIP 32349"), "Canis Major", 2.64, 2.64, -1.46, 1.42,
    ...              0.009, 9940.0, 25.4, 1.71, False)
    >>> card_lines(c)[:3]
    ['Sirius  (α CMa, 9 CMa, HIP 32349)', 'in Canis Major', 'distance 2.64 pc = 8.61 ly']
    """
    n = "n/a"
    lines = [f"{card.name}  ({', '.join(d for d in card.designations if d != card.name)})",
             f"in {card.constellation or n}"]
    dist = f"distance {format_in(card.distance_pc, 'pc')} = {format_in(card.distance_pc, 'ly')}"
    if abs(card.distance_pc - card.distance_sun_pc) > 1e-9 * max(1.0, card.distance_sun_pc):
        dist += f"   (from the Sun {format_in(card.distance_sun_pc, 'pc')} = " \
                f"{card.distance_sun_pc * LY_PER_PC:.3g} ly)"
    if card.distance_from_prior:
        dist += "   (parallax too uncertain: the prior's most likely distance)"
    lines.append(dist)
    lines.append(f"apparent V {card.apparent_mag:+.2f}   absolute M_V {card.abs_mag:+.2f}")
    lines.append(f"B−V {n if card.bv is None else f'{card.bv:+.3f}'}   "
                 f"T_eff {n if card.teff_k is None else f'{card.teff_k:,.0f} K'}")
    lines.append(f"luminosity {n if card.luminosity_sun is None else _sig(card.luminosity_sun) + ' L☉'}   "
                 f"radius {n if card.radius_sun is None else _sig(card.radius_sun) + ' R☉'}")
    return lines
