"""Lambertian reflection and transmission lobes (rtsss/lambert.h)."""

import numpy as np

from rtsss import lib
from stats import assert_chi2, direction_histogram, integrate_over_bins, sphere_bins

N = 300_000


def test_reflection_sampling_and_energy(rng):
    wo = np.array([0.3, 0.1, 0.9])
    wo /= np.linalg.norm(wo)
    wi = lib.sample_lambert_reflection(wo, rng.random(N), rng.random(N))
    assert np.all(wi[:, 2] >= 0)
    ce, pe = sphere_bins(16, 8)
    expected = integrate_over_bins(lambda x: lib.pdf_lambert_reflection(wo, x), ce, pe)
    assert abs(expected.sum() - 1) < 1e-4
    assert_chi2(direction_histogram(wi, ce, pe), expected, N, "lambert reflection")
    alb = integrate_over_bins(lambda x: lib.eval_lambert_reflection((0.5, 0.25, 1.0), wo, x)[:, 1] * np.abs(x[:, 2]),
                              ce, pe).sum()
    assert abs(alb - 0.25) < 1e-4
    assert np.all(lib.eval_lambert_reflection((1, 1, 1), wo, -wi) == 0)


def test_transmission_sampling_and_energy(rng):
    wo = np.array([0.0, 0.6, 0.8])
    wi = lib.sample_lambert_transmission(wo, rng.random(N), rng.random(N))
    assert np.all(wi[:, 2] <= 0)
    ce, pe = sphere_bins(16, 8)
    expected = integrate_over_bins(lambda x: lib.pdf_lambert_transmission(wo, x), ce, pe)
    assert abs(expected.sum() - 1) < 1e-4
    assert_chi2(direction_histogram(wi, ce, pe), expected, N, "lambert transmission")
    t = integrate_over_bins(lambda x: lib.eval_lambert_transmission((0.7, 0.7, 0.7), wo, x)[:, 0] * np.abs(x[:, 2]),
                            ce, pe).sum()
    assert abs(t - 0.7) < 1e-4
