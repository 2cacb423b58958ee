"""Saturn's seven major moons from the TASS 1.7 theory: Saturn-centred ICRS km at TT Julian Dates, vectorised.

**The theory.** TASS 1.7 (*Théorie Analytique des Satellites de Saturne*; Vienne & Duriez 1995, *A&A* 297,
588, "TASS1.6: Ephemerides of the major Saturnian satellites", with the corrections to Iapetus and Hyperion
of Duriez & Vienne 1997, *A&A* 324, 366) gives each satellite's elements as series fitted to the
observations of 1874–1985:

- ``n``: the mean motion, n₀ (1 + Σ A cos φ);
- ``λ``: the mean longitude, λ₀ + ν t + Σ A sin φ;
- ``z = k + i h = e exp(iϖ)`` and ``ζ = q + i p = sin(i/2) exp(iΩ)``: Σ A exp(iφ);

with φ = phase + frequency · t + Σⱼ kⱼ Δλⱼ, t in Julian years from JD 2444240.0 (1980-01-01 12:00 TT), and Δλⱼ
the **critical terms** of satellite j's λ series (the long-period librations of its resonances, Mimas–Tethys
and Enceladus–Dione above all), evaluated first. The coefficients are the theory's published data
(``assets/tass17.tsv``: 1,079 terms; where it comes from in ``assets/SKY_SOURCES.md``); Hyperion, not one of
our bodies, is left out (no other satellite's series takes its critical longitude as an argument).

**Elements to position.** The semi-major axis from Kepler's third law, a³ = G(M + m)/n² with the theory's
constants (Gauss's k, the Saturn mass 1/3498.790 of the Sun's, the satellites' masses); Kepler's equation in
the eccentric longitude F (λ = F − k sin F + h cos F, Newton's method: e < 0.03 converges to 1e-15 in two
steps); the position in the orbital plane and that plane turned by ζ, which gives the theory's frame: the
**mean equator of Saturn** whose node on the **ecliptic and equinox J2000** is at Ω = 169.5291° and whose
inclination to it is 28.0512° (the theory's constants, as java-tass17 and Stellarium's compilation by
J. Gajdosik carry them; Stellarium turns the output by them to the J2000 ecliptic, its VSOP87 frame). The
ecliptic turns to ICRS by the obliquity of J2000, 84381.448″ (IAU 1976); the ICRS–J2000 frame bias, 0.02″,
is left out (under 0.4 km).

**Checked** (``tests/solar/test_moons.py``): the distribution's own example positions (nine, of the seven
moons, 1874–1982, given in the ecliptic J2000 frame) within 0.1 m; the table's constant parts against
Stellarium's independent compilation; the apparent positions against PyEphem (:mod:`spacesim.solar.moons`).

**Range.** The series are bounded (e, i and the n correction stay within their published amplitudes
whatever t is), so the theory is evaluated at every date the clock reaches: no boundary and no jump. Within
a few centuries of 1980 it is the theory's accuracy; over millennia the fitted rates drift the moons along
their orbits (a picture of the system, not an ephemeris). Its accuracy in :mod:`spacesim.solar.moons`.

**Cost** (``benchmarks/saturn_moons.py``, medians on the shared 2-core test machine, load 3–4): the seven
moons at one date 0.17–0.26 ms, 0.11–0.18 ms a date when 1000 dates go through one evaluation.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from spacesim.core import resources

__all__ = ["EPOCH_JD", "TASS_MOONS", "elements", "positions_km"]

#: the seven satellites, in the row order of :func:`positions_km`
TASS_MOONS: tuple[str, ...] = ("Mimas", "Enceladus", "Tethys", "Dione", "Rhea", "Titan", "Iapetus")
#: the theory's time origin: JD 2444240.0 TT
EPOCH_JD = 2444240.0
_YEAR = 365.25
_AU_KM = 149597870.7
#: Gauss's constant and Saturn's mass (Sun = 1) of the theory: G M_Saturn in au³ per Julian year²
_GM_SATURN = (0.01720209895 * _YEAR) ** 2 / 3498.790
#: each satellite's mass in Saturn's (the theory's constants)
_MASS = np.array([1 / 0.1577287066246e08, 1 / 0.6666666666667e07, 1 / 0.9433962264151e06, 1 / 0.5094243504840e06,
                  1 / 0.2314814814815e06, 1 / 0.4225863977890e04, 1 / 0.3225806451613e06])
#: each satellite's mean mean motion n₀ (rad per day; the theory's constants)
_N0 = np.array([0.6667061728782e01, 0.4585536751534e01, 0.3328306445055e01, 0.2295717646433e01,
                0.1390853715957e01, 0.3940425676910e00, 0.7920197763193e-01])
_D = math.pi / 180.0
#: the ecliptic J2000 node and inclination of the theory's reference plane (Saturn's mean equator)
_NODE, _INCL = 169.5291 * _D, 28.0512 * _D
_OBLIQUITY = 84381.448 / 3600.0 * _D
_SERIES = ("n", "lambda", "z", "zeta")


def _rotation() -> np.ndarray:
    """The theory's frame → ICRS: Rx(ε) · Rz(Ω) · Rx(i)."""
    def rx(a: float) -> np.ndarray:
        return np.array([[1.0, 0.0, 0.0], [0.0, math.cos(a), -math.sin(a)], [0.0, math.sin(a), math.cos(a)]])

    rz = np.array([[math.cos(_NODE), -math.sin(_NODE), 0.0], [math.sin(_NODE), math.cos(_NODE), 0.0],
                   [0.0, 0.0, 1.0]])
    return rx(_OBLIQUITY) @ rz @ rx(_INCL)


