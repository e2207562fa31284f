"""GGX distribution, visible-normal sampling and the specular layer (rtsss/microfacet.h)."""

import numpy as np
import pytest

from rtsss import lib
from stats import assert_chi2, direction_histogram, integrate_over_bins, sphere_bins

N = 400_000
ALPHAS = [(0.05, 0.05), (0.3, 0.3), (0.8, 0.8), (0.2, 0.6)]


def unit(theta, phi=0.3):
    return np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])


def hemi_bins(alpha):
    # Finer cos-theta bins near the pole for narrow lobes.
    ce = np.unique(np.concatenate([np.linspace(0, 1, 17), 1 - np.geomspace(1e-5, 0.2, 12)])) if alpha < 0.1 \
        else np.linspace(0, 1, 17)
    return ce, np.linspace(-np.pi, np.pi, 17)


@pytest.mark.parametrize("ax,ay", ALPHAS)
def test_D_is_normalised(ax, ay):
    ce, pe = hemi_bins(min(ax, ay))
    total = integrate_over_bins(lambda m: lib.ggx_D(ax, ay, m) * m[:, 2], ce, pe, sub=16).sum()
    assert abs(total - 1) < 2e-3


@pytest.mark.parametrize("ax,ay", ALPHAS)
@pytest.mark.parametrize("theta", [0.0, 0.7, 1.3])
def test_visible_normals_normalised_and_sampled(rng, ax, ay, theta):
    w = unit(theta)
    ce, pe = hemi_bins(min(ax, ay))
    expected = integrate_over_bins(lambda m: lib.ggx_D_visible(ax, ay, w, m), ce, pe, sub=16)
    # integral of G1(w) max(0, w.m) D(m) dm = cos(theta_w): D_visible integrates to one.
    assert abs(expected.sum() - 1) < 3e-3
    u = rng.random((N, 2))
    m = lib.sample_ggx_visible_normal(ax, ay, w, u[:, 0], u[:, 1])
    assert np.allclose(np.linalg.norm(m, axis=1), 1, atol=1e-5)
    assert np.all(m @ w >= -1e-6)  # never back-facing to the viewer
    h = direction_histogram(m, ce, pe)
    assert_chi2(h, expected / expected.sum(), N, f"VNDF alpha=({ax},{ay}) theta={theta}")


@pytest.mark.parametrize("ax,ay", ALPHAS)
@pytest.mark.parametrize("theta", [0.2, 1.0, 1.45])
def test_reflection_sampler_matches_pdf(rng, ax, ay, theta):
    wo = unit(theta, 1.1)
    u = rng.random((N, 2))
    wi, pdf, valid = lib.sample_ggx_reflection(ax, ay, wo, u[:, 0], u[:, 1])
    assert np.allclose(pdf[valid], lib.pdf_ggx_reflection(ax, ay, wo, wi[valid]), rtol=1e-3)
    # Bin around the mirror direction, where narrow lobes concentrate.
    wr = np.array([-wo[0], -wo[1], wo[2]])
    t, b = lib.frame_from_normal(wr)
    basis = np.stack([t, b, wr])            # rows: local axes in world coordinates
    local = wi[valid] @ basis.T
    ce, pe = hemi_bins(min(ax, ay))
    ce = np.unique(np.concatenate([-ce[::-1], ce]))  # the lobe can extend past 90 degrees from wr
    # The pdf is discontinuous at the horizon, which these bins do not follow: fine sub-quadrature.
    expected = integrate_over_bins(lambda x: lib.pdf_ggx_reflection(ax, ay, wo, x @ basis), ce, pe, sub=40)
    # Directions below the horizon are the missing mass: the pdf integrates to at most one.
    assert expected.sum() <= 1 + 3e-3
    h = direction_histogram(local, ce, pe)
    assert_chi2(h, expected, N, f"GGX reflection alpha=({ax},{ay}) theta={theta}")


def test_masking_properties():
    ax = ay = 0.4
    assert lib.ggx_G1(ax, ay, np.array([0, 0, 1.0])) == pytest.approx(1.0)
    th = np.linspace(0, 1.5, 50)
    g1 = lib.ggx_G1(ax, ay, np.stack([np.sin(th), 0 * th, np.cos(th)], 1))
    assert np.all(np.diff(g1) <= 1e-7) and np.all((g1 > 0) & (g1 <= 1))
    wo, wi = unit(0.4), unit(1.0, 2.0)
    assert lib.ggx_G(ax, ay, wo, wi) <= min(lib.ggx_G1(ax, ay, wo), lib.ggx_G1(ax, ay, wi)) + 1e-7
    # Smith Lambda of GGX has the closed form (sqrt(1 + a^2 tan^2) - 1) / 2.
    t = np.tan(1.0)
    assert lib.ggx_lambda(ax, ay, unit(1.0)) == pytest.approx(0.5 * (np.sqrt(1 + ax ** 2 * t ** 2) - 1), rel=1e-5)


