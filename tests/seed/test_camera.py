"""The two cameras against independent oracles (scipy, pyrr) and the design's sign conventions."""
from __future__ import annotations

import math

import numpy as np
import pyrr
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacesim.seed.camera import (
    Camera,
    MatrixCamera,
    QuaternionCamera,
    look_orientation,
    orthonormalize,
    rotation_matrix,
)
from spacesim.seed.quaternion import Quaternion

CAMERAS = [QuaternionCamera, MatrixCamera]
EPS = 1e-6

op = st.tuples(
    st.sampled_from(["rotate", "move"]),
    st.integers(0, 2),
    st.floats(-0.5, 0.5, allow_nan=False),
)
ops = st.lists(op, min_size=1, max_size=1000)
start_q = st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4).filter(lambda t: sum(v * v for v in t) > 0.1)
start_p = st.tuples(*[st.floats(-1e3, 1e3, allow_nan=False)] * 3)


class ScipyOracle:
    """Camera-to-world rotation C = Aᵀ; a turn about local axis k is the intrinsic C' = C·R_k(angle)."""

    def __init__(self, q: Quaternion, p: tuple[float, float, float]) -> None:
        from scipy.spatial.transform import Rotation  # imported by the tests that use it, not at collection

        self.rotation = Rotation
        self.c = Rotation.from_matrix(q.normalized().to_matrix().T)
        self.p = np.array(p, dtype=np.float64)

    def rotate(self, axis: int, angle: float) -> None:
        self.c = self.c * self.rotation.from_rotvec(angle * np.eye(3)[axis])

    def move(self, axis: int, d: float) -> None:
        self.p = self.p + d * self.c.as_matrix()[:, axis]

    def a(self) -> np.ndarray:
        return self.c.as_matrix().T


class PyrrOracle:
    """pyrr's (x, y, z, w) quaternion, composed on the left with a fixed local axis: A' = R_k(−angle)·A."""

    def __init__(self, q: Quaternion, p: tuple[float, float, float]) -> None:
        n = q.normalized()
        self.q = np.array([n.b, n.c, n.d, n.a])  # the one place pyrr's layout is touched
        self.p = np.array(p, dtype=np.float64)

    def rotate(self, axis: int, angle: float) -> None:
        step = pyrr.quaternion.create_from_axis_rotation(np.eye(3)[axis], -angle)
        self.q = pyrr.quaternion.normalize(pyrr.quaternion.cross(step, self.q))

    def move(self, axis: int, d: float) -> None:
        self.p = self.p + d * self.a()[axis]

    def a(self) -> np.ndarray:
        return np.asarray(pyrr.matrix33.create_from_quaternion(self.q), dtype=np.float64)


def run(cam: Camera | ScipyOracle | PyrrOracle, seq: list[tuple[str, int, float]]) -> None:
    for name, axis, value in seq:
        getattr(cam, name)(axis, value)


@pytest.mark.parametrize("oracle", [ScipyOracle, PyrrOracle])
@pytest.mark.parametrize("cls", CAMERAS)
@given(seq=ops, q0=start_q, p0=start_p)
@settings(max_examples=25, deadline=None)
def test_agrees_with_oracles(cls: type, oracle: type, seq: list, q0: tuple, p0: tuple) -> None:
    q = Quaternion(*q0)
    cam = cls(position=p0, orientation=q)
    ref = oracle(q, p0)
    run(cam, seq)
    run(ref, seq)
    assert np.max(np.abs(cam.orientation_matrix() - ref.a())) < 1e-12
    scale = max(1.0, float(np.max(np.abs(p0))))
    assert np.max(np.abs(cam.position - ref.p)) < 1e-12 * scale


@given(seq=st.lists(op, min_size=1, max_size=200))
@settings(max_examples=30, deadline=None)
def test_both_cameras_agree_on_short_sequences(seq: list) -> None:
    q, m = QuaternionCamera(), MatrixCamera()
    run(q, seq)
    run(m, seq)
    assert np.max(np.abs(q.view_matrix() - m.view_matrix())) < 1e-12


# -- the sign conventions of docs/design.md, "The two cameras" -----------------------------------------------
@pytest.mark.parametrize("cls", CAMERAS)
def test_pitch_up_tilts_forward_toward_up(cls: type) -> None:
    cam = cls()
    up0, fwd0 = cam.up, cam.forward
    cam.rotate(0, EPS)
    assert np.dot(cam.forward - fwd0, up0) > 0.9 * EPS
    assert abs(np.dot(cam.forward - fwd0, cam.right)) < 1e-15


