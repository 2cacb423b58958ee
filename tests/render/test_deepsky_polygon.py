"""The fused glow drawn over a polygon round its ellipse: the profile's envelope bounds the profile, and the glow's
light beyond the polygon rounds to nothing on a black sky (computed, and in the frame)."""
from __future__ import annotations

from typing import Any

import numpy as np
import pytest

LUMA = np.array([0.2126, 0.7152, 0.0722])


def _srgb8(c: np.ndarray) -> np.ndarray:
    """The tone map and the sRGB encode in float64, to 8-bit (the standard curves, not the shader's fit)."""
    c = np.maximum(np.asarray(c, dtype=np.float64), 0.0)
    lum = c @ LUMA
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(lum < 1e-3, 1.0 - 0.5 * lum, -np.expm1(-lum) / lum)
    t = np.clip(np.where(lum[..., None] > 0.0, c * scale[..., None], 0.0), 0.0, 1.0)
    s = np.where(t < 0.0031308, 12.92 * t, 1.055 * t ** (1.0 / 2.4) - 0.055)
    return np.round(s * 255.0).astype(np.uint8)


def _params(rng: np.random.Generator, kind: int) -> dict[str, float]:
    return {"bulge": float(rng.uniform(0.0, 0.6)), "arms": float(rng.choice([0.0, 0.35, rng.uniform(0, 1)])),
            "bar": float(rng.choice([0.0, 1.0])), "king_c": float(rng.uniform(0.5, 2.5))}


def test_the_envelope_bounds_the_profile_from_every_radius_on() -> None:
    """``envelope(r)`` is at least the profile (``spacesim.deepsky.light.profile``, the shader's formula) everywhere
    at radius ≥ r, for every kind and random shape parameters, and does not increase with r."""
    from spacesim.deepsky import light as dl
    from spacesim.render.deepsky import envelope

    rng = np.random.default_rng(5)
    r = np.linspace(0.0, 1.0, 401)
    phi = np.linspace(-np.pi, np.pi, 721)
    rr, pp = np.meshgrid(r, phi, indexing="ij")
    x, y = rr * np.cos(pp), rr * np.sin(pp)
    for kind in (dl.DISC, dl.SPHEROID, dl.NEBULA, dl.CLUSTER):
        for _ in range(6):
            p = _params(rng, kind)
            phase = float(rng.uniform(0.0, 2.0 * np.pi))
            prof = dl.profile(kind, x, y, p["bulge"], p["arms"], p["bar"], phase, p["king_c"]).max(axis=1)
            beyond = np.maximum.accumulate(prof[::-1])[::-1]  # the largest at this radius or beyond
            env = envelope(kind, r, **p)
            assert np.all(np.diff(env) <= 1e-12)
            assert np.all(beyond <= env * (1.0 + 1e-9) + 1e-15), (kind, p)
            assert env[0] <= 3.0 * beyond[0] + 1e-12  # a bound, not a blanket


def test_the_light_beyond_the_dark_reach_rounds_to_nothing_on_a_black_sky() -> None:
    """For glows of every kind at a range of brightnesses, the light at every radius from ``dark_reach`` on, each
    channel, tone-mapped over black by the standard curves (and the emission nebula's teal shift at its largest),
    is 0 in 8 bits; and the reach is not needlessly wide: just inside it the envelope's light is at the bound."""
    from spacesim.deepsky import light as dl
    from spacesim.render.deepsky import DARK_LIGHT, dark_reach, envelope

    assert _srgb8(np.full(3, DARK_LIGHT * 1.999)).max() == 0  # the bound itself: under half a level, twice over
    rng = np.random.default_rng(8)
    r = np.linspace(0.0, 1.0, 2001)
    phi = np.linspace(-np.pi, np.pi, 361)
    rr, pp = np.meshgrid(r, phi, indexing="ij")
    x, y = rr * np.cos(pp), rr * np.sin(pp)
    reaches = []
    for kind in (dl.DISC, dl.SPHEROID, dl.NEBULA, dl.CLUSTER):
        for gain in 10.0 ** rng.uniform(-4.0, 0.0, size=5):
            p = _params(rng, kind)
            row = np.zeros(20)
            row[9:12] = gain * rng.uniform(0.3, 1.0, size=3)
            row[12:16] = (kind, p["bulge"], p["arms"], p["bar"])
            row[16], row[17], row[18] = rng.uniform(0.0, 6.0), p["king_c"], rng.uniform(0.5, 3.0)
            reach = dark_reach(row)
            reaches.append(reach)
            prof = dl.profile(kind, x, y, p["bulge"], p["arms"], p["bar"], row[16], p["king_c"]).max(axis=1)
            light = row[9:12][None, :] * (prof * row[18])[:, None]
            if kind == dl.NEBULA:  # the teal centre: a channel up to 1.12 × the luminance
                light = np.maximum(light, 1.12 * (light @ LUMA)[:, None])
            out = light[r >= reach]
            assert _srgb8(out).max() == 0, (kind, gain, reach)
            assert out.max() < DARK_LIGHT
            if 0.0 < reach < 1.0:  # one grid step inside: the bound is reached
                inside = float(np.max(row[9:12])) * row[18] * float(envelope(kind, np.array([reach - 1 / 256]), **p)[0])
                assert inside * (1.12 if kind == dl.NEBULA else 1.0) >= DARK_LIGHT
    assert min(reaches) < 0.9 and max(reaches) > 0.95  # faint ones are cut well inside, bright ones near the edge


