"""The shape measures (spacesim.galaxy.shape) on pictures with known answers, then on the model.

Synthetic pictures: a clean logarithmic spiral (its pitch and a zero residual), rings and an exponential disc
(no azimuthal modes), an exponential disc edge-on (the analytic axis ratio √(2/3)·h_z/h_R), a bar with a
spiral from its ends (the bar's constant phase). The model: from 30 kpc above and 40 kpc in the plane.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from spacesim.galaxy import light as galaxy_light
from spacesim.galaxy import model as g
from spacesim.galaxy import shape

#: these tests share the session's sky maps from outside the galaxy (tests/galaxy/conftest.py)
pytestmark = pytest.mark.xdist_group("galaxy-maps")

N = 801
SCALE = 40.0  # pc per pixel: ±16 kpc


def _polar() -> tuple[np.ndarray, np.ndarray]:
    y, x = (np.mgrid[0:N, 0:N] - (N - 1) / 2.0) * SCALE
    return np.hypot(x, y), np.arctan2(y, x)


def _spiral(arms: int, pitch_deg: float, width_pc: float = 300.0, phase0: float = 0.3) -> np.ndarray:
    """An exponential disc with ``arms`` Gaussian log-spiral ridges of the given pitch (contrast 2)."""
    r, phi = _polar()
    k = math.tan(math.radians(pitch_deg))
    rs = np.maximum(r, 1.0)
    # angular distance to the nearest ridge, turned into a distance across the arm
    arg = (phi - np.log(rs / 1000.0) / k - phase0) * arms / (2.0 * math.pi)
    frac = arg - np.round(arg)
    across = frac * 2.0 * math.pi / arms * rs * math.sin(math.atan(k))
    return np.exp(-r / 3000.0) * (1.0 + 2.0 * np.exp(-0.5 * (across / width_pc) ** 2))


@pytest.mark.parametrize(("arms", "pitch"), [(4, 12.0), (2, 15.0), (2, 9.0)])
def test_clean_log_spiral_gives_its_pitch_and_no_residual(arms: int, pitch: float) -> None:
    m = shape.spiral_measure(_spiral(arms, pitch), SCALE, 3000.0, 11000.0)
    assert m.mode == arms
    assert m.pitch_deg == pytest.approx(pitch, abs=0.3)
    assert m.residual_rad < 0.05
    assert m.amplitude > 0.2


def test_rings_and_a_smooth_disc_have_no_azimuthal_modes() -> None:
    r, _ = _polar()
    rings = np.exp(-r / 3000.0) * (1.0 + 2.0 * np.exp(-0.5 * ((r % 2000.0 - 1000.0) / 300.0) ** 2))
    for img in (rings, np.exp(-r / 3000.0)):
        assert shape.spiral_measure(img, SCALE, 3000.0, 11000.0).amplitude < 0.01


def test_a_bar_holds_its_phase_where_a_spiral_winds() -> None:
    """A bar to 5 kpc with a two-arm spiral from its ends: outside the bar the pitch and a small residual;
    over 3–11 kpc the bar's constant phase leaves a residual a single spiral cannot fit (the reason the
    model's figures are given over both ranges)."""
    r, phi = _polar()
    bar = 4.0 * np.exp(-0.5 * ((r * np.sin(phi - 0.3)) / 400.0) ** 2) * (r < 5000.0)
    img = _spiral(2, 12.0, phase0=0.3 - math.log(5.0) / math.tan(math.radians(12.0))) * (r >= 5000.0)
    img = img + np.exp(-r / 3000.0) * ((r < 5000.0) + bar)
    outside = shape.spiral_measure(img, SCALE, 5500.0, 11000.0)
    assert outside.mode == 2 and outside.pitch_deg == pytest.approx(12.0, abs=0.5) and outside.residual_rad < 0.1
    assert shape.spiral_measure(img, SCALE, 3000.0, 11000.0).residual_rad > 0.35


def test_axis_ratio_of_an_exponential_disc_edge_on() -> None:
    """Edge-on, an exponential disc projects to (|x|/h)·K1(|x|/h)·exp(−|z|/h_z): axis ratio √(2/3)·h_z/h."""
    from scipy.special import k1

    h, hz, step = 2600.0, 300.0, 20.0
    x = (np.arange(4001) - 2000) * step  # ±40 kpc
    z = (np.arange(401) - 200) * step  # ±4 kpc
    ax = np.maximum(np.abs(x), 1e-3) / h
    img = (ax * k1(ax))[None, :] * np.exp(-np.abs(z) / hz)[:, None]
    assert shape.axis_ratio(img) == pytest.approx(math.sqrt(2.0 / 3.0) * hz / h, rel=0.03)
    # the same disc turned by 90° and a round blob
    assert shape.axis_ratio(img.T) == pytest.approx(shape.axis_ratio(img), rel=1e-9)
    r2 = (x[None, ::10] ** 2 + x[::10, None] ** 2)
    assert shape.axis_ratio(np.exp(-r2 / 1e8)) == pytest.approx(1.0, abs=1e-6)


