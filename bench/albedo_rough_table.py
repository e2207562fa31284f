#!/usr/bin/env python3
"""Generates include/rtsss/albedo_map_rough_data.h: the rough interface's part
of the boundary-aware colour mapping (docs/theory.md §2.3).

What it adds. bench/albedo_table.py inverts the colour C(alpha; n, g) that a
semi-infinite slab shows behind a *smooth* interface. Behind a rough GGX
interface of roughness r the slab shows more (less total internal reflection
lets more light out), up to +7% at r = 0.8, n = 1.4. This table holds the
change of the map's albedo variable y = sqrt((1 - alpha) / (1 - g alpha))
from the smooth row to the rough one, dy(n, g, r), at every 4th node of the
map (17 of 65, linear in t between them); rtsss::make_albedo_map(n, g, r)
adds it to the smooth row.

How C is computed: adding the rough interface to the medium, exactly but for
the discretisation of angle and the interface's noise. With uniform
illumination of a plane-parallel slab only the azimuth average of every
operator matters, so the problem is one of direction cosines:

* the medium (index-matched to itself, semi-infinite, albedo alpha, HG g):
  its reflection matrix from iadpython (adding-doubling) on its 24-point
  Radau quadrature, as a flux-transfer matrix F[i, j] between the cells of
  that quadrature (cell i: the cosines whose 2 mu d mu measure is node i's
  weight);
* the interface, between the same cells: the flux it transmits in under
  uniform light from outside (t_in), the flux it reflects back down from
  light arriving from inside (R_int) and the flux it lets out (t_out), each
  by Monte Carlo of the whole Smith GGX microsurface, bounce by bounce
  (lib.microsurface_dielectric_walk, Heitz et al. 2016), so its multiple
  scattering and its split into reflection and transmission are exact;
* the light that comes back up: u = (I - F R_int)^-1 F t_in, and
  URU = R_0 + t_out . u, C = (URU - R_0) / (1 - R_0) with R_0 the interface's
  own reflection.

The same cells with a smooth Fresnel interface (sampled exactly) give the
smooth row; dy is rough minus smooth through the same cells, so the
discretisation largely cancels. Measured: the smooth interface through these
cells reproduces adding-doubling's smooth colour within 0.03% (16 cells) and
0.005% (24 cells); the rough one matches exact.rough_half_space's Monte Carlo
within 1.5 standard errors at r = 0.4 and 0.8 (one run), and
tests/test_albedo_map_rough.py holds the shipped map to it (1% plus 3
standard errors).

Usage:
    python bench/albedo_rough_table.py            # writes the header, prints the error
    python bench/albedo_rough_table.py --check    # only measures the shipped table
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import re
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import albedo_table as smooth  # noqa: E402

IORS = smooth.IORS                     # the smooth table's (n = 1: no interface, dy = 0)
GS = smooth.GS                         # the smooth table's; the rough rows change fast with g below 0 at high n
ROUGH = [round(0.1 * i, 1) for i in range(1, 11)]   # r = 0 is the smooth row (dy = 0)
STRIDE = 4                             # dy at every 4th node of the map
DNODES = (smooth.NODES - 1) // STRIDE + 1
QUAD = 24                              # cells (iadpython's n = 1 Radau quadrature; exact to 24 points)
WALKS = 100_000                        # microsurface walks per cell
HEADER = os.path.join(os.path.dirname(__file__), "..", "include", "rtsss", "albedo_map_rough_data.h")
CACHE = os.path.join(os.path.dirname(__file__), "..", "out", "albedo_rough_medium.npz")


def cells():
    """The quadrature's cosines, 2 mu w weights and cell edges in mu."""
    import iadpython
    s = iadpython.Sample(a=0.5, b=np.inf, g=0.0, n=1.0, quad_pts=QUAD)
    s.update_quadrature()
    c = np.concatenate([[0.0], np.cumsum(s.twonuw)])
    c[-1] = 1.0
    return s.nu, s.twonuw, np.sqrt(c)


def medium(alpha: float, g: float) -> np.ndarray:
    """F[i, j]: the flux the semi-infinite medium sends up into cell i per unit flux down in cell j."""
    import iadpython
    s = iadpython.Sample(a=float(alpha), b=np.inf, g=float(g), n=1.0, n_above=1.0, n_below=1.0, quad_pts=QUAD)
    s.update_quadrature()
    R = s.rt_matrices()[0]
    return s.twonuw[:, None] * R


