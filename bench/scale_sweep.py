#!/usr/bin/env python3
"""A mesh scene's error against the size of its medium: rtsss against the walk (method_vs_walk.py's boundaries)
on one of method_vs_walk.py's mesh scenes with every subsurface material's `scale` (so every mean free path, and
the diffusion length) multiplied by each factor, the geometry and the lights kept. Prints each factor's object
means and rtsss's error with its standard error (from the batch means). docs/validation.md §3 "9." measured the
front-lit head and dragon this way: the error is a size effect, small parts against the diffusion length.

    .venv/bin/python bench/scale_sweep.py "head, front-lit" [--factors 0.25,0.5,1,2,4] [--depth 0] [--batches 16]
        [--walk-batches 24] [--spp 64] [--seed S] [--device cuda] [--options '{"gap_detour": false}']

--options: extra rtsss options (the walk's are kept); --device: both integrators' device (cuda: the GPU).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import method_vs_walk as mvw  # noqa: E402

from rtsss.scene import Scene  # noqa: E402

NAMES = ("head, front-lit", "head, backlit", "bunny, front-lit", "bunny, backlit", "dragon, front-lit",
         "dragon, backlit")


def scaled(d, factor):
    """The scene dict d with every subsurface material's scale times factor."""
    d = dict(d, materials={k: (dict(m, scale=m["scale"] * factor) if m.get("type") == "subsurface" else m)
                           for k, m in d["materials"].items()})
    return d


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", choices=NAMES)
    ap.add_argument("--factors", default="0.25,0.5,1,2,4", help="comma-separated factors on every scale")
    ap.add_argument("--depth", type=int, default=0, help="max_depth (0: direct light)")
    ap.add_argument("--batches", type=int, default=16, help="rtsss's batches")
    ap.add_argument("--walk-batches", type=int, default=24, help="the walk's batches")
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel of each batch")
    ap.add_argument("--pixels", type=int, default=64)
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    ap.add_argument("--device", choices=("cpu", "cuda"), default="cpu")
    ap.add_argument("--options", default="{}", help="a JSON object of extra rtsss options")
    args = ap.parse_args(argv)
    extra = mvw.json_options(ap, "--options", args.options)
    for k, flag in (("device", "--device"), ("max_depth", "--depth")):
        if k in extra:
            ap.error(f"--options {args.options!r}: {k} has its own flag ({flag})")
    try:
        factors = [float(x) for x in args.factors.split(",")]
    except ValueError:
        ap.error(f"--factors {args.factors!r}: expected comma-separated numbers")
    if not all(f > 0 for f in factors):
        ap.error(f"--factors {args.factors!r}: every factor must be > 0")
    base = mvw.mesh_scene_dict(args.scene, args.pixels)
    if base is None:
        sys.exit(f"{args.scene}: its mesh is not in ../shared/assets (or $RTSSS_ASSETS)")
    print(f"{args.scene}: max_depth {args.depth}, seed {args.seed} (the walk) and {args.seed + 1000} (rtsss), "
          f"rtsss {args.batches} and the walk {args.walk_batches} batches of {args.spp} spp, {args.pixels} px, "
          f"{args.device}" + (f", rtsss options {extra}" if extra else ""))
    walk_opts = dict(mvw.WALK, device=args.device)
    rtsss_opts = dict(mvw.METHODS["rtsss"], device=args.device, **extra)
    print("| scale factor | walk, R / G / B | rtsss | rtsss error, % | its standard error, % |\n|---|---|---|---|---|")
    for f in factors:
        core = Scene.from_dict(scaled(base, f)).to_core()
        _, _, bw, _ = mvw.batched(core, "randomwalk", args.spp * args.walk_batches, args.walk_batches, args.seed,
                                  walk_opts, max_depth=args.depth)
        _, _, br, _ = mvw.batched(core, "rtsss", args.spp * args.batches, args.batches, args.seed + 1000,
                                  rtsss_opts, max_depth=args.depth)
        err, se = 100 * (br.mean(0) / bw.mean(0) - 1), 100 * mvw.ratio_se(br, bw)
        fmt = lambda v, n: " / ".join(f"{x:+.{n}f}" if n == 1 else f"{x:.{n}f}" for x in v)  # noqa: E731
        print(f"| {f:g} | {fmt(bw.mean(0), 4)} | {fmt(br.mean(0), 4)} | {fmt(err, 1)} | "
              f"{' / '.join(f'{x:.1f}' for x in se)} |", flush=True)


if __name__ == "__main__":
    main()
