"""spacesim.seed.coords against published directions and the definitions of the magnitudes."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from spacesim.seed.coords import (
    ICRS_TO_GAL,
    absolute_magnitude,
    apparent_magnitude,
    galactic_to_icrs,
    icrs_to_galactic,
    radec_to_unit,
    unit_to_radec,
)


def test_the_galactic_centre_and_pole_land_on_the_galactic_axes() -> None:
    # Hipparcos frame (ESA SP-1200 §1.5.3): the NGP at RA 192.85948°, Dec +27.12825°; the galactic centre
    # (l = 0, b = 0) at RA 266.40500°, Dec −28.93617°
    pole = icrs_to_galactic(radec_to_unit(192.85948, 27.12825))
    centre = icrs_to_galactic(radec_to_unit(266.40500, -28.93617))
    assert np.allclose(pole, [0.0, 0.0, 1.0], atol=2e-6)
    assert np.allclose(centre, [1.0, 0.0, 0.0], atol=2e-6)


def test_the_rotation_is_orthonormal_and_inverts() -> None:
    assert np.allclose(ICRS_TO_GAL @ ICRS_TO_GAL.T, np.eye(3), atol=1e-15)
    v = np.random.default_rng(1).normal(size=(50, 3))
    assert np.allclose(galactic_to_icrs(icrs_to_galactic(v)), v, atol=1e-12)


def test_unit_vectors_follow_the_frame_convention() -> None:
    assert np.allclose(radec_to_unit(0.0, 0.0), [1, 0, 0])
    assert np.allclose(radec_to_unit(90.0, 0.0), [0, 1, 0])
    assert np.allclose(radec_to_unit(123.0, 90.0), [0, 0, 1])
    grid = radec_to_unit(np.array([[10.0, 20.0]]), np.array([[-30.0, 40.0]]))
    assert grid.shape == (1, 2, 3) and np.allclose(np.linalg.norm(grid, axis=-1), 1.0)


@given(st.floats(0.0, 359.999), st.floats(-89.999, 89.999))
def test_radec_round_trips(ra: float, dec: float) -> None:
    r, d = unit_to_radec(radec_to_unit(ra, dec) * 3.7)
    assert abs((r - ra + 180.0) % 360.0 - 180.0) < 1e-9 and abs(d - dec) < 1e-9


def test_distance_modulus() -> None:
    assert float(apparent_magnitude(4.83, 10.0)) == 4.83  # at 10 pc m = M by definition
    # Sirius: V = −1.46 at 2.64 pc gives M = +1.43 (Allen's Astrophysical Quantities quotes +1.4)
    assert math.isclose(float(absolute_magnitude(-1.46, 2.64)), 1.432, abs_tol=2e-3)
    d = np.array([1.0, 10.0, 1000.0])
    assert np.allclose(absolute_magnitude(apparent_magnitude(np.array([0.0, 1.0, 2.0]), d), d), [0.0, 1.0, 2.0])