def test_view_image_samples_the_map_with_the_pixels_solid_angle() -> None:
    """A uniform map: every pixel holds the map's luminance times cos³ of its angle off the axis."""
    cam = np.zeros(3)
    frame = galaxy_light.map_frame(cam)
    m = galaxy_light.SkyMap(cam, frame, 7.0, np.ones((8, 16, 3), np.float32), galaxy_light.EXT_SHELLS.copy(),
                  np.zeros((8, 16, len(galaxy_light.EXT_SHELLS)), np.float32))
    img = shape.view_image(m, np.eye(3), (41, 41), 90.0)
    t = (np.arange(41) + 0.5) / 41 * 2.0 - 1.0
    cos3 = (1.0 + t[None, :] ** 2 + t[:, None] ** 2) ** -1.5
    assert np.allclose(img, cos3, rtol=1e-5)


# -- the model -----------------------------------------------------------------------------------------
def test_from_above_a_spiral_that_winds(above_map: galaxy_light.SkyMap) -> None:
    """From 30 kpc above: m = 2, 4 amplitude ≥ 10 % of the mean over 3–11 kpc, the dominant mode m = 2 (the
    two major arms, which begin near 3 kpc around the bulge), a pitch of 8–20° and a phase that winds as one
    spiral (residual < 0.35 rad) over the whole range; outside the bar (5–11 kpc) tighter still."""
    img, scale = shape.face_on_view(above_map)
    assert scale == pytest.approx(2.0 * 30000.0 * math.tan(math.radians(30.0)) / 800.0, rel=1e-3)
    m = shape.spiral_measure(img, scale, 3000.0, 11000.0)
    assert m.amplitude >= 0.10
    assert m.mode == 2 and 8.0 <= m.pitch_deg <= 20.0 and m.residual_rad < 0.35
    arms = shape.spiral_measure(img, scale, 5000.0, 11000.0)
    assert arms.mode == 2 and 8.0 <= arms.pitch_deg <= 20.0 and arms.residual_rad < 0.2


def test_edge_on_a_thin_disc(edge_map: galaxy_light.SkyMap) -> None:
    """From 40 kpc in the plane: the light brighter than 0.3 % of the peak (the disc and the bulge) has an
    axis ratio below 0.2; all the light, the stellar halo's faint glow over the whole picture included, below
    0.36 (the old model, its halo twice as bright as measured, 0.42)."""
    img = shape.edge_on_view(edge_map)
    assert shape.axis_ratio(img) < 0.36
    assert shape.axis_ratio(np.where(img > 0.003 * img.max(), img, 0.0)) < 0.2


def test_edge_on_the_halo_is_what_rounds_the_picture(edge_map: galaxy_light.SkyMap) -> None:
    """The maps of the halo alone and of everything else add up to the whole map (the dust is all of it in
    both); the halo alone is nearly round and a few per cent of the picture's light, yet carries most of its
    vertical second moment: without it the axis ratio of all the light is below 0.2."""
    names = [p.name for p in g.POPULATIONS]
    cam = edge_map.camera
    rows, cols = edge_map.radiance.shape[:2]
    # the two from one ray march (tests/galaxy/test_galaxy_light.py: the same maps as made one by one)
    halo_map, rest_map = galaxy_light.make_sky_maps(cam, [("halo",), [n for n in names if n != "halo"]], 7.0,
                                                    rows, cols)
    halo, rest = shape.edge_on_view(halo_map), shape.edge_on_view(rest_map)
    full = shape.edge_on_view(edge_map)
    assert np.allclose(halo + rest, full, rtol=1e-4, atol=1e-6 * float(full.max()))
    assert 0.03 < halo.sum() / full.sum() < 0.12
    assert shape.axis_ratio(halo) > 0.7
    assert shape.axis_ratio(rest) < 0.2 < shape.axis_ratio(full)
    y = np.arange(full.shape[0], dtype=np.float64)[:, None]
    my = float((full * y).sum() / full.sum())
    assert float((halo * (y - my) ** 2).sum()) > 0.6 * float((full * (y - my) ** 2).sum())
    with pytest.raises(ValueError, match="unknown populations"):
        galaxy_light.make_sky_map(cam, 7.0, 4, 8, populations=("dark matter",))


