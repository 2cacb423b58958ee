"""An A/B of one of the body layer's switches (``cut_glare``, ``terms_out``, ``glare_in_tone``, ``split_glare``, …)
at ``spacesim bench``'s Solar System scene (fly's start near the Earth, 1280×720, the Milky Way and the deep
sky): in one process, frames with the switch on, the star-only frame and frames with it off interleaved, each
finished before and after; the medians of wall time and of the process's CPU time (all threads: llvmpipe's
rasteriser threads too, which a loaded machine disturbs less than the wall clock), and, timed apart on more
frames (each pass finished before and after it), the bodies' pass and the tone map with the switch on and off.

    PYTHONPATH=. python benchmarks/solar_switch.py cut_glare [--frames 40]

A switch read when a texture or program is made (``night_in_alpha``) needs a process of its own per setting.
"""
from __future__ import annotations

import argparse
import statistics
import time
from typing import Any


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("switch", help="a boolean attribute of BodyLayer")
    p.add_argument("--frames", type=int, default=40)
    args = p.parse_args()
    from spacesim.app.config import Config
    from spacesim.app.fly import FlyApp
    from spacesim.app.session import START_LOOK, SessionOptions, build_session, start_near_earth
    from spacesim.bench.solar import DATE, SIZE
    from spacesim.gpu.context import create_context
    from spacesim.seed.quaternion import Quaternion
    from spacesim.sky.stars import load_field
    from spacesim.window.headless import HeadlessWindow

    ctx = create_context()
    field = load_field("hipparcos")
    solar = start_near_earth(build_session(SessionOptions(date=DATE), Config(), default_look=START_LOOK,
                                           field=field))
    wa, wb = HeadlessWindow(SIZE, ctx=ctx), HeadlessWindow(SIZE, ctx=ctx)
    a = FlyApp(wa, solar)
    q = Quaternion.from_matrix(a.sim.camera.orientation_matrix())
    pose = SessionOptions(position=tuple(a.sim.camera.position.tolist()), orientation=(q.a, q.b, q.c, q.d))
    b = FlyApp(wb, build_session(pose, Config(), field=field))
    layer = a.layers.bodies
    assert layer is not None
    if not isinstance(getattr(layer, args.switch, None), bool):
        raise SystemExit(f"BodyLayer has no switch {args.switch!r}")
    wall: dict[str, list[float]] = {"on": [], "stars": [], "off": []}
    cpu: dict[str, list[float]] = {"on": [], "stars": [], "off": []}
    for i in range(3 * (args.frames + 2)):
        kind = ("on", "stars", "off")[i % 3]
        app = b if kind == "stars" else a
        if kind != "stars":
            setattr(layer, args.switch, kind == "on")
        app.window.advance(1.0 / 60.0)
        ctx.finish()
        t, c = time.perf_counter(), time.process_time()
        app.frame()
        ctx.finish()
        if i >= 6:
            wall[kind].append(1000.0 * (time.perf_counter() - t))
            cpu[kind].append(1000.0 * (time.process_time() - c))
    for name, times in (("wall", wall), ("cpu", cpu)):
        m = {k: statistics.median(v) for k, v in times.items()}
        print(f"{name:5s} ms: on {m['on']:.2f}  off {m['off']:.2f}  stars {m['stars']:.2f}   "
              f"on/stars {m['on'] / m['stars']:.3f}  off/stars {m['off'] / m['stars']:.3f}")
    passes: dict[tuple[str, bool], list[tuple[float, float]]] = {}
    state = [True]

    def timed(obj: Any, attr: str, key: str) -> None:
        fn = getattr(obj, attr)

        def run(*x: Any, **kw: Any) -> Any:
            ctx.finish()
            t, c = time.perf_counter(), time.process_time()
            try:
                return fn(*x, **kw)
            finally:
                ctx.finish()
                passes.setdefault((key, state[0]), []).append(
                    (1000.0 * (time.perf_counter() - t), 1000.0 * (time.process_time() - c)))
        setattr(obj, attr, run)

    timed(a.renderer, "_tone_map", "tone map")
    timed(layer, "draw_into", "bodies")
    for i in range(2 * args.frames):
        state[0] = i % 2 == 0
        setattr(layer, args.switch, state[0])
        wa.advance(1.0 / 60.0)
        a.frame()
    for (key, on), v in sorted(passes.items()):
        print(f"{key:9s} {'on ' if on else 'off'}: wall {statistics.median(x[0] for x in v):.3f}  "
              f"cpu {statistics.median(x[1] for x in v):.3f} ms")
    b.release()
    a.release()


if __name__ == "__main__":
    main()
