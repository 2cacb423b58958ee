"""Where the Solar System's extra time goes at ``spacesim bench``'s Solar System scene (fly's start near the Earth,
1280×720, the Milky Way and the deep sky): after a few frames, each of the nearest disc's passes drawn again
alone, as the last frame left it (its program's uniforms, its rectangles), the passes interleaved, each repeat
finished before and after — medians of the process's CPU time (all threads: llvmpipe's rasteriser threads
too) per pass:

- ``cast``: the disc's ray cast over its square (body.frag's variant the frame drew with), and the same
  square through that variant compiled without its map (``no map``), its air (``no air``), both (``bare``)
  and, of those, without the glare's term too (``bare, no glare``): what each part of the cast costs;
- ``glare tone``: the tone map of the glare's bands round the square (``BodyLayer.tone_overlay``), and the
  same program over one box round all of them (more pixels, one rectangle);
- ``square tone``: the renderer's tone map of the square (its ``rect`` pass);

then the body layer's own main-thread time a frame (``star_cover``, ``draw_into``, ``tone_overlay``: its Python
and its GL calls) over more frames.

    PYTHONPATH=. python benchmarks/solar_passes.py [--repeats 9]
"""
from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

import moderngl


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=9)
    args = p.parse_args()
    from spacesim.app.config import Config
    from spacesim.app.fly import FlyApp
    from spacesim.app.session import START_LOOK, SessionOptions, build_session, start_near_earth
    from spacesim.bench.solar import DATE, SIZE
    from spacesim.gpu.context import create_context
    from spacesim.window.headless import HeadlessWindow

    ctx = create_context()
    window = HeadlessWindow(SIZE, ctx=ctx)
    app = FlyApp(window, start_near_earth(build_session(SessionOptions(date=DATE), Config(),
                                                        default_look=START_LOOK)))
    for _ in range(4):
        window.advance(1.0 / 60.0)
        app.frame()
    layer, stars = app.layers.bodies, app.renderer
    assert layer is not None and layer._overlay is not None, "fly's start should hand the Earth's glare over"
    vw, vh = layer._viewport
    g = stars.guard_px(SIZE)
    square = layer._rects[-1]
    shared, bands = layer._overlay
    px = [round(0.25 * (r[2] - r[0]) * (r[3] - r[1]) * vw * vh) for r in (square, *bands)]
    print(f"the square {px[0]} px, the glare's {len(bands)} bands {sum(px[1:])} px")
    hdr, target = stars._hdr_fbo, window.framebuffer()
    assert hdr is not None and stars._hdr_tex is not None
    key = next(k for k in layer._variants if ("RESOLVED", 0) not in k)
    u0 = layer._variants[key][2]

    def cast(features: dict[str, int]) -> Callable[[], None]:
        _, vao, u = layer._variant(tuple({**dict(key), **features}.items()))
        for name, uniform in u0.items():  # the frame's values (an array uniform is left as it is)
            if name in u and name not in ("occ", "occ_tint", "inv_proj"):
                u[name].value = uniform.value
        if "inv_proj" in u:
            u["inv_proj"].write(layer._inv_proj)

        def run() -> None:
            hdr.use()
            ctx.enable_only(moderngl.BLEND)
            ctx.blend_func = (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
            u["rect"].value = square
            vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
        return run

    target.viewport = (-g, -g, SIZE[0] + 2 * g, SIZE[1] + 2 * g)  # as the tone map draws into it

    def tone(rects: list[tuple[float, float, float, float]]) -> Callable[[], None]:
        def run() -> None:
            target.use()
            ctx.disable(moderngl.BLEND)
            stars._hdr_tex.use(0)  # type: ignore[union-attr]
            layer._overlay = (shared, rects)
            layer.tone_overlay(ctx, g, False)
        return run

    rp, rvao = stars._tone_pass("rect")

    def square_tone() -> None:
        target.use()
        ctx.disable(moderngl.BLEND)
        stars._hdr_tex.use(0)  # type: ignore[union-attr]
        rp["guard"].value, rp["pad"].value, rp["rect"].value = g, (0.0, 0.0), square
        rvao.render(moderngl.TRIANGLE_STRIP, vertices=4)

    box = [(min(r[0] for r in bands), min(r[1] for r in bands), max(r[2] for r in bands), max(r[3] for r in bands))]
    passes: dict[str, Callable[[], None]] = {
        "cast": cast({}), "cast, no map": cast({"HAS_MAP": 0, "HAS_NIGHT": 0, "NIGHT_IN_SURF": 0}),
        "cast, no air": cast({"HAS_ATMO": 0}),
        "cast, bare": cast({"HAS_MAP": 0, "HAS_NIGHT": 0, "NIGHT_IN_SURF": 0, "HAS_ATMO": 0}),
        "cast, bare, no glare": cast({"HAS_MAP": 0, "HAS_NIGHT": 0, "NIGHT_IN_SURF": 0, "HAS_ATMO": 0, "EMIT": 0}),
        "glare tone (bands)": tone(list(bands)), f"glare tone (one box, {px_box(box[0], vw, vh)} px)": tone(box),
        "square tone": square_tone}
    cpu: dict[str, list[float]] = {k: [] for k in passes}
    for fn in passes.values():  # llvmpipe compiles a program's code on its first draws
        for _ in range(3):
            fn()
    for _ in range(args.repeats):
        for name, fn in passes.items():
            ctx.finish()
            c = time.process_time()
            for _ in range(5):
                fn()
            ctx.finish()
            cpu[name].append(200.0 * (time.process_time() - c))  # ms per draw: 1000 / 5
    layer._overlay = (shared, bands)
    for name, v in cpu.items():
        print(f"{name:34s} {statistics.median(v):6.3f} ms CPU")
    print(f"the body layer's main thread a frame: {main_thread(app, window, ctx):.3f} ms")
    app.release()
    window.destroy()


def px_box(r: tuple[float, float, float, float], vw: float, vh: float) -> int:
    """The pixels of an NDC rectangle of the ``vw`` × ``vh`` buffer."""
    return round(0.25 * (r[2] - r[0]) * (r[3] - r[1]) * vw * vh)


def main_thread(app: Any, window: Any, ctx: Any, frames: int = 40) -> float:
    """The median main-thread CPU ms a frame in the body layer's own calls, over ``frames`` frames."""
    layer = app.layers.bodies
    spent = [0.0]

    def timed(fn: Any) -> Any:
        def run(*a: Any, **k: Any) -> Any:
            t = time.thread_time()
            try:
                return fn(*a, **k)
            finally:
                spent[0] += time.thread_time() - t
        return run

    names = ("star_cover", "draw_into", "tone_overlay")
    for name in names:
        setattr(layer, name, timed(getattr(layer, name)))
    rows = []
    for _ in range(frames):
        spent[0] = 0.0
        window.advance(1.0 / 60.0)
        app.frame()
        ctx.finish()
        rows.append(1000.0 * spent[0])
    for name in names:
        delattr(layer, name)
    return statistics.median(rows)


if __name__ == "__main__":
    main()
