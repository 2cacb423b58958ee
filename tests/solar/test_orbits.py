"""The orbits' ellipses (GL-free): the osculating elements against published mean elements and periods, the
body on its own line at every frame, the ellipse as the path the ephemeris takes, the fade with distance."""
from __future__ import annotations

import math

import numpy as np
import pytest

from spacesim.solar.clock import J2000
from spacesim.solar.ephemeris import AU_KM, BODIES, KM_PER_PC, ephemeris
from spacesim.solar.orbits import (
    ORBIT_BODIES,
    ORBIT_PARENT,
    REFRESH_DAYS,
    Orbits,
    orbit_alpha,
    orbit_elements,
    orbit_points,
)
from spacesim.solar.scene import solar_system

AU_PC = AU_KM / KM_PER_PC
ROW = {n: i for i, n in enumerate(BODIES)}
K = {n: i for i, n in enumerate(ORBIT_BODIES)}
#: JPL's "Keplerian Elements for Approximate Positions of the Major Planets" (Standish), J2000 mean elements:
#: a (au), e, i (degrees, to the ecliptic) — mean, not osculating: a to 0.3 %, e to 0.003, i to 0.05°
STANDISH = {"Mercury": (0.38709927, 0.20563593, 7.00497902), "Venus": (0.72333566, 0.00677672, 3.39467605),
            "Earth": (1.00000261, 0.01671123, 0.0), "Mars": (1.52371034, 0.09339410, 1.84969142),
            "Jupiter": (5.20288700, 0.04838624, 1.30439695), "Saturn": (9.53667594, 0.05386179, 2.48599187),
            "Uranus": (19.18916464, 0.04725744, 0.77263783), "Neptune": (30.06992276, 0.00859048, 1.77004347),
            "Pluto": (39.48211675, 0.24882730, 17.14001206)}
#: sidereal periods in days (JPL SSD planetary satellite mean elements) of the moons whose ellipses come from
#: their GM: the Moon and the Galilean moons (L1.2)
PERIODS = {"Moon": 27.322, "Io": 1.769138, "Europa": 3.551181, "Ganymede": 7.154553, "Callisto": 16.689018}
#: semi-major axes (km) and eccentricities (JPL SSD mean elements) of the moons whose ellipses take the mean
#: distance: the mean orbits (circles) of Phobos, Deimos, Triton and Charon; Saturn's moons (TASS 1.7) with
#: their own eccentricities
MEAN_ORBITS = {"Phobos": (9376.0, 0.0), "Deimos": (23458.0, 0.0), "Mimas": (185539.0, 0.0196),
               "Enceladus": (238042.0, 0.0047), "Tethys": (294672.0, 0.0001), "Dione": (377415.0, 0.0022),
               "Rhea": (527068.0, 0.0010), "Titan": (1221870.0, 0.0288), "Iapetus": (3560854.0, 0.0293),
               "Triton": (354759.0, 0.0), "Charon": (19591.0, 0.0)}
ECLIPTIC_POLE = np.array([0.0, -math.sin(math.radians(23.4392911)), math.cos(math.radians(23.4392911))])


def test_the_planets_ellipses_match_the_published_mean_elements() -> None:
    el = orbit_elements(J2000)
    for name, (a, e, inc) in STANDISH.items():
        k = K[name]
        # Saturn's osculating a runs 0.5 % above its mean one (Jupiter's pull); Uranus 0.2 %
        assert el.a_pc[k] / AU_PC == pytest.approx(a, rel=6e-3), name
        assert el.e[k] == pytest.approx(e, abs=5e-3), name  # Pluto's osculating e: 0.0041 below its mean
        normal = np.cross(el.p[k], el.q[k])
        got = math.degrees(math.acos(float(normal @ ECLIPTIC_POLE)))
        assert got == pytest.approx(inc, abs=0.05), name


def test_the_moons_ellipses_are_their_published_orbits() -> None:
    el = orbit_elements(J2000 + 9500.0)  # 2026
    for name, period in PERIODS.items():
        # the Moon's osculating orbit swings with the Sun's pull (its period by 1-2 %); the others within 0.5 %
        assert el.period_days[K[name]] == pytest.approx(period, rel=0.02 if name == "Moon" else 5e-3), name
    for name, (a_km, e) in MEAN_ORBITS.items():
        assert el.a_pc[K[name]] * KM_PER_PC == pytest.approx(a_km, rel=2e-3), name
        assert el.e[K[name]] == pytest.approx(e, abs=2e-3), name
    assert {ORBIT_PARENT[n] for n in ("Io", "Titan", "Moon", "Charon", "Mars")} == {"Jupiter", "Saturn", "Earth",
                                                                                   "Pluto", "Sun"}


