#!/usr/bin/env python3
"""Thick slabs seen at a slant against adding-doubling at oblique incidence (rtsss.exact.slab's mu0): by
reciprocity a camera at cosine mu under a uniform sky sees UR1(mu). The walk (index matched, or behind a smooth
interface) and rtsss (its `dielectric`, roughness 0) per view cosine, with standard errors from the 64 pixels.
docs/validation.md §1 quotes it; tests/test_exact_oblique.py checks two cosines of it in CI.

    .venv/bin/python bench/oblique_slabs.py [--spp 1024] [--mu 1,0.7,0.5,0.342,0.25,0.2] [--seed S]
        [--transmission 1,2,5]

--transmission B,...: slabs of those optical thicknesses seen from below instead (UT1(mu) by reciprocity; ior 1.4
with g 0 and ior 1.5 with g 0.2).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from render_util import run  # noqa: E402
from rough_colour import tilted, tilted_below  # noqa: E402
from slab_scenes import albedo, slab_scene  # noqa: E402

from rtsss import exact  # noqa: E402

# (ior, g, the walk's interface, rtsss's interface or None: its diffuse boundary is Lambertian, the
# index-matched half-space is not)
CASES = [(1.0, 0.0, "index_matched", None), (1.4, 0.0, "smooth_dielectric", "dielectric"),
         (1.5, 0.2, "smooth_dielectric", "dielectric")]


def view(core, mu, integrator, spp, seed, interface, b=None):
    c = tilted(core, mu) if b is None else tilted_below(core, b, mu)
    r = run(c, integrator, spp, seed=seed, threads=0, max_depth=64, interface=interface,
            specular=integrator == "rtsss")
    px = r.color.reshape(-1, 3).astype(np.float64)
    return px.mean(axis=0), px.std(axis=0, ddof=1) / math.sqrt(len(px))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spp", type=int, default=1024)
    ap.add_argument("--mu", default="1,0.7,0.5,0.342,0.25,0.2", help="comma-separated view cosines in (0, 1]")
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    ap.add_argument("--transmission", default="", help="comma-separated optical thicknesses: UT1 from below")
    a = ap.parse_args(argv)
    try:
        mus = [float(x) for x in a.mu.split(",")]
    except ValueError:
        ap.error(f"--mu {a.mu!r}: expected comma-separated numbers")
    if not all(0 < m <= 1 for m in mus):
        ap.error(f"--mu {a.mu!r}: every cosine must be in (0, 1]")
    try:
        thick = [float(x) for x in a.transmission.split(",")] if a.transmission else []
    except ValueError:
        ap.error(f"--transmission {a.transmission!r}: expected comma-separated optical thicknesses")
    if not all(0 < b < math.inf for b in thick):
        ap.error(f"--transmission {a.transmission!r}: every thickness must be finite and > 0")
    what = "UT1 from below" if thick else "UR1, thick slab"
    print(f"seed {a.seed}, {a.spp} spp, 8 x 8 pixels, colour 0.8 / 0.5 / 0.35, {what}")
    print("| ior | g | b | mu | exact, R / G / B | walk - exact, % (z) | rtsss - exact, % (z) |\n|---|---|---|---|---|---|---|")
    seed = a.seed
    cases = [(n, g, w, m, b) for n, g, w, m in CASES[1:] for b in thick] if thick else \
        [(n, g, w, m, None) for n, g, w, m in CASES]
    for n, g, walk_if, method_if, b in cases:
        core = slab_scene(math.inf if b is None else b, g, n, "R" if b is None else "T", roughness=0.0)
        al = albedo(g, n)
        for mu in mus:
            want = np.array([(lambda r: r.UR1 if b is None else r.UT1)(
                exact.slab(x, g, math.inf if b is None else b, n, quad_pts=24, mu0=mu)) for x in al])
            cols = []
            for integ, iface in (("randomwalk", walk_if), ("rtsss", method_if)):
                if iface is None:
                    cols.append("")
                    continue
                m, se = view(core, mu, integ, a.spp, seed, iface, b)
                seed += 1
                cols.append(" / ".join(f"{100 * (x / w - 1):+.2f} ({(x - w) / s:+.1f})" for x, w, s in zip(m, want, se)))
            bs = "inf" if b is None else f"{b:g}"
            print(f"| {n:g} | {g:g} | {bs} | {mu:g} | {' / '.join(f'{w:.4f}' for w in want)} | {cols[0]} | {cols[1]} |",
                  flush=True)


if __name__ == "__main__":
    main()
