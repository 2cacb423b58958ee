"""How a star's light becomes what the screen shows — the one point-source model (GL-free).

The physics stays linear: every star's point-spread function (PSF) is *added* into an RGBA16F buffer and
one tone map turns the sum into display values (``shaders/tonemap.frag``). What is perceptual is the
PSF each star is given — its peak and its size grow with the flux on the eye's scale, not linearly,
the way the planetaria do it (Stellarium's r ∝ F^0.56 with a steep fade for faint
stars, Celestia's auto-magnitude). This module is that mapping, written once: the shader
(``shaders/stars.vert``) evaluates the same formulas from the uniforms :func:`star_uniforms` returns, and
the tests use the functions here as the oracle. ``shot``, ``fly`` and ``replay`` all draw through it.

**1. Effective magnitude.** A star of apparent magnitude m is drawn as if it had

    μ = m − shift,   shift = fov_gain(fov) + 2.5·log10(exposure) + STOP_MAG·stops,

* ``fov_gain(fov) = FOV_GAIN·log10(60°/fov)`` clamped to [FOV_GAIN_MIN, FOV_GAIN_MAX] magnitudes: the
  limit deepens as the field narrows, like a pair of binoculars (Stellarium's magnification,
  Celestia's auto-magnitude: m_lim grows by ≈ 1.2 magnitudes per halving of the fov here);
* ``exposure`` the brightness factor of the settings (config ``[stars] exposure``, ``--exposure``);
* ``stops`` the view's exposure state in photographic stops (×2 each): the ``]`` / ``[`` keys plus the
  eye's adaptation (``spacesim.sky.adaptation``); a stop is STOP_MAG = 2.5·log10 2 magnitudes.

**2. Core** (the point-like star itself): a Gaussian of σ = ``psf_sigma`` px — so a sub-pixel star
never flickers as it crosses pixel centres — of peak

    A(μ) = CORE_PEAK · 10^(−0.4·p·(μ − CORE_KNEE)),   p = CORE_SLOPE_BRIGHT for μ ≤ CORE_KNEE,
                                                         CORE_SLOPE_FAINT  for μ > CORE_KNEE

in linear light (1 = display white before the tone map). Brighter than the knee the peak grows more
slowly than the flux (p < 1: perceptual compression, many magnitudes stay distinguishable); fainter it
falls faster (p > 1: the fade to the limit, Stellarium's r³ regime) and finally the **gate**:

    core = √(A(μ)² − A(μ_lim)²)  for μ < μ_lim = ``limiting_mag``, and nothing at all beyond,

so the faintest drawn star fades in smoothly (Celestia) and :func:`limiting_magnitude` is exact.
Above CORE_SAT (display white, nearly) the core widens with the log of its peak,
``σ' = σ·(1 + CORE_GROWTH·ln(A/CORE_SAT))``: bright stars are larger discs, not only brighter dots.

**3. Glow** (glare around bright stars): ``(1 + (r/r0)²)^−1.5`` of amplitude ``G = g/(1 + g/glow_max)``,
``g = glow_gain·F·F/(F + F_glow)`` with F = 10^(−0.4 μ) and F_glow = 10^(−0.4·glow_mag) (faint stars get
none), and a radius that keeps growing with the log of the flux once the amplitude saturates:
``r0 = glow_radius·(1 + GLOW_GROWTH·ln(1 + g/glow_max))`` — no ceiling at m −1; a star 0.07 pc away
blazes across the screen. The sprite ends where the PSF falls below :data:`SPRITE_CUT`
(≈ 2/255 of display), the glow windowed there by ``(1 − (r/R)²)²`` so no square or ring shows.

**4. Disc** (a star close enough to be resolved): of angular radius θ = R/d (R the star's physical radius,
``StarField.radius``), ρ = θ·pixels-per-radian. As ρ grows from DISC_START to DISC_FULL px the point
PSF hands over (weight w = smoothstep; the point's peak and glow move geometrically toward the disc's,
A·(D/A)^w, and fade by 1 − w) to a limb-darkened disc ``D·(1 − LIMB·(1 − √(1 − (r/ρ)²)))``,
``D = min(A(μ), DISC_PEAK)``, edge anti-aliased over one pixel, with its glare *around* it:
the glow profile of (2.) started at the limb, ``min(G, GLARE_AT_LIMB·(1 − LIMB)·D)·(1 + ((r − ρ)/r0)²)^−1.5``.
Continuous in ρ (w = 0 is exactly the point PSF), so flying in never jumps.

**5. Colour**: the star's colour (linear RGB, max channel 1) is desaturated toward its own luminance by
``saturation`` (:func:`spacesim.sky.colour.saturate`), then its max channel renormalised to 1.

>>> s = RenderSettings()
>>> round(limiting_magnitude(s, 60.0), 3), round(limiting_magnitude(s, 40.0), 3), round(limiting_magnitude(s, 20.0), 3)
(7.0, 7.704, 8.908)
>>> peaks = [display_peak(m, s, 40.0) for m in (-1.5, 1.0, 3.0, 5.0, 6.0, 7.0, 8.0)]
>>> peaks == sorted(peaks, reverse=True), peaks[4] >= 60
(True, True)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spacesim.core.vocabulary import RenderSettings

#: The Sun's radius in pc (IAU 2015 nominal R☉ = 6.957e8 m; 1 pc = 3.0857e16 m), absolute V and T_eff.
SOLAR_RADIUS_PC = 6.957e8 / 3.0856775814913673e16
SOLAR_ABS_MAG = 4.81
SOLAR_TEMPERATURE_K = 5772.0


def stellar_radius_pc(abs_mag: np.ndarray | float, temperature_k: np.ndarray | float) -> np.ndarray:
    """Physical radius (pc) from luminance and temperature: R/R☉ = √(L/L☉)·(5772 K/T)², with
    L/L☉ = 10^(−0.4·(M_V − 4.81)) (Stefan–Boltzmann; V-band luminance, no bolometric correction).

    >>> round(float(stellar_radius_pc(4.81, 5772.0) / SOLAR_RADIUS_PC), 6)   # the Sun
    1.0
    >>> round(float(stellar_radius_pc(1.42, 10017.0) / SOLAR_RADIUS_PC), 2)  # Sirius A (1.71 measured)
    1.58
    """
    m = np.asarray(abs_mag, dtype=np.float64)
    t = np.maximum(np.asarray(temperature_k, dtype=np.float64), 1.0)
    lum = 10.0 ** (-0.4 * (np.clip(m, -30.0, 30.0) - SOLAR_ABS_MAG))
    return np.asarray(SOLAR_RADIUS_PC * np.sqrt(lum) * (SOLAR_TEMPERATURE_K / t) ** 2)


__all__ = [
    "CORE_KNEE",
    "CORE_PEAK",
    "DISC_FULL",
    "DISC_PEAK",
    "DISC_START",
    "FOV_GAIN",
    "LIMB",
    "SOLAR_RADIUS_PC",
    "SPRITE_CUT",
    "STOP_MAG",
    "THRESHOLD",
    "StarLook",
    "core_peak",
    "display_peak",
    "fov_gain",
    "limiting_magnitude",
    "lit_diameter",
    "magnitude_shift",
    "star_look",
    "star_uniforms",
    "stellar_radius_pc",
    "tone_map",
]

#: Half an 8-bit step of the sRGB output, in linear light: a PSF below this rounds to black.
THRESHOLD = 0.5 / 255.0 / 12.92
#: A sprite ends where its PSF falls below this (linear light, ≈ 2/255 of display: the glow is windowed to
#: zero there, the core's cut is a step of at most 2/255 next to black). Four half-steps rather than one
#: keep the footprint of the (now brighter) faint stars, and so the frame time, where it was.
SPRITE_CUT = 4.0 * THRESHOLD
#: Magnitudes per photographic stop (a factor 2 in flux).
STOP_MAG = 2.5 * math.log10(2.0)
#: Magnitudes the limit deepens per decade of narrowing fov (≈ 1.2 per halving), and its clamp.
FOV_GAIN = 4.0
FOV_REF_DEG = 60.0
FOV_GAIN_MIN, FOV_GAIN_MAX = -1.0, 6.0
#: Core peak (linear light) at the knee magnitude, and the slopes either side (1 = linear in flux).
CORE_PEAK = 0.4
CORE_KNEE = 4.8
CORE_SLOPE_BRIGHT = 0.75
CORE_SLOPE_FAINT = 1.5
#: Above this peak (linear light; ≈ 240/255 after the tone map) the core also widens:
#: σ' = σ·(1 + CORE_GROWTH·ln(A/CORE_SAT)) — a bright star reads as a larger disc, as in the planetaria.
CORE_SAT = 2.0
CORE_GROWTH = 0.5
#: The shader clamps the core's peak here (RGBA16F holds up to 65504).
CORE_MAX = 60000.0
#: Growth of the glow radius with ln(1 + g/glow_max), the log of the flux above saturation.
GLOW_GROWTH = 0.4
#: The smallest sprite: the core Gaussian is invisible beyond this many σ.
MIN_RADIUS_SIGMAS = 2.5
#: Disc: the point PSF hands over to the disc as its radius ρ grows from DISC_START to DISC_FULL px.
DISC_START = 0.5
DISC_FULL = 1.5
#: Disc surface peak (linear light): bright, coloured, its limb darkening visible under the tone map.
DISC_PEAK = 1.2
#: Linear limb-darkening coefficient u: I(μ)/I(1) = 1 − u·(1 − cos γ) (u ≈ 0.6 in the visible for the Sun).
LIMB = 0.6
#: The glare starts at this fraction of the limb's brightness, so the disc's edge stays a visible step.
GLARE_AT_LIMB = 0.5


def fov_gain(fov_deg: float) -> float:
    """Magnitudes the view deepens at ``fov_deg`` (0 at 60°, + narrower, − wider; clamped).

    >>> fov_gain(60.0), round(fov_gain(30.0), 4), fov_gain(1e-3), fov_gain(179.0)
    (0.0, 1.2041, 6.0, -1.0)
    """
    g = FOV_GAIN * math.log10(FOV_REF_DEG / float(fov_deg))
    return min(FOV_GAIN_MAX, max(FOV_GAIN_MIN, g))


def magnitude_shift(settings: RenderSettings, fov_deg: float | None = None, stops: float = 0.0) -> float:
    """``shift`` of the module docstring: μ = m − shift (fov, exposure factor, exposure stops).

    >>> s = RenderSettings()
    >>> round(magnitude_shift(RenderSettings(exposure=2.0), 60.0), 4), round(magnitude_shift(s, 60.0, -1.0), 4)
    (0.7526, -0.7526)
    """
    fov = settings.fov_deg if fov_deg is None else fov_deg
    return fov_gain(fov) + 2.5 * math.log10(settings.exposure) + STOP_MAG * float(stops)


def limiting_magnitude(settings: RenderSettings, fov_deg: float | None = None, stops: float = 0.0) -> float:
    """The faintest apparent magnitude drawn: a star with m ≥ this contributes nothing to the image.

    Exact for what the shader compares (``m < m_lim`` in float32): the value is returned rounded to
    float32, and passed to the shader as it is. (For a finite star the shader computes m itself from its
    distance in float32, ~1e−6 relative from the float64 value.)

    >>> limiting_magnitude(RenderSettings(), 60.0) == float(np.float32(7.0))
    True
    """
    return float(np.float32(settings.limiting_mag + magnitude_shift(settings, fov_deg, stops)))


def core_peak(mu: float | np.ndarray) -> np.ndarray:
    """A(μ): the core's peak in linear light before the gate (two slopes meeting at the knee).

    >>> a = core_peak([CORE_KNEE - 1.0, CORE_KNEE, CORE_KNEE + 1.0])
    >>> float(a[1]) == CORE_PEAK, bool(a[0] / a[1] < 10 ** 0.4 < a[1] / a[2])
    (True, True)
    """
    mu = np.asarray(mu, dtype=np.float64)
    p = np.where(mu <= CORE_KNEE, CORE_SLOPE_BRIGHT, CORE_SLOPE_FAINT)
    return np.asarray(CORE_PEAK * 10.0 ** (-0.4 * p * (np.maximum(mu, -60.0) - CORE_KNEE)))


@dataclass(frozen=True)
class StarLook:
    """One star's PSF as the shader builds it (linear light; lengths in pixels)."""

    core: float  # peak of the Gaussian core (after the gate); weight (1 − w) already applied
    sigma: float  # σ' of the core (px)
    glow: float  # amplitude of the glow around the centre; weight (1 − w) applied
    glow_radius: float  # r0 of the glow profile
    radius: float  # sprite radius R (where the PSF falls below THRESHOLD)
    disc_radius: float  # ρ; 0 when no disc is drawn (ρ ≤ DISC_START)
    disc: float  # disc surface peak D, weight w applied
    glare: float  # glare amplitude at the limb, weight w applied

    def profile(self, r: np.ndarray) -> np.ndarray:
        """The radial PSF at distances ``r`` (px) — what the fragment shader adds for a grey star."""
        r = np.asarray(r, dtype=np.float64)
        u = (r / self.radius) ** 2
        win = np.where(u < 1.0, (1.0 - u) ** 2, 0.0)
        a = self.core * np.exp(-0.5 * r * r / self.sigma**2)
        a = a + self.glow * (1.0 + (r / self.glow_radius) ** 2) ** -1.5 * win
        if self.disc_radius > 0.0:
            rho = self.disc_radius
            cover = np.clip(rho + 0.5 - r, 0.0, 1.0)
            x = np.minimum(r / rho, 1.0)
            a = a + self.disc * (1.0 - LIMB * (1.0 - np.sqrt(1.0 - x * x))) * cover
            s = np.maximum(r - rho, 0.0)
            a = a + self.glare * (1.0 + (s / self.glow_radius) ** 2) ** -1.5 * win * (1.0 - cover)
        return np.where(u < 1.0, a, 0.0)


