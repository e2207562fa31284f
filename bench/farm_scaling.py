"""The farm's throughput against one process (issue 14; docs/farm.md, "Scaling").

    python bench/farm_scaling.py [--size 256] [--spp 64] [--workers 1,2] [--batches-per-worker 4] [--json OUT]
    python bench/farm_scaling.py --device cuda [--gpus N] [--size 512] [--spp 256]

CPU (the default): one rtsss.render using every core, then rtsss farm on a local Ray instance with W workers of
one thread each (W * batches-per-worker batches, at most spp), the default scene; pixel samples per second,
per worker, the ratio to one process and the parallel efficiency (the rate over W times the first row's per
worker). CUDA: one rtsss.render on the GPU against the farm with Ray told the GPU count (ray.init(num_gpus=N),
N from --gpus, else CUDA_VISIBLE_DEVICES or nvidia-smi -L) and one GPU per task (rtsss.farm's device="cuda":
a task takes a whole GPU, so with one GPU the batches run one after another and the line measures the farm's
overhead). Ray's start is left out (a cluster is started once), and so is a first farm of one pass per batch
that starts the workers (imports, and on the GPU the CUDA context); the scene's transfer, the tasks and the
merge are in. A markdown table is printed last; --json writes its rows.
"""

import argparse
import json
import os
import subprocess
import time

import rtsss
from rtsss.default_scene import default_scene


def parse(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--device", choices=("cpu", "cuda"), default="cpu")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--workers", default="1,2", help="CPU: the worker counts, comma-separated")
    ap.add_argument("--gpus", type=int, default=0, help="CUDA: the GPUs Ray is told of (0: those visible)")
    ap.add_argument("--batches-per-worker", type=int, default=4)
    ap.add_argument("--json", help="write the table's rows here")
    return ap.parse_args(argv)


def visible_gpus() -> int:
    """The GPUs this process sees: CUDA_VISIBLE_DEVICES if set, else nvidia-smi -L's lines (0 without it)."""
    env = os.environ.get("CUDA_VISIBLE_DEVICES")
    if env is not None:
        return len([d for d in env.split(",") if d.strip() and d.strip() != "-1"])
    try:
        out = subprocess.run(["nvidia-smi", "-L"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return 0
    return sum(1 for line in out.splitlines() if line.startswith("GPU "))


def cores() -> int:
    """The cores this process may run on (os.cpu_count() counts the host's, which a container may limit)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def timed_rate(samples: int, fn) -> float:
    t0 = time.perf_counter()
    fn()
    return samples / (time.perf_counter() - t0)


def start_ray(ray, **resources) -> float:
    t0 = time.perf_counter()
    ray.init(include_dashboard=False, log_to_driver=False, **resources)
    return time.perf_counter() - t0


def cpu_rows(a, s, samples: int) -> list:
    import ray

    from rtsss.farm import farm
    single = timed_rate(samples, lambda: rtsss.render(s, spp=a.spp, threads=0))
    n = cores()
    print(f"one process, {n} threads: {single / 1e6:.2f} M samples/s", flush=True)
    rows = [{"run": f"one process, {n} threads", "workers": 0, "batches": 1, "passes": a.spp,
             "rate": single, "per_worker": single / n, "vs_one": 1.0, "efficiency": None}]
    first = None   # the first farm row's rate per worker
    for w in map(int, a.workers.split(",")):
        batches = min(w * a.batches_per_worker, a.spp)
        up = start_ray(ray, num_cpus=w)
        farm(s, w, w)   # start the workers (imports), not timed
        rate = timed_rate(samples, lambda: farm(s, a.spp, batches))
        ray.shutdown()
        first = first or rate / w
        rows.append({"run": f"farm, {w} workers x 1 thread", "workers": w, "batches": batches,
                     "passes": a.spp / batches, "rate": rate, "per_worker": rate / w, "vs_one": rate / single,
                     "efficiency": rate / (w * first), "ray_start_s": up})
        print(f"farm, {w} workers x 1 thread ({batches} batches): {rate / 1e6:.2f} M samples/s, "
              f"{rate / w / 1e6:.3f} per worker, {rate / single:.2f}x one process, "
              f"efficiency {rate / (w * first):.2f} (Ray's start {up:.1f} s)", flush=True)
    return rows


def gpu_rows(a, s, samples: int) -> list:
    import ray

    from rtsss.farm import farm
    gpus = a.gpus or visible_gpus()
    if gpus < 1:
        raise SystemExit("--device cuda: no GPU visible (nvidia-smi -L lists none; give --gpus N)")
    rtsss.render(s, spp=1, device="cuda")   # the CUDA context and the scene's first upload, not timed
    single = timed_rate(samples, lambda: rtsss.render(s, spp=a.spp, device="cuda"))
    print(f"one process, 1 GPU: {single / 1e6:.1f} M samples/s", flush=True)
    rows = [{"run": "one process, 1 GPU", "workers": 0, "batches": 1, "passes": a.spp, "rate": single,
             "per_worker": single, "vs_one": 1.0, "efficiency": None}]
    batches = min(gpus * a.batches_per_worker, a.spp)
    up = start_ray(ray, num_cpus=max(gpus, cores()), num_gpus=gpus)
    farm(s, gpus, gpus, device="cuda")   # start the workers and their CUDA contexts, not timed
    rate = timed_rate(samples, lambda: farm(s, a.spp, batches, device="cuda"))
    ray.shutdown()
    rows.append({"run": f"farm, {gpus} GPU{'s' if gpus > 1 else ''}, 1 GPU a task", "workers": gpus,
                 "batches": batches, "passes": a.spp / batches, "rate": rate, "per_worker": rate / gpus,
                 "vs_one": rate / single, "efficiency": rate / (gpus * single), "ray_start_s": up})
    print(f"farm, {gpus} GPU(s), {batches} batches: {rate / 1e6:.1f} M samples/s, {rate / single:.2f}x one "
          f"process (Ray's start {up:.1f} s)", flush=True)
    return rows


def table(a, rows: list) -> str:
    per = "per GPU" if a.device == "cuda" else "per worker"
    lines = [f"| {a.device}, {a.size}², {a.spp} spp | batches × passes | M pixel samples/s | {per} | "
             "vs one process | efficiency |", "|---|---|---|---|---|---|"]
    for r in rows:
        bp = "—" if not r["workers"] else f"{r['batches']} × {r['passes']:g}"
        eff = "—" if r["efficiency"] is None else f"{r['efficiency']:.2f}"
        lines.append(f"| {r['run']} | {bp} | {r['rate'] / 1e6:.2f} | {r['per_worker'] / 1e6:.3f} | "
                     f"{r['vs_one']:.2f} | {eff} |")
    return "\n".join(lines)


def main(argv=None):
    a = parse(argv)
    s = default_scene()
    s.width = s.height = a.size
    samples = a.size * a.size * a.spp
    rows = (gpu_rows if a.device == "cuda" else cpu_rows)(a, s, samples)
    print()
    print(table(a, rows))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"device": a.device, "size": a.size, "spp": a.spp, "cores": cores(), "rows": rows}, f,
                      indent=1)


if __name__ == "__main__":
    main()
