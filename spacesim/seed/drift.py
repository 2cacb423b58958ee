"""``spacesim drift``: the seed's §2.2.1 argument for quaternions, made measurable.

§2.2.1 ("Warum Quaternionen?"): the matrix camera of §2.1.2 multiplies A by a rotation at every
step, rounding errors pile up, and A stops being orthonormal — "eine irgendwie gestauchte oder
verzerrte Darstellung". One can re-orthonormalise, "das ist aber sehr aufwändig"; a quaternion
only needs its four numbers divided by their length (§2.2.6).

The study runs ONE seeded sequence of steps through six variants and reports the orthonormality
error ``max |A·Aᵀ − I|`` at every decade of steps and the cost of a step:

============  =======================================================================================
variant       one step
============  =======================================================================================
matrix        §2.1.2 literally (= :class:`spacesim.seed.camera.MatrixCamera`): r = row ``axis`` of A as it
              is, R = :func:`~spacesim.seed.camera.rotation_matrix` (r, −angle), A' = A·R, nothing else
reortho       the same, then A' ← nearest rotation (SVD polar factor U·Vᵀ, as
              :func:`~spacesim.seed.camera.orthonormalize`): the "sehr aufwändig" repair of §2.2.1
quaternion    §2.2.6 (= :class:`spacesim.seed.camera.QuaternionCamera`): r = row ``axis`` of T_q (§2.2.1),
              q_R from (r, −angle) (§2.2.2), q' = q·q_R (§2.2.3), q' ← q'/|q'|
============  =======================================================================================

each in float64 and in float32 (every single operation rounded to float32, as a float32 program
would; see below). The float64 variants reproduce the camera classes bit for bit (tested).

**The sequence.** ``numpy.random.default_rng(seed).integers(0, 6, steps)`` draws the whole
sequence up front, one value v per step: local axis v mod 3, turn −1° for v < 3 and +1° otherwise
(so the run of N steps is the first N steps of any longer run with the same seed); every step
turns the camera by ±1° about its local axis — the ±1° steps of ``spacesim shot --spin`` and of the cameras'
contract (docs/design.md, "The two cameras").

**Measuring.** The error is computed in float64 from the variant's matrix (for a float32 variant:
its float32 matrix — for the quaternion the T_q it builds in float32 — widened exactly to float64),
so it measures the matrix the variant would hand to the renderer. Once a variant's state becomes
non-finite it is stopped: its error is NaN (``null`` in JSON) from then on and the first
non-finite step is reported. Cost per step = the median over timed chunks (≥ 1,000 steps each)
of chunk time / chunk length, in µs, for these Python implementations.

**float32, faithfully and fast.** A single IEEE operation (+ − × ÷ √) on float32 operands, done in
float64 and rounded to float32, gives exactly the float32 result (53 ≥ 2·24 + 2, so the double
rounding is harmless). The float32 quaternion therefore runs on Python floats and rounds every
operation's result to float32 with :mod:`struct` (batched where operations are independent); a
test checks it bit for bit against numpy float32 scalars. cos/sin are evaluated in double and
rounded to float32 (a correctly rounded cosf/sinf). The float32 matrix variants use numpy float32
scalars and numpy's float32 matmul / LAPACK ``sgesdd``, the exact counterparts of the float64 code.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import struct
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from spacesim.core.errors import EnvironmentProblem, UsageError
from spacesim.core.hints import pip_install
from spacesim.core.vocabulary import PLOT_SUFFIXES, format_for_suffix
from spacesim.seed.camera import rotation_matrix

__all__ = [
    "STEP_DEG",
    "VARIANTS",
    "DriftReport",
    "VariantResult",
    "checkpoints",
    "decades",
    "draw_sequence",
    "make_runner",
    "plot",
    "run",
    "study",
]

STEP_DEG = 1.0
"""The size of every step, degrees (its sign is random)."""

CHUNK = 10_000
"""Steps per timed chunk (the run is also cut at every checkpoint)."""

MIN_TIMED = 1_000
"""Chunks shorter than this are not used for the cost per step (too noisy)."""

PLOT_POINTS_PER_DECADE = 20

F32 = np.float32
_ONE32 = np.float32(1.0)


@dataclass(frozen=True)
class Variant:
    key: str
    model: str  # "matrix" | "reortho" | "quaternion"
    dtype: str  # "float64" | "float32"
    label: str


VARIANTS: tuple[Variant, ...] = (
    Variant("matrix-f64", "matrix", "float64", "matrix, literal (§2.1.2), float64"),
    Variant("reortho-f64", "reortho", "float64", "matrix, re-orthonormalised every step, float64"),
    Variant("quaternion-f64", "quaternion", "float64", "quaternion (§2.2.6), float64"),
    Variant("matrix-f32", "matrix", "float32", "matrix, literal (§2.1.2), float32"),
    Variant("reortho-f32", "reortho", "float32", "matrix, re-orthonormalised every step, float32"),
    Variant("quaternion-f32", "quaternion", "float32", "quaternion (§2.2.6), float32"),
)


# --------------------------------------------------------------------------------------------
# the sequence and the checkpoints
# --------------------------------------------------------------------------------------------
def draw_sequence(steps: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The whole seeded step sequence, drawn up front: (axes ∈ {0,1,2}, angles = ±1° in radians).

    >>> axes, angles = draw_sequence(5, 0)
    >>> sorted(set(axes.tolist())) <= [0, 1, 2], set(np.abs(np.degrees(angles)).round(12).tolist())
    (True, {1.0})
    """
    if steps < 1:
        raise UsageError(f"--steps must be at least 1, got {steps}")
    rng = np.random.default_rng(seed)
    v = rng.integers(0, 6, size=steps, dtype=np.int64)  # one draw per step: a prefix is a shorter run
    axes = v % 3
    angles = np.where(v >= 3, 1.0, -1.0) * math.radians(STEP_DEG)
    return axes, angles.astype(np.float64)


