"""Oblique incidence: rtsss.exact.slab at a direction cosine mu0 below 1 (adding-doubling's matrices, read at the
incidence cosine's column), checked against closed forms, and the random walk and the method against it: by
reciprocity a camera at cosine mu0 under a uniform sky sees the slab's UR1 for light arriving at mu0
(bench/slab_scenes.py's set-up, the camera tilted as bench/rough_colour.py tilts it).

Thresholds: the walk as tests/test_exact_slabs.py holds it (4.5 standard errors, or 0.5% of exact); the method
as tests/test_method_vs_exact.py holds it at normal incidence (1% plus 3 standard errors: the profile's cut at
its 0.999 quantile and diffusion's shape of the near side's factor, docs/theory.md §5.5).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from rtsss import exact
from render_util import run

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from rough_colour import tilted, tilted_below  # noqa: E402
from slab_scenes import albedo, slab_scene  # noqa: E402


def fresnel(mu: float, n: float) -> float:
    """Unpolarised Fresnel reflectance from air into index n at incidence cosine mu."""
    s = math.sqrt(max(0.0, 1 - mu * mu)) / n
    mt = math.sqrt(1 - s * s)
    rs = (mu - n * mt) / (mu + n * mt)
    rp = (n * mu - mt) / (n * mu + mt)
    return 0.5 * (rs * rs + rp * rp)


@pytest.mark.parametrize("mu0", [0.8, 0.5, 0.2])
def test_oblique_slab_is_the_h_function_at_index_1(mu0):
    """Index matched and semi-infinite, g = 0: 1 - H(mu0) sqrt(1 - albedo) (Chandrasekhar). Measured to 1e-7.
    Mutation check: the column of the nearest angle of the normal's quadrature (without the cone's quadrature)
    is 0.1-3.5% off and fails."""
    for a in (0.5, 0.9, 0.99):
        got = exact.slab(a, 0.0, math.inf, 1.0, mu0=mu0).UR1
        want = float(exact.half_space_reflectance(a, mu0))
        assert abs(got - want) <= 1e-6, (a, mu0, got, want)


@pytest.mark.parametrize("mu0", [0.9, 0.5, 0.25])
def test_oblique_slab_without_scattering_is_fresnel(mu0):
    """Albedo 0, optical thickness 0.7, smooth faces of index 1.5: the beam's own series, reflected F + (1-F)^2 F
    e^(-2b/nu) / (1 - F^2 e^(-2b/nu)) and transmitted (1-F)^2 e^(-b/nu) / (1 - F^2 e^(-2b/nu)), nu the refracted
    cosine (Snell). To 1e-4 (measured: UR1 to 1e-6, UT1 to 1.4e-5, adding-doubling's own error on a layer of 0.7)."""
    n, b = 1.5, 0.7
    F = fresnel(mu0, n)
    nu = math.sqrt(1 - (1 - mu0 * mu0) / (n * n))
    e = math.exp(-b / nu)
    r = exact.slab(0.0, 0.0, b, n, mu0=mu0)
    assert abs(r.UR1 - (F + (1 - F) ** 2 * F * e * e / (1 - F * F * e * e))) <= 1e-4, r
    assert abs(r.UT1 - (1 - F) ** 2 * e / (1 - F * F * e * e)) <= 1e-4, r


def test_oblique_slab_keeps_the_diffuse_values():
    """URU and UTU do not depend on the incidence: the oblique path's quadrature gives the normal's to 1e-4."""
    a, g, b, n = 0.95, 0.5, 3.0, 1.4
    ref, obl = exact.slab(a, g, b, n, quad_pts=24), exact.slab(a, g, b, n, quad_pts=24, mu0=0.6)
    assert abs(ref.URU - obl.URU) <= 1e-4 and abs(ref.UTU - obl.UTU) <= 1e-4, (ref, obl)


@pytest.mark.parametrize("mu0", [0.0, 1e-4, -0.5, 1.5, float("nan")])
def test_oblique_slab_refuses_a_cosine_out_of_range(mu0):
    with pytest.raises(ValueError, match="mu0 = "):
        exact.slab(0.9, 0.0, 1.0, 1.4, mu0=mu0)


def _measure(core, integrator, spp, seed, **opts):
    """The image's mean per channel and its standard error (the 64 pixels are independent estimates)."""
    r = run(core, integrator, spp, seed=seed, threads=0, max_depth=64, **opts)
    px = r.color.reshape(-1, 3).astype(np.float64)
    return px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px))


