"""``spacesim bench [--json] [--quick]``: the performance figures (docs/design.md, Performance), in one run.

What is measured (medians over repeated, warmed-up runs; p95 where a per-frame spread matters):

1. **Python CPU per frame**, two figures. *Isolated* (the one held to the target): the same frame's
   Python — ticks, uniforms, state, draw-call issue — with the draw calls replaced by no-ops, so
   nothing the CPU rasteriser does can leak in; it shows directly whether any Python or numpy work
   grows with the star count. *As run*: the window loop's Python work for one 60 Hz frame: two 120 Hz
   :meth:`Simulation.tick` calls with keys held (pitch, yaw, forward: rotate and move both run), then
   :meth:`StarRenderer.render` — uniforms, state, draw calls — **minus the time spent inside the
   driver's draw/clear/bind calls**. On Mesa llvmpipe a draw call is not a cheap hand-off: the
   vertex shader runs on the calling thread inside ``glDrawArrays``, and the tone-map pass blocks
   until the star pass it samples is rasterised, so the plain wall time of ``render()`` grows with
   the star count even though our Python does not. The driver time is measured by wrapping the
   renderer's vertex arrays, framebuffers and HDR texture in a timing proxy
   (:class:`spacesim.bench.instrument.DriverTimer`); the proxy's own overhead (<1 µs per call) is
   counted as Python time. The raw ``issue`` time (everything before ``ctx.finish()``) is reported
   beside it. On llvmpipe the "GPU" is the same two cores, and a frame of 10⁶ stars leaves the caches
   full of vertex and pixel data, so the as-run figure is 2–4× the isolated one and swings with
   machine noise; on a real GPU the two coincide.
2. **Frame time** at 1280×720 — ``render()`` + ``ctx.finish()`` — beside the two yardsticks of
   :mod:`spacesim.bench.floor`, ``bare`` and ``psf``, in the same process, frames interleaved
   round-robin (ours, bare, psf, ours, …) so that machine noise hits all three alike.
3. **Startup** — subprocess wall time (Python with its bytecode cache, as a user's runs it, after one
   warm-up run of each command): first frame (import, load the real sky, EGL context, one
   frame, finish) with a cold catalogue cache (``XDG_CACHE_HOME`` = an empty directory) and a warm
   one; a full-sky ``spacesim shot`` at 1280×720 against the *bare floor* subprocess (import
   moderngl + numpy + Pillow, EGL context, one draw of the same stars, PNG).
4. **Camera step** — µs per ``rotate`` of the quaternion camera, the literal matrix camera and the
   matrix camera re-orthonormalised every step.
5. **Memory** — peak RSS of this process (``getrusage``) and the ``tracemalloc`` peak of building and
   uploading the 1 M star field.
6. **Galaxy views** — :mod:`spacesim.bench.galaxy`.
7. **Wide projections** — :mod:`spacesim.bench.projections`.

The summaries, targets, verdicts and the table are in :mod:`spacesim.bench.report`.
"""
from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from spacesim.bench.floor import BARE_FLOOR_PROGRAM, BARE_FS, BARE_VS, FLOOR_SOURCE, Floor
from spacesim.bench.instrument import DriverTimer, NoDraw, instrument, restore, stub_draws
from spacesim.bench.report import TARGETS, format_table, ratio, summarize, verdicts
from spacesim.seed.coords import absolute_magnitude

__all__ = ["run", "run_bench", "sky_field"]

SIZE = (1280, 720)
ISOLATED_FRAMES = 300  # frames of the draw-free Python measurement per star count
HIPPARCOS = "hipparcos"


# -- 1 + 2: per-frame Python CPU and frame time ------------------------------------------------------
def _star_cases(quick: bool) -> list[tuple[str, int | str, int]]:
    """(label, count or "hipparcos", frames) per case: 1k/10k procedural (at infinity), the real sky, and
    1M/10M :func:`sky_field` (half finite, half at infinity)."""
    if quick:
        return [("1k", 1000, 3), ("10k", 10_000, 3)]
    return [("1k", 1000, 120), ("10k", 10_000, 120), (HIPPARCOS, HIPPARCOS, 60), ("1M", 1_000_000, 30),
            ("10M", 10_000_000, 30)]


