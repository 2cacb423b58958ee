"""``spacesim replay``: frame sampling, PNG and MP4 output, bad files, no partial output, the tour."""
from __future__ import annotations

import itertools
import json
import math
import re
import shlex
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import part_files
from PIL import Image

from spacesim.app import cli, replay
from spacesim.app.replay import final_pose_text, frame_ticks, frames_at, replay_frames, tour_path, view_of
from spacesim.app.session import session_for_flight
from spacesim.flight.controls import InputState
from spacesim.flight.recording import FlightRecorder, make_header, parse_flight, read_flight, start_camera
from spacesim.flight.simulation import SimSettings, Simulation
from spacesim.seed.camera import look_orientation
from spacesim.sky.stars import procedural_field

SIZE = (160, 96)


def record(path: Path, ticks: int = 96, camera: str = "quaternion") -> Simulation:
    """A short flight: turn right, roll, boost forward; procedural sky, looking at a star-rich area."""
    s = SimSettings(speed=0.5)
    header = make_header((0.0, 0.0, 0.0), look_orientation(30.0, 10.0), camera=camera, settings=s,
                         stars={"source": "procedural", "seed": 4}, view={"fov": 50.0})
    sim = Simulation(start_camera(parse_flight((json.dumps(header) + "\n").encode()).header), s, sky=None)
    keys = InputState()
    with FlightRecorder(path, header) as rec:
        rec.attach(sim)
        for t in range(ticks):
            if t == 5:
                keys.press("yaw_right")
            if t == 40:
                keys.release("yaw_right")
                keys.press("roll_left")
                keys.press("forward")
            if t == 70:
                keys.press("boost")
                sim.look_delta(12.0, -4.0)
            sim.tick(keys)
    return sim


def replay_cli(*argv: str) -> int:
    return cli.main(["replay", *argv])


@pytest.fixture()
def flight_file(tmp_path: Path) -> Path:
    path = tmp_path / "f.jsonl"
    record(path)
    return path


# -- frame sampling --------------------------------------------------------------------------------------
@pytest.mark.parametrize(("n", "rate", "fps"), [(0, 120, 30), (1, 120, 30), (96, 120, 10), (5640, 120, 30),
                                                (100, 120, 7), (10, 120, 240), (37, 60, 60)])
def test_frame_ticks(n: int, rate: int, fps: int) -> None:
    ticks = frame_ticks(n, rate, fps)
    assert ticks[-1] == n  # the last frame is the final pose
    assert ticks[0] == 0  # the first is the start pose
    assert all(a <= b for a, b in itertools.pairwise(ticks))
    for k, t in enumerate(ticks[:-1]):
        assert t == math.floor(k * rate / fps + 0.5) and t < n
    k_next = len(ticks) - 1  # the first k left out must already reach the end
    assert math.floor(k_next * rate / fps + 0.5) >= n


def test_frame_ticks_exact_count() -> None:
    assert len(frame_ticks(120, 120, 30)) == 31  # 0, 4, …, 116, then 120
    assert len(frame_ticks(5640, 120, 30)) == 1411  # the tour at 30 fps: 47 s
    assert frame_ticks(3, 120, 240) == [0, 1, 1, 2, 2, 3]  # fps above the tick rate repeats states


