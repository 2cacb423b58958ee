"""``spacesim info`` as a planetarium's check would use it: the command's JSON against independent sources
(astronomy-engine for the planets, PyEphem for the moons), and its errors."""
from __future__ import annotations

import json
import math

import astronomy as ae
import ephem
import pytest

from spacesim.app.cli import main
from spacesim.solar.clock import J2000, parse_date, utc_to_tt

#: the resolver of a field, date and providers built once per process (``memo_resolver``, conftest.py)
pytestmark = pytest.mark.usefixtures("memo_resolver")

KEYS = {"name", "ra_deg", "dec_deg", "distance_au", "magnitude", "phase_angle_deg", "illuminated_fraction",
        "angular_diameter_deg", "date_utc"}


def _info(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, object]:
    assert main(["info", *args, "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    # every record has the documented keys; a body adds its physical data, a star its card
    assert set(rec) >= KEYS and set(rec) - KEYS <= {"physical", "card"}
    assert ("physical" in rec) != ("card" in rec)
    return rec


def _sep_arcsec(ra1: float, dec1: float, ra2: float, dec2: float) -> float:
    r1, d1, r2, d2 = map(math.radians, (ra1, dec1, ra2, dec2))
    c = math.sin(d1) * math.sin(d2) + math.cos(d1) * math.cos(d2) * math.cos(r1 - r2)
    return math.degrees(math.acos(max(-1.0, min(1.0, c)))) * 3600.0


@pytest.mark.parametrize("date", ["1911-03-05T06:00:00Z", "1987-08-21", "2026-12-16T00:00:00Z", "2044-02-29T23:30"])
@pytest.mark.parametrize("body", ["Jupiter", "Saturn", "Mars", "Venus", "Moon"])
def test_info_against_astronomy_engine(capsys: pytest.CaptureFixture[str], date: str, body: str) -> None:
    """Astrometric RA/Dec within astronomy-engine's stated ±1′, distance to 3e-4, phase to 0.1°, the
    magnitude within 0.3 of its Almanac formulas, the diameter from its distance and the IAU radius."""
    rec = _info(capsys, body, "--date", date)
    t = ae.Time.FromTerrestrialTime(utc_to_tt(parse_date(date)) - J2000)
    eq = ae.EquatorFromVector(ae.GeoVector(getattr(ae.Body, body), t, False))
    assert _sep_arcsec(rec["ra_deg"], rec["dec_deg"], eq.ra * 15.0, eq.dec) < 60.0
    ill = ae.Illumination(getattr(ae.Body, body), t)
    assert rec["distance_au"] == pytest.approx(eq.dist, rel=3e-4)
    assert rec["phase_angle_deg"] == pytest.approx(ill.phase_angle, abs=0.1)
    assert rec["illuminated_fraction"] == pytest.approx(ill.phase_fraction, abs=2e-3)
    assert rec["magnitude"] == pytest.approx(ill.mag, abs=0.3 if body != "Moon" else 0.4)
    radius_km = {"Jupiter": 71492.0, "Saturn": 60268.0, "Mars": 3396.19, "Venus": 6051.8, "Moon": 1737.4}[body]
    diameter = 2.0 * math.degrees(math.asin(radius_km / (eq.dist * 149597870.7)))
    assert rec["angular_diameter_deg"] == pytest.approx(diameter, rel=1e-3)


@pytest.mark.parametrize("date", ["2003-05-01T03:00:00", "2026-12-16", "2038-10-10T10:10:10Z"])
def test_galilean_moons_through_the_command_against_pyephem(capsys: pytest.CaptureFixture[str], date: str) -> None:
    """Each moon's offset from Jupiter on the sky (what a telescope shows) within 4″ of PyEphem's."""
    jup = _info(capsys, "Jupiter", "--date", date)
    when = ephem.Date(parse_date(date) - 2415020.0)
    pj = ephem.Jupiter(when)
    for moon in ("Io", "Europa", "Ganymede", "Callisto"):
        rec = _info(capsys, moon, "--date", date)
        ours_e = (rec["ra_deg"] - jup["ra_deg"]) * math.cos(math.radians(jup["dec_deg"])) * 3600  # type: ignore[operator]
        ours_n = (rec["dec_deg"] - jup["dec_deg"]) * 3600  # type: ignore[operator]
        m = getattr(ephem, moon)(when)
        scale = 71492.0 / (pj.earth_distance * 149597870.7) * 206264.806  # PyEphem's x, y: Jupiter radii
        assert math.hypot(ours_e - m.x * scale, ours_n + m.y * scale) < 4.0, moon


def test_info_from_another_body_and_from_a_point(capsys: pytest.CaptureFixture[str]) -> None:
    """The Earth from the Moon (a quarter of a million miles, nearly 2° wide), and the Sun from 1 au
    straight above the ecliptic pole... of the ICRS: a point given as X,Y,Z in parsecs."""
    earth = _info(capsys, "Earth", "--from", "Moon", "--date", "2026-12-16")
    assert 0.0023 < earth["distance_au"] < 0.0028  # type: ignore[operator]
    assert 1.6 < earth["angular_diameter_deg"] < 2.1  # type: ignore[operator]
    au_pc = 1.0 / 206264.806
    sun = _info(capsys, "Sun", f"--from=0,0,{au_pc!r}", "--date", "2000-01-01T12:00:00")
    assert sun["dec_deg"] < -89.9  # type: ignore[operator]
    assert sun["magnitude"] == pytest.approx(-26.76, abs=0.02)


def test_stars_by_name(capsys: pytest.CaptureFixture[str]) -> None:
    rec = _info(capsys, "Sirius", "--date", "2026-12-16")
    # Hipparcos-2 at J1991.25: RA 101.289°, Dec −16.713°, 2.64 pc, V −1.46 (the proper motion is not applied)
    assert _sep_arcsec(rec["ra_deg"], rec["dec_deg"], 101.2888, -16.7131) < 60.0
    assert rec["distance_au"] == pytest.approx(2.64 * 206264.806, rel=0.01)
    assert rec["magnitude"] == pytest.approx(-1.46, abs=0.05)
    assert rec["phase_angle_deg"] is None


@pytest.mark.parametrize(("args", "says"), [
    (["Xyzzyqq"], "closest"),
    (["Mars", "--date", "2026-13-01"], "2026-12-16T00:00:00Z"),
    (["Mars", "--date", "5000-01-01"], "0002-01-01 … 3998-01-01"),
    (["Earth"], "inside Earth"),
    (["Mars", "--from", "Vulcan"], "Vulcan"),
])
def test_info_errors_are_one_line_and_exit_2(capsys: pytest.CaptureFixture[str], args: list[str], says: str) -> None:
    try:
        code = main(["info", *args])
    except SystemExit as e:  # argparse's own errors (a bad --date) exit from the parser
        code = e.code  # type: ignore[assignment]
    assert code == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1


def test_a_deep_sky_object_with_no_distance_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    """M64 (a galaxy too near for the Hubble flow and in no table) is found, with no distance and the note that
    it is shown near the Sun only; M31 (placed) has its distance and no note."""
    from spacesim.app.info import UNPLACED_NOTE

    pytest.importorskip("pyongc", reason="the pyongc package carries the OpenNGC database")
    assert main(["info", "M64", "--json", "--date", "2026-12-16"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["distance_pc"] is None and rec["distance_au"] is None and rec["distance_note"] == UNPLACED_NOTE
    assert main(["info", "M64", "--date", "2026-12-16"]) == 0
    assert f"distance n/a ({UNPLACED_NOTE})" in capsys.readouterr().out
    assert main(["info", "M31", "--json", "--date", "2026-12-16"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["distance_pc"] > 7e5 and "distance_note" not in rec


def test_text_output_names_the_date(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", "Saturn", "--date", "2026-12-16"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Saturn at 2026-12-16T00:00:00Z") and "magnitude" in out


@pytest.mark.filterwarnings("ignore:ERFA function")  # epv00 warns outside 1900–2100
@pytest.mark.parametrize("date", ["1500-06-01", "2500-03-15T12:00:00Z"])
@pytest.mark.parametrize("body", ["Mars", "Jupiter", "Saturn"])
def test_info_in_the_fallback_era_against_pyerfa(capsys: pytest.CaptureFixture[str], date: str, body: str) -> None:
    """Outside DE421 the command draws on astronomy-engine (±1′); pyerfa's plan94 and epv00, light-time
    corrected, agree within that plus plan94's stated error (×1.5 for 1000–3000)."""
    import erfa
    import numpy as np

    rec = _info(capsys, body, "--date", date)
    jd = utc_to_tt(parse_date(date))
    k = {"Mars": 4, "Jupiter": 5, "Saturn": 6}[body]
    earth = erfa.epv00(2400000.5, jd - 2400000.5)[0][0]
    tau = 0.0
    for _ in range(3):
        planet = erfa.plan94(2400000.5, jd - tau - 2400000.5, k)[0]
        tau = float(np.linalg.norm(planet - earth)) * 499.004784 / 86400.0  # au → days of light
    v = planet - earth
    ra, dec = math.degrees(math.atan2(v[1], v[0])) % 360.0, math.degrees(math.asin(v[2] / np.linalg.norm(v)))
    tol = 60.0 + 1.5 * {"Mars": 18, "Jupiter": 76, "Saturn": 94}[body]
    assert _sep_arcsec(rec["ra_deg"], rec["dec_deg"], ra, dec) < tol


@pytest.mark.parametrize("date", ["2003-01-10", "2017-10-01", "2026-12-16"])
@pytest.mark.parametrize("moon", ["Iapetus", "Titan"])
def test_info_puts_saturns_moons_where_pyephem_does(capsys: pytest.CaptureFixture[str], date: str,
                                                    moon: str) -> None:
    """``spacesim info`` for a moon and for Saturn: the moon's offset from the planet on the sky (east, north)
    as PyEphem gives it (its x, y in Saturn's apparent radius), within 2″ — the largest offset the theory shows
    from PyEphem over 150 dates 1999–2039. (PyEphem's own RA of a moon drops the cos δ of its east offset, so it
    is not used.)"""
    sat, m = _info(capsys, "Saturn", "--date", date), _info(capsys, moon, "--date", date)
    dec = math.radians(float(sat["dec_deg"]))
    east = (float(m["ra_deg"]) - float(sat["ra_deg"])) * math.cos(dec) * 3600.0
    north = (float(m["dec_deg"]) - float(sat["dec_deg"])) * 3600.0
    when = ephem.Date(date.replace("-", "/"))
    theirs, planet = getattr(ephem, moon)(when), ephem.Saturn(when)
    radius = math.degrees(float(planet.radius)) * 3600.0  # its apparent equatorial radius, arcsec
    assert math.hypot(east - theirs.x * radius, north + theirs.y * radius) < 2.0
    assert math.hypot(east, north) > 20.0  # off the planet: the offset is measured, not zero against zero
