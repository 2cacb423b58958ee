from __future__ import annotations

import json
import math
import random
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacesim.app.session import session_for_flight
from spacesim.core.errors import UsageError
from spacesim.flight.controls import ACTIONS, HELD_ACTIONS, InputState
from spacesim.flight.recording import (
    FlightRecorder,
    iter_ticks,
    make_header,
    parse_flight,
    read_flight,
    start_camera,
)
from spacesim.flight.simulation import SimSettings, Simulation, Sky
from spacesim.seed.camera import Camera
from spacesim.seed.quaternion import Quaternion
from spacesim.sky.stars import StarField, procedural_field

HEADER = ('{"format": "spacesim-flight", "version": 1, "tick_rate": 120, "camera": "quaternion", '
          '"start": {"position": [0, 0, 0], "orientation": [1, 0, 0, 0]}}')


def pose(cam: Camera) -> tuple[list[float], list[float]]:
    return cam.position.tolist(), cam.orientation_matrix().ravel().tolist()


def live_flight(path: Path, camera: str = "quaternion", seed: int = 3, ticks: int = 900,
                s: SimSettings | None = None) -> Simulation:
    """A scripted 'live' run: random key changes, wheel, drag and gamepad, recorded through the hook."""
    s = s or SimSettings(model="inertial", damping=0.7)
    header = make_header((1.5, -2.0, 0.25), Quaternion(0.9, 0.1, -0.3, 0.2).normalized(), camera=camera,
                         settings=s, stars={"source": "procedural", "seed": 1}, created="test")
    rng = random.Random(seed)
    rec = FlightRecorder(path, header)
    sim = Simulation(start_camera(parse_flight((json.dumps(header) + "\n").encode()).header), s, sky=None)
    rec.attach(sim)
    keys = InputState()
    held = sorted(HELD_ACTIONS)
    oneshot = ["speed_up", "speed_down", "stop", "toggle_inertia", "toggle_camera", "pause", "screenshot"]
    for _ in range(ticks):
        r = rng.random()
        if r < 0.08:
            a = rng.choice(held)
            (keys.release if keys.held(a) else keys.press)(a, rng.choice(["K1", "K2"]))
        elif r < 0.09:
            keys.press(rng.choice(oneshot))
        elif r < 0.12:
            sim.look_delta(rng.uniform(-20, 20), rng.uniform(-20, 20))
        elif r < 0.13:
            sim.scroll(rng.choice([-1.0, 1.0, 0.5]))
        elif r < 0.15:
            sim.set_axes(*(rng.uniform(-1, 1) for _ in range(6)))
        sim.tick(keys)
    rec.close()
    rec.close()  # idempotent
    return sim


@pytest.mark.parametrize("camera", ["quaternion", "matrix"])
def test_round_trip_is_bit_identical(tmp_path: Path, camera: str) -> None:
    path = tmp_path / "f.jsonl"
    sim = live_flight(path, camera)
    flight = read_flight(path)
    assert flight.warnings == ()
    assert flight.end_tick == sim.tick_count == 900
    assert len(flight.events) > 50
    assert {e.kind for e in flight.events} >= {"press", "release", "look", "scroll", "axes"}
    cam = session_for_flight(flight, field=procedural_field(1, n=10)).final_pose()
    assert pose(cam) == pose(sim.camera)  # bit for bit, not approximately
    assert type(cam) is type(sim.camera)
    lines = path.read_text().splitlines()
    assert json.loads(lines[-1]) == {"tick": 900, "end": True}


def test_iter_ticks_yields_every_tick(tmp_path: Path) -> None:
    path = tmp_path / "f.jsonl"
    live = live_flight(path, ticks=200)
    flight = read_flight(path)
    sim = session_for_flight(flight, field=procedural_field(seed=1, n=10)).simulation()
    seen = list(iter_ticks(flight, sim))
    assert seen == list(range(1, 201))
    assert pose(sim.camera) == pose(live.camera)
    with pytest.raises(ValueError, match="fresh"):
        next(iter_ticks(flight, sim))


def test_recorder_flushes_line_by_line(tmp_path: Path) -> None:
    path = tmp_path / "f.jsonl"
    sim = Simulation(start_camera(parse_flight((HEADER + "\n").encode()).header), sky=None)
    with FlightRecorder(path, json.loads(HEADER)) as rec:
        rec.attach(sim)
        assert path.read_text().count("\n") == 1  # the header is on disk at once
        keys = InputState()
        keys.press("yaw_left")
        sim.tick(keys)
        sim.tick(keys)
        assert path.read_text().splitlines()[-1] == '{"tick": 0, "press": "yaw_left"}'  # before close
        keys.release("yaw_left")
        sim.tick(keys)
    assert path.read_text().splitlines()[-2:] == ['{"tick": 2, "release": "yaw_left"}', '{"tick": 3, "end": true}']


