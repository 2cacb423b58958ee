"""``spacesim info NAME [--date ISO] [--from NAME|X,Y,Z] [--json]``: a headless ephemeris for scripts.

For a body of the Solar System (:data:`spacesim.solar.ephemeris.BODIES`): its astrometric ICRS RA and Dec
seen from ``--from`` (default the Earth's centre), light-time corrected; its distance (au); apparent V
magnitude; phase angle and illuminated fraction; angular diameter (degrees, the equatorial one). For a
star of the catalogue (a name, a prefix or ``HIP N``, as ``--look`` takes them): its direction, distance
and apparent magnitude from the observer (phase, fraction and diameter are null where unknown). The date
defaults to now (the computer's clock, UTC).

JSON keys: ``name``, ``ra_deg``, ``dec_deg``, ``distance_au``, ``magnitude``, ``phase_angle_deg``,
``illuminated_fraction``, ``angular_diameter_deg``, ``date_utc``; a star adds ``card`` (what the flight's
information card shows: designations, constellation, distance in pc and ly, absolute magnitude, B−V,
temperature, luminosity and radius in solar units; :mod:`spacesim.sky.card`), a body ``physical`` (its
equatorial and polar radius in km, oblateness and geometric albedo, IAU 2015). A deep-sky object with no
distance adds ``distance_note`` (:data:`UNPLACED_NOTE`: the renderer fades it out away from the Sun).
"""
from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np

from spacesim.core.errors import UsageError

__all__ = ["UNPLACED_NOTE", "info_record", "run"]

#: what ``info`` says of a deep-sky object with no distance
UNPLACED_NOTE = "no distance: shown on the sky near the Sun only"


def _star_record(name: str, jd_tt: float, observer: np.ndarray, date_utc: str) -> dict[str, Any]:
    """A star by name (or a body by a prefix or typo of its name: "jupiterr", "gany")."""
    from spacesim.nav.resolve import resolver_for, star_index
    from spacesim.sky.stars import load_field
    from spacesim.solar.ephemeris import AU_KM, KM_PER_PC

    field = load_field("hipparcos", 1)
    resolver = resolver_for(field, jd_tt=jd_tt)
    target = resolver.resolve(name)
    if target.body is not None:
        return _body_record(target.body, jd_tt, observer)
    if target.kind != "star" or target.hip is None:
        deep = _deepsky_record(target.label, observer, date_utc)
        if deep is not None:
            return deep
        raise UsageError(f"{name!r} is {target.label}, not a star, deep-sky object or body of the Solar System")
    i = star_index(field, target.hip)
    p = np.asarray(field.positions[i], dtype=np.float64)
    if bool(field.at_infinity[i]):
        rel, dist_pc, mag = p, math.inf, float(field.magnitude[i])
    else:
        rel = p - observer
        dist_pc = float(np.linalg.norm(rel))
        mag = float(field.magnitude[i]) + 5.0 * math.log10(dist_pc) - 5.0
    u = rel / np.linalg.norm(rel)
    radius = float(field.radius[i])
    diameter = 2.0 * math.degrees(math.asin(min(1.0, radius / dist_pc))) if radius > 0 and dist_pc < math.inf else None
    return {"name": target.label, "ra_deg": math.degrees(math.atan2(u[1], u[0])) % 360.0,
            "dec_deg": math.degrees(math.asin(max(-1.0, min(1.0, float(u[2]))))),
            "distance_au": dist_pc * KM_PER_PC / AU_KM if dist_pc < math.inf else None,
            "magnitude": mag, "phase_angle_deg": None, "illuminated_fraction": None,
            "angular_diameter_deg": diameter, "date_utc": date_utc, "card": _card(target.hip, observer)}


def _card(hip: int, observer: np.ndarray) -> dict[str, Any] | None:
    """The information card of catalogue star ``hip`` seen from ``observer`` (None for a procedural star)."""
    import dataclasses

    from spacesim.core.units import LY_PER_PC
    from spacesim.sky.card import card_lines, star_card

    try:
        card = star_card(hip, observer)
    except KeyError:
        return None
    out = dataclasses.asdict(card)
    out["designations"] = list(card.designations)
    out["distance_ly"] = card.distance_pc * LY_PER_PC
    out["lines"] = card_lines(card)
    return out


def _physical(name: str) -> dict[str, float]:
    from spacesim.solar.bodies import BODY

    b = BODY[name]
    return {"radius_km": b.radius_km, "polar_radius_km": b.polar_radius_km, "oblateness": b.oblateness,
            "albedo": b.albedo}


def _body_record(name: str, jd_tt: float, observer: np.ndarray) -> dict[str, Any]:
    from spacesim.solar.observe import observe

    return {**observe(name, jd_tt, observer).as_json(), "physical": _physical(name)}


