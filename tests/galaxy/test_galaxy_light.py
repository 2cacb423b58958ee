"""The diffuse sky map (spacesim.galaxy.light) seen from the Sun, from above and edge-on; the GL layer."""
from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import pytest

from spacesim.galaxy import light as galaxy_light
from spacesim.galaxy import model as g

#: these tests share the session's sky maps from outside the galaxy (tests/galaxy/conftest.py)
pytestmark = pytest.mark.xdist_group("galaxy-maps")

LUM = np.array([0.2126, 0.7152, 0.0722])


def _pixels(m: galaxy_light.SkyMap) -> tuple[np.ndarray, np.ndarray]:
    """(directions (n, 3), luminance × solid angle (n,)) of every map pixel."""
    rows, cols = m.radiance.shape[:2]
    from spacesim.galaxy.light import map_directions

    d = map_directions(m.frame, rows, cols).reshape(-1, 3)
    th = m.frame.theta(np.linspace(0.0, 1.0, rows + 1))
    omega = (np.cos(th[:-1]) - np.cos(th[1:])) * 2.0 * math.pi / cols
    w = (m.radiance @ LUM) * omega[:, None]
    return d, w.reshape(-1)


@pytest.fixture(scope="module")
def sun_map() -> galaxy_light.SkyMap:
    return galaxy_light.make_sky_map(np.zeros(3), 7.0, rows=90, cols=180)


def test_band_great_circle_from_the_sun(sun_map: galaxy_light.SkyMap) -> None:
    """The great circle with the most light within ±10° of it lies within 2° of b = 0."""
    d, w = _pixels(sun_map)
    dg = g.icrs_to_galactic(d)
    best, best_pole = -1.0, np.zeros(3)
    for tilt in np.radians(np.arange(0.0, 10.01, 0.5)):
        for node in np.radians(np.arange(0.0, 360.0, 15.0)):
            pole = np.array([math.sin(tilt) * math.cos(node), math.sin(tilt) * math.sin(node), math.cos(tilt)])
            inside = np.abs(dg @ pole) < math.sin(math.radians(10.0))
            light = float(w[inside].sum())
            if light > best:
                best, best_pole = light, pole
    assert math.degrees(math.acos(float(best_pole[2]))) < 2.0
    _, b = g.direction_to_lb(d)
    low, high = np.abs(b) < 10, np.abs(b) > 30
    # per pixel weight w is light × solid angle: compare surface brightness (light per steradian)
    w_sb = w
    rows, cols = sun_map.radiance.shape[:2]
    th = sun_map.frame.theta(np.linspace(0.0, 1.0, rows + 1))
    om = np.repeat((np.cos(th[:-1]) - np.cos(th[1:])) * 2.0 * math.pi / cols, cols)
    sb_low = float(w_sb[low].sum() / om[low].sum())
    sb_high = float(w_sb[high].sum() / om[high].sum())
    assert sb_low > 2.5 * sb_high  # the band outshines the high-latitude sky


def test_galactic_centre_direction_brightest_along_the_band(sun_map: galaxy_light.SkyMap) -> None:
    """Light within |b| < 10° in 10° bins of longitude: the brightest bin holds l = 0 (Sagittarius) or is
    its neighbour toward Scorpius."""
    d, w = _pixels(sun_map)
    l_deg, b_deg = g.direction_to_lb(d)
    band = np.abs(b_deg) < 10.0
    lw = np.where(l_deg > 180.0, l_deg - 360.0, l_deg)
    hist, edges = np.histogram(lw[band], bins=36, range=(-180.0, 180.0), weights=w[band])
    k = int(np.argmax(hist))
    assert edges[k] in (-10.0, 0.0)
    assert hist[k] > 1.5 * np.median(hist)


def test_inner_galaxy_brighter_than_the_anticentre_and_dark_rifts(sun_map: galaxy_light.SkyMap) -> None:
    def s(l_deg: float, b_deg: float) -> float:
        u, v = galaxy_light.direction_to_map(sun_map.frame, g.lb_to_direction(l_deg, b_deg)[None, :])
        rows, cols = sun_map.radiance.shape[:2]
        return float(sun_map.radiance[min(int(v[0] * rows), rows - 1), min(int(u[0] * cols), cols - 1)] @ LUM)

    # the southern inner galaxy (the Sagittarius side, below the rifts) outshines the anticentre
    inner = np.mean([s(l_deg, b_deg) for l_deg in range(-30, 31, 4) for b_deg in (-8, -6, -4)])
    outer = np.mean([s(l_deg, b_deg) for l_deg in range(150, 211, 4) for b_deg in (-8, -6, -4)])
    assert inner > outer
    # the Cygnus rift: darker at b = +2 than just below the plane
    assert s(75.0, 2.0) < 0.7 * s(75.0, -6.0)
    # the light is reddened: toward the dusty centre it is redder than toward the pole
    r_c = sun_map.radiance[0, 0]
    assert r_c[0] / r_c[2] > 1.0


