"""What ``spacesim fly``'s frame costs in a window beyond its render: the peer benchmark's view (Orion, 1280×720,
vsync off, no Solar System, no deep sky; ``--mode full`` with the Milky Way, ``deep`` with the deep sky too, M42 in
view, ``solar`` fly's defaults from its start near the Earth, its disc and glare in view) flown in a GLFW window on
an Xvfb of its own, in one process, in interleaved blocks of

- ``window``: :meth:`FlyApp.frame` as ``fly`` runs it (poll, ticks, render into the window, swap), the wall time
  between frames, with the loop's parts timed inside it (perf_counter around each call, no finishes: the GL
  work they queue lands where llvmpipe waits for it, mostly in the swap); with ``--copy-ab`` twice per block,
  the tone map drawn into the window directly and through an image of its own and a copy;
- ``render``: the same layers drawn with the same frame into an image of the window's size in the same
  context, then ``ctx.finish()`` — what the frame's picture costs, with no window in the way;
- ``clear``: the window cleared and swapped, nothing drawn (``SPACESIM_BENCH_FRAME=clear``'s frame).

It prints the medians (ms per frame) and the overhead, window − render: the time a windowed frame spends
outside its render, in wall time and in CPU time (this process's, all of llvmpipe's threads, plus the X
server's, which copies each swapped image: a loaded machine disturbs it far less than the wall time).
``--ab TREE`` alternates whole runs on TREE's spacesim and on ``$PYTHONPATH``'s, ``--rounds`` times.

Run: ``PYTHONPATH=. python benchmarks/fly_window.py [--fovs 40 60 120] [--mode stars|full|deep|solar] [--frames 150]
[--blocks 3] [--copy-ab] [--direct-ab] [--ab ../main --rounds 3]`` (needs Xvfb)
"""
from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

RA, DEC = 83.8, 1.0
SIZE = (1280, 720)


#: the layers of each ``--mode``: the peer's stars alone; with the Milky Way (``full``); with the deep sky too, M42
#: in view (``deep``); fly's defaults, started near the Earth and looking at it (``solar``: its disc and glare)
MODES = {"stars": ["--no-solar-system", "--no-galaxy", "--no-deep-sky"],
         "full": ["--no-solar-system", "--galaxy", "--no-deep-sky"],
         "deep": ["--no-solar-system", "--galaxy"],
         "solar": ["--galaxy"]}


def _app(fov: float, mode: str) -> tuple[Any, Any]:
    from spacesim.app.cli import build_parser
    from spacesim.app.fly import FlyApp
    from spacesim.app.session import START_LOOK, SessionOptions, build_session, start_near_earth
    from spacesim.window.glfw import Window

    on = "false" if mode == "stars" else "true"  # the peer benchmark's config: names and lines but for the stars
    config = Path(tempfile.mkdtemp(prefix="fly-window-")) / "view.toml"
    config.write_text(f"[view]\nwidth = {SIZE[0]}\nheight = {SIZE[1]}\nvsync = false\nlabels = {on}\nlines = {on}\n")
    look = [] if mode == "solar" else ["--look", f"{RA},{DEC}"]
    argv = ["fly", *MODES[mode], "--config", str(config), "--stars", "hipparcos", *look, "--fov", str(fov),
            "--date", "2026-12-17T00:00:00Z"]
    args = build_parser().parse_args(argv)
    session = build_session(SessionOptions.from_args(args), default_look=START_LOOK)
    if mode == "solar":
        session = start_near_earth(session)  # fly's start without a --look: near the Earth, looking at it
    window = Window(SIZE, "spacesim", vsync=False)
    return window, FlyApp(window, session, galaxy=session.galaxy, deep_sky="--no-deep-sky" not in MODES[mode])


PARTS = ("poll", "ticks", "hud text", "draw calls", "stars", "tone map", "copy", "hud", "swap", "size query", "title")
#: ``FLY_WINDOW_XPID``: the X server's process id, whose CPU time is counted with this process's (a window's
#: frame makes the server copy the image: work on this machine that this process's CPU time does not show)
XPID_ENV = "FLY_WINDOW_XPID"


