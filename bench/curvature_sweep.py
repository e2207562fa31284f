#!/usr/bin/env python3
"""Where the flat-surface profile stops holding: rtsss (interface `dielectric`)
against the certified random walk (`rough_dielectric`) on spheres of falling
radius, direct light only (max_depth 0), under two light rigs: a directional
light from the camera's side and a uniform sky. The skin-like material of
bench/method_vs_walk.py; each channel's error is reported next to the
sphere's radius in that channel's diffusion length l_d = mfp / sqrt(3 (1 - alpha))
(alpha the single-scattering albedo the colour maps to), the length over which
multiply scattered light spreads. docs/validation.md §3 quotes the table.

    .venv/bin/python bench/curvature_sweep.py [--radii 2,5,10,20,50] [--walk-spp N] [--spp N] [--pixels N]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from method_vs_walk import SKIN_MFP  # noqa: E402
from study_scenes import MFP, sphere_scene  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from render_util import CoreScene  # noqa: E402

from rtsss import lib  # noqa: E402
from rtsss.rendering import render  # noqa: E402

RIGS = {"directional": [{"type": "directional", "direction": [-0.3, -0.3, -1.0], "irradiance": [1.0, 1.0, 1.0]}],
        "sky": [{"type": "constant", "radiance": [1.0, 1.0, 1.0]}]}


def diffusion_lengths(mat) -> np.ndarray:
    """l_d per channel (metres) of a subsurface material dict."""
    out = []
    for c, s in zip(mat["transmission_color"], mat["scattering_color"]):
        a = float(lib.albedo_map_single_scattering_albedo(c, mat["anisotropy"], mat["ior"]))
        out.append(s * mat["scale"] / math.sqrt(3 * (1 - a)))
    return np.array(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radii", default="2,5,10,20,50", help="sphere radii in units of the red mean free path")
    ap.add_argument("--walk-spp", type=int, default=1024)
    ap.add_argument("--spp", type=int, default=512)
    ap.add_argument("--pixels", type=int, default=48)
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    a = ap.parse_args(argv)
    t0 = time.time()
    ld = diffusion_lengths(SKIN_MFP)
    print("| rig | radius, mm | radius / l_d, R / G / B | walk, R / G / B (noise %) | rtsss error, % R / G / B |"
          "\n|---|---|---|---|---|")
    for rig, lights in RIGS.items():
        for R in (float(x) for x in a.radii.split(",")):
            core = sphere_scene(R, pixels=a.pixels)
            core["materials"], core["lights"] = [dict(SKIN_MFP)], lights
            ws = [render(CoreScene(core), spp=a.walk_spp, integrator="randomwalk", seed=a.seed + k, max_depth=0,
                         interface="rough_dielectric") for k in (0, 1)]
            m = ws[0].aovs["depth"][..., 0] > 0
            w = 0.5 * (ws[0].color[m].mean(0) + ws[1].color[m].mean(0))
            noise = np.abs(ws[0].color[m].mean(0) / ws[1].color[m].mean(0) - 1) / 2  # of the mean of two
            r = render(CoreScene(core), spp=a.spp, integrator="rtsss", seed=a.seed + 2, max_depth=0,
                       interface="dielectric")
            err = r.color[m].mean(0) / w - 1
            rho = R * MFP
            print(f"| {rig} | {1e3 * rho:.0f} | " + " / ".join(f"{rho / x:.2f}" for x in ld) + " | "
                  + " / ".join(f"{x:.4f}" for x in w) + " (" + " / ".join(f"{100 * x:.1f}" for x in noise) + ") | "
                  + " / ".join(f"{100 * x:+.1f}" for x in err) + " |", flush=True)
    print(f"\n{time.time() - t0:.0f} s; walk {a.walk_spp} spp x 2, rtsss {a.spp} spp, {a.pixels}^2, seed {a.seed}")


if __name__ == "__main__":
    sys.exit(main())
