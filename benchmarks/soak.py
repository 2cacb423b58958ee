"""Soak run: many headless frames with continuous input, checking that nothing accumulates.

One EGL context, one :class:`~spacesim.render.offscreen.HeadlessRenderer` (64x48 by default) and a
procedural sky of 1,000 stars; the :class:`~spacesim.flight.simulation.Simulation` advances one fixed tick per
frame with held rotation and motion actions that change every ``--change-every`` ticks (a seeded
schedule: one or two rotations, one motion, sometimes boost), and every frame is rendered and read
back. Measured:

* **resident memory** (``VmRSS`` of ``/proc/self/status``) after the warm-up and at the end, and its
  largest value after the warm-up; the growth must stay below 5 MB;
* **live GL objects**: the renderer's own count (``HeadlessRenderer.live_objects``), the number of
  moderngl objects alive in the Python heap (``gc.get_objects()``), and the context's queue of
  objects dropped without ``release()`` (``ctx.objects`` under ``gc_mode = "context_gc"``) — each
  must stay constant;
* **|q|**: the largest ``abs(|q| − 1)`` of the camera quaternion over every tick (bound 1e-15).

Run:  ``.venv/bin/python benchmarks/soak.py`` (100,000 frames), ``--frames N``, ``--json``.
Exit status 0 when every invariant holds, 1 otherwise. Timing is printed, never asserted.
"""
from __future__ import annotations

import argparse
import gc
import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

if __package__ in (None, ""):  # run as a script from a checkout: make `spacesim` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import moderngl
from _moderngl import InvalidObject

from spacesim.app.config import Config
from spacesim.app.session import SessionOptions, build_session
from spacesim.flight.controls import InputState
from spacesim.gpu.context import create_context
from spacesim.render.offscreen import HeadlessRenderer
from spacesim.seed.camera import QuaternionCamera
from spacesim.sky.stars import procedural_field

RSS_BOUND_MB = 5.0
Q_BOUND = 1e-15
ROTATIONS = ("pitch_up", "pitch_down", "yaw_left", "yaw_right", "roll_left", "roll_right")
MOTIONS = ("forward", "backward", "strafe_left", "strafe_right", "up", "down")
GL_TYPES = (moderngl.Buffer, moderngl.Texture, moderngl.Framebuffer, moderngl.VertexArray,
            moderngl.Program, moderngl.Renderbuffer)


def rss_kib() -> int:
    """Resident set size of this process in KiB (``VmRSS`` in ``/proc/self/status``)."""
    with open("/proc/self/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status (not Linux?)")


def heap_gl_objects() -> int:
    """moderngl objects alive in the Python heap (released or not)."""
    return sum(isinstance(o, GL_TYPES) for o in gc.get_objects())


@dataclass
class SoakResult:
    frames: int
    size: tuple[int, int]
    stars: int
    change_every: int
    warmup_frames: int
    rss_warm_mb: float = 0.0
    rss_end_mb: float = 0.0
    rss_peak_after_warmup_mb: float = 0.0
    rss_growth_mb: float = 0.0  # end − warm
    rss_peak_growth_mb: float = 0.0  # peak after warm-up − warm
    live_objects: list[int] = field(default_factory=list)  # renderer count, sampled
    heap_gl_objects: list[int] = field(default_factory=list)  # moderngl objects in the heap, sampled
    dropped_unreleased: list[int] = field(default_factory=list)  # ctx.objects not released, sampled
    max_q_norm_error: float = 0.0
    input_changes: int = 0
    distance_pc: float = 0.0
    nonblack_frames_sampled: int = 0
    samples: int = 0
    seconds: float = 0.0
    frames_per_second: float = 0.0

    @property
    def objects_constant(self) -> bool:
        return all(len(set(v)) == 1 for v in (self.live_objects, self.heap_gl_objects, self.dropped_unreleased))

    def ok(self, rss_bound_mb: float = RSS_BOUND_MB) -> bool:
        return (self.objects_constant and self.max_q_norm_error <= Q_BOUND
                and self.rss_peak_growth_mb < rss_bound_mb and self.dropped_unreleased[-1] == 0)


def schedule(k: int) -> tuple[str, ...]:
    """The actions held during the k-th input period: one or two rotations (about different axes), one
    motion, and boost every fifth period. Deterministic.

    >>> schedule(0), schedule(4)
    (('pitch_up', 'yaw_left', 'forward'), ('roll_left', 'strafe_left', 'boost'))
    """
    r1 = k % 6
    rot = (ROTATIONS[r1],) if k % 3 else (ROTATIONS[r1], ROTATIONS[(r1 + 2 + 2 * (k % 2)) % 6])
    held = (*rot, MOTIONS[(k * 5) % 6])
    return (*held, "boost") if k % 5 == 4 else held


def dropped_unreleased(ctx: moderngl.Context) -> int:
    """The GL objects dropped without ``release()`` (in ``"context_gc"`` mode moderngl queues every dropped
    object's handle in ``ctx.objects``; a released one's handle is an ``InvalidObject``, nothing to free)."""
    return sum(not isinstance(o, InvalidObject) for o in ctx.objects)