#: Sky fields above this size are not drawn by the floors (10⁷ points would take ~1 s a frame each).
FLOOR_MAX_STARS = 1_000_000
#: Distance (pc) out to which sky_field's finite stars are spread, uniform in volume.
SKY_FIELD_RADIUS_PC = 2000.0


def sky_field(n: int, seed: int = 14) -> Any:
    """N stars like the real sky in their counts, seeded: half at infinity, half finite.

    Both halves have apparent magnitudes (from the Sun) with cumulative counts N(<m) ∝ 10^(0.48 m), scaled
    like the real sky (about 9,000 stars brighter than m = 7 in all); the finite half is spread uniform in
    volume out to :data:`SKY_FIELD_RADIUS_PC` (at least 1 pc), each with M = m − 5·log10(d) + 5. Colours
    through the real sky's B−V quantiles (a 256-step table: the full colour pipeline on 10⁷ stars would
    take seconds).
    """
    from spacesim.sky.colour import bv_to_rgb
    from spacesim.sky.stars import BRIGHTEST, DEFAULT_COUNT, LOG_COUNT_SLOPE, StarField, sample_bv

    rng = np.random.default_rng(seed)
    n_inf = n // 2
    n_fin = n - n_inf
    dirs = rng.normal(size=(n, 3))
    dirs /= np.maximum(np.linalg.norm(dirs, axis=1, keepdims=True), 1e-300)
    per_half = DEFAULT_COUNT / 2.0
    mags = np.empty(n)
    for a, b in ((0, n_inf), (n_inf, n)):
        count = b - a
        m_lim = 7.0 + math.log10(max(count, 1) / per_half) / LOG_COUNT_SLOPE
        mags[a:b] = np.maximum(m_lim + np.log10(1.0 - rng.random(count)) / LOG_COUNT_SLOPE, BRIGHTEST)
    d = np.maximum(SKY_FIELD_RADIUS_PC * rng.random(n_fin) ** (1.0 / 3.0), 1.0)
    positions = dirs
    positions[n_inf:] *= d[:, None]
    mags[n_inf:] = absolute_magnitude(mags[n_inf:], d)
    table_bv = np.linspace(-0.4, 2.0, 256)
    table = bv_to_rgb(table_bv)
    bv = sample_bv(rng, n)
    color = table[np.clip(np.rint((bv + 0.4) / 2.4 * 255.0), 0, 255).astype(np.int64)]
    at_inf = np.zeros(n, dtype=bool)
    at_inf[:n_inf] = True
    return StarField(positions=positions, at_infinity=at_inf, magnitude=mags.astype(np.float32), color=color,
                     hip=np.zeros(n, dtype=np.int32), source="test")


def _field(spec: int | str) -> Any:
    from spacesim.sky.stars import load_field, procedural_field

    if spec == HIPPARCOS:
        return load_field(HIPPARCOS)
    if int(spec) >= 1_000_000:
        return sky_field(int(spec))
    return procedural_field(seed=1, n=int(spec))


