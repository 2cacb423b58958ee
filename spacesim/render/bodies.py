"""The bodies of the Solar System drawn into the stars' linear-light buffer: a light layer.

Each frame (:meth:`BodyLayer.draw_into`, one of the star renderer's ``local_passes``: light over known
rectangles, which its cheap sprite tone map covers too) the layer takes
every body as the camera sees it at the layer's date (:func:`spacesim.solar.scene.solar_system`: light-time
corrected, float64, camera-relative) and draws it, farthest first, with ``shaders/body.frag``:

- far away a **point source** at its apparent magnitude with the stars' own PSF —
  :func:`spacesim.sky.photometry.star_look` gives the core, glow and sprite for the frame's field of view
  and exposure stops, exactly as for a star (so Jupiter next to Sirius is compared on one scale);
- resolved, a **sphere** of the body's real radius, oblate along its IAU pole (Jupiter, Saturn), turned
  by the IAU rotation model (the pole and the prime meridian at the time the light left it), its surface
  map (:func:`spacesim.solar.surfaces.surface_map`, a mipmapped texture) lit by the Sun: Lambert where
  there is an atmosphere (:data:`SHADING`), darkened toward the limb on the giants, lunar-Lambert with
  McEwen's phase function on airless bodies; the Sun itself limb-darkened; the shadows of the nearest
  occluders (:meth:`BodyLayer.occluders`: moons on their planet, the Earth's red umbra on the Moon),
  rings (:func:`spacesim.solar.rings.ring_system`) and an atmosphere's limb glow (:data:`ATMOSPHERE`) in
  the same ray cast — with the stars' glare around its limb.
  The point hands over to the sphere with the photometry's weight (from ``DISC_START`` to ``DISC_FULL``
  pixels of angular radius), so the hand-over is continuous; the sphere covers the stars behind it.

A camera inside a body does not draw it (``--position Earth`` shows the geocentre's sky). The pixel's
ray is cast against the body in units of its radius, from float64 camera-relative positions: nothing
jitters close to a moon or far from the Sun.

**What a frame costs** (llvmpipe runs every branch of a shader for every pixel, so only fewer pixels
through the dear shader help): what cannot show is dropped for all bodies at once before any per-body
work; the bodies that are only points (w = 0) are point sprites, a run of them between two resolved
bodies in one draw call (``shaders/body_points.*``, body.frag's arithmetic: the same light); a resolved
body's quad is split into the square that can hold all its ray cast lights — its disc, rings and air's
glow (body.frag) — and the frame round it, where only the glare and the point's PSF fall
(``shaders/body_glare.frag``, the same arithmetic again, an eclipsed body's glare dimmed alike; for a disc
alone only the bands of it that reach the circle beyond which its glare adds under half an 8-bit step,
:data:`GLARE_CUT`: no change on black, at most one level elsewhere); a disc filling
the view without the point's light (a ringed planet close up, not shaded at half resolution) is cast over
that square alone, not the whole image; a ringed planet's square is cut down to its globe's square and the
box round its rings' outline in perspective, and where no glare is drawn round it, to the horizontal bands of
that box that reach the outline or the square. Each pixel is drawn once, by one of them: the picture is the one
quad's. The nearest body drawn, a disc alone, leaves the glare round its square to the star renderer's tone map
(:meth:`BodyLayer.tone_overlay`, ``shaders/body_glare_tone.frag``: the tone map of those pixels adds it as it
reads them, the same bits as drawing it into the buffer first, one pass over them instead of two; the square
grown to whole pixels, so that no rasterisation of a window's tone map puts a pixel on the other side). A disc
filling the view without rings is shaded at half resolution (``half_res``); when it is the nearest body drawn,
the star renderer's full-screen tone map brings it up itself (:meth:`BodyLayer.tone_image`,
``shaders/body_tone.frag``: one full-screen pass, not an upsample into the linear buffer and then the tone
map), else ``shaders/body_up.frag`` blends it in. In body.frag the rings' 16 rays across a pixel are cast
only where the rings are thinner than a pixel and one of the rays can meet them; a disc alone (no point's
core or glow) is cast by a variant without their terms (``POINT_TERMS`` 0), and the Earth's night map is its
surface texture's alpha (``NIGHT_IN_SURF``: one texture read a pixel, the same values).
"""
from __future__ import annotations

import functools
import itertools
import math
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from spacesim.core.resources import read_text
from spacesim.gpu import state as glstate
from spacesim.gpu.mipmaps import mipmapped_texture
from spacesim.gpu.objects import GLOwner, gl_bytes
from spacesim.render.layer import Frame, RenderTarget, Stage
from spacesim.seed.projection import perspective
from spacesim.sky import photometry
from spacesim.solar.bodies import BODY
from spacesim.solar.clock import SECONDS_PER_DAY
from spacesim.solar.ephemeris import BODIES, C_KM_S, KM_PER_PC, Ephemeris
from spacesim.solar.scene import BodyStates, SolarSystem

if TYPE_CHECKING:
    from spacesim.core.vocabulary import RenderSettings
    from spacesim.render.starfield import StarRenderer
    from spacesim.solar.rings import RingSystem
    from spacesim.solar.surfaces import SurfaceMap

__all__ = ["ATMOSPHERE", "BODY_COLOR", "MAX_OCCLUDERS", "SHADING", "SUN_DISC_PEAK", "BodyLayer"]

#: Linear RGB (max channel 1) of each body in sunlight, the Sun being white in the stars' colour model:
#: rough reflectance tints (the look up close is a later layer's).
BODY_COLOR: dict[str, tuple[float, float, float]] = {
    "Sun": (1.0, 1.0, 1.0), "Mercury": (1.0, 0.93, 0.85), "Venus": (1.0, 0.94, 0.78), "Earth": (0.62, 0.74, 1.0),
    "Moon": (1.0, 0.95, 0.88), "Mars": (1.0, 0.55, 0.33), "Jupiter": (1.0, 0.88, 0.72), "Saturn": (1.0, 0.9, 0.66),
    "Uranus": (0.7, 0.92, 1.0), "Neptune": (0.5, 0.66, 1.0), "Pluto": (1.0, 0.84, 0.7),
    "Io": (1.0, 0.95, 0.6), "Titan": (1.0, 0.78, 0.45), "Triton": (1.0, 0.92, 0.86),
}
_GREY = (1.0, 0.97, 0.93)
#: floats per point of the batched point sprites: centre (px), colour, core/sigma/glow/r0, sprite radius, half side
_POINT_FLOATS = 11
#: The Sun's disc may be brighter than a star's (photometry.DISC_PEAK, 1.2): nearly white at its centre
#: after the tone map, its limb (× 0.4) still distinguishable — the brightest thing in the sky
SUN_DISC_PEAK = 3.0

#: The shading model of a resolved body (shaders/body.frag's ``model``): 0 Lambert (a thick atmosphere or
#: clouds), 1 Lambert darkened toward the limb (Minnaert, the giant planets), 2 lunar-Lambert with McEwen's
#: phase function (airless: the full Moon is flat); any body not named is airless.
SHADING: dict[str, int] = {"Venus": 0, "Earth": 0, "Mars": 0, "Titan": 0,
                           "Jupiter": 1, "Saturn": 1, "Uranus": 1, "Neptune": 1}
#: The limb glow of an atmosphere: linear RGB tint, optical depth straight up (visible light), scale height
#: (equatorial radii) and the forward-scattering asymmetry g of its haze (0: Rayleigh alone). The heights
#: are those of the visible haze, a few times the gas's: the Earth's blue (Rayleigh, τ ≈ 0.1 in the green),
#: Venus' yellow-white haze over its clouds, Mars' thin pink-tan dust, Titan's thick butterscotch haze.
ATMOSPHERE: dict[str, tuple[tuple[float, float, float], float, float, float]] = {
    "Earth": ((0.28, 0.52, 1.0), 0.1, 0.0025, 0.0),
    "Venus": ((1.0, 0.92, 0.72), 0.05, 0.004, 0.6),
    "Mars": ((1.0, 0.72, 0.58), 0.04, 0.0035, 0.6),
    "Titan": ((1.0, 0.68, 0.28), 0.3, 0.025, 0.7),
}
#: The most shadows one body receives (shaders/body.frag's MAX_OCC)
MAX_OCCLUDERS = 4
#: The Earth's city lights relative to the day side's peak
NIGHT_GAIN = 0.05
#: Texture units of the surface, night and ring maps and the half-resolution image (the star renderer's
#: Doppler table is on 6)
_SURF_UNIT, _NIGHT_UNIT, _RING_UNIT, _HALF_UNIT = 8, 9, 10, 11
_C_KM_S = 299792.458
#: the scale heights of air above the limb that a resolved body's quad reaches, and that shaders/body.frag's
#: limb glow reaches (where its loop stops): the square that holds all its ray cast lights reaches the latter
_QUAD_HEIGHTS, _CAST_HEIGHTS = 10.0, 12.0
#: the most rectangles shaders/body_rects.vert draws in one call (its ``rects`` array)
_RECTS_PER_DRAW = 32
#: the sides of the polygon round a ringed planet's rings whose image bounds the pixels they can light
_RING_SIDES = 64
_Rect = tuple[float, float, float, float]
_Seen = tuple[np.ndarray, np.ndarray, np.ndarray]
_UNIFORMS = ("rect", "inv_proj", "viewport", "centre_px", "centre", "pole", "polar", "sun", "color", "point", "disc",
             "sprite", "meridian", "sun_ang", "surf", "map_gain", "lon_offset", "night_map", "night_gain", "atmo",
             "atmo_shape", "ring_span", "ring_tex", "ring_rgb", "n_occ", "occ", "occ_tint", "umbra_edge")


