"""The starfield renderer (moderngl, GL 3.3 core; no glfw): point-sprite PSF → RGBA16F → tone map → RGBA8.

Per frame the CPU only sets a handful of uniforms: the rotation A, the camera position split into
float32 high and low parts, the projection and the PSF knobs. Everything per star — camera-relative
position, apparent magnitude for finite stars, flux, sprite size — happens in ``shaders/stars.vert``
(docs/design.md, "Performance to design for": Python time per frame independent of the star count; no
float32 jitter near the Sun).

Two passes:

1. stars as point sprites (``PROGRAM_POINT_SIZE``), additive blending (ONE, ONE) into an RGBA16F
   texture; no depth test, no MSAA. Each star's PSF is the one model of ``spacesim.sky.photometry``
   (peak and size on a perceptual scale of the flux, a limit that deepens with zoom, exposure stops,
   a limb-darkened disc when resolved): Gaussian core of fixed σ (faint stars keep their footprint
   and fade in intensity only, so they never flicker) + a glow for bright stars that widens with the
   log of the flux, the sprite sized to where the PSF falls below half an 8-bit step (no square
   halos); then the :attr:`StarRenderer.diffuse_passes` (diffuse light, additive, same buffer);
2. the tone map: luminance (1 − e^−L), highlight spill to white, sRGB curve, into the caller's RGBA8
   target — over the whole image (one full-screen triangle), or, when few stars were drawn, only over
   the drawn stars' sprites (same image, see :meth:`StarRenderer._tone_map`); with the galaxy's diffuse
   light, over the whole image from the diffuse map's own tone map (upsampled, dithered: within one 8-bit
   level) and exactly over the sprites and rectangles lit.

Only what can be seen is drawn: the stars are uploaded once in the order of their
:class:`~spacesim.sky.visibility.VisibilityIndex` (sky zones, a star octree), and each frame draws the
visible zones' and nodes' bright-enough prefixes, all ranges in one ``glMultiDrawArraysIndirect``
(a loop below GL 4.3) — or, with transform feedback, of those ranges only the stars whose own direction
lies in the view, by index (:meth:`StarRenderer._select`), recorded for the sprite tone map. The limit comes
from ONE method, :meth:`StarRenderer._draw_limit`, the view from :meth:`StarRenderer.view`. ``SPACESIM_CULL=0``
(or ``renderer.culling = False``) draws every star of the same buffer in the same order: the reference a culled
frame equals bit for bit.

The renderer owns every GL object it creates, counts them (:attr:`StarRenderer.live_objects`) and
releases them in :meth:`StarRenderer.release`. Matrices are converted to GL's column-major float32
bytes in one place, :func:`gl_bytes`.
"""
from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import re
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import moderngl
import numpy as np
from _moderngl import InvalidObject

from spacesim.core import arraycache
from spacesim.core.errors import UsageError
from spacesim.core.resources import read_text
from spacesim.core.vocabulary import RenderSettings
from spacesim.gpu import state as glstate
from spacesim.gpu.feedback import Feedback
from spacesim.gpu.objects import GLOwner, gl_bytes, split_hi_lo
from spacesim.render.layer import Frame, RenderTarget, Stage
from spacesim.seed.projection import perspective
from spacesim.sky import photometry, relativity
from spacesim.sky.colour import rgb_to_temperature
from spacesim.sky.stars import StarField
from spacesim.sky.visibility import (
    Culler,
    View,
    VisibilityIndex,
    frustum_planes,
    index_for,
    range_indices,
    relativistic_view,
)

__all__ = ["RenderSettings", "StarRenderer"]

#: Half an 8-bit step of the sRGB output, in linear light: a PSF below this rounds to black.
THRESHOLD = photometry.THRESHOLD

#: A diffuse-light pass (the Milky Way): called as ``hook(ctx, camera, hdr_fbo, settings)`` after the
#: stars, into the same linear RGBA16F buffer with additive blending (ONE, ONE) still on, before the tone map.
DiffusePass = Callable[[moderngl.Context, "Camera", moderngl.Framebuffer, RenderSettings], None]


class FootprintPass(Protocol):
    """Diffuse light that knows which pixels it lit (:attr:`StarRenderer.footprint_passes`): the renderer
    keeps its sprite tone map, and the pass tone-maps its own pixels with ``tonemap.frag`` (the same value per
    pixel as the full-screen pass) — unless it asks for the full-screen tone map this frame."""

    def add_light(self, ctx: moderngl.Context, camera: Camera, hdr_fbo: moderngl.Framebuffer,
                  settings: RenderSettings) -> None:
        """Add the light into the HDR buffer (additive blending on; the star uniforms set for the frame)."""

    def wants_full_tone(self) -> bool:
        """True when this frame's light is not all inside :meth:`tone`'s footprint."""

    def tone(self, ctx: moderngl.Context, guard: int, diffuse: bool = False) -> None:
        """Draw the footprint of the light added, with ``tonemap.frag`` (HDR texture on unit 0). ``diffuse``:
        the tone map with the diffuse light added (:attr:`StarRenderer.diffuse_texture` on unit
        ``DIFFUSE_UNIT``, its uniforms as the exact full-screen pass sets them), drawn over the diffuse light's
        own tone map of the whole image. Into a window's own framebuffer (:attr:`StarRenderer.window_pad_px` > 0)
        drawn a little wider than :meth:`add_light` drew: every pixel lit tone-mapped again, an extra one exactly."""

    def footprint_px(self) -> float:
        """About how many pixels :meth:`tone` covers this frame (a pixel covered twice counted twice)."""

    # optional: ``flush_light(ctx, hdr_fbo)``: a pass that kept part of its light out of the HDR buffer (to add
    # it in :meth:`tone` itself, over the HDR buffer's light, when it tone-maps those pixels) adds it in now;
    # called with the blending of light behind the bodies (``spacesim.gpu.state.BEHIND``) before any tone map
    # of the frame but the sprite tone maps calling ``tone`` (the diffuse map's too, ``diffuse=True``)


class LocalPass(Protocol):
    """Light drawn into the linear buffer after the diffuse passes, but only inside rectangles it names (the
    Solar System's bodies): so the cheap sprite tone map, which covers those rectangles too, stays exact."""

    def draw_into(self, ctx: moderngl.Context, camera: Camera, hdr_fbo: moderngl.Framebuffer,
                  settings: RenderSettings) -> None: ...

    def regions(self) -> list[tuple[float, float, float, float]]:
        """The (x0, y0, x1, y1) rectangles, in the guard-banded buffer's NDC, of the last :meth:`draw_into`."""
        ...

    # optional: ``tone_image(target, hdr_texture, guard, diffuse_texture) -> bool``, called after the local
    # passes: True when it drew the whole image into ``target`` through the full-screen tone map itself
    # (the Solar System's bodies: a disc filling the view brought up in the same pass), then the renderer
    # does not tone-map
    # optional: ``star_cover(camera, stops) -> (x, y, z, a) | None``, called before the stars are drawn: a cone
    # (:attr:`StarRenderer.cover`) that an opaque globe this pass draws over them covers wholly, or None
    # optional: ``overlay_regions() -> list[rect]`` and ``tone_overlay(ctx, guard, diffuse)``: light the last
    # draw_into left out of the linear buffer, over those rectangles (NDC as regions'), which
    # ``tone_overlay`` tone-maps itself, last, in every tone map but ``tone_image``'s (the viewport the
    # guard-banded buffer's, the HDR texture on unit 0, ``diffuse``: the diffuse light on DIFFUSE_UNIT to add;
    # into a window's own framebuffer its rectangles wider by StarRenderer.rect_pad())


class Camera(Protocol):
    @property
    def position(self) -> np.ndarray: ...

    def orientation_matrix(self) -> np.ndarray: ...


#: Widest guard band. Beyond 24 px from its centre even a magnitude −1.5 star's glow is below 11/255 of
#: display white (only stars brighter than about magnitude 1.8 reach that far at all), and every extra
#: pixel of band costs memory bandwidth and llvmpipe tiles (a 49 px band made 1 k-star frames ~8 % and
#: 10⁶-star frames ~4 % slower; 24 px keeps 1280×720 within its 12 tile rows).
GUARD_MAX_PX = 24

_VERTEX_FORMAT = "3f 3f 1f 3f 1f 1f"
_ATTRIBUTES = ("pos_hi", "pos_lo", "mag", "color", "radius_pc", "temp_k")
#: floats per star in the vertex buffer
VERTEX_FLOATS = 12
#: the texture unit of the Doppler table (colour and V flux per ln T) the star and galaxy shaders sample
DOPPLER_UNIT = 6
#: A frame with the diffuse light's own tone map (:meth:`StarRenderer._tone_map`'s ``sky``) keeps it with
#: footprint passes whose pixels (:meth:`FootprintPass.footprint_px`) are at most this share of the image;
#: beyond it the exact full-screen pass is cheaper than the fast pass plus the footprints' exact tone map
#: (llvmpipe, 1280×720, M31's glows at 60° from 45 to 20 kpc: the frame's CPU time breaks even at ~0.47,
#: ``benchmarks/deepsky_frame.py --galaxy --compare-tone --share 10 --standoff KPC``)
FOOTPRINT_SKY_SHARE = 0.45
#: the texture units of the diffuse light's map (StarRenderer.diffuse_texture) and of its tone-mapped map
DIFFUSE_UNIT = 5
DIFFUSE_SKY_UNIT = 7
#: the tone-map passes a renderer makes on first use, by name: their vertex shader, tonemap.frag's variant
#: (:func:`tonemap_source`'s arguments) and the uniforms they keep
TONE_PASSES: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "diffuse": ("fullscreen.vert", {"diffuse": True}, {"hdr": 0}),  # full screen, adding the diffuse light
    "rect": ("rect.vert", {}, {"hdr": 0}),  # over a local pass's rectangles
    "sky_map": ("fullscreen.vert", {"diffuse": True, "variant": "sky"}, {"diffuse": DIFFUSE_UNIT}),
    "sky_fast": ("fullscreen.vert", {"diffuse": True, "variant": "fast"}, {"diffuse_sky": DIFFUSE_SKY_UNIT}),
    "sky_rect": ("rect.vert", {"diffuse": True}, {"hdr": 0, "diffuse": DIFFUSE_UNIT, "diffuse_on": 1.0}),
}
_STATIC_UNIFORMS = ("viewport", "guard", "inner", "px_per_rad", "sigma", "glow_gain", "glow_max", "glow_flux",
                    "glow_radius", "core_k", "threshold", "saturation",
                    "max_radius", "min_distance", "gate", "proj", "face_scale")
_FRAME_UNIFORMS = ("cam_hi", "cam_lo", "rot", "mag_shift", "mag_limit", "hide", "cover", "epoch_years")
#: ``SPACESIM_CULL=0`` draws every star every frame (same buffer, same order: the reference the culled
#: frame is tested against); anything else, or unset, culls with the visibility index.
CULL_ENV = "SPACESIM_CULL"
#: The sprite tone map (see StarRenderer._tone_map) is used while (stars drawn) × this ≤ the image's pixels.
SPRITE_TONE_PX = 25
#: How much wider (px, side) the sprite tone map draws its sprites into a window's own framebuffer than the star
#: pass drew them, and the tone map of rectangles each of their sides (StarRenderer.rect_pad): more than the few
#: 1/256-px steps by which Mesa's y-flipped rasterisation of a window can place a primitive's edge differently
#: (see StarRenderer._tone_map), less than a pixel.
WINDOW_PAD_PX = 1.0 / 16.0
#: how much wider (px) than its PSF's square the star pass draws a sprite (``point_pad`` in ``stars.vert``): the
#: pixels of the square's edge are the shader's to keep or discard, not the rasteriser's
STAR_PAD_PX = 1.0 / 16.0
#: What the star pass records of each point it draws (transform feedback, :class:`~spacesim.gpu.feedback.Feedback`):
#: stars.vert's clip position and point size, which sprites.vert draws the sprite tone map's points from
_RECORD_VARYINGS = ("gl_Position", "gl_PointSize")
_RECORD_FORMAT = ("4f 1f", "clip", "side")
#: bytes per recorded point
_RECORD_BYTES = 20
#: The slack of the star pass's selection of the stars in view (StarRenderer._select): it is made again once the
#: camera (plus the fastest star's motion) has moved more than this many pc, turned more than this angle (rad),
#: or the limit has deepened more than this (mag) since it was made. The slack costs a few stars (a 0.1 pc move is
#: an angle only for the nearest stars; half a degree widens a 40° view by ~2 %)
SELECT_SLACK_PC = 0.1
SELECT_SLACK_RAD = math.radians(0.5)
SELECT_SLACK_MAG = 0.05
#: One DrawArraysIndirectCommand as moderngl reads it: count, instances, first, base instance + padding
#: (moderngl steps through the indirect buffer in 20-byte strides).
_INDIRECT_WORDS = 5
#: px each side a lone star's sprite is grown by before its neighbours are looked for (StarRenderer._split):
#: the float32 shader's rounding of its centre and radius, and a window's 1/32 px wider sprites, are far less
DIRECT_MARGIN_PX = 0.1
#: px each side every sprite is grown by on top of DIRECT_MARGIN_PX when the lone stars are sorted out: the sort
#: holds while no star's centre has moved by more than this (a flight's running clock, a held view)
DIRECT_SLACK_PX = 0.1
#: the most (star, cell) entries and pairs of squares in a cell the sort makes: beyond it (sprites too many or too
#: large for the grid, crowds in a cell) no star of that frame is lone, and its memory stays bounded
DIRECT_MAX_ENTRIES = 200_000
#: the side (px) of the grid's cells on which lone sprites are found (StarRenderer._split)
DIRECT_CELL_PX = 8.0