def test_from_above_barred_spiral_centred_on_the_centre(above_map: galaxy_light.SkyMap) -> None:
    cam = g.from_galactocentric(np.array([0.0, 0.0, 30000.0]))
    m = above_map
    assert np.allclose(m.camera, cam)
    d, w = _pixels(m)
    # project every pixel's direction onto the plane Z = 0: where its light comes from
    q_cam = g.to_galactocentric(cam)
    dg = g.icrs_to_galactic(d)
    down = dg[:, 2] < -1e-6
    t = -q_cam[2] / dg[down, 2]
    xy = q_cam[None, :2] + t[:, None] * dg[down, :2]
    ww = w[down]
    centroid = (xy * ww[:, None]).sum(axis=0) / ww.sum()
    assert float(np.hypot(*centroid)) < 300.0
    r = np.hypot(xy[:, 0], xy[:, 1])
    assert float(ww[r > 1000.0].sum()) > 0.5 * float(ww.sum())  # most light outside the inner kiloparsec
    # the Sun is 8.2 kpc from that centre
    sun_xy = g.to_galactocentric(np.zeros(3))[:2]
    assert float(np.hypot(*(sun_xy - centroid))) == pytest.approx(8178.0, rel=0.05)


def test_edge_on_thin_disc_with_dust_lane(edge_map_30: galaxy_light.SkyMap) -> None:
    m = edge_map_30
    d, w = _pixels(m)
    dg = g.icrs_to_galactic(d)
    # angular coordinates on the sky: along the plane (X) and across it (Z), seen from −Y
    across = np.degrees(np.arcsin(np.clip(dg[:, 2], -1, 1)))
    along = np.degrees(np.arctan2(dg[:, 0], dg[:, 1]))
    sel = w > 0

    def half_light(x: np.ndarray) -> float:  # the |x| that holds half the light
        o = np.argsort(np.abs(x[sel]))
        c = np.cumsum(w[sel][o])
        return float(np.abs(x[sel])[o][np.searchsorted(c, 0.5 * c[-1])])

    assert half_light(across) / half_light(along) < 0.3

    # the dust lane: 6° from the centre along the disc, the mid-plane is darker than 1° above or below it
    def sb(along_deg: float, across_deg: float) -> float:
        a, c = math.radians(along_deg), math.radians(across_deg)
        dg1 = np.array([math.sin(a) * math.cos(c), math.cos(a) * math.cos(c), math.sin(c)])
        u, v = galaxy_light.direction_to_map(m.frame, g.galactic_to_icrs(dg1)[None, :])
        rows, cols = m.radiance.shape[:2]
        return float(m.radiance[min(int(v[0] * rows), rows - 1), min(int(u[0] * cols), cols - 1)] @ LUM)

    for along_deg in (-6.0, 6.0):
        assert sb(along_deg, 0.0) < 0.5 * min(sb(along_deg, 1.0), sb(along_deg, -1.0))


@pytest.mark.slow
def test_shot_with_the_galaxy_shows_the_band(tmp_path: object, gl: Any, monkeypatch: pytest.MonkeyPatch,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    """Through the command a user runs (in-process): the band is there, brighter in the plane than 40° off it."""
    from PIL import Image

    from spacesim.app.cli import main

    out = str(tmp_path) + "/mw.png"  # type: ignore[operator]
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))  # a cold cache: the map is made in this run
    assert main(["shot", out, "--galaxy", "--stars", "procedural", "--look", "266.4,-28.9", "--fov", "100",
                 "--size", "320x200"]) == 0, capsys.readouterr().err
    img = np.asarray(Image.open(out).convert("RGB"), dtype=np.float64)
    plain = str(tmp_path) + "/plain.png"  # type: ignore[operator]
    assert main(["shot", plain, "--no-galaxy", "--stars", "procedural", "--look", "266.4,-28.9", "--fov", "100",
                 "--size", "320x200"]) == 0, capsys.readouterr().err
    base = np.asarray(Image.open(plain).convert("RGB"), dtype=np.float64)
    extra = (img - base).mean(axis=2)
    assert extra.mean() > 1.0  # the galaxy adds light
    assert float(np.median(extra[80:120, 140:180])) > 2.0 * float(np.median(extra[:30, :30])) + 0.5


#: Stellarium's all-sky Milky Way photograph (Debian package stellarium-data, a test oracle only)
MILKYWAY_PHOTO = os.environ.get("STELLARIUM_MILKYWAY", "/usr/share/stellarium/textures/milkyway.png")


@pytest.mark.skipif(not os.path.isfile(MILKYWAY_PHOTO),
                    reason="the all-sky photograph comes with the Debian package stellarium-data (not installed)")
