"""The deep-sky catalogue: the NGC/IC and Messier objects of OpenNGC, the Local Group, distances.

No GL. OpenNGC (Mattia Verga, database CC BY-SA 4.0) is read from the SQLite file the PyPI package ``pyongc``
carries; ``assets/deepsky_distances.tsv`` (made by ``scripts/make_deepsky_distances.py``, CC BY-SA 4.0 as
derived data) adds the distances and structure of published tables, and the objects OpenNGC lacks (the
dwarf galaxies of the Local Group, the globular clusters outside NGC/IC). Each object's distance, in order:

1. a row of the table: a single paper for the Messier nebulae and nearby galaxies, else McConnachie 2012
   (AJ 144, 4) for the Local Group, else Harris 1996 (2010 edition) for the globular clusters;
2. the Gaia parallax OpenNGC carries, for clusters, associations and nebulae, where it is at least
   :data:`MIN_PARALLAX_MAS` (closer than 5 kpc);
3. for galaxies within :data:`VIRGO_RADIUS_DEG` of M87 with cz below 3000 km/s, the Virgo cluster's
   16.5 Mpc (Mei et al. 2007, ApJ 655, 144);
4. the Hubble flow d = cz/H0, H0 = :data:`H0` km/s/Mpc, for galaxies with cz ≥ :data:`MIN_HUBBLE_CZ`
   (below it peculiar velocities of a few hundred km/s make the distance meaningless; at 500 km/s they
   are still up to half of it);
5. none (``distance_pc`` is ``inf``; :meth:`DeepSkyCatalog.unplaced`): the object is drawn on the sky at
   infinity, but only near the Sun. It is at some finite distance we do not know, so its direction from far
   from the Sun says nothing: :func:`unplaced_weight` fades its light and its name out with the camera's
   distance from the Sun, over :data:`GALACTIC_FADE_PC` for an object of the Milky Way and
   :data:`EXTRAGALACTIC_FADE_PC` for one beyond it (:meth:`DeepSkyCatalog.extragalactic`).

``assets/deepsky_types.tsv`` corrects OpenNGC's type where a published catalogue says otherwise (the
Pleiades' nebulae are reflection nebulae, van den Bergh 1966) and gives a nebula lit by a cluster the
cluster's distance (:func:`type_overrides`).

>>> cat = load_catalog()
>>> i = cat.index("M31")
>>> cat.label[i], cat.ident[i], round(cat.distance_pc[i] / 1e3), cat.kind[i]
('M31', 'NGC0224', 783, 'G')
"""
from __future__ import annotations

import contextlib
import importlib.util
import math
import re
import sqlite3
from dataclasses import dataclass, fields
from functools import cached_property, lru_cache
from pathlib import Path

import numpy as np

from spacesim.core import arraycache, resources
from spacesim.core.errors import EnvironmentProblem
from spacesim.sky.constellations import load_constellations

__all__ = [
    "EXTRAGALACTIC_FADE_PC",
    "GALACTIC_FADE_PC",
    "GALAXY_KINDS",
    "H0",
    "KIND_NAMES",
    "MIN_HUBBLE_CZ",
    "MIN_PARALLAX_MAS",
    "DeepSkyCatalog",
    "display_name",
    "load_catalog",
    "mean_surface_brightness",
    "ongc_database",
    "unplaced_weight",
]

#: Hubble constant of the Hubble-flow distances (km/s/Mpc).
H0 = 70.0
#: Smallest cz (km/s) for which a galaxy is placed by the Hubble flow.
MIN_HUBBLE_CZ = 500.0
#: Smallest parallax (mas) taken as a distance (1/0.2 mas = 5 kpc).
MIN_PARALLAX_MAS = 0.2
#: Galaxies this close to M87 (degrees) with cz < 3000 km/s are put at the Virgo cluster's distance.
VIRGO_RADIUS_DEG = 6.0
VIRGO_DISTANCE_PC = 16.5e6
_M87 = (187.70593, 12.39112)
_C_KMS = 299792.458

#: Names in common use that OpenNGC does not list.
EXTRA_NAMES = {"NGC0104": ("47 Tucanae",), "NGC5139": ("Omega Cen",), "NGC0292": ("Small Magellanic Cloud",)}