def soak(
    frames: int = 100_000,
    size: tuple[int, int] = (64, 48),
    n_stars: int = 1000,
    change_every: int = 97,
    sample_every: int = 1000,
    warmup: int | None = None,
    ctx: moderngl.Context | None = None,
    progress: bool = False,
) -> SoakResult:
    """Run the soak and return its figures (see the module docstring)."""
    warmup = min(frames // 10, 5000) if warmup is None else warmup
    own_ctx = ctx is None
    context = create_context() if ctx is None else ctx
    old_gc_mode = context.gc_mode
    context.gc_mode = "context_gc"  # objects dropped without release() are queued in ctx.objects
    res = SoakResult(frames=frames, size=size, stars=n_stars, change_every=change_every, warmup_frames=warmup)
    session = build_session(SessionOptions(), Config(), field=procedural_field(seed=7, n=n_stars))
    renderer = HeadlessRenderer(size, session.settings, ctx=context)
    try:
        renderer.set_stars(session.field)
        sim = session.simulation()  # the run's field and settings, as every command builds them
        inputs = InputState()
        held: tuple[str, ...] = ()
        start = sim.camera.position
        rss_warm = rss_peak = 0
        t0 = time.perf_counter()
        for i in range(frames):
            if i % change_every == 0:
                new = schedule(i // change_every)
                for a in held:
                    if a not in new:
                        inputs.release(a, source="soak")
                for a in new:
                    inputs.press(a, source="soak")
                held = new
                res.input_changes += 1
            sim.tick(inputs)
            image = renderer.render(sim.camera)
            camera = sim.camera
            assert isinstance(camera, QuaternionCamera)  # the schedule never toggles the model
            err = abs(camera.orientation.norm() - 1.0)
            if err > res.max_q_norm_error:
                res.max_q_norm_error = err
            if i + 1 == warmup:
                gc.collect()
                rss_warm = rss_peak = rss_kib()
            if (i + 1) % sample_every == 0 or i + 1 == frames:
                res.samples += 1
                res.nonblack_frames_sampled += int(image.any())
                res.live_objects.append(renderer.live_objects)
                res.heap_gl_objects.append(heap_gl_objects())
                res.dropped_unreleased.append(dropped_unreleased(context))
                if i + 1 > warmup:
                    rss_peak = max(rss_peak, rss_kib())
                if progress:
                    print(f"\r{i + 1:>9,} frames  RSS {rss_kib() / 1024:.1f} MB", end="", file=sys.stderr, flush=True)
        res.seconds = time.perf_counter() - t0
        if progress:
            print(file=sys.stderr)
        gc.collect()
        rss_end = rss_kib()
        if rss_warm == 0:  # frames <= warmup
            rss_warm = rss_peak = rss_end
        res.rss_warm_mb = rss_warm / 1024
        res.rss_end_mb = rss_end / 1024
        res.rss_peak_after_warmup_mb = max(rss_peak, rss_end) / 1024
        res.rss_growth_mb = (rss_end - rss_warm) / 1024
        res.rss_peak_growth_mb = (max(rss_peak, rss_end) - rss_warm) / 1024
        res.distance_pc = float(sum((a - b) ** 2 for a, b in zip(sim.camera.position, start, strict=True)) ** 0.5)
        res.frames_per_second = frames / res.seconds if res.seconds > 0 else 0.0
    finally:
        renderer.release()
        context.gc_mode = old_gc_mode
        if own_ctx:
            context.release()
    return res


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0] if __doc__ else None)
    p.add_argument("--frames", type=int, default=100_000, help="frames to render (100000)")
    p.add_argument("--change-every", type=int, default=97, help="ticks between input changes (97)")
    p.add_argument("--stars", type=int, default=1000, help="procedural stars (1000)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    args = p.parse_args(argv)
    if args.frames < 1 or args.change_every < 1 or args.stars < 1:
        p.error("--frames, --change-every and --stars must be at least 1")
    res = soak(args.frames, n_stars=args.stars, change_every=args.change_every, progress=not args.json)
    out: dict[str, Any] = {**asdict(res), "objects_constant": res.objects_constant, "ok": res.ok()}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        w, h = res.size
        print(f"soak: {res.frames:,} frames {w}x{h}, {res.stars:,} procedural stars, input changed "
              f"{res.input_changes:,} times (every {res.change_every} ticks), {res.seconds:.1f} s "
              f"({res.frames_per_second:,.0f} frames/s), ended {res.distance_pc:,.1f} pc from the start")
        print(f"  RSS after {res.warmup_frames:,}-frame warm-up {res.rss_warm_mb:.2f} MB, at the end "
              f"{res.rss_end_mb:.2f} MB: growth {res.rss_growth_mb:+.3f} MB, peak growth "
              f"{res.rss_peak_growth_mb:+.3f} MB (bound < {RSS_BOUND_MB:g} MB)")
        print(f"  live GL objects (renderer) {sorted(set(res.live_objects))}, moderngl objects in the heap "
              f"{sorted(set(res.heap_gl_objects))}, dropped unreleased {sorted(set(res.dropped_unreleased))} "
              f"over {res.samples} samples: {'constant' if res.objects_constant else 'CHANGED'}")
        print(f"  max | |q| - 1 | = {res.max_q_norm_error:.3g} (bound {Q_BOUND:g}); "
              f"non-black sampled frames {res.nonblack_frames_sampled}/{res.samples}")
        print("  OK" if res.ok() else "  FAILED")
    return 0 if res.ok() else 1


if __name__ == "__main__":
    sys.exit(main())
