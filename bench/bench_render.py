"""Render time and peak memory of whole renders.

    .venv/bin/python bench/bench_render.py --scene default --width 512 --height 512 --spp 64
    .venv/bin/python bench/bench_render.py --scene head --spp 64

Peak memory is the process's maximum resident set size (Python, numpy and
the scene included), read from getrusage after the render.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import rtsss  # noqa: E402
from rtsss.default_scene import default_scene  # noqa: E402
from rtsss.rendering import render  # noqa: E402
from rtsss.scene import Scene  # noqa: E402

import asset_scenes  # noqa: E402


def load(name, width, height):
    if name == "default":
        s = default_scene()
    else:
        d = {"head": asset_scenes.head_scene, "dragon": asset_scenes.dragon_scene,
             "bunny": asset_scenes.bunny_scene}[name](width, height)
        if d is None:
            sys.exit(f"asset for scene '{name}' not found in {asset_scenes.ASSETS}")
        s = Scene.from_dict(d)
    s.width, s.height = width, height
    return s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="default", choices=["default", "head", "dragon", "bunny"])
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--height", type=int, default=512)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--integrator", default="rtsss")
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    t0 = time.perf_counter()
    scene = load(a.scene, a.width, a.height)
    t_load = time.perf_counter() - t0
    r = render(scene, spp=a.spp, integrator=a.integrator, threads=a.threads)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    samples = a.width * a.height * r.spp
    print(f"scene {a.scene}  {a.width}x{a.height}  {r.spp} spp  {a.integrator}  threads {a.threads or os.cpu_count()}  "
          f"load {t_load:.2f} s  render {r.seconds:.2f} s  {samples / r.seconds / 1e6:.3f} Msamples/s  "
          f"peak RSS {peak_mb:.0f} MiB  (rtsss {rtsss.__version__})")


if __name__ == "__main__":
    main()
