"""Where a frame's time goes, pass by pass, on this machine's GL (llvmpipe here): the peer benchmark's view
(Orion, 1280×720) drawn headlessly as ``fly`` draws it, each pass timed between two ``ctx.finish()``.

Two modes, as in ``benchmarks/peer_stellarium.sh``: ``stars`` (the catalogue's stars, no Milky Way, no deep
sky, no marks) and ``full`` (the Milky Way, star names and constellation lines; the deep sky too with
``--deep-sky``); no Solar System in either. Per fov and
mode it prints the median over ``--frames`` frames of the whole frame (draw + finish, no read-back; wall
time, and the process's CPU time — all of llvmpipe's threads —, which a loaded machine disturbs less) and of
each pass (wall) — the star sprites, the galaxy's procedural stars and low-resolution diffuse light, the deep-sky
objects, the tone map (full-screen or over the sprites), the sky marks — and the floor of the same
target: a frame that only clears it. The passes are timed in a separate run of frames from the whole
frame (the finishes between passes cost a little of their own).

Run: ``PYTHONPATH=. python benchmarks/frame_passes.py [--fovs 40 60 120] [--frames 30] [--modes stars full]
[--tone-ab] [--sprites-ab] [--direct-ab]``
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections import defaultdict
from typing import Any

RA, DEC = 83.8, 1.0
SIZE = (1280, 720)


def _session(fov: float, full: bool, deep_sky: bool) -> Any:
    from spacesim.app.cli import build_parser
    from spacesim.app.session import SessionOptions, build_session

    argv = ["shot", "x.png", "--stars", "hipparcos", "--look", f"{RA},{DEC}", "--fov", str(fov),
            "--size", f"{SIZE[0]}x{SIZE[1]}"]
    if not full:
        argv += ["--no-galaxy"]
    if not (full and deep_sky):
        argv += ["--no-deep-sky"]
    return build_session(SessionOptions.from_args(build_parser().parse_args(argv)))


def _wrap(obj: Any, name: str, label: str, ctx: Any, acc: dict[str, float]) -> None:
    """Time ``obj.name`` between two finishes into ``acc[label]`` (an instance attribute shadows the method)."""
    f = getattr(obj, name)

    def timed(*a: Any, **k: Any) -> Any:
        ctx.finish()
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            ctx.finish()
            acc[label] += time.perf_counter() - t

    setattr(obj, name, timed)


def measure(fov: float, full: bool, frames: int, deep_sky: bool = False, tone_ab: bool = False,
            sprites_ab: bool = False, direct_ab: bool = False, turn: float = 0.0) -> dict[str, float]:
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.render.layer import Frame, MarkToggles, RenderTarget
    from spacesim.render.offscreen import HeadlessRenderer

    session = _session(fov, full, deep_sky)
    choice = LayerChoice.shot(MarkToggles(labels=full, lines=full), None, galaxy=session.galaxy,
                              deep_sky=full and deep_sky)
    with HeadlessRenderer(SIZE, session.settings) as hr:
        layers = offscreen_layers(session, hr, choice)
        ctx = hr.ctx
        target = RenderTarget(hr._target.fbo)  # the image target, drawn without a read-back
        frame = Frame(session.camera(), SIZE, fov, 0.0)
        stack = layers.stack

        def draw() -> None:
            stack.draw(frame, target)
            ctx.finish()

        for _ in range(5):  # warm: the galaxy's map, the deep sky's selection, the marks' layout
            draw()
        whole, cpu = [], []
        for _ in range(frames):
            t, c = time.perf_counter(), time.process_time()
            draw()
            whole.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)

        def clear() -> None:
            target.fbo.use()
            target.fbo.clear(0.0, 0.0, 0.0, 1.0)
            ctx.finish()

        floor, floor_cpu = [], []
        for _ in range(frames):
            t, c = time.perf_counter(), time.process_time()
            clear()
            floor.append(time.perf_counter() - t)
            floor_cpu.append(time.process_time() - c)

        stars = layers.stars
        sprite_ab: dict[str, float] = {}
        if sprites_ab:  # the star sprites three ways (SPRITE_SIDES), frames interleaved, without the passes' finishes
            feedback = stars._feedback
            sides: dict[str, list[float]] = defaultdict(list)
            for i in range(3 * frames):
                side = SPRITE_SIDES[i % 3]
                stars._feedback = None if side == "again" else feedback
                stars.star_select = side == "in view"
                c = time.process_time()
                draw()
                sides[side].append(time.process_time() - c)
            stars._feedback, stars.star_select = feedback, True
            sprite_ab = {f"sprites {k}": statistics.median(v) for k, v in sides.items()}
        if direct_ab and hasattr(stars, "direct_sprites"):  # the lone stars in one pass or all through the buffer
            from spacesim.seed.camera import QuaternionCamera, look_orientation

            ways: dict[str, list[float]] = defaultdict(list)
            held = frame
            for i in range(2 * frames):
                stars.direct_sprites = bool(i % 2)
                if turn:  # each pair of frames turned by `turn` degrees in right ascension from the last
                    cam = QuaternionCamera((0.0, 0.0, 0.0), look_orientation(RA + turn * (i // 2 + 1), DEC, 0.0))
                    frame = Frame(cam, SIZE, fov, 0.0)
                c = time.process_time()
                draw()
                ways["direct" if i % 2 else "two-pass"].append(time.process_time() - c)
            stars.direct_sprites = True
            frame = held
            sprite_ab.update({f"direct {k}": statistics.median(v) for k, v in ways.items()})
        acc: dict[str, float] = defaultdict(float)
        _wrap(stars, "_draw_stars", "stars", ctx, acc)
        _wrap(stars, "_tone_map", "tone map", ctx, acc)
        if layers.galaxy is not None:  # (its method, not its entry in diffuse_passes, which keys diffuse_sprites)
            _wrap(layers.galaxy, "_draw_light", "galaxy", ctx, acc)
        if layers.deep_sky is not None:
            _wrap(layers.deep_sky, "add_light", "deep sky", ctx, acc)
            _wrap(layers.deep_sky, "tone", "deep-sky tone", ctx, acc)
        if layers.marks is not None:
            _wrap(layers.marks, "draw", "marks", ctx, acc)
        per_pass: dict[str, list[float]] = defaultdict(list)
        for _ in range(frames):
            acc.clear()
            draw()
            for k, v in acc.items():
                per_pass[k].append(v)
        out = {"frame": statistics.median(whole), "clear only": statistics.median(floor),
               "frame cpu": statistics.median(cpu), "clear cpu": statistics.median(floor_cpu)}
        out.update({k: statistics.median(v) for k, v in per_pass.items()})
        out["tone map mode"] = TONE_MODES.index(stars.last_tone)
        out.update(sprite_ab)
        if tone_ab:  # the same frames, the tone map alternating: the exact full-screen pass / this renderer's
            ab: dict[str, list[float]] = defaultdict(list)
            for i in range(2 * frames):
                exact = i % 2 == 0
                stars.sprite_tone = not exact
                acc.clear()
                c = time.process_time()
                draw()
                side = "exact" if exact else "own"
                ab[f"{side} frame cpu"].append(time.process_time() - c)
                ab[f"{side} tone"].append(acc["tone map"])
            stars.sprite_tone = True
            out.update({f"A/B {k}": statistics.median(v) for k, v in ab.items()})
        return out


#: ``--sprites-ab``'s three ways of drawing the star sprites: shaded again in the sprite tone map, recorded
#: with the culled ranges drawn whole, recorded with only the ranges' stars in view drawn
SPRITE_SIDES = ("again", "recorded", "in view")


#: StarRenderer.last_tone's values, as frame_passes prints them
TONE_MODES = ("sprites", "full", "diffuse map")
TONE_NAMES = ("sprites", "full-screen", "diffuse map + sprites")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fovs", type=float, nargs="+", default=[40.0, 60.0, 120.0])
    ap.add_argument("--modes", nargs="+", choices=("stars", "full"), default=["stars", "full"])
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--deep-sky", action="store_true", help="the deep-sky objects too, in the full mode")
    ap.add_argument("--tone-ab", action="store_true",
                    help="then as many frames again alternating the exact full-screen tone map and the renderer's own "
                         "choice: the tone map pass (wall) and the frame (cpu) of each, medians, and their ratio")
    ap.add_argument("--direct-ab", action="store_true",
                    help="then 2 × as many frames, alternating: every star through the HDR buffer and the sprite tone "
                         "map, and the lone stars drawn straight into the image: frame cpu medians and their ratio")
    ap.add_argument("--turn", type=float, default=0.0, metavar="DEG",
                    help="with --direct-ab: the camera turned by DEG in right ascension every pair of frames")
    ap.add_argument("--sprites-ab", action="store_true",
                    help="then 3 × as many frames, interleaved: the star sprites shaded again in the sprite tone map, "
                         "recorded (ranges whole), recorded (only the stars in view): frame cpu medians and ratios")
    a = ap.parse_args(argv)
    print(f"Orion (RA {RA}°, Dec {DEC}°), {SIZE[0]}x{SIZE[1]}, headless, medians of {a.frames} frames (ms); "
          f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    for mode in a.modes:
        for fov in a.fovs:
            r = measure(fov, mode == "full", a.frames, a.deep_sky, a.tone_ab, a.sprites_ab, a.direct_ab, a.turn)
            spr = {k[8:]: r.pop(k) for k in list(r) if k.startswith("sprites ")}
            direct = {k[7:]: r.pop(k) for k in list(r) if k.startswith("direct ")}
            tone = TONE_NAMES[int(r.pop("tone map mode"))]
            ab = {k[4:]: r.pop(k) for k in list(r) if k.startswith("A/B ")}
            frame, floor = r.pop("frame"), r.pop("clear only")
            fcpu, ccpu = r.pop("frame cpu"), r.pop("clear cpu")
            parts = ", ".join(f"{k} {1e3 * v:.1f}" for k, v in r.items())
            print(f"{mode:5s} {fov:5.0f}°  frame {1e3 * frame:6.1f} (cpu {1e3 * fcpu:5.1f})  = "
                  f"{frame / floor:4.1f} × clear-only ({1e3 * floor:.1f}, cpu {1e3 * ccpu:.1f})   passes: {parts}"
                  f"   (tone map: {tone})")
            if spr:
                base = spr["again"]
                print("      sprites, interleaved frames, frame cpu: " + ", ".join(
                    f"{k} {1e3 * spr[k]:.1f} ms ({spr[k] / base:.2f})" for k in SPRITE_SIDES))
            if direct:
                moving = f", turning {a.turn}° a pair of frames" if a.turn else ""
                two, one = direct["two-pass"], direct["direct"]
                print(f"      lone stars, alternate frames{moving}, frame cpu: two-pass {1e3 * two:.1f} / "
                      f"direct {1e3 * one:.1f} ms = {one / two:.2f}")
            if ab:
                print(f"      A/B, alternate frames: tone map exact full-screen {1e3 * ab['exact tone']:.1f} / "
                      f"{tone} {1e3 * ab['own tone']:.1f} ms = {ab['own tone'] / ab['exact tone']:.2f}; frame cpu "
                      f"{1e3 * ab['exact frame cpu']:.1f} / {1e3 * ab['own frame cpu']:.1f} ms = "
                      f"{ab['own frame cpu'] / ab['exact frame cpu']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
