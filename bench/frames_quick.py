"""A few 1080p frame configurations of bench_gpu.py's, on the GPU, for the rtsss on PYTHONPATH: each one's mean
frame time and its queries per pixel (closest / shadow / all-hits), one line each, so that several builds of a
bisection (bench/device_bisect.sh) are timed in one lease in seconds each.

    python3 bench/frames_quick.py [--scenes dragon,head] [--configs realtime,direct,realtime_screen] [--rounds 2]
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_gpu import FRAME_CONFIGS, frame_options, scene_named  # noqa: E402
from rtsss import render  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="dragon,head")
    ap.add_argument("--configs", default="realtime,direct,realtime_screen")
    ap.add_argument("--rounds", type=int, default=2)
    a = ap.parse_args(argv)
    for name in a.scenes.split(","):
        sc = scene_named(name)
        if sc is None:
            print(f"{name}: no assets")
            continue
        sc.width, sc.height = 1920, 1080
        for cfg in a.configs.split(","):
            if cfg not in FRAME_CONFIGS:
                print(f"{name}_{cfg}: not in this build")
                continue
            kw = dict(frame_options(cfg), count_queries=False)  # (bench_gpu.py's frame, timed uncounted)
            ms = [render(sc, **kw).stats["mean_frame_ms"] for _ in range(a.rounds)]
            st = render(sc, **dict(kw, spp=1, count_queries=True)).stats
            n = sc.width * sc.height
            q = " / ".join(f"{st.get(k, 0) / n:.2f}" for k in ("rays_closest", "rays_shadow", "rays_all"))
            print(f"{name}_{cfg}: {' '.join(f'{m:.2f}' for m in ms)} ms; queries per pixel {q}", flush=True)


if __name__ == "__main__":
    main()
