"""Transform feedback around draws that are also rasterised: a pass records what its vertex shader wrote (each
point's clip position and size) while it draws, so that a later pass over the same points can draw them from
that record with a trivial vertex shader instead of shading them again.

moderngl's own ``VertexArray.transform`` turns rasterisation off for its draw, and its ``render`` binds the
program inside the call, which GL forbids while transform feedback is active. So :meth:`Feedback.record` makes
the calls itself — bind the program and the vertex array, begin, draw (arrays or a multi-draw from an indirect
buffer), end — through the function loader moderngl loaded the context with (a standalone context's and a
window's alike, as :mod:`spacesim.gpu.mipmaps`). A context without that loader or those functions gets None
from :meth:`Feedback.of`, and its caller shades the points again.
"""
from __future__ import annotations

import ctypes
from collections.abc import Sequence
from typing import Any

import moderngl

from spacesim.gpu.mipmaps import _loader

__all__ = ["Feedback"]

_GL_TRANSFORM_FEEDBACK_BUFFER = 0x8C8E
_GL_DRAW_INDIRECT_BUFFER = 0x8F3F
_GL_POINTS = 0x0000
_GL_UNSIGNED_INT = 0x1405
#: bytes between two commands of an indirect buffer (moderngl's stride: 5 words, see starfield)
_INDIRECT_STRIDE = 20

_uint, _int, _isize, _ptr = ctypes.c_uint, ctypes.c_int, ctypes.c_ssize_t, ctypes.c_void_p
_PROTOS: dict[str, tuple[Any, ...]] = {
    "glUseProgram": (_uint,), "glBindVertexArray": (_uint,), "glBindBuffer": (_uint, _uint),
    "glBindBufferRange": (_uint, _uint, _uint, _isize, _isize), "glBeginTransformFeedback": (_uint,),
    "glEndTransformFeedback": (), "glDrawArrays": (_uint, _int, _int), "glDrawElements": (_uint, _int, _uint, _ptr),
    "glMultiDrawArraysIndirect": (_uint, _ptr, _int, _int),
}


class Feedback:
    """The GL calls of one context that draw points while recording them (transform feedback)."""

    def __init__(self, gl: dict[str, Any], multi_draw: bool) -> None:
        self._gl = gl
        #: whether ``glMultiDrawArraysIndirect`` is there (GL 4.3)
        self.multi_draw = multi_draw

    @classmethod
    def of(cls, ctx: moderngl.Context) -> Feedback | None:
        """The context's calls, or None where it lacks them (below GL 3.0, or its loader is unknown)."""
        if ctx.version_code < 300:
            return None
        load = _loader(ctx)
        if load is None:
            return None
        gl: dict[str, Any] = {}
        for name, args in _PROTOS.items():
            address = load(name)
            if address:
                gl[name] = ctypes.CFUNCTYPE(None, *args)(address)
            elif name != "glMultiDrawArraysIndirect":
                return None
        return cls(gl, "glMultiDrawArraysIndirect" in gl and ctx.version_code >= 430)

    def record(self, program: Any, vao: Any, buffer: moderngl.Buffer, nbytes: int,
               ranges: Sequence[tuple[int, int]] = (), indirect: moderngl.Buffer | None = None,
               draws: int = 0, elements: int = 0) -> None:
        """Draw points of ``vao`` with ``program`` — the (first, count) ``ranges``, then ``draws`` commands of
        ``indirect``, then the first ``elements`` indices of its (32-bit) index buffer — and record them, in draw
        order, into the first ``nbytes`` of ``buffer`` (the program's transform feedback varyings, interleaved).
        The draws rasterise as usual, into the bound framebuffer with the context's state. Points beyond
        ``nbytes`` are drawn but not recorded."""
        gl = self._gl
        gl["glUseProgram"](program.glo)
        gl["glBindVertexArray"](vao.glo)
        gl["glBindBufferRange"](_GL_TRANSFORM_FEEDBACK_BUFFER, 0, buffer.glo, 0, nbytes)
        gl["glBeginTransformFeedback"](_GL_POINTS)
        try:
            for first, count in ranges:
                gl["glDrawArrays"](_GL_POINTS, first, count)
            if indirect is not None and draws > 0:
                gl["glBindBuffer"](_GL_DRAW_INDIRECT_BUFFER, indirect.glo)
                gl["glMultiDrawArraysIndirect"](_GL_POINTS, None, draws, _INDIRECT_STRIDE)
            if elements > 0:
                gl["glDrawElements"](_GL_POINTS, elements, _GL_UNSIGNED_INT, None)
        finally:
            gl["glEndTransformFeedback"]()

    def replay(self, vao: Any, count: int) -> None:
        """Draw the first ``count`` points of ``vao`` — a vertex array over a buffer :meth:`record` filled."""
        if count > 0:
            vao.render(moderngl.POINTS, vertices=count)
