"""The real window loop, headless: GLFW's null platform with an OSMesa context.

The null platform delivers no input, so key events are injected at the callback layer
(``Window.inject_key`` calls the very callback GLFW would). The clock is a fake one, so "hold ↑ for
0.5 s" is exactly 0.5 s of ticks.
"""
from __future__ import annotations

import ctypes.util
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from spacesim.config import Config, parse_config
from spacesim.stars import procedural_field

pytestmark = pytest.mark.skipif(
    ctypes.util.find_library("OSMesa") is None,
    reason="the headless window loop needs OSMesa (Debian: apt-get install libosmesa6)",
)

FPS = 60.0


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture()
def sky() -> object:
    return procedural_field(seed=3, n=2000)


@pytest.fixture()
def make_app(tmp_path: Path, sky: object) -> Iterator[object]:
    from spacesim.app import FlyApp
    from spacesim.window import Window

    made: list[tuple[FlyApp, Window]] = []

    def make(config: Config | None = None, size: tuple[int, int] = (320, 200), **kw: object) -> FlyApp:
        window = Window(size, platform="null", vsync=False)
        clock = FakeClock()
        app = FlyApp(window, config or Config(), sky, clock=clock, shots=tmp_path / "shots", **kw)  # type: ignore[arg-type]
        made.append((app, window))
        return app

    yield make
    for app, window in made:
        app.release()
        window.destroy()


def step(app: object, seconds: float) -> None:
    """Run frames at 60 fps of fake time."""
    n = round(seconds * FPS)
    for _ in range(n):
        app.clock.t += 1.0 / FPS  # type: ignore[attr-defined]
        app.frame()  # type: ignore[attr-defined]


def angle(u: np.ndarray, v: np.ndarray) -> float:
    return math.atan2(float(np.linalg.norm(np.cross(u, v))), float(np.dot(u, v)))


def test_holding_up_for_half_a_second_pitches_up_by_rate_times_half_a_second(make_app: object) -> None:
    app = make_app()  # type: ignore[operator]
    cam = app.sim.camera
    fwd0, up0 = cam.forward, cam.up
    app.window.inject_key("UP", True)
    step(app, 0.5)
    app.window.inject_key("UP", False)
    step(app, 0.25)
    rate = app.config.sim.pitch_rate
    turned = angle(fwd0, app.sim.camera.forward)
    one_tick = rate / app.config.tick_rate
    assert abs(turned - rate * 0.5) <= one_tick + 1e-12
    assert np.dot(app.sim.camera.forward - fwd0, up0) > 0  # up, not down


def test_key_repeat_events_are_ignored_and_unbound_keys_do_nothing(make_app: object) -> None:
    import glfw

    app = make_app()  # type: ignore[operator]
    q0 = app.sim.camera.orientation_matrix()
    win = app.window
    win._key_callback(None, glfw.KEY_UP, 0, glfw.REPEAT, 0)  # repeat alone must not start a turn
    win.inject_key("F5", True)
    step(app, 0.2)
    assert np.array_equal(app.sim.camera.orientation_matrix(), q0)


def test_step_mode_gives_one_step_per_press(make_app: object) -> None:
    cfg = parse_config("[flight]\nstep_mode = true\nstep_angle = 2.0\n", "test.toml")
    app = make_app(cfg)  # type: ignore[operator]
    fwd0 = app.sim.camera.forward
    for _ in range(3):
        app.window.inject_key("LEFT", True)
        step(app, 0.3)  # held for 36 ticks: still one step
        app.window.inject_key("LEFT", False)
        step(app, 0.05)
    assert math.isclose(angle(fwd0, app.sim.camera.forward), math.radians(6.0), abs_tol=1e-12)


def test_pause_freezes_the_pose(make_app: object) -> None:
    app = make_app()  # type: ignore[operator]
    app.window.inject_key("W", True)
    app.window.inject_key("E", True)
    step(app, 0.1)
    app.window.inject_key("P", True)
    app.window.inject_key("P", False)
    step(app, 1 / FPS)
    view = app.sim.camera.view_matrix()
    ticks = app.sim.tick_count
    step(app, 0.5)
    assert app.sim.tick_count > ticks  # time goes on
    assert np.array_equal(app.sim.camera.view_matrix(), view)  # the pose does not
    app.window.inject_key("P", True)
    app.window.inject_key("P", False)
    step(app, 0.1)
    assert not np.array_equal(app.sim.camera.view_matrix(), view)


