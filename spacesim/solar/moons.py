"""The major moons' positions relative to their planets: ICRS, km, geometric, at a TT Julian Date.

Three sources, each with the accuracy measured against an independent ephemeris — PyEphem's (its
Bureau des Longitudes tables, which hold 1999–2040) — seen from the Earth (``tests/solar/test_moons.py``'s
comparison, the largest offset over 150 dates 1999–2039; PyEphem's offsets count its own planet radius):

- **Io, Europa, Ganymede, Callisto**: the IMCCE L1 theory (Lainey, Duriez & Vienne 2004, *A&A* 420, 1171;
  version L1.2) as ``astronomy-engine`` implements it (``JupiterMoons``): Io 0.49″, Europa 0.57″, Ganymede
  0.45″, Callisto 1.4″.
- **Mimas, Enceladus, Tethys, Dione, Rhea, Titan, Iapetus**: the TASS 1.7 theory (Vienne & Duriez 1995,
  *A&A* 297, 588; Duriez & Vienne 1997, *A&A* 324, 366), our numpy evaluation of its published series
  (:mod:`spacesim.solar.tass17`, evaluated at every date: no boundary): Mimas 0.47″, Enceladus 0.38″,
  Tethys 0.37″, Dione 0.26″, Rhea 0.45″, Titan 0.54″, Iapetus 2.1″ (RMS 0.6″).
- **Phobos, Deimos, Triton, Charon**: each rotates synchronously, and the IAU WGCCRE 2015 report (Archinal
  et al. 2018, *Celest. Mech. Dyn. Astr.* 130:22, Table 2) places each one's prime meridian so that
  longitude 0 faces its planet (Charon's planet-facing meridian is 180° from Pluto's, which the report
  defines as the mean sub-Charon meridian). So the moon lies at its mean distance (the semi-major axis of
  the JPL SSD mean elements, ``ssd.jpl.nasa.gov/sats/elem``) opposite its own prime-meridian direction: a
  mean orbit whose node, inclination and mean longitude — with the librations the report's series carry —
  are the report's pole and W. Measured: Phobos 1.7″, Deimos 0.49″. Triton and Charon: no package covers
  them to test against; both orbits are circular (e < 0.0002), so the method's own error is the report's
  W, well under a degree of orbit (under 0.1″ from the Earth). Away from the present the report's models
  degrade (their rates are fits over decades); for the fallback millennia these moons are a picture of the
  system, not an ephemeris.

The IAU rotation of every moon (:func:`_angles`) also orients its surface (``spacesim.solar.scene``).
Light time: a moon is evaluated at its planet's retarded time (their light times differ by a few seconds
at most: tens of km).
"""
from __future__ import annotations

import math

import numpy as np

from spacesim.solar.tass17 import TASS_MOONS, positions_km

__all__ = ["MOONS", "MOON_PARENT", "moon_offsets_km", "prime_meridian"]

_D = math.pi / 180.0
AU_KM = 149597870.7

#: moon → its planet
MOON_PARENT: dict[str, str] = {
    "Phobos": "Mars", "Deimos": "Mars",
    "Io": "Jupiter", "Europa": "Jupiter", "Ganymede": "Jupiter", "Callisto": "Jupiter",
    "Mimas": "Saturn", "Enceladus": "Saturn", "Tethys": "Saturn", "Dione": "Saturn", "Rhea": "Saturn",
    "Titan": "Saturn", "Iapetus": "Saturn",
    "Triton": "Neptune",
    "Charon": "Pluto",
}
MOONS: tuple[str, ...] = tuple(MOON_PARENT)
_GALILEAN = ("Io", "Europa", "Ganymede", "Callisto")

#: mean distance from the planet's centre, km (JPL SSD mean elements: a)
_A_KM: dict[str, float] = {
    "Phobos": 9376.0, "Deimos": 23458.0, "Mimas": 185539.0, "Enceladus": 238042.0, "Tethys": 294672.0,
    "Dione": 377415.0, "Rhea": 527068.0, "Titan": 1221870.0, "Iapetus": 3560854.0, "Triton": 354759.0,
    "Charon": 19591.0,
}


