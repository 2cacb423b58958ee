"""The yardsticks of ``spacesim bench``: the minimal star pipelines our frame is measured against.

Two pipelines draw the same unit-sphere stars with nothing but what a star renderer cannot do without:
``bare`` (one white 2 px point per star) and ``psf`` (an HDR point-spread sprite per star, additive, then
one tone-map pass). :class:`Floor` runs them on the bench's context, frame by frame beside ours;
:data:`BARE_FLOOR_PROGRAM` is the bare pipeline as a whole program (import, EGL context, one draw, PNG),
the yardstick of a ``spacesim shot`` start. The shaders are written out here, so an installed
``spacesim bench`` measures against exactly the same floor as a checkout.
"""
from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["BARE_FLOOR_PROGRAM", "FLOOR_SHADERS", "FLOOR_SOURCE", "Floor", "floor_stars"]

#: What the report names as its yardstick.
FLOOR_SOURCE = "the minimal star pipeline built into spacesim"

BARE_VS = """#version 330
in vec3 p;
void main() { gl_Position = vec4(p.xy / max(1e-3, -p.z), 0.5, 1.0); gl_PointSize = 2.0; }"""
BARE_FS = """#version 330
out vec4 f;
void main() { f = vec4(1.0); }"""
PSF_VS = """#version 330
in vec3 p; in float m; in vec3 col;
out float peak; out vec3 c; out float size;
void main() {
    gl_Position = vec4(p.xy / max(1e-3, -p.z), 0.5, 1.0);
    float e = 10.0 * pow(10.0, -0.4 * m);
    peak = e; c = col;
    size = clamp(3.0 + 2.0 * log(1.0 + e), 3.0, 15.0);
    gl_PointSize = size;
}"""
PSF_FS = """#version 330
in float peak; in vec3 c; in float size; out vec4 f;
void main() {
    float r = length(gl_PointCoord - 0.5) * size;
    float core = peak * max(0.0, 1.0 - r / 1.5);
    float glow = min(peak, pow(0.1 / (r + 0.1), 2.5) * peak);
    f = vec4(c * (core + glow), 1.0);
}"""
TONE_VS = """#version 330
out vec2 uv;
void main() { vec2 v = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2); uv = v; gl_Position = vec4(v * 2.0 - 1.0, 0.0, 1.0); }"""  # noqa: E501
TONE_FS = """#version 330
uniform sampler2D hdr; in vec2 uv; out vec4 f;
void main() { vec3 c = 1.0 - exp(-texture(hdr, uv).rgb); f = vec4(pow(c, vec3(1.0 / 2.2)), 1.0); }"""

FLOOR_SHADERS = {
    "BARE_VS": BARE_VS, "BARE_FS": BARE_FS, "PSF_VS": PSF_VS, "PSF_FS": PSF_FS,
    "TONE_VS": TONE_VS, "TONE_FS": TONE_FS,
}


def floor_stars(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The yardstick's stars, seeded: unit points, faint magnitudes (m ≤ 9), colours."""
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n, 3)).astype("f4")
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    mag = (9 - rng.exponential(1.6, n)).clip(-1.5, 9).astype("f4")
    col = rng.uniform(0.6, 1.0, (n, 3)).astype("f4")
    return pts, mag, col


class Floor:
    """The ``bare`` and ``psf`` pipelines on a given context (one set of targets, any N)."""

    def __init__(self, ctx: Any, size: tuple[int, int]) -> None:
        import moderngl

        self.ctx = ctx
        w, h = size
        self._mgl = moderngl
        self.out_tex = ctx.texture((w, h), 4)
        self.out = ctx.framebuffer(color_attachments=[self.out_tex])
        self.hdr_tex = ctx.texture((w, h), 4, dtype="f2")
        self.hdr = ctx.framebuffer(color_attachments=[self.hdr_tex])
        self.bare = ctx.program(vertex_shader=BARE_VS, fragment_shader=BARE_FS)
        self.psf = ctx.program(vertex_shader=PSF_VS, fragment_shader=PSF_FS)
        self.tone = ctx.program(vertex_shader=TONE_VS, fragment_shader=TONE_FS)
        self.tone_vao = ctx.vertex_array(self.tone, [])
        self._star_objs: list[Any] = []

    def set_stars(self, n: int) -> None:
        self._drop_stars()
        pts, mag, col = floor_stars(n)
        ctx = self.ctx
        bufs = [ctx.buffer(pts), ctx.buffer(mag), ctx.buffer(col)]
        self.vb = ctx.vertex_array(self.bare, [(bufs[0], "3f", "p")])
        self.vp = ctx.vertex_array(
            self.psf, [(bufs[0], "3f", "p"), (bufs[1], "1f", "m"), (bufs[2], "3f", "col")]
        )
        self._star_objs = [self.vb, self.vp, *bufs]

    def _state(self) -> None:
        # our renderer changes GL state between the floor's frames, so the floor sets its own per frame
        mgl = self._mgl
        self.ctx.enable(mgl.PROGRAM_POINT_SIZE | mgl.BLEND)
        self.ctx.blend_func = mgl.ADDITIVE_BLENDING

    def frame_bare(self) -> None:
        self._state()
        self.out.use(); self.out.clear(); self.vb.render(self._mgl.POINTS); self.ctx.finish()  # noqa: E702

    def frame_psf(self) -> None:
        self._state()
        self.hdr.use(); self.hdr.clear(); self.vp.render(self._mgl.POINTS)  # noqa: E702
        self.out.use(); self.hdr_tex.use(0)  # noqa: E702
        self.tone_vao.render(self._mgl.TRIANGLES, vertices=3); self.ctx.finish()  # noqa: E702

    def _drop_stars(self) -> None:
        for o in self._star_objs:
            o.release()
        self._star_objs = []

    def release(self) -> None:
        from spacesim.gpu.objects import release_framebuffer

        self._drop_stars()
        for fbo in (self.out, self.hdr):
            release_framebuffer(self.ctx, fbo)
        for o in (self.tone_vao, self.tone, self.psf, self.bare, self.hdr_tex, self.out_tex):
            o.release()



#: The bare floor as a program: import, EGL context, one bare draw of the given stars, PNG.
BARE_FLOOR_PROGRAM = """
import sys
import moderngl, numpy as np
from PIL import Image
pts = np.load(sys.argv[1])
ctx = moderngl.create_standalone_context(backend="egl")
fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((1280, 720), 4)])
prog = ctx.program(vertex_shader=sys.argv[3], fragment_shader=sys.argv[4])
vao = ctx.vertex_array(prog, [(ctx.buffer(pts), "3f", "p")])
ctx.enable(moderngl.PROGRAM_POINT_SIZE)
fbo.use(); fbo.clear(); vao.render(moderngl.POINTS)
img = np.frombuffer(fbo.read(components=3), dtype=np.uint8).reshape(720, 1280, 3)[::-1]
Image.fromarray(np.ascontiguousarray(img)).save(sys.argv[2])
"""
