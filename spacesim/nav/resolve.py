"""One resolver for what a user types to name a place in the sky: a star's name, ``HIP N``, or ``RA,Dec[,roll]``.

No GL. It serves ``spacesim shot --look``, ``fly --look`` and the search prompt of the window (``/``).

**Names** are matched after *folding*: case, diacritics, and everything but letters and digits are
ignored ("rosaliadecastro" finds Rosalíadecastro, "rigil kent" Rigil Kentaurus). In order:

1. an exact name, or an exact Bayer designation as the IAU-CSN writes it ("α Ori", or spelled
   "alpha ori" / "alf ori");
2. a prefix of names: the brightest star among those it begins ("betel" → Betelgeuse; "al" → Altair,
   V 0.76, the brightest of the forty-odd "Al…" names); added targets (:meth:`Resolver.add`) come first;
3. a typo: the name most like it (``difflib``'s ratio at least :data:`TYPO_CUTOFF`: "betelguese",
   "siruis").

Anything else is a :class:`~spacesim.core.errors.UsageError` (exit 2) that lists the closest names.

**Catalogue numbers**: ``HIP 32349`` (also ``hip32349``) — any star of the catalogue, named or not.
**Directions**: ``RA,Dec`` or ``RA,Dec,roll`` in degrees (Dec within ±90).

Other modules may add their own named targets (the Galactic Centre, the Sun) with :meth:`Resolver.add`:
a point (pc, world frame) or a direction; they are matched like star names.

**Bodies of the Solar System** (``resolver_for(field, jd_tt=…)``): the Sun, the planets, Pluto and the
major moons, each a point at its centre at that date (``Target.body`` names it), ordered among the
prefix matches by a typical apparent magnitude from the Earth ("ve" → Venus, −4.4, before Vega; "ca" →
Capella before Callisto). :func:`resolve_look` aims at a body where an observer at the camera sees it
(light-time corrected).

>>> r = Resolver({27989: "Betelgeuse", 24436: "Rigel", 32349: "Sirius"}, brightness={27989: 0.45})
>>> r.resolve("betel").label, r.resolve("HIP 24436").hip, r.resolve("83.8, -5.4").ra_deg
('Betelgeuse', 24436, 83.8)
>>> r.resolve("sirus").label
'Sirius'
"""
from __future__ import annotations

import difflib
import math
import re
import unicodedata
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from spacesim.core.errors import UsageError
from spacesim.seed.coords import apparent_magnitude, unit_to_radec

if TYPE_CHECKING:
    from spacesim.sky.stars import StarField

__all__ = [
    "BODY_ORDER",
    "TARGET_PROVIDERS",
    "TYPO_CUTOFF",
    "Resolver",
    "Target",
    "add_bodies",
    "fold",
    "look_at",
    "look_of",
    "look_text",
    "resolve_look",
    "resolver_for",
    "star_index",
]

#: Smallest ``difflib.SequenceMatcher`` ratio accepted as a typo of a name.
TYPO_CUTOFF = 0.75
#: How many close names an error message lists.
SUGGESTIONS = 5

_GREEK = {
    "alpha": "α", "alf": "α", "beta": "β", "bet": "β", "gamma": "γ", "gam": "γ", "delta": "δ", "del": "δ",
    "epsilon": "ε", "eps": "ε", "zeta": "ζ", "zet": "ζ", "eta": "η", "theta": "θ", "tet": "θ", "iota": "ι",
    "iot": "ι", "kappa": "κ", "kap": "κ", "lambda": "λ", "lam": "λ", "mu": "μ", "nu": "ν", "xi": "ξ",
    "ksi": "ξ", "omicron": "ο", "omi": "ο", "pi": "π", "rho": "ρ", "sigma": "σ", "sig": "σ", "tau": "τ",
    "upsilon": "υ", "ups": "υ", "phi": "φ", "chi": "χ", "psi": "ψ", "omega": "ω", "ome": "ω",
}
_NOT_ALNUM = re.compile(r"[^0-9a-z]+")
_HIP = re.compile(r"^\s*hip\s*(\d{1,7})\s*$", re.IGNORECASE)


