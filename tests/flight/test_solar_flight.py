"""The flight's clock and the Solar System in the simulation: time rates, following a body (the drag orbits
it), G to a body's standoff, the speed near bodies, and the bit-for-bit replay of all of it."""
from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from spacesim.flight import bodies as fb
from spacesim.flight.controls import InputState
from spacesim.flight.recording import FlightRecorder, iter_ticks, make_header, read_flight, start_camera
from spacesim.flight.simulation import SimSettings, Simulation
from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.solar.clock import J2000, SECONDS_PER_DAY, parse_date, utc_to_tt
from spacesim.solar.ephemeris import AU_KM, KM_PER_PC, ephemeris

DATE = utc_to_tt(parse_date("2026-12-17T00:00:00Z"))
AU_PC = AU_KM / KM_PER_PC


def _where(name: str, jd: float) -> np.ndarray:
    return ephemeris().world_pc(jd)[fb.BODY_INDEX[name]]


def _aimed_at(position: np.ndarray, target: np.ndarray) -> QuaternionCamera:
    d = (target - position) / np.linalg.norm(target - position)
    ra = math.degrees(math.atan2(d[1], d[0])) % 360.0
    return QuaternionCamera(position, look_orientation(ra, math.degrees(math.asin(d[2]))))


def _sim(camera: QuaternionCamera, **kw: object) -> Simulation:
    return Simulation(camera, kw.pop("settings", None), sky=None, jd_tt=DATE, solar=True, **kw)  # type: ignore[arg-type]


def test_the_clock_runs_at_its_rate_and_pauses_with_everything() -> None:
    sim = _sim(QuaternionCamera(_where("Earth", DATE) + 1e-6))
    t0 = sim.clock_tt
    assert t0 == (DATE - J2000) * SECONDS_PER_DAY
    for _ in range(120):
        sim.tick()
    assert sim.clock_tt == pytest.approx(t0 + 1.0, abs=1e-6)  # real time: 1 s per s
    sim.time_faster()
    sim.time_faster()
    sim.time_faster()  # three presses before one tick: ×1000, not ×10
    sim.tick()
    assert sim.time_rate == 1000.0
    keys = InputState()
    keys.press("pause")
    sim.tick(keys)
    frozen = sim.clock_tt
    for _ in range(60):
        sim.tick()
    assert sim.clock_tt == frozen  # P pauses the clock too
    keys.press("pause")
    sim.tick(keys)
    sim.time_reverse()
    sim.tick()
    assert sim.time_rate == -1000.0 and sim.clock_tt < frozen + 1000.0 / 120
    for _ in range(20):
        sim.time_slower()
    sim.tick()
    assert sim.time_rate == -fb.RATE_MIN  # ÷10 stops at the smallest rate, keeping the direction
    for _ in range(30):
        sim.time_faster()
    sim.tick()
    assert sim.time_rate == -fb.RATE_MAX
    sim.set_clock(DATE + 2.0)  # N: a date handed in by the window, at real time
    sim.tick()
    assert sim.time_rate == 1.0 and sim.jd_tt == pytest.approx(DATE + 2.0 + 1 / 120 / SECONDS_PER_DAY, abs=1e-9)
    assert sim.date_text() == "2026-12-19T00:00:00Z"


def test_the_clock_stops_at_the_end_of_the_ephemerides() -> None:
    from spacesim.solar.ephemeris import RANGE

    sim = _sim(QuaternionCamera(_where("Earth", DATE) + 1e-6))
    sim.set_clock(RANGE[1] - 1.0, fb.RATE_MAX)
    for _ in range(3):
        sim.tick()
    assert sim.jd_tt == pytest.approx(RANGE[1], abs=1e-6)
    assert "time stops" in (sim.message or "")
    sim.tick()  # and the bodies are still where the ephemerides say (no exit, no exception)
    assert sim.nearest is not None


def test_a_flight_without_a_date_has_no_bodies_and_flies_as_before() -> None:
    a = Simulation(QuaternionCamera(), SimSettings(speed=2.0), sky=None)
    b = Simulation(QuaternionCamera(), SimSettings(speed=2.0), sky=None)
    keys_a, keys_b = InputState(), InputState()
    keys_a.press("forward")
    keys_b.press("forward")
    for _ in range(240):
        a.tick(keys_a)
        b.tick(keys_b)
    assert not a.dated and a.bodies is None and a.nearest is None
    assert float(a.camera.position[2]) == pytest.approx(-4.0, rel=1e-12)  # 2 pc/s for 2 s: no scaling at the Sun
    with pytest.raises(ValueError, match="Solar System is off"):
        a.set_body("Saturn")


