"""The command line surface of design §4: parsing, one-line errors, exit codes."""
from __future__ import annotations

import subprocess
import sys

import pytest

from spacesim import cli
from spacesim.errors import EnvironmentProblem, UsageError


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "spacesim", *args], capture_output=True, text=True, timeout=60)


def test_version_and_help() -> None:
    r = run_cli("--version")
    assert r.returncode == 0 and r.stdout.startswith("spacesim ")
    r = run_cli("--help")
    assert r.returncode == 0
    for command in ("fly", "shot", "replay", "bench", "drift"):
        assert command in r.stdout


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["shot", "x.png", "--size", "0x5"], "--size"),
        (["shot", "x.png", "--size", "-3x5"], "--size"),
        (["shot", "x.png", "--size", "99999x5"], "--size"),
        (["shot", "x.png", "--size", "axb"], "--size"),
        (["shot", "x.png", "--fov", "nan"], "--fov"),
        (["shot", "x.png", "--fov", "180"], "--fov"),
        (["shot", "x.png", "--position", "1,nan,2"], "--position"),
        (["shot", "x.png", "--position", "1,2"], "--position"),
        (["shot", "x.png", "--position", "1,inf,2"], "--position"),
        (["shot", "x.png", "--orientation", "0,0,0,0"], "zero quaternion"),
        (["shot", "x.png", "--orientation", "1,x,0,0"], "--orientation"),
        (["shot", "x.png", "--look", "10,95"], "declination"),
        (["shot", "x.png", "--look", "10"], "--look"),
        (["shot", "x.png", "--stars", "galaxies"], "--stars"),
        (["shot", "x.png", "--camera", "euler"], "--camera"),
        (["shot", "x.png", "--spin", "-1"], "--spin"),
        (["drift", "--steps", "0"], "--steps"),
        (["drift", "--steps", "1e3"], "--steps"),
        (["nonsense"], "invalid choice"),
    ],
)
def test_bad_usage_is_one_line_and_exit_2(args: list[str], needle: str, tmp_path: object) -> None:
    r = run_cli(*args)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert needle in lines[0]
    assert "Traceback" not in r.stderr


def test_errors_map_to_exit_codes(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    def usage(args: object) -> int:
        raise UsageError("bad thing in line 3")

    def env(args: object) -> int:
        raise EnvironmentProblem("no display: run under Xvfb")

    for func, code, text in ((usage, 2, "bad thing in line 3"), (env, 3, "no display")):
        monkeypatch.setattr(cli, "_dispatch", lambda target, args, f=func: f(args))
        assert cli.main(["drift"]) == code
        err = capsys.readouterr().err
        assert err.strip() == f"spacesim: error: {text}" or text in err
        assert len(err.strip().splitlines()) == 1


def test_bare_spacesim_headless_renders_the_tour_into_a_fresh_folder_each_time(
    tmp_path: object, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pathlib import Path

    import spacesim.replay as replay

    calls: list[tuple[Path, bool]] = []

    def fake_tour(out: Path, *, video: bool = True, **kw: object) -> list[Path]:
        calls.append((out, video))
        out.mkdir()
        (out / "tour_00.png").write_bytes(b"png")
        return [out / "tour_00.png"]

    monkeypatch.chdir(tmp_path)  # type: ignore[arg-type]
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(replay, "render_tour", fake_tour)
    assert cli.main([]) == 0
    assert cli.main([]) == 0  # a second run must not fail on the first run's folder
    assert [c[0].name for c in calls] == ["spacesim-tour", "spacesim-tour-2"]
    assert not any(video for _, video in calls)  # stills: quick; the video command is printed
    out = capsys.readouterr().out
    assert "spacesim replay" in out and "tour.mp4" in out and "spacesim-tour-2" in out


def test_cli_camera_names_are_the_camera_modules() -> None:
    """cli.py spells the list itself (it imports nothing heavy, so --help stays instant): keep them equal."""
    from spacesim.camera import CAMERA_MODELS

    assert tuple(CAMERA_MODELS) == cli.CAMERA_MODELS