def fold(text: str) -> str:
    """Case-, accent- and punctuation-free form of a name, for matching.

    >>> fold("Rosalíadecastro"), fold("Rigil Kentaurus"), fold("Bake-eo")
    ('rosaliadecastro', 'rigilkentaurus', 'bakeeo')
    """
    if text.isascii():  # the same result, 10x faster: the deep-sky catalogue adds tens of thousands of names
        return _NOT_ALNUM.sub("", text.lower())
    decomposed = unicodedata.normalize("NFKD", text.casefold())
    return "".join(c for c in decomposed if c.isalnum() and not unicodedata.combining(c))


def _fold_desig(text: str) -> str:
    """A Bayer designation with the Greek letter spelled or abbreviated ("alpha ori", "alf ori", "α Ori")."""
    parts = text.casefold().split()
    if len(parts) >= 2:
        head = re.match(r"^([a-zα-ω]+)(\d*)$", parts[0])
        if head and head.group(1) in _GREEK:
            parts[0] = _GREEK[head.group(1)] + head.group(2)
    return "".join(parts)


@dataclass(frozen=True)
class Target:
    """What a text resolved to: a catalogue star, a point in space, or a direction on the sky.

    ``kind`` is ``"star"`` (``hip`` set), ``"point"`` (``position`` in pc, world frame) or
    ``"direction"`` (``ra_deg``/``dec_deg``); ``roll_deg`` is the roll asked for (RA,Dec,roll only);
    ``body`` names the body of the Solar System a point is (its centre at the resolver's date).
    """

    kind: str
    label: str
    hip: int | None = None
    position: tuple[float, float, float] | None = None
    ra_deg: float | None = None
    dec_deg: float | None = None
    roll_deg: float = 0.0
    body: str | None = None


