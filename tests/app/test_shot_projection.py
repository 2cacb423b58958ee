"""--projection and --stereo on ``shot`` and ``replay``: the images, the 360° video's metadata, a dome master
sequence, the eyes and their packing, and bad combinations (exit 2, nothing written)."""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from spacesim.app import session
from spacesim.app.cli import main
from spacesim.app.projection import (
    ViewChoice,
    auto_eye_separation,
    eye_cameras,
    eye_size,
    pack,
    view_choice,
)
from spacesim.core.errors import UsageError
from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.sky import stars

SKY = ["--stars", "procedural"]


def read(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def _args(**kw: Any) -> argparse.Namespace:
    base = {"projection": None, "fov": None, "stereo": None, "eye_separation": None}
    return argparse.Namespace(**{**base, **kw})


def test_view_choice_and_its_rules() -> None:
    a = _args(projection="fisheye", fov=220.0)
    c = view_choice(a)
    assert (c.projection, c.wide_fov_deg, a.fov) == ("fisheye", 220.0, None)  # the fov is the fisheye's
    assert view_choice(_args(projection="fisheye")).wide_fov_deg == 180.0
    assert view_choice(_args(projection="equirectangular")).wide_fov_deg == 360.0
    assert view_choice(_args(fov=90.0)).projection == "perspective"
    for bad in (_args(fov=180.0), _args(projection="equirectangular", fov=90.0), _args(eye_separation=0.1)):
        with pytest.raises(UsageError):
            view_choice(bad)


def test_eye_sizes_and_packing() -> None:
    assert eye_size(ViewChoice(stereo="sbs"), (640, 400)) == (320, 400)
    assert eye_size(ViewChoice("equirectangular", 360.0, "tb"), (2048, 2048)) == (2048, 1024)
    for choice, size in ((ViewChoice(stereo="sbs"), (641, 400)), (ViewChoice("cubemap", 90.0), (600, 300))):
        with pytest.raises(UsageError):
            eye_size(choice, size)
    left = np.zeros((2, 3, 3), np.uint8)
    right = np.full((2, 3, 3), 9, np.uint8)
    assert pack(left, right, "sbs").shape == (2, 6, 3) and pack(left, right, "tb").shape == (4, 3, 3)
    assert (pack(left, right, "tb")[2:] == 9).all()   # left eye on top


def test_the_eyes_sit_either_side_along_the_camera_right() -> None:
    cam = QuaternionCamera(position=(1.0, 2.0, 3.0), orientation=look_orientation(30.0, 10.0))
    left, right = eye_cameras(cam, 0.2)
    assert np.allclose(right.position - left.position, 0.2 * cam.right)
    assert np.allclose(0.5 * (left.position + right.position), cam.position)
    assert np.array_equal(left.orientation_matrix(), cam.orientation_matrix())


def test_the_automatic_eye_separation_is_a_thirtieth_of_the_nearest_star() -> None:
    field = stars.StarField(
        positions=np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 9.0, 0.0], [1.0, 0.0, 0.0]]),
        at_infinity=np.array([False, False, False, True]), magnitude=np.zeros(4, np.float32),
        color=np.ones((4, 3), np.float32), hip=np.zeros(4, np.int32), source="test")
    # the star the camera sits at (the Sun) and the one at infinity do not count
    assert auto_eye_separation(field, np.zeros(3)) == pytest.approx(4.0 / 30.0)
    assert auto_eye_separation(field, np.array([0.0, 6.0, 0.0])) == pytest.approx(3.0 / 30.0)


def test_shot_fisheye_is_a_disc_on_black(gl: Any, tmp_path: Path) -> None:
    out = tmp_path / "dome.png"
    assert main(["shot", str(out), *SKY, "--size", "200x200", "--projection", "fisheye", "--fov", "180"]) == 0
    img = read(out)
    yy, xx = np.indices(img.shape[:2])
    r = np.hypot(xx + 0.5 - 100, yy + 0.5 - 100)
    assert img[r > 101].max() == 0
    assert np.count_nonzero(img[r < 99].max(axis=1) > 40) > 20
    assert [p.name for p in tmp_path.iterdir()] == ["dome.png"]