def frame_benchmarks(ctx: Any, quick: bool) -> list[dict[str, Any]]:
    """Per star count: Python CPU per frame, issue time, our frame time and the two floors."""
    from spacesim.gpu.objects import release_framebuffer
    from spacesim.render.starfield import StarRenderer
    from spacesim.sky.visibility import VisibilityIndex

    renderer = StarRenderer(ctx, SIZE)
    rbo = ctx.renderbuffer(SIZE, 4)
    target = ctx.framebuffer(color_attachments=[rbo])
    floor = Floor(ctx, SIZE)
    hip_renderer: Any = None  # the real sky, drawn interleaved with the big fields (frame_vs_hipparcos)
    rows: list[dict[str, Any]] = []
    try:
        for label, spec, frames in _star_cases(quick):
            field = _field(spec)
            t = time.perf_counter()
            index = VisibilityIndex.build(field)  # built once per run (the real sky's is also cached on disk)
            build_s = time.perf_counter() - t
            renderer.set_stars(field, index)
            with_floor = len(field) <= FLOOR_MAX_STARS
            if with_floor:
                floor.set_stars(len(field))
            row = _measure_case(ctx, renderer, target, floor if with_floor else None, label, len(field), frames)
            row["index_build_s"] = round(build_s, 3)
            row.update(_culling_figures(ctx, renderer, target, quick, full_frames=0 if quick or
                                        len(field) > FLOOR_MAX_STARS else 8))
            if spec == HIPPARCOS:
                hip_renderer = StarRenderer(ctx, SIZE)
                hip_renderer.set_stars(field, index)
            elif hip_renderer is not None and len(field) >= 1_000_000:
                row["vs_hipparcos"] = _vs_hipparcos(ctx, renderer, hip_renderer, target, frames)
            rows.append(row)
            renderer.set_stars(_field(1))  # drop the big buffers before the next case
            del field, index
            gc.collect()
    finally:
        floor.release()
        renderer.release()
        if hip_renderer is not None:
            hip_renderer.release()
        release_framebuffer(ctx, target)
        rbo.release()
    return rows


def _vs_hipparcos(ctx: Any, big: Any, hip: Any, target: Any, frames: int) -> dict[str, Any]:
    """Frame (render + finish, ms) of a big field and of the real sky at the Sun, interleaved frame by frame
    (same camera path: a slow turn from the start pose), and the ratio of the medians."""
    from spacesim.seed.camera import QuaternionCamera

    cams = [QuaternionCamera(), QuaternionCamera()]
    out: dict[str, list[float]] = {"big": [], "hip": []}
    for i in range(frames + 2):
        for (name, r), cam in zip((("big", big), ("hip", hip)), cams, strict=True):
            cam.rotate(i % 2, math.radians(1.0))
            ctx.finish()
            t = time.perf_counter()
            r.render(cam, target)
            ctx.finish()
            if i >= 2:
                out[name].append(time.perf_counter() - t)
    a, b = summarize(out["big"], 1e3), summarize(out["hip"], 1e3)
    return {"frame_ms": a, "hipparcos_frame_ms": b, "ratio": ratio(a["median"], b["median"])}


def _culling_figures(ctx: Any, renderer: Any, target: Any, quick: bool, full_frames: int) -> dict[str, Any]:
    """What the culling does at the start view: stars and ranges drawn, the cost of one selection when the
    cache misses (µs, median), and (``full_frames`` > 0) the frame with culling on and off, interleaved,
    at the same pose, all at the Sun."""
    from spacesim.seed.camera import QuaternionCamera
    from spacesim.sky.visibility import CACHE_ANGLE, CACHE_SLACK_PC, View

    cam = QuaternionCamera()
    view = renderer.view(cam)
    tx = math.tan(math.atan(view.tan_x) + CACHE_ANGLE)
    ty = math.tan(math.atan(view.tan_y) + CACHE_ANGLE)
    wide = View(view.position, view.rotation, tx, ty, view.limit, view.min_distance)
    index = renderer.index
    exact_first, exact_count = index.select(view)
    reps = 5 if quick else 40
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        index.select(wide, slack=CACHE_SLACK_PC)
        ts.append(time.perf_counter() - t)
    out: dict[str, Any] = {
        "drawn_stars": int(exact_count.sum()),
        "drawn_ranges": len(exact_first),
        "select_us": summarize(ts, 1e6),
    }
    if full_frames:  # culled and full frames of the same pose, interleaved
        samples: dict[bool, list[float]] = {True: [], False: []}
        try:
            for i in range(full_frames + 1):
                for cull in (True, False):
                    renderer.culling = cull
                    ctx.finish()
                    t = time.perf_counter()
                    renderer.render(cam, target)
                    ctx.finish()
                    if i:
                        samples[cull].append(time.perf_counter() - t)
        finally:
            renderer.culling = True
        out["frame_full_ms"] = summarize(samples[False], 1e3)
        out["frame_culled_static_ms"] = summarize(samples[True], 1e3)
    return out


