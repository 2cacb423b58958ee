"""How bright and how big the real sky's stars look in a ``spacesim shot``, per V bin.

Renders one frame through the command a user runs (``spacesim shot``; default Orion at 40°,
1280×720), projects every Hipparcos star onto it in float64 (``spacesim.seed.projection``'s formulas), keeps
the *isolated* ones (no other star within 3 magnitudes of it, or brighter, closer than 14 px; nothing
brighter than V 3 closer than 40 px; 30 px from the edges) and measures, per 1-magnitude bin of
apparent V:

* **peak**: the largest channel value (of 255) within 2 px of the star's position;
* **lit diameter**: 2·√(area/π) of the connected pixels above 24/255 (largest channel) that contain it;
* **visible**: the fraction of its stars whose peak exceeds 24/255.

Medians per bin, and the faintest star with a visible peak. The same command gives the "before" and
"after" tables::

    .venv/bin/python benchmarks/star_look.py                   # Orion at 40°
    .venv/bin/python benchmarks/star_look.py --fov 20 --json   # any shot option can be changed
    .venv/bin/python benchmarks/star_look.py --image old.png   # measure an existing 1280x720 frame
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

LIT = 24  # of 255: a pixel counts as lit above this
ISOLATION_PX = 14.0
GLARE_PX = 40.0
EDGE_PX = 30
BINS = [(-2.0, -1.0), (-1.0, 0.0), (0.0, 1.0), (1.0, 2.0), (2.0, 3.0), (3.0, 4.0), (4.0, 5.0), (5.0, 6.0),
        (6.0, 7.0), (7.0, 8.0), (8.0, 9.0), (9.0, 10.0)]


def project(look: tuple[float, float], fov: float, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray,
                                                                                  np.ndarray]:
    """(x, y) pixel positions (x right, y down, continuous) and apparent V of every Hipparcos star."""
    from spacesim.seed.camera import look_orientation
    from spacesim.sky.catalog import load_catalog

    cat = load_catalog()
    a = look_orientation(look[0], look[1], 0.0).to_matrix()
    eye = cat.positions @ a.T
    w, h = size
    f = 1.0 / math.tan(math.radians(fov) / 2.0)
    front = -eye[:, 2] > 1e-9
    z = np.where(front, -eye[:, 2], 1.0)
    x = (f * (h / w) * eye[:, 0] / z + 1.0) * 0.5 * w
    y = (1.0 - f * eye[:, 1] / z) * 0.5 * h
    x[~front] = np.nan
    return x, y, np.asarray(cat.vmag, dtype=np.float64)


def isolated(x: np.ndarray, y: np.ndarray, v: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    from scipy.spatial import cKDTree

    w, h = size
    ok = np.isfinite(x) & (x > -GLARE_PX) & (x < w + GLARE_PX) & (y > -GLARE_PX) & (y < h + GLARE_PX)
    idx = np.flatnonzero(ok)
    pts = np.stack([x[idx], y[idx]], axis=1)
    tree = cKDTree(pts)
    keep = np.zeros(len(x), dtype=bool)
    inside = (x[idx] > EDGE_PX) & (x[idx] < w - EDGE_PX) & (y[idx] > EDGE_PX) & (y[idx] < h - EDGE_PX)
    near = tree.query_ball_point(pts, GLARE_PX)
    for k, i in enumerate(idx):
        if not inside[k]:
            continue
        good = True
        for j in near[k]:
            o = idx[j]
            if o == i:
                continue
            d = math.hypot(x[o] - x[i], y[o] - y[i])
            if (d < ISOLATION_PX and v[o] < v[i] + 3.0) or v[o] < min(3.0, v[i]):
                good = False
                break
        keep[i] = good
    return keep


def measure(img: np.ndarray, x: np.ndarray, y: np.ndarray, v: np.ndarray, keep: np.ndarray) -> list[dict]:
    from scipy import ndimage

    mx = img.max(axis=2).astype(np.int32)
    lit, _ = ndimage.label(mx > LIT)
    areas = np.bincount(lit.ravel())
    peaks, diams, mags = [], [], []
    for i in np.flatnonzero(keep):
        c, r = int(x[i]), int(y[i])
        win = mx[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3]
        peak = int(win.max())
        lab = lit[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3]
        labels = lab[lab > 0]
        diam = 0.0
        if labels.size:
            diam = 2.0 * math.sqrt(float(areas[np.bincount(labels).argmax()]) / math.pi)
        peaks.append(peak)
        diams.append(diam)
        mags.append(v[i])
    p, d, m = np.array(peaks), np.array(diams), np.array(mags)
    rows = []
    for lo, hi in BINS:
        sel = (m >= lo) & (m < hi)
        n = int(sel.sum())
        if n == 0:
            continue
        rows.append({"v": f"{lo:g}..{hi:g}", "n": n, "peak": float(np.median(p[sel])),
                     "lit_diameter_px": round(float(np.median(d[sel])), 1),
                     "visible": round(float(np.mean(p[sel] > LIT)), 3)})
    vis = m[p > LIT]
    sel = (m >= 6.5) & (m < 7.5)
    rows.append({"faintest_visible_v": round(float(vis.max()), 2) if vis.size else None,
                 "visible_6.5_7.5": round(float(np.mean(p[sel] > LIT)), 3) if sel.any() else None})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--look", default="83.8,1.0")
    ap.add_argument("--fov", type=float, default=40.0)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--image", default=None, help="measure this PNG instead of rendering one")
    ap.add_argument("--keep", default=None, help="also save the rendered PNG here")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("shot_args", nargs="*", help="extra options for spacesim shot (after --)")
    args = ap.parse_args(argv)
    w, h = (int(s) for s in args.size.lower().split("x"))
    ra, dec = (float(s) for s in args.look.split(","))
    from PIL import Image

    with tempfile.TemporaryDirectory() as tmp:
        png = Path(args.image) if args.image else Path(tmp) / "look.png"
        if not args.image:
            cmd = [sys.executable, "-m", "spacesim", "shot", str(png), "--no-galaxy", "--look", args.look,
                   "--fov", str(args.fov), "--size", args.size, "--stars", "hipparcos", *args.shot_args]
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            if args.keep:
                Path(args.keep).write_bytes(png.read_bytes())
        img = np.asarray(Image.open(png).convert("RGB"))
    x, y, v = project((ra, dec), args.fov, (w, h))
    rows = measure(img, x, y, v, isolated(x, y, v, (w, h)))
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"isolated Hipparcos stars, --look {args.look} --fov {args.fov:g} --size {args.size}"
          f" {' '.join(args.shot_args)}")
    print(f"{'V':>8} {'n':>5} {'peak':>6} {'lit px':>7} {'visible':>8}")
    for r in rows[:-1]:
        print(f"{r['v']:>8} {r['n']:>5} {r['peak']:>6.0f} {r['lit_diameter_px']:>7.1f} {r['visible']:>8.2f}")
    print(f"faintest visible V {rows[-1]['faintest_visible_v']}; V 6.5-7.5 visible: {rows[-1]['visible_6.5_7.5']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
