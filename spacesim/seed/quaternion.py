"""Quaternions as the seed defines them (Hofmann 2009, §2.2).

Scalar first: ``Quaternion(a, b, c, d)`` is a + b·i + c·j + d·k (§2.2.4 keeps them as
``double q[4]`` with ``q[0]`` the scalar). Pure Python floats: no GL, no numpy in the hot path,
so that a camera step costs a few microseconds and its rounding is plain IEEE double.

>>> i, j, k = Quaternion(0, 1, 0, 0), Quaternion(0, 0, 1, 0), Quaternion(0, 0, 0, 1)
>>> tuple(i * i), tuple(i * j * k)
((-1.0, 0.0, 0.0, 0.0), (-1.0, 0.0, 0.0, 0.0))
>>> tuple(i * j) == tuple(k), tuple(j * i) == tuple(-1 * k)
(True, True)
"""
from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Quaternion"]

Rows = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def _finite(name: str, *values: float) -> None:
    for v in values:
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {values}")


@dataclass(frozen=True, slots=True)
class Quaternion:
    """An immutable quaternion ``a + b·i + c·j + d·k`` (scalar first, §2.2)."""

    a: float
    b: float
    c: float
    d: float

    def __post_init__(self) -> None:
        vals = []
        for name in ("a", "b", "c", "d"):
            v = getattr(self, name)
            try:
                f = float(v)
            except (TypeError, ValueError):
                raise ValueError(f"quaternion component {name} must be a number, got {v!r}") from None
            vals.append(f)
            object.__setattr__(self, name, f)
        _finite("quaternion components", *vals)

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def _raw(cls, a: float, b: float, c: float, d: float) -> Quaternion:
        """Build from four floats already known to be finite (the camera's hot path)."""
        q = object.__new__(cls)
        _SET_A(q, a)  # the slots' own setters: what object.__setattr__ would end up calling
        _SET_B(q, b)
        _SET_C(q, c)
        _SET_D(q, d)
        return q

    @classmethod
    def identity(cls) -> Quaternion:
        """The start value of §2.2.5, q = (1, 0, 0, 0), which corresponds to the identity matrix."""
        return cls(1.0, 0.0, 0.0, 0.0)

    @classmethod
    def from_axis_angle(cls, axis: Sequence[float], angle: float) -> Quaternion:
        """Rotation by ``angle`` radians about ``axis`` (§2.2.2): q_R = (C, x·S, y·S, z·S).

        The seed asks for a normalised axis; we normalise it here and refuse a zero axis.

        >>> q = Quaternion.from_axis_angle((0, 0, 2), math.pi)
        >>> [round(v, 12) for v in q]
        [0.0, 0.0, 0.0, 1.0]
        """
        if len(axis) != 3:
            raise ValueError(f"axis must have 3 components, got {len(axis)}")
        x, y, z = (float(v) for v in axis)
        _finite("axis", x, y, z)
        _finite("angle", float(angle))
        n = math.sqrt(x * x + y * y + z * z)
        if n == 0.0:
            raise ValueError("rotation axis must not be the zero vector")
        x, y, z = x / n, y / n, z / n
        half = 0.5 * float(angle)
        s = math.sin(half)
        return cls(math.cos(half), x * s, y * s, z * s)

    @classmethod
    def from_matrix(cls, m: Sequence[Sequence[float]] | np.ndarray) -> Quaternion:
        """The unit quaternion whose :meth:`to_matrix` is the rotation matrix ``m``.

        Shepperd's method (largest diagonal term first), the inverse of the §2.2.1 formula.

        >>> q = Quaternion.from_axis_angle((1, 2, 3), 0.7)
        >>> r = Quaternion.from_matrix(q.to_matrix())
        >>> max(abs(u - v) for u, v in zip(q, r)) < 1e-15
        True
        """
        a = np.asarray(m, dtype=np.float64)
        if a.shape != (3, 3) or not np.all(np.isfinite(a)):
            raise ValueError("from_matrix needs a finite 3x3 matrix")
        if abs(np.linalg.det(a) - 1.0) > 1e-6 or np.max(np.abs(a @ a.T - np.eye(3))) > 1e-6:
            raise ValueError("from_matrix needs a rotation matrix (orthonormal, det = +1)")
        tr = a[0, 0] + a[1, 1] + a[2, 2]
        if tr > 0:
            s = 2.0 * math.sqrt(1.0 + tr)
            q = (0.25 * s, (a[2, 1] - a[1, 2]) / s, (a[0, 2] - a[2, 0]) / s, (a[1, 0] - a[0, 1]) / s)
        elif a[0, 0] > a[1, 1] and a[0, 0] > a[2, 2]:
            s = 2.0 * math.sqrt(1.0 + a[0, 0] - a[1, 1] - a[2, 2])
            q = ((a[2, 1] - a[1, 2]) / s, 0.25 * s, (a[0, 1] + a[1, 0]) / s, (a[0, 2] + a[2, 0]) / s)
        elif a[1, 1] > a[2, 2]:
            s = 2.0 * math.sqrt(1.0 + a[1, 1] - a[0, 0] - a[2, 2])
            q = ((a[0, 2] - a[2, 0]) / s, (a[0, 1] + a[1, 0]) / s, 0.25 * s, (a[1, 2] + a[2, 1]) / s)
        else:
            s = 2.0 * math.sqrt(1.0 + a[2, 2] - a[0, 0] - a[1, 1])
            q = ((a[1, 0] - a[0, 1]) / s, (a[0, 2] + a[2, 0]) / s, (a[1, 2] + a[2, 1]) / s, 0.25 * s)
        r = cls(*(float(v) for v in q)).normalized()
        return r if r.a >= 0 else cls(-r.a, -r.b, -r.c, -r.d)

    # -- algebra ------------------------------------------------------------------------------
    def __iter__(self) -> Iterator[float]:
        yield self.a
        yield self.b
        yield self.c
        yield self.d

    def __mul__(self, other: Quaternion | float) -> Quaternion:
        """Hamilton product exactly as written in §2.2.3 (or scaling by a real number)."""
        if isinstance(other, Quaternion):
            x0, x1, x2, x3 = self.a, self.b, self.c, self.d
            y0, y1, y2, y3 = other.a, other.b, other.c, other.d
            a = x0 * y0 - x1 * y1 - x2 * y2 - x3 * y3
            b = x0 * y1 + x1 * y0 + x2 * y3 - x3 * y2
            c = x0 * y2 - x1 * y3 + x2 * y0 + x3 * y1
            d = x0 * y3 + x1 * y2 - x2 * y1 + x3 * y0
            if not math.isfinite(a + b + c + d):  # one check catches any inf or NaN (overflow)
                raise ValueError("quaternion product overflowed")
            return Quaternion._raw(a, b, c, d)
        if isinstance(other, int | float):
            s = float(other)
            return Quaternion(self.a * s, self.b * s, self.c * s, self.d * s)
        return NotImplemented

    def __rmul__(self, other: float) -> Quaternion:
        if isinstance(other, int | float):
            return self * other
        return NotImplemented

    def __neg__(self) -> Quaternion:
        return Quaternion(-self.a, -self.b, -self.c, -self.d)

    def norm(self) -> float:
        """|q| = sqrt(a² + b² + c² + d²) (§2.2.1)."""
        return math.sqrt(self.a * self.a + self.b * self.b + self.c * self.c + self.d * self.d)

    def normalized(self) -> Quaternion:
        """q / |q| (§2.2.1); a zero quaternion has no direction and raises ``ValueError``.

        >>> Quaternion(0, 3, 0, 4).normalized()
        Quaternion(a=0.0, b=0.6, c=0.0, d=0.8)
        >>> Quaternion(0, 3e200, 0, 4e200).normalized() == Quaternion(0, 3e-300, 0, 4e-300).normalized()
        True
        """
        n = self.norm()
        if not 1e-150 < n < 1e150:  # a² would under- or overflow: scale by the largest component first
            big = max(abs(self.a), abs(self.b), abs(self.c), abs(self.d))
            if big == 0.0:
                raise ValueError("cannot normalise the zero quaternion")
            scaled = Quaternion(self.a / big, self.b / big, self.c / big, self.d / big)
            return scaled.normalized()
        return Quaternion(self.a / n, self.b / n, self.c / n, self.d / n)

    def conjugate(self) -> Quaternion:
        """(a, −b, −c, −d); for a unit quaternion this is its inverse."""
        return Quaternion(self.a, -self.b, -self.c, -self.d)

    def dot(self, other: Quaternion) -> float:
        return self.a * other.a + self.b * other.b + self.c * other.c + self.d * other.d

    # -- matrices -----------------------------------------------------------------------------
    def matrix_rows(self) -> Rows:
        """The rows of T_q (§2.2.1) as plain floats: the fast path of the camera's axis lookup."""
        a, b, c, d = self.a, self.b, self.c, self.d
        return (
            (1.0 - 2.0 * (c * c + d * d), 2.0 * (b * c - a * d), 2.0 * (b * d + a * c)),
            (2.0 * (b * c + a * d), 1.0 - 2.0 * (d * d + b * b), 2.0 * (c * d - a * b)),
            (2.0 * (b * d - a * c), 2.0 * (c * d + a * b), 1.0 - 2.0 * (b * b + c * c)),
        )

    def matrix_row(self, k: int) -> tuple[float, float, float]:
        """Row ``k`` of T_q alone, term for term as in :meth:`matrix_rows` (the camera's axis lookup)."""
        a, b, c, d = self.a, self.b, self.c, self.d
        if k == 0:
            return (1.0 - 2.0 * (c * c + d * d), 2.0 * (b * c - a * d), 2.0 * (b * d + a * c))
        if k == 1:
            return (2.0 * (b * c + a * d), 1.0 - 2.0 * (d * d + b * b), 2.0 * (c * d - a * b))
        return (2.0 * (b * d - a * c), 2.0 * (c * d + a * b), 1.0 - 2.0 * (b * b + c * c))

    def to_matrix(self) -> np.ndarray:
        """T_q of §2.2.1 as a 3×3 float64 array (``_L T_G``: world → local for a unit q).

        >>> Quaternion.identity().to_matrix().tolist()
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        """
        return np.array(self.matrix_rows(), dtype=np.float64)

    # -- interpolation ------------------------------------------------------------------------
    def slerp(self, other: Quaternion, t: float) -> Quaternion:
        """Spherical linear interpolation from ``self`` (t = 0) to ``other`` (t = 1).

        Takes the short way round (q and −q are the same rotation) and runs at constant
        angular speed; both ends are normalised first.

        >>> q = Quaternion.from_axis_angle((0, 0, 1), 1.0)
        >>> h = Quaternion.identity().slerp(q, 0.5)
        >>> round(2 * math.acos(h.a), 12)
        0.5
        """
        _finite("t", float(t))
        p, q = self.normalized(), other.normalized()
        if p.dot(q) < 0.0:
            q = -q
        w = _arc(p, q)  # the angle between p and q as 4-vectors (half the rotation angle)
        if w < 1e-9:
            # sin(w) ≈ w: the linear blend is exact to rounding and avoids 0/0
            return Quaternion(*(u + t * (v - u) for u, v in zip(p, q, strict=True))).normalized()
        s = math.sin(w)
        k0, k1 = math.sin((1.0 - t) * w) / s, math.sin(t * w) / s
        return Quaternion(*(k0 * u + k1 * v for u, v in zip(p, q, strict=True))).normalized()

    def angle_to(self, other: Quaternion) -> float:
        """The rotation angle (radians, 0 … π) that takes ``self`` to ``other``."""
        p, q = self.normalized(), other.normalized()
        if p.dot(q) < 0.0:
            q = -q
        return 2.0 * _arc(p, q)


_SET_A, _SET_B, _SET_C, _SET_D = (Quaternion.__dict__[k].__set__ for k in "abcd")


def _arc(p: Quaternion, q: Quaternion) -> float:
    """Angle between two unit 4-vectors, 2·atan2(|p − q|, |p + q|): accurate also near 0 (acos is not)."""
    diff = math.sqrt(sum((u - v) ** 2 for u, v in zip(p, q, strict=True)))
    total = math.sqrt(sum((u + v) ** 2 for u, v in zip(p, q, strict=True)))
    return 2.0 * math.atan2(diff, total)
