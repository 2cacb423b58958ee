"""A/B frame time of two checkouts of spacesim, interleaved, for a noisy shared machine.

``spacesim bench`` measures one checkout; comparing two runs of it minutes apart on a machine shared with
other work mixes the change with the load of the moment. This script alternates the two in short
rounds — A, B, A, B, … — each round a fresh subprocess rendering the bench's star cases (1k, 10k,
the real sky, 1M; 1280×720, ``render()`` + ``finish()``, the bench's start pose), and reports per case the
median frame time of each side and the median of the per-round ratios B/A (each ratio taken between
neighbours in time, so a slow drift of the load cancels) — for the wall time and for the process CPU
time (all of llvmpipe's threads), which waits for the machine's other work much less.

    .venv/bin/python benchmarks/frame_ab.py --a-python /tmp/base-venv/bin/python --a-path /tmp/base \\
        --b-python .venv/bin/python --b-path . --rounds 6

``--a-path`` / ``--b-path`` go first on ``PYTHONPATH`` (and are the working directory) of each side.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

CASES = (("1k", 1000, 12), ("10k", 10_000, 12), ("hipparcos", "hipparcos", 8), ("1M", 1_000_000, 3))

WORKER = r"""
import json, sys, time
import numpy as np
from spacesim.seed.camera import QuaternionCamera
from spacesim.gpu.context import create_context
from spacesim.render.starfield import StarRenderer
from spacesim.sky.stars import load_field, procedural_field
cases = json.loads(sys.argv[1])
ctx = create_context()
size = (1280, 720)
renderer = StarRenderer(ctx, size)
rbo = ctx.renderbuffer(size, 4)
fbo = ctx.framebuffer(color_attachments=[rbo])
cam = QuaternionCamera()
out = {}
for label, spec, frames in cases:
    field = load_field("hipparcos") if spec == "hipparcos" else procedural_field(seed=1, n=int(spec))
    renderer.set_stars(field)
    times, cpu = [], []
    for i in range(frames + 1):
        t, c = time.perf_counter(), time.process_time()
        renderer.render(cam, fbo)
        ctx.finish()
        if i:
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
    out[label] = float(np.median(times)) * 1000.0
    out[label + ":cpu"] = float(np.median(cpu)) * 1000.0
print(json.dumps(out))
"""


def side(python: str, path: str) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(Path(path).resolve()))
    cases = [list(c) for c in CASES]
    res = subprocess.run([python, "-c", WORKER, json.dumps(cases)], cwd=path, env=env, check=True,
                         capture_output=True, text=True)
    return json.loads(res.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--a-python", required=True)
    ap.add_argument("--a-path", required=True)
    ap.add_argument("--b-python", default=sys.executable)
    ap.add_argument("--b-path", default=".")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    a_runs, b_runs = [], []
    for k in range(args.rounds):
        first_a = k % 2 == 0  # alternate which side goes first
        for is_a in ((True, False) if first_a else (False, True)):
            (a_runs if is_a else b_runs).append(side(args.a_python if is_a else args.b_python,
                                                     args.a_path if is_a else args.b_path))
    report = {}
    for label in [c[0] + s for c in CASES for s in ("", ":cpu")]:
        a = [r[label] for r in a_runs]
        b = [r[label] for r in b_runs]
        ratios = [y / x for x, y in zip(a, b, strict=True)]
        report[label] = {"a_ms": statistics.median(a), "b_ms": statistics.median(b),
                         "ratio_median": statistics.median(ratios), "ratios": [round(r, 3) for r in ratios],
                         "a_all": [round(v, 2) for v in a], "b_all": [round(v, 2) for v in b]}
    if args.json:
        print(json.dumps(report, indent=1))
        return 0
    print(f"{'case':10} {'A ms':>8} {'B ms':>8} {'B/A (median of rounds)':>24}   rounds B/A")
    for label, r in report.items():
        print(f"{label:10} {r['a_ms']:8.2f} {r['b_ms']:8.2f} {r['ratio_median']:24.3f}   {r['ratios']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
