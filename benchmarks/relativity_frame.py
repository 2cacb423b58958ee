"""Frame time of the relativistic view against the view at rest, interleaved in one run.

    .venv/bin/python benchmarks/relativity_frame.py [--frames N] [--size WxH] [--galaxy] [--json]

The Hipparcos sky at 1280×720 from the Sun looking toward Orion, the camera turning 0.2° a frame; each frame
is drawn at rest (``velocity = None``, the relativistic code skipped) and then with the observer moving
along the view at each β, alternating frame by frame (rest, β₁, rest, β₂, …), so the machine's load
of the moment is shared by both. Reported per β: the median frame time (``render()`` + ``ctx.finish()``) at
rest and moving, the median of the per-frame ratios moving/rest (each ratio between neighbours in time),
and how many stars the culling let through (``--no-cull``: all of them, both frames: what the shader itself
costs). Medians over N frames after 5 warm-up frames.
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from spacesim.render.offscreen import HeadlessRenderer
from spacesim.render.starfield import RenderSettings
from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.sky.stars import load_field

BETAS = (0.1, 0.5, 0.9, 0.99)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--galaxy", action="store_true", help="with the Milky Way's diffuse light and stars")
    ap.add_argument("--no-cull", action="store_true",
                    help="every star drawn in both frames (the shader's own cost, the same stars)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.lower().split("x"))
    field = load_field("hipparcos")
    cam = QuaternionCamera(orientation=look_orientation(83.8, -1.2))
    times: dict[str, list[float]] = {"rest": []} | {f"{b:g}": [] for b in BETAS}
    ratios: dict[str, list[float]] = {f"{b:g}": [] for b in BETAS}
    drawn: dict[str, list[int]] = {k: [] for k in times}
    with HeadlessRenderer((w, h), RenderSettings()) as r:
        r.set_stars(field)
        layer = None
        if args.galaxy:
            from spacesim.render.galaxy import GalaxyLayer

            layer = GalaxyLayer(r.renderer, seed=1, fade=False)
        sr = r.renderer
        sr.culling = not args.no_cull

        def frame(beta: float | None) -> float:
            sr.velocity = None if beta is None else beta * cam.forward
            t0 = time.perf_counter()
            r.render(cam)
            r.ctx.finish()
            return time.perf_counter() - t0

        for k in range(5 + args.frames):
            cam.rotate(1, np.radians(0.2))
            for b in BETAS:
                t_rest = frame(None)
                n_rest = sr._drawn_stars
                t_move = frame(b)
                if k >= 5:
                    times["rest"].append(t_rest)
                    drawn["rest"].append(n_rest)
                    times[f"{b:g}"].append(t_move)
                    drawn[f"{b:g}"].append(sr._drawn_stars)
                    ratios[f"{b:g}"].append(t_move / t_rest)
        if layer is not None:
            layer.release()
    out = {
        "size": [w, h], "frames": args.frames, "galaxy": args.galaxy, "culling": not args.no_cull,
        "rest_ms": 1e3 * statistics.median(times["rest"]),
        "rest_stars": int(statistics.median(drawn["rest"])),
        "moving": {key: {"ms": 1e3 * statistics.median(times[key]), "ratio": statistics.median(ratios[key]),
                         "stars": int(statistics.median(drawn[key]))} for key in ratios},
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{w}x{h}{' with the galaxy' if args.galaxy else ''}{', every star drawn' if args.no_cull else ''}, "
              f"median of {args.frames} interleaved frames")
        print(f"  at rest      {out['rest_ms']:7.2f} ms   {out['rest_stars']:7d} stars drawn")
        for key, m in out["moving"].items():
            print(f"  β = {key:<6}   {m['ms']:7.2f} ms   {m['stars']:7d} stars drawn   "
                  f"×{m['ratio']:.2f} (median ratio)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