def decades(steps: int) -> list[int]:
    """10, 100, … up to ``steps``, plus ``steps`` itself.

    >>> decades(1_000_000), decades(2500), decades(7)
    ([10, 100, 1000, 10000, 100000, 1000000], [10, 100, 1000, 2500], [7])
    """
    out: list[int] = []
    d = 10
    while d <= steps:
        out.append(d)
        d *= 10
    if not out or out[-1] != steps:
        out.append(steps)
    return out


def checkpoints(steps: int) -> list[int]:
    """The decades plus a log-spaced grid (20 per decade) for the plot.

    >>> c = checkpoints(1000)
    >>> c[0], c[-1], set(decades(1000)) <= set(c), c == sorted(set(c))
    (1, 1000, True, True)
    """
    n = max(2, round(PLOT_POINTS_PER_DECADE * math.log10(steps)) + 1) if steps > 1 else 1
    grid = {round(float(v)) for v in np.logspace(0.0, math.log10(steps), n)} if steps > 1 else {1}
    return sorted(grid | set(decades(steps)))


# --------------------------------------------------------------------------------------------
# float32 rounding on Python floats
# --------------------------------------------------------------------------------------------
def _rounder(n: int) -> Callable[..., tuple[float, ...]]:
    s = struct.Struct(f"{n}f")
    pack, unpack = s.pack, s.unpack

    def r(*values: float) -> tuple[float, ...]:
        return unpack(pack(*values))

    return r


_S1 = struct.Struct("f")
_P1, _U1 = _S1.pack, _S1.unpack


def _f32(x: float) -> float:
    """x rounded to the nearest float32 (as a Python float).

    >>> _f32(0.1) == float(np.float32(0.1)), _f32(1.0)
    (True, 1.0)
    """
    return _U1(_P1(x))[0]


# --------------------------------------------------------------------------------------------
# the six runners
# --------------------------------------------------------------------------------------------
def _err64(a: np.ndarray) -> float:
    """max |A·Aᵀ − I| in float64 (as Camera.orthonormality_error); NaN for a non-finite A."""
    a = np.asarray(a, dtype=np.float64)
    with np.errstate(all="ignore"):
        if not np.all(np.isfinite(a)):
            return math.nan
        return float(np.max(np.abs(a @ a.T - np.eye(3))))


class Runner:
    """One variant's state and its step; ``run`` advances it by a chunk of steps."""

    def run(self, axes: Sequence[int], angles: Sequence[float]) -> None:  # pragma: no cover
        raise NotImplementedError

    def matrix(self) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    def snapshot(self) -> Any:  # pragma: no cover
        raise NotImplementedError

    def restore(self, state: Any) -> None:  # pragma: no cover
        raise NotImplementedError

    def is_finite(self) -> bool:
        return bool(np.all(np.isfinite(self.matrix())))

    def error(self) -> float:
        return _err64(self.matrix())


