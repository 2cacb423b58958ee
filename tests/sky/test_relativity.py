"""The relativistic view's physics against analytic values and numerical integration (scipy is the oracle, imported
by the functions that integrate: its import takes a second, which a worker that runs none of them saves)."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from spacesim.sky import colour
from spacesim.sky import relativity as rel

H, C, K = 6.62607015e-34, 2.99792458e8, 1.380649e-23


def _unit(rng: np.random.Generator, n: int) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_sixty_degrees_at_point_nine_is_seen_at_fifteen_point_one() -> None:
    t = math.radians(60.0)
    n = rel.aberrate([math.sin(t), 0.0, math.cos(t)], [0.0, 0.0, 0.9])
    seen = math.degrees(math.acos(n[2]))
    assert abs(seen - math.degrees(math.acos(1.4 / 1.45))) < 1e-9  # cos θ′ = (0.5 + 0.9)/(1 + 0.45)
    assert round(seen, 1) == 15.1
    assert abs(float(np.linalg.norm(n)) - 1.0) < 1e-15


def test_vector_form_equals_the_angle_formula_and_keeps_the_plane() -> None:
    rng = np.random.default_rng(1)
    n = _unit(rng, 2000)
    for beta in (1e-6, 0.3, 0.9, 0.999):
        b = _unit(rng, 1)[0] * beta
        v = b / beta
        seen = rel.aberrate(n, b)
        assert np.allclose(np.linalg.norm(seen, axis=1), 1.0, atol=1e-12)
        cos = n @ v
        assert np.allclose(seen @ v, (cos + beta) / (1.0 + beta * cos), atol=1e-12)
        # n′ lies in the plane of n and v̂ (the azimuth about v̂ is kept)
        assert np.allclose(np.einsum("ij,ij->i", seen, np.cross(n, v)), 0.0, atol=1e-12)
        assert np.allclose(rel.unaberrate(seen, b), n, atol=1e-10)


def test_zero_velocity_changes_nothing() -> None:
    n = _unit(np.random.default_rng(2), 100)
    assert np.array_equal(rel.aberrate(n, [0.0, 0.0, 0.0]), n)
    assert np.array_equal(rel.doppler_factor(n, [0.0, 0.0, 0.0]), np.ones(100))


def test_doppler_factor_both_forms_and_the_known_values() -> None:
    rng = np.random.default_rng(3)
    n = _unit(rng, 500)
    b = np.array([0.2, -0.5, 0.6])
    d = rel.doppler_factor(n, b)
    assert np.allclose(d, rel.doppler_factor_seen(rel.aberrate(n, b), b), rtol=1e-12)
    beta = float(np.linalg.norm(b))
    g = 1.0 / math.sqrt(1.0 - beta**2)
    v = b / beta
    assert np.isclose(float(rel.doppler_factor(v, b)), math.sqrt((1 + beta) / (1 - beta)))  # head-on
    # at θ′ = 90° the transverse Doppler effect: D = 1/γ
    side = np.cross(v, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    assert np.isclose(float(rel.doppler_factor_seen(side, b)), 1.0 / g)


def test_forward_hemisphere_count_grows_as_predicted() -> None:
    rng = np.random.default_rng(4)
    n = _unit(rng, 200_000)
    for beta in (0.5, 0.9, 0.99):
        b = np.array([0.0, beta, 0.0])
        ahead_seen = int((rel.aberrate(n, b)[:, 1] > 0.0).sum())
        # exactly those with cos θ > −β land ahead ...
        assert ahead_seen == int((n[:, 1] > -beta).sum())
        # ... which for an isotropic sky is the fraction (1 + β)/2
        expect = len(n) * (1.0 + beta) / 2.0
        assert abs(ahead_seen - expect) < 5.0 * math.sqrt(expect * (1 - beta) / 2.0) + 1
        # and every star of the galaxy-frame forward hemisphere is seen within arccos β
        front = n[n[:, 1] > 0.0]
        assert (rel.aberrate(front, b)[:, 1] >= beta - 1e-12).all()


def _cmf_integral(spectrum_nu, k: int) -> float:  # type: ignore[no-untyped-def]
    """∫ (x̄, ȳ, z̄)[k](λ) · (spectrum per unit λ) dλ over 360 … 830 nm, with the spectrum given per unit ν."""
    def f(lam_nm: float) -> float:
        lam = lam_nm * 1e-9
        nu = C / lam
        return float(colour.cie1931_cmf([lam_nm])[k][0] * spectrum_nu(nu) * C / lam**2)
    from scipy import integrate

    return float(integrate.quad(f, 360.0, 830.0, limit=200, epsabs=0.0, epsrel=1e-9)[0])


def test_a_5800_k_star_at_d_2_has_the_colour_of_11600_k() -> None:
    d = 2.0
    # the seen spectrum from the transformation law L′_ν(ν′) = D³ L_ν(ν′/D), not from the D·T identity
    seen = [_cmf_integral(lambda nu: d**3 * rel.planck_nu(5800.0, nu / d), k) for k in range(3)]
    rest = [_cmf_integral(lambda nu: rel.planck_nu(11600.0, nu), k) for k in range(3)]
    xy_seen = np.array(seen[:2]) / sum(seen)
    xy_rest = np.array(rest[:2]) / sum(rest)
    assert np.allclose(xy_seen, xy_rest, atol=1e-9)
    # and the wide table the GPU samples gives 11 600 K's colour of the stars' table for 5800 K × 2
    logt, rgb = colour.wide_table()
    got = np.array([np.interp(math.log(5800.0 * d), logt, rgb[:, k]) for k in range(3)])
    assert np.allclose(got, colour.temperature_to_rgb(11600.0), atol=2e-3)


def test_wide_table_spans_300_k_to_a_million_and_runs_red_to_blue() -> None:
    logt, rgb = colour.wide_table()
    assert math.isclose(math.exp(logt[0]), 300.0) and math.isclose(math.exp(logt[-1]), 1e6)
    assert rgb[0, 0] == 1.0 and rgb[0, 2] == 0.0 and rgb[-1, 2] == 1.0 and rgb[-1, 0] < 0.3
    # blue/red never falls as T rises (the Planck locus runs one way)
    ratio = (rgb[:, 2] + 1e-9) / (rgb[:, 0] + 1e-9)
    assert (np.diff(ratio) >= -1e-12).all()
    # within the stars' own range the wide table is the stars' table
    t = np.exp(np.linspace(math.log(1500.0), math.log(30000.0), 50))
    wide = np.stack([np.interp(np.log(t), logt, rgb[:, k]) for k in range(3)], axis=1)
    assert np.allclose(wide, colour.temperature_to_rgb(t), atol=2e-3)


def test_temperature_recovered_from_the_colour() -> None:
    t = np.exp(np.linspace(math.log(1000.0), math.log(40000.0), 777))
    back = colour.rgb_to_temperature(colour.temperature_to_rgb(t))
    assert np.allclose(back, t, rtol=1e-6)
    bv = np.linspace(-0.4, 5.5, 300)
    assert np.allclose(colour.rgb_to_temperature(colour.bv_to_rgb(bv)), colour.bv_to_temperature(bv), rtol=1e-4)


def _bessell_s_of_nu(nu: float) -> float:
    lam_nm = C / nu * 1e9
    return float(np.interp(lam_nm, rel.BESSELL_V[:, 0], rel.BESSELL_V[:, 1], left=0.0, right=0.0))


def _band_flux_nu(spectrum_nu) -> float:  # type: ignore[no-untyped-def]
    """∫ S(ν) F_ν dν over the V band, integrated in frequency (the response is defined on λ: piecewise)."""
    from scipy import integrate

    lam = rel.BESSELL_V[:, 0] * 1e-9
    total = 0.0
    for a, b in itertools.pairwise(lam):  # one piece per 10 nm (linear response within it)
        total += integrate.quad(lambda nu: _bessell_s_of_nu(nu) * spectrum_nu(nu), C / b, C / a,
                                epsabs=0.0, epsrel=1e-10)[0]
    return total


@pytest.mark.parametrize(("t", "d"), [(5800.0, 2.0), (3500.0, 3.0), (30000.0, 2.0), (10000.0, 0.5),
                                      (4000.0, 0.7), (2000.0, 7.0), (20000.0, 14.0)])
def test_v_band_factor_against_a_numerical_planck_integration(t: float, d: float) -> None:
    # the seen flux spectrum F′_ν′(ν′) = D·F_ν(ν′/D) (point source, F_ν ∝ B_ν(T)), in frequency
    seen = _band_flux_nu(lambda nu: d * rel.planck_nu(t, nu / d))
    rest = _band_flux_nu(lambda nu: rel.planck_nu(t, nu))
    assert math.isclose(float(rel.v_band_factor(t, d)), seen / rest, rel_tol=2e-4)


def test_a_hot_star_ahead_fades_in_v_while_its_bolometric_flux_grows() -> None:
    d = 3.0
    assert float(rel.v_band_factor(40000.0, d)) < 1.0 < float(rel.bolometric_factor(d))
    assert float(rel.v_band_factor(3000.0, d)) > float(rel.bolometric_factor(d))  # a cool one gains more


def test_bolometric_and_radiance_laws_by_integration() -> None:
    t, d = 6000.0, 1.7
    from scipy import integrate

    def total(f) -> float:  # type: ignore[no-untyped-def]
        return float(integrate.quad(f, 1e11, 1e17, limit=400, points=[1e14, 1e15], epsrel=1e-10)[0])
    rest = total(lambda nu: rel.planck_nu(t, nu))
    point = total(lambda nu: d * rel.planck_nu(t, nu / d))
    ext = total(lambda nu: rel.seen_spectral_radiance(lambda x: rel.planck_nu(t, x), nu, d))
    assert math.isclose(point / rest, float(rel.bolometric_factor(d)), rel_tol=1e-6)
    assert math.isclose(ext / rest, float(rel.radiance_factor(d)), rel_tol=1e-6)
    # the band law of extended black-body light: g(DT)/g(T)
    band = _band_flux_nu(lambda nu: rel.seen_spectral_radiance(lambda x: rel.planck_nu(t, x), nu, d))
    assert math.isclose(band / _band_flux_nu(lambda nu: rel.planck_nu(t, nu)),
                        float(rel.extended_band_factor(t, d)), rel_tol=2e-4)


def test_doppler_table_holds_colour_and_v_band() -> None:
    lo, hi, table = rel.doppler_table(64)
    ts = np.exp(np.linspace(lo, hi, 64))
    assert np.allclose(table[:, 3], np.log10(rel.v_band_flux(ts)), rtol=1e-6)
    assert np.allclose(table[:, :3].max(axis=1), 1.0)


def test_ship_time_and_rapidity() -> None:
    assert math.isclose(float(rel.ship_time(1.0, 0.99)), math.sqrt(1 - 0.99**2))
    b1, b2 = 0.6, 0.7
    # collinear boosts add rapidities: β = (β1 + β2)/(1 + β1 β2)
    assert math.isclose(float(rel.beta_of_rapidity(rel.rapidity(b1) + rel.rapidity(b2))), (b1 + b2) / (1 + b1 * b2))
    assert float(rel.beta_of_rapidity(18.0)) < 1.0
    assert math.isclose(rel.LIGHT_SPEED_PC_S, 9.7156e-9, rel_tol=1e-4)


@pytest.mark.parametrize("bad", [[1.0, 0.0, 0.0], [0.6, 0.6, 0.6], [math.nan, 0.0, 0.0], [0.1, 0.2]])
def test_check_velocity_refuses(bad: list[float]) -> None:
    with pytest.raises(ValueError):
        rel.check_velocity(bad)


@pytest.mark.parametrize("beta", [0.3, 0.9, 0.99])
@pytest.mark.parametrize("half_deg", [5.0, 30.0, 45.0, 80.0])
def test_galaxy_cone_holds_exactly_the_light_seen_in_the_cone(beta: float, half_deg: float) -> None:
    rng = np.random.default_rng(int(beta * 100 + half_deg))
    axis = _unit(rng, 1)[0]
    b = _unit(rng, 1)[0] * beta
    half = math.radians(half_deg)
    centre, radius = rel.galaxy_cone(axis, half, b)
    n = _unit(rng, 50_000)
    seen_inside = rel.aberrate(n, b) @ axis > math.cos(half)
    ang = np.arccos(np.clip(n @ centre, -1.0, 1.0))
    assert (ang[seen_inside] <= radius + 1e-9).all()          # conservative
    assert (ang[~seen_inside] >= radius - 1e-7).all()         # and exact
    # the seen circle's edge lies on the galaxy-frame circle
    e = np.cross(axis, _unit(rng, 1)[0])
    e /= np.linalg.norm(e)
    f = np.cross(axis, e)
    phi = np.linspace(0.0, 2 * math.pi, 37)
    edge = math.cos(half) * axis + math.sin(half) * (np.cos(phi)[:, None] * e + np.sin(phi)[:, None] * f)
    back = rel.unaberrate(edge, b)
    assert np.allclose(np.arccos(np.clip(back @ centre, -1, 1)), radius, atol=1e-9)


def test_galaxy_cone_looking_backward_is_wider() -> None:
    centre, radius = rel.galaxy_cone([0.0, 0.0, -1.0], math.radians(30.0), [0.0, 0.0, 0.9])
    assert np.allclose(centre, [0.0, 0.0, -1.0]) and radius < math.radians(30.0)
    centre, radius = rel.galaxy_cone([0.0, 0.0, 1.0], math.radians(30.0), [0.0, 0.0, 0.9])
    assert np.allclose(centre, [0.0, 0.0, 1.0]) and radius > math.radians(30.0)


def test_brightening_bound_is_never_exceeded() -> None:
    rng = np.random.default_rng(7)
    for d_lo, d_hi, t_lo, t_hi in [(0.5, 3.0, 1500.0, 22000.0), (0.07, 14.1, 1500.0, 22000.0), (1.0, 1.5, 3000, 9000)]:
        bound = rel.brightening_bound(d_lo, d_hi, t_lo, t_hi)
        t = np.exp(rng.uniform(math.log(t_lo), math.log(t_hi), 4000))
        d = np.exp(rng.uniform(math.log(d_lo), math.log(d_hi), 4000))
        got = 2.5 * np.log10(rel.v_band_factor(t, d))
        assert got.max() <= bound + 1e-9
        corners = 2.5 * np.log10(rel.v_band_factor(np.array([t_lo, t_lo, t_hi, t_hi]),
                                                   np.array([d_lo, d_hi, d_lo, d_hi])))
        assert corners.max() <= bound + 1e-9
        assert bound - max(float(got.max()), float(corners.max())) < 0.1  # and not loose


def test_the_marks_projector_sees_what_the_stars_see() -> None:
    from spacesim.sky.layout import Projector

    rng = np.random.default_rng(8)
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    pos = np.array([1.0, -2.0, 3.0])
    b = np.array([0.3, 0.5, -0.6])
    still = Projector.from_pose(rot, pos, (320, 200), 60.0)
    zero = Projector.from_pose(rot, pos, (320, 200), 60.0, np.zeros(3))
    moving = Projector.from_pose(rot, pos, (320, 200), 60.0, b)
    pts = rng.normal(size=(50, 3)) * 10.0
    dirs = _unit(rng, 50)
    assert np.array_equal(zero.eye_points(pts), still.eye_points(pts)) and zero.beta is None
    rel_ = pts - pos
    d = np.linalg.norm(rel_, axis=1, keepdims=True)
    assert np.allclose(moving.eye_points(pts), (rel.aberrate(rel_ / d, b) * d) @ rot.T)
    assert np.allclose(moving.eye_dirs(dirs), rel.aberrate(dirs, b) @ rot.T)
    assert math.isclose(moving.arc_stretch, 1.0 / float(rel.doppler_factor(-b / np.linalg.norm(b), b)))