@pytest.mark.parametrize("alpha", [0.1, 0.5])
def test_reflection_is_reciprocal_and_bounded(rng, alpha):
    wo = lib.sample_cosine_hemisphere(rng.random(2000), rng.random(2000))
    wi = lib.sample_cosine_hemisphere(rng.random(2000), rng.random(2000))
    f1 = lib.eval_ggx_reflection(alpha, alpha, 1.4, wo, wi)
    f2 = lib.eval_ggx_reflection(alpha, alpha, 1.4, wi, wo)
    assert np.allclose(f1, f2, rtol=1e-4, atol=1e-6)
    # Directional albedo <= 1 (single-scattering GGX loses energy, never gains).
    for theta in (0.0, 0.8, 1.4):
        w = unit(theta)
        ce, pe = hemi_bins(alpha)
        albedo = integrate_over_bins(lambda x: lib.eval_ggx_reflection(alpha, alpha, 1.4, w, x) * x[:, 2], ce, pe,
                                     sub=16).sum()
        assert 0 < albedo < 1


# ---------------------------------------------------------------- the rough dielectric interface
ETA = 1.4


def sphere_edges():
    return np.linspace(-1, 1, 49), np.linspace(-np.pi, np.pi, 25)


@pytest.mark.parametrize("alpha", [0.3, 0.6])
@pytest.mark.parametrize("theta", [0.3, 1.2, np.pi - 0.3, np.pi - 0.9])  # outside; inside, the last beyond TIR
def test_dielectric_sampler_matches_pdf(rng, alpha, theta):
    wo = unit(theta, 0.4)
    u = rng.random((N, 3))
    s = lib.sample_ggx_dielectric(alpha, alpha, ETA, wo, u[:, 0], u[:, 1], u[:, 2])
    v = s.valid
    assert v.mean() > 0.7
    assert np.allclose(s.pdf[v], lib.pdf_ggx_dielectric(alpha, alpha, ETA, wo, s.wi[v]), rtol=2e-3)
    assert np.all((s.wi[v, 2] * wo[2] > 0) == s.reflected[v])  # reflection stays, refraction crosses
    ce, pe = sphere_edges()
    expected = integrate_over_bins(lambda w: lib.pdf_ggx_dielectric(alpha, alpha, ETA, wo, w), ce, pe, sub=24)
    assert expected.sum() <= 1 + 2e-3
    assert_chi2(direction_histogram(s.wi[v], ce, pe), expected, N, f"rough dielectric alpha={alpha} theta={theta}")


@pytest.mark.parametrize("theta", [0.3, 1.2, np.pi - 0.3, np.pi - 0.9])
def test_dielectric_weight_is_eval_over_pdf(rng, theta):
    wo = unit(theta, 1.0)
    u = rng.random((20_000, 3))
    s = lib.sample_ggx_dielectric(0.4, 0.4, ETA, wo, u[:, 0], u[:, 1], u[:, 2])
    v = s.valid
    f = lib.eval_ggx_dielectric(0.4, 0.4, ETA, wo, s.wi[v])
    assert np.allclose(s.weight[v], f * np.abs(s.wi[v, 2]) / s.pdf[v], rtol=1e-3)
    # with visible-normal sampling the weight is G(wo, wi) / G1(wo), for both lobes
    assert np.allclose(s.weight[v], lib.ggx_G(0.4, 0.4, wo, s.wi[v]) / lib.ggx_G1(0.4, 0.4, wo), rtol=2e-3)


def test_dielectric_reciprocity(rng):
    """Reflection is symmetric; transmission obeys f(wi, wo) = f(wo, wi) / eta'^2 (eta' seen from wo)."""
    w = rng.normal(size=(20_000, 2, 3))
    w /= np.linalg.norm(w, axis=2, keepdims=True)
    wo, wi = w[:, 0], w[:, 1]
    f = lib.eval_ggx_dielectric(0.35, 0.35, ETA, wo, wi)
    b = lib.eval_ggx_dielectric(0.35, 0.35, ETA, wi, wo)
    etap = np.where(wo[:, 2] * wi[:, 2] > 0, 1.0, np.where(wo[:, 2] > 0, ETA, 1 / ETA))
    # Exact in real arithmetic. In float32 the pairs whose microfacet sees wo at grazing incidence
    # (wi inside near the critical angle, 1 - F below 0.1) lose up to tens of percent: left out.
    wm = wi * etap[:, None] + wo
    wm *= np.sign(wm[:, 2:3]) / np.linalg.norm(wm, axis=1, keepdims=True)
    T = 1 - lib.fresnel_dielectric(np.sum(wo * wm, axis=1), ETA)
    ok = (f > 1e-6) & (T > 0.1)
    assert ok.mean() > 0.3
    assert np.allclose(b[ok], f[ok] / etap[ok] ** 2, rtol=2e-3)


