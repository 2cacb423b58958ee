"""The command line surface (docs/design.md, "Command line"): parsing, one-line errors, exit codes."""
from __future__ import annotations

import subprocess
import sys

import pytest
from helpers import run_cli

from spacesim.app import cli
from spacesim.core.errors import EnvironmentProblem, UsageError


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

    import spacesim.app.replay as replay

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
    assert "spacesim replay" in out and "--galaxy --out tour.mp4" in out and "spacesim-tour-2" in out


def test_cli_camera_names_are_the_camera_modules() -> None:
    """cli.py spells the list itself (it imports nothing heavy, so --help stays instant): keep them equal."""
    from spacesim.seed.camera import CAMERA_MODELS

    assert tuple(CAMERA_MODELS) == cli.CAMERA_MODELS


# -- what a new user meets ------------------------------------------------------------------
@pytest.mark.parametrize("command", [[], ["fly"], ["shot"], ["replay"], ["bench"], ["drift"]])
def test_help_speaks_to_users(command: list[str]) -> None:
    """The help speaks to users: no cross-references to developer documents, no argparse or reST jargon."""
    r = run_cli(*command, "--help")
    assert r.returncode == 0
    for dev in ("design §", "seed §", "argparse", "dispatch", "``"):
        assert dev not in r.stdout, (dev, r.stdout)
    if command == ["drift"] or not command:
        assert "Hofmann 2009" in r.stdout


def test_drift_plot_title_and_table_cite_the_tutorial_by_name() -> None:
    from spacesim.seed import drift

    report = drift.study(200, 0)
    title = drift.plot_title(report)
    assert "Hofmann 2009, §2.2.1" in title and "Seed §" not in title
    r = run_cli("drift", "--steps", "200")
    assert r.returncode == 0 and "Hofmann 2009, §2.2.1" in r.stdout
    assert "seed's" not in r.stdout.lower() and "design §" not in r.stdout


@pytest.mark.parametrize(("argv", "needle"), [
    (["fly", "--lok", "1,2"], "(did you mean --look?)"),
    (["shot", "x.png", "--sise", "10x10"], "(did you mean --size?)"),
    (["replay", "f.jsonl", "--ot", "d"], "(did you mean --out?)"),
    (["flyy"], "(did you mean fly?)"),
    (["shto", "x.png"], "(did you mean shot?)"),
    (["shot", "x.png", "--stars", "hiparcos"], "(did you mean hipparcos?)"),
    (["--verison"], "(did you mean --version?)"),
])
def test_typos_get_the_nearest_option_or_subcommand(argv: list[str], needle: str,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    """Bug 11: `--lok` got no suggestion, while config typos did."""
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err, err


def test_shot_writes_the_format_its_suffix_names(tmp_path: object) -> None:
    """Bug 8: `shot x.jpg` wrote PNG bytes under a .jpg name."""
    from pathlib import Path

    from PIL import Image

    base = Path(str(tmp_path))
    magic = {"a.png": b"\x89PNG", "b.jpg": b"\xff\xd8\xff", "c.JPEG": b"\xff\xd8\xff", "d.webp": b"RIFF",
             "e.tif": b"II*\x00", "f.tiff": b"II*\x00"}
    for name, head in magic.items():
        r = run_cli("shot", str(base / name), "--stars", "procedural", "--size", "64x40")
        assert r.returncode == 0, r.stderr
        data = (base / name).read_bytes()
        assert data.startswith(head), (name, data[:8])
        with Image.open(base / name) as img:
            assert img.size == (64, 40)
    assert (base / "d.webp").read_bytes()[8:12] == b"WEBP"
    for bad in ("g.bmp", "h.gif", "noext"):
        r = run_cli("shot", str(base / bad), "--stars", "procedural", "--size", "64x40")
        assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
        assert ".png, .jpg, .jpeg, .webp, .tif, .tiff" in r.stderr
        assert not (base / bad).exists()


def test_drift_plot_writes_the_format_its_suffix_names(tmp_path: object) -> None:
    """Bug 8: `drift --plot p.svg` wrote PNG."""
    from pathlib import Path

    pytest.importorskip("matplotlib")
    base = Path(str(tmp_path))
    for name, head in (("p.svg", b"<?xml"), ("p.pdf", b"%PDF"), ("p.png", b"\x89PNG")):
        r = run_cli("drift", "--steps", "300", "--plot", str(base / name))
        assert r.returncode == 0, r.stderr
        assert (base / name).read_bytes().startswith(head), name
    assert b"<svg" in (base / "p.svg").read_bytes()[:500]
    r = run_cli("drift", "--steps", "300", "--plot", str(base / "p.jpg"))
    assert r.returncode == 2 and ".png, .svg, .pdf" in r.stderr and r.stderr.count("\n") == 1
    assert not (base / "p.jpg").exists()


def test_files_we_write_get_the_users_umask(tmp_path: object) -> None:
    """Bug 9: atomic writes (mkstemp) left every file 0600 whatever the umask."""
    import os
    from pathlib import Path

    base = Path(str(tmp_path))
    for umask, mode in ((0o022, 0o644), (0o077, 0o600), (0o002, 0o664)):
        shot = base / f"s{umask:o}.png"
        plot = base / f"p{umask:o}.svg"
        env = dict(os.environ)
        r1 = subprocess.run(["sh", "-c", f"umask {umask:03o}; exec \"$@\"", "sh", sys.executable, "-m", "spacesim",
                             "shot", str(shot), "--stars", "procedural", "--size", "32x20"],
                            capture_output=True, text=True, timeout=60, env=env)
        r2 = subprocess.run(["sh", "-c", f"umask {umask:03o}; exec \"$@\"", "sh", sys.executable, "-m", "spacesim",
                             "drift", "--steps", "200", "--plot", str(plot)],
                            capture_output=True, text=True, timeout=120, env=env)
        assert r1.returncode == 0 and r2.returncode == 0, (r1.stderr, r2.stderr)
        assert shot.stat().st_mode & 0o777 == mode, oct(shot.stat().st_mode)
        assert plot.stat().st_mode & 0o777 == mode, oct(plot.stat().st_mode)


def test_atomic_write_follows_the_umask(tmp_path: object) -> None:
    import os
    from pathlib import Path

    from spacesim.core.paths import atomic_write

    target = Path(str(tmp_path)) / "f.txt"
    old = os.umask(0o022)
    try:
        with atomic_write(target, "w") as f:
            f.write("x")
    finally:
        os.umask(old)
    assert target.stat().st_mode & 0o777 == 0o644