#: OpenNGC's object types.
KIND_NAMES = {
    "*": "star", "**": "double star", "*Ass": "association of stars", "OCl": "open cluster",
    "GCl": "globular cluster", "Cl+N": "star cluster and nebula", "G": "galaxy", "GPair": "galaxy pair",
    "GTrpl": "galaxy triplet", "GGroup": "group of galaxies", "PN": "planetary nebula",
    "HII": "HII region", "DrkN": "dark nebula", "EmN": "emission nebula", "Neb": "nebula",
    "RfN": "reflection nebula", "SNR": "supernova remnant", "Nova": "nova", "Other": "other object",
}
GALAXY_KINDS = frozenset({"G", "GPair", "GTrpl", "GGroup"})
_PARALLAX_KINDS = frozenset({"OCl", "Cl+N", "*Ass", "PN", "HII", "EmN", "Neb", "RfN", "SNR"})
_SKIPPED = frozenset({"Dup", "NonEx"})
#: Kinds found both in the Milky Way and in other galaxies (an HII region of M33, a globular of M31): one with no
#: distance counts as extragalactic where it lies within a placed galaxy's catalogue size, else as Galactic.
EITHER_KINDS = frozenset({"HII", "GCl", "OCl", "*Ass", "Cl+N", "EmN", "Neb", "SNR", "Other"})

#: The camera's distances from the Sun (pc) over which an unplaced object of the Milky Way fades out. Its
#: nearest plausible distance is ~1 kpc (the nearby nebulae and clusters are placed by the table or by Gaia's
#: parallax): at the fade's start, 50 pc from the Sun, its direction is at most atan(50/1000) = 2.9° off; at its
#: end, 500 pc, up to asin(0.5) = 30° off, and beyond the direction from the Sun says nothing.
GALACTIC_FADE_PC = (50.0, 500.0)
#: The same for an unplaced object beyond the Milky Way: the Local Group's galaxies are all placed (McConnachie
#: 2012), so one with no distance is plausibly ≳ 1 Mpc away (cz under the Hubble flow's 500 km/s): at 50 kpc from
#: the Sun at most 2.9° off, at 500 kpc up to 30°.
EXTRAGALACTIC_FADE_PC = (50.0e3, 500.0e3)


def unplaced_weight(sun_distance_pc: float, extragalactic: bool | np.ndarray) -> float | np.ndarray:
    """How much of an unplaced object's light and name is shown (0–1) with the camera ``sun_distance_pc`` from
    the Sun: 1 up to the start of its fade (:data:`GALACTIC_FADE_PC`, :data:`EXTRAGALACTIC_FADE_PC`), 0 from
    its end, a smoothstep in log distance between (½ at the geometric middle). ``extragalactic`` a bool or an
    array of them (the result then an array).

    >>> unplaced_weight(0.0, False), unplaced_weight(50.0, False), unplaced_weight(500.0, False)
    (1.0, 1.0, 0.0)
    >>> round(unplaced_weight(math.sqrt(50.0 * 500.0), False), 12), unplaced_weight(500.0, True)
    (0.5, 1.0)
    >>> unplaced_weight(738e3, np.array([False, True])).tolist()
    [0.0, 0.0]
    >>> [round(float(w), 3) for w in unplaced_weight(1.58e5, np.array([False, True]))]
    [0.0, 0.5]
    """
    r = max(float(sun_distance_pc), 1e-300)
    ex = np.asarray(extragalactic, dtype=bool)
    lo = np.where(ex, EXTRAGALACTIC_FADE_PC[0], GALACTIC_FADE_PC[0])
    hi = np.where(ex, EXTRAGALACTIC_FADE_PC[1], GALACTIC_FADE_PC[1])
    t = np.clip(np.log(r / lo) / np.log(hi / lo), 0.0, 1.0)
    w = 1.0 - t * t * (3.0 - 2.0 * t)
    return float(w) if w.ndim == 0 else w


