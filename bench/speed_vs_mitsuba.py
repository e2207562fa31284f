"""Samples per second of our random walk against Mitsuba 3's volpathmis at
equal settings on one GPU (issue 10, item 6: keep ours at 2x Mitsuba or more).

    python3 bench/speed_vs_mitsuba.py [--device cuda] [--variant cuda_ad_rgb] [--reps 5] [--out DIR]
    python3 bench/speed_vs_mitsuba.py --device cpu --variant scalar_rgb --quick   # a logic check, tiny sizes

Scenes (rtsss.export.to_mitsuba builds Mitsuba's from ours, as bench/judge.py does):

* ``grey``: a sphere of a grey-ish medium behind the index-matched interface
  (Mitsuba: a ``null`` boundary), under a constant sky and a sphere light;
* ``chromatic``: the same sphere with skin's colours (bench/asset_scenes.py
  SKIN: red mean free paths several times the blue ones);
* ``head``: the Lee Perry-Smith head in skin (index matched), when
  $RTSSS_ASSETS (or ../shared/assets) holds lps_head.obj; constant sky,
  sphere and directional light.

Equal settings: the same resolution, samples per pixel, camera, lights and
medium (sigma_t, albedo and g of rtsss.lib.compute_coefficients, so the same
image: the mean colours are printed to show it); ours with max_depth 64
surface bounces and the walk unbounded inside (max_scatter), Mitsuba with
max_depth -1 (it counts medium scattering as bounces) and its default
Russian roulette; Mitsuba at a length scale that makes the shortest mean
free path one unit (docs/mitsuba.md: its ray offsets are not scale-invariant).

Timing: one untimed warm-up render of each (Mitsuba's JIT/OptiX compile, our
module load and first frame), then --reps timed renders of each, interleaved,
different seeds (Mitsuba's an opaque JIT variable, so no recompile). A
"sample" is one camera path (width x height x spp per render). Wall: ours the
whole core render call (scene parse, BVH build, upload, every pass,
download), Mitsuba ``mi.render`` to a synchronised image (the scene loaded
once beforehand, as it is built once); kernel: ours the CUDA-event time of
the passes, Mitsuba the execution time of its kernels (drjit kernel
history). The ratio is of the medians. Writes speed_vs_mitsuba.md and .json
into --out (default $OUT, else out/).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import asset_scenes  # noqa: E402

from rtsss import Scene, lib, render  # noqa: E402
from rtsss.export import to_mitsuba  # noqa: E402

OUR_OPTIONS = {"interface": "index_matched", "specular": False, "max_depth": 64}
GREY = {"transmission_color": (0.75, 0.72, 0.68), "scattering_color": (1.0, 0.95, 0.9)}
CHROMATIC = {"transmission_color": tuple(asset_scenes.SKIN["transmission_color"]),
             "scattering_color": tuple(asset_scenes.SKIN["scattering_color"])}


# ------------------------------------------------------------------------------------------------ scenes
def sphere_scene(colours, width, height, spp):
    s = Scene()
    s.add_material("medium", "subsurface", scale=0.25, anisotropy=0.0, roughness=0.0, ior=1.0, **colours)
    s.add_shape("sphere", center=(0, 0, 0), radius=1.0, material="medium", subdivisions=5)
    s.add_light("constant", radiance=(1.0, 1.0, 1.0))
    s.add_light("sphere", center=(2.5, 2.5, 1.0), radius=0.6, radiance=(4.0, 4.0, 4.0))
    s.set_camera(position=(0, 0, 4), look_at=(0, 0, 0), fov=34)
    s.set_film(width, height, spp)
    return s


def head_scene(width, height, spp):
    d = asset_scenes.head_scene(width, height, spp, env=False)
    return None if d is None else Scene.from_dict(d)


def scenes(a):
    w, spp, hw, hspp = (24, 2, 32, 1) if a.quick else (a.width, a.spp, a.head_width, a.head_spp)
    out = [("grey", sphere_scene(GREY, w, w, spp), spp),
           ("chromatic", sphere_scene(CHROMATIC, w, w, spp), spp)]
    head = head_scene(hw, hw, hspp) if "head" in a.scenes else None
    if head is not None:
        out.append(("head", head, hspp))
    elif "head" in a.scenes:
        print(f"# head skipped: no lps_head.obj in {asset_scenes.ASSETS}")
    return [c for c in out if c[0] in a.scenes]


def shortest_mfp(scene):
    """The shortest mean free path (scene units) of the scene's media, from the coefficients
    rtsss.export gives Mitsuba (index matched: the colour map at ior 1)."""
    core = scene.to_core()
    mfp = math.inf
    for m in core["materials"]:
        if m["type"] != "subsurface":
            continue
        k = lib.compute_coefficients(transmission_color=np.asarray(m["transmission_color"], float),
                                     scattering_color=m["scattering_color"], scale=float(m["scale"]),
                                     anisotropy=float(m["anisotropy"]), ior=1.0)
        mfp = min(mfp, 1.0 / float(np.max(k.sigma_t)))
    return mfp


# ------------------------------------------------------------------------------------------------ renderers
def render_ours(scene, spp, seed, device):
    r = render(scene, spp=spp, integrator="randomwalk", seed=seed, device=device, **OUR_OPTIONS)
    st = r.stats or {}
    kernel = None
    if "mean_frame_ms" in st and r.spp > 0:
        kernel = 1e-3 * (st["first_frame_ms"] + st["mean_frame_ms"] * (r.spp - 1))
    return {"wall": r.seconds, "kernel": kernel, "mean": r.color.reshape(-1, 3).mean(axis=0),
            "build_ms": st.get("build_ms"), "upload_ms": st.get("upload_ms"), "device": st.get("device")}


class Mitsuba:
    def __init__(self, variant):
        import drjit as dr
        import mitsuba as mi

        mi.set_variant(variant)
        self.mi, self.dr, self.variant = mi, dr, variant
        self.jit = variant.startswith(("cuda", "llvm"))
        if self.jit:
            dr.set_flag(dr.JitFlag.KernelHistory, True)

    def load(self, scene, spp, length_scale):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            self.desc = to_mitsuba(scene, spp=spp, interface="index_matched", integrator="volpathmis",
                                   length_scale=length_scale)
        self.scene = self.mi.load_dict(self.desc)
        self.history()  # drops the kernels of the scene load
        return self

    def history(self):
        """(execution seconds, kernels compiled) of the JIT kernels since the last call."""
        if not self.jit:
            return None, 0
        h = self.dr.kernel_history()
        run = sum(float(k.get("execution_time", 0.0)) for k in h) * 1e-3
        compiled = sum(1 for k in h if "cache_hit" in k and not k["cache_hit"])
        return run, compiled

    def render(self, spp, seed):
        dr, mi = self.dr, self.mi
        s = dr.opaque(mi.UInt32, seed) if self.jit else seed
        self.history()
        t0 = time.perf_counter()
        img = mi.render(self.scene, spp=spp, seed=s)
        dr.eval(img)
        if self.jit:
            dr.sync_thread()
        wall = time.perf_counter() - t0
        kernel, compiled = self.history()
        return {"wall": wall, "kernel": kernel, "compiled": compiled,
                "mean": np.asarray(img, np.float64).reshape(-1, 3).mean(axis=0)}


# ------------------------------------------------------------------------------------------------ one scene
def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def time_scene(name, scene, spp, mits, a):
    k = a.length_scale or 1.0 / shortest_mfp(scene)
    core = scene.to_core()
    w, h = int(core["camera"]["width"]), int(core["camera"]["height"])
    samples = w * h * spp
    t0 = time.perf_counter()
    mits.load(scene, spp, k)
    load_s = time.perf_counter() - t0
    warm_ours = render_ours(scene, spp, 1, a.device)
    warm_mi = mits.render(spp, 1)
    ours, theirs = [], []
    for i in range(a.reps):
        ours.append(render_ours(scene, spp, 100 + i, a.device))
        theirs.append(mits.render(spp, 200 + i))
    row = {"scene": name, "width": w, "height": h, "spp": spp, "samples": samples, "length_scale": k,
           "mitsuba_load_s": load_s, "warmup_ours_s": warm_ours["wall"], "warmup_mitsuba_s": warm_mi["wall"],
           "warmup_mitsuba_kernels_compiled": warm_mi.get("compiled"),
           "ours_wall_s": [r["wall"] for r in ours], "ours_kernel_s": [r["kernel"] for r in ours],
           "mitsuba_wall_s": [r["wall"] for r in theirs], "mitsuba_kernel_s": [r["kernel"] for r in theirs],
           "mitsuba_kernels_compiled_in_timed": sum(r["compiled"] for r in theirs),
           "ours_build_ms": ours[-1]["build_ms"], "ours_upload_ms": ours[-1]["upload_ms"],
           "gpu": ours[-1]["device"],
           "ours_mean_rgb": np.mean([r["mean"] for r in ours], axis=0).tolist(),
           "mitsuba_mean_rgb": np.mean([r["mean"] for r in theirs], axis=0).tolist()}
    for who in ("ours", "mitsuba"):
        for what in ("wall", "kernel"):
            m = median(row[f"{who}_{what}_s"])
            row[f"{who}_{what}_samples_per_s"] = samples / m if m else None
    for what in ("wall", "kernel"):
        o, t = row[f"ours_{what}_samples_per_s"], row[f"mitsuba_{what}_samples_per_s"]
        row[f"ratio_{what}"] = o / t if o and t else None
    return row


# ------------------------------------------------------------------------------------------------ report
def fmt_rate(x):
    return "n/a" if x is None else f"{x / 1e6:.2f} M"


def fmt_ratio(x):
    return "n/a" if x is None else f"**{x:.2f}x**"


def rgb(v):
    return " ".join(f"{x:.4f}" for x in v)


def table(rows, a, mits):
    gpu = next((r["gpu"] for r in rows if r.get("gpu")), None) or a.device
    lines = [f"# rtsss randomwalk ({a.device}) vs Mitsuba {mits.mi.__version__} volpathmis ({mits.variant}); "
             f"device: {gpu}; {a.reps} timed renders each after one warm-up; medians",
             "",
             "| scene | pixels x spp | ours samples/s (wall) | Mitsuba samples/s (wall) | ours / Mitsuba (wall) "
             "| ours samples/s (kernel) | Mitsuba samples/s (kernel) | ours / Mitsuba (kernel) "
             "| mean RGB ours | mean RGB Mitsuba |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['scene']} | {r['width']}x{r['height']} x {r['spp']} "
                     f"| {fmt_rate(r['ours_wall_samples_per_s'])} | {fmt_rate(r['mitsuba_wall_samples_per_s'])} "
                     f"| {fmt_ratio(r['ratio_wall'])} | {fmt_rate(r['ours_kernel_samples_per_s'])} "
                     f"| {fmt_rate(r['mitsuba_kernel_samples_per_s'])} | {fmt_ratio(r['ratio_kernel'])} "
                     f"| {rgb(r['ours_mean_rgb'])} | {rgb(r['mitsuba_mean_rgb'])} |")
    lines.append("")
    for r in rows:
        lines.append(f"* {r['scene']}: length_scale {r['length_scale']:.4g}; per render (s) ours "
                     f"{' '.join(f'{x:.4f}' for x in r['ours_wall_s'])}, Mitsuba "
                     f"{' '.join(f'{x:.4f}' for x in r['mitsuba_wall_s'])}; warm-up ours {r['warmup_ours_s']:.3f} s, "
                     f"Mitsuba {r['warmup_mitsuba_s']:.3f} s ({r['warmup_mitsuba_kernels_compiled']} kernels "
                     f"compiled; {r['mitsuba_kernels_compiled_in_timed']} in the timed renders); Mitsuba scene "
                     f"load {r['mitsuba_load_s']:.3f} s (not timed); ours build/upload "
                     f"{r['ours_build_ms']} / {r['ours_upload_ms']} ms (in the wall time)")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda", help="our device: cuda (default) or cpu")
    ap.add_argument("--variant", default="cuda_ad_rgb", help="Mitsuba variant (cuda_ad_rgb; scalar_rgb for a check)")
    ap.add_argument("--width", type=int, default=512, help="sphere scenes: width = height")
    ap.add_argument("--spp", type=int, default=32, help="sphere scenes: samples per pixel")
    ap.add_argument("--head-width", type=int, default=512)
    ap.add_argument("--head-spp", type=int, default=16)
    ap.add_argument("--reps", type=int, default=5, help="timed renders of each renderer per scene")
    ap.add_argument("--scenes", default="grey,chromatic,head", help="comma-separated subset")
    ap.add_argument("--length-scale", type=float, default=0.0, help="Mitsuba units per scene unit "
                    "(default: one unit per shortest mean free path)")
    ap.add_argument("--quick", action="store_true", help="tiny sizes, one timed render: a logic check")
    ap.add_argument("--out", type=Path, default=Path(os.environ.get("OUT", "out")))
    a = ap.parse_args()
    a.scenes = [s.strip() for s in a.scenes.split(",") if s.strip()]
    if a.quick:
        a.reps = 1
    mits = Mitsuba(a.variant)
    a.out.mkdir(parents=True, exist_ok=True)
    rows, text = [], "# no scenes\n"
    for name, scene, spp in scenes(a):
        t0 = time.perf_counter()
        rows.append(time_scene(name, scene, spp, mits, a))
        r = rows[-1]["ratio_wall"]
        print(f"# {name} done in {time.perf_counter() - t0:.1f} s: ours/Mitsuba "
              f"{'n/a' if r is None else f'{r:.2f}x'} (wall)", flush=True)
        text = table(rows, a, mits)  # written after every scene, so a cut-off run keeps what it measured
        (a.out / "speed_vs_mitsuba.md").write_text(text)
        (a.out / "speed_vs_mitsuba.json").write_text(json.dumps(rows, indent=1, default=float))
    print(text)


if __name__ == "__main__":
    main()
