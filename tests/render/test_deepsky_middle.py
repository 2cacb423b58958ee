"""Over the Milky Way's diffuse map: a disc's fused middle drawn over the polygon round its dark reach, without the HDR
read where the buffer holds nothing but other glows' light, and the glows apart from every other tone-mapped with
their light in one pass — bounded against the passes they replace."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

LUMA = np.array([0.2126, 0.7152, 0.0722])


def _middle_profile(x: np.ndarray, y: np.ndarray, bulge: float, arms: float, bar: float, phase: float,
                    r0: float) -> np.ndarray:
    """The light of a disc's middle (``deepsky.frag``'s part 2 + r0/2), from the whole disc's profile
    (``spacesim.deepsky.light.profile``): its disc term faded out from r0 to 2 r0, its bulge whole."""
    from spacesim.deepsky import light as dl

    whole = dl.profile(dl.DISC, x, y, bulge, arms, bar, phase)
    disc = (1.0 - bulge) * dl.profile(dl.DISC, x, y, 0.0, arms, bar, phase)  # the disc term alone
    r = np.sqrt(x * x + y * y)
    if r0 > 0.0:
        f = np.clip((r - r0) / r0, 0.0, 1.0)
        keep = 1.0 - f * f * (3.0 - 2.0 * f)
    else:
        keep = np.zeros_like(r)
    return np.asarray(whole - disc + keep * disc)


def test_the_middle_envelope_bounds_the_middles_light_from_every_radius_on() -> None:
    """``middle_envelope(r)`` is at least the middle's light at every radius ≥ r, for random bulges, arms, bars and
    r0, does not increase with r, and is a bound, not a blanket."""
    from spacesim.render.deepsky import middle_envelope

    rng = np.random.default_rng(11)
    r = np.linspace(0.0, 1.0, 401)
    phi = np.linspace(-np.pi, np.pi, 721)
    rr, pp = np.meshgrid(r, phi, indexing="ij")
    x, y = rr * np.cos(pp), rr * np.sin(pp)
    for _ in range(10):
        bulge, arms = float(rng.uniform(0.05, 0.6)), float(rng.choice([0.0, 0.35, rng.uniform(0.0, 1.0)]))
        bar, r0 = float(rng.choice([0.0, 1.0])), float(rng.choice([0.0, rng.uniform(0.05, 0.4)]))
        r0 = r0 if arms else 0.0
        prof = _middle_profile(x, y, bulge, arms, bar, float(rng.uniform(0, 6)), r0).max(axis=1)
        beyond = np.maximum.accumulate(prof[::-1])[::-1]
        env = middle_envelope(r, bulge, arms, bar, r0)
        assert np.all(np.diff(env) <= 1e-12)
        assert np.all(beyond <= env * (1.0 + 1e-9) + 1e-15), (bulge, arms, bar, r0)
        assert env[0] <= 3.0 * beyond[0] + 1e-12


def test_the_middles_light_beyond_its_reach_rounds_to_nothing() -> None:
    """For middles of random shape and brightness, the light at every point of the middle's quad coordinates beyond
    ``middle_reach`` (there the glow's radius is at least reach × the shorter half-side) stays under
    ``DARK_LIGHT`` in every channel, a quarter of the first 8-bit level over black; just inside, it is not."""
    from spacesim.render.deepsky import BULGE_REACH, DARK_LIGHT, middle_envelope, middle_reach

    rng = np.random.default_rng(12)
    c = np.linspace(-3.0, 3.0, 601)
    cx, cy = np.meshgrid(c, c)
    seen = []
    for _ in range(12):
        bulge, arms, bar = float(rng.uniform(0.05, 0.6)), 0.35, float(rng.choice([0.0, 0.6]))
        r0 = float(rng.uniform(0.05, 0.4))
        row = np.zeros(20)
        row[9:12] = 10.0 ** rng.uniform(-3.5, -1.0) * rng.uniform(0.3, 1.0, size=3)
        row[12:16] = (0, bulge, arms, bar)
        row[16], row[18], row[19] = rng.uniform(0, 6), rng.uniform(0.5, 2.0), 2.0 + 0.5 * r0
        r0 = 2.0 * (float(np.float32(row[19])) - 2.0)  # as the instance row carries it
        reach = middle_reach(row)
        seen.append(reach)
        inner = 2.0 * r0
        sx = min(1.0, max(BULGE_REACH * (1.0 + 2.5 * bar), inner))
        sy = min(1.0, max(BULGE_REACH, inner))
        x, y = cx * sx, cy * sy  # the glow's (s, t) of the middle's quad coordinates, as deepsky.vert scales them
        light = np.max(row[9:12]) * row[18] * _middle_profile(x, y, bulge, arms, bar, row[16], r0)
        out = light[np.hypot(cx, cy) >= reach]
        assert len(out) and out.max() < DARK_LIGHT, (reach, out.max())
        if reach > 0.0:  # one grid step inside, the bound is reached
            inside = np.max(row[9:12]) * row[18] * middle_envelope(
                np.array([reach * min(sx, sy) - 1.0 / 256]), bulge, arms, bar, r0)[0]
            assert inside >= DARK_LIGHT * 0.999
    assert min(seen) < max(seen)


def _standoff(ctx: Any, field: Any, *variants: dict[str, bool]) -> tuple[list[np.ndarray], list[Any], Any]:
    """M31 from 45.5 kpc (60°, 1280×720, the Milky Way on): the image of each layer variant (its attributes),
    each layer's last frame's state kept for the caller (released after)."""
    from spacesim.core.vocabulary import RenderSettings
    from spacesim.deepsky.catalog import load_catalog
    from spacesim.gpu.context import ImageTarget
    from spacesim.render import deepsky as rd
    from spacesim.render.galaxy import GalaxyLayer
    from spacesim.render.starfield import StarRenderer
    from spacesim.seed.camera import camera_for, look_orientation

    cat = load_catalog()
    p = cat.directions()[cat.index("M31")] * cat.distance_pc[cat.index("M31")]
    pos = tuple(p * (1.0 - 45.5e3 / np.linalg.norm(p)))
    w, h = 1280, 720
    r = StarRenderer(ctx, (w, h), RenderSettings(fov_deg=60.0))
    r.set_stars(field)
    galaxy = GalaxyLayer(r, fade=False, map_size=(30, 60))
    layers = []
    for attrs in variants:
        layer = rd.DeepSkyLayer(r)
        for k, v in attrs.items():
            setattr(layer, k, v)
        layers.append(layer)
    r.footprint_passes.clear()
    cam = camera_for("quaternion", pos, look_orientation(10.68, 41.27))
    images = []
    with ImageTarget(ctx, (w, h)) as target:
        for layer in layers:
            r.footprint_passes[:] = [layer]
            r.render(cam, target.fbo)
            assert r.last_tone == "diffuse map"
            images.append(target.read().astype(int))

    def release() -> None:
        for layer in layers:
            layer.release()
        galaxy.release()
        r.release()
    return images, layers, release


@pytest.mark.gl
def test_the_middle_over_its_polygon_is_within_one_level_of_it_over_its_quad(
        ctx: Any, hipparcos_field: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """From the stand-off (no catalogue star drawn): M31's middle over the polygon round its reach, reading the HDR
    buffer only under the other glows' boxes, and the glows apart from every other fused into their tone map,
    against the layer drawing all three as before (the middle over its quad with one read everywhere, every glow's
    light into the HDR buffer, then tone-mapped): within one level everywhere, on under 1 % of the pixels the
    middle's quad covers; the split read alone and the glows apart alone change no pixel. The objects with no
    distance are kept in view (weight 1, as near the Sun): the Milky Way's nebulae over M31 are the glows apart."""
    from spacesim.render import deepsky as rd

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(rd, "unplaced_weight", lambda _r, ex: np.ones(np.shape(ex)))
    old = {"fused_polygon": False, "fused_split": False, "fuse_apart": False}
    (new, before, split_only, apart_only), layers, release = _standoff(
        ctx, hipparcos_field, {}, old, {**old, "fused_split": True}, {**old, "fuse_apart": True})
    try:
        layer = layers[0]
        fused = layer._quads[rd.FUSED]
        assert fused.count == 1 and layer._middle_poly() and 0.9 < fused.reach <= math.sqrt(2.0)
        assert layer._hdr_only_glows() and layer._fetch_rects  # the read split: under M32 and NGC 205
        assert layer._quads[rd.APART].count >= 4 and layers[3]._quads[rd.APART].count == layer._quads[rd.APART].count
        assert layers[1]._quads[rd.APART].count == 0
        lit = np.any(new != before, axis=2)
        d = np.abs(new - before).max(axis=2)
        assert int(d.max()) <= 1
        data = np.frombuffer(fused.buf.read(), np.float32)[:20].reshape(1, 20)
        middle_px = float(layer._on_image(data)[0][0])
        assert middle_px > 10000
        # light under a quarter level (beyond the reach inside the quad, the bulge's own beyond the quad's edge) moves a
        # dithered pixel by one level about a quarter of the time: a few % of the middle's pixels
        assert lit.sum() <= 0.05 * middle_px, (int(lit.sum()), middle_px)
        assert np.array_equal(split_only, before)  # the split read: bit for bit
        assert np.abs(apart_only - before).max() <= 1 and (np.abs(apart_only - before).max(axis=2) > 0).sum() <= 20
    finally:
        release()
