"""The thin-slab correction (rtsss/thin_slab.h, docs/theory.md §7.2) and the
method on slabs of finite thickness against adding-doubling.

1. The table's limits, and its values against a fresh run of the Monte
   Carlo that made it (bench/thin_slab_mc.cpp, fresh seeds, off the nodes).
2. rtsss with its `dielectric` interface on 0.5-5 mfp slabs, camera above
   (UR1) and below (UT1) under a sky: within issue 10's 10% of exact, plus 3
   standard errors. Before the correction (and the rough refraction of the
   transmission ray) the same slabs were +13..+234% (R) and -22..-99% (T).

Mutation checks: `thin_slab` off fails both sides; far-side hits weighted 0
fails T; the cosine-lobe transmission ray fails T at 0.5-1 mfp; the table's
kappa_T doubled fails the fresh Monte Carlo comparison.
"""

from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from rtsss import exact, lib
from render_util import run

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))
import thin_slab_table  # noqa: E402  (the table's own Monte Carlo, built and run)
from slab_scenes import albedo, slab_scene  # noqa: E402


def test_kappa_limits():
    for n, g, a in [(1.0, 0.0, 0.9), (1.4, 0.8, 0.99), (2.0, -0.3, 0.5)]:
        r0, t0 = lib.thin_slab_kappa(a, g, 0.0, n)
        assert abs(float(r0)) < 1e-6 and abs(float(t0)) < 1e-6
        ri, ti = lib.thin_slab_kappa(a, g, math.inf, n)
        assert float(ri) == 1.0 and float(ti) == 0.0
        # a slab 10^4 mfp thick is the half-space
        rb, tb = lib.thin_slab_kappa(a, g, 1e4, n)
        assert abs(float(rb) - 1.0) < 0.02 and float(tb) < 0.01


def test_kappa_at_huge_finite_thickness_is_the_half_space():
    """Found in review: a finite tau near FLT_MAX (an engine's "no hit" distance times sigma_t) overflowed the
    slant depth to inf, and int(NaN) indexed far outside the table (a segfault under ASan)."""
    for tau in (2.9e38, 2.5e38, 1.7e38, 1e30):
        for a, g, mu in [(0.9, -0.5, 0.0), (0.9, -0.9, 0.8), (0.5, 0.0, 0.1), (0.9, 0.8, 0.5)]:
            r, t = lib.thin_slab_kappa(a, g, tau, 1.0, mu=mu)
            assert float(r) == pytest.approx(1.0, abs=0.02) and 0.0 <= float(t) < 1e-6, (tau, g, mu, r, t)


def test_no_slab_reflects_more_than_the_half_space_without_an_interface():
    # Without an interface (ior 1) R_ms grows with thickness (medium below only adds light), so kappa_R <= 1
    # for every albedo, g, thickness and entry; the table's Monte Carlo noise read up to 1.07 before it was
    # capped there. Behind an interface the back face reflects light in, and kappa_R may exceed 1: the cap
    # must leave that alone (at ior 1.4, g 0.8 it reaches about 2 at a few mfp).
    a = np.linspace(0.3, 0.999, 24)
    tau = np.geomspace(0.5, 1e4, 40)
    A, T = np.meshgrid(a, tau)
    for g, mu in [(0.0, 0.0), (0.8, 0.9), (-0.3, 0.7)]:
        r, _ = lib.thin_slab_kappa(A.ravel(), g, T.ravel(), 1.0, mu=mu)
        assert np.max(r) <= 1.0, (g, mu, float(np.max(r)))
    r, _ = lib.thin_slab_kappa(A.ravel(), 0.8, T.ravel(), 1.4)
    assert np.max(r) > 1.5


def test_kappa_rejects_bad_input():
    with pytest.raises(ValueError, match="tau"):
        lib.thin_slab_kappa(0.9, 0.0, -1.0, 1.4)
    with pytest.raises(ValueError, match="alpha"):
        lib.thin_slab_kappa(1.5, 0.0, 1.0, 1.4)


@pytest.fixture(scope="module")
def slab_mc(tmp_path_factory):
    gxx = shutil.which("g++")
    if gxx is None:
        pytest.skip("no C++ compiler for bench/thin_slab_mc.cpp")
    return thin_slab_table.build(tmp_path_factory.mktemp("mc") / "thin_slab_mc")


# The table's error against the Monte Carlo it interpolates, off the nodes
# (docs/theory.md §7.2), relative to max(kappa, 0.1): interpolation between
# nodes plus the table's own noise (12000 paths a node). Measured by
# bench/thin_slab_table.py --check-interp over 120 fresh random cases (the
# draws below): mean 0.013 (kappa_R) and 0.021 (kappa_T), 95th percentile 0.035
# and 0.060, max 0.059 and 0.12; the largest over three such runs (360 cases,
# two of them with collimated entries at ior 1.0-1.2 too) is 0.18. The bound is
# 1.5 times that, so that 6 fresh cases rarely reach it by chance, plus 4
# standard errors of the fresh run.
KAPPA_TOLERANCE = 0.27


