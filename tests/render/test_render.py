"""The renderer on a real GL context (EGL, llvmpipe here): analytic image tests and golden images.

Every test uses the ``ctx`` fixture, which asserts GL_NO_ERROR before and after.
"""
from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from imagecmp import assert_matches_golden

from spacesim.gpu.objects import release_framebuffer
from spacesim.render.offscreen import HeadlessRenderer
from spacesim.render.starfield import RenderSettings, StarRenderer
from spacesim.seed.camera import Camera, MatrixCamera, QuaternionCamera, look_orientation
from spacesim.seed.projection import project_to_pixel
from spacesim.sky import photometry
from spacesim.sky.stars import StarField, procedural_field, single_star

GOLDEN_DIR = Path(__file__).resolve().parents[1] / "golden"
SIZE = (320, 200)


def direction(ra_deg: float, dec_deg: float) -> np.ndarray:
    r, d = math.radians(ra_deg), math.radians(dec_deg)
    return np.array([math.cos(d) * math.cos(r), math.cos(d) * math.sin(r), math.sin(d)])


def linear(img: np.ndarray) -> np.ndarray:
    """8-bit sRGB → linear light, summed over channels: the brightness weight of a pixel."""
    v = img.astype(np.float64) / 255.0
    lin = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
    return lin.sum(axis=2)


def hdr_flux(img: np.ndarray) -> np.ndarray:
    """Undo the tone map for a white star (each channel is 1 − e^−x): linear flux per pixel."""
    v = img[..., 1].astype(np.float64) / 255.0
    lin = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
    return -np.log1p(-np.minimum(lin, 0.999))


def centroid(img: np.ndarray) -> tuple[float, float]:
    w = linear(img)
    total = w.sum()
    assert total > 0, "the image is black"
    rows, cols = np.indices(w.shape)
    return float((w * (cols + 0.5)).sum() / total), float((w * (rows + 0.5)).sum() / total)


@pytest.fixture()
def headless(ctx: Any) -> Iterator[HeadlessRenderer]:
    r = HeadlessRenderer(SIZE, RenderSettings(), ctx=ctx)
    yield r
    r.release()


def shoot(r: HeadlessRenderer, field: StarField, camera: Camera) -> np.ndarray:
    r.set_stars(field)
    return r.render(camera)


# -- analytic tests --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("look", "star"),
    [
        ((0.0, 0.0, 0.0), (0.0, 0.0)),  # on axis
        ((0.0, 0.0, 0.0), (-12.3, 7.7)),  # off axis, up and east
        ((140.0, 35.0, 20.0), (131.0, 22.4)),  # rolled camera, well off axis
        ((250.0, -89.0, 0.0), (20.0, -62.0)),  # near the south pole, across the RA wrap
        ((60.0, 10.0, 0.0), (95.0, 6.0)),  # near the left edge of a 60° × 85° view
    ],
)
def test_star_lands_where_the_projection_says(
    headless: HeadlessRenderer, look: tuple[float, float, float], star: tuple[float, float]
) -> None:
    cam = QuaternionCamera(orientation=look_orientation(*look))
    d = direction(*star)
    expected = project_to_pixel(cam, d, SIZE, 60.0, at_infinity=True)
    assert expected is not None and 3 < expected[0] < SIZE[0] - 3 and 3 < expected[1] < SIZE[1] - 3
    img = shoot(headless, single_star(d, 3.0), cam)
    x, y = centroid(img)
    assert math.hypot(x - expected[0], y - expected[1]) < 1.0, (x, y, expected)


def test_star_behind_the_camera_draws_nothing(headless: HeadlessRenderer) -> None:
    cam = QuaternionCamera()
    assert shoot(headless, single_star((0.0, 0.0, -1.0), 0.0), cam).any()  # in front: visible
    for d in [(0.0, 0.0, 1.0), (0.2, -0.1, 1.0), (3.0, 0.0, 0.5)]:
        assert not shoot(headless, single_star(d, -1.5), cam).any(), d


