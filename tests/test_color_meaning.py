"""One material, one meaning: a thick, flat slab of a subsurface material
shows its transmission_color under uniform white light, in the certified
random walk, through the material's own interface (docs/theory.md §2.3):

    (URU - R_s) / (1 - R_s) = transmission_color   within 2% per channel.

URU (the total reflectance for uniform incidence) is measured by
reciprocity: a camera at direction cosine mu under an upper-hemisphere sky
of radiance 1 sees UR1(mu), the total reflectance for collimated light from
there, and URU = 2 int_0^1 UR1(mu) mu dmu, here by Gauss-Legendre over K
camera angles. R_s, the interface's own reflection, goes through the same
quadrature (the exact Fresnel reflectance at the same angles), so the
specular part's quadrature error cancels; what is left is checked against
the H-function for the index-matched case (test_quadrature_is_accurate).

Threshold: 2% of the colour (the promise) plus 3 standard errors of the
estimate, from the spread of the independent pixels of each render.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from rtsss import exact, lib
from render_util import run

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from slab_scenes import TC, slab_scene  # noqa: E402
from rough_colour import MU, W, tilted, uru  # noqa: E402  (K = 4 Gauss-Legendre camera angles)

def fresnel(mu, n):
    return np.asarray(lib.fresnel_dielectric(mu, n)).ravel()


def test_quadrature_is_accurate():
    """K-point quadrature of UR1(mu) mu against the exact URU, index matched (H-function)."""
    mu, w = MU, W
    x, wx = np.polynomial.legendre.leggauss(64)
    m64, w64 = 0.5 * (x + 1), 0.5 * wx
    for a in (0.9, 0.99, 0.999):
        q = 2 * sum(wi * mi * exact.half_space_reflectance(a, mi) for mi, wi in zip(mu, w))
        want = 2 * sum(wi * mi * exact.half_space_reflectance(a, mi) for mi, wi in zip(m64, w64))
        assert abs(q - want) < 0.002 * want, (a, q, want)


@pytest.mark.parametrize("ior, g, interface, spp", [
    (1.0, 0.0, "index_matched", 512),
    (1.4, 0.0, "smooth_dielectric", 512),
    (1.33, 0.8, "smooth_dielectric", 512),
])
def test_thick_slab_shows_its_transmission_color(ior, g, interface, spp, rng):
    mu, w = MU, W
    core = slab_scene(np.inf, g, ior, "R")
    means, ses = [], []
    for m in mu:
        r = run(tilted(core, m), "randomwalk", spp, seed=int(rng.integers(2**62)), interface=interface,
                specular=False, max_depth=64)
        px = r.color.reshape(-1, 3).astype(np.float64)
        means.append(px.mean(axis=0))
        ses.append(px.std(axis=0, ddof=1) / np.sqrt(len(px)))
    means, ses = np.array(means), np.array(ses)
    q = 2 * np.sum((w * mu)[:, None] * means, axis=0)
    q_se = 2 * np.sqrt(np.sum(((w * mu)[:, None] * ses) ** 2, axis=0))
    rs = 2 * np.sum(w * mu * fresnel(mu, ior)) if ior != 1.0 else 0.0
    shown = (q - rs) / (1 - rs)
    se = q_se / (1 - rs)
    tc = np.array(TC)
    assert np.all(np.abs(shown - tc) <= 0.02 * tc + 3 * se), \
        f"n={ior} g={g}: shows {np.round(shown, 4)} +- {np.round(se, 4)} for transmission_color {tc}"


@pytest.mark.parametrize("ior, g, roughness", [(1.4, 0.0, 0.8), (1.33, 0.8, 0.5)])
def test_thick_slab_behind_a_rough_interface_shows_its_transmission_color(ior, g, roughness, rng):
    """The same promise through the walk's rough_dielectric: R_s, the interface's own reflection, comes from a
    colour-0 render through the same cameras. Mutation check: with the colour map's rough rows left out
    (mapping_roughness 0) the cases show +1.0 / +4.6 / +7.3% and +0.5 / +2.3 / +3.9%, and both fail."""
    core = slab_scene(np.inf, g, ior, "R", roughness=roughness)
    q, q_se = uru(core, 512, int(rng.integers(2**40)))
    black = slab_scene(np.inf, g, ior, "R", roughness=roughness)
    for m in black["materials"]:
        m["transmission_color"] = [0.0, 0.0, 0.0]
    rs, rs_se = uru(black, 64, int(rng.integers(2**40)))
    shown, se = (q - rs) / (1 - rs), np.hypot(q_se, rs_se) / (1 - rs)
    tc = np.array(TC)
    assert np.all(np.abs(shown - tc) <= 0.02 * tc + 3 * se), \
        f"n={ior} g={g} roughness={roughness}: shows {np.round(shown, 4)} +- {np.round(se, 4)} for {tc}"
