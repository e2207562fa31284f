#!/usr/bin/env python3
"""Generates include/rtsss/thin_slab_data.h: how much of a thick slab's
multiply scattered light a slab of finite thickness reflects and transmits
(docs/theory.md §7.2).

The diffusion profile is fitted to a half-space. On a slab of optical
thickness tau the light that scatters at least twice splits into a part that
comes back up (less than the half-space returns) and a part that leaves
through the far side. The renderer scales the profile on the near side by

    kappa_R = R_ms(tau) / R_ms(inf)

and weights the profile's hits on the far side by

    kappa_T = T_ms(tau) / R_ms(inf),

with R_ms, T_ms the reflectance and transmittance of orders >= 2 under
diffuse light through the material's own interface (smooth, index n). Orders
0 and 1 are the transmission and single-scattering estimators' own.

R_ms and T_ms come from bench/thin_slab_mc.cpp, a one-dimensional Monte
Carlo that tallies by scattering order (adding-doubling gives only the sum
over orders). Its totals are checked against iadpython's URU and UTU before
the table is written (``--check-only`` runs only that check).

Nodes, per material (n, g) and per channel (alpha, tau):
  n  in IORS, g in GS (multilinear; clamped outside),
  y = sqrt((1 - alpha) / (1 - g alpha))   (the colour map's albedo variable),
  w = sqrt(tau' / (tau' + l)),  tau' = (1 - g alpha) tau,  l = 1 + 1 / (sqrt(3) y)
     (thickness against the diffusion length, w = 1 the half-space; uniform
     nodes in w are dense at thin slabs, where kappa rises fastest),
  the incidence: diffuse light, or a collimated beam inside at cosine
     mu_c + (1 - mu_c) s, s = 1, 0.55, 0.1 (mu_c the critical cosine of n).

Usage:
    python bench/thin_slab_table.py [--paths 30000]     # writes the header
    python bench/thin_slab_table.py --check-only
    python bench/thin_slab_table.py --check-interp      # the shipped table off its nodes
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

IORS = [1.0, 1.2, 1.33, 1.4, 1.5, 1.7, 2.0, 2.5]
GS = [-0.5, 0.0, 0.3, 0.5, 0.7, 0.8, 0.9]
YS = [0.03, 0.06, 0.1, 0.15, 0.22, 0.3, 0.4, 0.52, 0.66, 0.85]
# The entry: 0 diffuse light; else a collimated beam inside at the cosine
# mu = mu_c + (1 - mu_c) s, s in ENTRY_S, mu_c = sqrt(1 - 1 / n^2) the critical
# cosine: a view refracted in from outside never goes beyond it, and a beam
# beyond it is trapped by total internal reflection (a different regime that
# no interpolation across mu_c should see).
MUS = [0.0, 1.0, 0.55, 0.1]


def entry_cosine(s, n):
    mu_c = math.sqrt(max(0.0, 1.0 - 1.0 / (n * n)))
    return mu_c + (1.0 - mu_c) * s  # incidence: 0 diffuse light; else a collimated beam inside at this cosine
NV = 16  # interior thickness nodes v = k / (NV + 1); v = 0 and v = 1 are exact
HERE = os.path.dirname(os.path.abspath(__file__))
HEADER = os.path.join(HERE, "..", "include", "rtsss", "thin_slab_data.h")


def build(exe=None):
    """Compiles thin_slab_mc.cpp (to `exe`, default a file in the temp folder)."""
    exe = str(exe or os.path.join(tempfile.gettempdir(), "rtsss_thin_slab_mc"))
    src = os.path.join(HERE, "thin_slab_mc.cpp")
    subprocess.run(["g++", "-O2", "-std=c++17", "-pthread", "-I" + os.path.join(HERE, "..", "include"), src,
                    "-o", exe], check=True)
    return exe


def run(exe, cases, paths, seed=3):
    """Cases (n, g, alpha, tau[, mu]) at `paths` each, case i with seed
    1000003 i + seed; the rows of thin_slab_mc."""
    lines = [f"{c[0]!r} {c[1]!r} {c[2]!r} {c[3]!r} {paths} {1000003 * i + seed} {c[4] if len(c) > 4 else 0.0!r}"
             for i, c in enumerate(cases)]
    out = subprocess.run([exe], input="\n".join(lines) + "\n", capture_output=True, text=True, check=True).stdout
    return np.array([line.split() for line in out.splitlines()], float)


def alpha_of(y, g):
    """Inverse of y = sqrt((1 - alpha) / (1 - g alpha)), in floats (albedo_table.alpha_of
    is numpy's y ** 2, which differs in the last bit: these are the table's inputs)."""
    return (1.0 - y * y) / (1.0 - g * y * y)


def tau_of(v, y, g):
    a = alpha_of(y, g)
    ell = 1.0 + 1.0 / (math.sqrt(3.0) * y)
    return v / (1.0 - v) * ell / (1.0 - g * a)


def check(exe, paths=400000):
    """The Monte Carlo's totals over all orders against adding-doubling."""
    from rtsss import exact
    cases = [(1.0, 0.0, 0.95, 0.5), (1.4, 0.0, 0.9, 1.0), (1.4, 0.8, 0.99, 2.0), (1.33, -0.3, 0.7, 5.0),
             (1.5, 0.9, 0.999, 8.0), (2.0, 0.5, 0.8, 1.5), (1.4, 0.0, 0.99, -1.0)]
    r = run(exe, cases, paths)
    worst = 0.0
    for (n, g, a, t), v in zip(cases, r):
        q = 16 if n == 1.0 else 32
        b = math.inf if t < 0 else t
        ex = exact.slab(a, g, b, n, quad_pts=q)
        rs = exact.slab(0.0, g, math.inf, n, quad_pts=q).URU
        uru, utu = rs + v[:3].sum(), v[3:6].sum()
        worst = max(worst, abs(uru - ex.URU), abs(utu - ex.UTU))
        print(f"  n {n} g {g:+.1f} alpha {a} tau {b:g}: URU {uru:.5f} (AD {ex.URU:.5f}), "
              f"UTU {utu:.5f} (AD {ex.UTU:.5f})")
    print(f"  worst |MC - AD| over orders summed: {worst:.5f} ({paths} paths a case)")
    return worst