def _angles(name: str, d: float) -> tuple[float, float, float]:
    """(α0, δ0, W) in degrees of a synchronous moon, IAU WGCCRE 2015 (Archinal et al. 2018, Table 2);
    ``d`` days and T Julian centuries from J2000 (TDB ≈ TT)."""
    t = d / 36525.0
    s = math.sin
    c = math.cos
    if name in ("Phobos", "Deimos"):
        m1 = (169.51 - 0.4357640 * d) * _D
        m2 = (192.93 + 1128.4096700 * d + 8.864 * t * t) * _D
        m3 = (53.47 - 0.0181510 * d) * _D
        if name == "Phobos":
            return (317.68 - 0.108 * t + 1.79 * s(m1), 52.90 - 0.061 * t - 1.08 * c(m1),
                    35.06 + 1128.8445850 * d + 8.864 * t * t - 1.42 * s(m1) - 0.78 * s(m2))
        return (316.65 - 0.108 * t + 2.98 * s(m3), 53.52 - 0.061 * t - 1.78 * c(m3),
                79.41 + 285.1618970 * d - 0.520 * t * t - 2.58 * s(m3) + 0.19 * c(m3))
    if name in ("Mimas", "Enceladus", "Tethys", "Dione", "Rhea", "Titan", "Iapetus"):
        s3 = (177.40 - 36505.5 * t) * _D
        s4 = (300.00 - 7225.9 * t) * _D
        s5 = (316.45 + 506.2 * t) * _D
        s6 = (345.20 - 1016.3 * t) * _D
        a0, d0 = 40.66 - 0.036 * t, 83.52 - 0.004 * t
        if name == "Mimas":
            return (a0 + 13.56 * s(s3), d0 - 1.53 * c(s3),
                    333.46 + 381.9945550 * d - 13.48 * s(s3) - 44.85 * s(s5))
        if name == "Enceladus":
            return (a0, d0, 6.32 + 262.7318996 * d)
        if name == "Tethys":
            return (a0 - 9.66 * s(s4), d0 - 1.09 * c(s4), 8.95 + 190.6979085 * d + 9.60 * s(s4) + 2.23 * s(s5))
        if name == "Dione":
            return (a0, d0, 357.6 + 131.5349316 * d)
        if name == "Rhea":
            return (40.38 - 0.036 * t + 3.10 * s(s6), 83.55 - 0.004 * t - 0.35 * c(s6),
                    235.16 + 79.6900478 * d - 3.08 * s(s6))
        if name == "Titan":
            return (39.4827, 83.4279, 186.5855 + 22.5769768 * d)
        return (318.16 - 3.949 * t, 75.03 - 1.143 * t, 355.2 + 4.5379572 * d)  # Iapetus
    if name in ("Io", "Europa", "Ganymede", "Callisto"):  # their rotation (positions: L1.2)
        j3, j4, j5 = (283.90 + 4850.7 * t) * _D, (355.80 + 1191.3 * t) * _D, (119.90 + 262.1 * t) * _D
        j6, j7, j8 = (229.80 + 64.3 * t) * _D, (352.25 + 2382.6 * t) * _D, (113.35 + 6070.0 * t) * _D
        a0, d0 = 268.05 - 0.009 * t, 64.50 + 0.003 * t
        if name == "Io":
            return (a0 + 0.094 * s(j3) + 0.024 * s(j4), d0 + 0.040 * c(j3) + 0.011 * c(j4),
                    200.39 + 203.4889538 * d - 0.085 * s(j3) - 0.022 * s(j4))
        if name == "Europa":
            return (a0 + 0.03 + 1.086 * s(j4) + 0.060 * s(j5) + 0.015 * s(j6) + 0.009 * s(j7),
                    d0 + 0.01 + 0.468 * c(j4) + 0.026 * c(j5) + 0.007 * c(j6) + 0.002 * c(j7),
                    36.022 + 101.3747235 * d - 0.980 * s(j4) - 0.054 * s(j5) - 0.014 * s(j6) - 0.008 * s(j7))
        if name == "Ganymede":
            return (a0 + 0.15 - 0.037 * s(j4) + 0.431 * s(j5) + 0.091 * s(j6),
                    d0 + 0.07 - 0.016 * c(j4) + 0.186 * c(j5) + 0.039 * c(j6),
                    44.064 + 50.3176081 * d + 0.033 * s(j4) - 0.389 * s(j5) - 0.082 * s(j6))
        return (a0 + 0.67 - 0.068 * s(j5) + 0.590 * s(j6) + 0.010 * s(j8),
                d0 + 0.33 - 0.029 * c(j5) + 0.254 * c(j6) - 0.004 * c(j8),
                259.51 + 21.5710715 * d + 0.061 * s(j5) - 0.533 * s(j6) - 0.009 * s(j8))
    if name == "Triton":
        n7 = (359.28 + 54.308 * t) * _D
        return (299.36 - 32.35 * s(n7) - 6.28 * s(2 * n7) - 2.08 * s(3 * n7) - 0.74 * s(4 * n7)
                - 0.28 * s(5 * n7) - 0.11 * s(6 * n7) - 0.07 * s(7 * n7) - 0.02 * s(8 * n7) - 0.01 * s(9 * n7),
                41.17 + 22.55 * c(n7) + 2.10 * c(2 * n7) + 0.55 * c(3 * n7) + 0.16 * c(4 * n7)
                + 0.05 * c(5 * n7) + 0.02 * c(6 * n7) + 0.01 * c(7 * n7),
                296.53 - 61.2572637 * d + 22.25 * s(n7) + 6.73 * s(2 * n7) + 2.05 * s(3 * n7) + 0.74 * s(4 * n7)
                + 0.28 * s(5 * n7) + 0.11 * s(6 * n7) + 0.05 * s(7 * n7) + 0.02 * s(8 * n7) + 0.01 * s(9 * n7))
    if name == "Charon":
        return (132.993, -6.163, 122.695 + 56.3625225 * d)
    raise KeyError(name)


