"""The shared vocabulary of the CLI, the config, flight files and the renderer — GL-free, numpy-free.

One place for the names and values every command agrees on: the star sources, the camera models,
the :class:`RenderSettings` a frame is drawn with, and **one table of limits** (:data:`LIMITS`) that
the command line (``app/cli.py``), the TOML config (``app/config.py``), the simulation
(``flight/simulation.py``), flight files (``flight/recording.py``) and bookmarks all check against, so a
value one of them accepts is never refused by another.
``spacesim.render.starfield`` (GL) imports these; nothing here imports GL.

The limits, in the units the user writes (the simulation stores rates and angles in radians and
converts these bounds with ``math.radians``):

==================  ==========================  =============================================
name                range                       why
==================  ==========================  =============================================
rate                [0, 5000] °/s               pitch/yaw/roll; 5000 °/s is ~14 turns a second
speed               [1e-6, 1e5] pc/s            the = / − and wheel clamp
boost               (0, 1e6] factor
damping             [0, 1000] 1/s
acceleration        [0, 1e6] 1/s                thrust = acceleration × speed
step_angle          (0, 180] °                  step mode (Hofmann 2009, §2.1.2)
mouse_sensitivity   [0, 50] ° per pixel
dead_zone           [0, 0.99]                   gamepad stick
light_speed         [1e-9, 1e9] pc/s            relativistic flight's c (the real one ≈ 9.72e-9)
tick_rate           10 … 1000 Hz                below 10 Hz motion is visibly stepped; above
                                                1000 Hz a 0.25 s catch-up is 250+ ticks a frame
fov                 [0.001, 180) °              below 0.001° 1/tan(fov/2) leaves float32
size                1 … 16384 px                each direction (the GL texture limit)
position            ±1e12 pc                    far beyond the observable universe (1.4e10 pc)
exposure            (0, 1000] factor            the config's brightness factor
magnitude_limit     [−30, 30] mag
seed                0 … 2⁶³−1
spin                0 … 1,000,000 steps         bounded time (~30 s) and memory
drift_steps         1 … 100,000,000             the study holds its steps in memory
fps                 1 … 1000                    replay frame rate
==================  ==========================  =============================================

>>> LIMITS["tick_rate"].describe()
'10 … 1000 (Hz)'
>>> LIMITS["rate"].contains(5000.0), LIMITS["rate"].contains(5000.1)
(True, False)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from spacesim.core.errors import UsageError

__all__ = ["CAMERA_MODELS", "IMAGE_SUFFIXES", "LIMITS", "PLOT_SUFFIXES", "STAR_SOURCES", "Limit", "RenderSettings",
           "format_for_suffix"]

#: ``--stars`` and the flight header's star source (None / "auto" = the real sky when installed).
STAR_SOURCES = ("hipparcos", "procedural")
#: ``--camera``: the quaternion camera (Hofmann 2009, §2.2.6) and the literal matrix camera (§2.1.2).
CAMERA_MODELS = ("quaternion", "matrix")

#: ``shot OUT`` (and F12 writes PNG): file suffix → Pillow format name
IMAGE_SUFFIXES = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".webp": "WEBP", ".tif": "TIFF", ".tiff": "TIFF"}
#: ``drift --plot FILE``: file suffix → matplotlib format name
PLOT_SUFFIXES = {".png": "png", ".svg": "svg", ".pdf": "pdf"}


def format_for_suffix(path: str, formats: dict[str, str], what: str, default: str | None = None) -> str:
    """The format a file name's suffix names (any case), or ``UsageError`` naming the ones that work.
    ``default`` is the format for a name without a suffix (a device such as ``/dev/stdout``), if any.

    >>> format_for_suffix("sky.JPG", IMAGE_SUFFIXES, "image")
    'JPEG'
    >>> format_for_suffix("plot.bmp", PLOT_SUFFIXES, "plot")
    Traceback (most recent call last):
    spacesim.core.errors.UsageError: cannot write plot.bmp: unknown plot format '.bmp'; use .png, .svg, .pdf
    """
    dot = path.rfind(".")
    slash = max(path.rfind("/"), path.rfind("\\"))
    suffix = path[dot:].lower() if dot > slash + 1 else ""
    if not suffix and default is not None:
        return default
    if suffix not in formats:
        shown = repr(suffix) if suffix else "(no suffix)"
        raise UsageError(f"cannot write {path}: unknown {what} format {shown}; use {', '.join(formats)}")
    return formats[suffix]


@dataclass(frozen=True)
class Limit:
    """A closed, half-open or open range of allowed values, in the unit the user writes."""

    lo: float
    hi: float
    unit: str
    lo_open: bool = False
    hi_open: bool = False
    whole: bool = False  # a whole number (an int) is required

    def contains(self, v: float) -> bool:
        """True when ``v`` is a finite number inside the range (NaN and ±inf never are)."""
        if not math.isfinite(v):
            return False
        if v < self.lo or v > self.hi:
            return False
        return not ((self.lo_open and v == self.lo) or (self.hi_open and v == self.hi))

    def describe(self) -> str:
        """The range as a message writes it: ``[0, 5000] (degrees per second)``, ``10 … 1000 (Hz)``."""
        if self.whole:
            return f"{int(self.lo)} … {int(self.hi)} ({self.unit})"
        left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
        return f"{left}{self.lo:g}, {self.hi:g}{right} ({self.unit})"

    def scaled(self, factor: float, unit: str) -> Limit:
        """The same range in another unit (e.g. degrees → radians)."""
        return Limit(self.lo * factor, self.hi * factor, unit, self.lo_open, self.hi_open, self.whole)


#: The one table of limits (see the module docstring), in the units of the config and the command line.
LIMITS: dict[str, Limit] = {
    "rate": Limit(0.0, 5000.0, "degrees per second"),
    "speed": Limit(1e-6, 1e5, "pc/s"),
    "boost": Limit(0.0, 1e6, "factor", lo_open=True),
    "damping": Limit(0.0, 1e3, "1/s"),
    "acceleration": Limit(0.0, 1e6, "1/s, thrust = acceleration × speed"),
    "step_angle": Limit(0.0, 180.0, "degrees", lo_open=True),
    "mouse_sensitivity": Limit(0.0, 50.0, "degrees per pixel"),
    "dead_zone": Limit(0.0, 0.99, "fraction of the stick's travel"),
    "light_speed": Limit(1e-9, 1e9, "pc/s, the speed of light in relativistic flight"),
    "tick_rate": Limit(10, 1000, "Hz", whole=True),
    "fov": Limit(1e-3, 180.0, "degrees", hi_open=True),
    "size": Limit(1, 16384, "pixels", whole=True),
    "position": Limit(-1e12, 1e12, "pc"),
    "exposure": Limit(0.0, 1e3, "brightness factor", lo_open=True),
    "magnitude_limit": Limit(-30.0, 30.0, "apparent magnitude"),
    "saturation": Limit(0.0, 2.0, "colour saturation: 0 grey, 1 black-body colour"),
    "seed": Limit(0, 2**63 - 1, "procedural sky seed", whole=True),
    "spin": Limit(0, 1_000_000, "steps", whole=True),
    "drift_steps": Limit(1, 100_000_000, "steps", whole=True),
    "fps": Limit(1, 1000, "frames per second", whole=True),
}


@dataclass(frozen=True)
class RenderSettings:
    """What a frame looks like (immutable: ``dataclasses.replace`` makes a changed copy). The PSF knobs are
    in pixels, so a star looks the same at any fov. ``fov_deg`` is the field of view a run starts with; the
    fov of each frame (the flight's zoom) travels in ``spacesim.render.layer.Frame``."""

    fov_deg: float = 60.0
    #: brightness factor (config ``[stars] exposure``, ``--exposure``): every star is drawn as if
    #: 2.5·log10(exposure) magnitudes brighter, the limit included (``spacesim.sky.photometry``)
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
        if not LIMITS["fov"].contains(float(self.fov_deg)):
            raise UsageError(f"fov must be in {LIMITS['fov'].describe()}, got {self.fov_deg:g}")
        for name in ("exposure", "psf_sigma", "glow_radius", "glow_max", "max_radius_px", "min_distance_pc"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise UsageError(f"render setting {name} must be a positive number, got {v!r}")
        for name in ("limiting_mag", "glow_mag"):
            if not math.isfinite(getattr(self, name)):
                raise UsageError(f"render setting {name} must be finite, got {getattr(self, name)!r}")
        saturation = LIMITS["saturation"]
        if not saturation.contains(self.saturation):
            raise UsageError(f"render setting saturation must be within {saturation.lo:g} … {saturation.hi:g}, "
                             f"got {self.saturation!r}")
        if not (math.isfinite(self.glow_gain) and self.glow_gain >= 0):
            raise UsageError(f"render setting glow_gain must be >= 0, got {self.glow_gain!r}")