def case_paths(paths, y, g):
    """Paths for the nodes of albedo variable y and anisotropy g: a walk's cost
    grows as 1 / ((1 - g) y) (steps per transport length, and the scattering
    events of the light that does not come back out), so the costliest nodes
    (y 0.03, g 0.9: about 7 s a case at 30000 paths on one core) get fewer paths,
    down to paths / 8."""
    cost = max(1.0 / ((1.0 - g) * y * 30.0), 1.0)
    return int(max(paths / cost, paths / 8))


def cases_and_index(paths):
    vs = [(k / (NV + 1)) ** 2 for k in range(1, NV + 1)]  # w = sqrt(v) uniform: dense at thin slabs
    cases, index = [], []
    for i, n in enumerate(IORS):
        for j, g in enumerate(GS):
            for k, y in enumerate(YS):
                a = alpha_of(y, g)
                p = case_paths(paths, y, g)
                for u, s_entry in enumerate(MUS):
                    mu = 0.0 if s_entry == 0.0 else entry_cosine(s_entry, n)
                    cases.append((n, g, a, -1.0, p, mu))
                    index.append((i, j, k, u, -1))
                    for m, v in enumerate(vs):
                        cases.append((n, g, a, tau_of(v, y, g), p, mu))
                        index.append((i, j, k, u, m))
    return cases, index


def case_lines(cases):
    return [f"{n!r} {g!r} {a!r} {t!r} {p} {1000003 * i + 17} {mu!r}" for i, (n, g, a, t, p, mu) in enumerate(cases)]


def assemble(index, rows):
    kap = np.zeros((len(IORS), len(GS), len(YS), len(MUS), NV + 2, 2))
    inf = {}
    for (i, j, k, u, m), row in zip(index, rows):
        if m < 0:
            inf[(i, j, k, u)] = row[2]
    for (i, j, k, u, m), row in zip(index, rows):
        if m >= 0:
            kap[i, j, k, u, m + 1] = row[2] / inf[(i, j, k, u)], row[5] / inf[(i, j, k, u)]
    kap[..., NV + 1, :] = 1.0, 0.0   # the half-space itself
    # kap[..., 0] = 0: no multiple scattering in a slab of zero thickness.
    return kap


def table(exe, paths):
    cases, index = cases_and_index(paths)
    t0 = time.time()
    out = subprocess.run([exe], input="\n".join(case_lines(cases)) + "\n", capture_output=True, text=True,
                         check=True).stdout
    rows = np.array([line.split() for line in out.splitlines()], float)
    print(f"  {len(cases)} cases, {paths} paths each (fewer at the costliest nodes), {time.time() - t0:.0f} s")
    return assemble(index, rows)


def table_from_log(paths, log):
    """A table from the per-case log of a run elsewhere (thin_slab_mc FILE < cases)."""
    cases, index = cases_and_index(paths)
    rows = np.full((len(cases), 8), np.nan)
    for line in open(log):
        v = line.split()
        rows[int(v[0])] = [float(x) for x in v[1:]]
    missing = int(np.isnan(rows[:, 0]).sum())
    if missing:
        sys.exit(f"{log}: {missing} of {len(cases)} cases missing")
    return assemble(index, rows)


