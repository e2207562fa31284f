"""Error and time of the clean-image options (issue 12): 16 spp denoised, 64 spp raw, 64 spp adaptive (and
adaptive then denoised; 256 spp raw and adaptive, for scale), against a converged reference, on the default scene and the head.

    python bench/clean_images.py [--size 256] [--ref-spp 4096] [--threshold 0.02] [--scenes default,head]
                                 [--device cpu] [--out DIR]

Error: relative RMSE (rtsss compare's, eps 0.01) and HDR-FLIP (flip-evaluator), of the colour (or the
denoised layer) against the mean of two references of --ref-spp/2 spp each with different seeds; the
references' own relative RMSE (half their difference, against their mean) is printed too, a floor under
every error. Time: seconds of rtsss.render, denoising included, and as a ratio to 64 spp raw (quote the
ratios; absolute times only on the GPU). The head needs ../shared/assets (RTSSS_ASSETS), else it is skipped.
Results: bench/RESULTS.md, "Clean images".
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rtsss  # noqa: E402
from rtsss import imageio  # noqa: E402
from rtsss.compare import compare_images  # noqa: E402


def load(name: str, size: int):
    if name == "default":
        from rtsss.default_scene import default_scene
        s = default_scene()
    else:
        from asset_scenes import head_scene
        d = head_scene(size, size)
        if d is None:
            return None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = rtsss.Scene.from_dict(d)
    s.width = s.height = size
    return s


CONFIGS = [  # label, spp, options, denoise
    ("16 spp denoised", 16, {}, True),
    ("64 spp raw", 64, {}, False),
    ("64 spp adaptive", 64, {"adaptive": True}, False),
    ("64 spp adaptive, denoised", 64, {"adaptive": True}, True),
    ("256 spp raw", 256, {}, False),
    ("256 spp adaptive", 256, {"adaptive": True}, False),
    ("256 spp adaptive, denoised", 256, {"adaptive": True}, True),
]


def run_config(scene, config, a):
    """(the RenderResult of one CONFIGS row, its seconds with the denoising)."""
    _, spp, extra, denoise = config
    opts = {"adaptive_threshold": a.threshold} if extra.get("adaptive") else {}
    r = rtsss.render(scene, spp=spp, seed=a.seed, device=a.device, denoise=denoise, **opts)
    return r, r.seconds + (r.denoiser.get("seconds", 0.0) if r.denoiser else 0.0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--threshold", type=float, default=0.02)
    ap.add_argument("--scenes", default="default,head")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=None, help="write the reference and images as EXR here")
    ap.add_argument("--times-only", action="store_true", help="no references: the times alone (on an idle machine)")
    a = ap.parse_args(argv)
    rows = []
    for name in a.scenes.split(","):
        s = load(name, a.size)
        if s is None:
            print(f"{name}: asset missing, skipped")
            continue
        t0 = time.perf_counter()
        if a.times_only:
            times = {}
            for config in CONFIGS:
                times[config[0]] = run_config(s, config, a)[1]
            for label, t in times.items():
                print(f"| {name} | {label} | {t / times['64 spp raw']:.2f} |", flush=True)
            continue
        h1 = rtsss.render(s, spp=a.ref_spp // 2, seed=1000 + a.seed, device=a.device).color
        h2 = rtsss.render(s, spp=a.ref_spp // 2, seed=2000 + a.seed, device=a.device).color
        ref = 0.5 * (h1 + h2)
        ref_err = compare_images(ref + 0.5 * (h1 - h2), ref, with_flip=False).relative_rmse_all
        print(f"{name}: reference {a.ref_spp} spp in {time.perf_counter() - t0:.0f} s, its own relative RMSE "
              f"{ref_err:.4f}", flush=True)
        base = None
        for config in CONFIGS:
            label = config[0]
            r, seconds = run_config(s, config, a)
            c = compare_images(r.image, ref)
            if label == "64 spp raw":
                base = seconds
            mean_spp = float(r.aovs["sample_count"].mean()) if "sample_count" in r.aovs else float(r.spp)
            row = {"scene": name, "config": label, "mean_spp": mean_spp, "relative_rmse": c.relative_rmse_all,
                   "flip": c.flip, "seconds": seconds, "flip_note": c.flip_note, "ref_relative_rmse": ref_err}
            rows.append(row)
            print(f"  {label:28s} mean spp {mean_spp:6.1f}  rRMSE {c.relative_rmse_all:.4f}  FLIP "
                  f"{(c.flip if c.flip is not None else float('nan')):.4f}  {seconds:7.2f} s", flush=True)
            if a.out is not None:
                a.out.mkdir(parents=True, exist_ok=True)
                imageio.write_exr(a.out / f"{name}_{label.replace(' ', '_').replace(',', '')}.exr", r.aovs)
        for row in rows:
            if row["scene"] == name and base:
                row["time_ratio"] = row["seconds"] / base
        if a.out is not None:
            imageio.write_exr(a.out / f"{name}_reference.exr", {"color": ref})
    print("\n| scene | configuration | mean spp | rRMSE | HDR-FLIP | time / (64 spp raw) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        flip = f"{r['flip']:.4f}" if r["flip"] is not None else "n/a"
        print(f"| {r['scene']} | {r['config']} | {r['mean_spp']:.1f} | {r['relative_rmse']:.4f} | {flip} | "
              f"{r.get('time_ratio', float('nan')):.2f} |")
    print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
