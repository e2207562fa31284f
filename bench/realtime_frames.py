"""Clean real-time frames on the GPU (issue 13): a Session at the real-time settings (--settings realtime),
its accumulated frames at 1, 4 and 16 passes, raw and denoised by Open Image Denoise's CUDA device (albedo
and normal AOVs), against a converged render; the denoiser's time at the film's size; each frame's kernel
and wall time as a viewer sees it (the Session keeps the scene and the accumulating film on the GPU, so a
frame of layers=["color"] costs its kernels and the colour's download).

    python bench/realtime_frames.py [--size 1920x1080] [--reference-spp 256] [--scene head]

Prints a table and writes realtime_frames.json to $OUT when set. Needs a CUDA build, pyoidn with its CUDA
device, flip-evaluator, and the head asset (bench/asset_scenes.py).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import asset_scenes  # noqa: E402
import rtsss  # noqa: E402
from rtsss.cli import PRESETS  # noqa: E402
from rtsss.compare import compare_images  # noqa: E402
from rtsss.scene import Scene  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--reference-spp", type=int, default=256)
    ap.add_argument("--scene", default="head")
    args = ap.parse_args(argv)
    w, h = map(int, args.size.split("x"))
    scene = Scene.from_dict(getattr(asset_scenes, f"{args.scene}_scene")(w, h))
    opts = dict(PRESETS["realtime"], device="cuda")
    t0 = time.perf_counter()
    ref = rtsss.render(scene, spp=args.reference_spp, seed=99, **opts).color
    res = {"scene": args.scene, "size": args.size, "reference_spp": args.reference_spp,
           "reference_seconds": time.perf_counter() - t0, "options": opts}
    viewer = rtsss.Session(scene, seed=1, **opts)  # a viewer's frames: the colour alone
    kernel_ms, wall_ms = [], []
    for k in range(1, 17):
        t = time.perf_counter()
        r = viewer.frame(layers=["color"])
        wall_ms.append(1e3 * (time.perf_counter() - t))
        kernel_ms.append(r.stats["first_frame_ms"])  # (one pass per call: its kernels' time)
    session = rtsss.Session(scene, seed=1, **opts)  # the same frames with the denoiser's AOVs
    rows = []
    for k in range(1, 17):
        r = session.frame(layers=["color", "albedo", "normal"])
        if k in (1, 4, 16):
            raw = compare_images(r.color, ref)
            info = {}
            den = rtsss.denoise(r.color, r.aovs["albedo"], r.aovs["normal"], device="cuda", info=info)
            info2 = {}
            rtsss.denoise(r.color, r.aovs["albedo"], r.aovs["normal"], device="cuda", info=info2)  # warm
            d = compare_images(den, ref)
            rows.append({"frames": k, "raw_rrmse": raw.relative_rmse_all, "raw_flip": raw.flip,
                         "denoised_rrmse": d.relative_rmse_all, "denoised_flip": d.flip,
                         "denoise_ms_first": 1e3 * info["seconds"], "denoise_ms": 1e3 * info2["seconds"],
                         "denoiser": info2.get("device")})
    res["frames"] = rows
    res["frame_kernel_ms_median"] = float(np.median(kernel_ms[1:]))
    res["frame_wall_ms_median"] = float(np.median(wall_ms[1:]))
    res["screen_pass_ms"] = r.stats.get("mean_screen_pass_ms")
    res["gpu"] = r.stats.get("device")
    print(f"{args.scene} {args.size} on {res['gpu']}: frame kernels {res['frame_kernel_ms_median']:.2f} ms, "
          f"wall {res['frame_wall_ms_median']:.2f} ms (median of 15)")
    print("| frames | raw rRMSE | raw FLIP | denoised rRMSE | denoised FLIP | OIDN ms (warm) |\n|---|---|---|---|---|---|")
    for x in rows:
        print(f"| {x['frames']} | {x['raw_rrmse']:.3f} | {x['raw_flip']:.3f} | {x['denoised_rrmse']:.3f} | "
              f"{x['denoised_flip']:.3f} | {x['denoise_ms']:.1f} ({x['denoiser']}) |")
    if os.environ.get("OUT"):
        Path(os.environ["OUT"], "realtime_frames.json").write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
