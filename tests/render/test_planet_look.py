"""The resolved bodies' look, measured in the image against analytic geometry and other sources: the
surface map turned by the IAU rotation model, the phase and the terminator, Saturn's rings, a moon's shadow
on Jupiter, the Moon in the Earth's shadow, the textures' lifetime; the maps procedural (deterministic)."""
from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from spacesim.solar.clock import J2000, parse_date, utc_to_tt
from spacesim.solar.ephemeris import BODIES, KM_PER_PC, ephemeris

C_KM_S = 299792.458


@pytest.fixture(autouse=True)
def _procedural(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    monkeypatch.setenv("SPACESIM_TEXTURES", "procedural")
    yield


@dataclass
class Shot:
    img: np.ndarray  # (H, W, 3) float, display values 0..255, row 0 at the top
    rot: np.ndarray  # the camera's world -> eye rotation
    cam: np.ndarray  # its world position (pc)
    fov: float
    layer: Any

    def pixel(self, world_pc: np.ndarray) -> tuple[float, float]:
        """Where a world point lands: (column, row) in pixel-index coordinates (a pixel's centre is integer)."""
        h, w = self.img.shape[:2]
        e = self.rot @ (np.asarray(world_pc, dtype=np.float64) - self.cam)
        ppr = 0.5 * h / math.tan(math.radians(self.fov) / 2.0)
        return (w / 2 - 0.5 + ppr * e[0] / -e[2], h / 2 - 0.5 - ppr * e[1] / -e[2])

    @property
    def ppr(self) -> float:
        return 0.5 * self.img.shape[0] / math.tan(math.radians(self.fov) / 2.0)


def _jd(date: str) -> float:
    return utc_to_tt(parse_date(date))


def _shoot(cam_pc: np.ndarray, target_pc: np.ndarray, jd: float, fov: float, size: tuple[int, int] = (480, 360),
           exposure: float = 1.0, surface: Any = None, stars: int = 0, roll: float = 0.0,
           prepare: Callable[[Any], None] | None = None) -> Shot:
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.seed.camera import QuaternionCamera, look_orientation
    from spacesim.sky.stars import procedural_field

    v = np.asarray(target_pc) - np.asarray(cam_pc)
    ra = math.degrees(math.atan2(v[1], v[0])) % 360.0
    dec = math.degrees(math.asin(v[2] / np.linalg.norm(v)))
    session = build_session(SessionOptions(stars="procedural", fov=fov, exposure=exposure), Config(),
                            field=procedural_field(3, stars, 11.0))
    cam = QuaternionCamera(tuple(float(c) for c in cam_pc), look_orientation(ra, dec, roll))
    with HeadlessRenderer(size, session.settings) as renderer:
        layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(), None, galaxy=False, bodies=jd))
        assert layers.bodies is not None
        if surface is not None:
            layers.bodies.surface_maps = surface
        if prepare is not None:
            prepare(layers.bodies)
        img = renderer.render_frame(Frame(cam, size, fov, 0.0, jd_tt=jd))
        rot = np.asarray(cam.orientation_matrix(), dtype=np.float64)
        return Shot(np.asarray(img, dtype=np.float64)[..., :3], rot, np.asarray(cam_pc, dtype=np.float64), fov,
                    layers.bodies)


def _world(jd: float) -> np.ndarray:
    return ephemeris().world_pc(jd)


def _row(name: str) -> int:
    return BODIES.index(name)


def _iau_axes(name: str, jd_tt: float) -> np.ndarray:
    """The IAU body frame (rows X prime meridian, Y 90° E, Z pole) straight from astronomy-engine."""
    import astronomy as ae

    if name in ("Io", "Europa", "Ganymede", "Callisto", "Titan"):
        from spacesim.solar.moons import _angles

        a0, d0, w = _angles(name, jd_tt - J2000)
    else:
        axis = ae.RotationAxis(getattr(ae.Body, name), ae.Time.FromTerrestrialTime(jd_tt - J2000))
        a0, d0, w = axis.ra * 15.0, axis.dec, axis.spin
    a, d, w = math.radians(a0), math.radians(d0), math.radians(w)
    z = np.array([math.cos(d) * math.cos(a), math.cos(d) * math.sin(a), math.sin(d)])
    node = np.array([math.cos(a + math.pi / 2), math.sin(a + math.pi / 2), 0.0])
    x = math.cos(w) * node + math.sin(w) * np.cross(z, node)
    return np.stack([x, np.cross(z, x), z])


def _lum(img: np.ndarray) -> np.ndarray:
    return img.mean(axis=2)


# -- the map where the IAU model puts it --------------------------------------------------------------------
def _marker_map(lon_deg: float, lat_deg: float, radius_deg: float = 2.5) -> Any:
    """A grey map with one dark round marker at (lon, lat) east-planetocentric, in the maps' convention."""
    from spacesim.solar.surfaces import SurfaceMap

    h, w = 256, 512
    lat = 90.0 - 180.0 * (np.arange(h) + 0.5) / h
    lon = 360.0 * (np.arange(w) + 0.5) / w
    la, lo = np.radians(np.meshgrid(lat, lon, indexing="ij"))
    c0, s0 = math.cos(math.radians(lat_deg)), math.sin(math.radians(lat_deg))
    cosd = np.sin(la) * s0 + np.cos(la) * c0 * np.cos(lo - math.radians(lon_deg))
    rgb = np.full((h, w, 3), 0.6, dtype=np.float32)
    rgb[cosd > math.cos(math.radians(radius_deg))] = 0.02
    return SurfaceMap(rgb=rgb, night=None, source="test marker", licence="none")


