#!/usr/bin/env python3
"""How much of the method's error on a front-lit sphere is the sphere's curvature itself: a radial kernel
K(r) laid on a sphere of radius rho by the chord (what the probe estimator integrates, docs/theory.md §4:
L(p) = integral of K(|p - q|) E(q) dA(q) over the surface), lit by a directional light from the viewer's
side (E = max(cos theta, 0)), averaged over the visible disk (projected area), and under uniform light
(E = 1), for

* the medium's own kernel: the searchlight walk's exitance per unit area (all orders, a smooth interface
  of ior 1.4, the albedo the colour maps to; src/validation), and
* the method's: the Christensen-Burley profile the renderer gives that colour (widened behind the
  interface, truncated at its r_max).

Each is printed relative to its value on the largest sphere (flat in the limit), beside the walk's sphere
and rtsss's from bench/curvature_sweep.py. If the medium's kernel laid flat falls off with the radius as
the walk's spheres do, the curvature of the surface (light leaving elsewhere than a plane lets it) is not
what the method misses there (docs/validation.md §3, "7."). Kernel zonal on the sphere, so the integral is
exact through Legendre coefficients (Funk-Hecke); no Monte Carlo but the searchlight walk's.

    .venv/bin/python bench/flat_laid_sphere.py [--colour 0.85] [--radii 5,10,20,50,200] [--photons N] [--seed S]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numpy.polynomial.legendre import leggauss

from rtsss import lib, validation


def legendre_basis(n_terms: int, nodes: int = 6000):
    """Gauss-Legendre nodes on [0, pi] in theta (kernels peak at theta = 0): theta, cos theta, the weights of
    d cos theta, and the Legendre polynomials P_n(cos theta), n < n_terms, at the nodes."""
    x, w = leggauss(nodes)
    th = (x + 1) * np.pi / 2
    wt = w * np.pi / 2 * np.sin(th)
    mu = np.cos(th)
    P = np.zeros((n_terms, nodes))
    P[0] = 1.0
    P[1] = mu
    for n in range(2, n_terms):
        P[n] = ((2 * n - 1) * mu * P[n - 1] - (n - 1) * P[n - 2]) / n
    return th, mu, wt, P


def laid_means(kernels, rho: float) -> list[tuple[float, float]]:
    """For each kernel(r) laid on a sphere of radius rho, L(p): the visible disk's mean front-lit, and its value
    under uniform light (E = 1 everywhere: the zeroth Legendre term). One basis and one lighting for all."""
    n_terms = int(min(1200, 12 * rho + 60))
    th, mu, wt, P = legendre_basis(n_terms)
    m = np.arange(n_terms)
    coeffs = lambda fv: (2 * m + 1) / 2 * (P @ (wt * fv))  # noqa: E731  (Legendre coefficients of fv)
    e = coeffs(np.maximum(mu, 0.0))
    vis = mu > 0
    out = []
    for kernel in kernels:
        k = coeffs(kernel(2 * rho * np.sin(th / 2)))
        L = (e * k * 2 * np.pi * rho ** 2 * 2 / (2 * m + 1)) @ P  # Funk-Hecke: zonal kernel times each degree
        out.append((float(np.sum(wt[vis] * mu[vis] * L[vis]) / np.sum(wt[vis] * mu[vis])),
                    float(k[0] * 4 * np.pi * rho ** 2)))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--colour", type=float, default=0.85, help="the channel's transmission colour (skin's red)")
    ap.add_argument("--ior", type=float, default=1.4)
    ap.add_argument("--radii", default="5,10,20,50,200", help="sphere radii in mean free paths")
    ap.add_argument("--photons", type=int, default=2_000_000)
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    a = ap.parse_args(argv)
    radii = [float(x) for x in a.radii.split(",")]
    alb = float(lib.albedo_map_single_scattering_albedo(a.colour, 0.0, a.ior))
    edges = np.concatenate([[0.0], np.geomspace(0.01, 3000.0, 400)])
    sl = validation.searchlight(alb, 0.0, "diffuse_dielectric", a.ior, photons=a.photons, seed=a.seed, r_edges=edges)
    walk_k = lambda r: np.interp(r, sl.r_mid, sl.R, right=0.0)  # noqa: E731
    p = lib.diffusion_profile((a.colour,) * 3, (1.0,) * 3, 1.0, 0.0, ior=a.ior)
    d, A, r_max = float(np.asarray(p.d)[0]), float(np.asarray(p.A)[0]), float(np.asarray(p.r_max))
    burley_k = lambda r: np.where(r < r_max, lib.burley_profile(r, A, d), 0.0)  # noqa: E731
    l_d = 1.0 / np.sqrt(3.0 * (1.0 - alb))
    print(f"colour {a.colour}, ior {a.ior}: albedo {alb:.5f}, diffusion length {l_d:.1f} mfp; searchlight seed "
          f"{a.seed}, {a.photons} photons; the method's d {d:.3f} mfp, r_max {r_max:.1f} mfp")
    vals = {rho: laid_means((walk_k, burley_k), rho) for rho in radii}
    (wf, ws), (bf, bs) = vals[radii[-1]]
    print("| radius, mfp | radius / l_d | front-lit: the medium's kernel laid, over the largest sphere's | "
          "the method's kernel | sky: the medium's kernel | the method's kernel |")
    print("|---|---|---|---|---|---|")
    for rho in radii:
        (w, s), (b, t) = vals[rho]
        print(f"| {rho:g} | {rho / l_d:.2f} | {w / wf:.3f} | {b / bf:.3f} | {s / ws:.3f} | {t / bs:.3f} |")


if __name__ == "__main__":
    main()
