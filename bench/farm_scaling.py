"""The farm's throughput against one process (issue 14; docs/farm.md, "Scaling").

    python bench/farm_scaling.py [--size 256] [--spp 64] [--workers 1,2] [--batches-per-worker 4]

One rtsss.render using every core, then rtsss farm on a local Ray instance with W workers of one thread each
(W * batches-per-worker batches), the default scene; pixel samples per second, and the ratio. Ray's start is
left out (a cluster is started once); the scene's transfer, the tasks and the merge are in.
"""

import argparse
import os
import time

import rtsss
from rtsss.default_scene import default_scene


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--batches-per-worker", type=int, default=4)
    a = ap.parse_args()
    import ray

    from rtsss.farm import farm
    s = default_scene()
    s.width = s.height = a.size
    samples = a.size * a.size * a.spp
    t0 = time.perf_counter()
    rtsss.render(s, spp=a.spp, threads=0)
    single = samples / (time.perf_counter() - t0)
    print(f"one process, {os.cpu_count()} threads: {single / 1e6:.2f} M samples/s")
    for w in map(int, a.workers.split(",")):
        ray.init(num_cpus=w, include_dashboard=False, log_to_driver=False)
        farm(s, w, w)   # warm the workers up (imports), not timed
        t0 = time.perf_counter()
        farm(s, a.spp, w * a.batches_per_worker)
        rate = samples / (time.perf_counter() - t0)
        print(f"farm, {w} workers x 1 thread: {rate / 1e6:.2f} M samples/s, {rate / single:.2f}x one process")
        ray.shutdown()


if __name__ == "__main__":
    main()
