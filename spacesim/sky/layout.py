"""Where the sky's marks go on the image: lines clipped and projected, labels placed, the RA/Dec grid. No GL.

Everything here is float64 numpy, the twin of :mod:`spacesim.seed.projection` for many points at once, so a
mark lands on the pixel its star is drawn on (the star pass normalises the camera-relative vector before
projecting; a point and its direction project to the same pixel).

**Lines** (constellation figures between finite stars, grid and boundary arcs between directions at
infinity): a segment is taken to eye space (``A·(p − c)``, docs/design.md, "The view matrix"), clipped against the plane
``z = −NEAR_Z`` (a segment that passes behind the camera keeps its visible part; both ends behind → gone),
projected to continuous pixels, and widened into a quad of ``width`` pixels — wide GL lines are not
portable (core profiles cap them at 1 px). A straight segment in space projects to a straight segment
on the image, so a figure's line passes exactly through its two stars' pixels. An arc between two
directions is drawn as the chord between their unit vectors, which spans the same plane through the
eye and so projects onto the same line as the great-circle arc; small circles (the grid's parallels,
boundaries along them) are sampled finely enough (:data:`ARC_STEP_DEG`) that the chords do not show.

**Labels** (:func:`place_one`): greedy by priority (the target first, then stars by brightness,
then constellation names, then grid labels): each label tries a few boxes around its anchor and takes
the first that lies inside the image and overlaps no box already placed, else it is dropped. So no
two labels ever overlap, and the brightest stars win the space.

>>> p = Projector.from_pose(np.eye(3), np.zeros(3), (200, 100), 90.0)
>>> p.pixels(np.array([[0.0, 0.0, -1.0], [0.5, 0.0, -1.0]])).round(6).tolist()
[[100.0, 50.0], [125.0, 50.0]]
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from spacesim.seed.coords import radec_to_unit
from spacesim.seed.projection import perspective
from spacesim.sky.relativity import aberrate

__all__ = [
    "ARC_STEP_DEG",
    "NEAR_Z",
    "LabelBox",
    "Projector",
    "densify",
    "grid_lines",
    "grid_step",
    "place_one",
    "quads",
]

#: Eye-space clipping plane for marks (unit-sphere distances, like the star pass's NEAR).
NEAR_Z = 1e-3
#: Largest angle between samples of a small circle (a grid parallel, a boundary edge).
ARC_STEP_DEG = 1.0


@dataclass(frozen=True)
class Projector:
    """Eye-space to continuous pixels for one frame (x right, y down from the top edge). With a velocity
    ``beta`` (world vector, fraction of c) every world point and direction is seen where the star pass
    draws it: aberrated (:func:`spacesim.sky.relativity.aberrate`), at its galaxy-frame distance."""

    rot: np.ndarray  # A, world → eye
    position: np.ndarray  # camera position (pc)
    size: tuple[int, int]
    fov_deg: float
    proj: np.ndarray  # 4×4
    beta: np.ndarray | None = None  # the observer's velocity (fraction of c), None or 0: at rest

    @classmethod
    def from_pose(cls, rot: np.ndarray, position: np.ndarray, size: tuple[int, int], fov_deg: float,
                  beta: np.ndarray | None = None) -> Projector:
        w, h = size
        b = None if beta is None or not np.any(beta) else np.asarray(beta, dtype=np.float64).reshape(3)
        return cls(np.asarray(rot, dtype=np.float64), np.asarray(position, dtype=np.float64), (int(w), int(h)),
                   float(fov_deg), perspective(fov_deg, w / h), b)

    @property
    def arc_stretch(self) -> float:
        """The most an arc on the sky can lengthen when seen: 1/D_min = γ(1 + β) (1 at rest)."""
        if self.beta is None:
            return 1.0
        b = float(np.linalg.norm(self.beta))
        return math.sqrt((1.0 + b) / (1.0 - b))

    def eye_points(self, world: np.ndarray) -> np.ndarray:
        """Eye-space vectors of world points (pc): A·(p − c) (aberrated, same length, when moving)."""
        rel = np.asarray(world, dtype=np.float64) - self.position
        if self.beta is not None:
            d = np.linalg.norm(rel, axis=-1, keepdims=True)
            with np.errstate(invalid="ignore", divide="ignore"):
                rel = np.where(d > 0.0, aberrate(rel / d, self.beta) * d, rel)
        return rel @ self.rot.T

    def eye_dirs(self, world_dirs: np.ndarray) -> np.ndarray:
        """Eye-space vectors of world directions (at infinity): A·d (aberrated when moving)."""
        d = np.asarray(world_dirs, dtype=np.float64)
        if self.beta is not None:
            n = np.linalg.norm(d, axis=-1, keepdims=True)
            with np.errstate(invalid="ignore", divide="ignore"):
                d = np.where(n > 0.0, aberrate(d / n, self.beta) * n, d)
        return d @ self.rot.T

    def in_front(self, eye: np.ndarray) -> np.ndarray:
        return np.asarray(-eye[..., 2] > NEAR_Z * np.linalg.norm(eye, axis=-1))

    def pixels(self, eye: np.ndarray) -> np.ndarray:
        """(N, 2) continuous pixels of eye-space vectors (callers keep only those in front)."""
        e = np.asarray(eye, dtype=np.float64).reshape(-1, 3)
        p = self.proj
        x = p[0, 0] * e[:, 0] + p[0, 2] * e[:, 2]
        y = p[1, 1] * e[:, 1] + p[1, 2] * e[:, 2]
        wc = -e[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            nx, ny = x / wc, y / wc
        w, h = self.size
        return np.stack([(nx + 1.0) * 0.5 * w, (1.0 - ny) * 0.5 * h], axis=1)

    def visible_arcs(self, e1: np.ndarray, e2: np.ndarray, max_arc_deg: float) -> np.ndarray:
        """Mask of the arcs between unit eye directions (each at most ``max_arc_deg`` long) that can touch
        the image: an end lies within the view cone (half-angle of the image diagonal) widened by the arc's
        length. Cheap culling before clipping, exact in the sense that no visible arc is dropped."""
        w, h = self.size
        half = math.atan(math.tan(math.radians(self.fov_deg) / 2.0) * math.hypot(1.0, w / h))
        cos_lim = math.cos(min(math.pi, half + math.radians(max_arc_deg) * self.arc_stretch + 1e-6))
        return np.asarray((-e1[:, 2] >= cos_lim) | (-e2[:, 2] >= cos_lim))

    def segments(self, e1: np.ndarray, e2: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Clip eye-space segments against the plane ``−z = NEAR_Z·max(|e1|, |e2|)`` and project them:
        two (N', 2) pixel arrays for the N' segments with some part in front, and the (N,) mask of
        which those are (module docstring)."""
        e1 = np.asarray(e1, dtype=np.float64).reshape(-1, 3)
        e2 = np.asarray(e2, dtype=np.float64).reshape(-1, 3)
        z1, z2 = -e1[:, 2], -e2[:, 2]
        lim = NEAR_Z * np.maximum(np.linalg.norm(e1, axis=1), np.linalg.norm(e2, axis=1))
        f1, f2 = z1 > lim, z2 > lim
        keep = f1 | f2
        mask = keep
        e1, e2, z1, z2, lim, f1, f2 = e1[keep], e2[keep], z1[keep], z2[keep], lim[keep], f1[keep], f2[keep]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(z2 != z1, (lim - z1) / (z2 - z1), 0.0)
        cut = e1 + t[:, None] * (e2 - e1)  # the point on the plane
        a = np.where(f1[:, None], e1, cut)
        b = np.where(f2[:, None], e2, cut)
        return self.pixels(a), self.pixels(b), mask


