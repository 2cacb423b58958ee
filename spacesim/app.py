"""``spacesim fly`` and bare ``spacesim``: the flight demo's frame loop.

One plain loop, as in moderngl-window and arcade: **poll → ticks → render → swap**, over a
:class:`~spacesim.windowing.WindowBackend` — the GLFW window (``window.py``) on a desktop, or the
headless EGL window (``headless.HeadlessWindow``) that the tests drive with injected input:

- *poll*: the window delivers key, character, wheel, drag, click, resize and focus events to the
  handlers this app installs; keys become actions in the :class:`~spacesim.controls.InputState`
  (nothing here sees a GLFW key code); losing the focus releases every held input (a key held during
  alt-tab would otherwise stay held);
- *ticks*: :func:`~spacesim.sim.ticks_due` says how many fixed ticks real time demands; the
  simulation runs them (held keys polled every tick, design §3) and queues window commands;
- *render*: the stars through :class:`~spacesim.render.StarRenderer` into the window's framebuffer
  at the window's size *now*, then the HUD and help overlay at that size (so text keeps its pixel
  aspect after any resize or fullscreen);
- *swap*.

Everything the run flies over — field, names, render settings, start pose, simulation — comes from
one :class:`~spacesim.session.Session`, the same builder ``replay`` uses, so a recorded flight
replays bit for bit, T (target) and G (autopilot) included.

The clock is the window's (``glfw.get_time``, or the headless window's settable one) unless a test
hands in its own, and it is read here, never inside the model. ``release()`` frees every GL object
the app created.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import os
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from spacesim.controls import InputState, actions_for_keys, gamepad_axes
from spacesim.controls import help_lines as binding_help
from spacesim.errors import EnvironmentProblem, SpacesimError
from spacesim.hud import HUD_REFRESH_S, HudState, Overlay, TextPanel, hud_lines
from spacesim.render import StarRenderer
from spacesim.session import START_LOOK, Session, SessionOptions, build_session
from spacesim.sim import ticks_due

if TYPE_CHECKING:
    from spacesim.flight import FlightRecorder
    from spacesim.windowing import WindowBackend

__all__ = ["START_LOOK", "FlyApp", "default", "fly"]

MESSAGE_S = 4.0


def screenshot_dir() -> Path:
    """Where F12 writes: ``$SPACESIM_SCREENSHOT_DIR`` or ``./screenshots``."""
    return Path(os.environ.get("SPACESIM_SCREENSHOT_DIR") or "screenshots")


class FlyApp:
    """The demo: a window, a simulation, a renderer, a HUD. Drive it with :meth:`run` or :meth:`frame`."""

    def __init__(
        self,
        window: WindowBackend,
        session: Session,
        *,
        recorder_path: str | None = None,
        clock: Callable[[], float] | None = None,
        shots: Path | None = None,
    ) -> None:
        self.window = window
        self.session = session
        self.config = session.config
        self.field = session.field
        self.settings = session.settings
        self.ctx = window.ctx
        self.clock = clock or window.time
        self.shots = shots or screenshot_dir()
        self.inputs = InputState()
        self.key_actions = actions_for_keys(self.config.bindings)
        self.recorder: FlightRecorder | None = None
        self.sim = session.simulation()
        if recorder_path is not None:
            from spacesim.flight import FlightRecorder

            header = session.flight_header(window.framebuffer_size())
            self.recorder = FlightRecorder(recorder_path, header).attach(self.sim)
        size = window.framebuffer_size()
        self.renderer = StarRenderer(self.ctx, size, self.settings)
        self.renderer.set_stars(self.field)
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
        window.on_focus = self.on_focus
        self.on_resize(*size)
        self._update_title()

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
        self.renderer.resize((width, height))
        self._next_hud = 0.0

    def on_focus(self, focused: bool) -> None:
        """Losing the focus releases every held key (their releases go to the other window)."""
        if not focused:
            self.inputs.release_all()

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
            try:
                path = self.screenshot()
            except (OSError, SpacesimError) as e:  # an unwritable folder, a full disk: say so, fly on
                reason = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
                self.say(f"screenshot failed: {reason}")
                print(f"spacesim: warning: screenshot failed: {reason}", file=sys.stderr, flush=True)
            else:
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
            self.renderer.render(self.sim.camera, target.fbo, self.sim.view_stops)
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
        screen = self.window.framebuffer()
        size = self.window.framebuffer_size()
        self.renderer.render(self.sim.camera, screen, self.sim.view_stops)
        if now >= self._next_hud:
            self._refresh_text(now)
            self._next_hud = now + HUD_REFRESH_S
        if self.show_hud and not self.show_help:
            self.overlay.draw(screen, size, self.hud, "top-left")
        if self.show_help:
            self.overlay.draw(screen, size, self.help, "center")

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
            speed=sim.actual_speed,
            set_speed=sim.effective_speed,
            position=sim.camera.position,
            flight_model=sim.model,
            camera_model=sim.camera.model,
            orthonormality_error=sim.camera.orthonormality_error(),
            frame_ms=self._frame_ms,
            paused=sim.paused,
            target=target,
            autopilot=sim.autopilot_status,
            message=message,
        )
        self.hud.update([*hud_lines(state), "H: help"])
        notes = [f"note: {w}" for w in self.config.warnings]
        self.help.update([f"{keys}\t{label}" for keys, label in binding_help(self.config.bindings)] + notes)
        self._update_title()

    def _update_title(self) -> None:
        self.window.set_title(f"spacesim - {self.sim.camera.model} camera - {len(self.field):,} stars")

    def run(self, max_frames: int | None = None) -> int:
        """Run until quit (Esc), window close, or ``max_frames``; Ctrl-C ends it cleanly too."""
        try:
            while self.running and (max_frames is None or self.frames < max_frames):
                self.frame()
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

    session = build_session(SessionOptions.from_args(args), default_look=START_LOOK)  # bad config: exit 2
    if not has_display():
        raise EnvironmentProblem(NO_DISPLAY_FIX)
    config = session.config
    size = args.size or (config.view.width, config.view.height)
    window = Window(size, "spacesim", fullscreen=args.fullscreen, vsync=config.view.vsync)
    app: FlyApp | None = None
    try:
        app = FlyApp(window, session, recorder_path=args.record)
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
    ``args.fly_args`` (set by the CLI) are ``fly``'s defaults, so this module never imports the CLI.
    """
    from spacesim.window import has_display

    if has_display():
        return fly(args.fly_args)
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
