"""A disc filling the view brought up by the tone map itself (the body layer's ``tone_image``): the same
image as the half-resolution disc blended into the stars' buffer and then tone-mapped, with and without the
Milky Way's diffuse light that the tone map adds; and not where another body is drawn in front of it."""
from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from spacesim.solar.ephemeris import BODIES, KM_PER_PC, ephemeris

SIZE = (320, 180)


@pytest.fixture(autouse=True)
def _procedural(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    monkeypatch.setenv("SPACESIM_TEXTURES", "procedural")
    yield


def _unit(v: np.ndarray) -> np.ndarray:
    return np.asarray(v, dtype=np.float64) / float(np.linalg.norm(v))


def _camera(name: str, jd: float, radii: float, radius_km: float, aim: np.ndarray | None = None) -> Any:
    """A camera ``radii`` of the body's radius from its centre, 45° from the Sun in the ecliptic-ish plane,
    looking at its centre (or at ``aim``, world pc)."""
    from spacesim.seed.camera import QuaternionCamera, look_orientation

    w = ephemeris().world_pc(jd)
    i = BODIES.index(name)
    sun = _unit(w[0] - w[i])
    side = _unit(np.cross(sun, [0.0, 0.0, 1.0]))
    d = math.cos(math.radians(45.0)) * sun + math.sin(math.radians(45.0)) * side
    pos = w[i] + d * radii * radius_km / KM_PER_PC
    look = _unit((w[i] if aim is None else aim) - pos)
    return QuaternionCamera(tuple(float(c) for c in pos), look_orientation(
        math.degrees(math.atan2(look[1], look[0])), math.degrees(math.asin(look[2])), 0.0))


def _frames(camera: Any, jd: float, galaxy: bool, switch: str = "fuse_tone", size: tuple[int, int] = SIZE,
            stars: int = 7) -> tuple[dict[bool, np.ndarray], dict[bool, Any]]:
    """One frame with the body layer's ``switch`` on (True: by default the tone map bringing the disc up) and
    off (False: the disc blended in first): the images (display values) and the state after each (whether the
    tone map brought the disc up, what was drawn, the draw calls, the tone map, the stars' cover cone, the
    stars' linear buffer); ``stars``: how many in the seeded sky."""
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.sky.stars import procedural_field

    images: dict[bool, np.ndarray] = {}
    state: dict[bool, Any] = {}
    for fused in (True, False):
        session = build_session(SessionOptions(stars="procedural", fov=60.0), Config(),
                                field=procedural_field(3000, stars))
        with HeadlessRenderer(size, session.settings) as renderer:
            layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(), None, galaxy=galaxy,
                                                                          bodies=jd))
            body = layers.bodies
            assert body is not None
            setattr(body, switch, fused)
            images[fused] = np.asarray(renderer.render_frame(Frame(camera, size, 60.0, 0.0, jd_tt=jd)),
                                       dtype=np.float64)[..., :3]
            hdr = layers.stars._hdr_tex
            assert hdr is not None
            state[fused] = (body.tone_fused, dict(body.drawn), body.draw_calls, layers.stars.last_tone,
                            tuple(layers.stars.cover), np.frombuffer(hdr.read(), dtype=np.float16).copy())
    return images, state


def _filling_views() -> tuple[float, list[tuple[Any, str]]]:
    """The date and the two views of a disc filling the frame: Jupiter from 1.6 radii, the Earth's limb from
    400 km (looking at a point a radius beside the centre)."""
    from spacesim.solar.clock import parse_date, utc_to_tt

    jd = utc_to_tt(parse_date("2026-12-16"))
    w = ephemeris().world_pc(jd)
    e = BODIES.index("Earth")
    beside = w[e] + _unit(np.cross(_unit(w[0] - w[e]), [0.0, 0.0, 1.0])) * 6378.1366 / KM_PER_PC
    return jd, [(_camera("Jupiter", jd, 1.6, 71492.0), "Jupiter"),
                (_camera("Earth", jd, 1.0 + 400.0 / 6378.1366, 6378.1366, beside), "Earth")]


@pytest.mark.parametrize("galaxy", [False, True])
def test_the_tone_map_brings_up_a_disc_filling_the_view(gl: Any, galaxy: bool) -> None:
    """Jupiter from 1.6 radii (its disc fills the frame but for the corners) and the Earth's limb from
    400 km: the fused tone map's image is the blended one to within one display level (the blend's
    half-float rounding), stars and all, with one draw call fewer; the Milky Way's light included."""
    jd, views = _filling_views()
    for camera, name in views:
        images, state = _frames(camera, jd, galaxy)
        assert state[True][0] and not state[False][0], name  # the fused path taken, and only when asked
        assert state[True][1][name][0] == "sphere"
        assert state[True][2] == state[False][2] - 1  # the upsample's draw call is the tone map's
        assert state[True][3] == state[False][3] == "full"
        diff = np.abs(images[True] - images[False])
        assert diff.max() <= 1.0, (name, diff.max())
        assert images[True].mean() > 20, name  # the disc is in it
        lum = images[True].max(axis=2)
        sky = lum[:8, :8] if name == "Jupiter" else lum[:12]
        assert sky.max() < lum.max(), name  # and something else beside it


