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
from spacesim.solar.clock import J2000, decimal_year
from spacesim.solar.ephemeris import AU_KM, BODIES, KM_PER_PC, NODE_DAYS, Interpolated, ephemeris
from spacesim.solar.moons import MOONS, _angles

__all__ = ["INTERPOLATE_DAYS", "BodyStates", "Rotations", "SolarSystem", "rotations", "solar_system"]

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
    light_time_days: np.ndarray  # (len(PRIMARIES),): the retarded times are jd_tt minus these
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

    def brightest_within(self, direction: np.ndarray, half_angle_deg: float) -> float:
        """The apparent magnitude of the brightest body (not around the observer) whose disc reaches within
        ``half_angle_deg`` of ``direction`` (a world vector); +inf when none does."""
        u = np.asarray(direction, dtype=np.float64)
        u = u / np.linalg.norm(u)
        rel = self.position_pc - self.observer_pc
        with np.errstate(invalid="ignore", divide="ignore"):
            cos = np.clip(rel @ u / self.distance_pc, -1.0, 1.0)
            disc = np.arcsin(np.clip(self.radius_pc / self.distance_pc, 0.0, 1.0))
        ok = ~self.inside & (np.arccos(cos) - disc <= math.radians(half_angle_deg))
        return float(self.magnitude[ok].min()) if ok.any() else math.inf

    def nearest_surface(self) -> tuple[int, float]:
        """(row, distance in pc) of the body whose surface (its mean sphere) is nearest the observer;
        the distance is negative inside a body."""
        d = self.distance_pc - self.radius_pc
        i = int(np.argmin(d))
        return i, float(d[i])


def rotations(jd_tt: float) -> tuple[np.ndarray, np.ndarray]:
    """((N, 3) unit north poles, (N,) prime-meridian angles W in degrees) of every body at ``jd_tt``
    (IAU WGCCRE 2015: :meth:`spacesim.solar.bodies.Body.rotation`, one astronomy-engine time for all)."""
    import astronomy as ae

    t = ae.Time.FromTerrestrialTime(jd_tt - J2000)
    ang = np.empty((len(BODIES), 3))
    for i, name in enumerate(BODIES):
        if name in MOONS:
            ang[i] = _angles(name, jd_tt - J2000)
        else:
            axis = ae.RotationAxis(getattr(ae.Body, name), t)
            ang[i] = (axis.ra * 15.0, axis.dec, axis.spin)
    a, d = np.radians(ang[:, 0]), np.radians(ang[:, 1])
    poles = np.stack([np.cos(d) * np.cos(a), np.cos(d) * np.sin(a), np.sin(d)], axis=1)
    return poles, ang[:, 2]


class Rotations:
    """:func:`rotations` for frames: evaluated at dates :data:`~spacesim.solar.ephemeris.NODE_DAYS` apart on a
    fixed grid, the poles and the prime meridians' angles (unwrapped) between them the cubic through the
    four nodes about the date — the same orientation within the angles' own float64 resolution, a function of
    the date alone.

    >>> from spacesim.solar.clock import J2000
    >>> p, w = Rotations()(J2000 + 0.123)
    >>> q, v = rotations(J2000 + 0.123)
    >>> bool(np.abs(p - q).max() < 1e-12 and np.abs(w - v).max() < 1e-9)
    True
    """

    def __init__(self) -> None:
        self._k: int | None = None
        self._t = np.zeros(4)
        self._poles = np.zeros((4, len(BODIES), 3))
        self._w = np.zeros((4, len(BODIES)))
        # the nodes' differences from node k, as (4, values) rows: what np.tensordot(weights, ·, axes=1) would
        # reshape them to for its np.dot, made once a window (the same dot, the same bits)
        self._dpoles = np.zeros((4, 3 * len(BODIES)))
        self._dw = np.zeros((4, len(BODIES)))
        self._nodes: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def __call__(self, jd_tt: float) -> tuple[np.ndarray, np.ndarray]:
        k = math.floor(jd_tt / NODE_DAYS)
        if k != self._k:
            nodes = {kk: self._nodes[kk] if kk in self._nodes else rotations(kk * NODE_DAYS)
                     for kk in range(k - 1, k + 3)}
            self._nodes = nodes
            self._t = np.array([kk * NODE_DAYS for kk in range(k - 1, k + 3)])
            self._poles = np.stack([nodes[kk][0] for kk in range(k - 1, k + 3)])
            w = np.stack([nodes[kk][1] for kk in range(k - 1, k + 3)])
            self._w = w[1] + (w - w[1] + 180.0) % 360.0 - 180.0  # unwrapped about node k
            self._dpoles = (self._poles - self._poles[1]).reshape(4, -1)
            self._dw = self._w - self._w[1]
            self._k = k
        t = self._t
        d = jd_tt - t
        den = [(t[j] - t[(j + 1) % 4]) * (t[j] - t[(j + 2) % 4]) * (t[j] - t[(j + 3) % 4]) for j in range(4)]
        num = [d[(j + 1) % 4] * d[(j + 2) % 4] * d[(j + 3) % 4] for j in range(4)]
        wts = np.array([[float(n) / float(q) for n, q in zip(num, den, strict=True)]])
        poles = self._poles[1] + np.dot(wts, self._dpoles).reshape(len(BODIES), 3)
        w_deg = self._w[1] + np.dot(wts, self._dw).reshape(len(BODIES))
        return poles, w_deg


