"""Quaternion algebra (seed §2.2) against identities and scipy as an independent oracle."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacesim.seed.quaternion import Quaternion

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
quats = st.tuples(finite, finite, finite, finite).filter(lambda t: sum(v * v for v in t) > 1e-6)
axes = st.tuples(finite, finite, finite).filter(lambda t: sum(v * v for v in t) > 1e-6)
angles = st.floats(-2 * math.pi, 2 * math.pi, allow_nan=False)

ONE = Quaternion(1, 0, 0, 0)
QI, QJ, QK = Quaternion(0, 1, 0, 0), Quaternion(0, 0, 1, 0), Quaternion(0, 0, 0, 1)


def close(p: Quaternion, q: Quaternion, tol: float = 1e-12) -> bool:
    return max(abs(u - v) for u, v in zip(p, q, strict=True)) <= tol


def test_tuple_layout_is_scalar_first() -> None:
    assert tuple(Quaternion(1, 2, 3, 4)) == (1.0, 2.0, 3.0, 4.0)
    assert tuple(Quaternion.identity()) == (1.0, 0.0, 0.0, 0.0)


def test_hamilton_unit_identities() -> None:
    minus_one = Quaternion(-1, 0, 0, 0)
    for square in (QI * QI, QJ * QJ, QK * QK, QI * QJ * QK):
        assert square == minus_one
    assert (QI * QJ, QJ * QK, QK * QI) == (QK, QI, QJ)
    assert (QJ * QI, QK * QJ, QI * QK) == (-QK, -QI, -QJ)  # not commutative


@given(quats, quats)
def test_product_not_commutative_but_norm_multiplicative(p: tuple, q: tuple) -> None:
    a, b = Quaternion(*p), Quaternion(*q)
    assert math.isclose((a * b).norm(), a.norm() * b.norm(), rel_tol=1e-12)
    # the commutator is twice the cross product of the vector parts
    ab, ba = a * b, b * a
    cross = np.cross([a.b, a.c, a.d], [b.b, b.c, b.d])
    assert np.allclose(np.array(tuple(ab))[1:] - np.array(tuple(ba))[1:], 2 * cross, atol=1e-9)


@given(quats, quats, quats)
def test_product_associative(p: tuple, q: tuple, r: tuple) -> None:
    a, b, c = Quaternion(*p), Quaternion(*q), Quaternion(*r)
    lhs, rhs = (a * b) * c, a * (b * c)
    scale = a.norm() * b.norm() * c.norm()
    assert close(lhs, rhs, 1e-12 * max(1.0, scale))


@given(quats)
def test_to_matrix_is_orthonormal_for_unit_quaternions(t: tuple) -> None:
    m = Quaternion(*t).normalized().to_matrix()
    assert m.dtype == np.float64 and m.shape == (3, 3)
    assert np.max(np.abs(m @ m.T - np.eye(3))) < 1e-14
    assert math.isclose(np.linalg.det(m), 1.0, abs_tol=1e-14)


@given(quats, quats)
def test_to_matrix_is_a_homomorphism(p: tuple, q: tuple) -> None:
    a, b = Quaternion(*p).normalized(), Quaternion(*q).normalized()
    assert np.allclose((a * b).to_matrix(), a.to_matrix() @ b.to_matrix(), atol=1e-14)


@given(axes, angles)
def test_from_axis_angle_matches_scipy(axis: tuple, angle: float) -> None:
    """§2.2.2 + §2.2.1: T_q of q_R(r, φ) is the ordinary rotation by φ about r (scipy's convention)."""
    from scipy.spatial.transform import Rotation

    q = Quaternion.from_axis_angle(axis, angle)
    assert math.isclose(q.norm(), 1.0, abs_tol=1e-15)
    r = np.asarray(axis) / np.linalg.norm(axis)
    expected = Rotation.from_rotvec(angle * r).as_matrix()
    assert np.allclose(q.to_matrix(), expected, atol=1e-14)


@given(quats)
def test_from_matrix_inverts_to_matrix(t: tuple) -> None:
    q = Quaternion(*t).normalized()
    r = Quaternion.from_matrix(q.to_matrix())
    assert close(q, r, 1e-12) or close(q, -r, 1e-12)


def test_conjugate_is_inverse_for_unit() -> None:
    q = Quaternion.from_axis_angle((1, -2, 0.5), 0.8)
    assert close(q * q.conjugate(), ONE, 1e-15)
    assert tuple(Quaternion(1, 2, 3, 4).conjugate()) == (1.0, -2.0, -3.0, -4.0)


def test_normalized_and_norm() -> None:
    q = Quaternion(1, 1, 1, 1)
    assert q.norm() == 2.0
    assert tuple(q.normalized()) == (0.5, 0.5, 0.5, 0.5)


# -- slerp --------------------------------------------------------------------------------------
def test_slerp_endpoints() -> None:
    p = Quaternion.from_axis_angle((0, 1, 0), 0.3)
    q = Quaternion.from_axis_angle((1, 1, 0), 2.0)
    assert close(p.slerp(q, 0.0), p, 1e-15)
    assert close(p.slerp(q, 1.0), q, 1e-15)


@given(quats, quats)
@settings(max_examples=50)
def test_slerp_constant_angular_speed(p: tuple, q: tuple) -> None:
    a, b = Quaternion(*p).normalized(), Quaternion(*q).normalized()
    total = a.angle_to(b)
    ts = np.linspace(0, 1, 9)
    pts = [a.slerp(b, float(t)) for t in ts]
    for t, s in zip(ts, pts, strict=True):
        assert math.isclose(s.norm(), 1.0, abs_tol=1e-15)
        assert math.isclose(a.angle_to(s), t * total, abs_tol=1e-7)
    steps = [pts[i].angle_to(pts[i + 1]) for i in range(len(pts) - 1)]
    assert max(steps) - min(steps) < 1e-7


def test_slerp_takes_the_short_way() -> None:
    a = Quaternion.identity()
    b = -Quaternion.from_axis_angle((0, 0, 1), 0.2)  # same rotation as +0.2, written with a < 0
    mid = a.slerp(b, 0.5)
    assert math.isclose(a.angle_to(mid), 0.1, abs_tol=1e-12)


# -- bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "make",
    [
        lambda: Quaternion(0, 0, 0, 0).normalized(),
        lambda: Quaternion(float("nan"), 0, 0, 0),
        lambda: Quaternion(1, float("inf"), 0, 0),
        lambda: Quaternion("x", 0, 0, 0),  # type: ignore[arg-type]
        lambda: Quaternion.from_axis_angle((0, 0, 0), 1.0),
        lambda: Quaternion.from_axis_angle((1, 0), 1.0),
        lambda: Quaternion.from_axis_angle((1, 0, float("nan")), 1.0),
        lambda: Quaternion.from_axis_angle((1, 0, 0), float("nan")),
        lambda: Quaternion.from_matrix(np.ones((3, 3))),
        lambda: Quaternion.identity().slerp(Quaternion(0, 0, 0, 0), 0.5),
        lambda: Quaternion(1e200, 1e200, 0, 0) * Quaternion(1e200, 1e200, 0, 0),
    ],
)
def test_bad_arguments_raise_value_error(make: object) -> None:
    with pytest.raises(ValueError):
        make()  # type: ignore[operator]


def test_immutable() -> None:
    q = Quaternion.identity()
    with pytest.raises(AttributeError):
        q.a = 2.0  # type: ignore[misc]
