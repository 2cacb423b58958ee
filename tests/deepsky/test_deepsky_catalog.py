"""The deep-sky catalogue: OpenNGC joined with the published distance tables, checked against values from
other sources (SIMBAD positions, literature distances) than the ones it is built from."""
from __future__ import annotations

import math

import numpy as np
import pytest

from spacesim.deepsky.catalog import (
    EXTRAGALACTIC_FADE_PC,
    GALACTIC_FADE_PC,
    H0,
    MIN_HUBBLE_CZ,
    load_catalog,
    mean_surface_brightness,
    unplaced_weight,
)
from spacesim.sky.constellations import load_constellations

pytest.importorskip("pyongc", reason="the pyongc package carries the OpenNGC database")


@pytest.fixture(scope="module")
def cat():  # type: ignore[no-untyped-def]
    return load_catalog()


def _sep_arcmin(ra1: float, dec1: float, ra2: float, dec2: float) -> float:
    r1, d1, r2, d2 = map(math.radians, (ra1, dec1, ra2, dec2))
    c = math.sin(d1) * math.sin(d2) + math.cos(d1) * math.cos(d2) * math.cos(r1 - r2)
    return math.degrees(math.acos(min(1.0, c))) * 60.0


#: name → (RA, Dec) in degrees from SIMBAD (J2000), and a literature distance (pc) with its tolerance.
#: M31 785 ± 25 kpc (McConnachie et al. 2005, MNRAS 356, 979); LMC 49.59 kpc (Pietrzyński et al. 2019,
#: Nature 567, 200); 47 Tuc 4.45 kpc (Baumgardt & Vasiliev 2021, MNRAS 505, 5957); Pleiades 136.2 pc
#: (Melis et al. 2014, Science 345, 1029, VLBI); M42 388 ± 5 pc (Kounkel et al. 2017, ApJ 834, 142);
#: M13 7.4 kpc (Baumgardt & Vasiliev 2021); the Hyades 47.50 pc (Gaia Collaboration, Babusiaux et al. 2018,
#: A&A 616, A10: ϖ = 21.052 mas) at SIMBAD's Melotte 25 (04h26.9m +15°52′).
REFERENCE = {
    "M31": ((10.684708, 41.268750), 785e3, 0.05),
    "LMC": ((80.894167, -69.756111), 49.59e3, 0.05),
    "47 Tuc": ((6.023625, -72.081278), 4.45e3, 0.05),
    "Pleiades": ((56.75, 24.1167), 136.2, 0.03),
    "Orion Nebula": ((83.818662, -5.389679), 388.0, 0.1),
    "M13": ((250.423475, 36.461319), 7.4e3, 0.1),
    "Hyades": ((66.725, 15.867), 47.50, 0.03),
}


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_positions_and_distances_against_other_sources(cat, name: str) -> None:  # type: ignore[no-untyped-def]
    (ra, dec), dist, tol = REFERENCE[name]
    i = cat.index(name)
    size = max(float(np.nan_to_num(cat.major_arcmin[i])), 1.0)
    assert _sep_arcmin(cat.ra_deg[i], cat.dec_deg[i], ra, dec) < max(1.0, 0.2 * size), name
    assert cat.distance_pc[i] == pytest.approx(dist, rel=tol), (name, cat.distance_source[i])
    assert cat.distance_source[i]


def test_names_of_the_issue(cat) -> None:  # type: ignore[no-untyped-def]
    assert cat.index("M31") == cat.index("NGC 224") == cat.index("Andromeda Galaxy") == cat.index("messier 31")
    assert cat.label[cat.index("Pleiades")] == "M45" and cat.label[cat.index("Orion Nebula")] == "M42"
    assert cat.label[cat.index("47 Tuc")] == "NGC 104" and cat.kind[cat.index("47 Tuc")] == "GCl"
    assert cat.label[cat.index("Large Magellanic Cloud")] == "LMC"


def test_every_messier_number_is_an_object(cat) -> None:  # type: ignore[no-untyped-def]
    """M1 … M110; OpenNGC takes M102 for a second record of M101 (Méchain's own retraction), so it finds M101."""
    for n in range(1, 111):
        i = cat.index(f"M{n}")
        assert cat.messier[i] == (101 if n == 102 else n), n
    assert len(set(cat.messier[cat.messier > 0].tolist())) == 109


def test_the_messier_objects_without_a_distance_are_the_documented_ones(cat) -> None:  # type: ignore[no-untyped-def]
    """A star cloud (M24), an asterism (M73), a double star (M40), a planetary nebula with no parallax (M76)
    and two galaxies too close for the Hubble flow and in no table (M64, M94) stay at infinity."""
    assert sorted(cat.unplaced(messier_only=True)) == sorted(["M24", "M40", "M64", "M73", "M76", "M94"])


