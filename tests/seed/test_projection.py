"""Perspective projection and the float64 reference for star pixels (no GL)."""
from __future__ import annotations

import math

import numpy as np
import pyrr
import pytest

from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.seed.projection import perspective, project_to_pixel


def test_perspective_is_pyrrs_in_math_convention() -> None:
    p = perspective(50.0, 1.6, 0.1, 10.0)
    ref = pyrr.matrix44.create_perspective_projection(50.0, 1.6, 0.1, 10.0, dtype=np.float64)
    assert np.allclose(p, np.asarray(ref).T)
    f = 1.0 / math.tan(math.radians(25.0))
    assert p[0, 0] == pytest.approx(f / 1.6) and p[1, 1] == pytest.approx(f)
    assert p[3].tolist() == [0.0, 0.0, -1.0, 0.0]  # clip w = −z_eye (column-vector convention)


@pytest.mark.parametrize(("fov", "aspect"), [(0.0, 1.0), (180.0, 1.0), (60.0, 0.0), (float("nan"), 1.0)])
def test_perspective_rejects_bad_input(fov: float, aspect: float) -> None:
    with pytest.raises(ValueError):
        perspective(fov, aspect)


def test_centre_edges_and_behind() -> None:
    cam = QuaternionCamera()
    size = (400, 200)
    assert project_to_pixel(cam, (0, 0, -1), size, 90.0, at_infinity=True) == (200.0, 100.0)
    # vertical fov 90°: 45° up is the top edge, 45° down the bottom edge
    x, y = project_to_pixel(cam, (0, 1, -1), size, 90.0, at_infinity=True)  # type: ignore[misc]
    assert (x, y) == pytest.approx((200.0, 0.0))
    x, y = project_to_pixel(cam, (0, -1, -1), size, 90.0, at_infinity=True)  # type: ignore[misc]
    assert (x, y) == pytest.approx((200.0, 200.0))
    # horizontally the aspect ratio 2 stretches: tan = 2 reaches the right edge
    x, y = project_to_pixel(cam, (2, 0, -1), size, 90.0, at_infinity=True)  # type: ignore[misc]
    assert (x, y) == pytest.approx((400.0, 100.0))
    assert project_to_pixel(cam, (0, 0, 1), size, 90.0, at_infinity=True) is None
    assert project_to_pixel(cam, (5, 0, 0), size, 90.0, at_infinity=True) is None  # 90° off: not in front


def test_finite_point_matches_its_direction() -> None:
    q = look_orientation(33.0, -12.0, 7.0)
    cam = QuaternionCamera((10.0, -4.0, 2.5), q)
    d = np.array([0.3, -0.2, -1.0])
    world_dir = q.to_matrix().T @ (d / np.linalg.norm(d))
    a = project_to_pixel(cam, cam.position + 7.0 * world_dir, (640, 400), 60.0)
    b = project_to_pixel(cam, world_dir, (640, 400), 60.0, at_infinity=True)
    assert a is not None and b is not None and a == pytest.approx(b, abs=1e-9)
    assert project_to_pixel(cam, cam.position - 7.0 * world_dir, (640, 400), 60.0) is None


def test_north_up_east_left() -> None:
    cam = QuaternionCamera(orientation=look_orientation(100.0, 20.0))

    def pix(ra: float, dec: float) -> tuple[float, float]:
        r, d = math.radians(ra), math.radians(dec)
        p = project_to_pixel(cam, (math.cos(d) * math.cos(r), math.cos(d) * math.sin(r), math.sin(d)),
                             (640, 400), 60.0, at_infinity=True)
        assert p is not None
        return p

    assert pix(100.0, 20.0) == pytest.approx((320.0, 200.0))
    assert pix(105.0, 20.0)[0] < 320.0  # east (greater RA) on the left
    assert pix(100.0, 25.0)[1] < 200.0  # north up (smaller row)