class Resolver:
    """Resolves text to a :class:`Target` (module docstring). ``names``: HIP → proper name;
    ``brightness``: HIP → V (orders prefix matches, brightest first); ``designations``: HIP → "α Ori";
    ``hips``: every catalogue number ``HIP N`` may name (default: any)."""

    def __init__(
        self,
        names: Mapping[int, str],
        *,
        brightness: Mapping[int, float] | None = None,
        designations: Mapping[int, str] | None = None,
        hips: Sequence[int] | np.ndarray | None = None,
    ) -> None:
        self._brightness = dict(brightness or {})
        self._hips = None if hips is None else np.sort(np.asarray(hips).ravel())
        self._targets: dict[str, Target] = {}  # folded name -> target
        self._order: dict[str, float] = {}  # folded name -> sort key (V; extra targets first)
        self._named_stars = bool(names)  # a procedural sky has none (only the places add() brings)
        for hip, name in names.items():
            self._put(name, Target("star", name, hip=int(hip)), self._brightness.get(int(hip), 99.0))
        self._desig: dict[str, Target] = {}
        for hip, d in (designations or {}).items():
            label = names.get(hip, f"HIP {hip}")
            self._desig[_fold_desig(d)] = Target("star", label, hip=int(hip))

    def _put(self, name: str, target: Target, order: float) -> None:
        key = fold(name)
        if key and key not in self._targets:
            self._targets[key] = target
            self._order[key] = order

    def add(self, name: str, *, position: Sequence[float] | None = None,
            ra_deg: float | None = None, dec_deg: float | None = None, aliases: Sequence[str] = (),
            body: str | None = None, order: float = -99.0) -> None:
        """A named target that is not a catalogue star: a point (pc) or a direction (degrees). ``order``
        ranks it among prefix matches like a star's V (default: before every star); ``body`` marks a
        body of the Solar System."""
        if (position is None) == (ra_deg is None or dec_deg is None):
            raise ValueError("give either a position or both ra_deg and dec_deg")
        pos = None if position is None else tuple(float(v) for v in position)
        t = Target("point" if pos is not None else "direction", name, position=pos,  # type: ignore[arg-type]
                   ra_deg=ra_deg, dec_deg=dec_deg, body=body)
        for n in (name, *aliases):
            key = fold(n)
            self._targets[key] = t
            self._order[key] = order

    @property
    def names(self) -> list[str]:
        return sorted({t.label for t in self._targets.values()})

    def resolve(self, text: str) -> Target:
        """The target ``text`` names; ``UsageError`` naming the closest matches when it names none."""
        raw = text.strip()
        if not raw:
            raise UsageError("nothing to look for: give a star name, HIP N or RA,Dec")
        m = _HIP.match(raw)
        if m:
            hip = int(m.group(1))
            if self._hips is not None and not _sorted_contains(self._hips, hip):
                raise UsageError(f"HIP {hip} is not in the star catalogue")
            named = next((t for t in self._targets.values() if t.hip == hip), None)
            return Target("star", named.label if named else f"HIP {hip}", hip=hip)
        if "," in raw:  # no name has a comma
            return _parse_radec(raw)
        key = fold(raw)
        if key in self._targets:
            return self._targets[key]
        d = _fold_desig(raw)
        if d in self._desig:
            return self._desig[d]
        if key:
            prefixed = [k for k in self._targets if k.startswith(key)]
            if prefixed:
                return self._targets[min(prefixed, key=lambda k: (self._order[k], k))]
            # a bare number is no typo of a name ("10" is not M10)
            close = [] if key.isdigit() else difflib.get_close_matches(key, self._targets, n=1, cutoff=TYPO_CUTOFF)
            if close:
                return self._targets[close[0]]
        near = self.suggest(raw)
        if not self._named_stars:
            places = f" (places: {', '.join(near)})" if near else ""
            raise UsageError(f"no star or place named {raw!r}: this sky has no named stars "
                             f"(use HIP N or RA,Dec){places}")
        raise UsageError(f"no star or place named {raw!r}; closest: {', '.join(near)}")

    def suggest(self, text: str, n: int = SUGGESTIONS) -> list[str]:
        """The ``n`` names most like ``text`` (for an error message or the search prompt)."""
        key = fold(text)
        scored = sorted(self._targets, key=lambda k: (-difflib.SequenceMatcher(None, key, k).ratio(), k))
        out: list[str] = []
        for k in scored:
            label = self._targets[k].label
            if label not in out:
                out.append(label)
            if len(out) == n:
                break
        return out

    def completions(self, text: str, n: int = 5) -> list[str]:
        """Names that ``text`` is a prefix of, brightest first (the search prompt's hints)."""
        key = fold(text)
        if not key:
            return []
        hits = sorted((k for k in self._targets if k.startswith(key)), key=lambda k: (self._order[k], k))
        return [self._targets[k].label for k in hits[:n]]


def _sorted_contains(sorted_values: np.ndarray, value: int) -> bool:
    i = int(np.searchsorted(sorted_values, value))
    return value > 0 and i < len(sorted_values) and int(sorted_values[i]) == value


def _parse_radec(text: str) -> Target:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (2, 3):
        raise UsageError(f"a direction is RA,Dec or RA,Dec,ROLL in degrees, got {text!r}")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"a direction is RA,Dec[,ROLL] in degrees (numbers), got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise UsageError(f"RA, Dec and roll must be finite numbers, got {text!r}")
    ra, dec = values[0], values[1]
    if not -90.0 <= dec <= 90.0:
        raise UsageError(f"declination must be within -90..90 degrees, got {dec:g}")
    roll = values[2] if len(values) == 3 else 0.0
    return Target("direction", f"RA {ra:g}° Dec {dec:+g}°", ra_deg=ra, dec_deg=dec, roll_deg=roll)


def look_at(target: Target, observer: Sequence[float] | np.ndarray,
            star_position: Sequence[float] | np.ndarray | None = None) -> tuple[float, float, float]:
    """(RA, Dec, roll) in degrees to look at ``target`` from ``observer`` (pc): a direction as given; a
    point or a star (its ``star_position``) along the line from the observer to it."""
    if target.kind == "direction":
        assert target.ra_deg is not None and target.dec_deg is not None
        return (target.ra_deg, target.dec_deg, target.roll_deg)
    where = target.position if target.kind == "point" else star_position
    if where is None:
        raise ValueError(f"{target.label}: no position to look at")
    rel = np.asarray(where, dtype=np.float64) - np.asarray(observer, dtype=np.float64)
    try:
        ra, dec = unit_to_radec(rel)
    except ValueError:
        raise UsageError(f"cannot look at {target.label}: the camera is at its position") from None
    return (ra, dec, target.roll_deg)