def _measure_case(ctx: Any, renderer: Any, target: Any, floor: Floor | None, label: str, n: int,
                  frames: int) -> dict[str, Any]:
    """One star count: ``frames`` rounds of (ours, bare, psf) after two warm-up rounds."""
    from spacesim.flight.controls import InputState
    from spacesim.flight.simulation import Simulation
    from spacesim.seed.camera import QuaternionCamera

    sim = Simulation(QuaternionCamera(), tick_rate=120, sky=None)
    keys = InputState()
    for action in ("pitch_up", "yaw_left", "forward"):
        keys.press(action)
    clock = [0.0, 0.0]
    samples: dict[str, list[float]] = {
        k: [] for k in ("py", "ticks", "render", "py_wall", "issue", "ours", "bare", "psf")
    }

    def frame_ours(record: bool) -> None:
        clock[0] = clock[1] = 0.0
        t0, c0 = time.perf_counter(), time.thread_time()
        sim.tick(keys)  # one 60 Hz frame's worth of 120 Hz ticks
        sim.tick(keys)
        c1 = time.thread_time()
        t1 = time.perf_counter()
        renderer.render(sim.camera, timed_target)
        c2 = time.thread_time()
        t2 = time.perf_counter()
        ctx.finish()
        t3 = time.perf_counter()
        if record:
            samples["py"].append(c2 - c0 - clock[1])
            samples["ticks"].append(c1 - c0)
            samples["render"].append(c2 - c1 - clock[1])
            samples["py_wall"].append(t2 - t0 - clock[0])
            samples["issue"].append(t2 - t0)
            samples["ours"].append(t3 - t1)

    def timed(fn: Callable[[], None], out: list[float], record: bool) -> None:
        t = time.perf_counter()
        fn()
        if record:
            out.append(time.perf_counter() - t)

    saved = instrument(renderer, clock)
    timed_target = DriverTimer(target, clock)  # binding it flushes the star pass on llvmpipe
    try:
        for i in range(frames + 2):  # two warm-up rounds, then round-robin
            record = i >= 2
            frame_ours(record)
            if floor is not None:
                timed(floor.frame_bare, samples["bare"], record)
                timed(floor.frame_psf, samples["psf"], record)
    finally:
        restore(renderer, saved)
    # The same Python with the draws made no-ops: what the frame costs *us*, whatever llvmpipe does.
    # (After a real frame the interpreter runs in caches the CPU rasteriser has just evicted — on this
    # machine the "GPU" is the same two cores — which the as-run figure above includes.)
    saved = stub_draws(renderer)
    stub_target = NoDraw(target)
    isolated: list[float] = []
    try:
        for i in range(ISOLATED_FRAMES + 20):
            c0 = time.thread_time()
            sim.tick(keys)
            sim.tick(keys)
            renderer.render(sim.camera, stub_target)
            if i >= 20:
                isolated.append(time.thread_time() - c0)
    finally:
        restore(renderer, saved)
    ctx.finish()
    row: dict[str, Any] = {
        "stars": label, "n": n, "frames": frames,
        "python_us": summarize(samples["py"], 1e6),
        "python_isolated_us": summarize(isolated, 1e6),
        "ticks_us": summarize(samples["ticks"], 1e6),
        "render_python_us": summarize(samples["render"], 1e6),
        "python_wall_us": summarize(samples["py_wall"], 1e6),
        "issue_us": summarize(samples["issue"], 1e6),
        "frame_ms": summarize(samples["ours"], 1e3),
        "bare_ms": summarize(samples["bare"], 1e3) if floor is not None else None,
        "psf_ms": summarize(samples["psf"], 1e3) if floor is not None else None,
    }
    recomputes = renderer.culler.recomputes if renderer.culler is not None else 0
    row["select_recompute_share"] = round(recomputes / max(frames + 2 + ISOLATED_FRAMES + 20, 1), 3)
    row["vs_psf"] = ratio(row["frame_ms"]["median"], row["psf_ms"]["median"]) if floor is not None else None
    row["vs_bare"] = ratio(row["frame_ms"]["median"], row["bare_ms"]["median"]) if floor is not None else None
    return row


