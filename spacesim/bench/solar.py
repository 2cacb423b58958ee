"""``spacesim bench``'s Solar System: fly's default start (near the Earth, the Earth's disc in view, at a fixed
date) drawn through the real frame loop, against the same pose and sky without the Solar System.

Both flights run in the same process on one GL context, their frames interleaved (solar, stars, solar, …), each
frame finished (``ctx.finish()``) before the clock stops, so the figure is the frame's full cost on this machine's
GL. The ratio of the medians is the figure the target is set on (docs/design.md, Performance); the same frames'
process CPU times (every thread's) are reported beside it, steadier on a loaded machine. Where the difference
goes is timed apart, on more frames after those (:func:`pass_times`): the bodies' pass and each flight's tone
map, each finished before and after it, and the body layer's own main-thread time (its Python and GL calls).
"""
from __future__ import annotations

import statistics
import time
from typing import Any

__all__ = ["DATE", "SIZE", "interleaved_frames", "pass_times", "solar_benchmarks"]

SIZE = (1280, 720)
#: a fixed date, so that the scene (the Earth's phase, the Moon's place) is the same in every run
DATE = "2026-12-17T00:00:00Z"


def interleaved_frames(a: Any, b: Any, frames: int, warmup: int = 2,
                       cpu: tuple[list[float], list[float]] | None = None) -> tuple[list[float], list[float]]:
    """Frame times (ms) of two ``FlyApp`` flights on headless windows of one GL context, their frames
    alternating (a, b, a, …), each frame finished before and after its timing (60 frames a second of fake
    time); the first ``warmup`` frames of each are not kept. ``cpu``: two lists that get the same frames'
    process CPU times (ms: every thread's, llvmpipe's rasteriser threads too — steadier than the wall clock
    on a loaded machine)."""
    ctx = a.window.ctx
    times: tuple[list[float], list[float]] = ([], [])
    for i in range(2 * (frames + warmup)):
        app = a if i % 2 == 0 else b
        app.window.advance(1.0 / 60.0)
        ctx.finish()
        t, c = time.perf_counter(), time.process_time()
        app.frame()
        ctx.finish()
        if i >= 2 * warmup:
            times[i % 2].append(1000.0 * (time.perf_counter() - t))
            if cpu is not None:
                cpu[i % 2].append(1000.0 * (time.process_time() - c))
    return times


def pass_times(a: Any, b: Any, frames: int, main: list[float] | None = None) -> dict[str, float]:
    """Median ms of the passes that differ between the flight with the Solar System (``a``) and the one without
    (``b``), over ``frames`` more frames of each (interleaved, 60 a second of fake time), each pass finished
    before and after it, so that it is timed alone: ``bodies`` (``a``'s bodies drawn into its stars' linear
    buffer: the discs' ray cast, their glare, the points), ``tone_solar`` and ``tone_stars`` (each flight's
    tone map; ``a``'s also tone-maps the rectangles the bodies lit, and adds the nearest disc's glare round
    its ray cast there: ``BodyLayer.tone_overlay``). Finishing in between adds a little to each frame, so
    these add up to more than the frame's difference. ``main``: a list that gets, for each of ``a``'s frames,
    the main thread's CPU ms in the body layer's own calls (``star_cover``, ``draw_into``, ``tone_overlay``:
    its Python and the GL calls it makes, not the rasteriser threads' shading)."""
    ctx = a.window.ctx
    times: dict[str, list[float]] = {"bodies": [], "tone_solar": [], "tone_stars": []}
    own = [0.0]  # the body layer's main-thread ms in the frame being drawn

    def timed(fn: Any, key: str | None, layer: bool) -> Any:
        def run(*args: Any, **kwargs: Any) -> Any:
            if key is not None:
                ctx.finish()
            t, m = time.perf_counter(), time.thread_time()
            try:
                return fn(*args, **kwargs)
            finally:
                if layer:
                    own[0] += 1000.0 * (time.thread_time() - m)
                if key is not None:
                    ctx.finish()
                    times[key].append(1000.0 * (time.perf_counter() - t))
        return run

    wrapped: list[tuple[Any, str, str | None]] = [(a.renderer, "_tone_map", "tone_solar"),
                                                  (b.renderer, "_tone_map", "tone_stars")]
    if a.layers.bodies is not None:
        wrapped += [(a.layers.bodies, "draw_into", "bodies"), (a.layers.bodies, "star_cover", None),
                    (a.layers.bodies, "tone_overlay", None)]
    for obj, name, key in wrapped:  # on the instances, taken off again below
        setattr(obj, name, timed(getattr(obj, name), key, obj is a.layers.bodies))
    try:
        for i in range(2 * frames):
            app = a if i % 2 == 0 else b
            app.window.advance(1.0 / 60.0)
            own[0] = 0.0
            app.frame()
            ctx.finish()
            if app is a and main is not None:
                main.append(own[0])
    finally:
        for obj, name, _ in wrapped:
            delattr(obj, name)
    return {k: round(statistics.median(v), 3) for k, v in times.items() if v}


def solar_benchmarks(ctx: Any, quick: bool) -> dict[str, Any]:
    """Median and p95 frame ms with and without the Solar System, the ratio of the medians (of wall time, the
    target's figure, and of process CPU time), the passes that differ timed alone (:func:`pass_times`) and the
    body layer's own main-thread ms a frame (``layer_main_ms``)."""
    from spacesim.app.config import Config
    from spacesim.app.fly import FlyApp
    from spacesim.app.session import START_LOOK, SessionOptions, build_session, start_near_earth
    from spacesim.bench.report import ratio, summarize
    from spacesim.seed.quaternion import Quaternion
    from spacesim.sky.stars import load_field
    from spacesim.window.headless import HeadlessWindow

    frames = 6 if quick else 40
    field = load_field("hipparcos")
    solar = start_near_earth(build_session(SessionOptions(date=DATE), Config(), default_look=START_LOOK,
                                           field=field))
    wa, wb = HeadlessWindow(SIZE, ctx=ctx), HeadlessWindow(SIZE, ctx=ctx)
    a = FlyApp(wa, solar)
    try:
        q = Quaternion.from_matrix(a.sim.camera.orientation_matrix())
        pose = SessionOptions(position=tuple(a.sim.camera.position.tolist()), orientation=(q.a, q.b, q.c, q.d))
        stars = build_session(pose, Config(), field=field)
        b = FlyApp(wb, stars)
        try:
            cpu: tuple[list[float], list[float]] = ([], [])
            solar_ms, stars_ms = interleaved_frames(a, b, frames, cpu=cpu)
            main: list[float] = []
            passes = pass_times(a, b, frames, main)
            drawn = sorted(a.layers.bodies.drawn) if a.layers.bodies is not None else []
        finally:
            b.release()
    finally:
        a.release()
        wa.destroy()
        wb.destroy()
    return {"scene": "earth", "date": DATE, "size": list(SIZE), "frames": frames,
            "solar_ms": summarize(solar_ms), "stars_ms": summarize(stars_ms),
            "solar_vs_stars": ratio(statistics.median(solar_ms), statistics.median(stars_ms)),
            "solar_cpu_ms": summarize(cpu[0]), "stars_cpu_ms": summarize(cpu[1]),
            "solar_vs_stars_cpu": ratio(statistics.median(cpu[0]), statistics.median(cpu[1])),
            "bodies_drawn": drawn, "passes_ms": passes,
            "layer_main_ms": round(statistics.median(main), 3) if main else None}