def relativity_uniforms(velocity: np.ndarray | None) -> dict[str, Any]:
    """The relativistic view's uniforms of stars.vert and galaxy.frag for an observer moving at ``velocity``
    (world vector, fraction of c; None or 0: at rest, and the shaders skip the relativistic code)."""
    b = np.zeros(3) if velocity is None else np.asarray(velocity, dtype=np.float64).reshape(3)
    speed = float(np.linalg.norm(b))
    if speed == 0.0:
        return {"beta_v": (0.0, 0.0, 0.0), "beta_len": 0.0, "beta_gamma": 1.0, "beta_k": 0.5}
    g = 1.0 / math.sqrt((1.0 - speed) * (1.0 + speed))
    # (γ − 1)/β² = γ²/(γ + 1), without the cancellation of γ − 1 at small β
    return {"beta_v": tuple(float(x) for x in b), "beta_len": speed, "beta_gamma": g, "beta_k": g * g / (g + 1.0)}


_REL_UNIFORMS = ("beta_v", "beta_len", "beta_gamma", "beta_k")


#: the programs ``shaders/tonemap.frag`` makes with the diffuse light (see :func:`tonemap_source`)
_TONE_VARIANTS = {"exact": "", "sky": "DIFFUSE_SKY", "fast": "DIFFUSE_FAST"}


def tonemap_source(diffuse: bool = False, variant: str = "exact") -> str:
    """``shaders/tonemap.frag`` for a program that adds the diffuse light (``diffuse``), or one that never
    does: ``NO_DIFFUSE`` defined after the ``#version`` line, so the diffuse sample and its dither are not
    compiled at all (llvmpipe runs both sides of a branch: a uniform switch alone still pays for them).
    With the diffuse light, ``variant`` picks the program: ``exact`` (HDR + diffuse, per pixel), ``sky`` (the
    display value and dither size of the diffuse light alone, at its map's resolution) or ``fast`` (that map
    upsampled and dithered: the value of a pixel the HDR buffer holds nothing at, see
    :meth:`StarRenderer._tone_map`).

    >>> tonemap_source().splitlines()[:2]
    ['#version 330 core', '#define NO_DIFFUSE']
    >>> "#define NO_DIFFUSE" in tonemap_source(diffuse=True)
    False
    >>> tonemap_source(diffuse=True, variant="fast").splitlines()[1]
    '#define DIFFUSE_FAST'
    """
    text = read_text("shaders", "tonemap.frag")
    define = _TONE_VARIANTS[variant] if diffuse else "NO_DIFFUSE"
    if not define:
        return text
    head, _, rest = text.partition("\n")
    return f"{head}\n#define {define}\n{rest}"


def direct_source(rounding: str = "rtz", diffuse: bool = False) -> str:
    r"""The fragment shader of a star drawn straight into the display target (``shaders/stars.frag`` with
    ``DIRECT``): ``tonemap.frag``'s functions (its program without diffuse light, up to its first variant's
    ``main``; its ``guard`` renamed ``tone_guard``, as the sprite tone map's, so that it links with
    ``stars.vert``), then the star's profile and a ``main`` that tone-maps it as the HDR buffer would hold it:
    rounded to half precision toward zero (``rounding`` ``"rtz"``) or to the nearest (``"rtne"``), as the GL
    converts (:func:`half_rounding`). ``diffuse``: the program over the diffuse map, whose ``main`` adds the
    diffuse light to the star's as the exact sprite tone map does (``tonemap.frag``'s ``with_diffuse``: the
    same sample, the same dither).

    >>> src = direct_source()
    >>> src.splitlines()[:3], src.count("\n#version"), src.count("vec3 display(vec3 c)")
    (['#version 330 core', '#extension GL_ARB_shading_language_packing : enable', '#define HALF_RTZ'], 0, 1)
    >>> "#define HALF_RTZ" in direct_source("rtne")
    False
    >>> "#define NO_DIFFUSE" in direct_source(diffuse=True), "vec3 with_diffuse(" in direct_source(diffuse=True)
    (False, True)
    """
    head, sep, _ = tonemap_source(diffuse=diffuse).partition("#if defined(DIFFUSE_SKY)")
    if not sep:
        raise ValueError("direct_source: tonemap.frag has no DIFFUSE_SKY variant to stop at")
    version, _, tone = head.partition("\n")
    _version, _, star = read_text("shaders", "stars.frag").partition("\n")
    tone = re.sub(r"\bguard\b", "tone_guard", tone)
    define = "#define HALF_RTZ\n" if rounding == "rtz" else ""
    return (f"{version}\n#extension GL_ARB_shading_language_packing : enable\n{define}#define DIRECT\n"
            f"{tone}{star}")


#: values whose conversion to half precision tells the GL's rounding apart (normal and subnormal halves)
_HALF_PROBE = np.array([1.0 + 2.0**-11 + 2.0**-13, 2.0**-20 * 1.75, 0.1, 3.0e-6], dtype=np.float32)


def half_rounding(ctx: moderngl.Context) -> str | None:
    """How this GL converts the float light a fragment adds into an RGBA16F buffer (the star pass's blend onto
    0) to half precision: ``"rtz"`` (toward zero: llvmpipe), ``"rtne"`` (to the nearest, ties to even), or
    None (neither: the stars are not drawn straight into the display target). One 4×1 draw."""
    probe = _HALF_PROBE
    bound = ctx.fbo  # the framebuffer in use, bound again after; a released one (a former renderer's) is not:
    if bound is None or isinstance(bound.mglo, InvalidObject):  # moderngl binds ctx.fbo again after making
        bound = ctx.detect_framebuffer(0)  # a framebuffer, and a deleted name there is GL_INVALID_OPERATION
        bound.use()
    src = ctx.texture((len(probe), 1), 1, probe.tobytes(), dtype="f4")
    dst = ctx.texture((len(probe), 1), 4, dtype="f2")
    fbo = ctx.framebuffer(color_attachments=[dst])
    prog = ctx.program(vertex_shader=read_text("shaders", "fullscreen.vert"), fragment_shader=(
        "#version 330 core\nuniform sampler2D src;\nout vec4 frag;\n"
        "void main() { frag = vec4(texelFetch(src, ivec2(gl_FragCoord.xy), 0).r, 0.0, 0.0, 0.0); }\n"))
    vao = ctx.vertex_array(prog, [])
    try:
        src.filter = (moderngl.NEAREST, moderngl.NEAREST)
        src.use(0)
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0)
        with glstate.gl_pass(ctx, glstate.STARS):
            vao.render(moderngl.TRIANGLES, vertices=3)
        got = np.frombuffer(fbo.read(components=4, dtype="f2"), np.float16)[0::4]
    finally:
        bound.use()  # (moderngl binds it again after making a framebuffer: never a released one)
        for obj in (vao, prog, fbo, dst, src):
            obj.release()
    near = probe.astype(np.float16)
    toward = np.where(np.abs(near.astype(np.float64)) > np.abs(probe.astype(np.float64)),
                      np.nextafter(near, np.float16(0.0)), near)
    if np.array_equal(got, toward):
        return "rtz"
    return "rtne" if np.array_equal(got, near) else None


def sprite_radii(m: np.ndarray, settings: RenderSettings, mag_shift: float,
                 disc_radius_px: np.ndarray | None = None, max_radius_px: float | None = None) -> np.ndarray:
    """The sprite radii R (px) ``stars.vert`` gives stars of apparent magnitudes ``m`` (float64, vectorised:
    :func:`spacesim.sky.photometry.star_look`'s ``radius`` for each; a star at or beyond the limit gets one
    too) at the magnitude shift ``mag_shift`` (the frame's ``mag_shift`` uniform); ``disc_radius_px``: each
    star's ρ (0: a point).

    >>> s = RenderSettings(fov_deg=60.0)
    >>> shift = photometry.magnitude_shift(s)
    >>> r = sprite_radii(np.array([-1.0, 3.0, 6.0]), s, shift)
    >>> [round(float(x), 9) == round(photometry.star_look(m, s).radius, 9) for x, m in zip(r, (-1.0, 3.0, 6.0))]
    [True, True, True]
    """
    mu = np.maximum(np.asarray(m, np.float64) - mag_shift, -60.0)
    a = photometry.core_peak(mu)
    gate = float(photometry.core_peak(settings.limiting_mag))
    core = np.minimum(np.sqrt(np.maximum(a * a - gate * gate, 0.0)), photometry.CORE_MAX)
    f = 10.0 ** (-0.4 * mu)
    g = settings.glow_gain * f * (f / (f + 10.0 ** (-0.4 * settings.glow_mag)))
    glow = g / (1.0 + g / settings.glow_max)
    glare = np.zeros_like(glow)
    rho = np.zeros_like(mu) if disc_radius_px is None else np.asarray(disc_radius_px, np.float64)
    disc = rho > photometry.DISC_START
    if disc.any():  # the point PSF morphs toward the disc (star_look)
        t = np.clip((rho - photometry.DISC_START) / (photometry.DISC_FULL - photometry.DISC_START), 0.0, 1.0)
        w = np.where(disc, t * t * (3.0 - 2.0 * t), 0.0)
        dpk = np.minimum(a, photometry.DISC_PEAK)
        glare_amp = np.minimum(glow, photometry.GLARE_AT_LIMB * (1.0 - photometry.LIMB) * dpk)
        glare = glare_amp * w
        k = (dpk / a) ** w
        a = a * k
        core = core * k * (1.0 - w)
        with np.errstate(divide="ignore", invalid="ignore"):
            glow = np.where(glow > 0.0, glow * (glare_amp / np.where(glow > 0.0, glow, 1.0)) ** w * (1.0 - w), 0.0)
        rho = np.where(disc, rho, 0.0)
    sigma = np.where(a > photometry.CORE_SAT,
                     settings.psf_sigma * (1.0 + photometry.CORE_GROWTH * np.log(np.maximum(a, 1e-300)
                                                                                  / photometry.CORE_SAT)),
                     settings.psf_sigma)
    cut = photometry.SPRITE_CUT
    wide = core > math.exp(photometry.MIN_RADIUS_SIGMAS**2 / 2) * cut
    r_core = np.where(wide, sigma * np.sqrt(2.0 * np.log(np.where(wide, core, cut) / cut)), 0.0)
    big = np.maximum(glow, glare)
    far = big > cut
    r0 = settings.glow_radius * (1.0 + photometry.GLOW_GROWTH * np.log1p(g / settings.glow_max))
    r_glow = np.where(far, r0 * np.sqrt(np.maximum((np.where(far, big, cut) / cut) ** (2.0 / 3.0) - 1.0, 0.0)), 0.0)
    limit = settings.max_radius_px if max_radius_px is None else max_radius_px
    r = np.maximum.reduce([r_core, r_glow + rho, np.where(rho > 0.0, rho + 1.0, 0.0),
                           photometry.MIN_RADIUS_SIGMAS * sigma, np.ones_like(mu)])
    return np.asarray(np.minimum(r, limit))


def culling_default() -> bool:
    """Whether a new renderer culls: yes unless ``SPACESIM_CULL`` is ``0``/``off``/``false``/``no``."""
    return os.environ.get(CULL_ENV, "1").strip().lower() not in ("0", "off", "false", "no")