#: Functions that add named targets to every resolver :func:`resolver_for` builds — the way other modules
#: (the galaxy: "Galactic Centre"; "the Sun") make themselves findable by ``--look`` and the search prompt:
#: ``TARGET_PROVIDERS.append(lambda r: r.add("Galactic Centre", ra_deg=266.405, dec_deg=-28.936))``.
def _galaxy_targets(resolver: Resolver) -> None:
    """"Galactic Centre" (Sgr A*, at R0 from the Sun) and "the Sun" (the origin), from the galaxy model."""
    from spacesim.galaxy.model import add_search_targets  # numpy only; imported when a resolver is built

    add_search_targets(resolver)


def _deepsky_targets(resolver: Resolver) -> None:
    """The NGC/IC and Messier objects, the Local Group and the 88 constellations (``spacesim.deepsky``): the
    real sky's, so only for a sky of catalogue stars (a procedural sky has neither its names nor its figures)."""
    if not resolver._named_stars:
        return
    from spacesim.deepsky.targets import add_search_targets  # imported when a resolver is built

    add_search_targets(resolver)


TARGET_PROVIDERS: list[Callable[[Resolver], None]] = [_galaxy_targets, _deepsky_targets]


#: A typical apparent magnitude of each body from the Earth: its rank among prefix matches.
BODY_ORDER = {
    "Sun": -26.7, "Moon": -12.7, "Venus": -4.4, "Earth": -3.9, "Jupiter": -2.5, "Mars": -1.0, "Mercury": -0.4,
    "Saturn": 0.5, "Ganymede": 4.6, "Io": 5.0, "Europa": 5.3, "Callisto": 5.6, "Uranus": 5.7, "Neptune": 7.8,
    "Titan": 8.4, "Rhea": 9.7, "Tethys": 10.2, "Dione": 10.4, "Iapetus": 11.0, "Phobos": 11.4, "Enceladus": 11.7,
    "Deimos": 12.4, "Mimas": 12.9, "Triton": 13.5, "Pluto": 14.4, "Charon": 16.8,
}


def add_bodies(resolver: Resolver, jd_tt: float) -> None:
    """The Sun, the planets, Pluto and the major moons as points at their centres at ``jd_tt`` (TT JD)."""
    from spacesim.solar.ephemeris import BODIES, ephemeris

    where = ephemeris().world_pc(jd_tt)
    for i, name in enumerate(BODIES):
        aliases = {"Sun": ("the Sun", "Sol"), "Moon": ("Luna", "the Moon")}.get(name, ())
        resolver.add(name, position=where[i], aliases=aliases, body=name, order=BODY_ORDER[name])


def resolver_for(field: StarField, jd_tt: float | None = None) -> Resolver:
    """The resolver for a star field: the catalogue's names and designations for the Hipparcos sky
    (ordered by V seen from the Sun), none for a procedural one; ``HIP N`` only for stars it holds; with a
    date (TT Julian Date) also the bodies of the Solar System (:func:`add_bodies`)."""
    r = _star_resolver(field)
    for provide in TARGET_PROVIDERS:
        provide(r)
    if jd_tt is not None:
        add_bodies(r, jd_tt)
    return r


def _star_resolver(field: StarField) -> Resolver:
    hips = np.asarray(field.hip)
    if field.source != "hipparcos":
        return Resolver({}, hips=hips)
    from spacesim.sky.catalog import star_designations, star_names

    with np.errstate(divide="ignore"):
        d = np.linalg.norm(field.positions, axis=1)
        v = apparent_magnitude(field.magnitude.astype(np.float64), np.maximum(d, 1e-300))
    from spacesim.sky.constellations import hip_indices

    all_names = star_names()
    where = dict(zip(all_names, hip_indices(field, list(all_names)).tolist(), strict=True))
    names = {h: n for h, n in all_names.items() if where[h] >= 0}
    brightness = {h: float(v[where[h]]) for h in names}
    desig = {h: s for h, s in star_designations().items() if where.get(h, -1) >= 0}
    return Resolver(names, brightness=brightness, designations=desig, hips=hips)


