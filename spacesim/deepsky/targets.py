"""The deep-sky objects and the 88 constellations as named places for the resolver.

No GL. :func:`add_search_targets` adds, to any resolver with ``add(name, position=… | ra_deg=…, dec_deg=…,
aliases=…, order=…)`` (``spacesim.nav.resolve.Resolver``, which registers it in ``TARGET_PROVIDERS``):

* every object of :func:`~spacesim.deepsky.catalog.load_catalog` under its label ("M31", "NGC 104",
  "LMC"), with its other names as aliases ("NGC 224", "Andromeda Galaxy", "Messier 31", "47 Tuc"): a point
  at its distance, or a direction where it has none;
* each constellation by name ("Orion"): the direction of its centre (where its name is written,
  ``assets/constellations.tsv``).

Prefix matches rank them after the stars (:data:`CONSTELLATION_ORDER`, then :data:`OBJECT_ORDER` plus the
object's magnitude: "al" stays Altair, "orion n" is the Orion Nebula, "ngc 2" the brightest NGC 2…).
"""
from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from spacesim.deepsky.catalog import load_catalog
from spacesim.sky.constellations import load_constellations

__all__ = ["CONSTELLATION_ORDER", "FILL", "OBJECT_ORDER", "add_search_targets", "constellation_targets",
           "object_targets", "stand_off_distance"]

#: the share of the field of view an object's major axis fills where the autopilot stops before it
FILL = 0.8

#: Prefix-match rank of the constellations (star ranks are their V, so 40 comes after every star).
CONSTELLATION_ORDER = 40.0
#: Prefix-match rank of a deep-sky object: this plus its magnitude (after the constellations).
OBJECT_ORDER = 50.0
_LEADING_ZEROS = re.compile(r"^(NGC|IC)0+\d")


def constellation_targets() -> list[tuple[str, float, float]]:
    """(name, RA, Dec) of the 88 constellations' centres.

    >>> next(t for t in constellation_targets() if t[0] == "Orion")
    ('Orion', 84.0, 13.0)
    """
    return [(c.name, c.label_ra, c.label_dec) for c in load_constellations().values()]


def object_targets() -> list[dict[str, Any]]:
    """One dict per deep-sky object: ``name``, ``aliases``, ``order`` and either ``position`` (pc, world
    frame) or ``ra_deg``/``dec_deg``."""
    cat = load_catalog()
    pos = cat.positions().tolist()
    dist = cat.distance_pc.tolist()
    vmag = np.nan_to_num(cat.vmag, nan=30.0).tolist()
    ra, dec = cat.ra_deg.tolist(), cat.dec_deg.tolist()
    out: list[dict[str, Any]] = []
    for i, label in enumerate(cat.label):
        t: dict[str, Any] = {"name": label, "order": OBJECT_ORDER + vmag[i],
                             "aliases": [n for n in cat.names[i] if n != label and not _LEADING_ZEROS.match(n)]}
        if math.isfinite(dist[i]):
            t["position"] = tuple(pos[i])
        else:
            t["ra_deg"], t["dec_deg"] = ra[i], dec[i]
        out.append(t)
    # brightest last, so that where two objects share a name the brighter one keeps it
    out.sort(key=lambda t: -t["order"])
    return out


def add_search_targets(resolver: Any) -> None:
    """Add the deep-sky objects and the constellations (module docstring) to ``resolver``.

    >>> class R:
    ...     def __init__(self): self.got = {}
    ...     def add(self, name, **kw): self.got[name] = kw
    >>> r = R(); add_search_targets(r)
    >>> r.got["Orion"]["ra_deg"], "Andromeda Galaxy" in r.got["M31"]["aliases"], len(r.got) > 13000
    (84.0, True, True)
    """
    for t in object_targets():
        resolver.add(t.pop("name"), **t)
    for name, ra, dec in constellation_targets():  # last: a constellation keeps its name
        resolver.add(name, ra_deg=ra, dec_deg=dec, order=CONSTELLATION_ORDER)



def stand_off_distance(name: str, position: tuple[float, float, float], fov_deg: float) -> float | None:
    """How far from a deep-sky object at ``position`` (pc) its major axis spans :data:`FILL` of a vertical
    field of ``fov_deg``: where ``G`` stops. None when ``name`` is no placed object of the catalogue there.

    >>> d = stand_off_distance("M31", tuple(load_catalog().positions()[load_catalog().index("M31")]), 60.0)
    >>> round(d / 1e3, 1)  # M31's 178' at 783 kpc is 40.5 kpc across
    45.5
    """
    cat = load_catalog()
    try:
        i = cat.index(name)
    except KeyError:
        return None
    d, major = float(cat.distance_pc[i]), float(cat.major_arcmin[i])
    if not (math.isfinite(d) and math.isfinite(major)):
        return None
    p = np.asarray(position, dtype=np.float64)
    if float(np.linalg.norm(p - cat.positions()[i])) > 1e-6 * d:
        return None
    size = 2.0 * d * math.tan(math.radians(major / 60.0) / 2.0)
    return size / 2.0 / math.tan(math.radians(FILL * fov_deg) / 2.0)
