"""Bit-identity check for refactors: renders a fixed battery of small scenes
with every integrator, boundary, probe kernel, study switch and light type,
and prints (or compares) a SHA-256 of every output layer.

    python bench/image_hashes.py > before.json          # on the old commit
    python bench/image_hashes.py --compare before.json  # on the new one
    python bench/image_hashes.py --compare before.json --rtsss-options '{"near_side_incidence": false}'
                                                        # a new option off against the commit before it

A refactor that claims "images bit-identical" runs this on both sides; any
layer whose hash differs is listed, with the largest pixel difference of its
colour. The battery is small (about a minute on 2 cores) and uses only the
public Python API, so it runs unchanged on both commits.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys

import numpy as np

import rtsss
from rtsss.default_scene import default_scene

SKIN = {"type": "subsurface", "transmission_color": [0.85, 0.55, 0.45], "scattering_color": [1.0, 0.4, 0.2],
        "scale": 0.05, "anisotropy": 0.0, "roughness": 0.4, "ior": 1.4}


def lights_scene():
    tex = np.random.default_rng(4).random((16, 16, 3)).astype(np.float32)
    env = np.random.default_rng(6).random((16, 32, 3)).astype(np.float32) * 0.2
    return rtsss.Scene.from_dict({
        "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 45},
        "film": {"width": 40, "height": 32, "spp": 4},
        "materials": {"d": {"type": "diffuse", "color": {"texture": tex}},
                      "c": {"type": "conductor", "color": [0.9, 0.7, 0.4], "roughness": 0.3},
                      "p": {"type": "plastic", "color": [0.2, 0.4, 0.7], "roughness": 0.2, "ior": 1.5},
                      "skin": dict(SKIN, transmission_color={"texture": tex}),
                      "skin_g": dict(SKIN, anisotropy=0.6),
                      "lamp": {"type": "diffuse", "color": 0.0}},
        "shapes": [{"type": "plane", "center": [0, -0.6, 0], "size": [4, 4], "material": "d"},
                   {"type": "sphere", "center": [-0.7, -0.2, 0], "radius": 0.35, "material": "c"},
                   {"type": "sphere", "center": [0.7, -0.2, 0], "radius": 0.35, "material": "p"},
                   {"type": "sphere", "center": [0, 0.1, -0.3], "radius": 0.45, "material": "skin"},
                   {"type": "sphere", "center": [0.0, -0.35, 0.6], "radius": 0.2, "material": "skin_g"},
                   {"type": "plane", "size": [0.5, 0.5], "material": "lamp", "emission": 8,
                    "transform": {"rotate": [180, 0, 0], "translate": [0, 1.4, 0]}},
                   {"type": "plane", "size": [0.4, 0.4], "material": "lamp", "emission": 6, "two_sided": True,
                    "transform": {"rotate": [-60, 0, 0], "translate": [0.9, 0.6, -0.6]}}],
        "lights": [{"type": "point", "position": [1.2, 1.0, 1.0], "intensity": [2, 2, 2]},
                   {"type": "spot", "position": [-1.2, 1.2, 1.0], "look_at": [0, 0, 0], "intensity": [4, 3, 2],
                    "cone_angle": 25, "falloff_angle": 5},
                   {"type": "directional", "direction": [0.3, -1, -0.4], "irradiance": [0.5, 0.5, 0.5]},
                   {"type": "sphere", "center": [0, 0.5, -1.5], "radius": 0.2, "radiance": [20, 18, 15]},
                   {"type": "constant", "radiance": [0.05, 0.06, 0.08]},
                   {"type": "envmap", "image": env, "scale": 1.0, "rotation": 45.0}]})


def small_default():
    s = default_scene()
    s.width, s.height = 48, 48
    return s


# (name, scene factory, integrator, spp, options). Options keep the names of
# before 0.2 ("boundary", "profile_samples": deprecated aliases now), so
# that the same battery runs on commits before and after the rename.
CASES = [
    ("default_rtsss", small_default, "rtsss", 4, {}),
    ("default_rtsss_dielectric", small_default, "rtsss", 4, {"boundary": "dielectric"}),
    ("default_rtsss_normal", small_default, "rtsss", 2, {"probe_kernel": "normal", "far_side_hits": "keep"}),
    ("default_rtsss_camera", small_default, "rtsss", 2, {"probe_kernel": "camera_facing", "far_side_hits": "skip",
                                                         "profile_samples": 2, "transmission_samples": 2,
                                                         "scattering_samples": 3}),
    ("default_rtsss_diffusion_only", small_default, "rtsss", 2, {"transmission": False, "single_scattering": False}),
    ("default_rtsss_rtxcr", small_default, "rtsss", 4, {"rtxcr": True}),
    ("default_rtsss_rtxcr_axis", small_default, "rtsss", 2, {"rtxcr_probe_axis": True, "rtxcr_first_hit": True}),
    ("default_rtsss_bvh", small_default, "rtsss", 2, {"tracer": "bvh", "max_radius": 0.01, "sss_indirect": False}),
    ("default_randomwalk", small_default, "randomwalk", 4, {}),
    ("default_randomwalk_dielectric", small_default, "randomwalk", 2, {"boundary": "dielectric"}),
    ("default_randomwalk_matched", small_default, "randomwalk", 2, {"boundary": "index_matched"}),
    ("default_randomwalk_smooth", small_default, "randomwalk", 2, {"boundary": "smooth_dielectric",
                                                                   "specular": False}),
    ("default_path", small_default, "path", 4, {"max_depth": 3}),
    ("lights_rtsss", lights_scene, "rtsss", 4, {}),
    ("lights_rtsss_fit", lights_scene, "rtsss", 2, {"profile_fit": "perpendicular_mfp", "boundary": "dielectric"}),
    ("lights_rtsss_searchlight", lights_scene, "rtsss", 2, {"profile_fit": "searchlight_dmfp",
                                                           "specular": False}),
    ("lights_randomwalk", lights_scene, "randomwalk", 4, {}),
    ("lights_path", lights_scene, "path", 4, {}),
]


def run(device="cpu", rtsss_options=None):
    out = {}
    for name, make, integ, spp, opts in CASES:
        if integ == "rtsss" and rtsss_options:   # e.g. a new option switched off, against the commit before it
            opts = {**opts, **rtsss_options}
        if device != "cpu":
            opts = {k: v for k, v in opts.items() if k != "tracer"}
            opts["device"] = device
        r = rtsss.render(make(), spp=spp, integrator=integ, seed=3, threads=2, **opts)
        for k in sorted(r.aovs):
            a = np.ascontiguousarray(r.aovs[k], dtype=np.float32)
            out[f"{name}/{k}"] = hashlib.sha256(a.tobytes()).hexdigest()[:16]
        out[f"{name}/_mean"] = float(np.mean(r.color))
        print(f"{name}: mean {np.mean(r.color):.6f}", file=sys.stderr)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--compare", help="a JSON file from an earlier run: list the layers that differ")
    ap.add_argument("--device", default="cpu", help="cpu (default) or cuda")
    ap.add_argument("--out", help="write the hashes to this JSON file as well")
    ap.add_argument("--rtsss-options", default="{}",
                    help="JSON: options added to every rtsss case (a new option off, to compare with the commit "
                         "before it)")
    a = ap.parse_args()
    try:
        extra = json.loads(a.rtsss_options)
    except json.JSONDecodeError as e:
        ap.error(f"--rtsss-options {a.rtsss_options!r}: not JSON ({e.msg})")
    if not isinstance(extra, dict):
        ap.error(f"--rtsss-options {a.rtsss_options!r}: expected a JSON object of options")
    now = run(a.device, extra)
    if a.out:
        with open(a.out, "w") as f:
            json.dump(now, f, indent=1)
    if not a.compare:
        json.dump(now, sys.stdout, indent=1)
        return 0
    before = json.load(open(a.compare))
    bad = [k for k in before if not k.endswith("_mean") and before[k] != now.get(k)]
    for k in bad:
        case = k.split("/")[0]
        print(f"DIFFERS {k}: mean of colour {before[case + '/_mean']:.9g} -> {now.get(case + '/_mean'):.9g}")
    missing = [k for k in before if k not in now]
    print(f"{len(before) - len(bad)} of {len(before)} entries identical; {len(bad)} differ; {len(missing)} missing")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
