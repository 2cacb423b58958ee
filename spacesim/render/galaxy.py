"""The galaxy in the renderer: diffuse light and procedural stars added to a StarRenderer's HDR buffer.

:class:`GalaxyLayer` plugs into :attr:`spacesim.render.starfield.StarRenderer.diffuse_passes`: after
the catalogue's stars and before tone mapping it draws

1. the diffuse light of the unresolved stars: a full-screen pass (``shaders/galaxy.frag``) at a sixth
   of the resolution sampling the sky map of :mod:`spacesim.galaxy.light` (cross-faded from the previous
   map over a few frames when a new one was made), then added to the HDR buffer bilinearly upsampled
   (``shaders/galaxy_up.frag``) — the map's own texels span ~20 screen pixels, and the per-pixel
   acos/atan of the full-resolution pass cost llvmpipe ~30 ms at 1280×720;
2. the procedural stars of :mod:`spacesim.galaxy.stars` as an extra star range, through the renderer's
   own star program (its uniforms are set for the frame), with the dust the map found toward each star
   baked into its magnitude (A_V) and colour (E(B−V) = A_V/3.1).

Both are rebuilt only when the camera has moved :func:`galaxy_light.remake_distance` from where they
were made; the map is cached on disk in ``paths.cache_dir()/galaxy`` (a warm start reads it in
milliseconds; a cold one ray-marches for a few seconds).
"""
from __future__ import annotations

import contextlib
import dataclasses
import io
import math
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from spacesim.core import arraycache, paths
from spacesim.core.resources import read_text
from spacesim.galaxy import light as galaxy_light
from spacesim.galaxy import stars as gs
from spacesim.gpu import state as glstate
from spacesim.gpu.objects import GLOwner, gl_bytes, split_hi_lo
from spacesim.render import starfield as render_mod
from spacesim.render.layer import Frame, RenderTarget, Stage
from spacesim.render.starfield import StarRenderer
from spacesim.seed.coords import apparent_magnitude
from spacesim.sky.colour import bv_to_temperature
from spacesim.sky.visibility import frustum_planes

__all__ = ["FADE_FRAMES", "GalaxyLayer", "GalaxyOptions", "load_or_make_map"]

FADE_FRAMES = 12
#: linear display light per unit of flux (m = 0 star = 1) for diffuse light: what the star model draws at its
#: knee (photometry: a core of peak CORE_PEAK at μ = CORE_KNEE holds 2πσ²·CORE_PEAK), so a field of
#: unresolved stars there looks as bright as the same stars drawn as points
DISPLAY_PER_FLUX = 2.0 * math.pi * 0.75**2 * 0.4 * 10.0 ** (0.4 * 4.8)
#: solid angle (sr) of a pixel of the reference view: 60° over 720 rows
OMEGA_REF = (2.0 * math.tan(math.radians(30.0)) / 720.0) ** 2
#: ln of the black-body temperature the diffuse light is Doppler-shifted as (B−V = 0.8, the disc's integrated
#: light; the map holds colours, not spectra)
DIFFUSE_LN_T = math.log(float(bv_to_temperature(0.8)))
#: the diffuse light is rendered at 1/LOW_RES of the HDR buffer's width and height, then upsampled
LOW_RES = 6


def _cache_path(key: str) -> Any:
    return paths.cache_dir() / "galaxy" / f"skymap-{key}.npz"


#: The faintest procedural star drawn as a point (V). The limit deepens with zoom (7.0 at 60°, 8.9 at 20°,
#: 10.1 at 10°, 13 at 1° and below) and the procedural stars grow about 2.8× a magnitude: generating them
#: around the Sun took 11 s to V 9, 43 s to V 10 and minutes beyond on the 2-core development machine, so a
#: planet at 0.1° would wait for millions of them. Fainter than this (a field below about 19° at the default
#: exposure) their light stays in the diffuse map, which conserves it.
MAX_RESOLVED_MAG = 9.0


