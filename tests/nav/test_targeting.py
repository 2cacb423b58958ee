"""Targeting (T) and the autopilot (G): picking, the HUD description, slerp turn, approach, no overshoot."""
from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

import numpy as np
import pytest

from spacesim.nav import targeting
from spacesim.seed.camera import MatrixCamera, QuaternionCamera, look_orientation
from spacesim.seed.quaternion import Quaternion
from spacesim.sky import stars

if TYPE_CHECKING:
    from spacesim.sky.stars import StarField



def _dir(ra: float, dec: float) -> np.ndarray:
    r, d = math.radians(ra), math.radians(dec)
    return np.array([math.cos(d) * math.cos(r), math.cos(d) * math.sin(r), math.sin(d)])


def _field(pos: list[np.ndarray], absmag: list[float], hip: list[int], source: str = "test") -> StarField:
    n = len(pos)
    return stars.StarField(
        positions=np.array(pos, dtype=np.float64),
        at_infinity=np.zeros(n, dtype=bool),
        magnitude=np.array(absmag, dtype=np.float32),
        color=np.ones((n, 3), dtype=np.float32),
        hip=np.array(hip, dtype=np.int32),
        source=source,
    )


def test_pick_prefers_the_centre_and_brightness() -> None:
    cam = QuaternionCamera(orientation=look_orientation(100.0, 0.0))
    # a faint star 0.5° off, a bright star 2° off (both at 10 pc, so m = M)
    f = _field([10 * _dir(100.5, 0.0), 10 * _dir(102.0, 0.0), 10 * _dir(130.0, 0.0)], [6.0, -1.0, -3.0], [1, 2, 3])
    assert targeting.nearest_to_centre(cam, f) == 1  # 2°·10^-0.1 = 1.59 < 0.5°·10^0.6 = 1.99
    assert targeting.nearest_to_centre(cam, f, mag_limit=5.0) == 1
    cam2 = QuaternionCamera(orientation=look_orientation(100.48, 0.0))  # aimed straight at the faint one
    assert targeting.nearest_to_centre(cam2, f) == 0
    # the star 30° off is outside max_angle; nothing when all is too faint
    assert targeting.nearest_to_centre(cam, f, max_angle_deg=1.0) == 0
    assert targeting.nearest_to_centre(cam, f, mag_limit=-5.0) is None


def test_pick_uses_distance_from_the_camera() -> None:
    # two equal stars in the same direction; the near one is much brighter from the camera
    f = _field([1000 * _dir(0.0, 0.2), 5 * _dir(0.0, 0.0), 10 * _dir(0.0, 1.0)], [0.0, 5.0, 6.4], [1, 2, 3])
    cam = QuaternionCamera(orientation=look_orientation(0.0, 0.0))
    # m: 0 + 15 = 15 (too faint), 5 − 1.5 = 3.5, 6.4 + 0 = 6.4
    assert targeting.nearest_to_centre(cam, f) == 1
    cam.position = 990 * _dir(0.0, 0.2)  # fly right up to the far star: now it is bright and central
    cam.orientation = look_orientation(0.0, 0.2)
    assert targeting.nearest_to_centre(cam, f) == 0


def test_sun_at_the_camera_is_never_picked_and_has_a_name() -> None:
    f = _field([np.zeros(3), 10 * _dir(0.0, 0.0)], [4.81, 1.0], [0, 32349], source="hipparcos")
    cam = QuaternionCamera(orientation=look_orientation(0.0, 0.0))
    assert np.isinf(targeting.apparent_magnitudes(cam, f)[0])
    assert targeting.nearest_to_centre(cam, f, max_angle_deg=180.0) == 1
    cam.position = (-10.0, 0.0, 0.0)  # now the Sun is 10 pc straight ahead
    assert targeting.nearest_to_centre(cam, f) == 0
    info = targeting.target_info(cam, f, 0, {})
    assert info.name == "Sun" and info.distance_pc == pytest.approx(10.0)
    assert info.apparent_mag == pytest.approx(4.81, abs=1e-5)


def test_target_info_names_distance_and_magnitude() -> None:
    f = _field([2.637 * _dir(101.29, -16.72), 50 * _dir(0.0, 0.0)], [1.434, 2.0], [32349, 12345])
    cam = QuaternionCamera()
    sirius = targeting.target_info(cam, f, 0, {32349: "Sirius"})
    assert sirius.name == "Sirius" and sirius.distance_pc == pytest.approx(2.637)
    assert sirius.apparent_mag == pytest.approx(1.434 + 5 * math.log10(2.637) - 5)
    assert "Sirius" in sirius.label() and "2.64 pc" in sirius.label()
    other = targeting.target_info(cam, f, 1, {32349: "Sirius"})
    assert other.name == "HIP 12345" and other.apparent_mag == pytest.approx(2.0 + 5 * math.log10(50) - 5)
    with pytest.raises(IndexError):
        targeting.target_info(cam, f, 2, {})


