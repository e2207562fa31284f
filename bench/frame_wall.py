"""A viewer's frame on the GPU, split: a Session at the real-time settings calling frame(layers=["color"]),
one pass a call, with the kernels' time (the core's event timer), the core's whole call (kernels, the film's
download and averaging, the copy into numpy; of it the download's own time, where the build reports it) and the
Python call around it. Run it once per build to compare
builds (PYTHONPATH picks the build); bench/RESULTS.md keeps the results.

    python bench/frame_wall.py [--size 1920x1080] [--scenes head,dragon] [--frames 24] [--lookup screen]

Needs a CUDA build and the meshes of bench/asset_scenes.py.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import asset_scenes  # noqa: E402
import rtsss  # noqa: E402
from rtsss.cli import PRESETS  # noqa: E402
from rtsss.scene import Scene  # noqa: E402


def one_scene(name, w, h, frames, lookup):
    d = getattr(asset_scenes, f"{name}_scene")(w, h)
    if d is None:
        return None
    opts = dict(PRESETS["realtime"], device="cuda", diffusion_lookup=lookup)
    viewer = rtsss.Session(Scene.from_dict(d), seed=1, **opts)
    kernel, core, call, download = [], [], [], []
    for _ in range(frames + 1):  # the first frame (the film's allocation) is not counted
        t0 = time.perf_counter()
        out = viewer._core.accumulate(None, 1, ["color"])
        t1 = time.perf_counter()
        r = viewer.frame(layers=["color"])
        t2 = time.perf_counter()
        kernel.append(r.stats["first_frame_ms"])
        download.append(r.stats.get("download_ms", float("nan")))  # (not in builds before it)
        core.append(1e3 * (t1 - t0))
        call.append(1e3 * (t2 - t1))
        assert out["color"].shape == (h, w, 3)
    med = lambda v: float(np.median(v[1:]))  # noqa: E731
    return med(kernel), med(core), med(call), med(download)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--scenes", default="head,dragon")
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--lookup", default=PRESETS["realtime"]["diffusion_lookup"], choices=("trace", "screen", "hybrid"),
                    help="the profile's lookup (default: the real-time settings', screen)")
    args = ap.parse_args(argv)
    w, h = map(int, args.size.split("x"))
    print(f"| scene ({args.size}, {args.lookup}) | kernels ms | core call ms | of it the download ms | Session.frame ms |"
          "\n|---|---|---|---|---|")
    for name in args.scenes.split(","):
        got = one_scene(name, w, h, args.frames, args.lookup)
        if got is None:
            print(f"| {name} | (no mesh) | | | |")
            continue
        print(f"| {name} | {got[0]:.2f} | {got[1]:.2f} | {got[3]:.2f} | {got[2]:.2f} |", flush=True)


if __name__ == "__main__":
    main()
