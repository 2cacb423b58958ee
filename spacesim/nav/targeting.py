"""Picking a star near the crosshair, describing it, and the autopilot that flies there. No GL.

**Picking** (:func:`nearest_to_centre`, the T key). Among the stars brighter than ``mag_limit``
(apparent, seen from the camera; default 6.5, the naked-eye limit) and within ``max_angle_deg`` of
the view axis, the one with the smallest *brightness-weighted* angle ``θ · 10^(0.1·m)`` is chosen:
a star one magnitude brighter may sit 26 % farther from the centre and still win, so a bright star
near the crosshair beats a faint one that happens to be a little closer, yet aiming straight at a
faint star still picks it. A star at the camera's own position (the Sun, seen from the origin) has
no direction and is never picked. This runs once per key press, not per frame.

**Autopilot** (the G key, :class:`Autopilot`). Two phases, integrated with the caller's ``dt`` only:

1. *turn*: the orientation is slerped (:meth:`Quaternion.slerp`, §2.2 of the seed) toward the pose
   whose forward axis points at the target — the shortest-arc turn from the current forward axis,
   so the roll is kept — at a constant angular speed ``turn_rate`` (rad/s). Each tick turns by
   ``min(remaining, turn_rate·dt)``.
2. *approach*: the camera moves along its forward axis with speed ``clip(remaining/τ, min_speed,
   max_speed)``, where ``remaining = distance − safe_distance``: an exponential approach that crosses
   kiloparsecs in seconds and slows down smoothly. A flight longer than ``max_speed · long_cruise``
   (40 kpc: to another galaxy) cruises faster, at ``remaining / long_cruise`` as the approach begins, so
   that M31's 740 kpc take ``long_cruise`` (20 s) plus the slow-down, not six minutes. A step never
   exceeds ``remaining``, and the last step lands exactly on the safe distance — it can never overshoot
   into the star. The view is
   re-aimed every tick with the same rate limit.

Then it disengages. The safe distance defaults to 0.01 pc (≈ 2,000 AU): close enough that the star
dominates the sky (Sirius at 0.01 pc is m ≈ −13.6, like the full Moon), far outside any star's
planetary system. Starting inside the safe distance, it only turns; so does
``engage(..., approach=False)`` (a star at infinity: there is nowhere to fly to). :attr:`Autopilot.outcome`
says how the last flight ended ("arrived", "aimed" or "" while engaged / never engaged).

>>> import numpy as np
>>> from spacesim.seed.camera import QuaternionCamera
>>> cam = QuaternionCamera()
>>> ap = Autopilot()
>>> ap.engage(cam, (0.0, 10.0, 0.0))
>>> for _ in range(5000):
...     if not ap.step(cam, 1 / 120):
...         break
>>> round(float(np.linalg.norm(np.array([0.0, 10.0, 0.0]) - cam.position)), 12)
0.01
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from spacesim.core.units import format_distance
from spacesim.seed.camera import Camera, QuaternionCamera
from spacesim.seed.coords import apparent_magnitude
from spacesim.seed.quaternion import Quaternion

if TYPE_CHECKING:
    from spacesim.sky.stars import StarField

__all__ = [
    "CLICK_RADIUS_PX",
    "SAFE_DISTANCE_PC",
    "Autopilot",
    "TargetInfo",
    "apparent_magnitudes",
    "click_limit",
    "nearest_to_centre",
    "star_under_cursor",
    "target_info",
]

SAFE_DISTANCE_PC = 0.01
#: Below this distance (pc) a star is "at the camera": no direction, never picked or drawn.
MIN_DISTANCE_PC = 1e-9
SUN_INDEX = 0  # == spacesim.sky.catalog.SUN_INDEX for the Hipparcos field


def _rel_and_dist(camera: Camera, field: StarField) -> tuple[np.ndarray, np.ndarray]:
    rel = np.where(field.at_infinity[:, None], field.positions, field.positions - camera.position)
    dist = np.linalg.norm(rel, axis=1)
    return rel, np.where(field.at_infinity, np.inf, dist)


def apparent_magnitudes(camera: Camera, field: StarField) -> np.ndarray:
    """Apparent magnitude of every star from the camera (``+inf`` for a star at the camera itself)."""
    _, dist = _rel_and_dist(camera, field)
    mag = field.magnitude.astype(np.float64)
    with np.errstate(divide="ignore"):
        m = np.where(field.at_infinity, mag, apparent_magnitude(mag, np.maximum(dist, 1e-300)))
    return np.where(~field.at_infinity & (dist < MIN_DISTANCE_PC), np.inf, m)


def nearest_to_centre(
    camera: Camera, field: StarField, max_angle_deg: float = 10.0, mag_limit: float = 6.5
) -> int | None:
    """Index of the star nearest the screen centre, weighted by brightness (module docstring); or None."""
    rel, dist = _rel_and_dist(camera, field)
    m = apparent_magnitudes(camera, field)
    norm = np.where(np.isfinite(dist), dist, np.linalg.norm(rel, axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        cosang = (rel @ camera.forward) / norm
    ok = (m < mag_limit) & np.isfinite(m) & (norm > 0) & (cosang >= math.cos(math.radians(max_angle_deg)))
    if not ok.any():
        return None
    idx = np.flatnonzero(ok)
    ang = np.arccos(np.clip(cosang[idx], -1.0, 1.0))
    score = ang * 10.0 ** (0.1 * m[idx])
    return int(idx[np.argmin(score)])


def click_limit(fov_deg: float) -> float:
    """Faintest apparent magnitude a click picks: the naked-eye 6.5 at 60°, deeper as you zoom in
    (2.5 mag per factor 10), so a click means a star you can see.

    >>> click_limit(60.0), click_limit(6.0)
    (6.5, 9.0)
    """
    return 6.5 + 2.5 * math.log10(60.0 / fov_deg)


#: how far (px) from a star's pixel a click still means that star
CLICK_RADIUS_PX = 10.0


def star_under_cursor(
    camera: Camera, field: StarField, size: tuple[int, int], fov_deg: float, x: float, y: float,
) -> int | None:
    """The star a click at pixel (x, y) (continuous, y down) means: among the stars brighter than
    :func:`click_limit` of the field of view whose projected pixel lies within :data:`CLICK_RADIUS_PX` of
    the click, the one with the smallest brightness-weighted distance ``r · 10^(0.1·m)`` (as
    :func:`nearest_to_centre`); None when there is none. One vectorised pass over the field per click,
    never per frame."""
    from spacesim.seed.projection import perspective

    mag_limit = click_limit(fov_deg)
    radius_px = CLICK_RADIUS_PX
    w, h = size
    rel, dist = _rel_and_dist(camera, field)
    m = apparent_magnitudes(camera, field)
    eye = rel @ camera.orientation_matrix().T
    p = perspective(fov_deg, w / h)
    with np.errstate(divide="ignore", invalid="ignore"):
        wc = -eye[:, 2]
        px = (p[0, 0] * eye[:, 0] / wc + 1.0) * 0.5 * w
        py = (1.0 - p[1, 1] * eye[:, 1] / wc) * 0.5 * h
        r = np.hypot(px - x, py - y)
    norm = np.where(np.isfinite(dist), dist, np.linalg.norm(rel, axis=1))
    ok = (wc > 1e-6 * norm) & (m < mag_limit) & np.isfinite(m) & (r <= radius_px)
    if not ok.any():
        return None
    idx = np.flatnonzero(ok)
    score = (r[idx] + 0.5) * 10.0 ** (0.1 * m[idx])
    return int(idx[np.argmin(score)])


@dataclass(frozen=True)
class TargetInfo:
    """What the HUD shows for a target."""

    index: int
    name: str
    distance_pc: float  # inf for a star at infinity
    apparent_mag: float

    def label(self) -> str:
        """One HUD line, e.g. ``Sirius  2.64 pc  m -1.46``."""
        d = "∞" if math.isinf(self.distance_pc) else format_distance(self.distance_pc)
        if math.isnan(self.apparent_mag):  # a place (the Galactic Centre), not a star
            return f"{self.name}  {d}"
        return f"{self.name}  {d}  m {self.apparent_mag:+.2f}"


def target_info(camera: Camera, field: StarField, idx: int, names: Mapping[int, str]) -> TargetInfo:
    """Name (proper name, else ``HIP n``, the Sun, or ``star n``), distance and apparent magnitude."""
    if not 0 <= idx < len(field):
        raise IndexError(f"star index {idx} out of range (0 … {len(field) - 1})")
    hip = int(field.hip[idx])
    if hip > 0:
        name = names.get(hip, f"HIP {hip}")
    elif field.source == "hipparcos" and idx == SUN_INDEX:
        name = "Sun"
    else:
        name = f"star {idx}"
    if field.at_infinity[idx]:
        return TargetInfo(idx, name, math.inf, float(field.magnitude[idx]))
    d = float(np.linalg.norm(field.positions[idx] - camera.position))
    m = float(field.magnitude[idx]) + 5.0 * math.log10(d) - 5.0 if d > MIN_DISTANCE_PC else math.inf
    return TargetInfo(idx, name, d, m)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The cross product of two 3-vectors: ``np.cross``'s products and differences, bit for bit, without its
    general broadcasting (a tenth of its time per call; the autopilot aims once a tick).

    >>> _cross(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])).tolist()
    [0.0, 0.0, 1.0]
    """
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _aim(q: Quaternion, forward: np.ndarray, direction: np.ndarray) -> Quaternion:
    """The orientation q turned by the shortest arc that takes ``forward`` onto ``direction``."""
    a = q.to_matrix()
    f = forward / np.linalg.norm(forward)
    t = direction / np.linalg.norm(direction)
    axis = _cross(f, t)
    s, c = float(np.linalg.norm(axis)), float(np.dot(f, t))
    if s < 1e-15:
        if c > 0:
            return q
        axis, s = a[1].copy(), 0.0  # exactly behind: turn about the camera's up axis (a yaw)
    ang = math.atan2(s, c)
    r = Quaternion.from_axis_angle(axis.tolist(), ang).to_matrix()  # world rotation taking f to t
    return Quaternion.from_matrix(a @ r.T)  # rows (axes) rotated: A' = A·Rᵀ


