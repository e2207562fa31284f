"""Accuracy of screen-space diffusion (issue 13): diffusion_lookup trace, screen and hybrid against each
other and against the random walk, on the head, the dragon and the default scene, split by where the
screen fails (silhouettes, occluded folds, thin parts).

    python bench/screen_space.py [--size 256] [--spp 64] [--seeds 4] [--scenes head,dragon,default]

For every scene and lookup: the image mean per channel relative to `trace` (the same method with probe
rays, so only the lookup differs) and to `randomwalk` (the physical medium, so the method's own error is
in it too), each with its standard error from the spread over the seeds; the same over the silhouette
pixels alone; and the share of disk samples the screen rejected. Tables in docs/validation.md
("Screen-space diffusion"); the exact command and its output in bench/RESULTS.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rtsss  # noqa: E402
from rtsss.default_scene import default_scene  # noqa: E402
from rtsss.scene import Scene  # noqa: E402

LOOKUPS = ("trace", "screen", "hybrid")


def scene_named(name: str, size: int):
    if name == "default":
        s = default_scene()
        s.width = s.height = size
        return s
    import asset_scenes
    d = getattr(asset_scenes, f"{name}_scene")(size, size)
    return None if d is None else Scene.from_dict(d)


def silhouette_mask(depth: np.ndarray) -> np.ndarray:
    """Pixels of the object within 2 pixels of a depth jump of more than 5 % or of the background."""
    d = depth[..., 0]
    hit = d > 0
    pad = np.pad(d, 2, mode="edge")
    jump = np.zeros_like(hit)
    for dy in range(-2, 3):
        for dx in range(-2, 3):
            n = pad[2 + dy:2 + dy + d.shape[0], 2 + dx:2 + dx + d.shape[1]]
            jump |= (n <= 0) | (np.abs(n - d) > 0.05 * np.maximum(d, 1e-9))
    return hit & jump


def means(scene, spp: int, seeds: int, mask_of=None, **opts):
    """Per seed: the image mean per channel, over all pixels and over the mask (given or computed)."""
    whole, masked, frac, mask = [], [], [], mask_of
    t0 = time.perf_counter()
    for s in range(seeds):
        r = rtsss.render(scene, spp=spp, seed=1000 + s, **opts)
        if mask is None:
            mask = silhouette_mask(r.aovs["depth"])
        whole.append(r.color.reshape(-1, 3).mean(0))
        masked.append(r.color[mask].mean(0))
        frac.append(r.stats.get("screen_fallback_fraction", 0.0))
    return np.array(whole), np.array(masked), float(np.mean(frac)), mask, time.perf_counter() - t0


def ratio(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """mean(a) / mean(b) - 1 per channel, and its standard error (first order, independent seeds)."""
    ma, mb = a.mean(0), b.mean(0)
    ea, eb = a.std(0, ddof=1) / np.sqrt(len(a)), b.std(0, ddof=1) / np.sqrt(len(b))
    r = ma / mb
    return r - 1.0, r * np.sqrt((ea / ma) ** 2 + (eb / mb) ** 2)


def fmt(d: np.ndarray, e: np.ndarray) -> str:
    return " ".join(f"{100 * x:+.1f}±{100 * y:.1f}" for x, y in zip(d, e))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--scenes", default="head,dragon,default")
    ap.add_argument("--opts", default="{}", help="JSON: more render options for every lookup (e.g. the "
                                                  "real-time settings)")
    args = ap.parse_args(argv)
    import json
    extra = json.loads(args.opts)
    print(f"# {args.size}x{args.size}, {args.spp} spp x {args.seeds} seeds, options {extra or 'defaults'}")
    print("| scene | lookup | vs trace (R G B, %) | vs randomwalk (R G B, %) | silhouettes vs trace (%) | "
          "rejected | seconds |")
    print("|---|---|---|---|---|---|---|")
    for name in args.scenes.split(","):
        scene = scene_named(name, args.size)
        if scene is None:
            print(f"| {name} | (asset absent) | | | | | |")
            continue
        walk, walk_m, _, mask, tw = means(scene, args.spp, args.seeds, integrator="randomwalk",
                                          **{k: v for k, v in extra.items() if k in ("max_depth", "sss_indirect")})
        res = {}
        for lk in LOOKUPS:
            res[lk] = means(scene, args.spp, args.seeds, mask, integrator="rtsss", diffusion_lookup=lk, **extra)
        for lk in LOOKUPS:
            whole, masked, frac, _, sec = res[lk]
            vt = fmt(*ratio(whole, res["trace"][0])) if lk != "trace" else "0"
            vs = fmt(*ratio(masked, res["trace"][1])) if lk != "trace" else "0"
            print(f"| {name} | {lk} | {vt} | {fmt(*ratio(whole, walk))} | {vs} | "
                  f"{100 * frac:.1f}% | {sec:.1f} |")
        print(f"| {name} | (randomwalk) | | | | | {tw:.1f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