def test_resize_updates_viewport_and_projection(make_app: object) -> None:
    app = make_app(size=(320, 200))  # type: ignore[operator]
    step(app, 0.05)
    app.window.inject_resize(400, 400)
    step(app, 0.05)
    assert app.window.framebuffer_size() == (400, 400)
    assert app.renderer.size == (400, 400)
    assert tuple(app.ctx.screen.viewport) == (0, 0, 400, 400)
    # the aspect ratio of the projection follows: a square view shows a square frame
    img = app.capture()
    assert img.shape == (400, 400, 3)


def test_f12_writes_the_same_png_as_a_headless_shot(make_app: object, sky: object) -> None:
    from PIL import Image

    from spacesim.headless import HeadlessRenderer

    app = make_app(size=(320, 200))  # type: ignore[operator]
    app.window.inject_key("RIGHT", True)
    app.window.inject_key("W", True)
    step(app, 0.3)
    app.window.inject_key("RIGHT", False)
    app.window.inject_key("W", False)
    app.window.inject_key("F12", True)
    app.window.inject_key("F12", False)
    step(app, 1 / FPS)
    assert len(app.screenshots) == 1
    shot = np.asarray(Image.open(app.screenshots[0]).convert("RGB"))
    assert shot.max() > 100, "the screenshot must show stars"
    with HeadlessRenderer((320, 200), app.settings) as hr:
        hr.set_stars(sky)
        expected = hr.render(app.sim.camera)
    assert np.array_equal(shot, expected)


def test_escape_quits_and_help_toggles(make_app: object) -> None:
    app = make_app()  # type: ignore[operator]
    app.window.inject_key("H", True)
    app.window.inject_key("H", False)
    step(app, 1 / FPS)
    assert app.show_help
    assert app.help.image is not None
    app.window.inject_key("ESCAPE", True)
    step(app, 1 / FPS)
    assert not app.running
    assert app.window.should_close()


def test_m_switches_camera_model_keeping_the_pose(make_app: object) -> None:
    app = make_app()  # type: ignore[operator]
    app.window.inject_key("Q", True)
    step(app, 0.2)
    app.window.inject_key("Q", False)
    step(app, 1 / FPS)
    view = app.sim.camera.view_matrix()
    app.window.inject_key("M", True)
    app.window.inject_key("M", False)
    step(app, 1 / FPS)
    assert app.sim.camera.model == "matrix"
    assert np.allclose(app.sim.camera.view_matrix(), view, atol=1e-12)


def test_hud_is_drawn_over_the_stars(make_app: object) -> None:
    app = make_app(size=(320, 200))  # type: ignore[operator]
    step(app, 0.1)
    screen = np.frombuffer(app.ctx.screen.read(components=3), dtype=np.uint8).reshape(200, 320, 3)[::-1]
    stars_only = app.capture()
    assert app.hud.image is not None
    h, w = app.hud.image.shape[:2]
    region = (slice(10, 10 + h), slice(10, 10 + w))
    assert not np.array_equal(screen[region], stars_only[region]), "the HUD text must be on screen"
    assert screen[region].max() > 200


def test_release_frees_everything(tmp_path: Path, sky: object) -> None:
    from spacesim.app import FlyApp
    from spacesim.window import Window

    window = Window((160, 100), platform="null", vsync=False)
    try:
        app = FlyApp(window, Config(), sky, clock=FakeClock(), shots=tmp_path)  # type: ignore[arg-type]
        app.frame()
        assert app.renderer.live_objects > 0
        app.release()
        assert app.renderer.live_objects == 0
        assert app.overlay.live_objects == 0
        assert window.ctx.error == "GL_NO_ERROR"
    finally:
        window.destroy()