def test_a_body_in_front_of_the_disc_is_not_covered_by_it(gl: Any) -> None:
    """Jupiter filling the view with Io in front of it: the disc is blended in before Io is drawn (the
    tone map does not lay it over what is nearer): the same image as with the fused path off."""
    from spacesim.solar.clock import parse_date, utc_to_tt

    jd = utc_to_tt(parse_date("2026-12-16"))
    w = ephemeris().world_pc(jd)
    j, io = BODIES.index("Jupiter"), BODIES.index("Io")
    # on the line from Io through Jupiter's centre, 1.6 Jupiter radii out beyond Io: Io in front of the disc
    out = _unit(w[io] - w[j])
    pos = w[j] + out * 8.0 * 71492.0 / KM_PER_PC
    from spacesim.seed.camera import QuaternionCamera, look_orientation

    look = _unit(w[j] - pos)
    camera = QuaternionCamera(tuple(float(c) for c in pos), look_orientation(
        math.degrees(math.atan2(look[1], look[0])), math.degrees(math.asin(look[2])), 0.0))
    images, state = _frames(camera, jd, galaxy=False)
    drawn = state[True][1]
    assert "Io" in drawn and drawn["Jupiter"][0] == "sphere"
    assert not state[True][0]  # not fused: Io is drawn after the disc
    assert np.array_equal(images[True], images[False])
    assert state[True][4] == (0.0, 0.0, 0.0, 0.0)  # Io, the nearest, is no disc: no star is left out behind it


@pytest.mark.parametrize("galaxy", [False, True])
def test_the_stars_behind_the_disc_are_not_drawn(gl: Any, galaxy: bool) -> None:
    """Jupiter from 1.6 radii and the Earth's limb from 400 km, a sky of 9000 stars: the stars whose sprites lie
    wholly within the globe's opaque disc are not drawn into the stars' buffer (it differs), and the image is
    the same to the bit, the Milky Way's light included; with the cover off, none is left out."""
    jd, views = _filling_views()
    for camera, name in views:
        images, state = _frames(camera, jd, galaxy, switch="cover_stars", stars=9000)
        axis, half = np.array(state[True][4][:3]), state[True][4][3]
        assert 0.3 < half < 1.6 and abs(float(np.linalg.norm(axis)) - 1.0) < 1e-6, name
        assert state[False][4] == (0.0, 0.0, 0.0, 0.0)
        assert not np.array_equal(state[True][5], state[False][5]), name  # stars were left out of the buffer
        assert np.array_equal(images[True], images[False]), name
        assert images[True].mean() > 20, name


def test_a_disc_filling_the_view_is_shaded_over_its_circles_bands(gl: Any) -> None:
    """Jupiter from 1.6 radii, shaded at half resolution over the bands of the target that reach the circle
    its silhouette lies in (the rest cleared), makes the same image, pixel for pixel, as the whole target
    shaded (``split_glare`` off); and the frame's corners, beyond that circle, are the sky's."""
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.sky.stars import procedural_field
    from spacesim.solar.clock import parse_date, utc_to_tt

    jd = utc_to_tt(parse_date("2026-12-16"))
    camera = _camera("Jupiter", jd, 1.6, 71492.0)
    images = {}
    for banded in (True, False):
        session = build_session(SessionOptions(stars="procedural", fov=60.0), Config(), field=procedural_field(3000, 7))
        with HeadlessRenderer(SIZE, session.settings) as renderer:
            layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(), None, galaxy=False,
                                                                          bodies=jd))
            assert layers.bodies is not None
            layers.bodies.split_glare = banded
            images[banded] = np.asarray(renderer.render_frame(Frame(camera, SIZE, 60.0, 0.0, jd_tt=jd)),
                                        dtype=np.float64)[..., :3]
            assert layers.bodies.tone_fused
    assert np.array_equal(images[True], images[False])
    lum = images[True].max(axis=2)
    assert lum[SIZE[1] // 2, SIZE[0] // 2] > 60 and lum[:10, :10].mean() < 20


def test_the_night_map_in_the_surface_maps_alpha_keeps_the_half_resolution_image(gl: Any) -> None:
    """The Earth's limb from 400 km (the half-resolution pass, the fused tone map), its city lights read from
    the alpha of its surface texture: the same image and linear buffer, bit for bit, as from a night texture of
    their own."""
    jd, views = _filling_views()
    camera, name = views[1]
    images, state = _frames(camera, jd, galaxy=False, switch="night_in_alpha")
    assert state[True][1][name][0] == "sphere" and state[True][0]  # filling the view, brought up by the tone map
    assert np.array_equal(images[True], images[False]) and np.array_equal(state[True][5], state[False][5])
    assert (images[True].max(axis=2) > 20).mean() > 0.3  # the Earth fills it
