"""The random walk against exact solutions of 1-D transport (rtsss.exact):
Chandrasekhar's H-function for the index-matched half-space, and
adding-doubling (iadpython) for slabs of every interface, g and thickness,
seen in reflection and in transmission. A ground truth is one only once
these hold (docs/validation.md).

Set-up (bench/slab_scenes.py): a slab as a box far wider than light spreads
in it, at millimetre scale, under an upper-hemisphere sky; by reciprocity a
camera along the normal sees UR1 from above and UT1 from below. Every pixel
of the 8 x 8 image is an independent estimate: their spread gives the
standard error.

Thresholds: per channel |walk - exact| <= max(Z_MAX * se, 0.5% of exact),
Z_MAX = 4.5 so that the ~40 comparisons together fail by chance with
probability ~3e-4; and the sum of z^2 over all of them must not be
improbably large (chi-square p > 1e-4).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from rtsss import exact
from render_util import run

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from slab_scenes import albedo, slab_scene  # noqa: E402  (the set-up, shared with bench/exact_slabs.py)

Z_MAX, REL_MIN = 4.5, 0.005
Z2 = []                 # every z^2 of the session, for the chi-square test at the end


def walk(core, spp, interface, seed):
    r = run(core, "randomwalk", spp, seed=seed, threads=0, interface=interface, specular=False, max_depth=64)
    px = r.color.reshape(-1, 3).astype(np.float64)
    return px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px))


def check(mean, se, want, what):
    z = (mean - want) / se
    Z2.extend(z ** 2)
    ok = np.abs(mean - want) <= np.maximum(Z_MAX * se, REL_MIN * want)
    assert np.all(ok), (f"{what}: walk {np.round(mean, 5)} +- {np.round(se, 5)}, exact {np.round(want, 5)} "
                        f"({np.round(100 * (mean - want) / want, 2)} %, z {np.round(z, 1)})")


def test_h_function_is_adding_doubling():
    """The two judges agree (no render): 1 - H(1) sqrt(1 - a) against iadpython's UR1."""
    pytest.importorskip("iadpython")
    for a in (0.3, 0.8, 0.95, 0.99, 0.999):
        assert abs(exact.half_space_reflectance(a) - exact.slab(a, 0.0, np.inf).UR1) < 1e-6


def test_half_space_index_matched_against_h_function(rng):
    """No dependency at all: the index-matched half-space, g = 0."""
    want = exact.half_space_reflectance(albedo(0.0))
    mean, se = walk(slab_scene(np.inf, 0.0, 1.0, "R"), 4096, "index_matched", int(rng.integers(2**62)))
    check(mean, se, want, "index-matched half-space")


@pytest.mark.parametrize("mu0", [1.0, 0.6])
def test_half_space_under_the_sun_against_h_function(mu0, rng):
    """A delta light: the index-matched half-space (g = 0) under a directional
    light of irradiance E (normal to the beam) at incidence cosine mu0, seen
    along the normal, has the exact radiance (Chandrasekhar 1960, single
    collimated beam) E alpha mu0 H(1) H(mu0) / (4 pi (1 + mu0)). The walk's
    exits are delta lobes behind this interface, so it must sample the light
    from inside (medium_delta_light): before it did, this was exactly 0."""
    core = slab_scene(np.inf, 0.0, 1.0, "R")
    core["lights"] = [{"type": "directional", "direction": [math.sqrt(1 - mu0 * mu0), -mu0, 0.0],
                       "irradiance": [1.0, 1.0, 1.0]}]
    a = albedo(0.0)
    want = np.array([x * mu0 * exact.chandrasekhar_h(1.0, float(x)) * exact.chandrasekhar_h(mu0, float(x))
                     / (4 * math.pi * (1 + mu0)) for x in a])
    mean, se = walk(core, 2048, "index_matched", int(rng.integers(2**62)))
    check(mean, se, want, f"index-matched half-space under a directional light, mu0 = {mu0}")


def test_smooth_interface_warns_it_cannot_see_delta_lights():
    """Through a smooth dielectric, a delta light cannot reach the walk's
    vertices inside (both ends of the connection are delta): the render says
    so instead of returning a silently dark image; rough_dielectric can."""
    import warnings
    core = slab_scene(np.inf, 0.0, 1.4, "R")
    core["camera"]["width"] = core["camera"]["height"] = 2
    core["lights"] = [{"type": "directional", "direction": [0.0, -1.0, 0.0], "irradiance": [1.0, 1.0, 1.0]}]
    with pytest.warns(RuntimeWarning, match="smooth_dielectric.*directional"):
        run(core, "randomwalk", 1, seed=1, interface="smooth_dielectric")
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        run(core, "randomwalk", 1, seed=1, interface="rough_dielectric")
        run(core, "randomwalk", 1, seed=1, interface="index_matched")


# (optical thickness, g, ior, side, spp per pixel): every thickness, g and interface at least once.
CASES = [
    (0.5, 0.0, 1.0, "T", 1024), (0.5, 0.8, 1.5, "R", 2048),
    (1.0, -0.3, 1.33, "R", 2048), (1.0, 0.8, 1.4, "T", 1024),
    (2.0, 0.0, 1.5, "R", 2048), (2.0, -0.3, 1.0, "T", 1024),
    (5.0, 0.8, 1.5, "R", 1024), (5.0, 0.0, 1.33, "T", 1024),
    (20.0, 0.0, 1.4, "R", 1024), (20.0, 0.8, 1.0, "T", 512),
    (math.inf, 0.0, 1.4, "R", 2048), (math.inf, -0.3, 1.33, "R", 2048),
]


@pytest.mark.parametrize("thickness, g, ior, side, spp", CASES,
                         ids=[f"b{c[0]}-g{c[1]}-n{c[2]}-{c[3]}" for c in CASES])
def test_slab_against_adding_doubling(thickness, g, ior, side, spp, rng):
    pytest.importorskip("iadpython")
    res = [exact.slab(a, g, thickness, ior, quad_pts=16) for a in albedo(g, ior)]
    want = np.array([r.UR1 if side == "R" else r.UT1 for r in res])
    interface = "index_matched" if ior == 1.0 else "smooth_dielectric"
    mean, se = walk(slab_scene(thickness, g, ior, side), spp, interface, int(rng.integers(2**62)))
    check(mean, se, want, f"slab b={thickness} g={g} n={ior} {side}")


def test_all_comparisons_together():
    """The z-scores of this session's comparisons, taken together, are Gaussian noise."""
    if len(Z2) < 9:
        pytest.skip("run with the comparisons above")
    p = stats.chi2.sf(sum(Z2), len(Z2))
    assert p > 1e-4, f"sum of {len(Z2)} z^2 = {sum(Z2):.1f}: p = {p:.2g}"


def test_index_matched_has_no_specular_layer():
    """An index-matched interface has no surface: the GGX layer must not be there either."""
    core = slab_scene(np.inf, 0.0, 1.0, "R")
    core["camera"]["width"] = core["camera"]["height"] = 2
    a = run(core, "randomwalk", 16, seed=3, interface="index_matched", specular=True)
    b = run(core, "randomwalk", 16, seed=3, interface="index_matched", specular=False)
    assert np.array_equal(a.color, b.color)
