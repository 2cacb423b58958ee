"""The seed's two free-flight cameras (Hofmann 2009, §2.1, §2.2, §2.3). No GL in here.

Both keep the orientation as the matrix ``A`` = ``_L T_G``: it maps world vectors into camera
coordinates, so row k of A is local axis k in world coordinates (§2.1.1: "die Achse für eine
Rotation um x [ist] die erste Zeile von A"). Camera frame = OpenGL eye space: +x right, +y up,
−z forward.

**Sign of a step.** The seed composes ``A' = A · R(r, φ)`` (§2.1.2) and ``q' = q · q_R`` (§2.2.6).
With v_cam = A·v that rotates every world vector by +φ about r *before* it is taken into the
camera: the scene turns by +φ, i.e. the camera turns by −φ. docs/design.md, "The two cameras", fixes
``rotate(axis, angle)`` as "the camera turns by ``angle``", right-hand rule, so we hand the seed's
step φ = −angle.
Everything else is the seed's step to the letter.

>>> cam = QuaternionCamera()
>>> cam.move(2, -5.0)          # fly forward 5 units: forward is −z
>>> cam.position.tolist()
[0.0, 0.0, -5.0]
>>> cam.rotate(0, math.pi / 2) # pitch up by 90°: forward now points to world +y
>>> (cam.forward.round(12) + 0.0).tolist()
[0.0, 1.0, 0.0]
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from spacesim.seed.quaternion import Quaternion

__all__ = [
    "CAMERA_MODELS",
    "Camera",
    "MatrixCamera",
    "QuaternionCamera",
    "camera_for",
    "look_orientation",
    "orthonormalize",
    "rotation_matrix",
]

AXES = (0, 1, 2)


def _check_axis(axis: int) -> int:
    if axis not in AXES or isinstance(axis, bool):
        raise ValueError(f"axis must be 0 (x), 1 (y) or 2 (z), got {axis!r}")
    return int(axis)


def _check_finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _as_position(position: Sequence[float] | np.ndarray) -> np.ndarray:
    p = np.array(position, dtype=np.float64).reshape(-1)
    if p.shape != (3,):
        raise ValueError(f"position must have 3 components, got {p.shape[0]}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"position must be finite, got {p.tolist()}")
    return p


def rotation_matrix(axis: Sequence[float] | np.ndarray, phi: float) -> np.ndarray:
    """The seed's "Monstrum" (§2.1.1): rotation by ``phi`` about the axis ``r = (x, y, z)``.

    Taken literally: the seed assumes a unit axis and so does this function — it does not
    normalise, which is exactly how the matrix camera's drift feeds on itself.

    >>> rotation_matrix((0.0, 0.0, 1.0), math.pi / 2).round(12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    x, y, z = (float(v) for v in axis)
    c, s = math.cos(phi), math.sin(phi)
    t = 1.0 - c
    return np.array(
        [
            [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
            [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
            [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
        ],
        dtype=np.float64,
    )


def orthonormalize(a: np.ndarray) -> np.ndarray:
    """The nearest rotation matrix to ``a`` (polar decomposition via SVD).

    This is the "sehr aufwändig" repair of §2.2.1. Raises ``ValueError`` for a non-finite or
    singular matrix, which no repair can bring back.
    """
    m = np.asarray(a, dtype=np.float64)
    if not np.all(np.isfinite(m)):
        raise ValueError("cannot orthonormalise a non-finite matrix")
    u, s, vt = np.linalg.svd(m)
    if s[-1] <= 1e-12 * max(s[0], 1e-300):
        raise ValueError("cannot orthonormalise a singular matrix")
    r = u @ vt
    if np.linalg.det(r) < 0:  # a reflection: flip the weakest direction
        u[:, -1] = -u[:, -1]
        r = u @ vt
    return r


def look_orientation(ra_deg: float, dec_deg: float, roll_deg: float = 0.0) -> Quaternion:
    """Orientation whose forward axis points at (RA, Dec) with up toward the north celestial pole.

    World frame (docs/design.md, "Frames and units"): direction(ra, dec) = (cos δ cos α, cos δ sin α, sin δ). "Up" is
    ∂direction/∂δ = (−sin δ cos α, −sin δ sin α, cos δ): the way toward the pole along the meridian,
    a unit vector perpendicular to forward for every (α, δ) — so the poles need no special case
    (at δ = ±90° it is the limit along the meridian of α). Then ``right = forward × up`` and the
    camera rolls by ``roll_deg`` as :meth:`Camera.rotate` (2, roll) would.

    >>> q = look_orientation(0.0, 0.0)
    >>> a = q.to_matrix().round(12) + 0.0
    >>> a[0].tolist(), a[1].tolist(), (0.0 - a[2]).tolist()   # right, up, forward
    ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    """
    ra = math.radians(_check_finite("RA", ra_deg))
    dec = math.radians(_check_finite("Dec", dec_deg))
    roll = math.radians(_check_finite("roll", roll_deg))
    fwd = np.array([math.cos(dec) * math.cos(ra), math.cos(dec) * math.sin(ra), math.sin(dec)])
    up = np.array([-math.sin(dec) * math.cos(ra), -math.sin(dec) * math.sin(ra), math.cos(dec)])
    right = np.cross(fwd, up)
    q = Quaternion.from_matrix(np.array([right, up, -fwd]))
    if roll:
        # a turn about a *local* axis composes on the left: q_k(−φ)·q = q·q_R(row k, −φ)
        q = (Quaternion.from_axis_angle((0.0, 0.0, 1.0), -roll) * q).normalized()
    return q


class Camera:
    """What both cameras share: a position p (§2.3) and the view matrix built from A and p."""

    model = "camera"

    def __init__(self, position: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0)) -> None:
        self._position = _as_position(position)

    # -- to be provided by the two models ---------------------------------------------------
    def orientation_matrix(self) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def rotate(self, axis: int, angle: float) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _axis_row(self, axis: int) -> np.ndarray:
        return self.orientation_matrix()[axis]

    # -- shared ------------------------------------------------------------------------------
    @property
    def position(self) -> np.ndarray:
        return self._position.copy()

    @position.setter
    def position(self, value: Sequence[float] | np.ndarray) -> None:
        self._position = _as_position(value)

    def move(self, axis: int, distance: float) -> None:
        """§2.3: p' = p + α·r with r the local axis in world coordinates (row ``axis`` of A)."""
        axis = _check_axis(axis)
        alpha = _check_finite("distance", distance)
        if alpha:
            x, y, z = self._axis_values(axis)
            px, py, pz = self._position.tolist()
            self._position = np.array([px + alpha * x, py + alpha * y, pz + alpha * z])

    def _axis_values(self, axis: int) -> tuple[float, float, float]:
        x, y, z = self._axis_row(axis).tolist()
        return x, y, z

    def view_matrix(self) -> np.ndarray:
        """§2.3, translate first, then rotate: V = [[A, −A·p], [0, 0, 0, 1]], v_eye = A·(v − p)."""
        a = self.orientation_matrix()
        v = np.eye(4, dtype=np.float64)
        v[:3, :3] = a
        v[:3, 3] = -(a @ self._position)
        return v

    @property
    def right(self) -> np.ndarray:
        return self.orientation_matrix()[0].copy()

    @property
    def up(self) -> np.ndarray:
        return self.orientation_matrix()[1].copy()

    @property
    def forward(self) -> np.ndarray:
        return -self.orientation_matrix()[2]

    def _position_is_finite(self) -> bool:
        x, y, z = self._position.tolist()
        return math.isfinite(x + y + z)  # inf − inf is NaN: one test catches every inf and NaN

    def orthonormality_error(self) -> float:
        """max |A·Aᵀ − I|: 0 for a perfect rotation; NaN once the pose is lost."""
        a = self.orientation_matrix()
        with np.errstate(all="ignore"):
            return float(np.max(np.abs(a @ a.T - np.eye(3))))

    def is_finite(self) -> bool:
        """False once the orientation has degenerated to inf/NaN (the literal matrix camera can)."""
        return bool(np.all(np.isfinite(self.orientation_matrix())) and np.all(np.isfinite(self._position)))


class QuaternionCamera(Camera):
    """§2.2.6: the orientation is a unit quaternion q; each step q' = q·q_R, then normalise."""

    model = "quaternion"

    def __init__(
        self,
        position: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0),
        orientation: Quaternion | None = None,
    ) -> None:
        super().__init__(position)
        q = Quaternion.identity() if orientation is None else orientation
        if not isinstance(q, Quaternion):
            q = Quaternion(*q)
        self._q = q.normalized()  # raises ValueError for the zero quaternion

    @property
    def orientation(self) -> Quaternion:
        return self._q

    @orientation.setter
    def orientation(self, q: Quaternion) -> None:
        self._q = q.normalized()

    def orientation_matrix(self) -> np.ndarray:
        return self._q.to_matrix()

    def _axis_row(self, axis: int) -> np.ndarray:
        return np.array(self._q.matrix_row(axis), dtype=np.float64)

    def is_finite(self) -> bool:
        return self._position_is_finite()  # a Quaternion is finite by construction

    def _axis_values(self, axis: int) -> tuple[float, float, float]:
        return self._q.matrix_row(axis)

    def rotate(self, axis: int, angle: float) -> None:
        """One step of §2.2.6: R from q, axis = row ``axis`` of R, q_R (§2.2.2), q' = q·q_R, normalise."""
        axis = _check_axis(axis)
        angle = _check_finite("angle", angle)
        x, y, z = self._q.matrix_row(axis)  # R is built only as far as the row we need, then dropped
        # q_R of §2.2.2 for the axis r = (x, y, z) and φ = −angle (see the module docstring); the same
        # arithmetic as Quaternion.from_axis_angle, without its argument checks (r is a row of R)
        n = math.sqrt(x * x + y * y + z * z)
        x, y, z = x / n, y / n, z / n
        half = 0.5 * -angle
        s = math.sin(half)
        y0, y1, y2, y3 = math.cos(half), x * s, y * s, z * s
        # q' = q·q_R, the Hamilton product of §2.2.3 written out (Quaternion.__mul__ term for term)
        q = self._q
        x0, x1, x2, x3 = q.a, q.b, q.c, q.d
        a = x0 * y0 - x1 * y1 - x2 * y2 - x3 * y3
        b = x0 * y1 + x1 * y0 + x2 * y3 - x3 * y2
        c = x0 * y2 - x1 * y3 + x2 * y0 + x3 * y1
        d = x0 * y3 + x1 * y2 - x2 * y1 + x3 * y0
        n = math.sqrt(a * a + b * b + c * c + d * d)  # Quaternion.norm; nonzero: both factors are unit
        self._q = Quaternion._raw(a / n, b / n, c / n, d / n)  # normalise (§2.2.6)

    @classmethod
    def from_camera(cls, other: Camera) -> QuaternionCamera:
        """The same pose as ``other``; a drifted matrix is first repaired to the nearest rotation."""
        if isinstance(other, QuaternionCamera):
            return cls(other.position, other.orientation)
        return cls(other.position, Quaternion.from_matrix(orthonormalize(other.orientation_matrix())))


class MatrixCamera(Camera):
    """§2.1.2 to the letter: axis = row of A as it is, R from the "Monstrum", A' = A·R.

    No re-orthonormalisation unless ``reorthonormalize=True`` (the "sehr aufwändig" option of
    §2.2.1): the literal camera drifts, and that drift is the seed's argument for quaternions.
    A degenerate (non-finite) A is allowed to exist; nothing here raises because of it.
    """

    model = "matrix"

    def __init__(
        self,
        position: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0),
        orientation: Quaternion | np.ndarray | None = None,
        *,
        reorthonormalize: bool = False,
    ) -> None:
        super().__init__(position)
        if orientation is None:
            a = np.eye(3, dtype=np.float64)
        elif isinstance(orientation, Quaternion):
            a = orientation.normalized().to_matrix()
        else:
            a = np.array(orientation, dtype=np.float64)
            if a.shape != (3, 3) or not np.all(np.isfinite(a)):
                raise ValueError("orientation matrix must be a finite 3x3 matrix")
        self._a = a
        self.reorthonormalize = reorthonormalize

    def orientation_matrix(self) -> np.ndarray:
        return self._a.copy()

    def _axis_row(self, axis: int) -> np.ndarray:
        return self._a[axis].copy()

    def is_finite(self) -> bool:
        return bool(np.isfinite(self._a).all()) and self._position_is_finite()

    def rotate(self, axis: int, angle: float) -> None:
        """One step of §2.1.2: read the axis (row of A), build R, A' = A·R."""
        axis = _check_axis(axis)
        angle = _check_finite("angle", angle)
        with np.errstate(all="ignore"):
            r = self._a[axis]
            self._a = self._a @ rotation_matrix(r, -angle)  # φ = −angle: see the module docstring
            if self.reorthonormalize and np.all(np.isfinite(self._a)):
                self._a = orthonormalize(self._a)

    @classmethod
    def from_camera(cls, other: Camera, *, reorthonormalize: bool = False) -> MatrixCamera:
        return cls(other.position, other.orientation_matrix(), reorthonormalize=reorthonormalize)


#: The two camera models by the names the CLI, the config and flight files use.
CAMERA_MODELS: dict[str, type[QuaternionCamera] | type[MatrixCamera]] = {
    "quaternion": QuaternionCamera,
    "matrix": MatrixCamera,
}


def camera_for(
    model: str,
    position: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0),
    orientation: Quaternion | None = None,
) -> Camera:
    """A camera of the named model at a pose (``ValueError`` naming the valid models otherwise).

    >>> camera_for("matrix").model, camera_for("quaternion", (1, 2, 3)).position.tolist()
    ('matrix', [1.0, 2.0, 3.0])
    """
    cls = CAMERA_MODELS.get(model)
    if cls is None:
        raise ValueError(f"unknown camera model {model!r}; valid: {', '.join(CAMERA_MODELS)}")
    return cls(position, orientation)
