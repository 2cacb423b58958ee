from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from spacesim.flight.controls import InputState
from spacesim.flight.simulation import MESSAGE_SECONDS, SPEED_MAX, SPEED_MIN, SimSettings, Simulation, Sky, ticks_due
from spacesim.nav import targeting
from spacesim.seed.camera import MatrixCamera, QuaternionCamera, look_orientation
from spacesim.seed.quaternion import Quaternion
from spacesim.sky.stars import StarField, single_star


def angle(u: np.ndarray, v: np.ndarray) -> float:
    return math.acos(max(-1.0, min(1.0, float(np.dot(u, v)) / float(np.linalg.norm(u) * np.linalg.norm(v)))))


def run(sim: Simulation, keys: InputState, n: int) -> None:
    for _ in range(n):
        sim.tick(keys)


@pytest.mark.parametrize(
    ("action", "toward"),
    [("pitch_up", "up"), ("pitch_down", "-up"), ("yaw_left", "-right"), ("yaw_right", "right")],
)
def test_holding_rotates_by_rate_times_time(action: str, toward: str) -> None:
    rate = math.radians(40.0)
    sim = Simulation(QuaternionCamera(), SimSettings(pitch_rate=rate, yaw_rate=rate), sky=None)
    f0, up0, right0 = sim.camera.forward, sim.camera.up, sim.camera.right
    keys = InputState()
    keys.press(action, "K")
    run(sim, keys, 60)  # 0.5 s at 120 Hz
    keys.release(action, "K")
    run(sim, keys, 10)  # released: no more turning
    f = sim.camera.forward
    assert abs(angle(f0, f) - rate * 0.5) <= rate / 120
    target = {"up": up0, "-up": -up0, "right": right0, "-right": -right0}[toward]
    assert float(np.dot(f, target)) > 0.3  # turned the way the action says (docs/design.md, "The two cameras")


def test_roll_left_turns_up_toward_left() -> None:
    sim = Simulation(QuaternionCamera(), sky=None)
    keys = InputState()
    keys.press("roll_left")
    run(sim, keys, 30)
    assert float(np.dot(sim.camera.up, [-1.0, 0.0, 0.0])) > 0.2  # up tilts toward the old left
    assert np.allclose(sim.camera.forward, [0, 0, -1], atol=1e-12)


def test_combined_pitch_and_yaw_fixed_order() -> None:
    s = SimSettings()
    sim = Simulation(QuaternionCamera(), s, sky=None)
    keys = InputState()
    keys.press("pitch_up")
    keys.press("yaw_left")
    sim.tick(keys)
    ref = QuaternionCamera()
    ref.rotate(0, s.pitch_rate / 120)
    ref.rotate(1, s.yaw_rate / 120)
    assert tuple(sim.camera.orientation) == tuple(ref.orientation)  # type: ignore[attr-defined]


def test_step_mode_one_step_per_press() -> None:
    step = math.radians(5.0)
    sim = Simulation(QuaternionCamera(), SimSettings(step_mode=True, step_angle=step), sky=None)
    keys = InputState()
    f0 = sim.camera.forward
    keys.press("pitch_up", "UP")
    run(sim, keys, 100)  # held for a long time: still one step
    assert angle(f0, sim.camera.forward) == pytest.approx(step, abs=1e-12)
    keys.press("pitch_up", "UP")  # key repeat while held: nothing
    run(sim, keys, 5)
    keys.release("pitch_up", "UP")
    keys.press("pitch_up", "UP")
    keys.release("pitch_up", "UP")
    keys.press("pitch_up", "UP")  # two more presses in one tick: two steps
    run(sim, keys, 3)
    assert angle(f0, sim.camera.forward) == pytest.approx(3 * step, abs=1e-12)


