"""The Solar System's per-frame cost: all bodies for one date, geometric and as an observer sees them
(light-time corrected), the whole per-frame scene (with rotation, lighting and magnitudes), and DE421's
vectorised Chebyshev pass alone. Median over many dates, microseconds
of Python (process CPU time would hide nothing here: it is all Python and numpy on one thread).

    PYTHONPATH=. python benchmarks/solar_ephemeris.py [--n 2000] [--json]
"""
from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

import numpy as np

from spacesim.solar.ephemeris import ephemeris
from spacesim.solar.scene import solar_system


def _median_us(f: Callable[[int], object], n: int) -> float:
    times = []
    for i in range(n):
        t = time.perf_counter()
        f(i)
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e6


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=2000, help="dates to time (2000)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    e = ephemeris()
    jd0 = 2461390.5  # 2026-12-16
    e.barycentric_km(jd0)  # load DE421 first
    observer = e.world_pc(jd0)[e.index["Earth"]]
    out = {
        "bodies": len(e.names),
        "de421_chebyshev_us": _median_us(lambda i: e.de421.primaries_km(np.full(11, jd0 + i * 0.013)), args.n),
        "geometric_all_bodies_us": _median_us(lambda i: e.world_pc(jd0 + i * 0.013), args.n),
        "light_time_all_bodies_us": _median_us(lambda i: e.apparent_world_pc(observer, jd0 + i * 0.013), args.n),
        "scene_all_bodies_us": _median_us(lambda i: solar_system(observer, jd0 + i * 0.013), max(100, args.n // 4)),
        "fallback_geometric_us": _median_us(lambda i: e.world_pc(2269052.5 + i * 0.013), max(50, args.n // 10)),
    }
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:28s} {v:9.1f}" if isinstance(v, float) else f"{k:28s} {v:9d}")


if __name__ == "__main__":
    main()
