"""CPU time of builds, for A/B comparisons on the 2-core machine: process CPU time with one thread, which other
load disturbs less than wall time; run the builds alternately several times (bench/RESULTS.md).

* default: the three integrators on the default scene (192 x 192, 16 spp, best of 3);
* --head: rtsss on the Lee Perry-Smith head (64 x 64, 64 spp, max_depth 4, `dielectric`), front-lit and backlit
  as bench/method_vs_walk.py renders them, options from $AB_OPTS (JSON); needs the shared assets ($RTSSS_ASSETS
  or ../shared/assets).

    PYTHONPATH=/tmp/site-of-other-build .venv/bin/python bench/cpu_ab.py [--head]
    AB_OPTS='{"thin_slab_incidence": false}' .venv/bin/python bench/cpu_ab.py --head
"""

import json
import os
import sys
import time
from pathlib import Path

import rtsss


def default_scene_times():
    from rtsss.default_scene import default_scene

    s = default_scene()
    s.width = s.height = 192
    out = []
    for integ in ("path", "rtsss", "randomwalk"):
        ts = []
        for _ in range(3):
            t0 = time.process_time()
            rtsss.render(s, spp=16, integrator=integ, seed=1, threads=1)
            ts.append(time.process_time() - t0)
        out.append(f"{integ}={min(ts):.3f}")
    print(" ".join(out))


def head_times():
    sys.path.insert(0, str(Path(__file__).parent))
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    import asset_scenes
    from render_util import CoreScene

    from rtsss.rendering import render
    from rtsss.scene import Scene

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


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--head", action="store_true", help="rtsss on the head instead of the default scene")
    head_times() if ap.parse_args().head else default_scene_times()
