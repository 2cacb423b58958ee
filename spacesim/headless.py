"""Headless rendering: an EGL standalone context with its own RGBA8 framebuffer, same StarRenderer inside.

No display is needed (Mesa llvmpipe works). An EGL standalone context has no default framebuffer,
so this backend always renders into its own, and flips the rows on read-back: ``render`` returns
(H, W, 3) uint8 with row 0 at the TOP of the image, the way a PNG stores it.
"""
from __future__ import annotations

import os
from typing import Any

import moderngl
import numpy as np

from spacesim.errors import EnvironmentProblem, UsageError
from spacesim.paths import atomic_write
from spacesim.render import Camera, RenderSettings, StarRenderer, release_framebuffer
from spacesim.stars import StarField

__all__ = ["HeadlessRenderer", "ImageTarget", "create_context", "save_png"]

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

    def render(self, camera: Camera, stops: float = 0.0) -> np.ndarray:
        """One frame as (H, W, 3) uint8, row 0 = top of the image (``stops``: see StarRenderer.render)."""
        renderer = self.renderer
        assert self._target is not None and self._target.fbo is not None
        renderer.render(camera, self._target.fbo, stops)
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


def save_png(image: np.ndarray, path: str | os.PathLike[str]) -> None:
    """Write an (H, W, 3|4) uint8 image as PNG, atomically (no partial file on any error)."""
    from PIL import Image

    img = np.asarray(image)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] not in (3, 4):
        raise ValueError(f"save_png needs an (H, W, 3|4) uint8 image, got {img.dtype} {img.shape}")
    if img.shape[0] == 0 or img.shape[1] == 0:
        raise UsageError("cannot write an empty image")
    pil = Image.fromarray(np.ascontiguousarray(img), "RGB" if img.shape[2] == 3 else "RGBA")
    with atomic_write(path, "wb") as f:
        pil.save(f, format="PNG", compress_level=PNG_LEVEL)
