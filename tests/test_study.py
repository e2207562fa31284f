"""Regression tests of the ground-truth study (bench/study.py, docs/validation.md):
small, fast versions of its measurements, with the values measured by the
study stated and the bounds set from them with room for the tests' own
Monte Carlo noise (patch means of 16 x 16 pixels: relative standard errors of
0.3-1%, see the `truth` rows of docs/validation.md).
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from study_scenes import patch_mean, render_variant, slab_scene  # noqa: E402

from rtsss import lib  # noqa: E402


def slab_errors(T, backlit, variants, spp=32, spp_ref=256):
    core = slab_scene(T, backlit, pixels=16)
    ref, _ = patch_mean(render_variant(core, "randomwalk", spp_ref, seed=101).color)
    return {v: (patch_mean(render_variant(core, v, spp, seed=202).color)[0] - ref) / ref for v in variants}


def test_transmission_and_single_scattering_repair_thin_backlit_parts():
    # Measured (docs/validation.md, 0.5 mfp backlit slab): the diffusion estimator
    # alone misses the light through the part completely (-100%); with ray-traced
    # transmission and single scattering the error is -17%: 5.8 times smaller.
    e = slab_errors(0.5, True, ["diffusion", "rtsss"])
    assert e["diffusion"] < -0.99
    assert abs(e["rtsss"]) < abs(e["diffusion"]) / 4, e


def test_thin_slab_correction_carries_the_light_through_thin_backlit_parts():
    # The seed's estimators (above) leave -16% at 0.5 mfp and -70% at 2 mfp on the
    # backlit slab: the profile's multiply scattered light through the part is
    # missing. With the thin-slab correction (docs/theory.md §7.2) measured -0.5%
    # and -0.7% against the walk with the same (diffuse) interface; bound 5%
    # (the patch means' noise is about 1%). Mutation check: thin_slab off fails.
    for T in (0.5, 2.0):
        e = slab_errors(T, True, ["rtsss+thin_slab"])
        assert abs(e["rtsss+thin_slab"]) < 0.05, (T, e)


def test_diffusion_alone_is_accurate_on_thick_front_lit_parts():
    # Measured: +0.5% on a front-lit 20 mfp slab (+1.7% at 10 mfp); bound 3%.
    e = slab_errors(20.0, False, ["diffusion", "rtsss"])
    assert abs(e["diffusion"]) < 0.03, e
    # and the full method stays close there too (measured +1.6%; bound 5%).
    assert abs(e["rtsss"]) < 0.05, e


def test_two_sided_distance_sampling_beats_uniform_stepping():
    # Single scattering of a 5 mfp slab lit from both sides (light term one):
    # per-sample variance of rtsss's two-sided distance sampling against uniform
    # random stepping (pdf 1/L), equal sample count, both unbiased. Measured
    # ratio 0.45 (0.83 at 2 mfp, 0.22 at 10 mfp); bound 0.6.
    rng = np.random.default_rng()
    n, T = 200_000, 5.0
    st = np.ones(3)
    ss = 0.99 * st
    u = rng.random((n, 6))
    ws, _ = lib.sample_hg(np.array([0.0, 0.0, -1.0]), 0.0, u[:, 2], u[:, 3])

    def estimate(t, pdf):
        h = np.where(ws[:, 2] < 0, (T - t) / np.maximum(-ws[:, 2], 1e-12), t / np.maximum(ws[:, 2], 1e-12))
        return lib.single_scattering_weight(ss, st, t, np.minimum(h, 1e30), pdf)[:, 0].astype(np.float64)

    d = lib.sample_distance_two_sided(st, T, np.ones(3), u[:, 0], u[:, 5], u[:, 1])
    ours = estimate(d.t, d.pdf)
    uniform = estimate(u[:, 4] * T, np.full(n, 1.0 / T))
    # Same expectation (both unbiased), within 5 standard errors.
    se = np.sqrt(ours.var() / n + uniform.var() / n)
    assert abs(ours.mean() - uniform.mean()) < 5 * se
    assert ours.var() < 0.6 * uniform.var(), ours.var() / uniform.var()
