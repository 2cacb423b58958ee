"""The deep-sky objects in the renderer: glows and globular clusters' stars added to a StarRenderer's HDR buffer.

:class:`DeepSkyLayer` is a light layer (``spacesim.render.layer``) and a
:class:`~spacesim.render.starfield.FootprintPass` of the star renderer: after the stars, before the tone map,

1. every glow of :func:`spacesim.deepsky.light.glows` in front of the camera and bright enough to show
   (its peak above ≈ 2/255 of display, where the star sprites are cut too) is one instanced quad
   (``shaders/deepsky.vert``/``deepsky.frag``),
   camera-relative in float64 on the CPU and scaled by its distance (Mpc galaxies and a camera inside a
   disc both stay in float range), at the galaxy layer's photometry: mean radiance × the star model's gain
   at its knee × the solid angle of a reference pixel × exposure · 2^stops (``spacesim.render.galaxy``);
   a glow smaller than a pixel is widened to one with its flux kept;
2. the stars of the globular clusters close enough for their brightest giants to reach the limit, through
   the star renderer's own program (the glow then carries only the share not drawn as points).

The quads are re-computed only when the camera has moved or the exposure changed. The renderer keeps its
sprite tone map: the layer tone-maps its quads' pixels with ``tonemap.frag`` (:meth:`DeepSkyLayer.tone`) —
the full-screen tone map only while cluster stars are drawn.
"""
from __future__ import annotations

import math
from typing import Any

import moderngl
import numpy as np

from spacesim.core.resources import read_text
from spacesim.deepsky import light as dl
from spacesim.deepsky.catalog import DeepSkyCatalog, load_catalog
from spacesim.gpu import state as glstate
from spacesim.gpu.objects import GLOwner, gl_bytes, split_hi_lo
from spacesim.render import starfield as render_mod
from spacesim.render.galaxy import DISPLAY_PER_FLUX, OMEGA_REF
from spacesim.render.layer import Frame, RenderTarget, Stage
from spacesim.render.starfield import StarRenderer
from spacesim.sky import photometry

__all__ = ["DeepSkyLayer"]

_LUM = np.array([0.2126, 0.7152, 0.0722])
_FORMAT = "3f 3f 3f 3f 4f 4f/i"
_ATTRS = ("centre", "major", "minor", "radiance", "shape", "shape2")
#: the brightest member of an old cluster (M_V): its stars are generated once it can reach the limit
_BRIGHTEST_MEMBER = -3.0