# -- the pose path (no GL) ---------------------------------------------------------------------------------
def test_no_out_prints_the_final_pose(flight_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert replay_cli(str(flight_file)) == 0
    out = capsys.readouterr().out
    cam = session_for_flight(read_flight(flight_file), field=procedural_field(1, n=10)).final_pose()
    assert "ticks: 96 at 120 Hz" in out
    pos = [float(v) for v in out.split("position: ")[1].splitlines()[0].split(", ")]
    assert pos == cam.position.tolist()  # repr floats: bit for bit
    q = [float(v) for v in out.split("orientation: ")[1].splitlines()[0].split(", ")]
    assert q == list(cam.orientation)  # type: ignore[attr-defined]
    assert np.linalg.norm(cam.position) > 0.1  # it did move


def test_final_pose_text_matrix_camera(tmp_path: Path) -> None:
    path = tmp_path / "m.jsonl"
    record(path, camera="matrix")
    flight = read_flight(path)
    text = final_pose_text(flight, session_for_flight(flight, field=procedural_field(1, n=10)).final_pose())
    assert "camera: matrix" in text and "not finite" not in text


def test_view_of_header() -> None:
    flight = parse_flight((json.dumps(make_header((0, 0, 0), (1, 0, 0, 0), stars="procedural",
                                                  view={"fov": 40, "exposure": 3.0, "width": 9})) + "\n").encode())
    v = view_of(flight.header)
    assert (v.source, v.seed, v.settings.fov_deg, v.settings.exposure) == ("procedural", 1, 40.0, 3.0)
    default = view_of(parse_flight((json.dumps(make_header((0, 0, 0), (1, 0, 0, 0))) + "\n").encode()).header)
    assert default.source is None and default.settings.fov_deg == 60.0


# -- bad input: exit 2, the line, nothing written ------------------------------------------------------------
HEADER = make_header((0, 0, 0), (1, 0, 0, 0), stars={"source": "procedural", "seed": 1})
H = json.dumps(HEADER)
BAD = {
    "not_json": (H + '\n{"tick": 1, "press": "forward"}\n{"tick": 2, oops}\n{"tick": 3, "end": true}\n', 3, "not JSON"),
    "wrong_format": ('{"format": "other", "version": 1}\n{"tick": 1, "end": true}\n', 1, "format"),
    "wrong_version": (H.replace('"version": 1', '"version": 7') + '\n{"tick": 1, "end": true}\n', 1, "version"),
    "unknown_action": (H + '\n{"tick": 1, "press": "warp_drive"}\n{"tick": 2, "end": true}\n', 2, "unknown action"),
    "backwards": (H + '\n{"tick": 5, "press": "forward"}\n{"tick": 3, "release": "forward"}\n', 3, "backwards"),
    "missing_header": ('{"tick": 0, "press": "forward"}\n{"tick": 2, "end": true}\n', 1, "header"),
    "bad_stars": (json.dumps({**HEADER, "stars": {"source": "andromeda"}}) + '\n{"tick": 1, "end": true}\n', 1,
                  "star source"),
    "bad_view": (json.dumps({**HEADER, "view": {"fov": 500}}) + '\n{"tick": 1, "end": true}\n', 1, "fov"),
}


@pytest.mark.parametrize("case", sorted(BAD))
@pytest.mark.parametrize("suffix", ["out.mp4", "frames"])
def test_bad_flight_exits_2_with_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, suffix: str
) -> None:
    text, line, words = BAD[case]
    path = tmp_path / "bad.jsonl"
    path.write_text(text, encoding="utf-8")
    out = tmp_path / suffix
    assert replay_cli(str(path), "--out", str(out), "--size", "32x32") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"line {line}" in err and words in err, err
    assert not out.exists()
    assert part_files(tmp_path) == []


def test_missing_and_empty_flight(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert replay_cli(str(tmp_path / "nope.jsonl")) == 2
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "empty.jsonl").write_bytes(b"")
    assert replay_cli(str(tmp_path / "empty.jsonl")) == 2
    assert "line 1" in capsys.readouterr().err


@pytest.mark.parametrize(("out", "size", "words"), [
    ("no/such/dir/out.mp4", "32x32", "does not exist"),
    ("no/such/dir/frames", "32x32", "does not exist"),
    ("out.gif", "32x32", "must be an .mp4 file or a directory"),
    ("odd.mp4", "33x32", "even width and height"),
])
def test_bad_out_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], flight_file: Path,
                         out: str, size: str, words: str) -> None:
    target = tmp_path / out
    assert replay_cli(str(flight_file), "--out", str(target), "--size", size) == 2
    assert words in capsys.readouterr().err
    assert not target.exists() and part_files(tmp_path) == []


def test_non_empty_dir_and_existing_file_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 flight_file: Path) -> None:
    full = tmp_path / "full"
    full.mkdir()
    (full / "keep.txt").write_text("mine")
    assert replay_cli(str(flight_file), "--out", str(full)) == 2
    assert "not empty" in capsys.readouterr().err
    assert sorted(p.name for p in full.iterdir()) == ["keep.txt"]
    assert replay_cli(str(flight_file), "--out", "/dev/full") == 2
    assert "must be an .mp4 file or a directory" in capsys.readouterr().err


