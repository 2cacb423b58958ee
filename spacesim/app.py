"""``spacesim fly`` and bare ``spacesim``: the flight demo's frame loop.

One plain loop, as in moderngl-window and arcade: **poll → ticks → render → swap**.

- *poll*: GLFW delivers key, wheel, drag and resize events through the window's callbacks; keys become
  actions in the :class:`~spacesim.controls.InputState` (nothing here sees a GLFW key code);
- *ticks*: :func:`~spacesim.sim.ticks_due` says how many fixed ticks real time demands; the
  simulation runs them (held keys polled every tick, design §3) and queues window commands;
- *render*: the stars through :class:`~spacesim.render.StarRenderer`, then the HUD and help overlay;
- *swap*.

The clock is the window's (``glfw.get_time``) unless a test hands in its own, and it is read here,
never inside the model. ``release()`` frees every GL object the app created.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from spacesim.camera import Camera, camera_for, look_orientation
from spacesim.config import Config, load_config
from spacesim.controls import InputState, actions_for_keys, gamepad_axes
from spacesim.controls import help_lines as binding_help
from spacesim.errors import EnvironmentProblem, UsageError
from spacesim.hud import HUD_REFRESH_S, HudState, Overlay, TextPanel, hud_lines
from spacesim.quaternion import Quaternion
from spacesim.render import RenderSettings, StarRenderer
from spacesim.sim import Simulation, ticks_due
from spacesim.stars import StarField, load_field

if TYPE_CHECKING:
    from spacesim.flight import FlightRecorder
    from spacesim.window import Window

__all__ = ["START_LOOK", "FlyApp", "default", "fly", "start_pose"]

#: The start pose: at the Sun, looking at Orion (RA 83.8°, Dec −1°) with north up.
START_LOOK = (83.8, -1.0, 0.0)
MESSAGE_S = 4.0
#: issue 14: ``SPACESIM_QUIT_AFTER_S=N`` ends ``fly`` N seconds after it started drawing (peer benchmark)
QUIT_AFTER_ENV = "SPACESIM_QUIT_AFTER_S"


def start_pose() -> tuple[tuple[float, float, float], Quaternion]:
    return (0.0, 0.0, 0.0), look_orientation(*START_LOOK)


def star_names_for(field: StarField) -> dict[int, str]:
    """HIP → proper name for the real sky (empty for the procedural one)."""
    if field.source != "hipparcos":
        return {}
    from spacesim.catalog import star_names

    return dict(star_names())


def screenshot_dir() -> Path:
    """Where F12 writes: ``$SPACESIM_SCREENSHOT_DIR`` or ``./screenshots``."""
    return Path(os.environ.get("SPACESIM_SCREENSHOT_DIR") or "screenshots")


class FlyApp:
    """The demo: a window, a simulation, a renderer, a HUD. Drive it with :meth:`run` or :meth:`frame`."""

    def __init__(
        self,
        window: Window,
        config: Config,
        field: StarField,
        *,
        camera_model: str = "quaternion",
        settings: RenderSettings | None = None,
        recorder_path: str | None = None,
        stars_header: dict[str, Any] | None = None,
        clock: Callable[[], float] | None = None,
        shots: Path | None = None,
        start: tuple[tuple[float, float, float], Quaternion] | None = None,
    ) -> None:
        self.window = window
        self.config = config
        self.field = field
        self.ctx = window.ctx
        self.clock = clock or window.time
        self.shots = shots or screenshot_dir()
        self.inputs = InputState()
        self.key_actions = actions_for_keys(config.bindings)
        position, orientation = start if start is not None else start_pose()
        camera = camera_for(camera_model, position, orientation)  # the CLI allows only the two models
        self.settings = settings or config.render_settings()
        self.recorder: FlightRecorder | None = None
        self.sim = self._make_sim(camera)
        if recorder_path is not None:
            from spacesim.flight import FlightRecorder, make_header

            view = {"fov": self.settings.fov_deg, "exposure": self.settings.exposure,
                    "limiting_mag": self.settings.limiting_mag, "size": list(window.framebuffer_size())}
            header = make_header(position, orientation, camera=camera_model, tick_rate=config.tick_rate,
                                 settings=config.sim, stars=stars_header, view=view)
            self.recorder = FlightRecorder(recorder_path, header).attach(self.sim)
        size = window.framebuffer_size()
        self.renderer = StarRenderer(self.ctx, size, self.settings)
        self.renderer.set_stars(field)
        self.overlay = Overlay(self.ctx)
        self.hud = TextPanel()
        self.help = TextPanel(background=(0, 0, 20, 200))
        self.show_help = False
        self.show_hud = True
        self.message: str | None = None
        self._message_until = 0.0
        self._next_hud = 0.0
        self._frame_ms = 0.0
        self._last_pad: tuple[float, ...] | None = None
        self._acc = 0.0
        self._last = self.clock()
        self.frames = 0
        self.running = True
        self.screenshots: list[Path] = []
        window.on_key = self.on_key
        window.on_scroll = self.sim.scroll
        window.on_drag = self.sim.look_delta
        window.on_resize = self.on_resize
        self.on_resize(*size)
        self._update_title()

    def _make_sim(self, camera: Camera) -> Simulation:
        """The simulation flies over this app's star field, so T (target) and G (autopilot) replay exactly."""
        return Simulation(camera, self.config.sim, self.config.tick_rate, field=self.field,
                          names=star_names_for(self.field))

    # -- input -----------------------------------------------------------------------------------
    def on_key(self, name: str, pressed: bool) -> None:
        for action in self.key_actions.get(name, ()):
            if pressed:
                self.inputs.press(action, source=name)
            else:
                self.inputs.release(action, source=name)

    def on_resize(self, width: int, height: int) -> None:
        if width <= 0 or height <= 0:
            return
        self.ctx.screen.viewport = (0, 0, width, height)
        self.renderer.resize((width, height))
        self._next_hud = 0.0

    def _poll_gamepad(self) -> None:
        pad = self.window.gamepad()
        if pad is None:
            return
        axes = gamepad_axes(*pad)
        values = tuple(axes.values())
        if values != self._last_pad:  # only changes are fed (and so recorded)
            self._last_pad = values
            self.sim.set_axes(**axes)

    # -- commands ----------------------------------------------------------------------------------
    def _command(self, command: str) -> None:
        if command == "quit":
            self.running = False
            self.window.close()
        elif command == "screenshot":
            path = self.screenshot()
            self.say(f"screenshot saved: {path}")
            print(f"spacesim: screenshot saved to {path}", flush=True)
        elif command == "fullscreen":
            self.window.toggle_fullscreen()
        elif command == "help":
            self.show_help = not self.show_help
        self._next_hud = 0.0

    def say(self, message: str) -> None:
        self.message = message
        self._message_until = self.clock() + MESSAGE_S
        self._next_hud = 0.0

    def capture(self) -> np.ndarray:
        """The star frame of the current pose, without HUD, as (H, W, 3) uint8 (row 0 at the top)."""
        from spacesim.headless import ImageTarget

        with ImageTarget(self.ctx, self.renderer.size) as target:
            assert target.fbo is not None
            self.renderer.render(self.sim.camera, target.fbo)
            return target.read()

    def screenshot(self) -> Path:
        """F12: the star frame as PNG in the screenshots folder; returns the path."""
        from spacesim.headless import save_png

        self.shots.mkdir(parents=True, exist_ok=True)
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        path = self.shots / f"spacesim-{stamp}-tick{self.sim.tick_count:07d}.png"
        n = 1
        while path.exists():
            path = self.shots / f"spacesim-{stamp}-tick{self.sim.tick_count:07d}-{n}.png"
            n += 1
        save_png(self.capture(), path)
        self.screenshots.append(path)
        return path

    # -- the frame -------------------------------------------------------------------------------
    def frame(self) -> None:
        """poll → ticks → render → swap."""
        self.window.poll()
        self._poll_gamepad()
        now = self.clock()
        n, self._acc = ticks_due(self._acc, now - self._last, self.config.tick_rate)
        self._last = now
        for _ in range(n):
            self.sim.tick(self.inputs)
            # commands act at the tick that raised them: an F12 image is the state after that very tick,
            # which is what a replay of the recording shows at the same tick
            for command in self.sim.take_commands():
                self._command(command)
            if not self.running:
                break
        t0 = time.perf_counter()
        self.render(now)
        self.window.swap()
        ms = 1000.0 * (time.perf_counter() - t0)
        self._frame_ms = ms if self.frames == 0 else 0.9 * self._frame_ms + 0.1 * ms
        self.frames += 1
        if self.window.should_close():
            self.running = False

    def render(self, now: float) -> None:
        screen = self.ctx.screen
        self.renderer.render(self.sim.camera, screen)
        if now >= self._next_hud:
            self._refresh_text(now)
            self._next_hud = now + HUD_REFRESH_S
        if self.show_hud and not self.show_help:
            self.overlay.draw(screen, self.hud, "top-left")
        if self.show_help:
            self.overlay.draw(screen, self.help, "center")

    def _refresh_text(self, now: float) -> None:
        if self.message is not None and now > self._message_until:
            self.message = None
        sim = self.sim
        message = self.message
        if sim.degenerate:
            message = "the pose is not finite: empty sky - press M to return to the quaternion camera"
        info = sim.target_info()
        target = info.label() if info is not None else None
        if sim.message and message is None:
            message = sim.message
        state = HudState(
            speed=sim.effective_speed,
            position=sim.camera.position,
            flight_model=sim.model,
            camera_model=sim.camera.model,
            orthonormality_error=sim.camera.orthonormality_error(),
            frame_ms=self._frame_ms,
            paused=sim.paused,
            target=target,
            message=message,
        )
        self.hud.update([*hud_lines(state), "H: help"])
        self.help.update([f"{keys}\t{label}" for keys, label in binding_help(self.config.bindings)])
        self._update_title()

    def _update_title(self) -> None:
        self.window.set_title(f"spacesim - {self.sim.camera.model} camera - {len(self.field):,} stars")

    def run(self, max_frames: int | None = None) -> int:
        """Run until quit (Esc), window close, or ``max_frames``; Ctrl-C ends it cleanly too. With
        ``SPACESIM_QUIT_AFTER_S`` set (seconds), it also ends that long after the first frame (benchmarks)."""
        quit_after = os.environ.get(QUIT_AFTER_ENV)
        deadline = None
        if quit_after:
            try:
                deadline = time.perf_counter() + float(quit_after)
            except ValueError:
                raise UsageError(f"{QUIT_AFTER_ENV} must be a number of seconds, got {quit_after!r}") from None
        try:
            while self.running and (max_frames is None or self.frames < max_frames):
                self.frame()
                if deadline is not None and time.perf_counter() >= deadline:
                    break
        finally:
            self.close_recording()
        return 0

    def close_recording(self) -> None:
        if self.recorder is not None:
            self.recorder.close()

    def release(self) -> None:
        """Release every GL object the app created (the window owns the context itself)."""
        self.close_recording()
        self.overlay.release()
        self.renderer.release()


