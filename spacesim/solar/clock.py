"""The simulation clock: calendar dates, UTC, and the TT the ephemerides run on.

**Dates** are ISO 8601 in UTC on the proleptic Gregorian calendar (ISO 8601's own rule, also before 1582):
``2026-12-16T00:00:00Z``, the ``Z`` optional, seconds optional, a date alone meaning 00:00 UTC, and an
expanded year with a sign for years outside 0000–9999 (``+50000-01-01``). Internally a date is a Julian
Date (days, float64: about 40 µs resolution near the present).

**TT − UTC.** TT = TAI + 32.184 s, TAI = UTC + the leap seconds (:data:`LEAP_SECONDS`, from IERS Bulletin C /
the IERS ``Leap_Second.dat``: 10 s from 1972-01-01 to 37 s from 2017-01-01). In the leap-second era
(:data:`LEAP_ERA`: 1972-01-01 to 2027-01-01; none has been added since 2016-12-31) that is the whole
story. Outside it UTC is taken as UT1 and TT − UT1 = ΔT from the polynomials of Espenak & Meeus (2006),
*Five Millennium Canon of Solar Eclipses: −1999 to +3000*, NASA/TP-2006-214141, §2.6 ("Polynomial
expressions for ΔT"; the long-term parabola −20 + 32 u² beyond −500 and +2150). At the era's two ends the
model and the table differ (by 0.07 s in 1972 and by 6.5 s at the start of 2027); that offset is faded out
linearly over the ten years before 1972 and the fifty years after the era, so TT − UTC never jumps.

TT and TDB differ by under 2 ms; the ephemerides are evaluated at TT as if it were TDB.

>>> parse_date("2000-01-01T12:00:00Z"), parse_date("2000-01-01")
(2451545.0, 2451544.5)
>>> format_date(parse_date("2026-12-16T18:30:05"))
'2026-12-16T18:30:05Z'
>>> round(tt_minus_utc(parse_date("2026-12-16")), 3)
69.184
"""
from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass

from spacesim.core.errors import UsageError

__all__ = [
    "DATE_FORMAT_HELP",
    "J2000",
    "LEAP_ERA",
    "LEAP_SECONDS",
    "SECONDS_PER_DAY",
    "Clock",
    "calendar_from_jd",
    "decimal_year",
    "delta_t",
    "format_date",
    "jd_from_calendar",
    "now_utc",
    "parse_date",
    "tai_minus_utc",
    "tt_minus_utc",
    "tt_to_utc",
    "utc_to_tt",
]

#: Julian Date of the epoch J2000.0 (2000-01-01 12:00 TT).
J2000 = 2451545.0
SECONDS_PER_DAY = 86400.0
#: What ``--date`` accepts (the one line every bad date names).
DATE_FORMAT_HELP = "ISO 8601 UTC like 2026-12-16T00:00:00Z (the Z optional; a date alone is 00:00 UTC)"

_UNIX_EPOCH_JD = 2440587.5


def _days_from_civil(y: int, m: int, d: int) -> int:
    """Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's ``days_from_civil``)."""
    y -= m <= 2
    era = y // 400  # floor division: right for negative years too
    yoe = y - era * 400
    doy = (153 * (m + (-3 if m > 2 else 9)) + 2) // 5 + d - 1
    doe = yoe * 365 + yoe // 4 - yoe // 100 + doy
    return era * 146097 + doe - 719468