def test_edge_on_a_continuous_dust_lane_and_a_low_bulge(edge_map: galaxy_light.SkyMap) -> None:
    img = shape.edge_on_view(edge_map)
    mid = img.shape[0] // 2
    # 2-7 kpc from the centre on both sides, column by column (a lane, not beads), the mid-plane is darker
    # than 400 pc above and below it (edge-on, the dust is opaque a few of its scale heights out)
    scale = 2.0 * 40000.0 * math.tan(math.radians(30.0)) / img.shape[0]
    cols = np.r_[np.arange(400 - int(7000 / scale), 400 - int(2000 / scale)),
                 np.arange(400 + int(2000 / scale), 400 + int(7000 / scale))]
    lane = img[mid - 1:mid + 1, cols].mean(axis=0)
    k = round(400.0 / scale)
    off = np.minimum(img[mid - 1 - k, cols], img[mid + k, cols])
    assert np.all(lane < 0.7 * off)
    # the bulge: the central columns' light over that 2 kpc out along the disc falls below half its peak
    # within 1 kpc of the plane and below 10 % of it beyond 1.5 kpc
    k = int(2000.0 / scale)
    excess = img[:, 399:401].mean(axis=1) - 0.5 * (img[:, 399 - k] + img[:, 400 + k])
    z = np.abs(np.arange(img.shape[0]) - (img.shape[0] - 1) / 2.0) * scale
    assert float(excess[z > 1000.0].max()) < 0.5 * float(excess.max())
    assert float(excess[z > 1500.0].max()) < 0.1 * float(excess.max())


def test_bulge_is_boxy_and_low() -> None:
    """The bulge's density: below 2 % of its centre's at |Z| = 1 kpc above the centre, its lobes moving out
    along the bar with height (a peanut seen edge-on)."""
    bulge = g.POPULATIONS[[p.kind for p in g.POPULATIONS].index("bulge")]
    z = np.array([0.0, 1000.0, 1500.0])
    q = np.stack([np.zeros(3), np.zeros(3), z], axis=1)
    s = g.population_shape(bulge, q) / g.population_shape(bulge, np.zeros((1, 3)))[0]
    assert s[1] < 0.02 and s[2] < 0.001
    # along the bar's axis (x'), the density at 600 pc up peaks away from the axis: the X's lobes
    xs = np.linspace(0.0, 3000.0, 301)
    low = g._bulge_shape(xs, np.zeros_like(xs), np.zeros_like(xs))
    high = g._bulge_shape(xs, np.zeros_like(xs), np.full_like(xs, 600.0))
    assert int(np.argmax(low)) == 0 and xs[int(np.argmax(high))] == pytest.approx(600.0 * g.BULGE_X_SLOPE, abs=20)


def test_bulge_bound_holds() -> None:
    rng = np.random.default_rng(5)
    p = rng.normal(size=(20000, 3)) * np.array([2000.0, 1000.0, 800.0])
    r = np.linalg.norm(p, axis=1)
    s = g._bulge_shape(p[:, 0], p[:, 1], p[:, 2])
    assert np.all(s <= np.array([g.bulge_bound(float(v)) for v in r]) * (1 + 1e-12))


# -- from the Sun: against an all-sky photograph -------------------------------------------------------
def _band(d: np.ndarray) -> np.ndarray:
    """A synthetic Milky Way: brighter toward b = 0 and toward the galactic centre (not symmetric in l)."""
    _, b_deg = g.direction_to_lb(d)
    gc = d @ g.galactic_centre_direction()
    return np.exp(-np.abs(b_deg) / 8.0) * (1.5 + gc)


def _synthetic_map() -> galaxy_light.SkyMap:
    cam = np.zeros(3)
    frame = galaxy_light.map_frame(cam)
    d = galaxy_light.map_directions(frame, 90, 180)
    rad = np.repeat(_band(d.reshape(-1, 3)).reshape(90, 180, 1), 3, axis=2).astype(np.float32)
    return galaxy_light.SkyMap(cam, frame, 7.0, rad, galaxy_light.EXT_SHELLS.copy(),
                               np.zeros((90, 180, len(galaxy_light.EXT_SHELLS)), np.float32))


def _equatorial_photo(rows: int = 256, cols: int = 512, ra_shift_deg: float = 0.0) -> np.ndarray:
    """The synthetic band drawn as an equatorial all-sky picture in Stellarium's layout (u = (90° − α)/360°,
    row 0 at the north pole), built from the layout's definition, not from ``equatorial_lookup``."""
    u = (np.arange(cols) + 0.5) / cols
    v = (np.arange(rows) + 0.5) / rows
    ra = np.radians(90.0 - u * 360.0 + ra_shift_deg)[None, :]
    dec = np.radians(90.0 - v * 180.0)[:, None]
    d = np.stack(np.broadcast_arrays(np.cos(dec) * np.cos(ra), np.cos(dec) * np.sin(ra), np.sin(dec)), axis=-1)
    return _band(d.reshape(-1, 3)).reshape(rows, cols)


def test_allsky_rank_correlation_finds_the_band_where_it_is() -> None:
    m = _synthetic_map()
    assert shape.allsky_rank_correlation(m, _equatorial_photo()) > 0.99
    # turned by 90° or mirrored in right ascension, the photograph's band is elsewhere
    assert shape.allsky_rank_correlation(m, _equatorial_photo(ra_shift_deg=90.0)) < 0.6
    assert shape.allsky_rank_correlation(m, _equatorial_photo()[:, ::-1]) < 0.6
    # a monotonic tone curve barely changes a rank correlation (only through the bilinear samples)
    assert shape.allsky_rank_correlation(m, np.sqrt(_equatorial_photo())) > 0.99