def _fly(ap: targeting.Autopilot, cam: QuaternionCamera, dt: float, max_ticks: int) -> list[np.ndarray]:
    track = [cam.position]
    for _ in range(max_ticks):
        more = ap.step(cam, dt)
        track.append(cam.position)
        if not more:
            return track
    raise AssertionError("autopilot did not finish")


@pytest.mark.parametrize(
    ("start", "look", "target"),
    [
        ((0.0, 0.0, 0.0), (0.0, 0.0), 2.637 * _dir(101.29, -16.72)),  # to Sirius, 100° turn
        ((100.0, -20.0, 5.0), (300.0, 60.0), np.array([-800.0, 400.0, -1200.0])),  # far, almost behind
        ((1.0, 1.0, 1.0), (45.0, 35.0), np.array([1.0, 1.0, 1.5])),  # short hop, already aimed-ish
    ],
)
def test_autopilot_turns_approaches_and_stops_at_the_safe_distance(
    start: tuple[float, float, float], look: tuple[float, float], target: np.ndarray
) -> None:
    dt = 1 / 120
    cam = QuaternionCamera(start, look_orientation(*look))
    ap = targeting.Autopilot()
    q0 = cam.orientation
    ap.engage(cam, target)
    assert ap.engaged and ap.phase == "turn"
    # the turn: constant angular speed, no translation
    angles = []
    while ap.phase == "turn":
        q = cam.orientation
        ap.step(cam, dt)
        angles.append(q.angle_to(cam.orientation))
        assert np.array_equal(cam.position, np.array(start))
    assert max(angles) <= ap.turn_rate * dt * (1 + 1e-9)
    assert sum(angles) == pytest.approx(q0.angle_to(cam.orientation), rel=1e-6)
    rel = target - cam.position
    assert math.degrees(math.acos(min(1.0, float(cam.forward @ rel / np.linalg.norm(rel))))) < 1e-6
    # the approach: monotone, bounded speed, never closer than the safe distance
    track = _fly(ap, cam, dt, 100_000)
    dists = [float(np.linalg.norm(target - p)) for p in track]
    steps = [float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(track)]
    assert all(b <= a + 1e-12 for a, b in itertools.pairwise(dists))
    assert min(dists) >= ap.safe_distance - 1e-12
    assert dists[-1] == pytest.approx(ap.safe_distance, abs=1e-12)
    assert max(steps) <= ap.max_speed * dt + 1e-12
    assert all(s <= (d - ap.safe_distance) / ap.tau * dt * (1 + 1e-9) + ap.min_speed * dt
               for s, d in zip(steps, dists, strict=False))
    assert not ap.engaged and ap.phase == "idle"
    # and the target is at the centre of the view
    rel = target - cam.position
    assert math.degrees(math.acos(min(1.0, float(cam.forward @ rel / np.linalg.norm(rel))))) < 1e-6


def test_autopilot_keeps_the_roll_of_a_pure_yaw() -> None:
    cam = QuaternionCamera(orientation=look_orientation(0.0, 0.0))
    ap = targeting.Autopilot()
    ap.engage(cam, 10 * _dir(60.0, 0.0))  # a turn about the camera's up axis
    up0 = cam.up
    while ap.phase == "turn":
        ap.step(cam, 1 / 60)
    np.testing.assert_allclose(cam.up, up0, atol=1e-12)
    np.testing.assert_allclose(cam.forward, _dir(60.0, 0.0), atol=1e-9)


def test_autopilot_inside_the_safe_distance_only_turns() -> None:
    cam = QuaternionCamera()
    ap = targeting.Autopilot(safe_distance=0.01)
    ap.engage(cam, (0.005, 0.0, 0.0))
    _fly(ap, cam, 1 / 120, 10_000)
    np.testing.assert_array_equal(cam.position, np.zeros(3))
    np.testing.assert_allclose(cam.forward, (1.0, 0.0, 0.0), atol=1e-9)


def test_autopilot_is_dt_driven_and_deterministic() -> None:
    runs = []
    for _ in range(2):
        cam = QuaternionCamera((3.0, 0.0, 0.0), Quaternion.from_axis_angle((1, 2, 3), 2.0))
        ap = targeting.Autopilot()
        ap.engage(cam, (-40.0, 7.0, 2.0))
        _fly(ap, cam, 1 / 120, 100_000)
        runs.append((cam.position.tobytes(), tuple(cam.orientation)))
    assert runs[0] == runs[1]
    cam = QuaternionCamera()
    ap = targeting.Autopilot()
    ap.engage(cam, (0.0, 0.0, -5.0))
    assert ap.step(cam, 0.0) and np.array_equal(cam.position, np.zeros(3))  # dt = 0: no motion


