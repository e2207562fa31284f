#!/usr/bin/env python3
"""The method against the certified ground truth, with one material meaning
one thing: rtsss (interface `dielectric`, and its rtxcr mode) against the
random walk through the physical interface it stands for
(`rough_dielectric`: GGX of the material's roughness, refraction, internal
reflection), the specular layer on in both, on

* a thick slab under a uniform sky (also against adding-doubling: exact),
* a thick sphere, front-lit,
* the Lee Perry-Smith head, front-lit and backlit (../shared/assets; skipped
  when absent),
* the default scene's ear-like shell, backlit,
* with --meshes, the watertight bunny (skin) and the dragon (jade), each backlit
  and front-lit.

For each: per-channel error of the object's mean radiance (pixels where the
camera hits the object) with its standard error, the chromaticity error (distance between the
rg-chromaticities of those means), and the per-pixel relative RMSE after
4 x 4 downsampling (blocks entirely on the object), with the walk's own
noise in the same metric for scale.

Both renderers run in --batches independent seeds (--walk-spp and --spp are
the totals): each error's standard error comes from the spread of the batch
means, the walk's and the method's together. Two renders' halves are not
enough for that: the walk through a rough interface under small lights is
heavy-tailed (most of a pixel's light comes in a few samples), and on the
front-lit head two 1024-spp walks agreed to 0.4% where 100 batches put their
mean 1.2% off (docs/validation.md §3, "5.").

    .venv/bin/python bench/method_vs_walk.py [--quick] [--meshes] [--no-slabs] [--options JSON] [--walk-spp N]
        [--spp N] [--batches B] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import asset_scenes  # noqa: E402
from slab_scenes import albedo, slab_scene  # noqa: E402
from study_scenes import shell_scene, sphere_scene  # noqa: E402

from rtsss import exact  # noqa: E402
from rtsss.scene import Scene  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from render_util import CoreScene  # noqa: E402

from rtsss.rendering import render  # noqa: E402

SKIN_MFP = {"type": "subsurface", "transmission_color": [0.85, 0.55, 0.45], "scattering_color": [1.0, 0.35, 0.2],
            "scale": 1e-3, "anisotropy": 0.0, "roughness": 0.4, "ior": 1.4}
METHODS = {"rtsss": dict(interface="dielectric"), "rtxcr": dict(interface="dielectric", rtxcr=True)}
WALK = dict(interface="rough_dielectric")


def scenes(quick: bool, meshes: bool = False):
    px = 32 if quick else 64
    out = {}
    sph = sphere_scene(20.0, pixels=px)
    sph["materials"] = [dict(SKIN_MFP)]
    out["sphere, front-lit"] = sph
    sh = shell_scene(1e-3, pixels=px)
    sh["materials"] = [dict(SKIN_MFP)]
    out["shell, backlit"] = sh
    names = ["head, front-lit", "head, backlit"]
    if meshes:
        names += ["bunny, backlit", "bunny, front-lit", "dragon, backlit", "dragon, front-lit"]
    for name in names:
        d = mesh_scene_dict(name, px)
        if d is not None:
            out[name] = Scene.from_dict(d).to_core()
    return out


def mesh_scene_dict(name, px):
    """The scene dict of one of the mesh scenes ("head, front-lit", "dragon, backlit", ...), or None without
    its mesh. The head as the asset scene (its sphere light moved to the camera's side when front-lit); the
    bunny (skin) and the dragon (jade) alone (no floor) under their asset scene's rig, front-lit with the sphere
    light near the camera, a little above it."""
    mesh, lit = name.split(", ")
    make = {"head": asset_scenes.head_scene, "bunny": asset_scenes.bunny_scene,
            "dragon": asset_scenes.dragon_scene}[mesh]
    d = make(px, px, env=False)
    if d is None:
        return None
    if mesh == "head":
        if lit == "front-lit":
            d["lights"][0]["center"] = [0.35, 0.2, 0.45]
        return d
    d["shapes"] = [s for s in d["shapes"] if s["type"] == "mesh"]
    if lit == "front-lit":
        cam, at = np.array(d["camera"]["position"]), np.array(d["camera"]["look_at"])
        d["lights"][0]["center"] = (at + 0.9 * (cam - at) + np.array([0.05, 0.15, 0.0])).tolist()
    return d


def mask_of(res):
    """Pixels where the camera ray hits something (the depth AOV is 0 where it misses)."""
    dep = res.aovs["depth"][..., 0]
    return np.isfinite(dep) & (dep > 0)


def batched(core, integrator, spp, batches, seed, opts, max_depth=4):
    """`batches` renders of spp // batches each, seeds seed, seed + 1, ...: their images, the object mask (from
    the first), each batch's object mean, and the seconds in all."""
    imgs, secs = [], 0.0
    for i in range(batches):
        r = render(CoreScene(core), spp=max(1, spp // batches), integrator=integrator, seed=seed + i,
                   max_depth=max_depth, **opts)
        if i == 0:
            mask = mask_of(r)
        imgs.append(r.color)
        secs += r.seconds
    imgs = np.array(imgs)
    return imgs, mask, imgs[:, mask].mean(axis=1), secs


def json_options(ap, flag, text):
    """The JSON object of render options given as `flag` (a bench script's --options), or one clear argparse
    error naming the flag and the text."""
    try:
        extra = json.loads(text)
    except json.JSONDecodeError as e:
        ap.error(f"{flag} {text!r}: not JSON ({e.msg})")
    if not isinstance(extra, dict):
        ap.error(f"{flag} {text!r}: expected a JSON object of rtsss options")
    return extra


def ratio_se(bm, br):
    """The standard error of mean(bm) / mean(br) - 1 from two independent sets of batch means."""
    m, r = bm.mean(axis=0), br.mean(axis=0)
    sm, sr = bm.std(axis=0, ddof=1) / math.sqrt(len(bm)), br.std(axis=0, ddof=1) / math.sqrt(len(br))
    return (m / r) * np.sqrt((sm / m) ** 2 + (sr / r) ** 2)


def metrics(img, ref, ref2, mask):
    m, r = img[mask].mean(axis=0), ref[mask].mean(axis=0)
    chrom = lambda c: c[:2] / c.sum()  # noqa: E731
    H, W = mask.shape
    b = 4
    blocks = lambda a: a[:H // b * b, :W // b * b].reshape(H // b, b, W // b, b, -1).mean(axis=(1, 3))  # noqa: E731
    full = blocks(mask[..., None].astype(float))[..., 0] == 1.0
    di, dr, dr2 = blocks(img)[full], blocks(ref)[full], blocks(ref2)[full]
    scale = dr.mean(axis=0)
    rrmse = np.sqrt(((di - dr) ** 2).mean(axis=0)) / scale
    noise = np.sqrt(((dr2 - dr) ** 2).mean(axis=0) / 2) / scale  # one walk's noise, from two walks
    return {"rel": (m / r - 1).tolist(), "chroma": float(np.linalg.norm(chrom(m) - chrom(r))),
            "rrmse": rrmse.tolist(), "walk_noise": noise.tolist(), "blocks": int(full.sum())}


def slab_rows(spp, seed):
    """The thick slab: the method against exact (adding-doubling) and the walk."""
    rows = []
    for g in (0.0, 0.8):
        core = slab_scene(math.inf, g, 1.4, "R")
        want = np.array([exact.slab(a, g, math.inf, 1.4, quad_pts=16).UR1 for a in albedo(g, 1.4)])
        for name, opts in [("randomwalk (smooth)", dict(interface="smooth_dielectric", specular=False)),
                           ("randomwalk (rough)", dict(WALK)), ("rtsss", METHODS["rtsss"]),
                           ("rtxcr", METHODS["rtxcr"])]:
            integ = "randomwalk" if name.startswith("randomwalk") else "rtsss"
            r = render(CoreScene(core), spp=spp, integrator=integ, seed=seed, max_depth=64, **opts)
            px = r.color.reshape(-1, 3).astype(np.float64)
            m, se = px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px))
            rows.append({"scene": f"thick slab, sky, g={g}", "method": name, "exact": want.tolist(),
                         "rel": (m / want - 1).tolist(), "z": ((m - want) / se).tolist()})
            print(f"| thick slab g={g} | {name} | " + " / ".join(f"{100 * e:+.1f}" for e in rows[-1]["rel"])
                  + " |", flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--walk-spp", type=int, default=256)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--slab-spp", type=int, default=1024)
    ap.add_argument("--batches", type=int, default=8, help="independent seeds per renderer (at least 2)")
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    ap.add_argument("--meshes", action="store_true", help="also the bunny and the dragon, backlit and front-lit")
    ap.add_argument("--no-slabs", action="store_true", help="skip the thick slabs")
    ap.add_argument("--options", default="{}", help="JSON: extra rtsss options (e.g. '{\"gap_detour\": false}')")
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    if a.batches < 2 or min(a.walk_spp, a.spp) < a.batches:
        ap.error(f"--batches must be at least 2 and at most --spp and --walk-spp (got {a.batches})")
    t0 = time.time()
    print("| scene | method | error of the mean, % R / G / B |\n|---|---|---|")
    rows = [] if a.no_slabs else slab_rows(a.slab_spp, a.seed)
    extra = json.loads(a.options)
    table = ["| scene | method | mean error, % R / G / B | its standard error, % | chromaticity error | "
             "rRMSE 4x4, % R / G / B | walk noise in it, % |", "|---|---|---|---|---|---|---|"]
    B = a.batches
    for si, (name, core) in enumerate(scenes(a.quick, a.meshes).items()):
        imgs, mask, wb, wsec = batched(core, "randomwalk", a.walk_spp, B, a.seed + 1000 * (2 * si + 1), WALK)
        walk, half = imgs.mean(axis=0), imgs[B // 2:].mean(axis=0)  # (half: the walk's noise in the rRMSE)
        for mi, (mname, opts) in enumerate(METHODS.items()):
            mimgs, _, mb, msec = batched(core, "rtsss", a.spp, B, a.seed + 1000 * (2 * si + 2) + 100 * mi,
                                         {**opts, **extra})
            mt = metrics(mimgs.mean(axis=0), walk, half, mask)
            mt["rel_se"] = ratio_se(mb, wb).tolist()
            rows.append(dict(scene=name, method=mname, walk_seconds=wsec, seconds=msec, **mt))
            table.append(f"| {name} | {mname} | " + " / ".join(f"{100 * e:+.1f}" for e in mt["rel"])
                         + " | " + " / ".join(f"{100 * e:.1f}" for e in mt["rel_se"])
                         + f" | {mt['chroma']:.4f} | " + " / ".join(f"{100 * e:.1f}" for e in mt["rrmse"])
                         + " | " + " / ".join(f"{100 * e:.1f}" for e in mt["walk_noise"]) + " |")
            print(table[-1], flush=True)
    print("\n" + "\n".join(table))
    print(f"\n{time.time() - t0:.0f} s; walk {a.walk_spp} spp, method {a.spp} spp, each in {B} batches; "
          f"seed {a.seed}")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    sys.exit(main())