class _MatrixRunner(Runner):
    """The two matrix variants keep their whole state in the matrix ``a`` itself."""

    a: np.ndarray

    def matrix(self) -> np.ndarray:
        return self.a

    def snapshot(self) -> Any:
        return self.a.copy()

    def restore(self, state: Any) -> None:
        self.a = state.copy()


class Matrix64(_MatrixRunner):
    """§2.1.2 in float64, exactly MatrixCamera.rotate: A' = A · rotation_matrix(A[axis], −angle).

    ``reortho``: then the polar factor U·Vᵀ of the SVD, as camera.orthonormalize does (its
    singular/reflection branches cannot trigger on A·R of a near-rotation and are left out; the
    tests check the result equals MatrixCamera(reorthonormalize=True) bit for bit).
    """

    def __init__(self, reortho: bool) -> None:
        self.a = np.eye(3, dtype=np.float64)
        self.reortho = reortho

    def run(self, axes: Sequence[int], angles: Sequence[float]) -> None:
        a = self.a
        svd = np.linalg.svd
        with np.errstate(all="ignore"):
            if self.reortho:
                for axis, angle in zip(axes, angles, strict=True):
                    a = a @ rotation_matrix(a[axis], -angle)
                    try:
                        u, _, vt = svd(a)
                    except np.linalg.LinAlgError:  # non-finite: left as it is, like the camera
                        continue
                    a = u @ vt
            else:
                for axis, angle in zip(axes, angles, strict=True):
                    a = a @ rotation_matrix(a[axis], -angle)
        self.a = a