def test_from_the_sun_the_light_follows_an_all_sky_photograph(sun_map: galaxy_light.SkyMap) -> None:
    """The diffuse light from the Sun against the photograph Stellarium draws (equatorial, its layout): the
    rank correlation over 648 equal-area cells of the sky (10° of longitude by 1/9 in sin b)."""
    from PIL import Image

    from spacesim.galaxy import shape

    photo = shape.srgb_luminance(np.asarray(Image.open(MILKYWAY_PHOTO).convert("RGB")))
    assert shape.allsky_rank_correlation(sun_map, photo) > 0.95


def _plain_emission(populations: tuple[str, ...] | None, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each population's luminosity density and the disc's dust at galactocentric points, term by term."""
    lum = np.array([galaxy_light._lum_per_shape(p) * g._norm(p) if populations is None or p.name in populations
                    else 0.0 for p in g.POPULATIONS])
    r, az, fields = np.hypot(q[:, 0], q[:, 1]), np.abs(q[:, 2]), g.arm_fields_fast(q)
    out = np.empty((len(g.POPULATIONS), len(q)))
    for i, p in enumerate(g.POPULATIONS):
        if p.kind == "disc":
            out[i] = np.exp(-(r - g.R0_PC) / p.scale_length - az / p.scale_height) * g.arm_factor(p, q, fields)
        else:
            out[i] = g._shape(p, q)
    return out * lum[:, None], g.dust_disc(q, fields)


def _plain_lookup(table: np.ndarray, mu: np.ndarray) -> np.ndarray:
    f = np.clip((mu - galaxy_light._MU[0]) / galaxy_light._MU_STEP, 0.0, len(galaxy_light._MU) - 1.000001)
    i = f.astype(np.int64)
    return table[i] * (1.0 - (f - i)) + table[i + 1] * (f - i)


def _reference_sky_map(camera: np.ndarray, m_lim: float, rows: int, cols: int,
                       populations: tuple[str, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The ray march written out plainly (every sample evaluated, all channels at once, one shell at a time):
    what ``make_sky_map`` computes with repeated samples evaluated once, a channel at a time, the shells
    interpolated together."""
    lt = galaxy_light
    c = np.asarray(camera, dtype=np.float64)
    dirs = lt.map_directions(lt.map_frame(c), rows, cols).reshape(-1, 3)
    rgb, groups = lt._pop_rgb(), lt._u_groups()
    qc = g.to_galactocentric(c)
    dense = lt._dense_rays(c, dirs)
    rad = np.zeros((len(dirs), 3))
    shells = np.zeros((len(dirs), len(lt.EXT_SHELLS)), dtype=np.float32)
    for chords in (False, True):
        idx = np.flatnonzero(dense == chords)
        if not len(idx):
            continue
        u = dirs[idx]
        t, hit = lt._samples(c, u, chords=chords)
        q = qc[None, None, :] + t[:, :, None] * g.icrs_to_galactic(u)[:, None, :]
        emis, dust = _plain_emission(populations, q.reshape(-1, 3))
        emis = emis.reshape(len(g.POPULATIONS), len(u), t.shape[1])
        dust = dust.reshape(t.shape)
        for cc, sig, peak in zip(g._CLOUD_C, g._CLOUD_S, g._CLOUD_P, strict=True):
            w = c - cc
            bq = u @ w
            near = float(w @ w) - bq * bq < (4.0 * sig) ** 2
            x = c[None, None, :] + t[near][:, :, None] * u[near][:, None, :]
            dust[near] += peak * np.exp(-0.5 * np.sum((x - cc) ** 2, axis=-1) / (sig * sig))
        dt = np.diff(t, axis=1)
        a_cum = np.concatenate([np.zeros((len(u), 1)), np.cumsum(0.5 * (dust[:, 1:] + dust[:, :-1]) * dt, axis=1)],
                               axis=1)
        mu = (m_lim + 5.0) - 5.0 * np.log10(np.maximum(t, 1e-3)) - a_cum
        src = np.zeros((*t.shape, 3), dtype=np.float32)
        for members, table in groups:
            e = emis[members[0]][:, :, None] * rgb[members[0]][None, None, :]
            for i in members[1:]:
                e += emis[i][:, :, None] * rgb[i][None, None, :]
            src += (e * _plain_lookup(table, mu)[:, :, None]).astype(np.float32)
        tau = g.EXTINCTION_RGB / (2.5 * math.log10(math.e))
        src *= np.exp(-(a_cum[:, :, None] * tau[None, None, :])).astype(np.float32)
        seg = 0.5 * (src[:, 1:] + src[:, :-1]) * dt[:, :, None]
        rad[idx] = np.where(hit[:, None], seg.sum(axis=1), 0.0) * lt.FLUX_PER_LSUN
        r = np.arange(len(t))
        for k, x_k in enumerate(lt.EXT_SHELLS):
            j = np.clip((t < x_k).sum(axis=1), 1, t.shape[1] - 1)
            wk = np.clip((x_k - t[r, j - 1]) / np.maximum(t[r, j] - t[r, j - 1], 1e-9), 0.0, 1.0)
            shells[idx, k] = (a_cum[r, j - 1] + wk * (a_cum[r, j] - a_cum[r, j - 1])).astype(np.float32)
    return rad.reshape(rows, cols, 3).astype(np.float32), shells.reshape(rows, cols, -1)


@pytest.mark.parametrize(("where", "m_lim", "populations"), [
    ("sun", 7.0, None), ("sun", 9.5, ("thin-young", "halo")), ("above", 7.0, None), ("edge", 7.0, None),
    ("cloud", 7.0, None)])
def test_the_map_is_the_plain_ray_march_bit_for_bit(where: str, m_lim: float,
                                                    populations: tuple[str, ...] | None) -> None:
    from spacesim.galaxy import shape

    cam = {"sun": np.zeros(3), "above": shape.face_on_camera(30_000.0)[0], "edge": shape.edge_on_camera(40_000.0)[0],
           "cloud": g._CLOUD_C[0] * 0.9}[where]
    m = galaxy_light.make_sky_map(cam, m_lim, rows=18, cols=36, chunk=97, populations=populations)
    rad, ext = _reference_sky_map(cam, m_lim, 18, 36, populations)
    assert np.array_equal(m.radiance, rad) and np.array_equal(m.extinction, ext)
    assert m.radiance.max() > 0.0 and m.extinction.max() > 0.0


def test_plane_tables_are_the_bilinear_corner_sum() -> None:
    """The arm fields and the knots looked up from flat float64 copies of their tables are the corner sum of
    the float32 tables indexed by (ix, iy), bit for bit (and zero beyond the tables' edge)."""
    rng = np.random.default_rng(3)
    q = np.concatenate([rng.uniform(-26_000.0, 26_000.0, (20_000, 3)), rng.uniform(-50.0, 50.0, (500, 3)),
                        [[g.ARM_TABLE_HALF_PC, -g.ARM_TABLE_HALF_PC, 0.0]]])
    fields = g.arm_fields_fast(q)
    for t, half, got in [(g._ARM_TABLE, g.ARM_TABLE_HALF_PC, fields),
                         (g._KNOT_TABLE, (g._KNOT_TABLE.shape[0] - 1) * g.KNOT_SPACING_PC / 2.0, g.knots(q))]:
        assert t is not None
        n = t.shape[0]
        step = 2.0 * half / (n - 1)
        fx, fy = (q[:, 0] + half) / step, (q[:, 1] + half) / step
        ix = np.clip(np.floor(fx).astype(np.int64), 0, n - 2)
        iy = np.clip(np.floor(fy).astype(np.int64), 0, n - 2)
        ux, uy = np.clip(fx - ix, 0.0, 1.0), np.clip(fy - iy, 0.0, 1.0)
        if t.ndim == 3:
            ux, uy = ux[:, None], uy[:, None]
        want = (t[ix, iy] * (1 - ux) * (1 - uy) + t[ix + 1, iy] * ux * (1 - uy)
                + t[ix, iy + 1] * (1 - ux) * uy + t[ix + 1, iy + 1] * ux * uy)
        outside = (np.abs(q[:, 0]) > half) | (np.abs(q[:, 1]) > half)
        want = np.where(outside[:, None] if t.ndim == 3 else outside, 0.0, want)
        if t.ndim == 2:  # the knots: the cube of the lookup
            want = want ** 3
        assert np.array_equal(got, want)
    assert fields[:, 0].max() > 0.5


def test_maps_of_several_population_sets_from_one_march_are_the_maps_made_one_by_one() -> None:
    from spacesim.galaxy import shape

    cam = shape.edge_on_camera(40_000.0)[0]
    sets: list[Any] = [("halo",), None, ("bulge", "bar", "thin-young"), ()]
    maps = galaxy_light.make_sky_maps(cam, sets, 7.0, 16, 32, chunk=61)
    for populations, m in zip(sets, maps, strict=True):
        one = galaxy_light.make_sky_map(cam, 7.0, 16, 32, chunk=61, populations=populations)
        assert np.array_equal(m.radiance, one.radiance) and np.array_equal(m.extinction, one.extinction)
    assert maps[0].radiance.max() > 0.0 and maps[3].radiance.max() == 0.0
    with pytest.raises(ValueError, match="unknown populations"):
        galaxy_light.make_sky_maps(cam, [None, ("dark matter",)], 7.0, 4, 8)
