"""The cost of Saturn's seven moons from TASS 1.7 (``spacesim.solar.tass17``): one date, and many dates in
one evaluation (per date); and every moon of ``spacesim.solar.moons`` for one date. Median over many calls,
microseconds.

    PYTHONPATH=. python benchmarks/saturn_moons.py [--n 2000] [--json]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the sibling benchmark's timer

from solar_ephemeris import _median_us

from spacesim.solar.moons import moon_offsets_km
from spacesim.solar.tass17 import positions_km


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=2000, help="calls to time (2000)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    jd0 = 2461390.5  # 2026-12-16
    many = jd0 + np.arange(1000) * 0.37
    positions_km(jd0)  # read the table first
    out = {
        "tass17_one_date_us": _median_us(lambda i: positions_km(jd0 + i * 0.013), args.n),
        "tass17_per_date_of_1000_us": _median_us(lambda i: positions_km(many + i), max(5, args.n // 200)) / 1000,
        "all_moons_one_date_us": _median_us(lambda i: moon_offsets_km(jd0 + i * 0.013), args.n),
    }
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:28s} {v:9.1f}")


if __name__ == "__main__":
    main()
