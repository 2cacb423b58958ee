"""A run's projection and stereo: ``--projection``, ``--fov``, ``--stereo`` and ``--eye-separation`` → a
:class:`ViewChoice`, and the pieces every command shares to draw it (the eyes' cameras, the packing).

* ``--projection perspective`` (the default) keeps ``--fov`` below 180°; ``fisheye`` takes ``--fov`` up to
  360° (default 180°: a dome master); ``equirectangular`` and ``cubemap`` always show the whole sphere (a
  ``--fov`` is refused). The wide projections are drawn by :mod:`spacesim.render.projected`.
* ``--stereo sbs|tb|anaglyph``: a left and a right eye, the eyes' cameras moved by ∓½ the eye separation
  along the camera's right axis, packed into ``--size``: side by side (left eye left, each eye half the
  width), top-bottom (left eye on top, each half the height: with ``equirectangular`` the stereo 360
  layout of VR players) or a red-cyan anaglyph (red from the left eye, green and blue from the right).
  Stereo 360 here moves the eyes along the camera's right axis for the whole sphere (not an
  omnidirectional-stereo camera): depth is right ahead and behind, and fades toward the sides.
* The star the observer sits at (within :data:`AT_STAR_PC`: the Sun at the start) is not drawn, mono or in
  either eye (``StarRenderer.hide``): the eyes beside it would otherwise see a blinding star between them.
* ``--eye-separation PC``; without it, 1/30 of the distance to the nearest star (the stereographers'
  1:30 rule, and what Celestia and Gaia Sky do in spirit: the separation follows the scene's scale, so a
  star a few parsecs away stands out while the sky at large stays at infinity).
"""
from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from spacesim.core.errors import UsageError
from spacesim.seed.camera import Camera
from spacesim.seed.projections import KINDS, Kind
from spacesim.sky.stars import StarField

if TYPE_CHECKING:
    from spacesim.render.layer import Frame

__all__ = [
    "AUTO_EYE_RATIO",
    "EyeCamera",
    "ViewChoice",
    "ViewRenderer",
    "auto_eye_separation",
    "eye_cameras",
    "eye_size",
    "open_renderer",
    "pack",
    "render_view",
    "spherical_stereo",
    "view_choice",
]

#: the automatic eye separation is the nearest star's distance over this (the 1:30 rule)
AUTO_EYE_RATIO = 30.0
#: a star closer than this (pc, ~20 au) is the one the camera sits at or in: not the scene's nearest object
AT_STAR_PC = 1e-4
#: without any star farther than AT_STAR_PC: this separation (pc)
FALLBACK_EYE_PC = 0.01


@dataclass(frozen=True)
class ViewChoice:
    """What the command line asked for."""

    projection: Kind = "perspective"
    #: the wide projection's fov (fisheye: its whole fov; equirectangular 360; cube map 90); None: perspective
    wide_fov_deg: float | None = None
    stereo: str | None = None
    #: the eye separation in pc; None: automatic (:func:`auto_eye_separation`)
    eye_pc: float | None = None

    @property
    def wide(self) -> bool:
        return self.projection != "perspective"


def view_choice(args: argparse.Namespace) -> ViewChoice:
    """The :class:`ViewChoice` of parsed options (exit 2 on a bad combination). For a wide projection the
    ``--fov`` is taken out of ``args`` (``args.fov = None``): it is the projection's, not the session's."""
    kind = getattr(args, "projection", None) or "perspective"
    if kind not in KINDS:
        raise UsageError(f"--projection {kind}: unknown; valid: {', '.join(KINDS)}")
    fov = getattr(args, "fov", None)
    wide: float | None = None
    if kind == "perspective":
        if fov is not None and fov >= 180.0:
            raise UsageError(f"--fov {fov:g}: a perspective view needs less than 180 degrees "
                             "(--projection fisheye takes up to 360)")
    elif kind == "fisheye":
        wide = 180.0 if fov is None else float(fov)
        args.fov = None
    else:
        if fov is not None:
            raise UsageError(f"--fov: the {kind} projection always shows the whole sphere (no --fov)")
        wide = 360.0 if kind == "equirectangular" else 90.0
    stereo = getattr(args, "stereo", None)
    eye = getattr(args, "eye_separation", None)
    if eye is not None and stereo is None:
        raise UsageError("--eye-separation needs --stereo sbs|tb|anaglyph")
    return ViewChoice(kind, wide, stereo, eye)


