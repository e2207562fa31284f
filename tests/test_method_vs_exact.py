"""rtsss's method (interface `dielectric`) against the exact thick slab:
adding-doubling's UR1 at the albedos of the boundary-aware colour map, ior
1.4, specular layer on (docs/validation.md §2).

Issue 10's target is 5% per channel: measured +0.8 / +2.3 / +3.2% at g = 0
and +0.8 / +2.6 / +3.9% at g = 0.8 with the separable BSSRDF, whose exit
weight 1 - F(mu_o) is flatter than the true exit distribution; with the near
side's incidence factor (near_entry.h, option near_side_incidence) +0.4 / +0.6
/ +0.9% and +0.2 / +0.0 / +0.4% (one seed, standard errors 0.25%). Before the
single-scattering subtraction was renormalised (subtracted_profile_scale,
profile.h) the bluest channel at g = 0 was +6.2%. Bound: 5% plus 3
standard errors (64 independent pixels). rtsss's image does not depend on
the colour map here (the profile's albedo is the colour itself); physics
does: judged at the albedos of the old ior-1 mapping, the same image was
+27 / +75 / +99% off. Mutation checks: without the entry lobe's
normalisation by T_d both cases fail; without the renormalisation, g = 0.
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
from slab_scenes import albedo, slab_scene  # noqa: E402


def method_error(g, seed, **opts):
    pytest.importorskip("iadpython")
    want = np.array([exact.slab(a, g, math.inf, 1.4, quad_pts=16).UR1 for a in albedo(g, 1.4)])
    r = run(slab_scene(math.inf, g, 1.4, "R"), "rtsss", 4096, seed=seed, interface="dielectric", max_depth=64,
            **opts)
    px = r.color.reshape(-1, 3).astype(np.float64)
    mean, se = px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px))
    return mean, se, want


@pytest.mark.parametrize("g", [0.0, 0.8])
def test_thick_slab_within_five_percent(g, rng):
    mean, se, want = method_error(g, int(rng.integers(2**62)))
    ok = np.abs(mean - want) <= 0.05 * want + 3 * se
    assert np.all(ok), f"g={g}: rtsss {np.round(mean, 4)} exact {np.round(want, 4)}"


@pytest.mark.parametrize("g", [0.0, 0.8])
def test_thick_slab_within_one_percent_with_the_near_side_incidence(g, rng):
    """The near side's incidence (near_entry.h): a beam along the normal first scatters deeper than diffuse
    light, and less of it comes back; by reciprocity the camera along the normal under the sky sees that. Bound:
    1% plus 3 standard errors (the profile's cut at its 0.999 quantile and the diffusion shape's error, 0.1-0.7%
    against adding-doubling's normal-to-diffuse ratio at albedos 0.9-0.999, are below it). Mutation check:
    with near_side_incidence off the same seeds are +1.4 / +3.1 / +4.2% (g 0) and +1.2 / +2.8 / +4.3% (g 0.8),
    and fail."""
    mean, se, want = method_error(g, int(rng.integers(2**62)))
    ok = np.abs(mean - want) <= 0.01 * want + 3 * se
    assert np.all(ok), f"g={g}: rtsss {np.round(mean, 4)} exact {np.round(want, 4)} (+- {np.round(se, 4)})"


def test_the_near_side_factor_keeps_the_colour(rng):
    """near_entry.h's factor averages to one over the entry lobe, so a thick slab under uniform light (URU, by
    reciprocity from 4 camera angles: the colour's meaning, docs/theory.md §2.3) returns what it returned without
    it, while a beam along the normal returns 1-4% less (the test above). Paired renders (the same seeds: the
    factor changes weights, not random numbers); bound 4 standard errors of the paired difference, from the 64
    pixels of each view, or 0.2%. Measured: +0.02 / +0.07 / +0.11% (each view alone moves by 1-3%). Mutation check:
    normalised at the normal's cosine instead of the lobe's mean, the slab's URU rises by 1.9 / 5.2 / 7.0% and
    fails."""
    from rough_colour import MU, W, tilted
    seed = int(rng.integers(2**40))
    core = slab_scene(math.inf, 0.0, 1.4, "R")
    diffs = []
    for k, mu in enumerate(MU):
        px = [run(tilted(core, mu), "rtsss", 256, seed=seed + k, interface="dielectric", max_depth=64,
                  near_side_incidence=on).color.reshape(-1, 3).astype(np.float64) for on in (True, False)]
        diffs.append(px[0] - px[1])
    d = np.array(diffs)                                        # view, pixel, channel
    w = (2 * W * MU)[:, None]
    mean = np.sum(w * d.mean(axis=1), axis=0)
    se = np.sqrt(np.sum((w * d.std(axis=1, ddof=1) / math.sqrt(d.shape[1])) ** 2, axis=0))
    ref = np.array(slab_scene(math.inf, 0.0, 1.4, "R")["materials"][0]["transmission_color"])
    assert np.all(np.abs(mean) <= np.maximum(4 * se, 0.002 * ref)), (mean, se)


@pytest.mark.parametrize("roughness", [0.0, 0.8])
def test_lossless_thick_slab_returns_all_light(roughness, rng):
    """A furnace for the method's interface: a thick slab of colour 1 (albedo 1) under a uniform sky, behind
    rtsss's dielectric, returns all of it (URU = 1: the specular layer's reflection and the subsurface light;
    URU by reciprocity from K = 4 camera angles, bench/rough_colour.py). Bound: 1% (the profile is cut at its
    0.999 quantile) plus 3 standard errors. Measured 0.997 (smooth) and 0.999 (roughness 0.8). Mutation check:
    with Fresnel's 1 - F for the entry and exit of a rough interface, whose layer reflects 0.027 where
    Fresnel's takes 0.077, the slab returns 0.950 and fails; the code before the twelfth session (the layer
    uncompensated too) returned 0.945 (0.980 at roughness 0.4)."""
    from rough_colour import uru as reciprocal_uru
    core = slab_scene(math.inf, 0.0, 1.4, "R", roughness=roughness)
    for m in core["materials"]:
        m["transmission_color"] = [1.0, 1.0, 1.0]
    q, q_se = reciprocal_uru(core, 512, int(rng.integers(2**40)), "rtsss", "dielectric")
    uru, se = float(q[0]), float(q_se[0])   # (the channels are the same)
    assert abs(uru - 1) <= 0.01 + 3 * se, f"roughness {roughness}: URU {uru:.4f} +- {se:.4f}"