# (ior, g, the walk's interface, rtsss's: None where rtsss has no counterpart, its diffuse boundary being
# Lambertian where the index-matched half-space is not)
CASES = [(1.0, 0.0, "index_matched", None), (1.5, 0.2, "smooth_dielectric", "dielectric")]


@pytest.mark.parametrize("mu", [0.5, 0.25])
@pytest.mark.parametrize("n, g, walk_interface, method_interface", CASES)
def test_walk_and_method_seen_at_a_slant(mu, n, g, walk_interface, method_interface, rng):
    """A thick slab (colour 0.8 / 0.5 / 0.35) seen at cosine mu under a uniform sky: UR1(mu) by reciprocity.
    Measured (seeds of 2026-12-25, 256 spp): the walk within 0.5% (z up to 2.5 at 256 spp, within 4.5 at the
    test's), rtsss within 0.7% at ior 1.5 and mu 1 to 0.2. Mutation check: rtsss with near_side_incidence off
    (its exit's cosine weighted as the lobe's) moves it 1-1.6% and stays within the bound; with the view's exit
    transmittance taken at the normal's cosine it is +4% at mu 0.5 and +17% at mu 0.25 and fails."""
    core = slab_scene(math.inf, g, n, "R", roughness=0.0)
    want = np.array([exact.slab(a, g, math.inf, n, quad_pts=24, mu0=mu).UR1 for a in albedo(g, n)])
    seed = int(rng.integers(2**40))
    m, se = _measure(tilted(core, mu), "randomwalk", 1024, seed, interface=walk_interface, specular=False)
    ok = np.abs(m - want) <= np.maximum(4.5 * se, 0.005 * want)
    assert np.all(ok), f"walk at mu {mu}: {np.round(m, 5)} +- {np.round(se, 5)}, exact {np.round(want, 5)}"
    if method_interface is None:
        return
    m, se = _measure(tilted(core, mu), "rtsss", 1024, seed + 1, interface=method_interface, specular=True)
    ok = np.abs(m - want) <= 0.01 * want + 3 * se
    assert np.all(ok), f"rtsss at mu {mu}: {np.round(m, 5)} +- {np.round(se, 5)}, exact {np.round(want, 5)}"


@pytest.mark.parametrize("mu", [0.5, 0.25])
def test_walk_and_method_through_a_slab_at_a_slant(mu, rng):
    """A 2 mfp slab (ior 1.5, g 0.2, smooth) seen from below at cosine mu under the upper sky: UT1(mu). The walk
    as in reflection; rtsss as tests/test_thin_slab.py holds it at the normal (10% plus 3 standard errors, the
    issue's bound for thin slabs). Measured (bench/oblique_slabs.py --transmission 1,2,5 --mu 1,0.5,0.25, 512
    spp, ior 1.4 and 1.5): the walk within 1.9% (|z| <= 2.4), rtsss within 2.1 / 5.7 / 7.7% at mu 1 / 0.5 / 0.25
    (its transmission darker at a slant). Mutation check: the exit transmittance at the normal's cosine (as above)
    puts rtsss +22 / +18 / +18% at mu 0.25 and fails (at mu 0.5 it stays within the bound)."""
    n, g, b = 1.5, 0.2, 2.0
    core = tilted_below(slab_scene(b, g, n, "T", roughness=0.0), b, mu)
    want = np.array([exact.slab(a, g, b, n, quad_pts=24, mu0=mu).UT1 for a in albedo(g, n)])
    seed = int(rng.integers(2**40))
    m, se = _measure(core, "randomwalk", 1024, seed, interface="smooth_dielectric", specular=False)
    assert np.all(np.abs(m - want) <= np.maximum(4.5 * se, 0.005 * want)), f"walk at mu {mu}: {m} +- {se}, exact {want}"
    m, se = _measure(core, "rtsss", 1024, seed + 1, interface="dielectric", specular=True)
    assert np.all(np.abs(m - want) <= 0.10 * want + 3 * se), f"rtsss at mu {mu}: {m} +- {se}, exact {want}"