@pytest.mark.parametrize(("fade", "extragalactic", "nearest_pc"),
                         [(GALACTIC_FADE_PC, False, 1e3), (EXTRAGALACTIC_FADE_PC, True, 1e6)],
                         ids=["galactic", "extragalactic"])
def test_an_unplaced_object_fades_out_away_from_the_sun(fade: tuple[float, float], extragalactic: bool,
                                                        nearest_pc: float) -> None:
    """Full up to the fade's start, none from its end, falling steadily between; at the start an object at the
    nearest plausible distance is seen at most 3° off the direction from the Sun (the camera moved across the
    line of sight: atan(start / d)), at the end up to 30° (asin(end / d), the camera moved toward one side)."""
    lo, hi = fade
    assert math.degrees(math.atan(lo / nearest_pc)) < 3.0
    assert math.degrees(math.asin(hi / nearest_pc)) == pytest.approx(30.0)
    r = np.geomspace(lo / 100.0, hi * 100.0, 401)
    w = np.array([unplaced_weight(float(x), extragalactic) for x in r])
    assert (w[r <= lo] == 1.0).all() and (w[r >= hi] == 0.0).all()
    between = (r > lo * 1.001) & (r < hi / 1.001)  # (a grid point within rounding of an end is at it)
    assert between.sum() > 50 and ((w[between] > 0.0) & (w[between] < 1.0)).all()
    assert (np.diff(w) <= 0.0).all() and (np.diff(w[between]) < 0.0).all()
    # the array form gives each object its own fade: the other kind at this one's end is either full or gone
    both = np.asarray(unplaced_weight(hi, np.array([extragalactic, not extragalactic])))
    assert both.tolist() == [0.0, 0.0 if extragalactic else 1.0]


def test_unplaced_objects_inside_a_placed_galaxy_count_as_extragalactic(cat) -> None:  # type: ignore[no-untyped-def]
    """The galaxies beyond the Local Group with no distance (M64, M94), 30 Doradus in the LMC and NGC 604 in M33
    fade over the extragalactic range; the Milky Way's (the Veil, M76, the North America Nebula, a double star)
    over the Galactic one; every placed object beyond 100 kpc is extragalactic and none nearer but galaxies."""
    ex = cat.extragalactic
    for name in ("M64", "M94", "NGC 2070", "NGC 604", "M31"):
        assert ex[cat.index(name)], name
    for name in ("Veil Nebula", "M76", "North America Nebula", "M40", "M42", "47 Tuc"):
        assert not ex[cat.index(name)], name
    d = cat.distance_pc
    placed = np.isfinite(d)
    assert ex[placed & (d > 1e5)].all()
    galaxies = np.isin(np.array(cat.kind), ["G", "GPair", "GTrpl", "GGroup"])
    assert not ex[placed & (d < 1e5) & ~galaxies].any()
    unplaced = ~placed
    assert 500 < int((ex & unplaced).sum()) < int(unplaced.sum()) - 1000  # both kinds have many


def test_hubble_flow_distances(cat) -> None:  # type: ignore[no-untyped-def]
    src = [s for s in cat.distance_source if s.startswith("Hubble flow")]
    assert len(src) > 1000
    for i in [k for k, s in enumerate(cat.distance_source) if s.startswith("Hubble flow")][:50]:
        cz = float(cat.distance_source[i].split("cz = ")[1].split()[0])
        assert cz >= MIN_HUBBLE_CZ
        assert cat.distance_pc[i] == pytest.approx(cz / H0 * 1e6, rel=1e-3)


def test_the_local_group_from_mcconnachie(cat) -> None:  # type: ignore[no-untyped-def]
    lg = [i for i, s in enumerate(cat.distance_source) if s.startswith("McConnachie")]
    assert len(lg) > 90
    d = cat.distance_pc[lg]
    assert np.all((d > 5e3) & (d < 5e6))
    # the distance modulus written in the source string gives the distance
    for i in lg:
        dm = float(cat.distance_source[i].split("= ")[1].rstrip(")"))
        assert cat.distance_pc[i] == pytest.approx(10 ** (dm / 5 + 1), rel=1e-3)
    for name in ("Sculptor Dwarf", "Draco Dwarf", "Fornax Dwarf", "Carina Dwarf", "Sextans I", "Leo I", "WLM"):
        assert cat.distance_source[cat.index(name)].startswith("McConnachie"), name


def test_no_object_is_named_like_a_constellation(cat) -> None:  # type: ignore[no-untyped-def]
    constellations = {c.name.casefold() for c in load_constellations().values()}
    assert not {n.casefold() for names in cat.names for n in names} & constellations