def _in_cell(rng, edges, j, m):
    """m cosines in cell j, flux-weighted (density proportional to mu)."""
    return np.sqrt(edges[j] ** 2 + rng.random(m) * (edges[j + 1] ** 2 - edges[j] ** 2))


def interface(n: float, roughness: float, seed: int, walks: int = WALKS):
    """(R_0, t_in, R_int, t_out) of the interface between the cells; roughness 0: smooth Fresnel, exactly."""
    from rtsss import lib
    rng = np.random.default_rng(seed)
    _, _, edges = cells()
    k = len(edges) - 1
    a = float(np.asarray(lib.roughness_to_alpha(roughness)).ravel()[0]) if roughness > 0 else 0.0

    def cross(eta, mu):  # (|cosine| after the interface, transmitted)
        if a == 0.0:
            f = np.asarray(lib.fresnel_dielectric(mu, eta)).ravel()
            through = rng.random(len(mu)) >= f
            sin2 = (1 - mu * mu) / (eta * eta)
            return np.where(through, np.sqrt(np.clip(1 - sin2, 0, 1)), mu), through & (sin2 < 1)
        s = np.sqrt(np.maximum(0.0, 1.0 - mu * mu))
        wo = np.stack([s, np.zeros_like(s), mu], -1).astype(np.float32)
        w, _, t = lib.microsurface_dielectric_walk(a, a, eta, wo, float(rng.integers(1 << 24)),
                                                   np.arange(len(mu), dtype=np.float32))
        return np.abs(np.asarray(w)[:, 2]).astype(float), np.asarray(t).ravel() > 0.5

    def bins(z):
        return np.clip(np.searchsorted(edges, z) - 1, 0, k - 1)

    r_int, t_out = np.zeros((k, k)), np.zeros(k)
    for j in range(k):
        z, through = cross(1.0 / n, _in_cell(rng, edges, j, walks))
        r_int[:, j] = np.bincount(bins(z[~through]), minlength=k)[:k] / walks
        t_out[j] = through.mean()
    z, through = cross(n, np.sqrt(rng.random(4 * walks)))
    t_in = np.bincount(bins(z[through]), minlength=k)[:k] / (4 * walks)
    return float((~through).mean()), t_in, r_int, t_out


def shown(F, ops) -> float:
    """C of the medium F behind the interface ops."""
    r0, t_in, r_int, t_out = ops
    u = np.linalg.solve(np.eye(len(t_in)) - F @ r_int, F @ t_in)
    return float(t_out @ u) / (1.0 - r0)


def _medium_row(g):
    u = np.linspace(0.0, 1.0, 257)
    y = 0.5 * (1.0 - np.cos(np.pi * u))
    return y, np.array([medium(a, g) if a < 1 else np.zeros((QUAD, QUAD)) for a in smooth.alpha_of(y, g)])


def medium_rows(workers: int, fresh: bool):
    if os.path.exists(CACHE) and not fresh:
        z = np.load(CACHE)
        if list(z["gs"]) == GS and z["F"].shape[-1] == QUAD:
            return z["y"], z["F"]
    with mp.Pool(workers) as pool:
        rows = pool.map(_medium_row, GS)
    y, F = rows[0][0], np.array([r[1] for r in rows])
    os.makedirs(os.path.dirname(CACHE), exist_ok=True)
    np.savez(CACHE, gs=np.array(GS), y=y, F=F)
    return y, F


def rough_rows(y, F, n, roughness, seed):
    """The map rows (65 nodes of y) for every g of F (F[gi]: medium_rows' matrices of one g), smooth and rough,
    through the same cells."""
    out = []
    for r in (0.0, roughness):
        ops = interface(n, r, seed + (0 if r == 0 else 1))
        rows = []
        for Fg in F:
            C = np.array([1.0 if k == 0 else shown(Fg[k], ops) for k in range(len(y))])
            C[-1] = 0.0
            rows.append(smooth.invert(y, np.minimum.accumulate(C)))
        out.append(np.array(rows))
    return out