@pytest.mark.parametrize("jd", [J2000 - 30000.0, J2000, J2000 + 9500.25, J2000 + 400000.0])
def test_every_body_is_on_its_line_and_the_ellipse_passes_through_it(jd: float) -> None:
    """The first and last vertex are the drawn body; the ellipse itself (its vertex at the body's anomaly)
    lies within 1e-6 of its size from the drawn body when the elements are those of the moment it is drawn
    at (its retarded time), 5e-5 for the Earth (it wobbles 3e-5 au about the Earth–Moon barycentre whose
    ellipse is drawn), and within 2e-4 a refresh later."""
    observer = ephemeris().world_pc(jd)[ROW["Earth"]] + np.array([0.0, 0.0, 3.0 * AU_PC])
    rows = np.array([ROW[n] for n in ORBIT_BODIES])
    parents = np.array([ROW[ORBIT_PARENT[n]] for n in ORBIT_BODIES])
    st0 = solar_system(observer, jd)
    el = orbit_elements(jd, st0.light_time_days)
    n = 72000  # 0.005° of anomaly a step: the ellipse's own vertices either side of the body are 4e-9 of a
    sag = 1.0 - math.cos(2.0 * math.pi / n)  # from their midpoint to the arc (a circle's; e ≤ 0.25: × 1.7)
    earth = np.array([name == "Earth" for name in ORBIT_BODIES])
    for later, tol in ((0.0, np.where(earth, 5e-5, 1e-6)), (REFRESH_DAYS, np.full(len(earth), 2e-4))):
        st = solar_system(observer, jd + later)
        pts = orbit_points(el, st.position_pc[rows], st.position_pc[parents], samples=n)
        assert np.array_equal(pts[:, 0], st.position_pc[rows]) and np.array_equal(pts[:, -1], pts[:, 0])
        off = np.linalg.norm(0.5 * (pts[:, 1] + pts[:, -2]) - pts[:, 0], axis=1) / el.a_pc
        bad = [ORBIT_BODIES[i] for i in np.flatnonzero(off >= 2.0 * sag + tol)]
        assert not bad, (later, bad, off.max())


def test_the_ellipse_is_the_path_the_ephemeris_takes() -> None:
    """A quarter of an orbit later, each body (from the ephemeris, not the ellipse) is within a small part of
    its orbit's size from the ellipse drawn now: 0.5 % (the planets' mutual pulls; Uranus 0.43 %), 2 % for
    the Moon (the Sun's pull)."""
    jd = J2000 + 9500.0
    el = orbit_elements(jd)
    e = ephemeris()
    for name in ORBIT_BODIES:
        k = K[name]
        quarter = float(el.period_days[k]) / 4.0
        if not e.in_range(jd + quarter):
            continue
        pos = e.world_pc(jd + quarter)
        body = pos[ROW[name]]
        parent = pos[ROW[ORBIT_PARENT[name]]]
        if name == "Earth":  # the ellipse is the Earth–Moon barycentre's: the Earth wobbles 4700 km about it
            moon = pos[ROW["Moon"]]
            body = body + (moon - body) * (1.0 / 82.30057)
        if name == "Pluto":
            body = (body + 0.1218 * pos[ROW["Charon"]]) / 1.1218
        now = e.world_pc(jd)
        curve = orbit_points(el, now[ROW[name]], now[ROW[ORBIT_PARENT[name]]], samples=3600, rows=np.array([k]))[0]
        curve = curve - now[ROW[ORBIT_PARENT[name]]] + parent  # about the parent where it is then
        miss = float(np.min(np.linalg.norm(curve - body, axis=1))) / float(el.a_pc[k])
        tol = 0.02 if name == "Moon" else 0.005
        assert miss < tol, (name, miss)


def test_an_orbit_fades_with_the_distance_relative_to_its_size() -> None:
    """At 623 px per radian (a 60° field 720 px high): the Moon's orbit is drawn near the Earth, gone from
    Saturn's distance; the Earth's is drawn across the inner system and gone from 10 pc; the fade is
    monotonic in the distance."""
    ppr = 0.5 * 720 / math.tan(math.radians(30.0))
    el = orbit_elements(J2000)
    moon, earth, neptune = el.a_pc[K["Moon"]], el.a_pc[K["Earth"]], el.a_pc[K["Neptune"]]
    assert orbit_alpha(np.array([moon]), np.array([0.01 * AU_PC]), ppr)[0] == 1.0
    assert orbit_alpha(np.array([moon]), np.array([9.0 * AU_PC]), ppr)[0] == 0.0
    assert orbit_alpha(np.array([earth]), np.array([3.0 * AU_PC]), ppr)[0] == 1.0
    assert orbit_alpha(np.array([earth, neptune]), np.array([10.0, 10.0]), ppr).tolist() == [0.0, 0.0]
    d = np.geomspace(0.1, 1e5, 400) * AU_PC
    a = orbit_alpha(np.full(400, earth), d, ppr)
    assert np.all(np.diff(a) <= 0.0) and a[0] == 1.0 and a[-1] == 0.0
    assert np.count_nonzero((a > 0) & (a < 1)) > 10  # a fade, not a switch


def test_the_elements_are_refreshed_as_the_clock_runs_not_every_frame() -> None:
    """Not while the date and the light times stay within REFRESH_DAYS of the last ones; when they leave."""
    orbits = Orbits()
    tau = np.full(11, 0.01)
    orbits.at(J2000, tau)
    orbits.at(J2000 + 1e-4, tau + 0.005)
    assert orbits.refreshes == 1
    orbits.at(J2000 + 1e-4, tau + 0.02)  # the camera flew light minutes away
    assert orbits.refreshes == 2
    orbits = Orbits()
    for k in range(100):  # 100 frames at 1 s of simulated time each
        orbits.at(J2000 + k / 86400.0)
    assert orbits.refreshes == 1
    for k in range(100):  # at x1e5: 1.16 days a second, 60 frames a second
        orbits.at(J2000 + 1.0 + k * 1e5 / 86400.0 / 60.0)
    assert 40 <= orbits.refreshes <= 101