@pytest.mark.gl
def test_the_fused_glow_beyond_its_polygon_changes_no_pixel_of_a_black_sky(ctx: Any, hipparcos_field: Any) -> None:
    """M31 at 6° over the stars alone: its fused pass over the polygon round its dark reach against the same pass
    over its whole ellipse (reach 1): the same image where the HDR buffer holds no light, within one level on the
    few pixels of stars beyond the reach."""
    from spacesim.core.vocabulary import RenderSettings
    from spacesim.gpu.objects import release_framebuffer
    from spacesim.render import deepsky as rd
    from spacesim.render.starfield import StarRenderer
    from spacesim.seed.camera import camera_for, look_orientation

    size = (640, 400)
    r = StarRenderer(ctx, size, RenderSettings(fov_deg=6.0))
    r.set_stars(hipparcos_field)
    r.sprite_tone_px = 1
    layer = rd.DeepSkyLayer(r)
    tex = ctx.texture(size, 4)
    fbo = ctx.framebuffer(color_attachments=[tex])
    cam = camera_for("quaternion", (0.0, 0.0, 0.0), look_orientation(10.68, 41.27))

    def frame() -> np.ndarray:
        r.render(cam, fbo)
        assert r.last_tone == "sprites"
        return np.frombuffer(fbo.read(components=4), dtype=np.uint8).reshape(size[1], size[0], 4)[..., :3].astype(int)

    try:
        cut = frame()
        fused = layer._quads[rd.FUSED]
        assert fused.count == 1 and 0.9 < fused.reach < 1.0
        fused.reach = 1.0  # the still camera keeps its quads: the next frame draws the whole ellipse
        whole = frame()
        g = r._guard
        w, h = size
        hdr = np.frombuffer(r._hdr_tex.read(), np.float16).reshape(h + 2 * g, w + 2 * g, 4)[g:g + h, g:g + w, :3]
        empty = ~(hdr > 0).any(axis=2)
        assert (whole > 0).any(axis=2).sum() > 5000
        assert np.array_equal(cut[empty], whole[empty])
        assert np.abs(cut - whole).max() <= 1
        assert (np.abs(cut - whole).max(axis=2) > 0).sum() <= 20
    finally:
        release_framebuffer(ctx, fbo)
        tex.release()
        layer.release()
        r.release()


@pytest.mark.gl
def test_the_fused_glow_without_stars_reads_the_buffer_only_under_the_other_glows(ctx: Any) -> None:
    """M31 from 45 kpc (no catalogue star in the view, M32 and others over its disc): the fused pass drawn without
    the HDR read and again with it over the other glows' boxes is the one pass reading it everywhere, bit for
    bit; and where a star is drawn the split is not taken."""
    from spacesim.core.vocabulary import RenderSettings
    from spacesim.deepsky.catalog import load_catalog
    from spacesim.gpu.objects import release_framebuffer
    from spacesim.render import deepsky as rd
    from spacesim.render.starfield import StarRenderer
    from spacesim.seed.camera import camera_for, look_orientation
    from spacesim.sky.stars import StarField

    cat = load_catalog()
    i = cat.index("M31")
    p = cat.directions()[i] * cat.distance_pc[i]
    size = (480, 300)
    r = StarRenderer(ctx, size, RenderSettings(fov_deg=60.0))
    # one star, near the camera and in the view, or far behind it
    ahead = p * (1.0 - 45.5e3 / np.linalg.norm(p)) + 10.0 * p / np.linalg.norm(p)
    layer = rd.DeepSkyLayer(r)
    tex = ctx.texture(size, 4)
    fbo = ctx.framebuffer(color_attachments=[tex])
    cam = camera_for("quaternion", tuple(p * (1.0 - 45.5e3 / np.linalg.norm(p))), look_orientation(10.68, 41.27))

    def frame(split: bool) -> np.ndarray:
        layer.fused_split = split
        r.render(cam, fbo)
        assert layer._quads[rd.FUSED].count == 1
        return np.frombuffer(fbo.read(components=4), dtype=np.uint8).reshape(size[1], size[0], 4)[..., :3].copy()

    try:
        for where, shown in ((-p, 0), (ahead, 1)):
            r.set_stars(StarField(positions=np.array([where]), at_infinity=np.array([False]),
                                  magnitude=np.array([-3.0], dtype=np.float32),
                                  color=np.ones((1, 3), dtype=np.float32), hip=np.zeros(1, dtype=np.int32),
                                  source="test"))
            split, whole = frame(True), frame(False)
            assert r._drawn_stars == shown
            assert layer._fetch_rects  # other glows meet M31's box: drawn again over theirs
            assert (split > 0).any(axis=2).sum() > 5000
            assert np.array_equal(split, whole)
    finally:
        release_framebuffer(ctx, fbo)
        tex.release()
        layer.release()
        r.release()