def _deepsky_record(label: str, observer: np.ndarray, date_utc: str) -> dict[str, Any] | None:
    """A deep-sky object (``spacesim.deepsky``) seen from ``observer``: its catalogue position and V from the
    Sun carried to the observer by its distance; plus its distance in pc, its source, type and size."""
    from spacesim.deepsky.catalog import KIND_NAMES, load_catalog
    from spacesim.solar.ephemeris import AU_KM, KM_PER_PC

    cat = load_catalog()
    try:
        i = cat.index(label)
    except KeyError:
        return None
    d_sun = float(cat.distance_pc[i])
    v = float(cat.vmag[i])
    major = float(cat.major_arcmin[i])
    if math.isfinite(d_sun):
        rel = cat.positions()[i] - observer
        dist = float(np.linalg.norm(rel))
        mag = v + 5.0 * math.log10(dist / d_sun) if math.isfinite(v) else None
        size = 2.0 * math.degrees(math.atan(d_sun * math.tan(math.radians(major / 120.0)) / dist)) if (
            math.isfinite(major)) else None
    else:
        rel, dist, mag = cat.directions()[i], math.inf, v if math.isfinite(v) else None
        size = major / 60.0 if math.isfinite(major) else None
    u = rel / np.linalg.norm(rel)
    return {"name": label, "ra_deg": math.degrees(math.atan2(u[1], u[0])) % 360.0,
            "dec_deg": math.degrees(math.asin(max(-1.0, min(1.0, float(u[2]))))),
            "distance_au": dist * KM_PER_PC / AU_KM if dist < math.inf else None,
            "distance_pc": dist if dist < math.inf else None, "distance_source": cat.distance_source[i] or None,
            "magnitude": mag, "phase_angle_deg": None, "illuminated_fraction": None,
            "angular_diameter_deg": size, "kind": KIND_NAMES.get(cat.kind[i], cat.kind[i]),
            "common_name": cat.common[i] or None, "date_utc": date_utc,
            **({} if math.isfinite(d_sun) else {"distance_note": UNPLACED_NOTE})}


def info_record(name: str, date: str | None = None,
                observer: str | tuple[float, float, float] | None = None) -> dict[str, Any]:
    """What ``spacesim info`` prints, as a dict (the JSON keys of the module docstring)."""
    from spacesim.solar.clock import format_date, now_utc, parse_date, utc_to_tt
    from spacesim.solar.ephemeris import ephemeris
    from spacesim.solar.observe import body_named, observer_position

    jd_utc = now_utc() if date is None else parse_date(date)
    jd_tt = utc_to_tt(jd_utc)
    ephemeris().check(jd_tt)
    where = observer_position(observer, jd_tt)
    body = body_named(name)
    if body is not None:
        return _body_record(body, jd_tt, where)
    return _star_record(name, jd_tt, where, format_date(jd_utc))


def _text(rec: dict[str, Any]) -> str:
    def num(key: str, fmt: str, unit: str = "") -> str:
        v = rec[key]
        return "n/a" if v is None else f"{v:{fmt}}{unit}"

    ra_h = rec["ra_deg"] / 15.0
    h = int(ra_h)
    m = (ra_h - h) * 60.0
    dec = rec["dec_deg"]
    sign = "-" if dec < 0 else "+"
    d = abs(dec)
    lines = [
        f"{rec['name']} at {rec['date_utc']}",
        f"  RA  {rec['ra_deg']:11.6f}°  ({h:02d}h {m:07.4f}m)",
        f"  Dec {dec:+11.6f}°  ({sign}{int(d):02d}° {(d - int(d)) * 60:06.3f}′)",
        f"  distance {num('distance_au', '.9g', ' au')}" + (f" ({note})" if (note := rec.get("distance_note")) else ""),
        f"  magnitude {num('magnitude', '+.2f')}",
        f"  phase angle {num('phase_angle_deg', '.3f', '°')}, illuminated {num('illuminated_fraction', '.4f')}",
        f"  angular diameter {num('angular_diameter_deg', '.6g', '°')}",
    ]
    card = rec.get("card")
    if card:
        lines += [f"  {line}" for line in card["lines"]]
    phys = rec.get("physical")
    if phys:
        lines.append(f"  radius {phys['radius_km']:,.1f} km (polar {phys['polar_radius_km']:,.1f} km, "
                     f"oblateness {phys['oblateness']:.4f}), geometric albedo {phys['albedo']:.3f}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    rec = info_record(args.name, args.date, getattr(args, "observer", None))
    print(json.dumps(rec) if args.json else _text(rec))
    return 0
