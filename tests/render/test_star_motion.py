"""The stars move: Hipparcos-2 proper motions carried linearly to the frame's date (radial velocity zero), on
the GPU (a velocity attribute, the epoch a uniform), the culling still conservative."""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from spacesim.render.layer import Frame
from spacesim.render.offscreen import HeadlessRenderer
from spacesim.render.starfield import RenderSettings
from spacesim.seed.camera import QuaternionCamera, look_orientation
from spacesim.seed.projection import project_to_pixel
from spacesim.sky.stars import single_star
from spacesim.solar.clock import J2000, parse_date, utc_to_tt

SIZE = (320, 200)
YEAR = 365.25


def _radec(v: np.ndarray) -> tuple[float, float]:
    return math.degrees(math.atan2(v[1], v[0])) % 360.0, math.degrees(math.asin(v[2] / np.linalg.norm(v)))


def _sep_arcsec(a: tuple[float, float], b: tuple[float, float]) -> float:
    ra1, d1, ra2, d2 = (math.radians(x) for x in (*a, *b))
    c = math.sin(d1) * math.sin(d2) + math.cos(d1) * math.cos(d2) * math.cos(ra1 - ra2)
    return math.degrees(math.acos(min(1.0, c))) * 3600.0


def test_barnards_star_at_j2000_is_where_simbad_has_it(hipparcos_field: Any) -> None:
    """SIMBAD's ICRS position of Barnard's Star at epoch J2000 (17h57m48.498s +04°41′36.21″, from Gaia):
    the Hipparcos J1991.25 position moved 8.75 years lands on it within an arcsecond; it moved 90″."""
    f = hipparcos_field
    i = int(np.flatnonzero(f.hip == 87937)[0])
    simbad = ((17 + 57 / 60 + 48.498 / 3600) * 15.0, 4 + 41 / 60 + 36.21 / 3600)
    at_epoch = _radec(f.positions[i])
    at_j2000 = _radec(f.positions_at(J2000)[i])
    assert _sep_arcsec(at_j2000, simbad) < 1.0
    assert 85.0 < _sep_arcsec(at_epoch, at_j2000) < 95.0  # 10.36″/yr × 8.75 yr
    # its transverse speed: 89.6 km/s (Hipparcos-2 proper motion at its 1.83 pc)
    assert float(np.linalg.norm(f.velocity[i])) * 977792.2 == pytest.approx(89.6, abs=0.5)


def test_the_brightest_stars_move_less_than_their_motion_over_8_75_years(hipparcos_field: Any) -> None:
    """A shot at J2000 against the catalogue epoch: no star moves further than its proper motion allows."""
    f = hipparcos_field
    a = f.positions / np.maximum(np.linalg.norm(f.positions, axis=1), 1e-300)[:, None]
    p = f.positions_at(J2000)
    b = p / np.maximum(np.linalg.norm(p, axis=1), 1e-300)[:, None]
    moved = np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), (a * b).sum(axis=1)))[1:] * 3600.0
    speed = np.linalg.norm(f.velocity, axis=1)[1:] / np.linalg.norm(f.positions, axis=1)[1:]
    allowed = np.degrees(speed) * 3600.0 * 8.75
    assert np.all(moved <= allowed * (1 + 1e-5) + 1e-6)
    assert float(moved.max()) < 100.0  # Barnard's Star, the fastest, 90″


@pytest.fixture()
def headless(ctx: Any) -> Iterator[HeadlessRenderer]:
    r = HeadlessRenderer(SIZE, RenderSettings(), ctx=ctx)
    yield r
    r.release()


def _centroid(img: np.ndarray) -> tuple[float, float]:
    w = img.astype(np.float64).sum(axis=2)
    rows, cols = np.indices(w.shape)
    assert w.sum() > 0, "the image is black"
    return float((w * (cols + 0.5)).sum() / w.sum()), float((w * (rows + 0.5)).sum() / w.sum())


def test_a_moving_star_is_drawn_where_its_motion_puts_it(headless: HeadlessRenderer) -> None:
    star = single_star((0.0, 0.0, -2.0), 0.0, at_infinity=False)
    star = dataclasses.replace(star, velocity=np.array([[4e-5, 2e-5, 0.0]], dtype=np.float32))
    headless.renderer.set_stars(star)
    cam = QuaternionCamera()
    years = 1000.0
    jd = star.epoch_jd + years * YEAR
    img0 = headless.render_frame(Frame(cam, SIZE, 60.0))
    img1 = headless.render_frame(Frame(cam, SIZE, 60.0, jd_tt=jd))
    x0, y0 = _centroid(img0)
    x1, y1 = _centroid(img1)
    want = project_to_pixel(cam, star.positions_at(jd)[0], SIZE, 60.0)
    assert want is not None
    assert math.hypot(x1 - want[0], y1 - want[1]) < 0.3  # the GPU moved it where the CPU says
    assert math.hypot(x1 - x0, y1 - y0) > 2.0  # and that is elsewhere
    # no date: the catalogue's positions, the very frame of a renderer that knows no motion
    still = dataclasses.replace(star, velocity=np.zeros((1, 3), dtype=np.float32))
    headless.renderer.set_stars(still)
    assert np.array_equal(headless.render_frame(Frame(cam, SIZE, 60.0, jd_tt=jd)), img0)


@pytest.mark.parametrize("date", ["2000-01-01T12:00:00", "+50000-01-01"])
def test_the_culling_stays_conservative_for_moving_stars(ctx: Any, hipparcos_field: Any, date: str) -> None:
    """Culled and unculled frames of the real sky at a date are the same bits (Orion, and the Sun's
    neighbourhood seen from 3 pc, where the motion changes distances most)."""
    jd = utc_to_tt(parse_date(date))
    r = HeadlessRenderer(SIZE, RenderSettings(), ctx=ctx)
    try:
        r.renderer.set_stars(hipparcos_field)
        for cam in (QuaternionCamera(orientation=look_orientation(83.8, -1.0)),
                    QuaternionCamera((2.0, -2.0, 1.0), look_orientation(300.0, -20.0))):
            frame = Frame(cam, SIZE, 60.0, jd_tt=jd)
            r.renderer.culling = True
            culled = r.render_frame(frame)
            assert r.renderer.drawn_ranges > 1 or date.startswith("+")
            r.renderer.culling = False
            full = r.render_frame(frame)
            assert np.array_equal(culled, full)
            assert full.sum() > 0
    finally:
        r.release()
