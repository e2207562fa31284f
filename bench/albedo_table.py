#!/usr/bin/env python3
"""Generates include/rtsss/albedo_map_data.h: the boundary-aware colour
mapping of docs/theory.md §2, by adding-doubling (iadpython).

What the table inverts. A thick (semi-infinite) flat slab of single-
scattering albedo ``alpha``, Henyey-Greenstein ``g`` and index ``n`` under
a smooth interface, lit by uniform white light, reflects ``URU(alpha)``;
``R_s = URU(0)`` is the interface's own reflection. The material's colour
is the subsurface part, normalised by the light the interface lets in:

    C(alpha; n, g) = (URU(alpha) - R_s) / (1 - R_s).

For n = 1 this is the index-matched albedo that Kulla and Conty's fit
inverts. The table stores, on nodes in ``x = kulla_conty_s(C) / kulla_conty_s(0)``
(the index-matched fit's variable, so that n = 1 is nearly the identity),
placed at x = 1 - (1 - t)^2 for t uniform (dense at the dark end),
``y = sqrt((1 - alpha) / (1 - g alpha))``, the same variable for the albedo
that inverts C at this (n, g). A renderer interpolates y with 4-point
Lagrange weights in n and g once per material, then linearly in t
(rtsss/material.h).

Numerics. iadpython's ``URU`` converges with the quadrature for n > 1
(Radau split at the critical angle); for n = 1 its Gauss quadrature breaks
down above 24 points near alpha = 1 (0.9285 instead of 0.92971 at alpha =
0.999, against Chandrasekhar's H-function), so n = 1 uses 16 points, which
match the H-function to 6 digits (tests/test_albedo_map.py). alpha = 1
gives C = 1 exactly (a lossless half-space returns all light).

Usage:
    python bench/albedo_table.py                # writes the header, prints the error
    python bench/albedo_table.py --check        # only measures the shipped table
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import time

import numpy as np

IORS = [1.0, 1.05, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 2.0, 2.25, 2.5, 2.75, 3.0]
GS = [-0.99, -0.97, -0.95, -0.9, -0.85] + [round(-0.8 + 0.1 * i, 2) for i in range(17)] + [0.85, 0.9, 0.95, 0.97, 0.99]
G_LINEAR = 0.95  # |g| beyond this: linear in g between its (dense) nodes
NODES = 65
HEADER = os.path.join(os.path.dirname(__file__), "..", "include", "rtsss", "albedo_map_data.h")
CACHE = os.path.join(os.path.dirname(__file__), "..", "out", "albedo_forward.npz")


def node_x(t):
    """The x of node parameter t in [0, 1]: x = 1 - (1 - t)^2, dense at the
    dark end (x -> 1), where a strongly forward-scattering medium packs
    albedos 0..0.5 into colours below 0.01."""
    return 1.0 - (1.0 - np.asarray(t, dtype=float)) ** 2


def node_t(x):
    return 1.0 - np.sqrt(np.clip(1.0 - np.asarray(x, dtype=float), 0.0, 1.0))


def kc_s(c):
    c = np.asarray(c, dtype=float)
    return np.clip(4.09712 + 4.20863 * c - np.sqrt(9.59217 + 41.6808 * c + 17.7126 * c * c), 0.0, 1.0)


def xhat(c):
    """The table's colour variable: kulla_conty_s(c) / kulla_conty_s(0), so
    that c = 0 is exactly 1 (the fit itself gives s(0) = 0.9999971)."""
    return kc_s(c) / kc_s(0.0)


def quad_pts(n: float) -> int:
    return 16 if n == 1.0 else 32


def uru(alpha: float, g: float, n: float) -> float:
    import iadpython
    s = iadpython.Sample(a=float(alpha), b=np.inf, g=float(g), n=float(n), n_above=1.0, n_below=1.0,
                         quad_pts=quad_pts(n))
    return float(s.rt()[2])


def color(alpha: float, g: float, n: float, rs: float | None = None) -> float:
    """C(alpha; n, g) by adding-doubling (rs: URU(0), if known)."""
    if alpha >= 1.0:
        return 1.0
    rs = uru(0.0, g, n) if rs is None else rs
    return (uru(alpha, g, n) - rs) / (1.0 - rs)


def alpha_of(y, g):
    y2 = np.asarray(y, dtype=float) ** 2
    return (1.0 - y2) / (1.0 - g * y2)


def forward(args):
    """The forward C of one (n, g) on a dense y grid clustered at both ends
    (y -> 0: alpha -> 1; y -> 1: alpha -> 0)."""
    n, g = args
    u = np.linspace(0.0, 1.0, 257)
    y = 0.5 * (1.0 - np.cos(np.pi * u))
    rs = uru(0.0, g, n)
    C = np.array([color(float(a), g, n, rs) for a in alpha_of(y, g)])
    C[-1] = 0.0
    return y, C


def invert(y, C):
    """y at the NODES x-nodes, by monotone interpolation of the forward data."""
    from scipy.interpolate import PchipInterpolator
    x = xhat(C)  # increasing with y
    keep = np.concatenate([[True], np.diff(x) > 1e-12])
    f = PchipInterpolator(x[keep], y[keep])
    out = np.clip(f(node_x(np.linspace(0.0, 1.0, NODES))), 0.0, 1.0)
    out[0], out[-1] = 0.0, 1.0
    return out


def row(args):
    """y at the NODES x-nodes for one (n, g)."""
    return invert(*forward(args))


def lagrange4(nodes, v, linear_beyond=None):
    """First index and weights of the 4-point Lagrange interpolation at v
    (rtsss::make_albedo_map does the same). With linear_beyond = L, the
    intervals beyond +-L are linear and no cubic stencil reaches past +-L:
    the rows change fast as |g| -> 1, and a cubic through them rang by 2-4%."""
    k = len(nodes)
    v = min(max(v, nodes[0]), nodes[-1])
    i = 0
    while i < k - 2 and v > nodes[i + 1]:
        i += 1
    lo, hi = 0, k - 4
    if linear_beyond is not None:
        inner = [j for j, x in enumerate(nodes) if abs(x) <= linear_beyond + 1e-6]
        if nodes[i] < -linear_beyond - 1e-6 or nodes[i + 1] > linear_beyond + 1e-6:
            t = (v - nodes[i]) / (nodes[i + 1] - nodes[i])
            first = min(max(i - 1, 0), k - 4)
            w = [0.0, 0.0, 0.0, 0.0]
            w[i - first], w[i + 1 - first] = 1.0 - t, t
            return first, w
        lo, hi = inner[0], inner[-1] - 3
    i0 = min(max(i - 1, lo), hi)
    xs = nodes[i0:i0 + 4]
    w = [np.prod([(v - xs[m]) / (xs[j] - xs[m]) for m in range(4) if m != j]) for j in range(4)]
    return i0, w


def raw_row(table, n, g):
    """The table's rows at (n, g), before make_albedo_map makes them monotone."""
    ni, wn = lagrange4(IORS, n)
    gi, wg = lagrange4(GS, g, linear_beyond=G_LINEAR)
    return sum(wn[a] * wg[b] * table[ni + a, gi + b] for a in range(4) for b in range(4))


