"""Plot frame time against star count (log x) from a ``spacesim bench --json`` report.

    python -m spacesim bench --json > benchmarks/bench-default.json
    python benchmarks/plot_frame_time.py benchmarks/bench-default.json docs/img/frame_time.png
"""
from __future__ import annotations

import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main(src: str, out: str) -> None:
    with open(src, encoding="utf-8") as f:
        report = json.load(f)
    rows = report["frames"]
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    for key, label, style in (("frame_ms", "spacesim (culled), bench loop", "o-"),
                              ("frame_culled_static_ms", "spacesim culled, start pose", "x-"),
                              ("frame_full_ms", "spacesim culling off, start pose", "o:"),
                              ("psf_ms", "floor: psf", "s--"), ("bare_ms", "floor: bare", "^:")):
        pts = [(r["n"], r[key]["median"]) for r in rows if r.get(key)]  # the floors skip 10M
        if pts:
            ax.plot(*zip(*pts, strict=True), style, label=label)
    for r in rows:
        if r.get("vs_psf") is not None:
            ax.annotate(f"{r['vs_psf']:.2f}× psf", (r["n"], r["frame_ms"]["median"]), textcoords="offset points",
                        xytext=(4, 6), fontsize=8)
    ax.set_xscale("log")
    ax.set_xlim(600, 3e7)
    ax.set_yscale("log")
    ax.set_xlabel("stars (1k, 10k, Hipparcos 117,956, 1M and 10M sky fields)")
    ax.set_ylabel("frame time, median (ms)")
    w, h = report["size"]
    ax.set_title(f"Frame time at {w}×{h} — {report['renderer']}", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