@pytest.mark.parametrize("cls", CAMERAS)
def test_yaw_left_tilts_forward_toward_minus_right(cls: type) -> None:
    cam = cls()
    right0, fwd0 = cam.right, cam.forward
    cam.rotate(1, EPS)
    assert np.dot(cam.forward - fwd0, -right0) > 0.9 * EPS


@pytest.mark.parametrize("cls", CAMERAS)
def test_roll_left_tilts_right_toward_up(cls: type) -> None:
    cam = cls()
    up0, right0 = cam.up, cam.right
    cam.rotate(2, EPS)
    assert np.dot(cam.right - right0, up0) > 0.9 * EPS
    assert np.allclose(cam.forward, (0, 0, -1), atol=1e-15)


@pytest.mark.parametrize("cls", CAMERAS)
def test_signs_hold_in_any_pose(cls: type) -> None:
    """The turn is about the camera's own axes, so the signs hold after arbitrary earlier turns."""
    cam = cls(orientation=Quaternion.from_axis_angle((0.3, -1.0, 2.0), 2.2))
    up0, fwd0, right0 = cam.up, cam.forward, cam.right
    cam.rotate(0, EPS)
    assert np.dot(cam.forward - fwd0, up0) > 0.9 * EPS
    cam = cls(orientation=Quaternion.from_axis_angle((0.3, -1.0, 2.0), 2.2))
    cam.rotate(1, EPS)
    assert np.dot(cam.forward - fwd0, -right0) > 0.9 * EPS


@pytest.mark.parametrize("cls", CAMERAS)
def test_move_minus_z_goes_forward(cls: type) -> None:
    cam = cls(position=(1.0, 2.0, 3.0), orientation=Quaternion.from_axis_angle((1, 1, 0), 0.7))
    fwd = cam.forward
    cam.move(2, -2.5)
    assert np.allclose(cam.position, np.array([1.0, 2.0, 3.0]) + 2.5 * fwd, atol=1e-14)


@pytest.mark.parametrize("cls", CAMERAS)
@given(q0=start_q, p0=start_p, d=st.floats(0.01, 1e3))
@settings(max_examples=40, deadline=None)
def test_point_ahead_lands_on_minus_z(cls: type, q0: tuple, p0: tuple, d: float) -> None:
    cam = cls(position=p0, orientation=Quaternion(*q0))
    point = cam.position + d * cam.forward
    eye = cam.view_matrix() @ np.append(point, 1.0)
    scale = max(1.0, float(np.max(np.abs(p0))), d)
    assert np.allclose(eye, [0.0, 0.0, -d, 1.0], atol=1e-12 * scale)


@pytest.mark.parametrize("cls", CAMERAS)
def test_rows_of_a_are_the_camera_axes(cls: type) -> None:
    cam = cls(orientation=Quaternion.from_axis_angle((2, -1, 0.5), 1.3))
    a = cam.orientation_matrix()
    assert np.array_equal(a[0], cam.right)
    assert np.array_equal(a[1], cam.up)
    assert np.array_equal(-a[2], cam.forward)
    assert np.allclose(np.cross(cam.right, cam.up), -cam.forward, atol=1e-15)


def test_view_matrix_translates_first_then_rotates() -> None:
    q = Quaternion.from_axis_angle((0, 0, 1), math.pi / 2)
    cam = QuaternionCamera(position=(5.0, 0.0, 0.0), orientation=q)
    v = cam.view_matrix()
    a = q.to_matrix()
    assert np.allclose(v[:3, :3], a)
    assert np.allclose(v[:3, 3], -a @ np.array([5.0, 0.0, 0.0]))
    assert np.array_equal(v[3], [0, 0, 0, 1])
    # the camera's own position goes to the eye-space origin
    assert np.allclose(v @ [5.0, 0, 0, 1], [0, 0, 0, 1])


# -- long runs: the seed's §2.2.1 argument --------------------------------------------------------
def _steps(n: int, seed: int = 7) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.integers(0, 3, n), np.radians(rng.choice([-1.0, 1.0], n))


@pytest.mark.slow
def test_quaternion_camera_stays_unit_for_a_million_steps() -> None:
    axes, angles = _steps(1_000_000)
    cam = QuaternionCamera()
    rot = cam.rotate
    for axis, angle in zip(axes.tolist(), angles.tolist(), strict=True):
        rot(axis, angle)
    assert abs(cam.orientation.norm() - 1.0) <= 1e-15
    assert cam.orthonormality_error() < 1e-14


