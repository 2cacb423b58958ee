"""The marks drawn over the stars: names, constellation figures and names, boundaries, the RA/Dec grid,
the target's bracket and the centre crosshair (moderngl; no glfw).

Drawn after :meth:`StarRenderer.render` onto the same final RGBA8 target, with premultiplied alpha, by
one program (``shaders/marks.vert`` / ``marks.frag``) from one vertex buffer refilled each frame:
lines as quads (:func:`spacesim.sky.layout.quads`), glyphs as textured quads from a label atlas that
Pillow fills once per distinct string. All positions come from :mod:`spacesim.sky.layout` in float64,
so a label's anchor and a figure's line end are the pixels its stars are drawn on.

**Labels** name the brightest named stars in view — apparent magnitude (from the camera, like the star
pass) below :func:`label_limit` (3.5 at a 60° field, 2.5 mag deeper per factor 10 of zoom) — fading from
full at two magnitudes above that limit to 35 % at it; placed greedily by brightness so that none
overlaps another (:func:`spacesim.sky.layout.place_one`), after the target's label and before the
constellation names and grid labels (with ``only`` constellations chosen, their figures' named stars are
labelled however faint). A constellation's name is written at its label direction (as
seen from the Sun) scaled to the mean distance of its figure's stars, so it travels with the figure.

:attr:`SkyMarks.last` describes the last frame (placed labels, projected figure segments): tests read it.
"""
from __future__ import annotations

import math
import string
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any, Protocol

import moderngl
import numpy as np

from spacesim.core.resources import read_text
from spacesim.core.units import format_distance
from spacesim.deepsky.catalog import GALACTIC_FADE_PC, DeepSkyCatalog, unplaced_weight
from spacesim.gpu.objects import GLOwner
from spacesim.gpu.state import OVERLAY, gl_pass
from spacesim.nav.targeting import target_info
from spacesim.render.layer import Frame, MarkToggles, RenderTarget, Stage
from spacesim.seed.coords import apparent_magnitude, radec_to_unit, unit_to_radec
from spacesim.sky.constellations import boundary_arcs, figure_segments, hip_indices, load_constellations
from spacesim.sky.layout import ARC_STEP_DEG, LabelBox, Projector, grid_lines, grid_step, place_one, quads
from spacesim.sky.photometry import STOP_MAG

if TYPE_CHECKING:
    from spacesim.seed.camera import Camera
    from spacesim.sky.stars import StarField

class DrawTarget(Protocol):
    """Where the marks go: a framebuffer, or the window's screen at its current size."""

    @property
    def size(self) -> tuple[int, int]: ...

    def use(self) -> None: ...


__all__ = ["DrawTarget", "FrameMarks", "MarkToggles", "PlacedLabel", "SkyMarks", "label_limit"]

ATLAS_WIDTH = 1024
#: Longest grid sample arc (a meridian at ARC_STEP_DEG; a parallel's chord is shorter).
GRID_ARC_DEG = 1.5 * ARC_STEP_DEG
FONT_PX = 13
_FLOATS = 8  # px.xy, uv.xy, rgba
_NO_UV = (-1.0, -1.0)

# colours (linear-ish sRGB, alpha)
FIGURE_RGBA = (0.36, 0.56, 0.95, 0.60)
BOUNDARY_RGBA = (0.80, 0.55, 0.25, 0.45)
GRID_RGBA = (0.35, 0.65, 0.50, 0.35)
GRID_MAIN_RGBA = (0.45, 0.80, 0.60, 0.60)
CROSS_RGBA = (0.90, 0.90, 0.90, 0.55)
BRACKET_RGBA = (1.00, 0.82, 0.30, 0.95)
STAR_TEXT = (0.88, 0.92, 1.00)
#: the deep-sky objects' names (with the star names: the L key, ``shot --labels``)
DEEPSKY_TEXT = (1.00, 0.82, 0.62)
#: a deep-sky object is named down to this many magnitudes fainter than :func:`label_limit` (it is extended)
DEEPSKY_LABEL_EXTRA = 2.5
CON_TEXT = (0.55, 0.70, 1.00, 0.75)
GRID_TEXT = (0.55, 0.85, 0.65, 0.85)


def label_limit(fov_deg: float) -> float:
    """Faintest apparent magnitude that gets a name at a field of view.

    >>> label_limit(60.0), round(label_limit(6.0), 2)
    (3.5, 6.0)
    """
    return 3.5 + 2.5 * math.log10(60.0 / fov_deg)


@dataclass(frozen=True)
class PlacedLabel:
    text: str
    kind: str  # "target" | "star" | "constellation" | "grid"
    anchor: tuple[float, float]  # continuous pixels
    box: tuple[float, float, float, float]  # x0, y0, x1, y1
    alpha: float
    index: int  # field index (target, star), constellation order, −1 (grid), −2 − k (k-th deep-sky name)


@dataclass
class FrameMarks:
    """What the last :meth:`SkyMarks.draw` put on the image."""

    labels: list[PlacedLabel] = field(default_factory=list)
    #: figure segments drawn: (N, 2) pixels of both ends (after clipping) and the field indices
    figure_a: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    figure_b: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    figure_stars: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    segments: dict[str, int] = field(default_factory=dict)  # kind → segments drawn


