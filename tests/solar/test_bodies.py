"""Physical data and magnitudes: Mallama & Hilton's (2018) own test cases, the published absolute
magnitudes of the moons, and a planetarium (astronomy-engine's Astronomical-Almanac-1992 magnitudes)."""
from __future__ import annotations

import astronomy as ae
import numpy as np
import pytest

from spacesim.solar.bodies import BODY, magnitude
from spacesim.solar.clock import J2000, parse_date, utc_to_tt
from spacesim.solar.ephemeris import BODIES, KM_PER_PC, ephemeris
from spacesim.solar.observe import observe

# (body, r au, Δ au, phase °, [sun_lat, obs_lat,] V): the test cases of the program published with
# Mallama & Hilton (2018) ("Ap_Mag", sourceforge planetary-magnitudes; the same cases Skyfield's tests
# reproduce). Mars's reference values include its rotational/seasonal terms (±0.1 mag), which we omit.
CASES = [
    ("Mercury", 0.310295423552, 1.32182643625754, 1.1677, 0.0, 0.0, -2.477, 5e-4),
    ("Mercury", 0.413629222334, 0.92644808718613, 90.1662, 0.0, 0.0, 0.181, 5e-4),
    ("Mercury", 0.448947624811, 0.56004973217883, 178.7284, 0.0, 0.0, 7.167, 5e-4),
    ("Venus", 0.722722540169, 1.71607489554051, 1.3232, 0.0, 0.0, -3.917, 5e-4),
    ("Venus", 0.721480714554, 0.37762511206278, 124.1348, 0.0, 0.0, -4.916, 5e-4),
    ("Venus", 0.726166592736, 0.28889582420642, 179.1845, 0.0, 0.0, -3.090, 5e-4),
    ("Earth", 0.983331936476, 1.41317594650699, 8.7897, 0.0, 0.0, -3.269, 5e-4),
    ("Earth", 0.983356467727, 0.62933287342927, 175.6869, 0.0, 0.0, 1.122, 5e-4),
    ("Mars", 1.381191244505, 0.37274381097911, 4.8948, 0.0, 0.0, -2.862, 0.1),
    ("Mars", 1.664150453905, 2.58995164518460, 11.5877, 0.0, 0.0, 1.788, 0.1),
    ("Mars", 1.591952180003, 3.85882552272013, 167.9000, 0.0, 0.0, 8.977, 0.1),
    ("Jupiter", 5.446231815414, 6.44985867459088, 0.2446, 0.0, 0.0, -1.667, 5e-4),
    ("Jupiter", 4.957681473205, 3.95393078136013, 0.3431, 0.0, 0.0, -2.934, 5e-4),
    ("Jupiter", 5.227587855371, 5.23501920009381, 147.0989, 0.0, 0.0, 0.790, 5e-4),
    ("Saturn", 9.014989659493, 8.03160470546889, 0.1055, -26.224864126755417, -26.332275658328648, -0.552, 5e-4),
    ("Saturn", 9.026035315474, 10.1321497654765, 169.8958, 29.097094546361053, -26.672903610681395, 5.206, 5e-4),
    ("Uranus", 18.321003215845, 17.3229728525108, 0.0410, -20.29, -20.28, 5.381, 5e-4),
    ("Uranus", 20.096361095266, 21.0888470145276, 0.0568, 1.02, 0.97, 6.025, 5e-4),
    ("Uranus", 19.38003071775, 11.1884243801383, 161.7728, -71.16, 55.11, 8.318, 5e-4),
]
NEPTUNE = [(30.322109867761, 31.3091610098214, 0.0549, 1970.8963, 7.997),
           (30.207767693725, 29.8172370857530, 1.7741, 1990.3240, 7.827),
           (30.028181709541, 29.0158521665744, 0.0381, 2009.6299, 7.701),
           (29.94386311956, 0.00940968942251, 88.4363, 2018.1409, -8.296)]


@pytest.mark.parametrize(("name", "r", "delta", "phase", "sun_lat", "obs_lat", "v", "tol"), CASES)
def test_planet_magnitudes_as_mallama_and_hilton_compute_them(name: str, r: float, delta: float, phase: float,
                                                              sun_lat: float, obs_lat: float, v: float,
                                                              tol: float) -> None:
    assert magnitude(name, r, delta, phase, sun_lat_deg=sun_lat, observer_lat_deg=obs_lat) == pytest.approx(
        v, abs=tol)