def display_name(ongc: str) -> str:
    """The usual way to write an OpenNGC name: "NGC0224" → "NGC 224", "IC0434" → "IC 434", "M040" → "M40",
    "Mel022" → "Mel 22"; other names as they are.

    >>> display_name("NGC0224"), display_name("IC0434"), display_name("NGC5194A"), display_name("M040")
    ('NGC 224', 'IC 434', 'NGC 5194A', 'M40')
    >>> display_name("Mel022"), display_name("ESO056-115")
    ('Mel 22', 'ESO056-115')
    """
    m = re.match(r"^(NGC|IC|Mel|Cr|B)0*(\d+)(\D*)$", ongc)
    if m:
        return f"{m.group(1)} {m.group(2)}{m.group(3)}"
    m = re.match(r"^M0*(\d+)$", ongc)
    return f"M{m.group(1)}" if m else ongc


def mean_surface_brightness(mag: float, major_arcmin: float, minor_arcmin: float) -> float:
    """Mean surface brightness (mag/arcsec²) of ``mag`` spread evenly over an ellipse of those axes.

    >>> round(mean_surface_brightness(3.44, 177.83, 69.66), 2)  # M31: V 3.44 over 178' x 70'
    22.3
    >>> round(mean_surface_brightness(10.0, 1.0, 1.0) - mean_surface_brightness(10.0, 2.0, 2.0), 4)
    -1.5051
    """
    area = math.pi / 4.0 * (major_arcmin * 60.0) * (minor_arcmin * 60.0)
    return mag + 2.5 * math.log10(area)


def ongc_database() -> Path:
    """The OpenNGC SQLite file of the installed ``pyongc``; exit 3 with the fix when it is missing."""
    spec = importlib.util.find_spec("pyongc")  # the data package only: its code is not imported
    if spec is None or spec.origin is None:
        raise EnvironmentProblem("the deep-sky catalogue needs the OpenNGC database: pip install pyongc")
    path = Path(spec.origin).resolve().parent / "ongc.db"
    if not path.is_file():
        raise EnvironmentProblem(f"pyongc is installed without its database {path}: pip install --force pyongc")
    return path