def check_interpolation(exe, cases=120, paths=40000, seed=None):
    """The shipped table (rtsss.lib.thin_slab_kappa) against fresh Monte Carlo
    off the nodes: interpolation error plus both runs' noise."""
    from rtsss import lib
    rng = np.random.default_rng(seed)
    want = []
    for _ in range(cases):
        n = float(rng.uniform(1.0, 1.6))
        g = float(rng.uniform(-0.3, 0.85))
        a = float(1.0 - 10 ** rng.uniform(-3.0, -0.3))
        tau = float(10 ** rng.uniform(-0.5, 1.5))
        mu = 0.0  # diffuse entry at any ior; a refracted view (collimated) behind ior 1.2-1.6
        if rng.random() < 0.5:
            n = float(rng.uniform(1.2, 1.6))
            mu = entry_cosine(float(rng.uniform(0.1, 1.0)), n)
        want.append((n, g, a, tau, mu))
    flat = [c for n, g, a, t, mu in want for c in ((n, g, a, -1.0, mu), (n, g, a, t, mu))]
    r = run(exe, flat, paths)
    err = []
    for k, (n, g, a, t, mu) in enumerate(want):
        inf, slab = r[2 * k], r[2 * k + 1]
        kr, kt = slab[2] / inf[2], slab[5] / inf[2]
        tr, tt = (float(x) for x in lib.thin_slab_kappa(a, g, t, n, mu))
        err.append(((tr - kr, kr), (tt - kt, kt)))
    err = np.array(err)
    print(f"  {cases} random cases (g -0.3..0.85, 1 - alpha 1e-3..0.5, tau 0.3-30; diffuse entry at ior 1-1.6 "
          f"or a refracted view's collimated entry at ior 1.2-1.6), {paths} paths:")
    for j, name in enumerate(("kappa_R", "kappa_T")):
        e = np.abs(err[:, j, 0]) / np.maximum(err[:, j, 1], 0.1)
        print(f"  {name}: |table - MC| / max(MC, 0.1): max {e.max():.4f}, 95th percentile "
              f"{np.percentile(e, 95):.4f}, mean {e.mean():.4f}")
    return err


def literal(x):
    """A C++ float literal: 1 -> 1.0f, 0.25 -> 0.25f, 1e-05 -> 1e-05f."""
    s = f"{float(x):.5g}"
    return (s if ("." in s or "e" in s) else s + ".0") + "f"


def write_header(kap, paths, worst):
    flat = kap.astype(np.float32).ravel()
    body = ",\n".join("    " + ", ".join(literal(x) for x in flat[i:i + 12]) for i in range(0, len(flat), 12))
    fmt = lambda xs: ", ".join(literal(x) for x in xs)
    with open(HEADER, "w") as f:
        f.write(f"""// rtsss/thin_slab_data.h - GENERATED by bench/thin_slab_table.py; do not edit.
// kappa_R = R_ms(tau) / R_ms(inf) and kappa_T = T_ms(tau) / R_ms(inf): the
// reflectance and transmittance of scattering orders >= 2 of a slab under
// diffuse light through smooth interfaces of index n, relative to the
// half-space's reflectance (docs/theory.md §7.2; thin_slab.h reads it).
// One-dimensional Monte Carlo (bench/thin_slab_mc.cpp), {paths} paths a node
// (down to {paths // 8} at the costliest, thin_slab_table.case_paths);
// its totals over all orders agree with adding-doubling (iadpython) to
// {worst:.4f} at the check cases.
// Layout: [ior][g][y][incidence][w][kappa_R, kappa_T]; incidence 0 is diffuse
// light, the others a collimated beam inside at cosine mu_c + (1 - mu_c) s,
// s = kThinEntry, mu_c the critical cosine of the node's ior.
#pragma once

namespace rtsss {{

constexpr int kThinIors = {len(IORS)}, kThinGs = {len(GS)}, kThinYs = {len(YS)}, kThinMus = {len(MUS)}, kThinVs = {NV + 2};
inline constexpr float kThinIor[kThinIors] = {{{fmt(IORS)}}};
inline constexpr float kThinG[kThinGs] = {{{fmt(GS)}}};
inline constexpr float kThinY[kThinYs] = {{{fmt(YS)}}};
inline constexpr float kThinEntry[kThinMus] = {{{fmt(MUS)}}};  // [0]: diffuse light
// v nodes are k / (kThinVs - 1), k = 0 .. kThinVs - 1.
inline constexpr float kThinKappa[kThinIors * kThinGs * kThinYs * kThinMus * kThinVs * 2] = {{
{body}}};

}}  // namespace rtsss
""")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paths", type=int, default=30000)
    ap.add_argument("--check-only", action="store_true")
    ap.add_argument("--write-cases", metavar="FILE", help="only write the cases (stdin of thin_slab_mc) to FILE")
    ap.add_argument("--from-log", metavar="FILE", help="build the table from thin_slab_mc's per-case log FILE")
    ap.add_argument("--check-interp", action="store_true",
                    help="only measure the shipped table against fresh Monte Carlo off the nodes")
    a = ap.parse_args()
    if a.write_cases:
        with open(a.write_cases, "w") as f:
            f.write("\n".join(case_lines(cases_and_index(a.paths)[0])) + "\n")
        return
    exe = build()
    if a.check_interp:
        check_interpolation(exe)
        return
    print("Monte Carlo against adding-doubling:")
    worst = check(exe)
    if worst > 0.004:
        sys.exit(f"the Monte Carlo disagrees with adding-doubling by {worst:.4f}: no table written")
    if a.check_only:
        return
    kap = table_from_log(a.paths, a.from_log) if a.from_log else table(exe, a.paths)
    write_header(kap, a.paths, worst)
    print(f"wrote {os.path.relpath(HEADER)}")


if __name__ == "__main__":
    main()
