#!/usr/bin/env python3
"""Regenerate the "Finding your way" pictures of the README (docs/img/): three ``spacesim shot`` frames and
one frame of the flight window itself (the real frame loop on the headless EGL window), with the HUD, the
search prompt, a target and the constellation lines. Run from the repository root:

    .venv/bin/python scripts/make_sky_pictures.py
"""
from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from spacesim.app.cli import main

IMG = Path(__file__).resolve().parent.parent / "docs" / "img"

SHOTS = {
    "orion_lines.png": ["--look", "83.8,3", "--fov", "40", "--size", "960x600", "--labels", "--lines", "--names"],
    "orion_200pc.png": ["--size", "960x600", "--fov", "80", "--position=198.86,-21.32,0", "--look", "121.52,-1.65",
                        "--labels", "--lines", "Ori", "--names"],
    "sky_grid.png": ["--look", "83.8,3", "--fov", "60", "--size", "960x600", "--labels", "--grid", "--boundaries",
                     "--crosshair", "--target", "Betelgeuse"],
}


def window_picture(path: Path) -> None:
    from spacesim.app.config import Config
    from spacesim.app.fly import FlyApp
    from spacesim.app.session import START_LOOK, SessionOptions, build_session
    from spacesim.nav.bookmarks import Bookmarks
    from spacesim.render.offscreen import save_png
    from spacesim.seed.projection import project_to_pixel
    from spacesim.window.headless import HeadlessWindow

    session = build_session(SessionOptions(), Config(), default_look=START_LOOK)
    window = HeadlessWindow((1280, 720))
    app = FlyApp(window, session, bookmarks=Bookmarks(Path(tempfile.mkdtemp()) / "bookmarks.json"))

    def step(n: int = 1) -> None:
        for _ in range(n):
            window.advance(1 / 60)
            app.frame()

    try:
        step(2)
        for key in ("C", "K"):  # constellation lines, crosshair
            window.inject_key(key, True)
            window.inject_key(key, False)
        i = int(np.flatnonzero(session.field.hip == 27989)[0])  # click on Betelgeuse
        xy = project_to_pixel(app.sim.camera, session.field.positions[i], (1280, 720), app.sim.fov_deg)
        assert xy is not None
        window.inject_click(*xy)
        step(2)
        window.inject_key("SLASH", True)
        window.inject_char("/")
        window.inject_key("SLASH", False)
        step(1)
        for ch in "rig":
            window.inject_key(ch.upper(), True)
            window.inject_char(ch)
            window.inject_key(ch.upper(), False)
        app.refresh_hud()
        step(2)
        save_png(window.read_screen(), path)
    finally:
        app.release()
        window.destroy()


def run() -> None:
    for name, args in SHOTS.items():
        assert main(["shot", str(IMG / name), *args]) == 0
    window_picture(IMG / "fly_window.png")
    print(IMG / "fly_window.png")


if __name__ == "__main__":
    run()
