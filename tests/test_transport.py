"""Boundary model, BSSRDF evaluation, transmission and single scattering
(rtsss/bssrdf.h, transmission.h, single_scattering.h), each checked against
an analytic or quadrature value of the integral it estimates."""

import numpy as np
import pytest
from scipy import special

from rtsss import lib
from stats import (assert_chi2, assert_mean, direction_histogram, gauss_legendre, graded_edges, integrate_over_bins,
                   sphere_bins)

N = 300_000
SIGMA_T = np.array([0.8, 2.0, 5.0])


@pytest.mark.parametrize("fresnel", [False, True])
@pytest.mark.parametrize("eta", [1.0, 1.33, 1.4, 1.6])
def test_entry_lobe_is_normalised(fresnel, eta):
    e = np.linspace(0, 1, 65)
    total = gauss_legendre(lambda c: 2 * np.pi * c * lib.boundary_entry_weight(c, eta, fresnel) / np.pi, e).sum()
    assert total == pytest.approx(1.0, abs=3e-4)


def test_boundary_weights():
    c = np.linspace(0.01, 1, 50)
    assert np.allclose(lib.boundary_exit_weight(c, 1.4, True), 1 - lib.fresnel_dielectric(c, 1.4))
    assert np.all(lib.boundary_exit_weight(c, 1.4, False) == 1)
    assert np.all(lib.boundary_entry_weight(c, 1.4, False) == 1)
    hw, light = np.array([0.2, 0.5, 1.0]), np.array([2.0, 1.0, 3.0])
    L = lib.eval_bssrdf(hw, light, 0.6, 1.4, True)
    assert np.allclose(L, hw * light * 0.6 * (1 - lib.fresnel_dielectric(0.6, 1.4))
                       / lib.fresnel_diffuse_transmittance(1.4) / np.pi, rtol=1e-5)
    assert np.all(lib.eval_bssrdf(hw, light, -0.1, 1.4, True) == 0)


def test_flat_slab_uniform_light_gives_albedo(rng):
    # A flat semi-infinite surface under uniform radiance 1: L_o = W_out * A F(r_max)
    # per channel. Disk samples with channel MIS, each lit by a cosine-sampled
    # light direction (Li/pdf = pi / cos).
    mat = dict(transmission_color=(0.9, 0.6, 0.3), scattering_color=(1.0, 0.5, 0.25), scale=1.0, anisotropy=0.0)
    p = lib.diffusion_profile(**mat)
    u = rng.random((N, 5))
    s = lib.sample_profile(**mat, u_channel=u[:, 0], u_radius=u[:, 1], u_phi=u[:, 2])
    wl = lib.sample_cosine_hemisphere(u[:, 3], u[:, 4])
    cos = wl[:, 2]
    L = lib.eval_bssrdf(s.weight, (np.pi / np.maximum(cos, 1e-12))[:, None] * np.ones(3), cos, 1.4, True)
    L = L * lib.boundary_exit_weight(0.8, 1.4, True)
    # The Fresnel entry lobe differs from the cosine sampling: its mean is one.
    for c in range(3):
        expected = float((1 - lib.fresnel_dielectric(0.8, 1.4)) * p.A[c] * lib.burley_cdf(p.r_max, p.d[c]))
        assert_mean(L[:, c], expected, f"flat slab channel {c}", rel_floor=1e-4)


