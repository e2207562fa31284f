"""CPU cost of the thin-slab correction and of the dielectric interface's
refracted rays (docs/theory.md §6, §7.2): process time of rtsss on the
default scene (its backlit shell; 160 x 160, 16 spp, one thread, best of 3)
and, where ../shared/assets has it, the head (128 x 128, 8 spp), for each of
interface diffuse / dielectric x thin_slab on / off. Options a build does
not know (an older build: bench/RESULTS.md) are left out and marked.

    .venv/bin/python bench/cpu_thin_slab.py
    PYTHONPATH=/tmp/other-build .venv/bin/python bench/cpu_thin_slab.py   # the same on another build
"""

import sys
import time
from pathlib import Path

import rtsss
from rtsss.default_scene import default_scene
from rtsss.options import DEFAULT_OPTIONS

sys.path.insert(0, str(Path(__file__).parent))


def scenes():
    s = default_scene()
    s.width = s.height = 160
    yield "shell", s, 16
    import asset_scenes
    d = asset_scenes.head_scene(width=128, height=128, spp=8)
    if d is None:
        print("(head skipped: no ../shared/assets/lps_head.obj)")
        return
    yield "head", rtsss.Scene.from_dict(d), 8


def main():
    has_thin = "thin_slab" in DEFAULT_OPTIONS
    rows = []
    for name, s, spp in scenes():
        for iface in ("diffuse", "dielectric"):
            for thin in ((True, False) if has_thin else (None,)):
                opts = {"interface": iface}
                if thin is not None:
                    opts["thin_slab"] = thin
                ts = []
                for _ in range(3):
                    t0 = time.process_time()
                    rtsss.render(s, spp=spp, integrator="rtsss", seed=1, threads=1, **opts)
                    ts.append(time.process_time() - t0)
                rows.append((name, iface, "n/a" if thin is None else ("on" if thin else "off"), min(ts)))
                print(f"{name} {iface} thin_slab={rows[-1][2]}: {min(ts):.3f} s", flush=True)
    return rows


if __name__ == "__main__":
    main()