@pytest.mark.parametrize(("r", "delta", "phase", "year", "v"), NEPTUNE)
def test_neptune_magnitude_with_its_secular_brightening(r: float, delta: float, phase: float, year: float,
                                                        v: float) -> None:
    assert magnitude("Neptune", r, delta, phase, year=year) == pytest.approx(v, abs=5e-4)


@pytest.mark.parametrize(("name", "v10"), [
    # V(1,0) of the Galilean moons and Titan: Allen's Astrophysical Quantities (3rd ed., §73)
    ("Io", -1.68), ("Europa", -1.41), ("Ganymede", -2.09), ("Callisto", -1.05), ("Titan", -1.28),
])
def test_moon_absolute_magnitudes_from_size_and_albedo(name: str, v10: float) -> None:
    assert magnitude(name, 1.0, 1.0, 0.0) == pytest.approx(v10, abs=0.12)


def test_the_full_moon_and_the_sun() -> None:
    """The full Moon at mean distance is V ≈ −12.7 (Allen), the Sun −26.76 at 1 au (Willmer 2018)."""
    assert magnitude("Moon", 1.0, 384400.0 / 149597870.7, 1.5) == pytest.approx(-12.7, abs=0.1)
    assert magnitude("Sun", 0.0, 1.0, 0.0) == pytest.approx(-26.76, abs=0.01)


@pytest.mark.parametrize("date", ["1950-06-01", "2000-01-01", "2026-12-16", "2040-07-04"])
def test_observations_agree_with_a_planetarium(date: str) -> None:
    """Phase angle, illuminated fraction and distance as astronomy-engine's Illumination gives them (its
    own ephemeris), and magnitudes within 0.25 mag of its older Astronomical Almanac (1992) formulas."""
    jd = utc_to_tt(parse_date(date))
    e = ephemeris()
    earth = e.world_pc(jd)[e.index["Earth"]]
    t = ae.Time.FromTerrestrialTime(jd - J2000)
    for name in ("Mercury", "Venus", "Mars", "Jupiter", "Saturn", "Uranus", "Neptune", "Moon"):
        ours = observe(name, jd, earth)
        theirs = ae.Illumination(getattr(ae.Body, name), t)
        assert ours.phase_angle_deg == pytest.approx(theirs.phase_angle, abs=0.02 if name != "Moon" else 0.1), name
        assert ours.illuminated_fraction == pytest.approx(theirs.phase_fraction, abs=1e-3), name
        # theirs is the distance at the light-time corrected position less its motion: 3e-4 covers that
        assert ours.distance_au == pytest.approx(theirs.geo_dist, rel=3e-4), name
        assert ours.magnitude == pytest.approx(theirs.mag, abs=0.25 if name != "Moon" else 0.35), name


def test_physical_data() -> None:
    assert tuple(BODY) == BODIES
    assert BODY["Saturn"].oblateness == pytest.approx(0.09796, abs=1e-4)  # IAU 2015
    assert BODY["Jupiter"].oblateness == pytest.approx(0.06487, abs=1e-4)
    jd = utc_to_tt(parse_date("2026-12-16"))
    pole = BODY["Saturn"].pole(jd)
    # IAU 2015: α0 = 40.589 − 0.036T, δ0 = 83.537 − 0.004T
    assert np.degrees(np.arcsin(pole[2])) == pytest.approx(83.537, abs=0.01)
    assert BODY["Titan"].pole(jd)[2] > 0.99


def test_angular_diameters_seen_from_the_earth() -> None:
    """Jupiter at the 2026 opposition season spans 40–48″, the Sun about 32′, the Moon 29–34′."""
    jd = utc_to_tt(parse_date("2027-01-10"))
    e = ephemeris()
    earth = e.world_pc(jd)[e.index["Earth"]]
    assert 40.0 < observe("Jupiter", jd, earth).angular_diameter_deg * 3600 < 48.0
    assert 32.0 < observe("Sun", jd, earth).angular_diameter_deg * 60 < 33.0
    assert 29.0 < observe("Moon", jd, earth).angular_diameter_deg * 60 < 34.0
    assert KM_PER_PC > 3e13
