"""The bodies as drawn by ``spacesim shot``: Jupiter's disc and the Galilean moons where ``spacesim info``
puts them, the Sun's limb-darkened disc, the Moon's phase, the camera inside a body, the hand-over."""
from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from spacesim.app.cli import main
from spacesim.solar.ephemeris import BODIES

#: the resolver of a field, date and providers built once per process (``memo_resolver``, conftest.py)
pytestmark = pytest.mark.usefixtures("memo_resolver")

BODIES_INDEX = {n: i for i, n in enumerate(BODIES)}

SIZE = (640, 360)


@pytest.fixture()
def gl(ctx: Any) -> Any:
    """The shot command makes its own EGL context; this only checks that EGL works (else skip)."""
    return ctx


def _shot(tmp_path: Path, *args: str, name: str = "s.png") -> np.ndarray:
    out = tmp_path / name
    assert main(["shot", str(out), "--size", f"{SIZE[0]}x{SIZE[1]}", "--stars", "procedural", "--no-adaptation",
                 "--no-galaxy", *args]) == 0
    with Image.open(out) as im:
        return np.asarray(im.convert("RGB")).astype(np.float64)


def _info(capsys: pytest.CaptureFixture[str], name: str, *args: str) -> dict[str, Any]:
    capsys.readouterr()
    assert main(["info", name, *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def _pixel_of(rec: dict[str, Any], centre: dict[str, Any], fov_deg: float) -> tuple[float, float]:
    """Where a body lands in a frame looking at ``centre`` with north up (east to the left): (x, y) px."""
    ppr = 0.5 * SIZE[1] / math.tan(math.radians(fov_deg) / 2.0)
    d0, r0 = math.radians(centre["dec_deg"]), math.radians(centre["ra_deg"])
    d, r = math.radians(rec["dec_deg"]), math.radians(rec["ra_deg"])
    # gnomonic projection about the centre
    cosc = math.sin(d0) * math.sin(d) + math.cos(d0) * math.cos(d) * math.cos(r - r0)
    east = math.cos(d) * math.sin(r - r0) / cosc
    north = (math.cos(d0) * math.sin(d) - math.sin(d0) * math.cos(d) * math.cos(r - r0)) / cosc
    return (SIZE[0] / 2 - east * ppr - 0.5, SIZE[1] / 2 - north * ppr - 0.5)


def test_jupiter_and_the_galilean_moons_where_info_puts_them(gl: Any, tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str],
                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """(Without surface maps: the disc's silhouette is measured on its flat colour, not its bands.)"""
    import spacesim.solar.surfaces

    monkeypatch.setattr(spacesim.solar.surfaces, "surface_map", lambda name, source="auto": None)
    date = "2026-12-12T18:00:00Z"  # all four moons within the frame, none on the disc
    fov = 0.1
    img = _shot(tmp_path, "--date", date, "--position", "Earth", "--look", "Jupiter", "--fov", str(fov))
    seen = 0
    lum = img.mean(axis=2)
    jup = _info(capsys, "Jupiter", "--date", date)
    ppr = 0.5 * SIZE[1] / math.tan(math.radians(fov) / 2.0)
    rho = math.radians(jup["angular_diameter_deg"] / 2) * ppr  # ~20 px
    ys, xs = np.nonzero(lum > 60)
    cx, cy = SIZE[0] / 2 - 0.5, SIZE[1] / 2 - 0.5
    near = np.hypot(xs - cx, ys - cy) < rho + 3
    assert near.sum() > 0.8 * math.pi * rho * rho  # the disc, lit (phase 9°: nearly full)
    # oblate (0.065): the disc's second moments (its glare left out) differ along its two axes
    dy, dx = np.nonzero((lum > 150) & (np.hypot(*np.meshgrid(np.arange(SIZE[0]) - cx, np.arange(SIZE[1]) - cy))
                                       < rho + 3))
    dx, dy = dx - dx.mean(), dy - dy.mean()
    axes = np.sqrt(np.linalg.eigvalsh(np.cov(np.stack([dx, dy]))))
    assert 1.03 < axes[1] / axes[0] < 1.10
    for moon in ("Io", "Europa", "Ganymede", "Callisto"):
        rec = _info(capsys, moon, "--date", date)
        x, y = _pixel_of(rec, jup, fov)
        if not (3 < x < SIZE[0] - 3 and 3 < y < SIZE[1] - 3):
            continue  # outside this frame (Callisto can be)
        if math.hypot(x - cx, y - cy) < rho + 2:
            continue  # in front of or behind the disc
        xi, yi = round(x), round(y)
        patch = lum[yi - 3:yi + 4, xi - 3:xi + 4]
        assert patch.max() > 80, moon
        ys, xs = np.mgrid[yi - 3:yi + 4, xi - 3:xi + 4]
        wgt = patch**2
        bx, by = (xs * wgt).sum() / wgt.sum(), (ys * wgt).sum() / wgt.sum()  # the blob's centre
        assert math.hypot(bx - x, by - y) < 0.5, moon  # 0.5″ at this scale
        seen += 1
    assert seen == 4


def test_the_sun_is_a_limb_darkened_disc_of_its_size(gl: Any, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    date = "2026-12-16T12:00:00Z"
    fov = 1.0
    img = _shot(tmp_path, "--date", date, "--position", "Earth", "--look", "Sun", "--fov", str(fov))
    lum = img.mean(axis=2)
    sun = _info(capsys, "Sun", "--date", date)
    ppr = 0.5 * SIZE[1] / math.tan(math.radians(fov) / 2.0)
    rho = math.radians(sun["angular_diameter_deg"] / 2) * ppr  # ~97 px
    cx, cy = SIZE[0] / 2 - 0.5, SIZE[1] / 2 - 0.5
    row = lum[int(cy)]
    lit = np.nonzero(row > 150)[0]
    assert lit.size > 0 and abs((lit.max() - lit.min()) / 2 - rho) < 2.0  # its radius, to 2 px
    assert row[int(cx)] > row[int(cx + 0.95 * rho)] + 10 > row[int(cx + 0.99 * rho)] + 5  # darker toward the limb
    assert row[int(cx + rho + 10)] > 50 and row[int(cx + rho + 30)] > 10  # the glare beyond the limb
    assert row[int(cx)] == lum.max()  # nothing brighter in the frame


def test_inside_a_body_draws_its_sky_not_the_body(gl: Any, tmp_path: Path) -> None:
    """From the geocentre, looking anywhere, the Earth is not drawn (the frame is not filled)."""
    img = _shot(tmp_path, "--date", "2026-12-16", "--position", "Earth", "--look", "10,10", "--fov", "60")
    assert (img.mean(axis=2) > 100).mean() < 0.05


def test_the_moon_shows_its_phase(gl: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A crescent: its lit side faces the Sun, its illuminated fraction as info says (±0.1)."""
    date = "2026-12-13T00:00:00Z"  # a few days after new moon
    moon = _info(capsys, "Moon", "--date", date)
    img = _shot(tmp_path, "--date", date, "--position", "Earth", "--look", "Moon", "--fov", "1.5")
    lum = img.mean(axis=2)
    ppr = 0.5 * SIZE[1] / math.tan(math.radians(1.5) / 2.0)
    rho = math.radians(moon["angular_diameter_deg"] / 2) * ppr
    lit = (lum > 40).sum() / (math.pi * rho * rho)
    assert lit == pytest.approx(moon["illuminated_fraction"], abs=0.1)
    sun = _info(capsys, "Sun", "--date", date)
    sx, sy = _pixel_of(sun, moon, 1.5)  # the Sun's direction on the image, far off the frame
    ys, xs = np.nonzero(lum > 40)
    cx, cy = SIZE[0] / 2 - 0.5, SIZE[1] / 2 - 0.5
    toward = np.array([sx - cx, sy - cy])
    centroid = np.array([xs.mean() - cx, ys.mean() - cy])
    assert np.dot(toward, centroid) > 0


def test_flying_in_the_point_becomes_a_disc_without_a_jump(gl: Any) -> None:
    """Closing in on Mars on its day side through the hand-over (0.5 to 1.5 px of angular radius) in steps
    of 0.05 px, the frame's displayed light changes smoothly: each step follows its neighbours' trend to
    5% of the brightest frame (its second difference; a jump would stand out as one large step — the
    light does fall by a factor ~4 over the hand-over, as a star's glow gives way to its disc's glare)."""
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.seed.camera import QuaternionCamera, look_orientation
    from spacesim.sky.stars import procedural_field
    from spacesim.solar.clock import parse_date, utc_to_tt
    from spacesim.solar.ephemeris import KM_PER_PC, ephemeris
    from spacesim.solar.observe import observe

    size = (160, 120)
    fov = 4.0
    session = build_session(SessionOptions(stars="procedural", date="2026-12-16", fov=fov), Config(),
                            field=procedural_field(1, 0))
    jd = utc_to_tt(parse_date("2026-12-16"))
    w = ephemeris().world_pc(jd)
    mars, sun = w[BODIES_INDEX["Mars"]], w[BODIES_INDEX["Sun"]]
    axis = (sun - mars) / np.linalg.norm(sun - mars)
    ppr = 0.5 * size[1] / math.tan(math.radians(fov) / 2.0)
    totals = []
    with HeadlessRenderer(size, session.settings) as renderer:
        offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(), None, galaxy=False, bodies=jd))
        for rho in np.arange(0.3, 1.8, 0.05):
            p = mars + axis * (3396.19 / math.sin(rho / ppr)) / KM_PER_PC
            o = observe("Mars", jd, p)
            cam = QuaternionCamera(tuple(p), look_orientation(o.ra_deg, o.dec_deg, 0.0))
            img = renderer.render_frame(Frame(cam, size, fov, 0.0, jd_tt=jd))
            totals.append(float(np.asarray(img, dtype=np.float64)[..., :3].sum()))
    t = np.array(totals)
    assert t.min() > 0
    assert np.abs(np.diff(t, 2)).max() < 0.05 * t.max()


def test_the_bodies_keep_the_sprite_tone_map_exact(gl: Any) -> None:
    """The star renderer tone-maps only its sprites and the bodies' rectangles: the same image, pixel for
    pixel, as the full-screen tone map — with Jupiter's disc, its moons and the stars in one frame."""
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer

    session = build_session(SessionOptions(stars="procedural", date="2026-12-16", position="Earth", look="Jupiter",
                                           fov=0.2), Config())
    images = []
    for sprite_tone in (True, False):
        with HeadlessRenderer((320, 200), session.settings) as renderer:
            layers = offscreen_layers(session, renderer,
                                      LayerChoice.shot(MarkToggles(), None, galaxy=False, bodies=session.jd_tt))
            layers.stars.sprite_tone = sprite_tone
            images.append(renderer.render_frame(Frame(session.camera(), (320, 200), 0.2, 0.0)))
            assert layers.stars.last_tone == ("sprites" if sprite_tone else "full")
            assert layers.bodies is not None and "Jupiter" in layers.bodies.drawn
    assert np.array_equal(images[0], images[1])
    assert (np.asarray(images[0])[..., :3].max(axis=2) > 100).sum() > 100  # Jupiter's disc is in it


def test_labels_name_the_bodies_like_the_stars(gl: Any) -> None:
    """With --labels the bodies are named beside where they are drawn: Jupiter and its moons up close,
    Jupiter and Mars (near Regulus in December 2026) in a wide field."""
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer

    for fov, date, names in ((0.1, "2026-12-12T18:00:00Z", {"Jupiter", "Io", "Europa", "Ganymede"}),
                             (60.0, "2026-12-16T18:00:00Z", {"Jupiter", "Mars"})):
        session = build_session(SessionOptions(date=date, position="Earth", look="Jupiter", fov=fov), Config())
        with HeadlessRenderer((960, 400), session.settings) as renderer:
            layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(labels=True), None,
                                                                          galaxy=False, bodies=session.jd_tt))
            renderer.render_frame(Frame(session.camera(), (960, 400), fov, 0.0))
            assert layers.marks is not None and layers.bodies is not None
            placed = {lab.text: lab for lab in layers.marks.last.labels}
            assert names <= set(placed), (fov, sorted(placed))
            x, y = placed["Jupiter"].anchor
            assert abs(x - 480.0) < 1.0 and abs(y - 200.0) < 1.0  # at the image centre, where it is drawn


def test_no_star_is_named_through_a_planet(gl: Any) -> None:
    """Four and a half Saturn radii from Saturn on its day side: the stars behind the disc are hidden, and so
    are their names; Saturn and Titan (beside the disc, clear of Saturn's name) are named."""
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.solar.clock import parse_date, utc_to_tt
    from spacesim.solar.ephemeris import KM_PER_PC, ephemeris

    jd = utc_to_tt(parse_date("2026-12-16"))
    w = ephemeris().world_pc(jd)
    sat, sun = w[BODIES_INDEX["Saturn"]], w[BODIES_INDEX["Sun"]]
    d = (sun - sat) / np.linalg.norm(sun - sat)
    side = np.cross(d, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    p = sat + (0.6 * d + 0.8 * side) * 4.5 * 60268.0 / KM_PER_PC
    session = build_session(SessionOptions(date="2026-12-16", position=(float(p[0]), float(p[1]), float(p[2])),
                                           look="Saturn", fov=40.0), Config())
    with HeadlessRenderer((480, 360), session.settings) as renderer:
        layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(labels=True), None, galaxy=False,
                                                                      bodies=session.jd_tt))
        renderer.render_frame(Frame(session.camera(), (480, 360), 40.0, 0.0))
        assert layers.marks is not None and layers.bodies is not None
        labels = layers.marks.last.labels
    names = {lab.text for lab in labels}
    assert {"Saturn", "Titan"} <= names
    rho = layers.bodies.drawn["Saturn"][2]
    for lab in labels:
        if lab.text not in ("Saturn", "Titan"):
            assert math.hypot(lab.anchor[0] - 240.0, lab.anchor[1] - 180.0) >= rho, lab.text
    assert len(labels) > 5  # the stars around it keep theirs


def test_from_another_galaxy_no_body_is_drawn_and_nothing_fails(gl: Any) -> None:
    """From 1 kpc and from M31 the light of the Solar System left before the ephemerides begin (year 2): the
    layer draws no body and no orbit (none could be seen from there) instead of failing on the date."""
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer

    for where in ((1000.0, 0.0, 0.0), (578610.0, 109170.0, 516727.0)):
        session = build_session(SessionOptions(stars="procedural", date="2026-12-16", position=where,
                                               look=(0.0, 0.0, 0.0)), Config())
        with HeadlessRenderer((160, 100), session.settings) as renderer:
            layers = offscreen_layers(session, renderer,
                                      LayerChoice.shot(MarkToggles(), None, galaxy=False, bodies=session.jd_tt))
            renderer.render_frame(Frame(session.camera(), (160, 100), 60.0, 0.0, orbits=True))
            assert layers.bodies is not None and layers.orbits is not None
            assert layers.bodies.drawn == {} and layers.orbits.drawn == {}


def _fast_and_direct(session: Any, size: tuple[int, int], fov: float, flag: str) -> tuple[Any, ...]:
    """One frame of ``session`` drawn with the body layer's ``flag`` on (the fast path) and off (each body its
    own quad through body.frag), a disc's glare drawn to its sprite's circle (``cut_glare`` off: what one quad
    draws): (fast image, direct image, and of the fast frame the bodies drawn, the draw
    calls and the label anchors)."""
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer

    out: list[Any] = []
    for on in (True, False):
        with HeadlessRenderer(size, session.settings) as renderer:
            layers = offscreen_layers(session, renderer,
                                      LayerChoice.shot(MarkToggles(), None, galaxy=False, bodies=session.jd_tt))
            assert layers.bodies is not None
            setattr(layers.bodies, flag, on)
            layers.bodies.cut_glare = False  # the glare to its sprite's circle, as the one quad draws it
            out.append(np.asarray(renderer.render_frame(Frame(session.camera(), size, fov, 0.0)), dtype=np.float64))
            if on:
                drawn, calls, anchors = dict(layers.bodies.drawn), layers.bodies.draw_calls, list(
                    layers.bodies.label_anchors)
    return out[0], out[1], drawn, calls, anchors


def test_batched_points_give_each_body_its_light(gl: Any) -> None:
    """The unresolved bodies drawn as one batch of point sprites: each one's integrated light within 1 % and
    its centroid within 0.05 px of its own quad's (the direct path; bodies a few pixels apart — Jupiter and
    its moons — as one blob), and nothing in the frame more than float rounding apart."""
    from spacesim.app.config import Config
    from spacesim.app.session import SessionOptions, build_session

    size, fov = (640, 360), 80.0  # Jupiter and its moons, Mars, Venus
    session = build_session(SessionOptions(stars="procedural", date="2026-12-16T18:00:00Z", position="Earth",
                                           look="190,0", fov=fov), Config())
    fast, direct, drawn, calls, anchors = _fast_and_direct(session, size, fov, "batch_points")
    points = [(x, y) for x, y, name, *_ in anchors if drawn[name][0] == "point"
              and 6 <= x < size[0] - 6 and 6 <= y < size[1] - 6]
    assert {"Jupiter", "Io", "Europa", "Ganymede", "Callisto", "Mars", "Venus"} <= set(drawn)
    assert calls == 1  # all of them in one draw call
    lum_f, lum_d = fast[..., :3].sum(axis=2), direct[..., :3].sum(axis=2)
    ys, xs = np.mgrid[0:size[1], 0:size[0]]
    blobs: list[list[tuple[float, float]]] = []
    for pt in points:  # bodies closer than two windows share one
        near = [b for b in blobs if any(math.hypot(pt[0] - q[0], pt[1] - q[1]) < 11.0 for q in b)]
        for b in near:
            blobs.remove(b)
        blobs.append([pt] + [q for b in near for q in b])
    assert len(blobs) >= 3
    for blob in blobs:
        win = np.zeros(lum_f.shape, dtype=bool)
        for x, y in blob:
            win |= np.hypot(xs - (x - 0.5), ys - (y - 0.5)) < 5.0
        f, d = lum_f[win].sum(), lum_d[win].sum()
        assert d > 0 and abs(f - d) <= 0.01 * d, blob
        cf = np.array([(xs[win] * lum_f[win]).sum(), (ys[win] * lum_f[win]).sum()]) / f
        cd = np.array([(xs[win] * lum_d[win]).sum(), (ys[win] * lum_d[win]).sum()]) / d
        assert np.hypot(*(cf - cd)) < 0.05, blob
    assert np.abs(fast - direct).max() <= 1.0  # float rounding at most


def test_a_disc_split_from_its_glare_is_the_same_picture(gl: Any) -> None:
    """Saturn from five radii (disc, glare, Titan handing over, moons as points) and the Sun in a narrow field:
    the disc's square through body.frag and the glare round it through body_glare.frag make the same image,
    pixel for pixel, as the one quad through body.frag."""
    from spacesim.app.config import Config
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.solar.clock import parse_date, utc_to_tt
    from spacesim.solar.ephemeris import KM_PER_PC, ephemeris

    jd = utc_to_tt(parse_date("2026-12-17"))
    sat = ephemeris().world_pc(jd)[BODIES_INDEX["Saturn"]]
    d = np.array([0.3, -0.9, 0.3]) / np.linalg.norm([0.3, -0.9, 0.3])
    p = sat - 5 * 60268.0 / KM_PER_PC * d
    cases = ((SessionOptions(stars="procedural", date="2026-12-17", position=(float(p[0]), float(p[1]), float(p[2])),
                             look="Saturn", fov=60.0), 60.0, "Saturn"),
             (SessionOptions(stars="procedural", date="2026-12-16T12:00:00Z", position="Earth", look="Sun", fov=1.5),
              1.5, "Sun"))
    for options, fov, name in cases:
        session = build_session(options, Config())
        fast, direct, drawn, calls, _ = _fast_and_direct(session, (480, 270), fov, "split_glare")
        assert drawn[name][0] == "sphere"
        assert calls > 1  # the disc's square and the frame round it
        assert np.array_equal(fast, direct), name
        assert (fast[..., :3].max(axis=2) > 100).sum() > 500  # the disc is in it


def test_a_split_disc_keeps_its_air_rings_and_an_eclipsed_glare(gl: Any) -> None:
    """Titan's thick haze from ten radii, Saturn from fifteen (its rings' outline and its globe's square),
    the Earth's air seen from the Moon, and the Moon partly in the Earth's umbra (2025-03-14 05:58 UTC, its
    glare dimmed by the sunlight reaching it): the box round all that body.frag's ray cast lights and the
    glare round it through body_glare.frag make the same image, pixel for pixel, as the one quad through
    body.frag."""
    from spacesim.app.config import Config
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.solar import eclipse
    from spacesim.solar.clock import parse_date, utc_to_tt
    from spacesim.solar.ephemeris import KM_PER_PC, ephemeris
    from spacesim.solar.scene import solar_system

    jd = utc_to_tt(parse_date("2026-12-17"))
    titan = ephemeris().world_pc(jd)[BODIES_INDEX["Titan"]]
    d = np.array([0.5, -0.8, 0.2]) / np.linalg.norm([0.5, -0.8, 0.2])
    p = titan - 10 * 2574.7 / KM_PER_PC * d
    sat = ephemeris().world_pc(jd)[BODIES_INDEX["Saturn"]]
    q = sat - 15 * 60268.0 / KM_PER_PC * np.array([0.3, -0.9, 0.3]) / np.linalg.norm([0.3, -0.9, 0.3])
    eclipsed = "2025-03-14T05:58:00Z"
    cases = ((SessionOptions(stars="procedural", date="2026-12-17", position=(float(p[0]), float(p[1]), float(p[2])),
                             look="Titan", fov=60.0), 60.0, "Titan"),
             (SessionOptions(stars="procedural", date="2026-12-17", position=(float(q[0]), float(q[1]), float(q[2])),
                             look="Saturn", fov=60.0), 60.0, "Saturn"),
             (SessionOptions(stars="procedural", date="2026-12-16T12:00:00Z", position="Moon", look="Earth", fov=5.0),
              5.0, "Earth"),
             (SessionOptions(stars="procedural", date=eclipsed, position="Earth", look="Moon", fov=0.75), 0.75, "Moon"))
    # the Moon's centre in the penumbra or umbra: its glare is dimmed
    jd_e = utc_to_tt(parse_date(eclipsed))
    w = ephemeris().world_pc(jd_e)
    st = solar_system(w[BODIES_INDEX["Earth"]], jd_e)
    km = st.position_pc * KM_PER_PC
    lit = eclipse.sun_visible_fraction(km[BODIES_INDEX["Moon"]], km[0], float(st.radius_pc[0]) * KM_PER_PC,
                                       km[BODIES_INDEX["Earth"]], 6378.137 * eclipse.DANJON)
    assert float(lit) < 0.5
    for options, fov, name in cases:
        session = build_session(options, Config())
        fast, direct, drawn, calls, _ = _fast_and_direct(session, (480, 270), fov, "split_glare")
        assert drawn[name][0] == "sphere"
        assert calls > 1, name  # the square and the frame round it
        assert np.array_equal(fast, direct), name
        assert (fast[..., :3].max(axis=2) > 20).sum() > 300, name  # the disc is in it


def test_a_ringed_planet_filling_the_view_is_cast_over_its_outlines_bands(gl: Any) -> None:
    """Saturn from three radii (its rings reach past the frame's sides; no glare round a disc filling the
    view): the ray cast over the horizontal bands of its box that reach the rings' outline or the globe's
    square makes the same image, pixel for pixel, as the one quad over the whole image."""
    from spacesim.app.config import Config
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.solar.clock import parse_date, utc_to_tt
    from spacesim.solar.ephemeris import KM_PER_PC, ephemeris

    jd = utc_to_tt(parse_date("2026-12-16"))
    w = ephemeris().world_pc(jd)
    sat = w[BODIES_INDEX["Saturn"]]
    sun = (w[0] - sat) / np.linalg.norm(w[0] - sat)
    side = np.cross(sun, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    p = sat + (math.cos(math.radians(45.0)) * sun + math.sin(math.radians(45.0)) * side) * 3 * 60268.0 / KM_PER_PC
    session = build_session(SessionOptions(stars="procedural", date="2026-12-16",
                                           position=(float(p[0]), float(p[1]), float(p[2])), look="Saturn",
                                           fov=60.0), Config())
    fast, direct, drawn, calls, _ = _fast_and_direct(session, (480, 270), 60.0, "split_glare")
    assert drawn["Saturn"][0] == "sphere"
    assert calls > 3  # the bands
    assert np.array_equal(fast, direct)
    lum = fast[..., :3].max(axis=2)
    assert (lum > 100).sum() > 0.1 * lum.size  # the globe and the rings are in it
    assert (lum < 10).sum() > 0.1 * lum.size  # and the sky round them


def _switched(session: Any, fov: float, switch: Callable[[Any, bool], None], define: tuple[str, int],
              check: Callable[[Any], None]) -> tuple[list[np.ndarray], list[bool]]:
    """``session``'s frame at 480×270 with ``switch(bodies, on)`` on and off (in that order): the two images,
    and whether the body shader's variant with ``define`` was drawn in each; ``check(bodies)`` after each."""
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer

    images, compiled = [], []
    for on in (True, False):
        with HeadlessRenderer((480, 270), session.settings) as renderer:
            layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(), None, galaxy=False,
                                                                          bodies=session.jd_tt))
            assert layers.bodies is not None
            switch(layers.bodies, on)
            images.append(np.asarray(renderer.render_frame(Frame(session.camera(), (480, 270), fov, 0.0))))
            compiled.append(any(define in k for k in layers.bodies._variants))
            check(layers.bodies)
    return images, compiled


