#!/usr/bin/env python3
"""Build ``assets/tass17.tsv``: the TASS 1.7 theory's series of Saturn's seven major moons, one row a term.

The theory (Vienne & Duriez 1995, A&A 297, 588; Duriez & Vienne 1997, A&A 324, 366) is distributed by IMCCE
(``ftp.imcce.fr/pub/ephem/satel/tass17``) as Fortran with one data file of series, each series closed by a
9999 line and its critical terms by a 9998 line. This script reads that file cut into one file per series,
``S<moon>_<element>.dat`` (moon 1…8: Mimas … Titan, Hyperion, Iapetus; element 1…4: n, λ, z, ζ), as D.
Harper's java-tass17 carries it (``src/main/resources/tass17``): a header ``moon element terms critical``,
for λ a line ``0 λ0 rate``, then ``index amplitude phase frequency k1 … k8``. The numbers are copied as
they are; Hyperion (moon 7) is left out, and so is its column of multipliers (no term of the others uses it).

Run: ``python scripts/make_tass17_table.py DIR`` (``DIR`` holding the 28 files of moons 1–6 and 8).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from spacesim.core.paths import atomic_write  # noqa: E402

MOONS = {1: "Mimas", 2: "Enceladus", 3: "Tethys", 4: "Dione", 5: "Rhea", 6: "Titan", 8: "Iapetus"}
SERIES = {1: "n", 2: "lambda", 3: "z", 4: "zeta"}
HEADER = """\
# The TASS 1.7 theory of Saturn's major satellites (Vienne & Duriez 1995, A&A 297, 588; Duriez & Vienne
# 1997, A&A 324, 366), the periodic series of seven satellites' elements (Hyperion left out), read by
# spacesim.solar.tass17. Transcribed from the theory's Fortran data as IMCCE distributes it
# (ftp.imcce.fr/pub/ephem/satel/tass17), in the split of that file that java-tass17 (D. Harper) carries;
# numbers unchanged (D exponents written E). Origin and terms of use: assets/SKY_SOURCES.md.
# Columns: moon; series (n: the relative correction of the mean motion, sum of A cos; lambda: the mean
# longitude, sum of A sin; z = e exp(i varpi) and zeta = sin(i/2) exp(i Omega), sum of A exp(i arg));
# kind (secular: lambda0 in amplitude and its rate in frequency; critical: a long-period term of lambda,
# also an argument of the other terms; term: any other); amplitude; phase (rad); frequency (rad per Julian
# year of 365.25 days from JD 2444240.0, TT); the multipliers of the seven critical longitudes (Mimas …
# Titan, Iapetus) added to the argument. Each series' rows keep the distribution's order.
moon\tseries\tkind\tamplitude\tphase\tfrequency\tk_mimas\tk_enceladus\tk_tethys\tk_dione\tk_rhea\tk_titan\tk_iapetus
"""


def rows(source: Path) -> list[str]:
    out = []
    for s, moon in MOONS.items():
        for e, series in SERIES.items():
            path = source / f"S{s:02d}_{e:02d}.dat"
            lines = path.read_text().splitlines()
            head = [int(w) for w in lines[0].split()]
            if head[:2] != [s, e]:
                raise SystemExit(f"{path}: header {lines[0]!r} is not moon {s}, element {e}")
            n_terms, n_critical = head[2], head[3]
            body = lines[1:]
            if e == 2:
                _, lambda0, rate = body[0].split()
                out.append("\t".join([moon, series, "secular", lambda0, "0.0", rate] + ["0"] * 7))
                body = body[1:]
            if len(body) != n_terms:
                raise SystemExit(f"{path}: {len(body)} terms, the header says {n_terms}")
            for i, line in enumerate(body):
                w = line.split()
                k = w[4:12]
                if len(w) != 12 or k[6] != "0":
                    raise SystemExit(f"{path}: unexpected term {line!r}")
                kind = "critical" if e == 2 and i < n_critical else "term"
                out.append("\t".join([moon, series, kind, w[1], w[2], w[3], *k[:6], k[7]]))
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("source", type=Path, help="the directory of the S<moon>_<element>.dat files")
    p.add_argument("--out", type=Path, default=ROOT / "assets" / "tass17.tsv")
    args = p.parse_args()
    table = rows(args.source)
    with atomic_write(args.out, "w") as f:
        f.write(HEADER + "\n".join(table) + "\n")
    print(f"{args.out}: {len(table)} rows")


if __name__ == "__main__":
    main()