class Autopilot:
    """Turn toward a point, fly to ``safe_distance`` from it, stop (module docstring)."""

    def __init__(
        self,
        turn_rate: float = math.radians(45.0),
        tau: float = 1.5,
        min_speed: float = 0.002,
        max_speed: float = 2000.0,
        safe_distance: float = SAFE_DISTANCE_PC,
        aim_tolerance: float = 1e-9,
        min_distance: float = MIN_DISTANCE_PC,
        long_cruise: float = 20.0,
    ) -> None:
        for name, v in (("turn_rate", turn_rate), ("tau", tau), ("min_speed", min_speed),
                        ("max_speed", max_speed), ("safe_distance", safe_distance), ("long_cruise", long_cruise)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"autopilot {name} must be a positive number, got {v!r}")
        if min_speed > max_speed:
            raise ValueError("autopilot min_speed must not exceed max_speed")
        self.turn_rate = turn_rate
        self.tau = tau
        self.min_speed = min_speed
        self.max_speed = max_speed
        self.safe_distance = safe_distance
        self.long_cruise = long_cruise
        self._cruise: float | None = None  # this flight's cruise speed, set as its approach begins
        self.aim_tolerance = aim_tolerance
        #: closer than this (pc) the target counts as reached (a body of the Solar System needs far less)
        self.min_distance = min_distance
        self.target: np.ndarray | None = None
        self.phase = "idle"  # "idle" | "turn" | "approach"
        self.approach = True
        self.outcome = ""  # "arrived" | "aimed" once a flight has finished by itself

    @property
    def engaged(self) -> bool:
        return self.target is not None

    def engage(self, camera: Camera, target_pos: Sequence[float] | np.ndarray, approach: bool = True) -> None:
        """Start flying toward ``target_pos`` (pc, world frame); ``approach=False`` only turns to it."""
        _need_quaternion(camera)
        t = np.array(target_pos, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(t)):
            raise ValueError(f"autopilot target must be finite, got {t.tolist()}")
        self.outcome = ""
        if float(np.linalg.norm(t - camera.position)) <= self.min_distance:
            self.disengage()  # already there: nothing to aim at
            return
        self.target = t
        self.approach = approach
        self.phase = "turn"
        self._cruise = None

    def disengage(self) -> None:
        self.target = None
        self.phase = "idle"

    def eta(self, camera: Camera) -> float | None:
        """Seconds until arrival along the approach law from the current distance (ignoring the turn
        still to come), 0 when only turning; None when not engaged. The approach runs at ``max_speed``
        until ``remaining = max_speed·τ``, then decays exponentially (τ·ln) until the speed reaches
        ``min_speed``, then covers the last ``min_speed·τ`` at ``min_speed`` (τ).

        >>> from spacesim.seed.camera import QuaternionCamera
        >>> ap = Autopilot(tau=1.0, min_speed=1.0, max_speed=10.0, safe_distance=1.0)
        >>> ap.engage(QuaternionCamera(), (0.0, 0.0, -101.0))
        >>> round(ap.eta(QuaternionCamera()), 6)   # 90 pc at 10 pc/s, then 1·ln(10/1), then 1 s
        12.302585
        """
        if self.target is None:
            return None
        if not self.approach:
            return 0.0
        remaining = float(np.linalg.norm(self.target - camera.position)) - self.safe_distance
        if remaining <= 0:
            return 0.0
        vmax, vmin, tau = self.cruise_speed(remaining), self.min_speed, self.tau
        t = 0.0
        if remaining > vmax * tau:
            t += (remaining - vmax * tau) / vmax
            remaining = vmax * tau
        if remaining > vmin * tau:
            t += tau * math.log(remaining / (vmin * tau))
            remaining = vmin * tau
        return t + remaining / vmin

    def cruise_speed(self, remaining: float) -> float:
        """The approach's top speed: ``max_speed``, or ``remaining / long_cruise`` for a flight longer than
        ``max_speed · long_cruise`` (fixed once the approach has begun).

        >>> Autopilot().cruise_speed(8000.0), Autopilot().cruise_speed(740e3)
        (2000.0, 37000.0)
        """
        if self._cruise is not None:
            return self._cruise
        return max(self.max_speed, remaining / self.long_cruise)

    def _finish(self, outcome: str) -> bool:
        self.disengage()
        self.outcome = outcome
        return False

    def step(self, camera: Camera, dt: float) -> bool:
        """Advance by ``dt`` seconds; returns True while still engaged."""
        if self.target is None:
            return False
        cam = _need_quaternion(camera)
        if not (math.isfinite(dt) and dt >= 0):
            raise ValueError(f"dt must be a finite non-negative number, got {dt!r}")
        rel = self.target - cam.position
        dist = float(np.linalg.norm(rel))
        if dist <= self.min_distance:
            return self._finish("arrived")
        aimed = self._turn(cam, rel, dt)
        if self.phase == "turn":
            if not aimed:
                return True
            # only turn (the 1e-9 slack: a second engage after arriving re-aims, never re-lands)
            if not self.approach or dist <= self.safe_distance * (1.0 + 1e-9):
                return self._finish("aimed")
            self.phase = "approach"
            self._cruise = self.cruise_speed(dist - self.safe_distance)
            return True
        remaining = dist - self.safe_distance
        if remaining <= 0:
            return self._finish("arrived")
        speed = min(self.cruise_speed(remaining), max(self.min_speed, remaining / self.tau))
        step = speed * dt
        if step >= remaining:
            # land exactly on the safe distance, on the line to the target
            cam.position = self.target - rel / dist * self.safe_distance
            return self._finish("arrived")
        cam.move(2, -step)  # forward is −z
        return True

    def _turn(self, cam: QuaternionCamera, rel: np.ndarray, dt: float) -> bool:
        """Slerp toward the aimed pose by at most ``turn_rate·dt``; True once aimed."""
        q = cam.orientation
        goal = _aim(q, cam.forward, rel)
        remaining = q.angle_to(goal)
        limit = self.turn_rate * dt
        if remaining <= max(limit, self.aim_tolerance):
            cam.orientation = goal
            return True
        cam.orientation = q.slerp(goal, limit / remaining)
        return False


def _need_quaternion(camera: Camera) -> QuaternionCamera:
    if not isinstance(camera, QuaternionCamera):
        raise TypeError(
            f"the autopilot flies the quaternion camera, not {type(camera).__name__} "
            "(QuaternionCamera.from_camera converts one)"
        )
    return camera
