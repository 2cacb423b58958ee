"""Finding your way in the simulation (no GL): zoom, a target by name or click, bookmarks recalled as poses,
the actual speed and the autopilot's time to arrival — recorded as flight events and replayed bit for bit,
while a version-1 file without them replays as before."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from spacesim.app.session import session_for_flight
from spacesim.core.errors import UsageError
from spacesim.flight import recording as fl
from spacesim.flight.controls import DEFAULT_BINDINGS, MOUSE_HELP, InputState, help_lines
from spacesim.flight.simulation import ZOOM_MAX_FOV, ZOOM_MIN_FOV, ZOOM_STEP, SimSettings, Simulation, Sky
from spacesim.nav.bookmarks import Bookmarks
from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.sky.stars import procedural_field


@pytest.fixture(scope="module")
def field() -> object:
    return procedural_field(3, n=2000)


def _fly(field: object, path: Path) -> tuple[Simulation, Path]:
    """A recorded flight with every new kind of input: zoom keys and notches, a target set (by name or
    click: the same call), a bookmark recalled, and ordinary flying in between."""
    cam = QuaternionCamera(orientation=look_orientation(83.8, -1.0))
    sim = Simulation(cam, SimSettings(speed=3.0), sky=Sky(field), fov_deg=50.0)  # type: ignore[arg-type]
    header = fl.make_header(cam.position, cam.orientation, settings=sim.settings, view={"fov": 50.0})
    keys = InputState()
    with fl.FlightRecorder(path, header) as rec:
        rec.attach(sim)
        for t in range(240):
            if t == 5:
                keys.press("zoom_in")
            if t == 9:
                sim.zoom(2.5)
            if t == 20:
                keys.press("forward")
            if t == 40:
                sim.set_target(17)
            if t == 60:
                keys.release("forward")
                keys.press("yaw_left")
            if t == 90:
                keys.release("yaw_left")
                sim.set_pose((1.0, -2.0, 0.5), tuple(look_orientation(10.0, 20.0, 5.0)), 33.0)
            if t == 120:
                keys.press("zoom_out")
                sim.look_delta(15.0, -4.0)
            if t == 150:
                sim.set_target(None)
                sim.set_target(42)  # the last call of a tick wins
            sim.tick(keys)
    return sim, path


def test_zoom_keys_and_notches(field: object) -> None:
    sim = Simulation(QuaternionCamera(), sky=None, fov_deg=60.0)
    keys = InputState()
    keys.press("zoom_in")
    sim.tick(keys)
    assert sim.fov_deg == pytest.approx(60.0 / ZOOM_STEP)
    sim.zoom(-1.0)
    sim.tick(keys)
    assert sim.fov_deg == pytest.approx(60.0)
    sim.zoom(100.0)
    sim.tick(keys)
    assert sim.fov_deg == ZOOM_MIN_FOV
    sim.zoom(-100.0)
    sim.tick(keys)
    assert sim.fov_deg == ZOOM_MAX_FOV
    assert "field of view" in (sim.message or "")


def test_new_events_are_recorded_and_replay_bit_identically(field: object, tmp_path: Path) -> None:
    live, path = _fly(field, tmp_path / "f.jsonl")
    lines = [json.loads(x) for x in path.read_text().splitlines()]
    kinds = [next(k for k in ev if k != "tick") for ev in lines[1:]]
    assert {"zoom", "target", "pose", "press", "release", "look", "end"} <= set(kinds)
    assert {"tick": 40, "target": 17} in lines and {"tick": 150, "target": 42} in lines
    assert {"tick": 5, "press": "zoom_in"} in lines
    flight = fl.read_flight(path)
    assert flight.header.view == {"fov": 50.0}
    sim = session_for_flight(flight, field=field).simulation()  # type: ignore[arg-type]
    assert sim.fov_deg == 50.0
    for _ in fl.iter_ticks(flight, sim):
        pass
    assert sim.camera.position.tobytes() == live.camera.position.tobytes()
    assert sim.camera.orientation_matrix().tobytes() == live.camera.orientation_matrix().tobytes()
    assert sim.fov_deg == live.fov_deg and sim.target == live.target == 42
    want = 33.0 * ZOOM_STEP  # the pose's fov, then one zoom_out
    assert live.fov_deg == pytest.approx(want)


def test_pose_recall_jumps_and_stops(field: object) -> None:
    sim = Simulation(QuaternionCamera(), SimSettings(speed=1.0, model="inertial"), sky=Sky(field))  # type: ignore[arg-type]
    keys = InputState()
    keys.press("forward")
    for _ in range(30):
        sim.tick(keys)
    assert np.linalg.norm(sim.velocity) > 0
    q = look_orientation(200.0, -30.0)
    sim.set_pose((5.0, 6.0, 7.0), tuple(q), None)
    keys.release("forward")
    sim.tick(keys)
    assert sim.camera.position.tolist() == [5.0, 6.0, 7.0]
    assert np.allclose(sim.camera.orientation_matrix(), q.to_matrix())
    assert np.all(sim.velocity == 0) and sim.fov_deg == 60.0
    with pytest.raises(ValueError):
        sim.set_pose((math.nan, 0, 0), (1, 0, 0, 0))
    with pytest.raises(ValueError):
        sim.set_pose((0, 0, 0), (0, 0, 0, 0))


def test_target_by_index_and_the_autopilot_eta_and_actual_speed(field: object) -> None:
    from spacesim.sky.stars import single_star

    one = single_star((0.0, 0.0, -1.0), 0.0)
    star = type(one)(positions=np.array([[0.0, 0.0, -50.0]]), at_infinity=np.array([False]),
                     magnitude=np.array([1.0], dtype=np.float32), color=np.ones((1, 3), dtype=np.float32),
                     hip=np.array([7], dtype=np.int32), source="test")
    sim = Simulation(QuaternionCamera(), sky=Sky(star))
    keys = InputState()
    sim.set_target(0)
    sim.tick(keys)
    assert sim.target == 0 and sim.message == "target HIP 7"
    keys.press("autopilot")
    sim.tick(keys)
    eta0 = sim.autopilot.eta(sim.camera)
    assert eta0 is not None and eta0 > 0
    for _ in range(240):
        sim.tick(keys)
    assert sim.actual_speed > 1.0 and np.all(sim.velocity == 0)  # kinematic: velocity says 0, it moves
    eta1 = sim.autopilot.eta(sim.camera)
    assert eta1 is not None and eta1 < eta0
    with pytest.raises(ValueError):
        sim.set_target(5)


def test_a_version_1_file_without_the_new_kinds_replays_as_before(field: object, tmp_path: Path) -> None:
    """An old flight (only presses, scroll, look) replays to the same pose whether read by today's
    reader or fed by hand through the old path; the fov stays the header's."""
    path = tmp_path / "old.jsonl"
    cam = QuaternionCamera(orientation=look_orientation(0.0, 0.0))
    header = fl.make_header(cam.position, cam.orientation, view={"fov": 40.0})
    events = [{"tick": 3, "press": "forward"}, {"tick": 9, "scroll": 1.0}, {"tick": 20, "look": [3.0, 1.0]},
              {"tick": 30, "release": "forward"}, {"tick": 40, "end": True}]
    path.write_text("\n".join(json.dumps(x) for x in [header, *events]) + "\n")
    flight = fl.read_flight(path)
    sim = session_for_flight(flight, field=procedural_field(1, n=10)).simulation()
    for _ in fl.iter_ticks(flight, sim):
        pass
    by_hand = Simulation(fl.start_camera(flight.header), flight.header.settings, sky=None)
    keys = InputState()
    for t in range(40):
        if t == 3:
            keys.press("forward", "replay")
        if t == 9:
            by_hand.scroll(1.0)
        if t == 20:
            by_hand.look_delta(3.0, 1.0)
        if t == 30:
            keys.release("forward", "replay")
        by_hand.tick(keys)
    assert sim.camera.position.tobytes() == by_hand.camera.position.tobytes()
    assert sim.fov_deg == 40.0