def test_missing_imageio_ffmpeg_exits_3(tmp_path: Path, capsys: pytest.CaptureFixture[str], flight_file: Path,
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import raises ImportError
    out = tmp_path / "v.mp4"
    assert replay_cli(str(flight_file), "--out", str(out)) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "spacesim[" not in err
    command = shlex.split(err.split("not installed — ")[1].split(" (or")[0])  # the hint runs from here:
    assert Path(command[0]).resolve() == (Path(sys.executable).parent / "pip").resolve()  # this Python's pip
    assert command[1:] == ["install", "imageio-ffmpeg"]
    assert not out.exists() and part_files(tmp_path) == []


# -- rendering (GL) -----------------------------------------------------------------------------------------
def _frames(flight_path: Path, ctx: Any, fps: int = 10) -> list[tuple[int, np.ndarray]]:
    from spacesim.render.offscreen import HeadlessRenderer

    session = session_for_flight(read_flight(flight_path))
    with HeadlessRenderer(SIZE, session.settings, ctx=ctx) as r:
        r.set_stars(session.field)
        return list(replay_frames(session, r, fps))


@pytest.mark.gl
def test_replay_is_deterministic_and_ends_on_the_final_pose(ctx: Any, flight_file: Path) -> None:
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.sky.stars import load_field

    a, b = _frames(flight_file, ctx), _frames(flight_file, ctx)
    assert [t for t, _ in a] == frame_ticks(96, 120, 10)
    assert all(np.array_equal(x, y) for (_, x), (_, y) in zip(a, b, strict=True))
    flight = read_flight(flight_file)
    cam = session_for_flight(flight, field=procedural_field(1, n=10)).final_pose()
    v = view_of(flight.header)
    with HeadlessRenderer(SIZE, v.settings, ctx=ctx) as r:
        r.set_stars(load_field(v.source, v.seed))
        screenshot = r.render(cam)  # what a screenshot at the end shows
        [(t_end, last)] = list(frames_at(session_for_flight(flight), [96], r))
    assert t_end == 96
    assert np.array_equal(a[-1][1], screenshot) and np.array_equal(last, screenshot)
    assert a[0][1].max() > 100 and screenshot.max() > 100  # stars, not black
    assert not np.array_equal(a[0][1], a[-1][1])  # and the view did change


@pytest.mark.gl
def test_replay_to_png_dir(ctx: Any, tmp_path: Path, flight_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "frames"
    assert replay_cli(str(flight_file), "--out", str(out), "--size", "160x96", "--fps", "10") == 0
    assert str(out) in capsys.readouterr().out
    names = sorted(p.name for p in out.iterdir())
    n = len(frame_ticks(96, 120, 10))
    assert names == [f"frame_{k:05d}.png" for k in range(n)]
    expected = _frames(flight_file, ctx)
    for k in (0, n // 2, n - 1):
        img = np.asarray(Image.open(out / names[k]).convert("RGB"))
        assert img.shape == (96, 160, 3)
        assert np.array_equal(img, expected[k][1])  # the files are the deterministic frames
        assert img.max() > 100
    assert part_files(tmp_path) == []
    empty = tmp_path / "empty"
    empty.mkdir()  # an empty existing directory is filled
    assert replay_cli(str(flight_file), "--out", str(empty), "--size", "32x32", "--fps", "1") == 0
    assert len(list(empty.iterdir())) == len(frame_ticks(96, 120, 1))


@pytest.mark.gl
def test_replay_out_reports_progress_line_by_line_when_piped(tmp_path: Path, flight_file: Path,
                                                             capsys: pytest.CaptureFixture[str],
                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """Piped (stderr is no terminal): one line at the start, lines with the frames done and the time left
    while it runs, one at the end — no carriage returns; in a terminal, a tqdm bar."""
    from spacesim.core import progress as progress_mod

    n = len(frame_ticks(96, 120, 10))
    clock = iter(range(10_000))  # one "second" per look at the clock: a line every 5 frames or so
    monkeypatch.setattr(progress_mod.time, "monotonic", lambda: float(next(clock)))
    out = tmp_path / "frames"
    assert replay_cli(str(flight_file), "--out", str(out), "--size", "32x32", "--fps", "10") == 0
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("replay:")]
    assert "\r" not in err and lines[0] == f"replay: 0/{n} frames"
    assert re.fullmatch(rf"replay: {n}/{n} frames \(100%\), done in \d+ s", lines[-1])
    middle = lines[1:-1]
    assert middle and all(re.fullmatch(rf"replay: \d+/{n} frames \(\d+%\), \d+ s left", m) for m in middle)
    done = [int(m.split()[1].split("/")[0]) for m in middle]
    assert done == sorted(done) and 0 < done[0] < n


def test_progress_is_a_bar_on_a_terminal() -> None:
    import io

    from tqdm import tqdm

    from spacesim.core.progress import LineProgress, progress

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    with progress(10, "replay", Tty()) as bar:
        assert isinstance(bar, tqdm)
    with progress(10, "replay", io.StringIO()) as lines:
        assert isinstance(lines, LineProgress)


@pytest.mark.gl
def test_replay_to_mp4(ctx: Any, tmp_path: Path, flight_file: Path) -> None:
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="MP4 output needs the video extra")
    out = tmp_path / "flight.MP4"
    assert replay_cli(str(flight_file), "--out", str(out), "--size", "160x96", "--fps", "10") == 0
    assert out.is_file() and part_files(tmp_path) == []
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert tuple(meta["size"]) == SIZE and meta["fps"] == 10
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(96, 160, 3) for f in reader]
    expected = _frames(flight_file, ctx)
    assert len(frames) == len(expected) == len(frame_ticks(96, 120, 10))
    for got, (_, want) in zip(frames, expected, strict=True):
        assert got.max() > 60  # not black
        # lossy, but the same picture: bright pixels where the stars are
        stars = want.max(axis=2) > 120
        assert got.max(axis=2)[stars].mean() > 2 * got.max(axis=2)[~stars].mean()


@pytest.mark.gl
@pytest.mark.parametrize("suffix", ["out.mp4", "frames"])
def test_interrupt_leaves_nothing(tmp_path: Path, flight_file: Path, monkeypatch: pytest.MonkeyPatch,
                                  capsys: pytest.CaptureFixture[str], suffix: str) -> None:
    if suffix.endswith(".mp4"):
        pytest.importorskip("imageio_ffmpeg", reason="MP4 output needs the video extra")
    real = replay.frames_at
    calls = 0

    def interrupted(*a: Any, **k: Any) -> Any:
        nonlocal calls
        for item in real(*a, **k):
            calls += 1
            if calls == 4:
                raise KeyboardInterrupt
            yield item

    monkeypatch.setattr(replay, "frames_at", interrupted)
    out = tmp_path / suffix
    assert replay_cli(str(flight_file), "--out", str(out), "--size", "32x32", "--fps", "30") == 130
    assert calls == 4
    assert not out.exists() and part_files(tmp_path) == []


@pytest.mark.gl
def test_truncated_last_line_warns_once_and_replays(tmp_path: Path, flight_file: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    raw = flight_file.read_bytes()
    cut = raw[: raw.rstrip(b"\n").rfind(b"\n") + 1]  # drop the end line …
    lines = cut.rstrip(b"\n").split(b"\n")
    path = tmp_path / "cut.jsonl"
    path.write_bytes(b"\n".join(lines[:-1]) + b"\n" + lines[-1][:-7])  # … and cut the last event mid-line
    out = tmp_path / "frames"
    assert replay_cli(str(path), "--out", str(out), "--size", "32x32", "--fps", "5") == 0
    err = capsys.readouterr().err
    warnings = [ln for ln in err.splitlines() if "warning" in ln]
    assert any("cut off" in w and f"line {len(lines)}" in w for w in warnings), err
    assert len([w for w in warnings if "line" in w and "cut off" in w and "no end line" not in w]) == 1
    assert out.is_dir() and len(list(out.iterdir())) >= 1


# -- the bundled tour -------------------------------------------------------------------------------------
def test_tour_flight_is_valid() -> None:
    flight = read_flight(tour_path())
    h = flight.header
    assert flight.warnings == ()
    assert h.tick_rate == 120 and 30.0 <= flight.end_tick / h.tick_rate <= 60.0
    assert view_of(h).source == "hipparcos"
    kinds = {e.kind for e in flight.events}
    assert {"press", "release", "axes"} <= kinds
    cam = session_for_flight(flight, field=procedural_field(1, n=10)).final_pose()
    assert 20.0 < float(np.linalg.norm(cam.position)) < 100.0  # it flew out some parsecs
    assert cam.orthonormality_error() < 1e-12


# the tour starts at the Sun: its galaxy stars near it are cells of the ones around the Sun to V 9 that
# the galaxy-star tests generate on their xdist worker (``memo_cells``; a cell is a pure function of its key)
@pytest.mark.slow
@pytest.mark.gl
@pytest.mark.xdist_group("galaxy-stars-cells-at-the-sun")
@pytest.mark.usefixtures("memo_cells")
def test_render_tour(ctx: Any, tmp_path: Path) -> None:
    out = tmp_path / "tour"
    paths = replay.render_tour(out, size=(96, 64), fps=1, keyframes=4, ctx=ctx)  # 4 of the video's frames
    names = [p.name for p in paths]
    stills = [n for n in names if n.endswith(".png")]
    assert stills == [f"tour_{k:02d}.png" for k in range(4)]
    assert all(p.is_file() for p in paths) and part_files(tmp_path) == []
    for p in paths:
        if p.suffix == ".png":
            assert np.asarray(Image.open(p)).max() > 80
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        assert "tour.mp4" not in names
    else:
        assert names[0] == "tour.mp4"
    with pytest.raises(replay.UsageError):
        replay.render_tour(out, size=(96, 64), fps=2, keyframes=2, ctx=ctx)  # not empty any more