def _pair(args):
    y, F, n, r, seed = args
    s, q = rough_rows(y, F, n, r, seed)
    return (q - s)[:, ::STRIDE]


def dy_at(table, n, g, roughness):
    """dy at the map's 65 nodes for (n, g, roughness), as rtsss::make_albedo_map interpolates it: with the
    smooth table's weights in n and g (cubic; linear in g beyond +-0.95), linear in roughness^2 (0 at
    roughness 0) and in t between its nodes."""
    ni, wn = smooth.lagrange4(IORS, n)
    gi, wg = smooth.lagrange4(GS, g, linear_beyond=smooth.G_LINEAR)
    r2, nodes2 = min(max(roughness, 0.0), 1.0) ** 2, [0.0] + [r * r for r in ROUGH]
    ri = min(int(np.searchsorted(nodes2, r2, side="right")) - 1, len(nodes2) - 2)
    tr = (r2 - nodes2[ri]) / (nodes2[ri + 1] - nodes2[ri])
    pad = np.concatenate([np.zeros((len(IORS), len(GS), 1, DNODES)), table], axis=2)   # roughness 0: dy = 0
    d = np.zeros(DNODES)
    for a in range(4):
        for b in range(4):
            for c, wc in ((ri, 1 - tr), (ri + 1, tr)):
                d += wn[a] * wg[b] * wc * pad[ni + a, gi + b, c]
    return np.interp(np.arange(smooth.NODES) / STRIDE, np.arange(DNODES), d)


def lookup(smooth_table, table, c, n, g, roughness):
    """The renderer's lookup: single-scattering albedo for colour c behind a rough interface (as
    make_albedo_map: the sum of the rows, then clipped and monotone)."""
    r = smooth.monotone(smooth.raw_row(smooth_table, n, g) + dy_at(table, n, g, roughness))
    return smooth.row_lookup(r, c, g)


def _round_trip(args):
    alpha, n, g, r, seed = args
    return shown(medium(alpha, g), interface(n, r, seed)) if alpha < 1 else 1.0


