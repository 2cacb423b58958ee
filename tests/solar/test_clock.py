"""The clock against published values: IERS leap seconds, tabulated ΔT, calendar conversions."""
from __future__ import annotations

import pytest

from spacesim.core.errors import UsageError
from spacesim.solar.clock import (
    J2000,
    Clock,
    decimal_year,
    delta_t,
    format_date,
    jd_from_calendar,
    parse_date,
    tt_minus_utc,
    tt_to_utc,
    utc_to_tt,
)


@pytest.mark.parametrize(("text", "jd"), [
    ("2026-12-16T00:00:00Z", 2461390.5),  # the Julian Date as the USNO calculator gives it
    ("2026-12-16T00:00:00", 2461390.5),
    ("2026-12-16", 2461390.5),
    ("2000-01-01T12:00Z", J2000),
    ("1858-11-17", 2400000.5),  # MJD 0
    ("2026-12-16T01:00:00+01:00", 2461390.5),
])
def test_iso_dates(text: str, jd: float) -> None:
    assert parse_date(text) == pytest.approx(jd, abs=1e-9)


@pytest.mark.parametrize(("y", "m", "d"), [(1500, 3, 1), (1000, 1, 1), (-500, 2, 28), (2500, 12, 31), (1582, 10, 4)])
def test_proleptic_gregorian_as_erfa_counts_it(y: int, m: int, d: int) -> None:
    import erfa  # pyerfa (a dependency of the test extra): the independent calendar
    j1, j2 = erfa.cal2jd(y, m, d)
    assert jd_from_calendar(y, m, d) == pytest.approx(float(j1 + j2), abs=1e-9)
    assert parse_date(f"{y:+05d}-{m:02d}-{d:02d}" if y < 0 else f"{y:04d}-{m:02d}-{d:02d}") == float(j1 + j2)


@pytest.mark.parametrize("text", ["2026-13-01", "2026-02-30", "16.12.2026", "2026-12-16T25:00", "", "now",
                                  "2026-12-16T10:00:61", "2026-12-16T10"])
def test_bad_dates_name_the_format(text: str) -> None:
    with pytest.raises(UsageError, match="2026-12-16T00:00:00Z"):
        parse_date(text)


@pytest.mark.parametrize("text", ["2026-12-16T18:30:05Z", "1500-01-01T00:00:00Z", "+50000-01-01T00:00:00Z",
                                  "-0500-03-01T06:00:00Z", "2000-02-29T23:59:59Z"])
def test_format_round_trips(text: str) -> None:
    assert format_date(parse_date(text)) == text


@pytest.mark.parametrize(("date", "tai_utc"), [
    ("1972-01-01", 10), ("1972-06-30T23:59:59", 10), ("1972-07-01", 11), ("1999-01-01", 32),
    ("2005-12-31T23:59:59", 32), ("2006-01-01", 33), ("2016-12-31T23:59:59", 36), ("2017-01-01", 37),
    ("2026-12-16", 37),
])
def test_leap_seconds_from_iers_bulletin_c(date: str, tai_utc: int) -> None:
    assert tt_minus_utc(parse_date(date)) == pytest.approx(tai_utc + 32.184, abs=1e-9)


# ΔT as observed, tabulated by Morrison & Stephenson (2004) and quoted in Espenak & Meeus (2006), Table 1
# (1500 200 s, 1600 120 s, 1700 9 s, 1800 14 s, 1900 −3 s, 1950 29 s), and the IERS value at 2000 (63.8 s).
@pytest.mark.parametrize(("year", "seconds", "tol"), [
    (1500.0, 200.0, 10.0), (1600.0, 120.0, 5.0), (1700.0, 9.0, 2.0), (1800.0, 14.0, 1.0),
    (1900.0, -3.0, 1.0), (1950.0, 29.0, 0.5), (2000.0, 63.8, 0.2),
])
def test_delta_t_against_observed_values(year: float, seconds: float, tol: float) -> None:
    assert delta_t(year) == pytest.approx(seconds, abs=tol)


def test_tt_minus_utc_never_jumps_at_the_ends_of_the_leap_second_era() -> None:
    for edge in ("1972-01-01", "2027-01-01"):
        jd = parse_date(edge)
        step = 1e-6
        assert abs(tt_minus_utc(jd) - tt_minus_utc(jd - step)) < 1e-3
    # and it joins the model away from the era: pure Espenak & Meeus before 1962 and after 2077
    jd = parse_date("1900-01-01")
    assert tt_minus_utc(jd) == pytest.approx(delta_t(decimal_year(jd)), abs=1e-9)
    y = 2100.0
    assert tt_minus_utc(J2000 + (y - 2000.0) * 365.25) == pytest.approx(delta_t(y), abs=1e-9)


def test_utc_tt_round_trip_across_the_range() -> None:
    for text in ("0100-01-01", "1500-06-01", "1971-06-01", "2026-12-16", "2500-01-01", "3998-01-01"):
        jd = parse_date(text)
        assert abs(tt_to_utc(utc_to_tt(jd)) - jd) * 86400 < 1e-4


def test_clock_runs_at_its_rate_and_in_reverse() -> None:
    c = Clock.at_utc(parse_date("2026-12-16"))
    c.rate = 10.0
    c.advance(6.0)
    assert c.iso() == "2026-12-16T00:01:00Z"
    c.rate = -1000.0
    c.advance(3.6)
    assert c.iso() == "2026-12-15T23:01:00Z"
    assert jd_from_calendar(2026, 12, 15, 23, 1) == pytest.approx(c.jd_utc, abs=1e-9)