def test_following_saturn_keeps_it_put_while_time_runs_and_the_drag_orbits_it() -> None:
    saturn = _where("Saturn", DATE)
    r = float(fb.RADIUS_PC[fb.BODY_INDEX["Saturn"]])
    start = saturn + np.array([0.0, -10.0 * r, 2.0 * r])
    sim = _sim(_aimed_at(start, saturn))
    sim.set_body("Saturn")
    sim.tick()
    sim.toggle_follow()
    sim.tick()
    assert sim.follow == "Saturn"
    for _ in range(3):
        sim.time_faster()
    rel0 = sim.camera.orientation_matrix() @ (_where("Saturn", sim.jd_tt) - sim.camera.position)
    for _ in range(600):  # 5 s at ×1000: Saturn moves ~48,000 km, the camera with it
        sim.tick()
    t = sim.jd_tt
    assert (t - DATE) * SECONDS_PER_DAY > 4000.0
    now = _where("Saturn", t)
    moved = float(np.linalg.norm(now - saturn)) * KM_PER_PC
    assert moved > 40_000.0
    rel = sim.camera.orientation_matrix() @ (now - sim.camera.position)
    assert np.allclose(rel, rel0, rtol=0, atol=1e-6 * r)  # Saturn stays put in the view (to 60 m)
    # the drag orbits: same distance, Saturn at the same place in the view, the camera elsewhere
    before = sim.camera.position.copy()
    sim.look_delta(200.0, -80.0)
    sim.tick()
    now = _where("Saturn", sim.jd_tt)
    rel = sim.camera.orientation_matrix() @ (now - sim.camera.position)
    assert np.allclose(rel, rel0, rtol=0, atol=1e-6 * r)
    assert float(np.linalg.norm(sim.camera.position - before)) > 3.0 * r  # went round, not just along
    sim.toggle_follow()
    sim.tick()
    assert sim.follow is None


def _fly_to(sim: Simulation, name: str, max_s: float = 60.0) -> float:
    """Engage G toward the target body; returns the least distance to its centre during the flight."""
    keys = InputState()
    keys.press("autopilot")
    least = math.inf
    for _ in range(int(max_s * sim.tick_rate)):
        sim.tick(keys)
        least = min(least, float(np.linalg.norm(_where(name, sim.jd_tt) - sim.camera.position)))
        if not sim.autopilot_engaged:
            break
    return least


@pytest.mark.parametrize(("name", "rate"), [("Saturn", 1000.0), ("Moon", 1.0)])
def test_g_flies_to_a_body_and_stops_a_few_radii_out(name: str, rate: float) -> None:
    earth = _where("Earth", DATE)
    start = earth + 8.0 * float(fb.RADIUS_PC[fb.BODY_INDEX["Earth"]]) * np.array([0.0, 0.0, 1.0])
    sim = _sim(_aimed_at(start, earth))
    sim.set_body(name)
    if rate != 1.0:
        sim.set_clock(DATE, rate)
    sim.tick()
    least = _fly_to(sim, name)
    assert not sim.autopilot_engaged and sim.autopilot.outcome == "arrived", sim.message
    standoff = fb.standoff_pc(name)
    d = float(np.linalg.norm(_where(name, sim.jd_tt) - sim.camera.position))
    assert d == pytest.approx(standoff, rel=1e-6)  # 5 radii from the centre, where it is now
    assert least >= standoff * (1 - 1e-6)  # never inside the standoff, so never inside the body
    # and the camera looks at it
    rel = sim.camera.orientation_matrix() @ (_where(name, sim.jd_tt) - sim.camera.position)
    assert rel[2] < 0 and math.hypot(rel[0], rel[1]) < 1e-3 * -rel[2]


def test_the_star_autopilot_keeps_its_own_limits_after_a_body() -> None:
    from spacesim.flight.simulation import Sky
    from spacesim.nav.targeting import SAFE_DISTANCE_PC
    from spacesim.sky.stars import single_star

    earth = _where("Earth", DATE)
    sim = Simulation(_aimed_at(earth + 1e-7, earth), sky=Sky(single_star((0.0, 0.0, -5.0), 1.0, at_infinity=False)),
                     jd_tt=DATE, solar=True)
    sim.set_body("Moon")
    sim.tick()
    _fly_to(sim, "Moon")
    sim.set_target(0)
    sim.tick()
    keys = InputState()
    keys.press("autopilot")
    sim.tick(keys)
    assert sim.autopilot.safe_distance == SAFE_DISTANCE_PC and sim.autopilot_engaged


