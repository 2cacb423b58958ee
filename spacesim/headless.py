"""Headless rendering: an EGL standalone context with its own RGBA8 framebuffer, same StarRenderer inside;
and :class:`HeadlessWindow`, the frame loop's second window backend (injected input, settable clock).

No display is needed (Mesa llvmpipe works). An EGL standalone context has no default framebuffer,
so this backend always renders into its own, and flips the rows on read-back: ``render`` returns
(H, W, 3) uint8 with row 0 at the TOP of the image, the way a PNG stores it.
"""
from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import moderngl
import numpy as np

from spacesim.controls import is_key_name
from spacesim.errors import EnvironmentProblem, UsageError
from spacesim.paths import atomic_write
from spacesim.render import Camera, RenderSettings, StarRenderer, release_framebuffer
from spacesim.stars import StarField
from spacesim.vocabulary import IMAGE_SUFFIXES, format_for_suffix
from spacesim.windowing import MOUSE_LEFT, WindowEvents

__all__ = ["HeadlessRenderer", "HeadlessWindow", "ImageTarget", "create_context", "image_format", "save_image",
           "save_png"]

#: zlib level for PNGs: 3 encodes a 1280x720 sky in ~2/3 of the time of Pillow's default 6 for ~25 % more
#: bytes — F12 runs inside the frame loop, where a 12 ms shorter hitch matters more than 30 KiB
PNG_LEVEL = 3
GL_FIX = "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri"


def _found_renderer() -> str | None:
    """What an EGL context *without* the 3.3 requirement reports ("OpenGL 3.0 (llvmpipe …)"), or None."""
    try:
        probe = moderngl.create_standalone_context(backend="egl", require=100)  # type: ignore[arg-type]
    except Exception:
        return None
    try:
        info = probe.info
        return f"OpenGL {probe.version_code / 100:.1f} ({info.get('GL_RENDERER', 'unknown renderer')})"
    finally:
        probe.release()


def create_context() -> moderngl.Context:
    """A standalone OpenGL ≥ 3.3 core context over EGL, or EnvironmentProblem (exit 3) with the fix.

    The message names the failure, and the renderer found when one answers below 3.3.
    """
    os.environ.setdefault("EGL_LOG_LEVEL", "fatal")  # Mesa's own warnings would break the one-line rule
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=330)  # type: ignore[arg-type]
    except Exception as e:
        failure = " ".join(str(e).split()) or type(e).__name__
        found = _found_renderer()
        what = f"found only {found}, OpenGL 3.3 core is needed" if found else "no EGL display or driver"
        raise EnvironmentProblem(
            f"no headless OpenGL 3.3 context via EGL ({failure}; {what}) — "
            f"install the EGL and Mesa drivers: {GL_FIX}"
        ) from None
    if ctx.version_code < 330:  # pragma: no cover - require=330 normally refuses already
        version = ctx.version_code
        ctx.release()
        raise EnvironmentProblem(f"OpenGL {version / 100:.1f} is below the 3.3 needed — {GL_FIX}")
    return ctx


class ImageTarget:
    """An RGBA8 framebuffer to render into and read back as (H, W, 3) uint8 with row 0 at the top.

    The headless backend keeps one; the window's F12 makes one for the screenshot and drops it.
    """

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int]) -> None:
        self.ctx = ctx
        w, h = (int(v) for v in size)
        self.size = (w, h)
        self._rbo: moderngl.Renderbuffer | None = ctx.renderbuffer((w, h), 4)
        try:
            self.fbo: moderngl.Framebuffer | None = ctx.framebuffer(color_attachments=[self._rbo])
        except BaseException:
            self._rbo.release()
            raise

    @property
    def live_objects(self) -> int:
        return sum(o is not None for o in (self.fbo, self._rbo))

    def read(self) -> np.ndarray:
        assert self.fbo is not None
        w, h = self.size
        data = self.fbo.read(components=3, alignment=1)
        return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)[::-1].copy()  # GL rows go bottom-up

    def release(self) -> None:
        """Unbind-then-release (see ``render.release_framebuffer``); idempotent."""
        if self.fbo is not None:
            release_framebuffer(self.ctx, self.fbo)
        if self._rbo is not None:
            self._rbo.release()
        self.fbo = self._rbo = None

    def __enter__(self) -> ImageTarget:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.release()


