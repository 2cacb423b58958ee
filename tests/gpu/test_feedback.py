"""Transform feedback around rasterised draws (spacesim.gpu.feedback): the points drawn are recorded, in draw
order, as the vertex shader wrote them, and drawn into the framebuffer too."""
from __future__ import annotations

from typing import Any

import numpy as np
import pytest

VERT = """#version 330 core
in vec2 pos;
in float size;
void main() { gl_Position = vec4(pos, 0.0, 1.0); gl_PointSize = size; }
"""
FRAG = """#version 330 core
out vec4 frag;
void main() { frag = vec4(1.0); }
"""


@pytest.mark.gl
def test_record_draws_the_points_and_records_their_position_and_size(ctx: Any) -> None:
    from spacesim.gpu.feedback import Feedback
    from spacesim.gpu.objects import release_framebuffer

    fb = Feedback.of(ctx)
    assert fb is not None  # llvmpipe has GL 4.5: transform feedback and the indirect multi-draw
    assert fb.multi_draw
    # window positions (pixels of a 16 × 16 target) and sizes whose squares cover whole pixels, apart
    win = np.array([[4.5, 4.5, 1.0], [12.5, 12.5, 3.0], [5.5, 11.5, 5.0], [14.0, 2.0, 4.0]])
    pts = np.column_stack([win[:, :2] / 8.0 - 1.0, win[:, 2]]).astype(np.float32)
    prog = ctx.program(vertex_shader=VERT, fragment_shader=FRAG, varyings=("gl_Position", "gl_PointSize"))
    vbo = ctx.buffer(pts.tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "2f 1f", "pos", "size")])
    out = ctx.buffer(reserve=20 * 8)
    # (count, instances, first, base instance, pad) × 2: points 3, then 0 and 1
    cmds = ctx.buffer(np.array([[1, 1, 3, 0, 0], [2, 1, 0, 0, 0]], dtype=np.uint32).tobytes())
    rbo = ctx.renderbuffer((16, 16), 4)
    fbo = ctx.framebuffer(color_attachments=[rbo])
    try:
        fbo.use()
        fbo.clear()
        ctx.enable_only(ctx.PROGRAM_POINT_SIZE)
        fb.record(prog, vao, out, 20 * 4, ranges=((2, 1),), indirect=cmds, draws=2)
        got = np.frombuffer(out.read(20 * 4), np.float32).reshape(4, 5)
        order = [2, 3, 0, 1]  # the ranges first, then the indirect commands, each in order
        want = np.column_stack([pts[order, :2], np.zeros(4), np.ones(4), pts[order, 2]])
        assert np.array_equal(got, want)
        img = np.frombuffer(fbo.read(components=1), np.uint8).reshape(16, 16)
        want_img = np.zeros((16, 16), np.uint8)
        for x, y, side in win:  # each point rasterised: the square of its side about its window position
            y0, x0 = int(y - side / 2 + 0.5), int(x - side / 2 + 0.5)
            want_img[y0:y0 + int(side), x0:x0 + int(side)] = 255
        assert int((want_img > 0).sum()) == 1 + 9 + 25 + 16
        assert np.array_equal(img, want_img)
        # a record is drawn again from the buffer it filled
        prog2 = ctx.program(vertex_shader="""#version 330 core
in vec4 clip; in float side;
void main() { gl_Position = clip; gl_PointSize = side; }""", fragment_shader=FRAG)
        vao2 = ctx.vertex_array(prog2, [(out, "4f 1f", "clip", "side")])
        fbo.clear()
        fb.replay(vao2, 4)
        assert np.array_equal(np.frombuffer(fbo.read(components=1), np.uint8).reshape(16, 16), img)
        vao2.release()
        prog2.release()
    finally:
        ctx.enable_only(ctx.NOTHING)
        for o in (vao, vbo, out, cmds, prog):
            o.release()
        release_framebuffer(ctx, fbo)
        rbo.release()
