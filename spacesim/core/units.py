"""Distances as a reader wants them on screen: one formatter for the HUD's position line and its target line.

No dependencies, so the GL-free simulation (through ``targeting``) and the HUD can both use it.
"""
from __future__ import annotations

import math

__all__ = ["AU_PER_PC", "KM_PER_PC", "format_distance", "format_rate"]

AU_PER_PC = 206264.806
KM_PER_PC = 149597870.7 * 648000.0 / math.pi  # IAU 2012 au, IAU 2015 parsec


def format_distance(pc: float) -> str:
    """A distance in parsecs, with a unit that reads well.

    Below 0.01 AU (1.5 million km: the Earth–Moon system, a planet and its moons) in km.

    >>> format_distance(0.0), format_distance(2.64), format_distance(1500.0), format_distance(2e-5)
    ('0 pc', '2.64 pc', '1.50 kpc', '4.13 AU')
    >>> format_distance(1.2457e-8), format_distance(3.2e-13)
    ('384,383 km', '9.87 km')
    """
    if not math.isfinite(pc):
        return "n/a"
    a = abs(pc)
    if a == 0.0:
        return "0 pc"
    if a * AU_PER_PC < 0.01:
        km = pc * KM_PER_PC
        return f"{km:,.0f} km" if abs(km) >= 100.0 else f"{km:.3g} km"
    if a < 1e-3:
        return f"{pc * AU_PER_PC:.3g} AU"
    if a >= 1000.0:
        return f"{pc / 1000.0:.2f} kpc"
    return f"{pc:.3g} pc"


def format_rate(rate: float) -> str:
    """A clock's rate (simulated seconds per second) for the HUD.

    >>> format_rate(1.0), format_rate(1000.0), format_rate(-10.0), format_rate(0.01), format_rate(1e10)
    ('real time', 'x1000', 'x-10 (reverse)', 'x0.01', 'x1e+10')
    """
    if rate == 1.0:
        return "real time"
    text = f"x{rate:.4g}"
    return f"{text} (reverse)" if rate < 0 else text