@pytest.mark.parametrize(("line", "needle"), [
    ('{"tick": 1, "zoom": "a"}', "zoom must be a finite number"),
    ('{"tick": 1, "target": -1}', "target must be a star index"),
    ('{"tick": 1, "target": 1.5}', "target must be a star index"),
    ('{"tick": 1, "pose": {"position": [0, 0]}}', "pose must be"),
    ('{"tick": 1, "place": {"name": "", "position": [0, 0, 0]}}', "place must be"),
    ('{"tick": 1, "place": {"name": "GC", "position": [0, 0]}}', "place must be"),
    ('{"tick": 1, "place": "Galactic Centre"}', "place must be"),
    ('{"tick": 1, "pose": {"position": [0, 0, 0], "orientation": [0, 0, 0, 0]}}', "non-zero quaternion"),
    ('{"tick": 1, "pose": {"position": [0, 0, 0], "orientation": [1, 0, 0, 0], "fov": 200}}', "pose fov"),
])
def test_bad_new_events_are_one_line_errors(tmp_path: Path, line: str, needle: str) -> None:
    header = json.dumps(fl.make_header((0, 0, 0), (1, 0, 0, 0)))
    path = tmp_path / "bad.jsonl"
    path.write_text(f"{header}\n{line}\n")
    with pytest.raises(UsageError, match=needle):
        fl.read_flight(path)


