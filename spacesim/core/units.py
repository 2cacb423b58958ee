"""Distances as a reader wants them on screen: one formatter for the HUD's lines, the target line and labels.

No dependencies, so the GL-free simulation (through ``targeting``) and the HUD can both use it.

The unit is chosen by scale — km below 10 million km, AU below 10 000 AU, then the *stellar* unit: pc
(kpc from 1000 pc) or, for users who think in light-years, ly (kly from 1000 ly; ``[view] units = "ly"``
in the config, :func:`use_system`). A line that shows several distances or a speed beside a distance
shows them all in one unit: :func:`unit_for` picks it for the largest, :func:`format_in` writes each
value in it.

>>> format_distance(2.64), format_distance(2.64, system="ly"), format_distance(0.00119)
('2.64 pc', '8.61 ly', '245 AU')
>>> u = unit_for(0.00119); format_in(0.000974, u) + "/s", format_in(0.00119, u)
('201 AU/s', '245 AU')
"""
from __future__ import annotations

import math

__all__ = [
    "AU_PER_PC",
    "KM_PER_PC",
    "LY_PER_PC",
    "SYSTEMS",
    "format_distance",
    "format_in",
    "format_rate",
    "in_unit",
    "unit_for",
    "use_system",
]

AU_PER_PC = 206264.806
#: IAU 2015: 1 pc = 648000/π au, 1 au = 149 597 870.7 km
KM_PER_PC = AU_PER_PC * 149597870.7
#: 1 ly = 9 460 730 472 580.8 km (Julian year × c)
LY_PER_PC = KM_PER_PC / 9460730472580.8
#: The stellar units a user may choose (config ``[view] units``).
SYSTEMS = ("pc", "ly")
#: parsecs per unit
_PC_PER = {"km": 1.0 / KM_PER_PC, "AU": 1.0 / AU_PER_PC, "pc": 1.0, "kpc": 1000.0, "ly": 1.0 / LY_PER_PC,
           "kly": 1000.0 / LY_PER_PC}
_KM_BELOW_PC = 1e7 / KM_PER_PC  # 10 million km
_AU_BELOW_PC = 1e4 / AU_PER_PC  # 10 000 AU
_system = "pc"


def use_system(system: str) -> None:
    """Make ``system`` ("pc" or "ly") the stellar unit of every formatter called without one."""
    if system not in SYSTEMS:
        raise ValueError(f"unknown unit system {system!r}; valid: {', '.join(SYSTEMS)}")
    global _system
    _system = system


def unit_for(pc: float, system: str | None = None) -> str:
    """The unit a distance of ``pc`` parsecs reads best in.

    >>> [unit_for(d) for d in (1e-9, 1e-4, 1.0, 2000.0)], unit_for(2000.0, "ly"), unit_for(0.1, "ly")
    (['km', 'AU', 'pc', 'kpc'], 'kly', 'ly')
    """
    a = abs(pc) if math.isfinite(pc) else 0.0
    stellar = system or _system
    if 0.0 < a < _KM_BELOW_PC:
        return "km"
    if 0.0 < a < _AU_BELOW_PC:
        return "AU"
    if stellar == "ly":
        return "kly" if a * LY_PER_PC >= 1000.0 else "ly"
    return "kpc" if a >= 1000.0 else "pc"


def in_unit(pc: float, unit: str) -> float:
    """``pc`` parsecs expressed in ``unit``.

    >>> round(in_unit(1.0, "ly"), 4), round(in_unit(1.0 / AU_PER_PC, "km"))
    (3.2616, 149597871)
    """
    return pc / _PC_PER[unit]


def format_in(pc: float, unit: str) -> str:
    """A distance written in a given unit, three significant digits, no exponent (kpc and kly with two
    decimals).

    >>> format_in(0.0, "pc"), format_in(1500.0, "kpc"), format_in(0.02, "AU"), format_in(2e-9, "km")
    ('0 pc', '1.50 kpc', '4130 AU', '61700 km')
    """
    if not math.isfinite(pc):
        return "n/a"
    v = in_unit(pc, unit)
    if v == 0.0:
        return f"0 {unit}"
    if unit in ("kpc", "kly"):
        return f"{v:.2f} {unit}"
    if abs(v) >= 1000.0:
        return f"{float(f'{v:.3g}'):.0f} {unit}"
    return f"{v:.3g} {unit}"


def format_distance(pc: float, system: str | None = None) -> str:
    """A distance in parsecs, in the unit of its scale (:func:`unit_for`).

    >>> format_distance(0.0), format_distance(2.64), format_distance(1500.0), format_distance(2e-5)
    ('0 pc', '2.64 pc', '1.50 kpc', '4.13 AU')
    >>> format_distance(8178.0, "ly"), format_distance(3e-9)
    ('26.67 kly', '92600 km')
    """
    if not math.isfinite(pc):
        return "n/a"
    if pc == 0.0:
        return f"0 {system or _system}"
    return format_in(pc, unit_for(pc, system))


def format_rate(rate: float) -> str:
    """A clock's rate (simulated seconds per second) for the HUD.

    >>> format_rate(1.0), format_rate(1000.0), format_rate(-10.0), format_rate(0.01), format_rate(1e10)
    ('real time', 'x1000', 'x-10 (reverse)', 'x0.01', 'x1e+10')
    """
    if rate == 1.0:
        return "real time"
    text = f"x{rate:.4g}"
    return f"{text} (reverse)" if rate < 0 else text
