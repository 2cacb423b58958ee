"""Star colours: B−V → T (Ballesteros 2012) → Planck × CIE 1931 → linear sRGB with the solar white point."""
from __future__ import annotations

import numpy as np
import pytest

from spacesim.sky import colour


def test_ballesteros_formula_and_monotone() -> None:
    b = np.linspace(-0.4, 5.5, 200)
    t = colour.bv_to_temperature(b)
    assert np.all(np.diff(t) < 0)
    assert t[0] > 20000 and t[-1] < 1600
    assert colour.bv_to_temperature(1.0) == pytest.approx(4600 * (1 / 2.62 + 1 / 1.54))
    assert colour.bv_to_temperature(-3.0) == colour.bv_to_temperature(-0.4)  # clamped short of the pole


def test_cmf_fit_reproduces_cie_landmarks() -> None:
    lam = np.arange(360.0, 831.0)
    x, y, z = colour.cie1931_cmf(lam)
    assert lam[np.argmax(y)] == pytest.approx(555, abs=15)  # ȳ peaks near 555 nm
    assert lam[np.argmax(x)] == pytest.approx(599, abs=3) and lam[np.argmax(z)] == pytest.approx(446, abs=10)
    s = np.array([x.sum(), y.sum(), z.sum()])
    np.testing.assert_allclose(s / s.sum(), 1 / 3, atol=0.002)  # illuminant E is white: x = y = 1/3


def test_planckian_locus_chromaticities() -> None:
    # CIE 1931 chromaticity of black bodies (Planckian locus), standard values
    for t, (xw, yw) in {2856.0: (0.4476, 0.4074), 6504.0: (0.3135, 0.3236)}.items():
        x, y, z = colour.planck_xyz(t)[0]
        assert x / (x + y + z) == pytest.approx(xw, abs=0.002)
        assert y / (x + y + z) == pytest.approx(yw, abs=0.002)


def test_red_star_redder_than_blue_star() -> None:
    blue, red = colour.bv_to_rgb([0.0, 1.5])
    assert red[0] / red[2] > 2.0 * (blue[0] / blue[2])
    assert red[0] == 1.0 and blue[2] == 1.0


def test_normalisation_and_range() -> None:
    bv = np.linspace(-0.4, 5.5, 1001)
    rgb = colour.bv_to_rgb(bv)
    assert rgb.shape == (1001, 3) and rgb.dtype == np.float32
    assert np.all(rgb.max(axis=1) == 1.0) and rgb.min() >= 0.0
    # R/B rises monotonically from blue to red stars
    rb = rgb[:, 0] / np.maximum(rgb[:, 2], 1e-6)
    assert np.all(np.diff(rb) >= -1e-6)


def test_white_point_is_the_sun() -> None:
    np.testing.assert_allclose(colour.temperature_to_rgb(colour.SOLAR_TEMPERATURE), 1.0, atol=1e-12)
    hotter, cooler = colour.temperature_to_rgb([8000.0, 4500.0])
    assert hotter[2] == 1.0 and hotter[0] < 1.0 and cooler[0] == 1.0 and cooler[2] < 1.0


def test_table_matches_direct_integration() -> None:
    t = np.geomspace(1200.0, 39000.0, 97)
    direct = colour._rgb_direct(t)
    np.testing.assert_allclose(colour.temperature_to_rgb(t), direct, atol=2e-3)
    # clamped outside the table
    np.testing.assert_array_equal(colour.temperature_to_rgb(500.0), colour.temperature_to_rgb(1000.0))