def test_a_disc_alone_cast_without_the_points_terms_is_the_same_picture(gl: Any) -> None:
    """fly's start (the Earth: map, night lights, air), Saturn from fifteen radii (rings, moons), Titan from ten
    (haze) and the Moon in the Earth's umbra (shadows): the discs without a point's core and glow cast through
    body.frag compiled without those terms (``POINT_TERMS`` 0) make the same image, pixel for pixel, as with
    them."""
    from spacesim.app.config import Config
    from spacesim.app.session import START_LOOK, SessionOptions, build_session, start_near_earth
    from spacesim.bench.solar import DATE
    from spacesim.solar.clock import parse_date, utc_to_tt
    from spacesim.solar.ephemeris import KM_PER_PC, ephemeris

    jd = utc_to_tt(parse_date("2026-12-17"))
    sat = ephemeris().world_pc(jd)[BODIES_INDEX["Saturn"]]
    p = sat - 15 * 60268.0 / KM_PER_PC * np.array([0.3, -0.9, 0.3]) / np.linalg.norm([0.3, -0.9, 0.3])
    titan = ephemeris().world_pc(jd)[BODIES_INDEX["Titan"]]
    q = titan - 10 * 2574.7 / KM_PER_PC * np.array([0.5, -0.8, 0.2]) / np.linalg.norm([0.5, -0.8, 0.2])
    def near(pos: np.ndarray, name: str) -> SessionOptions:
        return SessionOptions(stars="procedural", date="2026-12-17", look=name, fov=60.0,
                              position=(float(pos[0]), float(pos[1]), float(pos[2])))

    cases = ((start_near_earth(build_session(SessionOptions(stars="procedural", date=DATE), Config(),
                                             default_look=START_LOOK)), 60.0, "Earth"),
             (build_session(near(p, "Saturn"), Config()), 60.0, "Saturn"),
             (build_session(near(q, "Titan"), Config()), 60.0, "Titan"),
             (build_session(SessionOptions(stars="procedural", date="2025-03-14T05:58:00Z", position="Earth",
                                           look="Moon", fov=0.75), Config()), 0.75, "Moon"))
    for session, fov, name in cases:
        def sphere(bodies: Any, name: str = name) -> None:
            assert bodies.drawn[name][0] == "sphere", name

        images, compiled = _switched(session, fov, lambda bodies, on: setattr(bodies, "terms_out", on),
                                     ("POINT_TERMS", 0), sphere)
        assert compiled == [True, False], name  # the variant without the terms was drawn with, and not
        assert np.array_equal(images[0], images[1]), name
        assert (images[0][..., :3].max(axis=2) > 20).sum() > 300, name  # the disc is in it