def test_literal_matrix_camera_drifts_by_orders_of_magnitude() -> None:
    axes, angles = _steps(60_000)
    cam = MatrixCamera()
    errors = {}
    for i, (axis, angle) in enumerate(zip(axes.tolist(), angles.tolist(), strict=True), start=1):
        cam.rotate(axis, angle)
        if i in (100, 1_000, 10_000, 60_000):
            errors[i] = cam.orthonormality_error()
    # assert growth, not a value: each further decade multiplies the error (or it is already lost)
    assert errors[10_000] > 100 * errors[100]
    assert not errors[60_000] <= 10 * errors[10_000]  # NaN also passes: the pose is gone


def test_matrix_camera_goes_non_finite_without_crashing() -> None:
    axes, angles = _steps(120_000)
    cam = MatrixCamera()
    for axis, angle in zip(axes.tolist(), angles.tolist(), strict=True):
        cam.rotate(axis, angle)
    assert not cam.is_finite()
    assert math.isnan(cam.orthonormality_error())
    cam.move(2, -1.0)  # still no exception
    with pytest.raises(ValueError):
        QuaternionCamera.from_camera(cam)  # a lost pose cannot be repaired


def test_reorthonormalised_matrix_camera_stays_orthonormal() -> None:
    axes, angles = _steps(20_000)
    cam = MatrixCamera(reorthonormalize=True)
    for axis, angle in zip(axes.tolist(), angles.tolist(), strict=True):
        cam.rotate(axis, angle)
    assert cam.orthonormality_error() < 1e-14


# -- helpers ------------------------------------------------------------------------------------
def test_switching_models_keeps_the_pose() -> None:
    q = QuaternionCamera(position=(1, 2, 3), orientation=Quaternion.from_axis_angle((1, 2, 3), 0.4))
    m = MatrixCamera.from_camera(q)
    assert np.array_equal(m.view_matrix(), q.view_matrix())
    back = QuaternionCamera.from_camera(m)
    assert np.allclose(back.view_matrix(), q.view_matrix(), atol=1e-15)


def test_rotation_matrix_is_the_seeds_monstrum() -> None:
    from scipy.spatial.transform import Rotation

    r = np.array([2.0, -1.0, 0.5]) / np.linalg.norm([2.0, -1.0, 0.5])
    assert np.allclose(rotation_matrix(r, 0.9), Rotation.from_rotvec(0.9 * r).as_matrix(), atol=1e-15)


def test_orthonormalize_repairs_and_refuses() -> None:
    a = Quaternion.from_axis_angle((1, 0, 1), 0.5).to_matrix() * 1.001
    r = orthonormalize(a)
    assert np.max(np.abs(r @ r.T - np.eye(3))) < 1e-15
    with pytest.raises(ValueError):
        orthonormalize(np.full((3, 3), np.nan))
    with pytest.raises(ValueError):
        orthonormalize(np.zeros((3, 3)))


@pytest.mark.parametrize("ra", [0.0, 45.0, 101.3, 270.0, 359.0])
@pytest.mark.parametrize("dec", [-90.0, -60.0, 0.0, 16.5, 89.999, 90.0])
def test_look_orientation_points_forward_with_north_up(ra: float, dec: float) -> None:
    cam = QuaternionCamera(orientation=look_orientation(ra, dec))
    r, d = math.radians(ra), math.radians(dec)
    target = np.array([math.cos(d) * math.cos(r), math.cos(d) * math.sin(r), math.sin(d)])
    assert np.allclose(cam.forward, target, atol=1e-14)
    assert cam.orthonormality_error() < 1e-14
    if abs(dec) < 89.0:
        # up leans toward the north pole, and east (increasing RA) is to the left
        assert np.dot(cam.up, [0, 0, 1]) > 0
        east = np.array([-math.sin(r), math.cos(r), 0.0])
        assert np.dot(east, cam.right) < -0.99


def test_look_orientation_roll_turns_like_rotate() -> None:
    cam = QuaternionCamera(orientation=look_orientation(30, 20))
    cam.rotate(2, math.radians(15))
    rolled = QuaternionCamera(orientation=look_orientation(30, 20, 15))
    assert np.allclose(cam.orientation_matrix(), rolled.orientation_matrix(), atol=1e-14)


@pytest.mark.parametrize("cls", CAMERAS)
def test_bad_arguments_raise_value_error(cls: type) -> None:
    cam = cls()
    for bad in (
        lambda: cam.rotate(3, 0.1),
        lambda: cam.rotate(0, float("nan")),
        lambda: cam.move(-1, 1.0),
        lambda: cam.move(0, float("inf")),
        lambda: cls(position=(0, float("nan"), 0)),
        lambda: cls(position=(0, 0)),
        lambda: look_orientation(float("nan"), 0),
    ):
        with pytest.raises(ValueError):
            bad()
    with pytest.raises(ValueError):
        QuaternionCamera(orientation=Quaternion(0, 0, 0, 0))
