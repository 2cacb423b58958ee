"""The moons against an independent ephemeris: PyEphem (Bureau des Longitudes theories; its moon tables
hold 1999–2040), as offsets from the planet seen from the Earth — the way a planetarium shows them."""
from __future__ import annotations

import math

import ephem
import numpy as np
import pytest

from spacesim.solar.clock import parse_date, utc_to_tt
from spacesim.solar.ephemeris import KM_PER_PC, SUN_J2000_KM, ephemeris
from spacesim.solar.moons import _A_KM, MOON_PARENT, MOONS, moon_offsets_km

#: the planets' equatorial radii (IAU 2015, km) our offsets are measured in
RADIUS = {"Mars": 3396.19, "Jupiter": 71492.0, "Saturn": 60268.0}
#: arcseconds from PyEphem as seen from the Earth: 1.5× the largest difference measured over these dates
#: (moons.py gives the largest over 150)
TOLERANCE = {"Phobos": 2.0, "Deimos": 1.0, "Io": 4.0, "Europa": 4.0, "Ganymede": 4.0, "Callisto": 4.0,
             "Mimas": 0.8, "Enceladus": 0.4, "Tethys": 0.3, "Dione": 0.3, "Rhea": 0.25, "Titan": 0.35,
             "Iapetus": 1.5}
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
        # PyEphem's x, y count its own planet's apparent radius (Saturn's is 60,052 km, Jupiter's 71,345)
        unit = float(getattr(ephem, planet)(when).radius) * 206264.806
        ours_unit = RADIUS[planet] / dist * 206264.806
        err = math.hypot(x * ours_unit - theirs.x * unit, y * ours_unit - theirs.y * unit)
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


#: Stellarium's compilation of TASS 1.7 (J. Gajdosik 2005, ``src/core/planetsephems/tass17.c``, MIT), a
#: transcription independent of ours: per moon G(M + m) in au³/day², the mean mean motion n₀ in rad/day, and
#: the elements' constant parts (n correction, λ at the epoch, k, h, q, p)
STELLARIUM_TASS17 = {
    "Mimas": (8.457558957423141e-08, 6.667061728781588e+00,
              (-5.196910356411064e-03, 1.822484926062486e-01, 0.0, 0.0, 0.0, 0.0)),
    "Enceladus": (8.457559689847700e-08, 4.585536751533733e+00,
                  (-3.147075653259473e-03, 7.997716657090215e-01, 0.0, 0.0, -4.817894243161427e-06,
                   -3.858288993746540e-07)),
    "Tethys": (8.457567386225863e-08, 3.328306445054557e+00,
               (-2.047958691903563e-03, 5.239109365414447e+00, 0.0, 0.0, -1.603681402396474e-05,
                -1.284293647967145e-06)),
    "Dione": (8.457575023401118e-08, 2.295717646432711e+00,
              (-1.245046723085128e-03, 1.994592585279060e+00, 0.0, 0.0, -5.892691888978987e-05,
               -4.719091057203836e-06)),
    "Rhea": (8.457594957866317e-08, 1.390853715957114e+00,
             (-6.263338154589970e-04, 6.221340947932125e+00, 0.0, 0.0, -4.193141432895800e-04,
              -3.357667186781713e-05)),
    "Titan": (8.459559800923616e-08, 3.940425676910059e-01,
              (-1.348089930929860e-04, 4.936792168079816e+00, -1.249553518183080e-06, 2.792373338061224e-06,
               -5.584488311754492e-03, -4.471842487301890e-04)),
    "Iapetus": (8.457584639645043e-08, 7.920197763192791e-02,
                (-4.931880677088688e-04, 1.661250302251527e-01, 3.904890046320212e-04, -9.380651872794318e-04,
                 -1.315950341063651e-01, -1.054097030879299e-02)),
}


def test_our_tass_table_and_constants_agree_with_stellariums_compilation() -> None:
    """Our table (transcribed from the IMCCE distribution) and Stellarium's compilation of the same theory: the
    constant part of every element (the terms of zero frequency that take no critical longitude), the mean
    longitude's rate, n₀ and G(M + m)."""
    from spacesim.core.resources import read_text
    from spacesim.solar import tass17

    rows = [r.split("\t") for r in read_text("assets", "tass17.tsv").splitlines() if r and r[0] != "#"][1:]
    for i, moon in enumerate(tass17.TASS_MOONS):
        mu, n0, s0 = STELLARIUM_TASS17[moon]
        const = np.zeros(6)
        for r in rows:
            if r[0] != moon:
                continue
            amp, phase, freq = (float(x) for x in r[3:6])
            if r[2] == "secular":
                const[1] += amp
                assert freq / 365.25 == pytest.approx(n0, rel=1e-13), moon
            elif freq == 0.0 and not any(int(k) for k in r[6:]):
                col = {"n": (0, None), "lambda": (None, 1), "z": (2, 3), "zeta": (4, 5)}[r[1]]
                if col[0] is not None:
                    const[col[0]] += amp * math.cos(phase)
                if col[1] is not None:
                    const[col[1]] += amp * math.sin(phase)
        np.testing.assert_allclose(const, s0, rtol=1e-12, atol=1e-17, err_msg=moon)
        assert tass17._N0[i] == pytest.approx(n0, rel=1e-12)
        assert tass17._GM_SATURN * (1.0 + tass17._MASS[i]) / 365.25**2 == pytest.approx(mu, rel=1e-12)