def test_pause_freezes_pose_but_counts_ticks() -> None:
    sim = Simulation(QuaternionCamera(), SimSettings(model="inertial"), sky=None)
    keys = InputState()
    keys.press("forward")
    keys.press("yaw_left")
    run(sim, keys, 20)
    keys.press("pause")
    sim.tick(keys)
    pose = (sim.camera.position, tuple(sim.camera.orientation))  # type: ignore[attr-defined]
    v = sim.velocity.copy()
    run(sim, keys, 50)
    sim.look_delta(30, 40)
    run(sim, keys, 5)
    assert sim.paused and sim.tick_count == 76
    assert np.array_equal(sim.camera.position, pose[0])
    assert tuple(sim.camera.orientation) == pose[1]  # type: ignore[attr-defined]
    assert np.array_equal(sim.velocity, v)
    keys.press("pause")
    run(sim, keys, 2)
    assert not np.array_equal(sim.camera.position, pose[0])


def test_direct_motion_along_local_axes() -> None:
    cam = QuaternionCamera(orientation=Quaternion.from_axis_angle((0, 1, 0), math.pi / 2))
    sim = Simulation(cam, SimSettings(speed=3.0), sky=None)
    keys = InputState()
    keys.press("forward")
    run(sim, keys, 120)
    assert np.allclose(sim.camera.position, 3.0 * cam.forward, atol=1e-12)
    keys.release("forward")
    keys.press("strafe_right")
    keys.press("up")
    p = sim.camera.position
    run(sim, keys, 120)  # diagonal clipped to speed, not speed·√2
    assert np.linalg.norm(sim.camera.position - p) == pytest.approx(3.0, rel=1e-12)


def test_boost_and_speed_keys_and_scroll() -> None:
    sim = Simulation(QuaternionCamera(), SimSettings(speed=1.0, boost=10.0), sky=None)
    keys = InputState()
    keys.press("speed_up")
    keys.press("speed_up")
    sim.tick(keys)
    assert sim.speed == 4.0
    keys.press("speed_down")
    sim.tick(keys)
    assert sim.speed == 2.0
    keys.press("boost")
    keys.press("backward")
    run(sim, keys, 120)
    assert sim.camera.position[2] == pytest.approx(20.0, rel=1e-12)
    assert sim.effective_speed == 20.0
    keys.release("boost")
    sim.tick(keys)
    assert sim.effective_speed == 2.0
    sim.scroll(3)
    sim.tick(keys)
    assert sim.speed == 16.0
    sim.scroll(-1000)
    sim.tick(keys)
    assert sim.speed == SPEED_MIN
    sim.scroll(1000)
    sim.tick(keys)
    assert sim.speed == SPEED_MAX


