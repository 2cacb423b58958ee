"""The sky maps from outside the galaxy that several galaxy test modules measure, made once per session."""
from __future__ import annotations

import numpy as np
import pytest

from spacesim.galaxy import light as galaxy_light
from spacesim.galaxy import model as g
from spacesim.galaxy import shape


@pytest.fixture(scope="session")
def above_map() -> galaxy_light.SkyMap:
    """30 kpc above the centre, looking down (the map of ``shape.face_on_camera``)."""
    return galaxy_light.make_sky_map(shape.face_on_camera(30_000.0)[0], 7.0, rows=100, cols=200)


@pytest.fixture(scope="session")
def edge_map() -> galaxy_light.SkyMap:
    """40 kpc out in the plane, perpendicular to the Sun–centre line (``shape.edge_on_camera``)."""
    return galaxy_light.make_sky_map(shape.edge_on_camera(40_000.0)[0], 7.0, rows=100, cols=200)


@pytest.fixture(scope="session")
def edge_map_30() -> galaxy_light.SkyMap:
    """30 kpc out in the plane, where the README's edge-on picture is taken."""
    return galaxy_light.make_sky_map(g.from_galactocentric(np.array([0.0, -30000.0, 0.0])), 7.0, rows=100, cols=160)