def test_the_night_map_in_the_surface_maps_alpha_is_the_same_picture(gl: Any) -> None:
    """The Earth's city lights read from the alpha of its surface texture (one texture read a pixel) make the
    same image, pixel for pixel, as from a night texture of their own: fly's start (a gibbous Earth) and its
    night side from the Moon at full moon (its limb from 400 km, the half-resolution pass: test_body_tone.py)."""
    from spacesim.app.config import Config
    from spacesim.app.session import START_LOOK, SessionOptions, build_session, start_near_earth
    from spacesim.bench.solar import DATE

    night = "2026-12-24T01:00:00Z"  # full moon: the Earth's night side faces the Moon
    cases = ((start_near_earth(build_session(SessionOptions(stars="procedural", date=DATE), Config(),
                                             default_look=START_LOOK)), 60.0),
             (build_session(SessionOptions(stars="procedural", date=night, position="Moon", look="Earth", fov=5.0),
                            Config()), 5.0))
    for k, (session, fov) in enumerate(cases):
        def earth(bodies: Any, k: int = k) -> None:
            assert "Earth" in bodies.drawn, k

        images, variants = _switched(session, fov, lambda bodies, on: setattr(bodies, "night_in_alpha", on),
                                     ("NIGHT_IN_SURF", 1), earth)
        assert variants == [True, False], k
        assert np.array_equal(images[0], images[1]), k
        assert (images[0][..., :3].max(axis=2) > 5).sum() > 300, k  # the Earth is in it
