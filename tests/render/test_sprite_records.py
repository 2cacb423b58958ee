"""The sprite tone map drawn from what the star pass recorded (transform feedback: each star's clip position and
point size, ``StarRenderer.draw_points``) instead of shading the stars a second time: the same image, bit for
bit, as the renderer that shades them again (``record_sprites = False``) — the catalogue's stars culled (of the
culled ranges only the stars whose direction is in the widened view, drawn by index; or the ranges whole, one
indirect multi-draw or a draw per range, when moving fast: aberration) and not culled, at another date (the
stars' space motion), and with the Milky Way's procedural stars over its diffuse map."""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from spacesim.gpu.objects import release_framebuffer

W, H = 320, 200


@pytest.fixture()
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path / "cache"


@contextmanager
def _renderers(ctx: Any, monkeypatch: pytest.MonkeyPatch, field: Any, **settings: Any) -> Iterator[list[Any]]:
    """Two renderers of ``field`` at ``W × H``: the stars shaded again in the sprite tone map, and recorded."""
    from spacesim.core.vocabulary import RenderSettings
    from spacesim.render.starfield import StarRenderer

    made = []
    try:
        for record in (False, True):
            monkeypatch.setattr(StarRenderer, "record_sprites", record)
            r = StarRenderer(ctx, (W, H), RenderSettings(**settings))
            made.append(r)
            r.set_stars(field)
            assert (r._feedback is not None) == record
        yield made
    finally:
        for r in made:
            r.release()


@contextmanager
def _target(ctx: Any) -> Iterator[Any]:
    rbo = ctx.renderbuffer((W, H), 4)
    fbo = ctx.framebuffer(color_attachments=[rbo])
    try:
        yield fbo
    finally:
        release_framebuffer(ctx, fbo)
        rbo.release()


def _image(r: Any, cam: Any, fbo: Any) -> np.ndarray:
    r.render(cam, fbo)
    return np.frombuffer(fbo.read(components=4), np.uint8).reshape(H, W, 4)


def _counted(monkeypatch: pytest.MonkeyPatch, r: Any) -> list[int]:
    """How many draws the renderer's sprite tone map makes by shading the stars again (its VAOs' renders)."""
    calls = [0]
    for name in ("_sprite_tone_vao", "_sky_sprite_vao"):
        vao = getattr(r, name)

        class Counted:
            def __getattr__(self, attr: str, vao: Any = vao) -> Any:
                return getattr(vao, attr)

            def render(self, *a: Any, vao: Any = vao, **k: Any) -> Any:
                calls[0] += 1
                return vao.render(*a, **k)

            def render_indirect(self, *a: Any, vao: Any = vao, **k: Any) -> Any:
                calls[0] += 1
                return vao.render_indirect(*a, **k)

        monkeypatch.setattr(r, name, Counted())
    return calls