def test_recorder_errors(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="cannot write flight file"):
        FlightRecorder(tmp_path / "no" / "dir.jsonl", json.loads(HEADER))
    with pytest.raises(UsageError, match="format must be 'spacesim-flight'"):
        FlightRecorder(tmp_path / "x.jsonl", {**json.loads(HEADER), "format": "other"})
    assert not (tmp_path / "x.jsonl").exists()
    if Path("/dev/full").exists():
        with pytest.raises(UsageError, match="cannot write flight file /dev/full"):
            FlightRecorder("/dev/full", json.loads(HEADER))


def test_truncated_last_line_is_skipped_with_one_warning(tmp_path: Path) -> None:
    path = tmp_path / "f.jsonl"
    live_flight(path, ticks=300)
    lines = path.read_text().splitlines(keepends=True)
    # the crash: the end line never came and the last event line is cut mid-way
    cut = "".join(lines[:-2]) + lines[-2][: len(lines[-2]) // 2]
    path.write_text(cut)
    flight = read_flight(path)
    assert len(flight.warnings) == 2  # the cut line, and the missing end line
    n = len(lines) - 1
    assert f"line {n} is cut off" in flight.warnings[0]
    assert "no end line" in flight.warnings[1]
    last = json.loads(lines[-3])["tick"]
    assert flight.end_tick == last + 1
    session_for_flight(flight, field=procedural_field(1, n=10)).final_pose()  # replays up to the last complete line
    # cut off only the end line: one warning
    path.write_text("".join(lines[:-1]) + lines[-1][:5])
    flight = read_flight(path)
    assert len(flight.warnings) == 2 and flight.end_tick == json.loads(lines[-2])["tick"] + 1
    path.write_text("".join(lines[:-1]))
    assert len(read_flight(path).warnings) == 1
    path.write_text("".join(lines)[:-1])  # complete but no final newline: fine
    assert read_flight(path).warnings == ()


def bad(tmp_path: Path, *lines: str) -> str:
    path = tmp_path / "bad.jsonl"
    path.write_text("".join(line + "\n" for line in lines))
    with pytest.raises(UsageError) as e:
        read_flight(path)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(str(path))
    return msg[len(str(path)):]


def test_bad_flight_files(tmp_path: Path) -> None:
    ev = '{"tick": 1, "press": "forward"}'
    assert bad(tmp_path, HEADER, ev, "{not json").startswith(": line 3: not JSON")
    assert bad(tmp_path) == ": line 1: missing header (the file is empty)"
    assert bad(tmp_path, ev).startswith(": line 1: missing header")
    assert "line 1: format must be 'spacesim-flight'" in bad(tmp_path, HEADER.replace("spacesim-flight", "x"))
    assert "line 1: unsupported version 2" in bad(tmp_path, HEADER.replace('"version": 1', '"version": 2'))
    assert "line 1: unsupported version true" in bad(tmp_path, HEADER.replace('"version": 1', '"version": true'))
    msg = bad(tmp_path, HEADER, ev, '{"tick": 2, "press": "fly"}')
    assert "line 3: unknown action \"fly\"" in msg and "valid: forward, backward" in msg
    assert "line 3: ticks go backwards (0 after 1)" in bad(tmp_path, HEADER, ev, '{"tick": 0, "release": "forward"}')
    assert "line 3: ticks go backwards" in bad(tmp_path, HEADER, ev, '{"tick": 0, "end": true}')
    assert "line 3: an event after the end line (tick 4)" in bad(tmp_path, HEADER, '{"tick": 4, "end": true}', ev)
    zero = HEADER.replace("[1, 0, 0, 0]", "[0, 0, 0, 0]")
    assert "line 1: bad start pose: orientation must not be the zero quaternion" in bad(tmp_path, zero)
    nan = HEADER.replace("[0, 0, 0]", "[0, NaN, 0]")
    assert "line 1: not JSON" in bad(tmp_path, nan)
    big = HEADER.replace("[0, 0, 0]", "[0, 1e999, 0]")
    assert "line 1: bad start pose: position must be 3 finite numbers" in bad(tmp_path, big)
    assert "line 1: unknown header key \"colour\"" in bad(tmp_path, HEADER[:-1] + ', "colour": 1}')
    msg = bad(tmp_path, HEADER, '{"tick": 1, "presss": "up"}')
    assert "line 2: unknown key \"presss\" (did you mean press?)" in msg
    assert "line 2: tick must be a whole number" in bad(tmp_path, HEADER, '{"tick": 1.5, "press": "up"}')
    assert "line 2: tick must be a whole number" in bad(tmp_path, HEADER, '{"tick": -1, "press": "up"}')
    two = '{"tick": 1, "press": "up", "release": "up"}'
    assert "line 2: an event needs exactly one of" in bad(tmp_path, HEADER, two)
    assert "line 2: axes must be 6 numbers" in bad(tmp_path, HEADER, '{"tick": 1, "axes": [2, 0, 0, 0, 0, 0]}')
    assert "line 2: look must be 2 finite numbers" in bad(tmp_path, HEADER, '{"tick": 1, "look": [1]}')
    assert "line 1: settings: unknown setting 'warp'" in bad(tmp_path, HEADER[:-1] + ', "settings": {"warp": 9}}')
    assert "line 1: settings: speed must be in" in bad(tmp_path, HEADER[:-1] + ', "settings": {"speed": -9}}')
    with pytest.raises(UsageError, match=r"^x\.jsonl: line 2: not UTF-8 text$"):
        parse_flight(HEADER.encode() + b"\n\xff\xfe\n", "x.jsonl")
    with pytest.raises(UsageError, match="does not exist"):
        read_flight(tmp_path / "nope.jsonl")


def test_blank_lines_and_trailing_newline_ok(tmp_path: Path) -> None:
    p = tmp_path / "f.jsonl"
    p.write_text(HEADER + "\n\n" + '{"tick": 0, "press": "pitch_up"}\n' + '{"tick": 60, "end": true}\n')
    f = read_flight(p)
    assert f.end_tick == 60 and len(f.events) == 1 and f.warnings == ()
    cam = session_for_flight(f, field=procedural_field(1, n=10)).final_pose()
    assert math.degrees(math.acos(-cam.forward[2])) == pytest.approx(45.0 * 60 / 120, abs=1e-9)


_event = st.one_of(
    st.fixed_dictionaries({"tick": st.integers(-2, 50), "press": st.sampled_from([*ACTIONS, "nope", 3])}),
    st.fixed_dictionaries({"tick": st.integers(0, 50), "release": st.sampled_from(ACTIONS)}),
    st.fixed_dictionaries({"tick": st.integers(0, 50), "look": st.lists(st.floats(), max_size=3)}),
    st.fixed_dictionaries({"tick": st.integers(0, 50), "axes": st.lists(st.floats(-1.5, 1.5), max_size=7)}),
    st.fixed_dictionaries({"tick": st.integers(0, 50), "scroll": st.one_of(st.floats(), st.booleans())}),
    st.fixed_dictionaries({"tick": st.integers(0, 60), "end": st.sampled_from([True, 1, False])}),
    st.dictionaries(st.sampled_from(["tick", "press", "end", "x"]), st.integers(0, 5)),
)
_line = st.one_of(_event.map(json.dumps), st.text(max_size=30), st.just(HEADER), st.just("[]"), st.just("nul"))
_header = st.sampled_from([
    HEADER, HEADER.replace("quaternion", "matrix"), HEADER.replace("120", "0"), "{}", "",
    HEADER.replace("[1, 0, 0, 0]", "[0, 0, 0, 1e-320]"), HEADER[:-1] + ', "settings": {"model": "x"}}',
    HEADER[:-1] + ', "settings": {"step_mode": true, "damping": 0}}', HEADER[:-1] + ', "settings": []}',
])


@settings(max_examples=300, deadline=None)
@given(_header, st.lists(_line, max_size=10), st.booleans())
def test_fuzz_flight_lines_only_usage_errors(header: str, lines: list[str], newline: bool) -> None:
    text = "\n".join([header, *lines]) + ("\n" if newline else "")
    try:
        flight = parse_flight(text.encode("utf-8", "surrogatepass"), "fuzz.jsonl")
    except UsageError as e:
        assert "\n" not in str(e) and str(e).startswith("fuzz.jsonl")
        return
    cam = session_for_flight(flight, field=procedural_field(1, n=10)).final_pose()
    assert np.all(np.isfinite(cam.position))


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=200))
def test_fuzz_bytes_only_usage_errors(raw: bytes) -> None:
    try:
        parse_flight(HEADER.encode() + b"\n" + raw, "fuzz.jsonl")
    except UsageError as e:
        assert "\n" not in str(e)