def test_autopilot_refuses_bad_input() -> None:
    ap = targeting.Autopilot()
    with pytest.raises(TypeError, match="quaternion camera"):
        ap.engage(MatrixCamera(), (1.0, 0.0, 0.0))
    with pytest.raises(ValueError):
        ap.engage(QuaternionCamera(), (math.nan, 0.0, 0.0))
    with pytest.raises(ValueError):
        targeting.Autopilot(turn_rate=0.0)
    cam = QuaternionCamera()
    ap.engage(cam, (0.0, 0.0, 0.0))  # the target is where we are: nothing to do
    assert not ap.engaged and not ap.step(cam, 0.1)


def test_turn_only_and_outcome() -> None:
    cam = QuaternionCamera((5.0, 0.0, 0.0))
    ap = targeting.Autopilot()
    assert ap.outcome == ""
    ap.engage(cam, (5.0, 3.0, 0.0), approach=False)  # 3 pc away, but only turn to it
    _fly(ap, cam, 1 / 120, 10_000)
    np.testing.assert_array_equal(cam.position, (5.0, 0.0, 0.0))
    np.testing.assert_allclose(cam.forward, (0.0, 1.0, 0.0), atol=1e-9)
    assert ap.outcome == "aimed"
    ap.engage(cam, (5.0, 3.0, 0.0))
    assert ap.outcome == ""  # a new flight
    _fly(ap, cam, 1 / 120, 100_000)
    assert ap.outcome == "arrived"
    landed = cam.position
    assert float(np.linalg.norm(np.array([5.0, 3.0, 0.0]) - landed)) == pytest.approx(ap.safe_distance, abs=1e-12)
    ap.engage(cam, (5.0, 3.0, 0.0))  # again, from the safe distance: re-aims, never re-lands
    _fly(ap, cam, 1 / 120, 1000)
    assert ap.outcome == "aimed"
    np.testing.assert_array_equal(cam.position, landed)


def test_a_flight_to_another_galaxy_cruises_faster() -> None:
    """740 kpc (the Sun to M31's stand-off) take the long cruise's 20 s plus the slow-down, and the flight
    lands on the stand-off; within the Milky Way (8 kpc) the top speed stays 2 kpc/s."""

    cam = QuaternionCamera()
    ap = targeting.Autopilot(safe_distance=45.5e3)
    target = np.array([0.0, 0.0, -(740e3 + 45.5e3)])
    ap.engage(cam, target)
    eta = None
    ticks, top = 0, 0.0
    while ap.step(cam, 1 / 120):
        if ap.phase == "approach" and eta is None:
            eta = ap.eta(cam)
        ticks += 1
        top = max(top, ap.cruise_speed(0.0))
    assert ap.outcome == "arrived"
    assert float(np.linalg.norm(target - cam.position)) == pytest.approx(45.5e3, rel=1e-9)
    assert top == pytest.approx(740e3 / 20.0, rel=1e-6)
    assert eta is not None and ticks / 120 == pytest.approx(eta, abs=0.1)
    assert 20.0 < ticks / 120 < 60.0
    near = targeting.Autopilot()
    near.engage(QuaternionCamera(), (0.0, 0.0, -8000.0))
    assert near.cruise_speed(8000.0) == 2000.0


def test_the_aims_cross_product_is_numpys_bit_for_bit() -> None:
    """The autopilot's 3-vector cross product is ``np.cross``, bit for bit, over twenty decades of scale,
    signs, zeros and parallel vectors (a recorded flight's turns must replay exactly)."""
    rng = np.random.default_rng(7)
    a = rng.normal(size=(4000, 3)) * 10.0 ** rng.uniform(-10, 10, size=(4000, 1))
    b = rng.normal(size=(4000, 3)) * 10.0 ** rng.uniform(-10, 10, size=(4000, 1))
    b[:200] = a[:200] * rng.uniform(-3, 3, size=(200, 1))  # parallel and antiparallel
    a[np.arange(200, 400), rng.integers(0, 3, size=200)] = 0.0  # one component zero
    a[400:600] = -0.0  # negative zero vectors
    for x, y in zip(a, b, strict=True):
        got, want = targeting._cross(x, y), np.cross(x, y)
        assert got.dtype == want.dtype and np.array_equal(got.view(np.int64), want.view(np.int64)), (x, y)