class DeepSkyLayer(GLOwner):
    """The deep-sky objects' light for one :class:`StarRenderer` (owns its GL objects)."""

    stage: Stage = "light"

    def __init__(self, renderer: StarRenderer, seed: int = 1, catalog: DeepSkyCatalog | None = None) -> None:
        self._init_owner(renderer.ctx)
        self.renderer = renderer
        self.seed = seed
        self.catalog = catalog if catalog is not None else load_catalog()
        self.glows = _cached_glows(self.catalog)
        frag = read_text("shaders", "deepsky.frag")
        vert = read_text("shaders", "deepsky.vert")
        self._prog = self.own(self.ctx.program(vertex_shader=vert, fragment_shader=frag))
        self._tone_prog = self.own(self.ctx.program(vertex_shader=vert, fragment_shader=read_text(
            "shaders", "tonemap.frag")))
        self._tone_prog["hdr"].value = 0
        if "diffuse_on" in self._tone_prog:
            self._tone_prog["diffuse_on"].value = 0.0
        self._buf: moderngl.Buffer | None = None
        self._vao: moderngl.VertexArray | None = None
        self._tone_vao: moderngl.VertexArray | None = None
        self._count = 0  # glows drawn
        self._cand: np.ndarray | None = None  # the instances bright enough to show, (n, 20) float32
        self._cand_u = np.zeros((0, 3))
        self._cand_reach = np.zeros(0)
        self._rot = np.eye(3)
        self._key: tuple[float, ...] | None = None
        self._gcl = [i for i in range(len(self.catalog)) if self.catalog.kind[i] == "GCl"
                     and math.isfinite(self.catalog.distance_pc[i]) and math.isfinite(self.catalog.king_c[i])]
        self._cluster_cache: dict[int, dl.ClusterStars | None] = {}
        self._star_buf: moderngl.Buffer | None = None
        self._star_vao: moderngl.VertexArray | None = None
        self.star_count = 0
        self._stars_for: tuple[int, ...] = ()
        self._gcl_centre: np.ndarray | None = None
        self._gcl_rt = np.zeros(0)
        renderer.footprint_passes.append(self)

    # -- the Layer interface ---------------------------------------------------------------------------
    def prepare(self, frame: Frame) -> None:
        """Nothing to take: the fov and stops are the star renderer's, prepared for the same frame."""

    def draw(self, frame: Frame, target: RenderTarget) -> None:
        """Add the light of ``frame`` into ``target``, a linear-light buffer (what :meth:`add_light` does)."""
        target.fbo.use()
        with glstate.gl_pass(self.ctx, glstate.DIFFUSE):
            self._draw(frame.camera)

    def release(self) -> None:
        self.release_owned()
        self._buf = self._vao = self._tone_vao = self._star_buf = self._star_vao = None
        if self in self.renderer.footprint_passes:
            self.renderer.footprint_passes.remove(self)

    # -- the FootprintPass of the star renderer --------------------------------------------------------
    def add_light(self, ctx: moderngl.Context, camera: Any, hdr_fbo: moderngl.Framebuffer, settings: Any) -> None:
        hdr_fbo.use()
        self._draw(camera)

    def wants_full_tone(self) -> bool:
        return self.star_count > 0

    def tone(self, ctx: moderngl.Context, guard: int) -> None:
        if self._tone_vao is None or self._count == 0:
            return
        self._tone_prog["guard"].value = int(guard)
        self._set_view(self._tone_prog)
        self._tone_vao.render(moderngl.TRIANGLES, vertices=6, instances=self._count)

    # -- state -----------------------------------------------------------------------------------------
    @property
    def drawn(self) -> int:
        """How many glows the last frame drew."""
        return self._count

    def _stops(self) -> float:
        return self.renderer.frame_stops

    def _gain(self) -> float:
        s = self.renderer.settings
        return float(DISPLAY_PER_FLUX * s.exposure * 2.0 ** self._stops() * OMEGA_REF)

    def _set_view(self, prog: Any) -> None:
        r = self.renderer
        w, h = r.size
        g = r._guard
        bw, bh = w + 2 * g, h + 2 * g
        ty = math.tan(math.radians(r.settings.fov_deg) / 2.0) * bh / h
        prog["tan_half"].value = (ty * bw / bh, ty)
        prog["rot"].write(gl_bytes(np.asarray(self._rot, dtype=np.float64)))

    def _draw(self, camera: Any) -> None:
        self._rot = camera.orientation_matrix()
        pos = np.asarray(camera.position, dtype=np.float64)
        m_lim = photometry.limiting_magnitude(self.renderer.settings, None, self._stops())
        key = (*pos.tolist(), self._stops(), self.renderer.settings.fov_deg, float(self.renderer.size[1]))
        wanted = self._wanted_clusters(pos, m_lim)
        if key != self._key or wanted != self._stars_for:
            self._key = key
            fractions = self._update_stars(pos, m_lim, wanted)
            self._candidates(pos, fractions)
        self._cull()
        self.ctx.enable_only(glstate.STARS.flags)
        assert glstate.STARS.blend_func is not None
        self.ctx.blend_func = glstate.STARS.blend_func
        if self._star_vao is not None and self.star_count:
            self._star_vao.render(moderngl.POINTS, vertices=self.star_count)
        if self._vao is not None and self._count:
            self._set_view(self._prog)
            self._vao.render(moderngl.TRIANGLES, vertices=6, instances=self._count)

    def _candidates(self, pos: np.ndarray, fractions: dict[int, float]) -> None:
        """The glows bright enough to show from ``pos``, camera-relative (re-made when the camera moves)."""
        g = self.glows
        rel = np.where(g.at_infinity[:, None], g.position, g.position - pos)
        d = np.linalg.norm(rel, axis=1)
        u = rel / np.maximum(d, 1e-300)[:, None]
        sprite = ~np.any(g.normal != 0.0, axis=1)
        major, minor = g.major.copy(), g.minor.copy()
        # a sprite faces the camera: its axes re-made perpendicular to the line of sight, lengths kept
        if sprite.any():
            a = major[sprite]
            al = np.linalg.norm(a, axis=1)
            a = a - np.einsum("ij,ij->i", a, u[sprite])[:, None] * u[sprite]
            a_hat = a / np.maximum(np.linalg.norm(a, axis=1), 1e-300)[:, None]
            b_hat = np.cross(u[sprite], a_hat)
            major[sprite] = a_hat * al[:, None]
            minor[sprite] = b_hat * np.linalg.norm(g.minor[sprite], axis=1)[:, None]
        rad = g.radiance * (self._gain() * dl.oblique_factor(g.normal, rel))[:, None]
        if fractions:
            f = np.ones(len(g.index))
            for row, frac in fractions.items():
                f[row] = frac
            rad = rad * f[:, None]
        # widen a glow smaller than a pixel to one pixel, its flux kept
        r = self.renderer
        px = 2.0 * math.tan(math.radians(r.settings.fov_deg) / 2.0) / max(r.size[1], 1)
        a_ang = np.linalg.norm(major, axis=1) / np.maximum(d, 1e-300)
        b_ang = np.linalg.norm(minor, axis=1) / np.maximum(d, 1e-300)
        grow_a = np.maximum(1.0, px / np.maximum(a_ang, 1e-300))
        grow_b = np.maximum(1.0, px / np.maximum(b_ang, 1e-300))
        major *= grow_a[:, None]
        minor *= grow_b[:, None]
        rad = rad / (grow_a * grow_b)[:, None]
        peak = (rad @ _LUM) * g.params[:, 7]
        keep = (peak >= photometry.SPRITE_CUT) & np.isfinite(peak)  # where the stars' sprites end too
        keep &= d > 1e-3 * np.linalg.norm(g.major, axis=1)  # not from the centre itself (no direction)
        n = int(keep.sum())
        s = np.maximum(d[keep], 1e-300)[:, None]
        data = np.empty((n, 20), dtype=np.float32)
        data[:, 0:3] = rel[keep] / s
        data[:, 3:6] = major[keep] / s
        data[:, 6:9] = minor[keep] / s
        data[:, 9:12] = rad[keep]
        data[:, 12:16] = g.params[keep, 0:4]
        data[:, 16] = g.params[keep, 4]
        data[:, 17] = g.params[keep, 5]
        data[:, 18] = g.params[keep, 6]
        data[:, 19] = 0.0
        self._cand = data
        self._cand_u = u[keep]
        # the angle from its centre to the quad's corners (the camera inside: everything)
        ext = np.hypot(a_ang[keep] * grow_a[keep], b_ang[keep] * grow_b[keep])
        self._cand_reach = np.where(ext >= 1.0, math.pi, np.arctan(ext))

    def _cull(self) -> None:
        """Upload the candidates whose quad can reach into the view (the cone around the view's diagonal)."""
        if self._cand is None or len(self._cand) == 0:
            self._count = 0
            return
        r = self.renderer
        w, h = r.size
        g = r._guard
        ty = math.tan(math.radians(r.settings.fov_deg) / 2.0) * (h + 2 * g) / h
        half_diag = math.atan(ty * math.hypot(1.0, (w + 2 * g) / (h + 2 * g)))
        fwd = -np.asarray(self._rot, dtype=np.float64)[2]
        ang = np.arccos(np.clip(self._cand_u @ fwd, -1.0, 1.0))
        data = self._cand[ang <= half_diag + self._cand_reach + 0.01]
        self._count = len(data)
        if self._count == 0:
            return
        raw = data.tobytes()
        if self._buf is None or self._buf.size < len(raw):
            self.drop(self._vao)
            self.drop(self._tone_vao)
            self.drop(self._buf)
            self._vao = self._tone_vao = None
            self._buf = self.own(self.ctx.buffer(reserve=max(len(raw), 2 * len(raw))))
            self._vao = self.own(self.ctx.vertex_array(self._prog, [(self._buf, _FORMAT, *_ATTRS)]))
            # the tone map needs only the geometry (its fragment stage reads the HDR buffer)
            self._tone_vao = self.own(self.ctx.vertex_array(
                self._tone_prog, [(self._buf, "3f 3f 3f 44x/i", "centre", "major", "minor")]))
        self._buf.write(raw)

    def _wanted_clusters(self, pos: np.ndarray, m_lim: float) -> tuple[int, ...]:
        """The globular clusters in view whose brightest members can reach ``m_lim`` from ``pos``."""
        if not self._gcl:
            return ()
        if self._gcl_centre is None:
            cat = self.catalog
            idx = np.array(self._gcl)
            self._gcl_centre = cat.directions()[idx] * cat.distance_pc[idx][:, None]
            self._gcl_rt = cat.distance_pc[idx] * np.radians(cat.rc_arcmin[idx] / 60.0) * 10.0 ** cat.king_c[idx]
        rel = self._gcl_centre - pos
        d = np.linalg.norm(rel, axis=1)
        near = np.maximum(d - self._gcl_rt, 1e-3)
        bright = _BRIGHTEST_MEMBER + 5.0 * np.log10(near) - 5.0 < m_lim
        r = self.renderer
        w, h = r.size
        half_diag = math.atan(math.tan(math.radians(r.settings.fov_deg) / 2.0) * math.hypot(w, h) / h)
        fwd = -np.asarray(self._rot, dtype=np.float64)[2]
        cosang = (rel @ fwd) / np.maximum(d, 1e-300)
        reach = np.arctan(self._gcl_rt / np.maximum(d, 1e-300)) + 0.05
        inside = d <= self._gcl_rt
        seen = inside | (np.arccos(np.clip(cosang, -1.0, 1.0)) <= half_diag + reach)
        return tuple(int(self._gcl[k]) for k in np.flatnonzero(bright & seen))

    def _update_stars(self, pos: np.ndarray, m_lim: float, wanted: tuple[int, ...]) -> dict[int, float]:
        """Generate and upload the stars of the ``wanted`` clusters; the share of each such cluster's light
        left to its glow, by glow row."""
        cat = self.catalog
        fractions: dict[int, float] = {}
        rows = {int(ix): k for k, ix in enumerate(self.glows.index.tolist())}
        sets = []
        for i in wanted:
            if i not in self._cluster_cache:
                self._cluster_cache[i] = dl.cluster_stars(cat, i, seed=self.seed)
            cs = self._cluster_cache[i]
            if cs is None:
                continue
            sets.append(cs)
            if i in rows:
                fractions[rows[i]] = cs.unresolved_fraction(pos, m_lim)
        if wanted != self._stars_for:
            self._stars_for = wanted
            self._upload_stars(sets)
        return fractions

    def _upload_stars(self, sets: list[dl.ClusterStars]) -> None:
        from spacesim.sky.colour import bv_to_rgb, bv_to_temperature

        self.drop(self._star_vao)
        self.drop(self._star_buf)
        self._star_vao = self._star_buf = None
        self.star_count = 0
        sets = [s for s in sets if len(s.abs_mag)]
        if not sets:
            return
        p = np.concatenate([s.positions for s in sets])
        m = np.concatenate([s.abs_mag for s in sets])
        bv = np.concatenate([s.bv for s in sets])
        n = len(m)
        hi, lo = split_hi_lo(p)
        data = np.zeros((n, render_mod.VERTEX_FLOATS), dtype=np.float32)  # the star program's layout
        data[:, 0:3] = hi
        data[:, 3:6] = lo
        data[:, 6] = m
        data[:, 7:10] = bv_to_rgb(bv)
        data[:, 10] = photometry.stellar_radius_pc(m, bv_to_temperature(bv))
        if render_mod.VERTEX_FLOATS > 11:  # the black body's temperature (the Doppler shift's input)
            data[:, 11] = bv_to_temperature(bv)
        self._star_buf = self.own(self.ctx.buffer(data.tobytes()))
        self._star_vao = self.own(self.ctx.vertex_array(
            self.renderer._star_prog, [(self._star_buf, render_mod._VERTEX_FORMAT, *render_mod._ATTRIBUTES)]))
        self.star_count = n


_GLOWS: dict[int, dl.Glows] = {}


def _cached_glows(cat: DeepSkyCatalog) -> dl.Glows:
    """The glows of a catalogue, made once per process."""
    key = id(cat)
    if key not in _GLOWS:
        _GLOWS[key] = dl.glows(cat)
    return _GLOWS[key]
