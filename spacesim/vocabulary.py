"""The shared vocabulary of the CLI, the config, flight files and the renderer — GL-free, numpy-free.

One place for the names and values every command agrees on: the star sources, the camera models and
the :class:`RenderSettings` a frame is drawn with. ``spacesim.render`` (GL) imports these; nothing here
imports GL, so ``config``, ``flight`` and ``replay`` can use them without loading OpenGL.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from spacesim.errors import UsageError

__all__ = ["CAMERA_MODELS", "STAR_SOURCES", "RenderSettings"]

#: ``--stars`` and the flight header's star source (None / "auto" = the real sky when installed).
STAR_SOURCES = ("hipparcos", "procedural")
#: ``--camera``: the quaternion camera (Hofmann 2009, §2.2.6) and the literal matrix camera (§2.1.2).
CAMERA_MODELS = ("quaternion", "matrix")


@dataclass
class RenderSettings:
    """What a frame looks like. The PSF knobs are in pixels, so a star looks the same at any fov."""

    fov_deg: float = 60.0
    #: brightness factor (config ``[stars] exposure``, ``--exposure``): every star is drawn as if
    #: 2.5·log10(exposure) magnitudes brighter, the limit included (``spacesim.photometry``)
    exposure: float = 1.0
    #: faintest apparent magnitude drawn at 60° and exposure 1; it deepens as the fov narrows
    #: (``photometry.limiting_magnitude``). Brighter stars fade in smoothly (√(peak² − gate²))
    limiting_mag: float = 7.0
    #: σ (px) of the Gaussian core, the fixed minimum footprint of every star
    psf_sigma: float = 0.75
    #: glow amplitude per unit flux (linear light at magnitude 0 before the soft clip; 0 disables the glow)
    glow_gain: float = 2.0
    #: soft-clip ceiling of the glow amplitude: g → g / (1 + g / glow_max); beyond it the glow widens instead
    glow_max: float = 2.0
    #: stars fainter than about this magnitude get (quadratically) less glow: the glow is for bright stars
    glow_mag: float = 3.0
    #: core radius r0 (px) of the glow profile (1 + (r/r0)²)^−1.5 for a star below saturation
    glow_radius: float = 1.7
    #: largest sprite radius (px); the glow is windowed to zero there
    max_radius_px: float = 120.0
    #: a finite star is never taken to be closer than this (pc), so its magnitude stays finite
    min_distance_pc: float = 1e-6
    #: colour saturation of the stars: 0 grey, 1 the black-body colour (``colour.saturate``); 0.55 reads
    #: like the naked-eye sky and Stellarium (Betelgeuse 255,224,192 against its 255,225,191; Rigel
    #: 211,226,255 against 199,216,255)
    saturation: float = 0.55

    def validate(self) -> None:
        if not (0.0 < self.fov_deg < 180.0):
            raise UsageError(f"fov must be between 0 and 180 degrees, got {self.fov_deg:g}")
        for name in ("exposure", "psf_sigma", "glow_radius", "glow_max", "max_radius_px", "min_distance_pc"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise UsageError(f"render setting {name} must be a positive number, got {v!r}")
        for name in ("limiting_mag", "glow_mag"):
            if not math.isfinite(getattr(self, name)):
                raise UsageError(f"render setting {name} must be finite, got {getattr(self, name)!r}")
        if not (math.isfinite(self.saturation) and 0.0 <= self.saturation <= 2.0):
            raise UsageError(f"render setting saturation must be within 0 … 2, got {self.saturation!r}")
        if not (math.isfinite(self.glow_gain) and self.glow_gain >= 0):
            raise UsageError(f"render setting glow_gain must be >= 0, got {self.glow_gain!r}")