def test_table_against_fresh_monte_carlo(slab_mc, rng):
    paths = 60000
    cases, want = [], []
    for _ in range(6):
        # Diffuse entry at any ior (the diffuse interface maps with ior 1); a
        # collimated one, the refracted view of the dielectric interface, behind
        # the iors where that interface refracts (below 1.2 its entry spans
        # cosines down to 0.1 between three nodes: docs/theory.md §7.2).
        mu = 0.0
        n = float(rng.choice([1.0, 1.33, 1.4, 1.5]))
        if rng.random() < 0.5:
            n = float(rng.choice([1.33, 1.4, 1.5]))
            mu_c = math.sqrt(1 - 1 / n**2)  # a refracted view's cosine: between mu_c and 1
            mu = mu_c + (1 - mu_c) * float(rng.uniform(0.1, 1.0))
        g = float(rng.choice([0.0, 0.4, 0.8]))
        a = float(1.0 - 10 ** rng.uniform(-2.5, -0.5))
        tau = float(10 ** rng.uniform(-0.3, 1.0))
        cases += [(n, g, a, -1.0, mu), (n, g, a, tau, mu)]
        want.append((n, g, a, tau, mu))
    r = thin_slab_table.run(slab_mc, cases, paths, seed=int(rng.integers(1, 2**31)))
    for k, (n, g, a, tau, mu) in enumerate(want):
        inf, slab = r[2 * k], r[2 * k + 1]
        kr, kt = slab[2] / inf[2], slab[5] / inf[2]
        # standard errors of the ratios (the two runs are independent)
        se_r = kr * math.hypot(slab[6] / max(slab[2], 1e-12), inf[6] / inf[2])
        se_t = math.hypot(slab[7] / inf[2], kt * inf[6] / inf[2])
        tr, tt = (float(x) for x in lib.thin_slab_kappa(a, g, tau, n, mu))
        what = f"n={n} g={g} alpha={a:.4f} tau={tau:.3f} mu={mu:.2f}"
        assert abs(tr - kr) <= KAPPA_TOLERANCE * max(kr, 0.1) + 4 * se_r, f"kappa_R {what}: table {tr:.4f}, MC {kr:.4f}"
        assert abs(tt - kt) <= KAPPA_TOLERANCE * max(kt, 0.1) + 4 * se_t, f"kappa_T {what}: table {tt:.4f}, MC {kt:.4f}"


def slab_error(b, g, side, seed, spp=1024, **opts):
    want = np.array([(lambda r: r.UR1 if side == "R" else r.UT1)(exact.slab(a, g, b, 1.4, quad_pts=32))
                     for a in albedo(g, 1.4)])
    r = run(slab_scene(b, g, 1.4, side), "rtsss", spp, seed=seed, interface="dielectric", max_depth=64, **opts)
    px = r.color.reshape(-1, 3).astype(np.float64)
    return px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px)), want


@pytest.mark.parametrize("g", [0.0, 0.8])
@pytest.mark.parametrize("b", [0.5, 1.0, 2.0, 5.0])
@pytest.mark.parametrize("side", ["R", "T"])
def test_method_on_thin_slabs(b, side, g, rng):
    """Measured (docs/validation.md §2, ior 1.4): within 4.6% at g = 0, 7.1% at g = 0.8."""
    pytest.importorskip("iadpython")
    mean, se, want = slab_error(b, g, side, int(rng.integers(2**62)))
    ok = np.abs(mean - want) <= 0.10 * want + 3 * se
    assert np.all(ok), (f"b={b} g={g} {side}: rtsss {np.round(mean, 4)} exact {np.round(want, 4)} "
                        f"({np.round(100 * (mean - want) / want, 1)}%)")


def _mesh(m, material, obj):
    return {"positions": m.vertices.astype(np.float32), "indices": m.faces.astype(np.int32), "normals": None,
            "uvs": None, "material": material, "object": obj, "emission": [0.0, 0.0, 0.0]}


def hollow_ball_scene(light_z, hollow=True):
    """A hollow ball of skin (radius 20 mm, wall 3 mm) round a black core that fills its cavity (or, hollow
    False, a solid ball of skin), seen from +z, under one directional light travelling along light_z (+1: from
    behind)."""
    trimesh = pytest.importorskip("trimesh")
    from method_vs_walk import SKIN_MFP
    outer = trimesh.creation.icosphere(4, radius=0.02)
    inner = trimesh.creation.icosphere(4, radius=0.017)
    inner.invert()
    meshes = ([_mesh(trimesh.util.concatenate([outer, inner]), 0, 0),
               _mesh(trimesh.creation.icosphere(3, radius=0.016), 1, 1)] if hollow else [_mesh(outer, 0, 0)])
    return {"camera": {"position": [0, 0, 0.09], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 8.0,
                       "width": 16, "height": 16},
            "materials": [dict(SKIN_MFP), {"type": "diffuse", "color": [0, 0, 0]}],
            "meshes": meshes,
            "lights": [{"type": "directional", "direction": [0, 0, light_z], "irradiance": [1, 1, 1]}]}


def test_far_side_hits_beyond_the_far_side_do_not_see_through_a_cavity(rng):
    """A far-side probe hit deeper than the part's own thickness (the inner wall of a hollow head's far side,
    seen from the cheek) is weighted as the far face of a slab as deep as it lies (ThinSlabAt::far_weight), not
    by the part's kappa_T: light from behind the hollow ball cannot cross its black core, and the walk finds
    none at the front's centre (0 in 2 x 4096 spp). rtsss treats what lies between as medium, so it may show
    what a solid ball of skin transmits there (the method's error: the walk 0.8% of the front-lit value, rtsss
    1.9%), never more: measured 1.1% through the cavity, where the part's kappa_T showed the far hemisphere's lit
    outside at 5.6%. Mutation check: far_weight taking the part's kappa_T fails it."""
    seed = int(rng.integers(2**62))
    c = (slice(5, 11), slice(5, 11), 0)
    back = run(hollow_ball_scene(1.0), "rtsss", 128, seed=seed, max_depth=0, interface="dielectric").color[c].mean()
    solid = run(hollow_ball_scene(1.0, hollow=False), "rtsss", 128, seed=seed + 1, max_depth=0,
                interface="dielectric").color[c].mean()
    front = run(hollow_ball_scene(-1.0), "rtsss", 64, seed=seed, max_depth=0, interface="dielectric").color[c].mean()
    assert back < solid, (back, solid, front)