def solar_system(observer_pc: np.ndarray, jd_tt: float, light_time_days: np.ndarray | None = None,
                 positions: Interpolated | None = None, orientation: Rotations | None = None) -> BodyStates:
    """Every body as seen from ``observer_pc`` (world pc) at ``jd_tt`` (TT Julian Date); ``light_time_days``
    (per primary) replaces the iteration for the retarded times where the caller knows them; ``positions``
    (an :class:`~spacesim.solar.ephemeris.Interpolated`) gives the retarded positions instead of the
    ephemeris itself, ``orientation`` (a :class:`Rotations`) the poles and prime meridians."""
    e = ephemeris()
    obs = np.asarray(observer_pc, dtype=np.float64)
    e.check(jd_tt)
    tau = e.light_time_days(obs, jd_tt) if light_time_days is None else light_time_days
    pos = (e if positions is None else positions).world_pc(jd_tt - tau)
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
    poles, w = rotations(jd_tt) if orientation is None else orientation(jd_tt)
    mags = np.empty(len(BODIES))
    year = decimal_year(jd_tt)
    dist_au = (dist * (KM_PER_PC / AU_KM)).tolist()
    r_au = (r_sun * (KM_PER_PC / AU_KM)).tolist()
    phases = phase.tolist()
    for i, name in enumerate(BODIES):
        sun_lat = obs_lat = 0.0
        if name in ("Saturn", "Uranus"):
            sun_lat = math.degrees(math.asin(max(-1.0, min(1.0, float(np.dot(poles[i], sun_dir[i]))))))
            obs_lat = math.degrees(math.asin(max(-1.0, min(1.0, float(np.dot(poles[i], to_obs[i]))))))
        mags[i] = magnitude(name, r_au[i], max(dist_au[i], 1e-12), phases[i],
                            sun_lat_deg=sun_lat, observer_lat_deg=obs_lat, year=year)
    return BodyStates(jd_tt=jd_tt, observer_pc=obs, light_time_days=np.asarray(tau), position_pc=pos,
                      distance_pc=dist, radius_pc=_RADIUS_PC,
                      polar_radius_pc=_POLAR_PC, pole=poles, prime_meridian_deg=w, sun_direction=sun_dir,
                      phase_deg=phase, magnitude=mags, inside=dist < _RADIUS_PC)


#: :class:`SolarSystem` keeps the last light times while the date moves less than this (days) and the
#: observer less than :data:`REUSE_KM`: the light time then changes by under 0.05 s, the drawn position by
#: under 2 km (at 30 km/s) — frames in a flight at everyday time rates pay no light-time iteration
REUSE_DAYS = 1e-3
REUSE_KM = 1.0e4
#: … and interpolates positions and orientations while the date moves less than this between frames (days;
#: a tenth of a node, so that most frames need no new node): at faster clocks (and for a first frame) every
#: frame would need new nodes, and one direct evaluation costs less than a node and an interpolation
INTERPOLATE_DAYS = 0.1 * NODE_DAYS


class SolarSystem:
    """:func:`solar_system` for frames: a one-entry cache on (observer, date), the last light times
    reused for small steps (:data:`REUSE_DAYS`, :data:`REUSE_KM`), the positions and orientations
    interpolated between nodes seconds apart while the clock moves slowly (:data:`INTERPOLATE_DAYS`;
    :class:`~spacesim.solar.ephemeris.Interpolated`, :class:`Rotations`: the same values within the
    ephemeris's own numerical noise)."""

    def __init__(self) -> None:
        self._key: tuple[float, float, float, float] | None = None
        self._last: BodyStates | None = None
        self._positions = Interpolated()
        self._rotations = Rotations()

    def at(self, observer_pc: np.ndarray, jd_tt: float) -> BodyStates:
        o = np.asarray(observer_pc, dtype=np.float64)
        key = (float(o[0]), float(o[1]), float(o[2]), float(jd_tt))
        last = self._last
        if key == self._key and last is not None:
            return last
        tau = None
        if (last is not None and abs(jd_tt - last.jd_tt) < REUSE_DAYS
                and float(np.linalg.norm(o - last.observer_pc)) * KM_PER_PC < REUSE_KM):
            tau = last.light_time_days
        if last is not None and abs(jd_tt - last.jd_tt) < INTERPOLATE_DAYS:
            self._last = solar_system(o, jd_tt, tau, self._positions, self._rotations)
        else:
            self._last = solar_system(o, jd_tt, tau)
        self._key = key
        return self._last