def quads(p1: np.ndarray, p2: np.ndarray, width: float) -> np.ndarray:
    """(6N, 2) float32 triangle vertices of N segments ``p1 → p2`` widened to ``width`` pixels
    (a zero-length segment becomes a square dot).

    >>> quads(np.array([[0.0, 0.0]]), np.array([[10.0, 0.0]]), 2.0)[:3].tolist()
    [[0.0, -1.0], [10.0, -1.0], [10.0, 1.0]]
    """
    p1 = np.asarray(p1, dtype=np.float64).reshape(-1, 2)
    p2 = np.asarray(p2, dtype=np.float64).reshape(-1, 2)
    d = p2 - p1
    n = np.linalg.norm(d, axis=1, keepdims=True)
    d = np.where(n > 0, d / np.where(n > 0, n, 1.0), np.array([1.0, 0.0]))
    off = np.stack([-d[:, 1], d[:, 0]], axis=1) * (0.5 * width)
    a, b, c, e = p1 - off, p2 - off, p2 + off, p1 + off
    return np.stack([a, b, c, a, c, e], axis=1).reshape(-1, 2).astype(np.float32)


def densify(radec_deg: np.ndarray, step_deg: float = ARC_STEP_DEG) -> np.ndarray:
    """A polyline in (RA, Dec) degrees with samples every ``step_deg`` or closer, interpolated linearly in
    RA/Dec (the boundaries run along B1875 meridians and parallels; the grid along J2000 ones); RA steps
    take the short way round. Returns world unit vectors, shape (k, 3)."""
    pts = np.asarray(radec_deg, dtype=np.float64)
    out = [pts[:1]]
    for (ra1, d1), (ra2, d2) in itertools.pairwise(pts):
        dra = (ra2 - ra1 + 180.0) % 360.0 - 180.0
        span = max(abs(dra) * math.cos(math.radians(0.5 * (d1 + d2))), abs(d2 - d1))
        k = max(1, math.ceil(span / step_deg))
        t = np.arange(1, k + 1) / k
        out.append(np.stack([ra1 + dra * t, d1 + (d2 - d1) * t], axis=1))
    radec = np.vstack(out)
    return radec_to_unit(radec[:, 0], radec[:, 1])


