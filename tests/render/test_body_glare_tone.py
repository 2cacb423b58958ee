"""The nearest disc's glare left to the tone map (the body layer's ``tone_overlay``): the same image, pixel for
pixel, as the glare drawn into the stars' buffer and then tone-mapped — fly's start near the Earth, the Moon
and the Sun from the Earth, through the sprite tone map and the full-screen one, and with the Milky Way's
diffuse light through the diffuse map's."""
from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

SIZE = (640, 360)


@pytest.fixture(autouse=True)
def _procedural(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    monkeypatch.setenv("SPACESIM_TEXTURES", "procedural")
    yield


def _session(scene: str) -> tuple[Any, float]:
    from spacesim.app.config import Config
    from spacesim.app.session import START_LOOK, SessionOptions, build_session, start_near_earth
    from spacesim.bench.solar import DATE

    if scene == "earth":  # fly's default start: the Earth a lit disc in view
        return start_near_earth(build_session(SessionOptions(stars="procedural", date=DATE), Config(),
                                              default_look=START_LOOK)), 60.0
    fov = {"moon": 3.0, "sun": 20.0}[scene]
    return build_session(SessionOptions(stars="procedural", date="2026-12-16T12:00:00Z", position="Earth",
                                        look=scene.capitalize(), fov=fov), Config()), fov


def _both(scene: str, galaxy: bool, switch: Callable[[Any, bool], None],
          keep: Callable[[Any], Any]) -> tuple[dict[bool, np.ndarray], dict[bool, Any], int]:
    """The second frame of ``scene`` (the galaxy's first map fades in) with ``switch(layers, on)`` on (True)
    and off (False): the images (int64 RGB), what ``keep(layers)`` takes of each, and the guard band (px)."""
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer

    session, fov = _session(scene)
    images: dict[bool, np.ndarray] = {}
    kept: dict[bool, Any] = {}
    guard = 0
    for on in (True, False):
        with HeadlessRenderer(SIZE, session.settings) as renderer:
            layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(), None, galaxy=galaxy,
                                                                          bodies=session.jd_tt))
            assert layers.bodies is not None
            switch(layers, on)
            frame = Frame(session.camera(), SIZE, fov, 0.0)
            renderer.render_frame(frame)
            images[on] = np.asarray(renderer.render_frame(frame), dtype=np.int64)[..., :3]
            kept[on] = keep(layers)
            guard = layers.stars.guard_px(SIZE)
    return images, kept, guard


def _frames(scene: str, galaxy: bool, sprite_tone: bool = True) -> tuple[dict[bool, np.ndarray], dict[bool, Any]]:
    """One frame of ``scene`` with the glare left to the tone map (True) and drawn into the buffer (False): the
    images and, of each, the body layer's drawn bodies, the rectangles it left to the tone map, the tone map
    the renderer took and its guard band (px)."""
    def switch(layers: Any, on: bool) -> None:
        layers.bodies.glare_in_tone = on
        layers.stars.sprite_tone = sprite_tone

    images, kept, guard = _both(scene, galaxy, switch, lambda layers: (
        dict(layers.bodies.drawn), layers.bodies.overlay_regions(), layers.stars.last_tone))
    return images, {on: (*k, guard) for on, k in kept.items()}


def _glare_ring(image: np.ndarray, drawn: tuple[str, tuple[float, float], float], guard: int) -> np.ndarray:
    """The pixels of ``image`` from 3 to 25 px beyond the disc's limb (its centre in the buffer's pixels)."""
    _, (cx, cy), rho = drawn
    ys, xs = np.mgrid[0:SIZE[1], 0:SIZE[0]]
    r = np.hypot(xs + 0.5 - (cx - guard), (SIZE[1] - ys - 0.5) - (cy - guard))
    return image[(r > rho + 3.0) & (r < rho + 25.0)]


@pytest.mark.parametrize(("scene", "name", "sprite_tone", "tone"), [
    ("earth", "Earth", True, "sprites"), ("earth", "Earth", False, "full"), ("moon", "Moon", True, "sprites"),
    ("sun", "Sun", False, "full")])
def test_the_glare_left_to_the_tone_map_is_the_same_picture(gl: Any, scene: str, name: str, sprite_tone: bool,
                                                            tone: str) -> None:
    images, state = _frames(scene, galaxy=False, sprite_tone=sprite_tone)
    drawn, overlay, last_tone, guard = state[True]
    assert drawn[name][0] == "sphere" and last_tone == tone == state[False][2]
    assert overlay and not state[False][1]  # left to the tone map, and not
    assert np.array_equal(images[True], images[False]), scene
    ring = _glare_ring(images[True], drawn[name], guard)
    assert (ring.max(axis=1) > 8).mean() > 0.9, scene  # the glare is in it (the sky beyond it is black)


