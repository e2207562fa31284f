"""Mitsuba 3 as a second judge (docs/mitsuba.md).

Scene mode: renders SCENE with ours (randomwalk and rtsss) and with Mitsuba
(the exported scene, rtsss.export), several independent seeds each, and
prints ours against Mitsuba per cell of a grid and channel, with batch
standard errors (z = difference / its standard error):

    .venv/bin/python bench/judge.py SCENE [--spp 64] [--batches 4] [--grid 4] [--interface NAME]
                                          [--mitsuba-integrator volpathmis] [--variant scalar_rgb] [--length-scale K]

Slab mode: the exact slabs of bench/slab_scenes.py (a 2000-mfp-wide box,
camera along the normal, upper-hemisphere sky: the pixel mean is UR1 from
above, UT1 from below) exported to Mitsuba, behind a null (index-matched)
and a smooth dielectric boundary, against adding-doubling (rtsss.exact.slab)
and our random walk, with standard errors over the 64 independent pixels.
Mitsuba is rendered at the slab's own millimetre scale (length_scale 1) and
at a mean free path of one unit (length_scale 1000):

    .venv/bin/python bench/judge.py --slabs [--paths 2.6e5] [--variant scalar_rgb]

``--variant cuda_ad_rgb`` renders Mitsuba on an NVIDIA GPU (the llvm variants
crash with some system LLVMs; scalar_rgb always works).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from rtsss import exact  # noqa: E402
from rtsss.export import to_mitsuba  # noqa: E402
from rtsss.rendering import render  # noqa: E402


def mitsuba(variant):
    import mitsuba as mi

    mi.set_variant(variant)
    return mi


def render_mitsuba(mi, scene, spp, seeds, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        d = to_mitsuba(scene, spp=spp, **kw)
    s = mi.load_dict(d)
    return np.asarray([np.array(mi.render(s, seed=int(seed))) for seed in seeds], np.float64)


def render_ours(scene, integrator, spp, seeds, **opts):
    return np.asarray([render(scene, spp=spp, integrator=integrator, seed=int(seed), **opts).color
                       for seed in seeds], np.float64)


def cells(imgs, n):
    """(batches, n*n, 3) cell means of an n x n grid."""
    _, h, w, _ = imgs.shape
    ys, xs = np.array_split(np.arange(h), n), np.array_split(np.arange(w), n)
    return np.stack([imgs[:, y][:, :, x].mean(axis=(1, 2)) for y in ys for x in xs], axis=1)


def mean_se(batches):
    return batches.mean(axis=0), batches.std(axis=0, ddof=1) / math.sqrt(len(batches))


# ------------------------------------------------------------------------------------------------ scene mode
def judge_scene(a):
    from rtsss.scene import load_scene

    mi = mitsuba(a.variant)
    scene = load_scene(a.scene)
    seeds = range(1, a.batches + 1)
    t0 = time.time()
    theirs = render_mitsuba(mi, scene, a.spp, [1000 + s for s in seeds], interface=a.interface,
                            integrator=a.mitsuba_integrator, length_scale=a.length_scale)
    t_mi = time.time() - t0
    iface = a.interface or scene.integrator_options.get("interface", "diffuse")
    results = {}
    for integ in ("randomwalk", "rtsss"):
        opts = {"interface": iface} if iface in ("index_matched", "smooth_dielectric", "rough_dielectric") \
            or integ == "rtsss" else {}
        if integ == "rtsss" and iface in ("index_matched", "smooth_dielectric", "rough_dielectric"):
            opts = {"interface": "diffuse" if iface == "index_matched" else "dielectric"}
        t0 = time.time()
        results[integ] = (render_ours(scene, integ, a.spp, seeds, threads=a.threads, **opts), time.time() - t0, opts)
    mb, sb = mean_se(cells(theirs, a.grid))
    print(f"# {a.scene}: {a.grid}x{a.grid} cells, {a.batches} seeds x {a.spp} spp each; "
          f"Mitsuba {a.mitsuba_integrator} ({a.variant}) {t_mi:.1f} s, interface {iface}")
    for integ, (imgs, sec, opts) in results.items():
        print(f"# ours {integ} {opts} {sec:.1f} s")
    print("| cell | ch | Mitsuba | randomwalk (diff %, z) | rtsss (diff %, z) |")
    print("|---|---|---|---|---|")
    rows = []
    for c in range(a.grid * a.grid):
        for ch, name in enumerate("RGB"):
            line = f"| {c // a.grid},{c % a.grid} | {name} | {mb[c, ch]:.4f} ± {sb[c, ch]:.4f} |"
            for integ in results:
                mo, so = mean_se(cells(results[integ][0], a.grid))
                se = math.hypot(so[c, ch], sb[c, ch])
                z = (mo[c, ch] - mb[c, ch]) / se if se > 0 else 0.0
                rel = 100 * (mo[c, ch] / mb[c, ch] - 1) if mb[c, ch] > 0 else 0.0
                line += f" {mo[c, ch]:.4f} ± {so[c, ch]:.4f} ({rel:+.2f}%, {z:+.1f}) |"
                rows.append((integ, z))
            print(line)
    for integ in results:
        z = np.array([z for i, z in rows if i == integ])
        tot_o = results[integ][0].mean(axis=(1, 2))
        tot_b = theirs.mean(axis=(1, 2))
        mo, so = mean_se(tot_o)
        m2, s2 = mean_se(tot_b)
        print(f"{integ}: whole image ours/Mitsuba - 1 = "
              + " / ".join(f"{100 * (x / y - 1):+.2f}% (z {(x - y) / math.hypot(p, q):+.1f})"
                           for x, y, p, q in zip(mo, m2, so, s2))
              + f"; max |z| over cells {np.abs(z).max():.1f}")


# ------------------------------------------------------------------------------------------------ slab mode
def slab_study(a):
    from render_util import CoreScene
    from slab_scenes import albedo, slab_scene

    mi = mitsuba(a.variant)
    spp = max(16, int(a.paths / 64))
    print(f"# exact slabs (bench/slab_scenes.py), g = 0, {spp * 64} paths a case, SE over the 64 pixels; "
          f"Mitsuba {a.variant}")
    print("| boundary | b (mfp) | side | exact R G B | ours randomwalk, % (z) | Mitsuba volpath, mm scale, % (z) "
          "| Mitsuba volpath, mfp = 1 unit, % (z) | Mitsuba volpathmis, mfp = 1 unit, % (z) |")
    print("|---|---|---|---|---|---|---|---|")
    seed = 11
    for mi_iface, ours_iface, n in (("null", "index_matched", 1.0), ("dielectric", "smooth_dielectric", 1.4)):
        for b in (0.5, 2.0, 20.0, math.inf):
            for side in ("R", "T"):
                if math.isinf(b) and side == "T":
                    continue
                seed += 1
                core = slab_scene(b, 0.0, n, side)
                want = np.array([(lambda r: r.UR1 if side == "R" else r.UT1)(
                    exact.slab(x, 0.0, b, n, quad_pts=16 if n == 1.0 else 32)) for x in albedo(0.0, n)])
                cols = []
                px = render(CoreScene(core), spp=spp, integrator="randomwalk", seed=seed, threads=a.threads,
                            interface=ours_iface, specular=False, max_depth=64).color.reshape(-1, 3)
                cols.append(px)
                for integ, k in (("volpath", 1.0), ("volpath", 1000.0), ("volpathmis", 1000.0)):
                    img = render_mitsuba(mi, CoreScene(core), spp, [seed], interface=ours_iface, integrator=integ,
                                         length_scale=k)
                    cols.append(img[0].reshape(-1, 3))
                cells_txt = []
                for px in cols:
                    m, se = px.mean(axis=0), px.std(axis=0, ddof=1) / math.sqrt(len(px))
                    cells_txt.append(" / ".join(
                        f"{100 * (x / w - 1):+.2f} ({(x - w) / s:+.1f})" if w > 1e-3 else f"{x:.1e} vs {w:.1e}"
                        for x, w, s in zip(m, want, np.maximum(se, 1e-12))))
                bt = "inf" if math.isinf(b) else f"{b:g}"
                print(f"| {mi_iface} (n {n:g}) | {bt} | {side} | {' '.join(f'{w:.4f}' for w in want)} | "
                      + " | ".join(cells_txt) + " |", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", nargs="?", help="scene file (scene mode)")
    ap.add_argument("--slabs", action="store_true", help="the exact-slab study instead of a scene")
    ap.add_argument("--variant", default="scalar_rgb", help="Mitsuba variant (scalar_rgb; cuda_ad_rgb on a GPU)")
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel per seed (scene mode)")
    ap.add_argument("--batches", type=int, default=4, help="independent seeds per renderer (scene mode)")
    ap.add_argument("--grid", type=int, default=4, help="cells per side (scene mode)")
    ap.add_argument("--interface", help="subsurface boundary (default: the scene's)")
    ap.add_argument("--mitsuba-integrator", default="volpathmis", help="volpathmis (default) or volpath")
    ap.add_argument("--length-scale", type=float, default=1.0, help="Mitsuba units per scene unit")
    ap.add_argument("--paths", type=float, default=2.6e5, help="paths per slab case (slab mode)")
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    if a.slabs:
        slab_study(a)
    elif a.scene:
        judge_scene(a)
    else:
        ap.error("give a SCENE or --slabs")


if __name__ == "__main__":
    main()