class _Glyphs:
    """Every character a label can use, rendered once by Pillow into one RGBA8 texture with one upload (the
    image kept in the user cache: :func:`_atlas`).

    A label is laid out from its characters (advance widths from the font, no kerning), so a new string —
    the target's distance changing as you fly — never writes to the texture (a texture write while the
    GPU still reads it stalls the frame: ~50-100 ms on llvmpipe). Characters outside the set draw as "?".
    """

    def __init__(self, ctx: moderngl.Context, font_px: int, extra_chars: str = "") -> None:
        chars = "".join(sorted({c for c in string.printable if c.isprintable()} | set("°∞−×…′″·—")
                               | set(extra_chars)))
        img, glyphs, self.height = _atlas(font_px, chars)
        #: char → (atlas x, atlas y, cell width, offset of the cell's left edge from the pen, advance)
        self.glyphs: dict[str, tuple[int, int, int, float, float]] = glyphs
        self.size = (img.shape[1], img.shape[0])
        self.texture: moderngl.Texture | None = ctx.texture(self.size, 4, img.tobytes())
        self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._layouts: dict[str, tuple[np.ndarray, float]] = {}
        #: :meth:`quads`' glyph corners (position, uv; colour unset) by (text, whole pixel x0, y0)
        self._quads: dict[tuple[str, int, int], np.ndarray] = {}

    def layout(self, text: str) -> tuple[np.ndarray, float]:
        """((n, 6) per glyph: x offset, width, u0, v0, u1, v1; the label's width in pixels). Cached."""
        hit = self._layouts.get(text)
        if hit is not None:
            return hit
        if len(self._layouts) > 4096:
            self._layouts.clear()
        tw, th = self.size
        rows = []
        pen = 1.0
        for c in text:
            gx, gy, cw, off, adv = self.glyphs.get(c, self.glyphs["?"])
            rows.append((math.floor(pen + off), cw, gx / tw, gy / th, (gx + cw) / tw, (gy + self.height) / th))
            pen += adv
        arr = np.array(rows, dtype=np.float64).reshape(-1, 6)
        out = (arr, float(math.ceil(pen + 1.0)))
        self._layouts[text] = out
        return out

    def quads(self, text: str, x0: float, y0: float, rgba: tuple[float, ...]) -> np.ndarray:
        """(6n, 8) vertices drawing ``text`` with its box's top-left at whole pixel (x0, y0); the glyphs' corners
        kept by (text, whole pixel), so a label that stays put (a star's, while a body's name moves beside it
        or the eye's adaptation fades it) is only coloured again."""
        key = (text, math.floor(x0), math.floor(y0))
        corners = self._quads.get(key)
        if corners is None:
            if len(self._quads) > 4096:
                self._quads.clear()
            arr, _ = self.layout(text)
            n = len(arr)
            out = np.empty((n, 6, _FLOATS), dtype=np.float32)
            xl = math.floor(x0) + arr[:, 0]
            xr = xl + arr[:, 1]
            yt, yb = float(math.floor(y0)), float(math.floor(y0) + self.height)
            u0, v0, u1, v1 = arr[:, 2], arr[:, 3], arr[:, 4], arr[:, 5]
            # texture row r of the atlas is image row r (uploaded top first): v grows downward like y
            for k, (x, y, u, v) in enumerate(((xl, yt, u0, v0), (xr, yt, u1, v0), (xr, yb, u1, v1),
                                               (xl, yt, u0, v0), (xr, yb, u1, v1), (xl, yb, u0, v1))):
                out[:, k, 0] = x
                out[:, k, 1] = y
                out[:, k, 2] = u
                out[:, k, 3] = v
            corners = out.reshape(-1, _FLOATS)
            self._quads[key] = corners
        flat = corners.copy()
        flat[:, 4:8] = rgba
        return flat

    def release(self) -> None:
        if self.texture is not None:
            self.texture.release()
            self.texture = None


_Atlas = tuple[np.ndarray, dict[str, tuple[int, int, int, float, float]], int]
#: the user cache's entry of the glyph atlas of one font size (:mod:`spacesim.core.arraycache`)
ATLAS_CACHE = "marks-atlas"


def _atlas_key(font_px: int, chars: str) -> str:
    """What the atlas depends on: the code drawing it, Pillow's version, the font file (the first candidate
    that is there: its path, size and time), the size and the characters."""
    import os
    from pathlib import Path

    import PIL  # the package alone: its version, not the imaging modules

    from spacesim.core import arraycache
    from spacesim.render.hud import _font_paths

    path = next((p for p in _font_paths() if Path(p).is_file()), None)
    st = os.stat(path) if path is not None else None
    return arraycache.digest(arraycache.source_key("spacesim.render.marks", "spacesim.render.hud"),
                             PIL.__version__, str(path), st and st.st_size, st and st.st_mtime_ns, font_px, chars)


def _atlas(font_px: int, chars: str) -> _Atlas:
    """(the premultiplied RGBA8 atlas, row 0 at the top; the glyphs of :class:`_Glyphs`; the cell height):
    read from the user cache, else drawn by :func:`_draw_atlas` and stored."""
    from spacesim.core import arraycache

    name, key = f"{ATLAS_CACHE}-{font_px}", _atlas_key(font_px, chars)
    got = arraycache.load(name, key)
    if got is not None and {"image", "codes", "cells", "height"} <= set(got) and len(got["codes"]) == len(chars):
        glyphs = {chr(int(c)): (int(r[0]), int(r[1]), int(r[2]), float(r[3]), float(r[4]))
                  for c, r in zip(got["codes"].tolist(), got["cells"].tolist(), strict=True)}
        return got["image"], glyphs, int(got["height"])
    img, glyphs, height = _draw_atlas(font_px, chars)
    arraycache.save(name, key, {"image": img, "codes": np.array([ord(c) for c in glyphs], dtype=np.int64),
                                "cells": np.array(list(glyphs.values()), dtype=np.float64).reshape(-1, 5),
                                "height": np.array(height, dtype=np.int64)})
    return img, glyphs, height


