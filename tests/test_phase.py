"""Henyey-Greenstein phase function (rtsss/phase.h)."""

import numpy as np
import pytest

from rtsss import lib
from stats import (assert_chi2, assert_mean, direction_histogram, gauss_legendre, graded_edges, integrate_over_bins,
                   sphere_bins)

N = 400_000
GS = [-0.9, -0.5, -1e-4, 0.0, 1e-4, 0.3, 0.8, 0.95]


@pytest.mark.parametrize("g", GS)
def test_pdf_integrates_to_one(g):
    edges = graded_edges(-1, 1, 1.0 if g >= 0 else -1.0)
    total = gauss_legendre(lambda c: 2 * np.pi * lib.eval_hg(c, g), edges).sum()
    assert abs(total - 1) < 1e-5


@pytest.mark.parametrize("g", GS)
def test_cos_theta_sampler_matches_pdf(rng, g):
    c = lib.sample_hg_cos_theta(rng.random(N), g)
    assert np.all(np.abs(c) <= 1)
    # Edges uniform in the CDF of a reference pdf computed independently by quadrature.
    edges = np.linspace(-1, 1, 41)
    fine = np.unique(np.concatenate([edges, graded_edges(-1, 1, 1.0 if g >= 0 else -1.0)]))
    per_fine = gauss_legendre(lambda x: 2 * np.pi * lib.eval_hg(x, g), fine)
    prob = np.array([per_fine[(fine[:-1] >= a) & (fine[1:] <= b)].sum() for a, b in zip(edges[:-1], edges[1:])])
    h, _ = np.histogram(c, edges)
    assert_chi2(h, prob, N, f"HG cos theta g={g}")


@pytest.mark.parametrize("g", GS)
def test_mean_cosine_is_g(rng, g):
    c = lib.sample_hg_cos_theta(rng.random(N), g)
    assert_mean(c, g, f"HG mean cosine g={g}")


def test_forward_convention():
    # g = 0.9 scatters forward: the scattered direction stays close to the
    # propagation direction, and the density is largest at cos theta = 1.
    assert lib.eval_hg(1.0, 0.9) > 100 * lib.eval_hg(-1.0, 0.9)
    d = np.array([0.0, 0.0, -1.0])
    out, _ = lib.sample_hg(d, 0.9, np.random.default_rng(1).random(1000), np.random.default_rng(2).random(1000))
    assert np.mean(out @ d) > 0.85


@pytest.mark.parametrize("g", [-0.6, 0.0, 0.7])
def test_direction_sampler_matches_pdf(rng, g):
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    u = rng.random((N, 2))
    w, pdf = lib.sample_hg(d, g, u[:, 0], u[:, 1])
    assert np.allclose(np.linalg.norm(w, axis=1), 1, atol=1e-5)
    assert np.allclose(pdf, lib.pdf_hg(d, w, g), rtol=1e-4)
    ce, pe = sphere_bins(16, 12)
    h = direction_histogram(w, ce, pe)
    expected = integrate_over_bins(lambda x: lib.pdf_hg(d, x, g), ce, pe, sub=12)
    assert abs(expected.sum() - 1) < 1e-3
    assert_chi2(h, expected, N, f"HG directions g={g}")


def test_rejects_bad_anisotropy():
    for g in (1.0, -1.0, np.nan, 2.0):
        with pytest.raises(ValueError, match="g"):
            lib.eval_hg(0.5, g)


@pytest.mark.parametrize("g", [-0.999, -0.995, -0.99, -0.9, 0.9, 0.99, 0.999])
def test_cos_theta_sampler_is_the_exact_inverse_cdf_at_both_ends(g):
    """The float inversion against the textbook one in float64, on every float u near 0 and near 1 (one in
    ~50 of them). Found in review: for g < 0 the multiplied-out form cancelled as u -> 1 (cos error 0.4 at
    g = -0.999, so the sampler no longer matched eval_hg). The bound: a few float roundings of cos."""
    near0 = np.arange(0, 2 ** 17, 49, dtype=np.float32) * np.float32(2 ** -24)
    near1 = np.float32(1) - np.arange(1, 2 ** 17, 49, dtype=np.float32) * np.float32(2 ** -24)
    u = np.concatenate([near0, near1]).astype(np.float64)
    g = float(np.float32(g))   # the g the float code sees
    s = (1 - g * g) / (1 - g + 2 * g * u)
    exact = (1 + g * g - s * s) / (2 * g)
    assert np.max(np.abs(lib.sample_hg_cos_theta(u, g) - exact)) < 2e-6
