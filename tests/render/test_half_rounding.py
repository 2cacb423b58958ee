"""The star pass's half-rounding probe on a context whose last framebuffer was released (a former renderer's)."""
from __future__ import annotations

from typing import Any

from spacesim.render.starfield import half_rounding


def test_the_probe_runs_after_the_bound_framebuffer_was_released(ctx: Any) -> None:
    tex = ctx.texture((4, 4), 4)
    fbo = ctx.framebuffer(color_attachments=[tex])
    fbo.use()
    fbo.release()  # still ctx.fbo, its handle gone
    tex.release()
    first = half_rounding(ctx)
    assert first in ("rtz", "rtne")  # llvmpipe: toward zero
    assert half_rounding(ctx) == first  # and the context is usable again
    assert ctx.error == "GL_NO_ERROR"