def load_or_make_map(camera: np.ndarray, m_lim: float, rows: int = galaxy_light.MAP_ROWS,
                     cols: int = galaxy_light.MAP_COLS, use_cache: bool = True) -> galaxy_light.SkyMap:
    """The sky map around ``camera``, from the disk cache when there is one (written atomically)."""
    c = np.asarray(camera, dtype=np.float64)
    key = galaxy_light.cache_key(c, m_lim, rows, cols)
    path = _cache_path(key)
    if not use_cache:
        return galaxy_light.make_sky_map(c, m_lim, rows, cols)
    # another process making the same map: wait for it, then read it
    return arraycache.read_or_make(path, lambda: _read_map(path, c, m_lim),
                                   lambda: _make_map(path, c, m_lim, rows, cols))


def _read_map(path: Any, c: np.ndarray, m_lim: float) -> galaxy_light.SkyMap | None:
    """The map cached at ``path`` (None when there is none or it is unreadable: a corrupt cache is rebuilt)."""
    if path.is_file():
        with contextlib.suppress(OSError, ValueError, KeyError), np.load(path, allow_pickle=False) as z:
            return galaxy_light.SkyMap(c, galaxy_light.map_frame(c), float(m_lim), z["radiance"], z["shells"],
                                       z["extinction"])
    return None


def _make_map(path: Any, c: np.ndarray, m_lim: float, rows: int, cols: int) -> galaxy_light.SkyMap:
    """Ray-march the map and write it to ``path`` (atomically; a cache that cannot be written is skipped)."""
    m = galaxy_light.make_sky_map(c, m_lim, rows, cols)
    with contextlib.suppress(Exception):
        path.parent.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        np.savez(buf, radiance=m.radiance, shells=m.extinction_r, extinction=m.extinction.astype(np.float16))
        with paths.atomic_write(path) as f:
            f.write(buf.getvalue())
    return m


