"""One resolver for what a user types to name a place in the sky: a star's name, ``HIP N``, or ``RA,Dec[,roll]``.

No GL. It serves ``spacesim shot --look``, ``fly --look`` and the search prompt of the window (``/``).

**Names** are matched after *folding*: case, diacritics, and everything but letters and digits are
ignored ("rosaliadecastro" finds Rosalíadecastro, "rigil kent" Rigil Kentaurus). In order:

1. an exact name, or an exact Bayer or Flamsteed designation: the letter written ("α Ori"), spelled
   ("alpha ori", "alf ori") or with its index ("α1 Cen"), the constellation by its IAU id or its Latin
   genitive ("alpha orionis", "beta canis majoris"), "61 Cyg"; where several stars share it ("α Cen":
   α1, α2 and Proxima) the brightest, and a component letter after it picks by brightness ("61 Cyg B");
2. a prefix of names: the brightest star among those it begins ("betel" → Betelgeuse; "al" → Altair,
   V 0.76, the brightest of the forty-odd "Al…" names); added targets (:meth:`Resolver.add`) come first;
3. a typo: the name most like it (``difflib``'s ratio at least :data:`TYPO_CUTOFF`: "betelguese",
   "siruis") — only *offered*: :meth:`Resolver.resolve` refuses it with "did you mean Betelgeuse?";
   :meth:`Resolver.find` returns it marked ``how="typo"``, for a caller that says what it took.

Anything else is a :class:`~spacesim.core.errors.UsageError` (exit 2) that lists the closest names.
:meth:`Resolver.find` says how a text matched (:class:`Match`), so that a caller can tell the user when it
took a prefix or a typo rather than the exact name.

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
>>> r.find("sirus").target.label, r.find("sirus").how
('Sirius', 'typo')
>>> r.resolve("sirus")
Traceback (most recent call last):
spacesim.core.errors.UsageError: no star or place named 'sirus'; did you mean Sirius?
"""
from __future__ import annotations

import difflib
import math
import re
import sys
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
    "Match",
    "Resolver",
    "Target",
    "add_bodies",
    "find_on_command_line",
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


_LETTER = re.compile(r"^([a-zα-ω]+)(\d*)$")
_COMPONENTS = "abcd"


def _desig_head(token: str) -> str | None:
    """The first word of a designation, folded: a Greek letter written or spelled (with an index:
    "α1", "alpha1"), a Latin Bayer letter ("b"), or a Flamsteed number ("61"); None if it is none."""
    if token.isdigit():
        return str(int(token))
    m = _LETTER.match(token)
    if m is None:
        return None
    letter, index = m.group(1), m.group(2)
    if letter in _GREEK:
        letter = _GREEK[letter]
    elif not (len(letter) == 1 and ("a" <= letter <= "z" or "α" <= letter <= "ω")):
        return None
    return letter + (str(int(index)) if index else "")


def _desig_keys(text: str, constellations: Mapping[str, str]) -> list[tuple[str, int]]:
    """(folded designation, component) pairs ``text`` may be: "alpha centauri" → [("αcen", 0)];
    "61 Cyg B" → [("61cyg", 1), …]. ``constellations``: folded id or genitive → folded id."""
    words = unicodedata.normalize("NFKC", text).casefold().replace("-", " ").split()
    if len(words) < 2:
        return []
    head = _desig_head(words[0])
    if head is None:
        return []
    out: list[tuple[str, int]] = []
    tails: list[tuple[list[str], int]] = [(words[1:], 0)]
    if len(words) >= 3 and len(words[-1]) == 1 and words[-1] in _COMPONENTS:
        tails.append((words[1:-1], _COMPONENTS.index(words[-1])))
    for tail, component in tails:
        con = fold("".join(tail))
        cid = constellations.get(con, con)
        out.append((head + cid, component))
    return out