def _draw_atlas(font_px: int, chars: str) -> _Atlas:
    """Every character of ``chars`` drawn by Pillow (white, a black stroke of one pixel) into cells of one
    height, rows of :data:`ATLAS_WIDTH` pixels, the image's height a power of two (:func:`_atlas`)."""
    from PIL import Image, ImageDraw  # the glyph atlas only (a shot without marks never needs it)

    from spacesim.render.hud import _font

    font, _ = _font(font_px)
    boxes = {c: font.getbbox(c, stroke_width=1, anchor="la") for c in chars}
    top = min(0, *(int(b[1]) for b in boxes.values()))
    height = max(math.ceil(b[3]) for b in boxes.values()) - top + 2
    cells = []
    for c in chars:
        x0, _, x1, _ = boxes[c]
        left = min(0, math.floor(x0))
        cells.append((c, left, math.ceil(x1) - left + 2))
    width = ATLAS_WIDTH
    rows, x = 1, 0
    for _, _, cw in cells:
        if x + cw > width:
            rows, x = rows + 1, 0
        x += cw
    tex_h = 1 << max(0, (rows * height - 1).bit_length())
    img = Image.new("RGBA", (width, tex_h), (0, 0, 0, 0))
    draw = ImageDraw.Draw(img)
    glyphs: dict[str, tuple[int, int, int, float, float]] = {}
    x = y = 0
    for c, left, cw in cells:
        if x + cw > width:
            x, y = 0, y + height
        draw.text((x + 1 - left, y + 1 - top), c, font=font, anchor="la", fill=(255, 255, 255, 255),
                  stroke_width=1, stroke_fill=(0, 0, 0, 255))
        glyphs[c] = (x, y, cw, float(left - 1), float(font.getlength(c)))
        x += cw
    a = np.asarray(img, dtype=np.float32) / 255.0
    a[..., :3] *= a[..., 3:4]  # premultiplied
    return np.round(a * 255.0).astype(np.uint8), glyphs, height


@dataclass(frozen=True)
class _Label:
    """A label that asks for a place: where its anchor is, what it says, how it is drawn."""

    anchor: tuple[float, float]
    text: str
    kind: str  # "target" | "star" | "constellation" | "grid"
    alpha: float
    owner: int  # PlacedLabel.index
    gap: float  # pixels kept free between the anchor and the box
    centred: bool = False


#: the colour of each kind of label
LABEL_RGB = {"target": BRACKET_RGBA[:3], "star": STAR_TEXT, "constellation": CON_TEXT[:3], "grid": GRID_TEXT[:3],
             "deepsky": DEEPSKY_TEXT}


class _Shapes:
    """The line vertices of one frame of marks, and how many segments of each kind (``frame.segments``)."""

    def __init__(self, frame: FrameMarks) -> None:
        self.frame = frame
        self.verts: list[np.ndarray] = []

    def count(self, kind: str, n: int) -> None:
        self.frame.segments[kind] = self.frame.segments.get(kind, 0) + n

    def lines(self, p1: np.ndarray, p2: np.ndarray, width: float, rgba: tuple[float, ...], kind: str) -> None:
        self.count(kind, len(p1))
        if len(p1):
            self.verts.append(_with(quads(p1, p2, width), rgba))


@dataclass(frozen=True)
class _ViewMarks:
    """A view's marks without the bodies' names (:meth:`SkyMarks._view_marks`)."""

    verts: list[np.ndarray]
    segments: dict[str, int]
    figure_a: np.ndarray
    figure_b: np.ndarray
    figure_stars: np.ndarray
    head: list[_Label]  # the target's label
    stars: list[_Label]
    deep_sky: list[_Label]
    tail: list[_Label]  # the constellations' and the grid's