def _build_vertices(field: StarField, order: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    field = field.take(order)
    hi, lo = split_hi_lo(field.positions)
    inf = np.asarray(field.at_infinity, dtype=bool)
    lo[inf] = 0.0
    data = np.empty((len(field), VERTEX_FLOATS), dtype=np.float32)
    data[:, 0:3] = hi
    data[:, 3:6] = lo
    data[:, 6] = field.magnitude
    data[:, 7:10] = field.color
    data[:, 10] = np.where(inf, -1.0, np.maximum(np.asarray(field.radius, dtype=np.float64), 0.0))
    temp = rgb_to_temperature(field.color)  # the black body of the star's colour: its Doppler shift
    data[:, 11] = temp
    vel = np.where(inf[:, None], 0.0, np.asarray(field.velocity, dtype=np.float64)).astype(np.float32)
    return data, vel, (float(temp.min()), float(temp.max()))


#: The cache entry of the real sky's visibility index and vertex data (:mod:`spacesim.core.arraycache`).
STARS_CACHE = "hipparcos-stars"
#: The modules the index and the vertex data are computed by (their source is part of the cache key).
_STARS_MODULES = ("spacesim.render.starfield", "spacesim.gpu.objects", "spacesim.sky.colour", "spacesim.sky.stars",
                  "spacesim.sky.visibility")


def real_sky_stars(field: StarField) -> tuple[VisibilityIndex, np.ndarray, np.ndarray, tuple[float, float]]:
    """The real sky's visibility index (:func:`spacesim.sky.visibility.index_for`) and its stars in the index's
    order as the star buffer holds them: ((N, 12) float32 — position hi and lo, magnitude, colour, radius (−1 at
    infinity), black-body temperature —, (N, 3) float32 velocities, and the temperatures' range in K). Kept
    together in the user cache, keyed by every array of the field they are made from and the code: a warm
    start reads one file instead of digesting the field for the index, reading it and building the buffer."""
    key = arraycache.digest(arraycache.source_key(*_STARS_MODULES), field.positions, field.at_infinity,
                            field.magnitude, field.color, field.radius, field.velocity)
    got = arraycache.load(STARS_CACHE, key)
    n = len(field)
    if got is not None:
        with contextlib.suppress(KeyError, TypeError, ValueError):
            parts = {k[len("index."):]: v for k, v in got.items() if k.startswith("index.")}
            index = VisibilityIndex.from_arrays(parts)
            data, vel, t = got["data"], got["vel"], got["t_range"]
            if (len(index) == n and (data.shape, data.dtype, vel.shape, vel.dtype, t.shape)
                    == ((n, VERTEX_FLOATS), np.float32, (n, 3), np.float32, (2,))):
                return index, data, vel, (float(t[0]), float(t[1]))
    index = index_for(field)
    data, vel, t_range = _build_vertices(field, index.order)
    arraycache.save(STARS_CACHE, key, {**{f"index.{k}": v for k, v in index.arrays().items()}, "data": data,
                                       "vel": vel, "t_range": np.array(t_range)})
    return index, data, vel, t_range


DOPPLER_CACHE = "doppler-table"


def doppler_table() -> tuple[float, float, np.ndarray]:
    """:func:`spacesim.sky.relativity.doppler_table`, kept in the user cache (keyed by the code computing it)."""
    key = arraycache.source_key("spacesim.sky.relativity", "spacesim.sky.colour")
    got = arraycache.load(DOPPLER_CACHE, key)
    if got is not None and got.keys() == {"range", "table"} and got["range"].shape == (2,):
        table = got["table"]
        if table.dtype == np.float32 and table.ndim == 2 and table.shape[1] == 4:
            return float(got["range"][0]), float(got["range"][1]), table
    lo, hi, table = relativity.doppler_table()
    arraycache.save(DOPPLER_CACHE, key, {"range": np.array([lo, hi]), "table": table})
    return lo, hi, table


@dataclasses.dataclass
class _Record:
    """The points one draw of the star program recorded this frame (:meth:`StarRenderer.draw_points`): the
    buffer, its vertex arrays for the two sprite tone maps (without and with the diffuse light), how many points
    it holds (``count``, in ``nbytes``) and the frame it is of (``serial``)."""

    buffer: moderngl.Buffer
    tone_vao: moderngl.VertexArray
    sky_vao: moderngl.VertexArray
    count: int = 0
    nbytes: int = 0
    serial: int = -1


class StarRenderer(GLOwner):
    """Draws a :class:`StarField` seen from a camera into an RGBA8 framebuffer."""

    #: record the star pass's points and draw the sprite tone map from the record (transform feedback; read
    #: when a renderer is made): the same image as shading the stars again, their vertex work done once
    record_sprites = True

    def __init__(
        self, ctx: moderngl.Context, size: tuple[int, int], settings: RenderSettings | None = None
    ) -> None:
        self._init_owner(ctx)  # every GL object we create and still own
        self.settings = settings if settings is not None else RenderSettings()
        self.settings.validate()
        self._init_state(ctx)
        try:
            self._make_programs(ctx)
            self.resize(size)
        except BaseException:
            self.release()
            raise

    def _init_state(self, ctx: moderngl.Context) -> None:
        """Everything but the GL objects: the public knobs, the culling's and the caches' state."""
        self._star_buffer: moderngl.Buffer | None = None
        self._star_vao: moderngl.VertexArray | None = None
        self._hdr_tex: moderngl.Texture | None = None
        self._hdr_fbo: moderngl.Framebuffer | None = None
        self._sprite_tone_prog: Any = None  # moderngl.Program or None
        # the TONE_PASSES made so far: program and VAO by name
        self._tone_passes: dict[str, tuple[Any, moderngl.VertexArray]] = {}
        self._sprite_tone_vao: moderngl.VertexArray | None = None
        self._sky_sprite_vao: moderngl.VertexArray | None = None  # the stars again, the exact tone map with diffuse
        self._sky_map_fbo: moderngl.Framebuffer | None = None
        self._sky_map_tex: moderngl.Texture | None = None
        # VAOs of the sky sprite program over the star buffers of diffuse passes (diffuse_sprites), by buffer
        self._extra_sprite_vaos: dict[int, tuple[moderngl.Buffer, moderngl.VertexArray]] = {}
        # what the star program's draws of this frame recorded, by who drew (the catalogue's stars: "stars"; a
        # diffuse pass's own stars: the pass), for the sprite tone map (see draw_points)
        self._records: dict[Any, _Record] = {}
        self._serial = 0  # the frame being drawn: a record of another frame is not used
        self._ldr_rbo: moderngl.Renderbuffer | None = None
        self._ldr_fbo: moderngl.Framebuffer | None = None
        self._count = 0
        self._released = False
        #: extra additive passes into the HDR buffer before the tone map (see :data:`DiffusePass`)
        self.diffuse_passes: list[DiffusePass] = []
        #: diffuse light that tone-maps its own pixels (see :class:`FootprintPass`), after the diffuse passes
        self.footprint_passes: list[FootprintPass] = []
        #: light over known rectangles only, drawn after the diffuse passes (see :class:`LocalPass`)
        self.local_passes: list[LocalPass] = []
        #: a low-resolution linear-light texture over the guard-banded buffer, added in the tone map pass
        #: (bilinear, dithered): diffuse light without a full-screen pass of its own (≈ 5 ms on llvmpipe)
        self.diffuse_texture: moderngl.Texture | None = None
        #: the diffuse passes whose light is all in :attr:`diffuse_texture` but for star sprites drawn with the
        #: star program from a buffer of its vertex layout: pass → (that buffer or None, its star count). While
        #: every diffuse pass is here, the tone map is the diffuse map's own (tone-mapped at its resolution,
        #: upsampled, dithered) with the exact per-pixel tone map over every sprite and rectangle lit
        self.diffuse_sprites: dict[Any, tuple[moderngl.Buffer | None, int]] = {}
        #: of those sprites, how many a pass found in the frame's view (:meth:`view`; the rest cannot reach the
        #: image): what the sprite tone map's cost is judged by (a pass not here: all of its count)
        self.diffuse_sprites_seen: dict[Any, int] = {}
        #: a diffuse pass's own stars as its star-program draw places them: ``hook(camera)`` → (positions (n, 3)
        #: pc, magnitude and radius attributes) or None, this frame's (called before the pass draws them): the
        #: lone stars' sort (:meth:`_split`) keeps every star whose sprite meets one of theirs off the direct path
        self.diffuse_sprite_stars: dict[Any, Callable[[Camera], tuple[np.ndarray, np.ndarray, np.ndarray] | None]] = {}
        #: draw only what the visibility index says can be seen (False: every star, same order)
        self.culling = culling_default()
        #: the tone map draws into a window's own framebuffer directly, each pass a little wider (see
        #: :meth:`_tone_map`; False: all but a lone full-screen pass into an image of its own, then copied — the
        #: headless frame exactly, a full-screen copy more)
        self.window_direct = True
        #: how much wider (px: a sprite's side, each side of a rectangle) the tone map being drawn draws its passes
        #: than their light passes drew them: :data:`WINDOW_PAD_PX` into a window's own framebuffer drawn
        #: directly, else 0 (set by :meth:`_tone_map`; the footprint and local passes' tone methods read it)
        self.window_pad_px = 0.0
        self.index: VisibilityIndex | None = None
        self._culler: Culler | None = None
        self._indirect: moderngl.Buffer | None = None
        self._indirect_version: tuple[int, bool] | None = None
        self._draws = 0
        self._drawn_stars = 0
        self._cull_total = 0
        # the stars of the culled ranges whose own direction lies in the view (the record path draws only
        # those, by index): positions (pc, world; unit directions at infinity) and velocities in buffer order
        self._star_pos: np.ndarray | None = None
        self._star_vel: np.ndarray | None = None
        self._star_inf: np.ndarray | None = None
        self._star_mag: np.ndarray | None = None
        self._star_ibo: moderngl.Buffer | None = None
        self._star_elem_vao: moderngl.VertexArray | None = None
        self._star_radius: np.ndarray | None = None  # radius_pc (< 0: at infinity), buffer order
        # the selection (buffer indices) and the stars' data gathered for it: what _split sorts each frame
        self._seen: tuple[np.ndarray, ...] | None = None
        self._direct_vao: moderngl.VertexArray | None = None  # the direct program over the stars, by index
        self._direct_sky_vao: moderngl.VertexArray | None = None  # the same over the diffuse map
        self._sky_sprite_elem_vao: moderngl.VertexArray | None = None  # the sky sprite tone map, by index
        self._direct_bytes = b""  # the index buffer as _split last wrote it
        # the last sort made: (the selection it sorted, its drawn stars, their centres x and y, the counts through
        # the HDR buffer and lone, the index buffer's bytes it wrote, the diffuse passes' sprites it counted)
        self._split_last: tuple[Any, ...] | None = None
        #: the lone stars of this frame: (first index in the index buffer, count), drawn by the direct program
        self._direct_span = (0, 0)
        self._direct_over_diffuse = False  # the last sort counted the diffuse passes' stars (a diffuse frame)
        self._other_last: tuple[Any, ...] | None = None  # _other_sprites' last inputs and result
        #: draw each star whose sprite meets no other star's (and no other light is in the frame) straight into
        #: the display target, its light tone-mapped in the same fragment (see :meth:`_split`); the others go
        #: through the HDR buffer and the sprite tone map. The same image; False: every star through the buffer
        self.direct_sprites = True
        # the selection's validity: (ranges version, tans, min distance), camera position, rotation, date, limit
        self._seen_key: tuple[Any, ...] | None = None
        self._seen_count = 0
        #: the record path draws, of the culled ranges, only the stars whose direction is in the view (the
        #: widened frustum: the others' sprites cannot reach the image; the same image, fewer stars shaded)
        self.star_select = True
        self._frame_bytes: tuple[bytes, bytes, bytes] = (b"", b"", b"")
        self._ranges: list[tuple[int, int]] = []
        #: glMultiDrawArraysIndirect is GL 4.3; below it the ranges are drawn one call each
        self.multi_draw = ctx.version_code >= 430
        self._view_key: tuple[Any, ...] | None = None
        self._tans = (1.0, 1.0)
        #: why the last frame is an empty sky (a non-finite camera pose), or None
        self.empty_reason: str | None = None
        #: > 0: the frames are cube faces of a wide projection (spacesim.render.projected): each star's PSF is
        #: scaled by this × (1 + t²)^¾ at its face tangent t, so that resampled it keeps its size and light
        #: (the factor: face pixels per output pixel at the face's centre); 0: an ordinary frame
        self.face_scale = 0.0
        #: (x, y, z, r): finite stars within r pc of camera + (x, y, z) are not drawn — the star a stereo pair's
        #: observer sits at, which the eyes beside it would otherwise see (r = 0: none)
        self.hide = (0.0, 0.0, 0.0, 0.0)
        #: (x, y, z, a): the stars whose sprites lie wholly within the cone of half-angle a (rad) about the
        #: direction (x, y, z) (world, from the camera) are not drawn — what an opaque globe drawn over them
        #: covers, set each frame from the local passes' ``star_cover`` (a = 0: none)
        self.cover = (0.0, 0.0, 0.0, 0.0)
        info = ctx.info
        self._max_point = float(info.get("GL_POINT_SIZE_RANGE", (1.0, 64.0))[1])
        self._max_dims = tuple(int(v) for v in info.get("GL_MAX_VIEWPORT_DIMS", (16384, 16384)))
        #: tone-map only the pixels the drawn stars' sprites cover (same image; False: full screen)
        self.sprite_tone = True
        #: ... while (stars drawn) × this ≤ the image's pixels (a cost estimate of their sprites' area)
        self.sprite_tone_px = SPRITE_TONE_PX
        #: the footprints' share of the image up to which a diffuse frame keeps its fast tone map (see
        #: :data:`FOOTPRINT_SKY_SHARE`; below 0: never with footprints)
        self.footprint_sky_share = FOOTPRINT_SKY_SHARE
        #: which tone map the last frame used: "sprites", "full" or "diffuse map" (see :meth:`_tone_map`)
        self.last_tone = "full"
        self._static_key: tuple[Any, ...] | None = None
        self._photo_key: tuple[Any, ...] | None = None
        self._mag_limit = 0.0  # the shader's mag_limit as last written (the culling's limit)
        self._mag_shift = 0.0  # the shader's mag_shift as last written
        self._frame_stops = 0.0  # the stops of the frame being drawn (frame_stops)
        self._guard = 0
        self.size = (0, 0)
        #: Julian years from the field's epoch to the frame's date (:meth:`prepare`): the stars' space motion
        self.epoch_years = 0.0
        self._epoch_field = 2448349.0625  # the uploaded field's epoch (TT JD)
        self._max_speed = 0.0  # pc/yr: the fastest uploaded star (the culling's allowance for motion)
        self._velocity_buffer: moderngl.Buffer | None = None
        self._written_epoch: float | None = None
        #: the observer's velocity (world vector, fraction of c) the next frames are seen with; None: at rest
        #: (a frame's :attr:`~spacesim.render.layer.Frame.velocity`, taken in :meth:`prepare`)
        self.velocity: np.ndarray | None = None
        self._velocity_key: bytes | None = b"unwritten"
        self._t_range = (1000.0, 40000.0)  # the stars' temperatures (K), from set_stars

    def _make_programs(self, ctx: moderngl.Context) -> None:
        """The star program, the full-screen tone map and the sprite tone map, and their uniform handles."""
        #: transform feedback: the star program's draws record each point's clip position and size, and the
        #: sprite tone map draws them from that record (sprites.vert) instead of shading the stars again; None:
        #: the context lacks it, or ``record_sprites`` is off (the stars shaded again, the same image)
        self._feedback = Feedback.of(ctx) if self.record_sprites else None
        self._star_prog = self.own(
            ctx.program(vertex_shader=read_text("shaders", "stars.vert"),
                        fragment_shader=read_text("shaders", "stars.frag"),
                        varyings=_RECORD_VARYINGS if self._feedback is not None else ())
        )
        self._tone_prog = self.own(  # without diffuse light; with it: the "diffuse" tone pass
            ctx.program(vertex_shader=read_text("shaders", "fullscreen.vert"), fragment_shader=tonemap_source())
        )
        self._tone_vao = self.own(ctx.vertex_array(self._tone_prog, []))
        self._tone_prog["hdr"].value = 0  # texture unit 0, once: nothing else binds this program
        # the tone map drawn as the stars' own sprites (see _tone_map): stars.vert + tonemap.frag, whose
        # `guard` (an int there, a float in stars.vert) is renamed so the two stages can link; should the
        # two ever not link (tonemap.frag reading an input stars.vert lacks), the full-screen pass stays
        try:
            self._sprite_tone_prog = self.own(ctx.program(
                vertex_shader=read_text("shaders", "stars.vert"),
                fragment_shader=re.sub(r"\bguard\b", "tone_guard", tonemap_source())))
            self._sprite_tone_prog["hdr"].value = 0
            # the same with the diffuse light added: the exact tone map over the lit pixels of a diffuse frame
            self._sky_sprite_prog = self.own(ctx.program(
                vertex_shader=read_text("shaders", "stars.vert"),
                fragment_shader=re.sub(r"\bguard\b", "tone_guard", tonemap_source(diffuse=True))))
            self._sky_sprite_prog["hdr"].value = 0
            self._sky_sprite_prog["diffuse"].value = DIFFUSE_UNIT
            self._sky_sprite_prog["diffuse_on"].value = 1.0
        except moderngl.Error:
            self._sprite_tone_prog = self._sky_sprite_prog = None
        # the sprite tone maps over the recorded points (the stars' and, with the diffuse light, the sky's)
        self._points_tone_prog: Any = None
        self._points_sky_prog: Any = None
        if self._feedback is not None:
            self._points_tone_prog = self.own(ctx.program(
                vertex_shader=read_text("shaders", "sprites.vert"), fragment_shader=tonemap_source()))
            self._points_tone_prog["hdr"].value = 0
            self._points_sky_prog = self.own(ctx.program(
                vertex_shader=read_text("shaders", "sprites.vert"), fragment_shader=tonemap_source(diffuse=True)))
            self._points_sky_prog["hdr"].value = 0
            self._points_sky_prog["diffuse"].value = DIFFUSE_UNIT
            self._points_sky_prog["diffuse_on"].value = 1.0
        # a lone star straight into the display target: its profile and the tone map in one fragment (_split)
        self._direct_prog: Any = None
        rounding = half_rounding(ctx) if self._feedback is not None else None
        if rounding is not None:
            try:
                self._direct_prog = self.own(ctx.program(vertex_shader=read_text("shaders", "stars.vert"),
                                                         fragment_shader=direct_source(rounding)))
            except moderngl.Error:  # (a GL without packHalf2x16 for "rtne")
                self._direct_prog = None
        # the same over the diffuse map: the diffuse light added as the exact sprite tone map adds it
        self._direct_sky_prog: Any = None
        if self._direct_prog is not None and rounding is not None:
            try:
                self._direct_sky_prog = self.own(ctx.program(vertex_shader=read_text("shaders", "stars.vert"),
                                                             fragment_shader=direct_source(rounding, diffuse=True)))
                self._direct_sky_prog["diffuse"].value = DIFFUSE_UNIT
                self._direct_sky_prog["diffuse_on"].value = 1.0
            except moderngl.Error:
                self._direct_sky_prog = None
        prog = self._star_prog
        self._uniforms: dict[str, Any] = {
            name: prog[name] for name in (*_STATIC_UNIFORMS, *_FRAME_UNIFORMS) if name in prog
        }
        sprog = self._sprite_tone_prog  # the same vertex stage: the same uniforms, written to all four
        tprogs = [p_ for p_ in (sprog, self._sky_sprite_prog, self._direct_prog, self._direct_sky_prog)
                  if p_ is not None]
        # the star pass and the direct program draw each sprite STAR_PAD_PX wider than the PSF's square: the pixels
        # they light are those the PSF keeps (stars.frag: r < R, from the pixel centres), whatever ulp the GL's
        # rasteriser places the square's edge at (the two draw at viewports the guard band apart)
        for prog_ in (self._star_prog, self._direct_prog, self._direct_sky_prog):
            if prog_ is not None and "point_pad" in prog_:
                prog_["point_pad"].value = STAR_PAD_PX
        self._sprite_uniforms: dict[str, Any] = {} if sprog is None else {
            name: sprog[name] for name in (*_STATIC_UNIFORMS, *_FRAME_UNIFORMS) if name in sprog
        }
        self._sky_sprite_uniforms: dict[str, Any] = {} if self._sky_sprite_prog is None else {
            name: self._sky_sprite_prog[name] for name in (*_STATIC_UNIFORMS, *_FRAME_UNIFORMS)
            if name in self._sky_sprite_prog
        }
        self._direct_uniforms: dict[str, Any] = {} if self._direct_prog is None else {
            name: self._direct_prog[name] for name in (*_STATIC_UNIFORMS, *_FRAME_UNIFORMS)
            if name in self._direct_prog
        }
        self._direct_sky_uniforms: dict[str, Any] = {} if self._direct_sky_prog is None else {
            name: self._direct_sky_prog[name] for name in (*_STATIC_UNIFORMS, *_FRAME_UNIFORMS)
            if name in self._direct_sky_prog
        }
        #: the star program's uniforms, the sprite tone maps' and the direct program's (the same vertex stage,
        #: the same values)
        self._uniform_sets = (self._uniforms, self._sprite_uniforms, self._sky_sprite_uniforms, self._direct_uniforms,
                              self._direct_sky_uniforms)
        #: the sprite tone maps' point_pad uniforms (the stars' and the sky's, and the direct program over the diffuse
        #: map's, which tone-maps its whole square as they do) and what the window's pad is added to:
        #: STAR_PAD_PX where the tone map shades the stars again (stars.vert), 0 over the recorded sprites (their
        #: side has it already); _point_pad: the window's pad as last written
        pprogs = [p_ for p_ in (self._points_tone_prog, self._points_sky_prog) if p_ is not None]
        self._point_pad_uniforms: list[tuple[Any, float]] = [
            (p_["point_pad"], 0.0 if p_ in pprogs else STAR_PAD_PX) for p_ in (*tprogs, *pprogs)
            if p_ is not self._direct_prog and "point_pad" in p_]
        for u, base in self._point_pad_uniforms:
            u.value = base
        self._point_pad = 0.0
        # the relativistic view: the Doppler table (colour and V flux per ln T) and the velocity's uniforms
        lo, hi, table = doppler_table()
        self.doppler_texture = self.own(ctx.texture((len(table), 1), 4, data=table.tobytes(), dtype="f4"))
        self.doppler_texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.doppler_texture.repeat_x = self.doppler_texture.repeat_y = False
        #: (ln T of the first and last texel, texel count) of :attr:`doppler_texture`
        self.doppler_range = (lo, hi, float(len(table)))
        for prog_ in (self._star_prog, *tprogs):
            if "doppler_lut" in prog_:
                prog_["doppler_lut"].value = DOPPLER_UNIT
                prog_["lut_range"].value = self.doppler_range
        self._rel_uniforms = {n: prog[n] for n in _REL_UNIFORMS if n in prog}
        self._sprite_rel_uniforms = [{n: p_[n] for n in _REL_UNIFORMS if n in p_} for p_ in tprogs]
        self._velocity_key = b"unwritten"
        self._write_velocity(None)

    def _write_velocity(self, velocity: np.ndarray | None) -> None:
        """Write the relativistic uniforms to the star program and the sprite tone map's (same vertex stage)
        when the velocity differs from the one last written."""
        key = None if velocity is None or not np.any(velocity) else np.asarray(velocity, np.float64).tobytes()
        if key == self._velocity_key:
            return
        values = relativity_uniforms(velocity)
        for uu in (self._rel_uniforms, *self._sprite_rel_uniforms):
            for name, value in values.items():
                if name in uu:
                    uu[name].value = value
        self._velocity_key = key

    # -- the Layer interface (spacesim.render.layer); ownership: GLOwner (own, drop, live_objects) ---------
    #: the sky layer: stars (and the light layers among :attr:`diffuse_passes`) tone-mapped into the target
    stage: Stage = "sky"

    def prepare(self, frame: Frame) -> None:
        """The frame's field of view becomes the projection's: the renderer's own (immutable) settings are
        replaced by a copy with that fov; the caller's settings object is never changed. The frame's velocity
        is what the next :meth:`render` sees the sky at."""
        self.velocity = frame.velocity
        if frame.fov_deg != self.settings.fov_deg:
            self.settings = dataclasses.replace(self.settings, fov_deg=frame.fov_deg)
        jd = getattr(frame, "jd_tt", None)  # the frame's date moves the stars (none: the catalogue's epoch)
        self.epoch_years = 0.0 if jd is None or not self._max_speed else (jd - self._epoch_field) / 365.25

    def draw(self, frame: Frame, target: RenderTarget) -> None:
        """:meth:`render` the frame's camera at its exposure stops into ``target``'s framebuffer."""
        self.render(frame.camera, target.fbo, frame.stops)

    def release(self) -> None:
        """Release every GL object this renderer created; safe to call twice."""
        self.release_owned()
        self._star_vao = self._star_buffer = self._indirect = self._sprite_tone_vao = self._sky_sprite_vao = None
        self._direct_vao = self._direct_sky_vao = self._sky_sprite_elem_vao = None
        self._tone_passes.clear()
        self._sky_map_fbo = self._sky_map_tex = None
        self._extra_sprite_vaos.clear()
        self._records.clear()
        self._velocity_buffer = None
        self._hdr_fbo = self._hdr_tex = self._ldr_fbo = self._ldr_rbo = None
        self._count = 0
        self._culler = self.index = None
        self._released = True

    # -- configuration -----------------------------------------------------------------------------
    def resize(self, size: tuple[int, int]) -> None:
        """(Re)create the RGBA16F buffer for a target of ``size`` = (width, height) pixels.

        The buffer is larger than the target by a *guard band* of :meth:`guard_px` on every side, and the
        star pass projects onto it with the same pixel scale (a proportionally wider fov): a point sprite is
        clipped by its centre, so without the band a bright star's glow would vanish the moment its centre
        left the screen. The tone-map pass reads only the inner ``size`` region, pixel for pixel.
        """
        w, h = (int(v) for v in size)
        mw, mh = self._max_dims
        if not (1 <= w <= mw and 1 <= h <= mh):
            raise UsageError(f"image size {w}x{h} is outside what this OpenGL allows (1..{mw} x 1..{mh})")
        g = self.guard_px((w, h))
        if (w, h) == self.size and g == self._guard and self._hdr_fbo is not None:
            return
        self.drop(self._hdr_fbo)
        self.drop(self._hdr_tex)
        self._hdr_fbo = self._hdr_tex = None
        tex = self.own(self.ctx.texture((w + 2 * g, h + 2 * g), 4, dtype="f2"))
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        tex.repeat_x = tex.repeat_y = False
        self._hdr_tex = tex
        self._hdr_fbo = self.own(self.ctx.framebuffer(color_attachments=[tex]))
        self._tone_prog["guard"].value = g
        for tp in (self._sprite_tone_prog, self._sky_sprite_prog, self._direct_sky_prog):
            if tp is not None:
                tp["tone_guard"].value = g
        for tp in (self._points_tone_prog, self._points_sky_prog):
            if tp is not None:
                tp["guard"].value = g
        self.size = (w, h)
        self._guard = g
        self._static_key = None

    def guard_px(self, size: tuple[int, int]) -> int:
        """Width of the guard band: the largest sprite radius (+1), at most :data:`GUARD_MAX_PX`, and as far
        as the GL's limits allow."""
        w, h = size
        mw, mh = self._max_dims
        g = math.ceil(min(self.settings.max_radius_px, 0.5 * self._max_point - 1.0)) + 1
        return max(0, min(g, GUARD_MAX_PX, (mw - w) // 2, (mh - h) // 2))

    def set_stars(self, field: StarField, index: VisibilityIndex | None = None) -> None:
        """Upload a star field once (interleaved hi/lo position, magnitude, colour, at-infinity flag), in the
        order of its visibility index (``index``, or :func:`spacesim.sky.visibility.index_for`, which caches the
        real sky's on disk), so that every zone and octree node is one contiguous range of the buffer."""
        self.drop(self._sprite_tone_vao)
        self.drop(self._sky_sprite_vao)
        self.drop(self._star_vao)
        self.drop(self._star_buffer)
        self.drop(self._indirect)
        self.drop(self._velocity_buffer)
        self.drop(self._star_elem_vao)
        self.drop(self._star_ibo)
        self._star_vao = self._star_buffer = self._indirect = self._sprite_tone_vao = self._sky_sprite_vao = None
        self.drop(self._direct_vao)
        self.drop(self._direct_sky_vao)
        self.drop(self._sky_sprite_elem_vao)
        self._velocity_buffer = self._star_elem_vao = self._star_ibo = self._direct_vao = None
        self._direct_sky_vao = self._sky_sprite_elem_vao = None
        self._star_pos = self._star_vel = self._star_inf = self._star_mag = self._star_radius = None
        self._seen = None
        self._direct_bytes = b""
        self._seen_key = None
        self._culler = self.index = None
        self._indirect_version = None
        self._max_speed = 0.0
        n = len(field)
        self._count = n
        if n == 0:
            return
        if index is None and field.source == "hipparcos":
            index, data, vel, self._t_range = real_sky_stars(field)
        else:
            if index is None:
                index = index_for(field)
            if len(index) != n:
                raise ValueError(f"the visibility index is for {len(index)} stars, the field has {n}")
            data, vel, self._t_range = _build_vertices(field, index.order)
        self.index = index
        self._culler = Culler(index)
        self._star_buffer = self.own(self.ctx.buffer(data))
        content: list[tuple[Any, ...]] = [(self._star_buffer, _VERTEX_FORMAT, *_ATTRIBUTES)]
        # the space motion: a second buffer only for a field whose finite stars move (without one the
        # attribute reads 0 and the frame is the one drawn before stars moved)
        if np.any(vel):
            self._velocity_buffer = self.own(self.ctx.buffer(np.ascontiguousarray(vel)))
            content.append((self._velocity_buffer, "3f", "vel"))
            self._max_speed = float(np.sqrt((vel.astype(np.float64) ** 2).sum(axis=1)).max())
            self._epoch_field = float(field.epoch_jd)
        self._star_vao = self.own(self.ctx.vertex_array(self._star_prog, content))
        if self._feedback is not None:  # the stars in view drawn by index (see _select)
            self._star_pos = data[:, 0:3].astype(np.float64) + data[:, 3:6].astype(np.float64)
            self._star_inf = data[:, 10] < 0.0
            self._star_mag = data[:, 6].astype(np.float64)
            self._star_vel = vel.astype(np.float64) if self._velocity_buffer is not None else None
            self._star_ibo = self.own(self.ctx.buffer(reserve=4 * n))
            self._star_elem_vao = self.own(self.ctx.vertex_array(self._star_prog, content, index_buffer=self._star_ibo,
                                                                 index_element_size=4))
            self._star_radius = data[:, 10].astype(np.float64)
            if self._direct_prog is not None:
                self._direct_vao = self.own(self.ctx.vertex_array(
                    self._direct_prog, content, index_buffer=self._star_ibo, index_element_size=4))
            if self._direct_sky_prog is not None:
                self._direct_sky_vao = self.own(self.ctx.vertex_array(
                    self._direct_sky_prog, content, index_buffer=self._star_ibo, index_element_size=4))
            # the lone stars of a frame that takes another tone map after all: tone-mapped as sprites by index
            if self._sky_sprite_prog is not None:
                self._sky_sprite_elem_vao = self.own(self.ctx.vertex_array(
                    self._sky_sprite_prog, content, index_buffer=self._star_ibo, index_element_size=4,
                    skip_errors=True))
        # (the tone stage reads no colour: its attribute is optimised out, hence skip_errors)
        if self._sprite_tone_prog is not None:
            self._sprite_tone_vao = self.own(
                self.ctx.vertex_array(self._sprite_tone_prog, content, skip_errors=True)
            )
        if self._sky_sprite_prog is not None:
            self._sky_sprite_vao = self.own(
                self.ctx.vertex_array(self._sky_sprite_prog, content, skip_errors=True)
            )

    # -- drawing -----------------------------------------------------------------------------------
    def _draw_limit(self) -> float:
        """The faintest apparent magnitude the star shader draws: a star at or below it is cut by the
        shader's ``m < mag_limit`` test (:func:`spacesim.sky.photometry.limiting_magnitude` of the settings, the
        fov and the frame's exposure stops — the very value last written to that uniform), plus 1e-4 mag so
        that float32 rounding on the GPU can never draw a star the culling dropped (one that close to the
        limit contributes exactly 0 anyway). The ONE place the culling takes its limit from."""
        return self._mag_limit + 1e-4

    def _sprite_reach_px(self) -> float:
        """How far (px) beyond the image a star's centre may lie and still light a pixel: the largest
        sprite radius (and the guard band, should the GL draw any point whose centre is in it), + 1."""
        s = self.settings
        return max(min(s.max_radius_px, 0.5 * self._max_point - 1.0), float(self._guard)) + 1.0

    def view(self, camera: Camera, rot: np.ndarray | None = None) -> View:
        """What the culling tests against: the image's frustum widened by :meth:`_sprite_reach_px`."""
        s = self.settings
        w, h = self.size
        key = (w, h, s.fov_deg, s.max_radius_px, self._guard)
        if key != self._view_key:
            f = 0.5 * h / math.tan(math.radians(s.fov_deg) / 2.0)  # pixels per unit tangent
            r = self._sprite_reach_px()
            self._tans = ((0.5 * w + r) / f, (0.5 * h + r) / f)
            self._view_key = key
        return View(camera.position, camera.orientation_matrix() if rot is None else rot,
                    self._tans[0], self._tans[1], self._draw_limit(), s.min_distance_pc)

    @property
    def culler(self) -> Culler | None:
        """What picks the star ranges each frame draws (None before :meth:`set_stars` of a non-empty field)."""
        return self._culler

    @property
    def drawn_ranges(self) -> int:
        """How many (first, count) ranges the last frame drew (1 with culling off)."""
        return self._draws

    def _draw_stars(self, camera: Camera, rot: np.ndarray) -> None:
        vao = self._star_vao
        assert vao is not None
        culler = self._culler
        if not self.culling or culler is None:
            self._draws = 1
            self._drawn_stars = self._count
            self.draw_points("stars", vao, self._count)
            return
        view = self.view(camera, rot)
        if self._velocity_key is not None and self.velocity is not None:
            view = relativistic_view(view, self.velocity, *self._t_range)  # the light seen in the view
        # a star moves at most max_speed·|years| from where the index has it: the selection allows for that
        first, count = culler.ranges(view, motion=self._max_speed * abs(self.epoch_years))
        k = len(first)
        self._draws = k
        if k == 0:
            self._drawn_stars = 0
            return
        state = (culler.version, self.multi_draw)
        if state != self._indirect_version:
            self._indirect_version = state
            self._cull_total = int(count.sum())
            if self.multi_draw:
                cmd = np.zeros((k, _INDIRECT_WORDS), dtype=np.uint32)
                cmd[:, 0] = count
                cmd[:, 1] = 1
                cmd[:, 2] = first
                data = cmd.tobytes()
                if self._indirect is None or self._indirect.size < len(data):
                    self.drop(self._indirect)
                    self._indirect = None
                    self._indirect = self.own(self.ctx.buffer(reserve=max(len(data), 2 * len(data))))
                self._indirect.write(data)
            else:
                self._ranges = list(zip(first.tolist(), count.tolist(), strict=True))
        self._drawn_stars = self._cull_total
        seen = self._select(view, first, count) if self.star_select else None
        through, lone = 0, 0  # of the selection: the stars drawn through the HDR buffer, and the lone ones
        if seen is not None and seen > 0:
            through, lone = self._split(camera, rot) if self._direct_wanted() else self._unsplit(seen)
        rec = self._recorder("stars", self._cull_total if seen is None else through)
        if rec is None:
            self._submit(vao)
            return
        assert self._feedback is not None
        if seen is not None:
            self._direct_span = (through, lone)
            if through > 0:
                self._feedback.record(self._star_prog, self._star_elem_vao, rec.buffer, rec.nbytes,
                                      elements=through)
        elif self.multi_draw:
            self._feedback.record(self._star_prog, vao, rec.buffer, rec.nbytes, indirect=self._indirect,
                                  draws=self._draws)
        else:
            self._feedback.record(self._star_prog, vao, rec.buffer, rec.nbytes, ranges=self._ranges)

    def _select(self, view: View, first: np.ndarray, count: np.ndarray) -> int | None:
        """Of the culled ranges' stars, those whose own direction from the camera (at the frame's date) lies in
        ``view``'s frustum — widened by the largest sprite's reach, so no other star's sprite can reach the image
        (the star shader draws nothing of them) — and whose apparent magnitude is below the view's limit (the
        culling's: :meth:`_draw_limit`, the shader's limit + 1e-4) — written to the index buffer in buffer order;
        their count. None where it does not apply (no index buffer; a relativistic or all-sky view, or one wider
        than the slack allows: the ranges are drawn whole).

        The selection is made with slack (:data:`SELECT_SLACK_PC`, :data:`SELECT_SLACK_RAD`,
        :data:`SELECT_SLACK_MAG`): it holds every star the exact test keeps for any camera within that distance
        (plus the fastest star's motion since the selection's date), turn and brightening of the limit, so it is
        made again only when the camera, the date or the exposure has gone beyond it (or the ranges, the fov
        changed), not every frame of a flight's running clock."""
        if (self._star_pos is None or self._star_ibo is None or self._star_inf is None or self._star_mag is None
                or view.all_sky or (self.velocity is not None and np.any(self.velocity))):
            return None
        culler = self._culler
        assert culler is not None
        pos = np.asarray(view.position, dtype=np.float64)
        rot = np.asarray(view.rotation, dtype=np.float64)
        key = (culler.version, view.tan_x, view.tan_y, view.min_distance)
        got = self._seen_key
        if got is not None and got[0] == key:
            _, pos0, rot0, epoch0, limit0 = got
            turn = math.acos(max(-1.0, min(1.0, 0.5 * (float(np.trace(rot0 @ rot.T)) - 1.0))))
            moved = float(np.linalg.norm(pos - pos0)) + self._max_speed * abs(self.epoch_years - epoch0)
            if moved <= SELECT_SLACK_PC and turn <= SELECT_SLACK_RAD and view.limit <= limit0:
                return self._seen_count
        if max(math.atan(view.tan_x), math.atan(view.tan_y)) + SELECT_SLACK_RAD >= 0.5 * math.pi - 1e-3:
            return None
        idx = range_indices(first, count)
        d = self._star_pos[idx]
        finite = ~self._star_inf[idx]
        rel = d - pos
        if self._star_vel is not None and self.epoch_years:
            rel += self._star_vel[idx] * self.epoch_years
        d = np.where(finite[:, None], rel, d)
        length = np.sqrt((d * d).sum(axis=1))
        # a camera turned by at most a moves each plane's unit normal by at most 2 sin(a/2); one moved (or a star
        # that moved) by at most delta moves the star by at most delta relative to it
        delta = np.where(finite, SELECT_SLACK_PC, 0.0)
        reach = 2.0 * math.sin(0.5 * SELECT_SLACK_RAD) * (length + delta) + delta
        planes = frustum_planes(rot, view.tan_x, view.tan_y)
        inside = ((d @ planes.T) >= -reach[:, None]).all(axis=1)
        # and bright enough: the shader's apparent magnitude (the octree's ranges hold fainter stars too), at the
        # nearest the slack allows, against the limit brightened by the slack
        limit = view.limit + SELECT_SLACK_MAG
        dist = np.maximum(length - delta, view.min_distance)
        m = self._star_mag[idx]
        m = np.where(finite, m + 5.0 * np.log10(dist) - 5.0, m)
        keep = inside & (m < limit)
        sel = idx[keep].astype(np.uint32)
        if len(sel):
            self._star_ibo.write(sel.tobytes())
        self._direct_bytes = b""
        self._seen = None if self._direct_vao is None else self._seen_sprites(idx[keep], sel, m[keep], dist[keep])
        self._seen_key = (key, pos, rot.copy(), self.epoch_years, limit)
        self._seen_count = len(sel)
        return self._seen_count

    def _direct_wanted(self) -> bool:
        """Whether this frame may draw its lone stars straight into the display target: nothing but the stars
        lights it (no footprint or local pass), or the stars and diffuse passes that each say where their own
        stars lie (:attr:`diffuse_sprite_stars`: the frame over the diffuse map), it takes the sprite tone map
        (the same count rule as :meth:`_tone_map`), and it is an ordinary frame (not a cube face)."""
        w, h = self.size
        diffuse = bool(self.diffuse_passes)
        return (self.direct_sprites and self._direct_vao is not None and self.sprite_tone
                and self._sprite_tone_vao is not None and not self.footprint_passes
                and not self.local_passes and self.face_scale == 0.0
                and self._cull_total * self.sprite_tone_px <= w * h
                and (not diffuse or (self._direct_sky_vao is not None and self._sky_sprite_prog is not None
                                     and all(p in self.diffuse_sprite_stars for p in self.diffuse_passes))))

    def _other_sprites(self, camera: Camera, rot: np.ndarray) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray]:
        """The diffuse passes' own stars' sprites this frame (:attr:`diffuse_sprite_stars`), placed as
        ``stars.vert`` places them (float64), those that draw something: the data they came from (to tell a
        changed set), centres x, y (px of the guard-banded buffer) and reaches (their radius at this frame's
        brightness, the largest for a star that may show a disc, + :data:`DIRECT_MARGIN_PX`)."""
        s = self.settings
        w, h = self.size
        g = self._guard
        f = 0.5 * h / math.tan(math.radians(s.fov_deg) / 2.0)
        big = min(s.max_radius_px, 0.5 * self._max_point - 1.0)
        cam = np.asarray(camera.position, dtype=np.float64)
        got = [self.diffuse_sprite_stars[p](camera) for p in self.diffuse_passes]
        key = tuple(id(item[0]) if item is not None else None for item in got)
        frame_key = (key, cam.tobytes(), np.asarray(rot, dtype=np.float64).tobytes(), w, h, g, f, big,
                     self._mag_shift, self._mag_limit)
        hit = self._other_last
        if hit is not None and hit[0] == frame_key:  # a held view: the same sprites
            return hit[1]
        xs, ys, rs = [], [], []
        for item in got:
            if item is None or len(item[0]) == 0:
                continue
            pos, mag, radius = item
            rel = pos - cam
            eye = rel @ np.asarray(rot, dtype=np.float64).T
            z = -eye[:, 2]
            front = z > 1e-6
            zs = np.where(front, z, 1.0)
            x = f * eye[:, 0] / zs + (0.5 * w + g)
            y = f * eye[:, 1] / zs + (0.5 * h + g)
            dist = np.maximum(np.sqrt((rel * rel).sum(axis=1)), s.min_distance_pc)
            m = mag + 5.0 * np.log10(dist) - 5.0
            lit = front & (m < self._mag_limit + 1e-3)
            x, y, m, dist, radius = x[lit], y[lit], m[lit], dist[lit], radius[lit]
            rho = np.where(radius > 0.0, radius / dist * f, 0.0)
            reach = sprite_radii(m, s, self._mag_shift, None, big)
            reach = np.where(rho > 0.5 * photometry.DISC_START, big, reach) + DIRECT_MARGIN_PX
            on = ((x + reach > g - 1.0) & (x - reach < g + w + 1.0) & (y + reach > g - 1.0)
                  & (y - reach < g + h + 1.0))
            xs.append(x[on])
            ys.append(y[on])
            rs.append(reach[on])
        out = ((key, np.zeros(0), np.zeros(0), np.zeros(0)) if not xs
               else (key, np.concatenate(xs), np.concatenate(ys), np.concatenate(rs)))
        self._other_last = (frame_key, out, got)  # (the data kept alive: its id stays its own)
        return out

    def _unsplit(self, seen: int) -> tuple[int, int]:
        """Put the selection (``seen`` stars) back in buffer order in the index buffer after a frame of
        :meth:`_split`; its count, and no lone star."""
        if self._direct_bytes and self._seen is not None and self._star_ibo is not None:
            self._star_ibo.write(self._seen[0].tobytes())
            self._direct_bytes = b""
        return seen, 0

    def _seen_sprites(self, idx: np.ndarray, sel: np.ndarray, m: np.ndarray, dist: np.ndarray) -> tuple[Any, ...]:
        """What :meth:`_split` needs of the selection ``sel`` (buffer indices ``idx``; ``m``: each star's
        apparent magnitude at the nearest the selection's slack allows, ``dist`` that distance): positions,
        at-infinity flags, magnitudes, velocities, and each sprite's reach — its radius (:func:`sprite_radii`)
        at the brightest the slack allows (nearest, the limit brightened by :data:`SELECT_SLACK_MAG`; the radius
        grows with the brightness), + :data:`DIRECT_MARGIN_PX`. A star that may show a disc (ρ over half of
        :data:`~spacesim.sky.photometry.DISC_START`) gets the largest radius, so it is never lone."""
        assert self._star_pos is not None and self._star_inf is not None and self._star_mag is not None
        s = self.settings
        f = 0.5 * self.size[1] / math.tan(math.radians(s.fov_deg) / 2.0)  # px_per_rad
        big = min(s.max_radius_px, 0.5 * self._max_point - 1.0)
        radius = self._star_radius[idx] if self._star_radius is not None else np.zeros(len(idx))
        rho = np.where(radius > 0.0, radius / np.maximum(dist, s.min_distance_pc) * f, 0.0)
        reach = sprite_radii(m, s, self._mag_shift + SELECT_SLACK_MAG, None, big)
        reach = np.where(rho > 0.5 * photometry.DISC_START, big, reach) + DIRECT_MARGIN_PX
        return (sel, self._star_pos[idx], self._star_inf[idx], self._star_mag[idx],
                None if self._star_vel is None else self._star_vel[idx], reach)

    def _split(self, camera: Camera, rot: np.ndarray) -> tuple[int, int]:
        """Sort the selection (:meth:`_select`) into the stars whose sprites may meet another's and the lone
        ones, and write them to the index buffer in that order (each part in buffer order), leaving out the stars
        that draw nothing; the two counts.

        Each selected star's sprite is placed as ``stars.vert`` places it (its centre at the frame's camera and
        date, float64) with its reach (:meth:`_seen_sprites`: its radius at the brightest the selection's slack
        allows, + :data:`DIRECT_MARGIN_PX` for the float32 shader's rounding); a star fainter than the shader's
        limit (by 1e-3 mag) or whose square misses the image by a pixel draws nothing (``stars.vert`` drops it)
        and is left out, of the sort and of the draws. Squares
        that share a cell of a :data:`DIRECT_CELL_PX` grid are tested pairwise; a star whose square meets no
        other's is lone. A lone star's pixels then hold its own light alone, which the direct program tone-maps
        as the HDR buffer would hold it; the rest are added into the HDR buffer in their order as before (a lone
        star added nothing to their pixels)."""
        assert self._seen is not None and self._star_ibo is not None
        sel, pos, inf, mag, vel, reach = self._seen
        s = self.settings
        w, h = self.size
        g = self._guard
        rel = pos - np.asarray(camera.position, dtype=np.float64)
        if vel is not None and self.epoch_years:
            rel += vel * self.epoch_years
        rel = np.where(inf[:, None], pos, rel)
        eye = rel @ np.asarray(rot, dtype=np.float64).T
        z = -eye[:, 2]
        front = z > 1e-6
        f = 0.5 * h / math.tan(math.radians(s.fov_deg) / 2.0)  # pixels per unit tangent
        zs = np.where(front, z, 1.0)
        x = f * eye[:, 0] / zs + (0.5 * w + g)
        y = f * eye[:, 1] / zs + (0.5 * h + g)
        dist = np.maximum(np.sqrt((rel * rel).sum(axis=1)), s.min_distance_pc)
        m = np.where(inf, mag, mag + 5.0 * np.log10(dist) - 5.0)
        drawn = (front & (m < self._mag_limit + 1e-3) & (x + reach > g - 1.0) & (x - reach < g + w + 1.0)
                 & (y + reach > g - 1.0) & (y - reach < g + h + 1.0))
        self._direct_over_diffuse = bool(self.diffuse_passes)
        other = self._other_sprites(camera, rot) if self.diffuse_passes else ((), np.zeros(0), np.zeros(0),
                                                                            np.zeros(0))
        last = self._split_last
        if (last is not None and last[0] is self._seen and np.array_equal(drawn, last[1])
                and max(float(np.abs(x - last[2]).max(initial=0.0)), float(np.abs(y - last[3]).max(initial=0.0)))
                <= DIRECT_SLACK_PX and self._others_held(other, last[6])):
            # no star moved by more than the slack its sort allowed for: the same sort holds
            if self._direct_bytes != last[5]:
                self._star_ibo.write(last[5])
                self._direct_bytes = last[5]
            return last[4]
        ids = np.nonzero(drawn)[0]
        # the diffuse passes' stars join the grid after the selection's: a star whose square meets one is crowded
        xs = np.concatenate([x[ids], other[1]])
        ys = np.concatenate([y[ids], other[2]])
        rs = np.concatenate([reach[ids], other[3]]) + DIRECT_SLACK_PX
        cell = DIRECT_CELL_PX
        gw = int((w + 2 * g) // cell) + 3
        gh = int((h + 2 * g) // cell) + 3
        x0 = np.clip(np.floor((xs - rs) / cell) + 1, 0, gw - 1).astype(np.int64)  # (outside: the edge cells)
        x1 = np.clip(np.floor((xs + rs) / cell) + 1, 0, gw - 1).astype(np.int64)
        y0 = np.clip(np.floor((ys - rs) / cell) + 1, 0, gh - 1).astype(np.int64)
        y1 = np.clip(np.floor((ys + rs) / cell) + 1, 0, gh - 1).astype(np.int64)
        nx = x1 - x0 + 1
        n = nx * (y1 - y0 + 1)
        crowded = np.zeros(len(xs), dtype=bool)
        if int(n.sum()) > DIRECT_MAX_ENTRIES:  # sprites too many or too large for the grid: none lone this frame
            return self._sorted(sel, drawn, x, y, np.zeros(len(sel), dtype=bool), other)
        owner = np.repeat(np.arange(len(xs)), n)
        k = np.arange(len(owner)) - np.repeat(np.cumsum(n) - n, n)
        nxo = nx[owner]
        cells = (y0[owner] + k // nxo) * gw + x0[owner] + k % nxo
        counts = np.bincount(cells, minlength=gw * gh)
        shared = counts[cells] > 1
        if shared.any():  # the squares that share a cell: each pair of them tested, all in one go
            c_s = cells[shared]
            order = np.argsort(c_s, kind="stable")
            c_s, o_s = c_s[order], owner[shared][order]
            after = counts[c_s] - 1 - (np.arange(len(c_s)) - np.searchsorted(c_s, c_s))  # later entries in its cell
            if int(after.sum()) > DIRECT_MAX_ENTRIES:  # crowds of squares in a cell: none lone this frame
                return self._sorted(sel, drawn, x, y, np.zeros(len(sel), dtype=bool), other)
            a = np.repeat(np.arange(len(c_s)), after)
            b = a + 1 + np.arange(len(a)) - np.repeat(np.cumsum(after) - after, after)
            i, j = o_s[a], o_s[b]
            near = rs[i] + rs[j]
            meet = (np.abs(xs[i] - xs[j]) < near) & (np.abs(ys[i] - ys[j]) < near)
            crowded[i[meet]] = True
            crowded[j[meet]] = True
        lone = np.zeros(len(sel), dtype=bool)
        lone[ids[~crowded[:len(ids)]]] = True
        return self._sorted(sel, drawn, x, y, lone, other)

    @staticmethod
    def _others_held(other: tuple[Any, np.ndarray, np.ndarray, np.ndarray],
                     last: tuple[Any, np.ndarray, np.ndarray, np.ndarray]) -> bool:
        """Whether the diffuse passes' sprites ``other`` (:meth:`_other_sprites`) still lie inside the squares
        the last sort gave them: the same sets, each centre within :data:`DIRECT_SLACK_PX`, no reach grown."""
        if other[0] != last[0] or len(other[1]) != len(last[1]):
            return False
        if not len(other[1]):
            return True
        return bool(max(float(np.abs(other[1] - last[1]).max()), float(np.abs(other[2] - last[2]).max()))
                    <= DIRECT_SLACK_PX and (other[3] <= last[3]).all())

    def _sorted(self, sel: np.ndarray, drawn: np.ndarray, x: np.ndarray, y: np.ndarray,
                lone: np.ndarray, other: tuple[Any, ...]) -> tuple[int, int]:
        """Write the sort :meth:`_split` made — the drawn stars that are not lone, then the lone ones, of the
        selection ``sel`` — to the index buffer (where it differs), and keep it for the next frames; the counts."""
        assert self._star_ibo is not None
        through = drawn & ~lone
        data = np.concatenate([sel[through], sel[lone]]).tobytes()
        if data != self._direct_bytes:
            self._star_ibo.write(data)
            self._direct_bytes = data
        counts_ = (int(through.sum()), int(lone.sum()))
        self._split_last = (self._seen, drawn, x, y, counts_, data, other)
        return counts_

    def draw_points(self, key: Any, vao: Any, n: int) -> None:
        """Draw the first ``n`` points of ``vao`` (a vertex array of the star program, :attr:`_star_prog`) and
        record them as ``key``'s sprites of this frame (transform feedback, where the context has it): the sprite
        tone map then draws those sprites from the record instead of shading the stars again — the catalogue's
        stars (``"stars"``) and a diffuse pass's own stars (its key in :attr:`diffuse_sprites`)."""
        rec = self._recorder(key, n)
        if rec is None:
            vao.render(moderngl.POINTS, vertices=n)
        elif n > 0:
            assert self._feedback is not None
            self._feedback.record(self._star_prog, vao, rec.buffer, rec.nbytes, ranges=((0, n),))

    def _recorder(self, key: Any, n: int) -> _Record | None:
        """``key``'s record, made or grown to hold ``n`` points and marked as this frame's (None without
        transform feedback)."""
        if self._feedback is None:
            self._records.pop(key, None)
            return None
        rec = self._records.get(key)
        nbytes = max(n, 1) * _RECORD_BYTES
        if rec is None or rec.buffer.size < nbytes:
            if rec is not None:
                for v in (rec.tone_vao, rec.sky_vao, rec.buffer):
                    self.drop(v)
            buffer = self.own(self.ctx.buffer(reserve=nbytes + nbytes // 2))
            progs = (self._points_tone_prog, self._points_sky_prog)
            vaos = [self.own(self.ctx.vertex_array(p_, [(buffer, *_RECORD_FORMAT)])) for p_ in progs]
            rec = self._records[key] = _Record(buffer, vaos[0], vaos[1])
        rec.count = n
        rec.nbytes = n * _RECORD_BYTES
        rec.serial = self._serial
        return rec

    def _recorded(self, key: Any, n: int | None = None) -> _Record | None:
        """``key``'s record of this frame (if it holds ``n`` points, given), else None."""
        rec = self._records.get(key)
        return rec if rec is not None and rec.serial == self._serial and n in (None, rec.count) else None

    def _submit(self, vao: Any) -> None:
        """Draw the last frame's star ranges (all stars with culling off) with ``vao``."""
        if not self.culling or self._culler is None:
            vao.render(moderngl.POINTS, vertices=self._count)
        elif self._draws == 0:
            return
        elif self.multi_draw:
            assert self._indirect is not None
            vao.render_indirect(self._indirect, moderngl.POINTS, count=self._draws)
        else:
            for f0, c0 in self._ranges:
                vao.render(moderngl.POINTS, vertices=c0, first=f0)

    def _tone_map(self, target: moderngl.Framebuffer, stars_drawn: bool,
                  regions: list[tuple[float, float, float, float]] | None = None,
                  footprints: Sequence[FootprintPass] = (), sky: bool = False,
                  overlays: Sequence[tuple[Any, list[tuple[float, float, float, float]]]] = ()) -> None:
        """HDR → the target. Where few stars were drawn, only the pixels their sprites cover are tone-mapped:
        the target is cleared to what the tone map makes of an empty pixel (black, alpha 1), then the same
        stars' sprites are drawn again (same centres, same sprite sizes, the viewport shifted by the guard band)
        with tonemap.frag as fragment shader: from what the star pass recorded of them (:meth:`draw_points`,
        ``sprites.vert``: each point's clip position and size, bit for bit), or, without transform feedback,
        with the star pass's own vertex shader. Every pixel the star pass wrote lies
        in some sprite and gets exactly the full-screen pass's value (the tone map is per pixel, and a pixel
        covered twice gets the same value twice); the rest of the image is black in both. On llvmpipe a
        full-screen pass costs ~3–4 ms at 1280×720 whatever the sky; this costs what the stars cover. The
        ``regions`` the local passes lit (:class:`LocalPass`) are tone-mapped the same way, as rectangles, and
        last, in either case, the ``overlays`` (local passes and their rectangles) by their own ``tone_overlay``.
        The lone stars the star pass left out (:meth:`_split`: a stars-only frame) are drawn in the same pass
        straight into the target by the direct program, their light and this tone map in one fragment; should the
        frame take another tone map after all, they are first added into the HDR buffer (the same buffer).

        ``sky``: the frame's diffuse light is all in :attr:`diffuse_texture` but for the sprites of
        :attr:`diffuse_sprites`. Then an empty pixel is not black but the tone map of the diffuse light alone,
        which is smooth: it is tone-mapped once at the diffuse map's resolution (``DIFFUSE_SKY``), and the
        target is filled with that map upsampled and dithered (``DIFFUSE_FAST``, within one 8-bit level of the
        exact per-pixel value) instead of cleared; the sprites and rectangles are then tone-mapped exactly,
        with the diffuse light added, as above, and so are the ``footprints`` (``tone(..., diffuse=True)``)
        while they cover at most :attr:`footprint_sky_share` of the image. (Without ``sky``, diffuse light is
        tone-mapped full screen, exactly, per pixel.)"""
        assert self._hdr_tex is not None
        w, h = self.size
        g = self._guard
        rects = regions or []
        area = sum(0.25 * (x1 - x0) * (y1 - y0) * (w + 2 * g) * (h + 2 * g)
                   for x0, y0, x1, y1 in [*rects, *(r for _, rs in overlays for r in rs)])
        extra = self._extra_sprites() if sky else []
        count = self._drawn_stars if stars_drawn else 0
        if extra:
            count += sum(min(n, self.diffuse_sprites_seen.get(k, n)) for k, (buf, n) in self.diffuse_sprites.items()
                         if buf is not None and n > 0)
        if sky:
            fp_px = sum(fp.footprint_px() for fp in footprints)
            sprites = (self.sprite_tone and self._sky_sprite_prog is not None and self.diffuse_texture is not None
                       and (not footprints or fp_px <= self.footprint_sky_share * w * h)
                       and count * self.sprite_tone_px + area <= w * h)
        else:
            sprites = (self.sprite_tone and (stars_drawn or bool(footprints)) and self._sprite_tone_vao is not None
                       and (not stars_drawn or count * self.sprite_tone_px + area <= w * h))
        self.last_tone = ("diffuse map" if sky else "sprites") if sprites else "full"
        first, lone = self._direct_span
        late = 0  # lone stars added into the HDR buffer here, tone-mapped as sprites by index below
        if lone and (sky != self._direct_over_diffuse or not sprites or rects or footprints or overlays):
            # the lone stars are drawn directly only over the plain sprite tone map, or over the diffuse map when
            # the sort counted its stars: else into the HDR buffer now (they add to no other sprite's pixels,
            # so it holds what drawing them in the star pass made)
            self._direct_span = (0, 0)
            assert self._hdr_fbo is not None and self._star_elem_vao is not None
            self._hdr_fbo.use()
            with glstate.gl_pass(self.ctx, glstate.STARS):
                self._star_elem_vao.render(moderngl.POINTS, vertices=lone, first=first)
            if sprites and sky and self._sky_sprite_elem_vao is not None:
                late = lone
            elif sprites:  # (no index program for this tone map: the full-screen one)
                sprites = False
                self.last_tone = "full"
            lone = 0
        if footprints and not sprites:  # the sprite tone maps have them add their own light (tone), the full one not
            self._flush_footprints(footprints)
        target.use()
        self._hdr_tex.use(0)
        # A window's own framebuffer is rasterised y-flipped by Mesa, which can round a primitive's edge row
        # differently from the FBO its light pass drew into. Into a window every tone pass is drawn a little wider
        # (WINDOW_PAD_PX: the sprites, the rectangles, the overlays; the deep sky's quads grown about their
        # centres, the ellipse they tone-map the same): every pixel a light pass lit is tone-mapped again, and a
        # pixel it did not light tone-maps to its own exact value — the clear colour (empty HDR), another pass's
        # light, an overlay's glare (none beyond its rectangles: its window ends inside them), or, over the
        # diffuse map, the exact tone map of its diffuse light instead of the map's upsampled, dithered value
        # (within one 8-bit level of it). ``window_direct`` False: into an image of our own, then copied.
        window = target.glo == 0
        copy = window and not self.window_direct
        self.window_pad_px = WINDOW_PAD_PX if window and not copy else 0.0
        if not sprites:
            out = self._ldr_target() if copy and overlays else target
            out.use()
            if self.diffuse_texture is None:
                self._tone_vao.render(moderngl.TRIANGLES, vertices=3)
            else:
                tp, vao = self._tone_pass("diffuse")
                self.diffuse_texture.use(DIFFUSE_UNIT)
                tp["guard"].value = g
                if "diffuse_on" in tp:
                    tp["diffuse"].value = DIFFUSE_UNIT
                    tp["diffuse_extent"].value = (float(w + 2 * g), float(h + 2 * g))
                    tp["diffuse_on"].value = 1.0
                vao.render(moderngl.TRIANGLES, vertices=3)
            if overlays:
                viewport = out.viewport
                out.viewport = (-g, -g, w + 2 * g, h + 2 * g)
                out.use()
                try:
                    for local, _ in overlays:
                        local.tone_overlay(self.ctx, g, self.diffuse_texture is not None)
                finally:
                    out.viewport = viewport
                    out.use()
                if out is not target:
                    self.ctx.copy_framebuffer(target, out)
                    target.use()
            return
        tone_vao = self._sprite_tone_vao
        su = self._sprite_uniforms
        if sky:
            assert self.diffuse_texture is not None
            tone_vao = self._sky_sprite_vao
            su = self._sky_sprite_uniforms
            self._draw_sky_map()
            self._hdr_tex.use(0)
            self.diffuse_texture.use(DIFFUSE_UNIT)
            assert self._sky_sprite_prog is not None
            for prog_ in (self._sky_sprite_prog, self._points_sky_prog):
                if prog_ is not None:
                    prog_["diffuse_extent"].value = (float(w + 2 * g), float(h + 2 * g))
        if stars_drawn or extra:  # (the frame's camera: written by _set_uniforms when stars were drawn)
            cam_hi, cam_lo, rot = self._frame_bytes
            su["cam_hi"].write(cam_hi)
            su["cam_lo"].write(cam_lo)
            su["rot"].write(rot)
        pad = self.window_pad_px  # the sprites' side: 1/16 px wider, as above
        if pad != self._point_pad:
            for u, base in self._point_pad_uniforms:
                u.value = base + pad
            self._point_pad = pad
        out = self._ldr_target() if copy else target
        viewport = out.viewport
        out.use()
        if sky:  # every pixel: the diffuse light's own tone map (exact where HDR holds nothing, but the dither)
            fp_, fvao = self._tone_pass("sky_fast")
            fp_["guard"].value = g
            fp_["diffuse_extent"].value = (float(w + 2 * g), float(h + 2 * g))
            fvao.render(moderngl.TRIANGLES, vertices=3)
        else:
            out.clear(0.0, 0.0, 0.0, 1.0)
        out.viewport = (-g, -g, w + 2 * g, h + 2 * g)
        out.use()
        try:
            with glstate.gl_pass(self.ctx, glstate.TONE_SPRITES):  # gl_PointSize needs PROGRAM_POINT_SIZE
                if lone:  # the lone stars: their light and its tone map in one fragment, where nothing else lit
                    dvao = self._direct_sky_vao if sky else self._direct_vao
                    assert dvao is not None
                    du = self._direct_sky_uniforms if sky else self._direct_uniforms
                    cam_hi, cam_lo, rot = self._frame_bytes
                    du["cam_hi"].write(cam_hi)
                    du["cam_lo"].write(cam_lo)
                    du["rot"].write(rot)
                    if sky:
                        self._direct_sky_prog["diffuse_extent"].value = (float(w + 2 * g), float(h + 2 * g))
                    dvao.render(moderngl.POINTS, vertices=lone, first=first)
                if late:
                    assert self._sky_sprite_elem_vao is not None
                    self._sky_sprite_elem_vao.render(moderngl.POINTS, vertices=late, first=first)
                if stars_drawn:
                    rec = self._recorded("stars")
                    if rec is not None:
                        assert self._feedback is not None
                        self._feedback.replay(rec.sky_vao if sky else rec.tone_vao, rec.count)
                    elif tone_vao is not None:
                        self._submit(tone_vao)
                for vao_, n in extra:
                    vao_.render(moderngl.POINTS, vertices=n)
                if rects:
                    rp, rvao = self._tone_pass("sky_rect" if sky else "rect")
                    if "guard" in rp:
                        rp["guard"].value = g
                    if "diffuse_extent" in rp:
                        rp["diffuse_extent"].value = (float(w + 2 * g), float(h + 2 * g))
                    rp["pad"].value = self.rect_pad()
                    for rect in rects:
                        rp["rect"].value = rect
                        rvao.render(moderngl.TRIANGLE_STRIP, vertices=4)
                for fp in footprints:  # the pixels a footprint pass lit: the same per-pixel tone map
                    fp.tone(self.ctx, g, diffuse=sky)
                for local, _ in overlays:  # last: over whatever else tone-mapped those pixels
                    local.tone_overlay(self.ctx, g, sky)
        finally:
            out.viewport = viewport
            out.use()
        if copy:
            self.ctx.copy_framebuffer(target, out)
            target.use()

    def rect_pad(self) -> tuple[float, float]:
        """:attr:`window_pad_px` in the guard-banded buffer's NDC (x, y): ``rect.vert``'s ``pad`` for the tone
        map being drawn."""
        w, h = self.size
        g = self._guard
        return (2.0 * self.window_pad_px / (w + 2 * g), 2.0 * self.window_pad_px / (h + 2 * g))

    def _flush_footprints(self, footprints: Sequence[FootprintPass]) -> None:
        """Have every footprint pass add the light it kept out of the HDR buffer (``flush_light``, optional):
        behind the bodies drawn already (the buffer's alpha is what they cover)."""
        flushes = [f for f in (getattr(fp, "flush_light", None) for fp in footprints) if f is not None]
        if not flushes:
            return
        assert self._hdr_fbo is not None
        with glstate.gl_pass(self.ctx, glstate.BEHIND):
            for flush in flushes:
                flush(self.ctx, self._hdr_fbo)

    def _overlays(self) -> list[tuple[Any, list[tuple[float, float, float, float]]]]:
        """The local passes with an overlay this frame (:class:`LocalPass`'s ``tone_overlay``) and its
        rectangles."""
        out = []
        for local in self.local_passes:
            regions = getattr(local, "overlay_regions", None)
            rects = regions() if regions is not None else []
            if rects:
                out.append((local, rects))
        return out

    def sky_tone_ready(self) -> bool:
        """Whether every diffuse pass's light is in :attr:`diffuse_texture` but for the sprites it declared in
        :attr:`diffuse_sprites` (then :meth:`_tone_map` may take the diffuse map's own tone map, ``sky``)."""
        return (self.diffuse_texture is not None and bool(self.diffuse_passes)
                and all(p in self.diffuse_sprites for p in self.diffuse_passes))

    def _extra_sprites(self) -> list[tuple[moderngl.VertexArray, int]]:
        """The diffuse passes' star sprites (:attr:`diffuse_sprites`) as VAOs of the sky sprite tone map: over
        what the pass's :meth:`draw_points` recorded this frame, else over its star buffer (shaded again)."""
        out: list[tuple[moderngl.VertexArray, int]] = []
        live: set[int] = set()
        if self._sky_sprite_prog is None:
            return out
        for key, (buf, n) in self.diffuse_sprites.items():
            if buf is None or n <= 0:
                continue
            rec = self._recorded(key, n)
            if rec is not None:
                out.append((rec.sky_vao, n))
                continue
            live.add(buf.glo)
            hit = self._extra_sprite_vaos.get(buf.glo)
            if hit is None or hit[0] is not buf:
                if hit is not None:
                    self.drop(hit[1])
                vao = self.own(self.ctx.vertex_array(
                    self._sky_sprite_prog, [(buf, _VERTEX_FORMAT, *_ATTRIBUTES)], skip_errors=True))
                hit = self._extra_sprite_vaos[buf.glo] = (buf, vao)
            out.append((hit[1], n))
        for key in [k for k in self._extra_sprite_vaos if k not in live]:
            self.drop(self._extra_sprite_vaos.pop(key)[1])
        return out

    def _draw_sky_map(self) -> None:
        """Tone-map :attr:`diffuse_texture` at its own resolution into the sky map (``DIFFUSE_SKY``): per texel
        the display value of the diffuse light alone and its dither's size; left bound to DIFFUSE_SKY_UNIT."""
        diffuse = self.diffuse_texture
        assert diffuse is not None
        if self._sky_map_tex is None or self._sky_map_tex.size != diffuse.size:
            self.drop(self._sky_map_fbo)
            self.drop(self._sky_map_tex)
            self._sky_map_fbo = None
            # float32, not half: llvmpipe's bilinear sample of it is ~15 % cheaper without the half conversion
            tex = self.own(self.ctx.texture(diffuse.size, 4, dtype="f4"))
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = False
            self._sky_map_tex = tex
            self._sky_map_fbo = self.own(self.ctx.framebuffer(color_attachments=[tex]))
        _, sky_map = self._tone_pass("sky_map")
        assert self._sky_map_fbo is not None
        diffuse.use(DIFFUSE_UNIT)
        self._sky_map_fbo.use()
        sky_map.render(moderngl.TRIANGLES, vertices=3)
        self._sky_map_tex.use(DIFFUSE_SKY_UNIT)

    def _tone_pass(self, name: str) -> tuple[Any, moderngl.VertexArray]:
        """The program and (input-less) VAO of the tone-map pass ``name`` of :data:`TONE_PASSES`, made on
        first use."""
        made = self._tone_passes.get(name)
        if made is None:
            vertex, variant, uniforms = TONE_PASSES[name]
            prog = self.own(self.ctx.program(vertex_shader=read_text("shaders", vertex),
                                             fragment_shader=tonemap_source(**variant)))
            for uniform, value in uniforms.items():
                prog[uniform].value = value
            made = self._tone_passes[name] = (prog, self.own(self.ctx.vertex_array(prog, [])))
        return made

    def _ldr_target(self) -> moderngl.Framebuffer:
        """An RGBA8 framebuffer of the image's size for a window's tone map through an image of its own (made on first
        use; :attr:`window_direct` False)."""
        if self._ldr_fbo is None or self._ldr_fbo.size != self.size:
            self.drop(self._ldr_fbo)
            self.drop(self._ldr_rbo)
            self._ldr_fbo = None
            self._ldr_rbo = self.own(self.ctx.renderbuffer(self.size, 4))
            self._ldr_fbo = self.own(self.ctx.framebuffer(color_attachments=[self._ldr_rbo]))
        return self._ldr_fbo

    @property
    def frame_stops(self) -> float:
        """The exposure stops (``]``/``[`` and the eye's adaptation) the last frame was drawn with; 0 before
        the first. Passes that must match the stars' exposure (the galaxy's diffuse light) read it here."""
        return self._frame_stops

    def _static_uniforms(self, target_size: tuple[int, int]) -> dict[str, Any]:
        """The uniforms that change only with the settings or the target size."""
        s = self.settings
        w, h = target_size
        g = self._guard
        photo = photometry.star_uniforms(s)  # gate and glow_flux (mag_shift/mag_limit: per stops, below)
        return {
            "viewport": (float(w + 2 * g), float(h + 2 * g)),
            "guard": float(g),
            "inner": (float(w), float(h)),
            "px_per_rad": 0.5 * h / math.tan(math.radians(s.fov_deg) / 2.0),
            "sigma": s.psf_sigma,
            "glow_gain": s.glow_gain,
            "glow_max": s.glow_max,
            "glow_flux": photo["glow_flux"],
            "glow_radius": s.glow_radius,
            "core_k": -0.5 / s.psf_sigma**2 / math.log(2.0),
            "threshold": THRESHOLD,
            "saturation": s.saturation,
            "max_radius": min(s.max_radius_px, 0.5 * self._max_point - 1.0),
            "min_distance": s.min_distance_pc,
            "gate": photo["gate"],
            "face_scale": float(self.face_scale),
        }

    def _guarded_projection(self, w: int, h: int) -> np.ndarray:
        """The projection onto the guard-banded buffer: same pixel scale, so the inner ``w × h`` region
        is exactly the image ``perspective(fov, w / h)`` makes (tan(fov'/2) = tan(fov/2)·(h + 2g)/h)."""
        g = self._guard
        half = math.atan(math.tan(math.radians(self.settings.fov_deg) / 2.0) * (h + 2 * g) / h)
        return perspective(math.degrees(2.0 * half), (w + 2 * g) / (h + 2 * g))

    def _set_uniforms(self, camera: Camera, target_size: tuple[int, int], rot: np.ndarray | None = None,
                      stops: float = 0.0) -> None:
        """Per frame: rotation and camera position; the rest only when settings or size changed.

        Uniform handles are looked up once (``name in prog`` walks every member of the program);
        the static values are compared as one tuple and written only when it differs from the last
        one written, the projection likewise. Same values, same bits as writing them every frame.
        """
        s = self.settings
        w, h = target_size
        u = self._uniforms
        key = (w, h, self.face_scale, *vars(s).values())  # every setting: a new knob is never left out
        if key != self._static_key:
            proj = gl_bytes(self._guarded_projection(w, h))
            for uu in self._uniform_sets:
                for name, value in self._static_uniforms(target_size).items():
                    if name in uu:
                        uu[name].value = value
                if "proj" in uu:
                    uu["proj"].write(proj)
            self._static_key = key
        cam_hi, cam_lo = split_hi_lo(camera.position)
        frame = (cam_hi.tobytes(), cam_lo.tobytes(), gl_bytes(camera.orientation_matrix() if rot is None else rot))
        self._frame_bytes = frame  # the sprite tone map writes the same bytes to its program (_tone_map)
        u["cam_hi"].write(frame[0])
        u["cam_lo"].write(frame[1])
        u["rot"].write(frame[2])
        if self.epoch_years != self._written_epoch:
            for uu in self._uniform_sets:
                if "epoch_years" in uu:
                    uu["epoch_years"].value = self.epoch_years
            self._written_epoch = self.epoch_years
        for uu in self._uniform_sets:
            if "hide" in uu:
                uu["hide"].value = tuple(float(v) for v in self.hide)
            if "cover" in uu:
                uu["cover"].value = tuple(float(v) for v in self.cover)
        if (key, stops) != self._photo_key:  # the exposure state: rewritten only when it changes
            photo = photometry.star_uniforms(s, None, stops)
            for uu in self._uniform_sets:  # the sprite tone maps run the same vertex stage
                if "mag_shift" in uu:
                    uu["mag_shift"].value = photo["mag_shift"]
                    uu["mag_limit"].value = photo["mag_limit"]
            self._mag_limit = photo["mag_limit"]
            self._mag_shift = photo["mag_shift"]
            self._photo_key = (key, stops)

    def render(self, camera: Camera, target: moderngl.Framebuffer, stops: float = 0.0) -> None:
        """Draw the stars seen from ``camera`` into ``target`` (final sRGB 8-bit colour).

        ``stops`` is the view's exposure state in photographic stops (the ``]``/``[`` keys and the eye's
        adaptation, ``Simulation.view_stops``): every star is drawn 2^stops times brighter on the
        perceptual scale of ``spacesim.sky.photometry``, its limit included.
        A non-finite camera pose draws an empty (black) sky and sets :attr:`empty_reason`.

        Frame order: clear the linear RGBA16F buffer; the stars (additive); each of
        :attr:`diffuse_passes` (additive, same buffer — the place for diffuse light such as the Milky
        Way); the tone map into ``target``.
        """
        if self._released:
            raise RuntimeError("StarRenderer.render() after release()")
        if self.guard_px(self.size) != self._guard:  # max_radius_px was changed since the last frame
            self.resize(self.size)
        assert self._hdr_fbo is not None and self._hdr_tex is not None
        ctx = self.ctx
        rot = camera.orientation_matrix()
        finite = bool(np.isfinite(rot).all() and np.isfinite(camera.position).all())
        self.empty_reason = None if finite else (
            "the camera pose is not finite (the matrix camera has degenerated): drawing an empty sky"
        )
        self._serial += 1  # the records of earlier frames are stale from here
        self._direct_span = (0, 0)  # no lone stars drawn yet
        ctx.enable_only(glstate.OPAQUE.flags)  # GL state per pass: spacesim.gpu.state
        self._hdr_fbo.use()
        self._hdr_fbo.clear(0.0, 0.0, 0.0, 0.0)
        self._frame_stops = float(stops)  # also when no star is drawn: the diffuse light follows it
        drawn = finite and self._star_vao is not None
        # a local pass that draws an opaque globe over the stars says which of them it covers (LocalPass)
        covers = [getattr(p, "star_cover", None) for p in self.local_passes] if finite else []
        got = [fn(camera, float(stops)) for fn in covers if fn is not None]
        self.cover = next((c for c in got if c is not None), (0.0, 0.0, 0.0, 0.0))
        self._write_velocity(self.velocity)
        self.doppler_texture.use(DOPPLER_UNIT)
        if drawn:
            self._set_uniforms(camera, self.size, rot, stops)
            with glstate.gl_pass(ctx, glstate.STARS):
                self._draw_stars(camera, rot)
        diffuse = finite and bool(self.diffuse_passes)
        footprints = list(self.footprint_passes) if finite else []
        if diffuse or footprints:  # -- diffuse light: additive into the HDR buffer
            with glstate.gl_pass(ctx, glstate.DIFFUSE):
                for pass_ in self.diffuse_passes:
                    pass_(ctx, camera, self._hdr_fbo, self.settings)
                for fp in footprints:
                    fp.add_light(ctx, camera, self._hdr_fbo, self.settings)
        regions: list[tuple[float, float, float, float]] = []
        if finite and self.local_passes:  # -- light over known rectangles (the Solar System's bodies)
            with glstate.gl_pass(ctx, glstate.DIFFUSE):
                for local in self.local_passes:
                    local.draw_into(ctx, camera, self._hdr_fbo, self.settings)
                    regions.extend(local.regions())
        if regions:  # a local pass may tone-map the whole image (below): the footprints' light all in HDR first
            self._flush_footprints(footprints)
        for local in self.local_passes if finite else ():  # a local pass may draw the tone-mapped image itself
            tone_image = getattr(local, "tone_image", None)
            if tone_image is not None and tone_image(target, self._hdr_tex, self._guard, self.diffuse_texture):
                self.last_tone = "full"
                return
        # diffuse light lights pixels no star sprite covers: then only the full-screen tone map is exact —
        # unless each such pass can tone-map the pixels it lit itself (a FootprintPass)
        own = any(fp.wants_full_tone() for fp in footprints)
        full = diffuse or own
        overlays = self._overlays() if finite else []
        if diffuse and not own and self.sky_tone_ready():
            self._tone_map(target, drawn, regions, footprints, sky=True, overlays=overlays)
        elif full or not footprints:
            self._flush_footprints(footprints)
            self._tone_map(target, drawn and not full, regions, overlays=overlays)
        else:
            self._tone_map(target, drawn, regions, footprints, overlays=overlays)