# -- commands --------------------------------------------------------------------------------------
def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def fly(args: argparse.Namespace) -> int:
    """``spacesim fly``: the interactive demo (exit 3 without a display, with what to do)."""
    from spacesim.window import NO_DISPLAY_FIX, Window, has_display

    config = load_config(getattr(args, "config", None))
    if not has_display():
        raise EnvironmentProblem(NO_DISPLAY_FIX)
    size = args.size or (config.view.width, config.view.height)
    source = args.stars if args.stars is not None else config.stars.source
    seed = args.seed if args.seed is not None else config.stars.seed
    field = load_field(source, seed)  # the real sky by default; procedural with one warning if missing
    settings = config.render_settings(args.fov)
    window = Window(size, "spacesim", fullscreen=args.fullscreen, vsync=config.view.vsync)
    app: FlyApp | None = None
    try:
        start = None  # issue 14: --position / --look hold a given start view
        if getattr(args, "position", None) is not None or getattr(args, "look", None) is not None:
            default_pos, default_q = start_pose()
            pos = args.position if args.position is not None else default_pos
            q = look_orientation(*args.look) if args.look is not None else default_q
            start = (pos, q)
        app = FlyApp(window, config, field, camera_model=args.camera, settings=settings,
                     recorder_path=args.record, stars_header={"source": field.source, "seed": seed},
                     start=start)
        print("spacesim: flying - H for help, Esc to quit", flush=True)
        previous = signal.signal(signal.SIGTERM, _terminate)  # `kill` ends the flight like Ctrl-C does
        try:
            return app.run()
        finally:
            signal.signal(signal.SIGTERM, previous)
    finally:
        if app is not None:
            app.release()
        window.destroy()