def measure(table, seed: int, count: int, workers: int):
    """Round trip at random (c, n, g, roughness) off the nodes: the map's albedo, put back through the
    interface (fresh walks) and the medium."""
    rng = np.random.default_rng(seed)
    cs = np.concatenate([rng.uniform(0.02, 1.0, count - count // 4),
                         10 ** rng.uniform(-3, np.log10(0.02), count // 4)])
    ns, gs, rs = rng.uniform(1.0, 3.0, count), rng.uniform(GS[0], GS[-1], count), rng.uniform(0.0, 1.0, count)
    st = smooth.read_header()
    alphas = [lookup(st, table, c, n, g, r) for c, n, g, r in zip(cs, ns, gs, rs)]
    seeds = rng.integers(1 << 40, size=count)
    with mp.Pool(workers) as pool:
        back = np.array(pool.map(_round_trip, zip(alphas, ns, gs, rs, seeds)))
    return cs, ns, gs, rs, back, np.abs(back - cs) / cs


def write_header(table, err, seconds):
    lines = [
        "// rtsss/albedo_map_rough_data.h - GENERATED by bench/albedo_rough_table.py; do not edit.",
        "// The rough GGX interface's part of the boundary-aware colour mapping (docs/theory.md §2.3): the change",
        "// dy of the map's albedo variable y from the smooth row (albedo_map_data.h) to the row behind a rough",
        "// interface, at every kAlbedoMapRoughStride-th node of the map, for each ior of kAlbedoMapIors, g of",
        "// kAlbedoMapGs and roughness of kAlbedoMapRoughs (roughness 0: dy = 0). From the medium's",
        f"// adding-doubling reflection matrix (iadpython, {QUAD} angles) and the Smith GGX microsurface walked",
        f"// bounce by bounce ({WALKS} walks per angle). rtsss/material.h (make_albedo_map) reads it with the",
        "// smooth table's weights in ior and g, linearly in roughness^2 and in t between its nodes.",
        f"// Measured round-trip error of the whole map at {err['count']} random (colour, ior, g, roughness) off the",
        f"// nodes (seed {err['seed']}): colour in [0.02, 1]: max {100 * err['max']:.2f}% (mean "
        f"{100 * err['mean']:.3f}%); colour in [0.001, 0.02]: max {100 * err['max_dark']:.2f}%. ({seconds:.0f} s)",
        "#pragma once",
        "",
        "namespace rtsss {",
        "",
        f"constexpr int kAlbedoMapRoughStride = {STRIDE};",
        f"constexpr int kAlbedoMapRoughNodes = {DNODES};",
        f"constexpr int kAlbedoMapRoughCount = {len(ROUGH)};",
        "inline constexpr float kAlbedoMapRoughs[kAlbedoMapRoughCount] = {" + ", ".join(f"{v:.1f}f" for v in ROUGH)
        + "};",
        "// [ior][g][roughness][node]",
        "inline constexpr float kAlbedoMapRoughTable[kAlbedoMapIorCount][kAlbedoMapGCount][kAlbedoMapRoughCount]"
        "[kAlbedoMapRoughNodes] = {",
    ]
    for i, n in enumerate(IORS):
        lines.append(f"    {{  // ior {n:g}")
        for j, g in enumerate(GS):
            lines.append(f"        {{  // g {g:g}")
            for k, r in enumerate(ROUGH):
                lines.append("            {" + ", ".join(_num(v) for v in table[i, j, k]) + f"}},  // r {r:g}")
            lines.append("        },")
        lines.append("    },")
    lines += ["};", "", "}  // namespace rtsss", ""]
    with open(HEADER, "w") as f:
        f.write("\n".join(lines))


def _num(v: float) -> str:
    """A table value as a short float literal, to 1e-4 (in y; the map's error is far above it)."""
    t = f"{v:.4f}".rstrip("0").rstrip(".")
    return ("0" if t in ("-0", "") else t) + ("f" if "." in t else ".f")


def read_header():
    body = open(HEADER).read().split("[kAlbedoMapRoughNodes] = {")[1]
    vals = np.array([float(v) for v in re.findall(r"(-?[0-9.]+)f", re.sub(r"//[^\n]*", "", body))])
    return vals.reshape(len(IORS), len(GS), len(ROUGH), DNODES)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="only measure the shipped table")
    ap.add_argument("--count", type=int, default=120, help="random round-trip checks")
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--fresh", action="store_true", help="recompute the medium's matrices even if cached (out/)")
    a = ap.parse_args(argv)
    seed = a.seed if a.seed is not None else int(np.random.SeedSequence().entropy % 2**31)
    t0 = time.time()
    if a.check:
        table = read_header()
    else:
        y, F = medium_rows(a.workers, a.fresh)
        print(f"medium: {F.shape[0]} x {F.shape[1]} matrices ({time.time() - t0:.0f} s)", flush=True)
        jobs = [(y, F, n, r, 1000 * i + 10 * k) for i, n in enumerate(IORS[1:], 1) for k, r in enumerate(ROUGH)]
        with mp.Pool(a.workers) as pool:
            d = pool.map(_pair, jobs)
        table = np.zeros((len(IORS), len(GS), len(ROUGH), DNODES))
        for (_, _, n, r, _), v in zip(jobs, d):
            table[IORS.index(n), :, ROUGH.index(r)] = v
        table[:, :, :, 0] = table[:, :, :, -1] = 0.0
    seconds = time.time() - t0
    cs, ns, gs, rs, back, rel = measure(table, seed, a.count, a.workers)
    bright = cs >= 0.02
    err = dict(count=a.count, seed=seed, max=rel[bright].max(), mean=rel[bright].mean(), max_dark=rel[~bright].max())
    w = np.argmax(np.where(bright, rel, 0))
    print(f"seed {seed}: colour >= 0.02: max {100 * err['max']:.3f}%, mean {100 * err['mean']:.4f}% "
          f"(worst c={cs[w]:.4f} n={ns[w]:.3f} g={gs[w]:.3f} r={rs[w]:.3f} -> {back[w]:.4f}); "
          f"colour < 0.02: max {100 * err['max_dark']:.3f}%")
    if not a.check:
        write_header(table, err, seconds)
        print(f"wrote {os.path.normpath(HEADER)} ({seconds:.0f} s)")


if __name__ == "__main__":
    sys.exit(main())
