"""Cost of the sky marks per frame (spacesim.render.marks.SkyMarks.draw): CPU time in Python/numpy and the
frame's wall time with and without each mark, on the Hipparcos sky at 1280x720 looking at Orion.

    .venv/bin/python benchmarks/bench_marks.py [--frames N] [--json]

CPU time is ``time.thread_time`` around ``draw`` (this thread only, llvmpipe's own threads excluded;
it includes building the vertices and the Python side of the GL calls, not the GPU work); the frame wall
time is render + marks + ``ctx.finish()``. Medians of N
frames after 5 warm-up frames; the camera turns by 0.2° a frame (``all straight``: flies forward 0.01 pc
a frame without turning, so the grid and boundary vertices, which depend on the rotation only, are
reused).
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from spacesim.render.marks import MarkToggles, SkyMarks
from spacesim.render.offscreen import HeadlessRenderer
from spacesim.render.starfield import RenderSettings
from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.sky import catalog, stars

CASES = {
    "none": MarkToggles(),
    "labels": MarkToggles(labels=True),
    "lines": MarkToggles(lines=True),
    "names": MarkToggles(names=True),
    "boundaries": MarkToggles(boundaries=True),
    "grid": MarkToggles(grid=True),
    "all": MarkToggles(labels=True, lines=True, names=True, boundaries=True, grid=True, crosshair=True),
    "all straight": MarkToggles(labels=True, lines=True, names=True, boundaries=True, grid=True, crosshair=True),
}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    field = stars.load_hipparcos_field()
    size = (1280, 720)
    out: dict[str, dict[str, float]] = {}
    with HeadlessRenderer(size, RenderSettings(fov_deg=60.0)) as r:
        r.set_stars(field)
        marks = SkyMarks(r.ctx, field, catalog.star_names())
        try:
            for name, toggles in CASES.items():
                marks.toggles = toggles
                cam = QuaternionCamera(orientation=look_orientation(83.8, 3.0))
                cpu, wall = [], []
                straight = name.endswith("straight")
                for i in range(args.frames + 5):
                    if straight:
                        cam.move(2, -0.01)  # flying forward without turning
                    else:
                        cam.rotate(1, 0.0035)
                    t0 = time.perf_counter()
                    r.renderer.render(cam, r._target.fbo)  # type: ignore[union-attr]
                    c0 = time.thread_time()
                    marks.draw_marks(cam, r._target.fbo, 60.0)  # type: ignore[union-attr, arg-type]
                    c1 = time.thread_time()
                    r.ctx.finish()
                    t1 = time.perf_counter()
                    if i >= 5:
                        cpu.append((c1 - c0) * 1e6)
                        wall.append((t1 - t0) * 1e3)
                out[name] = {"draw_cpu_us_median": round(statistics.median(cpu), 1),
                             "frame_ms_median": round(statistics.median(wall), 2),
                             "labels": len(marks.last.labels)}
        finally:
            marks.release()
    if args.json:
        print(json.dumps(out))
    else:
        base = out["none"]["frame_ms_median"]
        for name, v in out.items():
            print(f"{name:12s} draw CPU {v['draw_cpu_us_median']:8.1f} µs   frame {v['frame_ms_median']:7.2f} ms "
                  f"(x{v['frame_ms_median'] / base:.2f})   labels {v['labels']}")


if __name__ == "__main__":
    main()
