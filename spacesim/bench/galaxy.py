"""``spacesim bench``'s galaxy views: frame time at the Sun, 700 pc out and 30 kpc above, at 1280×720.

Each view draws the Hipparcos catalogue plus the galaxy layer (diffuse light + procedural stars) from a
fixed pose; the baseline is the Hipparcos frame (the catalogue alone, camera at the Sun, every star drawn:
culling off) measured in the same process, in the same rounds, so the ratio holds on a noisy machine; the
ratio to the culled Hipparcos frame is reported beside it. The sky maps come from the
cache (made first if missing: the ray march is not a frame cost); the target is ≤ 2× the baseline.
Warm startup is the wall time of ``spacesim shot --galaxy`` at the Sun in a fresh process with a warm
cache (target ≤ 0.8 s, as for the plain first frame).
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from spacesim.galaxy import model as g

__all__ = ["GALAXY_VIEWS", "galaxy_benchmarks", "galaxy_startup", "view_pose"]

SIZE = (1280, 720)
#: the three views: name → (camera position in world pc, look target: "gc" or a world position)
GALAXY_VIEWS = ("sun", "700pc", "above30kpc")
#: Alnilam (ε Ori), RA 84.053°, Dec −1.202°: "700 pc out, beside Alnilam"
ALNILAM_DIR = np.array([np.cos(np.radians(-1.202)) * np.cos(np.radians(84.053)),
                        np.cos(np.radians(-1.202)) * np.sin(np.radians(84.053)), np.sin(np.radians(-1.202))])


def view_pose(name: str) -> tuple[np.ndarray, tuple[float, float, float]]:
    """(position, --look RA,Dec,roll in degrees) of a bench view; every view looks at the galactic centre."""
    if name == "sun":
        pos = np.zeros(3)
    elif name == "700pc":
        pos = ALNILAM_DIR * 700.0
    elif name == "above30kpc":
        pos = g.from_galactocentric(np.array([0.0, 0.0, 30000.0]))
    else:
        raise ValueError(f"unknown galaxy view {name!r}")
    d = g.galactic_centre_position() - pos
    d = d / np.linalg.norm(d)
    return pos, (float(np.degrees(np.arctan2(d[1], d[0])) % 360.0), float(np.degrees(np.arcsin(d[2]))), 0.0)


def _camera(name: str) -> Any:
    from spacesim.seed.camera import camera_for, look_orientation

    pos, look = view_pose(name)
    return camera_for("quaternion", tuple(pos.tolist()), look_orientation(*look))


def galaxy_benchmarks(ctx: Any, quick: bool) -> dict[str, Any]:
    """Median frame ms per view (with the catalogue) and the Hipparcos-only baseline, interleaved."""
    from spacesim.gpu.objects import release_framebuffer
    from spacesim.render.galaxy import GalaxyLayer
    from spacesim.render.starfield import StarRenderer
    from spacesim.sky.stars import load_field

    frames = 3 if quick else 30
    field = load_field("hipparcos")
    rbo = ctx.renderbuffer(SIZE, 4)
    target = ctx.framebuffer(color_attachments=[rbo])
    base = StarRenderer(ctx, SIZE)
    base.set_stars(field)
    # the target's yardstick is the Hipparcos frame with every star drawn; the culled frame is reported beside it
    every = StarRenderer(ctx, SIZE)
    every.set_stars(field)
    every.culling = False
    views: dict[str, tuple[Any, Any, Any]] = {}
    try:
        for name in GALAXY_VIEWS:
            r = StarRenderer(ctx, SIZE)
            r.set_stars(field)
            layer = GalaxyLayer(r, seed=1, fade=False, map_size=(40, 80) if quick else None)
            cam = _camera(name)
            layer.update(cam.position)  # map and stars prepared (from the cache when there is one)
            views[name] = (r, layer, cam)
        sun_cam = _camera("sun")
        samples: dict[str, list[float]] = {k: [] for k in ("hipparcos", "hipparcos_all", *GALAXY_VIEWS)}
        stars: dict[str, int] = {}
        for i in range(frames + 2):
            for key in samples:
                if key == "hipparcos":
                    r, cam = base, sun_cam
                elif key == "hipparcos_all":
                    r, cam = every, sun_cam
                else:
                    r, cam = views[key][0], views[key][2]
                t = time.perf_counter()
                r.render(cam, target)
                ctx.finish()
                if i >= 2:
                    samples[key].append(time.perf_counter() - t)
        for name in GALAXY_VIEWS:
            stars[name] = views[name][1].loaded_count
    finally:
        for r, layer, _ in views.values():
            layer.release()
            r.release()
        base.release()
        every.release()
        release_framebuffer(ctx, target)
        rbo.release()
    med = {k: float(np.median(v)) * 1e3 for k, v in samples.items()}
    out: dict[str, Any] = {"size": list(SIZE), "frames": frames, "hipparcos_ms": round(med["hipparcos"], 2),
                           "hipparcos_all_ms": round(med["hipparcos_all"], 2)}
    for name in GALAXY_VIEWS:
        out[name] = {"frame_ms": round(med[name], 2), "vs_hipparcos": round(med[name] / med["hipparcos"], 3),
                     "vs_hipparcos_all": round(med[name] / med["hipparcos_all"], 3),
                     "procedural_stars": stars[name]}
    out["worst_vs_hipparcos"] = max(out[n]["vs_hipparcos"] for n in GALAXY_VIEWS)
    out["worst_vs_hipparcos_all"] = max(out[n]["vs_hipparcos_all"] for n in GALAXY_VIEWS)
    return out


def galaxy_startup(quick: bool) -> dict[str, Any]:
    """Wall time (s) of ``spacesim shot --galaxy`` and of the plain shot, warm cache, fresh processes."""
    repeats = 1 if quick else 3
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    src_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src_root, env.get("PYTHONPATH", "")) if p)
    out: dict[str, Any] = {"repeats": repeats}
    with tempfile.TemporaryDirectory(prefix="spacesim-gbench-") as tmp:
        png = str(Path(tmp) / "g.png")

        def shot(extra: str) -> list[str]:
            return [sys.executable, "-m", "spacesim", "shot", png, "--size", f"{SIZE[0]}x{SIZE[1]}",
                    "--look", "266.405,-28.936", extra]

        # a quick run warms up once: the galaxy shot fills every cache entry the plain shot reads (but Mesa's
        # compiled copies of the plain shot's few shaders of its own, which make no measurable difference)
        if quick:
            subprocess.run(shot("--galaxy"), env=env, capture_output=True, check=True)
        for label, extra in (("shot_s", "--no-galaxy"), ("shot_galaxy_s", "--galaxy")):
            cmd = shot(extra)
            if not quick:
                subprocess.run(cmd, env=env, capture_output=True, check=True)  # warms the caches
            walls = []
            for _ in range(repeats):
                t = time.perf_counter()
                subprocess.run(cmd, env=env, capture_output=True, check=True)
                walls.append(time.perf_counter() - t)
            out[label] = round(float(np.median(walls)), 3)
    return out
