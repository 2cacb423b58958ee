"""The frame loop's second window backend: :class:`HeadlessWindow`, an EGL context whose own framebuffer is
the screen (injected input, a settable clock)."""
from __future__ import annotations

from typing import Any

import moderngl
import numpy as np

from spacesim.flight.controls import is_key_name
from spacesim.gpu.context import ImageTarget, create_context
from spacesim.window.base import MOUSE_LEFT, WindowEvents


class HeadlessWindow(WindowEvents):
    """The frame loop's window without a display: an EGL context whose own framebuffer is the screen.

    A :class:`~spacesim.window.base.WindowBackend` like the GLFW window, as moderngl-window's headless
    window is: events are injected (``inject_key``, ``inject_char``, ``inject_scroll``,
    ``inject_cursor``/``inject_button``/``inject_drag``/``inject_click``, ``inject_resize``,
    ``inject_focus``) and delivered to the handlers at the next :meth:`poll`, as GLFW delivers
    its events during ``poll_events``; the clock is :attr:`now`, set or advanced by the caller.

    The screen behaves like a real default framebuffer: its moderngl object is allocated once at the
    largest size asked so far and a resize only moves its viewport, so ``framebuffer().size`` is *not*
    the window's size after a shrink — exactly the trap of ``ctx.screen``. Read it
    back with :meth:`read_screen`. Fullscreen switches to :attr:`monitor_size` and back.
    """

    def __init__(
        self,
        size: tuple[int, int] = (1280, 720),
        title: str = "spacesim",
        *,
        ctx: moderngl.Context | None = None,
        monitor_size: tuple[int, int] = (1280, 800),
        content_scale: tuple[float, float] = (1.0, 1.0),
        fullscreen: bool = False,
    ) -> None:
        super().__init__()
        self._owns_ctx = ctx is None
        self.ctx = create_context() if ctx is None else ctx
        self.title = title
        self.monitor_size = (int(monitor_size[0]), int(monitor_size[1]))
        self._scale = (float(content_scale[0]), float(content_scale[1]))
        self.now = 0.0
        self.fullscreen = False
        self.frames_swapped = 0
        self._closing = False
        self._pending: list[tuple[Any, ...]] = []
        self._size = (int(size[0]), int(size[1]))
        self._windowed_size = self._size
        self._gamepad: tuple[list[float], list[int]] | None = None
        self._screen: ImageTarget | None = None
        self._allocate(self._size)
        if fullscreen:
            self.toggle_fullscreen()

    # -- the screen ----------------------------------------------------------------------------------
    def _allocate(self, size: tuple[int, int]) -> None:
        w, h = size
        if self._screen is None or w > self._screen.size[0] or h > self._screen.size[1]:
            old = self._screen.size if self._screen is not None else (0, 0)
            if self._screen is not None:
                self._screen.release()
            self._screen = ImageTarget(self.ctx, (max(w, old[0]), max(h, old[1])))
        assert self._screen.fbo is not None
        self._screen.fbo.viewport = (0, 0, w, h)

    def framebuffer(self) -> moderngl.Framebuffer:
        assert self._screen is not None and self._screen.fbo is not None, "HeadlessWindow used after destroy()"
        return self._screen.fbo

    def framebuffer_size(self) -> tuple[int, int]:
        return self._size

    def read_screen(self) -> np.ndarray:
        """What the screen shows now, (H, W, 3) uint8 with row 0 at the top."""
        fbo = self.framebuffer()
        w, h = self._size
        data = fbo.read(viewport=(0, 0, w, h), components=3, alignment=1)
        return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)[::-1].copy()

    @property
    def live_objects(self) -> int:
        return self._screen.live_objects if self._screen is not None else 0

    # -- injected input (delivered at the next poll, as GLFW's poll_events delivers) -------------------
    def inject_key(self, name: str, pressed: bool) -> None:
        if not is_key_name(name):
            raise ValueError(f"unknown key name {name!r}")
        self._pending.append(("key", name, bool(pressed)))

    def inject_char(self, text: str) -> None:
        for ch in text:
            self._pending.append(("char", ord(ch)))

    def inject_scroll(self, dy: float) -> None:
        self._pending.append(("scroll", float(dy)))

    def inject_cursor(self, x: float, y: float) -> None:
        self._pending.append(("cursor", float(x), float(y)))

    def inject_button(self, button: int, pressed: bool) -> None:
        self._pending.append(("button", int(button), bool(pressed)))

    def inject_drag(self, dx: float, dy: float, start: tuple[float, float] = (0.0, 0.0)) -> None:
        """Press the left button at ``start``, move by (dx, dy), release."""
        x, y = start
        self.inject_cursor(x, y)
        self.inject_button(MOUSE_LEFT, True)
        self.inject_cursor(x + dx, y + dy)
        self.inject_button(MOUSE_LEFT, False)

    def inject_click(self, x: float, y: float, button: int = MOUSE_LEFT) -> None:
        self.inject_cursor(x, y)
        self.inject_button(button, True)
        self.inject_button(button, False)

    def inject_resize(self, width: int, height: int) -> None:
        self._pending.append(("resize", int(width), int(height)))

    def inject_focus(self, focused: bool) -> None:
        self._pending.append(("focus", bool(focused)))

    def inject_close(self) -> None:
        """What the window manager's close button does."""
        self._closing = True

    def set_gamepad(self, axes: list[float] | None, buttons: list[int] | None = None) -> None:
        self._gamepad = None if axes is None else (list(axes), list(buttons or [0] * 15))

    # -- the frame loop's calls ---------------------------------------------------------------------
    def time(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += float(seconds)

    def poll(self) -> None:
        pending, self._pending = self._pending, []
        for event in pending:
            kind = event[0]
            if kind == "key":
                self._emit_key(event[1], event[2])
            elif kind == "char":
                self._emit_char(event[1])
            elif kind == "scroll":
                self._emit_scroll(event[1])
            elif kind == "cursor":
                self._emit_cursor(event[1], event[2])
            elif kind == "button":
                self._emit_button(event[1], event[2])
            elif kind == "resize":
                self._resize(event[1], event[2])
            elif kind == "focus":
                self._emit_focus(event[1])

    def _resize(self, width: int, height: int) -> None:
        if width <= 0 or height <= 0:  # a minimised window: GLFW reports 0 × 0, the app is not told
            return
        self._size = (width, height)
        self._allocate(self._size)
        self._emit_resize(width, height)

    def swap(self) -> None:
        self.frames_swapped += 1

    def should_close(self) -> bool:
        return self._closing

    def close(self) -> None:
        self._closing = True

    def set_title(self, title: str) -> None:
        self.title = title

    def content_scale(self) -> tuple[float, float]:
        return self._scale

    def toggle_fullscreen(self) -> None:
        if self.fullscreen:
            self.fullscreen = False
            self._resize(*self._windowed_size)
        else:
            self._windowed_size = self._size
            self.fullscreen = True
            self._resize(*self.monitor_size)

    def set_cursor_captured(self, captured: bool) -> None:
        self.cursor_captured = bool(captured)
        self._cursor = None

    def gamepad(self) -> tuple[list[float], list[int]] | None:
        return self._gamepad

    def destroy(self) -> None:
        """Release the screen and (when this window made it) the context; safe to call twice."""
        if self._screen is not None:
            self._screen.release()
            self._screen = None
        if self._owns_ctx and getattr(self, "ctx", None) is not None:
            self.ctx.release()
            self._owns_ctx = False
