"""The orbits of the planets, Pluto and the moons as closed curves in the world frame (GL-free).

Each orbit is the **osculating ellipse** of its body about its parent — the planets and Pluto about the Sun,
the Moon about the Earth, each major moon about its planet — from the body's state (position, and velocity by
a central difference of :data:`STEP_DAYS`) in the very ephemeris the bodies are drawn with
(:mod:`spacesim.solar.ephemeris`, :mod:`spacesim.solar.moons`), at the clock's date less the body's light
time (the moment it is drawn at):

- μ, the parent's gravitational parameter, is the sum GM of parent and body (JPL's DE421 values, km³/s²)
  for the planets, Pluto, the Moon and the Galilean moons; for the other moons (:mod:`spacesim.solar.moons`:
  mean orbits, Saturn's from the TASS 1.7 theory) μ is the vis-viva value for their mean distance
  (μ = v² / (2/r − 1/a)): the ellipse keeps that distance (Saturn's oblate field makes a point-mass μ wrong
  by up to 0.3 % for Mimas) and takes the eccentricity the model gives;
- the Earth's and Pluto's ellipses are those of the Earth–Moon and the Pluto–Charon barycentres (the
  planet's monthly wobble about them is not its orbit).

:func:`orbit_points` samples each ellipse at :data:`SAMPLES` eccentric anomalies starting at the body's own
— and puts the first and last vertex *on the drawn body* (its light-time corrected position in
:class:`~spacesim.solar.scene.BodyStates`), the ellipse's focus on the drawn parent: the body sits exactly on
its line at every frame, even between two refreshes of the elements (the ellipse itself within 1e-6 of its
size from the body when fresh, 2e-4 a refresh later: ``tests/solar/test_orbits.py``). :class:`Orbits`
refreshes the elements when the date or a light time has moved by more than :data:`REFRESH_DAYS` (0.8 ms:
two ephemeris evaluations); the vertices cost 0.2 ms of numpy for all 25 orbits (on the 2-core test machine
under load), built only for the orbits in view and once per pose and date.

The fade (:func:`orbit_alpha`) goes with the orbit's size seen from the camera: its semi-major axis over
the camera's distance from its centre, in pixels of the image — an orbit smaller than
:data:`FADE_PX` [0] pixels is not drawn, one of :data:`FADE_PX` [1] or more fully. A moon's orbit vanishes
from the outer Solar System, the planets' from a few thousand au.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from spacesim.solar.ephemeris import BODIES, KM_PER_PC, PRIMARIES, RANGE, ephemeris
from spacesim.solar.moons import _A_KM, MOON_PARENT, MOONS

__all__ = ["FADE_PX", "GM_KM3_S2", "ORBIT_BODIES", "ORBIT_PARENT", "REFRESH_DAYS", "SAMPLES", "STEP_DAYS",
           "OrbitElements", "Orbits", "orbit_alpha", "orbit_elements", "orbit_points", "osculating"]

#: Every body with an orbit drawn (all but the Sun), in :data:`BODIES` order.
ORBIT_BODIES: tuple[str, ...] = tuple(b for b in BODIES if b != "Sun")
#: body → the body it orbits
ORBIT_PARENT: dict[str, str] = {b: ("Earth" if b == "Moon" else MOON_PARENT.get(b, "Sun")) for b in ORBIT_BODIES}
#: GM in km³/s² (JPL DE421 header and JPL SSD satellite values): the Sun, the planets' systems, the Moon,
#: the Galilean moons and Jupiter alone (their parent)
GM_KM3_S2: dict[str, float] = {
    "Sun": 132712440041.9394, "Mercury": 22031.78, "Venus": 324858.59, "Earth": 398600.436, "Moon": 4902.800,
    "Mars": 42828.375, "Jupiter": 126712764.8, "Saturn": 37940585.2, "Uranus": 5794548.6, "Neptune": 6836527.1,
    "Pluto": 975.5, "Jupiter alone": 126686531.9, "Io": 5959.916, "Europa": 3202.739, "Ganymede": 9887.834,
    "Callisto": 7179.289,
}
#: vertices per orbit: the ellipse at this many eccentric anomalies, closed on the body (SAMPLES + 1 vertices)
SAMPLES = 360
#: the elements are recomputed when the date moved by more than this (TT days)
REFRESH_DAYS = 0.01
#: the half step (days) of the central difference that gives each body's velocity and, as the mean of its two
#: ends, its position (0.86 s: the mean lies within 2e-8 of the orbit's size inside the path even for Phobos)
STEP_DAYS = 1e-5
#: (none, full): an orbit's semi-major axis seen from the camera, in pixels, where its fade starts and ends
FADE_PX = (3.0, 30.0)
_SECONDS_PER_DAY = 86400.0
_ROW = {b: i for i, b in enumerate(BODIES)}
_BODY_ROWS = np.array([_ROW[b] for b in ORBIT_BODIES])
_PARENT_ROWS = np.array([_ROW[ORBIT_PARENT[b]] for b in ORBIT_BODIES])
_GALILEAN = ("Io", "Europa", "Ganymede", "Callisto")
#: each orbit's primary (the row of its light time and its dates: a moon goes with its planet)
_PRIMARY_OF = np.array([PRIMARIES.index(MOON_PARENT.get(b, b)) for b in ORBIT_BODIES])
_MOON_MASS_RATIO = GM_KM3_S2["Moon"] / GM_KM3_S2["Earth"]
_CHARON_MASS_RATIO = 0.1218  # Charon / Pluto (Brozović et al. 2015), as spacesim.solar.ephemeris has it


def _mu(body: str) -> float:
    """GM of parent + body (km³/s²), or NaN where the vis-viva value of the moon's model is used."""
    if body in _GALILEAN:
        return GM_KM3_S2["Jupiter alone"] + GM_KM3_S2[body]
    if body == "Moon":
        return GM_KM3_S2["Earth"] + GM_KM3_S2["Moon"]
    if body in MOONS:
        return math.nan
    return GM_KM3_S2["Sun"] + GM_KM3_S2[body]


