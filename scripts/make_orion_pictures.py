#!/usr/bin/env python3
"""Regenerate the "stars move" pictures of the README (docs/img/): Orion and its neighbours today and in
50,000 AD, the Hipparcos-2 proper motions carried forward linearly (radial velocity zero), the same view,
the same exposure (no eye adaptation), side by side with the brightest movers named. Run from the
repository root:

    .venv/bin/python scripts/make_orion_pictures.py
"""
from __future__ import annotations

import tempfile
from pathlib import Path

from spacesim.app.cli import main

IMG = Path(__file__).resolve().parent.parent / "docs" / "img"
VIEW = ["--look", "83.8,-1", "--fov", "45", "--size", "800x600", "--no-adaptation"]
#: today from the Earth's centre (inside the Earth, which is not drawn; the Sun is behind the camera), and
#: 50,000 AD from the Sun's place (beyond the ephemerides: the stars alone; 1 au of parallax is nothing here)
SHOTS = {"orion-2026.png": ["--date", "2026-12-17", "--position", "Earth"],
         "orion-50000ad.png": ["--date", "+50000-01-01"]}
LABELS = ("Sirius", "Betelgeuse", "Rigel", "Aldebaran", "Procyon", "Bellatrix")


def labelled(path: Path, date: str, jd_tt: float) -> None:
    """Name the brightest stars of the picture where the renderer put them (the CPU's own motion model)."""
    import numpy as np
    from PIL import Image, ImageDraw

    from spacesim.app.session import SessionOptions, build_session
    from spacesim.nav.resolve import star_index
    from spacesim.seed.projection import project_to_pixel
    from spacesim.sky.catalog import star_names

    session = build_session(SessionOptions(look=(83.8, -1.0, 0.0), fov=45.0))
    cam = session.camera()
    names = {v: k for k, v in star_names().items()}
    img = Image.open(path).convert("RGB")
    draw = ImageDraw.Draw(img)
    pos = session.field.positions_at(jd_tt)
    for name in LABELS:
        i = star_index(session.field, names[name])
        px = project_to_pixel(cam, np.asarray(pos[i]), (800, 600), 45.0)
        if px is not None and 0 <= px[0] < 720 and 0 <= px[1] < 590:  # in the picture, room for the name
            draw.text((px[0] + 9, px[1] - 6), name, fill=(150, 190, 255))
    draw.text((10, 10), date, fill=(220, 220, 220))
    img.save(path)


def run() -> None:
    from spacesim.solar.clock import parse_date, utc_to_tt

    IMG.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for name, extra in SHOTS.items():
            out = Path(tmp) / name
            if main(["shot", str(out), *VIEW, *extra]) != 0:
                raise SystemExit(f"shot {name} failed")
            date = extra[1]
            labelled(out, "2026-12-17" if date.startswith("2026") else "50,000 AD", utc_to_tt(parse_date(date)))
            (IMG / name).write_bytes(out.read_bytes())
            print(IMG / name)


if __name__ == "__main__":
    run()
