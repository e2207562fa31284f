"""Bisection of the doc-snippet scene (tests/test_doc_snippets.py: a subsurface
sphere on a diffuse floor, a directional light and a constant sky) against
Mitsuba 3, by light, region and interface (docs/mitsuba.md, "Explained"):

    .venv/bin/python bench/judge_bisect.py [--lights sun,sky] [--nofloor] [--diffuse-sphere]
        [--integ randomwalk|rtsss|path] [--mint volpathmis|volpath|path] [--iface index_matched]
        [--spp 256] [--batches 8] [--res 24] [--k 250] [--max-depth N]
    .venv/bin/python bench/judge_bisect.py --halfspace

--lights takes any of sun, sky, point, spot. The regions are the sphere's pixels, the floor's,
and the floor within / beyond 0.2 of the contact point; z = difference / batch SE.
--halfspace: our index-matched walk against the exact answer for a half-space under a
normal-incidence directional light seen along the normal, L = E w H(1)^2 / (8 pi) (g = 0).
"""

from __future__ import annotations

import argparse
import copy
import math
import sys
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from rtsss.rendering import render  # noqa: E402

SUN = {"type": "directional", "direction": [-0.3, -1.0, -0.5], "irradiance": [2, 2, 2]}
LIGHTS = {"sun": SUN, "sky": {"type": "constant", "radiance": [0.3, 0.3, 0.3]},
          "point": {"type": "point", "position": [0.3, 0.5, 0.4], "intensity": [0.5, 0.5, 0.5]},
          "spot": {"type": "spot", "position": [0.2, 0.6, 0.3], "direction": [-0.2, -0.5, -0.3],
                   "intensity": [0.8, 0.8, 0.8], "cone_angle": 30, "falloff_angle": 0}}


def build_scene(a):
    from test_doc_snippets import SCENE
    from rtsss.scene import Scene

    sc = copy.deepcopy(SCENE)
    sc["film"]["width"] = sc["film"]["height"] = a.res
    sc["lights"] = [LIGHTS[n] for n in a.lights.split(",")]
    if a.nofloor:
        sc["shapes"] = sc["shapes"][:1]
    if a.diffuse_sphere:
        sc["materials"]["skin"] = {"type": "diffuse", "color": [0.85, 0.55, 0.45]}
    return sc, Scene.from_dict(sc) if hasattr(Scene, "from_dict") else _load(sc)


def _load(sc):
    import json
    import tempfile

    from rtsss.scene import load_scene

    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(sc, f)
    return load_scene(f.name)


def regions(sc, scene, res):
    aux = render(scene, spp=4, integrator="path", seed=99)
    alb, dep = aux.aovs["albedo"][..., :3], aux.aovs["depth"][..., 0]
    sphere = (np.abs(alb - 0.5).sum(-1) > 1e-3) & (alb.sum(-1) > 1e-3)
    cam, la = np.array(sc["camera"]["position"]), np.array(sc["camera"]["look_at"])
    fw = (la - cam) / np.linalg.norm(la - cam)
    rt = np.cross(fw, [0, 1, 0])
    rt /= np.linalg.norm(rt)
    up = np.cross(rt, fw)
    th = math.tan(math.radians(sc["camera"]["fov"]) / 2)
    yy, xx = np.mgrid[0:res, 0:res]
    d = fw + ((2 * (xx + 0.5) / res - 1) * th)[..., None] * rt + ((1 - 2 * (yy + 0.5) / res) * th)[..., None] * up
    p = cam + dep[..., None] * d / np.linalg.norm(d, axis=-1, keepdims=True)
    r, floor = np.hypot(p[..., 0], p[..., 2]), ~sphere
    return {"image": np.ones_like(sphere), "sphere": sphere, "floor": floor,
            "floor<0.2": floor & (r < 0.2) & (dep < 100), "floor>0.2": floor & (r >= 0.2)}


def judge(a):
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    from rtsss.export import to_mitsuba

    sc, scene = build_scene(a)
    opts = {"interface": a.iface} if a.integ == "randomwalk" else {}
    if a.max_depth is not None:
        opts["max_depth"] = a.max_depth
    seeds = range(1, a.batches + 1)
    ours = np.array([render(scene, spp=a.spp, integrator=a.integ, seed=s, **opts).color for s in seeds], float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = to_mitsuba(scene, spp=a.spp, interface=a.iface if a.integ == "randomwalk" else "index_matched",
                       integrator=a.mint, length_scale=a.k)
    ms = mi.load_dict(d)
    theirs = np.array([np.array(mi.render(ms, seed=1000 + s)) for s in seeds], float)
    print(f"# {vars(a)}")
    for name, m in regions(sc, scene, a.res).items():
        if not m.any():
            continue
        o, t = ours[:, m].mean(1), theirs[:, m].mean(1)
        mo, so = o.mean(0), o.std(0, ddof=1) / math.sqrt(len(o))
        mt, st = t.mean(0), t.std(0, ddof=1) / math.sqrt(len(t))
        print(f"{name:10s} " + "  ".join(
            f"{c}: {x:.4f}/{y:.4f} {100 * (x / y - 1):+6.2f}% z {(x - y) / max(math.hypot(p, q), 1e-12):+6.1f}"
            for c, x, y, p, q in zip("RGB", mo, mt, so, st)))


def halfspace():
    from render_util import CoreScene
    from slab_scenes import albedo, slab_scene

    from rtsss import exact

    core = slab_scene(math.inf, 0.0, 1.0, "R")
    core["lights"] = [{"type": "directional", "direction": [0.0, -1.0, 0.0], "irradiance": [1.0, 1.0, 1.0]}]
    want = np.array([x * exact.chandrasekhar_h(1.0, float(x)) ** 2 / (8 * math.pi) for x in albedo(0.0, 1.0)])
    px = render(CoreScene(core), spp=4096, integrator="randomwalk", seed=3, interface="index_matched",
                specular=False, max_depth=64).color.reshape(-1, 3)
    m, se = px.mean(0), px.std(0, ddof=1) / math.sqrt(len(px))
    print("exact", np.round(want, 5), "ours", np.round(m, 5), "+-", np.round(se, 5),
          "z", np.round((m - want) / np.maximum(se, 1e-12), 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--halfspace", action="store_true")
    ap.add_argument("--lights", default="sun,sky")
    ap.add_argument("--nofloor", action="store_true")
    ap.add_argument("--diffuse-sphere", action="store_true")
    ap.add_argument("--integ", default="randomwalk")
    ap.add_argument("--mint", default="volpathmis")
    ap.add_argument("--iface", default="index_matched")
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--batches", type=int, default=8)
    ap.add_argument("--res", type=int, default=24)
    ap.add_argument("--k", type=float, default=250.0, help="Mitsuba length_scale")
    ap.add_argument("--max-depth", type=int, default=None)
    a = ap.parse_args()
    halfspace() if a.halfspace else judge(a)


if __name__ == "__main__":
    main()
