"""CPU time of rtsss on the Lee Perry-Smith head (64 x 64, 64 spp, max_depth 4, `dielectric`, one thread,
process CPU time), front-lit and backlit as bench/method_vs_walk.py renders them, for A/B comparisons of builds
on the development machine; options from $AB_OPTS (JSON). Run the builds in turn, several rounds
(bench/RESULTS.md, the sixteenth and seventeenth sessions):

    PYTHONPATH=/tmp/site-of-other-build .venv/bin/python bench/cpu_ab_head.py
    AB_OPTS='{"thin_slab_incidence": false}' .venv/bin/python bench/cpu_ab_head.py

Needs the shared assets ($RTSSS_ASSETS or ../shared/assets)."""

import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import asset_scenes  # noqa: E402
from render_util import CoreScene  # noqa: E402

from rtsss.rendering import render  # noqa: E402
from rtsss.scene import Scene  # noqa: E402

opts = json.loads(os.environ.get("AB_OPTS", "{}"))
out = []
for back in (False, True):
    d = asset_scenes.head_scene(64, 64, env=False)
    if d is None:
        sys.exit("the head mesh (lps_head.obj) is not in the shared assets")
    if not back:  # the sphere light by the camera, as method_vs_walk's front-lit head
        d["lights"][0]["center"] = [0.35, 0.2, 0.45]
    t0 = time.process_time()
    render(CoreScene(Scene.from_dict(d).to_core()), spp=64, integrator="rtsss", seed=3, max_depth=4, threads=1,
           interface="dielectric", **opts)
    out.append(time.process_time() - t0)
print(f"front-lit {out[0]:.3f} s, backlit {out[1]:.3f} s")