def test_t_targets_the_star_at_the_centre_and_g_flies_there() -> None:
    from spacesim.catalog import load_hipparcos_field

    sky = load_hipparcos_field()
    from spacesim.app import FlyApp
    from spacesim.window import Window

    window = Window((320, 200), platform="null", vsync=False)
    try:
        app = FlyApp(window, Config(), sky, clock=FakeClock())
        step(app, 0.1)
        app.window.inject_key("T", True)
        app.window.inject_key("T", False)
        step(app, 0.3)
        info = app.sim.target_info()
        assert info is not None
        # the start view is Orion's belt: the pick is one of its named stars, and the HUD says so
        assert info.label().split()[0] in ("Alnilam", "Mintaka", "Alnitak")
        hud_text = app.hud._text or ""
        assert "target" in hud_text and info.label().split()[0] in hud_text
        app.window.inject_key("G", True)
        app.window.inject_key("G", False)
        for _ in range(200):  # 0.25 s of ticks per frame at most: ≤ 50 s of flight
            app.clock.t += 0.25
            app.frame()
            if app.sim.target_info().distance_pc < 0.0101:
                break
        target = app.sim.target_info()
        assert abs(target.distance_pc - 0.01) < 1e-6  # stops at the safe distance, no overshoot
        app.release()
    finally:
        window.destroy()


