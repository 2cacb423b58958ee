"""GLFW specifics of the window backend, on GLFW's null platform with an OSMesa context.

The frame loop itself is tested on the headless EGL window (``test_app.py``); what is left here is
what only the GLFW backend does: its callbacks (key codes → names, OS key repeat dropped, focus,
characters, buttons in screen coordinates), the resize through GLFW, and the default framebuffer whose
moderngl object keeps its creation size. The null platform delivers no input: the tests call the
very callbacks GLFW would. Mesa 25.1 removed OSMesa, so these skip where it is absent.
"""
from __future__ import annotations

import ctypes.util
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from spacesim.app.config import Config
from spacesim.sky.stars import procedural_field

pytestmark = pytest.mark.skipif(
    ctypes.util.find_library("OSMesa") is None,
    reason="GLFW's null platform needs an OSMesa context (libosmesa6, removed in Mesa 25.1); "
           "the frame loop is tested on EGL in test_app.py",
)

FPS = 60.0


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture()
def app(tmp_path: Path) -> Iterator[Any]:
    from spacesim.app.fly import FlyApp
    from spacesim.app.session import START_LOOK, SessionOptions, build_session
    from spacesim.window.glfw import Window

    window = Window((320, 200), platform="null", vsync=False)
    session = build_session(SessionOptions(), Config(), default_look=START_LOOK,
                            field=procedural_field(seed=3, n=2000))
    fly = FlyApp(window, session, clock=FakeClock(), shots=tmp_path / "shots")
    try:
        yield fly
    finally:
        fly.release()
        window.destroy()


def step(app: Any, seconds: float) -> None:
    for _ in range(round(seconds * FPS)):
        app.clock.t += 1.0 / FPS
        app.frame()


def test_key_repeat_events_are_ignored(app: Any) -> None:
    import glfw

    q0 = app.sim.camera.orientation_matrix()
    app.window._key_callback(None, glfw.KEY_UP, 0, glfw.REPEAT, 0)  # a repeat alone must not start a turn
    step(app, 0.2)
    assert np.array_equal(app.sim.camera.orientation_matrix(), q0)
    app.window.inject_key("UP", True)
    step(app, 0.2)
    assert not np.array_equal(app.sim.camera.orientation_matrix(), q0)


def test_glfw_callbacks_deliver_focus_chars_and_clicks(app: Any) -> None:
    import glfw

    win = app.window
    got: list[tuple[Any, ...]] = []
    win.on_char = lambda ch: got.append(("char", ch))
    win.on_click = lambda x, y, b: got.append(("click", x, y, b))
    win._char_callback(None, ord("a"))
    win._cursor_callback(None, 40.0, 30.0)  # the null window's framebuffer is its size: 1:1
    win._mouse_button_callback(None, glfw.MOUSE_BUTTON_RIGHT, glfw.PRESS, 0)
    win._mouse_button_callback(None, glfw.MOUSE_BUTTON_RIGHT, glfw.RELEASE, 0)
    assert got == [("char", "a"), ("click", 40.0, 30.0, 1)]
    win.inject_key("LEFT", True)
    step(app, 0.1)
    win.inject_focus(False)  # through GLFW's focus callback: the held key is released
    step(app, 1 / FPS)
    view = app.sim.camera.view_matrix()
    step(app, 0.3)
    assert np.array_equal(app.sim.camera.view_matrix(), view)


def test_resize_through_glfw_moves_the_default_framebuffers_viewport(app: Any) -> None:
    step(app, 0.05)
    app.window.inject_resize(400, 400)
    step(app, 0.05)
    assert app.window.framebuffer_size() == (400, 400) and app.renderer.size == (400, 400)
    assert tuple(app.window.framebuffer().viewport) == (0, 0, 400, 400)
    # moderngl's ctx.screen keeps its creation size: the reason the overlay takes the window's size
    assert tuple(app.ctx.screen.size) == (320, 200)
