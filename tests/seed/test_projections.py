"""The wide projections' math (no GL): fisheye r ∝ θ, equirectangular edges, cube faces, round trips."""
from __future__ import annotations

import math

import numpy as np
import pytest

from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.seed.projection import project_to_pixel
from spacesim.seed.projections import (
    CUBE_LAYOUT,
    FACE_ROTATIONS,
    FACES,
    cube_face,
    cubemap_direction,
    cubemap_pixel,
    direction_of_pixel,
    equirect_direction,
    equirect_pixel,
    face_direction,
    face_pixel,
    fisheye_direction,
    fisheye_pixel,
    pixel_of_direction,
)


def _random_dirs(n: int, seed: int = 1) -> np.ndarray:
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.mark.parametrize("fov", [90.0, 180.0, 220.0, 360.0])
def test_fisheye_radius_is_proportional_to_the_angle_across_the_whole_disc(fov: float) -> None:
    size = (1000, 800)
    radius = 400.0
    theta = np.linspace(0.0, math.radians(fov) / 2.0, 61)
    for phi in np.linspace(0.0, 2.0 * math.pi, 13):
        # the direction θ from forward, at azimuth φ (counter-clockwise from the camera's right, on the image)
        d = np.stack([np.sin(theta) * math.cos(phi), np.sin(theta) * math.sin(phi), -np.cos(theta)], axis=-1)
        x, y, inside = fisheye_pixel(d, size, fov)
        assert inside.all()
        r = np.hypot(x - 500.0, y - 400.0)
        assert np.allclose(r, radius * theta / math.radians(fov / 2.0), atol=1e-9)
        # up on the sky is up on the image, right is right
        moved = theta > 1e-9
        az = np.arctan2(400.0 - y[moved], x[moved] - 500.0)
        assert np.allclose(np.cos(az), math.cos(phi), atol=1e-9) and np.allclose(np.sin(az), math.sin(phi), atol=1e-9)


def test_fisheye_outside_the_disc_and_the_camera_up_at_the_top() -> None:
    _, _, inside = fisheye_pixel(np.array([0.0, 0.0, 1.0]), (512, 512), 180.0)
    assert not inside  # straight behind is outside a dome master
    _, _, inside = fisheye_pixel(np.array([0.0, 0.0, 1.0]), (512, 512), 360.0)
    assert inside
    x, y, _ = fisheye_pixel(np.array([0.0, 1.0, 0.0]), (512, 512), 180.0)
    assert (float(x), float(y)) == pytest.approx((256.0, 0.0))
    _, ok = fisheye_direction(np.array([0.0, 256.0]), np.array([0.0, 0.0]), (512, 512), 180.0)
    assert ok.tolist() == [False, True]  # the corner is black, the top of the disc is the zenith


@pytest.mark.parametrize("fov", [60.0, 180.0, 230.0, 359.0])
def test_fisheye_round_trip(fov: float) -> None:
    d = _random_dirs(2000)
    x, y, inside = fisheye_pixel(d, (900, 900), fov)
    back, ok = fisheye_direction(x, y, (900, 900), fov)
    assert (ok == inside).all()
    assert np.allclose(back[inside], d[inside], atol=1e-9)


def test_equirect_round_trip_and_axes() -> None:
    d = _random_dirs(4000)
    size = (2048, 1024)
    x, y = equirect_pixel(d, size)
    assert ((x >= 0) & (x <= 2048) & (y >= 0) & (y <= 1024)).all()
    assert np.allclose(equirect_direction(x, y, size), d, atol=1e-9)
    # forward at the centre, right at 3/4 of the width, left at 1/4, up at the top
    pts = np.array([[0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, -1e-9], [0, -1, -1e-9]], dtype=float)
    x, y = equirect_pixel(pts, size)
    assert np.allclose(np.stack([x, y], -1), [[1024, 512], [1536, 512], [512, 512], [1024, 0], [1024, 1024]],
                       atol=1e-5)


def test_equirect_left_and_right_edges_are_one_meridian() -> None:
    size = (2048, 1024)
    y = np.linspace(0.0, 1024.0, 101)
    left = equirect_direction(np.zeros_like(y), y, size)
    right = equirect_direction(np.full_like(y, 2048.0), y, size)
    assert np.allclose(left, right, atol=1e-15)
    assert np.all(left[:, 2] >= -1e-15)  # the meridian straight behind the camera
    # directions a hair either side of straight behind land at the two edges, a hair from each
    eps = 1e-6
    x, _ = equirect_pixel(np.array([[eps, 0.0, 1.0], [-eps, 0.0, 1.0]]), size)
    assert x[0] == pytest.approx(2048.0 - 2048 * eps / (2 * math.pi), abs=1e-6)
    assert x[1] == pytest.approx(2048 * eps / (2 * math.pi), abs=1e-6)


def test_equirect_east_is_left_with_north_up() -> None:
    cam = QuaternionCamera(orientation=look_orientation(0.0, 0.0))  # forward RA 0, up the pole
    east = cam.orientation_matrix() @ np.array([0.0, 1.0, 0.0])     # RA 90°
    north = cam.orientation_matrix() @ np.array([0.0, 0.0, 1.0])
    x, _ = equirect_pixel(east, (2048, 1024))
    _, y = equirect_pixel(north, (2048, 1024))
    assert float(x) == pytest.approx(512.0) and float(y) == pytest.approx(0.0)