def grid_step(fov_deg: float) -> tuple[float, float]:
    """(RA step, Dec step) in degrees for a field of view: ~4–12 lines across the image.

    >>> grid_step(60.0), grid_step(20.0), grid_step(2.0)
    ((15.0, 10.0), (5.0, 5.0), (0.5, 0.5))
    """
    for fov, ra, dec in ((40.0, 15.0, 10.0), (10.0, 5.0, 5.0), (4.0, 1.25, 1.0)):
        if fov_deg >= fov:
            return ra, dec
    return 0.5, 0.5


def grid_lines(ra_step: float, dec_step: float, sample_deg: float = ARC_STEP_DEG
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The RA/Dec grid as segments between world unit vectors: (start, end, kind) with kind 0 for the
    meridians (RA = const, pole to pole), 1 for the parallels (Dec = const), 2 for the equator and the
    0h meridian (drawn brighter)."""
    starts, ends, kinds = [], [], []
    n_ra = round(360.0 / ra_step)
    s = min(sample_deg, dec_step / 2.0)
    decs = np.linspace(-90.0, 90.0, math.ceil(180.0 / s) + 1)
    for i in range(n_ra):
        ra = i * ra_step
        v = radec_to_unit(np.full_like(decs, ra), decs)
        starts.append(v[:-1])
        ends.append(v[1:])
        kinds.append(np.full(len(v) - 1, 2 if i == 0 else 0))
    n_dec = round(90.0 / dec_step)
    for j in range(-n_dec + 1, n_dec):
        dec = j * dec_step
        k = math.ceil(360.0 * math.cos(math.radians(dec)) / min(sample_deg, ra_step / 2.0)) + 1
        ras = np.linspace(0.0, 360.0, max(k, 8))
        v = radec_to_unit(ras, np.full_like(ras, dec))
        starts.append(v[:-1])
        ends.append(v[1:])
        kinds.append(np.full(len(v) - 1, 2 if j == 0 else 1))
    return np.vstack(starts), np.vstack(ends), np.concatenate(kinds)


@dataclass(frozen=True)
class LabelBox:
    """A label to place: its anchor pixel (the star), its box's width and height in pixels, the gap to keep
    from the anchor, and whether it is centred on the anchor (constellation names) or sits beside it."""

    anchor: tuple[float, float]
    width: float
    height: float
    gap: float = 5.0
    centred: bool = False


def place_one(label: LabelBox, size: tuple[int, int],
              placed: list[tuple[float, float, float, float]]) -> tuple[float, float, float, float] | None:
    """The first free box (x0, y0, x1, y1) for ``label`` inside an image of ``size``, appended to ``placed``;
    None (and ``placed`` unchanged) when every candidate overlaps a placed box or leaves the image.

    Called once per label in priority order, it is a greedy placement: a label beside its star tries right,
    left, above, below; a centred one only its centre.

    >>> taken = []
    >>> place_one(LabelBox((50.0, 50.0), 20.0, 10.0), (200, 100), taken)
    (55.0, 45.0, 75.0, 55.0)
    >>> place_one(LabelBox((52.0, 50.0), 20.0, 10.0), (200, 100), taken)
    (27.0, 45.0, 47.0, 55.0)
    """
    ax, ay = label.anchor
    bw, bh, gap = label.width, label.height, label.gap
    w_img, h_img = size
    if label.centred:
        options = [(ax - bw / 2.0, ay - bh / 2.0)]
    else:  # right of the anchor, left, above, below
        options = [(ax + gap, ay - bh / 2.0), (ax - gap - bw, ay - bh / 2.0),
                   (ax - bw / 2.0, ay - gap - bh), (ax - bw / 2.0, ay + gap)]
    for x0, y0 in options:
        x1, y1 = x0 + bw, y0 + bh
        if x0 < 0 or y0 < 0 or x1 > w_img or y1 > h_img:
            continue
        if any(x0 < q[2] and q[0] < x1 and y0 < q[3] and q[1] < y1 for q in placed):
            continue
        box = (x0, y0, x1, y1)
        placed.append(box)
        return box
    return None
