"""A/B of the galaxy model's costs in two checkouts of spacesim, interleaved, for a noisy shared machine.

The cases are what a user's start and the test suite wait for in the model itself: the sky map from the Sun at
the size ``fly`` and ``shot`` make it (160 × 320), at the size the tests make it (90 × 180), from 40 kpc in the
plane (edge-on) and from 30 kpc above (100 × 200, the tests' session maps); the procedural star cells around the
Sun to V 9 (``ProceduralSky(1, 9.0).stars``, no cache); and the replay of the recorded M31 flight over the real
sky (its ticks, most of them the eye adaptation's brightest-star search). Each round runs every case once in a
fresh subprocess per side — A, B, then B, A, … — after one small warm-up map (the model's tables); the report
gives per case the median and minimum of each side and the median of the per-round ratios B/A (each between
neighbours in time, so a slow drift of the load cancels), for the wall time and for the process's CPU time
(the model is single-threaded numpy: its CPU time waits for the machine's other work much less).

    .venv/bin/python benchmarks/galaxy_model_ab.py --a-path /tmp/base --b-path . --rounds 3

``--a-path`` / ``--b-path`` go first on ``PYTHONPATH`` (and are the working directory) of each side; ``--cases``
picks some of: map_sun_160x320 map_sun_90x180 map_edge_100x200 map_above_100x200 cells_v9 m31_replay.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

CASES = ("map_sun_160x320", "map_sun_90x180", "map_edge_100x200", "map_above_100x200", "cells_v9", "m31_replay")

WORKER = r"""
import json, sys, time
import numpy as np
from spacesim.galaxy import light, shape
light.make_sky_map(np.zeros(3), 7.0, rows=4, cols=8)
out = {}
for case in json.loads(sys.argv[1]):
    t, c = time.perf_counter(), time.process_time()
    if case.startswith("map_"):
        _, where, size = case.split("_")
        rows, cols = (int(v) for v in size.split("x"))
        cam = {"sun": np.zeros(3), "edge": shape.edge_on_camera(40_000.0)[0],
               "above": shape.face_on_camera(30_000.0)[0]}[where]
        light.make_sky_map(cam, 7.0, rows=rows, cols=cols)
    elif case == "cells_v9":
        from spacesim.galaxy.stars import ProceduralSky
        ProceduralSky(seed=1, m_lim=9.0, suppress=False).stars(np.zeros(3))
    elif case == "m31_replay":
        from spacesim.app.session import session_for_flight
        from spacesim.flight.recording import read_flight
        from spacesim.sky.stars import load_hipparcos_field
        field = load_hipparcos_field()
        t, c = time.perf_counter(), time.process_time()
        for _ in session_for_flight(read_flight("assets/flights/m31.jsonl"), field=field).replay():
            pass
    out[case] = time.perf_counter() - t
    out[case + ":cpu"] = time.process_time() - c
print(json.dumps(out))
"""


def side(python: str, path: str, cases: list[str]) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(Path(path).resolve()))
    res = subprocess.run([python, "-c", WORKER, json.dumps(cases)], cwd=path, env=env, check=True,
                         capture_output=True, text=True)
    return json.loads(res.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--a-python", default=sys.executable)
    ap.add_argument("--a-path", required=True)
    ap.add_argument("--b-python", default=sys.executable)
    ap.add_argument("--b-path", default=".")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    a_runs, b_runs = [], []
    for k in range(args.rounds):
        for is_a in ((True, False) if k % 2 == 0 else (False, True)):  # alternate which side goes first
            (a_runs if is_a else b_runs).append(side(args.a_python if is_a else args.b_python,
                                                     args.a_path if is_a else args.b_path, args.cases))
    report = {}
    for case in [c + s for c in args.cases for s in ("", ":cpu")]:
        a = [r[case] for r in a_runs]
        b = [r[case] for r in b_runs]
        ratios = [y / x for x, y in zip(a, b, strict=True)]
        report[case] = {"a_s": statistics.median(a), "b_s": statistics.median(b), "a_min": min(a), "b_min": min(b),
                        "ratio_median": statistics.median(ratios), "ratios": [round(r, 3) for r in ratios]}
    if args.json:
        print(json.dumps(report, indent=1))
        return 0
    print(f"{'case':22} {'A s (min)':>14} {'B s (min)':>14} {'B/A':>6}   rounds B/A")
    for case, r in report.items():
        print(f"{case:22} {r['a_s']:7.2f} ({r['a_min']:4.2f}) {r['b_s']:7.2f} ({r['b_min']:4.2f}) "
              f"{r['ratio_median']:6.3f}   {r['ratios']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
