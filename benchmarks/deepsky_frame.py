#!/usr/bin/env python3
"""Frame time with the deep-sky objects on against off, in the same process and the same rounds.

One StarRenderer over the Hipparcos sky at 1280×720; per view, frames alternate between the renderer
with the :class:`~spacesim.render.deepsky.DeepSkyLayer` attached and without it (detached from the
renderer's footprint passes), each timed to ``ctx.finish()``; the medians and their ratio are printed.
The camera is still (the layer re-computes its quads only when the camera moves or the exposure
changes), as in the galaxy's benchmark.

Run: ``python benchmarks/deepsky_frame.py [--rounds 30] [--size 1280x720]``
"""
from __future__ import annotations

import argparse
import statistics
import time


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--size", default="1280x720")
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))

    from spacesim.core.vocabulary import RenderSettings
    from spacesim.gpu.context import create_context
    from spacesim.render.deepsky import DeepSkyLayer
    from spacesim.render.starfield import StarRenderer
    from spacesim.seed.camera import camera_for, look_orientation
    from spacesim.sky.stars import load_hipparcos_field

    ctx = create_context()
    field = load_hipparcos_field()
    views = {"Orion, 60°": (83.8, -5.4, 60.0), "M31, 6°": (10.68, 41.27, 6.0),
             "Virgo cluster, 20°": (187.0, 12.5, 20.0)}
    print(f"{w}x{h}, {a.rounds} interleaved rounds, median ms (deep sky on / off)")
    for name, (ra, dec, fov) in views.items():
        r = StarRenderer(ctx, (w, h), RenderSettings(fov_deg=fov))
        r.set_stars(field)
        layer = DeepSkyLayer(r)
        tex = ctx.texture((w, h), 4)
        fbo = ctx.framebuffer(color_attachments=[tex])
        cam = camera_for("quaternion", (0.0, 0.0, 0.0), look_orientation(ra, dec))
        times: dict[bool, list[float]] = {True: [], False: []}
        for k in range(a.rounds + 3):
            for on in (True, False):
                if on and layer not in r.footprint_passes:
                    r.footprint_passes.append(layer)
                if not on and layer in r.footprint_passes:
                    r.footprint_passes.remove(layer)
                t0 = time.perf_counter()
                r.render(cam, fbo)
                ctx.finish()
                if k >= 3:  # warm-up rounds not counted
                    times[on].append(1e3 * (time.perf_counter() - t0))
        on_ms, off_ms = statistics.median(times[True]), statistics.median(times[False])
        r.footprint_passes[:] = [layer]
        print(f"{name:20s} on {on_ms:7.2f}  off {off_ms:7.2f}  ratio {on_ms / off_ms:5.3f}  "
              f"(glows drawn {layer.drawn}, tone {r.last_tone})")
        fbo.release()
        tex.release()
        layer.release()
        r.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