@dataclass(frozen=True)
class GalaxyOptions:
    """How a :class:`GalaxyLayer` makes its sky map and procedural stars (the presets below name the uses).

    >>> GalaxyOptions.video((640, 360)).map_size, GalaxyOptions.still().fade
    ((120, 240), False)
    """

    #: draw the procedural stars as well as the diffuse light
    stars: bool = True
    #: read and write the map and the star cells in ``paths.cache_dir()/galaxy``
    use_cache: bool = True
    #: cross-fade a new map in from the previous one over :data:`FADE_FRAMES` frames
    fade: bool = True
    #: (rows, cols) of the sky map; None: the default for stills (galaxy_light.MAP_ROWS × MAP_COLS)
    map_size: tuple[int, int] | None = None
    #: multiplies galaxy_light.remake_distance (a video may re-make its map less often)
    remake_scale: float = 1.0
    #: make later maps and star sets in a worker thread (the interactive loop: no frame waits for a
    #: ray march; the new map is cross-faded in when ready). Off for shot/replay: deterministic frames.
    background: bool = False

    @classmethod
    def interactive(cls) -> GalaxyOptions:
        """``fly``: later maps made in the background, cross-faded in."""
        return cls(background=True)

    @classmethod
    def still(cls) -> GalaxyOptions:
        """``shot``: one map, no cross-fade."""
        return cls(fade=False)

    @classmethod
    def video(cls, size: tuple[int, int]) -> GalaxyOptions:
        """``replay --out`` and the tour: the camera moves, so the map is sized to the frame (at most the
        stills' 160 × 320) and re-made 3× less often than a still's; new maps are cross-faded in over a
        fixed number of frames, so the frames stay a pure function of the flight."""
        rows = max(40, min(160, size[1] // 3))
        return cls(map_size=(rows, 2 * rows), remake_scale=3.0)


class GalaxyLayer(GLOwner):
    """Diffuse galaxy light and procedural stars for one :class:`StarRenderer` (owns its GL objects).

    ``options`` (default :class:`GalaxyOptions`) say how the map is made; keyword ``changes`` replace
    single fields of it (``GalaxyLayer(r, fade=False, map_size=(40, 80))``)."""

    def __init__(self, renderer: StarRenderer, seed: int = 1, options: GalaxyOptions | None = None,
                 **changes: Any) -> None:
        opts = dataclasses.replace(options if options is not None else GalaxyOptions(), **changes)
        self.options = opts
        self.renderer = renderer
        #: (rows, cols) of the sky map: the default for stills, smaller for videos and quick runs
        self.map_size = opts.map_size if opts.map_size is not None else (galaxy_light.MAP_ROWS,
                                                                           galaxy_light.MAP_COLS)
        self.remake_scale = opts.remake_scale
        self.background = opts.background
        self._pool: Any = None
        self._job: Any = None
        self._init_owner(renderer.ctx)
        self.seed = seed
        self.use_cache = opts.use_cache
        self.fade = opts.fade
        stars = opts.stars
        self._prog = self.own(self.ctx.program(vertex_shader=read_text("shaders", "fullscreen.vert"),
                                                fragment_shader=read_text("shaders", "galaxy.frag")))
        self._vao = self.own(self.ctx.vertex_array(self._prog, []))
        self._prog["sky_a"].value = 1
        self._prog["sky_b"].value = 2
        self._up_prog = self.own(self.ctx.program(vertex_shader=read_text("shaders", "fullscreen.vert"),
                                                   fragment_shader=read_text("shaders", "galaxy_up.frag")))
        self._up_vao = self.own(self.ctx.vertex_array(self._up_prog, []))
        self._up_prog["low"].value = 3
        self._low_tex: moderngl.Texture | None = None
        self._low_fbo: moderngl.Framebuffer | None = None
        self._low_size = (0, 0)
        self._tex_a: moderngl.Texture | None = None
        self._tex_b: moderngl.Texture | None = None
        self._map_a: galaxy_light.SkyMap | None = None
        self._map_b: galaxy_light.SkyMap | None = None
        self._mix_b = 0.0
        self._sky = gs.ProceduralSky(seed, renderer.settings.limiting_mag) if stars else None
        self._star_buf: moderngl.Buffer | None = None
        self._star_vao: moderngl.VertexArray | None = None
        self.star_count = 0  # procedural stars uploaded (those that can reach the limit before a re-make)
        self._star_pos = np.zeros((3, 0))  # their positions (pc, by axis), for the count a view can hold
        self._seen_key: tuple[Any, ...] | None = None
        self._seen = 0
        #: the uploaded stars as their shader reads them (positions (n, 3) pc, magnitude and radius attributes,
        #: float64 of the float32 uploaded), for the renderer's sort of lone sprites (:meth:`sprite_stars`)
        self._sprite_stars: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._updated_serial: Any = None  # the renderer's frame the stars were last updated for
        self.loaded_count = 0  # procedural stars in the loaded cells
        self.maps_made = 0
        #: brightness of the light while a first map made in the background fades in (1: all of it)
        self._fade_in = 1.0
        self._fade_in_next = False
        self._attach()

    # -- the renderer's hook: StarRenderer.diffuse_passes (a DiffusePass) ------------------------------------
    def _attach(self) -> None:
        self.renderer.diffuse_passes.append(self.diffuse_pass)
        hooks = getattr(self.renderer, "diffuse_sprite_stars", None)
        if hooks is not None:
            hooks[self.diffuse_pass] = self.sprite_stars

    def _detach(self) -> None:
        if self.diffuse_pass in self.renderer.diffuse_passes:
            self.renderer.diffuse_passes.remove(self.diffuse_pass)
        getattr(self.renderer, "diffuse_sprites", {}).pop(self.diffuse_pass, None)
        getattr(self.renderer, "diffuse_sprites_seen", {}).pop(self.diffuse_pass, None)
        getattr(self.renderer, "diffuse_sprite_stars", {}).pop(self.diffuse_pass, None)

    def diffuse_pass(self, ctx: moderngl.Context, camera: Any, hdr_fbo: moderngl.Framebuffer, settings: Any) -> None:
        """Called by StarRenderer.render after the stars (their program's uniforms set for this frame)."""
        hdr_fbo.use()
        self._draw_light(camera, camera.orientation_matrix())

    def sprite_stars(self, camera: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The procedural stars this frame's pass draws (updated for ``camera`` now, once a frame of the
        renderer's: the pass then draws these): positions (n, 3, pc), the magnitude and radius attributes the
        star shader reads (absolute magnitude with extinction, radius pc), float64 of the uploaded float32;
        None when none are uploaded."""
        self._update_once(camera.position)
        return self._sprite_stars if self.star_count else None

    def _update_once(self, position: np.ndarray) -> None:
        serial = getattr(self.renderer, "_serial", None)
        if serial is None or serial != self._updated_serial:
            self.update(position)
            self._updated_serial = serial

    # -- the Layer interface (spacesim.render.layer): a light layer, drawn by the star renderer ---------
    #: diffuse light into the star renderer's linear buffer (its diffuse pass), before the tone map
    stage: Stage = "light"

    def prepare(self, frame: Frame) -> None:
        """Nothing to take: the fov and the stops are read from the star renderer the light is added to,
        which is prepared for the same frame."""

    def draw(self, frame: Frame, target: RenderTarget) -> None:
        """Add the light of ``frame`` into ``target``, a linear-light buffer (what :meth:`diffuse_pass` does)."""
        target.fbo.use()
        self._draw_light(frame.camera, frame.rotation())

    def release(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
            self._job = None
        self.release_owned()
        self._tex_a = self._tex_b = None
        self._low_tex = self._low_fbo = None
        self._star_buf = self._star_vao = None
        self._detach()
        if getattr(self.renderer, "diffuse_texture", None) is not None:
            self.renderer.diffuse_texture = None

    # -- state ------------------------------------------------------------------------------------------
    @property
    def sky_map(self) -> galaxy_light.SkyMap | None:
        return self._map_a

    def _stops(self) -> float:
        """The view's exposure state in stops as the star pass last used it (``]``/``[`` and adaptation)."""
        return self.renderer.frame_stops

    def m_lim(self) -> float:
        """The faintest apparent magnitude the star pass draws now (photometry: fov, exposure, stops),
        rounded to 0.25 mag so that the eye's adaptation does not re-make the map every frame, and at most
        :data:`MAX_RESOLVED_MAG`: the procedural stars fainter than that stay in the diffuse light."""
        from spacesim.sky import photometry

        m = photometry.limiting_magnitude(self.renderer.settings, None, self._stops())
        return min(round(m * 4.0) / 4.0, MAX_RESOLVED_MAG)

    def update(self, position: np.ndarray) -> bool:
        """Re-make the map and the procedural stars if the camera moved far enough; True if a new map
        was put in place (in background mode: when a finished one was picked up)."""
        p = np.asarray(position, dtype=np.float64)
        if not np.isfinite(p).all():
            return False
        m_lim = self.m_lim()
        if self._job is not None:
            if not self._job.done():
                return False
            job, self._job = self._job, None
            new, stars = job.result()
            if new.m_lim == m_lim:
                self._install(new, stars)
                if self._fade_in_next:
                    self._fade_in, self._fade_in_next = 0.0, False
                return True
        cur = self._map_a
        if cur is not None and cur.m_lim == m_lim and float(np.linalg.norm(p - cur.camera)) < (
                self.remake_scale * galaxy_light.remake_distance(cur.camera)):
            return False
        cold = cur is None and not (self.use_cache and _cache_path(
            galaxy_light.cache_key(p, m_lim, *self.map_size)).is_file())
        if self.background and (cur is not None or cold):
            # the first map too, when it is not in the cache: the stars show at once and the light fades in
            self._fade_in_next = cur is None
            if self._pool is None:
                from concurrent.futures import ThreadPoolExecutor

                self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="spacesim-galaxy")
            self._job = self._pool.submit(self._make, p.copy(), m_lim)
            return False
        new, stars = self._make(p, m_lim)
        self._install(new, stars)
        return True

    def _make(self, p: np.ndarray, m_lim: float) -> tuple[galaxy_light.SkyMap, gs.CellStars | None]:
        """The map and star set at ``p`` (GL-free: may run in the worker thread)."""
        rows, cols = self.map_size
        first = self.maps_made == 0 and self._map_a is None
        new = load_or_make_map(p, m_lim, rows, cols, use_cache=self.use_cache and first)
        stars = None
        if self._sky is not None:
            self._sky.m_lim = m_lim
            path = paths.cache_dir() / "galaxy" / self._sky.cache_name(p)
            use = self.use_cache and first
            # another process generating the same cells: wait for its file rather than generate them again
            with arraycache.entry_lock(path) if use else contextlib.nullcontext():
                if use:
                    self._sky.load(path)
                stars = self._sky.stars(p)
                if use and not path.is_file():
                    with contextlib.suppress(Exception):
                        self._sky.save(path)
        return new, stars

    def _install(self, new: galaxy_light.SkyMap, stars: gs.CellStars | None) -> None:
        """Upload a made map (and stars) and start the cross-fade from the previous one (GL thread)."""
        cur = self._map_a
        self.maps_made += 1
        tex = self.own(self.ctx.texture(new.radiance.shape[1::-1], 3, new.radiance.astype("f4").tobytes(),
                                         dtype="f4"))
        tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        tex.repeat_x, tex.repeat_y = True, False
        self.drop(self._tex_b)
        # cross-fade only from a map made nearby: after a jump (a still of a flight, a fast leg) the old map
        # would show the galaxy from the wrong place for the fade's first frames
        near = cur is not None and float(np.linalg.norm(new.camera - cur.camera)) <= (
            2.0 * self.remake_scale * galaxy_light.remake_distance(cur.camera))
        if cur is not None and self.fade and near:
            self._tex_b, self._map_b, self._mix_b = self._tex_a, cur, 1.0
        else:
            self.drop(self._tex_a)
            self._tex_b, self._map_b, self._mix_b = None, None, 0.0
        self._tex_a, self._map_a = tex, new
        if stars is not None:
            self._upload_stars(new, stars)

    def _upload_stars(self, sky_map: galaxy_light.SkyMap, stars: gs.CellStars) -> None:
        from spacesim.sky.colour import bv_to_rgb

        self.drop(self._star_vao)
        self.drop(self._star_buf)
        self._star_vao = self._star_buf = None
        self._sprite_stars = None
        a_v = sky_map.extinction_to(stars.positions) if len(stars) else np.zeros(0)
        # upload only the stars that can reach the limit before the set is re-made: seen from anywhere
        # within the remake distance δ of the map's camera (every loaded star is kept in the cells' cache)
        delta = 2.0 * self.remake_scale * galaxy_light.remake_distance(sky_map.camera)
        d = np.linalg.norm(stars.positions - sky_map.camera, axis=1)
        nearest = np.maximum(d - delta, 1e-3)
        keep = apparent_magnitude(stars.abs_mag + a_v, nearest) < sky_map.m_lim
        stars = gs.CellStars(stars.positions[keep], stars.abs_mag[keep], stars.bv[keep], stars.population[keep])
        a_v = a_v[keep]
        n = len(stars)
        self.loaded_count = int(keep.size)
        self.star_count = n
        self._star_pos = np.ascontiguousarray(np.asarray(stars.positions, dtype=np.float64).T)  # (3, n): one GEMM
        self._seen_key = None
        if n == 0:
            return
        hi, lo = split_hi_lo(stars.positions)
        from spacesim.sky.photometry import stellar_radius_pc

        data = np.empty((n, render_mod.VERTEX_FLOATS), dtype=np.float32)
        data[:, 0:3] = hi
        data[:, 3:6] = lo
        data[:, 6] = stars.abs_mag + a_v
        data[:, 7:10] = bv_to_rgb(stars.bv + a_v / 3.1)
        # the star program's vertex layout (starfield._ATTRIBUTES): the star's radius (pc), its temperature (K)
        data[:, 10] = stellar_radius_pc(stars.abs_mag, bv_to_temperature(stars.bv))
        data[:, 11] = bv_to_temperature(stars.bv + a_v / 3.1)  # the black body of its (reddened) colour
        self._star_buf = self.own(self.ctx.buffer(data.tobytes()))
        self._sprite_stars = (data[:, 0:3].astype(np.float64) + data[:, 3:6].astype(np.float64),
                              data[:, 6].astype(np.float64), data[:, 10].astype(np.float64))
        self._star_vao = self.own(self.ctx.vertex_array(
            self.renderer._star_prog, [(self._star_buf, render_mod._VERTEX_FORMAT, *render_mod._ATTRIBUTES)]))

    def stars_in_view(self, camera: Any, rot: np.ndarray) -> int:
        """How many of the procedural stars lie in the renderer's view (:meth:`StarRenderer.view`: the frustum
        widened by the largest sprite's reach, the test the star pass's culling makes): no other star's sprite
        can reach the image. All of them in a relativistic view (its aberration moves them) or without a view."""
        r = self.renderer
        n = self.star_count
        velocity = getattr(r, "velocity", None)
        if n == 0 or not hasattr(r, "view") or (velocity is not None and np.any(np.asarray(velocity) != 0.0)):
            return n
        view = r.view(camera, rot)
        key = (id(self._star_buf), n, view.position.tobytes(), np.asarray(view.rotation).tobytes(),
               view.tan_x, view.tan_y)
        if key != self._seen_key:
            planes = frustum_planes(view.rotation, view.tan_x, view.tan_y)
            d = self._star_pos - np.asarray(view.position, dtype=np.float64).reshape(3, 1)
            self._seen = int(np.count_nonzero((planes @ d >= 0.0).all(axis=0)))
            self._seen_key = key
        return self._seen

    # -- drawing ----------------------------------------------------------------------------------------
    def _set_map(self, suffix: str, m: galaxy_light.SkyMap) -> None:
        f = m.frame
        self._prog[f"axis_{suffix}"].write(f.axis.astype("f4").tobytes())
        self._prog[f"e1_{suffix}"].write(f.e1.astype("f4").tobytes())
        self._prog[f"e2_{suffix}"].write(f.e2.astype("f4").tobytes())
        self._prog[f"warp_{suffix}"].value = (f.alpha, f.s0)

    def _draw_light(self, camera: Any, rot: np.ndarray) -> None:
        """The procedural stars and the diffuse light, with the star uniforms set and additive blending on."""
        self._update_once(camera.position)
        r = self.renderer
        self.ctx.enable_only(glstate.STARS.flags)  # point sizes + additive blending, whoever called us
        assert glstate.STARS.blend_func is not None
        self.ctx.blend_func = glstate.STARS.blend_func
        if self._star_vao is not None:
            draw_points = getattr(r, "draw_points", None)  # the renderer keeps their sprites for its tone map
            if draw_points is not None:
                draw_points(self.diffuse_pass, self._star_vao, self.star_count)
            else:
                self._star_vao.render(moderngl.POINTS, vertices=self.star_count)
        if self._map_a is None or self._tex_a is None:
            return
        w, h = r.size
        guard = r._guard
        bw, bh = w + 2 * guard, h + 2 * guard
        low = (max(1, -(-bw // LOW_RES)), max(1, -(-bh // LOW_RES)))
        if low != self._low_size or self._low_fbo is None:
            self.drop(self._low_fbo)
            self.drop(self._low_tex)
            self._low_tex = self.own(self.ctx.texture(low, 4, dtype="f2"))
            self._low_tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            self._low_tex.repeat_x = self._low_tex.repeat_y = False
            self._low_fbo = self.own(self.ctx.framebuffer(color_attachments=[self._low_tex]))
            self._low_size = low
        ty = math.tan(math.radians(r.settings.fov_deg) / 2.0) * bh / h
        tx = ty * bw / bh
        # a pixel's share of the surface brightness: the solid angle of a pixel of the reference view (60°
        # over 720 rows), so the band keeps its surface brightness as the fov or the window changes
        p = self._prog
        p["cam_to_world"].write(gl_bytes(np.asarray(rot, dtype=np.float64).T))
        if "beta_len" in p:  # the relativistic view: the map sampled at the galaxy-frame direction, shifted
            for name, value in render_mod.relativity_uniforms(getattr(r, "velocity", None)).items():
                p[name].value = value
            p["doppler_lut"].value = render_mod.DOPPLER_UNIT
            p["lut_range"].value = r.doppler_range
            p["diffuse_lnt"].value = DIFFUSE_LN_T
        p["buffer_size"].value = (float(low[0]), float(low[1]))
        p["tan_half"].value = (tx, ty)
        p["gain"].value = float(DISPLAY_PER_FLUX * r.settings.exposure * 2.0 ** self._stops() * OMEGA_REF * self.gain
                                * self._fade_in)
        self._fade_in = min(1.0, self._fade_in + 1.0 / FADE_FRAMES)
        if "face_scale" in p:  # a cube face of a wide projection: surface brightness, no cos³ falloff
            p["face_scale"].value = 1.0 if r.face_scale > 0.0 else 0.0
        self._set_map("a", self._map_a)
        self._tex_a.use(1)
        mix_b = self._mix_b if (self._tex_b is not None and self._map_b is not None) else 0.0
        p["mix_b"].value = mix_b
        if mix_b > 0.0 and self._tex_b is not None and self._map_b is not None:
            self._set_map("b", self._map_b)
            self._tex_b.use(2)
            if getattr(camera, "face", 0) == 0:  # once a frame: a wide projection's faces share one fade step
                self._mix_b = max(0.0, self._mix_b - 1.0 / FADE_FRAMES)
        # 1. the diffuse light at 1/LOW_RES of the resolution (it is smooth over many pixels) ...
        hdr = self.ctx.fbo
        assert self._low_fbo is not None and self._low_tex is not None
        self._low_fbo.use()
        self.ctx.enable_only(glstate.OPAQUE.flags)  # an overwrite (spacesim.gpu.state's pass states)
        self._vao.render(moderngl.TRIANGLES, vertices=3)
        # 2. ... added in the renderer's tone map pass (bilinear, dithered) — or, for a renderer without that,
        # added to the HDR buffer by a full-screen pass of our own
        if hdr is not None:
            hdr.use()
        if hasattr(r, "diffuse_texture"):
            r.diffuse_texture = self._low_tex
            if hasattr(r, "diffuse_sprites"):  # the rest of this pass's light: the procedural stars' sprites
                r.diffuse_sprites[self.diffuse_pass] = (self._star_buf, self.star_count)
                if hasattr(r, "diffuse_sprites_seen"):
                    r.diffuse_sprites_seen[self.diffuse_pass] = self.stars_in_view(camera, rot)
            return
        self.ctx.enable_only(glstate.STARS.flags)  # back to the star pass's state: additive ONE, ONE
        assert glstate.STARS.blend_func is not None
        self.ctx.blend_func = glstate.STARS.blend_func
        self._up_prog["buffer_size"].value = (float(bw), float(bh))
        self._low_tex.use(3)
        self._up_vao.render(moderngl.TRIANGLES, vertices=3)

    #: brightness multiplier of the diffuse light (1 = physical)
    gain = 1.0