# -- 3: startup --------------------------------------------------------------------------------------
FIRST_FRAME = """
from spacesim.render.offscreen import HeadlessRenderer
from spacesim.seed.camera import QuaternionCamera
from spacesim.sky.stars import load_field
field = load_field("hipparcos")
with HeadlessRenderer((1280, 720)) as r:
    r.set_stars(field)
    r.render(QuaternionCamera())
"""



def _wall(cmd: Sequence[str], env: dict[str, str]) -> float:
    t = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[:4])} … failed ({proc.returncode}): {proc.stderr.strip()[-400:]}")
    return wall


def startup_benchmarks(quick: bool) -> dict[str, Any]:
    """Subprocess wall times (s): first frame cold/warm, full-sky shot warm, the bare floor."""
    from spacesim.sky.stars import load_field

    repeats = 1 if quick else 3
    py = sys.executable
    with tempfile.TemporaryDirectory(prefix="spacesim-bench-") as tmp:
        tmpd = Path(tmp)
        env = dict(os.environ)
        # start Python as a user's would: with its bytecode cache (an installed wheel ships it; the
        # floor's numpy/moderngl/Pillow have theirs), not recompiling every module on every start
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        src_root = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join(p for p in (src_root, env.get("PYTHONPATH", "")) if p)
        first = [py, "-c", FIRST_FRAME]

        cold: list[float] = []
        for i in range(repeats):
            env["XDG_CACHE_HOME"] = str(tmpd / f"cold{i}")  # an empty cache each time
            cold.append(_wall(first, env))
        # the warm runs read the cache the last cold run filled (a run of its own to fill one would be the
        # same cold run again)
        warm = [_wall(first, env) for _ in range(repeats)]
        shot_png = str(tmpd / "shot.png")
        # stars only, as the floor draws: no Milky Way, no deep-sky objects (both on by default)
        shot = [py, "-m", "spacesim", "shot", shot_png, "--no-galaxy", "--no-deep-sky",
                "--size", f"{SIZE[0]}x{SIZE[1]}"]
        if not quick:  # warm-up, like the first-frame runs get (a quick run measures its one shot as it comes)
            _wall(shot, env)
        shots = [_wall(shot, env) for _ in range(repeats)]

        # the bare floor draws the same stars: the full sky's camera-relative unit directions
        field = load_field(HIPPARCOS)
        d = np.linalg.norm(field.positions, axis=1, keepdims=True)
        dirs = np.where(d > 0, field.positions / np.where(d > 0, d, 1.0), 0.0)
        # the floor's projection looks along −z, as our camera at the identity pose does
        pts_path = str(tmpd / "stars.npy")
        np.save(pts_path, dirs.astype("f4"))
        floor_cmd = [py, "-c", BARE_FLOOR_PROGRAM, pts_path, str(tmpd / "floor.png"), BARE_VS, BARE_FS]
        if not quick:
            _wall(floor_cmd, env)
        floors = [_wall(floor_cmd, env) for _ in range(repeats)]
    out: dict[str, Any] = {
        "repeats": repeats,
        "first_frame_cold_s": summarize(cold),
        "first_frame_warm_s": summarize(warm),
        "shot_warm_s": summarize(shots),
        "bare_floor_s": summarize(floors),
    }
    out["shot_vs_bare_floor"] = ratio(out["shot_warm_s"]["median"], out["bare_floor_s"]["median"])
    return out