@pytest.mark.parametrize(("name", "lon", "lat", "date"), [
    ("Mars", 226.2, 18.65, "2026-06-01"),   # Olympus Mons
    ("Moon", 348.8, -43.3, "2026-12-24"),   # Tycho, from the Earth's centre near full moon
    ("Jupiter", 272.0, -22.0, "2026-12-16"),  # on the map: drifted 148° east (System III) by the date
])
def test_a_marker_lands_where_the_iau_model_puts_it(gl: Any, name: str, lon: float, lat: float,
                                                    date: str) -> None:
    """A dark marker at (λ east, φ) on an otherwise grey map: its centroid in the image lies where numpy puts
    the point with the IAU rotation at the time its light left (within 1.5 px; a mirrored or shifted
    longitude misses by tens of pixels)."""
    jd0 = _jd(date)
    w = _world(jd0)
    i = _row(name)
    body = BODY_KM[name]
    if name == "Mars":
        # from 4 radii above the sub-solar side, at the hour that puts the marker near local noon
        best = min((jd0 + h / 24.0 for h in range(25)), key=lambda jd: -float(
            _surface_dir(name, lon, lat, jd) @ _unit(_world(jd)[0] - _world(jd)[i])))
        jd = best
        w = _world(jd)
        look_dir = _unit(_surface_dir(name, lon - 25.0, lat - 10.0, jd) + 0.3 * _unit(w[0] - w[i]))
        cam = w[i] + look_dir * 4.0 * body[0] / KM_PER_PC
        tau = 0.0
        fov = 40.0
    else:
        jd = jd0
        cam = w[_row("Earth")]
        tau = float(np.linalg.norm(w[i] - cam)) * KM_PER_PC / C_KM_S / 86400.0
        fov = 0.75 if name == "Moon" else 0.02
    maps = {name: _marker_map(lon, lat)}
    # the body at the retarded time, as the renderer's scene puts it
    from spacesim.solar.scene import solar_system

    st = solar_system(cam, jd)
    centre = st.position_pc[i]
    shot = _shoot(cam, centre, jd, fov, surface=maps)
    axes = _iau_axes(name, jd - tau)
    a, b = body
    # Jupiter's map holds its features where they were at the map's epoch: they have drifted east since
    drift = 0.0
    if name == "Jupiter":
        from spacesim.solar.surfaces import JUPITER_MAP_EPOCH, grs_longitude

        drift = grs_longitude(JUPITER_MAP_EPOCH)[1] - grs_longitude(jd - tau)[1]  # System III is west-positive
    ln, lt = math.radians(lon + drift), math.radians(lat)
    # the planetocentric direction on the ellipsoid: the point at that direction on its surface
    u = axes.T @ np.array([math.cos(lt) * math.cos(ln), math.cos(lt) * math.sin(ln), math.sin(lt)])
    z = float(u @ axes[2])
    r = 1.0 / math.sqrt((1.0 - z * z) / (a * a) + z * z / (b * b))
    spot = centre + u * r / KM_PER_PC
    assert float(_unit(cam - spot) @ u) > 0.3, "the marker faces the camera"
    x, y = shot.pixel(spot)
    lum = _lum(shot.img)
    cx, cy = shot.pixel(centre)
    ys, xs = np.mgrid[0:lum.shape[0], 0:lum.shape[1]]
    near = np.hypot(xs - x, ys - y) < 25
    ref = np.median(lum[near])
    dark = near & (lum < 0.5 * ref)
    assert dark.sum() > 10, (name, dark.sum())
    bx, by = xs[dark].mean(), ys[dark].mean()
    assert math.hypot(bx - x, by - y) < 1.5, (name, bx, by, x, y, cx, cy)


BODY_KM = {"Mars": (3396.19, 3376.20), "Moon": (1737.4, 1737.4), "Jupiter": (71492.0, 66854.0)}


def _unit(v: np.ndarray) -> np.ndarray:
    return np.asarray(v, dtype=np.float64) / float(np.linalg.norm(v))


def _surface_dir(name: str, lon: float, lat: float, jd: float) -> np.ndarray:
    axes = _iau_axes(name, jd)
    ln, lt = math.radians(lon), math.radians(lat)
    return axes.T @ np.array([math.cos(lt) * math.cos(ln), math.cos(lt) * math.sin(ln), math.sin(lt)])


# -- the phase: the lit fraction and the terminator's orientation ------------------------------------------
@pytest.mark.parametrize(("name", "date", "fov"), [("Moon", "2026-12-20T06:00:00Z", 0.75),
                                                   ("Moon", "2026-12-27T12:00:00Z", 0.75),
                                                   ("Mercury", "2026-10-10T00:00:00Z", 0.004)])
def test_the_lit_fraction_and_the_terminator_follow_the_sun(gl: Any, name: str, date: str, fov: float) -> None:
    """From the Earth's centre (airless bodies: an atmosphere's limb glow lights more than the sunlit
    crescent): the share of the disc that is lit equals astronomy-engine's illuminated fraction within
    0.02, and the lit side's centroid lies at the bright limb's position angle (from the
    Sun's and the body's RA/Dec, spherical trigonometry) within 3°."""
    import astronomy as ae

    jd = _jd(date)
    w = _world(jd)
    cam = w[_row("Earth")]
    from spacesim.solar.scene import solar_system

    st = solar_system(cam, jd)
    i = _row(name)
    shot = _shoot(cam, st.position_pc[i], jd, fov, size=(480, 480))
    t = ae.Time.FromTerrestrialTime(jd - J2000)
    k = ae.Illumination(getattr(ae.Body, name), t).phase_fraction
    lum = _lum(shot.img)
    rho = math.tan(math.asin(float(st.radius_pc[i] / st.distance_pc[i]))) * shot.ppr
    cx, cy = shot.pixel(st.position_pc[i])
    ys, xs = np.mgrid[0:lum.shape[0], 0:lum.shape[1]]
    on = np.hypot(xs - cx, ys - cy) < rho + 0.5
    lit = on & (lum > 12)
    assert lit.sum() / (math.pi * rho * rho) == pytest.approx(k, abs=0.02)
    # the bright limb's position angle, east of north (Meeus, Astronomical Algorithms, eq. 48.5)
    sun = ae.Equator(ae.Body.Sun, t, ae.Observer(0, 0, 0), False, True)
    body = ae.Equator(getattr(ae.Body, name), t, ae.Observer(0, 0, 0), False, True)
    a0, d0 = math.radians(sun.ra * 15), math.radians(sun.dec)
    a, d = math.radians(body.ra * 15), math.radians(body.dec)
    chi = math.atan2(math.cos(d0) * math.sin(a0 - a),
                     math.sin(d0) * math.cos(d) - math.cos(d0) * math.sin(d) * math.cos(a0 - a))
    # on the image (north up, east left) a position angle χ points along (−sin χ, −cos χ)
    mx, my = xs[lit].mean() - cx, ys[lit].mean() - cy
    seen = math.atan2(-mx, -my)
    assert abs(math.degrees(math.remainder(seen - chi, 2 * math.pi))) < 3.0


