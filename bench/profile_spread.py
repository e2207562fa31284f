#!/usr/bin/env python3
"""How far rtsss's profile carries light, against the certified random walk: the glow a flat slab sends
into a wall's shadow over its lit half's radiance (bench/edge_scenes.py; direct light only), for rtsss's
`dielectric` with and without the interface's spread (interface_spread) and the walk's `rough_dielectric`,
over several materials. docs/validation.md §3 quotes the table.

    .venv/bin/python bench/profile_spread.py [--walk-spp N] [--spp N] [--seed S]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from edge_scenes import edge_scene, strips  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from render_util import run  # noqa: E402

MATERIALS = [  # (transmission_color, g, ior, roughness)
    ((0.8, 0.5, 0.35), 0.0, 1.4, 0.4),
    ((0.85, 0.55, 0.45), 0.0, 1.4, 0.45),   # the head's skin
    ((0.55, 0.85, 0.6), 0.2, 1.5, 0.25),    # the dragon's jade
    ((0.9, 0.7, 0.3), 0.6, 1.3, 0.3),
    ((0.6, 0.6, 0.6), -0.3, 1.6, 0.5),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--walk-spp", type=int, default=4096)
    ap.add_argument("--spp", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    a = ap.parse_args(argv)
    t0 = time.time()
    print("| colour, g, ior, roughness | walk glow, R / G / B (noise %) | rtsss, % off R / G / B | "
          "rtsss without the spread, % off |\n|---|---|---|---|")
    for tc, g, ior, rough in MATERIALS:
        core = edge_scene(tc, g, ior, rough)
        ws = []
        for k in range(2):
            s, lit = strips(run(core, "randomwalk", a.walk_spp // 2, seed=a.seed + k, max_depth=0,
                                interface="rough_dielectric").color)
            ws.append(s / lit)
        walk, noise = np.mean(ws, axis=0), np.abs(ws[0] - ws[1]) / 2
        cols = []
        for spread in (True, False):
            s, lit = strips(run(core, "rtsss", a.spp, seed=a.seed + 2, max_depth=0, interface="dielectric",
                                interface_spread=spread).color)
            cols.append(" / ".join(f"{100 * e:+.0f}" for e in (s / lit) / walk - 1))
        print(f"| {tc}, {g}, {ior}, {rough} | " + " / ".join(f"{x:.4f}" for x in walk) + " ("
              + " / ".join(f"{100 * x:.0f}" for x in noise / walk) + f") | {cols[0]} | {cols[1]} |", flush=True)
    print(f"\n{time.time() - t0:.0f} s; walk {a.walk_spp} spp in two halves, rtsss {a.spp} spp, seed {a.seed}")


if __name__ == "__main__":
    sys.exit(main())