def test_with_the_milky_way_the_glare_left_to_the_tone_map_is_the_same_picture(gl: Any) -> None:
    images, state = _frames("earth", galaxy=True)
    drawn, overlay, last_tone, _ = state[True]
    assert drawn["Earth"][0] == "sphere" and last_tone == "diffuse map" == state[False][2] and overlay
    assert np.array_equal(images[True], images[False])
    assert images[True].max(axis=2).mean() > 2.0  # the Milky Way's light is in it


@pytest.mark.parametrize(("scene", "galaxy", "in_tone"), [
    ("earth", True, True), ("earth", False, False), ("moon", False, True), ("moon", True, False)])
def test_the_glare_bands_drawn_in_one_call_are_the_same_picture(gl: Any, scene: str, galaxy: bool,
                                                                in_tone: bool) -> None:
    """The rectangles of a disc's glare (left to the tone map, ``in_tone``, or drawn into the buffer) drawn in
    one draw call (``shaders/body_rects.vert``) and one strip each (``shaders/rect.vert``): the same image,
    pixel for pixel, in fewer calls."""
    def switch(layers: Any, on: bool) -> None:
        layers.bodies.merge_rects = on
        layers.bodies.glare_in_tone = in_tone

    def keep(layers: Any) -> tuple[int, int]:
        assert layers.bodies.drawn[scene.capitalize()][0] == "sphere"
        bands = layers.bodies.overlay_regions() if in_tone else layers.bodies.regions()[1:]
        return layers.bodies.draw_calls, len(bands)

    images, calls, _ = _both(scene, galaxy, switch, keep)
    assert calls[True][1] > 4 and calls[True][1] == calls[False][1]  # the same bands
    assert calls[True][0] < calls[False][0] - 3  # drawn in fewer calls
    assert np.array_equal(images[True], images[False]), scene
    assert images[True].max(axis=2).mean() > (2.0 if galaxy else 0.1)  # not a black image


def _cut_frames(scene: str, galaxy: bool) -> tuple[dict[bool, np.ndarray], dict[bool, float]]:
    """``scene``, its disc's glare cut where it adds less than half an 8-bit step (True) and drawn to its
    sprite's circle (False): the images and the area (px) of the bands left to the tone map."""
    def switch(layers: Any, on: bool) -> None:
        layers.bodies.cut_glare = on

    def keep(layers: Any) -> list[tuple[float, float, float, float]]:
        assert layers.bodies.drawn[scene.capitalize()][0] == "sphere"
        return list(layers.bodies.overlay_regions())

    images, regions, g = _both(scene, galaxy, switch, keep)
    vw, vh = SIZE[0] + 2 * g, SIZE[1] + 2 * g
    areas = {on: sum(0.25 * (x1 - x0) * (y1 - y0) * vw * vh for x0, y0, x1, y1 in rs) for on, rs in regions.items()}
    return images, areas


@pytest.mark.parametrize(("scene", "galaxy"), [("earth", False), ("earth", True), ("moon", True), ("sun", False)])
def test_the_glare_cut_where_it_adds_under_half_a_step_is_within_one_level(gl: Any, scene: str, galaxy: bool) -> None:
    images, areas = _cut_frames(scene, galaxy)
    assert 0.0 < areas[True] < 0.8 * areas[False]  # fewer pixels through the glare's tone map
    diff = np.abs(images[True] - images[False]).max(axis=2)
    # within one level everywhere; one level off where that light or the diffuse map's dithered value (which
    # the pixels beyond the cut now take, within a level of the exact tone map) rounds the other way: at most
    # 0.4 % of the pixels on black, 1.8–2.3 % with the Milky Way behind the glare (the Moon filling a 3° view)
    assert diff.max() <= 1 and (diff > 0).mean() < (0.03 if galaxy else 0.005), (diff.max(), (diff > 0).mean())
    assert images[True].max(axis=2).mean() > (2.0 if galaxy else 0.1)  # not a black image


def test_the_glare_reaches_where_it_falls_to_half_a_step() -> None:
    from spacesim.render.bodies import _glare_reach
    from spacesim.sky.photometry import THRESHOLD

    # the reach: where the glare's own formula (photometry's, not the shader's) falls to the cut
    amp, r0, rho, sprite = 0.2119, 14.74, 78.15, 185.3
    r = _glare_reach(amp, r0, rho, sprite)
    glare = [amp * (1.0 + ((x - rho) / r0) ** 2) ** -1.5 * (1.0 - (x / sprite) ** 2) ** 2 for x in (r - 0.05, r)]
    assert glare[0] >= THRESHOLD > glare[1]