def _smoothstep(e0: float, e1: float, x: float) -> float:
    t = min(1.0, max(0.0, (x - e0) / (e1 - e0)))
    return t * t * (3.0 - 2.0 * t)


def star_look(
    m: float,
    settings: RenderSettings | None = None,
    fov_deg: float | None = None,
    stops: float = 0.0,
    disc_radius_px: float = 0.0,
    max_radius_px: float | None = None,
) -> StarLook | None:
    """The PSF of a star of apparent magnitude ``m`` (None: not drawn, m ≥ the limit).

    ``disc_radius_px`` is ρ = (R/d)·pixels per radian for a finite star of radius R at distance d.

    >>> star_look(20.0) is None, star_look(0.0).core > star_look(1.0).core > 0
    (True, True)
    """
    s = settings if settings is not None else RenderSettings()
    if not m < limiting_magnitude(s, fov_deg, stops):
        return None
    shift = magnitude_shift(s, fov_deg, stops)
    mu = m - shift
    a = float(core_peak(mu))
    gate = float(core_peak(s.limiting_mag))
    core = min(math.sqrt(max(a * a - gate * gate, 0.0)), CORE_MAX)
    f = 10.0 ** (-0.4 * max(mu, -60.0))
    f_glow = 10.0 ** (-0.4 * s.glow_mag)
    g = s.glow_gain * f * (f / (f + f_glow))
    glow = g / (1.0 + g / s.glow_max)
    w = _smoothstep(DISC_START, DISC_FULL, disc_radius_px) if disc_radius_px > DISC_START else 0.0
    dpk = min(a, DISC_PEAK)
    glare_amp = min(glow, GLARE_AT_LIMB * (1.0 - LIMB) * dpk)
    disc = dpk * w
    glare = glare_amp * w
    if w > 0.0:  # the point PSF morphs geometrically toward the disc's levels, then fades: no cliff
        k = (dpk / a) ** w
        a *= k
        core *= k * (1.0 - w)
        glow = glow * (glare_amp / glow) ** w * (1.0 - w) if glow > 0.0 else 0.0
    sigma = s.psf_sigma * (1.0 + CORE_GROWTH * math.log(a / CORE_SAT)) if a > CORE_SAT else s.psf_sigma
    wide = math.exp(MIN_RADIUS_SIGMAS**2 / 2) * SPRITE_CUT
    r_core = sigma * math.sqrt(2.0 * math.log(core / SPRITE_CUT)) if core > wide else 0.0
    big = max(glow, glare)
    r0, r_glow = s.glow_radius, 0.0
    if big > SPRITE_CUT:  # (as the shader: the glow's width matters only where it reaches the cut)
        r0 = s.glow_radius * (1.0 + GLOW_GROWTH * math.log1p(g / s.glow_max))
        r_glow = r0 * math.sqrt((big / SPRITE_CUT) ** (2.0 / 3.0) - 1.0)
    if glow <= THRESHOLD:
        glow = 0.0
    if glare <= THRESHOLD:
        glare = 0.0
    rho = disc_radius_px if w > 0.0 else 0.0
    limit = s.max_radius_px if max_radius_px is None else max_radius_px
    radius = min(max(r_core, r_glow + rho, rho + 1.0 if rho > 0 else 0.0, MIN_RADIUS_SIGMAS * sigma, 1.0), limit)
    return StarLook(core, sigma, glow, r0, radius, rho, disc, glare)


