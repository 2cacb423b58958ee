"""What an observer sees of a body: direction (astrometric ICRS RA/Dec, light-time corrected), distance,
phase, size and brightness — the data behind ``spacesim info`` and the body layer.

Astrometric: the body where it was when the light arriving now left it (:mod:`spacesim.solar.ephemeris`),
no aberration or deflection; the illumination uses the Sun at that same retarded time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spacesim.core.errors import UsageError
from spacesim.solar.bodies import BODY, magnitude
from spacesim.solar.clock import decimal_year, format_date, tt_to_utc
from spacesim.solar.ephemeris import AU_KM, BODIES, KM_PER_PC, ephemeris

__all__ = ["Observation", "body_named", "observe", "observer_position"]


@dataclass(frozen=True)
class Observation:
    """One body seen from one place at one time. Angles in degrees, distance in au; ``position_pc`` the
    body's apparent (retarded) world position."""

    name: str
    ra_deg: float
    dec_deg: float
    distance_au: float
    magnitude: float
    phase_angle_deg: float
    illuminated_fraction: float
    angular_diameter_deg: float
    date_utc: str
    position_pc: tuple[float, float, float]

    def as_json(self) -> dict[str, object]:
        keys = ("ra_deg", "dec_deg", "distance_au", "magnitude", "phase_angle_deg", "illuminated_fraction",
                "angular_diameter_deg", "date_utc")
        return {"name": self.name, **{k: getattr(self, k) for k in keys}}


def body_named(text: str) -> str | None:
    """The body a name means (any case; "Sol" and "the Sun" for the Sun, "Luna" for the Moon), or None.

    >>> body_named("saturn"), body_named("The Sun"), body_named("Betelgeuse")
    ('Saturn', 'Sun', None)
    """
    key = "".join(c for c in text.casefold() if c.isalnum())
    aliases = {"sol": "Sun", "thesun": "Sun", "luna": "Moon", "themoon": "Moon", "terra": "Earth"}
    if key in aliases:
        return aliases[key]
    return next((b for b in BODIES if b.casefold() == key), None)


def observer_position(text: str | tuple[float, float, float] | None, jd_tt: float) -> np.ndarray:
    """An observer's world position (pc): None = the Earth's centre, a body's name = its centre (geometric,
    at ``jd_tt``), or X,Y,Z in parsecs."""
    if text is None:
        text = "Earth"
    if isinstance(text, str):
        body = body_named(text)
        if body is None:
            raise UsageError(f"--from: no body named {text!r} (give a body's name or X,Y,Z in parsecs)")
        return ephemeris().world_pc(jd_tt)[BODIES.index(body)]
    return np.asarray(text, dtype=np.float64)


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), float(np.dot(a, b)))


def _sub_latitude(pole: np.ndarray, toward: np.ndarray) -> float:
    return math.degrees(math.asin(max(-1.0, min(1.0, float(np.dot(pole, toward) / np.linalg.norm(toward))))))


def observe(name: str, jd_tt: float, observer_pc: np.ndarray) -> Observation:
    """Body ``name`` (one of :data:`BODIES`) seen from ``observer_pc`` (world pc) at ``jd_tt`` (TT JD).
    :class:`UsageError` when the observer is inside the body."""
    e = ephemeris()
    i = BODIES.index(name)
    seen = e.apparent_world_pc(observer_pc, jd_tt)
    rel = (seen[i] - observer_pc) * KM_PER_PC
    d_km = float(np.linalg.norm(rel))
    body = BODY[name]
    if d_km <= body.radius_km:
        raise UsageError(f"the observer is inside {name} (give --from another body or X,Y,Z)")
    ra = math.degrees(math.atan2(rel[1], rel[0])) % 360.0
    dec = math.degrees(math.asin(rel[2] / d_km))
    diameter = 2.0 * math.degrees(math.asin(body.radius_km / d_km))
    delta = d_km / AU_KM
    if name == "Sun":
        return Observation(name, ra, dec, delta, magnitude("Sun", 0.0, delta, 0.0), 0.0, 1.0, diameter,
                           format_date(tt_to_utc(jd_tt)), tuple(float(v) for v in seen[i]))  # type: ignore[arg-type]
    # the Sun as the body saw it when the light left: the Sun's position at the body's retarded time
    tau = float(np.linalg.norm(seen[i] - observer_pc)) * KM_PER_PC / 299792.458 / 86400.0
    sun = e.world_pc(jd_tt - tau)[0]
    to_sun = (sun - seen[i]) * KM_PER_PC
    to_obs = -rel
    phase = math.degrees(_angle(to_sun, to_obs))
    r_au = float(np.linalg.norm(to_sun)) / AU_KM
    sun_lat = obs_lat = 0.0
    if name in ("Saturn", "Uranus"):
        pole = body.pole(jd_tt - tau)
        sun_lat, obs_lat = _sub_latitude(pole, to_sun), _sub_latitude(pole, to_obs)
    mag = magnitude(name, r_au, delta, phase, sun_lat_deg=sun_lat, observer_lat_deg=obs_lat,
                    year=decimal_year(jd_tt))
    return Observation(name, ra, dec, delta, mag, phase, (1.0 + math.cos(math.radians(phase))) / 2.0, diameter,
                       format_date(tt_to_utc(jd_tt)), tuple(float(v) for v in seen[i]))  # type: ignore[arg-type]