# -- Saturn's rings ----------------------------------------------------------------------------------------
def _meeus_ring_b(jd: float) -> float:
    """Saturn's ring opening B seen from the Earth (degrees, Meeus, Astronomical Algorithms ch. 45: the ring
    plane's inclination and node on the ecliptic of date), Saturn's geocentric ecliptic place from
    astronomy-engine."""
    import astronomy as ae

    t_c = (jd - J2000) / 36525.0
    inc = math.radians(28.075216 - 0.012998 * t_c + 0.000004 * t_c * t_c)
    node = math.radians(169.508470 + 1.394681 * t_c + 0.000412 * t_c * t_c)
    ecl = ae.Ecliptic(ae.GeoVector(ae.Body.Saturn, ae.Time.FromTerrestrialTime(jd - J2000), True))
    lam, beta = math.radians(ecl.elon), math.radians(ecl.elat)
    return math.degrees(math.asin(math.sin(inc) * math.cos(beta) * math.sin(lam - node)
                                  - math.cos(inc) * math.sin(beta)))


def _saturn_from_earth(date: str, size: tuple[int, int] = (640, 480)) -> tuple[Shot, Any, float]:
    from spacesim.solar.scene import solar_system

    jd = _jd(date)
    cam = _world(jd)[_row("Earth")]
    st = solar_system(cam, jd)
    i = _row("Saturn")
    fov = math.degrees(2.0 * 2.6 * float(st.radius_pc[i] / st.distance_pc[i])) * size[1] / size[0] * 1.5
    return _shoot(cam, st.position_pc[i], jd, fov, size=size), st, jd


def test_saturns_rings_open_as_the_pole_geometry_says_wide_open(gl: Any) -> None:
    """2017-10-16, the rings near their widest from the Earth: the outer edge's ellipse measured along its
    axes (the farthest ring light from the centre, and across it) gives sin B = b/a of Meeus's B within
    0.5°; the ansae lie across the projected pole."""
    shot, st, jd = _saturn_from_earth("2017-10-16")
    b_true = _meeus_ring_b(jd)
    assert 26.0 < abs(b_true) < 27.5
    lum = _lum(shot.img)
    i = _row("Saturn")
    cx, cy = shot.pixel(st.position_pc[i])
    pole_px = np.subtract(shot.pixel(st.position_pc[i] + st.pole[i] * st.radius_pc[i]), (cx, cy))
    vx, vy = pole_px / np.hypot(*pole_px)
    a = _outer_edge(lum, cx, cy, vy, -vx)
    b = _outer_edge(lum, cx, cy, vx, vy)
    assert math.degrees(math.asin(b / a)) == pytest.approx(abs(b_true), abs=0.5)
    # the ring's extent along the pole's projection and across it is its ellipse's: no longer axis elsewhere
    diag = _outer_edge(lum, cx, cy, (vx - vy) / math.sqrt(2), (vy + vx) / math.sqrt(2))
    assert b < diag < a


def _outer_edge(lum: np.ndarray, cx: float, cy: float, ux: float, uy: float) -> float:
    """The mean distance from (cx, cy) of the outermost sharp fall of light (a ring's outer edge, not a
    smooth glare) along ±(ux, uy): where the profile drops by a third of the disc centre's light within
    two pixels, half way down."""
    s = np.arange(0.0, 0.5 * min(lum.shape) * 1.4, 0.25)
    ref = float(lum[round(cy), round(cx)])
    found = []
    for sign in (1.0, -1.0):
        x, y = cx + sign * s * ux, cy + sign * s * uy
        ok = (x >= 0) & (x <= lum.shape[1] - 1) & (y >= 0) & (y <= lum.shape[0] - 1)
        prof = _bilinear(lum, x[ok], y[ok])
        drop = prof[:-8] - prof[8:]
        k = np.nonzero(drop > ref / 3.0)[0]
        assert k.size, "no edge"
        j = int(k.max())
        found.append(float(s[j] + 1.0))
    return float(np.mean(found))


def _bilinear(img: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, img.shape[1] - 1), np.minimum(y0 + 1, img.shape[0] - 1)
    fx, fy = x - x0, y - y0
    return (img[y0, x0] * (1 - fx) * (1 - fy) + img[y0, x1] * fx * (1 - fy) + img[y1, x0] * (1 - fx) * fy
            + img[y1, x1] * fx * fy)


def test_saturns_rings_near_edge_on(gl: Any) -> None:
    """2025-03-23, the Earth in the ring plane: the rings are a line through the globe; the ring light beyond
    the globe (above the glare's level at its distance) lies along the line across the projected pole, within
    a pixel and the rings' half-thickness at B = 0.5°, and reaches the rings' outer radius."""
    shot, st, jd = _saturn_from_earth("2025-03-23T12:00:00Z")
    assert abs(_meeus_ring_b(jd)) < 0.3
    lum = _lum(shot.img)
    i = _row("Saturn")
    cx, cy = shot.pixel(st.position_pc[i])
    rho = math.tan(math.asin(float(st.radius_pc[i] / st.distance_pc[i]))) * shot.ppr
    ys, xs = np.mgrid[0:lum.shape[0], 0:lum.shape[1]]
    rr = np.hypot(xs - cx, ys - cy)
    pole_px = np.subtract(shot.pixel(st.position_pc[i] + st.pole[i] * st.radius_pc[i]), (cx, cy))
    vx, vy = pole_px / np.hypot(*pole_px)
    across = (xs - cx) * vx + (ys - cy) * vy
    outside = (rr > 1.1 * rho) & (rr < 2.4 * rho)
    # the ring's light above the globe's glare, which is the same all round at one distance
    rbin = np.round(rr).astype(int)
    glare = np.zeros(rbin.max() + 1)
    for r_ in range(int(1.1 * rho), int(2.4 * rho) + 1):
        glare[r_] = np.median(lum[rbin == r_])
    ring = outside & (lum - glare[rbin] > 4)
    for j, name in enumerate(BODIES):  # Saturn's moons lie near the ring plane too: leave them out
        if name != "Saturn" and abs(float(st.distance_pc[j] / st.distance_pc[i]) - 1.0) < 0.01:
            mx, my = shot.pixel(st.position_pc[j])
            ring &= np.hypot(xs - mx, ys - my) > 5
    assert ring.sum() > 20
    assert (np.abs(across[ring]) <= 1.0 + rr[ring] * math.sin(math.radians(0.5))).all()
    assert rr[ring].max() > 2.1 * rho  # out to the A ring


