"""``spacesim bench``'s wide projections: a 2048×1024 equirectangular frame against the frames it is made of.

Measured round-robin in the same process, over the Hipparcos sky (camera at the Sun, looking at Orion), each
frame read back (so the time includes the GL's work; on llvmpipe the "GPU" is the same CPU cores):

* ``equirect``: a 2048×1024 equirectangular frame — six faces of the default size
  (:func:`spacesim.render.projected.default_face_px`) and the resampling pass;
* ``equirect_faces1024``: the same with six 1024² faces;
* ``six_faces_1024``: six 1024² perspective frames of 90° (the faces alone, each read back);
* ``perspective``: one 2048×1024 perspective frame at 60°;
* ``resample_only``: the resampling pass alone (the faces as last drawn).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

__all__ = ["SIZE", "projection_benchmarks"]

SIZE = (2048, 1024)
CASES = ("equirect", "equirect_faces1024", "six_faces_1024", "perspective", "resample_only")


def projection_benchmarks(ctx: Any, quick: bool) -> dict[str, Any]:
    """Median and p95 frame ms of each case, and the ratios of the medians."""
    from spacesim.bench.report import summarize
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.render.projected import FaceCamera, WideRenderer
    from spacesim.render.starfield import RenderSettings
    from spacesim.seed.camera import QuaternionCamera, look_orientation
    from spacesim.sky.stars import load_field

    frames = 1 if quick else 9
    field = load_field("hipparcos")
    settings = RenderSettings()
    camera = QuaternionCamera(orientation=look_orientation(83.8, -1.0, 0.0))
    equi = WideRenderer(SIZE, settings, "equirectangular", 360.0, ctx=ctx)
    equi_big = WideRenderer(SIZE, settings, "equirectangular", 360.0, ctx=ctx, face_px=1024)
    faces = HeadlessRenderer((1024, 1024), RenderSettings(fov_deg=90.0), ctx=ctx)
    persp = HeadlessRenderer(SIZE, settings, ctx=ctx)
    renderers = (equi, equi_big, faces, persp)
    try:
        for r in renderers:
            r.set_stars(field)

        def six() -> None:
            for f in range(6):
                faces.render(FaceCamera(camera, f))

        def resample_only() -> None:
            equi.render(camera, draw_faces=False)

        runs: dict[str, Callable[[], object]] = {
            "equirect": lambda: equi.render(camera),
            "equirect_faces1024": lambda: equi_big.render(camera),
            "six_faces_1024": six,
            "perspective": lambda: persp.render(camera),
            "resample_only": resample_only,
        }
        for fn in runs.values():  # warm-up: shaders compiled, buffers touched
            fn()
        times: dict[str, list[float]] = {k: [] for k in runs}
        for _ in range(frames):
            for name, fn in runs.items():
                t = time.perf_counter()
                fn()
                times[name].append(1e3 * (time.perf_counter() - t))
        out: dict[str, Any] = {"size": list(SIZE), "frames": frames, "face_px": equi.resampler.face_px,
                               "taps": equi.resampler.taps}
        for k, v in times.items():
            out[f"{k}_ms"] = summarize(v)
        med = {k: out[f"{k}_ms"]["median"] for k in runs}
        out["equirect_vs_six_faces_1024"] = round(med["equirect"] / med["six_faces_1024"], 3)
        out["equirect_vs_perspective"] = round(med["equirect"] / med["perspective"], 3)
        out["equirect_faces1024_vs_six_faces_1024"] = round(med["equirect_faces1024"] / med["six_faces_1024"], 3)
        return out
    finally:
        for r in renderers:
            r.release()
