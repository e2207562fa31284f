"""Our BVH builder against Embree's (rtcBuildBVH), each in both node layouts
(bvh_layout: the binary `bvh2`, the eight-wide quantized `cwbvh`): tree
statistics, the surface-area expectations of node visits and triangle tests
per ray, build time, agreement of the hits with Embree's own tracer, and the
CPU time of a real-time render of the head that traverses each tree
(tracer="bvh"). On a GPU machine, time the frames with
RTSSS_BVH_BUILDER=embree or RTSSS_BVH_LAYOUT=cwbvh python bench/bench_gpu.py --frames-and-rays.

    python bench/bvh_builders.py
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import asset_scenes  # noqa: E402

from rtsss import Scene, _core, render  # noqa: E402
from rtsss.default_scene import default_scene  # noqa: E402
from rtsss.rendering import check_options  # noqa: E402

BUILDERS = ("sah", "embree")
LAYOUTS = ("bvh2", "cwbvh")
BOXES_PER_NODE = {"bvh2": 2, "cwbvh": 8}


def main():
    scenes = [("default", default_scene())]
    for name in ("head", "dragon"):
        d = getattr(asset_scenes, f"{name}_scene")(env=False)
        if d is not None:
            scenes.append((name, Scene.from_dict(d)))
    print("| scene | builder | layout | nodes | triangle references | depth | MB | node visits | box tests "
          "| triangle tests | build (ms) | hits = Embree's |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, s in scenes:
        core = s.to_core()
        for b in BUILDERS:
            for layout in LAYOUTS:
                opts = check_options("path", 1, 0, 0, {"bvh_builder": b, "bvh_layout": layout})
                i = _core.bvh_info(core, opts)
                a = _core.compare_tracers(core, opts, 100_000, 3)
                agree = (a["same_triangle"] + a["same_distance"]) / a["rays"]
                boxes = BOXES_PER_NODE[layout] * i["node_visits"]
                print(f"| {name} | {b} | {layout} | {i['inner_nodes']:,} | {i['references']:,} | {i['depth']} "
                      f"| {i['bytes'] / 1e6:.2f} | {i['node_visits']:.2f} | {boxes:.1f} | {i['triangle_tests']:.2f} "
                      f"| {i['build_ms']:.1f} | {agree:.5f} |")
    head = asset_scenes.head_scene(env=True)
    if head is not None:
        s = Scene.from_dict(head)
        s.width, s.height = 240, 135
        for rep in range(2):
            for b in BUILDERS:
                for layout in LAYOUTS:
                    r = render(s, spp=4, integrator="rtsss", seed=1, tracer="bvh", bvh_builder=b, bvh_layout=layout,
                               threads=1, probe_samples=4, transmission_samples=1, scattering_samples=4, max_depth=1,
                               sss_indirect=False)
                    print(f"head 240x135x4 real-time settings, one thread, tracer=bvh, builder {b}, layout {layout}: "
                          f"{r.seconds:.3f} s")


if __name__ == "__main__":
    main()