def test_diffuse_refraction_sampler(rng):
    n = np.array([0.3, -0.5, 0.8])
    n /= np.linalg.norm(n)
    wo = n
    u1, u2 = rng.random(N), rng.random(N)
    s = lib.sample_refraction_diffuse(n, wo, u1, u2)
    # The concentric map sends u = 0 or 1 (in float32: within 2^-25 of them, about 4 in 10^8)
    # to the horizon, a direction of density 0: only those samples may be invalid. Whether one
    # is depends on the rounding of cos^2 + sin^2 at its angle (measured: a quarter of them come
    # out a hair above the horizon, valid, with their pdf), so the test asks no more than that.
    on_edge = np.zeros(N, bool)
    for u in (u1, u2):
        on_edge |= np.abs(np.float32(2) * u.astype(np.float32) - np.float32(1)) == 1
    assert np.all(s.valid | on_edge)
    s = type(s)(*(np.asarray(f)[s.valid] for f in s))
    assert np.all(s.dir @ n <= 1e-6)
    assert np.allclose(s.pdf, lib.pdf_refraction_diffuse(n, s.dir), rtol=1e-4)
    assert np.allclose(s.weight, 1)
    t, b = lib.frame_from_normal(-n)
    local = s.dir @ np.stack([t, b, -n]).T
    ce, pe = sphere_bins(16, 8)
    expected = integrate_over_bins(lambda x: lib.pdf_cosine_hemisphere(x[:, 2]), ce, pe)
    assert_chi2(direction_histogram(local, ce, pe), expected, N, "diffuse refraction")
    sf = lib.sample_refraction_diffuse(n, wo, 0.3, 0.6, eta=1.4, fresnel=True)
    assert np.allclose(sf.weight, 1 - lib.fresnel_dielectric(1.0, 1.4), atol=1e-6)


def test_specular_refraction_sampler():
    n = np.array([0.0, 0.0, 1.0])
    th = np.linspace(0, 1.5, 20)
    wo = np.stack([np.sin(th), 0 * th, np.cos(th)], 1)
    s = lib.sample_refraction_specular(n, wo, 1.4)
    assert np.all(s.valid)
    assert np.allclose(np.sin(th), 1.4 * np.sqrt(1 - s.dir[:, 2] ** 2), atol=1e-5)
    assert np.allclose(s.weight[:, 0], 1 - lib.fresnel_dielectric(np.cos(th), 1.4), atol=1e-6)
    # wo below the surface (a shading normal): no entry, as for the rough sampler. Found in review: refract
    # flipped sides and returned, as valid, a direction out of the volume (dot(dir, n) > 0).
    below = lib.sample_refraction_specular(n, wo * [1, 1, -1], 1.4)
    assert not np.any(below.valid) and np.all(below.weight == 0)
    assert np.all(s.dir[:, 2] < 0)


@pytest.mark.parametrize("fresnel", [False, True])
@pytest.mark.parametrize("thickness", [0.05, 0.5, 2.0])
def test_backlit_slab_boundary_term(rng, fresnel, thickness):
    # Slab of thickness T lit from behind by uniform radiance 1. The unscattered
    # (Beer-Lambert) light seen from the front is W_out(wo) * 2 E3(sigma_t T).
    n = np.array([0.0, 0.0, 1.0])
    wo = np.array([0.0, 0.0, 1.0])
    u = rng.random((N, 4))
    s = lib.sample_refraction_diffuse(n, wo, u[:, 0], u[:, 1], eta=1.4, fresnel=fresnel)
    # An invalid sample (direction exactly on the horizon, pdf 0) carries nothing.
    L_path = np.where(s.valid, thickness / np.maximum(np.abs(s.dir[:, 2]), 1e-30), 0.0)
    wl = lib.sample_cosine_hemisphere(u[:, 2], u[:, 3])       # light at the back, around the back normal -z
    light_over_pdf = np.pi / np.maximum(wl[:, 2], 1e-12)
    L = lib.eval_transmission(s.weight, SIGMA_T, L_path, light_over_pdf[:, None] * np.ones(3), wl[:, 2],
                              eta=1.4, fresnel=fresnel) * s.valid[:, None]
    w_out = (1 - lib.fresnel_dielectric(1.0, 1.4)) if fresnel else 1.0
    for c in range(3):
        assert_mean(L[:, c], w_out * 2 * special.expn(3, SIGMA_T[c] * thickness), f"backlit slab c={c}",
                    rel_floor=1e-4)