def _civil_from_days(z: int) -> tuple[int, int, int]:
    """The inverse of :func:`_days_from_civil`."""
    z += 719468
    era = z // 146097
    doe = z - era * 146097
    yoe = (doe - doe // 1460 + doe // 36524 - doe // 146096) // 365
    y = yoe + era * 400
    doy = doe - (365 * yoe + yoe // 4 - yoe // 100)
    mp = (5 * doy + 2) // 153
    d = doy - (153 * mp + 2) // 5 + 1
    m = mp + (3 if mp < 10 else -9)
    return (y + (m <= 2), m, d)


def jd_from_calendar(year: int, month: int, day: int, hour: int = 0, minute: int = 0, second: float = 0.0) -> float:
    """Julian Date of a proleptic Gregorian calendar date and time.

    >>> jd_from_calendar(2000, 1, 1, 12), jd_from_calendar(1858, 11, 17)
    (2451545.0, 2400000.5)
    """
    days = _days_from_civil(year, month, day)
    return _UNIX_EPOCH_JD + days + (hour * 3600.0 + minute * 60.0 + second) / SECONDS_PER_DAY


def calendar_from_jd(jd: float) -> tuple[int, int, int, int, int, float]:
    """(year, month, day, hour, minute, second) of a Julian Date, proleptic Gregorian.

    >>> calendar_from_jd(2451545.25)
    (2000, 1, 1, 18, 0, 0.0)
    """
    x = jd - _UNIX_EPOCH_JD
    days = math.floor(x)
    sec = (x - days) * SECONDS_PER_DAY
    sec = round(sec, 6)  # float dust below a microsecond
    if sec >= SECONDS_PER_DAY:
        days, sec = days + 1, sec - SECONDS_PER_DAY
    y, m, d = _civil_from_days(int(days))
    hour = int(sec // 3600)
    minute = int((sec - hour * 3600) // 60)
    return (y, m, d, hour, minute, sec - hour * 3600 - minute * 60)


_ISO = re.compile(
    r"^(?P<y>[+-]\d{4,6}|\d{4})-(?P<m>\d{2})-(?P<d>\d{2})"
    r"(?:[Tt ](?P<H>\d{2}):(?P<M>\d{2})(?::(?P<S>\d{2}(?:\.\d{1,9})?))?(?P<z>[Zz]|[+-]\d{2}:?\d{2})?)?$")


def _month_days(y: int, m: int) -> int:
    return 31 if m == 12 else _days_from_civil(y, m + 1, 1) - _days_from_civil(y, m, 1)


def parse_date(text: str) -> float:
    """The Julian Date (UTC) of an ISO 8601 date; :class:`UsageError` naming the format when it is not one.

    >>> parse_date("1999-12-31T23:59:59.5Z") < parse_date("2000-01-01")
    True
    >>> parse_date("+12000-06-01") > parse_date("9999-12-31")
    True
    """
    raw = text.strip()
    m = _ISO.match(raw)
    bad = f"bad date {text!r}: give {DATE_FORMAT_HELP}"
    if not m:
        raise UsageError(bad)
    y, mo, d = int(m["y"]), int(m["m"]), int(m["d"])
    hh = int(m["H"] or 0)
    mi = int(m["M"] or 0)
    ss = float(m["S"] or 0.0)
    if not (1 <= mo <= 12 and 1 <= d <= _month_days(y, mo) and hh <= 23 and mi <= 59 and ss < 60.0):
        raise UsageError(f"bad date {text!r}: no such day or time ({DATE_FORMAT_HELP})")
    jd = jd_from_calendar(y, mo, d, hh, mi, ss)
    zone = m["z"]
    if zone and zone not in "Zz":
        sign = -1.0 if zone[0] == "-" else 1.0
        digits = zone[1:].replace(":", "")
        oh, om = int(digits[:2]), int(digits[2:])
        if oh > 23 or om > 59:
            raise UsageError(bad)
        jd -= sign * (oh * 60 + om) / 1440.0
    return jd


def format_date(jd_utc: float, digits: int = 0) -> str:
    """ISO 8601 UTC text of a Julian Date (seconds with ``digits`` decimals; a signed year outside 0–9999).

    >>> format_date(2451545.0), format_date(2451545.0 + 1.5 / 86400, 1)
    ('2000-01-01T12:00:00Z', '2000-01-01T12:00:01.5Z')
    """
    jd = jd_utc + 0.5 * 10.0 ** -digits / SECONDS_PER_DAY  # round, not truncate, the shown seconds
    y, mo, d, hh, mi, ss = calendar_from_jd(jd)
    year = f"{y:04d}" if 0 <= y <= 9999 else f"{y:+05d}"
    scale = 10 ** digits
    s_int = math.floor(ss * scale) / scale
    sec = f"{s_int:0{3 + digits if digits else 2}.{digits}f}"
    return f"{year}-{mo:02d}-{d:02d}T{hh:02d}:{mi:02d}:{sec}Z"


#: (first UTC day it holds, TAI − UTC in seconds): IERS Bulletin C.
LEAP_SECONDS: tuple[tuple[str, int], ...] = (
    ("1972-01-01", 10), ("1972-07-01", 11), ("1973-01-01", 12), ("1974-01-01", 13), ("1975-01-01", 14),
    ("1976-01-01", 15), ("1977-01-01", 16), ("1978-01-01", 17), ("1979-01-01", 18), ("1980-01-01", 19),
    ("1981-07-01", 20), ("1982-07-01", 21), ("1983-07-01", 22), ("1985-07-01", 23), ("1988-01-01", 24),
    ("1990-01-01", 25), ("1991-01-01", 26), ("1992-07-01", 27), ("1993-07-01", 28), ("1994-07-01", 29),
    ("1996-01-01", 30), ("1997-07-01", 31), ("1999-01-01", 32), ("2006-01-01", 33), ("2009-01-01", 34),
    ("2012-07-01", 35), ("2015-07-01", 36), ("2017-01-01", 37),
)
_LEAP_JD = tuple(parse_date(d) for d, _ in LEAP_SECONDS)
#: The leap-second era as (first, last) Julian Dates (UTC): the table above holds between them.
LEAP_ERA = (_LEAP_JD[0], parse_date("2027-01-01"))
_TT_TAI = 32.184
_FADE_BEFORE_YEARS = 10.0
_FADE_AFTER_YEARS = 50.0


def decimal_year(jd: float) -> float:
    """The year as a decimal number (Julian years from J2000), as ΔT models take it.

    >>> decimal_year(J2000)
    2000.0
    """
    return 2000.0 + (jd - J2000) / 365.25


def delta_t(year: float) -> float:
    """ΔT = TT − UT1 in seconds at a decimal year: Espenak & Meeus (2006), NASA/TP-2006-214141, §2.6.

    >>> round(delta_t(2000.0), 2), round(delta_t(1900.0), 2), round(delta_t(1600.0), 1)
    (63.86, -2.79, 120.0)
    """
    y = year
    if y < -500 or y >= 2150:
        u = (y - 1820.0) / 100.0
        return -20.0 + 32.0 * u * u
    if y < 500:
        u = y / 100.0
        return _poly(u, 10583.6, -1014.41, 33.78311, -5.952053, -0.1798452, 0.022174192, 0.0090316521)
    if y < 1600:
        u = (y - 1000.0) / 100.0
        return _poly(u, 1574.2, -556.01, 71.23472, 0.319781, -0.8503463, -0.005050998, 0.0083572073)
    if y < 1700:
        u = y - 1600.0
        return _poly(u, 120.0, -0.9808, -0.01532, 1.0 / 7129.0)
    if y < 1800:
        u = y - 1700.0
        return _poly(u, 8.83, 0.1603, -0.0059285, 0.00013336, -1.0 / 1174000.0)
    if y < 1860:
        u = y - 1800.0
        return _poly(u, 13.72, -0.332447, 0.0068612, 0.0041116, -0.00037436, 0.0000121272, -0.0000001699,
                     0.000000000875)
    if y < 1900:
        u = y - 1860.0
        return _poly(u, 7.62, 0.5737, -0.251754, 0.01680668, -0.0004473624, 1.0 / 233174.0)
    if y < 1920:
        u = y - 1900.0
        return _poly(u, -2.79, 1.494119, -0.0598939, 0.0061966, -0.000197)
    if y < 1941:
        u = y - 1920.0
        return _poly(u, 21.20, 0.84493, -0.076100, 0.0020936)
    if y < 1961:
        u = y - 1950.0
        return _poly(u, 29.07, 0.407, -1.0 / 233.0, 1.0 / 2547.0)
    if y < 1986:
        u = y - 1975.0
        return _poly(u, 45.45, 1.067, -1.0 / 260.0, -1.0 / 718.0)
    if y < 2005:
        u = y - 2000.0
        return _poly(u, 63.86, 0.3345, -0.060374, 0.0017275, 0.000651814, 0.00002373599)
    if y < 2050:
        u = y - 2000.0
        return _poly(u, 62.92, 0.32217, 0.005589)
    u = (y - 1820.0) / 100.0
    return -20.0 + 32.0 * u * u - 0.5628 * (2150.0 - y)


def _poly(u: float, *c: float) -> float:
    out = 0.0
    for k in reversed(c):
        out = out * u + k
    return out


def tai_minus_utc(jd_utc: float) -> int | None:
    """TAI − UTC (the leap seconds) in seconds inside :data:`LEAP_ERA`, None outside it.

    >>> tai_minus_utc(parse_date("2016-12-31T23:59:59")), tai_minus_utc(parse_date("2017-01-01")), tai_minus_utc(0.0)
    (36, 37, None)
    """
    if not LEAP_ERA[0] <= jd_utc < LEAP_ERA[1]:
        return None
    i = 0
    for k, start in enumerate(_LEAP_JD):
        if jd_utc >= start:
            i = k
    return LEAP_SECONDS[i][1]


def tt_minus_utc(jd_utc: float) -> float:
    """TT − UTC in seconds: leap seconds + 32.184 s in the era, ΔT joined continuously outside (module doc)."""
    leap = tai_minus_utc(jd_utc)
    if leap is not None:
        return leap + _TT_TAI
    y = decimal_year(jd_utc)
    if jd_utc < LEAP_ERA[0]:
        y0 = decimal_year(LEAP_ERA[0])
        offset = LEAP_SECONDS[0][1] + _TT_TAI - delta_t(y0)
        return delta_t(y) + offset * max(0.0, 1.0 - (y0 - y) / _FADE_BEFORE_YEARS)
    y1 = decimal_year(LEAP_ERA[1])
    offset = LEAP_SECONDS[-1][1] + _TT_TAI - delta_t(y1)
    return delta_t(y) + offset * max(0.0, 1.0 - (y - y1) / _FADE_AFTER_YEARS)


def utc_to_tt(jd_utc: float) -> float:
    """Julian Date TT of a Julian Date UTC.

    >>> round((utc_to_tt(2451545.0) - 2451545.0) * 86400, 3)
    64.184
    """
    return jd_utc + tt_minus_utc(jd_utc) / SECONDS_PER_DAY


def tt_to_utc(jd_tt: float) -> float:
    """Julian Date UTC of a Julian Date TT (the inverse of :func:`utc_to_tt`, by iteration).

    >>> abs(tt_to_utc(utc_to_tt(2461390.5)) - 2461390.5) < 1e-9
    True
    """
    jd = jd_tt - tt_minus_utc(jd_tt) / SECONDS_PER_DAY
    for _ in range(3):
        jd = jd_tt - tt_minus_utc(jd) / SECONDS_PER_DAY
    return jd


def now_utc() -> float:
    """The computer's clock as a Julian Date (UTC)."""
    return _UNIX_EPOCH_JD + time.time() / SECONDS_PER_DAY


@dataclass
class Clock:
    """A simulation clock: TT seconds since J2000 advanced by ``rate`` simulated seconds per real second.

    >>> c = Clock.at_utc(parse_date("2026-12-16")); c.rate = 3600.0; c.advance(2.0); c.iso()
    '2026-12-16T02:00:00Z'
    """

    tt_seconds: float = 0.0
    rate: float = 1.0

    @classmethod
    def at_utc(cls, jd_utc: float, rate: float = 1.0) -> Clock:
        return cls((utc_to_tt(jd_utc) - J2000) * SECONDS_PER_DAY, rate)

    @classmethod
    def now(cls) -> Clock:
        return cls.at_utc(now_utc())

    def advance(self, real_seconds: float) -> None:
        """Run the clock for ``real_seconds`` of real time at its rate."""
        self.tt_seconds += self.rate * real_seconds

    @property
    def jd_tt(self) -> float:
        return J2000 + self.tt_seconds / SECONDS_PER_DAY

    @property
    def jd_utc(self) -> float:
        return tt_to_utc(self.jd_tt)

    def iso(self, digits: int = 0) -> str:
        return format_date(self.jd_utc, digits)