def test_yaw_left_moves_the_star_right_and_pitch_up_moves_it_down(headless: HeadlessRenderer) -> None:
    star = single_star((0.0, 0.0, -1.0), 2.0)
    cam = QuaternionCamera()
    x0, y0 = centroid(shoot(headless, star, cam))
    assert (x0, y0) == pytest.approx((160.0, 100.0), abs=0.5)
    cam.rotate(1, math.radians(5.0))  # yaw left
    x1, y1 = centroid(headless.render(cam))
    assert x1 > x0 + 10 and abs(y1 - y0) < 0.5
    cam = QuaternionCamera()
    cam.rotate(0, math.radians(5.0))  # pitch up
    x2, y2 = centroid(headless.render(cam))
    assert y2 > y0 + 10 and abs(x2 - x0) < 0.5


def test_north_up_east_is_left(headless: HeadlessRenderer) -> None:
    cam = QuaternionCamera(orientation=look_orientation(75.0, 30.0))
    west = centroid(shoot(headless, single_star(direction(69.0, 30.0), 2.0), cam))
    east = centroid(shoot(headless, single_star(direction(81.0, 30.0), 2.0), cam))
    north = centroid(shoot(headless, single_star(direction(75.0, 35.0), 2.0), cam))
    assert east[0] < west[0] - 20 and abs(east[1] - west[1]) < 3
    assert north[1] < min(east[1], west[1]) - 10


def test_finite_star_brightness_follows_inverse_square(ctx: Any) -> None:
    # glow off and no gate: the image is then the core alone, whose light is 2πσ²·peak (after undoing the
    # tone map), the peak given by the photometry oracle from m = M + 5 log10 d − 5
    settings = RenderSettings(glow_gain=0.0, limiting_mag=30.0)
    with HeadlessRenderer(SIZE, settings, ctx=ctx) as r:
        cam = QuaternionCamera()
        abs_mag = 2.5  # at 10 pc the apparent magnitude equals the absolute one
        sums, want = [], []
        for d in (10.0, 20.0):
            img = shoot(r, single_star((0.0, 0.0, -d), abs_mag, at_infinity=False), cam)
            sums.append(hdr_flux(img).sum())
            look = photometry.star_look(abs_mag + 5.0 * math.log10(d) - 5.0, settings)
            assert look is not None
            want.append(2.0 * math.pi * settings.psf_sigma**2 * look.core)
    # twice as far: 1.505 magnitudes fainter, i.e. 4^0.75 = 2.83 times less light on the bright slope
    assert sums[0] / sums[1] == pytest.approx(want[0] / want[1], rel=0.03)
    assert want[0] / want[1] == pytest.approx(4.0**photometry.CORE_SLOPE_BRIGHT, rel=1e-6)
    assert sums[0] == pytest.approx(want[0], rel=0.05)


def test_no_float32_jitter_near_a_star_far_from_the_origin(ctx: Any) -> None:
    """A star 0.01 pc away, ~1 kpc from the Sun: float32 alone would misplace it by pixels."""
    size, fov = (200, 200), 20.0
    star = np.array([600.123456789, -700.456789012, 300.789012345])  # ≈ 968 pc from the Sun
    u = np.array([0.48, 0.6, -0.64])  # unit: the camera sits 0.01 pc from the star along u
    base = star + 0.01 * u
    look = -u
    ra = math.degrees(math.atan2(look[1], look[0])) + 1.5  # the star 1.5° off the axis
    dec = math.degrees(math.asin(look[2]))
    q = look_orientation(ra, dec)
    # the test can fail: a plain float32 camera-relative position is off by more than a pixel here
    naive = QuaternionCamera(base.astype(np.float32).astype(np.float64), q)
    exact_cam = QuaternionCamera(base, q)
    star32 = star.astype(np.float32).astype(np.float64)
    p_naive = project_to_pixel(naive, star32, size, fov)
    p_exact = project_to_pixel(exact_cam, star, size, fov)
    assert p_naive is not None and p_exact is not None
    assert math.dist(p_naive, p_exact) > 1.0
    field = single_star(star, 17.0, at_infinity=False)  # m = 17 + 5·log10(0.01) − 5 = 2
    with HeadlessRenderer(size, RenderSettings(fov_deg=fov), ctx=ctx) as r:
        r.set_stars(field)
        img0 = r.render(exact_cam)
        assert math.dist(centroid(img0), p_exact) < 0.25
        right = exact_cam.right
        for k in (1, 2, 3):  # moves of 1e-9 pc: far below float32 resolution at ~1 kpc (6e-5 pc)
            cam = QuaternionCamera(base + k * 1e-9 * right, q)
            img = r.render(cam)
            assert int(np.abs(img.astype(int) - img0.astype(int)).max()) <= 1


