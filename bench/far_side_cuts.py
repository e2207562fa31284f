#!/usr/bin/env python3
"""rtsss alone on the eight scenes of bench/method_vs_walk.py --meshes, against the walk's object means that
docs/validation.md §3 "5." measured (64 x 64, max_depth 4; the walk 64-100 batches of 64 spp, its standard
errors there), in --batches independent seeds: a quick way to see what a change to the method does to every
scene without rendering the walk again. docs/validation.md §3 "7." used it with bench/far_side_cuts.patch
(a diagnosis build: environment switches that drop or reweight classes of far-side probe hits, widen the
profile, or dump every lit far-side hit; apply it with `git apply bench/far_side_cuts.patch` to a scratch
worktree, never to a commit) to find where the front-lit head's red excess comes from.

    .venv/bin/python bench/far_side_cuts.py "head, front;head, back" [--batches 32] [--spp 64] [--seed S]
        [--options JSON]

Scene names are prefixes of method_vs_walk's, separated by ';' (default: all eight). The walk means hold for
the scene definitions of method_vs_walk.py and the walk as of commit 16180a6; change either and render the
walk again (bench/method_vs_walk.py --batches).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import method_vs_walk as mvw  # noqa: E402

# docs/validation.md §3 "5.": the walk's object means (R, G, B) and their standard error, % (the largest channel's)
WALK = {"sphere, front-lit": ([0.2123, 0.1456, 0.1171], 0.3), "shell, backlit": ([0.8767, 0.2471, 0.1101], 1.2),
        "head, front-lit": ([2.1386, 1.4448, 1.0845], 0.4), "head, backlit": ([0.7590, 0.5350, 0.4661], 0.6),
        "bunny, front-lit": ([2.2872, 1.7391, 1.2978], 0.8), "bunny, backlit": ([0.8783, 0.4477, 0.3421], 1.0),
        "dragon, front-lit": ([2.1418, 2.4872, 1.9687], 0.6), "dragon, backlit": ([0.8278, 1.0463, 0.8136], 0.8)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="?", default=";".join(WALK), help="';'-separated scene name prefixes")
    ap.add_argument("--batches", type=int, default=32)
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel of each batch")
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    ap.add_argument("--options", default="{}", help="JSON: extra rtsss options")
    a = ap.parse_args(argv)
    if a.batches < 2:
        ap.error(f"--batches {a.batches}: expected at least 2 (the standard error needs two batch means)")
    opts = dict(mvw.METHODS["rtsss"])
    opts.update(json.loads(a.options))
    avail = mvw.scenes(False, meshes=True)
    errs = []
    print(f"seed {a.seed}, {a.batches} batches of {a.spp} spp, options {opts}")
    print("| scene | rtsss error, % R / G / B | its standard error, % | the walk's, % | seconds |")
    print("|---|---|---|---|---|")
    for want in a.scenes.split(";"):
        names = [k for k in avail if k.startswith(want.strip())]
        if not names:
            ap.error(f"scene {want!r}: none of {', '.join(avail)} (the head, bunny and dragon need the shared assets)")
        name = names[0]
        t0 = time.time()
        _, _, bm, _ = mvw.batched(avail[name], "rtsss", a.spp * a.batches, a.batches, a.seed, opts)
        m = bm.mean(axis=0)
        se = bm.std(axis=0, ddof=1) / math.sqrt(a.batches) / m
        e = m / np.array(WALK[name][0]) - 1
        errs += list(np.abs(e))
        print(f"| {name} | " + " / ".join(f"{100 * x:+.1f}" for x in e) + " | " +
              " / ".join(f"{100 * x:.1f}" for x in se) + f" | {WALK[name][1]:.1f} | {time.time() - t0:.0f} |", flush=True)
    print(f"mean |error| {100 * np.mean(errs):.2f}%, largest {100 * np.max(errs):.2f}%")


if __name__ == "__main__":
    main()