@pytest.mark.gl
def test_recorded_sprites_tone_map_the_same_image(ctx: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    import dataclasses

    from spacesim.seed.camera import QuaternionCamera, look_orientation
    from spacesim.sky.stars import procedural_field

    field = procedural_field(5, n=20_000)
    rng = np.random.default_rng(7)  # space motion (pc/yr, up to ~500 km/s) for the finite stars
    field = dataclasses.replace(field, velocity=rng.normal(0.0, 3e-4, (len(field), 3)).astype(np.float32))
    poses = [((0.0, 0.0, 0.0), (83.8, 1.0, 0.0), 60.0), ((3.0, -2.0, 1.0), (200.0, -30.0, 20.0), 120.0),
             ((0.0, 0.0, 0.0), (266.4, -28.9, 0.0), 10.0)]
    with _renderers(ctx, monkeypatch, field) as (again, recorded), _target(ctx) as fbo:
        shaded = _counted(monkeypatch, recorded)
        lit = 0
        selected = []
        for pos, look, fov in poses:
            cam = QuaternionCamera(pos, look_orientation(*look))
            for multi, culling, velocity in ((True, True, None), (False, True, None), (True, False, None),
                                             (True, True, np.array([0.0, 0.6, -0.5]))):
                images = []
                for r in (again, recorded):
                    r.settings = type(r.settings)(fov_deg=fov)
                    r.multi_draw, r.culling, r.velocity, r.sprite_tone_px = multi, culling, velocity, 0
                    r.epoch_years = 0.0 if multi else 20_000.0  # the stars moved (where the field has motion)
                    images.append(_image(r, cam, fbo))
                    assert r.last_tone == "sprites"
                assert np.array_equal(images[0], images[1]), (pos, look, fov, multi, culling)
                lit += int((images[1][..., :3] > 0).any(axis=2).sum())
                rec = recorded._recorded("stars")
                assert rec is not None
                if culling and velocity is None:
                    selected.append((rec.count, recorded._cull_total))
        assert shaded[0] == 0  # every sprite tone map drew the record, none shaded the stars again
        assert lit > 10_000
        # the selection drew fewer stars than the culled ranges hold (the rest: outside the view, or too faint)
        assert all(n <= total for n, total in selected)
        assert sum(n for n, _ in selected) < 0.7 * sum(t for _, t in selected)
        # negative control: a selection narrower than the image loses the stars at its edges
        from spacesim.render import starfield
        from spacesim.sky.visibility import frustum_planes

        monkeypatch.setattr(starfield, "frustum_planes", lambda a, tx, ty: frustum_planes(a, 0.4 * tx, 0.4 * ty))
        cam = QuaternionCamera((0.0, 0.0, 0.0), look_orientation(83.8, 1.0))
        images = []
        for r in (again, recorded):
            r.settings = type(r.settings)(fov_deg=60.0)
            r.multi_draw, r.culling, r.velocity, r.epoch_years = True, True, None, 0.0
            images.append(_image(r, cam, fbo))
        assert not np.array_equal(images[0], images[1])
        # and one that takes the stars for half a magnitude fainter than the shader does loses the faintest
        monkeypatch.undo()
        recorded._star_mag, recorded._seen_key = recorded._star_mag + 0.5, None  # (the selection is kept per view)
        assert not np.array_equal(images[0], _image(recorded, cam, fbo))
        recorded._star_mag, recorded._seen_key = recorded._star_mag - 0.5, None
        assert np.array_equal(images[0], _image(recorded, cam, fbo))


@pytest.mark.gl
def test_recorded_galaxy_stars_tone_map_the_same_image(ctx: Any, monkeypatch: pytest.MonkeyPatch,
                                                       cache: Path) -> None:
    """The galaxy's procedural stars, drawn by the galaxy's pass through ``draw_points``, are recorded too: the
    diffuse map's tone map draws their sprites from the record, the same image."""
    from spacesim.render.galaxy import GalaxyLayer
    from spacesim.seed.camera import camera_for, look_orientation
    from spacesim.sky.stars import procedural_field

    with _renderers(ctx, monkeypatch, procedural_field(3, n=3000)) as pair, _target(ctx) as fbo:
        layers = [GalaxyLayer(r, fade=False, map_size=(30, 60)) for r in pair]
        try:
            shaded = _counted(monkeypatch, pair[1])
            cam = camera_for("quaternion", (0.0, 0.0, 0.0), look_orientation(266.4, -28.9))
            images = []
            for r, layer in zip(pair, layers, strict=True):
                for _ in range(2):
                    img = _image(r, cam, fbo)
                assert r.last_tone == "diffuse map" and layer.star_count > 0
                images.append(img)
            rec = pair[1]._recorded(layers[1].diffuse_pass, layers[1].star_count)
            assert rec is not None and rec.count == layers[1].star_count
            assert shaded[0] == 0
            assert np.array_equal(images[0], images[1])
            assert images[1][..., :3].mean() > 20.0  # the band is bright here
        finally:
            for layer in layers:
                layer.release()


@pytest.mark.gl
def test_the_selection_is_kept_within_its_slack_and_stays_exact(ctx: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    """A flight's frames — the camera turning and moving a little, the clock running — keep the stars-in-view
    selection while within its slack (no numpy pass every frame) and make it again beyond, every frame the same
    image as the renderer that shades the stars again."""
    import dataclasses

    from spacesim.render.starfield import SELECT_SLACK_PC, SELECT_SLACK_RAD
    from spacesim.seed.camera import QuaternionCamera, look_orientation
    from spacesim.sky.stars import procedural_field

    field = procedural_field(6, n=20_000)
    rng = np.random.default_rng(8)
    field = dataclasses.replace(field, velocity=rng.normal(0.0, 3e-4, (len(field), 3)).astype(np.float32))
    with _renderers(ctx, monkeypatch, field, fov_deg=40.0) as (again, recorded), _target(ctx) as fbo:
        made = []
        turn_deg = np.degrees(SELECT_SLACK_RAD) / 3.0  # three steps to the slack's turn
        step_pc = SELECT_SLACK_PC / 4.0
        for i in range(12):
            cam = QuaternionCamera((step_pc * i, 0.0, -0.5 * step_pc * i), look_orientation(40.0 + turn_deg * i, 10.0))
            images = []
            for r in (again, recorded):
                r.sprite_tone_px = 0
                r.epoch_years = 0.5 * i
                images.append(_image(r, cam, fbo))
            assert np.array_equal(images[0], images[1]), i
            key = recorded._seen_key
            assert key is not None
            if not made or made[-1] is not key:
                made.append(key)
        assert 2 <= len(made) <= 6  # made again now and then, not every frame