def _cpu() -> float:
    """CPU seconds of this process (all of llvmpipe's threads) and of the X server (``FLY_WINDOW_XPID``)."""
    total = time.process_time()
    pid = os.environ.get(XPID_ENV)
    if pid:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return total


def _timed(obj: Any, name: str, label: str, acc: dict[str, float]) -> None:
    f = getattr(obj, name)

    def timed(*a: Any, **k: Any) -> Any:
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            acc[label] += time.perf_counter() - t

    setattr(obj, name, timed)


def measure(fov: float, mode: str, frames: int, blocks: int, variants: tuple[str, ...] = ("",)) -> dict[str, float]:
    """The medians (s) of the window's frames (per variant: "" as it is, "direct" / "copy" with the sprite tone
    map drawn into the window directly / through an image of its own, "one-pass" / "two-pass" with the lone stars
    drawn straight into it / every star through the HDR buffer), of the render and of the clear-only
    frame, wall and CPU, and the means of the loop's parts."""
    from spacesim.app.layers import frame_of
    from spacesim.gpu.context import ImageTarget
    from spacesim.render.layer import RenderTarget

    window, app = _app(fov, mode)
    try:
        ctx = app.ctx
        acc: dict[str, float] = defaultdict(float)
        _timed(window, "poll", "poll", acc)
        _timed(app.sim, "tick", "ticks", acc)
        _timed(app, "_refresh_text", "hud text", acc)
        _timed(app.layers.stack, "draw", "draw calls", acc)
        _timed(window, "swap", "swap", acc)
        _timed(window, "framebuffer_size", "size query", acc)
        _timed(window, "set_title", "title", acc)
        _timed(app.renderer, "_draw_stars", "stars", acc)
        _timed(app.renderer, "_tone_map", "tone map", acc)
        _timed(app.hud_layer, "draw", "hud", acc)
        _timed(ctx, "copy_framebuffer", "copy", acc)  # the sprite tone map's copy into the window, where made
        for _ in range(30):  # warm: the marks' layout, the galaxy's map, the HUD's first text
            app.frame()
        parts: dict[str, list[float]] = defaultdict(list)
        whole: dict[str, list[float]] = defaultdict(list)
        render: list[float] = []
        clear: list[float] = []
        cpu: dict[str, list[float]] = defaultdict(list)  # per frame, one value per block
        with ImageTarget(ctx, SIZE) as image:
            assert image.fbo is not None
            for _ in range(blocks):
                for variant in variants:  # the window's frames, in each variant of the sprite tone map's target
                    if variant in ("direct", "copy"):
                        app.renderer.window_direct = variant == "direct"
                    elif variant:  # the lone stars in one pass, or every star through the HDR buffer
                        app.renderer.direct_sprites = variant == "one-pass"
                    c0 = _cpu()
                    last = time.perf_counter()
                    for _ in range(frames):
                        acc.clear()
                        app.frame()
                        now = time.perf_counter()
                        whole[variant].append(now - last)
                        last = now
                        for k in PARTS:
                            parts[f"{variant} {k}".strip()].append(acc.get(k, 0.0))
                    cpu[f"window {variant}".strip()].append((_cpu() - c0) / frames)
                frame = frame_of(app.sim, SIZE)
                ctx.finish()
                c0 = _cpu()
                for _ in range(frames // 2):
                    t = time.perf_counter()
                    app.layers.stack.draw(frame, RenderTarget(image.fbo))
                    ctx.finish()
                    render.append(time.perf_counter() - t)
                cpu["render"].append((_cpu() - c0) / (frames // 2))
                screen = window.framebuffer()
                ctx.finish()
                c0 = _cpu()
                last = time.perf_counter()
                for _ in range(frames // 2):
                    screen.use()
                    screen.clear(0.0, 0.0, 0.0, 1.0)
                    window.swap()
                    now = time.perf_counter()
                    clear.append(now - last)
                    last = now
                cpu["clear"].append((_cpu() - c0) / (frames // 2))
        out = {"render": statistics.median(render), "clear": statistics.median(clear)}
        out.update({f"window {k}".strip(): statistics.median(v) for k, v in whole.items()})
        out.update({f"{k} cpu": statistics.median(v) for k, v in cpu.items()})
        out.update({k: statistics.fmean(v) for k, v in parts.items()})
        return out
    finally:
        app.release()
        window.destroy()


def _xvfb() -> tuple[subprocess.Popen[bytes], str]:
    """A 1280x720 Xvfb with GLX of our own: (the process, its display)."""
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", f"{SIZE[0]}x{SIZE[1]}x24", "+extension",
                             "GLX", "-nolisten", "tcp"], pass_fds=(w,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r) as f:
        number = f.readline().strip()
    if not number:
        proc.kill()
        raise SystemExit("fly_window: Xvfb did not start")
    return proc, f":{number}"


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fovs", type=float, nargs="+", default=[40.0, 60.0, 120.0])
    ap.add_argument("--mode", choices=tuple(MODES), default="stars")
    ap.add_argument("--frames", type=int, default=150)
    ap.add_argument("--blocks", type=int, default=3)
    ap.add_argument("--ab", metavar="TREE", help="A/B: alternate runs of this script on TREE's spacesim (A) and on "
                    "$PYTHONPATH's (B), --rounds times, each in its own Xvfb")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--copy-ab", action="store_true", help="in each block, the window's frames twice: the tone "
                    "map into the window directly, then through an image of its own and a copy")
    ap.add_argument("--direct-ab", action="store_true", help="in each block, the window's frames twice: the lone "
                    "stars drawn in one pass (one-pass), then every star through the HDR buffer (two-pass)")
    a = ap.parse_args(argv)
    if a.ab:
        rest = [x for x in argv if x not in ("--ab", a.ab)]
        trees = {"A": a.ab, "B": os.environ.get("PYTHONPATH", ".")}
        for rnd in range(a.rounds):
            for name, tree in trees.items():
                out = subprocess.run([sys.executable, __file__, *rest, "--rounds", "1"], capture_output=True,
                                     text=True, env={**os.environ, "PYTHONPATH": tree})
                for line in out.stdout.splitlines()[1:]:
                    print(f"round {rnd + 1} {name}: {line}", flush=True)
                if out.returncode:
                    print(out.stderr[-2000:], file=sys.stderr)
                    return out.returncode
        return 0
    if shutil.which("Xvfb") is None:
        print("fly_window: needs Xvfb (apt-get install xvfb)", file=sys.stderr)
        return 3
    xvfb, display = _xvfb()
    os.environ.update(DISPLAY=display, PYGLFW_LIBRARY_VARIANT="x11")
    os.environ.pop("WAYLAND_DISPLAY", None)
    os.environ[XPID_ENV] = str(xvfb.pid)
    try:
        print(f"{a.mode}, {SIZE[0]}x{SIZE[1]} window, medians of {a.blocks}x{a.frames} frames (ms; the loop's parts: "
              f"means); load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}", flush=True)
        variants = ("direct", "copy") if a.copy_ab else ("one-pass", "two-pass") if a.direct_ab else ("",)
        for fov in a.fovs:
            r = measure(fov, a.mode, a.frames, a.blocks, variants)
            rd, c, rc, cc = r.pop("render"), r.pop("clear"), r.pop("render cpu"), r.pop("clear cpu")
            for v in variants:
                name = f"window {v}".strip()
                w, wc = r.pop(name), r.pop(f"{name} cpu")
                print(f"{a.mode:5s} {fov:3.0f}° {v:6s}  wall: window {1e3 * w:5.2f} render {1e3 * rd:5.2f} overhead "
                      f"{1e3 * (w - rd):5.2f} clear-only {1e3 * c:4.2f}   cpu: window {1e3 * wc:5.2f} render "
                      f"{1e3 * rc:5.2f} overhead {1e3 * (wc - rc):5.2f} clear-only {1e3 * cc:4.2f}", flush=True)
            for v in variants:
                parts = ", ".join(f"{k} {1e3 * r[f'{v} {k}'.strip()]:.2f}" for k in PARTS)
                print(f"{'':10s}{v:6s}  loop parts (wall, means over the window's frames): {parts}", flush=True)
    finally:
        xvfb.terminate()
        xvfb.wait(10)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