def test_globular_clusters_carry_harris_structure(cat) -> None:  # type: ignore[no-untyped-def]
    i = cat.index("47 Tuc")
    assert cat.king_c[i] == pytest.approx(2.07) and cat.rc_arcmin[i] == pytest.approx(0.36)
    assert cat.rh_arcmin[i] == pytest.approx(3.17)
    harris = [i for i, s in enumerate(cat.distance_source) if s.startswith("Harris")]
    assert len(harris) > 140 and "Pal 5" in {cat.label[i] for i in harris}


def test_surface_brightness_follows_magnitude_and_area(cat) -> None:  # type: ignore[no-untyped-def]
    i = cat.index("M31")
    assert cat.surface_brightness[i] == pytest.approx(
        mean_surface_brightness(cat.vmag[i], cat.major_arcmin[i], cat.minor_arcmin[i]))
    # 1 mag over 1 arcsec² spread over 100 arcsec²: 5 mag/arcsec² fainter
    one = math.sqrt(4 / math.pi) / 60.0
    assert mean_surface_brightness(1.0, one, one) == pytest.approx(1.0)
    assert mean_surface_brightness(1.0, 10 * one, 10 * one) == pytest.approx(6.0)


def test_positions_are_at_the_distance_or_a_direction(cat) -> None:  # type: ignore[no-untyped-def]
    p = cat.positions()
    r = np.linalg.norm(p, axis=1)
    finite = np.isfinite(cat.distance_pc)
    assert np.allclose(r[finite], cat.distance_pc[finite]) and np.allclose(r[~finite], 1.0)


def test_the_pleiades_nebulae_are_reflection_nebulae_at_the_clusters_distance() -> None:
    """OpenNGC types NGC 1432 (Maia) as HII and NGC 1435 (Merope) as a generic nebula; van den Bergh's (1966)
    catalogue of reflection nebulae lists them (vdB 21, 22): the override table makes them RfN, lit by the
    cluster and at its distance (the Pleiades' Gaia parallax, 135.8 pc), not at infinity."""
    from spacesim.deepsky.catalog import type_overrides

    cat = load_catalog()
    m45 = cat.distance_pc[cat.index("Pleiades")]
    for name in ("NGC 1432", "NGC 1435", "IC 349", "Maia Nebula", "Merope Nebula"):
        i = cat.index(name)
        assert cat.kind[i] == "RfN", name
        assert cat.distance_pc[i] == m45 and "Mel 22" in cat.distance_source[i]
    assert cat.kind[cat.index("NGC 7023")] == "RfN"  # the Iris Nebula, vdB 139
    assert all("van den Bergh 1966" in ref for _t, _d, ref in type_overrides().values())


def _same_catalogue(a, b) -> None:  # type: ignore[no-untyped-def]
    import dataclasses

    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), f.name
        else:
            assert type(x) is type(y) is tuple and x == y, f.name


def test_the_catalogue_read_from_the_user_cache_is_the_one_built(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from spacesim.deepsky import catalog

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    load_catalog.cache_clear()
    try:
        built = load_catalog()  # a cold cache: built and stored
        stored = tmp_path / "spacesim" / f"{catalog._CACHE}.arrays"
        assert stored.is_file()
        load_catalog.cache_clear()
        with monkeypatch.context() as m:
            m.setattr(catalog, "_build", lambda db: pytest.fail("built again, not read from the cache"))
            read = load_catalog()
        _same_catalogue(read, built)
        assert all(type(v) is tuple for v in read.names) and read.index("M31") == built.index("Andromeda Galaxy")
        assert read.content_key == built.content_key
        stored.write_bytes(stored.read_bytes()[:1000])  # a broken entry is built again
        load_catalog.cache_clear()
        _same_catalogue(load_catalog(), built)
    finally:
        load_catalog.cache_clear()


def test_the_catalogue_s_content_key_follows_its_columns(cat) -> None:  # type: ignore[no-untyped-def]
    import dataclasses

    copy = dataclasses.replace(cat)  # the same columns, its key made from them
    assert copy.content_key != cat.content_key and copy.content_key == dataclasses.replace(cat).content_key
    renamed = dataclasses.replace(cat, label=("X", *cat.label[1:]))
    named = dataclasses.replace(cat, names=((*cat.names[0], "Y"), *cat.names[1:]))
    assert len({copy.content_key, renamed.content_key, named.content_key}) == 3


def test_text_with_a_separator_is_not_cached(cat) -> None:  # type: ignore[no-untyped-def]
    import dataclasses

    from spacesim.deepsky import catalog

    for bad in (dataclasses.replace(cat, common=("a\x1eb", *cat.common[1:])),
                dataclasses.replace(cat, names=(("a\x1fb",), *cat.names[1:])),
                dataclasses.replace(cat, names=(("",), *cat.names[1:]))):
        with pytest.raises(ValueError):
            catalog._to_arrays(bad)
