"""Frame time with the Solar System drawn, beside the star-only frame, in the same run (interleaved
frames, so the shared machine's load falls on both alike): the real sky at 1280×720 from the Earth's
centre on 2026-12-16, looking at Jupiter (its moons in view) with a 60° and a 1° field.

    PYTHONPATH=. python benchmarks/solar_frame.py [--frames 40] [--json]
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from spacesim.gpu.context import create_context
from spacesim.render.bodies import BodyLayer
from spacesim.render.layer import Frame
from spacesim.render.starfield import StarRenderer
from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.sky.stars import load_field
from spacesim.solar.clock import parse_date, utc_to_tt
from spacesim.solar.ephemeris import ephemeris
from spacesim.solar.observe import observe


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=40)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    ctx = create_context()
    size = (1280, 720)
    stars = StarRenderer(ctx, size)
    stars.set_stars(load_field("hipparcos"))
    rbo = ctx.renderbuffer(size, 4)
    fbo = ctx.framebuffer(color_attachments=[rbo])
    jd = utc_to_tt(parse_date("2026-12-16"))
    earth = ephemeris().world_pc(jd)[ephemeris().index["Earth"]]
    jup = observe("Jupiter", jd, earth)
    cam = QuaternionCamera(tuple(earth), look_orientation(jup.ra_deg, jup.dec_deg, 0.0))
    bodies = BodyLayer(stars, jd)
    out: dict[str, object] = {}
    for fov in (60.0, 1.0):
        frame = Frame(cam, size, fov, 0.0, jd_tt=jd)
        times: dict[str, list[float]] = {"stars": [], "solar": []}
        for i in range(2 * args.frames + 2):
            solar = i % 2 == 1
            if solar and bodies not in stars.local_passes:
                stars.local_passes.append(bodies)
            if not solar and bodies in stars.local_passes:
                stars.local_passes.remove(bodies)
            t = time.perf_counter()
            bodies.prepare(frame)
            stars.prepare(frame)
            stars.render(cam, fbo, frame.stops)
            ctx.finish()
            if i >= 2:
                times["solar" if solar else "stars"].append(time.perf_counter() - t)
        a = statistics.median(times["stars"]) * 1e3
        b = statistics.median(times["solar"]) * 1e3
        out[f"fov{fov:g}"] = {"stars_ms": round(a, 3), "solar_ms": round(b, 3), "ratio": round(b / a, 3)}
    bodies.release()
    stars.release()
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(k, v)


if __name__ == "__main__":
    main()