def default(args: argparse.Namespace) -> int:
    """Bare ``spacesim``: fly where a display exists, else render the bundled tour headlessly.

    Headless, it writes the tour's keyframe stills (quick) into a new ``spacesim-tour`` folder —
    ``spacesim-tour-2``, ``-3`` … when an earlier run's is there — and prints the command for the video.
    """
    from spacesim.cli import build_parser
    from spacesim.window import has_display

    if has_display():
        return fly(build_parser().parse_args(["fly"]))
    from spacesim import replay

    out = fresh_dir(Path("spacesim-tour"))
    print("spacesim: no display found - rendering the bundled tour flight headlessly instead", flush=True)
    paths = replay.render_tour(out, video=False)
    print(f"spacesim: {len(paths)} images of the tour written to {out.resolve()}/")
    for p in paths[:3]:
        print(f"  {p}")
    print(f"  the whole tour as a video: spacesim replay {replay.tour_path()} --out tour.mp4")
    print("  to fly yourself: `spacesim fly` on a desktop, or `xvfb-run -a spacesim fly`")
    return 0


def fresh_dir(base: Path) -> Path:
    """``base`` if it does not exist or is empty, else the first ``base-2``, ``base-3`` … that is free."""
    candidate, n = base, 1
    while candidate.exists() and (not candidate.is_dir() or any(candidate.iterdir())):
        n += 1
        candidate = base.with_name(f"{base.name}-{n}")
    return candidate