def test_the_rings_outer_edge_covers_its_pixels_in_part(gl: Any) -> None:
    """Saturn's rings face-on from their sunlit side, their profile made one opaque, uniformly bright band: a
    pixel the outer edge's circle crosses shows the ring in proportion to its share inside the circle
    (numpy, 16 × 16 samples a pixel), not all or nothing as a single ray a pixel would (stair steps)."""
    from spacesim.gpu.mipmaps import mipmapped_texture
    from spacesim.solar.scene import solar_system

    jd = _jd("2019-06-01")
    w = _world(jd)
    i = _row("Saturn")
    st0 = solar_system(w[i], jd)
    pole = st0.pole[i] * math.copysign(1.0, float(st0.pole[i] @ st0.sun_direction[i]))  # the sunlit face
    cam = w[i] + pole * 6.3e5 / KM_PER_PC
    inner, outer = 1.24, 2.33  # radii

    def band(layer: Any) -> None:
        texels = np.zeros((1, 256, 2), dtype=np.float32)
        texels[..., 0], texels[..., 1] = 0.01, 1.0  # transmission (tau 4.6: opaque), relative reflectance
        layer.ring_textures["Saturn"] = (layer.own(mipmapped_texture(layer.ctx, texels, repeat_x=False)),
                                         inner, outer, (0.6, 0.5, 0.4))

    shot = _shoot(cam, w[i], jd, 30.0, prepare=band)
    lum = _lum(shot.img)
    st = solar_system(cam, jd)
    cx, cy = shot.pixel(st.position_pc[i])
    r_img = shot.ppr * outer * 60268.0 / float(np.linalg.norm(st.position_pc[i] - cam) * KM_PER_PC)
    assert 130.0 < r_img < 170.0
    h, wd = lum.shape
    ys, xs = np.mgrid[0:h, 0:wd].astype(np.float64)
    sub = (np.arange(16) + 0.5) / 16.0 - 0.5
    cover = np.zeros_like(lum)
    for dy in sub:
        for dx in sub:
            cover += np.hypot(xs + dx - cx, ys + dy - cy) <= r_img
    cover /= sub.size**2
    # the half facing the Sun: the globe's shadow falls on the other one
    sx, sy = np.subtract(shot.pixel(st.position_pc[i] + st0.sun_direction[i] * 1e-3), (cx, cy))
    sunward = (xs - cx) * sx + (ys - cy) * sy > 0.3 * np.hypot(sx, sy) * np.hypot(xs - cx, ys - cy)
    rr = np.hypot(xs - cx, ys - cy)
    near = sunward & (np.abs(rr - r_img) < 3.0)
    lit = float(np.median(lum[near & (cover == 1.0)]))
    dark = float(np.median(lum[near & (cover == 0.0)]))
    assert lit > dark + 60.0
    part = near & (cover > 0.2) & (cover < 0.8)
    assert part.sum() > 100
    v = (lum[part] - dark) / (lit - dark)
    # in between, and the more of a pixel inside, the brighter
    assert float(np.mean((v > 0.05) & (v < 0.95))) > 0.9
    from scipy.stats import spearmanr
    assert spearmanr(cover[part], v).statistic > 0.8


# -- shadows and eclipses ----------------------------------------------------------------------------------
def _ellipsoid_hit(origin: np.ndarray, direction: np.ndarray, centre: np.ndarray, pole: np.ndarray, a: float,
                   b: float) -> np.ndarray | None:
    """The first point where the ray meets the ellipsoid (equatorial radius a, polar b along ``pole``)."""
    k = a / b - 1.0
    o = origin - centre
    os_ = (o + k * (o @ pole) * pole) / a
    ds = direction + k * (direction @ pole) * pole
    qa, qb, qc = ds @ ds, 2.0 * (os_ @ ds), os_ @ os_ - 1.0
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0:
        return None
    t = (-qb - math.sqrt(disc)) / (2.0 * qa) * a
    return origin + t * direction if t > 0.0 else None


def test_a_moons_shadow_on_jupiter_lies_on_the_sun_moon_line(gl: Any) -> None:
    """2026-12-11 22:00 UTC from the Earth: Io's and Europa's shadows on Jupiter. Each umbra's centroid in the
    image lies within a pixel (460 km) of the point where the line from the Sun through the moon's centre
    meets the oblate globe (numpy), and is black (the umbra) while the disc around it is lit."""
    from spacesim.solar.scene import solar_system

    jd = _jd("2026-12-11T22:00:00Z")
    cam = _world(jd)[_row("Earth")]
    st = solar_system(cam, jd)
    j = _row("Jupiter")
    shot = _shoot(cam, st.position_pc[j], jd, 0.016, size=(640, 400))
    lum = _lum(shot.img)
    ys, xs = np.mgrid[0:lum.shape[0], 0:lum.shape[1]]
    found = 0
    for moon in ("Io", "Europa"):
        k = _row(moon)
        a, b = 71492.0 / KM_PER_PC, 66854.0 / KM_PER_PC
        hit = _ellipsoid_hit(st.position_pc[k], -st.sun_direction[k], st.position_pc[j], st.pole[j], a, b)
        assert hit is not None, moon
        x, y = shot.pixel(hit)
        near = np.hypot(xs - x, ys - y) < 12
        ref = np.median(lum[np.hypot(xs - x, ys - y) < 30])
        dark = near & (lum < 0.25 * ref)
        assert dark.sum() > 8, moon
        assert lum[dark].min() < 0.05 * ref, moon
        assert math.hypot(xs[dark].mean() - x, ys[dark].mean() - y) < 1.0, moon
        found += 1
    assert found == 2


def _disc_points(shot: Shot, centre: np.ndarray, radius_pc: float) -> tuple[np.ndarray, np.ndarray]:
    """(mask of the pixels whose ray meets the sphere, the surface points they meet, world pc)."""
    h, w = shot.img.shape[:2]
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float64)
    e = np.stack([(xs - w / 2 + 0.5) / shot.ppr, -(ys - h / 2 + 0.5) / shot.ppr, -np.ones_like(xs)], axis=-1)
    d = e @ shot.rot  # eye -> world: the rotation's transpose
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    o = shot.cam - centre
    bq = d @ o
    cq = o @ o - radius_pc**2
    disc = bq * bq - cq
    hit = disc > 0
    t = -bq - np.sqrt(np.where(hit, disc, 0.0))
    return hit, shot.cam + t[..., None] * d