@pytest.mark.parametrize("L", [0.3, 2.0, np.inf])
def test_distance_sampler_matches_pdf(rng, L):
    weights = np.array([0.2, 0.5, 0.3])
    u = rng.random((N, 2))
    s = lib.sample_distance(SIGMA_T, L, weights, u[:, 0], u[:, 1])
    assert np.all((s.t >= 0) & (s.t <= L))
    assert np.allclose(s.pdf, lib.pdf_distance(SIGMA_T, L, weights, s.t), rtol=1e-5)
    hi = L if np.isfinite(L) else 15 / SIGMA_T.min()
    edges = np.linspace(0, hi, 41)
    prob = gauss_legendre(lambda t: lib.pdf_distance(SIGMA_T, L, weights, t), edges)
    if np.isfinite(L):
        assert abs(prob.sum() - 1) < 1e-5
    assert_chi2(np.histogram(s.t, edges)[0], prob, N, f"distance sampling L={L}")
    assert np.allclose(np.bincount(s.channel, minlength=3) / N, weights, atol=5 * np.sqrt(0.25 / N))


def slab_single_scattering(sigma_s, sigma_t, T, g):
    """Single scattering of a slab entered at normal incidence, everything
    outside at radiance one (normalised exit lobe: the light term is one):
    sigma_s int_0^T e^{-st t} 2 pi int_0^1 [p(mu) e^{-st (T-t)/mu} + p(-mu) e^{-st t/mu}] dmu dt."""
    def hg(c):
        return (1 - g * g) / (4 * np.pi * (1 + g * g - 2 * g * c) ** 1.5)
    x, w = np.polynomial.legendre.leggauss(48)
    te = np.linspace(0, T, 33)
    me = graded_edges(0, 1, 0.0, n=30, smallest=1e-6)
    tt = (0.5 * (te[1:] - te[:-1])[:, None] * x + 0.5 * (te[1:] + te[:-1])[:, None]).ravel()
    wt = (0.5 * (te[1:] - te[:-1])[:, None] * w).ravel()
    mm = (0.5 * (me[1:] - me[:-1])[:, None] * x + 0.5 * (me[1:] + me[:-1])[:, None]).ravel()
    wm = (0.5 * (me[1:] - me[:-1])[:, None] * w).ravel()
    t, mu = tt[:, None], mm[None, :]
    inner = hg(mu) * np.exp(-sigma_t * (T - t) / mu) + hg(-mu) * np.exp(-sigma_t * t / mu)
    return sigma_s * np.sum(wt * np.exp(-sigma_t * tt) * 2 * np.pi * (inner @ wm))


@pytest.mark.parametrize("g", [0.0, 0.6, -0.4])
@pytest.mark.parametrize("T", [0.2, 1.5])
def test_single_scattering_estimator_on_slab(rng, g, T):
    sigma_s = SIGMA_T * np.array([0.9, 0.7, 0.5])
    dir_in = np.array([0.0, 0.0, -1.0])
    u = rng.random((N, 6))
    d = lib.sample_distance(SIGMA_T, T, np.ones(3), u[:, 0], u[:, 1])
    ws, _ = lib.sample_hg(dir_in, g, u[:, 2], u[:, 3])
    h = np.where(ws[:, 2] < 0, (T - d.t) / np.maximum(-ws[:, 2], 1e-12), d.t / np.maximum(ws[:, 2], 1e-12))
    h = np.minimum(h, 1e30)
    pw = lib.single_scattering_weight(sigma_s, SIGMA_T, d.t, h, d.pdf)
    wl = lib.sample_cosine_hemisphere(u[:, 4], u[:, 5])
    L = lib.eval_single_scattering(np.ones(3), pw, (np.pi / np.maximum(wl[:, 2], 1e-12))[:, None] * np.ones(3),
                                   wl[:, 2])
    for c in range(3):
        assert_mean(L[:, c], slab_single_scattering(sigma_s[c], SIGMA_T[c], T, g), f"slab SS g={g} T={T} c={c}",
                    rel_floor=1e-4)