def test_tass_many_dates_at_once_equal_each_date_alone() -> None:
    from spacesim.solar.tass17 import positions_km

    dates = np.array([2300000.5, 2444240.0, 2451545.0, 2461390.5, 2470000.25])
    together = positions_km(dates)
    assert together.shape == (5, 7, 3)
    for jd, row in zip(dates, together, strict=True):
        np.testing.assert_allclose(positions_km(float(jd)), row, rtol=0, atol=1e-6)  # km: rounding alone


def test_saturns_moons_keep_their_orbits_over_the_whole_clock() -> None:
    """The theory everywhere the clock goes (years 2 … 3998): each moon within its eccentricity of its mean
    distance (JPL SSD mean elements; TASS's e at most 0.03) and going round at its mean motion (JPL SSD
    sidereal periods), so the far dates stay a picture of the system."""
    from spacesim.solar.ephemeris import RANGE

    periods = {"Mimas": 0.942422, "Enceladus": 1.370218, "Tethys": 1.887802, "Dione": 2.736915, "Rhea": 4.517500,
               "Titan": 15.945421, "Iapetus": 79.330183}
    for jd in (RANGE[0], 2444240.0, RANGE[1]):
        for moon, period in periods.items():
            i = MOONS.index(moon)
            a = moon_offsets_km(jd)[i]
            b = moon_offsets_km(jd + period / 8)[i]
            r = np.linalg.norm(a)
            assert abs(r / _A_KM[moon] - 1.0) < 0.035, (moon, jd, r)
            turned = math.degrees(math.acos(np.dot(a, b) / r / np.linalg.norm(b)))
            assert turned == pytest.approx(45.0, abs=45.0 * 2 * 0.035), (moon, jd, turned)


#: TASS 1.7's own example positions: the results the theory's Fortran distribution (IMCCE, ``tass17.f``)
#: prints for its test dates, Saturn-centred, ecliptic and equinox J2000, au (to 1e-12 au: 0.15 m), as the
#: ports that check against them quote them (JPARSEC's tests, for one)
IMCCE_EXAMPLE = [("Mimas", 2421677.4, (-0.001198576888, -0.000209825461, 0.000186837157)),
                 ("Enceladus", 2406147.5, (-0.000317458744, 0.001387123315, -0.000695569370)),
                 ("Tethys", 2409977.4, (0.001169171755, -0.001455040893, 0.000629464516)),
                 ("Dione", 2406477.5, (-0.001139424157, 0.002032365984, -0.000955456204)),
                 ("Rhea", 2405824.5, (0.000255016488, -0.003124357779, 0.001600422912)),
                 ("Titan", 2440512.6, (-0.008312968003, 0.000590507681, 0.000496831020)),
                 ("Titan", 2443569.3, (0.002230925308, 0.006960382659, -0.003815277704)),
                 ("Titan", 2445061.3, (0.000468338437, -0.007131027063, 0.003639972122)),
                 ("Iapetus", 2406216.6, (0.002447343471, 0.022675031476, -0.006665246397))]


@pytest.mark.parametrize(("moon", "jd", "xyz_au"), IMCCE_EXAMPLE)
def test_tass_gives_the_theorys_own_example_positions(moon: str, jd: float, xyz_au: tuple[float, float, float]
                                                       ) -> None:
    """Our evaluation of the series, turned back from ICRS to the theory's ecliptic J2000 frame, within 1 m of
    the distribution's own results (1874–1982): the table, the critical longitudes, Kepler's equation and the
    frame are all the theory's."""
    from spacesim.solar.tass17 import TASS_MOONS, positions_km

    eps = math.radians(84381.448 / 3600.0)  # the J2000 obliquity the module turns the ecliptic by
    to_ecliptic = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(eps), math.sin(eps)], [0.0, -math.sin(eps), math.cos(eps)]])
    ours = to_ecliptic @ positions_km(jd)[TASS_MOONS.index(moon)]
    assert np.linalg.norm(ours - np.array(xyz_au) * 149597870.7) < 1e-3  # km