def test_the_speed_scales_with_the_nearest_surface() -> None:
    earth = _where("Earth", DATE)
    r = float(fb.RADIUS_PC[fb.BODY_INDEX["Earth"]])
    start = earth + np.array([0.0, 0.0, 10.0 * r])
    sim = _sim(_aimed_at(start, earth), settings=SimSettings(speed=8.0, boost=10.0))
    keys = InputState()
    keys.press("forward")
    keys.press("boost")  # 80 pc/s set: only the altitude limits the step

    def altitude() -> float:  # to the Earth where it is now (it moves 250 m a tick)
        return float(np.linalg.norm(sim.camera.position - _where("Earth", sim.jd_tt))) - r

    alt = []
    for _ in range(600):  # 5 s: down to the float64 floor, which it must not round through
        sim.tick(keys)
        alt.append(altitude())
        assert sim.nearest is not None and sim.nearest[0] == "Earth"
    assert min(alt) > 0.0  # flying straight at the Earth never reaches its surface
    assert all(b < a for a, b in itertools.pairwise(alt[:15]))  # the altitude halves a tick …
    assert alt[14] < 1e-3 * alt[0]
    assert 0.5 * fb.SURFACE_FLOOR_PC < alt[-1] < 1e-14  # … down to metres, where the moving Earth carries the ship
    keys.release("forward")
    keys.press("backward")
    for _ in range(240):
        sim.tick(keys)
    assert altitude() > 1e3 * alt[-1]  # and it can leave again


def test_the_same_keys_cross_from_earth_to_the_moon_and_from_the_sun_to_neptune() -> None:
    """At the default 1 pc/s set speed: Earth to the Moon and the Sun to Neptune's orbit each in seconds."""
    for origin, goal_km, max_s in (("Earth", 370_000.0, 15.0), ("Sun", 30.0 * AU_KM, 15.0)):
        centre = _where(origin, DATE)
        r = float(fb.RADIUS_PC[fb.BODY_INDEX[origin]])
        start = centre + np.array([0.0, 0.0, 2.0 * r])  # above the pole, out of the ecliptic
        sim = _sim(QuaternionCamera(start, look_orientation(0.0, 90.0)))  # looking away from it (north)
        keys = InputState()
        keys.press("forward")
        t = 0.0
        while float(np.linalg.norm(sim.camera.position - centre)) * KM_PER_PC < goal_km:
            sim.tick(keys)
            t += sim.dt
            assert t < max_s, f"{origin}: {t} s and not yet {goal_km} km"
        assert t > 1.0  # not a jump either


def test_a_flight_with_time_changes_and_follow_replays_bit_for_bit(tmp_path: Path) -> None:
    saturn = _where("Saturn", DATE)
    r = float(fb.RADIUS_PC[fb.BODY_INDEX["Saturn"]])
    cam = _aimed_at(saturn + np.array([7.0 * r, 0.0, 0.0]), saturn)
    header = make_header(cam.position, cam.orientation, date="2026-12-17T00:00:00Z")
    path = tmp_path / "f.jsonl"
    rec = FlightRecorder(path, header)
    sim = _sim(start_camera(read_header(header)))
    rec.attach(sim)
    keys = InputState()
    for tick in range(400):
        if tick == 2:
            sim.set_body("Saturn")
        if tick == 5:
            sim.toggle_follow()
        if tick in (10, 11, 12):
            sim.time_faster()
        if tick == 100:
            sim.look_delta(30.0, 5.0)
        if tick == 150:
            keys.press("forward")
        if tick == 200:
            keys.release("forward")
            sim.time_reverse()
        if tick == 300:
            sim.set_clock(DATE + 0.5, 10.0)
        sim.tick(keys)
    rec.close()
    flight = read_flight(path)
    kinds = {e.kind for e in flight.events}
    assert {"clock", "body", "follow", "look", "press"} <= kinds
    assert flight.header.date == "2026-12-17T00:00:00Z"
    again = _sim(start_camera(flight.header))
    for _ in iter_ticks(flight, again):
        pass
    assert again.camera.position.tobytes() == sim.camera.position.tobytes()
    assert again.camera.orientation_matrix().tobytes() == sim.camera.orientation_matrix().tobytes()
    assert (again.clock_tt, again.time_rate, again.follow, again.body) == (sim.clock_tt, 10.0, "Saturn", "Saturn")


def read_header(header: dict[str, object]) -> object:
    from spacesim.flight.recording import parse_flight

    return parse_flight((json.dumps(header) + "\n").encode()).header


def test_a_bad_header_date_is_one_line_naming_the_line() -> None:
    from spacesim.core.errors import UsageError
    from spacesim.flight.recording import parse_flight

    header = make_header((0, 0, 0), (1, 0, 0, 0))
    header["date"] = "2026-13-01"
    with pytest.raises(UsageError, match=r"^f: line 1: bad date '2026-13-01'"):
        parse_flight((json.dumps(header) + "\n").encode(), "f")
