"""The resolver knows the bodies of the Solar System at a date; the session places and aims the camera
at them (``--position Earth --look Jupiter``) where ``spacesim info`` sees them."""
from __future__ import annotations

import numpy as np
import pytest

from spacesim.app.config import Config
from spacesim.app.session import DEFAULT_DATE, SessionOptions, build_session
from spacesim.core.errors import UsageError
from spacesim.nav.resolve import Resolver, add_bodies, look_of, resolver_for
from spacesim.sky.stars import procedural_field
from spacesim.solar.clock import parse_date, utc_to_tt
from spacesim.solar.ephemeris import ephemeris
from spacesim.solar.observe import observe

JD = utc_to_tt(parse_date("2026-12-16"))


def _resolver() -> Resolver:
    r = Resolver({27989: "Betelgeuse", 91262: "Vega", 24608: "Capella", 102098: "Deneb"},
                 brightness={27989: 0.45, 91262: 0.03, 24608: 0.08, 102098: 1.25})
    add_bodies(r, JD)
    return r


def test_bodies_by_name_prefix_and_typo() -> None:
    r = _resolver()
    e = ephemeris()
    t = r.resolve("Saturn")
    assert t.kind == "point" and t.body == "Saturn"
    assert np.allclose(t.position, e.world_pc(JD)[e.index["Saturn"]], rtol=0, atol=1e-15)
    assert r.resolve("titan").body == "Titan"
    assert r.resolve("the moon").body == "Moon" and r.resolve("Sol").body == "Sun"
    assert r.resolve("jupitr").body == "Jupiter"
    # prefix matches rank bodies by a typical magnitude among the stars
    assert r.resolve("ve").body == "Venus"  # −4.4 before Vega
    assert r.resolve("ca").label == "Capella"  # 0.08 before Callisto
    assert r.resolve("de").label == "Deneb"  # before Deimos and Dione
    assert r.resolve("gany").body == "Ganymede"


def test_without_a_date_the_resolver_is_as_before() -> None:
    r = resolver_for(procedural_field(1))
    with pytest.raises(UsageError):
        r.resolve("Saturn")


def test_session_at_earth_looking_at_jupiter_where_info_sees_it() -> None:
    date = "2026-12-16T00:00:00Z"
    s = build_session(SessionOptions(position="Earth", look="Jupiter", date=date, stars="procedural"), Config(),
                      field=procedural_field(1))
    jd = utc_to_tt(parse_date(date))
    e = ephemeris()
    assert s.jd_tt == jd and s.solar
    assert np.array_equal(np.asarray(s.position), e.world_pc(jd)[e.index["Earth"]])
    ra, dec, roll = look_of(s.orientation.to_matrix())
    seen = observe("Jupiter", jd, np.asarray(s.position))
    assert ra == pytest.approx(seen.ra_deg, abs=1e-6) and dec == pytest.approx(seen.dec_deg, abs=1e-6)
    assert abs(roll) < 1e-6


def test_session_date_defaults_to_j2000_and_bad_positions_say_why() -> None:
    s = build_session(SessionOptions(stars="procedural"), Config(), field=procedural_field(1))
    assert s.jd_tt == utc_to_tt(parse_date(DEFAULT_DATE))
    assert not s.solar  # no date, no body named: the stars alone, as before
    assert build_session(SessionOptions(stars="procedural", look="Saturn"), Config(), field=procedural_field(1)).solar
    with pytest.raises(UsageError, match="--position"):
        build_session(SessionOptions(position="Vulcan", stars="procedural"), Config(), field=procedural_field(1))
    with pytest.raises(UsageError, match="outside the Solar System's ephemerides"):
        build_session(SessionOptions(position="Mars", date="9000-01-01", stars="procedural"), Config(),
                      field=procedural_field(1))