def test_shot_stereo_anaglyph_shows_a_near_star_in_depth(gl: Any, tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    """A star 2 pc ahead: the red (left) and cyan (right) images of it are apart by the parallax of the eye
    separation, the way a near object is; a star at infinity is not."""
    near = stars.single_star((0.0, 0.0, -2.0), -1.0, at_infinity=False)
    monkeypatch.setattr(session, "load_field", lambda source, seed=1: near)
    out = tmp_path / "a.png"
    assert main(["shot", str(out), "--size", "400x300", "--fov", "40", "--stereo", "anaglyph",
                 "--eye-separation", "0.05", "--orientation", "1,0,0,0", "--no-galaxy"]) == 0
    img = read(out).astype(float)
    cols = np.arange(img.shape[1]) + 0.5
    red_x = (img[..., 0].sum(axis=0) * cols).sum() / img[..., 0].sum()
    cyan_x = (img[..., 2].sum(axis=0) * cols).sum() / img[..., 2].sum()
    f = 150.0 / math.tan(math.radians(20.0))          # pixels per unit tangent
    parallax = f * 0.025 / 2.0                        # each eye 0.025 pc off the axis, the star 2 pc ahead
    assert red_x - cyan_x == pytest.approx(2 * parallax, abs=1.0)  # left eye sees it to the right


def _flight(path: Path, ticks: int = 60) -> Path:
    header = {"format": "spacesim-flight", "version": 1, "tick_rate": 120, "camera": "quaternion",
              "start": {"position": [0.0, 0.0, 0.0], "orientation": [1.0, 0.0, 0.0, 0.0]},
              "stars": {"source": "procedural", "seed": 3}}
    lines = [header, {"tick": 0, "press": "yaw_left"}, {"tick": ticks, "end": True}]
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    return path


def test_replay_writes_a_360_video_with_its_metadata(gl: Any, tmp_path: Path) -> None:
    pytest.importorskip("imageio_ffmpeg")
    from spacesim.app.spherical import read_spherical

    flight = _flight(tmp_path / "f.jsonl")
    out = tmp_path / "sky360.mp4"
    assert main(["replay", str(flight), "--out", str(out), "--size", "256x128", "--fps", "10",
                 "--projection", "equirectangular"]) == 0
    assert read_spherical(out) == {"Spherical": "true", "Stitched": "true", "StitchingSoftware": "spacesim",
                                   "ProjectionType": "equirectangular"}
    stereo = tmp_path / "sky360tb.mp4"
    assert main(["replay", str(flight), "--out", str(stereo), "--size", "256x256", "--fps", "10",
                 "--projection", "equirectangular", "--stereo", "tb"]) == 0
    assert (read_spherical(stereo) or {}).get("StereoMode") == "top-bottom"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.jsonl", "sky360.mp4", "sky360tb.mp4"]


def test_replay_writes_a_dome_master_sequence(gl: Any, tmp_path: Path) -> None:
    flight = _flight(tmp_path / "f.jsonl", ticks=24)
    out = tmp_path / "dome"
    assert main(["replay", str(flight), "--out", str(out), "--size", "128x128", "--fps", "10",
                 "--projection", "fisheye", "--fov", "180"]) == 0
    frames = sorted(out.iterdir())
    assert len(frames) == 3
    img = read(frames[0])
    assert img.shape == (128, 128, 3) and img[0, 0].max() == 0 and img.max() > 40


@pytest.mark.parametrize("args", [
    ["--projection", "equirectangular", "--fov", "90"],
    ["--fov", "200"],
    ["--projection", "cubemap", "--size", "300x300"],
    ["--stereo", "sbs", "--size", "161x100"],
    ["--eye-separation", "0.1"],
    ["--projection", "dome"],
])
def test_bad_combinations_are_exit_2_and_write_nothing(gl: Any, tmp_path: Path, args: list[str],
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "x.png"
    with pytest.raises(SystemExit) as e:
        raise SystemExit(main(["shot", str(out), *SKY, *args]))
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert list(tmp_path.iterdir()) == []


# -- the flight window: F4 --------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def sky() -> stars.StarField:
    return stars.procedural_field(seed=3, n=3000)


@pytest.fixture()
def app_defaults() -> Any:
    return dict


def test_f4_cycles_the_window_through_fisheye_and_equirectangular(make_app: Any) -> None:
    from helpers import press, step

    from spacesim.app.config import parse_config
    from spacesim.app.fly import MESSAGE_S

    # the eye's adaptation settles over seconds and the names fade with it: off, so the picture is the same
    app = make_app(size=(320, 200), config=parse_config("[stars]\nadaptation = false", "t.toml"))
    app.show_hud = False
    step(app, MESSAGE_S)  # past any start message
    perspective = app.window.read_screen()
    press(app, "F4")
    step(app, 0.05)
    assert app.projection == "fisheye"
    dome = app.window.read_screen()
    assert dome[:20, :20].max() == 0 and dome[:20, -20:].max() == 0   # the corners: outside the disc
    assert np.count_nonzero(dome[50:150, 110:210].max(axis=2) > 40) > 10
    assert not np.array_equal(dome, perspective)
    press(app, "F4")
    step(app, 0.05)
    assert app.projection == "equirectangular"
    sphere = app.window.read_screen()
    assert sphere[:20, :20].max() > 0 or sphere[-20:, -20:].max() > 0  # the whole sphere: no black corners
    press(app, "F4")
    step(app, 0.05)
    assert app.projection == "perspective"
    step(app, MESSAGE_S)
    # back to the same picture, bit for bit, below the text panel at the top left (with the HUD hidden it
    # still shows the latest news, such as "projection: perspective")
    assert np.array_equal(app.window.read_screen()[50:], perspective[50:])


def test_stereo_at_a_star_does_not_show_that_star(gl: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The observer sits at a star (the Sun at the start): mono it is not drawn, and the two eyes beside it do
    not see it either (it would be a blinding star between the eyes); a star 2 pc ahead still is."""
    field = stars.StarField(
        positions=np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -2.0]]), at_infinity=np.array([False, False]),
        magnitude=np.array([4.8, 1.0], np.float32), color=np.ones((2, 3), np.float32),
        hip=np.zeros(2, np.int32), source="test", radius=np.array([2.25e-8, 0.0], np.float32))
    monkeypatch.setattr(session, "load_field", lambda source, seed=1: field)
    out = tmp_path / "tb.png"
    assert main(["shot", str(out), "--size", "256x256", "--projection", "equirectangular", "--stereo", "tb",
                 "--eye-separation", "0.05", "--orientation", "1,0,0,0", "--no-adaptation", "--no-galaxy"]) == 0
    img = read(out)
    lit = img.max(axis=2) > 30
    for eye in (lit[:128], lit[128:]):
        ys, xs = np.nonzero(eye)
        assert len(xs) > 0 and np.all(np.abs(xs - 128) < 20) and np.all(np.abs(ys - 64) < 20)  # the star ahead