# -- 4: camera steps ---------------------------------------------------------------------------------
def camera_benchmarks(quick: bool) -> dict[str, Any]:
    """µs per ``rotate`` for the three camera variants (axes cycling, 0.5° steps)."""
    from spacesim.seed.camera import MatrixCamera, QuaternionCamera

    steps, repeats = (2000, 3) if quick else (20_000, 7)
    axes = [i % 3 for i in range(steps)]
    angle = math.radians(0.5)
    makers: dict[str, Callable[[], Any]] = {
        "quaternion": QuaternionCamera,
        "matrix_literal": MatrixCamera,
        "matrix_reorthonormalised": lambda: MatrixCamera(reorthonormalize=True),
    }
    out: dict[str, Any] = {"steps": steps}
    for name, make in makers.items():
        runs = []
        for _ in range(repeats):
            cam = make()
            rotate = cam.rotate
            t = time.perf_counter()
            for a in axes:
                rotate(a, angle)
            runs.append((time.perf_counter() - t) / steps)
        out[name] = summarize(runs, 1e6)
    return out


# -- 5: memory ---------------------------------------------------------------------------------------
def memory_benchmarks(ctx: Any, quick: bool) -> dict[str, Any]:
    """tracemalloc peak of building + uploading the largest field; this process's peak RSS."""
    from spacesim.render.starfield import StarRenderer

    n = 10_000 if quick else 1_000_000
    gc.collect()
    tracemalloc.start()
    try:
        from spacesim.sky.stars import procedural_field

        field = procedural_field(seed=1, n=n)
        renderer = StarRenderer(ctx, SIZE)
        renderer.set_stars(field)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    renderer.release()
    del field
    return {"tracemalloc_field_n": n, "tracemalloc_peak_mib": round(peak / 2**20, 1)}


def _maxrss_mib() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return round(r / (2**20 if sys.platform == "darwin" else 2**10), 1)


# -- the whole run -----------------------------------------------------------------------------------
def run_bench(quick: bool = False, progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Everything above in one process; returns the JSON-ready report."""
    from spacesim.gpu.context import create_context

    say = progress or (lambda _msg: None)
    t_start = time.perf_counter()
    ctx = create_context()
    try:
        info = ctx.info
        report: dict[str, Any] = {
            "spacesim_bench": 1,
            "quick": quick,
            "size": list(SIZE),
            "renderer": str(info.get("GL_RENDERER", "?")),
            "python": platform.python_version(),
            "machine": f"{platform.machine()}, {os.cpu_count()} CPUs",
            "floor_source": FLOOR_SOURCE,
            "targets": TARGETS,
        }
        say("frames: Python CPU and frame time vs the floors …")
        report["frames"] = frame_benchmarks(ctx, quick)
        say("camera steps …")
        report["camera_step_us"] = camera_benchmarks(quick)
        say("memory …")
        report["memory"] = memory_benchmarks(ctx, quick)
        from spacesim.bench.galaxy import galaxy_benchmarks

        say("galaxy views (at the Sun, 700 pc out, 30 kpc above) …")
        report["galaxy"] = galaxy_benchmarks(ctx, quick)
        from spacesim.bench.projections import projection_benchmarks

        say("wide projections (2048x1024 equirectangular vs its faces and a perspective frame) …")
        report["projections"] = projection_benchmarks(ctx, quick)
        from spacesim.bench.solar import solar_benchmarks

        say("the Solar System (fly's start near the Earth) against the same frame without it …")
        report["solar"] = solar_benchmarks(ctx, quick)
    finally:
        ctx.release()
    say("startup subprocesses …")
    report["startup"] = startup_benchmarks(quick)
    from spacesim.bench.galaxy import galaxy_startup

    report["galaxy"]["startup"] = galaxy_startup(quick)
    report["memory"]["maxrss_mib"] = _maxrss_mib()
    report["verdicts"] = verdicts(report)
    report["wall_s"] = round(time.perf_counter() - t_start, 1)
    return report



def run(args: argparse.Namespace) -> int:
    quick = bool(getattr(args, "quick", False))
    as_json = bool(getattr(args, "json", False))
    report = run_bench(quick, progress=None if as_json else lambda m: print(m, file=sys.stderr))
    print(json.dumps(report) if as_json else format_table(report))
    return 0
