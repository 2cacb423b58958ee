"""The bodies whose shadow may fall on a body (``spacesim.render.bodies.occluders``, GL-free): the same rows in
the same order as the definition worked out one row at a time with ``math`` — over dates across the
ephemeris' span and every body — and the known eclipses found: the Moon's shadow on the Earth at the total
solar eclipse of 2026-08-12, the Earth's on the Moon at the total lunar eclipse of 2025-03-14."""
from __future__ import annotations

import math

import numpy as np

from spacesim.render.bodies import MAX_OCCLUDERS, occluders
from spacesim.solar.clock import parse_date, utc_to_tt
from spacesim.solar.ephemeris import BODIES, ephemeris
from spacesim.solar.scene import BodyStates, solar_system


def _by_definition(i: int, st: BodyStates) -> list[int]:
    """Each other body (not the Sun) ahead of body ``i`` toward the Sun, whose angle from the Sun's direction
    seen from ``i`` is under the Sun's, its own and 1.1 times body ``i``'s angular radii, nearest first."""
    if i == 0:
        return []
    p, r, s = st.position_pc.tolist(), st.radius_pc.tolist(), st.sun_direction[i].tolist()
    d_sun = math.dist(p[0], p[i])
    found = []
    for j in range(1, len(BODIES)):
        if j == i:
            continue
        v = [p[j][k] - p[i][k] for k in range(3)]
        along = sum(v[k] * s[k] for k in range(3))
        if along <= 0.0:
            continue
        d = math.hypot(*v)
        across = math.hypot(v[1] * s[2] - v[2] * s[1], v[2] * s[0] - v[0] * s[2], v[0] * s[1] - v[1] * s[0])
        sep = math.atan2(across, along)
        reach = (math.asin(min(r[0] / d_sun, 1.0)) + math.asin(min(r[j] / d, 1.0))
                 + 1.1 * math.asin(min(r[i] / d, 1.0)))
        if sep < reach:
            found.append((sep - reach, j))
    return [j for _, j in sorted(found)][:MAX_OCCLUDERS]


def _from_earth(date: str | float) -> BodyStates:
    jd = utc_to_tt(parse_date(date)) if isinstance(date, str) else date
    return solar_system(ephemeris().world_pc(jd)[BODIES.index("Earth")] + 1e-9, jd)


def test_the_occluders_are_the_definitions() -> None:
    rng = np.random.default_rng(7)
    dates = [float(d) for d in rng.uniform(2440000.0, 2470000.0, 60)]
    found = 0
    for jd in dates:
        st = _from_earth(jd)
        for i in range(len(BODIES)):
            got = occluders(i, st)
            assert got == _by_definition(i, st), (jd, BODIES[i])
            found += bool(got)
    assert found > 10  # not all empty: the moons behind their planets, the inner planets near the Sun's line


def test_the_eclipses_are_found() -> None:
    earth, moon = BODIES.index("Earth"), BODIES.index("Moon")
    assert moon in occluders(earth, _from_earth("2026-08-12T17:46:00Z"))  # the total solar eclipse
    assert earth in occluders(moon, _from_earth("2025-03-14T06:58:00Z"))  # the total lunar eclipse
    quiet = _from_earth("2026-12-17T00:00:00Z")  # fly's start: a gibbous Moon, neither shadows the other
    assert moon not in occluders(earth, quiet) and earth not in occluders(moon, quiet)
