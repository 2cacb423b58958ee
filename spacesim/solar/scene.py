"""The Solar System for one frame: every body as an observer sees it, in arrays (GL-free).

:func:`solar_system` gives, for one observer (world pc) and one date (TT JD), each body's apparent
(light-time corrected) position, size, shape, orientation, lighting and brightness — what a renderer
draws and what flight needs (the nearest surface, for speed and standoff). Rows follow
:data:`spacesim.solar.ephemeris.BODIES`. About 0.8 ms of Python for all 26 bodies; :class:`SolarSystem`
caches the last result, so a frame that neither moves the camera nor the clock pays nothing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spacesim.solar.bodies import BODY, magnitude
from spacesim.solar.clock import decimal_year
from spacesim.solar.ephemeris import AU_KM, BODIES, KM_PER_PC, ephemeris

__all__ = ["BodyStates", "SolarSystem", "solar_system"]

_RADIUS_PC = np.array([BODY[n].radius_km for n in BODIES]) / KM_PER_PC
_POLAR_PC = np.array([BODY[n].polar_radius_km for n in BODIES]) / KM_PER_PC


@dataclass(frozen=True)
class BodyStates:
    """Every body seen from ``observer_pc`` at ``jd_tt``; arrays over :data:`BODIES` (float64).

    ``position_pc`` (N, 3) apparent world positions; ``distance_pc`` (N,) from the observer to the centre;
    ``radius_pc``/``polar_radius_pc`` (N,); ``pole`` (N, 3) unit north poles and ``prime_meridian_deg``
    (N,) the rotation angle W (IAU 2015); ``sun_direction`` (N, 3) unit vectors from each body to the Sun
    (the Sun's own row: zero); ``phase_deg`` (N,) the Sun–body–observer angle; ``magnitude`` (N,)
    apparent V; ``inside`` (N,) whether the observer is inside the body (it is then not drawn).
    """

    jd_tt: float
    observer_pc: np.ndarray
    position_pc: np.ndarray
    distance_pc: np.ndarray
    radius_pc: np.ndarray
    polar_radius_pc: np.ndarray
    pole: np.ndarray
    prime_meridian_deg: np.ndarray
    sun_direction: np.ndarray
    phase_deg: np.ndarray
    magnitude: np.ndarray
    inside: np.ndarray

    names = BODIES

    def nearest_surface(self) -> tuple[int, float]:
        """(row, distance in pc) of the body whose surface (its mean sphere) is nearest the observer;
        the distance is negative inside a body."""
        d = self.distance_pc - self.radius_pc
        i = int(np.argmin(d))
        return i, float(d[i])


def solar_system(observer_pc: np.ndarray, jd_tt: float) -> BodyStates:
    """Every body as seen from ``observer_pc`` (world pc) at ``jd_tt`` (TT Julian Date)."""
    e = ephemeris()
    obs = np.asarray(observer_pc, dtype=np.float64)
    pos = e.apparent_world_pc(obs, jd_tt)
    rel = pos - obs
    dist = np.linalg.norm(rel, axis=1)
    sun = pos[0]  # the Sun's retarded position stands in for the Sun each body saw (light time to it: < 0.2″)
    to_sun = sun - pos
    r_sun = np.linalg.norm(to_sun, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        sun_dir = np.where(r_sun[:, None] > 0, to_sun / r_sun[:, None], 0.0)
        to_obs = -rel / np.maximum(dist, 1e-300)[:, None]
    cos_phase = np.clip(np.sum(sun_dir * to_obs, axis=1), -1.0, 1.0)
    phase = np.degrees(np.arccos(cos_phase))
    phase[0] = 0.0
    poles = np.empty((len(BODIES), 3))
    w = np.empty(len(BODIES))
    for i, name in enumerate(BODIES):
        a, d, w[i] = BODY[name].rotation(jd_tt)
        a, d = math.radians(a), math.radians(d)
        poles[i] = (math.cos(d) * math.cos(a), math.cos(d) * math.sin(a), math.sin(d))
    mags = np.empty(len(BODIES))
    year = decimal_year(jd_tt)
    for i, name in enumerate(BODIES):
        delta = max(float(dist[i]) * KM_PER_PC / AU_KM, 1e-12)
        sun_lat = obs_lat = 0.0
        if name in ("Saturn", "Uranus"):
            sun_lat = math.degrees(math.asin(float(np.clip(np.dot(poles[i], sun_dir[i]), -1, 1))))
            obs_lat = math.degrees(math.asin(float(np.clip(np.dot(poles[i], to_obs[i]), -1, 1))))
        mags[i] = magnitude(name, float(r_sun[i]) * KM_PER_PC / AU_KM, delta, float(phase[i]),
                            sun_lat_deg=sun_lat, observer_lat_deg=obs_lat, year=year)
    return BodyStates(jd_tt=jd_tt, observer_pc=obs, position_pc=pos, distance_pc=dist, radius_pc=_RADIUS_PC,
                      polar_radius_pc=_POLAR_PC, pole=poles, prime_meridian_deg=w, sun_direction=sun_dir,
                      phase_deg=phase, magnitude=mags, inside=dist < _RADIUS_PC)


class SolarSystem:
    """:func:`solar_system` with a one-entry cache on (observer, date)."""

    def __init__(self) -> None:
        self._key: tuple[float, float, float, float] | None = None
        self._last: BodyStates | None = None

    def at(self, observer_pc: np.ndarray, jd_tt: float) -> BodyStates:
        o = np.asarray(observer_pc, dtype=np.float64)
        key = (float(o[0]), float(o[1]), float(o[2]), float(jd_tt))
        if key != self._key or self._last is None:
            self._last = solar_system(o, jd_tt)
            self._key = key
        return self._last