# -- the display: tone map as in shaders/tonemap.frag -----------------------------------------------
def tone_map(lum: float | np.ndarray) -> np.ndarray:
    """Linear light of a grey pixel → 8-bit display value (``tonemap.frag``: 1 − e^−L, then sRGB).

    >>> tone_map([0.0, THRESHOLD * 0.99, 1e9]).tolist()
    [0, 0, 255]
    """
    lum = np.maximum(np.asarray(lum, dtype=np.float64), 0.0)
    t = np.where(lum < 1e-3, lum * (1.0 - 0.5 * lum), -np.expm1(-lum))
    t = np.clip(t, 0.0, 1.0)
    srgb = np.where(t < 0.0031308, 12.92 * t, 1.055 * t ** (1 / 2.4) - 0.055)
    return np.asarray(np.floor(srgb * 255.0 + 0.5), dtype=np.int64)


def display_peak(m: float, settings: RenderSettings | None = None, fov_deg: float | None = None,
                 stops: float = 0.0) -> int:
    """8-bit display value at the centre of a grey (white) star of apparent magnitude ``m``."""
    s = settings if settings is not None else RenderSettings()
    look = star_look(m, s, fov_deg, stops)
    if look is None:
        return 0
    return int(tone_map(look.profile(np.array([0.0])))[0])


def lit_diameter(m: float, settings: RenderSettings | None = None, fov_deg: float | None = None,
                 stops: float = 0.0, level: int = 24) -> float:
    """Diameter (px) of the disc of a grey star whose display value exceeds ``level``/255."""
    s = settings if settings is not None else RenderSettings()
    look = star_look(m, s, fov_deg, stops)
    if look is None:
        return 0.0
    r = np.linspace(0.0, look.radius, 4001)
    lit = tone_map(look.profile(r)) > level
    return 0.0 if not lit[0] else 2.0 * float(r[np.argmin(lit)] if not lit.all() else r[-1])


def star_uniforms(settings: RenderSettings, fov_deg: float | None = None, stops: float = 0.0) -> dict[str, float]:
    """The star pass's photometric uniforms (``shaders/stars.vert``) for these settings and stops."""
    return {
        "mag_shift": magnitude_shift(settings, fov_deg, stops),
        "mag_limit": limiting_magnitude(settings, fov_deg, stops),
        "gate": float(core_peak(settings.limiting_mag)),
        "glow_flux": 10.0 ** (-0.4 * settings.glow_mag),
    }