def eye_size(choice: ViewChoice, size: tuple[int, int]) -> tuple[int, int]:
    """One eye's image size inside ``size`` (exit 2 when it cannot be packed or is no 3N × 2N cube map).

    >>> eye_size(ViewChoice("equirectangular", 360.0, "tb"), (2048, 2048))
    (2048, 1024)
    >>> eye_size(ViewChoice("cubemap", 90.0), (1536, 1024))
    (1536, 1024)
    """
    w, h = size
    if choice.stereo == "sbs":
        if w % 2:
            raise UsageError(f"--stereo sbs needs an even width, got --size {w}x{h}")
        w //= 2
    elif choice.stereo == "tb":
        if h % 2:
            raise UsageError(f"--stereo tb needs an even height, got --size {w}x{h}")
        h //= 2
    if choice.projection == "cubemap" and (w % 3 or h % 2 or w // 3 != h // 2):
        raise UsageError(f"--projection cubemap: each image must be 3N x 2N (six N x N faces), got {w}x{h}"
                         f"{' per eye' if choice.stereo in ('sbs', 'tb') else ''}")
    return (w, h)


class EyeCamera(Camera):
    """A camera moved along its own right axis (one eye): same orientation (a fixed pose)."""

    def __init__(self, camera: Camera, offset_pc: float) -> None:
        a = camera.orientation_matrix()
        right = a[0] if np.isfinite(a).all() else np.zeros(3)
        super().__init__(np.asarray(camera.position, dtype=np.float64) + offset_pc * right)
        self._a = a
        self.model = camera.model

    def orientation_matrix(self) -> np.ndarray:
        return self._a

    def rotate(self, axis: int, angle: float) -> None:
        raise TypeError("an eye follows its frame's camera; turn that one")


def auto_eye_separation(field: StarField, position: np.ndarray) -> float:
    """1/30 of the distance from ``position`` to the nearest finite star farther than :data:`AT_STAR_PC`.

    >>> from spacesim.sky.stars import single_star
    >>> auto_eye_separation(single_star((3.0, 0.0, 0.0), 1.0, at_infinity=False), np.zeros(3))
    0.1
    """
    finite = ~np.asarray(field.at_infinity, dtype=bool)
    if not finite.any():
        return FALLBACK_EYE_PC
    d = np.linalg.norm(field.positions[finite] - np.asarray(position, dtype=np.float64), axis=1)
    d = d[d > AT_STAR_PC]
    return float(d.min()) / AUTO_EYE_RATIO if d.size else FALLBACK_EYE_PC


def eye_cameras(camera: Camera, separation_pc: float) -> tuple[EyeCamera, EyeCamera]:
    """(left, right): the camera moved by ∓½ ``separation_pc`` along its right axis."""
    return EyeCamera(camera, -0.5 * separation_pc), EyeCamera(camera, 0.5 * separation_pc)


def pack(left: np.ndarray, right: np.ndarray, stereo: str) -> np.ndarray:
    """The two eyes' (H, W, 3) images in one: ``sbs`` (left | right), ``tb`` (left over right) or ``anaglyph``
    (red of the left eye, green and blue of the right).

    >>> l, r = np.full((1, 1, 3), 10, np.uint8), np.full((1, 1, 3), 200, np.uint8)
    >>> pack(l, r, "anaglyph").tolist(), pack(l, r, "sbs").shape, pack(l, r, "tb").shape
    ([[[10, 200, 200]]], (1, 2, 3), (2, 1, 3))
    """
    if stereo == "sbs":
        return np.concatenate([left, right], axis=1)
    if stereo == "tb":
        return np.concatenate([left, right], axis=0)
    if stereo == "anaglyph":
        out = right.copy()
        out[..., 0] = left[..., 0]
        return out
    raise ValueError(f"unknown stereo packing {stereo!r}")


def open_renderer(size: tuple[int, int], settings: Any, choice: ViewChoice, ctx: Any = None) -> Any:
    """The offscreen renderer of one eye's image: a ``HeadlessRenderer`` (perspective) or a ``WideRenderer``
    (both take their layers from ``app.layers.offscreen_layers`` and draw a frame with ``render_frame``)."""
    if choice.wide:
        from spacesim.render.projected import WideRenderer

        assert choice.wide_fov_deg is not None
        return WideRenderer(size, settings, choice.projection, choice.wide_fov_deg, ctx=ctx)
    from spacesim.render.offscreen import HeadlessRenderer

    return HeadlessRenderer(size, settings, ctx=ctx)


def render_view(renderer: Any, frame: Frame, choice: ViewChoice, field: StarField) -> np.ndarray:
    """``frame`` as (H, W, 3) uint8 through ``renderer`` (:func:`open_renderer`): once, or once per eye (the
    frame's camera moved along its right axis) and packed."""
    if choice.stereo is None:
        return np.asarray(renderer.render_frame(frame))
    sep = choice.eye_pc if choice.eye_pc is not None else auto_eye_separation(field, frame.camera.position)
    left, right = eye_cameras(frame.camera, sep)
    stars = renderer.renderer
    images = []
    try:
        for eye in (left, right):
            # the star the observer sits at (within AT_STAR_PC) stays unseen, as it is from the observer's place
            off = np.asarray(frame.camera.position, dtype=np.float64) - eye.position
            stars.hide = (*off.tolist(), AT_STAR_PC)
            images.append(np.asarray(renderer.render_frame(dataclasses.replace(frame, camera=eye))))
    finally:
        stars.hide = (0.0, 0.0, 0.0, 0.0)
    return pack(images[0], images[1], choice.stereo)


class ViewRenderer:
    """A frame renderer (``size``, ``render_frame``) for a view choice: :func:`render_view` through
    ``renderer``; ``size`` is the packed image's."""

    def __init__(self, renderer: Any, choice: ViewChoice, field: StarField) -> None:
        self.renderer = renderer
        self.choice = choice
        self.field = field

    @property
    def size(self) -> tuple[int, int]:
        w, h = self.renderer.size
        return (2 * w, h) if self.choice.stereo == "sbs" else (w, 2 * h) if self.choice.stereo == "tb" else (w, h)

    def render_frame(self, frame: Frame) -> np.ndarray:
        return render_view(self.renderer, frame, self.choice, self.field)


def spherical_stereo(choice: ViewChoice) -> str:
    """The Spherical Video ``StereoMode`` of a choice: ``top-bottom``, ``left-right`` or ``mono``.

    >>> spherical_stereo(ViewChoice("equirectangular", 360.0, "tb"))
    'top-bottom'
    """
    return {"tb": "top-bottom", "sbs": "left-right"}.get(choice.stereo or "", "mono")