def test_faint_stars_do_not_flicker(headless: HeadlessRenderer) -> None:
    """A faint star drifting across pixel centres keeps its total light (faintness is intensity)."""
    cam = QuaternionCamera()
    totals, footprints = [], []
    for k in range(9):
        dx = (k / 8.0) / 173.2  # 0 … 1 px at 60° fov on a 200 px tall image (≈ 173 px per unit tan)
        img = shoot(headless, single_star((dx, 0.0, -1.0), 5.5), cam)
        totals.append(linear(img).sum())
        footprints.append(np.count_nonzero(img.max(axis=2)))
    assert min(totals) > 0
    assert (max(totals) - min(totals)) / np.mean(totals) < 0.05
    assert min(footprints) >= 9  # never a lone blinking pixel


def test_bright_star_glow_is_round_and_fades_out(headless: HeadlessRenderer) -> None:
    img = shoot(headless, single_star((0.0, 0.0, -1.0), -1.5, (0.7, 0.8, 1.0)), QuaternionCamera())
    lit = img.max(axis=2) > 0
    rows, cols = np.nonzero(lit)
    r = np.hypot(cols + 0.5 - 160.0, rows + 0.5 - 100.0)
    axis_extent = max(np.abs(cols + 0.5 - 160.0).max(), np.abs(rows + 0.5 - 100.0).max())
    assert axis_extent > 6  # a bright star has a glow well beyond the fixed core
    assert r.max() < axis_extent * 1.15  # round: no square halo with lit corners
    assert img[100, 160].min() > 200  # the core saturates toward white
    assert int(img[100, 160 + int(axis_extent) - 1].max()) <= 3  # and the edge has faded to ~black


def test_non_finite_camera_draws_an_empty_sky(headless: HeadlessRenderer) -> None:
    cam = MatrixCamera()
    cam._a = np.full((3, 3), np.nan)  # what the literal matrix camera ends up as
    assert not cam.is_finite()
    img = shoot(headless, procedural_field(1), cam)
    assert not img.any()
    assert headless.empty_reason is not None and "not finite" in headless.empty_reason
    assert headless.render(QuaternionCamera()).any()  # a good camera recovers at once
    assert headless.empty_reason is None


def test_empty_field_and_resize(headless: HeadlessRenderer) -> None:
    empty = StarField(np.zeros((0, 3)), np.zeros(0, bool), np.zeros(0, np.float32),
                      np.zeros((0, 3), np.float32), np.zeros(0, np.int32), "test")
    assert not shoot(headless, empty, QuaternionCamera()).any()
    headless.resize((120, 90))
    img = shoot(headless, single_star((0.0, 0.0, -1.0), 2.0), QuaternionCamera())
    assert img.shape == (90, 120, 3)
    assert centroid(img) == pytest.approx((60.0, 45.0), abs=0.5)


def test_release_frees_everything_it_created(ctx: Any) -> None:
    r = StarRenderer(ctx, (64, 48))
    r.set_stars(procedural_field(1, n=100))
    fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((64, 48), 4)])
    r.render(QuaternionCamera(), fbo)
    owned = list(r._objects)
    # 8 programs (stars, tone map, sprite tone maps without and with diffuse light, over the stars' vertex stage
    # and over their record, the lone stars' direct programs without and with diffuse light), tone VAO, HDR
    # texture + FBO, star buffer + 3 VAOs, the stars-in-view index buffer + its 4 VAOs (the star program's, the
    # direct programs', the sky sprite tone map's), the Doppler table's texture, the culling's indirect draw
    # buffer and the star pass's record (its buffer and 2 VAOs)
    assert r._feedback is not None and r._direct_prog is not None and r._direct_sky_prog is not None
    assert r.live_objects == len(owned) == (25 if r.multi_draw else 24)
    r.set_stars(procedural_field(2, n=50))  # replacing the stars releases the old buffers and VAOs
    assert r.live_objects == 24
    r.render(QuaternionCamera(), fbo)
    r.resize((32, 24))
    assert r.live_objects == (25 if r.multi_draw else 24)
    owned += list(r._objects)
    r.release()
    assert r.live_objects == 0
    for obj in owned:
        assert type(obj.mglo).__name__ == "InvalidObject", obj
    r.release()  # idempotent
    rbo = fbo.color_attachments[0]
    release_framebuffer(ctx, fbo)  # it is still bound: render() leaves its target bound
    rbo.release()


