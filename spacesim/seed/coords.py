"""Sky coordinates, written once: RA/Dec ↔ unit vectors, ICRS ↔ galactic, distance modulus.

The world frame is ICRS equatorial in parsecs (docs/design.md, "Frames and units"): +x toward (RA 0°, Dec 0°),
+y toward (RA 90°, Dec 0°), +z toward the north celestial pole, so the direction of (ra, dec) is
(cos dec·cos ra, cos dec·sin ra, sin dec). The galactic frame is a rotation of it (Hipparcos, ESA SP-1200
vol. 1 §1.5.3): x toward the galactic centre (l = 0, b = 0), z toward the north galactic pole.

>>> radec_to_unit(90.0, 0.0).round(12).tolist()
[0.0, 1.0, 0.0]
>>> unit_to_radec((0.0, 0.0, 2.0))
(0.0, 90.0)
>>> float(apparent_magnitude(0.0, 100.0)), float(absolute_magnitude(5.0, 100.0))
(5.0, 0.0)
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "ICRS_TO_GAL",
    "absolute_magnitude",
    "apparent_magnitude",
    "galactic_to_icrs",
    "icrs_to_galactic",
    "radec_to_unit",
    "radians_to_unit",
    "unit_to_radec",
]

#: ICRS → galactic rotation (Hipparcos, ESA SP-1200 vol. 1 §1.5.3): rows = galactic x, y, z in ICRS.
#: The published 10-digit values are orthonormal to 1e-10; the nearest exact rotation (polar factor) is
#: used so that round trips are exact to rounding (it differs from the table by < 1e-10).
_ICRS_TO_GAL_PUBLISHED = np.array(
    [
        [-0.0548755604, -0.8734370902, -0.4838350155],
        [+0.4941094279, -0.4448296300, +0.7469822445],
        [-0.8676661490, -0.1980763734, +0.4559837762],
    ]
)
_u, _s, _vt = np.linalg.svd(_ICRS_TO_GAL_PUBLISHED)
ICRS_TO_GAL = _u @ _vt


def radec_to_unit(ra_deg: np.ndarray | float, dec_deg: np.ndarray | float) -> np.ndarray:
    """World-frame unit vectors of (RA, Dec) in degrees, shape (..., 3) (no negative zeros)."""
    ra, dec = np.radians(ra_deg), np.radians(dec_deg)
    return radians_to_unit(ra, dec)


def radians_to_unit(ra: np.ndarray | float, dec: np.ndarray | float) -> np.ndarray:
    """:func:`radec_to_unit` for angles in radians."""
    cd = np.cos(dec)
    return np.stack([cd * np.cos(ra), cd * np.sin(ra), np.sin(dec)], axis=-1) + 0.0


def unit_to_radec(v: Sequence[float] | np.ndarray) -> tuple[float, float]:
    """(RA in [0, 360), Dec) in degrees of a world-frame direction (any length but zero).

    >>> unit_to_radec((0.0, 1.0, 0.0))
    (90.0, 0.0)
    """
    x, y, z = (float(c) for c in v)
    r = math.sqrt(x * x + y * y + z * z)
    if r == 0.0 or not math.isfinite(r):
        raise ValueError("no direction: zero or non-finite vector")
    ra = math.degrees(math.atan2(y, x)) % 360.0
    return (ra + 0.0 if ra < 360.0 else 0.0, math.degrees(math.asin(max(-1.0, min(1.0, z / r)))))


def icrs_to_galactic(v: np.ndarray) -> np.ndarray:
    """World (ICRS) vectors (..., 3) → galactic heliocentric vectors (x to l = 0, z to the NGP)."""
    return _rotate(np.asarray(v, dtype=np.float64), ICRS_TO_GAL)


def galactic_to_icrs(v: np.ndarray) -> np.ndarray:
    """Galactic heliocentric vectors (..., 3) → world (ICRS); the inverse of :func:`icrs_to_galactic`."""
    return _rotate(np.asarray(v, dtype=np.float64), ICRS_TO_GAL.T)


def _rotate(v: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``m @ v`` for every vector of v (..., 3), as three multiply-adds (numpy's matmul with an inner
    dimension of 3 is ~10× slower on millions of points)."""
    if v.ndim == 1:
        return m @ v
    return v[..., 0:1] * m[:, 0] + v[..., 1:2] * m[:, 1] + v[..., 2:3] * m[:, 2]


def apparent_magnitude(abs_mag: np.ndarray | float, distance_pc: np.ndarray | float) -> np.ndarray:
    """``m = M + 5·log10(d) − 5`` (d in parsecs), elementwise."""
    return np.asarray(abs_mag + 5.0 * np.log10(distance_pc) - 5.0)


def absolute_magnitude(mag: np.ndarray | float, distance_pc: np.ndarray | float) -> np.ndarray:
    """``M = m − 5·log10(d) + 5`` (d in parsecs), elementwise; the inverse of :func:`apparent_magnitude`."""
    return np.asarray(mag - 5.0 * np.log10(distance_pc) + 5.0)