class SkyMarks(GLOwner):
    """Draws the marks for one star field (module docstring)."""

    def __init__(self, ctx: moderngl.Context, stars: StarField, names: Mapping[int, str] | None = None,
                 *, scale: float = 1.0) -> None:
        self._init_owner(ctx)
        self.toggles = MarkToggles()
        self.target: int | None = None
        #: a named place that is the target instead of a star (the Sun, the Galactic Centre): (name, pc)
        self.place: tuple[str, tuple[float, float, float]] | None = None
        self._stops = 0.0  # the exposure state of the frame being drawn (draw_marks)
        #: the date the stars are marked at (TT JD; a frame's ``jd_tt`` sets it): the star pass moves them by
        #: their proper motions to it, the figures, names and the bracket follow (None: the catalogue's epoch)
        self.jd_tt: float | None = None
        self._years = 0.0  # the quantised years since the field's epoch of the frame being drawn
        #: boxes (x0, y0, x1, y1, pixels) no label may cover: the HUD's panel
        self.avoid: list[tuple[float, float, float, float]] = []
        self.scale = float(scale)
        #: False: :meth:`draw` draws nothing (the help overlay is modal)
        self.shown = True
        #: name the deep-sky objects with the star names (off where they are not drawn: ``--no-deep-sky``)
        self.deep_sky_names = True
        #: more named points for the star labels, asked for each frame (the Solar System's bodies, drawn
        #: before the marks): (x, y) image pixels, the name, the apparent magnitude, the disc radius in px,
        #: the distance; what lies behind a disc (stars, farther bodies) gets no name
        self.extra_labels: Callable[[], list[tuple[float, float, str, float, float, float]]] | None = None
        self.last = FrameMarks()
        self._buffer: moderngl.Buffer | None = None
        self._vao: moderngl.VertexArray | None = None
        self._capacity = 0
        self._atlas: _Glyphs | None = None
        self._grid_key: tuple[float, float] | None = None
        self._last_key: tuple[Any, ...] | None = None
        #: the last view's marks before the bodies' names (:meth:`_view_marks`) and what they were made for
        self._view_key: tuple[Any, ...] | None = None
        self._view: _ViewMarks | None = None
        self._sky_key: tuple[Any, ...] | None = None
        self._sky_verts: list[np.ndarray] = []
        self._sky_counts: dict[str, int] = {}
        self._vertices = 0
        self._grid: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        try:
            self._prog = self.own(ctx.program(vertex_shader=read_text("shaders", "marks.vert"),
                                               fragment_shader=read_text("shaders", "marks.frag")))
            from spacesim.sky.constellations import load_constellations as _cons

            chars = "".join(set("".join(names.values()) if names else "") | set("".join(
                c.name.upper() for c in _cons().values())) | set("".join(_deepsky_labels()[2])))
            self._chars = chars
            self._atlas = _Glyphs(ctx, max(8, round(FONT_PX * self.scale)), chars)
        except BaseException:
            self.release()
            raise
        self.set_stars(stars, names)

    def set_scale(self, scale: float) -> None:
        """Text and line widths for another content scale (the window moved to a HiDPI monitor)."""
        if scale == self.scale or self._atlas is None:
            return
        self.scale = float(scale)
        self._atlas.release()
        self._atlas = _Glyphs(self.ctx, max(8, round(FONT_PX * self.scale)), self._chars)
        self._last_key = self._sky_key = self._view_key = None

    # -- data ------------------------------------------------------------------------------------
    def set_stars(self, stars: StarField, names: Mapping[int, str] | None = None) -> None:
        self._last_key = self._view_key = None
        self.field = stars
        self.names = dict(names or {})
        named = list(self.names)
        where = hip_indices(stars, named)
        self._lab_idx = where[where >= 0]
        self._lab_text = [self.names[h] for h, i in zip(named, where.tolist(), strict=True) if i >= 0]
        a, b, owner = figure_segments(stars)
        self._fig_a, self._fig_b, self._fig_owner = a, b, owner
        cons = list(load_constellations().values())
        self._con_ids = [c.id for c in cons]
        anchors, texts, con_of, drift = [], [], [], []
        for k, con in enumerate(cons):
            mine = np.concatenate([a[owner == k], b[owner == k]])
            if len(mine) == 0:
                continue
            fin = mine[~stars.at_infinity[mine]]
            dist = float(np.linalg.norm(stars.positions[fin], axis=1).mean()) if len(fin) else 1.0
            anchors.append(radec_to_unit(con.label_ra, con.label_dec) * dist)
            # the name travels with its figure: the mean space motion of its stars (pc per year)
            drift.append(np.asarray(stars.velocity[fin], dtype=np.float64).mean(axis=0) if len(fin) else np.zeros(3))
            texts.append(con.name)
            con_of.append(con.id)
        self._con_anchor = np.array(anchors, dtype=np.float64).reshape(-1, 3)
        self._con_drift = np.array(drift, dtype=np.float64).reshape(-1, 3)
        self._con_text = texts
        self._con_of = con_of
        # the deep-sky objects' names: the real sky's, so only over the catalogue's stars
        if stars.source == "hipparcos":
            self._ds_pos, self._ds_inf, self._ds_text, self._ds_mag = _deepsky_labels()
        else:
            self._ds_pos, self._ds_inf, self._ds_mag = np.zeros((0, 3)), np.zeros(0, bool), np.zeros(0)
            self._ds_text = []

    # -- GL ownership: GLOwner (own, drop), plus the label atlas's texture -------------------------
    @property
    def live_objects(self) -> int:
        return len(self._objects) + (1 if self._atlas is not None and self._atlas.texture is not None else 0)

    @property
    def glyphs(self) -> _Glyphs | None:
        """The label atlas: every glyph the labels use, laid out once (None after :meth:`release`)."""
        return self._atlas

    def release(self) -> None:
        self.release_owned()
        self._buffer = self._vao = None
        self._capacity = 0
        if self._atlas is not None:
            self._atlas.release()
            self._atlas = None

    def _upload(self, data: np.ndarray) -> None:
        grown = self.grown(self._buffer, self._capacity, data.nbytes)
        if grown is not None:
            self.drop(self._vao)
            self._buffer, self._capacity = grown
            self._vao = self.own(self.ctx.vertex_array(
                self._prog, [(self._buffer, "2f 2f 4f", "in_px", "in_uv", "in_color")]))
        assert self._buffer is not None
        self._buffer.write(data.tobytes())

    # -- per frame -----------------------------------------------------------------------------------
    def _apparent(self, proj: Projector, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(eye vectors, apparent magnitudes) of field stars ``idx`` seen from the camera."""
        f = self.field
        inf = f.at_infinity[idx]
        pos = f.positions_at(None if self._years == 0.0 else f.epoch_jd + self._years * 365.25, idx)
        eye = np.where(inf[:, None], proj.eye_dirs(pos), proj.eye_points(pos))
        d = np.linalg.norm(pos - proj.position, axis=1)
        mag = f.magnitude[idx].astype(np.float64)
        with np.errstate(divide="ignore"):
            m = np.where(inf, mag, apparent_magnitude(mag, np.maximum(d, 1e-300)))
        m = np.where(~inf & (d < 1e-9), np.inf, m)
        if proj.beta is not None and len(idx):  # as bright as the star pass draws them when moving
            from spacesim.sky.colour import rgb_to_temperature
            from spacesim.sky.relativity import magnitude_shift

            rel = np.where(inf[:, None], pos, pos - proj.position)
            n = rel / np.maximum(np.linalg.norm(rel, axis=1, keepdims=True), 1e-300)
            m = m + magnitude_shift(n, rgb_to_temperature(f.color[idx]), proj.beta)
        return eye, m

    # -- the Layer interface (spacesim.render.layer) --------------------------------------------------
    #: drawn over the final image
    stage: Stage = "overlay"

    def prepare(self, frame: Frame) -> None:
        """Nothing to take: the frame's camera, size and fov are the arguments of :meth:`draw_marks`."""

    def draw(self, frame: Frame, target: RenderTarget) -> FrameMarks:
        """:meth:`draw_marks` for the frame's camera and fov, unless :attr:`shown` is off (then no marks:
        :attr:`last` is empty)."""
        if not self.shown:
            self.last = FrameMarks()
            return self.last
        self.jd_tt = getattr(frame, "jd_tt", None)
        return self.draw_marks(frame.camera, target, frame.fov_deg, frame.velocity, stops=frame.stops)

    def draw_marks(self, camera: Camera, target: DrawTarget, fov_deg: float,
                   velocity: np.ndarray | None = None, stops: float = 0.0) -> FrameMarks:
        """Blend the marks that :attr:`toggles` ask for (and the target bracket) onto ``target``; with a
        ``velocity`` (fraction of c, world frame) where an observer moving so sees their stars. ``stops``
        is the frame's exposure state (] / [ and the eye's adaptation): a star's name fades with the star,
        its magnitude taken ``STOP_MAG·stops`` brighter (in steps of 0.05 stops, so that a slowly
        adapting eye does not re-place the labels every frame)."""
        self._stops = round(float(stops) * 20.0) / 20.0 if math.isfinite(stops) else 0.0
        self._years = _marked_years(self.field, self.jd_tt, fov_deg)
        t = self.toggles
        if not t.any() and self.target is None and self.place is None:
            self.last = FrameMarks()
            return self.last  # nothing asked for: no work at all
        rot = camera.orientation_matrix()
        pos = np.asarray(camera.position, dtype=np.float64)
        extra = self.extra_labels() if (t.labels and self.extra_labels is not None) else []
        vel = None if velocity is None or not np.any(velocity) else np.asarray(velocity, np.float64).reshape(3)
        key = (rot.tobytes(), pos.tobytes(), tuple(target.size), float(fov_deg), tuple(vars(t).values()),
               self.target, self.place, self.scale, tuple(self.avoid), None if vel is None else vel.tobytes(),
               tuple(extra), self._stops, self._years, self.deep_sky_names)
        if key == self._last_key and self._vertices:  # the same view as the last frame: draw it again
            self._render(target)
            return self.last
        if not (np.isfinite(rot).all() and np.isfinite(pos).all()) or self._atlas is None:
            self.last = FrameMarks()
            return self.last
        size = (target.size[0], target.size[1])
        # everything but the bodies' names: the same view (a camera at rest near a planet, which moves under it)
        # reuses it, the bodies' labels placed again with the rest (the bodies first: a planet's name wins)
        view_key = key[:10] + key[11:]
        if view_key != self._view_key or self._view is None:
            self._view = self._view_marks(camera, rot, pos, size, fov_deg, vel)
            self._view_key = view_key
        view = self._view
        frame = FrameMarks(figure_a=view.figure_a, figure_b=view.figure_b, figure_stars=view.figure_stars,
                           segments=dict(view.segments))
        self.last = frame
        labels = list(view.head)
        if extra:
            labels += self._extra_labels(extra, size, fov_deg)
        discs = [(x, y, rho) for x, y, _, _, rho, _ in extra if rho > 1.0]  # none named through a planet's disc
        labels += [lab for lab in view.stars if not _behind(lab.anchor, discs)]
        labels += [lab for lab in view.deep_sky if not _behind(lab.anchor, discs)]
        labels += view.tail
        text_verts = self._place(labels, size, frame)
        allv = view.verts + text_verts
        self._last_key = key
        self._vertices = 0
        if not allv:
            return frame
        data = np.concatenate(allv).astype(np.float32)
        self._upload(data)
        self._vertices = len(data)
        self._render(target)
        return frame

    def _view_marks(self, camera: Camera, rot: np.ndarray, pos: np.ndarray, size: tuple[int, int],
                    fov_deg: float, vel: np.ndarray | None) -> _ViewMarks:
        """What a view's marks are before the bodies' names (:attr:`extra_labels`) join them: the shapes, the
        target's label, and the stars', deep-sky objects', constellations' and grid's labels in priority order
        (those a body's disc hides are dropped later, with the bodies' places of the frame)."""
        t = self.toggles
        frame = FrameMarks()
        proj = Projector.from_pose(rot, pos, size, fov_deg, vel)
        shapes = _Shapes(frame)
        self._sky_shapes(shapes, proj, rot, fov_deg)
        self._figure_shapes(shapes, proj)
        if t.crosshair:
            self._crosshair(shapes, size)
        head: list[_Label] = []
        if self.target is not None and 0 <= self.target < len(self.field):
            head.append(self._target_label(shapes, proj, camera, self.target))
        elif self.place is not None and np.isfinite(np.asarray(self.place[1], dtype=np.float64)).all():
            head.append(self._place_label(shapes, proj, camera, *self.place))
        stars = self._star_labels(proj, fov_deg, frame.figure_stars) if t.labels and len(self._lab_idx) else []
        deep = (self._deepsky_object_labels(proj, fov_deg, pos)
                if t.labels and self.deep_sky_names and len(self._ds_text) else [])
        tail: list[_Label] = []
        if t.names and len(self._con_anchor):
            tail += self._constellation_labels(proj)
        if t.grid:
            tail += [_Label(anchor, text, "grid", GRID_TEXT[3], -1, 3.0 * self.scale)
                     for anchor, text in _grid_labels(proj, camera, fov_deg)]
        return _ViewMarks(shapes.verts, frame.segments, frame.figure_a, frame.figure_b, frame.figure_stars, head,
                          stars, deep, tail)

    def _sky_shapes(self, shapes: _Shapes, proj: Projector, rot: np.ndarray, fov_deg: float) -> None:
        """The grid and the boundaries. They are directions: they depend on the rotation only, so flying
        straight (the autopilot's approach) reuses their vertices."""
        t, s = self.toggles, self.scale
        sky_key = (rot.tobytes(), proj.size, float(fov_deg), s, t.grid, t.boundaries,
                   None if proj.beta is None else proj.beta.tobytes())
        if sky_key != self._sky_key:
            self._sky_key, self._sky_verts, self._sky_counts = sky_key, [], {}
            if t.grid:
                self._sky_verts += self._grid_vertices(proj, fov_deg, s)
            if t.boundaries:
                bound_a, bound_b = boundary_arcs()  # made on the first frame that draws them
                e1, e2 = proj.eye_dirs(bound_a), proj.eye_dirs(bound_b)
                near = proj.visible_arcs(e1, e2, ARC_STEP_DEG * 1.5)
                p1, p2, _ = proj.segments(e1[near], e2[near])
                self._sky_counts["boundaries"] = len(p1)
                if len(p1):
                    self._sky_verts.append(_with(quads(p1, p2, 1.0 * s), BOUNDARY_RGBA))
        shapes.verts += self._sky_verts
        for kind, n in self._sky_counts.items():
            shapes.count(kind, n)

    def _figure_shapes(self, shapes: _Shapes, proj: Projector) -> None:
        """The constellation figures (only those of :attr:`MarkToggles.only`, when some are named)."""
        t = self.toggles
        if not (t.lines and len(self._fig_a)):
            return
        fa, fb = self._fig_a, self._fig_b
        if t.only:
            allowed = [k for k, cid in enumerate(self._con_ids) if cid in t.only]
            sel = np.isin(self._fig_owner, allowed)
            fa, fb = fa[sel], fb[sel]
        ea, _ = self._apparent(proj, fa)
        eb, _ = self._apparent(proj, fb)
        p1, p2, front = proj.segments(ea, eb)
        frame = shapes.frame
        frame.figure_a, frame.figure_b = p1, p2
        frame.figure_stars = np.stack([fa[front], fb[front]], axis=1)
        shapes.lines(p1, p2, 1.6 * self.scale, FIGURE_RGBA, "figures")

    def _crosshair(self, shapes: _Shapes, size: tuple[int, int]) -> None:
        s = self.scale
        w, h = size
        cx, cy, r0, r1 = w / 2.0, h / 2.0, 4.0 * s, 12.0 * s
        c1 = np.array([[cx - r1, cy], [cx + r0, cy], [cx, cy - r1], [cx, cy + r0]])
        c2 = np.array([[cx - r0, cy], [cx + r1, cy], [cx, cy - r0], [cx, cy + r1]])
        shapes.lines(c1, c2, 1.5 * s, CROSS_RGBA, "crosshair")

    def _target_label(self, shapes: _Shapes, proj: Projector, camera: Camera, i: int) -> _Label:
        """The target's bracket (or, out of view, an arrow at the edge pointing the way to turn) and label."""
        e, _ = self._apparent(proj, np.array([i]))
        return self._bracket_label(shapes, proj, e, target_info(camera, self.field, i, self.names).label(), i)

    def _place_label(self, shapes: _Shapes, proj: Projector, camera: Camera, name: str,
                     position: tuple[float, float, float]) -> _Label:
        """A named place as the target (the Sun, the Galactic Centre): its bracket and its name and distance."""
        where = np.asarray([position], dtype=np.float64)
        d = float(np.linalg.norm(where[0] - np.asarray(camera.position, dtype=np.float64)))
        return self._bracket_label(shapes, proj, proj.eye_points(where), f"{name}  {format_distance(d)}", -1)

    def _bracket_label(self, shapes: _Shapes, proj: Projector, e: np.ndarray, text: str, i: int) -> _Label:
        s = self.scale
        w, h = proj.size
        r = 10.0 * s
        tx = ty = math.nan
        if proj.in_front(e)[0]:
            (tx, ty), = proj.pixels(e)
        if -r <= tx <= w + r and -r <= ty <= h + r:
            shapes.lines(*_bracket(tx, ty, r, 5.0 * s), 1.5 * s, BRACKET_RGBA, "bracket")
            anchor, gap = (tx, ty), r + 3.0 * s
        else:
            (ax, ay), (p1, p2) = _edge_arrow(e[0], (w, h), 24.0 * s, 8.0 * s)
            shapes.lines(p1, p2, 1.5 * s, BRACKET_RGBA, "arrow")
            anchor, gap = (ax, ay), 12.0 * s
        return _Label(anchor, text, "target", 1.0, i, gap)

    def _star_labels(self, proj: Projector, fov_deg: float, figure_stars: np.ndarray) -> list[_Label]:
        """The named stars in view brighter than :func:`label_limit`, brightest first (fading toward it)."""
        t = self.toggles
        w, h = proj.size
        eye, m = self._apparent(proj, self._lab_idx)
        m = m - STOP_MAG * self._stops  # as bright as the eye sees it now: adaptation dims the name too
        limit = label_limit(fov_deg)
        px = proj.pixels(eye)
        bright = m < limit
        if t.lines and t.only:  # the stars of the constellations asked for are named however faint
            bright |= np.isin(self._lab_idx, figure_stars)
        ok = proj.in_front(eye) & bright & (px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0) & (px[:, 1] < h)
        out = []
        rows = np.flatnonzero(ok)[np.argsort(m[ok], kind="stable")]
        alphas = np.clip(0.35 + 0.65 * (limit - m[rows]) / 2.0, 0.35, 1.0).tolist()
        xs, ys, idx = px[rows, 0].tolist(), px[rows, 1].tolist(), self._lab_idx[rows].tolist()
        for j, k in enumerate(rows.tolist()):
            if self.target is not None and int(idx[j]) == self.target:
                continue
            out.append(_Label((xs[j], ys[j]), self._lab_text[k], "star", alphas[j], int(idx[j]), 4.0 * self.scale))
        return out

    def _deepsky_object_labels(self, proj: Projector, fov_deg: float, pos: np.ndarray) -> list[_Label]:
        """The deep-sky objects in view brighter than :func:`label_limit` + :data:`DEEPSKY_LABEL_EXTRA` (V as
        catalogued, from the Sun), brightest first; one with no distance faded as its light is
        (:func:`~spacesim.deepsky.catalog.unplaced_weight` of the camera at ``pos``), none where that is 0."""
        w, h = proj.size
        eye = np.where(self._ds_inf[:, None], proj.eye_dirs(self._ds_pos), proj.eye_points(self._ds_pos))
        px = proj.pixels(eye)
        limit = label_limit(fov_deg) + DEEPSKY_LABEL_EXTRA
        ok = (proj.in_front(eye) & (self._ds_mag < limit) & (px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0)
              & (px[:, 1] < h))
        weight = None
        sun = float(np.linalg.norm(pos))
        if sun > GALACTIC_FADE_PC[0] and self._ds_inf.any():
            weight = np.where(self._ds_inf, unplaced_weight(sun, _deepsky_labels_beyond()), 1.0)
            ok &= weight > 0.0
        out = []
        rows = np.flatnonzero(ok)[np.argsort(self._ds_mag[ok], kind="stable")]
        alpha = np.clip(0.35 + 0.65 * (limit - self._ds_mag[rows]) / 2.0, 0.35, 1.0)
        alphas = (alpha if weight is None else alpha * weight[rows]).tolist()
        xs, ys = px[rows, 0].tolist(), px[rows, 1].tolist()
        for j, k in enumerate(rows.tolist()):
            out.append(_Label((xs[j], ys[j]), self._ds_text[k], "deepsky", alphas[j], -2 - k, 6.0 * self.scale))
        return out

    def _extra_labels(self, extra: list[tuple[float, float, str, float, float, float]], size: tuple[int, int],
                      fov_deg: float) -> list[_Label]:
        """:attr:`extra_labels` in view, named like the stars (a resolved disc however faint), brightest first,
        none behind a nearer disc."""
        w, h = size
        limit = label_limit(fov_deg)
        out = []
        for x, y, text, m, rho, dist in sorted(extra, key=lambda e: e[3]):
            if not (0 <= x < w and 0 <= y < h) or not (m < limit or rho > 1.0):
                continue
            if _behind((x, y), [(x2, y2, r2) for x2, y2, _, _, r2, d2 in extra if d2 < dist and r2 > 1.0]):
                continue
            alpha = float(np.clip(0.35 + 0.65 * (limit - m) / 2.0, 0.35, 1.0))
            out.append(_Label((x, y), text, "star", alpha, -1, 4.0 * self.scale + rho))
        return out

    def _constellation_labels(self, proj: Projector) -> list[_Label]:
        """The constellations' names in view (of :attr:`MarkToggles.only`, when some are named), centred."""
        only = self.toggles.only
        w, h = proj.size
        eye = proj.eye_points(self._con_anchor + self._years * self._con_drift)
        px = proj.pixels(eye)
        ok = proj.in_front(eye) & (px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0) & (px[:, 1] < h)
        return [_Label((float(px[k, 0]), float(px[k, 1])), self._con_text[k].upper(), "constellation", CON_TEXT[3],
                       int(k), 0.0, centred=True)
                for k in np.flatnonzero(ok).tolist() if not (only and self._con_of[k] not in only)]

    def _place(self, labels: list[_Label], size: tuple[int, int], frame: FrameMarks) -> list[np.ndarray]:
        """Place ``labels`` greedily in priority order, none over another nor over :attr:`avoid`; the glyph
        vertices of those placed (recorded in ``frame.labels``)."""
        if not labels:
            return []
        atlas = self._atlas
        assert atlas is not None
        placed: list[tuple[float, float, float, float]] = list(self.avoid)
        out: list[np.ndarray] = []
        kept: list[tuple[_Label, tuple[float, float, float, float]]] = []
        for label in labels:  # each kind has its own gap
            box = place_one(LabelBox(label.anchor, float(atlas.layout(label.text)[1]), float(atlas.height),
                                     gap=label.gap, centred=label.centred), size, placed)
            if box is not None:
                kept.append((label, box))
        for label, (x0, y0, x1, y1) in kept:
            out.append(atlas.quads(label.text, x0, y0, (*LABEL_RGB[label.kind], label.alpha)))
            frame.labels.append(PlacedLabel(label.text, label.kind, label.anchor, (x0, y0, x1, y1), label.alpha,
                                            label.owner))
        return out

    def _grid_vertices(self, proj: Projector, fov_deg: float, s: float) -> list[np.ndarray]:
        step = grid_step(fov_deg)
        if step != self._grid_key:
            self._grid, self._grid_key = grid_lines(*step), step
        assert self._grid is not None
        ga, gb, kinds = self._grid
        e1, e2 = proj.eye_dirs(ga), proj.eye_dirs(gb)
        near = proj.visible_arcs(e1, e2, GRID_ARC_DEG)
        out = []
        for k, rgba, width in ((0, GRID_RGBA, 1.0), (1, GRID_RGBA, 1.0), (2, GRID_MAIN_RGBA, 1.5)):
            sel = near & (kinds == k)
            p1, p2, _ = proj.segments(e1[sel], e2[sel])
            self._sky_counts["grid"] = self._sky_counts.get("grid", 0) + len(p1)
            if len(p1):
                out.append(_with(quads(p1, p2, width * s), rgba))
        return out

    def _render(self, target: DrawTarget) -> None:
        assert self._vao is not None and self._atlas is not None and self._atlas.texture is not None
        w, h = target.size
        target.use()
        self._prog["viewport"].value = (float(w), float(h))
        self._atlas.texture.use(0)
        self._prog["atlas"].value = 0
        with gl_pass(self.ctx, OVERLAY):  # premultiplied alpha, like the HUD's panels
            self._vao.render(moderngl.TRIANGLES, vertices=self._vertices)


def _marked_years(field: StarField, jd_tt: float | None, fov_deg: float) -> float:
    """The years since ``field``'s epoch its stars are marked at: ``jd_tt``'s, in steps small enough that the
    fastest star (Barnard's, 10″ a year) moves under 0.05 px of a 720-px-high image between two (0.01 yr at
    a 60° field, less as it narrows), so that a running clock re-lays the marks only that often.

    >>> from spacesim.sky.stars import single_star
    >>> f = single_star((0.0, 0.0, -2.0), 1.0, at_infinity=False)
    >>> _marked_years(f, f.epoch_jd + 365.25 * 48008.754321, 60.0), _marked_years(f, None, 60.0)
    (48008.75, 0.0)
    """
    if jd_tt is None or not math.isfinite(jd_tt):
        return 0.0
    step = 0.01 * min(1.0, fov_deg / 60.0)
    return round(field.years_since_epoch(jd_tt) / step) * step


@lru_cache(maxsize=1)
def _deepsky_labels() -> tuple[np.ndarray, np.ndarray, list[str], np.ndarray]:
    """(positions or directions, at infinity, text, V) of the deep-sky objects that get a name: the Messier
    objects ("M31") and the others with a common name (OpenNGC's first, or the Local Group's)."""
    idx, cat = _deepsky_label_rows()
    if cat is None:
        return np.zeros((0, 3)), np.zeros(0, bool), [], np.zeros(0)
    common = np.array([bool(c) for c in cat.common], dtype=bool).reshape(-1)
    messier = np.asarray(cat.messier) > 0
    text = [cat.label[i] if messier[i] or not common[i] else cat.common[i] for i in idx.tolist()]
    return cat.positions()[idx], ~np.isfinite(cat.distance_pc[idx]), text, cat.vmag[idx].astype(np.float64)


@lru_cache(maxsize=1)
def _deepsky_labels_beyond() -> np.ndarray:
    """Whether each of :func:`_deepsky_labels`' objects lies beyond the Milky Way (made the first time a camera
    far enough from the Sun to fade one asks: :attr:`~spacesim.deepsky.catalog.DeepSkyCatalog.extragalactic`)."""
    idx, cat = _deepsky_label_rows()
    return np.zeros(0, bool) if cat is None else cat.extragalactic[idx].copy()


@lru_cache(maxsize=1)
def _deepsky_label_rows() -> tuple[np.ndarray, DeepSkyCatalog | None]:
    """The catalogue rows of the deep-sky objects that get a name, and the catalogue (None without one)."""
    try:
        from spacesim.deepsky.catalog import load_catalog

        cat = load_catalog()
    except Exception:  # no OpenNGC database: the marks go on without deep-sky names
        return np.zeros(0, np.int64), None
    common = np.array([bool(c) for c in cat.common], dtype=bool).reshape(-1)
    local = np.array([s.startswith("McConnachie") for s in cat.distance_source], dtype=bool).reshape(-1)
    messier = np.asarray(cat.messier) > 0
    with np.errstate(invalid="ignore"):
        bright = np.isfinite(cat.vmag) & (cat.vmag < 10.0)
    return np.flatnonzero(bright & (messier | common | local)).astype(np.int64), cat


def _behind(anchor: tuple[float, float], discs: list[tuple[float, float, float]]) -> bool:
    """Whether a point of the image lies on one of the discs (x, y, radius in px).

    >>> _behind((10.0, 10.0), [(12.0, 10.0, 3.0)]), _behind((10.0, 10.0), [(20.0, 10.0, 3.0)])
    (True, False)
    """
    return any((anchor[0] - x) ** 2 + (anchor[1] - y) ** 2 < r * r for x, y, r in discs)


def _with(px: np.ndarray, rgba: tuple[float, ...]) -> np.ndarray:
    out = np.empty((len(px), _FLOATS), dtype=np.float32)
    out[:, 0:2] = px
    out[:, 2:4] = _NO_UV
    out[:, 4:8] = rgba
    return out


def _edge_arrow(eye: np.ndarray, size: tuple[int, int], inset: float, arm: float
                ) -> tuple[tuple[float, float], tuple[np.ndarray, np.ndarray]]:
    """Where a target out of view is, as an arrow ``inset`` pixels inside the image edge on the line from
    the centre toward it (eye x right, y up; for a target behind, the way its direction leans): the
    arrow's tip and its three segments (the head and a short shaft)."""
    w, h = size
    dx, dy = float(eye[0]), -float(eye[1])  # image y points down
    n = math.hypot(dx, dy)
    dx, dy = (dx / n, dy / n) if n > 1e-12 else (0.0, 1.0)  # straight behind: point down
    cx, cy = w / 2.0, h / 2.0
    hx, hy = max(1.0, cx - inset), max(1.0, cy - inset)
    t = min(hx / abs(dx) if dx else math.inf, hy / abs(dy) if dy else math.inf)
    tip = (cx + dx * t, cy + dy * t)
    back = (tip[0] - dx * arm, tip[1] - dy * arm)
    side = (-dy * arm * 0.6, dx * arm * 0.6)
    p1 = np.array([tip, tip, tip])
    p2 = np.array([(back[0] + side[0], back[1] + side[1]), (back[0] - side[0], back[1] - side[1]),
                   (tip[0] - dx * 2.5 * arm, tip[1] - dy * 2.5 * arm)])
    return tip, (p1, p2)


def _bracket(x: float, y: float, r: float, arm: float) -> tuple[np.ndarray, np.ndarray]:
    """Four corner marks around (x, y): 8 segments."""
    p1, p2 = [], []
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            cx, cy = x + sx * r, y + sy * r
            p1 += [(cx, cy), (cx, cy)]
            p2 += [(cx - sx * arm, cy), (cx, cy - sy * arm)]
    return np.array(p1), np.array(p2)


def _fmt_ra(ra: float) -> str:
    total = round(ra / 15.0 * 60.0)
    hours, minutes = divmod(total % (24 * 60), 60)
    return f"{hours}h" if minutes == 0 else f"{hours}h{minutes:02d}m"


def _fmt_dec(dec: float) -> str:
    return f"{dec:+g}°" if dec != 0 else "0°"


def _grid_labels(proj: Projector, camera: Camera, fov_deg: float) -> list[tuple[tuple[float, float], str]]:
    """Hour labels where the meridians cross the grid parallel nearest the view centre, degree labels where
    the parallels cross the meridian nearest it: always some in view, never at the edge of nothing."""

    ra_step, dec_step = grid_step(fov_deg)
    fwd = -camera.orientation_matrix()[2]
    ra_c, dec_c = unit_to_radec(fwd)
    dec0 = max(-90.0 + dec_step, min(90.0 - dec_step, round(dec_c / dec_step) * dec_step))
    ra0 = (round(ra_c / ra_step) * ra_step) % 360.0
    out: list[tuple[tuple[float, float], str]] = []
    ras = np.arange(0.0, 360.0, ra_step)
    decs = np.arange(-90.0 + dec_step, 90.0 - dec_step / 2.0, dec_step)
    w, h = proj.size
    for ra_arr, dec_arr, texts in (
        (ras, np.full_like(ras, dec0), [_fmt_ra(r) for r in ras]),
        (np.full_like(decs, ra0), decs, [_fmt_dec(d) for d in decs]),
    ):
        eye = proj.eye_dirs(radec_to_unit(ra_arr, dec_arr))
        px = proj.pixels(eye)
        ok = proj.in_front(eye) & (px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0) & (px[:, 1] < h)
        out += [((float(px[k, 0]), float(px[k, 1])), texts[k]) for k in np.flatnonzero(ok)]
    return out