def star_index(field: StarField, hip: int) -> int:
    """Index in ``field`` of catalogue star ``hip``; ``UsageError`` when the field has no such star."""
    hits = np.flatnonzero(np.asarray(field.hip) == int(hip))
    if hip <= 0 or len(hits) == 0:
        raise UsageError(f"HIP {hip} is not in this sky ({field.source} stars)")
    return int(hits[0])


def look_of(rotation: np.ndarray) -> tuple[float, float, float]:
    """(RA, Dec, roll) in degrees of an orientation matrix A: the inverse of ``camera.look_orientation``,
    so ``shot --look RA,DEC,ROLL`` reproduces the view (roll 0 = north up; at the poles RA is taken from
    the up vector, as ``look_orientation`` does).

    >>> from spacesim.seed.camera import look_orientation
    >>> [round(v, 9) for v in look_of(look_orientation(83.8, -5.4, 30.0).to_matrix())]
    [83.8, -5.4, 30.0]
    """
    a = np.asarray(rotation, dtype=np.float64)
    fwd, up = -a[2], a[1]
    ra, dec = unit_to_radec(fwd)
    r, d = math.radians(ra), math.radians(dec)
    north = np.array([-math.sin(d) * math.cos(r), -math.sin(d) * math.sin(r), math.cos(d)])
    if abs(dec) > 90.0 - 1e-9:  # at a pole every meridian leads "north": take the one up points along
        ra = math.degrees(math.atan2(-up[1], -up[0]) if dec > 0 else math.atan2(up[1], up[0])) % 360.0
        r = math.radians(ra)
        north = np.array([-math.sin(d) * math.cos(r), -math.sin(d) * math.sin(r), math.cos(d)])
    east = np.cross(fwd, north)  # = the camera's right at roll 0
    roll = math.degrees(math.atan2(-float(np.dot(up, east)), float(np.dot(up, north))))
    return (ra, dec, roll + 0.0)


def look_text(rotation: np.ndarray) -> str:
    """The view centre as ``shot --look`` takes it: ``"83.80,-5.40"`` (roll added when not ~0).

    >>> from spacesim.seed.camera import look_orientation
    >>> look_text(look_orientation(83.8, -5.4).to_matrix()), look_text(look_orientation(10, 20, -15).to_matrix())
    ('83.80,-5.40', '10.00,+20.00,-15.0')
    """
    ra, dec, roll = look_of(rotation)
    text = f"{ra:.2f},{dec:+.2f}"
    return text if abs(roll) < 0.05 else f"{text},{roll:+.1f}"


def resolve_look(
    look: tuple[float, float, float] | str | None, field: StarField, position: Sequence[float],
    jd_tt: float | None = None,
) -> tuple[float, float, float] | None:
    """``--look`` as (RA, Dec, roll): numbers as given; a name or ``HIP N`` resolved against ``field`` and
    aimed from ``position`` at the star, or with a date at a body where it is seen from ``position``
    (light-time corrected); exit 2 with the closest names when it names nothing."""
    if look is None or not isinstance(look, str):
        return look
    try:
        target = resolver_for(field, jd_tt).resolve(look)
        if target.body is not None and jd_tt is not None:
            from spacesim.solar.ephemeris import ephemeris

            e = ephemeris()
            seen = e.apparent_world_pc(np.asarray(position, dtype=np.float64), jd_tt)[e.index[target.body]]
            target = Target("point", target.label, position=(float(seen[0]), float(seen[1]), float(seen[2])),
                            body=target.body)
        star = None
        if target.kind == "star" and target.hip is not None:
            i = star_index(field, target.hip)
            star = field.positions[i] if not field.at_infinity[i] else np.asarray(position) + field.positions[i]
        return look_at(target, position, star)
    except UsageError as e:
        raise UsageError(f"--look: {e}") from None
