"""The deep-sky objects in the renderer: glows and globular clusters' stars added to a StarRenderer's HDR buffer.

:class:`DeepSkyLayer` is a light layer (``spacesim.render.layer``) and a
:class:`~spacesim.render.starfield.FootprintPass` of the star renderer: after the stars, before the tone map,

1. every glow of :func:`spacesim.deepsky.light.glows` in front of the camera and bright enough to show
   (its peak above ≈ 2/255 of display, where the star sprites are cut too) is one instanced quad
   (``shaders/deepsky.vert``/``deepsky.frag``, one program per kind of glow, drawn run by run: :func:`for_kind`,
   :func:`kind_runs`; those off the image left out, the rest grouped by kind where their boxes on the image do
   not meet, in the glows' order where they do: :func:`kind_order`, the same image bit for bit),
   camera-relative in float64 on the CPU and scaled by its distance (Mpc galaxies and a camera inside a
   disc both stay in float range), at the galaxy layer's photometry: mean radiance × the star model's gain
   at its knee × the solid angle of a reference pixel × exposure · 2^stops (``spacesim.render.galaxy``);
   a glow smaller than a pixel is widened to one with its flux kept; a glow smaller than
   :data:`POINT_PX` is a point source, culled on the CPU when it is fainter than the stars' limit; a glow with
   no distance (drawn at infinity) has its light weighted by
   :func:`~spacesim.deepsky.catalog.unplaced_weight` of the camera's distance from the Sun (gone far from it);
2. over the Milky Way's diffuse map (:attr:`StarRenderer.diffuse_texture`, the galaxy's light at
   1/:data:`~spacesim.render.galaxy.LOW_RES` of the resolution, which every tone map of the frame reads: the fast
   fill, the exact sprites and rectangles, the exact full-screen pass), a glow whose finest feature
   (:func:`feature_scale`) spans :data:`LOW_FEATURE_PX` of its texels is drawn into that map (in linear light, the
   HDR buffer's units, the same view), so its quad needs no tone map of its own and no footprint
   (:attr:`DeepSkyLayer.into_map`) — a large disc's sharp bulge and the inside of its arms apart, at full
   resolution (:func:`inner_radius`), its light and tone map in one pass over the polygon round the circle of
   its middle beyond which its light rounds to nothing (:func:`middle_reach`; ``shaders/deepsky_fused.frag`` with
   the diffuse light), reading the HDR buffer only under the other glows' boxes where it holds nothing else
   (:meth:`DeepSkyLayer._hdr_only_glows`); and there a full-resolution glow whose box meets no other's
   (:data:`APART`) has its light added in its tone map too, one pass for two; within one 8-bit level of the exact
   image on all but a few tenths of a percent of the glow's pixels (tested). Without the map, with
   :attr:`DeepSkyLayer.reduction` > 1 (not the default: slower on llvmpipe, measured), the same glows are drawn
   into a buffer of the layer's own at 1/reduction and added in bilinearly upsampled over their quads
   (``shaders/deepsky_up.frag``); the light is the same within 2 % (tested); the rest, small or sharp, at full
   resolution;
3. the stars of the globular clusters close enough for their brightest giants to reach the limit, through
   the star renderer's own program (the glow then carries only the share not drawn as points).

The quads are re-computed only when the camera has moved, the exposure changed or the view turned past the
cone they were made for (:data:`TURN`); a moving camera re-makes only the glows near the view, from rows found
once for a ball around its position (:data:`BALL`). The glows' light stays out of the HDR buffer's guard band.
The renderer keeps its sprite tone map: the layer tone-maps its quads' pixels with ``tonemap.frag`` (its
diffuse input compiled out: :func:`spacesim.render.starfield.tonemap_source` without the diffuse light) and its
cluster stars with the renderer's sprite tone program (:meth:`DeepSkyLayer.tone`). Over the stars alone the
largest glow on the image (its quad at least :data:`FUSE_PX` pixels) is not drawn into the HDR buffer: its
light is added, as the blend would add it, in the one pass that tone-maps its ellipse after everything else
(``shaders/deepsky_fused.frag``, :func:`fused_source`), drawn over a polygon round the circle beyond which its
light rounds to nothing on a black sky (:func:`dark_reach`, :data:`POLY_SIDES`) — within one 8-bit level of the
two passes' image on all pixels, off by one on a few (tested); a frame the renderer tone-maps otherwise has it
drawn into the HDR buffer first (:meth:`DeepSkyLayer.flush_light`). Over the Milky Way's own tone map (the
renderer's fast path for a galaxy frame) the same with the diffuse light added, while the quads cover at most
:data:`spacesim.render.starfield.FOOTPRINT_SKY_SHARE` of the image (:meth:`DeepSkyLayer.footprint_px`).
"""
from __future__ import annotations

import contextlib
import dataclasses
import functools
import math
import re
from collections.abc import Iterator
from typing import Any

import moderngl
import numpy as np

from spacesim.core import arraycache
from spacesim.core.resources import read_text
from spacesim.deepsky import light as dl
from spacesim.deepsky.catalog import GALACTIC_FADE_PC, DeepSkyCatalog, load_catalog, unplaced_weight
from spacesim.galaxy import model as gm
from spacesim.galaxy import stars as gs
from spacesim.gpu import state as glstate
from spacesim.gpu.objects import GLOwner, gl_bytes, split_hi_lo
from spacesim.render import starfield as render_mod
from spacesim.render.galaxy import DISPLAY_PER_FLUX, LOW_RES, OMEGA_REF
from spacesim.render.layer import Frame, RenderTarget, Stage
from spacesim.render.starfield import StarRenderer
from spacesim.sky import photometry
from spacesim.sky.stars import StarField

__all__ = ["DeepSkyLayer", "dark_reach", "ellipse_only", "envelope", "feature_scale", "for_kind", "fused_source",
           "inner_radius", "kind_order", "kind_runs", "middle_envelope", "middle_reach", "polygon_source"]

_LUM = np.array([0.2126, 0.7152, 0.0722])
_FORMAT = "3f 3f 3f 3f 4f 4f/i"
_ATTRS = ("centre", "major", "minor", "radiance", "shape", "shape2")
#: the brightest member of an old cluster (M_V): its stars are generated once it can reach the limit
_BRIGHTEST_MEMBER = -3.0
#: the glows' sets of quads: drawn at the image's resolution, into the reduced-resolution buffer, the frame's
#: largest glow over the stars alone, its light added in its own tone map (:data:`FUSE_PX`), and over the diffuse
#: map the full-resolution glows whose boxes on the image meet no other's, each tone-mapped with its light in one
#: pass where the HDR buffer holds no light but the glows' (:meth:`DeepSkyLayer._hdr_only_glows`)
FULL, LOW, FUSED, APART = 0, 1, 2, 3
#: over the stars alone (no diffuse light), the largest glow on the image, when its quad covers at least this
#: many pixels, is not drawn into the HDR buffer: its light is added in the pass that tone-maps its ellipse
#: (``shaders/deepsky_fused.frag``), one pass over its pixels instead of two — within one 8-bit level of the
#: two passes' image (tested). :attr:`DeepSkyLayer.fuse`; a frame tone-mapped otherwise draws it as the others
FUSE_PX = 4000.0
#: how much (a share of its semi-axes) a glow's quad grows about its centre in a tone map drawn into a window's
#: own framebuffer (:meth:`DeepSkyLayer.tone`): its edge moves out past every pixel the glow lit, more than the
#: few 1/256-px steps by which a y-flipped rasterisation can place it differently (a glow is at least a pixel
#: across); the glow's ellipse within the quad, and the light it adds, stay the same
WINDOW_QUAD_PAD = 1.0 / 32.0
#: a glow is drawn at the reduced resolution when its finest feature (:func:`feature_scale`, in units of
#: the semi-axes) spans at least this many reduced-resolution pixels along its projected semi-minor axis
LOW_FEATURE_PX = 2.0
#: a large disc's bulge is drawn apart, at full resolution, over this share of the disc's quad (its
#: exponential core, scale 0.045, keeps 99.6 % of its light inside; a bar stretches it along x)
BULGE_REACH = 0.35
#: a large disc's arms wind ever tighter toward its centre (a log spiral of pitch 15°: the pattern's wavelength
#: at radius r is ARM_WAVE · r, in units of the semi-axes); the disc goes to the reduced resolution only beyond
#: the radius r0 where a wavelength spans ARM_TEXELS reduced pixels along its minor axis, faded in from r0 to
#: 2 r0, the rest at full resolution with its bulge (its quad at least 2 r0 of the disc's; :func:`inner_radius`)
ARM_WAVE = 2.0 * math.pi / math.hypot(2.0 / math.tan(math.radians(15.0)), 2.0)
ARM_TEXELS = 3.0
#: a disc whose inner part (2 r0) would reach further than this share of its semi-axes stays whole, at full
#: resolution
INNER_MAX = 0.8
#: a glow whose projected semi-major axis is below this many pixels is a point source: dropped when its
#: magnitude seen from the camera is fainter than the stars' limit (as a star of that magnitude is)
POINT_PX = 1.5
#: a moving camera's glows are made only for those that can reach into a cone this much wider (radians) than the
#: view: the view may turn by up to this before they are made again (:meth:`DeepSkyLayer._candidates`)
TURN = 0.25
#: a moving camera's glows to re-make are found again once it has moved this share of the distance to the nearest
#: glow (until then, the rows found for every position that near: :meth:`DeepSkyLayer._rows_near`)
BALL = 0.01
#: the texture unit of the reduced-resolution buffer while it is added in
LOW_UNIT = 7
#: the glows' kinds (``Glows.params[:, 0]``), each drawn by its own program (:func:`for_kind`)
KINDS = (dl.DISC, dl.SPHEROID, dl.NEBULA, dl.CLUSTER)
#: the fused glow is drawn over a regular polygon of this many sides round the circle in (s, t) beyond which its
#: light is too faint to show (:func:`dark_reach`), not over its whole quad: llvmpipe shades a pixel it discards
#: as fully as one it keeps, and the quad's corners are a fifth of it (12 sides: 2.3 % over the circle's area;
#: more sides, more shared edges, each 4×4 block an edge crosses shaded once for either triangle: 10–16 sides
#: measured alike). The other glows' footprint tone map stays on their quads: small on the image, their
#: polygons' extra triangles cost more than their corners (measured)
POLY_SIDES = 12
#: light (any channel, linear) that the tone map cannot raise above a quarter of the first 8-bit level over a
#: black pixel: the tone curve is at most the identity, the sRGB curve 12.92 × below its knee, and a level is
#: 1/255 — the fused glow's light beyond :func:`dark_reach` is below it, so it rounds to nothing there
DARK_LIGHT = 0.25 / (255.0 * 12.92)
#: a frame with no stars in its HDR buffer (none drawn, no cluster's): the fused glow is drawn without reading the
#: buffer, and again with it over the boxes of at most this many other glows that meet its own (their light is
#: in the buffer there); more such glows, one pass reading it everywhere
FETCH_RECTS = 8


