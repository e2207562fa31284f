"""Tracing throughput of the renderer's Embree tracer against a bare Embree
loop over the same rays (primary rays plus one diffuse bounce), in one run,
one thread, interleaved round by round.

    .venv/bin/python bench/bench_trace.py [--rays 1000000] [--rounds 5]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from rtsss import _core  # noqa: E402
from rtsss.default_scene import default_scene  # noqa: E402
from rtsss.rendering import check_options  # noqa: E402
from rtsss.scene import Scene  # noqa: E402

import asset_scenes  # noqa: E402


def run(name, scene, rays, rounds):
    d = _core.bench_trace(scene.to_core(), check_options("path", 1, 0, 0, {}), rays, rounds, 1)
    n = d["rays"]
    print(f"{name:8s} {d['triangles']:>8d} tris  {n:>9d} rays  "
          f"closest: tracer {n / d['tracer_seconds'] / 1e6:6.2f} Mrays/s, bare {n / d['bare_seconds'] / 1e6:6.2f} "
          f"Mrays/s, ratio {d['bare_seconds'] / d['tracer_seconds']:.3f}   "
          f"any-hit: ratio {d['bare_shadow_seconds'] / d['tracer_shadow_seconds']:.3f}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rays", type=int, default=1_000_000, help="primary rays (each adds one bounce if it hits)")
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    run("default", default_scene(), a.rays, a.rounds)
    for name, fn in (("head", asset_scenes.head_scene), ("dragon", asset_scenes.dragon_scene)):
        d = fn(env=False)
        if d is not None:
            run(name, Scene.from_dict(d), a.rays, a.rounds)


if __name__ == "__main__":
    main()
