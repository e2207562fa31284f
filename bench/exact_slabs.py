"""The random walk (and the rtsss method) against exact slabs: every
interface, g and optical thickness, in reflection (UR1) and transmission
(UT1), against adding-doubling (rtsss.exact.slab), with the set-up of
bench/slab_scenes.py. Prints a Markdown table (and JSON with --json).

    .venv/bin/python bench/exact_slabs.py [--device cuda] [--paths 4e6] [--json out.json] [--quick]

tests/test_exact_slabs.py runs a subset of these cases in CI; this is the
whole matrix, at more samples (docs/validation.md quotes it).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import time

import numpy as np

from slab_scenes import albedo, slab_scene
from rtsss import exact
from rtsss.rendering import render

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1] / "tests"))
from render_util import CoreScene  # noqa: E402

THICKNESS = (0.5, 1.0, 2.0, 5.0, 20.0, math.inf)
GS = (-0.3, 0.0, 0.8)
IORS = (1.0, 1.33, 1.4, 1.5)


def measure(core, integrator, spp, seed, device, **opts):
    r = render(CoreScene(core), spp=spp, integrator=integrator, seed=seed, device=device, **opts)
    px = r.color.reshape(-1, 3).astype(np.float64)
    return px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px)), r.seconds


def walk_row(b, g, n, side, paths, device, seed):
    want = np.array([(lambda r: r.UR1 if side == "R" else r.UT1)(exact.slab(a, g, b, n, quad_pts=16))
                     for a in albedo(g, n)])
    interface = "index_matched" if n == 1.0 else "smooth_dielectric"
    spp = max(16, int(paths / 64))
    m, se, sec = measure(slab_scene(b, g, n, side), "randomwalk", spp, seed, device, interface=interface,
                         specular=False, max_depth=64)
    return {"integrator": "randomwalk", "interface": interface, "b": b, "g": g, "ior": n, "side": side,
            "exact": want.tolist(), "mean": m.tolist(), "se": se.tolist(), "seconds": sec,
            "rel": ((m - want) / want).tolist(), "z": ((m - want) / se).tolist()}


METHOD_THICKNESS = (0.5, 1.0, 2.0, 5.0, math.inf)


def method_row(g, n, paths, device, seed, b=math.inf, side="R", **opts):
    """rtsss on a slab, the interface matching the exact one as closely as it can:
    diffuse (no Fresnel) against index matched, dielectric (GGX layer and Fresnel) against smooth."""
    want = np.array([(lambda r: r.UR1 if side == "R" else r.UT1)(exact.slab(a, g, b, n, quad_pts=16 if n == 1 else 32))
                     for a in albedo(g, n)])
    interface, spec = ("diffuse", False) if n == 1.0 else ("dielectric", True)
    m, se, sec = measure(slab_scene(b, g, n, side), "rtsss", max(16, int(paths / 64)), seed, device,
                         interface=interface, specular=spec, max_depth=64, **opts)
    return {"integrator": "rtsss" + ("".join(f" {k}={v}" for k, v in opts.items())), "interface": interface,
            "b": b, "g": g, "ior": n, "side": side,
            "exact": want.tolist(), "mean": m.tolist(), "se": se.tolist(), "seconds": sec,
            "rel": ((m - want) / want).tolist(), "z": ((m - want) / se).tolist()}


def table(rows):
    out = ["| integrator | interface | n | g | b (mfp) | side | exact R G B | walk - exact, % (z) R / G / B |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d = " / ".join(f"{100 * e:+.2f} ({z:+.1f})" for e, z in zip(r["rel"], r["z"]))
        ex = " ".join(f"{v:.4f}" for v in r["exact"])
        b = "inf" if math.isinf(r["b"]) else f"{r['b']:g}"
        out.append(f"| {r['integrator']} | {r['interface']} | {r['ior']:g} | {r['g']:g} | {b} | {r['side']} | {ex} | {d} |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--paths", type=float, default=1e6, help="paths per case (64 pixels)")
    ap.add_argument("--json", help="write the rows as JSON")
    ap.add_argument("--quick", action="store_true", help="one g and two interfaces only")
    ap.add_argument("--method-only", action="store_true", help="only the rtsss rows (slabs of 0.5-5 mfp and thick)")
    ap.add_argument("--without-thin-slab", action="store_true", help="rtsss rows also with thin_slab=False")
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    ap.add_argument("--max-seconds", type=float, default=math.inf, help="stop starting new cases after this")
    a = ap.parse_args()
    gs, iors = ((0.0,), (1.0, 1.4)) if a.quick else (GS, IORS)
    rows, t0 = [], time.time()
    for i, (n, g, b, side) in enumerate(itertools.product(iors, gs, THICKNESS, ("R", "T"))):
        if a.method_only:
            break
        if math.isinf(b) and side == "T":
            continue
        if time.time() - t0 > a.max_seconds:
            print(f"(stopped after {a.max_seconds:g} s: {len(rows)} cases)", flush=True)
            break
        rows.append(walk_row(b, g, n, side, a.paths, a.device, a.seed + i))
        print(table(rows[-1:]).splitlines()[-1], flush=True)  # each row as it comes (a long run may be cut)
    method_cases = [(n, g, b, s) for n, g in itertools.product(iors, gs) for b in METHOD_THICKNESS
                    for s in ("R", "T") if not (math.isinf(b) and s == "T")]
    for j, (n, g, b, s) in enumerate(method_cases):
        rows.append(method_row(g, n, a.paths, a.device, a.seed + 1000 + j, b, s))
        print(table(rows[-1:]).splitlines()[-1], flush=True)
        if a.without_thin_slab:
            rows.append(method_row(g, n, a.paths, a.device, a.seed + 2000 + j, b, s, thin_slab=False))
            print(table(rows[-1:]).splitlines()[-1], flush=True)
    walk = [r for r in rows if r["integrator"] == "randomwalk"]
    if not walk:
        print("\n" + table(rows))
        return
    # Values below 1e-4 (transmission through 20 mfp of the bluest channel: 1e-9) are rare events
    # that a few 10^5 paths cannot resolve: they are held to an absolute 1e-4 and left out of the z
    # statistics; relative errors are quoted for values above 0.01 only.
    ok = sum(all(abs(m - w) <= max(3 * s, 0.005 * w, 1e-4) for m, s, w in zip(r["mean"], r["se"], r["exact"]))
             for r in walk)
    z = np.array([z for r in walk for z, w in zip(r["z"], r["exact"]) if w > 1e-3])
    rel = np.array([e for r in walk for e, w in zip(r["rel"], r["exact"]) if w > 0.01])
    print("\n" + table(rows))
    print(f"\nrandomwalk: {len(walk)} cases, {ok} within 3 standard errors, 0.5% or 1e-4 in every channel; "
          f"over the {len(z)} channels with exact > 1e-3: |z| max {np.abs(z).max():.2f}, mean z {z.mean():+.2f}; "
          f"max |error| {100 * np.abs(rel).max():.2f}% (values > 0.01); "
          f"{a.paths:.0f} paths a case on {a.device}, {time.time() - t0:.0f} s")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1, default=float)


if __name__ == "__main__":
    main()