def _desig_key(designation: str) -> list[str]:
    """The folded keys a designation is found by: "α1 Cen" → ["α1cen", "αcen"]; "61 Cyg" → ["61cyg"]."""
    parts = designation.casefold().split()
    if len(parts) < 2:
        return []
    head, con = parts[0], fold("".join(parts[1:]))
    keys = [head + con]
    m = _LETTER.match(head)
    if m and m.group(2):
        keys.append(m.group(1) + con)
    return keys


@dataclass(frozen=True)
class Match:
    """A :class:`Target` and how the text found it: ``"exact"`` (a name, a designation, HIP N, RA,Dec),
    ``"prefix"`` (the brightest name the text begins) or ``"typo"`` (the name most like it)."""

    target: Target
    how: str
    text: str

    def note(self) -> str | None:
        """What to tell the user when the match was not exact (None when it was)."""
        if self.how == "prefix":
            return f"{self.text.strip()!r} is taken as {self.target.label} (the brightest name it begins)"
        if self.how == "typo":
            return f"{self.text.strip()!r} is no name: taken as {self.target.label}, the closest"
        return None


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
    ``brightness``: HIP → V (orders prefix matches and shared designations, brightest first);
    ``designations``: HIP → "α Ori" or a list of them ("α Ori", "58 Ori"); ``constellations``: IAU id →
    other names of it a designation may use (its Latin genitive); ``hips``: every catalogue number
    ``HIP N`` may name (default: any)."""

    def __init__(
        self,
        names: Mapping[int, str],
        *,
        brightness: Mapping[int, float] | None = None,
        designations: Mapping[int, str | Sequence[str]] | None = None,
        constellations: Mapping[str, Sequence[str]] | None = None,
        hips: Sequence[int] | np.ndarray | None = None,
    ) -> None:
        self._brightness = dict(brightness or {})
        self._hips = None if hips is None else np.sort(np.asarray(hips).ravel())
        self._targets: dict[str, Target] = {}  # folded name -> target
        self._order: dict[str, float] = {}  # folded name -> sort key (V; extra targets first)
        self._named_stars = bool(names)  # a procedural sky has none (only the places add() brings)
        for hip, name in names.items():
            self._put(name, Target("star", name, hip=int(hip)), self._brightness.get(int(hip), 99.0))
        self._cons: dict[str, str] = {}
        for cid, others in (constellations or {}).items():
            for other in (cid, *others):
                self._cons[fold(other)] = fold(cid)
        shared: dict[str, dict[int, Target]] = {}
        for hip, given in (designations or {}).items():
            ds = [given] if isinstance(given, str) else list(given)
            label = names.get(hip) or (ds[0] if ds else f"HIP {hip}")
            for d in ds:
                for key in _desig_key(d):
                    shared.setdefault(key, {})[int(hip)] = Target("star", label, hip=int(hip))
        self._desig: dict[str, list[Target]] = {  # folded designation -> its stars, brightest first
            key: [t for _, t in sorted(stars.items(), key=lambda ht: (self._brightness.get(ht[0], 99.0), ht[0]))]
            for key, stars in shared.items()}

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
        """The target ``text`` names exactly or as a prefix; ``UsageError`` otherwise — offering the closest
        name for a typo ("did you mean Maia?"), listing the closest names when nothing is near."""
        m = self.find(text)
        if m.how == "typo":
            raise UsageError(f"no star or place named {text.strip()!r}; did you mean {m.target.label}?")
        return m.target

    def find(self, text: str) -> Match:
        """The target ``text`` names and how it matched (:class:`Match`; a typo included); ``UsageError``
        naming the closest matches when it names nothing."""
        raw = text.strip()
        if not raw:
            raise UsageError("nothing to look for: give a star name, HIP N or RA,Dec")
        m = _HIP.match(raw)
        if m:
            hip = int(m.group(1))
            if self._hips is not None and not _sorted_contains(self._hips, hip):
                raise UsageError(f"HIP {hip} is not in the star catalogue")
            named = next((t for t in self._targets.values() if t.hip == hip), None)
            return Match(Target("star", named.label if named else f"HIP {hip}", hip=hip), "exact", raw)
        if "," in raw:  # no name has a comma
            return Match(_parse_radec(raw), "exact", raw)
        key = fold(raw)
        if key in self._targets:
            return Match(self._targets[key], "exact", raw)
        for d, component in _desig_keys(raw, self._cons):
            stars = self._desig.get(d, [])
            if component < len(stars):
                return Match(stars[component], "exact", raw)
        if key:
            prefixed = [k for k in self._targets if k.startswith(key)]
            if prefixed:
                return Match(self._targets[min(prefixed, key=lambda k: (self._order[k], k))], "prefix", raw)
            # a bare number is no typo of a name ("10" is not M10)
            close = [] if key.isdigit() else difflib.get_close_matches(key, self._targets, n=1, cutoff=TYPO_CUTOFF)
            if close:
                return Match(self._targets[close[0]], "typo", raw)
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
        return self._labels(scored, n)

    def completions(self, text: str, n: int = 5) -> list[str]:
        """Names that ``text`` is a prefix of, brightest first (the search prompt's hints)."""
        key = fold(text)
        if not key:
            return []
        hits = sorted((k for k in self._targets if k.startswith(key)), key=lambda k: (self._order[k], k))
        return self._labels(hits, n)

    def _labels(self, keys: list[str], n: int) -> list[str]:
        """The first ``n`` distinct labels of ``keys``: a place with aliases ("Galactic Centre", "Galactic
        Center") is listed once."""
        out: list[str] = []
        for k in keys:
            label = self._targets[k].label
            if label not in out:
                out.append(label)
            if len(out) == n:
                break
        return out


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
    from spacesim.sky.catalog import bayer_flamsteed, star_designations, star_names
    from spacesim.sky.constellations import constellation_genitives, load_constellations

    with np.errstate(divide="ignore"):
        d = np.linalg.norm(field.positions, axis=1)
        v = apparent_magnitude(field.magnitude.astype(np.float64), np.maximum(d, 1e-300))
    from spacesim.sky.constellations import hip_indices

    all_names = star_names()
    where = dict(zip(all_names, hip_indices(field, list(all_names)).tolist(), strict=True))
    names = {h: n for h, n in all_names.items() if where[h] >= 0}
    given: dict[int, list[str]] = {h: list(ds) for h, ds in bayer_flamsteed().items()}
    for h, d in star_designations().items():  # the IAU-CSN's ("α Cen" for Proxima too)
        if d not in given.setdefault(h, []):
            given[h].append(d)
    at = dict(zip(given, hip_indices(field, list(given)).tolist(), strict=True))
    desig = {h: ds for h, ds in given.items() if at[h] >= 0}
    brightness = {h: float(v[at[h]]) for h in desig}
    brightness.update({h: float(v[where[h]]) for h in names})
    nominative = {cid: c.name for cid, c in load_constellations().items()}
    cons = {cid: (gen, nominative.get(cid, cid)) for cid, gen in constellation_genitives().items()}
    return Resolver(names, brightness=brightness, designations=desig, constellations=cons, hips=hips)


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
    say: Callable[[str], None] | None = None,
) -> tuple[float, float, float] | None:
    """``--look`` as (RA, Dec, roll): numbers as given; a name or ``HIP N`` resolved against ``field`` and
    aimed from ``position`` at the star, or with a date at a body where it is seen from ``position``
    (light-time corrected); exit 2 with the closest names when it names nothing. A prefix or a typo is
    taken, and ``say`` (default: a warning line on stderr) tells which star that is."""
    if look is None or not isinstance(look, str):
        return look
    try:
        target = find_on_command_line(resolver_for(field, jd_tt), look, "--look", say)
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


def find_on_command_line(resolver: Resolver, text: str, option: str,
                         say: Callable[[str], None] | None = None) -> Target:
    """What an option naming a star takes: the match, and a line through ``say`` (default: stderr) when it
    was a prefix or a typo ("--look: 'Betelgeuze' is no name: taken as Betelgeuse, the closest")."""
    m = resolver.find(text)
    note = m.note()
    if note is not None:
        line = f"spacesim: {option}: {note}"
        if say is None:
            print(line, file=sys.stderr)
        else:
            say(line)
    return m.target