@pytest.mark.parametrize("L", [0.3, 2.0, 6.0])
def test_two_sided_distance_sampler_matches_pdf(rng, L):
    weights = np.array([0.2, 0.5, 0.3])
    u = rng.random((N, 3))
    s = lib.sample_distance_two_sided(SIGMA_T, L, weights, u[:, 0], u[:, 1], u[:, 2])
    assert np.all((s.t >= 0) & (s.t <= L))
    assert np.allclose(s.pdf, lib.pdf_distance_two_sided(SIGMA_T, L, weights, s.t), rtol=1e-5)
    edges = np.linspace(0, L, 41)
    prob = gauss_legendre(lambda t: lib.pdf_distance_two_sided(SIGMA_T, L, weights, t), edges)
    assert abs(prob.sum() - 1) < 1e-5
    assert_chi2(np.histogram(s.t, edges)[0], prob, N, f"two-sided distance sampling L={L}")


def test_segment_distance_sampler_without_a_far_side_is_the_one_sided_one(rng):
    """L = inf (no far side found: docs/library.md 5.c leaves thickness INFINITY). Found in review: the
    two-sided sampler's mirrored half returned t = inf with a NaN pdf there, and the other half a halved pdf;
    sample_distance_segment picks the one-sided sampler for an infinite L and the two-sided one otherwise."""
    weights = np.array([0.2, 0.5, 0.3])
    u = rng.random((N, 3))
    s = lib.sample_distance_segment(SIGMA_T, np.inf, weights, u[:, 0], u[:, 1], u[:, 2])
    one = lib.sample_distance(SIGMA_T, np.inf, weights, u[:, 0], u[:, 2])
    assert np.array_equal(s.t, one.t) and np.array_equal(s.pdf, one.pdf) and np.all(np.isfinite(s.pdf))
    assert np.array_equal(lib.pdf_distance_segment(SIGMA_T, np.inf, weights, s.t), one.pdf)
    both = lib.sample_distance_segment(SIGMA_T, 2.0, weights, u[:, 0], u[:, 1], u[:, 2])
    two = lib.sample_distance_two_sided(SIGMA_T, 2.0, weights, u[:, 0], u[:, 1], u[:, 2])
    assert np.array_equal(both.t, two.t) and np.array_equal(both.pdf, two.pdf)
    with pytest.raises(ValueError, match="L = inf is out of range"):   # the two-sided one wants a finite L
        lib.sample_distance_two_sided(SIGMA_T, np.inf, weights, 0.5, 0.5, 0.5)


@pytest.mark.parametrize("T", [0.2, 1.5, 5.0])
def test_two_sided_single_scattering_is_unbiased_on_slab(rng, T):
    sigma_s = SIGMA_T * np.array([0.9, 0.7, 0.5])
    u = rng.random((N, 7))
    d = lib.sample_distance_two_sided(SIGMA_T, T, np.ones(3), u[:, 0], u[:, 6], u[:, 1])
    ws, _ = lib.sample_hg(np.array([0.0, 0.0, -1.0]), 0.3, u[:, 2], u[:, 3])
    h = np.where(ws[:, 2] < 0, (T - d.t) / np.maximum(-ws[:, 2], 1e-12), d.t / np.maximum(ws[:, 2], 1e-12))
    pw = lib.single_scattering_weight(sigma_s, SIGMA_T, d.t, np.minimum(h, 1e30), d.pdf)
    for c in range(3):
        assert_mean(pw[:, c], slab_single_scattering(sigma_s[c], SIGMA_T[c], T, 0.3), f"two-sided SS T={T} c={c}",
                    rel_floor=1e-4)
