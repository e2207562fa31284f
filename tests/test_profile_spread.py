"""The diffusion profile spreads light as far as the medium behind its interface does (profile_length.h,
docs/theory.md §3.3): the table's factor against a fresh searchlight walk, and rtsss's glow into a shadow
against the certified random walk's on a flat slab (bench/edge_scenes.py)."""

from __future__ import annotations

import math
import secrets
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from edge_scenes import edge_scene, strips  # noqa: E402
from profile_length_table import log_factor, read_table  # noqa: E402

from render_util import run  # noqa: E402

from rtsss import lib  # noqa: E402


def test_no_interface_keeps_the_fit():
    for c in (0.05, 0.3, 0.6, 0.95):
        for g in (-0.9, 0.0, 0.5, 0.9):
            assert float(lib.profile_length_factor(c, g=g, ior=1.0)) == 1.0


def test_a_denser_interface_spreads_further():
    # Internal reflection grows with the index: the factor grows with it at every colour.
    for c in (0.2, 0.5, 0.85):
        f = [float(lib.profile_length_factor(c, g=0.0, ior=n)) for n in (1.0, 1.2, 1.4, 1.6, 2.0, 3.0)]
        assert all(b > a for a, b in zip(f, f[1:])), (c, f)


def test_the_sdk_reads_the_shipped_table():
    # At the nodes the SDK's factor is e^v of the generated data.
    tab = read_table()
    for i, n in ((4, 1.4), (6, 1.6)):
        for j, g in ((3, 0.0), (5, 0.6)):
            for k in (2, 7, 13):
                c = (k + 1) / 16
                assert float(lib.profile_length_factor(c, g=g, ior=n)) == pytest.approx(math.exp(tab[i, j, k]), rel=2e-5)


def test_factor_against_a_fresh_walk():
    # Off the nodes, a fresh pair of walks (behind ior n, and without an interface) measures the factor;
    # its noise is estimated from a second independent pair. The table's own interpolation error is
    # bounded by its generator's check (profile_length_data.h: mean 1%, at most 4.8%), hence 0.05 in the log.
    rng = np.random.default_rng(secrets.randbits(32))
    for _ in range(3):
        n, g, c = rng.uniform(1.25, 1.75), rng.uniform(-0.3, 0.6), rng.uniform(0.25, 0.85)
        runs = [log_factor(n, g, c, 60000, int(rng.integers(1 << 40))) for _ in range(2)]
        want, noise = np.mean(runs), abs(runs[0] - runs[1]) / 2 + 0.005
        got = math.log(float(lib.profile_length_factor(c, g=g, ior=n)))
        assert abs(got - want) < 3 * noise + 0.05, (n, g, c, got, runs)


@pytest.mark.parametrize("tc, g, ior", [((0.8, 0.5, 0.35), 0.0, 1.4), ((0.6, 0.6, 0.6), -0.3, 1.6)])
def test_glow_into_a_shadow_matches_the_walk(tc, g, ior):
    # The light a flat slab carries from the lit half into a wall's shadow, over the lit half's: rtsss's
    # dielectric against the walk's rough dielectric (direct light only), in red, the channel with the longest
    # profile. (The walk's glow is a heavy-tailed estimate, worst where the diffusion length is short against
    # the strip: at 1024 spp its blue came out half its value at 4096, with two runs agreeing to 5%; red moved
    # by 10-15%.) Its standard error comes from four independent walks; rtsss's profile is a fit with one
    # length per channel, so its shape error is allowed on top: up to 29% in this glow over five materials
    # (bench/profile_spread.py, docs/validation.md §3), hence 35%. Without the interface's factor rtsss's
    # glow was 66-78% short of the walk's in red (the mutation check).
    core = edge_scene(tc, g, ior)
    seed = secrets.randbits(20)
    walks = []
    for k in range(4):
        s, lit = strips(run(core, "randomwalk", 512, seed=seed + k, max_depth=0, interface="rough_dielectric").color)
        walks.append(s[0] / lit[0])
    walk, se = np.mean(walks), np.std(walks, ddof=1) / 2
    s, lit = strips(run(core, "rtsss", 256, seed=seed + 9, max_depth=0, interface="dielectric").color)
    got = s[0] / lit[0]
    assert abs(got / walk - 1) < 3 * se / walk + 0.35, (got, walks)


def test_the_library_profile_behind_an_interface_is_the_renderers():
    # lib.diffusion_profile(..., ior=n) is the profile of a material behind an interface of index n: the fit's
    # d of its coefficients, widened by the factor at its profile albedo; at ior 1 the fit's d itself.
    tc, sc, g = (0.8, 0.5, 0.35), (1.0, 0.5, 0.25), 0.3
    for n in (1.0, 1.4, 1.7):
        k = lib.compute_coefficients(transmission_color=tc, scattering_color=sc, scale=1e-3, anisotropy=g, ior=n)
        p = lib.diffusion_profile(transmission_color=tc, scattering_color=sc, scale=1e-3, anisotropy=g, ior=n)
        sa, ss = np.ravel(k.sigma_a), np.ravel(k.sigma_s)
        for c in range(3):
            A = float(np.ravel(k.surface_albedo)[c])
            want = float(lib.burley_d(1.0 / (sa[c] + (1 - g) * ss[c]), A, "diffuse_transmission_mfp"))
            want *= float(lib.profile_length_factor(A, g=g, ior=n))
            assert float(np.ravel(p.d)[c]) == pytest.approx(want, rel=1e-5), (n, c)
