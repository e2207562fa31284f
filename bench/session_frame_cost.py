"""What a Session frame costs on the host side (issue 13): one frame of every layer and one of the colour
alone, at the film size given, the best of --reps after a warm-up frame.

    python bench/session_frame_cost.py [--size 1920x1080] [--device cpu] [--reps 3] [option=value ...]

The default is the default scene with `path` and direct light only (max_depth 0), so that the render's
own work is small beside the film's averaging and transfer. Builds before Session.frame(layers=...) (they
return every layer) are timed with every layer only.
"""

import argparse
import inspect
import json
import time

import rtsss
from rtsss.default_scene import default_scene


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("options", nargs="*", help="render options as name=JSON value (integrator=\"path\" ...)")
    a = ap.parse_args()
    opts = {"integrator": "path", "max_depth": 0}
    for kv in a.options:
        k, v = kv.split("=", 1)
        opts[k] = json.loads(v)
    s = default_scene()
    s.width, s.height = map(int, a.size.split("x"))
    session = rtsss.Session(s, device=a.device, **opts)
    session.frame()
    sets = [None]
    if "layers" in inspect.signature(session.frame).parameters:
        sets.append(["color"])
    for layers in sets:
        best = float("inf")
        for _ in range(a.reps):
            t = time.perf_counter()
            session.frame(**({} if layers is None else {"layers": layers}))
            best = min(best, time.perf_counter() - t)
        print(f"{a.size} {a.device} frame, layers {'all' if layers is None else layers}: {1e3 * best:.0f} ms")
    t = time.perf_counter()
    rtsss.render(s, spp=1, device=a.device, **opts)
    print(f"one rtsss.render of one pass (scene preparation included): {1e3 * (time.perf_counter() - t):.0f} ms")


if __name__ == "__main__":
    main()
