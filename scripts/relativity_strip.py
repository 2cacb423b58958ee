"""The README's strip of the relativistic view: the sky ahead toward Orion from the Sun at β = 0, 0.5, 0.9 and
0.99 (``spacesim shot --velocity``, the velocity along the view), side by side, each captioned with its β.

    .venv/bin/python scripts/relativity_strip.py [--out docs/img/relativity-orion.png] [--size 480x300]

Every panel is one ``spacesim shot`` with the Milky Way (``--galaxy``), a 90° field and Orion's lines.
"""
from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

from PIL import Image, ImageDraw

from spacesim.app.cli import main as spacesim
from spacesim.core.paths import atomic_write
from spacesim.render.hud import _font

LOOK = (83.8, -1.2)  # Orion's belt (RA, Dec, degrees)
BETAS = (0.0, 0.5, 0.9, 0.99)


def _forward(ra_deg: float, dec_deg: float) -> tuple[float, float, float]:
    r, d = math.radians(ra_deg), math.radians(dec_deg)
    return (math.cos(d) * math.cos(r), math.cos(d) * math.sin(r), math.sin(d))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/img/relativity-orion.png")
    ap.add_argument("--size", default="480x300")
    args = ap.parse_args()
    fwd = _forward(*LOOK)
    panels = []
    with tempfile.TemporaryDirectory() as tmp:
        for beta in BETAS:
            out = Path(tmp) / f"b{beta}.png"
            v = ",".join(f"{beta * c:.12g}" for c in fwd)
            argv = ["shot", str(out), "--size", args.size, "--look", f"{LOOK[0]},{LOOK[1]}", "--fov", "90",
                    "--galaxy", "--lines", "Ori"]
            if beta:
                argv.append(f"--velocity={v}")
            if spacesim(argv) != 0:
                return 1
            with Image.open(out) as im:
                panels.append(im.convert("RGB"))
    w, h = panels[0].size
    strip = Image.new("RGB", (w * len(panels) + 4 * (len(panels) - 1), h), (40, 40, 40))
    font, _ = _font(max(14, h // 14))
    for k, (beta, im) in enumerate(zip(BETAS, panels, strict=True)):
        draw = ImageDraw.Draw(im)
        gamma = 1.0 / math.sqrt(1.0 - beta * beta)
        draw.text((10, 8), f"β = {beta:g}   γ = {gamma:.2f}", fill=(235, 235, 235), font=font)
        strip.paste(im, (k * (w + 4), 0))
    with atomic_write(args.out) as f:
        strip.save(f, format="PNG")
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
