"""Frame time of the wide projections against the perspective frames they are made of, in one run.

    PYTHONPATH=. python benchmarks/projections.py [--frames N] [--json]

Measured, round-robin over the same Hipparcos sky (camera at the Sun, looking at Orion), each frame read back
(so the time includes the GL's work):

* ``equirect_2048x1024``: a 2048×1024 equirectangular frame (six faces of the default size, the resampling);
* ``equirect_2048x1024_faces1024``: the same with six 1024² faces;
* ``six_faces_1024``: six 1024² perspective frames of 90° (the faces alone, each read back);
* ``perspective_2048x1024``: one 2048×1024 perspective frame at 60°;
* ``resample_only_2048x1024``: the resampling pass alone (faces left as drawn).

Medians and 95th percentiles in milliseconds.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable


def _stats(ms: list[float]) -> dict[str, float]:
    s = sorted(ms)
    return {"median": round(statistics.median(s), 2), "p95": round(s[min(len(s) - 1, int(0.95 * len(s)))], 2),
            "n": len(s)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=9, help="frames of each kind (9)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from spacesim.gpu.context import create_context
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.render.projected import FaceCamera, WideRenderer
    from spacesim.render.starfield import RenderSettings
    from spacesim.seed.camera import QuaternionCamera, look_orientation
    from spacesim.sky.stars import load_hipparcos_field

    ctx = create_context()
    field = load_hipparcos_field()
    settings = RenderSettings()
    camera = QuaternionCamera(orientation=look_orientation(83.8, -1.0, 0.0))

    equi = WideRenderer((2048, 1024), settings, "equirectangular", 360.0, ctx=ctx)
    equi_big = WideRenderer((2048, 1024), settings, "equirectangular", 360.0, ctx=ctx, face_px=1024)
    faces = HeadlessRenderer((1024, 1024), RenderSettings(fov_deg=90.0), ctx=ctx)
    persp = HeadlessRenderer((2048, 1024), settings, ctx=ctx)
    for r in (equi, equi_big, faces, persp):
        r.set_stars(field)

    def six() -> None:
        for f in range(6):
            faces.render(FaceCamera(camera, f))

    def resample_only() -> None:
        target = equi._target  # the resampler into the renderer's own image, faces as last drawn
        assert target is not None and target.fbo is not None
        equi.resampler.render(camera, lambda cam, fbo, fov: None, target.fbo)
        target.read()

    runs: dict[str, Callable[[], object]] = {
        "equirect_2048x1024": lambda: equi.render(camera),
        "equirect_2048x1024_faces1024": lambda: equi_big.render(camera),
        "six_faces_1024": six,
        "perspective_2048x1024": lambda: persp.render(camera),
        "resample_only_2048x1024": resample_only,
    }
    for fn in runs.values():  # warm-up: shaders compiled, buffers touched
        fn()
    times: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(args.frames):
        for name, fn in runs.items():
            t = time.perf_counter()
            fn()
            times[name].append(1e3 * (time.perf_counter() - t))
    out = {
        "renderer": ctx.info.get("GL_RENDERER", "?"),
        "face_px_default": equi.resampler.face_px,
        "taps": equi.resampler.taps,
        "ms": {k: _stats(v) for k, v in times.items()},
    }
    med = {k: v["median"] for k, v in out["ms"].items()}  # type: ignore[attr-defined]
    out["ratios"] = {
        "equirect_vs_six_faces_1024": round(med["equirect_2048x1024"] / med["six_faces_1024"], 3),
        "equirect_vs_perspective": round(med["equirect_2048x1024"] / med["perspective_2048x1024"], 3),
        "equirect_faces1024_vs_six_faces_1024": round(
            med["equirect_2048x1024_faces1024"] / med["six_faces_1024"], 3),
    }
    for r in (equi, equi_big, faces, persp):
        r.release()
    ctx.release()
    if args.json:
        print(json.dumps(out))
    else:
        print(f"renderer: {out['renderer']}; default face {out['face_px_default']} px, {out['taps']}x{out['taps']} "
              "points a pixel")
        for k, v in out["ms"].items():  # type: ignore[attr-defined]
            print(f"  {k:32s} median {v['median']:8.1f} ms   p95 {v['p95']:8.1f} ms   (n={v['n']})")
        for k, v in out["ratios"].items():  # type: ignore[attr-defined]
            print(f"  {k:40s} {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