class HeadlessRenderer:
    """``StarRenderer`` into an own RGBA8 framebuffer; ``render`` returns the image as numpy."""

    def __init__(
        self,
        size: tuple[int, int],
        settings: RenderSettings | None = None,
        ctx: moderngl.Context | None = None,
    ) -> None:
        self._owns_ctx = ctx is None
        self.ctx = create_context() if ctx is None else ctx
        self._renderer: StarRenderer | None = None
        self._target: ImageTarget | None = None
        try:
            self._renderer = StarRenderer(self.ctx, size, settings)
            self._make_target(size)
        except moderngl.Error as e:
            self.release()
            detail = " ".join(str(e).split())[:120]
            if not any(w in detail for w in ("framebuffer", "texture", "renderbuffer", "memory")):
                raise
            w, h = size  # e.g. llvmpipe cannot back a 16384x16384 RGBA16F target
            raise UsageError(f"image size {w}x{h} is too large for this OpenGL ({detail})") from None
        except BaseException:
            self.release()
            raise

    def _make_target(self, size: tuple[int, int]) -> None:
        if self._target is not None:
            self._target.release()
            self._target = None
        self._target = ImageTarget(self.ctx, size)
        self.size = self._target.size

    @property
    def renderer(self) -> StarRenderer:
        if self._renderer is None:
            raise RuntimeError("HeadlessRenderer used after release()")
        return self._renderer

    @property
    def settings(self) -> RenderSettings:
        return self.renderer.settings

    @property
    def empty_reason(self) -> str | None:
        """Why the last frame is an empty sky (non-finite camera), or None."""
        return self.renderer.empty_reason

    @property
    def live_objects(self) -> int:
        own = self._target.live_objects if self._target is not None else 0
        return own + (self._renderer.live_objects if self._renderer is not None else 0)

    def set_stars(self, field: StarField) -> None:
        self.renderer.set_stars(field)

    def resize(self, size: tuple[int, int]) -> None:
        self.renderer.resize(size)
        self._make_target(size)

    def render(self, camera: Camera, stops: float = 0.0, *,
               overlay: Callable[[moderngl.Framebuffer], object] | None = None) -> np.ndarray:
        """One frame as (H, W, 3) uint8, row 0 = top of the image (``stops``: see StarRenderer.render);
        ``overlay(fbo)`` draws over the stars (the sky marks) before the read-back."""
        renderer = self.renderer
        assert self._target is not None and self._target.fbo is not None
        renderer.render(camera, self._target.fbo, stops)
        if overlay is not None:
            overlay(self._target.fbo)
        return self._target.read()

    def release(self) -> None:
        """Release the renderer, the framebuffer and (if we created it) the context; idempotent."""
        if self._renderer is not None:
            self._renderer.release()
            self._renderer = None
        if self._target is not None:
            self._target.release()
            self._target = None
        if self._owns_ctx and getattr(self, "ctx", None) is not None:
            self.ctx.release()
            self._owns_ctx = False

    def __enter__(self) -> HeadlessRenderer:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.release()


def image_format(path: str | os.PathLike[str]) -> str:
    """The Pillow format ``path``'s suffix names (PNG, JPEG, WebP, TIFF) if this Pillow can write it,
    else ``UsageError`` (exit 2) naming the suffixes that work here."""
    from PIL import Image

    Image.init()
    usable = {suffix: fmt for suffix, fmt in IMAGE_SUFFIXES.items() if fmt in Image.SAVE}
    return format_for_suffix(os.fspath(path), usable, "image", default="PNG" if _is_device(path) else None)


def _is_device(path: str | os.PathLike[str]) -> bool:
    """A character device or a pipe (``/dev/stdout``, ``/dev/full``): written in the default format."""
    import stat

    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)


def save_image(image: np.ndarray, path: str | os.PathLike[str], fmt: str | None = None) -> None:
    """Write an (H, W, 3|4) uint8 image in the format its suffix names (:func:`image_format`), atomically."""
    save_png(image, path, image_format(path) if fmt is None else fmt)


def save_png(image: np.ndarray, path: str | os.PathLike[str], fmt: str = "PNG") -> None:
    """Write an (H, W, 3|4) uint8 image as PNG (or ``fmt``), atomically (no partial file on any error)."""
    from PIL import Image

    img = np.asarray(image)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] not in (3, 4):
        raise ValueError(f"save_png needs an (H, W, 3|4) uint8 image, got {img.dtype} {img.shape}")
    if img.shape[0] == 0 or img.shape[1] == 0:
        raise UsageError("cannot write an empty image")
    pil = Image.fromarray(np.ascontiguousarray(img), "RGB" if img.shape[2] == 3 else "RGBA")
    by_format: dict[str, dict[str, Any]] = {"PNG": {"compress_level": PNG_LEVEL}, "JPEG": {"quality": 95},
                                            "WEBP": {"lossless": True}, "TIFF": {"compression": "tiff_deflate"}}
    options = by_format.get(fmt, {})
    if fmt == "JPEG" and pil.mode == "RGBA":
        pil = pil.convert("RGB")
    with atomic_write(path, "wb") as f:
        pil.save(f, format=fmt, **options)


class HeadlessWindow(WindowEvents):
    """The frame loop's window without a display: an EGL context whose own framebuffer is the screen.

    A :class:`~spacesim.windowing.WindowBackend` like the GLFW window, as moderngl-window's headless
    window is: events are injected (``inject_key``, ``inject_char``, ``inject_scroll``,
    ``inject_cursor``/``inject_button``/``inject_drag``/``inject_click``, ``inject_resize``,
    ``inject_focus``) and delivered to the handlers at the next :meth:`poll`, as GLFW delivers
    its events during ``poll_events``; the clock is :attr:`now`, set or advanced by the caller.

    The screen behaves like a real default framebuffer: its moderngl object is allocated once at the
    largest size asked so far and a resize only moves its viewport, so ``framebuffer().size`` is *not*
    the window's size after a shrink — exactly the trap of ``ctx.screen`` (issue 11, bug 2). Read it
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
