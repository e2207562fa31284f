"""Warping functions of rtsss/sampling.h against their own pdfs."""

import numpy as np
import pytest
from scipy import integrate

from rtsss import lib
from stats import assert_chi2, direction_histogram, integrate_over_bins, sphere_bins

N = 400_000


def test_cosine_hemisphere_matches_pdf(rng):
    u = rng.random((N, 2))
    w = lib.sample_cosine_hemisphere(u[:, 0], u[:, 1])
    assert np.allclose(np.linalg.norm(w, axis=1), 1, atol=1e-5)
    assert np.all(w[:, 2] >= 0)
    ce, pe = sphere_bins(16, 16)
    h = direction_histogram(w, ce, pe)
    expected = integrate_over_bins(lambda d: lib.pdf_cosine_hemisphere(d[:, 2]), ce, pe)
    assert_chi2(h, expected, N, "cosine hemisphere")


def test_uniform_sphere_matches_pdf(rng):
    u = rng.random((N, 2))
    w = lib.sample_uniform_sphere(u[:, 0], u[:, 1])
    ce, pe = sphere_bins(16, 16)
    h = direction_histogram(w, ce, pe)
    expected = np.full(h.shape, 1.0 / h.size)
    assert_chi2(h, expected, N, "uniform sphere")


def test_direction_pdfs_integrate_to_one():
    ce, pe = sphere_bins(32, 8)
    total = integrate_over_bins(lambda d: lib.pdf_cosine_hemisphere(d[:, 2]), ce, pe).sum()
    assert abs(total - 1) < 1e-4


@pytest.mark.parametrize("a", [0.3, 1.0, 17.0])
def test_exponential_matches_pdf_and_inverts(rng, a):
    x = lib.sample_exponential(rng.random(N), a)
    edges = np.quantile(x, np.linspace(0, 1, 41))  # data-driven edges are fine: expectation is exact per edge
    edges[0], edges[-1] = 0.0, np.inf
    cdf = 1 - np.exp(-a * edges)
    h, _ = np.histogram(x, edges)
    assert_chi2(h, np.diff(cdf), N, f"exponential a={a}")
    total, _ = integrate.quad(lambda t: float(lib.pdf_exponential(t, a)), 0, np.inf)
    assert abs(total - 1) < 1e-6
    u = rng.random(1000) * 0.999
    assert np.allclose(lib.invert_exponential_sample(lib.sample_exponential(u, a), a), u, atol=2e-6)


@pytest.mark.parametrize("a,L", [(1.0, 0.2), (2.5, 1.0), (0.1, 30.0), (3.0, np.inf)])
def test_truncated_exponential_matches_pdf(rng, a, L):
    x = lib.sample_truncated_exponential(rng.random(N), a, L)
    assert np.all((x >= 0) & (x <= L))
    hi = L if np.isfinite(L) else 12.0 / a
    edges = np.linspace(0, hi, 33)
    mass = 1 - np.exp(-a * L)
    prob = (np.exp(-a * edges[:-1]) - np.exp(-a * edges[1:])) / mass
    h, _ = np.histogram(x, edges)
    assert_chi2(h, prob, N, f"truncated exponential a={a} L={L}")
    total, _ = integrate.quad(lambda t: float(lib.pdf_truncated_exponential(t, a, L)), 0, hi, limit=200)
    assert abs(total - (1 if np.isfinite(L) else 1 - np.exp(-12))) < 1e-5


@pytest.mark.parametrize("w", [(1, 1, 1), (0.7, 0.2, 0.1), (0, 2, 1), (0, 0, 3), (0, 0, 0)])
def test_discrete3_frequencies_and_reuse(rng, w):
    u = rng.random(N)
    idx, prob, u2 = lib.sample_discrete3(np.array(w, float), u)
    p = np.asarray(w, float) / sum(w) if sum(w) > 0 else np.full(3, 1 / 3)
    h = np.bincount(idx, minlength=3)
    assert_chi2(h, p, N, f"discrete3 {w}")
    assert np.allclose(prob, p[idx])
    # The reused sample must be uniform and independent of the choice.
    for i in range(3):
        sel = u2[idx == i]
        if sel.size > 1000:
            hh, _ = np.histogram(sel, np.linspace(0, 1, 21))
            assert_chi2(hh, np.full(20, 0.05), sel.size, f"discrete3 reuse, index {i}")


def test_frame_is_orthonormal(rng):
    n = rng.normal(size=(20000, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    n[:4] = [[0, 0, 1], [0, 0, -1], [1, 0, 0], [0, -1, 0]]
    t, b = lib.frame_from_normal(n)
    for v in (t, b):
        assert np.allclose(np.linalg.norm(v, axis=1), 1, atol=1e-5)
    assert np.max(np.abs(np.sum(t * b, 1))) < 1e-5
    assert np.max(np.abs(np.sum(t * n, 1))) < 1e-5
    assert np.max(np.abs(np.sum(b * n, 1))) < 1e-5
    assert np.allclose(np.cross(t, b), n, atol=1e-5)  # right-handed


def test_sampling_rejects_bad_input():
    with pytest.raises(ValueError, match="a = -1"):
        lib.sample_exponential(0.5, -1.0)
    with pytest.raises(ValueError, match="u"):
        lib.sample_cosine_hemisphere(np.nan, 0.5)
    with pytest.raises(ValueError, match="weights"):
        lib.sample_discrete3((1.0, -1.0, 0.0), 0.5)