def _three_stars() -> StarField:
    dirs = np.array([[0.0, 0.1, -1.0], [0.866, 0.0, -0.5], [-0.3, 1.0, 0.4]])  # ahead, 60° right, above
    pos = dirs / np.linalg.norm(dirs, axis=1)[:, None] * np.array([[3.0], [6.0], [2.0]])
    return StarField(positions=pos, at_infinity=np.zeros(3, dtype=bool),
                     magnitude=np.array([1.0, 0.0, 2.0], dtype=np.float32),
                     color=np.ones((3, 3), dtype=np.float32), hip=np.array([7, 8, 9], dtype=np.int32),
                     source="test")


def test_targeting_and_autopilot_replay_bit_identically(tmp_path: Path) -> None:
    """T and G act inside the tick: a flight records only the presses, and a replay in the same
    field flies the same autopilot — target pick, slerp turn, approach, takeover — bit for bit."""
    field = _three_stars()
    s = SimSettings(model="inertial")
    header = make_header((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), settings=s, stars={"source": "procedural", "seed": 1})
    path = tmp_path / "ap.jsonl"
    rec = FlightRecorder(path, header)
    sim = Simulation(start_camera(parse_flight((json.dumps(header) + "\n").encode()).header), s, sky=Sky(field))
    rec.attach(sim)
    keys = InputState()
    script = {5: ("press", "target"), 6: ("press", "autopilot"),  # to star 0, just off the centre
              30: ("press", "yaw_right"), 190: ("release", "yaw_right"),  # take over: 60° right
              191: ("press", "target"), 192: ("press", "autopilot"), 700: ("press", "pause"),
              800: ("press", "pause")}
    targets = set()
    for tick in range(2400):
        if tick in script:
            kind, action = script[tick]
            (keys.press if kind == "press" else keys.release)(action, "K")
        sim.tick(keys)
        if sim.target is not None:
            targets.add(sim.target)
    rec.close()
    assert targets == {0, 1}  # the takeover pointed the camera at another star, and T picked it
    assert not sim.autopilot_engaged and sim.autopilot.outcome == "arrived"
    assert float(np.linalg.norm(field.positions[1] - sim.camera.position)) == pytest.approx(0.01, abs=1e-12)
    flight = read_flight(path)
    kinds = [e.value for e in flight.events if e.kind == "press"]
    assert kinds.count("target") == 2 and kinds.count("autopilot") == 2
    cam = session_for_flight(flight, field=field).final_pose()
    assert pose(cam) == pose(sim.camera)  # bit for bit
    replayed = Simulation(start_camera(flight.header), flight.header.settings, flight.header.tick_rate,
                          sky=Sky(field, {8: "Octo"}))
    for _ in iter_ticks(flight, replayed):
        pass
    assert replayed.target == 1 and replayed.target_info().name == "Octo"  # type: ignore[union-attr]
    # without the field, T finds nothing and G does nothing: a different flight
    assert pose(session_for_flight(flight, field=procedural_field(1, n=10)).final_pose()) != pose(sim.camera)


