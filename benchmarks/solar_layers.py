"""Where `spacesim bench`'s Solar System frame and its star-only frame differ, layer by layer: three flights on one
GL context, their frames interleaved — the Solar System (fly's start near the Earth, 1280×720, the Milky Way and
the deep sky), the star-only flight at the same pose, and the Solar System's flight with its bodies taken out of
the star renderer's light passes (what the flight's own date, clock, orbits and labels cost without the bodies) —
each layer's draw (and the simulation's tick) finished before and after it; medians of wall and process CPU ms,
and the eye's adaptation (its stops) at the first and the last frame, which the flights share.

    PYTHONPATH=. python benchmarks/solar_layers.py [--frames 120] [--skip 20]
"""
from __future__ import annotations

import argparse
import collections
import statistics
import time
from typing import Any


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=120)
    p.add_argument("--skip", type=int, default=20, help="frames of each flight not kept (the first ones)")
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

    def solar_flight() -> Any:
        return start_near_earth(build_session(SessionOptions(date=DATE), Config(), default_look=START_LOOK,
                                              field=field))

    windows = [HeadlessWindow(SIZE, ctx=ctx) for _ in range(3)]
    solar = FlyApp(windows[0], solar_flight())
    q = Quaternion.from_matrix(solar.sim.camera.orientation_matrix())
    pose = SessionOptions(position=tuple(solar.sim.camera.position.tolist()), orientation=(q.a, q.b, q.c, q.d))
    stars = FlyApp(windows[1], build_session(pose, Config(), field=field))
    bare = FlyApp(windows[2], solar_flight())
    assert bare.layers.bodies is not None
    bare.renderer.local_passes.remove(bare.layers.bodies)
    apps = {"solar": solar, "stars": stars, "solar, no bodies": bare}
    times: dict[str, dict[str, list[tuple[float, float]]]] = {k: collections.defaultdict(list) for k in apps}

    def wrap(key: str, obj: Any, attr: str, label: str) -> None:
        fn = getattr(obj, attr)

        def run(*a: Any, **kw: Any) -> Any:
            ctx.finish()
            t, c = time.perf_counter(), time.process_time()
            try:
                return fn(*a, **kw)
            finally:
                ctx.finish()
                times[key][label].append((1000.0 * (time.perf_counter() - t), 1000.0 * (time.process_time() - c)))
        setattr(obj, attr, run)

    for key, app in apps.items():
        for layer in app.layers.stack.layers:
            wrap(key, layer, "draw", type(layer).__name__)
        wrap(key, app.sim, "tick", "tick")
        wrap(key, app, "frame", "frame")
    stops: dict[str, list[float]] = {k: [] for k in apps}
    for _ in range(args.frames):
        for (key, app), window in zip(apps.items(), windows, strict=True):
            window.advance(1.0 / 60.0)
            app.frame()
            ctx.finish()
            stops[key].append(float(app.renderer.frame_stops))
    skip = args.skip
    for key in apps:
        parts = ", ".join(f"{label} {statistics.median(w for w, _ in v[skip:]):.2f}/"
                          f"{statistics.median(c for _, c in v[skip:]):.2f}" for label, v in times[key].items())
        print(f"{key}: stops {stops[key][0]:.3f} .. {stops[key][-1]:.3f}; ms wall/CPU: {parts}")
    for app in apps.values():
        app.release()
    for window in windows:
        window.destroy()


if __name__ == "__main__":
    main()
