"""The moons against an independent ephemeris: PyEphem (Bureau des Longitudes theories; its moon tables
hold 1999–2040), as offsets from the planet seen from the Earth — the way a planetarium shows them."""
from __future__ import annotations

import math

import ephem
import numpy as np
import pytest

from spacesim.solar.clock import parse_date, utc_to_tt
from spacesim.solar.ephemeris import KM_PER_PC, SUN_J2000_KM, ephemeris
from spacesim.solar.moons import MOON_PARENT, MOONS, moon_offsets_km

#: the planets' equatorial radii PyEphem measures its offsets in (km)
RADIUS = {"Mars": 3396.19, "Jupiter": 71492.0, "Saturn": 60268.0}
#: arcseconds from PyEphem as seen from the Earth: 1.5× the largest difference measured (moons.py)
TOLERANCE = {"Phobos": 2.0, "Deimos": 1.0, "Io": 4.0, "Europa": 4.0, "Ganymede": 4.0, "Callisto": 4.0,
             "Mimas": 9.0, "Enceladus": 5.0, "Tethys": 3.0, "Dione": 2.0, "Rhea": 7.0, "Titan": 12.0,
             "Iapetus": 60.0}
DATES = np.linspace(parse_date("1999-02-01"), parse_date("2039-12-31"), 40) + np.linspace(0.0, 0.9, 40)


def _offsets_from_earth(jd_utc: float) -> dict[str, tuple[float, float, float]]:
    """moon → (east, south offset in planet radii, the planet's distance in km) as PyEphem gives x, y."""
    e = ephemeris()
    jd = utc_to_tt(jd_utc)
    earth = e.barycentric_km(jd)[e.index["Earth"]]
    seen = e.apparent_world_pc((earth - SUN_J2000_KM) / KM_PER_PC, jd) * KM_PER_PC + SUN_J2000_KM - earth
    out = {}
    for moon, planet in MOON_PARENT.items():
        if planet not in RADIUS:
            continue
        p = seen[e.index[planet]]
        dist = float(np.linalg.norm(p))
        u = p / dist
        east = np.cross([0.0, 0.0, 1.0], u)
        east /= np.linalg.norm(east)
        north = np.cross(u, east)
        m = seen[e.index[moon]]
        off = m * dist / np.dot(m, u) - p  # on the plane of the sky through the planet
        out[moon] = (float(np.dot(off, east)) / RADIUS[planet], -float(np.dot(off, north)) / RADIUS[planet], dist)
    return out


@pytest.mark.parametrize("jd_utc", DATES.tolist())
def test_moons_where_pyephem_puts_them(jd_utc: float) -> None:
    ours = _offsets_from_earth(jd_utc)
    when = ephem.Date(jd_utc - 2415020.0)  # PyEphem's dates count from 1899-12-31 12:00 UT
    for moon, (x, y, dist) in ours.items():
        theirs = getattr(ephem, moon)(when)
        planet = MOON_PARENT[moon]
        err = math.hypot(x - theirs.x, y - theirs.y) * RADIUS[planet] / dist * 206264.806
        assert err < TOLERANCE[moon], f"{moon}: {err:.2f}″ from PyEphem"


def test_the_galilean_moons_keep_their_order_and_distances() -> None:
    """Io, Europa, Ganymede, Callisto: their distances from Jupiter within 2% of the mean orbits'
    (421,800, 671,100, 1,070,400, 1,882,700 km; JPL SSD) at any date."""
    for jd in (2451545.0, 2461390.5, 2440000.0, 2300000.0):
        off = moon_offsets_km(jd)
        for moon, a in (("Io", 421800.0), ("Europa", 671100.0), ("Ganymede", 1070400.0), ("Callisto", 1882700.0)):
            assert np.linalg.norm(off[MOONS.index(moon)]) == pytest.approx(a, rel=0.02)


def test_synchronous_moons_go_round_at_their_periods() -> None:
    """After one sidereal period (JPL SSD: Triton 5.877 d retrograde, Charon 6.387 d, Titan 15.945 d) a
    moon is back where it was (Titan within its apsidal motion), and a quarter period turns it 90°."""
    for moon, period in (("Triton", 5.876854), ("Charon", 6.387230), ("Titan", 15.945421)):
        i = MOONS.index(moon)
        a = moon_offsets_km(2461390.5)[i]
        b = moon_offsets_km(2461390.5 + period)[i]
        q = moon_offsets_km(2461390.5 + period / 4)[i]
        assert np.linalg.norm(a - b) / np.linalg.norm(a) < 0.01, moon
        cos = np.dot(a, q) / np.linalg.norm(a) / np.linalg.norm(q)
        assert abs(cos) < 0.12, moon  # Titan's ellipse: up to 4e = 0.115 rad off a uniform quarter turn


def test_triton_goes_round_backwards_and_charon_in_plutos_equator() -> None:
    i, k = MOONS.index("Triton"), MOONS.index("Charon")
    a, b = moon_offsets_km(2461390.5), moon_offsets_km(2461390.6)
    h_triton = np.cross(a[i], b[i])
    neptune_pole = np.array([math.cos(math.radians(43.46)) * math.cos(math.radians(299.36)),
                             math.cos(math.radians(43.46)) * math.sin(math.radians(299.36)),
                             math.sin(math.radians(43.46))])  # IAU 2015
    assert np.dot(h_triton, neptune_pole) < 0  # retrograde
    ra, dec = math.radians(132.993), math.radians(-6.163)  # Pluto's pole, IAU 2015
    pluto_pole = np.array([math.cos(dec) * math.cos(ra), math.cos(dec) * math.sin(ra), math.sin(dec)])
    assert abs(np.dot(a[k], pluto_pole)) / np.linalg.norm(a[k]) < 1e-9


def test_the_galilean_moons_face_jupiter_as_their_iau_rotation_says() -> None:
    """Two independent things agree: L1.2's positions and the IAU 2015 prime meridians (longitude 0 faces
    Jupiter) — within 3°, the moons' eccentricities and forced librations."""
    from spacesim.solar.moons import _angles, prime_meridian

    for jd in (2451545.0, 2461390.5, 2440000.5, 2470000.5):
        off = moon_offsets_km(jd)
        for moon in ("Io", "Europa", "Ganymede", "Callisto"):
            v = off[MOONS.index(moon)]
            u = -prime_meridian(*_angles(moon, jd - 2451545.0))
            assert math.degrees(math.acos(np.dot(u, v) / np.linalg.norm(v))) < 3.0, moon