_TO_ICRS = _rotation()


class _Theory:
    """The table as arrays: the critical terms, then every other term with its amplitude in weight matrices
    onto the series (n correction, λ, z, ζ of each moon), so that the cosines and sines of all arguments and
    two matrix products give every element of every moon at every date."""

    def __init__(self, text: str) -> None:
        rows = [line.split("\t") for line in text.splitlines() if line and not line.startswith("#")][1:]
        moon = np.array([TASS_MOONS.index(r[0]) for r in rows])
        series = np.array([_SERIES.index(r[1]) for r in rows])
        kind = np.array([r[2] for r in rows])
        num = np.array([[float(x) for x in r[3:6]] for r in rows])
        mult = np.array([[int(x) for x in r[6:13]] for r in rows], dtype=float)
        sec = kind == "secular"
        if sorted(moon[sec].tolist()) != list(range(len(TASS_MOONS))):
            raise ValueError("TASS table: one secular row per moon expected")
        self.lambda0 = np.zeros(len(TASS_MOONS))
        self.rate = np.zeros(len(TASS_MOONS))
        self.lambda0[moon[sec]] = num[sec, 0]
        self.rate[moon[sec]] = num[sec, 2]
        crit = kind == "critical"
        # Δλ = sin(phase + ν t) @ weights: (terms, 7)
        self.crit_phase, self.crit_freq = num[crit, 1], num[crit, 2]
        self.crit_w = np.zeros((int(crit.sum()), len(TASS_MOONS)))
        self.crit_w[np.arange(int(crit.sum())), moon[crit]] = num[crit, 0]
        # the critical terms are λ's too: they enter λ with the other sine terms (their multipliers are 0).
        # The terms in the order n, z, ζ, λ: the cosines are those of the first three series, the sines
        # those of the last three (n takes no sine, λ no cosine)
        rest = np.flatnonzero(~sec)
        rest = rest[np.argsort(np.array([0, 3, 1, 2])[series[rest]], kind="stable")]
        self.phase, self.freq, self.mult = num[rest, 1], num[rest, 2], mult[rest].T.copy()
        self.terms = len(rest)
        amp, m, ser = num[rest, 0], moon[rest], series[rest]
        self.n_cos = int(np.sum(ser != 1))  # n, z, ζ
        self.sin_from = int(np.sum(ser == 0))  # z, ζ, λ
        k = len(TASS_MOONS)
        # cos → columns [n, z, ζ] × 7 moons; sin → [z, ζ, λ] × 7
        self.w_cos = np.zeros((self.n_cos, 3 * k))
        c = slice(0, self.n_cos)
        self.w_cos[np.arange(self.n_cos), np.array([0, -1, 1, 2])[ser[c]] * k + m[c]] = amp[c]
        self.w_sin = np.zeros((self.terms - self.sin_from, 3 * k))
        s = slice(self.sin_from, None)
        self.w_sin[np.arange(self.terms - self.sin_from), np.array([-1, 2, 0, 1])[ser[s]] * k + m[s]] = amp[s]