def test_face_rotations_are_rotations_and_cover_the_axes() -> None:
    for r in FACE_ROTATIONS:
        assert np.allclose(r @ r.T, np.eye(3)) and np.linalg.det(r) == pytest.approx(1.0)
    forward = -FACE_ROTATIONS[:, 2, :]  # each face camera's view direction in eye space
    expected = {"front": (0, 0, -1), "right": (1, 0, 0), "back": (0, 0, 1), "left": (-1, 0, 0),
                "up": (0, 1, 0), "down": (0, -1, 0)}
    for f, name in enumerate(FACES):
        assert tuple(forward[f]) == expected[name]
        assert int(cube_face(forward[f])) == f


def test_cube_face_pixels_round_trip_and_stay_on_their_face() -> None:
    d = _random_dirs(6000)
    n = 512
    face = cube_face(d)
    x, y = face_pixel(d, face, n)
    assert ((x >= 0) & (x <= n) & (y >= 0) & (y <= n)).all()
    assert np.allclose(face_direction(face, x, y, n), d, atol=1e-12)


def test_a_face_is_the_perspective_view_of_its_rotated_camera() -> None:
    """Independently: the face's pixels are project_to_pixel's for a 90° camera looking along the face."""
    d = _random_dirs(300, seed=7)
    for f in range(6):
        pose = _Pose(FACE_ROTATIONS[f])
        x, y = face_pixel(d, f, 256)
        for k in range(len(d)):
            p = project_to_pixel(pose, d[k], (256, 256), 90.0, at_infinity=True)
            if p is None:
                assert not np.isfinite(x[k])
            else:
                assert (x[k], y[k]) == pytest.approx(p, abs=1e-9)


class _Pose:
    def __init__(self, a: np.ndarray) -> None:
        self._a = a
        self.position = np.zeros(3)

    def orientation_matrix(self) -> np.ndarray:
        return self._a


def test_cube_seams_join_neighbouring_faces() -> None:
    n = 400
    t = np.linspace(-1.0, 1.0, 21)
    # the front's right edge is the right face's left edge, pixel for pixel along the seam
    seam = np.stack([np.ones_like(t), t, -np.ones_like(t)], axis=-1)
    fx, fy = face_pixel(seam, 0, n)
    rx, ry = face_pixel(seam, 1, n)
    assert np.allclose(fx, n) and np.allclose(rx, 0.0) and np.allclose(fy, ry)
    # a direction exactly on a seam has one face (x before y before z), its neighbour sees it on its edge too
    assert cube_face(seam).tolist() == [1] * 21
    # up's bottom edge meets the front's top edge; down's top edge meets the front's bottom edge
    top = np.stack([t, np.ones_like(t), -np.ones_like(t)], axis=-1)
    ux, uy = face_pixel(top, 4, n)
    gx, gy = face_pixel(top, 0, n)
    assert np.allclose(uy, n) and np.allclose(gy, 0.0) and np.allclose(ux, gx)
    bottom = np.stack([t, -np.ones_like(t), -np.ones_like(t)], axis=-1)
    dx, dy = face_pixel(bottom, 5, n)
    assert np.allclose(dy, 0.0) and np.allclose(dx, face_pixel(bottom, 0, n)[0])


def test_cubemap_strip_round_trip_and_layout() -> None:
    n = 128
    d = _random_dirs(3000, seed=3)
    x, y = cubemap_pixel(d, n)
    assert ((x >= 0) & (x <= 3 * n) & (y >= 0) & (y <= 2 * n)).all()
    inner = (np.abs(x / n - np.round(x / n)) > 1e-9) & (np.abs(y / n - np.round(y / n)) > 1e-9)
    assert np.allclose(cubemap_direction(x[inner], y[inner], n), d[inner], atol=1e-12)
    assert sorted(CUBE_LAYOUT) == [(c, r) for c in range(3) for r in range(2)]
    # the front face is the middle of the top row
    cx, cy = cubemap_pixel(np.array([0.0, 0.0, -1.0]), n)
    assert (float(cx), float(cy)) == (1.5 * n, 0.5 * n)


@pytest.mark.parametrize("kind", ["fisheye", "equirectangular", "cubemap"])
def test_generic_dispatch_round_trips(kind: str) -> None:
    size = (900, 600) if kind == "cubemap" else (1200, 600)
    d = _random_dirs(500, seed=11)
    x, y, drawn = pixel_of_direction(kind, d, size, 200.0)  # type: ignore[arg-type]
    back, covered = direction_of_pixel(kind, x[drawn], y[drawn], size, 200.0)  # type: ignore[arg-type]
    assert covered.all()
    ok = np.isclose(back, d[drawn], atol=1e-9).all(axis=1)
    assert ok.mean() > 0.99  # (cube-map points exactly on a tile edge may take the neighbouring tile's face)


def test_bad_input() -> None:
    with pytest.raises(ValueError):
        fisheye_pixel(np.array([0.0, 0.0, -1.0]), (10, 10), 0.0)
    with pytest.raises(ValueError):
        fisheye_pixel(np.array([0.0, 0.0, -1.0]), (10, 10), 361.0)
    with pytest.raises(ValueError):
        pixel_of_direction("perspective", np.array([0.0, 0.0, -1.0]), (10, 10), 60.0)
