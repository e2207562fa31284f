#!/usr/bin/env python3
"""One small counted frame of each bench scene on the GPU (bench_gpu.py's frame settings at 96 x 54, one
sample, count_queries on), for running under compute-sanitizer on the device (bench/device_variants.sh,
SANITIZE=1): an illegal access in a kernel is then named with its source line instead of surfacing at the
next copy as "an illegal memory access was encountered".

    compute-sanitizer --print-limit 10 python3 bench/device_sanitize.py [JSON options]
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import bench_gpu  # noqa: E402
from rtsss import render  # noqa: E402

extra = json.loads(sys.argv[1]) if len(sys.argv) > 1 else {}
for name in ("head", "dragon"):
    scene = bench_gpu.scene_named(name)
    if scene is None:
        continue
    scene.width, scene.height = 96, 54
    for cfg in ("full", "realtime"):
        r = render(scene, spp=1, integrator="rtsss", seed=1, device="cuda", probe_samples=4, transmission_samples=1,
                   scattering_samples=4, count_queries=True, **bench_gpu.FRAME_CONFIGS[cfg], **extra)
        st = r.stats
        print(name, cfg, "ok", {k: st[k] for k in st if k.startswith("rays_")}, flush=True)