def prime_meridian(ra0_deg: float, dec0_deg: float, w_deg: float) -> np.ndarray:
    """Unit ICRS vector of a body's prime meridian on its equator (IAU: W is measured along the equator
    from its ascending node on the ICRF equator, at RA α0 + 90°).

    >>> [round(float(v), 12) + 0.0 for v in prime_meridian(0.0, 90.0, 0.0)]
    [0.0, 1.0, 0.0]
    """
    a, dd, w = ra0_deg * _D, dec0_deg * _D, w_deg * _D
    node = np.array([-math.sin(a), math.cos(a), 0.0])
    pole = np.array([math.cos(dd) * math.cos(a), math.cos(dd) * math.sin(a), math.sin(dd)])
    return math.cos(w) * node + math.sin(w) * np.cross(pole, node)


_SATURNIAN = TASS_MOONS
_SYNCHRONOUS = tuple(m for m in MOONS if m not in _GALILEAN + _SATURNIAN)
_SYNC_A = np.array([_A_KM[m] for m in _SYNCHRONOUS])


def _synchronous(when: list[float]) -> np.ndarray:
    """(len(_SYNCHRONOUS), 3) planetocentric km, each moon at its date (TT JD): :func:`prime_meridian`
    vectorised, at the mean distance."""
    ang = np.array([_angles(m, jd - 2451545.0) for m, jd in zip(_SYNCHRONOUS, when, strict=True)]) * _D
    a, dd, w = ang[:, 0], ang[:, 1], ang[:, 2]
    ca, sa, cd, sd, cw, sw = np.cos(a), np.sin(a), np.cos(dd), np.sin(dd), np.cos(w), np.sin(w)
    # node = (-sin a, cos a, 0); pole × node = (-sin d cos a, -sin d sin a, cos d)
    pm = np.stack([-cw * sa - sw * sd * ca, cw * ca - sw * sd * sa, sw * cd], axis=1)
    return -_SYNC_A[:, None] * pm


def _galilean(jd_tt: float) -> np.ndarray:
    import astronomy

    info = astronomy.JupiterMoons(astronomy.Time.FromTerrestrialTime(jd_tt - 2451545.0))
    out = np.empty((4, 3))
    for i, sv in enumerate((info.io, info.europa, info.ganymede, info.callisto)):
        out[i] = (sv.x, sv.y, sv.z)
    return out * AU_KM


_GAL_ROWS = [MOONS.index(m) for m in _GALILEAN]
_SYNC_ROWS = [MOONS.index(m) for m in _SYNCHRONOUS]
_SAT_ROWS = [MOONS.index(m) for m in _SATURNIAN]


def moon_offsets_km(jd_tt: float | dict[str, float]) -> np.ndarray:
    """(len(MOONS), 3): each moon's ICRS position relative to its planet's centre, km, at ``jd_tt`` (TT
    Julian Date), or at its planet's own date where ``jd_tt`` maps planet names to dates."""
    out = np.empty((len(MOONS), 3))

    def when(moon: str) -> float:
        return jd_tt[MOON_PARENT[moon]] if isinstance(jd_tt, dict) else jd_tt

    out[_GAL_ROWS] = _galilean(when("Io"))
    out[_SYNC_ROWS] = _synchronous([when(m) for m in _SYNCHRONOUS])
    out[_SAT_ROWS] = positions_km(when("Titan"))
    return out
