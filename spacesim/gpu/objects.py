"""The thin GL layer's helpers: matrices and positions to GL bytes, and releasing framebuffers safely.

Matrices are numpy float64 in math convention (column vectors); :func:`gl_bytes` is the one place they become
GL's column-major float32.
"""
from __future__ import annotations

import moderngl
import numpy as np


def gl_bytes(m: np.ndarray) -> bytes:
    """Math-convention float64 matrix → GL's column-major float32 bytes (the one conversion point).

    >>> np.frombuffer(gl_bytes(np.array([[1.0, 2.0], [3.0, 4.0]])), dtype="f4").tolist()
    [1.0, 3.0, 2.0, 4.0]
    """
    return np.ascontiguousarray(np.asarray(m, dtype=np.float64).T, dtype=np.float32).tobytes()


def split_hi_lo(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """float64 → (hi, lo) float32 with hi + lo ≈ p to ~1e-14 relative (the double-camera trick).

    >>> hi, lo = split_hi_lo(np.array([1000.0 + 1e-7]))
    >>> float(hi[0]), abs(float(hi[0]) + float(lo[0]) - (1000.0 + 1e-7)) < 1e-12
    (1000.0, True)
    """
    p = np.asarray(p, dtype=np.float64)
    hi = p.astype(np.float32)
    lo = (p - hi.astype(np.float64)).astype(np.float32)
    return hi, lo


def release_framebuffer(ctx: moderngl.Context, fbo: moderngl.Framebuffer) -> None:
    """Release ``fbo``, first binding framebuffer 0 if it is the bound one.

    moderngl re-binds "the current framebuffer" after creating a new one; if that is a deleted
    name, the next ``ctx.framebuffer()`` raises GL_INVALID_OPERATION.
    """
    current = ctx.fbo
    if current is fbo or (current is not None and current.glo == fbo.glo):
        ctx.detect_framebuffer(0).use()
    fbo.release()