_MU = np.array([_mu(b) for b in ORBIT_BODIES])
_MODEL_A_KM = np.array([_A_KM.get(b, math.nan) for b in ORBIT_BODIES])


def osculating(r_km: np.ndarray, v_km_s: np.ndarray, mu: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The osculating ellipses of states (N, 3) relative position (km) and velocity (km/s) under ``mu``
    (N,) km³/s²: (a km (N,), e (N,), P (N, 3) unit toward the pericentre, Q (N, 3) unit 90° ahead in the
    orbit's plane) — here the vis-viva a and, at the pericentre, e = r·v²/μ − 1. A near-circular orbit
    (e < 1e-9) takes P toward the body.

    >>> a, e, p, q = osculating(np.array([[7000.0, 0.0, 0.0]]), np.array([[0.0, 8.0, 0.0]]),
    ...                         np.array([398600.436]))
    >>> round(float(a[0]), 1), round(float(e[0]), 6), p[0].round(6).tolist(), q[0].round(6).tolist()
    (7990.3, 0.123933, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    """
    r = np.asarray(r_km, dtype=np.float64)
    v = np.asarray(v_km_s, dtype=np.float64)
    mu = np.asarray(mu, dtype=np.float64)
    rn = np.linalg.norm(r, axis=1)
    h = np.cross(r, v)
    e_vec = np.cross(v, h) / mu[:, None] - r / rn[:, None]
    e = np.linalg.norm(e_vec, axis=1)
    energy = 0.5 * np.sum(v * v, axis=1) - mu / rn
    a = -mu / (2.0 * energy)
    round_ = e < 1e-9
    p = np.where(round_[:, None], r / rn[:, None], e_vec / np.where(round_, 1.0, e)[:, None])
    w = h / np.linalg.norm(h, axis=1)[:, None]
    q = np.cross(w, p)
    return a, np.where(round_, 0.0, e), p, q


@dataclass(frozen=True)
class OrbitElements:
    """The osculating ellipses of :data:`ORBIT_BODIES` at ``jd_tt`` (arrays in that order): ``a_pc``,
    ``e``, ``p``/``q`` (unit axes: toward the pericentre and 90° ahead), ``period_days``."""

    jd_tt: float
    a_pc: np.ndarray
    e: np.ndarray
    p: np.ndarray
    q: np.ndarray
    period_days: np.ndarray
    #: the light times (days, per primary) the states were taken back by: each body where it is drawn
    light_time_days: np.ndarray | None = None

    names = ORBIT_BODIES


def _relative_km(pos: np.ndarray) -> np.ndarray:
    """(len(ORBIT_BODIES), 3) each body's position relative to its parent, km, from (len(BODIES), 3)
    barycentric km — the Earth's and Pluto's as their barycentres with their moon."""
    rel = pos[_BODY_ROWS] - pos[_PARENT_ROWS]
    earth, moon, sun = _ROW["Earth"], _ROW["Moon"], _ROW["Sun"]
    emb = pos[earth] + (pos[moon] - pos[earth]) * (_MOON_MASS_RATIO / (1.0 + _MOON_MASS_RATIO))
    rel[ORBIT_BODIES.index("Earth")] = emb - pos[sun]
    pluto, charon = _ROW["Pluto"], _ROW["Charon"]
    bary = (pos[pluto] + _CHARON_MASS_RATIO * pos[charon]) / (1.0 + _CHARON_MASS_RATIO)
    rel[ORBIT_BODIES.index("Pluto")] = bary - pos[sun]
    return rel


def orbit_elements(jd_tt: float, light_time_days: np.ndarray | None = None) -> OrbitElements:
    """Every drawn orbit's osculating ellipse at ``jd_tt`` (TT Julian Date; inside the ephemerides' range),
    each body's state taken at its retarded time when ``light_time_days`` (per primary, as
    :class:`~spacesim.solar.scene.BodyStates` has them) is given: the moment it is drawn at."""
    e = ephemeris()
    e.check(jd_tt)
    tau = np.zeros(len(PRIMARIES)) if light_time_days is None else np.asarray(light_time_days, dtype=np.float64)
    when = jd_tt - tau
    lo = np.clip(when - STEP_DAYS, RANGE[0], RANGE[1])  # at an end of the range: a one-sided difference
    hi = np.clip(when + STEP_DAYS, RANGE[0], RANGE[1])
    r0 = _relative_km(e.barycentric_km(lo))
    r1 = _relative_km(e.barycentric_km(hi))
    r = 0.5 * (r0 + r1)  # the state at the middle of the step: second-order in the step, like the velocity
    dt = (hi - lo)[_PRIMARY_OF] * _SECONDS_PER_DAY
    v = (r1 - r0) / dt[:, None]
    mu = _MU.copy()
    model = np.isnan(mu)
    rn = np.linalg.norm(r[model], axis=1)
    v2 = np.sum(v[model] ** 2, axis=1)
    mu[model] = v2 / (2.0 / rn - 1.0 / _MODEL_A_KM[model])
    a, ecc, p, q = osculating(r, v, mu)
    period = 2.0 * math.pi * np.sqrt(a**3 / mu) / _SECONDS_PER_DAY
    return OrbitElements(jd_tt=float(jd_tt), a_pc=a / KM_PER_PC, e=ecc, p=p, q=q, period_days=period,
                         light_time_days=None if light_time_days is None else tau.copy())


def orbit_points(elements: OrbitElements, body_pc: np.ndarray, parent_pc: np.ndarray,
                 samples: int = SAMPLES, rows: np.ndarray | None = None) -> np.ndarray:
    """(n, samples + 1, 3) world pc: the ellipses of ``elements`` (their ``rows``, default all) about the
    drawn parents ``parent_pc`` (n, 3), each sampled at ``samples`` equal steps of eccentric anomaly from
    the drawn body ``body_pc`` (n, 3) round to it again: the first and the last vertex are the body."""
    idx = np.arange(len(ORBIT_BODIES)) if rows is None else np.asarray(rows)
    a, ecc, p, q = elements.a_pc[idx], elements.e[idx], elements.p[idx], elements.q[idx]
    body = np.asarray(body_pc, dtype=np.float64).reshape(-1, 3)
    parent = np.asarray(parent_pc, dtype=np.float64).reshape(-1, 3)
    rel = body - parent
    nu = np.arctan2(np.sum(rel * q, axis=1), np.sum(rel * p, axis=1))  # the body's true anomaly
    b_over_a = np.sqrt(np.maximum(1.0 - ecc * ecc, 0.0))
    e0 = np.arctan2(b_over_a * np.sin(nu), ecc + np.cos(nu))
    c, s = _anomaly_grid(samples)  # cos and sin of E − E0 round the ellipse: E = E0 + grid
    ce, se = np.cos(e0)[:, None], np.sin(e0)[:, None]
    xy = np.empty((len(idx), samples + 1, 2))
    xy[:, :, 0] = a[:, None] * (ce * c - se * s - ecc[:, None])
    xy[:, :, 1] = (a * b_over_a)[:, None] * (se * c + ce * s)
    out = parent[:, None, :] + np.matmul(xy, np.stack([p, q], axis=1))
    out[:, 0] = body
    out[:, -1] = body
    return out


@functools.lru_cache(maxsize=4)
def _anomaly_grid(samples: int) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of ``samples`` equal steps round the circle, both ends included (read-only)."""
    t = np.linspace(0.0, 2.0 * math.pi, samples + 1)
    c, s = np.cos(t), np.sin(t)
    c.flags.writeable = s.flags.writeable = False
    return c, s


def orbit_alpha(a_pc: np.ndarray, centre_distance_pc: np.ndarray, px_per_rad: float) -> np.ndarray:
    """How much of an orbit is drawn (0 … 1): its semi-major axis seen from the camera, in pixels, through
    :data:`FADE_PX` (smoothstep); a camera inside the orbit sees it fully.

    >>> orbit_alpha(np.array([1.0, 1.0, 1.0]), np.array([0.5, 1e3, 1e6]), 1000.0).round(3).tolist()
    [1.0, 0.0, 0.0]
    >>> orbit_alpha(np.array([1.0, 1.0]), np.array([20.0, 50.0]), 1000.0).round(3).tolist()  # 50 px: all; 20 px: part
    [1.0, 0.69]
    """
    a = np.asarray(a_pc, dtype=np.float64)
    d = np.asarray(centre_distance_pc, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        px = np.where(d > a, np.arctan(a / d), math.pi / 2.0) * px_per_rad
    t = np.clip((px - FADE_PX[0]) / (FADE_PX[1] - FADE_PX[0]), 0.0, 1.0)
    return np.asarray(t * t * (3.0 - 2.0 * t))


class Orbits:
    """The elements for frames: recomputed when the date moves by more than :data:`REFRESH_DAYS` (or out of
    the last ones' reach), else reused."""

    def __init__(self, refresh_days: float = REFRESH_DAYS) -> None:
        self.refresh_days = float(refresh_days)
        self.elements: OrbitElements | None = None
        #: how many times the elements were computed (benchmarks and tests read it)
        self.refreshes = 0

    def at(self, jd_tt: float, light_time_days: np.ndarray | None = None) -> OrbitElements:
        """The elements for a frame at ``jd_tt`` whose bodies are drawn ``light_time_days`` (per primary)
        back: the last ones while neither moved by more than :attr:`refresh_days`."""
        el = self.elements
        stale = el is None or not abs(jd_tt - el.jd_tt) <= self.refresh_days
        if not stale and light_time_days is not None:
            assert el is not None
            old = el.light_time_days
            stale = old is None or not float(np.max(np.abs(np.asarray(light_time_days) - old))) <= self.refresh_days
        if stale or el is None:
            el = self.elements = orbit_elements(jd_tt, light_time_days)
            self.refreshes += 1
        return el

    @staticmethod
    def rows() -> tuple[np.ndarray, np.ndarray]:
        """(rows of the bodies, rows of their parents) in :data:`BODIES` order, one per orbit."""
        return _BODY_ROWS, _PARENT_ROWS
