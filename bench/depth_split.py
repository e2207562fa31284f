#!/usr/bin/env python3
"""Where a scene's error lives by path depth: rtsss and the walk rendered at several max_depth values, in
independent batches, on one of bench/method_vs_walk.py's scenes. Prints each depth's object mean with its
standard error (from the batch means), rtsss's error against the walk, and the increments between depths (the
light of those bounces) with theirs; --blocks N adds a map of the red error in N x N-pixel blocks at the first
depth and of the last increment's excess, as a share of the walk's total there.

    .venv/bin/python bench/depth_split.py "head, front-lit" [--depths 0,1,4] [--batches 32] [--walk-batches 48]
        [--spp 64] [--seed S] [--options JSON] [--blocks 8]

With bench/far_side_cuts.patch applied to a scratch worktree (never to a commit), RTSSS_EXP_FAR=0 drops the
far-side probe hits: docs/validation.md §3 "8." split the front-lit head's red that way.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import method_vs_walk as mvw  # noqa: E402


def batches(core, integrator, depth, n, spp, seed, opts):
    """n renders of spp each at max_depth `depth`, seeds seed, seed + 1, ...: the images and the object mask
    (method_vs_walk.batched's)."""
    imgs, mask, _, _ = mvw.batched(core, integrator, spp * n, n, seed, opts, max_depth=depth)
    return imgs.astype(np.float64), mask


def mean_se(imgs, mask):
    bm = imgs[:, mask].mean(axis=1)
    return bm.mean(axis=0), bm.std(axis=0, ddof=1) / math.sqrt(len(bm))


def fmt(v, d=4):
    return " / ".join(f"{x:.{d}f}" for x in v)


def block_map(title, num, den, cnt, b):
    print(f"{title} (rows from the top; '.' where the object covers under half a block)")
    for i in range(num.shape[0]):
        print("  " + " ".join(f"{100 * num[i, j] / den[i, j]:+6.1f}" if cnt[i, j] >= b * b / 2 else "     ."
                              for j in range(num.shape[1])))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", help="a prefix of one of bench/method_vs_walk.py's scene names")
    ap.add_argument("--depths", default="0,1,4", help="comma-separated max_depth values, increasing")
    ap.add_argument("--batches", type=int, default=32, help="rtsss's batches per depth")
    ap.add_argument("--walk-batches", type=int, default=48, help="the walk's batches per depth")
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel of each batch")
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    ap.add_argument("--options", default="{}", help="JSON: extra rtsss options")
    ap.add_argument("--blocks", type=int, default=0, help="block size in pixels for the red error maps (0: none)")
    a = ap.parse_args(argv)
    try:
        depths = [int(x) for x in a.depths.split(",")]
    except ValueError:
        ap.error(f"--depths {a.depths!r}: expected comma-separated integers such as 0,1,4")
    if any(d < 0 for d in depths) or depths != sorted(set(depths)):
        ap.error(f"--depths {a.depths!r}: expected distinct max_depth values of at least 0, increasing")
    if a.batches < 2 or a.walk_batches < 2:
        ap.error(f"--batches {a.batches} / --walk-batches {a.walk_batches}: expected at least 2 each")
    extra = mvw.json_options(ap, "--options", a.options)
    avail = mvw.scenes(False, meshes=True)
    names = [k for k in avail if k.startswith(a.scene.strip())]
    if not names:
        ap.error(f"scene {a.scene!r}: none of {', '.join(avail)} (the head, bunny and dragon need the shared assets)")
    core = avail[names[0]]
    opts = dict(mvw.METHODS["rtsss"], **extra)
    print(f"{names[0]}: seed {a.seed}, rtsss {a.batches} and the walk {a.walk_batches} batches of {a.spp} spp, "
          f"rtsss options {opts}")
    print("| max_depth | walk, R / G / B | rtsss | rtsss error, % | its standard error, % |")
    print("|---|---|---|---|---|")
    res = {}
    for k, d in enumerate(depths):
        w, mask = batches(core, "randomwalk", d, a.walk_batches, a.spp, a.seed + 1000 * k, mvw.WALK)
        m, _ = batches(core, "rtsss", d, a.batches, a.spp, a.seed + 1000 * k + 500, opts)
        res[d] = (w, m)
        (wm, ws), (mm, ms) = mean_se(w, mask), mean_se(m, mask)
        se = (mm / wm) * np.sqrt((ws / wm) ** 2 + (ms / mm) ** 2)
        print(f"| {d} | {fmt(wm)} | {fmt(mm)} | " + " / ".join(f"{100 * x:+.1f}" for x in mm / wm - 1) +
              " | " + " / ".join(f"{100 * x:.1f}" for x in se) + " |", flush=True)
    total = mean_se(res[depths[-1]][0], mask)[0]
    print("\n| bounces | walk's light, R / G / B | rtsss's | rtsss - walk, % of the walk's total | standard error |")
    print("|---|---|---|---|---|")
    for lo, hi in zip(depths[:-1], depths[1:]):
        # independent seeds per depth: the increments' errors add in quadrature
        (w0, ws0), (w1, ws1) = mean_se(res[lo][0], mask), mean_se(res[hi][0], mask)
        (m0, ms0), (m1, ms1) = mean_se(res[lo][1], mask), mean_se(res[hi][1], mask)
        dw, dm = w1 - w0, m1 - m0
        se = np.sqrt(ws0 ** 2 + ws1 ** 2 + ms0 ** 2 + ms1 ** 2) / total
        print(f"| {lo + 1}-{hi} | {fmt(dw)} | {fmt(dm)} | " + " / ".join(f"{100 * x:+.1f}" for x in (dm - dw) / total)
              + " | " + " / ".join(f"{100 * x:.1f}" for x in se) + " |")
    if a.blocks > 0:
        b = a.blocks
        H, W = mask.shape
        if H % b or W % b:
            ap.error(f"--blocks {b}: the image ({W} x {H}) is not a whole number of blocks")

        def blk(img):
            return (img * mask[..., None]).reshape(H // b, b, W // b, b, -1).sum(axis=(1, 3))[..., 0]

        cnt = mask.reshape(H // b, b, W // b, b).sum(axis=(1, 3))
        w0, m0 = blk(res[depths[0]][0].mean(0)), blk(res[depths[0]][1].mean(0))
        block_map(f"\nred, rtsss - walk at max_depth {depths[0]}, % of the walk there", m0 - w0, w0, cnt, b)
        if len(depths) > 1:
            lo, hi = depths[-2], depths[-1]
            dw = blk(res[hi][0].mean(0)) - blk(res[lo][0].mean(0))
            dm = blk(res[hi][1].mean(0)) - blk(res[lo][1].mean(0))
            block_map(f"red, bounces {lo + 1}-{hi}: rtsss - walk, % of the walk's total there", dm - dw,
                      blk(res[hi][0].mean(0)), cnt, b)


if __name__ == "__main__":
    main()