@functools.cache
def _theory() -> _Theory:
    return _Theory(resources.read_text("assets", "tass17.tsv"))


def _series(jd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(n rad/day, λ rad, z, ζ) each (dates, 7) at the TT Julian Dates ``jd`` (flattened)."""
    th = _theory()
    m = len(TASS_MOONS)
    t = ((jd - EPOCH_JD) / _YEAR).reshape(-1, 1)
    dlam = np.sin(th.crit_phase + th.crit_freq * t) @ th.crit_w  # (dates, 7)
    arg = th.phase + th.freq * t + dlam @ th.mult
    c = np.cos(arg[:, :th.n_cos]) @ th.w_cos
    s = np.sin(arg[:, th.sin_from:]) @ th.w_sin
    n = _N0 * (1.0 + c[:, :m])
    lam = s[:, 2 * m:] + th.lambda0 + th.rate * t
    z = c[:, m:2 * m] + 1j * s[:, :m]
    zeta = c[:, 2 * m:] + 1j * s[:, m:2 * m]
    return n, lam, z, zeta


def elements(jd_tt: np.ndarray | float) -> np.ndarray:
    """(dates…, 7, 6): each moon's TASS elements (n in rad/day, λ in rad, k, h, q, p) at TT Julian Dates.

    >>> e = elements(2444240.0)
    >>> e.shape, round(float(e[5, 0]) * 365.25 / (2 * math.pi), 1)  # Titan: 22.9 turns a year (15.945 d)
    ((7, 6), 22.9)
    """
    jd = np.asarray(jd_tt, dtype=float)
    n, lam, z, zeta = _series(jd)
    el = np.stack([n, lam, z.real, z.imag, zeta.real, zeta.imag], axis=-1)
    return el.reshape((*jd.shape, len(TASS_MOONS), 6))


def positions_km(jd_tt: np.ndarray | float) -> np.ndarray:
    """(dates…, 7, 3): each moon's position relative to Saturn's centre, ICRS km, at TT Julian Dates
    (geometric: no light time). Rows in :data:`TASS_MOONS` order.

    >>> r = np.linalg.norm(positions_km([2451545.0, 2460000.5]), axis=-1)
    >>> bool(np.all((r[:, 0] > 181000) & (r[:, 0] < 190000)))  # Mimas: a = 185,540 km, e = 0.02
    True
    """
    jd = np.asarray(jd_tt, dtype=float)
    n, lam, z, zeta = _series(jd)
    a_km = np.cbrt(_GM_SATURN * (1.0 + _MASS) / (n * _YEAR) ** 2) * _AU_KM
    lam = np.remainder(lam, 2.0 * math.pi)
    zc = z.conj()
    # Kepler's equation in the eccentric longitude F: λ = F − k sin F + h cos F = F − Im(exp(iF) z̄)
    f = lam + (np.exp(1j * lam) * zc).imag
    for _ in range(2):  # Newton's method: the start is within e² of F, each step squares the error
        g = np.exp(1j * f) * zc
        f = f + (lam - f + g.imag) / (1.0 - g.real)
    ef = np.exp(1j * f)
    g = ef * zc
    psi = 1.0 / (1.0 + np.sqrt(1.0 - (z * zc).real))
    w = a_km * (ef - z * (1.0 + 1j * psi * g.imag))  # x + iy in the orbit's plane, from its node line
    s = (zeta.conj() * w).imag  # ζ turns the plane: x + iy − 2iζ s, and z = 2 cos(i/2) s
    xy = w - 2j * zeta * s
    height = 2.0 * np.sqrt(1.0 - (zeta * zeta.conj()).real) * s
    plane = np.stack([xy.real, xy.imag, height], axis=-1)
    return (plane @ _TO_ICRS.T).reshape((*jd.shape, len(TASS_MOONS), 3))