@pytest.mark.parametrize("damping", [0.0, 0.5, 3.0])
def test_inertial_is_frame_rate_independent(damping: float) -> None:
    result = []
    for rate in (60, 120, 240):
        sim = Simulation(QuaternionCamera(), SimSettings(model="inertial", damping=damping, acceleration=2.0),
                         tick_rate=rate, sky=None)
        keys = InputState()
        keys.press("forward")
        run(sim, keys, rate)  # 1 s of thrust
        keys.release("forward")
        run(sim, keys, rate // 2)  # 0.5 s coasting
        result.append((sim.velocity.copy(), sim.camera.position))
    for v, p in result[1:]:
        assert np.allclose(v, result[0][0], rtol=1e-9, atol=1e-12)
        assert np.allclose(p, result[0][1], rtol=1e-9, atol=1e-12)
    v_exact = 2.0 * 1.0 * (1 - math.exp(-damping)) / damping * math.exp(-0.5 * damping) if damping else 2.0
    assert -result[0][0][2] == pytest.approx(v_exact, rel=1e-9)


def test_inertia_keeps_velocity_after_turning_and_stop_zeroes_it() -> None:
    sim = Simulation(QuaternionCamera(), SimSettings(model="inertial", damping=0.0), sky=None)
    keys = InputState()
    keys.press("forward")
    run(sim, keys, 60)
    keys.release("forward")
    keys.press("yaw_left")
    run(sim, keys, 120)  # turning does not steer the velocity
    v = sim.velocity.copy()
    assert v[2] < 0 and abs(v[0]) < 1e-12
    keys.press("stop")
    sim.tick(keys)
    assert np.array_equal(sim.velocity, np.zeros(3))
    p = sim.camera.position
    keys.release("yaw_left")
    run(sim, keys, 10)
    assert np.array_equal(sim.camera.position, p)


def test_toggle_inertia() -> None:
    sim = Simulation(QuaternionCamera(), sky=None)
    keys = InputState()
    assert sim.model == "direct"
    keys.press("toggle_inertia")
    sim.tick(keys)
    assert sim.model == "inertial"
    keys.press("forward")
    run(sim, keys, 5)
    keys.release("forward")
    run(sim, keys, 5)
    assert np.linalg.norm(sim.velocity) > 0  # still coasting


def test_reset_to_start_pose() -> None:
    q0 = Quaternion(1.0, 0.2, -0.3, 0.1).normalized()
    sim = Simulation(QuaternionCamera((1.0, 2.0, 3.0), q0), SimSettings(model="inertial"), sky=None)
    keys = InputState()
    keys.press("forward")
    keys.press("roll_right")
    run(sim, keys, 50)
    keys.release("forward")
    keys.release("roll_right")
    keys.press("reset")
    sim.tick(keys)
    assert tuple(sim.camera.orientation) == tuple(q0)  # type: ignore[attr-defined]
    assert sim.camera.position.tolist() == [1.0, 2.0, 3.0]
    assert np.array_equal(sim.velocity, np.zeros(3))


def test_toggle_camera_keeps_pose() -> None:
    sim = Simulation(QuaternionCamera((5.0, -1.0, 0.5)), sky=None)
    keys = InputState()
    keys.press("yaw_left")
    keys.press("pitch_up")
    keys.press("forward")
    run(sim, keys, 37)
    a, p = sim.camera.orientation_matrix(), sim.camera.position
    keys.press("toggle_camera")
    sim.tick(keys)  # the toggle comes first, then the tick's motion: compare against a reference
    assert isinstance(sim.camera, MatrixCamera)
    keys.release("yaw_left")
    keys.release("pitch_up")
    keys.release("forward")
    sim.tick(keys)
    a, p = sim.camera.orientation_matrix(), sim.camera.position
    keys.press("toggle_camera")
    sim.tick(keys)
    assert isinstance(sim.camera, QuaternionCamera)
    assert np.max(np.abs(sim.camera.orientation_matrix() - a)) < 1e-12
    assert np.max(np.abs(sim.camera.position - p)) < 1e-12
    keys.press("toggle_camera")
    sim.tick(keys)
    assert np.max(np.abs(sim.camera.orientation_matrix() - a)) < 1e-12


def test_toggle_camera_recovers_from_nan() -> None:
    sim = Simulation(MatrixCamera((1.0, 0.0, 0.0)), sky=None)
    keys = InputState()
    keys.press("yaw_right")
    run(sim, keys, 10)
    keys.release("yaw_right")
    sim.tick(keys)
    good_a, good_p = sim.camera.orientation_matrix(), sim.camera.position
    sim.camera._a = np.full((3, 3), np.nan)  # type: ignore[attr-defined]  # what 10⁵ literal steps do
    keys.press("forward")
    run(sim, keys, 10)  # a non-finite pose is frozen, nothing raises
    assert sim.degenerate
    keys.release("forward")
    keys.press("toggle_camera")
    sim.tick(keys)
    assert isinstance(sim.camera, QuaternionCamera) and not sim.degenerate
    assert np.max(np.abs(sim.camera.orientation_matrix() - good_a)) < 1e-12
    assert np.array_equal(sim.camera.position, good_p)


def test_window_commands_are_queued() -> None:
    sim = Simulation(QuaternionCamera(), sky=None)
    keys = InputState()
    for a in ("screenshot", "quit", "help", "fullscreen", "target", "autopilot", "pause"):
        keys.press(a)
    sim.tick(keys)
    # target and autopilot belong to the simulation (replays reproduce them), not to the window
    assert sim.take_commands() == ["screenshot", "quit", "help", "fullscreen"]
    assert sim.take_commands() == []
    assert sim.target is None and not sim.autopilot_engaged
    assert sim.message == "no target: press T"  # no field: T could not pick, so G says why


def test_mouse_look_and_gamepad() -> None:
    s = SimSettings(mouse_sensitivity=math.radians(0.1), dead_zone=0.2)
    sim = Simulation(QuaternionCamera(), s, sky=None)
    sim.look_delta(100.0, 0.0)  # drag right: turn right by 10°
    sim.tick()
    assert angle(sim.camera.forward, np.array([0.0, 0.0, -1.0])) == pytest.approx(math.radians(10), abs=1e-12)
    assert sim.camera.forward[0] > 0
    sim.look_delta(0.0, 50.0)  # drag down: look down
    sim.tick()
    assert sim.camera.forward[1] < 0
    sim2 = Simulation(QuaternionCamera(), s, sky=None)
    sim2.set_axes(pitch=0.1, strafe=-0.15)  # inside the dead zone: nothing
    run(sim2, InputState(), 10)
    assert tuple(sim2.camera.orientation) == (1.0, 0.0, 0.0, 0.0)  # type: ignore[attr-defined]
    assert sim2.camera.position.tolist() == [0.0, 0.0, 0.0]
    sim2.set_axes(thrust=1.0, pitch=1.0)
    run(sim2, InputState(), 120)
    assert sim2.camera.position[1] > 0  # flew forward while pitching up
    assert angle(sim2.camera.forward, np.array([0.0, 0.0, -1.0])) == pytest.approx(s.pitch_rate, abs=1e-9)
    sim2.set_axes(thrust=float("nan"))  # a bad value counts as zero
    p = sim2.camera.position
    run(sim2, InputState(), 3)
    assert np.array_equal(sim2.camera.position, p)


def test_input_hook_sees_every_applied_input() -> None:
    seen: list[tuple[int, str, object]] = []
    sim = Simulation(QuaternionCamera(), on_input=lambda t, k, v: seen.append((t, k, v)), sky=None)
    keys = InputState()
    sim.tick(keys)
    keys.press("forward")
    sim.scroll(1)
    sim.tick(keys)
    sim.look_delta(2, 3)
    sim.look_delta(1, 1)
    sim.set_axes(yaw=0.5)
    sim.set_axes(yaw=0.5)
    keys.release("forward")
    sim.tick(keys)
    sim.set_axes(yaw=0.5)  # unchanged: not reported again
    sim.tick(keys)
    assert seen == [(1, "press", "forward"), (1, "scroll", 1.0), (2, "release", "forward"),
                    (2, "look", [3.0, 4.0]), (2, "axes", [0.0, 0.5, 0.0, 0.0, 0.0, 0.0])]


def test_ticks_due() -> None:
    acc, total = 0.0, 0
    for _ in range(1000):  # 1000 frames of 1/60 s at 120 Hz → 2000 ticks
        n, acc = ticks_due(acc, 1 / 60)
        total += n
    assert total in (1999, 2000)
    assert ticks_due(0.0, 5.0) == (30, 0.0)
    assert ticks_due(0.0, -1.0) == (0, 0.0)
    assert ticks_due(float("nan"), float("inf")) == (0, 0.0)


def test_settings_validation() -> None:
    assert SimSettings().problems() == []
    assert "pitch_rate must be in [0, 87.2665] (rad/s)" in SimSettings(pitch_rate=-1.0).problems()[0]
    assert "finite" in SimSettings(speed=math.nan).problems()[0]
    assert "model must be one of direct, inertial" in SimSettings(model="warp").problems()[0]
    assert "must be a number" in SimSettings(boost=True).problems()[0]
    with pytest.raises(ValueError):
        Simulation(QuaternionCamera(), SimSettings(damping=-1.0), sky=None)
    with pytest.raises(ValueError, match="tick_rate"):
        Simulation(QuaternionCamera(), tick_rate=0, sky=None)
    s = SimSettings(pitch_rate=0.1 + 0.2, model="inertial")
    assert SimSettings.from_json(s.to_json()) == s
    with pytest.raises(ValueError, match="unknown setting 'warp'"):
        SimSettings.from_json({"warp": 1})


# -- targeting (T) and the autopilot (G) inside the tick ---------------------------------------------
def _dir(ra: float, dec: float) -> np.ndarray:
    r, d = math.radians(ra), math.radians(dec)
    return np.array([math.cos(d) * math.cos(r), math.cos(d) * math.sin(r), math.sin(d)])


def small_field() -> StarField:
    """Three finite stars (absolute magnitudes; all brighter than m 6.5 from the origin)."""
    pos = [4.0 * _dir(30.0, 10.0), 8.0 * _dir(200.0, -40.0), 2.5 * _dir(100.0, 0.0)]
    return StarField(
        positions=np.array(pos), at_infinity=np.zeros(3, dtype=bool),
        magnitude=np.array([1.0, -0.5, 3.0], dtype=np.float32), color=np.ones((3, 3), dtype=np.float32),
        hip=np.array([11, 22, 33], dtype=np.int32), source="test",
    )


def press(sim: Simulation, keys: InputState, action: str) -> None:
    keys.press(action)
    sim.tick(keys)


def centre_angle(sim: Simulation, star: np.ndarray) -> float:
    return angle(sim.camera.forward, star - sim.camera.position)


def test_target_picks_the_star_at_the_centre_and_clears_on_empty_sky() -> None:
    f = small_field()
    sim = Simulation(QuaternionCamera(orientation=look_orientation(31.0, 9.0)), sky=Sky(f, {11: "Alpha"}))
    keys = InputState()
    assert sim.target is None and sim.target_info() is None
    press(sim, keys, "target")
    assert sim.target == 0
    info = sim.target_info()
    assert info is not None and info.name == "Alpha" and info.distance_pc == pytest.approx(4.0)
    assert info.apparent_mag == pytest.approx(1.0 + 5 * math.log10(4.0) - 5, abs=1e-6)
    assert sim.message == "target Alpha"
    assert isinstance(sim.camera, QuaternionCamera)
    sim.camera.orientation = look_orientation(200.5, -40.0)
    press(sim, keys, "target")
    assert sim.target == 1 and sim.target_info().name == "HIP 22"  # type: ignore[union-attr]
    sim.camera.orientation = look_orientation(300.0, 60.0)  # nothing within 10° of the centre
    press(sim, keys, "target")
    assert sim.target is None and sim.message == "no star near the centre"
    # the message goes away after MESSAGE_SECONDS of simulated time
    run(sim, keys, round(MESSAGE_SECONDS * sim.tick_rate))
    assert sim.message is None


def test_target_acts_in_press_order_within_a_tick() -> None:
    f = small_field()
    sim = Simulation(QuaternionCamera(orientation=look_orientation(31.0, 9.0)), sky=Sky(f))
    keys = InputState()
    keys.press("autopilot")  # before T in the same tick: no target yet
    keys.press("target")
    sim.tick(keys)
    assert sim.target == 0 and not sim.autopilot_engaged
    keys.press("target")
    keys.press("autopilot")
    sim.tick(keys)
    assert sim.autopilot_engaged


def fly_to(sim: Simulation, keys: InputState, star: np.ndarray, max_ticks: int = 20_000) -> list[float]:
    dists = []
    for _ in range(max_ticks):
        sim.tick(keys)
        dists.append(float(np.linalg.norm(star - sim.camera.position)))
        if not sim.autopilot_engaged:
            return dists
    raise AssertionError("the autopilot did not arrive")


@pytest.mark.parametrize("model", ["direct", "inertial"])
def test_autopilot_flies_to_the_safe_distance_without_overshoot(model: str) -> None:
    f = small_field()
    star = f.positions[2]
    sim = Simulation(QuaternionCamera(orientation=look_orientation(105.0, 4.0)), SimSettings(model=model), sky=Sky(f))
    keys = InputState()
    keys.press("forward")
    run(sim, keys, 30)  # some momentum in the inertial model
    keys.release("forward")
    press(sim, keys, "target")
    assert sim.target == 2
    p0 = sim.camera.position
    press(sim, keys, "autopilot")
    assert sim.autopilot_engaged and sim.message == "autopilot: flying to HIP 33"
    assert np.array_equal(sim.velocity, np.zeros(3))  # the autopilot holds the ship: no drift
    while sim.autopilot.phase == "turn":  # the slerp turn does not move the ship
        assert np.array_equal(sim.camera.position, p0)
        sim.tick(keys)
    dists = fly_to(sim, keys, star)
    safe = sim.autopilot.safe_distance
    assert all(b <= a + 1e-12 for a, b in itertools.pairwise(dists))  # monotone approach
    assert min(dists) >= safe - 1e-12  # never inside the safe distance
    assert dists[-1] == pytest.approx(safe, abs=1e-12)
    assert math.degrees(centre_angle(sim, star)) < 1e-6  # the star at the centre
    assert sim.message == "autopilot: arrived at HIP 33"
    assert sim.target == 2  # still targeted
    # it stays put: no leftover velocity
    p1 = sim.camera.position
    run(sim, keys, 50)
    assert np.array_equal(sim.camera.position, p1)
    # a second G near the star: it is already at the safe distance, so it only re-aims
    press(sim, keys, "autopilot")
    fly_to(sim, keys, star)
    assert np.array_equal(sim.camera.position, p1)
    assert sim.message == "autopilot: aimed at HIP 33"


def test_second_press_disengages_and_manual_input_takes_over() -> None:
    f = small_field()
    star = f.positions[0]
    keys = InputState()

    def engaged_sim() -> Simulation:
        sim = Simulation(QuaternionCamera(orientation=look_orientation(25.0, 12.0)), sky=Sky(f))  # 5.3° off
        press(sim, keys, "target")
        press(sim, keys, "autopilot")
        run(sim, keys, 5)
        assert sim.autopilot_engaged and sim.autopilot.phase == "turn"
        return sim

    sim = engaged_sim()
    press(sim, keys, "autopilot")
    assert not sim.autopilot_engaged and sim.message == "autopilot off"
    q = sim.camera.orientation  # type: ignore[attr-defined]
    run(sim, keys, 10)
    assert tuple(sim.camera.orientation) == tuple(q)  # type: ignore[attr-defined]

    # neither boost nor a speed change takes over; a rotation key does, and acts in that very tick
    sim = engaged_sim()
    press(sim, keys, "boost")
    press(sim, keys, "speed_up")
    assert sim.autopilot_engaged
    ref = QuaternionCamera(sim.camera.position, sim.camera.orientation)  # type: ignore[attr-defined]
    ref.rotate(1, sim.settings.yaw_rate * sim.dt)
    press(sim, keys, "yaw_left")
    assert not sim.autopilot_engaged and sim.message == "autopilot off: manual control"
    assert tuple(sim.camera.orientation) == tuple(ref.orientation)
    keys.release("yaw_left")
    keys.release("boost")
    run(sim, keys, 5)
    assert not sim.autopilot_engaged  # it stays off

    for takeover in ("forward", "look", "stick", "stop", "reset"):
        sim = engaged_sim()
        d0 = float(np.linalg.norm(star - sim.camera.position))
        if takeover == "look":
            sim.look_delta(3.0, 0.0)
            sim.tick(keys)
        elif takeover == "stick":
            sim.set_axes(thrust=0.1)  # inside the dead zone: not a takeover
            sim.tick(keys)
            assert sim.autopilot_engaged
            sim.set_axes(thrust=0.9)
            sim.tick(keys)
        else:
            press(sim, keys, takeover)
        assert not sim.autopilot_engaged, takeover
        if takeover == "forward":
            keys.release("forward")
            assert float(np.linalg.norm(star - sim.camera.position)) != d0


def test_pause_freezes_the_autopilot() -> None:
    f = small_field()
    star = f.positions[1]
    sim = Simulation(QuaternionCamera(orientation=look_orientation(190.0, -35.0)), sky=Sky(f))
    keys = InputState()
    press(sim, keys, "target")
    assert sim.target == 1
    press(sim, keys, "autopilot")
    run(sim, keys, 200)  # turned and on the way
    assert sim.autopilot.phase == "approach"
    press(sim, keys, "pause")
    p, q = sim.camera.position, tuple(sim.camera.orientation)  # type: ignore[attr-defined]
    run(sim, keys, 300)
    assert np.array_equal(sim.camera.position, p) and tuple(sim.camera.orientation) == q  # type: ignore[attr-defined]
    assert sim.autopilot_engaged
    press(sim, keys, "pause")
    dists = fly_to(sim, keys, star)
    assert dists[-1] == pytest.approx(sim.autopilot.safe_distance, abs=1e-12)


def test_autopilot_and_the_matrix_camera() -> None:
    f = small_field()
    sim = Simulation(MatrixCamera(orientation=look_orientation(31.0, 9.0)), sky=Sky(f))
    keys = InputState()
    press(sim, keys, "target")  # targeting works with either camera
    assert sim.target == 0
    a = sim.camera.orientation_matrix()
    press(sim, keys, "autopilot")  # but the autopilot refuses the matrix camera, cleanly
    assert not sim.autopilot_engaged and "quaternion camera" in (sim.message or "")
    run(sim, keys, 10)
    assert np.array_equal(sim.camera.orientation_matrix(), a)
    press(sim, keys, "toggle_camera")
    press(sim, keys, "autopilot")
    assert sim.autopilot_engaged
    press(sim, keys, "toggle_camera")  # back to the matrix camera: the autopilot lets go
    assert isinstance(sim.camera, MatrixCamera) and not sim.autopilot_engaged
    run(sim, keys, 10)
    # a degenerate matrix pose: T and G say why, nothing raises
    sim.camera._a = np.full((3, 3), np.nan)
    press(sim, keys, "target")
    assert sim.message == "pose lost: press M" and sim.target == 0
    press(sim, keys, "autopilot")
    assert not sim.autopilot_engaged


def test_a_star_at_infinity_is_turned_to_not_approached() -> None:
    f = single_star(_dir(50.0, 20.0), 1.0)  # at infinity, like the procedural sky
    sim = Simulation(QuaternionCamera((0.3, -0.2, 0.1), look_orientation(55.0, 22.0)), sky=Sky(f))
    keys = InputState()
    press(sim, keys, "target")
    assert sim.target == 0 and sim.target_info().distance_pc == math.inf  # type: ignore[union-attr]
    press(sim, keys, "autopilot")
    assert sim.message == "autopilot: turning to star 0"
    fly_to(sim, keys, sim.camera.position + f.positions[0])
    assert np.array_equal(sim.camera.position, np.array([0.3, -0.2, 0.1]))
    assert math.degrees(angle(sim.camera.forward, f.positions[0])) < 1e-6
    assert sim.message == "autopilot: aimed at star 0"


def test_autopilot_is_deterministic_across_runs() -> None:
    f = small_field()
    poses = []
    for _ in range(2):
        sim = Simulation(QuaternionCamera(orientation=look_orientation(98.0, 3.0)), sky=Sky(f))
        sim.autopilot = targeting.Autopilot(tau=0.5)
        keys = InputState()
        press(sim, keys, "target")
        press(sim, keys, "autopilot")
        run(sim, keys, 400)
        poses.append((sim.camera.position.tobytes(), tuple(sim.camera.orientation)))  # type: ignore[attr-defined]
    assert poses[0] == poses[1]


def test_huge_wheel_values_clamp_the_speed_instead_of_overflowing() -> None:
    from spacesim.flight.simulation import SPEED_MAX, SPEED_MIN, Simulation
    from spacesim.seed.camera import QuaternionCamera

    sim = Simulation(QuaternionCamera(), sky=None)
    sim.scroll(1030.0)
    sim.tick()
    assert sim.speed == SPEED_MAX
    sim.scroll(-1e300)
    sim.tick()
    assert sim.speed == SPEED_MIN