def test_recorded_flight_replays_bit_identically_and_ends_on_the_f12_frame(
    tmp_path: Path, sky: object, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 6: record through the real loop (injected keys), replay headlessly, compare."""
    from PIL import Image

    from spacesim.app import FlyApp
    from spacesim.cli import main
    from spacesim.flight import read_flight, replay_pose
    from spacesim.window import Window

    record = tmp_path / "flight.jsonl"
    window = Window((320, 200), platform="null", vsync=False)
    try:
        app = FlyApp(window, Config(), sky, clock=FakeClock(), shots=tmp_path / "shots",  # type: ignore[arg-type]
                     recorder_path=str(record), stars_header={"source": "procedural", "seed": 3})
        script = [("UP", 0.3), ("W", 0.4), ("Q", 0.2), ("LEFT", 0.5), ("LEFT_SHIFT", 0.2)]
        for key, seconds in script:
            window.inject_key(key, True)
            step(app, seconds)
            window.inject_key(key, False)
            step(app, 0.05)
        window.inject_key("M", True)  # switch models mid-flight: the replay must follow
        window.inject_key("M", False)
        window.inject_key("RIGHT", True)
        step(app, 0.25)
        window.inject_key("RIGHT", False)
        window.inject_key("F12", True)  # F12 and Esc land in the same tick: the screenshot is the last state
        window.inject_key("ESCAPE", True)
        step(app, 1 / FPS)
        assert not app.running
        live = app.sim.camera
        live_view = live.view_matrix()
        app.release()
    finally:
        window.destroy()

    flight = read_flight(record)
    assert flight.header.camera == "quaternion"
    replayed = replay_pose(flight)
    assert replayed.model == live.model == "matrix"
    assert np.array_equal(replayed.view_matrix(), live_view), "the replay must be bit-identical"

    import spacesim.replay as replay_mod

    out = tmp_path / "frames"
    monkeypatch.setattr(replay_mod, "load_field", lambda source, seed=1: sky)  # the small test sky
    assert main(["replay", str(record), "--out", str(out), "--size", "320x200", "--fps", "10"]) == 0
    frames = sorted(out.glob("*.png"))
    assert len(frames) >= 2
    last = np.asarray(Image.open(frames[-1]).convert("RGB"))
    (shot_path,) = sorted((tmp_path / "shots").glob("*.png"))
    shot = np.asarray(Image.open(shot_path).convert("RGB"))
    assert shot.max() > 100
    assert np.array_equal(last, shot), "the last replayed frame must equal the F12 screenshot"


def test_gamepad_stick_yaws_through_the_app(make_app: object, monkeypatch: pytest.MonkeyPatch) -> None:
    """GLFW's gamepad state (right stick pushed right) → yaw right, only while outside the dead zone."""
    app = make_app()  # type: ignore[operator]
    right0, fwd0 = app.sim.camera.right, app.sim.camera.forward
    axes = [0.0, 0.0, 0.8, 0.0, -1.0, -1.0]  # right stick x = 0.8, triggers at rest
    monkeypatch.setattr(app.window, "gamepad", lambda: (axes, [0] * 15))
    step(app, 0.5)
    turned = app.sim.camera.forward - fwd0
    assert np.dot(turned, right0) > 0.01  # yaw right: forward swings toward +right
    # a stick inside the dead zone does nothing
    view = app.sim.camera.view_matrix()
    axes[2] = 0.05
    step(app, 0.3)
    assert np.array_equal(app.sim.camera.view_matrix(), view)


def test_home_resets_to_the_start_pose(make_app: object) -> None:
    app = make_app()  # type: ignore[operator]
    start = app.sim.camera.view_matrix()
    for key in ("W", "UP", "E"):
        app.window.inject_key(key, True)
    step(app, 0.4)
    for key in ("W", "UP", "E"):
        app.window.inject_key(key, False)
    assert not np.allclose(app.sim.camera.view_matrix(), start)
    app.window.inject_key("HOME", True)
    app.window.inject_key("HOME", False)
    step(app, 1 / FPS)
    assert np.array_equal(app.sim.camera.view_matrix(), start)


def test_closing_the_window_ends_the_recording(tmp_path: Path, sky: object) -> None:
    import glfw

    from spacesim.app import FlyApp
    from spacesim.flight import read_flight
    from spacesim.window import Window

    record = tmp_path / "f.jsonl"
    window = Window((160, 100), platform="null", vsync=False)
    try:
        clock = FakeClock()
        app = FlyApp(window, Config(), sky, clock=clock, recorder_path=str(record))  # type: ignore[arg-type]
        window.inject_key("W", True)
        for _ in range(20):
            clock.t += 1 / FPS
            app.frame()
        glfw.set_window_should_close(window._handle, True)  # what the close button does
        assert app.run() == 0  # returns at once, and closes the recording
        ticks = app.sim.tick_count
        app.release()
    finally:
        window.destroy()
    flight = read_flight(record)
    assert not flight.warnings
    assert flight.end_tick == ticks


def test_fly_config_errors_exit_2_naming_the_entry(tmp_path: Path) -> None:
    import subprocess
    import sys

    bad = tmp_path / "bad.toml"
    for text, needles in (
        ('[keys]\nwarp = "W"\n', ("warp", "forward")),          # unknown action, lists the valid ones
        ('[keys]\nforward = "WW"\n', ("WW", "LEFT_SHIFT")),      # unknown key name, lists the valid ones
        ("[flight]\nspeed = true\n", ("speed", "number")),       # wrong type
        ("[view\nfov = 1\n", ("line 1",)),                       # TOML syntax error with its line
    ):
        bad.write_text(text)
        r = subprocess.run([sys.executable, "-m", "spacesim", "fly", "--config", str(bad)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, r.stderr
        line = r.stderr.strip()
        assert len(line.splitlines()) == 1 and "Traceback" not in line
        for needle in needles:
            assert needle in line, (needle, line)


def test_mouse_wheel_doubles_the_speed_and_drag_looks_around(make_app: object) -> None:
    app = make_app()  # type: ignore[operator]
    v0 = app.sim.speed
    app.window.inject_scroll(2.0)  # two notches up: ×4
    step(app, 1 / FPS)
    assert app.sim.speed == 4.0 * v0
    app.window.inject_scroll(-1.0)
    step(app, 1 / FPS)
    assert app.sim.speed == 2.0 * v0
    right0, fwd0 = app.sim.camera.right, app.sim.camera.forward
    app.window.inject_drag(40.0, 0.0)  # drag right: the view turns right
    step(app, 1 / FPS)
    assert np.dot(app.sim.camera.forward - fwd0, right0) > 0
    up1, fwd1 = app.sim.camera.up, app.sim.camera.forward
    app.window.inject_drag(0.0, 30.0)  # drag down: the view looks down
    step(app, 1 / FPS)
    assert np.dot(app.sim.camera.forward - fwd1, up1) < 0