def test_replaying_a_target_in_another_sky_is_exit_2(field: object, tmp_path: Path) -> None:
    _, path = _fly(field, tmp_path / "f.jsonl")
    flight = fl.read_flight(path)
    tiny = procedural_field(3, n=10)
    sim = session_for_flight(flight, field=tiny).simulation()
    with pytest.raises(UsageError, match="not a star of this field"):
        for _ in fl.iter_ticks(flight, sim):
            pass


def test_bookmarks_file(tmp_path: Path) -> None:
    path = tmp_path / "sub" / "bookmarks.json"
    b = Bookmarks(path)
    assert b.get(1) is None and b.problem is None
    b.save(1, (1.0, 2.0, 3.0), (0.5, 0.5, 0.5, 0.5), 30.0)
    b.save(9, (-1.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
    again = Bookmarks(path)
    assert again.get(1).fov == 30.0 and again.get(9).position == (-1.0, 0.0, 0.0)  # type: ignore[union-attr]
    assert 9 in again and 5 not in again
    assert not [p for p in path.parent.iterdir() if p.name.endswith(".part")]
    path.write_text("{not json")
    broken = Bookmarks(path)
    assert broken.get(1) is None and broken.problem and "ignored" in broken.problem
    broken.save(2, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))  # a save replaces the broken file
    assert Bookmarks(path).get(2) is not None and Bookmarks(path).problem is None
    with pytest.raises(ValueError):
        b.save(10, (0, 0, 0), (1, 0, 0, 0))


def test_bookmarks_default_to_the_user_data_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    assert Bookmarks().path == tmp_path / "spacesim" / "bookmarks.json"


def test_help_lists_the_new_keys() -> None:
    text = "\n".join(f"{k}  {d}" for k, d in [*help_lines(DEFAULT_BINDINGS), *MOUSE_HELP])
    for needle in ("Page Up", "Page Down", "Ctrl+wheel", "/  find a star", "L  star names", "C  constellation lines",
                   "V  constellation names", "B  constellation boundaries", "Y  RA/Dec grid", "F2  hide",
                   "Tab  captured-mouse look", "1  return to bookmark 1", "Ctrl+1 … Ctrl+9  save a bookmark",
                   "left click  target", "Ctrl+wheel  zoom", "wheel  speed", "left drag  look around"):
        assert needle in text, needle


def test_look_of_inverts_look_orientation() -> None:
    """The HUD's view centre, pasted into ``shot --look``, gives back the same orientation (poles too)."""
    from spacesim.nav.resolve import look_of
    from spacesim.seed.camera import look_orientation

    rng = np.random.default_rng(5)
    cases = [(0.0, 90.0, 0.0), (123.0, 90.0, 40.0), (300.0, -90.0, -20.0), (0.0, 0.0, 179.0)]
    cases += [(float(rng.uniform(0, 360)), float(rng.uniform(-90, 90)), float(rng.uniform(-180, 180)))
              for _ in range(200)]
    for ra, dec, roll in cases:
        a = look_orientation(ra, dec, roll).to_matrix()
        back = look_orientation(*look_of(a)).to_matrix()
        assert np.abs(back - a).max() < 1e-9, (ra, dec, roll)


def test_search_prompt() -> None:
    from spacesim.nav.resolve import Resolver
    from spacesim.nav.search import SearchPrompt

    p = SearchPrompt(Resolver({27989: "Betelgeuse", 32349: "Sirius"}, brightness={32349: -1.46, 27989: 0.45}))
    p.type("ignored")  # closed: nothing happens
    assert p.lines() == [] and p.accept() is None
    p.open()
    for c in "xyzzy":
        p.type(c)
    assert p.accept() is None and p.active and "closest" in (p.error or "")
    assert "closest" in p.lines()[1]
    for _ in range(5):
        p.backspace()
    p.type("siri\n")  # control characters are dropped
    assert p.text == "siri" and p.lines() == ["find: siri_", "  Sirius"]
    t = p.accept()
    assert t is not None and t.hip == 32349 and not p.active
    p.open()
    p.type("83.8,-5")
    assert p.accept().kind == "direction"  # type: ignore[union-attr]
    p.open()
    p.type("x" * 100)
    assert len(p.text) == 64
    p.cancel()
    assert not p.active and p.text == ""


def test_star_under_cursor() -> None:
    from spacesim.nav.targeting import star_under_cursor
    from spacesim.seed.camera import look_orientation
    from spacesim.seed.projection import project_to_pixel

    pos = np.array([[10.0, 0.0, 0.0], [10.0, 0.3, 0.0], [-10.0, 0.0, 0.0], [10.0, -2.0, 1.0]])
    f = type(procedural_field(1, n=1))(
        positions=pos, at_infinity=np.zeros(4, dtype=bool), magnitude=np.array([5.0, 0.0, -5.0, 12.0], np.float32),
        color=np.ones((4, 3), np.float32), hip=np.zeros(4, np.int32), source="test")
    cam = QuaternionCamera(orientation=look_orientation(0.0, 0.0))
    size = (400, 300)
    p0 = project_to_pixel(cam, pos[0], size, 60.0)
    p1 = project_to_pixel(cam, pos[1], size, 60.0)
    p3 = project_to_pixel(cam, pos[3], size, 60.0)
    assert p0 is not None and p1 is not None and p3 is not None
    assert star_under_cursor(cam, f, size, 60.0, *p0) == 0
    # between the two, nearer the faint one: the bright one wins (brightness-weighted, as T does)
    mid = (0.6 * p0[0] + 0.4 * p1[0], p0[1])
    assert abs(p0[0] - p1[0]) < 20 and star_under_cursor(cam, f, size, 60.0, *mid) == 1
    assert star_under_cursor(cam, f, size, 60.0, *p3) is None  # fainter than the limit
    assert star_under_cursor(cam, f, size, 60.0, 5.0, 5.0) is None  # empty sky; star 2 is behind


def test_the_bundled_version_1_tour_replays_as_before() -> None:
    """The bundled tour (a version-1 flight, no zoom/target/pose events) ends where it always ended:
    the final position computed before the zoom, target and pose events existed, pinned here."""
    from spacesim.app import replay

    flight = fl.read_flight(replay.tour_path())
    assert not {"zoom", "target", "pose"} & {e.kind for e in flight.events}
    cam = session_for_flight(flight, fallback=True).final_pose()
    np.testing.assert_allclose(cam.position, [4.25509961, 44.83103383, 12.18757091], rtol=0, atol=1e-7)