@dataclass(frozen=True)
class DeepSkyCatalog:
    """The deep-sky objects as columns (one row per object). Angles in degrees (J2000), sizes in arcmin
    (``nan`` where unknown), magnitudes V (B where the source has no V), distances in pc (``inf``: none).

    ``label`` is how the object is shown ("M31", "NGC 104", "Draco"); ``names`` every name it is found by
    (the label, NGC/IC designations, common names, Messier numbers); ``king_c``/``rc_arcmin``/``rh_arcmin``
    the structure of Harris's globular clusters and McConnachie's half-light radii."""

    ident: tuple[str, ...]
    label: tuple[str, ...]
    kind: tuple[str, ...]
    names: tuple[tuple[str, ...], ...]
    common: tuple[str, ...]
    hubble: tuple[str, ...]
    messier: np.ndarray
    ra_deg: np.ndarray
    dec_deg: np.ndarray
    major_arcmin: np.ndarray
    minor_arcmin: np.ndarray
    pa_deg: np.ndarray
    vmag: np.ndarray
    surface_brightness: np.ndarray
    distance_pc: np.ndarray
    distance_source: tuple[str, ...]
    king_c: np.ndarray
    rc_arcmin: np.ndarray
    rh_arcmin: np.ndarray

    def __len__(self) -> int:
        return len(self.ident)

    def index(self, name: str) -> int:
        """Row of the object a label or name (exact, case-insensitive) names; ``KeyError`` if none."""
        i = self._names.get(_key(name))
        if i is None:
            raise KeyError(name)
        return i

    @cached_property
    def content_key(self) -> str:
        """A digest of every column, for the keys of what is derived from the catalogue
        (:mod:`spacesim.core.arraycache`); :func:`load_catalog`'s catalogue carries the key it is cached
        under instead (the database's, the tables' and this module's), which names the same content."""
        parts: list[object] = []
        for f in fields(self):
            v = getattr(self, f.name)
            parts += [f.name, v if isinstance(v, np.ndarray) else "\x1f".join(map(repr, v))]
        return arraycache.digest(*parts)

    @cached_property
    def _names(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for i, names in enumerate(self.names):
            for n in names:
                out.setdefault(_key(n), i)
        return out

    def directions(self) -> np.ndarray:
        """World-frame unit vectors toward each object (N, 3)."""
        ra, dec = np.radians(self.ra_deg), np.radians(self.dec_deg)
        return np.stack([np.cos(dec) * np.cos(ra), np.cos(dec) * np.sin(ra), np.sin(dec)], axis=-1)

    def positions(self) -> np.ndarray:
        """World positions in pc (N, 3); rows with no distance hold their unit direction."""
        d = np.where(np.isfinite(self.distance_pc), self.distance_pc, 1.0)
        return self.directions() * d[:, None]

    @cached_property
    def extragalactic(self) -> np.ndarray:
        """Whether each object lies beyond the Milky Way, for fading an unplaced one (:func:`unplaced_weight`):
        a galaxy, a pair, triplet or group; a placed object farther than 100 kpc; an unplaced one of
        :data:`EITHER_KINDS` within the semi-major axis of a placed galaxy (a circle of the catalogue's major
        axis round its centre); everything else (stars, planetary and dark nebulae, the rest) is Galactic.

        >>> cat = load_catalog()
        >>> [bool(cat.extragalactic[cat.index(n)]) for n in ("M31", "M42", "NGC 604", "NGC 2264")]
        [True, False, True, False]
        """
        kinds = np.array(self.kind)
        out = np.isin(kinds, sorted(GALAXY_KINDS)) | (np.isfinite(self.distance_pc) & (self.distance_pc > 1e5))
        either = np.flatnonzero(~np.isfinite(self.distance_pc) & np.isin(kinds, sorted(EITHER_KINDS)))
        gal = np.flatnonzero(np.isin(kinds, sorted(GALAXY_KINDS)) & np.isfinite(self.distance_pc)
                             & np.isfinite(self.major_arcmin) & (self.major_arcmin > 0))
        if len(either) and len(gal):
            u = self.directions()
            cos_r = np.cos(np.radians(self.major_arcmin[gal] / 120.0))
            for start in range(0, len(either), 256):
                rows = either[start:start + 256]
                out[rows] |= np.any(u[rows] @ u[gal].T >= cos_r[None, :], axis=1)
        out.setflags(write=False)
        return out

    def unplaced(self, messier_only: bool = False) -> list[str]:
        """Labels of the objects with no usable distance (drawn at infinity near the Sun only:
        :func:`unplaced_weight`)."""
        out = [self.label[i] for i in np.flatnonzero(~np.isfinite(self.distance_pc))]
        if messier_only:
            out = [s for s in out if re.fullmatch(r"M\d+", s)]
        return out


def _key(name: str) -> str:
    return re.sub(r"[^0-9a-z]", "", name.casefold())


def _float(text: str | None) -> float:
    try:
        return float(text) if text not in (None, "") else math.nan
    except ValueError:
        return math.nan


def _table() -> list[dict[str, str]]:
    lines = resources.read_text("assets", "deepsky_distances.tsv").splitlines()
    rows = [ln.split("\t") for ln in lines if ln and not ln.startswith("#")]
    head = rows[0]
    return [dict(zip(head, r, strict=True)) for r in rows[1:]]


def type_overrides() -> dict[str, tuple[str, str, str]]:
    """OpenNGC name → (type, OpenNGC name whose distance it shares or "", reference), from
    ``assets/deepsky_types.tsv``.

    >>> type_overrides()["NGC1435"][:2]
    ('RfN', 'Mel022')
    """
    lines = resources.read_text("assets", "deepsky_types.tsv").splitlines()
    rows = [ln.split("\t") for ln in lines if ln and not ln.startswith("#")]
    head = rows[0]
    out = {}
    for r in rows[1:]:
        d = dict(zip(head, r, strict=True))
        if d["type"] not in KIND_NAMES:
            raise ValueError(f"deepsky_types.tsv: {d['object']}: unknown type {d['type']!r}")
        out[d["object"]] = (d["type"], d["distance_of"], d["reference"])
    return out


def _rank(source: str) -> int:
    """Which table row wins for an object: a single paper, then McConnachie, then Harris."""
    return 2 if source.startswith("Harris") else 1 if source.startswith("McConnachie") else 0



@lru_cache(maxsize=1)
def load_catalog() -> DeepSkyCatalog:
    """The whole catalogue (OpenNGC without its duplicate and non-existent records, plus the table's
    objects that OpenNGC lacks), loaded once per process and kept in the user cache
    (:mod:`spacesim.core.arraycache`, keyed on the database, the table and this module's code; a missing or
    broken entry is rebuilt)."""
    db = ongc_database()
    text = resources.read_text("assets", "deepsky_distances.tsv") + resources.read_text("assets", "deepsky_types.tsv")
    st = db.stat()
    key = arraycache.digest(f"{st.st_size}|{st.st_mtime_ns}|{db}|", text, Path(__file__).read_bytes())
    got = arraycache.load(_CACHE, key)
    cat = None
    if got is not None:
        with contextlib.suppress(ValueError, KeyError, TypeError, UnicodeDecodeError):
            cat = _from_arrays(got)
    if cat is None:
        cat = _build(db)
        try:
            arrays = _to_arrays(cat)
        except ValueError:  # a text holding a separator: no cache, only the build next time
            arraycache.give_up(_CACHE)
        else:
            arraycache.save(_CACHE, key, arrays)
    cat.__dict__["content_key"] = f"{_CACHE}:{key}"  # (a cached_property's slot: the columns' digest unmade)
    return cat


_CACHE = "deepsky-catalog"
_TEXT = ("ident", "label", "kind", "names", "common", "hubble", "distance_source")
#: the separators of the cached text columns: between columns, between rows, between one row's names
_COL, _ROW, _NAME = "\x1d", "\x1e", "\x1f"


def _to_arrays(cat: DeepSkyCatalog) -> dict[str, np.ndarray]:
    """The catalogue as arrays: its number columns, and its text columns as one UTF-8 byte array (rows
    and names joined by control characters, which ``str.split`` takes apart far faster than JSON is
    parsed); ValueError when a text holds one of those characters.

    >>> cat = load_catalog()
    >>> back = _from_arrays(_to_arrays(cat))
    >>> back.names == cat.names and back.label == cat.label and np.array_equal(back.ra_deg, cat.ra_deg)
    True
    """
    if any(not n for v in cat.names for n in v):
        raise ValueError("an empty deep-sky name")
    text = _COL.join(_ROW.join(_NAME.join(v) for v in cat.names) if k == "names" else _ROW.join(getattr(cat, k))
                     for k in _TEXT)
    inserted = {_COL: len(_TEXT) - 1, _ROW: (len(cat) - 1) * len(_TEXT),
                _NAME: sum(max(len(v) - 1, 0) for v in cat.names)}
    if any(text.count(sep) != n for sep, n in inserted.items()):
        raise ValueError("a deep-sky text holds a separator")
    arrays = {f.name: getattr(cat, f.name) for f in fields(cat) if f.name not in _TEXT}
    return {"text": np.frombuffer(text.encode("utf-8"), dtype=np.uint8), **arrays}


def _from_arrays(got: dict[str, np.ndarray]) -> DeepSkyCatalog:
    """:func:`_to_arrays` undone; KeyError, ValueError or TypeError for arrays it did not make."""
    parts = got["text"].tobytes().decode("utf-8").split(_COL)
    if len(parts) != len(_TEXT):
        raise ValueError("not the deep-sky catalogue's text")
    cols: dict[str, tuple[object, ...]] = {}
    for k, part in zip(_TEXT, parts, strict=True):
        rows = part.split(_ROW)
        cols[k] = tuple(tuple(r.split(_NAME)) if r else () for r in rows) if k == "names" else tuple(rows)
    arrays = {f.name: got[f.name] for f in fields(DeepSkyCatalog) if f.name not in _TEXT}
    if len({len(v) for v in (*cols.values(), *arrays.values())}) != 1:
        raise ValueError("the deep-sky catalogue's columns differ in length")
    return DeepSkyCatalog(**cols, **arrays)  # type: ignore[arg-type]


def _build(db: Path) -> DeepSkyCatalog:
    table = _table()
    by_object: dict[str, dict[str, str]] = {}
    for r in table:
        old = by_object.get(r["object"])
        if r["object"] and (old is None or _rank(r["source"]) < _rank(old["source"])):
            by_object[r["object"]] = r
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as con:
        rows = con.execute(
            "select name, type, ra, dec, majax, minax, pa, bmag, vmag, sbrightn, hubble, parallax, redshift,"
            " messier, ngc, ic, commonnames from objects").fetchall()
    extra_names: dict[str, list[str]] = {}
    for name, kind, *_, messier, ngc, ic, _common in rows:
        if kind == "Dup":  # a second record of an object: its name (and Messier number) find the first
            target = f"NGC{ngc}" if ngc else f"IC{ic}" if ic else f"M:{int(messier)}" if messier else ""
            extra_names.setdefault(target, []).append(display_name(name))
    cols: dict[str, list] = {k: [] for k in (
        "ident", "label", "kind", "names", "common", "hubble", "messier", "ra", "dec", "major", "minor", "pa",
        "vmag", "sb", "dist", "src", "c", "rc", "rh")}

    constellations = {c.name.casefold() for c in load_constellations().values()}

    def push(**kw: object) -> None:
        kw["names"] = tuple(n for n in kw["names"] if n.casefold() not in constellations)  # type: ignore[attr-defined]
        for k, v in kw.items():
            cols[k].append(v)

    m87 = np.radians(_M87)
    overrides = type_overrides()
    for (name, kind, ra, dec, majax, minax, pa, bmag, vmag, _sb, hubble, plx, z, messier, ngc, ic,
         common) in rows:
        if kind in _SKIPPED or ra is None or dec is None:
            continue
        if name in overrides:
            kind = overrides[name][0]
        ra_d, dec_d = math.degrees(ra), math.degrees(dec)
        m = int(messier) if messier else 0
        commons = [c.strip() for c in (common or "").split(",") if c.strip()]
        names = [f"M{m}", f"M {m}", f"Messier {m}"] if m else []
        names += [display_name(name), name]
        names += [display_name(f"NGC{n.strip()}") for n in (ngc or "").split(",") if n.strip()]
        names += [display_name(f"IC{n.strip()}") for n in (ic or "").split(",") if n.strip()]
        names += commons + [c[: -len(" Cluster")] for c in commons if c.endswith(" Cluster")]
        names += [*EXTRA_NAMES.get(name, ()), *extra_names.get(name, []), *(extra_names.get(f"M:{m}", []) if m else [])]
        row = by_object.get(name)
        mag = _float(vmag) if vmag is not None else _float(bmag)
        major, minor, pa_d = _float(majax), _float(minax), _float(pa)
        dist, src = math.inf, ""
        c = rc = rh = math.nan
        if row is not None:
            dist, src = float(row["distance_pc"]), row["source"]
            c, rc, rh = _float(row["king_c"]), _float(row["rc_arcmin"]), _float(row["rh_arcmin"])
            if row["type"] == "GCl" or row["source"].startswith("McConnachie"):
                names.append(row["name"])
                names += _bracketed(row["name"])  # "NGC 104 (47 Tuc)" → "47 Tuc"
            if math.isnan(mag):
                mag = _float(row["vmag"])
            if math.isnan(major):
                major, minor = _float(row["major_arcmin"]), _float(row["minor_arcmin"])
            if math.isnan(pa_d):
                pa_d = _float(row["pa_deg"])
        elif kind in _PARALLAX_KINDS and plx is not None and plx >= MIN_PARALLAX_MAS:
            dist, src = 1000.0 / plx, f"Gaia parallax {plx:.3f} mas (as carried by OpenNGC)"
        elif kind in GALAXY_KINDS and z is not None:
            cz = z * _C_KMS
            sep = _separation(ra, dec, m87[0], m87[1])
            if sep < math.radians(VIRGO_RADIUS_DEG) and cz < 3000.0:
                dist, src = VIRGO_DISTANCE_PC, "Virgo cluster, Mei et al. 2007, ApJ 655, 144 (16.5 Mpc)"
            elif cz >= MIN_HUBBLE_CZ:
                dist, src = cz / H0 * 1e6, f"Hubble flow, cz = {cz:.0f} km/s, H0 = {H0:g}"
        label = f"M{m}" if m else display_name(name)
        if not m and not re.match(r"^(NGC|IC)\d", name):  # ESO056-115, UGC05470: the name people use
            lg = _lg_label(row["name"], constellations) if row is not None and row["type"] == "G" else ""
            label = lg or (commons[0] if commons else label)
            names.append(label)
        push(ident=name, label=label, kind=kind, names=tuple(dict.fromkeys(names)),
             common=commons[0] if commons else "", hubble=hubble or "", messier=m, ra=ra_d, dec=dec_d,
             major=major, minor=minor, pa=pa_d, vmag=mag, dist=dist, src=src, c=c, rc=rc, rh=rh)
    for r in table:
        if r["object"]:
            continue
        label = _lg_label(r["name"], constellations)
        names = [label, r["name"], *_bracketed(r["name"])]
        push(ident=r["name"], label=label, kind=r["type"],
             names=tuple(dict.fromkeys(names)), common="", hubble="", messier=0,
             ra=float(r["ra_deg"]), dec=float(r["dec_deg"]), major=_float(r["major_arcmin"]),
             minor=_float(r["minor_arcmin"]), pa=_float(r["pa_deg"]), vmag=_float(r["vmag"]),
             dist=float(r["distance_pc"]), src=r["source"], c=_float(r["king_c"]), rc=_float(r["rc_arcmin"]),
             rh=_float(r["rh_arcmin"]))
    for name, (_kind, share, ref) in overrides.items():  # a nebula at the distance of the cluster lighting it
        if share and name in cols["ident"] and share in cols["ident"]:
            i, j = cols["ident"].index(name), cols["ident"].index(share)
            if not math.isfinite(cols["dist"][i]):
                cols["dist"][i] = cols["dist"][j]
                cols["src"][i] = f"the distance of {display_name(share)} ({cols['src'][j]}), as lit by it: {ref}"
    major_a = np.array(cols["major"], dtype=np.float64)
    minor_a = np.array(cols["minor"], dtype=np.float64)
    minor_a = np.where(np.isnan(minor_a), major_a, minor_a)
    vm = np.array(cols["vmag"], dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        sb = vm + 2.5 * np.log10(np.pi / 4.0 * (major_a * 60.0) * (minor_a * 60.0))
    f64 = lambda k: np.array(cols[k], dtype=np.float64)  # noqa: E731
    return DeepSkyCatalog(
        ident=tuple(cols["ident"]), label=tuple(cols["label"]), kind=tuple(cols["kind"]),
        names=tuple(cols["names"]), common=tuple(cols["common"]), hubble=tuple(cols["hubble"]),
        messier=np.array(cols["messier"], dtype=np.int32), ra_deg=f64("ra"), dec_deg=f64("dec"),
        major_arcmin=major_a, minor_arcmin=minor_a, pa_deg=f64("pa"), vmag=vm, surface_brightness=sb,
        distance_pc=f64("dist"), distance_source=tuple(cols["src"]), king_c=f64("c"), rc_arcmin=f64("rc"),
        rh_arcmin=f64("rh"))


def _bracketed(name: str) -> list[str]:
    """The other names a source writes in brackets ("NGC 104 (47 Tuc)"), not a bare number ("Sextans (I)")."""
    return [n for n in re.findall(r"\(([^)]+)\)", name) if not re.fullmatch(r"[IVX]+", n)]


def _lg_label(name: str, constellations: set[str]) -> str:
    """McConnachie's name as a label: "Sextans (I)" → "Sextans I"; "Sculptor" → "Sculptor Dwarf" (not the
    constellation)."""
    label = re.sub(r" \(I\)$", " I", name)
    return label + " Dwarf" if label.casefold() in constellations else label


def _separation(ra1: float, dec1: float, ra2: float, dec2: float) -> float:
    """Angle between two directions (radians in, radians out)."""
    c = math.sin(dec1) * math.sin(dec2) + math.cos(dec1) * math.cos(dec2) * math.cos(ra1 - ra2)
    return math.acos(max(-1.0, min(1.0, c)))