class BodyLayer(GLOwner):
    """The bodies as a light layer of ``stars`` (module docstring); ``jd_tt`` the date it shows (TT JD),
    which a frame's ``jd_tt`` (when it carries one) replaces."""

    stage: Stage = "light"

    def __init__(self, stars: StarRenderer, jd_tt: float) -> None:
        self._init_owner(stars.ctx)
        self.stars = stars
        self.jd_tt = float(jd_tt)
        self.system = SolarSystem()
        self._frame: Frame | None = None
        #: what the last frame drew: body name → ("point" | "sphere" | "both", centre_px, rho_px), the centre
        #: in the guard-banded buffer's pixels (GL's lower-left origin)
        self.drawn: dict[str, tuple[str, tuple[float, float], float]] = {}
        #: the last frame's bodies for the sky marks' names: (x, y) in image pixels (y down), name, apparent
        #: magnitude, disc radius (px), distance (pc)
        self.label_anchors: list[tuple[float, float, str, float, float, float]] = []
        #: how many draw calls the last frame made
        self.draw_calls = 0
        #: the stars wholly behind the nearest body's opaque globe are not drawn (:meth:`star_cover`); False:
        #: drawn and covered (a test compares)
        self.cover_stars = True
        self._seen_key: tuple[Any, ...] | None = None
        self._seen_cache: tuple[BodyStates, _Seen] | None = None
        self._visible_last: tuple[tuple[Any, ...], np.ndarray] | None = None  # _visible's last question, answer
        # _star_look's last question (but the settings), the settings, the answer
        self._look_last: tuple[tuple[float, ...], Any, photometry.StarLook | None] | None = None
        #: a body that is only a point joins a batch of point sprites (one draw call for a run of them); False
        #: draws each one as its own quad through ``shaders/body.frag`` (the same light: a test compares them)
        self.batch_points = True
        #: a resolved disc's quad is drawn as the square round all its ray cast can reach (its globe, rings and
        #: air: ``shaders/body.frag``) and the frame round that (``shaders/body_glare.frag``: the glare alone,
        #: without the ray cast, the same light), a disc filling the view over that square alone; False: the
        #: whole quad through ``body.frag`` (a test compares)
        self.split_glare = True
        #: the nearest body drawn, a disc alone (no point's light), leaves its glare round its ray cast to the
        #: tone map (:meth:`tone_overlay`: one pass over those pixels, not the glare into the buffer and then
        #: their tone map); False: drawn into the buffer (a test compares)
        self.glare_in_tone = True
        #: a disc alone's glare round its ray cast is drawn (or left to the tone map) only as far out as it adds
        #: at least :data:`GLARE_CUT` of linear light (:func:`_glare_reach`: less than half an 8-bit step on
        #: black, under one step on any background); False: to its sprite's circle (a test compares)
        self.cut_glare = True
        #: a resolved disc without the point's core and glow (both zero) is cast through body.frag compiled
        #: without their terms (``POINT_TERMS`` 0: zero times what they would be, the same light); False: with
        #: them (a test compares)
        self.terms_out = True
        #: a night map of its surface map's size is made the surface texture's alpha (one texture read a pixel
        #: instead of two, the same values); False: a texture of its own (a test compares; set before the
        #: body's first frame)
        self.night_in_alpha = True
        #: the last frame's disc whose glare round its ray cast's square it leaves to :meth:`tone_overlay`: the
        #: uniforms body_glare.frag would take, and the bands round that square (NDC) its glare reaches
        self._overlay: tuple[dict[str, Any], list[_Rect]] | None = None
        #: the glare's tone map by (diffuse, merged draw): (vertex array, its uniforms by name)
        self._glare_tone: dict[tuple[bool, bool], tuple[Any, dict[str, Any]]] = {}
        #: the rectangles of the glare and of its tone map drawn in one draw call (``shaders/body_rects.vert``:
        #: the same triangles, the same pixels); False: one strip each through ``shaders/rect.vert`` (a test
        #: compares)
        self.merge_rects = True
        ctx = stars.ctx
        self._max_point = float(ctx.info.get("GL_POINT_SIZE_RANGE", (1.0, 64.0))[1])
        self._points: list[tuple[float, ...]] = []
        #: the compiled variants of shaders/body.frag by their #defines: (program, vertex array, uniforms)
        self._variants: dict[tuple[tuple[str, int], ...], tuple[Any, Any, dict[str, Any]]] = {}
        self._extents: np.ndarray | None = None  # _extent of each row of BODIES (made on first use)
        try:
            self._variant((("RESOLVED", 0),))  # the point sources' (compiled now: a broken shader fails here)
            #: the glare's programs (body_glare.frag over rectangles) by (the point's own terms, merged draw)
            self._glare: dict[tuple[bool, bool], tuple[moderngl.VertexArray, dict[str, Any]]] = {}
            for terms in (False, True):  # with and without the point's own terms (0 < w < 1, w = 1)
                self._glare_program(terms)
            self._points_prog = self.own(ctx.program(vertex_shader=read_text("shaders", "body_points.vert"),
                                                     fragment_shader=read_text("shaders", "body_points.frag")))
            self._points_vbo = self.own(ctx.buffer(reserve=len(BODIES) * _POINT_FLOATS * 4))
            self._points_vao = self.own(ctx.vertex_array(self._points_prog, [(
                self._points_vbo, "2f 3f 4f 1f 1f", "centre_px", "color", "point", "sprite", "half_side")]))
        except BaseException:
            self.release()
            raise
        self._inv_proj = b""
        self._proj_key: tuple[float, float] | None = None
        self._proj = np.eye(4)
        self._viewport = (1.0, 1.0)
        #: a disc filling the view (without rings) is shaded at half resolution and brought up bilinearly (a
        #: quarter of the per-pixel work on llvmpipe; its maps are magnified there anyway, its limb
        #: anti-aliased); False: at full resolution
        self.half_res = True
        self._half: tuple[Any, Any] | None = None  # (framebuffer, texture) of the half-resolution pass
        self._up: tuple[Any, Any] | None = None  # (program, vertex array) of shaders/body_up.frag
        #: the nearest body drawn, filling the view at half resolution, is brought up by the star renderer's
        #: full-screen tone map itself (:meth:`tone_image`: one full-screen pass, not two); False: blended
        #: into the stars' buffer first (shaders/body_up.frag), then tone-mapped (a test compares)
        self.fuse_tone = True
        self._fused: dict[bool, tuple[Any, Any]] = {}  # the fused tone map (program, vertex array) by diffuse
        self._tone_pending = False  # this frame's half-resolution image waits for tone_image
        #: whether the last frame's tone map brought its disc up (:meth:`tone_image`)
        self.tone_fused = False
        self._last_row = -1  # the row drawn last this frame (nearest)
        self._target: moderngl.Framebuffer | None = None
        #: maps that replace :func:`spacesim.solar.surfaces.surface_map`'s, by body name (None: no map)
        self.surface_maps: dict[str, SurfaceMap | None] = {}
        #: the textures made so far, by body name: (surface, night or None, gain), or None for no map
        self.surface_textures: dict[str, tuple[moderngl.Texture, moderngl.Texture | None, float] | None] = {}
        #: the ring profiles made so far: (transmission and reflectance texture, inner, outer radius in body
        #: radii, RGB)
        self.ring_textures: dict[str, tuple[moderngl.Texture, float, float, tuple[float, float, float]] | None] = {}
        self._rects: list[tuple[float, float, float, float]] = []
        self._guard_px = 0
        self._image_h = 0
        stars.local_passes.append(self)

    # -- the Layer interface ------------------------------------------------------------------------------
    def prepare(self, frame: Frame) -> None:
        self._frame = frame
        jd = getattr(frame, "jd_tt", None)
        if jd is not None:
            self.jd_tt = float(jd)

    def draw(self, frame: Frame, target: RenderTarget) -> None:
        """Nothing of its own: the star renderer draws it into its linear buffer (``local_passes``)."""

    def release(self) -> None:
        if self in self.stars.local_passes:
            self.stars.local_passes.remove(self)
        GLOwner.release(self)

    def regions(self) -> list[tuple[float, float, float, float]]:
        """The rectangles (guard-banded NDC) the last frame drew into: the star renderer tone-maps them."""
        return list(self._rects)

    def overlay_regions(self) -> list[tuple[float, float, float, float]]:
        """The rectangles (guard-banded NDC) round the last frame's nearest disc's ray cast whose glare it left
        for the tone map (:meth:`tone_overlay`): the bands its glare reaches; none when it drew all its light
        into the buffer."""
        return list(self._overlay[1]) if self._overlay is not None else []

    def tone_overlay(self, ctx: moderngl.Context, guard: int, diffuse: bool) -> None:
        """The star renderer's tone map (:func:`tone_source_over_hdr` with ``body_glare_tone.frag``, the HDR
        texture on unit 0, ``diffuse``: adding the diffuse light on its unit) over :meth:`overlay_regions`, the
        glare the disc left out added to each texel as ``shaders/body_glare.frag`` would have added it to the
        buffer: the same image as the glare drawn and then tone-mapped, one pass fewer."""
        if self._overlay is None:
            return
        shared, rects = self._overlay
        key = (diffuse, self.merge_rects)
        if key not in self._glare_tone:
            self._glare_tone[key] = self._rect_program(tone_source_over_hdr("body_glare_tone.frag", diffuse), (
                "pad", "hdr", "guard", "diffuse", "diffuse_extent", "diffuse_on", *shared))
        vao, u = self._glare_tone[key]
        # (into a window's own framebuffer each band a little wider, as the renderer's rectangles: the glare's
        # window ends inside the bands, and they meet the square tone-mapped as it is on whole pixels)
        values: dict[str, Any] = {"hdr": 0, "guard": guard, "pad": self.stars.rect_pad(), **shared}
        if diffuse:  # as the renderer's own rectangles' tone map adds it
            from spacesim.render.starfield import DIFFUSE_UNIT

            values.update(diffuse=DIFFUSE_UNIT, diffuse_extent=self._viewport, diffuse_on=1.0)
        self._draw_rects(vao, u, values, rects)

    def _rect_program(self, fragment: str, names: tuple[str, ...]) -> tuple[Any, dict[str, Any]]:
        """A program of ``fragment`` over rectangles (owned by the layer): its vertex array and its uniforms
        among ``names`` (and the rectangles' own), the vertex stage ``shaders/body_rects.vert`` (many in one
        draw) or, :attr:`merge_rects` off, ``shaders/rect.vert`` (one a draw)."""
        vertex = "body_rects.vert" if self.merge_rects else "rect.vert"
        prog = self.own(self.ctx.program(vertex_shader=read_text("shaders", vertex), fragment_shader=fragment))
        return self.own(self.ctx.vertex_array(prog, [])), {n: prog[n] for n in ("rect", "rects", *names)
                                                           if n in prog}

    def _glare_program(self, terms: bool) -> tuple[Any, dict[str, Any]]:
        """``shaders/body_glare.frag`` with (``terms``) or without the point's own terms, over rectangles
        (:meth:`_rect_program`), made on first use."""
        key = (terms, self.merge_rects)
        if key not in self._glare:
            glare = read_text("shaders", "body_glare.frag")
            self._glare[key] = self._rect_program(glare.replace("\n", "\n#define POINT_TERMS\n", 1) if terms
                                                  else glare, ("centre_px", "color", "point", "disc", "sprite",
                                                               "reach"))
        return self._glare[key]

    def _draw_rects(self, vao: Any, u: dict[str, Any], values: dict[str, Any],
                    rects: list[tuple[float, float, float, float]]) -> None:
        """Set the ``values`` the program's uniforms ``u`` have, then draw ``vao`` over each of ``rects`` (NDC
        x0, y0, x1, y1): up to :data:`_RECTS_PER_DRAW` in one draw call (``shaders/body_rects.vert``), or one
        strip each (``shaders/rect.vert``)."""
        for n, v in values.items():
            _set(u, n, v)
        if "rects" not in u:
            for r4 in rects:
                u["rect"].value = r4
                vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
            self.draw_calls += len(rects)
            return
        for k in range(0, len(rects), _RECTS_PER_DRAW):
            chunk = rects[k:k + _RECTS_PER_DRAW]
            data = np.zeros((_RECTS_PER_DRAW, 4), dtype=np.float32)
            data[:len(chunk)] = chunk
            u["rects"].write(data.tobytes())
            vao.render(moderngl.TRIANGLES, vertices=6 * len(chunk))
            self.draw_calls += 1

    # -- drawing --------------------------------------------------------------------------------------------
    def seen_from(self, position: np.ndarray) -> bool:
        """Whether the bodies can be seen from ``position`` (world pc) at the layer's date: not so far out
        (hundreds of pc: another galaxy) that the light seen there left before the ephemerides begin."""
        light_days = (float(np.linalg.norm(position)) + 1e-3) * KM_PER_PC / C_KM_S / SECONDS_PER_DAY
        return Ephemeris.in_range(self.jd_tt - light_days)

    def states(self, position: np.ndarray) -> BodyStates:
        """Every body as seen from ``position`` (world pc) at the layer's date."""
        return self.system.at(position, self.jd_tt)

    def draw_into(self, ctx: moderngl.Context, camera: Any, hdr_fbo: moderngl.Framebuffer,
                  settings: RenderSettings) -> None:
        """The diffuse pass: every body not containing the camera, farthest first.

        What cannot show is dropped for all bodies at once (inside, behind, off the view, fainter than the
        limit) before any per-body work; a body that is only a point (no disc: the photometry's weight
        w = 0) joins the run of points drawn before the next resolved body, one draw call of point sprites
        (``shaders/body_points.*``: the same PSF, the same pixels); a resolved body is its own quad."""
        frame = self._frame
        fov = frame.fov_deg if frame is not None else settings.fov_deg
        stops = self.stars.frame_stops
        w_img, h_img = frame.size if frame is not None else self.stars.size
        g = self.stars.guard_px((w_img, h_img))
        vw, vh = w_img + 2 * g, h_img + 2 * g
        half = math.atan(math.tan(math.radians(fov) / 2.0) * vh / h_img)
        proj_key = (math.degrees(2.0 * half), vw / vh)
        if proj_key != self._proj_key:  # the projection and its inverse's bytes: made when the view changes
            self._proj = perspective(*proj_key)
            self._inv_proj = gl_bytes(np.linalg.inv(self._proj))
            self._proj_key = proj_key
        proj = self._proj
        self._viewport = (float(vw), float(vh))
        ppr = 0.5 * h_img / math.tan(math.radians(fov) / 2.0)
        view_half = math.atan(math.hypot(0.5 * vw, 0.5 * vh) / ppr)  # the centre to a buffer corner
        cam = np.asarray(camera.position, dtype=np.float64)
        rot = np.asarray(camera.orientation_matrix(), dtype=np.float64)
        self.drawn = {}
        self._rects = []
        self._overlay = None
        self.label_anchors = []
        self.draw_calls = 0
        self._tone_pending = self.tone_fused = False
        if not self.seen_from(cam):
            return
        st, seen = self._seen_states(cam, frame)
        self._guard_px = g
        self._image_h = h_img
        self._target = hdr_fbo
        shown = self._visible(st, seen, rot, ppr, settings, fov, stops, view_half)
        if not len(shown):
            return
        if "viewport" in self._points_prog:
            self._points_prog["viewport"].value = self._viewport
        ctx.blend_func = (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        self._points = []
        self._last_row = int(shown[-1])
        try:
            for i in shown.tolist():
                self._draw_body(int(i), st, seen, rot, proj, ppr, (vw, vh), settings, fov, stops)
            self._flush_points(ctx)
        finally:
            ctx.blend_func = (moderngl.ONE, moderngl.ONE)  # the diffuse passes' own blending

    def _seen_states(self, cam: np.ndarray, frame: Frame | None) -> tuple[BodyStates, _Seen]:
        """:meth:`states` from ``cam`` and where the camera sees them (:func:`_seen`), made once per camera
        position, date and velocity (:meth:`star_cover` and :meth:`draw_into` of one frame share them)."""
        velocity = None if frame is None else frame.velocity
        moving = None if velocity is None else np.asarray(velocity, dtype=np.float64).tobytes()
        key = (cam.tobytes(), self.jd_tt, moving)
        if self._seen_key != key or self._seen_cache is None:
            st = self.states(cam)
            self._seen_cache = (st, _seen(st, cam, velocity))
            self._seen_key = key
        return self._seen_cache

    def star_cover(self, camera: Any, stops: float) -> tuple[float, float, float, float] | None:
        """The stars this frame's bodies cover wholly (:attr:`spacesim.render.starfield.StarRenderer.cover`):
        the cone from the camera within the nearest body's globe — the sphere of its polar radius, inside its
        ellipsoid — drawn opaque (a resolved disc, w = 1, not around the camera), ``_COVER_MARGIN_PX`` inside
        its silhouette (its anti-aliased limb and the half-resolution image's texels round it); None where no
        such globe is drawn (or :attr:`cover_stars` is off)."""
        frame = self._frame
        if not self.cover_stars or frame is None:
            return None
        settings = self.stars.settings
        cam = np.asarray(camera.position, dtype=np.float64)
        if not self.seen_from(cam):
            return None
        w_img, h_img = frame.size
        fov = frame.fov_deg
        g = self.stars.guard_px((w_img, h_img))
        ppr = 0.5 * h_img / math.tan(math.radians(fov) / 2.0)
        view_half = math.atan(math.hypot(0.5 * w_img + g, 0.5 * h_img + g) / ppr)
        rot = np.asarray(camera.orientation_matrix(), dtype=np.float64)
        st, seen = self._seen_states(cam, frame)
        shown = self._visible(st, seen, rot, ppr, settings, fov, stops, view_half)
        if not len(shown):
            return None
        i = int(shown[-1])
        dist = float(seen[1][i])
        rho = math.asin(min(1.0, float(st.radius_pc[i]) / dist)) * ppr
        mag = float(st.magnitude[i] + seen[2][i])
        if rho < photometry.DISC_FULL or self._star_look(mag, settings, fov, stops, rho) is None:
            return None
        half = math.asin(min(1.0, float(st.polar_radius_pc[i]) / dist)) - _COVER_MARGIN_PX / ppr
        if half <= 0.0:
            return None
        axis = seen[0][i] / dist
        return (float(axis[0]), float(axis[1]), float(axis[2]), half)

    def _star_look(self, mag: float, settings: RenderSettings, fov: float, stops: float,
                   rho: float) -> photometry.StarLook | None:
        """:func:`spacesim.sky.photometry.star_look` of a disc of ``rho`` px, its last answer kept: star_cover and
        draw_into of one frame ask it for the same nearest body."""
        key = (mag, fov, stops, rho)
        last = self._look_last
        if last is None or last[0] != key or last[1] is not settings:
            last = self._look_last = (key, settings, photometry.star_look(mag, settings, fov, stops,
                                                                          disc_radius_px=rho))
        return last[2]

    def _visible(self, st: BodyStates, seen: tuple[np.ndarray, np.ndarray, np.ndarray], rot: np.ndarray,
                 ppr: float, settings: RenderSettings, fov: float, stops: float, view_half: float) -> np.ndarray:
        """The rows that can show, farthest first: not around the camera, in front of it (or large enough
        to reach round it), reaching into the view (``view_half``: the angle from its centre to a corner of the
        guard-banded buffer) with their disc (a resolved one's rings and air too) and
        widest sprite, brighter than the limit (what :meth:`_draw_body` would otherwise find one body at a
        time), where the camera sees them (``seen``: :func:`_seen`)."""
        lim = photometry.limiting_magnitude(settings, fov, stops)
        # star_cover and draw_into of one frame ask the same question: answered once
        key = (st, seen, rot.tobytes(), ppr, view_half, lim, settings.max_radius_px)
        last = self._visible_last
        if last is not None and last[0][0] is st and last[0][1] is seen and last[0][2:] == key[2:]:
            return last[1]
        rel, dist = seen[0], seen[1]
        eye_z = rel @ rot[2]
        with np.errstate(invalid="ignore", divide="ignore"):
            ang = np.arcsin(np.minimum(1.0, st.radius_pc / dist))
            ext = np.where(ang * ppr > photometry.DISC_START, self._row_extents(), 1.0)
            ang_x = np.where(ext > 1.0, np.arcsin(np.minimum(1.0, ext * st.radius_pc / dist)), ang)
            off = np.arccos(np.clip(-eye_z / dist, -1.0, 1.0))
        ok = (~st.inside & (off <= view_half + ang_x + settings.max_radius_px / ppr)
              & (st.magnitude + seen[2] < lim) & ~((eye_z >= 0.0) & (ang_x < 0.5)))
        rows = np.flatnonzero(ok)
        shown = rows[np.argsort(-st.distance_pc[rows], kind="stable")]
        self._visible_last = (key, shown)
        return shown

    def _draw_body(self, i: int, st: BodyStates, seen: tuple[np.ndarray, np.ndarray, np.ndarray], rot: np.ndarray,
                   proj: np.ndarray, ppr: float, view: tuple[int, int], settings: RenderSettings, fov: float,
                   stops: float) -> None:
        name = BODIES[i]
        rel = seen[0][i]  # where the camera sees it (aberrated, at the distance × D when moving)
        dist = float(seen[1][i])
        mag = float(st.magnitude[i] + seen[2][i])
        eye = rot @ rel
        radius = float(st.radius_pc[i])
        ang = math.asin(min(1.0, radius / dist))
        rho = ang * ppr
        vw, vh = view
        # a resolved body's rings and air reach beyond its globe: ang_x, the angular radius of all it draws
        ext = self._extent(name) if rho > photometry.DISC_START else 1.0
        ang_x = math.asin(min(1.0, ext * radius / dist)) if ext > 1.0 else ang
        look = self._star_look(mag, settings, fov, stops, rho)
        if look is None:
            return
        w = _smoothstep(photometry.DISC_START, photometry.DISC_FULL, rho) if rho > photometry.DISC_START else 0.0
        huge = ang_x > 0.3 or eye[2] >= 0.0
        # the window of the glow and glare: the photometry's sprite, but a resolved disc's glare reaches beyond
        # it (the stars' sprites stop at the largest point size; these quads need not)
        reach_glare = look.glow_radius * math.sqrt(max((look.glare / photometry.SPRITE_CUT) ** (2.0 / 3.0) - 1.0,
                                                       0.0)) if look.glare > 0.0 and w > 0.0 else 0.0
        # a resolved body is drawn over the image only (the guard band is for the stars' sprites)
        lim = (2.0 * self._guard_px / vw - 1.0, 2.0 * self._guard_px / vh - 1.0) if w > 0.0 else (-1.0, -1.0)
        disc_reach = 0.0  # how far from its centre's pixel its ray cast can reach (0: anywhere)
        reach = 0.0
        # the silhouette of a sphere of angular radius a whose centre is off the axis by an angle off reaches
        # tan(off + a) - tan(off) radians of the image plane from its centre's pixel (and 2 px more for its
        # anti-aliased limb and the rings' sub-pixel rays: the square round all that body.frag's ray cast
        # lights, a the angular radius of its globe, rings and air)
        off = math.acos(max(-1.0, min(1.0, -eye[2] / dist)))
        cast = self._cast_extent(name) if w > 0.0 else 1.0
        ang_c = math.asin(min(1.0, cast * radius / dist)) if cast > 1.0 else ang
        if eye[2] < 0.0 and off + ang_c < 0.5 * math.pi - 1e-3:
            disc_reach = (math.tan(off + ang_c) - math.tan(off)) * ppr + 2.0
        clip = proj @ np.array([eye[0], eye[1], eye[2], 1.0])
        ndc = clip[:2] / clip[3] if clip[3] > 0.0 else np.zeros(2)
        seen_px = (float((ndc[0] + 1.0) * 0.5 * vw), float((ndc[1] + 1.0) * 0.5 * vh))  # its centre's pixel
        if huge:
            centre_px = (0.5 * vw, 0.5 * vh)
            rect = (lim[0], lim[1], -lim[0], -lim[1])
        else:
            centre_px = seen_px
            reach = max(look.radius, rho * 1.05 + 2.0, disc_reach, rho + reach_glare)
            if ext > 1.0:
                reach = max(reach, ang_x * ppr * 1.05 + 2.0)
            x0, x1 = (centre_px[0] - reach) / vw * 2 - 1, (centre_px[0] + reach) / vw * 2 - 1
            y0, y1 = (centre_px[1] - reach) / vh * 2 - 1, (centre_px[1] + reach) / vh * 2 - 1
            rect = (max(x0, lim[0]), max(y0, lim[1]), min(x1, -lim[0]), min(y1, -lim[1]))
            if rect[0] >= rect[2] or rect[1] >= rect[3]:
                return
        color = BODY_COLOR.get(name, _GREY)
        if (w == 0.0 and not huge and self.batch_points and 2.0 * reach <= self._max_point
                and 0.0 <= centre_px[0] <= vw and 0.0 <= centre_px[1] <= vh):
            # a point: the PSF of body.frag with no disc, in the next batch of point sprites (GL drops a point
            # whose centre is off the buffer, so one whose glow only reaches in keeps its quad)
            self._points.append((*centre_px, *color, look.core, look.sigma, look.glow, look.glow_radius,
                                 max(look.radius, 1.0), reach))
            self._rects.append(rect)
        else:
            self._flush_points(self.ctx)
            is_sun = name == "Sun"
            frac = 1.0 if is_sun else 0.5 * (1.0 + math.cos(math.radians(float(st.phase_deg[i]))))
            dpk = min(float(photometry.core_peak(mag - photometry.magnitude_shift(
                settings, fov, stops))), SUN_DISC_PEAK if is_sun else photometry.DISC_PEAK)
            occ = self.occluders(i, st) if w > 0.0 else []
            # a disc filling the view has no point-source light and no glare: that variant leaves them out
            no_emit = huge and w >= 1.0 and look.core == 0.0 and look.glow == 0.0
            # a resolved disc: the square round all its ray cast lights, through body.frag; the frame round it
            # through body_glare.frag (which has none of the point's terms where EMIT leaves them out)
            split = w > 0.0 and disc_reach > 0.0 and self.split_glare and not no_emit
            terms = look.core > 0.0 or look.glow > 0.0
            # the nearest body drawn (nothing is drawn after it), a disc alone: its glare round the ray cast is
            # added where the tone map reads those pixels (tone_overlay), not drawn into the buffer first
            handed = split and not terms and self.glare_in_tone and i == self._last_row
            # a disc alone (no point's core or glow): its variant has none of their arithmetic
            alone = (("POINT_TERMS", 0),) if not terms and not no_emit and self.terms_out else ()
            _prog, vao, u = self._variant(self._features(name, occ) + ((("EMIT", 0),) if no_emit else alone)
                                          if w > 0.0 else (("RESOLVED", 0),))
            if "inv_proj" in u:
                u["inv_proj"].write(self._inv_proj)
            if "viewport" in u:
                u["viewport"].value = self._viewport
            _set(u, "centre", tuple(float(v) for v in eye / radius))
            _set(u, "pole", tuple(float(v) for v in rot @ st.pole[i]))
            _set(u, "polar", float(st.polar_radius_pc[i] / radius))
            _set(u, "sun", tuple(float(v) for v in rot @ st.sun_direction[i]))
            # the stars' glare, as much as is lit (none around a disc filling the view: no centre to ring)
            if occ:  # an eclipsed body's glare fades with the sunlight reaching it
                frac *= self.sunlit_fraction(i, st, occ)
            sprite = max(look.radius, rho + reach_glare, 1.0)
            # what body_glare.frag shares with body.frag; a long exposure (an exposure factor above 1)
            # brightens a resolved disc past its cap
            shared: dict[str, Any] = {
                "centre_px": centre_px, "color": color, "point": (look.core, look.sigma, look.glow, look.glow_radius),
                "disc": (dpk * max(1.0, settings.exposure) if w > 0.0 else dpk, 0.0 if huge else look.glare * frac,
                         rho, w), "sprite": sprite}
            for n, v in shared.items():
                _set(u, n, v)
            if w > 0.0 and not is_sun:
                self._surface_uniforms(u, i, st, rot, radius, dist, occ)
            # (not a ringed one: the rings' sharp edges would show the half resolution's steps)
            half = no_emit and self.half_res and self._target is not None and self._ring(name) is None
            # a disc filling the view without the point's light adds nothing beyond that square either: the
            # ray cast over the square alone (a ringed planet close up: its rings' square, not the whole image)
            inner = rect
            casts = [inner]  # the rectangles cast through body.frag: inner, or bands of it that hold all it lights
            if split or (no_emit and not half and disc_reach > 0.0 and self.split_glare):
                inner = _inner_rect(rect, seen_px, disc_reach, view)
                casts = [inner]
                ring_box = self._ring_box(name, rot @ st.pole[i], eye, radius, off, seen_px, ppr, proj, view)
                if ring_box is not None:  # a ringed planet: no more than its globe's square and its rings' outline
                    inner = _within(inner, ring_box[0])
                    # nothing drawn round it (no glare): the bands of that box that reach the outline or the square
                    casts = _outline_bands(inner, *ring_box[1], view) if not split else [inner]
            if handed:  # the square meets the bands whose glare the tone map adds on whole pixels (tone_overlay)
                inner = _whole_pixels(inner, rect, view)
                casts = [inner]
            if half:
                # the nearest body drawn: the tone map brings it up (nothing is drawn over it after)
                fuse = self.fuse_tone and i == self._last_row
                self._draw_half(vao, u, rect, centre_px, view, up=not fuse,
                                disc=(seen_px, disc_reach) if self.split_glare else None)
                self._tone_pending = fuse
                self.draw_calls += 1 if fuse else 2
            else:
                for r4 in casts:
                    u["rect"].value = tuple(float(v) for v in r4)
                    vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
                self.draw_calls += len(casts)
            # a disc alone: its glare is drawn only as far as it adds light that shows, and its bands reach that far
            glare_px = (min(sprite, _glare_reach(shared["disc"][1] * max(color), look.glow_radius, rho, sprite))
                        if self.cut_glare and not terms else sprite)
            shared["reach"] = glare_px
            if handed:  # the cast's square tone-mapped as it is, the bands round it with the glare added
                self._overlay = (shared, _ring_rects(rect, inner, centre_px, glare_px, view))
                frame: list[tuple[float, float, float, float]] = []
                lit = [inner]
            elif not split:
                frame = []
                lit = [r4 for r4 in casts if r4[0] < r4[2] and r4[1] < r4[3]]
            elif not terms:  # all the light lies within the sprite: only the bands that reach it
                frame = _ring_rects(rect, inner, centre_px, glare_px, view)
                lit = [inner, *frame]
            else:
                frame = _frame_rects(rect, inner)
                lit = [rect]
            if frame:  # around the square: the same light without the ray cast
                self._draw_rects(*self._glare_program(terms), shared, frame)
            self._rects.extend(lit)
        anchor, disc_px = centre_px, rho
        if huge and eye[2] < 0.0:  # a disc filling much of the view: its true centre and silhouette radius
            clip = proj @ np.array([eye[0], eye[1], eye[2], 1.0])
            anchor = (float((clip[0] / clip[3] + 1.0) * 0.5 * vw), float((clip[1] / clip[3] + 1.0) * 0.5 * vh))
            disc_px = math.tan(ang) * ppr
        if not huge or eye[2] < 0.0:
            self.label_anchors.append((anchor[0] - self._guard_px, self._image_h - (anchor[1] - self._guard_px),
                                       name, mag, disc_px, dist))
        kind = "sphere" if w >= 1.0 else ("both" if w > 0.0 else "point")
        self.drawn[name] = (kind, centre_px, rho)

    def _ring_box(self, name: str, pole: np.ndarray, eye: np.ndarray, radius: float, off: float,
                  seen_px: tuple[float, float], ppr: float, proj: np.ndarray,
                  view: tuple[int, int]) -> tuple[_Rect, tuple[np.ndarray, np.ndarray, _Rect]] | None:
        """What (NDC, x0, y0, x1, y1) a ringed body's ray cast can light: the square round its globe and
        air and the box round its rings' outer edge seen in perspective (a polygon of :data:`_RING_SIDES`
        sides drawn round that circle, which holds it, so its corners' box holds the rings' image), 2 px
        more each; with that outline: the polygon's corners (x, y px) and the globe's square (px); None for a
        body without rings, or where any of it is not in front of the camera."""
        rs = _rings(name)
        dist = float(np.linalg.norm(eye))
        if rs is None or not dist > 0.0:
            return None
        ang_g = math.asin(min(1.0, _reach_radii(name, _CAST_HEIGHTS, rings=False) * radius / dist))
        if off + ang_g >= 0.5 * math.pi - 1e-3:
            return None
        g = (math.tan(off + ang_g) - math.tan(off)) * ppr + 2.0
        e1 = np.cross(pole, [1.0, 0.0, 0.0] if abs(pole[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(pole, e1)
        th = np.arange(_RING_SIDES) * (2.0 * math.pi / _RING_SIDES)
        r_out = rs.outer_km / BODY[name].radius_km * radius / math.cos(math.pi / _RING_SIDES)
        pts = eye + r_out * (np.cos(th)[:, None] * e1 + np.sin(th)[:, None] * e2)
        if not np.all(pts[:, 2] < -1e-6 * dist):
            return None
        clip = np.c_[pts, np.ones(len(pts))] @ proj.T
        vw, vh = view
        xs = (clip[:, 0] / clip[:, 3] + 1.0) * 0.5 * vw
        ys = (clip[:, 1] / clip[:, 3] + 1.0) * 0.5 * vh
        x0, x1 = min(float(xs.min()) - 2.0, seen_px[0] - g), max(float(xs.max()) + 2.0, seen_px[0] + g)
        y0, y1 = min(float(ys.min()) - 2.0, seen_px[1] - g), max(float(ys.max()) + 2.0, seen_px[1] + g)
        square = (seen_px[0] - g, seen_px[1] - g, seen_px[0] + g, seen_px[1] + g)
        return (x0 / vw * 2 - 1, y0 / vh * 2 - 1, x1 / vw * 2 - 1, y1 / vh * 2 - 1), (xs, ys, square)

    def _flush_points(self, ctx: moderngl.Context) -> None:
        """Draw the points gathered since the last resolved body: one draw call of point sprites."""
        pts = self._points
        if not pts:
            return
        data = np.asarray(pts, dtype=np.float32)
        self._points = []
        self._points_vbo.write(data.tobytes())
        ctx.enable_only(glstate.BODY_POINTS.flags)
        try:
            self._points_vao.render(moderngl.POINTS, vertices=len(data))
            self.draw_calls += 1
        finally:
            ctx.enable_only(glstate.DIFFUSE.flags)


    def _draw_half(self, vao: Any, u: dict[str, Any], rect: tuple[float, float, float, float],
                   centre_px: tuple[float, float], view: tuple[int, int], up: bool = True,
                   disc: tuple[tuple[float, float], float] | None = None) -> None:
        """Draw the body set up in ``u`` at half resolution, then (``up``) over ``rect`` of the stars' buffer;
        not ``up``, :meth:`tone_image` brings it up. ``disc``: (its centre's pixel, the reach of all its ray
        cast lights from there, px; 0: unbounded): only the bands of the target that reach that circle are
        cast, the rest cleared (transparent, as body.frag leaves it there)."""
        assert self._target is not None
        vw, vh = view
        size = ((vw + 1) // 2, (vh + 1) // 2)
        if self._half is None or self._half[1].size != size:
            if self._half is not None:
                self.drop(self._half[0])
                self.drop(self._half[1])
            tex = self.own(self.ctx.texture(size, 4, dtype="f2"))
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = False
            self._half = (self.own(self.ctx.framebuffer(color_attachments=[tex])), tex)
        if self._up is None:
            prog = self.own(self.ctx.program(vertex_shader=read_text("shaders", "rect.vert"),
                                             fragment_shader=read_text("shaders", "body_up.frag")))
            self._up = (prog, self.own(self.ctx.vertex_array(prog, [])))
        fbo, tex = self._half
        fbo.use()
        # the same rays: the buffer's pixel 2p is this target's p; the texels that ``rect``'s pixels are brought
        # up from (the image, not the guard band round it: two texels more), written, not blended (what
        # blending onto a cleared target gives, without the clear)
        _set(u, "viewport", (0.5 * vw, 0.5 * vh))
        _set(u, "centre_px", (0.5 * centre_px[0], 0.5 * centre_px[1]))
        texels = _half_texels(rect, view, size)
        casts = [texels]
        if disc is not None and disc[1] > 0.0:
            casts = _ring_rects(texels, (2.0, 2.0, 2.0, 2.0), (0.5 * disc[0][0], 0.5 * disc[0][1]),
                                0.5 * disc[1] + 2.0, size, 16)
            fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.ctx.enable_only(glstate.OPAQUE.flags)
        try:
            for r4 in casts:
                u["rect"].value = tuple(float(v) for v in r4)
                vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
        finally:
            self.ctx.enable_only(glstate.DIFFUSE.flags)  # the layer's own state (draw_into's blend function kept)
        self._target.use()
        if not up:
            return
        prog, up_vao = self._up
        tex.use(_HALF_UNIT)
        prog["body"].value = _HALF_UNIT
        prog["half_size"].value = (float(size[0]), float(size[1]))
        prog["rect"].value = tuple(float(v) for v in rect)
        up_vao.render(moderngl.TRIANGLE_STRIP, vertices=4)

    def tone_image(self, target: moderngl.Framebuffer, hdr: moderngl.Texture, guard: int,
                   diffuse: moderngl.Texture | None) -> bool:
        """The star renderer's tone map, when this frame's nearest body filled the view at half resolution:
        the full-screen tone map of ``hdr`` (the stars' linear buffer, guard band ``guard``, texture unit 0;
        ``diffuse`` the diffuse light it adds, or None) with that body laid over each texel as
        shaders/body_up.frag would blend it (:func:`tone_source_over_hdr`), drawn into ``target``: True; else
        nothing is drawn and the renderer tone-maps as it would (False)."""
        if not self._tone_pending or self._half is None:
            return False
        self._tone_pending = False
        with_diffuse = diffuse is not None
        if with_diffuse not in self._fused:
            prog = self.own(self.ctx.program(vertex_shader=read_text("shaders", "fullscreen.vert"),
                                             fragment_shader=tone_source_over_hdr("body_tone.frag", with_diffuse)))
            self._fused[with_diffuse] = (prog, self.own(self.ctx.vertex_array(prog, [])))
        prog, vao = self._fused[with_diffuse]
        half_tex = self._half[1]
        target.use()
        hdr.use(0)
        half_tex.use(_HALF_UNIT)
        values: dict[str, Any] = {"hdr": 0, "guard": guard, "body_half": _HALF_UNIT,
                                  "body_half_size": (float(half_tex.size[0]), float(half_tex.size[1]))}
        if diffuse is not None:  # as the renderer's own full-screen tone map adds it
            from spacesim.render.starfield import DIFFUSE_UNIT

            diffuse.use(DIFFUSE_UNIT)
            values.update(diffuse=DIFFUSE_UNIT, diffuse_extent=(float(hdr.size[0]), float(hdr.size[1])),
                          diffuse_on=1.0)
        for n, v in values.items():
            if n in prog:
                prog[n].value = v
        vao.render(moderngl.TRIANGLES, vertices=3)  # (the renderer's tone map: not one of the layer's calls)
        self.tone_fused = True
        return True

    # -- the resolved sphere's look ------------------------------------------------------------------------
    def _extent(self, name: str) -> float:
        """How far (equatorial radii) what a resolved body draws reaches from its centre: its rings' outer
        edge, its air's glow, else 1."""
        return _reach_radii(name, _QUAD_HEIGHTS)

    def _cast_extent(self, name: str) -> float:
        """How far (equatorial radii) from a resolved body's centre its ray cast in shaders/body.frag can
        light a pixel: its rings' outer edge, the scale heights of air where the shader stops its glow,
        else 1."""
        return _reach_radii(name, _CAST_HEIGHTS)

    def _row_extents(self) -> np.ndarray:
        """:meth:`_extent` of every body (rows of BODIES)."""
        if self._extents is None:
            self._extents = np.array([self._extent(n) for n in BODIES])
        return self._extents

    def _surface(self, name: str) -> tuple[moderngl.Texture, moderngl.Texture | None, float] | None:
        """The body's surface map as mipmapped textures (made on first use, owned by the layer): (surface, night
        or None, gain); a night map of the surface's size is the surface texture's alpha (one texture read a
        pixel, not two: each channel is filtered alone, so the same values), its entry the surface texture
        again (:attr:`night_in_alpha`)."""
        if name in self.surface_textures:
            return self.surface_textures[name]
        from spacesim.solar.surfaces import surface_map

        sm = self.surface_maps[name] if name in self.surface_maps else surface_map(name)
        entry = None
        if sm is not None:
            rgb = np.ascontiguousarray(np.clip(sm.rgb, 0.0, 1.0), dtype=np.float32)
            nm = None if sm.night is None else np.ascontiguousarray(np.clip(sm.night, 0.0, 1.0), dtype=np.float32)
            night = None
            if nm is not None and self.night_in_alpha and nm.shape == rgb.shape[:2]:
                tex = night = self.own(mipmapped_texture(self.ctx, np.concatenate([rgb, nm[:, :, None]], axis=2)))
            else:
                tex = self.own(mipmapped_texture(self.ctx, rgb))
                if nm is not None:
                    night = self.own(mipmapped_texture(self.ctx, nm))
            # the map's mean brightest channel shows at the flat colour's brightness
            mean = float(np.max(rgb.reshape(-1, 3).mean(axis=0)))
            entry = (tex, night, 1.0 / max(mean, 1e-3))
        self.surface_textures[name] = entry
        return entry

    def _ring(self, name: str) -> tuple[moderngl.Texture, float, float, tuple[float, float, float]] | None:
        """The body's rings: a texture across [inner, outer] (in body radii) of the face-on transmission and
        the particles' relative reflectance, made on first use."""
        if name in self.ring_textures:
            return self.ring_textures[name]
        from spacesim.solar.rings import ring_system

        rs = ring_system(name)
        entry = None
        if rs is not None:
            r_eq = BODY[name].radius_km
            grid = np.linspace(rs.inner_km, rs.outer_km, 2048)
            radii = np.asarray(rs.radius_km, dtype=np.float64)
            trans = np.interp(grid, radii, np.asarray(rs.transmission, dtype=np.float64))
            bright = (np.ones_like(grid) if rs.brightness is None
                      else np.interp(grid, radii, np.asarray(rs.brightness, dtype=np.float64)))
            texels = np.ascontiguousarray(np.stack([trans, bright], axis=1), dtype=np.float32)
            tex = self.own(mipmapped_texture(self.ctx, texels.reshape(1, grid.size, 2), repeat_x=False))
            rgb = tuple(float(c) for c in rs.albedo_rgb)
            entry = (tex, rs.inner_km / r_eq, rs.outer_km / r_eq, (rgb[0], rgb[1], rgb[2]))
        self.ring_textures[name] = entry
        return entry

    def occluders(self, i: int, st: BodyStates) -> list[int]:
        """The bodies (rows, at most :data:`MAX_OCCLUDERS`, nearest the Sun's direction first) whose shadow
        may fall on body ``i``: between it and the Sun, within the Sun's, the occluder's and the body's
        angular radii of the line to the Sun as seen from the body."""
        return occluders(i, st)

    def sunlit_fraction(self, i: int, st: BodyStates, occ: list[int]) -> float:
        """The sunlight reaching body ``i``'s centre past the occluders ``occ`` (rows), relative to full
        sunlight (:func:`spacesim.solar.eclipse.sun_visible_fraction`, an umbra's refracted light added)."""
        from spacesim.solar import eclipse

        km = st.position_pc * KM_PER_PC
        light = 1.0
        for j in occ:
            umbra = _umbra(BODIES[j])
            r_occ = float(st.radius_pc[j]) * KM_PER_PC * (umbra[0] if umbra is not None else 1.0)
            f = float(eclipse.sun_visible_fraction(km[i], km[0], float(st.radius_pc[0]) * KM_PER_PC, km[j], r_occ))
            refracted = 0.0 if umbra is None else float(np.mean(umbra[2]))
            light *= f + (1.0 - f) * refracted
        return light

    def _variant(self, defines: tuple[tuple[str, int], ...]) -> tuple[Any, Any, dict[str, Any]]:
        """shaders/body.frag compiled with ``defines`` (made on first use, owned by the layer)."""
        got = self._variants.get(defines)
        if got is None:
            src = read_text("shaders", "body.frag")
            head, _, rest = src.partition("\n")  # after the #version line
            src = "\n".join([head, *(f"#define {k} {v}" for k, v in defines), rest])
            prog = self.own(self.ctx.program(vertex_shader=read_text("shaders", "rect.vert"), fragment_shader=src))
            vao = self.own(self.ctx.vertex_array(prog, []))
            got = (prog, vao, {n: prog[n] for n in _UNIFORMS if n in prog})
            self._variants[defines] = got
        return got

    def _features(self, name: str, occ: list[int]) -> tuple[tuple[str, int], ...]:
        """The #defines of a resolved body's variant of shaders/body.frag."""
        if name == "Sun":
            return (("IS_SUN", 1),)
        surf = self._surface(name)
        return (("MODEL", SHADING.get(name, 2)), ("HAS_MAP", int(surf is not None)),
                ("HAS_NIGHT", int(surf is not None and surf[1] is not None)),
                ("NIGHT_IN_SURF", int(surf is not None and surf[1] is surf[0])),
                ("HAS_RING", int(self._ring(name) is not None)), ("HAS_ATMO", int(name in ATMOSPHERE)),
                ("HAS_OCC", int(bool(occ))))

    def _surface_uniforms(self, u: dict[str, Any], i: int, st: BodyStates, rot: np.ndarray, radius: float,
                          dist: float, occ: list[int]) -> None:
        """A resolved body's map, rotation, shading, rings, air and shadows (shaders/body.frag's uniforms
        ``u`` of its variant)."""
        name = BODIES[i]
        # the body as the light left it: its prime meridian at the retarded time
        lt_days = dist * KM_PER_PC / _C_KM_S / 86400.0
        axes = BODY[name].axes(self.jd_tt - lt_days)
        mer = rot @ axes[0]
        pole = rot @ st.pole[i]
        mer = mer - float(mer @ pole) * pole
        mer /= np.linalg.norm(mer)
        _set(u, "meridian", tuple(float(v) for v in mer))
        d_sun = float(np.linalg.norm(st.position_pc[0] - st.position_pc[i]))
        _set(u, "sun_ang", math.asin(min(1.0, float(st.radius_pc[0]) / d_sun)))
        surf = self._surface(name)
        if surf is not None:
            surf[0].use(_SURF_UNIT)
            _set(u, "surf", _SURF_UNIT)
            _set(u, "map_gain", surf[2])
            _set(u, "lon_offset", _map_drift(name, self.jd_tt - lt_days) / 360.0)
            if surf[1] is not None:
                if surf[1] is not surf[0]:
                    surf[1].use(_NIGHT_UNIT)
                    _set(u, "night_map", _NIGHT_UNIT)
                _set(u, "night_gain", NIGHT_GAIN)
        ring = self._ring(name)
        if ring is not None:
            ring[0].use(_RING_UNIT)
            _set(u, "ring_tex", _RING_UNIT)
            _set(u, "ring_span", (ring[1], ring[2]))
            _set(u, "ring_rgb", ring[3])
        air = ATMOSPHERE.get(name)
        if air is not None:
            _set(u, "atmo", (*air[0], air[1]))
            _set(u, "atmo_shape", (air[2], air[3]))
        if occ:
            _set(u, "n_occ", len(occ))
            slots = np.zeros((MAX_OCCLUDERS, 4), dtype=np.float32)
            tints = np.zeros((MAX_OCCLUDERS, 4), dtype=np.float32)
            for k, j in enumerate(occ):
                slots[k, :3] = rot @ (st.position_pc[j] - st.position_pc[i]) / radius
                slots[k, 3] = float(st.radius_pc[j]) / radius
                umbra = _umbra(BODIES[j])
                if umbra is not None:
                    slots[k, 3] *= umbra[0]
                    tints[k] = (*umbra[1], 1.0)
                    _set(u, "umbra_edge", umbra[2])
            if "occ" in u:
                u["occ"].write(slots.tobytes())
            if "occ_tint" in u:
                u["occ_tint"].write(tints.tobytes())


def occluders(i: int, st: BodyStates) -> list[int]:
    """:meth:`BodyLayer.occluders`: the rows (at most :data:`MAX_OCCLUDERS`, nearest the Sun's direction first)
    between body ``i`` and the Sun whose angular distance from the Sun's centre, seen from body ``i``, is under
    the Sun's, the occluder's and 1.1 times body ``i``'s angular radii there."""
    if i == 0:
        return []
    # only the rows ahead toward the Sun (along > 0) can qualify: the rest is worked out for them alone, in
    # the same float64 operations row by row (the norms' sums in the same order), so the same rows in the
    # same order — a few small numpy calls instead of twenty over every row
    v = st.position_pc - st.position_pc[i]
    s = st.sun_direction[i]
    along = v @ s
    along[0] = along[i] = 0.0
    ahead = np.flatnonzero(along > 0.0)
    if not len(ahead):
        return []
    va, aa = v[ahead], along[ahead]
    vx, vy, vz = va[:, 0], va[:, 1], va[:, 2]
    sx, sy, sz = float(s[0]), float(s[1]), float(s[2])
    cx, cy, cz = vy * sz - vz * sy, vz * sx - vx * sz, vx * sy - vy * sx
    d = np.sqrt(vx * vx + vy * vy + vz * vz)
    with np.errstate(invalid="ignore", divide="ignore"):
        sep = np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), aa)
        x0, y0, z0 = (float(c) for c in v[0])
        d_sun = math.sqrt(x0 * x0 + y0 * y0 + z0 * z0)
        reach = (float(np.arcsin(min(max(float(st.radius_pc[0]) / d_sun, 0.0), 1.0)))
                 + np.arcsin(np.minimum(np.maximum(st.radius_pc[ahead] / d, 0.0), 1.0))
                 + 1.1 * np.arcsin(np.minimum(np.maximum(float(st.radius_pc[i]) / d, 0.0), 1.0)))
    ok = sep < reach
    rows, key = ahead[ok], (sep - reach)[ok]
    rows = rows[np.argsort(key, kind="stable")]
    return [int(j) for j in rows[:MAX_OCCLUDERS]]


def tone_source_over_hdr(snippet: str, diffuse: bool = False) -> str:
    """The star renderer's tone map (:func:`spacesim.render.starfield.tonemap_source`) with the shader file
    ``snippet`` inserted after its ``hdr`` sampler's declaration: the snippet redefines how the tone map reads
    the HDR buffer (``texelFetch(hdr, ...)``), so it tone-maps that buffer with more light laid over it —
    ``body_tone.frag`` a half-resolution body (the full-screen pass of a disc filling the view),
    ``body_glare_tone.frag`` a disc's glare (the bands round its ray cast).

    >>> src = tone_source_over_hdr("body_tone.frag")
    >>> src.index("uniform sampler2D hdr;") < src.index("body_fetch") < src.index("void main")
    True
    >>> src = tone_source_over_hdr("body_glare_tone.frag")
    >>> src.index("uniform sampler2D hdr;") < src.index("glare_fetch") < src.index("void main")
    True
    """
    from spacesim.render.starfield import tonemap_source

    text = tonemap_source(diffuse)
    decl = "uniform sampler2D hdr;"
    if text.count(decl) != 1 or "texelFetch(hdr," not in text:
        raise RuntimeError(f"shaders/tonemap.frag no longer reads `hdr` as shaders/{snippet} expects")
    return text.replace(decl, f"{decl}\n{read_text('shaders', snippet)}")


#: the least light (linear, the brightest channel) a disc's glare round its ray cast is drawn with
#: (:func:`_glare_reach`): photometry's half 8-bit step, so that beyond it the glare would change no pixel on
#: black (the display's steepest) and none by more than one step on a brighter background
GLARE_CUT = photometry.THRESHOLD


def _glare_reach(amp: float, r0: float, rho: float, sprite: float, cut: float = GLARE_CUT) -> float:
    """How far (px from the centre) a disc's glare — ``amp (1 + (s/r0)²)^-1.5 (1 - (r/sprite)²)²`` at ``s = r -
    rho`` px beyond its limb, body_glare.frag's ``disc.y`` term times its colour's brightest channel — adds at
    least ``cut`` (it falls off monotonically beyond the limb): ``rho`` where it never does, ``sprite`` at most;
    rounded up to the next 1/64 px.

    >>> _glare_reach(0.2119, 14.74, 78.15, 185.3)  # fly's start, the Earth's glare: its sprite 185 px, 153 px
    153.21875
    >>> _glare_reach(1e-5, 14.74, 78.15, 185.3), _glare_reach(1e3, 14.74, 78.15, 185.3)
    (78.15, 184.59375)
    """
    def glare(r: float) -> float:
        s, u = (r - rho) / r0, (r / sprite) ** 2
        return amp * (1.0 + s * s) ** -1.5 * (1.0 - u) ** 2 if u < 1.0 else 0.0

    if not r0 > 0.0 or sprite <= rho or glare(rho) < cut:
        return rho
    lo, hi = rho, sprite  # glare(lo) >= cut > glare(hi)
    while hi - lo > 1.0 / 64.0:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if glare(mid) >= cut else (lo, mid)
    return min(sprite, math.ceil(hi * 64.0) / 64.0)


#: how far (px) within a globe's silhouette the stars it covers lie (:meth:`BodyLayer.star_cover`): its
#: anti-aliased limb, the half-resolution image's texels each side (that a pixel's bilinear sample reads), slack
_COVER_MARGIN_PX = 6.0


def _half_texels(rect: tuple[float, float, float, float], view: tuple[int, int],
                 size: tuple[int, int]) -> tuple[float, float, float, float]:
    """The texels (NDC of the half-resolution target of ``size``) that bilinear sampling of the
    half-resolution image reads for the pixels of ``rect`` (NDC of the ``view`` buffer): whole texels, two
    more each side, within the target.

    >>> _half_texels((-1.0, -1.0, 1.0, 1.0), (100, 60), (50, 30))
    (-1.0, -1.0, 1.0, 1.0)
    >>> [round(v, 4) for v in _half_texels((-0.75, -0.5, 0.75, 0.5), (96, 64), (48, 32))]  # texels 4..44, 6..26
    [-0.8333, -0.625, 0.8333, 0.625]
    """
    vw, vh = view
    x0 = max(0, math.floor((rect[0] + 1.0) * 0.25 * vw) - 2)
    x1 = min(size[0], math.ceil((rect[2] + 1.0) * 0.25 * vw) + 2)
    y0 = max(0, math.floor((rect[1] + 1.0) * 0.25 * vh) - 2)
    y1 = min(size[1], math.ceil((rect[3] + 1.0) * 0.25 * vh) + 2)
    return (2.0 * x0 / size[0] - 1.0, 2.0 * y0 / size[1] - 1.0, 2.0 * x1 / size[0] - 1.0, 2.0 * y1 / size[1] - 1.0)


def _outline_bands(box: tuple[float, float, float, float], xs: np.ndarray, ys: np.ndarray,
                   square: tuple[float, float, float, float], view: tuple[int, int],
                   bands: int = 16) -> list[tuple[float, float, float, float]]:
    """Rectangles (NDC, within ``box``, sharing their horizontal edges exactly, none overlapping another) that
    cover every pixel of ``box`` within 2 px of the convex polygon of corners ``xs``, ``ys`` (px) or of
    ``square`` (px: x0, y0, x1, y1): ``bands`` horizontal bands of ``box``, each as wide as the polygon and
    the square reach within it (2 px more), those reaching neither left out.

    >>> sq = (40.0, 40.0, 60.0, 60.0)  # a thin diamond round (50, 50) and a square on it, in 100 x 100 px
    >>> rs = _outline_bands((-1.0, -1.0, 1.0, 1.0), np.array([10.0, 50.0, 90.0, 50.0]),
    ...                     np.array([50.0, 45.0, 50.0, 55.0]), sq, (100, 100), 4)
    >>> [tuple(round(v, 2) for v in r) for r in rs]  # the middle bands only, as wide as the diamond there
    [(-0.84, -0.5, 0.84, 0.0), (-0.84, 0.0, 0.84, 0.5)]
    """
    vw, vh = view
    y_lo, y_hi = (box[1] + 1.0) * 0.5 * vh, (box[3] + 1.0) * 0.5 * vh
    cuts = [box[1] + (box[3] - box[1]) * k / bands for k in range(bands + 1)]
    cuts[-1] = box[3]
    xs2, ys2 = np.roll(xs, -1), np.roll(ys, -1)
    out = []
    for k in range(bands):
        ya = y_lo + (y_hi - y_lo) * k / bands - 2.0
        yb = y_lo + (y_hi - y_lo) * (k + 1) / bands + 2.0
        reach = [float(x) for x, y in zip(xs, ys, strict=True) if ya <= y <= yb]
        for yc in (ya, yb):  # where the polygon's edges cross the band's edges
            with np.errstate(invalid="ignore", divide="ignore"):
                t = (yc - ys) / (ys2 - ys)
            hit = (t >= 0.0) & (t <= 1.0)
            reach += [float(x) for x in (xs + t * (xs2 - xs))[hit]]
        if square[1] <= yb and square[3] >= ya:
            reach += [square[0], square[2]]
        if not reach:
            continue
        xa = max(box[0], (min(reach) - 2.0) / vw * 2 - 1)
        xb = min(box[2], (max(reach) + 2.0) / vw * 2 - 1)
        if xa < xb:
            out.append((xa, cuts[k], xb, cuts[k + 1]))
    return out


def _inner_rect(rect: tuple[float, float, float, float], centre_px: tuple[float, float], reach: float,
                view: tuple[int, int]) -> tuple[float, float, float, float]:
    """The square of half side ``reach`` px about ``centre_px`` in NDC, within ``rect`` (empty: a point of it).

    >>> _inner_rect((-1.0, -1.0, 1.0, 1.0), (50.0, 50.0), 25.0, (100, 100))
    (-0.5, -0.5, 0.5, 0.5)
    """
    vw, vh = view
    x0 = min(max((centre_px[0] - reach) / vw * 2 - 1, rect[0]), rect[2])
    x1 = min(max((centre_px[0] + reach) / vw * 2 - 1, x0), rect[2])
    y0 = min(max((centre_px[1] - reach) / vh * 2 - 1, rect[1]), rect[3])
    y1 = min(max((centre_px[1] + reach) / vh * 2 - 1, y0), rect[3])
    return (x0, y0, x1, y1)


def _whole_pixels(inner: tuple[float, float, float, float], rect: tuple[float, float, float, float],
                  view: tuple[int, int]) -> tuple[float, float, float, float]:
    """``inner`` (NDC of the ``view`` buffer) grown to whole pixels, within ``rect``: its edges half a pixel
    from any pixel's centre, where no rasterisation, y-flipped or not, can place them on another side.

    >>> _whole_pixels((-0.51, -0.49, 0.49, 0.51), (-1.0, -1.0, 1.0, 0.505), (100, 100))
    (-0.52, -0.5, 0.5, 0.505)
    """
    vw, vh = view
    x0 = max(math.floor((inner[0] + 1.0) * 0.5 * vw) / vw * 2 - 1, rect[0])
    x1 = min(math.ceil((inner[2] + 1.0) * 0.5 * vw) / vw * 2 - 1, rect[2])
    y0 = max(math.floor((inner[1] + 1.0) * 0.5 * vh) / vh * 2 - 1, rect[1])
    y1 = min(math.ceil((inner[3] + 1.0) * 0.5 * vh) / vh * 2 - 1, rect[3])
    return (x0, y0, max(x1, x0), max(y1, y0))


def _within(rect: tuple[float, float, float, float],
            box: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """``rect`` cut down to ``box`` (empty: a point of ``rect``).

    >>> _within((-1.0, -1.0, 1.0, 1.0), (-0.5, 0.0, 2.0, 0.5)), _within((0.0, 0.0, 1.0, 1.0), (2.0, 2.0, 3.0, 3.0))
    ((-0.5, 0.0, 1.0, 0.5), (1.0, 1.0, 1.0, 1.0))
    """
    x0 = min(max(rect[0], box[0]), rect[2])
    x1 = min(max(min(rect[2], box[2]), x0), rect[2])
    y0 = min(max(rect[1], box[1]), rect[3])
    y1 = min(max(min(rect[3], box[3]), y0), rect[3])
    return (x0, y0, x1, y1)


def _frame_rects(outer: tuple[float, float, float, float],
                 inner: tuple[float, float, float, float]) -> list[tuple[float, float, float, float]]:
    """``outer`` less ``inner`` (inside it) as up to four rectangles that share the inner one's edges exactly:
    below and above it the full width, left and right of it its height.

    >>> _frame_rects((0.0, 0.0, 4.0, 4.0), (1.0, 1.0, 3.0, 4.0))
    [(0.0, 0.0, 4.0, 1.0), (0.0, 1.0, 1.0, 4.0), (3.0, 1.0, 4.0, 4.0)]
    """
    X0, Y0, X1, Y1 = outer
    x0, y0, x1, y1 = inner
    out = [(X0, Y0, X1, y0), (X0, y1, X1, Y1), (X0, y0, x0, y1), (x1, y0, X1, y1)]
    return [r for r in out if r[0] < r[2] and r[1] < r[3]]


def _ring_rects(outer: tuple[float, float, float, float], inner: tuple[float, float, float, float],
                centre_px: tuple[float, float], radius: float, view: tuple[int, int],
                bands: int = 8) -> list[tuple[float, float, float, float]]:
    """Rectangles (NDC, within ``outer``, none overlapping ``inner`` or another) that cover every pixel of
    ``outer`` within ``radius`` px of ``centre_px`` and outside ``inner``: ``bands`` horizontal bands, each as
    wide as the circle (plus a pixel) where it is widest within the band, split round ``inner``, whose
    edges they share exactly.

    >>> rs = _ring_rects((-1.0, -1.0, 1.0, 1.0), (-0.1, -0.1, 0.1, 0.1), (50.0, 50.0), 40.0, (100, 100), 4)
    >>> len(rs), round(min(r[0] for r in rs), 9), round(max(r[3] for r in rs), 9)  # 6 bands, 2 split
    (8, -0.84, 0.82)
    """
    vw, vh = view
    cx, cy = centre_px[0] / vw * 2 - 1, centre_px[1] / vh * 2 - 1
    r = radius + 1.0
    y_lo, y_hi = max(outer[1], cy - r / vh * 2), min(outer[3], cy + r / vh * 2)
    if y_lo >= y_hi:
        return []
    ys = [y_lo + (y_hi - y_lo) * i / bands for i in range(1, bands)]
    cuts = sorted({y_lo, y_hi, *ys, *(y for y in (inner[1], inner[3]) if y_lo < y < y_hi)})
    out = []
    for ya, yb in itertools.pairwise(cuts):
        near = 0.0 if ya <= cy <= yb else min(abs(ya - cy), abs(yb - cy)) * vh / 2
        half = (math.sqrt(max(r * r - near * near, 0.0)) + 1.0) / vw * 2
        xa, xb = max(outer[0], cx - half), min(outer[2], cx + half)
        if inner[1] <= ya and yb <= inner[3]:  # beside the inner rectangle: its left and its right
            out += [(xa, ya, min(xb, inner[0]), yb), (max(xa, inner[2]), ya, xb, yb)]
        else:
            out.append((xa, ya, xb, yb))
    return [q for q in out if q[0] < q[2] and q[1] < q[3]]


def _reach_radii(name: str, heights: float, rings: bool = True) -> float:
    """How far (equatorial radii) a resolved body's rings (unless ``rings`` is False) and its air ``heights``
    scale heights above the limb reach from its centre; 1 for a body with neither.

    >>> _reach_radii("Earth", 10.0), _reach_radii("Moon", 10.0)
    (1.025, 1.0)
    """
    ext = 1.0
    rs = _rings(name) if rings else None
    if rs is not None:
        ext = max(ext, rs.outer_km / BODY[name].radius_km)
    if name in ATMOSPHERE:
        ext = max(ext, 1.0 + heights * ATMOSPHERE[name][2])
    return ext


@functools.cache
def _rings(name: str) -> RingSystem | None:
    """:func:`spacesim.solar.rings.ring_system`, made once per body."""
    from spacesim.solar.rings import ring_system

    return ring_system(name)


def _map_drift(name: str, jd_tt: float) -> float:
    """How far east (degrees) a body's features have drifted from where its map holds them: Jupiter's
    Great Red Spot in System III (:func:`spacesim.solar.surfaces.jupiter_map_offset_deg`); 0 elsewhere."""
    if name != "Jupiter":
        return 0.0
    from spacesim.solar.surfaces import jupiter_map_offset_deg

    return jupiter_map_offset_deg(jd_tt)


def _set(u: dict[str, Any], name: str, value: Any) -> None:
    """Set a uniform the variant has (the compiler drops the ones it does not use)."""
    if name in u:
        u[name].value = value


def _umbra(name: str) -> tuple[float, tuple[float, float, float], tuple[float, float, float]] | None:
    """An occluder with an atmosphere (the Earth): the factor its shadow's radius grows by and the light
    refracted into its umbra at the axis and at the edge (RGB relative to full sunlight,
    :func:`spacesim.solar.eclipse.umbral_light`); None for an airless occluder."""
    if name != "Earth":
        return None
    from spacesim.solar import eclipse

    light = eclipse.umbral_light(np.array([1.0, 0.0]))
    return (eclipse.DANJON, (float(light[0, 0]), float(light[0, 1]), float(light[0, 2])),
            (float(light[1, 0]), float(light[1, 1]), float(light[1, 2])))


#: the colour temperature (K) of the light a body sends: sunlight's (the Sun's effective temperature), whose
#: Doppler shift seen moving is the stars' black-body one (spacesim.sky.relativity.magnitude_shift)
SUNLIGHT_K = 5772.0


def _seen(st: BodyStates, cam: np.ndarray, velocity: np.ndarray | None
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """((N, 3) offsets from the camera where each body is seen, (N,) their lengths, (N,) magnitude
    changes): at rest the bodies' own; moving (the relativistic view), aberrated like a star at that
    direction — the direction n′, the distance × D (its disc shrinks by 1/D) — and brightened by the stars'
    Doppler factor for sunlight."""
    rel = st.position_pc - cam
    if velocity is None or not np.any(velocity):
        return rel, st.distance_pc, np.zeros(len(rel))
    from spacesim.sky.relativity import magnitude_shift, seen_offsets

    out, _ = seen_offsets(rel, velocity)
    n = rel / np.maximum(st.distance_pc, 1e-300)[:, None]
    dm = magnitude_shift(n, np.full(len(rel), SUNLIGHT_K), velocity)
    return out, np.linalg.norm(out, axis=1), np.asarray(dm)


def _smoothstep(e0: float, e1: float, x: float) -> float:
    t = min(1.0, max(0.0, (x - e0) / (e1 - e0)))
    return t * t * (3.0 - 2.0 * t)