def feature_scale(params: np.ndarray) -> np.ndarray:
    """The finest scale of each glow's profile in units of its semi-axes (``Glows.params`` rows): the outer
    fade's 0.2 (a disc's bulge is drawn apart), a King cluster's core radius 10^−c of its tidal one.

    >>> feature_scale(np.array([[0.0] * 8, [3.0, 0, 0, 0, 0, 2.0, 0, 0]])).tolist()
    [0.2, 0.01]
    """
    return np.where(params[:, 0] == dl.CLUSTER, np.minimum(0.2, 10.0 ** -params[:, 5]), 0.2)


def inner_radius(b_px: np.ndarray, arms: np.ndarray, reduction: float) -> np.ndarray:
    """The radius r0 (units of the semi-axes) inside which a disc of semi-minor axis ``b_px`` pixels whose arms
    have amplitude ``arms`` stays at full resolution when drawn at 1/``reduction`` (:data:`ARM_TEXELS`); 0
    without arms.

    >>> inner_radius(np.array([200.0, 200.0]), np.array([0.35, 0.0]), 6.0).round(3).tolist()
    [0.111, 0.0]
    """
    b = np.maximum(np.asarray(b_px, dtype=np.float64), 1e-300)
    return np.where(np.asarray(arms) != 0.0, ARM_TEXELS * reduction / (ARM_WAVE * b), 0.0)


def envelope(kind: int, r: np.ndarray, bulge: float = 0.2, arms: float = 0.0, bar: float = 0.0,
             king_c: float = 1.5) -> np.ndarray:
    """An upper bound of :func:`spacesim.deepsky.light.profile` over the circle of radius ``r`` (in units of the
    semi-axes), non-increasing in ``r``: the arms at their crest (1 + |arms|), a barred bulge at its longest
    axis (its radius at least r / (1 + 2.5 bar)), a nebula's lumps at 1.

    >>> r = np.array([0.0, 0.5, 1.0])
    >>> bool(np.all(np.diff(envelope(0, r, bulge=0.3, arms=0.35)) <= 0)), float(envelope(1, r)[-1])
    (True, 0.0)
    """
    r = np.asarray(r, dtype=np.float64)
    edge = np.clip((1.0 - r) / 0.2, 0.0, 1.0)
    edge = edge * edge * (3.0 - 2.0 * edge)
    if kind == dl.DISC:
        disc = np.exp(-r / 0.22) * (1.0 + abs(arms))
        core = np.exp(-r / (1.0 + 2.5 * max(bar, 0.0)) / 0.045)
        return np.asarray(((1.0 - bulge) * disc / 0.08846 + bulge * core / 0.00405) * edge)
    if kind == dl.SPHEROID:
        return np.asarray(np.exp(-r / 0.2) * edge)
    if kind == dl.NEBULA:
        return np.asarray(np.exp(-2.5 * r * r) * edge)
    return np.asarray(dl.king_projected(np.minimum(r, 1.0), 1.0 / 10.0 ** king_c, 1.0) * edge)


def dark_reach(row: np.ndarray) -> float:
    """The radius in (s, t) beyond which a glow's light (an instance row of ``deepsky.vert``'s attributes, 20
    floats) stays under :data:`DARK_LIGHT` in every channel (:func:`envelope`, on a grid of 1/256; an emission
    nebula's teal centre can raise a channel to 1.12 × the luminance, so its light counts 1.12 ×).

    >>> row = np.zeros(20); row[9:12] = 1e-3; row[12] = 1.0; row[18] = 1.0  # a faint spheroid
    >>> 0.5 < dark_reach(row) < 1.0, dark_reach(row * 0.0)
    (True, 0.0)
    """
    kind = int(row[12])
    light = float(np.max(row[9:12])) * float(row[18]) * (1.12 if kind == dl.NEBULA else 1.0)
    env = _envelope_grid(kind, float(row[13]), float(row[14]), float(row[15]), float(row[17]))
    over = np.flatnonzero(light * env >= DARK_LIGHT)  # non-increasing: below from the point after the last over on
    return 0.0 if not len(over) else min(int(over[-1]) + 1, len(env) - 1) / (len(env) - 1)


def middle_envelope(r: np.ndarray, bulge: float, arms: float, bar: float, r0: float) -> np.ndarray:
    """An upper bound of the light of a disc's middle (``deepsky.frag``'s part 2 + r0/2: its bulge and its disc
    faded out from r0 to 2 r0) over the circle of radius ``r`` (units of the semi-axes), non-increasing in ``r``:
    :func:`envelope`'s disc and bulge, the disc weighted by 1 − smoothstep(r0, 2 r0, r) (none without arms, r0 = 0).

    >>> r = np.array([0.0, 0.3, 0.45])
    >>> m = middle_envelope(r, 0.3, 0.35, 0.0, 0.2)
    >>> bool(np.all(np.diff(m) <= 0)), bool(m[-1] < 1e-2 * envelope(0, r, bulge=0.3, arms=0.35)[-1])
    (True, True)
    """
    r = np.asarray(r, dtype=np.float64)
    edge = np.clip((1.0 - r) / 0.2, 0.0, 1.0)
    edge = edge * edge * (3.0 - 2.0 * edge)
    if r0 > 0.0:
        f = np.clip((r - r0) / r0, 0.0, 1.0)
        inner = 1.0 - f * f * (3.0 - 2.0 * f)
    else:
        inner = np.zeros_like(r)
    disc = np.exp(-r / 0.22) * (1.0 + abs(arms)) * inner
    core = np.exp(-r / (1.0 + 2.5 * max(bar, 0.0)) / 0.045)
    return np.asarray(((1.0 - bulge) * disc / 0.08846 + bulge * core / 0.00405) * edge)


@functools.lru_cache(maxsize=256)
def _middle_grid(bulge: float, arms: float, bar: float, r0: float) -> np.ndarray:
    """:func:`middle_envelope` at r = 0, 1/256, ..., 1 (a moving camera's frames re-make the middle's reach)."""
    env = middle_envelope(np.linspace(0.0, 1.0, 257), bulge, arms, bar, r0)
    env.setflags(write=False)
    return env


def middle_reach(row: np.ndarray) -> float:
    """For a disc's middle (an instance row of ``deepsky.vert``'s attributes whose part is 2 + r0/2), the radius in
    the coordinates of its own quad (``deepsky.vert`` scales the quad to the middle's half-sides, BULGE_REACH
    stretched by a bar and at least 2 r0) beyond which its light stays under :data:`DARK_LIGHT` in every channel
    (:func:`middle_envelope` on a grid of 1/256, then divided by the shorter half-side: a point at radius ρ of the
    middle's quad lies at least ρ × that from the centre). Above 1 the polygon round it would leave the quad.

    >>> row = np.zeros(20); row[9:12] = 1e-3; row[12:16] = (0, 0.3, 0.35, 0.0); row[18] = 1.0; row[19] = 2.1
    >>> 0.9 < middle_reach(row) < 1.0, middle_reach(row * 10.0) > 1.0, middle_reach(row * 0.0)
    (True, True, 0.0)
    """
    part = float(row[19])
    frac = part - math.floor(part)
    r0, inner = 2.0 * frac, 4.0 * frac
    bar = float(row[15])
    light = float(np.max(row[9:12])) * float(row[18])
    env = _middle_grid(float(row[13]), float(row[14]), bar, r0)
    over = np.flatnonzero(light * env >= DARK_LIGHT)
    if not len(over):
        return 0.0
    reach = min(int(over[-1]) + 1, len(env) - 1) / (len(env) - 1)
    half = min(1.0, max(BULGE_REACH * (1.0 + 2.5 * bar), inner), max(BULGE_REACH, inner))
    return reach / half


@functools.lru_cache(maxsize=256)
def _envelope_grid(kind: int, bulge: float, arms: float, bar: float, king_c: float) -> np.ndarray:
    """:func:`envelope` at r = 0, 1/256, ..., 1 (a moving camera's frames re-make the fused glow's reach)."""
    env = envelope(kind, np.linspace(0.0, 1.0, 257), bulge=bulge, arms=arms, bar=bar, king_c=king_c)
    env.setflags(write=False)
    return env


def polygon_source(vert: str, sides: int = POLY_SIDES) -> str:
    r"""``deepsky.vert``'s source drawing a regular polygon of ``sides`` round the circle of radius ``reach`` (a
    uniform) in (s, t) instead of the quad: ``POLY`` defined after the ``#version`` line.

    >>> polygon_source("#version 330 core\nvoid main() {}").splitlines()[1]
    '#define POLY 12'
    """
    head, _, rest = vert.partition("\n")
    return f"{head}\n#define POLY {int(sides)}\n{rest}"


