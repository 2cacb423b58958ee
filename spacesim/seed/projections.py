"""Wide projections for domes, 360° video and cube maps: eye direction ↔ pixel, both ways, in float64. No GL.

Directions are unit vectors in eye space (docs/design.md, "Frames and units": +x right, +y up, −z forward);
pixels are continuous as in :mod:`spacesim.seed.projection` (x right, y down from the top edge; pixel (col, row)
covers ``[col, col+1) × [row, row+1)``). Every function takes arrays of shape (..., 3) or (..., 2); the wide
renderer's lookup table (``spacesim.render.projected``) is computed from them.

``fisheye``
    azimuthal equidistant: the distance from the image centre is proportional to θ, the angle from the view
    direction; a disc of radius ``min(w, h) / 2`` holds θ ≤ fov/2 (fov up to 360°; 180° is a dome master), the
    camera's up toward the top of the image, everything outside the disc black.
``equirectangular``
    the whole sphere: longitude λ = atan2(x, −z) runs left → right from −180° to +180° with the view direction
    at the centre and the camera's right to the right; latitude (toward the camera's up) from +90° at the top to
    −90° at the bottom. Looking from inside with north up, east is to the left. The left and right edges are
    the same meridian (straight behind). 2:1 gives square pixels.
``cubemap``
    six 90° perspective faces of ``n × n`` pixels in one 3×2 image of ``3n × 2n``::

        +-------+-------+-------+
        | left  | front | right |      each face as seen from inside: the four side faces upright
        +-------+-------+-------+      (camera up at the top); up: its bottom edge meets the front's top
        | back  |  up   | down  |      edge; down: its top edge meets the front's bottom edge
        +-------+-------+-------+

    Faces are numbered by :data:`FACES`. A direction belongs to the face of its largest |component|; a tie (a
    direction on a seam) goes to the face of the first axis in x, y, z order, so every direction has exactly
    one face.

>>> import numpy as np
>>> [float(v) for v in fisheye_pixel(np.array([0.0, 0.0, -1.0]), (1024, 1024), 180.0)]
[512.0, 512.0, 1.0]
>>> x, y, ok = fisheye_pixel(np.array([1.0, 0.0, 0.0]), (1024, 1024), 180.0)   # 90° right: the disc's edge
>>> float(x), float(y), bool(ok)
(1024.0, 512.0, True)
>>> [float(v) for v in equirect_pixel(np.array([0.0, 1.0, -1.0]), (2048, 1024))]  # 45° up, straight ahead
[1024.0, 256.0]
>>> FACES[cube_face(np.array([0.2, -0.9, 0.1]))]
'down'
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np

__all__ = [
    "CUBE_LAYOUT", "FACES", "FACE_ROTATIONS", "KINDS", "Kind", "cube_face", "cubemap_direction",
    "cubemap_pixel", "direction_of_pixel", "equirect_direction", "equirect_pixel", "face_direction",
    "face_pixel", "fisheye_direction", "fisheye_pixel", "pixel_of_direction",
]

Kind = Literal["perspective", "fisheye", "equirectangular", "cubemap"]
#: the projections, in the order the fly view's F4 cycles them
KINDS: tuple[Kind, ...] = ("perspective", "fisheye", "equirectangular", "cubemap")

#: the cube's faces, by number
FACES = ("front", "right", "back", "left", "up", "down")
#: face number → its rotation R (3×3, eye → face eye: the face's camera sees R·d), rows = the face camera's
#: right, up and back (+z) axes in the camera's eye frame
FACE_ROTATIONS = np.array([
    [[1, 0, 0], [0, 1, 0], [0, 0, 1]],     # front: looks along −z
    [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],    # right: looks along +x
    [[-1, 0, 0], [0, 1, 0], [0, 0, -1]],   # back: looks along +z
    [[0, 0, -1], [0, 1, 0], [1, 0, 0]],    # left: looks along −x
    [[1, 0, 0], [0, 0, 1], [0, -1, 0]],    # up: looks along +y, its top edge toward the back
    [[1, 0, 0], [0, 0, -1], [0, 1, 0]],    # down: looks along −y, its top edge toward the front
], dtype=np.float64)
#: face number → (column, row) of its tile in the 3×2 cube-map image
CUBE_LAYOUT = ((1, 0), (2, 0), (0, 1), (0, 0), (1, 1), (2, 1))

_TWO_PI = 2.0 * math.pi


def _unit(d: np.ndarray) -> np.ndarray:
    d = np.asarray(d, dtype=np.float64)
    n = np.linalg.norm(d, axis=-1, keepdims=True)
    return d / np.where(n > 0, n, 1.0)


def _disc(size: tuple[int, int]) -> tuple[float, float, float]:
    w, h = size
    return 0.5 * w, 0.5 * h, 0.5 * min(w, h)


def _check_fov(fov_deg: float) -> float:
    if not (0.0 < fov_deg <= 360.0 and math.isfinite(fov_deg)):
        raise ValueError(f"a fisheye's fov must be in (0, 360] degrees, got {fov_deg!r}")
    return math.radians(fov_deg) / 2.0


def fisheye_pixel(d: np.ndarray, size: tuple[int, int], fov_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, inside) of eye directions ``d`` on a fisheye of ``size`` = (w, h): r = R·θ / (fov/2), R the disc's
    radius; ``inside`` is θ ≤ fov/2 (outside, x and y are still where the radial line would put them).

    >>> x, y, _ = fisheye_pixel(np.array([0.0, 1.0, -1.0]), (1000, 800), 180.0)   # 45° up: half way to the rim
    >>> round(float(x), 9), round(float(y), 9)
    (500.0, 200.0)
    """
    half = _check_fov(fov_deg)
    u = _unit(d)
    cx, cy, radius = _disc(size)
    rho = np.hypot(u[..., 0], u[..., 1])
    theta = np.arctan2(rho, -u[..., 2])
    r = radius * theta / half
    safe = np.where(rho > 0, rho, 1.0)
    x = cx + np.where(rho > 0, r * u[..., 0] / safe, 0.0)
    y = cy - np.where(rho > 0, r * u[..., 1] / safe, 0.0)
    return x, y, theta <= half * (1.0 + 1e-12)


