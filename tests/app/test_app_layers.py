"""fly, shot and replay build their layers in one place (``spacesim.app.layers``), and the per-frame state
travels in the frame: zooming changes the frame's fov and the projection, never the session's settings."""
from __future__ import annotations

import ast
import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import spacesim
from spacesim.app import layers as app_layers
from spacesim.app.config import Config
from spacesim.sky.stars import StarField, procedural_field

APP = Path(spacesim.__file__).parent / "app"
#: the layer classes only the builder makes
LAYER_CLASSES = {"GalaxyLayer", "SkyMarks", "HudLayer", "Overlay"}


def _calls(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call):
            f = node.func
            names.add(f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else "")
    return names


def test_only_the_builder_makes_layers() -> None:
    for path in sorted(APP.glob("*.py")):
        if path.name == "layers.py":
            continue
        made = _calls(path) & LAYER_CLASSES
        assert not made, f"{path.name} makes {sorted(made)} itself instead of through spacesim.app.layers"
    assert {"build_layers"} <= _calls(APP / "fly.py")
    assert {"offscreen_layers"} <= _calls(APP / "shot.py")
    assert {"offscreen_layers"} <= _calls(APP / "replay.py")
    assert _calls(APP / "layers.py") >= LAYER_CLASSES


@pytest.fixture(scope="module")
def sky() -> StarField:
    return procedural_field(seed=3, n=1500)


@pytest.fixture()
def built(monkeypatch: pytest.MonkeyPatch) -> list[app_layers.LayerChoice]:
    """Every LayerChoice the builder is called with."""
    seen: list[app_layers.LayerChoice] = []
    real = app_layers.build_layers

    def spy(session: Any, stars: Any, choice: app_layers.LayerChoice) -> app_layers.Layers:
        seen.append(choice)
        return real(session, stars, choice)

    monkeypatch.setattr(app_layers, "build_layers", spy)
    return seen


@pytest.mark.gl
def test_shot_and_replay_draw_through_the_builder(built: list[Any], tmp_path: Path) -> None:
    from spacesim.app.cli import main

    out = tmp_path / "sky.png"
    assert main(["shot", str(out), "--stars", "procedural", "--size", "64x48", "--crosshair"]) == 0
    assert len(built) == 1 and built[0].marks is not None and built[0].marks.crosshair and built[0].galaxy is None
    from spacesim.app import replay

    paths = replay.render_tour(tmp_path / "tour", size=(64, 48), fps=1, keyframes=1, video=False, galaxy=False)
    assert len(built) == 2 and built[1] == app_layers.LayerChoice.video((64, 48), galaxy=False)
    assert len(paths) == 1 and paths[0].is_file()


@pytest.fixture()
def app(ctx: Any, sky: StarField, tmp_path: Path) -> Iterator[Any]:
    from spacesim.app.fly import FlyApp
    from spacesim.app.session import START_LOOK, SessionOptions, build_session
    from spacesim.window.headless import HeadlessWindow

    session = build_session(SessionOptions(), Config(), default_look=START_LOOK, field=sky)
    window = HeadlessWindow((160, 100), ctx=ctx)
    made = FlyApp(window, session, shots=tmp_path / "shots")
    yield made
    made.release()
    assert made.layers.stack.live_objects == 0
    window.destroy()


def _frame(app: Any) -> None:
    app.window.advance(1 / 60)
    app.frame()


@pytest.mark.gl
def test_fly_draws_its_layers_in_order(app: Any) -> None:
    stack = app.layers.stack.layers
    assert [type(layer).__name__ for layer in stack] == ["StarRenderer", "SkyMarks", "HudLayer"]
    assert stack[0] is app.renderer and stack[1] is app.marks and app.overlay is stack[2].overlay


@pytest.mark.gl
def test_zoom_changes_the_frame_never_the_session(app: Any) -> None:
    from spacesim.render.offscreen import HeadlessRenderer

    session_settings = app.session.settings
    fov0 = session_settings.fov_deg
    _frame(app)
    before = app.capture()
    app.window.inject_key("LEFT_CONTROL", True)
    app.window.inject_scroll(2.0)  # Ctrl + wheel: zoom in
    app.window.inject_key("LEFT_CONTROL", False)
    _frame(app)
    frame = app.frame_state()
    assert frame.fov_deg == app.sim.fov_deg < fov0
    assert app.session.settings is session_settings and session_settings.fov_deg == fov0  # untouched
    assert app.renderer.settings.fov_deg == frame.fov_deg  # the projection follows the frame
    zoomed = app.capture()
    assert not np.array_equal(before, zoomed)
    # the same frame drawn headlessly from the session's own settings: the frame alone carries the zoom
    with HeadlessRenderer(app.renderer.size, session_settings, ctx=app.ctx) as hr:
        hr.set_stars(app.field)
        assert np.array_equal(hr.render_frame(frame), zoomed)
        assert hr.settings.fov_deg == frame.fov_deg and session_settings.fov_deg == fov0
    with pytest.raises(dataclasses.FrozenInstanceError):
        session_settings.fov_deg = 10.0  # type: ignore[misc]