def monotone(r):
    """As make_albedo_map finishes a row: clipped to [0, 1], non-decreasing, 0 and 1 at the ends."""
    r = np.clip(np.maximum.accumulate(r), 0.0, 1.0)
    r[0], r[-1] = 0.0, 1.0
    return r


def map_row(table, n, g):
    return monotone(raw_row(table, n, g))


def lookup(table, c, n, g):
    """The renderer's lookup (rtsss/material.h AlbedoMap), in numpy:
    single-scattering albedo for colour c at ior n and anisotropy g."""
    return row_lookup(map_row(table, n, g), c, g)


def row_lookup(r, c, g):
    """AlbedoMap::single_scattering_albedo of the row r (65 nodes of y)."""
    u = node_t(xhat(c)) * (NODES - 1)
    i = min(int(u), NODES - 2)
    t = u - i
    y = (1 - t) * r[i] + t * r[i + 1]
    return float(alpha_of(y, g))


def measure(table, seed: int, count: int, workers: int):
    """Round trip through adding-doubling at random (c, n, g) off the nodes."""
    rng = np.random.default_rng(seed)
    cs = np.concatenate([rng.uniform(0.02, 1.0, count - count // 4), 10 ** rng.uniform(-3, np.log10(0.02), count // 4)])
    ns = rng.uniform(1.0, 3.0, count)
    gs = rng.uniform(GS[0], GS[-1], count)
    alphas = [lookup(table, c, n, g) for c, n, g in zip(cs, ns, gs)]
    with mp.Pool(workers) as pool:
        back = np.array(pool.starmap(color, zip(alphas, gs, ns)))
    rel = np.abs(back - cs) / cs
    return cs, ns, gs, back, rel


def write_header(table, err):
    lines = [
        "// rtsss/albedo_map_data.h - GENERATED by bench/albedo_table.py; do not edit.",
        "// The boundary-aware colour mapping's table (docs/theory.md §2): for each ior",
        "// of kAlbedoMapIors and anisotropy of kAlbedoMapGs, the albedo variable",
        "// y = sqrt((1 - alpha) / (1 - g alpha)) at kAlbedoMapNodes nodes x = 1 - (1 - t)^2,",
        "// t uniform in [0, 1], of x = kulla_conty_s(colour) / kulla_conty_s(0), from adding-doubling (iadpython)",
        "// of a semi-infinite slab under a smooth interface. rtsss/material.h (AlbedoMap,",
        "// make_albedo_map) reads it: cubic (4-point Lagrange) in ior and g (linear in g beyond",
        "// +-0.95, nodes to +-0.99), linear in t.",
        f"// Forward data: {len(IORS) * len(GS)} rows of 257 albedos. Measured round-trip error of the map at",
        f"// {err['count']} random (colour, ior, g) off the nodes (seed {err['seed']}): colour in",
        f"// [0.02, 1]: max {100 * err['max']:.2f}% (mean {100 * err['mean']:.3f}%); colour in [0.001, 0.02]:",
        f"// max {100 * err['max_dark']:.2f}%.",
        "#pragma once",
        "",
        "namespace rtsss {",
        "",
        f"constexpr int kAlbedoMapNodes = {NODES};",
        f"constexpr int kAlbedoMapIorCount = {len(IORS)};",
        f"constexpr int kAlbedoMapGCount = {len(GS)};",
        "inline constexpr float kAlbedoMapIors[kAlbedoMapIorCount] = {" + ", ".join(f"{v:.2f}f" for v in IORS) + "};",
        "inline constexpr float kAlbedoMapGs[kAlbedoMapGCount] = {" + ", ".join(f"{v:.2f}f" for v in GS) + "};",
        "// [ior][g][node]",
        "inline constexpr float kAlbedoMapTable[kAlbedoMapIorCount][kAlbedoMapGCount][kAlbedoMapNodes] = {",
    ]
    for i, n in enumerate(IORS):
        lines.append(f"    {{  // ior {n:g}")
        for j, g in enumerate(GS):
            vals = ", ".join(f"{v:.6f}f" for v in table[i, j])
            lines.append(f"        {{{vals}}},  // g {g:g}")
        lines.append("    },")
    lines += ["};", "", "}  // namespace rtsss", ""]
    with open(HEADER, "w") as f:
        f.write("\n".join(lines))


def read_header():
    import re
    text = open(HEADER).read()
    body = text.split("kAlbedoMapTable[kAlbedoMapIorCount][kAlbedoMapGCount][kAlbedoMapNodes] = {")[1]
    vals = np.array([float(v) for v in re.findall(r"([0-9.]+)f", body)])
    return vals.reshape(len(IORS), len(GS), NODES)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="only measure the shipped table")
    ap.add_argument("--count", type=int, default=400, help="random round-trip checks")
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--fresh", action="store_true", help="recompute the forward data even if cached (out/)")
    a = ap.parse_args(argv)
    seed = a.seed if a.seed is not None else int(np.random.SeedSequence().entropy % 2**31)
    t0 = time.time()
    if a.check:
        table = read_header()
    else:
        keys = [(n, g) for n in IORS for g in GS]
        cached = {}
        if os.path.exists(CACHE) and not a.fresh:
            z = np.load(CACHE)
            cached = {tuple(k): (y, C) for k, y, C in zip(z["keys"], z["y"], z["C"])}
        todo = [k for k in keys if k not in cached]
        print(f"forward data: {len(keys) - len(todo)} rows cached ({os.path.normpath(CACHE)}), {len(todo)} to compute",
              flush=True)
        if todo:
            with mp.Pool(a.workers) as pool:
                cached.update(zip(todo, pool.map(forward, todo)))
            os.makedirs(os.path.dirname(CACHE), exist_ok=True)
            ks = list(cached)
            np.savez(CACHE, keys=np.array(ks), y=np.array([cached[k][0] for k in ks]),
                     C=np.array([cached[k][1] for k in ks]))
        fw = [cached[k] for k in keys]
        table = np.array([invert(y, C) for y, C in fw]).reshape(len(IORS), len(GS), NODES)
    seconds = time.time() - t0
    cs, ns, gs, back, rel = measure(table, seed, a.count, a.workers)
    bright = cs >= 0.02
    err = dict(count=a.count, seed=seed, max=rel[bright].max(), mean=rel[bright].mean(), max_dark=rel[~bright].max())
    worst = np.argmax(np.where(bright, rel, 0))
    print(f"seed {seed}: colour >= 0.02: max {100 * err['max']:.3f}%, mean {100 * err['mean']:.4f}% "
          f"(worst c={cs[worst]:.4f} n={ns[worst]:.3f} g={gs[worst]:.3f} -> {back[worst]:.4f}); "
          f"colour < 0.02: max {100 * err['max_dark']:.3f}%")
    if not a.check:
        write_header(table, err)
        print(f"wrote {os.path.normpath(HEADER)} ({seconds:.0f} s)")


if __name__ == "__main__":
    sys.exit(main())