def fisheye_direction(x: np.ndarray, y: np.ndarray, size: tuple[int, int], fov_deg: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """(unit eye direction (..., 3), inside) of fisheye pixels (x, y); ``inside``: within the disc.

    >>> d, ok = fisheye_direction(np.array(1024.0), np.array(512.0), (1024, 1024), 180.0)
    >>> [round(float(v), 12) + 0.0 for v in d], bool(ok)
    ([1.0, 0.0, 0.0], True)
    """
    half = _check_fov(fov_deg)
    cx, cy, radius = _disc(size)
    dx = np.asarray(x, dtype=np.float64) - cx
    dy = cy - np.asarray(y, dtype=np.float64)
    r = np.hypot(dx, dy)
    theta = r / radius * half
    safe = np.where(r > 0, r, 1.0)
    s = np.sin(theta)
    out = np.stack([np.where(r > 0, s * dx / safe, 0.0), np.where(r > 0, s * dy / safe, 0.0), -np.cos(theta)],
                   axis=-1)
    return out, r <= radius


def equirect_pixel(d: np.ndarray, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of eye directions on an equirectangular image of ``size``: x = w·(½ + λ/2π), y = h·(½ − β/π).

    >>> [float(v) for v in equirect_pixel(np.array([1.0, 0.0, 0.0]), (2048, 1024))]    # the camera's right
    [1536.0, 512.0]
    """
    w, h = size
    u = _unit(d)
    lam = np.arctan2(u[..., 0], -u[..., 2])
    beta = np.arcsin(np.clip(u[..., 1], -1.0, 1.0))
    return w * (0.5 + lam / _TWO_PI), h * (0.5 - beta / math.pi)


def equirect_direction(x: np.ndarray, y: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Unit eye direction (..., 3) of equirectangular pixels (x, y); x = 0 and x = w are the same meridian.

    >>> a, b = equirect_direction(np.array([0.0, 2048.0]), np.array([300.0, 300.0]), (2048, 1024))
    >>> bool(np.allclose(a, b, atol=1e-15))
    True
    """
    w, h = size
    lam = (np.asarray(x, dtype=np.float64) / w - 0.5) * _TWO_PI
    beta = (0.5 - np.asarray(y, dtype=np.float64) / h) * math.pi
    cb = np.cos(beta)
    return np.stack([cb * np.sin(lam), np.sin(beta), -cb * np.cos(lam)], axis=-1)


def cube_face(d: np.ndarray) -> np.ndarray:
    """The face number of eye directions: the largest |component| (ties: x before y before z), then its sign.

    >>> [int(f) for f in cube_face(np.array([[1.0, 0.0, -1.0], [0.0, 1.0, -1.0], [0.0, 0.0, 1.0]]))]
    [1, 4, 2]
    """
    v = np.asarray(d, dtype=np.float64)
    a = np.abs(v)
    axis = np.where((a[..., 0] >= a[..., 1]) & (a[..., 0] >= a[..., 2]), 0, np.where(a[..., 1] >= a[..., 2], 1, 2))
    comp = np.take_along_axis(v, axis[..., None], axis=-1)[..., 0]
    plus = comp > 0
    table = np.array([[3, 1], [5, 4], [0, 2]])  # axis → (negative, positive) face
    return table[axis, plus.astype(int)]


def face_pixel(d: np.ndarray, face: np.ndarray | int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of eye directions on face ``face`` (an ``n × n`` 90° perspective image); directions behind the
    face's camera give non-finite values.

    >>> [float(v) for v in face_pixel(np.array([1.0, 0.0, -1.0]), 1, 512)]   # front|right seam: right's left edge
    [0.0, 256.0]
    """
    rot = FACE_ROTATIONS[np.asarray(face)]
    e = np.einsum("...ij,...j->...i", rot, np.asarray(d, dtype=np.float64))
    with np.errstate(divide="ignore", invalid="ignore"):
        fwd = np.where(-e[..., 2] > 0, -e[..., 2], np.nan)
        return 0.5 * n * (1.0 + e[..., 0] / fwd), 0.5 * n * (1.0 - e[..., 1] / fwd)


def face_direction(face: np.ndarray | int, x: np.ndarray, y: np.ndarray, n: int) -> np.ndarray:
    """Unit eye direction of pixel (x, y) of face ``face`` (``n × n``).

    >>> [round(float(v), 12) + 0.0 for v in face_direction(4, 256.0, 256.0, 512)]   # the up face's centre
    [0.0, 1.0, 0.0]
    """
    tx = 2.0 * np.asarray(x, dtype=np.float64) / n - 1.0
    ty = 1.0 - 2.0 * np.asarray(y, dtype=np.float64) / n
    e = np.stack(np.broadcast_arrays(tx, ty, -np.ones_like(tx)), axis=-1)
    rot = FACE_ROTATIONS[np.asarray(face)]
    return _unit(np.einsum("...ji,...j->...i", rot, e))  # Rᵀ·e: face eye → eye


def cubemap_pixel(d: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of eye directions on the 3×2 cube-map image of ``n × n`` faces (each in its own face).

    >>> [float(v) for v in cubemap_pixel(np.array([0.0, 0.0, -1.0]), 100)]   # the front face's centre
    [150.0, 50.0]
    """
    face = cube_face(d)
    fx, fy = face_pixel(d, face, n)
    tiles = np.array(CUBE_LAYOUT)[face]
    return tiles[..., 0] * n + fx, tiles[..., 1] * n + fy


def cubemap_direction(x: np.ndarray, y: np.ndarray, n: int) -> np.ndarray:
    """Unit eye direction of a pixel of the 3×2 cube-map image (``3n × 2n``)."""
    xx = np.asarray(x, dtype=np.float64)
    yy = np.asarray(y, dtype=np.float64)
    col = np.clip(np.floor(xx / n), 0, 2).astype(int)
    row = np.clip(np.floor(yy / n), 0, 1).astype(int)
    lookup = np.zeros((2, 3), dtype=int)
    for f, (c, r) in enumerate(CUBE_LAYOUT):
        lookup[r, c] = f
    face = lookup[row, col]
    return face_direction(face, xx - col * n, yy - row * n, n)


def pixel_of_direction(kind: Kind, d: np.ndarray, size: tuple[int, int], fov_deg: float
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, drawn) of eye directions in any wide projection (``fov_deg``: the fisheye's; cube faces are
    ``size[0] // 3`` wide). Perspective is :func:`spacesim.seed.projection.project_to_pixel`'s."""
    u = _unit(d)
    if kind == "fisheye":
        return fisheye_pixel(u, size, fov_deg)
    if kind == "equirectangular":
        x, y = equirect_pixel(u, size)
        return x, y, np.ones(x.shape, dtype=bool)
    if kind == "cubemap":
        x, y = cubemap_pixel(u, size[0] // 3)
        return x, y, np.isfinite(x)
    raise ValueError(f"not a wide projection: {kind!r}")


def direction_of_pixel(kind: Kind, x: np.ndarray, y: np.ndarray, size: tuple[int, int], fov_deg: float
                       ) -> tuple[np.ndarray, np.ndarray]:
    """(unit eye direction, covered) of pixels (x, y) in a wide projection; ``covered`` is False outside a
    fisheye's disc."""
    if kind == "fisheye":
        return fisheye_direction(x, y, size, fov_deg)
    if kind == "equirectangular":
        d = equirect_direction(x, y, size)
    elif kind == "cubemap":
        d = cubemap_direction(x, y, size[0] // 3)
    else:
        raise ValueError(f"not a wide projection: {kind!r}")
    return d, np.ones(d.shape[:-1], dtype=bool)