def _rotation_matrix32(x: np.float32, y: np.float32, z: np.float32, c: np.float32,
                       s: np.float32) -> np.ndarray:
    """camera.rotation_matrix's formula (§2.1.1) term by term in numpy float32 scalars."""
    t = _ONE32 - c
    return np.array(
        [
            [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
            [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
            [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
        ],
        dtype=np.float32,
    )


class Matrix32(_MatrixRunner):
    """The float64 matrix step in float32: float32 scalars for R, numpy float32 matmul, sgesdd."""

    def __init__(self, reortho: bool) -> None:
        self.a = np.eye(3, dtype=np.float32)
        self.reortho = reortho

    def run(self, axes: Sequence[int], angles: Sequence[float]) -> None:
        a = self.a
        svd = np.linalg.svd
        cos, sin = math.cos, math.sin
        with np.errstate(all="ignore"):
            for axis, angle in zip(axes, angles, strict=True):
                phi = -_f32(angle)
                c, s = F32(cos(phi)), F32(sin(phi))
                x, y, z = a[axis]
                a = a @ _rotation_matrix32(x, y, z, c, s)
                if self.reortho:
                    try:
                        u, _, vt = svd(a)
                    except np.linalg.LinAlgError:
                        continue
                    a = u @ vt
        self.a = a



def _rows64(a: float, b: float, c: float, d: float) -> np.ndarray:
    """T_q of §2.2.1, the formula of Quaternion.matrix_rows."""
    return np.array(
        [
            [1.0 - 2.0 * (c * c + d * d), 2.0 * (b * c - a * d), 2.0 * (b * d + a * c)],
            [2.0 * (b * c + a * d), 1.0 - 2.0 * (d * d + b * b), 2.0 * (c * d - a * b)],
            [2.0 * (b * d - a * c), 2.0 * (c * d + a * b), 1.0 - 2.0 * (b * b + c * c)],
        ],
        dtype=np.float64,
    )


class _QuaternionRunner(Runner):
    """The two quaternion variants keep their state as the four components ``q`` (Python floats)."""

    q: tuple[float, float, float, float]

    def snapshot(self) -> Any:
        return self.q

    def restore(self, state: Any) -> None:
        self.q = state

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in self.q)

    def norm_error(self) -> float:
        a, b, c, d = self.q  # |q| in float64 (for the float32 variant: from its float32 components)
        return abs(math.sqrt(a * a + b * b + c * c + d * d) - 1.0)


class Quaternion64(_QuaternionRunner):
    """§2.2.6 in plain Python floats, operation for operation as QuaternionCamera.rotate."""

    def __init__(self) -> None:
        self.q = (1.0, 0.0, 0.0, 0.0)

    def run(self, axes: Sequence[int], angles: Sequence[float]) -> None:
        a, b, c, d = self.q
        sqrt, cos, sin = math.sqrt, math.cos, math.sin
        for axis, angle in zip(axes, angles, strict=True):
            # row ``axis`` of T_q (Quaternion.matrix_rows)
            if axis == 0:
                x, y, z = 1.0 - 2.0 * (c * c + d * d), 2.0 * (b * c - a * d), 2.0 * (b * d + a * c)
            elif axis == 1:
                x, y, z = 2.0 * (b * c + a * d), 1.0 - 2.0 * (d * d + b * b), 2.0 * (c * d - a * b)
            else:
                x, y, z = 2.0 * (b * d - a * c), 2.0 * (c * d + a * b), 1.0 - 2.0 * (b * b + c * c)
            # q_R = Quaternion.from_axis_angle(r, −angle) (§2.2.2)
            n = sqrt(x * x + y * y + z * z)
            x, y, z = x / n, y / n, z / n
            half = 0.5 * -angle
            s = sin(half)
            y0, y1, y2, y3 = cos(half), x * s, y * s, z * s
            # q · q_R (§2.2.3), then normalise
            a, b, c, d = (
                a * y0 - b * y1 - c * y2 - d * y3,
                a * y1 + b * y0 + c * y3 - d * y2,
                a * y2 - b * y3 + c * y0 + d * y1,
                a * y3 + b * y2 - c * y1 + d * y0,
            )
            n = sqrt(a * a + b * b + c * c + d * d)
            a, b, c, d = a / n, b / n, c / n, d / n
        self.q = (a, b, c, d)

    def matrix(self) -> np.ndarray:
        return _rows64(*self.q)



_R2, _R3, _R4, _R6, _R16 = (_rounder(n) for n in (2, 3, 4, 6, 16))


class Quaternion32(_QuaternionRunner):
    """Quaternion64's step with every operation rounded to float32 (see the module docstring)."""

    def __init__(self) -> None:
        self.q = (1.0, 0.0, 0.0, 0.0)

    def run(self, axes: Sequence[int], angles: Sequence[float]) -> None:
        a, b, c, d = self.q
        sqrt, cos, sin = math.sqrt, math.cos, math.sin
        r1, r2, r3, r4, r6, r16 = _f32, _R2, _R3, _R4, _R6, _R16
        for axis, angle in zip(axes, angles, strict=True):
            if axis == 0:
                t1, t2, t3, t4, t5, t6 = r6(c * c, d * d, b * c, a * d, b * d, a * c)
                u1, u2, u3 = r3(t1 + t2, t3 - t4, t5 + t6)
                x, y, z = r1(1.0 - 2.0 * u1), 2.0 * u2, 2.0 * u3  # ×2 is exact
            elif axis == 1:
                t1, t2, t3, t4, t5, t6 = r6(b * c, a * d, d * d, b * b, c * d, a * b)
                u1, u2, u3 = r3(t1 + t2, t3 + t4, t5 - t6)
                x, y, z = 2.0 * u1, r1(1.0 - 2.0 * u2), 2.0 * u3
            else:
                t1, t2, t3, t4, t5, t6 = r6(b * d, a * c, c * d, a * b, b * b, c * c)
                u1, u2, u3 = r3(t1 - t2, t3 + t4, t5 + t6)
                x, y, z = 2.0 * u1, 2.0 * u2, r1(1.0 - 2.0 * u3)
            xx, yy, zz = r3(x * x, y * y, z * z)
            n = r1(sqrt(r1(r1(xx + yy) + zz)))
            x, y, z = r3(x / n, y / n, z / n)
            half = 0.5 * -r1(angle)  # exact
            y0, s = r2(cos(half), sin(half))
            y1, y2, y3 = r3(x * s, y * s, z * s)
            p = r16(
                a * y0, b * y1, c * y2, d * y3,
                a * y1, b * y0, c * y3, d * y2,
                a * y2, b * y3, c * y0, d * y1,
                a * y3, b * y2, c * y1, d * y0,
            )
            s0, s1, s2, s3 = r4(p[0] - p[1], p[4] + p[5], p[8] - p[9], p[12] + p[13])
            s0, s1, s2, s3 = r4(s0 - p[2], s1 + p[6], s2 + p[10], s3 - p[14])
            a, b, c, d = r4(s0 - p[3], s1 - p[7], s2 + p[11], s3 + p[15])
            aa, bb, cc, dd = r4(a * a, b * b, c * c, d * d)
            n = r1(sqrt(r1(r1(r1(aa + bb) + cc) + dd)))
            a, b, c, d = r4(a / n, b / n, c / n, d / n)
        self.q = (a, b, c, d)

    def matrix(self) -> np.ndarray:
        """T_q built in float32 (the matrix a float32 program would upload)."""
        a, b, c, d = (F32(v) for v in self.q)
        one, two = _ONE32, F32(2.0)
        return np.array(
            [
                [one - two * (c * c + d * d), two * (b * c - a * d), two * (b * d + a * c)],
                [two * (b * c + a * d), one - two * (d * d + b * b), two * (c * d - a * b)],
                [two * (b * d - a * c), two * (c * d + a * b), one - two * (b * b + c * c)],
            ],
            dtype=np.float32,
        )



def make_runner(variant: Variant | str) -> Runner:
    """A fresh runner (identity start pose) for a variant or its key."""
    v = variant if isinstance(variant, Variant) else _by_key(variant)
    if v.model == "quaternion":
        return Quaternion64() if v.dtype == "float64" else Quaternion32()
    reortho = v.model == "reortho"
    return Matrix64(reortho) if v.dtype == "float64" else Matrix32(reortho)


def _by_key(key: str) -> Variant:
    for v in VARIANTS:
        if v.key == key:
            return v
    raise ValueError(f"unknown drift variant {key!r}; valid: {', '.join(v.key for v in VARIANTS)}")


# --------------------------------------------------------------------------------------------
# the study
# --------------------------------------------------------------------------------------------
@dataclass
class VariantResult:
    variant: Variant
    errors: dict[int, float]  # checkpoint → error (NaN once non-finite)
    nonfinite_at: int | None  # first step whose result is non-finite
    steps_run: int  # steps actually computed
    us_per_step: float
    norm_error: float | None = None  # quaternions: | |q| − 1 | at the end (if finite)


@dataclass
class DriftReport:
    steps: int
    seed: int
    checkpoints: list[int]
    decades: list[int]
    results: list[VariantResult] = field(default_factory=list)
    wall_s: float = 0.0

    def to_json(self) -> dict[str, Any]:
        def num(x: float) -> float | None:
            return x if math.isfinite(x) else None

        return {
            "steps": self.steps,
            "seed": self.seed,
            "step_deg": STEP_DEG,
            "sequence": "v = numpy default_rng(seed).integers(0, 6, N); axis v % 3, angle (−1° if v < 3 else +1°)",
            "error": "max|A·Aᵀ − I| in float64 of the variant's matrix; null = non-finite",
            "decades": self.decades,
            "variants": {
                r.variant.key: {
                    "label": r.variant.label,
                    "model": r.variant.model,
                    "dtype": r.variant.dtype,
                    "error": [num(r.errors[d]) for d in self.decades],
                    "nonfinite_at": r.nonfinite_at,
                    "steps_run": r.steps_run,
                    "us_per_step": round(r.us_per_step, 3),
                    **({} if r.norm_error is None else {"norm_error": num(r.norm_error)}),
                }
                for r in self.results
            },
            "series": {
                "steps": self.checkpoints,
                **{r.variant.key: [num(r.errors[c]) for c in self.checkpoints] for r in self.results},
            },
            "wall_s": round(self.wall_s, 3),
        }


def simulate(variant: Variant, axes: np.ndarray, angles: np.ndarray,
             marks: Sequence[int]) -> VariantResult:
    """Run one variant over the whole sequence, measuring at ``marks`` (step counts)."""
    n = len(axes)
    runner = make_runner(variant)
    mark_set = set(marks)
    bounds = sorted(mark_set | set(range(CHUNK, n, CHUNK)) | {n})
    errors: dict[int, float] = {}
    costs: list[float] = []
    fallback: list[float] = []
    pos = 0
    nonfinite_at: int | None = None
    for end in bounds:
        ax = axes[pos:end].tolist()
        an = angles[pos:end].tolist()
        before = runner.snapshot()
        t0 = time.perf_counter()
        runner.run(ax, an)
        dt = time.perf_counter() - t0
        (costs if end - pos >= MIN_TIMED else fallback).append(dt / (end - pos))
        if not runner.is_finite():
            runner.restore(before)  # replay this chunk step by step to find the first bad step
            for k in range(end - pos):
                runner.run(ax[k : k + 1], an[k : k + 1])
                if not runner.is_finite():
                    nonfinite_at = pos + k + 1
                    break
            break
        if end in mark_set:
            errors[end] = runner.error()
        pos = end
    steps_run = nonfinite_at if nonfinite_at is not None else n
    for m in marks:
        errors.setdefault(m, math.nan)
    per_step = float(np.median(costs if costs else fallback)) * 1e6
    norm_error = None
    if isinstance(runner, Quaternion64 | Quaternion32):
        norm_error = runner.norm_error() if nonfinite_at is None else math.nan
    return VariantResult(variant, errors, nonfinite_at, steps_run, per_step, norm_error)


def _simulate_key(key: str, steps: int, seed: int) -> VariantResult:
    axes, angles = draw_sequence(steps, seed)
    return simulate(_by_key(key), axes, angles, checkpoints(steps))


def study(steps: int, seed: int = 0, variants: Sequence[str] | None = None,
          jobs: int | None = None) -> DriftReport:
    """Run the variants (default: all six) over one seeded sequence of ``steps`` steps.

    ``jobs`` > 1 runs the variants in that many worker processes (each draws the same sequence
    from the same seed); by default two when the run is long and the machine has two cores.
    """
    t0 = time.perf_counter()
    keys = [v.key for v in VARIANTS] if variants is None else [_by_key(k).key for k in variants]
    if jobs is None:
        jobs = min(2, os.cpu_count() or 1) if steps >= 100_000 else 1
    marks = checkpoints(steps)
    report = DriftReport(steps, seed, marks, decades(steps))
    if jobs <= 1 or len(keys) == 1:
        axes, angles = draw_sequence(steps, seed)
        report.results = [simulate(_by_key(k), axes, angles, marks) for k in keys]
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        # the slow ones first, so that two workers finish at about the same time
        order = sorted(keys, key=lambda k: ["reortho-f32", "reortho-f64", "quaternion-f32",
                                            "quaternion-f64", "matrix-f32", "matrix-f64"].index(k))
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            futures = {k: pool.submit(_simulate_key, k, steps, seed) for k in order}
            report.results = [futures[k].result() for k in keys]
    report.wall_s = time.perf_counter() - t0
    return report


# --------------------------------------------------------------------------------------------
# output
# --------------------------------------------------------------------------------------------
def _fmt_err(x: float) -> str:
    return "NaN" if math.isnan(x) else ("inf" if math.isinf(x) else f"{x:.1e}")


def format_table(report: DriftReport) -> str:
    cols = [r.variant.key for r in report.results]
    w = max(12, *(len(c) for c in cols)) + 2
    lines = [
        f"spacesim drift: {report.steps:,} steps of ±{STEP_DEG:g}° about random local axes "
        f"(seed {report.seed}), the same sequence for every variant",
        "orthonormality error max|A·Aᵀ − I| after n steps; NaN = the pose has become non-finite.",
        "matrix = the tutorial's matrix camera taken literally (Hofmann 2009, §2.1.2), reortho = re-orthonormalised "
        "(SVD) every step, quaternion = the quaternion camera (§2.2.6, normalised every step).",
        "",
        f"{'steps':>10}" + "".join(f"{c:>{w}}" for c in cols),
    ]
    for d in report.decades:
        lines.append(f"{d:>10,}" + "".join(f"{_fmt_err(r.errors[d]):>{w}}" for r in report.results))
    lines.append(
        f"{'non-finite':>10}"
        + "".join(f"{(f'{r.nonfinite_at:,}' if r.nonfinite_at else '—'):>{w}}" for r in report.results)
    )
    lines.append(f"{'µs/step':>10}" + "".join(f"{r.us_per_step:>{w}.2f}" for r in report.results))
    lines.append("")
    lines.append(
        "Read it as the tutorial's argument (Hofmann 2009, §2.2.1): the literal matrix camera's rounding errors "
        "compound until A is no rotation at all; repairing A every step keeps it at rounding "
        "level at the price of an SVD per step; the quaternion stays at rounding level by "
        "dividing four numbers by their length. "
        f"(wall time {report.wall_s:.1f} s)"
    )
    return "\n".join(lines)


def plot_format(path: str | os.PathLike[str]) -> str:
    """The matplotlib format the suffix names (png, svg, pdf; a device such as /dev/stdout: png)."""
    import stat

    try:
        device = stat.S_ISCHR(os.stat(path).st_mode) or stat.S_ISFIFO(os.stat(path).st_mode)
    except OSError:
        device = False
    return format_for_suffix(os.fspath(path), PLOT_SUFFIXES, "plot", default="png" if device else None)


def plot_title(report: DriftReport) -> str:
    """The plot's title: what it shows, citing the tutorial by name; two lines, so that it fits the figure."""
    return (f"Matrix vs quaternion camera drift (Hofmann 2009, §2.2.1)\n{report.steps:,} steps, "
            f"--seed {report.seed} (vertical lines: pose became non-finite)")


def plot(report: DriftReport, path: str | os.PathLike[str]) -> None:
    """A log–log figure of error vs steps, one line per variant, written atomically in the format the
    suffix names (PNG, SVG or PDF; another suffix is a ``UsageError``)."""
    fmt = plot_format(path)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise EnvironmentProblem(
            f"--plot needs matplotlib, which is not installed — {pip_install('matplotlib')}"
        ) from None
    from spacesim.core.paths import atomic_write

    styles = {
        "matrix": ("tab:red", "o"),
        "reortho": ("tab:orange", "s"),
        "quaternion": ("tab:blue", "^"),
    }
    fig, ax = plt.subplots(figsize=(8.0, 5.0), dpi=100)
    xs = np.array(report.checkpoints, dtype=np.float64)
    floor = 1e-17
    top = 1.0
    for r in report.results:
        ys = np.array([r.errors[c] for c in report.checkpoints], dtype=np.float64)
        ok = np.isfinite(ys)
        if np.any(ok):
            top = max(top, float(np.max(ys[ok])))
        ys = np.where(ok, np.maximum(ys, floor), np.nan)  # an exact 0 cannot sit on a log axis
        color, marker = styles[r.variant.model]
        ls = "-" if r.variant.dtype == "float64" else "--"
        label = f"{r.variant.label} ({r.us_per_step:.1f} µs/step)"
        ax.plot(xs, ys, ls, color=color, marker=marker, markersize=3, markevery=10, label=label)
        if r.nonfinite_at is not None:
            ax.axvline(r.nonfinite_at, color=color, ls=ls, lw=0.8, alpha=0.6)
    for eps, name in ((2.0**-52, "float64 ε"), (2.0**-23, "float32 ε")):
        ax.axhline(eps, color="grey", lw=0.6, ls=":")
        ax.text(xs[0], eps * 1.4, name, color="grey", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(floor / 2, max(top * 10, 1e3))
    ax.set_xlabel("steps of ±1° about random local axes")
    ax.set_ylabel("orthonormality error max|A·Aᵀ − I|  (0 drawn at 1e-17)")
    ax.set_title(plot_title(report), fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    with atomic_write(path, "wb") as f:
        fig.savefig(f, format=fmt)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    """``spacesim drift [--steps N] [--seed S] [--plot FILE.png] [--json]``."""
    steps = int(args.steps)
    if steps < 1:
        raise UsageError(f"--steps must be at least 1, got {steps}")
    if args.plot:
        # fail before a long run, not after it
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            raise EnvironmentProblem(
                f"--plot needs matplotlib, which is not installed — {pip_install('matplotlib')}"
            ) from None
        plot_format(args.plot)  # an unknown suffix: exit 2 before the run
        target = Path(args.plot)
        if target.is_dir() or not (target.parent if str(target.parent) else Path(".")).is_dir():
            raise UsageError(f"cannot write {target}: not a file in an existing directory")
    report = study(steps, int(args.seed))
    if args.plot:
        plot(report, args.plot)
    if args.json:
        print(json.dumps(report.to_json(), ensure_ascii=False, allow_nan=False))
    else:
        print(format_table(report))
        if args.plot:
            print(f"plot written to {args.plot}")
    sys.stdout.flush()
    return 0
