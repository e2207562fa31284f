#!/usr/bin/env python3
"""One device diagnosis of the thirteenth session's change (bench/RESULTS.md): which switch breaks the wide
BVH's bit-identity with the binary one on the GPU (tests/test_cuda.py), and what each costs a frame.

    python3 bench/device_diag.py        (on the device, after bench/device_check.sh's build)
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from rtsss.default_scene import default_scene  # noqa: E402
from rtsss.rendering import render  # noqa: E402

s = default_scene()
s.width = s.height = 48
for opts in ({"interface": "dielectric"}, {"interface": "dielectric", "gap_detour": False},
             {"interface": "dielectric", "interface_spread": False}, {}, {"gap_detour": False}):
    a = render(s, spp=2, seed=6, integrator="rtsss", device="cuda", **opts)
    b = render(s, spp=2, seed=6, integrator="rtsss", device="cuda", bvh_layout="cwbvh", **opts)
    diff = [l for l in a.aovs if not np.array_equal(a.aovs[l], b.aovs[l])]
    print("layouts", json.dumps(opts), "identical" if not diff else f"differ in {diff}, "
          f"max |d color| {np.abs(a.color - b.color).max():.3g}, pixels {(a.color != b.color).any(-1).sum()}",
          flush=True)
for extra in ({}, {"gap_detour": False}, {"interface": "dielectric"}, {"interface": "dielectric", "gap_detour": False}):
    env = dict(os.environ, RTSSS_BENCH_OPTIONS=json.dumps(extra))
    out = subprocess.run([sys.executable, "bench/bench_gpu.py", "--frames-only"], env=env, capture_output=True,
                         text=True, timeout=150).stdout
    rows = [l for l in out.splitlines() if "frame_ms |" in l and "min" not in l]
    print("frames", json.dumps(extra), " ".join(r.split("|")[1].strip().replace("_frame_ms", "") + "=" +
                                               r.split("|")[2].strip() for r in rows), flush=True)
