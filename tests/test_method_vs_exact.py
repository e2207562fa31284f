"""rtsss's method (interface `dielectric`) against the exact thick slab:
adding-doubling's UR1 at the albedos of the boundary-aware colour map, ior
1.4, specular layer on (docs/validation.md §2).

Issue 10's target is 5% per channel: measured +0.8 / +2.3 / +3.2% at g = 0
and +0.8 / +2.6 / +3.9% at g = 0.8 (what is left is mostly the exit weight
1 - F(mu_o), flatter than the true exit distribution). Before the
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


def method_error(g, seed):
    pytest.importorskip("iadpython")
    want = np.array([exact.slab(a, g, math.inf, 1.4, quad_pts=16).UR1 for a in albedo(g, 1.4)])
    r = run(slab_scene(math.inf, g, 1.4, "R"), "rtsss", 4096, seed=seed, interface="dielectric", max_depth=64)
    px = r.color.reshape(-1, 3).astype(np.float64)
    mean, se = px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px))
    return mean, se, want


@pytest.mark.parametrize("g", [0.0, 0.8])
def test_thick_slab_within_five_percent(g, rng):
    mean, se, want = method_error(g, int(rng.integers(2**62)))
    ok = np.abs(mean - want) <= 0.05 * want + 3 * se
    assert np.all(ok), f"g={g}: rtsss {np.round(mean, 4)} exact {np.round(want, 4)}"