def fused_source(kind: int, hdr: bool = True, diffuse: bool = False) -> str:
    r"""The fragment shader of the fused pass for the glows of one ``kind`` (``shaders/deepsky_fused.frag``):
    ``tonemap.frag``'s functions (its program without diffuse light, up to its first ``main``), ``deepsky.frag``'s
    (``FUSED`` and ``KIND`` defined: its ``glow_light`` without its ``main``), then that file's ``main`` — the
    same profile and the same ``display()`` as the two passes. Without ``hdr`` (``NO_HDR`` defined) it reads no HDR
    texel and adds its light to nothing: for the pixels where the buffer holds no light (the same value there).
    With ``diffuse`` (``FUSED_DIFFUSE``: the functions of ``tonemap.frag``'s program with the diffuse light) it adds
    the diffuse light as the exact tone map does.

    >>> src = fused_source(0)
    >>> src.splitlines()[0], src.count("\n#version"), "#define FUSED\n#define KIND 0\n" in src
    ('#version 330 core', 0, True)
    >>> "#define FUSED_DIFFUSE" in fused_source(0, diffuse=True), "#define NO_DIFFUSE" in fused_source(0, diffuse=True)
    (True, False)
    """
    head, sep, _ = render_mod.tonemap_source(diffuse=diffuse).partition("#if defined(DIFFUSE_SKY)")
    if not sep:
        raise ValueError("fused_source: tonemap.frag has no DIFFUSE_SKY variant to stop at")
    _version, _, glow = read_text("shaders", "deepsky.frag").partition("\n")
    defines = (f"#define FUSED\n#define KIND {int(kind)}\n" + ("" if hdr else "#define NO_HDR\n")
               + ("#define FUSED_DIFFUSE\n" if diffuse else ""))
    return f"{head}{defines}{glow}\n{read_text('shaders', 'deepsky_fused.frag')}"


def ellipse_only(frag: str) -> str:
    r"""A fragment shader's source that draws only inside the glow's ellipse (``st``, the quad's coordinates,
    inside the unit circle): the glow adds no light in the quad's corners (``deepsky.frag`` discards them
    too), so its tone map need not touch them. The shader's own code is unchanged.

    >>> print(ellipse_only("#version 330 core\nout vec4 f;\nvoid main() {\n    f = vec4(1.0);\n}"))
    #version 330 core
    in vec2 st;
    out vec4 f;
    void main() {
        if (dot(st, st) >= 1.0) discard;  // the quad's corners: no glow there
        f = vec4(1.0);
    }
    """
    head, _, rest = frag.partition("\n")
    guard = "    if (dot(st, st) >= 1.0) discard;  // the quad's corners: no glow there\n"
    body = re.sub(r"void main\(\) \{\n", lambda m: m.group(0) + guard, rest, count=1)
    if body == rest:
        raise ValueError("ellipse_only: no 'void main() {' in the shader")
    return f"{head}\nin vec2 st;\n{body}"


def for_kind(frag: str, kind: int) -> str:
    r"""``deepsky.frag``'s source for the glows of one ``kind`` only: ``KIND`` defined after the ``#version``
    line, so the compiler drops the other kinds' branches (llvmpipe evaluates every branch of an ``if`` for
    every pixel, masked, so a shader that reads its kind per instance pays for all four profiles).

    >>> print(for_kind("#version 330 core\nvoid main() {}", 2))
    #version 330 core
    #define KIND 2
    void main() {}
    """
    head, _, rest = frag.partition("\n")
    return f"{head}\n#define KIND {int(kind)}\n{rest}"


def kind_runs(kinds: np.ndarray) -> list[tuple[int, int, int]]:
    """The runs of equal kind in a sequence of glows, as (kind, first, count): drawn run by run, each by its
    kind's program, the glows are blended in their order (the same sums, to the bit, in the fp16 buffer).

    >>> kind_runs(np.array([0.0, 1.0, 1.0, 0.0]))
    [(0, 0, 1), (1, 1, 2), (0, 3, 1)]
    >>> kind_runs(np.zeros(0))
    []
    """
    k = np.asarray(kinds).astype(np.int64)
    if len(k) == 0:
        return []
    starts = np.concatenate([[0], np.flatnonzero(k[1:] != k[:-1]) + 1])
    ends = np.concatenate([starts[1:], [len(k)]])
    return [(int(k[a]), int(a), int(b - a)) for a, b in zip(starts, ends, strict=True)]