def test_the_moon_in_the_earths_shadow_2025_03_14(gl: Any) -> None:
    """From the Earth's centre, an hour before mid-eclipse (05:58 UTC, partial) and at it (06:58, total): the
    eclipsed Moon is darker and, brightened 300 times, redder (R/B of its disc); at 05:58 the pixels that
    eclipse.py's numpy overlap puts in the umbra are dark, those in its penumbra lit in the order of their
    share of the Sun."""
    from spacesim.solar import eclipse
    from spacesim.solar.scene import solar_system

    m = _row("Moon")
    res = {}
    for t in ("05:58", "06:58"):
        jd = _jd(f"2025-03-14T{t}:00Z")
        cam = _world(jd)[_row("Earth")]
        st = solar_system(cam, jd)
        plain = _shoot(cam, st.position_pc[m], jd, 0.75, size=(400, 400))
        bright = _shoot(cam, st.position_pc[m], jd, 0.75, size=(400, 400), exposure=300.0)
        hit, pts = _disc_points(plain, st.position_pc[m], float(st.radius_pc[m]))
        inner = hit & np.roll(hit, 3, 0) & np.roll(hit, -3, 0) & np.roll(hit, 3, 1) & np.roll(hit, -3, 1)
        res[t] = (plain, bright, inner, pts, st)
    lum0, lum1 = (_lum(res[t][0].img)[res[t][2]].mean() for t in ("05:58", "06:58"))
    assert lum1 < 0.2 * lum0
    red = {}
    for t in ("05:58", "06:58"):
        img = res[t][1].img[res[t][2]]
        red[t] = img[:, 0].sum() / max(img[:, 2].sum(), 1.0)
    assert red["06:58"] > 1.5 * red["05:58"] and red["06:58"] > 2.0
    plain, _, inner, pts, st = res["05:58"]
    km = st.position_pc * KM_PER_PC
    f = eclipse.sun_visible_fraction(pts[inner] * KM_PER_PC, km[0], float(st.radius_pc[0]) * KM_PER_PC,
                                     km[_row("Earth")], 6378.137 * eclipse.DANJON)
    lum = _lum(plain.img)[inner]
    top = np.percentile(lum, 99)
    umbra, lit = f < 1e-3, f > 0.15
    assert umbra.sum() > 1000 and lit.sum() > 1000  # both on the disc at 05:58
    assert lum[lit].min() > 0.2 * top and lum[umbra].max() < 0.07 * top
    # the light follows the visible fraction across the penumbra (rank correlation)
    pen = f > 1e-3
    rank = np.argsort(np.argsort(f[pen])), np.argsort(np.argsort(lum[pen]))
    assert np.corrcoef(*rank)[0, 1] > 0.9


# -- the textures' lifetime, the stars behind a disc, a view from 1 m ------------------------------------------
def test_the_layer_releases_its_textures(gl: Any) -> None:
    """Saturn up close makes its surface and ring textures; releasing the layer releases them."""
    import moderngl

    jd = _jd("2026-12-16")
    w = _world(jd)
    i = _row("Saturn")
    cam = w[i] + _unit(w[0] - w[i]) * 8 * 60268.0 / KM_PER_PC
    from spacesim.app.config import Config
    from spacesim.app.layers import LayerChoice, offscreen_layers
    from spacesim.app.session import SessionOptions, build_session
    from spacesim.render.layer import Frame
    from spacesim.render.marks import MarkToggles
    from spacesim.render.offscreen import HeadlessRenderer
    from spacesim.seed.camera import QuaternionCamera, look_orientation
    from spacesim.sky.stars import procedural_field

    v = w[i] - cam
    cam_ = QuaternionCamera(tuple(float(c) for c in cam), look_orientation(
        math.degrees(math.atan2(v[1], v[0])), math.degrees(math.asin(v[2] / np.linalg.norm(v))), 0.0))
    session = build_session(SessionOptions(stars="procedural", fov=40.0), Config(), field=procedural_field(1, 0))
    with HeadlessRenderer((160, 120), session.settings) as renderer:
        layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(), None, galaxy=False, bodies=jd))
        body = layers.bodies
        assert body is not None
        renderer.render_frame(Frame(cam_, (160, 120), 40.0, 0.0, jd_tt=jd))
        surf = body.surface_textures["Saturn"]
        ring = body.ring_textures["Saturn"]
        assert surf is not None and ring is not None
        made = [surf[0], ring[0]]
        assert all(not isinstance(t.mglo, moderngl.InvalidObject) for t in made)
        body.release()
        assert all(isinstance(t.mglo, moderngl.InvalidObject) for t in made)


def test_no_star_shows_through_a_disc(gl: Any) -> None:
    """The Moon at 0.75° among 200,000 procedural stars and among none: inside its limb the two images are the
    same pixel for pixel (the disc covers the stars; no depth buffer decides it, the drawing order does)."""
    from spacesim.solar.scene import solar_system

    jd = _jd("2026-12-24")
    cam = _world(jd)[_row("Earth")]
    st = solar_system(cam, jd)
    m = _row("Moon")
    dense = _shoot(cam, st.position_pc[m], jd, 0.75, size=(320, 320), stars=200_000)
    empty = _shoot(cam, st.position_pc[m], jd, 0.75, size=(320, 320), stars=0)
    hit, _ = _disc_points(dense, st.position_pc[m], float(st.radius_pc[m]))
    inner = hit & np.roll(hit, 2, 0) & np.roll(hit, -2, 0) & np.roll(hit, 2, 1) & np.roll(hit, -2, 1)
    assert inner.sum() > 20000
    outside = ~hit & ~np.roll(hit, 12, 0) & ~np.roll(hit, -12, 0) & ~np.roll(hit, 12, 1) & ~np.roll(hit, -12, 1)
    assert (np.abs(dense.img - empty.img).max(axis=2)[outside] > 20).sum() > 5  # the stars are there
    assert np.array_equal(dense.img[inner], empty.img[inner])