def test_headless_release_keeps_a_borrowed_context(ctx: Any) -> None:
    r = HeadlessRenderer((32, 32), ctx=ctx)
    assert r.live_objects == 14  # the renderer's 12 (no stars yet) + its renderbuffer and framebuffer
    r.release()
    assert r.live_objects == 0
    r.release()
    assert ctx.error == "GL_NO_ERROR" and ctx.info["GL_RENDERER"]  # still usable


# -- golden images ---------------------------------------------------------------------------------
GOLDEN_POSES = {
    "procedural-identity": ((0.0, 0.0, 0.0, 0.0), 60.0),
    "procedural-ra120-dec40": ((1.0, 120.0, 40.0, 0.0), 60.0),
    "procedural-south-wide": ((1.0, 250.0, -60.0, 30.0), 90.0),
}


@pytest.mark.parametrize("name", list(GOLDEN_POSES))
def test_golden(ctx: Any, name: str, regen_golden: bool) -> None:
    if "llvmpipe" not in ctx.info["GL_RENDERER"]:
        pytest.skip(f"reference images are from Mesa llvmpipe, this is {ctx.info['GL_RENDERER']}")
    (use_look, ra, dec, roll), fov = GOLDEN_POSES[name]
    q = look_orientation(ra, dec, roll) if use_look else None
    with HeadlessRenderer(SIZE, RenderSettings(fov_deg=fov), ctx=ctx) as r:
        img = shoot(r, procedural_field(1), QuaternionCamera(orientation=q))
    assert np.count_nonzero(img.max(axis=2) > 40) > 30  # a starry image, not a black one
    assert_matches_golden(img, GOLDEN_DIR, name, regen_golden)


def test_a_bright_star_leaving_the_screen_fades_instead_of_popping(headless: HeadlessRenderer) -> None:
    """Point sprites are clipped by their centre; the guard band keeps the glow of a star whose centre
    has just left the image, so its light at the edge falls off smoothly."""
    cam = QuaternionCamera()
    w, h = SIZE
    t = math.tan(math.radians(RenderSettings().fov_deg) / 2.0)

    def star_at(x_px: float) -> np.ndarray:
        x_ndc = 2.0 * x_px / w - 1.0
        d = np.array([x_ndc * t * w / h, 0.013, -1.0])
        return d / np.linalg.norm(d)

    light = []
    for x in (w - 8.0, w - 3.0, w + 0.5, w + 3.0, w + 6.0, w + 60.0):
        d = star_at(x)
        px = project_to_pixel(cam, d, SIZE, RenderSettings().fov_deg, at_infinity=True)
        assert px is not None and abs(px[0] - x) < 1e-6
        light.append(float(linear(shoot(headless, single_star(d, -1.5), cam)).sum()))
    assert all(a > b for a, b in itertools.pairwise(light)), light  # fades as it leaves
    assert light[3] > 0.0 and light[4] > 0.0, "the glow of a star just off-screen still reaches in"
    assert light[5] == 0.0  # far outside: nothing
    assert light[2] > 0.2 * light[1]  # no cliff when the centre crosses the edge


def test_image_format_loads_only_the_plugins_it_needs() -> None:
    """A .png or .jpg is checked against Pillow's common plugins (Image.preinit), not all of them; a
    .webp or .tiff still works; an unknown suffix names the ones that do."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from spacesim.render.offscreen import image_format\n"
        "print(image_format('a.png'), image_format('b.JPG'), 'PIL.WebPImagePlugin' in sys.modules)\n"
        "print(image_format('c.webp'), image_format('d.tiff'))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == "PNG JPEG False"
    assert out[1] == "WEBP TIFF"
    from spacesim.core.errors import UsageError
    from spacesim.render.offscreen import image_format

    with pytest.raises(UsageError, match=r"unknown image format '\.bmp'; use \.png"):
        image_format("e.bmp")