def kind_order(kinds: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """An order of the glows (their kinds and their boxes on the image, x0, y0, x1, y1) that draws them in few runs
    of one kind (:func:`kind_runs`: one draw each) while every two whose boxes meet keep their order: each pixel
    then gets the same glows blended in the same order into the fp16 buffer, the same sums, the same image bit for
    bit. Greedy: the glows free to go (all that must precede them gone) of the current kind, in their order, until
    none is left; then the kind of the first glow free to go (their own order where that makes more runs).

    >>> far = np.array([[0, 0, 1, 1], [3, 3, 4, 4], [6, 6, 7, 7], [9, 9, 10, 10]])
    >>> kind_order(np.array([0, 1, 0, 1]), far).tolist()  # apart: grouped by kind
    [0, 2, 1, 3]
    >>> kind_order(np.array([0, 1, 0]), np.array([[0, 0, 2, 2], [1, 1, 3, 3], [1, 1, 3, 3]])).tolist()
    [0, 1, 2]
    """
    k = np.asarray(kinds)
    n = len(k)
    runs = len(kind_runs(k))
    if runs <= len(set(k.tolist())):  # one run per kind already
        return np.arange(n, dtype=np.int64)
    b = np.asarray(boxes, dtype=np.float64)
    meet = ((b[:, None, 0] <= b[None, :, 2] + 1.0) & (b[None, :, 0] <= b[:, None, 2] + 1.0)
            & (b[:, None, 1] <= b[None, :, 3] + 1.0) & (b[None, :, 1] <= b[:, None, 3] + 1.0))
    before = np.triu(meet, 1)  # before[i, j]: i < j and their boxes meet (a pixel apart counts): i goes first
    waiting = before.sum(axis=0)
    done = np.zeros(n, dtype=bool)
    out: list[int] = []
    kind = k[0] if n else 0
    while len(out) < n:
        free = np.flatnonzero(~done & (waiting == 0))
        same = free[k[free] == kind]
        if not len(same):
            kind = k[free[0]]
            continue
        out.extend(same.tolist())  # all free at once: none of them waits for another
        done[same] = True
        waiting -= before[same].sum(axis=0)
    order = np.array(out, dtype=np.int64)
    if len(kind_runs(k[order])) > runs:  # greedy can lose: then their own order
        return np.arange(n, dtype=np.int64)
    return order


class _Quads:
    """One set of instanced glow quads: its buffer, its vertex arrays by program, its count, and its runs of
    one kind with their indirect draw commands."""

    def __init__(self) -> None:
        self.buf: moderngl.Buffer | None = None
        self.vaos: dict[str, moderngl.VertexArray] = {}
        self.count = 0
        self.runs: list[tuple[int, int, int]] = []
        self.commands: moderngl.Buffer | None = None
        #: the same runs drawn as polygons (:data:`POLY_SIDES`), for the vertex arrays of ``polygon_source``
        self.poly_commands: moderngl.Buffer | None = None
        #: the polygons' radius in (s, t) (:func:`dark_reach`; one glow per set drawn so)
        self.reach = 1.0

    def render(self, name: str, poly: bool = False) -> None:
        """Draw the runs through the vertex arrays ``name + str(kind)`` (the glow programs), in order; with
        ``poly``, each glow over its polygon (the programs' vertex stage from :func:`polygon_source`)."""
        commands = self.poly_commands if poly else self.commands
        if commands is None:
            return
        for n, (kind, _first, _count) in enumerate(self.runs):
            self.vaos[f"{name}{kind}"].render_indirect(commands, moderngl.TRIANGLES, count=1, first=n)


class DeepSkyLayer(GLOwner):
    """The deep-sky objects' light for one :class:`StarRenderer` (owns its GL objects)."""

    stage: Stage = "light"

    def __init__(self, renderer: StarRenderer, seed: int = 1, catalog: DeepSkyCatalog | None = None,
                 field: StarField | None = None) -> None:
        self._init_owner(renderer.ctx)
        self.renderer = renderer
        self.seed = seed
        self.catalog = catalog if catalog is not None else load_catalog()
        self.glows = _cached_glows(self.catalog)
        frag = read_text("shaders", "deepsky.frag")
        vert = read_text("shaders", "deepsky.vert")
        self._progs = {k: self.own(self.ctx.program(vertex_shader=vert, fragment_shader=for_kind(frag, k)))
                       for k in KINDS}
        # the footprint tone map: tonemap.frag inside the ellipse, the diffuse input off (a frame whose
        # diffuse light is tone-mapped by the full-screen pass, or that has none) ...
        self._tone_prog = self.own(self.ctx.program(vertex_shader=vert, fragment_shader=ellipse_only(
            render_mod.tonemap_source(diffuse=False))))
        self._tone_prog["hdr"].value = 0
        # ... and with it (over the diffuse light's own tone map: the same value as the exact full-screen pass)
        self._tone_sky_prog = self.own(self.ctx.program(vertex_shader=vert, fragment_shader=ellipse_only(
            render_mod.tonemap_source(diffuse=True))))
        self._tone_sky_prog["hdr"].value = 0
        self._tone_sky_prog["diffuse"].value = render_mod.DIFFUSE_UNIT
        self._tone_sky_prog["diffuse_on"].value = 1.0
        self._up_prog = self.own(self.ctx.program(vertex_shader=vert, fragment_shader=read_text(
            "shaders", "deepsky_up.frag")))
        self._up_prog["low"].value = LOW_UNIT
        #: > 1: the glows whose finest feature spans :data:`LOW_FEATURE_PX` reduced pixels are drawn at
        #: 1/reduction of the image's resolution and added in upsampled. 1 (the default): every glow at full
        #: resolution — on llvmpipe the upsampling pass (a texture fetch and a blended write per pixel) costs
        #: as much as the glow's own shader, and the frame was slower with 3 (``benchmarks/deepsky_frame.py
        #: --compare-reduction``: M31 at 6° 2.19× against 1.90×, from 45 kpc 5.8× against 4.5×)
        self.reduction = 1
        self._low_tex: moderngl.Texture | None = None
        self._low_fbo: moderngl.Framebuffer | None = None
        self._low_size = (0, 0)
        #: with the Milky Way's diffuse map in the frame (:attr:`StarRenderer.diffuse_texture`), the glows whose
        #: finest feature spans :data:`LOW_FEATURE_PX` of its texels are drawn into it (whatever ``reduction``
        #: says), so that its own tone map carries them and their quads need no exact tone map; False: not
        self.into_map = True
        self._map_fbo: moderngl.Framebuffer | None = None  # over the renderer's diffuse map (_map_target)
        self._map_tex: moderngl.Texture | None = None
        self._to_map = False  # the last frame had a diffuse map to draw its LOW glows into
        self._reduce = 1  # the reduction of the last frame's LOW glows: LOW_RES into the diffuse map, else reduction
        self._low_in_map = False  # the last frame drew its LOW glows into the diffuse map
        self._quads = (_Quads(), _Quads(), _Quads(), _Quads())
        #: over the stars alone, the largest glow's light added in its own tone map (:data:`FUSE_PX`; False: drawn
        #: into the HDR buffer as the others)
        self.fuse = True
        #: the fused glow drawn over the polygon round its dark reach (:data:`POLY_SIDES`; over the diffuse map a
        #: disc's middle round :func:`middle_reach`); False: over its whole quad, as the other glows (the same image
        #: within a level)
        self.fused_polygon = True
        #: in a frame whose HDR buffer holds no stars (:meth:`_hdr_only_glows`), the fused glow (over the diffuse map:
        #: a disc's middle) read over the buffer only over the other glows' boxes (:data:`FETCH_RECTS`: the same
        #: image bit for bit); False: over all its pixels
        self.fused_split = True
        #: over the diffuse map, the full-resolution glows whose boxes meet no other's (:data:`APART`) tone-mapped with
        #: their light in one pass each where the HDR buffer holds no light but the glows'; False: light and tone
        #: map apart, as the others (within one 8-bit level: tested)
        self.fuse_apart = True
        self._fused_progs: dict[tuple[int, bool, bool, bool], Any] = {}  # by kind, HDR read, diffuse, polygon
        #: the image's rectangles (x, y, width, height) where other glows' light may lie under the fused glow, or
        #: None when there are more than FETCH_RECTS
        self._fetch_rects: list[tuple[int, int, int, int]] | None = []
        self._pending = False  # the fused glow's light is not in the HDR buffer (tone() or flush_light() adds it)
        self._apart_pending = False  # nor the APART glows' (tone() or flush_light() adds it)
        self._cand: np.ndarray | None = None  # the instances bright enough to show, (n, 20) float32
        self._cand_u = np.zeros((0, 3))
        self._cand_reach = np.zeros(0)
        self._footprint_px = 0.0  # the drawn glows' quads on the image, pixels (footprint_px)
        self._cand_low = np.zeros(0, dtype=bool)
        self._fusing = False  # the candidates were culled for a frame that fuses its largest glow
        self._ordered = True  # the quads uploaded are ordered by kind (kind_order), or the view has not held still
        # the view's uniforms (_frame_view) and what each program was last given, by its GL name
        self._view_key: tuple[Any, ...] | None = None
        self._view_uniforms: tuple[tuple[float, float], bytes] = ((1.0, 1.0), b"")
        self._view_written: dict[int, tuple[tuple[float, float], bytes]] = {}
        self._rot = np.eye(3)
        self._key: tuple[float, ...] | None = None
        self._view: tuple[float, ...] | None = None
        cat = self.catalog
        self._gcl = [i for i in range(len(cat)) if cat.kind[i] == "GCl"
                     and math.isfinite(cat.distance_pc[i]) and math.isfinite(cat.king_c[i])]
        #: the star field whose catalogue members an open cluster's procedural ones complete (none: no open
        #: cluster gets procedural members)
        self.field = field
        if field is not None:  # the open clusters, after the globular ones
            self._gcl += [i for i in range(len(cat)) if cat.kind[i] in dl.OPEN_KINDS
                          and math.isfinite(cat.distance_pc[i]) and math.isfinite(cat.major_arcmin[i])
                          and cat.major_arcmin[i] > 0]
        self._cluster_cache: dict[int, dl.ClusterStars | None] = {}
        self._glow_rows: dict[int, int] | None = None
        #: the cone the candidates were made for: (axis, half diagonal), or None for the whole sky
        self._cone: tuple[np.ndarray, float] | None = None
        #: :meth:`_rows_near`'s last rows: (centre, radius, cone, (px, limit), rows)
        self._near: tuple[np.ndarray, float, tuple[np.ndarray, float], tuple[float, float], np.ndarray] | None = None
        self._field_abs: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._sizes: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # |major|, |minor|, luminance
        self._star_buf: moderngl.Buffer | None = None
        self._star_vao: moderngl.VertexArray | None = None
        self._star_tone_vao: moderngl.VertexArray | None = None
        self._star_sky_tone_vao: moderngl.VertexArray | None = None
        self.star_count = 0
        self._stars_for: tuple[int, ...] = ()
        self._gcl_centre: np.ndarray | None = None
        self._gcl_rt = np.zeros(0)
        self._gcl_brightest = np.zeros(0)
        renderer.footprint_passes.append(self)

    # -- the Layer interface ---------------------------------------------------------------------------
    def prepare(self, frame: Frame) -> None:
        """Nothing to take: the fov and stops are the star renderer's, prepared for the same frame."""

    def draw(self, frame: Frame, target: RenderTarget) -> None:
        """Add the light of ``frame`` into ``target``, a linear-light buffer (what :meth:`add_light` does)."""
        target.fbo.use()
        with glstate.gl_pass(self.ctx, glstate.DIFFUSE):
            self._draw(frame.camera, target.fbo)
            if self._pending:  # no tone map of ours here: every glow into the buffer
                self._pending = False
                self._add_fused(target.fbo, None)
            if self._apart_pending:
                self._apart_pending = False
                self._quads[APART].render("glow")

    def release(self) -> None:
        self.release_owned()
        self._quads = (_Quads(), _Quads(), _Quads(), _Quads())
        self._fused_progs = {}
        self._view_written = {}
        self._pending = self._apart_pending = False
        self._key = self._view = None
        self._cone = self._near = None
        self._star_buf = self._star_vao = self._star_tone_vao = self._star_sky_tone_vao = None
        self._low_tex = self._low_fbo = None
        self._map_fbo = self._map_tex = None
        self._low_in_map = False
        if self in self.renderer.footprint_passes:
            self.renderer.footprint_passes.remove(self)

    # -- the FootprintPass of the star renderer --------------------------------------------------------
    def add_light(self, ctx: moderngl.Context, camera: Any, hdr_fbo: moderngl.Framebuffer, settings: Any) -> None:
        hdr_fbo.use()
        w, h = self.renderer.size
        g = self.renderer._guard
        # the light only where the tone map reads it: no glow into the guard band (its pixels are never shown,
        # a star sprite's only to spill inward from there), so a glow filling the view is not drawn past it
        self._draw(camera, hdr_fbo, inner=(g, g, w, h) if g else None, diffuse_map=self._map_target())

    def _map_target(self) -> moderngl.Framebuffer | None:
        """A framebuffer over the renderer's diffuse map of this frame (:attr:`StarRenderer.diffuse_texture`, the
        Milky Way's light at 1/:data:`~spacesim.render.galaxy.LOW_RES` of the resolution, which every tone map
        of the frame reads), made when the map is a new texture; None without one or with :attr:`into_map` off."""
        r = self.renderer
        tex = r.diffuse_texture if (self.into_map and r.diffuse_passes) else None
        if tex is None:
            return None
        if self._map_fbo is None or self._map_tex is not tex:
            self.drop(self._map_fbo)
            self._map_fbo = self.own(self.ctx.framebuffer(color_attachments=[tex]))
            self._map_tex = tex
        return self._map_fbo

    def wants_full_tone(self) -> bool:
        # the cluster stars are tone-mapped as their own sprites (the star renderer's sprite tone program),
        # unless there are more of them than the renderer would tone-map so
        r = self.renderer
        return self.star_count > 0 and (self._star_tone_vao is None or (
            self.star_count * r.sprite_tone_px > r.size[0] * r.size[1]))

    def tone(self, ctx: moderngl.Context, guard: int, diffuse: bool = False) -> None:
        stars = self._star_sky_tone_vao if diffuse else self._star_tone_vao
        if stars is not None and self.star_count:
            stars.render(moderngl.POINTS, vertices=self.star_count)
        if not self.drawn:
            return
        # into a window's own framebuffer (the renderer's window_pad_px) each quad grown about its centre: its
        # edge, which a y-flipped rasterisation can place differently, moves out past every pixel the glow lit
        # (the ellipse, st < 1, is the same: the glow adds nothing beyond it); not the fused glow's polygon, whose
        # edge cuts light below a quarter of a level (DARK_LIGHT): wherever a window places that edge, a pixel
        # gets that light or not, as headless, within one level
        grow = WINDOW_QUAD_PAD if self.renderer.window_pad_px > 0.0 else 0.0
        prog = self._tone_sky_prog if diffuse else self._tone_prog
        prog["guard"].value = int(guard)
        prog["quad_pad"].value = grow
        if diffuse:
            w, h = self.renderer.size
            prog["diffuse_extent"].value = (float(w + 2 * guard), float(h + 2 * guard))
        self._set_view(prog)
        name = "tone_sky" if diffuse else "tone"
        for which, q in enumerate(self._quads):
            if q.count and not ((which == LOW and self._low_in_map) or which == FUSED
                                or (which == APART and self._apart_pending)):  # the map's glows: in its light
                q.vaos[name].render(moderngl.TRIANGLES, vertices=6, instances=q.count)
        apart = self._quads[APART]
        if self._apart_pending and diffuse:  # glows apart from every other: light and tone map in one pass each
            self._apart_pending = False
            w, h = self.renderer.size
            for kind, _first, _n in apart.runs:
                prog = self._fused_prog(kind, False, True, False)
                prog["guard"].value = int(guard)
                prog["quad_pad"].value = grow
                prog["diffuse_extent"].value = (float(w + 2 * guard), float(h + 2 * guard))
                self._set_view(prog)
            apart.render("apart")
        fused = self._quads[FUSED]
        if self._pending and diffuse:  # a disc's middle over the diffuse map: its light added here, over the rest
            self._pending = False
            w, h = self.renderer.size
            # over the polygon round the circle beyond which the middle's light rounds to nothing, where that lies
            # within the middle's quad (middle_reach); else over the quad
            poly = self._middle_poly()
            name = "fused_sky_poly" if poly else "fused_sky"
            # no star in the HDR buffer: the middle drawn without reading it, then with it over the other glows'
            # boxes (their light is there), as over the stars alone
            rects = self._fetch_rects if (self.fused_split and self._hdr_only_glows()) else None
            for kind, _first, _n in fused.runs:
                for hdr in (True, False) if rects is not None else (True,):
                    prog = self._fused_prog(kind, hdr, True, poly)
                    prog["guard"].value = int(guard)
                    if poly:
                        prog["reach"].value = fused.reach
                    else:
                        prog["quad_pad"].value = grow
                    prog["diffuse_extent"].value = (float(w + 2 * guard), float(h + 2 * guard))
                    self._set_view(prog)
            if rects is None:
                fused.render(name, poly=poly)
            else:
                fused.render(name + "_dark", poly=poly)
                try:
                    for rect in rects:  # the same pixels again, with the buffer's light added
                        self.ctx.scissor = rect
                        fused.render(name, poly=poly)
                finally:
                    self.ctx.scissor = None
        if self._pending and not diffuse:  # the largest glow: its light added here, over everything else's
            self._pending = False
            # no star in the HDR buffer: what it holds under the glow is the other glows' light, in their boxes
            rects = self._fetch_rects if (self.fused_split and self._hdr_only_glows()) else None
            for kind, _first, _n in fused.runs:
                for hdr in (True, False) if rects is not None else (True,):
                    prog = self._fused_prog(kind, hdr, False, self.fused_polygon)
                    if hdr:
                        prog["guard"].value = int(guard)
                    if self.fused_polygon:
                        prog["reach"].value = fused.reach
                    else:
                        prog["quad_pad"].value = grow
                    self._set_view(prog)
            if rects is None:
                fused.render("fused", poly=self.fused_polygon)
            else:
                fused.render("fused_dark", poly=self.fused_polygon)
                try:
                    for rect in rects:  # the same pixels again, with the buffer's light added
                        self.ctx.scissor = rect
                        fused.render("fused", poly=self.fused_polygon)
                finally:
                    self.ctx.scissor = None

    def flush_light(self, ctx: moderngl.Context, hdr_fbo: moderngl.Framebuffer) -> None:
        """The fused glow's light into the HDR buffer, as the others' (the frame is tone-mapped otherwise than by
        :meth:`tone` over the stars' sprites)."""
        if not (self._pending or self._apart_pending):
            return
        hdr_fbo.use()
        w, h = self.renderer.size
        g = self.renderer._guard
        inner = (g, g, w, h) if g else None
        if self._apart_pending:
            self._apart_pending = False
            apart = self._quads[APART]
            for kind, _first, _n in apart.runs:
                self._set_view(self._progs[kind])
            with _scissored(hdr_fbo, inner):
                apart.render("glow")
        if self._pending:
            self._pending = False
            self._add_fused(hdr_fbo, inner)

    def _add_fused(self, target: moderngl.Framebuffer, inner: tuple[int, int, int, int] | None) -> None:
        """Draw the fused glow's light into ``target`` (bound, blending additive), only inside ``inner`` if given."""
        fused = self._quads[FUSED]
        for kind, _first, _n in fused.runs:
            self._set_view(self._progs[kind])
        with _scissored(target, inner):
            fused.render("glow")

    def _hdr_only_glows(self) -> bool:
        """Whether the HDR buffer holds no light this frame but the glows' own: no catalogue star drawn, no cluster
        star, no star sprite of a diffuse pass (the Milky Way's procedural stars)."""
        r = self.renderer
        if self.star_count or getattr(r, "_drawn_stars", 1) != 0:
            return False
        sprites = getattr(r, "diffuse_sprites", {})
        return not any(buf is not None and n > 0 for buf, n in sprites.values())

    def _middle_poly(self) -> bool:
        """Whether the fused middle of a disc over the diffuse map is drawn over its polygon (:attr:`fused_polygon`
        on, the polygon no larger than the quad: :func:`middle_reach` up to √2; past the quad's edge it adds only
        the bulge's own light there, under :data:`DARK_LIGHT`, which the map's part does not carry)."""
        return self.fused_polygon and self._quads[FUSED].reach <= math.sqrt(2.0)

    def _fused_prog(self, kind: int, hdr: bool = True, diffuse: bool = False, poly: bool = False) -> Any:
        """The fused pass's program for glows of ``kind`` (:func:`fused_source`, reading the HDR buffer or not; with
        ``diffuse``, adding the diffuse map's light), over the polygon round its reach with ``poly``
        (:func:`polygon_source`) else over the quad, made on first use."""
        prog = self._fused_progs.get((kind, hdr, diffuse, poly))
        if prog is None:
            vert = read_text("shaders", "deepsky.vert")
            vert = polygon_source(vert) if poly else vert
            prog = self._fused_progs[kind, hdr, diffuse, poly] = self.own(self.ctx.program(
                vertex_shader=vert, fragment_shader=fused_source(kind, hdr, diffuse)))
            if hdr:
                prog["hdr"].value = 0
            if diffuse:
                prog["diffuse"].value = render_mod.DIFFUSE_UNIT
        return prog

    def footprint_px(self) -> float:
        """The drawn glows' quads on the image, in pixels (each at most the image; overlaps counted twice)."""
        return self._footprint_px if self.drawn else 0.0

    # -- state -----------------------------------------------------------------------------------------
    @property
    def drawn(self) -> int:
        """How many glows the last frame drew."""
        return sum(q.count for q in self._quads)

    @property
    def drawn_low(self) -> int:
        """How many of them were drawn at the reduced resolution (into the diffuse map: :attr:`drawn_in_map`)."""
        return self._quads[LOW].count

    @property
    def drawn_in_map(self) -> int:
        """How many of them were drawn into the frame's diffuse map (:attr:`into_map`)."""
        return self._quads[LOW].count if self._low_in_map else 0

    def _stops(self) -> float:
        return self.renderer.frame_stops

    def _gain(self) -> float:
        s = self.renderer.settings
        return float(DISPLAY_PER_FLUX * s.exposure * 2.0 ** self._stops() * OMEGA_REF)

    def _set_view(self, prog: Any) -> None:
        """Write the view (``deepsky.vert``'s rotation and the guard-banded buffer's tangents of the half fov) to
        ``prog`` unless it holds it already (a still camera's frames write nothing)."""
        view = self._frame_view()
        if self._view_written.get(prog.glo) == view:
            return
        prog["tan_half"].value = view[0]
        prog["rot"].write(view[1])
        self._view_written[prog.glo] = view

    def _frame_view(self) -> tuple[tuple[float, float], bytes]:
        """The view's uniforms for :attr:`_rot` and the renderer's size, fov and guard band (kept while the same)."""
        r = self.renderer
        key = (r.size, r._guard, r.settings.fov_deg, np.asarray(self._rot, dtype=np.float64).tobytes())
        if key != self._view_key:
            w, h = r.size
            g = r._guard
            bw, bh = w + 2 * g, h + 2 * g
            ty = math.tan(math.radians(r.settings.fov_deg) / 2.0) * bh / h
            self._view_key = key
            self._view_uniforms = ((ty * bw / bh, ty), gl_bytes(np.asarray(self._rot, dtype=np.float64)))
        return self._view_uniforms

    def _draw(self, camera: Any, target: moderngl.Framebuffer, inner: tuple[int, int, int, int] | None = None,
              diffuse_map: moderngl.Framebuffer | None = None) -> None:
        """Add the light seen from ``camera`` into ``target`` (bound, blending additive); its glows only inside
        ``inner`` (x, y, width, height in ``target``'s pixels) when given; with ``diffuse_map`` (the frame's diffuse
        map, :meth:`_map_target`) the glows that its texels resolve into it instead (:data:`LOW_FEATURE_PX`)."""
        self._rot = camera.orientation_matrix()
        pos = np.asarray(camera.position, dtype=np.float64)
        m_lim = photometry.limiting_magnitude(self.renderer.settings, None, self._stops())
        r = self.renderer
        # the glows resolved at 1/reduction: the diffuse map's (no buffer, no upsampling of our own), else our own
        self._to_map = diffuse_map is not None
        self._reduce = LOW_RES if self._to_map else self.reduction
        key = (*pos.tolist(), self._stops(), r.settings.fov_deg, float(r.size[1]), self._reduce)
        # what the clusters wanted and the quads uploaded depend on: the same view, the same quads (a still
        # camera's frames skip the CPU work and the buffer writes)
        # over the stars alone the largest glow; over the diffuse map the middle of a disc drawn into it
        fuse = self.fuse and (not r.diffuse_passes or self._to_map)
        view = (*key, m_lim, *np.asarray(self._rot, dtype=np.float64).ravel().tolist(), *r.size, r._guard, fuse,
                self._to_map)
        if view != self._view:
            self._fusing = fuse
            wanted = self._wanted_clusters(pos, m_lim)
            fwd = -np.asarray(self._rot, dtype=np.float64)[2]
            if key != self._key or wanted != self._stars_for or not self._cone_holds(fwd):
                self._key = key
                fractions = self._update_stars(pos, m_lim, wanted)
                self._candidates(pos, fractions, fwd)
            # a view that changed may change again next frame (a flight): the quads in the candidates' order; the
            # first frame the view holds still, ordered by kind (the same image either way)
            self._cull(order=False)
            self._view = view
        elif not self._ordered:
            self._cull(order=True)
        self.ctx.enable_only(glstate.STARS.flags)
        assert glstate.STARS.blend_func is not None
        self.ctx.blend_func = glstate.STARS.blend_func
        if self._star_vao is not None and self.star_count:
            self._star_vao.render(moderngl.POINTS, vertices=self.star_count)
        full, low, apart = self._quads[FULL], self._quads[LOW], self._quads[APART]
        self._pending = self._quads[FUSED].count > 0
        self._low_in_map = self._to_map and low.count > 0
        # the glows apart from the others: their light added in their tone map where the buffer holds nothing else
        self._apart_pending = apart.count > 0 and self._hdr_only_glows()
        for k in {kind for q in (full, low, apart) for kind, _f, _n in q.runs}:
            self._set_view(self._progs[k])
        if full.count or (apart.count and not self._apart_pending):
            with _scissored(target, inner):
                full.render("glow")
                if not self._apart_pending:
                    apart.render("glow")
        if self._low_in_map:
            # into the diffuse map over all of it (the guard band too: the tone maps' bilinear reads reach it), in
            # the units of the HDR buffer (linear light per pixel, the same view): every tone map of the frame
            # adds it with the Milky Way's light; bilinear between texels whose light its feature spans
            assert diffuse_map is not None
            diffuse_map.use()
            low.render("glow")
            target.use()
        elif low.count:
            fbo = self._low_target(target.size)
            fbo.use()
            fbo.clear(0.0, 0.0, 0.0, 0.0)
            low.render("glow")
            target.use()
            assert self._low_tex is not None
            self._low_tex.use(LOW_UNIT)
            self._up_prog["buffer_size"].value = (float(target.size[0]), float(target.size[1]))
            self._set_view(self._up_prog)
            with _scissored(target, inner):
                low.vaos["up"].render(moderngl.TRIANGLES, vertices=6, instances=low.count)

    def _low_target(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        """The reduced-resolution float buffer over the whole of a ``size`` buffer (made when the size changes)."""
        k = self.reduction
        want = (max(1, -(-size[0] // k)), max(1, -(-size[1] // k)))
        if self._low_fbo is None or self._low_size != want:
            self.drop(self._low_fbo)
            self.drop(self._low_tex)
            self._low_fbo = None
            self._low_tex = self.own(self.ctx.texture(want, 4, dtype="f4"))
            self._low_tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            self._low_tex.repeat_x = self._low_tex.repeat_y = False
            self._low_fbo = self.own(self.ctx.framebuffer(color_attachments=[self._low_tex]))
            self._low_size = want
        return self._low_fbo

    def _half_diag(self) -> float:
        """The angle from the view's axis to the guard-banded buffer's corner, in radians."""
        r = self.renderer
        w, h = r.size
        g = r._guard
        ty = math.tan(math.radians(r.settings.fov_deg) / 2.0) * (h + 2 * g) / h
        return math.atan(ty * math.hypot(1.0, (w + 2 * g) / (h + 2 * g)))

    def _cone_holds(self, fwd: np.ndarray) -> bool:
        """Whether the candidates made last cover a view along ``fwd`` (:data:`TURN`): all of the sky, or a cone
        whose axis is within ``TURN`` of ``fwd`` and made for a view as wide."""
        if self._cone is None:
            return True
        axis, half_diag = self._cone
        return bool(float(axis @ fwd) >= math.cos(TURN) and self._half_diag() <= half_diag)

    def _pre_cull(self, pos: np.ndarray, fwd: np.ndarray | None = None, ball: float = 0.0) -> np.ndarray:
        """The rows of the glows that :meth:`_candidates` could keep from ``pos``: a glow certainly a point
        source (its whole semi-major axis under :data:`POINT_PX`) and fainter than the stars' limit even at
        the largest obliquity goes — the same test :meth:`_candidates` makes, on bounds, so the glows kept
        are the same and the flight's frames re-make only these (at Orion 60° a fifth of them). With ``fwd``,
        also a glow that cannot reach into the view turned by up to :data:`TURN` from ``fwd`` (the same
        reach :meth:`_cull` tests, from the same sizes, with :data:`TURN` and a hair more). With ``ball`` > 0
        (pc), the rows for every position within ``ball`` of ``pos``: each finite glow as near as ``ball`` closer
        and its direction as far as asin(ball / d) off."""
        g = self.glows
        if self._sizes is None:
            self._sizes = (np.linalg.norm(g.major, axis=1), np.linalg.norm(g.minor, axis=1), g.radiance @ _LUM)
        a_len, b_len, lum = self._sizes
        rel = np.where(g.at_infinity[:, None], g.position, g.position - pos)
        d = np.linalg.norm(rel, axis=1)
        d = np.maximum(d, 1e-300)
        near = d if ball <= 0.0 else np.where(g.at_infinity, d, np.maximum(d - ball, 1e-300))
        r = self.renderer
        px = 2.0 * math.tan(math.radians(r.settings.fov_deg) / 2.0) / max(r.size[1], 1)
        m_lim = photometry.limiting_magnitude(r.settings, None, self._stops())
        # the most light a glow can send the camera: its flux seen from here at the largest obliquity (the
        # widening of a sub-pixel glow keeps its flux)
        a_ang, b_ang = a_len / near, b_len / near
        flux = lum * dl.MAX_OBLIQUE * math.pi * a_ang * b_ang
        with np.errstate(divide="ignore"):
            faint = -2.5 * np.log10(np.maximum(flux, 1e-300)) > m_lim + 1e-6
        keep = ~((a_ang / px < POINT_PX) & faint)
        cone = self._half_diag() + 0.01 + TURN + 1e-6
        if fwd is not None and cone < 0.75 * math.pi - 0.1:
            # within cone + δ + arctan(ext) of fwd (ext ≥ 1: a reach of π; δ = asin(ball / d), a glow with
            # δ over asin 0.1 kept), as cosines: cos(c + arctan ext) = (cos c − ext sin c)/√(1 + ext²), with
            # c = cone + δ, a hair lower (1e-6) for the rounding
            ext = np.hypot(np.maximum(a_ang, px), np.maximum(b_ang, px)) * (1.0 + 1e-6)
            sin_d = np.where(g.at_infinity, 0.0, np.minimum(ball / d, 1.0)) if ball > 0.0 else np.zeros(len(d))
            cos_d = np.sqrt(1.0 - sin_d * sin_d)
            cos_c = math.cos(cone) * cos_d - math.sin(cone) * sin_d
            sin_c = math.sin(cone) * cos_d + math.cos(cone) * sin_d
            cos_lim = (cos_c - ext * sin_c) / np.sqrt(1.0 + ext * ext) - 1e-6
            keep &= (ext >= 1.0) | (sin_d > 0.1) | ((rel @ fwd) / d >= cos_lim)
        return np.flatnonzero(keep)

    def _rows_near(self, pos: np.ndarray, fwd: np.ndarray) -> tuple[np.ndarray, tuple[np.ndarray, float]]:
        """:meth:`_pre_cull`'s rows for a moving camera at ``pos`` looking along ``fwd``, and the cone they are
        for: made for a ball of :data:`BALL` × the nearest finite glow's distance around ``pos`` and kept while
        the camera stays inside it (and the view within the cone, the fov and the limit as they were)."""
        r = self.renderer
        px = 2.0 * math.tan(math.radians(r.settings.fov_deg) / 2.0) / max(r.size[1], 1)
        m_lim = photometry.limiting_magnitude(r.settings, None, self._stops())
        half_diag = self._half_diag()
        got = self._near
        if got is not None:
            centre, radius, (axis, hd), limits, rows = got
            if (limits == (px, m_lim) and half_diag <= hd and float(axis @ fwd) >= math.cos(TURN)
                    and float(np.linalg.norm(pos - centre)) <= radius):
                return rows, (axis, hd)
        g = self.glows
        finite = ~g.at_infinity
        nearest = float(np.min(np.linalg.norm(g.position[finite] - pos, axis=1))) if finite.any() else 0.0
        radius = BALL * nearest
        rows = self._pre_cull(pos, fwd, radius)
        cone = (np.array(fwd, dtype=np.float64), half_diag)
        self._near = (np.array(pos, dtype=np.float64), radius, cone, (px, m_lim), rows)
        return rows, cone

    def _candidates(self, pos: np.ndarray, fractions: dict[int, float], fwd: np.ndarray | None = None) -> None:
        """The glows bright enough to show from ``pos``, camera-relative (re-made when the camera moves): all over
        the sky, or with ``fwd`` those that can reach into the view turned by up to :data:`TURN` from it (a
        moving camera's frames make a few hundred instead of thousands at 6°)."""
        if fwd is None:
            rows, self._cone = self._pre_cull(pos), None
        else:
            rows, self._cone = self._rows_near(pos, fwd)
        full = self.glows
        g = dl.Glows(index=full.index[rows], position=full.position[rows], at_infinity=full.at_infinity[rows],
                     major=full.major[rows], minor=full.minor[rows], normal=full.normal[rows],
                     radiance=full.radiance[rows], params=full.params[rows])
        # the fractions' glow rows among the rows kept (sorted): found by bisection, not a dict of every row
        at = {k: int(np.searchsorted(rows, k)) for k in fractions}
        fractions = {n: fractions[k] for k, n in at.items() if n < len(rows) and rows[n] == k}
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
        sun = float(np.linalg.norm(pos))
        if sun > GALACTIC_FADE_PC[0] and g.at_infinity.any():
            # an object with no distance: shown on the sky near the Sun only, faded out farther (its glow, the
            # point it may shrink to); at weight 0 it is gone like any glow under the sprites' cut
            unplaced = np.flatnonzero(g.at_infinity)
            w = np.asarray(unplaced_weight(sun, self.catalog.extragalactic[g.index[unplaced]]))
            rad[unplaced] *= w[:, None]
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
        # the extent on the sky: the axes' parts across the line of sight (a disc's minor axis is tilted)
        a_px = np.linalg.norm(major - np.einsum("ij,ij->i", major, u)[:, None] * u, axis=1) / np.maximum(d, 1e-300) / px
        b_px = np.linalg.norm(minor - np.einsum("ij,ij->i", minor, u)[:, None] * u, axis=1) / np.maximum(d, 1e-300) / px
        point = a_px < POINT_PX
        if point.any():  # a point source fainter than the stars' limit is not drawn, as a star is not
            m_lim = photometry.limiting_magnitude(r.settings, None, self._stops())
            flux = (rad[point] @ _LUM) / max(self._gain(), 1e-300) * math.pi * a_ang[point] * grow_a[point] * (
                b_ang[point] * grow_b[point])
            with np.errstate(divide="ignore"):
                mag = -2.5 * np.log10(np.maximum(flux, 1e-300))
            keep[np.flatnonzero(point)[mag > m_lim]] = False
        low = (self._reduce > 1) & (np.minimum(a_px, b_px) * feature_scale(g.params) >= (
            LOW_FEATURE_PX * self._reduce))
        # a disc with arms: its inner part at full resolution (inner_radius), so only where that leaves it some
        r0 = np.where(g.params[:, 0] == dl.DISC, inner_radius(np.minimum(a_px, b_px), g.params[:, 2], self._reduce),
                      0.0)
        low &= 2.0 * r0 <= INNER_MAX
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
        ext = np.hypot(a_ang[keep] * grow_a[keep], b_ang[keep] * grow_b[keep])
        reach = np.where(ext >= 1.0, math.pi, np.arctan(ext))
        low, r0 = low[keep], r0[keep]
        # a large disc: its disc at the reduced resolution, its bulge (sharp) and the inside of its arms (tight) at
        # full resolution, apart (the part's value carries r0: deepsky.frag)
        split = np.flatnonzero(low & (data[:, 12] == dl.DISC) & ((data[:, 13] > 0.0) | (r0 > 0.0)))
        bulges = data[split].copy()
        bulges[:, 19] = 2.0 + 0.5 * r0[split]
        data[split, 19] = 1.0 + 0.5 * r0[split]
        data = np.concatenate([data, bulges])
        self._cand = data
        self._cand_low = np.concatenate([low, np.zeros(len(split), dtype=bool)])
        self._cand_reach = np.concatenate([reach, reach[split]])
        self._cand_u = np.concatenate([u[keep], u[keep][split]])

    def _cull(self, order: bool = True) -> None:
        """Upload the candidates whose quad can reach into the view (the cone around the view's diagonal) and the
        image; with ``order``, in as few runs of one kind as their overlaps allow (:func:`kind_order`)."""
        self._ordered = order
        for q in self._quads:
            q.count = 0
            q.runs = []
        self._footprint_px = 0.0
        if self._cand is None or len(self._cand) == 0:
            return
        half_diag = self._half_diag()
        fwd = -np.asarray(self._rot, dtype=np.float64)[2]
        ang = np.arccos(np.clip(self._cand_u @ fwd, -1.0, 1.0))
        seen = np.flatnonzero(ang <= half_diag + self._cand_reach + 0.01)
        data = self._cand[seen]
        kinds = data[:, 12]
        mixed = order and len(kinds) > 2 and len(kind_runs(kinds)) > len(set(kinds.tolist()))
        # projected once: the footprint, the fused glow and (kinds in more runs than kinds) the draw order
        area, boxes = self._on_image(data, boxes=mixed or self._fusing)
        low = self._cand_low[seen]
        # the glows drawn into the diffuse map need no tone map of their own: their quads are no footprint
        self._footprint_px = float(area[~low].sum() if self._to_map else area.sum())
        on = area > 0.0  # the quads that reach the image (the others add nothing to it)
        full = ~low & on
        fused = np.zeros(len(seen), dtype=bool)
        if self._fusing:  # the largest glow on the image (not a disc's part; over the map a disc's middle), on its own
            rows = np.flatnonzero(full & ((data[:, 19] > 1.5) if self._to_map else (data[:, 19] == 0.0)))
            if len(rows):
                best = rows[int(np.argmax(area[rows]))]
                fused[best] = area[best] >= FUSE_PX
        # the glows whose light may lie in the HDR buffer under the fused one (not those drawn into the map)
        self._fetch_rects = self._rects_under(boxes, on & ~fused & ~(low & self._to_map), np.flatnonzero(fused))
        apart = np.zeros(len(seen), dtype=bool)
        if self.fuse_apart and self._fusing and self._to_map:  # over the map: the glows whose boxes meet no other's
            apart = self._apart(boxes, full, fused)
        sets = ((FULL, full & ~fused & ~apart), (LOW, low & on), (FUSED, fused), (APART, apart))
        for which, take in sets:
            rows = np.flatnonzero(take) if take.any() else np.zeros(0, dtype=np.int64)
            if mixed and len(rows) > 2:  # in as few runs of one kind as their overlaps on the image allow (kind_order)
                rows = rows[kind_order(data[rows, 12], boxes[rows])]
            self._upload(self._quads[which], data[rows])

    @staticmethod
    def _apart(boxes: np.ndarray, full: np.ndarray, fused: np.ndarray) -> np.ndarray:
        """The glows of ``full`` (a mask, not ``fused``) whose boxes (:meth:`_on_image`, two pixels more each side)
        meet no other box of ``full`` or ``fused``: no other glow's light in the HDR buffer, and no other fused pass,
        reaches their pixels.

        >>> b = np.array([[0, 0, 9, 9], [5, 5, 20, 20], [30, 30, 40, 40], [50, 0, 60, 9]], dtype=float)
        >>> DeepSkyLayer._apart(b, np.array([True, True, True, False]), np.array([False] * 4)).tolist()
        [False, False, True, False]
        """
        take = full & ~fused
        drawn = np.flatnonzero(full | fused)
        if not take.any():
            return take
        b = boxes[drawn]
        meet = ((b[:, None, 0] <= b[None, :, 2] + 4.0) & (b[None, :, 0] <= b[:, None, 2] + 4.0)
                & (b[:, None, 1] <= b[None, :, 3] + 4.0) & (b[None, :, 1] <= b[:, None, 3] + 4.0))
        alone = meet.sum(axis=1) == 1  # itself only
        out = np.zeros(len(full), dtype=bool)
        out[drawn[alone]] = True
        return out & take

    def _rects_under(self, boxes: np.ndarray, others: np.ndarray,
                     fused: np.ndarray) -> list[tuple[int, int, int, int]] | None:
        """The image's rectangles (x, y, width, height, whole pixels, two more each side) of the glows ``others``
        (a mask) whose boxes (:meth:`_on_image`) meet the ``fused`` glow's box; None for more than
        :data:`FETCH_RECTS`."""
        if not len(fused):
            return []
        w, h = self.renderer.size
        f = boxes[int(fused[0])]
        b = boxes[others]
        meet = b[(b[:, 0] <= f[2] + 2.0) & (f[0] <= b[:, 2] + 2.0) & (b[:, 1] <= f[3] + 2.0) & (f[1] <= b[:, 3] + 2.0)]
        if len(meet) > FETCH_RECTS:
            return None
        rects = []
        for x0, y0, x1, y1 in meet.tolist():
            ax, ay = max(0, math.floor(x0 + 0.5 * w) - 2), max(0, math.floor(y0 + 0.5 * h) - 2)
            bx, by = min(w, math.ceil(x1 + 0.5 * w) + 2), min(h, math.ceil(y1 + 0.5 * h) + 2)
            if bx > ax and by > ay:
                rects.append((ax, ay, bx - ax, by - ay))
        return rects

    def _on_image(self, data: np.ndarray, boxes: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Each quad of ``data`` on the image, projected as ``deepsky.vert`` projects it, as a polygon of 32 points
        along its edges clamped to the image: its area in pixels (0: it does not reach the image; the whole image
        for a quad reaching behind the camera; the footprint tone map runs its shader over the whole quad, the
        ellipse's discard included) and, with ``boxes``, its bounding box (x0, y0, x1, y1, pixels from the
        image's centre; the whole image for a quad reaching behind the camera; else an empty array)."""
        r = self.renderer
        w, h = r.size
        if len(data) == 0:
            return np.zeros(0), np.zeros((0, 4))
        e = np.linspace(-1.0, 1.0, 8, endpoint=False)
        one = np.ones(8)
        # a disc's bulge and inner disc: the middle of its quad (deepsky.vert: BULGE_REACH, x stretched by a bar,
        # at least the inner disc's 2 r0)
        bulge = data[:, 19] > 1.5
        inner = 4.0 * (data[:, 19] - np.floor(data[:, 19]))
        sx = np.where(bulge, np.minimum(1.0, np.maximum(BULGE_REACH * (1.0 + 2.5 * data[:, 15]), inner)), 1.0)
        sy = np.where(bulge, np.minimum(1.0, np.maximum(BULGE_REACH, inner)), 1.0)
        sx, sy = sx[:, None, None], sy[:, None, None]
        s = np.concatenate([e, one, -e, -one])[None, :, None] * sx
        t = np.concatenate([-one, e, one, -e])[None, :, None] * sy
        pts = (data[:, None, 0:3] + s * data[:, None, 3:6] + t * data[:, None, 6:9]).astype(np.float64)
        eye = pts @ np.asarray(self._rot, dtype=np.float64).T
        depth = -eye[..., 2]
        ahead = (depth > 1e-9).all(axis=1)
        ty = math.tan(math.radians(r.settings.fov_deg) / 2.0)
        z = np.where(depth > 1e-9, depth, 1.0)
        x = np.clip(eye[..., 0] / z / (ty * w / h), -1.0, 1.0) * (0.5 * w)
        y = np.clip(eye[..., 1] / z / ty, -1.0, 1.0) * (0.5 * h)
        x1, y1 = np.concatenate([x[:, 1:], x[:, :1]], axis=1), np.concatenate([y[:, 1:], y[:, :1]], axis=1)
        area = np.asarray(np.where(ahead, 0.5 * np.abs((x * y1 - x1 * y).sum(axis=1)), float(w * h)), dtype=np.float64)
        if not boxes:
            return area, np.zeros((0, 4))
        box = np.stack([x.min(axis=1), y.min(axis=1), x.max(axis=1), y.max(axis=1)], axis=1)
        box[~ahead] = (-0.5 * w, -0.5 * h, 0.5 * w, 0.5 * h)
        return area, box

    def _upload(self, q: _Quads, data: np.ndarray) -> None:
        """Write one set of quads (its buffer grown and its vertex arrays re-made when too small)."""
        q.count = len(data)
        q.runs = kind_runs(data[:, 12])
        if q.count == 0:
            return
        raw = data.tobytes()
        if q.buf is None or q.buf.size < len(raw):
            for vao in q.vaos.values():
                self.drop(vao)
            self.drop(q.buf)
            q.vaos = {}
            q.buf = self.own(self.ctx.buffer(reserve=max(len(raw), 2 * len(raw))))
            for k, prog in self._progs.items():  # a kind's program may not read every attribute
                q.vaos[f"glow{k}"] = self.own(self.ctx.vertex_array(prog, [(q.buf, _FORMAT, *_ATTRS)],
                                                                    skip_errors=True))
            # the tone map and the upsampling need the geometry, a disc's bulge its part and bar too (their
            # fragment stages read buffers): a bulge's over the middle of the quad only, as its light is drawn
            geometry = [(q.buf, "3f 3f 3f 12x 4f 4f/i", "centre", "major", "minor", "shape", "shape2")]
            for name, prog in (("tone", self._tone_prog), ("tone_sky", self._tone_sky_prog), ("up", self._up_prog)):
                q.vaos[name] = self.own(self.ctx.vertex_array(prog, geometry))
        if q is self._quads[APART]:  # the fused pass without the HDR read, over the diffuse map, over each quad
            for k in {kind for kind, _f, _n in q.runs}:
                if f"apart{k}" not in q.vaos:
                    q.vaos[f"apart{k}"] = self.own(self.ctx.vertex_array(
                        self._fused_prog(k, False, True, False), [(q.buf, _FORMAT, *_ATTRS)], skip_errors=True))
        if q is self._quads[FUSED]:  # the fused pass's programs read every attribute, as the light's do
            # the polygon's radius: round the glow's dark reach over the stars alone, round its middle's over the map
            q.reach = max((middle_reach(row) if row[19] > 1.5 else dark_reach(row)) for row in data)
            if self._to_map:
                poly = self._middle_poly()
                name = "fused_sky_poly" if poly else "fused_sky"
                variants = ((name, True, True, poly), (name + "_dark", False, True, poly))
            else:
                p = self.fused_polygon
                variants = (("fused", True, False, p), ("fused_dark", False, False, p))
            for k in {kind for kind, _f, _n in q.runs}:
                for name, hdr, diffuse, poly in variants:
                    if f"{name}{k}" not in q.vaos:
                        q.vaos[f"{name}{k}"] = self.own(self.ctx.vertex_array(
                            self._fused_prog(k, hdr, diffuse, poly), [(q.buf, _FORMAT, *_ATTRS)], skip_errors=True))
        q.buf.write(raw)
        # one indirect command per run, (vertices, instances, first vertex, first instance) and a pad word:
        # moderngl steps through indirect commands 20 bytes at a time
        cmd = np.zeros((len(q.runs), 5), dtype=np.uint32)
        cmd[:, 0] = 6
        cmd[:, 1] = [n for _k, _f, n in q.runs]
        cmd[:, 3] = [f for _k, f, _n in q.runs]
        raw_cmd = cmd.tobytes()
        if q.commands is None or q.commands.size < len(raw_cmd):
            self.drop(q.commands)
            q.commands = self.own(self.ctx.buffer(reserve=2 * len(raw_cmd)))
        q.commands.write(raw_cmd)
        if q is self._quads[FUSED]:  # its tone map over the polygon round its visible light
            cmd[:, 0] = 3 * (POLY_SIDES - 2)
            if q.poly_commands is None or q.poly_commands.size < len(raw_cmd):
                self.drop(q.poly_commands)
                q.poly_commands = self.own(self.ctx.buffer(reserve=2 * len(raw_cmd)))
            q.poly_commands.write(cmd.tobytes())

    def _wanted_clusters(self, pos: np.ndarray, m_lim: float) -> tuple[int, ...]:
        """The globular clusters in view whose brightest members can reach ``m_lim`` from ``pos``."""
        if not self._gcl:
            return ()
        if self._gcl_centre is None:
            cat = self.catalog
            idx = np.array(self._gcl)
            self._gcl_centre = cat.directions()[idx] * cat.distance_pc[idx][:, None]
            globular = np.array([cat.kind[i] == "GCl" for i in self._gcl])
            with np.errstate(invalid="ignore"):
                rt = cat.distance_pc[idx] * np.radians(cat.rc_arcmin[idx] / 60.0) * 10.0 ** cat.king_c[idx]
            radius = cat.distance_pc[idx] * np.tan(np.radians(cat.major_arcmin[idx] / 60.0) / 2.0)
            self._gcl_rt = np.where(globular, rt, radius)
            # the brightest member: an old cluster's giants; an open cluster's brightest procedural star
            _l, b = gm.direction_to_lb(cat.directions()[idx])
            faint_from = gs.completeness_limit(b, np.full(len(idx), 0.5)) - 5.0 * np.log10(cat.distance_pc[idx] / 10.0)
            self._gcl_brightest = np.where(globular, _BRIGHTEST_MEMBER, faint_from)
        rel = self._gcl_centre - pos
        d = np.linalg.norm(rel, axis=1)
        near = np.maximum(d - self._gcl_rt, 1e-3)
        bright = self._gcl_brightest + 5.0 * np.log10(near) - 5.0 < m_lim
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
        if self._glow_rows is None:  # the glows' rows by catalogue index (made once)
            self._glow_rows = {int(ix): k for k, ix in enumerate(self.glows.index.tolist())}
        rows = self._glow_rows
        sets = []
        for i in wanted:
            if i not in self._cluster_cache:
                self._cluster_cache[i] = self._members(i)
            cs = self._cluster_cache[i]
            if cs is None:
                continue
            sets.append(cs)
            if i in rows and cat.kind[i] == "GCl":  # an open cluster has no glow of its own (a Cl+N: its nebula)
                fractions[rows[i]] = cs.unresolved_fraction(pos, m_lim)
        if wanted != self._stars_for:
            self._stars_for = wanted
            self._upload_stars(sets)
        return fractions

    def _members(self, i: int) -> dl.ClusterStars | None:
        """The drawn stars of cluster ``i``: a globular cluster's, or an open cluster's procedural members."""
        cat = self.catalog
        if cat.kind[i] == "GCl":
            return dl.cluster_stars(cat, i, seed=self.seed)
        f = self.field
        if f is None:
            return None
        if self._field_abs is None:
            self._field_abs = (f.positions, f.magnitude, ~f.at_infinity)
        members = dl.open_cluster_members(cat, i, *self._field_abs, seed=self.seed)
        return None if members is None else members.stars

    def _upload_stars(self, sets: list[dl.ClusterStars]) -> None:
        from spacesim.sky.colour import bv_to_rgb, bv_to_temperature

        self.drop(self._star_vao)
        self.drop(self._star_tone_vao)
        self.drop(self._star_sky_tone_vao)
        self.drop(self._star_buf)
        self._star_vao = self._star_buf = self._star_tone_vao = self._star_sky_tone_vao = None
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
        tone_prog = self.renderer._sprite_tone_prog  # the same vertex stage: the same sprites, tone-mapped
        if tone_prog is not None:
            self._star_tone_vao = self.own(self.ctx.vertex_array(
                tone_prog, [(self._star_buf, render_mod._VERTEX_FORMAT, *render_mod._ATTRIBUTES)], skip_errors=True))
        sky_prog = self.renderer._sky_sprite_prog  # the same, with the diffuse light added
        if sky_prog is not None:
            self._star_sky_tone_vao = self.own(self.ctx.vertex_array(
                sky_prog, [(self._star_buf, render_mod._VERTEX_FORMAT, *render_mod._ATTRIBUTES)], skip_errors=True))
        self.star_count = n


@contextlib.contextmanager
def _scissored(fbo: moderngl.Framebuffer, rect: tuple[int, int, int, int] | None) -> Iterator[None]:
    """Draw into ``fbo`` (bound) only inside ``rect`` (x, y, width, height; None: all of it) meanwhile."""
    if rect is None:
        yield
        return
    fbo.scissor = rect
    try:
        yield
    finally:
        fbo.scissor = None  # type: ignore[assignment]  # moderngl: None is the whole buffer again


_GLOWS: dict[int, dl.Glows] = {}
#: The cache entry of the catalogue's glows (:mod:`spacesim.core.arraycache`) and the modules they are
#: computed by (their source is part of its key)
GLOWS_CACHE = "deepsky-glows"
_GLOWS_MODULES = ("spacesim.deepsky.light", "spacesim.deepsky.catalog", "spacesim.galaxy.model", "spacesim.seed.coords")


def _glows_key(cat: DeepSkyCatalog) -> str:
    """Everything the glows of ``cat`` depend on: the code that makes them and ``cat``'s content
    (:attr:`DeepSkyCatalog.content_key`)."""
    return arraycache.digest(arraycache.source_key(*_GLOWS_MODULES), cat.content_key)


def _cached_glows(cat: DeepSkyCatalog) -> dl.Glows:
    """The glows of a catalogue, made once per process and kept in the user cache between runs (making them
    is a Python loop over 13,000 objects, about a second)."""
    key = id(cat)
    if key not in _GLOWS:
        disk_key = _glows_key(cat)
        got = arraycache.load(GLOWS_CACHE, disk_key)
        names = [f.name for f in dataclasses.fields(dl.Glows)]
        glows: dl.Glows | None = None
        if got is not None and set(got) == set(names):
            glows = dl.Glows(**{n: got[n] for n in names})
        if glows is None:
            glows = dl.glows(cat)
            arraycache.save(GLOWS_CACHE, disk_key, {n: getattr(glows, n) for n in names})
        _GLOWS[key] = glows
    return _GLOWS[key]