@pytest.mark.parametrize("theta", [0.0, 0.8, 1.4, np.pi - 0.2, np.pi - 0.7, np.pi - 0.9])
def test_dielectric_smooth_limit(rng, theta):
    """As alpha -> 0 the interface is the smooth one: nothing lost, reflected with the Fresnel probability."""
    wo = unit(theta, 0.2)
    n = 200_000
    u = rng.random((n, 3))
    s = lib.sample_ggx_dielectric(1e-3, 1e-3, ETA, wo, u[:, 0], u[:, 1], u[:, 2])
    energy = np.where(s.valid, s.weight, 0.0)
    assert abs(energy.mean() - 1) < 2e-3
    F = float(lib.fresnel_dielectric(wo[2], ETA))
    refl = (s.valid & s.reflected).mean()
    assert abs(refl - F) <= 5 * np.sqrt(F * (1 - F) / n) + 1e-4, (refl, F)


def test_ggx_dielectric_albedo_is_the_mean_sample_weight(rng):
    """ggx_dielectric_albedo (midpoint quadrature) against a Monte Carlo mean of sample_ggx_dielectric's
    weight (invalid samples count 0), from both sides; the bound is 4 standard errors plus the
    quadrature's own error at n = 64 (below 0.5% against n = 96 over these cases)."""
    n = 200_000
    for alpha, eta, mu in [(0.09, 1.4, 0.8), (0.36, 1.4, 0.3), (0.36, 1 / 1.4, 0.9), (0.16, 1 / 1.5, 0.5)]:
        wo = np.array([np.sqrt(1 - mu * mu), 0.0, mu])
        s = lib.sample_ggx_dielectric(alpha, alpha, eta, np.broadcast_to(wo, (n, 3)), rng.random(n), rng.random(n),
                                      rng.random(n))
        w = np.where(np.asarray(s.valid).ravel() > 0, np.asarray(s.weight).ravel(), 0.0)
        E = float(np.asarray(lib.ggx_dielectric_albedo(alpha, alpha, eta, mu, 64)).ravel()[0])
        assert abs(w.mean() - E) <= 4 * w.std() / np.sqrt(n) + 0.005, (alpha, eta, mu, w.mean(), E)
        assert E < 1.0


def test_ggx_dielectric_albedo_smooth_limit():
    for eta in (1.4, 1 / 1.4):
        for mu in (0.1, 0.5, 1.0):
            assert float(np.asarray(lib.ggx_dielectric_albedo(1e-4, 1e-4, eta, mu, 16)).ravel()[0]) == \
                pytest.approx(1.0, abs=2e-3)


def test_eta_one_passes_straight_through(rng):
    """An interface of eta 1 is none: every sample goes straight on (wi = -wo, weight 1, a delta), the
    densities are 0 (a delta lobe has none), and the albedo is 1. Before, every sample was invalid there
    and the albedo 0, which the renderer hid by taking ior 1 as 1.001."""
    n = 200
    wo = rng.normal(size=(n, 3))
    wo /= np.linalg.norm(wo, axis=1, keepdims=True)
    u = rng.random((n, 3))
    s = lib.sample_ggx_dielectric(0.3, 0.3, 1.0, wo, u[:, 0], u[:, 1], u[:, 2])
    assert np.all(s.valid == 1) and np.all(s.delta == 1) and np.all(s.reflected == 0)
    assert np.allclose(s.wi, -wo, atol=1e-6) and np.all(s.weight == 1)
    assert np.all(lib.eval_ggx_dielectric(0.3, 0.3, 1.0, wo, -wo) == 0)
    assert np.all(lib.pdf_ggx_dielectric(0.3, 0.3, 1.0, wo, -wo) == 0)
    assert np.allclose(lib.ggx_dielectric_albedo(0.3, 0.3, 1.0, np.linspace(0.05, 1, 8)), 1.0)
    other = lib.sample_ggx_dielectric(0.3, 0.3, 1.4, wo, u[:, 0], u[:, 1], u[:, 2])
    assert not np.any(other.delta)
