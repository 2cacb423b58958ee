"""HUD text: drawn by Pillow only when it changes, blended over the frame where it belongs."""
from __future__ import annotations

import math

import numpy as np
import pytest

from spacesim.gpu.objects import release_framebuffer
from spacesim.render.hud import HudState, Overlay, TextPanel, hud_lines


def test_panel_redraws_only_on_change() -> None:
    panel = TextPanel()
    assert panel.update(["speed 1 pc/s"]) is True
    assert panel.update(["speed 1 pc/s"]) is False
    assert panel.renders == 1
    assert panel.update(["speed 2 pc/s"]) is True
    assert panel.renders == 2
    img = panel.image
    assert img is not None and img.dtype == np.uint8 and img.shape[2] == 4
    # text pixels are bright, the background is translucent dark, and premultiplied (rgb <= alpha)
    assert img[..., :3].max() > 200
    assert np.all(img[..., :3].astype(int) <= img[..., 3:4].astype(int) + 1)


def test_hud_lines_show_the_facts() -> None:
    s = HudState(speed=0.25, position=(0.0, 3.0, 4.0), flight_model="inertial", camera_model="matrix",
                 orthonormality_error=float("nan"), frame_ms=12.5, paused=True, target="Sirius 2.64 pc")
    text = "\n".join(hud_lines(s))
    for needle in ("0.25 pc/s", "inertial", "from Sun 5 pc", "matrix", "pose lost", "12.5 ms", "PAUSED", "Sirius"):
        assert needle in text


@pytest.mark.gl
def test_overlay_draws_text_in_its_corner_and_releases(ctx: object) -> None:
    import moderngl

    assert isinstance(ctx, moderngl.Context)
    w, h = 320, 200
    fbo = ctx.simple_framebuffer((w, h), components=4)
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 1.0)
    overlay = Overlay(ctx)
    panel = TextPanel()
    panel.update(["HUD TEXT 123"])
    overlay.draw(fbo, (w, h), panel, corner="top-left")
    img = np.frombuffer(fbo.read(components=3), dtype=np.uint8).reshape(h, w, 3)[::-1]  # row 0 = top
    assert panel.image is not None
    ph, pw = panel.image.shape[:2]
    inside = img[10:10 + ph, 10:10 + pw]
    assert inside.max() > 200, "the text must be visible"
    outside = img.copy()
    outside[10:10 + ph, 10:10 + pw] = 0
    assert outside.max() == 0, "nothing may be drawn outside the panel"
    assert overlay.live_objects == 3
    overlay.release()
    overlay.release()  # idempotent
    assert overlay.live_objects == 0
    release_framebuffer(ctx, fbo)  # unbinds first: freeing a bound FBO breaks the next one
    assert math.isfinite(float(inside.mean()))


def test_without_dejavu_the_symbols_become_ascii(monkeypatch: pytest.MonkeyPatch) -> None:
    """Pillow's built-in font has no arrows, × or −: without DejaVu they are drawn as words instead."""
    from spacesim.render import hud

    monkeypatch.setattr(hud, "_font_paths", lambda: [])
    hud._font.cache_clear()
    try:
        fallback = hud.TextPanel()
        assert fallback._symbols is False
        fallback.update(["↑ / ↓\tpitch", "speed ×2 − ÷2"])
        words = hud.TextPanel()
        words.update(["Up / Down\tpitch", "speed x2 - /2"])
        assert fallback.image is not None and words.image is not None
        assert np.array_equal(fallback.image, words.image)
    finally:
        hud._font.cache_clear()
