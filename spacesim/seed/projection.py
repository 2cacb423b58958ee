"""Perspective projection and the float64 reference for where a star lands on the image. No GL.

The renderer draws every star at its *direction* from the camera: the eye-space vector is normalised
before the projection, so depth never clips a star (a star at 1 kpc and one at infinity go through the
same matrix) and the near/far planes only need to bracket the unit sphere (:data:`NEAR`, :data:`FAR`).
This module is the float64 twin of that vertex shader, used by tests and by anything that needs to
know where a star is on screen (HUD labels, targeting).

Pixel coordinates are continuous: x to the right, y down from the top edge of the image; pixel
(col, row) covers ``[col, col+1) × [row, row+1)``, so its centre is ``(col + 0.5, row + 0.5)``.

>>> from spacesim.seed.camera import QuaternionCamera
>>> project_to_pixel(QuaternionCamera(), (0.0, 0.0, -1.0), (640, 400), 60.0, at_infinity=True)
(320.0, 200.0)
>>> project_to_pixel(QuaternionCamera(), (0.0, 0.0, 1.0), (640, 400), 60.0, at_infinity=True) is None
True
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np
import pyrr

__all__ = ["FAR", "MIN_FORWARD", "NEAR", "eye_direction", "perspective", "project_to_pixel"]

#: Near and far planes of the direction-only projection (directions are unit vectors).
NEAR = 0.1
FAR = 10.0
#: A direction whose forward component (−z in eye space) is below this is "behind" (not drawn).
MIN_FORWARD = 1e-6


class _Pose(Protocol):
    @property
    def position(self) -> np.ndarray: ...

    def orientation_matrix(self) -> np.ndarray: ...


def perspective(fov_deg: float, aspect: float, near: float = NEAR, far: float = FAR) -> np.ndarray:
    """4×4 float64 perspective matrix in math convention (clip = P @ eye), vertical fov in degrees.

    Built by ``pyrr.matrix44.create_perspective_projection``, which returns the row-vector layout;
    transposing it here is the one boundary where pyrr's layout is converted (docs/design.md, "Quaternions and pyrr").

    >>> p = perspective(90.0, 2.0)
    >>> [round(float(v), 12) for v in (p[0, 0], p[1, 1], p[3, 2])]
    [0.5, 1.0, -1.0]
    """
    if not (0.0 < fov_deg < 180.0 and math.isfinite(fov_deg)):
        raise ValueError(f"fov must be between 0 and 180 degrees, got {fov_deg!r}")
    if not (aspect > 0 and math.isfinite(aspect)):
        raise ValueError(f"aspect ratio must be positive, got {aspect!r}")
    m = pyrr.matrix44.create_perspective_projection(fov_deg, aspect, near, far, dtype=np.float64)
    return np.ascontiguousarray(np.asarray(m, dtype=np.float64).T)


def eye_direction(
    camera: _Pose, world_point_or_direction: Sequence[float] | np.ndarray, at_infinity: bool = False
) -> np.ndarray:
    """Unit eye-space direction of a star: A·(p − c) for a finite star, A·d at infinity (docs/design.md,
    "The view matrix")."""
    a = camera.orientation_matrix()
    v = np.asarray(world_point_or_direction, dtype=np.float64).reshape(3)
    rel = v if at_infinity else v - camera.position
    e = a @ rel
    n = float(np.linalg.norm(e))
    return e / n if n > 0 else e


def project_to_pixel(
    camera: _Pose,
    world_point_or_direction: Sequence[float] | np.ndarray,
    size: tuple[int, int],
    fov_deg: float,
    at_infinity: bool = False,
) -> tuple[float, float] | None:
    """Continuous pixel position (x right, y down from the top) of a star; None when it is behind.

    The point may be off the image (x < 0 or x > width): it is still returned.

    >>> from spacesim.seed.camera import QuaternionCamera, look_orientation
    >>> cam = QuaternionCamera(orientation=look_orientation(0.0, 0.0))
    >>> x, y = project_to_pixel(cam, (1.0, 0.1, 0.0), (400, 400), 90.0, at_infinity=True)
    >>> round(x, 6), round(y, 6)      # +y (RA 90°, east) lies to the LEFT when looking at RA 0
    (180.0, 200.0)
    """
    w, h = size
    e = eye_direction(camera, world_point_or_direction, at_infinity)
    if not np.all(np.isfinite(e)) or -e[2] < MIN_FORWARD:
        return None
    clip = perspective(fov_deg, w / h) @ np.append(e, 1.0)
    ndc = clip[:2] / clip[3]
    return (float((ndc[0] + 1.0) * 0.5 * w), float((1.0 - ndc[1]) * 0.5 * h))