def test_huge_and_tiny_start_quaternions_are_valid_rotations() -> None:
    import math

    from spacesim.flight.recording import parse_flight, start_camera

    for o in ("[1e200, 1e200, 0, 0]", "[1e-320, 0, 0, 1e-320]"):
        raw = ('{"format": "spacesim-flight", "version": 1, "tick_rate": 120, "camera": "quaternion", '
               f'"start": {{"position": [0, 0, 0], "orientation": {o}}}}}\n{{"tick": 1, "end": true}}\n').encode()
        cam = start_camera(parse_flight(raw, "f").header)
        assert math.isclose(cam.orientation.norm(), 1.0, abs_tol=1e-15)
        assert cam.orthonormality_error() < 1e-15


def test_ticks_are_capped_so_a_tiny_file_cannot_mean_days_of_replay() -> None:
    from spacesim.core.errors import UsageError
    from spacesim.flight.recording import MAX_TICK, parse_flight

    head = ('{"format": "spacesim-flight", "version": 1, "tick_rate": 120, "camera": "quaternion", '
            '"start": {"position": [0, 0, 0], "orientation": [1, 0, 0, 0]}}\n')
    assert MAX_TICK <= 10**8
    with pytest.raises(UsageError, match="line 2"):
        parse_flight((head + f'{{"tick": {MAX_TICK + 1}, "end": true}}\n').encode(), "f")