def test_one_metre_above_the_earth(gl: Any) -> None:
    """One metre above the equator at local noon, looking along the horizon: the ground fills the lower half
    to the horizon's row (its dip, 0.03°, is under a pixel), evenly lit (no holes, no speckle), nothing of it
    above the horizon."""
    jd = _jd("2026-12-16T12:00:00Z")
    w = _world(jd)
    e = _row("Earth")
    from spacesim.solar.scene import solar_system

    st = solar_system(w[e], jd)
    pole = st.pole[e]
    sun = _unit(w[0] - w[e])
    up = _unit(sun - (sun @ pole) * pole)
    cam = w[e] + up * (6378.1366 + 0.001) / KM_PER_PC
    ahead = _unit(np.cross(up, pole))  # west, where no bright body is
    shot = _shoot(cam, cam + ahead, jd, 60.0, size=(320, 240), roll=90.0)  # the ground down
    lum = _lum(shot.img)
    h = lum.shape[0]
    ground, sky = lum[h // 2 + 2:], lum[:h // 2 - 2]
    assert ground.min() > 0.5 * np.median(ground) > 20
    assert np.abs(np.diff(ground, axis=1)).max() < 0.1 * np.median(ground) + 2
    assert sky.max() < 0.1 * np.median(ground)


STELLARIUM = "/usr/share/stellarium/textures/earthmap.png"


def _earth_fixed(erfa: Any, jd: float, earth_pc: np.ndarray) -> Callable[[float, float], np.ndarray]:
    """Unit vectors (world frame) toward east longitude ``lon`` and latitude ``lat`` on the Earth at ``jd``,
    its prime meridian from pyerfa's Earth rotation angle (UT1 taken as TT − 69 s) about the drawn pole."""
    from spacesim.solar.scene import solar_system

    z = solar_system(earth_pc, jd).pole[_row("Earth")]
    era = erfa.era00(jd - 69.0 / 86400.0, 0.0)
    x = np.array([math.cos(era), math.sin(era), 0.0])
    x = _unit(x - (x @ z) * z)
    y = np.cross(z, x)

    def at(lon: float, lat: float) -> np.ndarray:
        ln, lt = math.radians(lon), math.radians(lat)
        return np.asarray(math.cos(lt) * math.cos(ln) * x + math.cos(lt) * math.sin(ln) * y + math.sin(lt) * z)

    return at


def test_stellarium_maps_land_the_right_way_round(gl: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    """With stellarium-data's Earth map: seen from 3 radii over West Africa at the March equinox's noon there,
    the Sahara (25° E 22° N, 5° W 17° N) is bright and tan and the Atlantic west of it (30° W 25° N, 20° W
    30° N) dark and blue — a map mirrored east–west (the Egyptian desert at 30° E), north–south (the
    Atlantic at 5° W 17° S) or turned by 180° (the Pacific) puts ocean where desert is, or desert where
    ocean is. Greenwich
    from the Earth rotation angle (pyerfa), independent of the IAU W the renderer uses."""
    import os

    if not os.path.exists(STELLARIUM):
        pytest.skip("stellarium-data is not installed (apt-get install stellarium-data): no map to check")
    erfa = pytest.importorskip("erfa")
    monkeypatch.delenv("SPACESIM_TEXTURES", raising=False)

    jd = _jd("2026-03-20T11:20:00Z")
    w = _world(jd)
    e = _row("Earth")
    at = _earth_fixed(erfa, jd, w[e])

    r_pc = 6378.1366 / KM_PER_PC
    cam = w[e] + at(0.0, 15.0) * 3.0 * r_pc
    shot = _shoot(cam, w[e], jd, 45.0, size=(320, 320))
    assert shot.layer.surface_textures.get("Earth") is not None and "stellarium" in _source("Earth")

    def patch(lon: float, lat: float) -> np.ndarray:
        px, py = shot.pixel(w[e] + at(lon, lat) * r_pc)
        c, r = round(px), round(py)
        return shot.img[r - 3:r + 4, c - 3:c + 4].reshape(-1, 3).mean(axis=0)

    deserts = [patch(25.0, 22.0), patch(-5.0, 17.0)]  # Libya, Mali
    oceans = [patch(-30.0, 25.0), patch(-20.0, 30.0)]  # the Atlantic west of the Canaries, cloudless
    for d in deserts:
        assert d[0] > d[2] and all(d.mean() > 1.4 * o.mean() for o in oceans)
    for o in oceans:
        assert o[2] > o[0]


def _source(name: str) -> str:
    from spacesim.solar.surfaces import surface_map

    sm = surface_map(name)
    return "" if sm is None else sm.source


def test_the_moon_covers_the_sun_seen_from_its_shadow(gl: Any) -> None:
    """300,000 km behind the Moon on the Sun–Moon line (inside its umbra, 2024-04-08 18:18 UTC), looking at
    the Sun: the Moon (0.33° across its radius) is drawn after the farther Sun (0.27°) and hides its whole
    disc, dark but for its night side; the Sun's glare shows round the Moon's limb."""
    jd = _jd("2024-04-08T18:18:00Z")
    w = _world(jd)
    moon, sun = w[_row("Moon")], w[0]
    cam = moon + _unit(moon - sun) * 3.0e5 / KM_PER_PC
    shot = _shoot(cam, sun, jd, 2.0, size=(320, 320))
    lum = _lum(shot.img)
    cx, cy = shot.pixel(sun)
    ys, xs = np.mgrid[0:lum.shape[0], 0:lum.shape[1]]
    rr = np.hypot(xs - cx, ys - cy)
    sun_px = math.tan(math.asin(695700.0 / (float(np.linalg.norm(sun - cam)) * KM_PER_PC))) * shot.ppr
    moon_px = math.tan(math.asin(1737.4 / 3.0e5)) * shot.ppr
    assert moon_px > sun_px + 5
    assert lum[rr < moon_px - 2].max() < 10  # the Sun's disc hidden
    assert np.median(lum[(rr > moon_px + 3) & (rr < moon_px + 8)]) > 60  # its glare round the limb


def test_the_moons_shadow_on_the_earth(gl: Any) -> None:
    """The total solar eclipse of 2024-04-08 at 18:18 UTC, seen from 60,000 km on the sunward side: the
    umbra's dark spot on the Earth lies within 2 px (at 45 km a pixel) of where the Sun–Moon line meets the
    globe (numpy), the day side around it lit."""
    from spacesim.solar.scene import solar_system

    jd = _jd("2024-04-08T18:18:00Z")
    w = _world(jd)
    e, m = _row("Earth"), _row("Moon")
    cam = w[e] + _unit(w[0] - w[e]) * 6.0e4 / KM_PER_PC
    st = solar_system(cam, jd)
    shot = _shoot(cam, st.position_pc[e], jd, 14.0, size=(400, 400))
    hit = _ellipsoid_hit(st.position_pc[m], -st.sun_direction[m], st.position_pc[e], st.pole[e],
                         6378.1366 / KM_PER_PC, 6356.7519 / KM_PER_PC)
    assert hit is not None
    x, y = shot.pixel(hit)
    lum = _lum(shot.img)
    ys, xs = np.mgrid[0:lum.shape[0], 0:lum.shape[1]]
    ref = np.median(lum[np.hypot(xs - x, ys - y) < 40])
    dark = (np.hypot(xs - x, ys - y) < 15) & (lum < 0.2 * ref)
    assert ref > 40 and dark.sum() >= 3
    assert math.hypot(xs[dark].mean() - x, ys[dark].mean() - y) < 2.0


def test_saturns_globe_and_rings_shadow_each_other(gl: Any) -> None:
    """Saturn from 1.5 million km, 50° from the Sun (2019-06-01, the Sun 24° above the rings' north face).
    From 20° above the rings: points of the B ring (105,000 km) whose ray to the Sun meets the globe (numpy)
    are dark, those beside them at the same radius lit. From 25° below them: points of the sunlit southern
    hemisphere whose ray to the Sun crosses the B ring are darker than those whose ray misses the rings
    (each point seen directly, not through the rings)."""
    from spacesim.solar.scene import solar_system

    jd = _jd("2019-06-01")
    w = _world(jd)
    i = _row("Saturn")
    st0 = solar_system(w[i], jd)
    sun0, pole0 = st0.sun_direction[i], st0.pole[i]
    side0 = _unit(np.cross(pole0, sun0))
    up0 = np.cross(sun0, side0)
    a, b = 60268.0 / KM_PER_PC, 54364.0 / KM_PER_PC

    def view(elevation: float) -> tuple[Shot, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        ph, el = math.radians(50.0), math.radians(elevation)
        d = math.cos(el) * (math.cos(ph) * sun0 + math.sin(ph) * side0) + math.sin(el) * up0
        cam = w[i] + d * 1.5e6 / KM_PER_PC
        st = solar_system(cam, jd)
        return _shoot(cam, st.position_pc[i], jd, 14.0, size=(960, 600)), cam, st.position_pc[i], st.pole[i], \
            st.sun_direction[i]

    def blocked_by_globe(p: np.ndarray, d: np.ndarray, c: np.ndarray, z: np.ndarray) -> bool:
        return _ellipsoid_hit(p + d * 1e-6 * a, d, c, z, a, b) is not None

    def crosses_rings(p: np.ndarray, d: np.ndarray, c: np.ndarray, z: np.ndarray, lo: float, hi: float) -> bool:
        t = -float((p - c) @ z) / float(d @ z)
        return t > 0 and lo <= float(np.linalg.norm(p + t * d - c)) / a <= hi

    def sample(shot: Shot, p: np.ndarray) -> float:
        x, y = shot.pixel(p)
        return float(_lum(shot.img)[round(y) - 1:round(y) + 2, round(x) - 1:round(x) + 2].mean())

    shot, cam, c, z, s = view(20.0)
    e1 = _unit(np.cross(z, s))
    e2 = np.cross(z, e1)
    shade, sunlit = [], []
    for phi in np.radians(np.arange(0.0, 360.0, 2.0)):
        q = c + 105000.0 / KM_PER_PC * (math.cos(phi) * e1 + math.sin(phi) * e2)
        if blocked_by_globe(q, _unit(cam - q), c, z):
            continue  # behind the globe
        (shade if blocked_by_globe(q, s, c, z) else sunlit).append(sample(shot, q))
    assert len(shade) >= 5 and len(sunlit) >= 20
    assert max(shade) < 0.2 * float(np.median(sunlit))
    shot, cam, c, z, s = view(-25.0)
    under, clear = [], []
    for lat in np.radians(np.arange(-60.0, 61.0, 5.0)):
        for lon in np.radians(np.arange(0.0, 360.0, 5.0)):
            u = math.cos(lat) * (math.cos(lon) * e1 + math.sin(lon) * e2) + math.sin(lat) * z
            r = 1.0 / math.sqrt((1.0 - (u @ z) ** 2) / a**2 + (u @ z) ** 2 / b**2)
            p = c + u * r
            n = _unit((p - c) - (1.0 - a * a / (b * b)) * ((p - c) @ z) * z)
            to_cam = _unit(cam - p)
            if n @ s < 0.3 or n @ to_cam < 0.3 or crosses_rings(p, to_cam, c, z, 1.1, 2.35):
                continue  # unlit, near the limb, or seen through the rings
            if crosses_rings(p, s, c, z, 1.6, 1.9):
                under.append(sample(shot, p))
            elif not crosses_rings(p, s, c, z, 1.1, 2.35):
                clear.append(sample(shot, p))
    assert len(under) >= 5 and len(clear) >= 20
    assert float(np.median(under)) < 0.5 * float(np.median(clear))


def _uniform_map(value: float = 0.5) -> Any:
    from spacesim.solar.surfaces import SurfaceMap

    return SurfaceMap(rgb=np.full((64, 128, 3), value, dtype=np.float32), night=None, source="test", licence="none")


@pytest.mark.parametrize(("name", "date", "fov", "flat"), [("Moon", "2026-12-24T02:00:00Z", 0.75, True),
                                                          ("Jupiter", "2026-12-16", 0.02, False)])
def test_the_full_moon_is_flat_and_jupiter_darkens_to_its_limb(gl: Any, name: str, date: str, fov: float,
                                                               flat: bool) -> None:
    """Near full phase on a uniform map: the airless Moon (lunar-Lambert, McEwen's L(α) near 1) keeps 90 % of
    its centre's light at 0.9 of its radius along the pole, where Lambert would keep 44 % (a Lambert Moon
    fails this); Jupiter darkens toward its limb (Minnaert, k = 1.15: below 80 % of its centre's display
    value there — Lambert's cosine alone would pass this too)."""
    from spacesim.solar.scene import solar_system

    jd = _jd(date)
    cam = _world(jd)[_row("Earth")]
    st = solar_system(cam, jd)
    i = _row(name)
    assert st.phase_deg[i] < 12.0
    shot = _shoot(cam, st.position_pc[i], jd, fov, size=(400, 400), surface={name: _uniform_map()})
    lum = _lum(shot.img)
    cx, cy = shot.pixel(st.position_pc[i])
    rho = math.tan(math.asin(float(st.radius_pc[i] / st.distance_pc[i]))) * shot.ppr
    pole_px = np.subtract(shot.pixel(st.position_pc[i] + st.pole[i] * st.radius_pc[i]), (cx, cy))
    vx, vy = pole_px / np.hypot(*pole_px)  # along the pole: the equatorial flattening does not matter there
    f = 0.9 * rho * (b_over_a := float(st.polar_radius_pc[i] / st.radius_pc[i]))
    ends = [float(_bilinear(lum, np.array([cx + k * f * vx]), np.array([cy + k * f * vy]))[0]) for k in (-1, 1)]
    centre = float(_bilinear(lum, np.array([cx]), np.array([cy]))[0])
    assert b_over_a > 0.9 and centre > 50
    if flat:
        assert min(ends) > 0.9 * centre
    else:
        assert max(ends) < 0.8 * centre


def test_the_earths_night_side_is_dark_but_for_its_lights(gl: Any) -> None:
    """The Earth from 2.5 radii over its night side (a uniform map, one square of city light at 10° E 45° N):
    the light lands within 2 px of where Greenwich from the Earth rotation angle (pyerfa) puts it, warm
    (red above blue), and the rest of the night side (away from the terminator's twilight) is black."""
    erfa = pytest.importorskip("erfa")
    from spacesim.solar.surfaces import SurfaceMap

    h, w_ = 128, 256
    night = np.zeros((h, w_), dtype=np.float32)
    row, col = int((90.0 - 45.0) / 180.0 * h), int(10.0 / 360.0 * w_)
    night[row - 2:row + 2, col - 2:col + 2] = 1.0
    lat_c = 90.0 - 180.0 * row / h  # the square's centre: the corner between its middle cells
    lon_c = 360.0 * col / w_
    maps = {"Earth": SurfaceMap(rgb=np.full((h, w_, 3), 0.5, dtype=np.float32), night=night, source="test",
                                licence="none")}
    jd = _jd("2026-03-20T23:00:00Z")  # local midnight near 15° E
    wp = _world(jd)
    e = _row("Earth")
    at = _earth_fixed(erfa, jd, wp[e])

    r_pc = 6378.1366 / KM_PER_PC
    cam = wp[e] + at(15.0, 30.0) * 2.5 * r_pc
    shot = _shoot(cam, wp[e], jd, 60.0, size=(480, 480), surface=maps)
    assert float(at(lon_c, lat_c) @ _unit(wp[0] - wp[e])) < -0.3  # the square is in the night
    px, py = shot.pixel(wp[e] + at(lon_c, lat_c) * 6367.0 / KM_PER_PC)
    lum = _lum(shot.img)
    ys, xs = np.mgrid[0:lum.shape[0], 0:lum.shape[1]]
    hit, pts = _disc_points(shot, wp[e], 6360.0 / KM_PER_PC)
    with np.errstate(invalid="ignore"):
        dark_side = hit & (((pts - wp[e]) @ _unit(wp[0] - wp[e])) < -0.3 * 6360.0 / KM_PER_PC)
    assert dark_side.sum() > 20000
    lit = dark_side & (lum > 3)
    assert lit.sum() > 4
    assert math.hypot(xs[lit].mean() - px, ys[lit].mean() - py) < 2.0
    assert (np.hypot(xs - px, ys - py)[lit] < 22).all()  # nothing else on the night side shines (the square: ~27 px)
    rgb = shot.img[lit].sum(axis=0)
    assert rgb[0] > rgb[2]


def test_a_disc_filling_the_view_at_half_resolution_matches_the_full(gl: Any) -> None:
    """The Earth's limb from 400 km (the disc fills the view): shaded at half resolution and brought up, the
    image is the full-resolution one to within 2 display levels on average and 40 at the worst pixel (the
    limb's anti-aliased edge), and the layer then owns (and releases) its half-resolution target."""
    import moderngl

    from spacesim.solar.scene import solar_system

    jd = _jd("2026-12-16T12:00:00Z")
    w = _world(jd)
    e = _row("Earth")
    st = solar_system(w[e], jd)
    sun = _unit(w[0] - w[e])
    north = _unit(np.cross(_unit(np.cross(st.pole[e], sun)), sun))
    up = _unit(math.cos(math.radians(-70.0)) * sun + math.sin(math.radians(-70.0)) * north)
    cam = w[e] + up * (6378.1366 + 400.0) / KM_PER_PC
    ahead = _unit(np.cross(up, np.cross(st.pole[e], sun)))
    look = ahead * math.cos(math.radians(15.0)) - up * math.sin(math.radians(15.0))
    images = {}
    for half in (True, False):
        from spacesim.app.config import Config
        from spacesim.app.layers import LayerChoice, offscreen_layers
        from spacesim.app.session import SessionOptions, build_session
        from spacesim.render.layer import Frame
        from spacesim.render.marks import MarkToggles
        from spacesim.render.offscreen import HeadlessRenderer
        from spacesim.seed.camera import QuaternionCamera, look_orientation
        from spacesim.sky.stars import procedural_field

        session = build_session(SessionOptions(stars="procedural", fov=50.0), Config(), field=procedural_field(1, 0))
        camera = QuaternionCamera(tuple(float(c) for c in cam), look_orientation(
            math.degrees(math.atan2(look[1], look[0])), math.degrees(math.asin(look[2])), 0.0))
        with HeadlessRenderer((320, 200), session.settings) as renderer:
            layers = offscreen_layers(session, renderer, LayerChoice.shot(MarkToggles(), None, galaxy=False,
                                                                          bodies=jd))
            body = layers.bodies
            assert body is not None
            body.half_res = half
            images[half] = np.asarray(renderer.render_frame(Frame(camera, (320, 200), 50.0, 0.0, jd_tt=jd)),
                                      dtype=np.float64)[..., :3]
            if half:
                assert body._half is not None
                tex = body._half[1]
                body.release()
                assert isinstance(tex.mglo, moderngl.InvalidObject)
    diff = np.abs(images[True] - images[False])
    assert images[False].mean() > 30
    assert diff.mean() < 2.0 and diff.max() < 40
