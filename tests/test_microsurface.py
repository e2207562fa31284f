"""The GGX dielectric microsurface walk (include/rtsss/microsurface.h) and what the random walk's
rough_dielectric interface takes from it: visible normals from either side of the horizon against their
density (chi-square), the walk's first bounce against the microfacet BSDF it must equal, reciprocity, the
smooth limit, the lobe factors against the microsurface's energies, and the exact rough half-space
(rtsss.exact.rough_half_space) against adding-doubling at roughness 0. Thresholds are from each estimate's own
standard error, with fresh seeds."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import special, stats

from rtsss import exact, lib


def f(x):
    return np.asarray(x, dtype=float)


def one(x):
    return float(np.asarray(x).ravel()[0])


def alpha_of(roughness):
    return one(lib.roughness_to_alpha(roughness))


def direction(cos):
    cos = np.asarray(cos, float)
    return np.stack([np.sqrt(np.maximum(0, 1 - cos * cos)), np.zeros_like(cos), cos], -1)


def walks(alpha, eta, wo, rng):
    n = len(wo)
    w, order, t = lib.microsurface_dielectric_walk(alpha, alpha, eta, wo.astype(np.float32),
                                                   float(rng.integers(1 << 24)), np.arange(n, dtype=np.float32))
    return f(w), f(order).ravel(), f(t).ravel() > 0.5


@pytest.mark.parametrize("alpha, cos", [(0.5, 0.6), (0.5, -0.4), (0.8, -0.9), (0.3, -0.15)])
def test_visible_normals_from_either_side_match_their_density(alpha, cos, rng):
    """sample_ggx_visible_normal_any against max(0, w.m) D(m) / ((1 + lambda_signed(w)) w.z), binned in
    (cos theta_m, phi_m); the density's integral (1: the signed Lambda's normalisation) is checked too."""
    w = direction(np.array([cos]))[0]
    w = np.array([w[0] * np.cos(0.7), w[0] * np.sin(0.7), w[2]])
    n = 200_000
    m = f(lib.sample_ggx_visible_normal_any(alpha, alpha, w, rng.random(n), rng.random(n)))
    nb, sub = 12, 48  # 48: the density has a kink at the visibility edge, which a coarser rule misses
    ct_edges, ph_edges = np.linspace(0, 1, nb + 1), np.linspace(-np.pi, np.pi, nb + 1)
    counts, _, _ = np.histogram2d(m[:, 2], np.arctan2(m[:, 1], m[:, 0]), [ct_edges, ph_edges])
    # The density integrated over each bin by a midpoint rule on a finer grid (d omega = d cos d phi).
    ct = (np.arange(nb * sub) + 0.5) / (nb * sub)
    ph = -np.pi + (np.arange(nb * sub) + 0.5) * 2 * np.pi / (nb * sub)
    C, P = np.meshgrid(ct, ph, indexing="ij")
    S = np.sqrt(1 - C * C)
    mm = np.stack([S * np.cos(P), S * np.sin(P), C], -1)
    lam = one(lib.ggx_lambda_signed(alpha, alpha, w))
    dens = np.maximum(0, mm @ w) * f(lib.ggx_D(alpha, alpha, mm)) / ((1 + lam) * w[2])
    cell = (1 / (nb * sub)) * (2 * np.pi / (nb * sub))
    p = (dens * cell).reshape(nb, sub, nb, sub).sum((1, 3))
    assert abs(p.sum() - 1) < 2e-3, p.sum()  # the normalisation (the midpoint rule is within 1e-4 of it)
    p = p / p.sum()
    e = n * p.ravel()
    big = e >= 10
    obs = np.append(counts.ravel()[big], counts.ravel()[~big].sum())
    exp = np.append(e[big], e[~big].sum())
    chi2 = float(np.sum((obs - exp) ** 2 / np.maximum(exp, 1e-12)))
    assert stats.chi2.sf(chi2, len(obs) - 1) > 1e-4, chi2


CASES = [(0.3, 1.4, 0.5), (0.6, 1.4, 0.2), (0.9, 1.4, 1.0), (0.6, 1 / 1.4, 0.8), (0.9, 1 / 1.5, 0.4)]


@pytest.mark.parametrize("roughness, eta, cos", CASES)
def test_first_bounce_is_the_microfacet_bsdf(roughness, eta, cos, rng):
    """The walk's single-bounce reflection is the GGX dielectric's reflection lobe (height-correlated G2 =
    1 / (1 + L_o + L_i)); its single-bounce transmission is the lobe with Heitz 2014's height-correlated G2
    for transmission, B(1 + L_o, 1 + L_i). Both by 256 x 256 quadrature over visible normals."""
    a = alpha_of(roughness)
    n = 200_000
    _, order, t = walks(a, eta, np.repeat(direction(np.array([cos])), n, 0), rng)
    R1, T1 = np.mean((order == 1) & ~t), np.mean((order == 1) & t)
    R_ss = one(lib.ggx_dielectric_albedo_split(a, a, eta, cos, 256)[0])
    q = 256
    u1, u2 = np.meshgrid((np.arange(q) + 0.5) / q, (np.arange(q) + 0.5) / q)
    wo = direction(np.array([cos]))[0]
    m = f(lib.sample_ggx_visible_normal(a, a, wo, u1.ravel(), u2.ravel()))
    c = m @ wo
    F = f(lib.fresnel_dielectric(c, eta)).ravel()
    wt, ok = lib.refract(wo, m, eta)
    wt, ok = f(wt), f(ok).ravel() > 0.5
    li = f(lib.ggx_lambda(a, a, wt)).ravel()
    lo = one(lib.ggx_lambda(a, a, wo))
    valid = ok & (wt[:, 2] < 0)
    T_beta = np.mean(np.where(valid, (1 - F) * special.beta(1 + lo, 1 + li) * (1 + lo), 0.0))
    for got, want in ((R1, R_ss), (T1, T_beta)):
        se = np.sqrt(max(want * (1 - want), 1e-6) / n)
        assert abs(got - want) < 4.5 * se + 5e-4, (got, want, se)


@pytest.mark.parametrize("roughness, eta", [(0.5, 1.5), (0.9, 1.33)])
def test_walk_is_reciprocal(roughness, eta, rng):
    """Hemispherical transmission from each side, light arriving cosine-weighted: T_out = eta^2 T_in (the
    radiance of the denser side is eta^2 larger for the same energy). It ties the two sides' frames, Fresnel
    and heights together; a walk that forgot to turn the microsurface over fails it."""
    a = alpha_of(roughness)
    n = 400_000
    T = []
    for e in (eta, 1 / eta):
        _, _, t = walks(a, e, direction(np.sqrt(rng.random(n))), rng)
        T.append((t.mean(), t.std(ddof=1) / np.sqrt(n)))
    (t_out, s_out), (t_in, s_in) = T
    z = (t_out - eta * eta * t_in) / np.hypot(s_out, eta * eta * s_in)
    assert abs(z) < 4.5, (t_out, eta * eta * t_in, z)


def test_smooth_limit_is_fresnel(rng):
    a = 1e-4
    n = 100_000
    for eta, cos in ((1.4, 0.9), (1.4, 0.2), (1 / 1.4, 0.8), (1 / 1.4, 0.6)):
        _, order, t = walks(a, eta, np.repeat(direction(np.array([cos])), n, 0), rng)
        F = one(lib.fresnel_dielectric(cos, eta))
        R = np.mean(~t)
        assert abs(R - F) < 4.5 * np.sqrt(max(F * (1 - F), 1e-6) / n) + 1e-4, (eta, cos, R, F)


def test_nothing_is_lost(rng):
    s = f(lib.microsurface_dielectric_split(1.0, 1.0, 1 / 1.5, 0.1, 50_000, float(rng.integers(1 << 24))))
    assert s[4] < 1e-4 and abs(s[:4].sum() + s[4] - 1) < 1e-5


@pytest.mark.parametrize("roughness, eta, cos", CASES + [(0.8, 1 / 1.4, 0.15)])
def test_lobe_factors_give_the_microsurface_energy(roughness, eta, cos, rng):
    """rough_interface_scales: the reflection lobe times its factor reflects what the whole microsurface
    reflects (an independent walk, fresh seed), and the transmission lobe carries the rest."""
    a = alpha_of(roughness)
    k_r, k_t = (one(x) for x in lib.rough_interface_scales(a, a, eta, cos, 16384, float(rng.integers(1 << 24))))
    R_ss, T_ss = (one(x) for x in lib.ggx_dielectric_albedo_split(a, a, eta, cos, 128))
    n = 400_000
    _, _, t = walks(a, eta, np.repeat(direction(np.array([cos])), n, 0), rng)
    R = np.mean(~t)
    # Noise: the factor's own 16384 walks (its R2 only) and this estimate's; 5e-4: the quadrature's error.
    se = np.hypot(np.sqrt(R * (1 - R) / n), np.sqrt(max(R - R_ss, 1e-4) / 16384))
    assert abs(R_ss * k_r - R) < 4.5 * se + 5e-4, (R_ss * k_r, R, se)
    assert abs(R_ss * k_r + T_ss * k_t - 1) < 1e-5


@pytest.mark.parametrize("g", [0.0, 0.7])
def test_rough_half_space_smooth_limit_is_adding_doubling(g, rng):
    """The exact rough half-space's own certificate: at roughness 0 its microsurface is the smooth Fresnel
    interface, and its URU is adding-doubling's, for isotropic and forward (HG) scattering. Mutation check:
    with the HG step scattering isotropically, g = 0.7 is 30-60 standard errors off."""
    a = np.array([0.998, 0.95, 0.6])
    r = exact.rough_half_space(a, 1.4, 0.0, 60_000 if g == 0 else 20_000, seed=int(rng.integers(1 << 31)), g=g)
    want = np.array([exact.slab(x, g, np.inf, 1.4).URU for x in a])
    assert np.all(np.abs(r.URU - want) < 4.5 * r.URU_se), (r.URU, want, r.URU_se)
    F = exact.slab(0.0, 0.0, np.inf, 1.4).URU  # the interface alone: albedo 0
    assert abs(r.R0 - F) < 4.5 * r.R0_se, (r.R0, F)


def test_rough_half_space_refuses_bad_input():
    with pytest.raises(ValueError, match="albedo"):
        exact.rough_half_space([1.2], 1.4, 0.5, 10)
    with pytest.raises(ValueError, match="ior"):
        exact.rough_half_space([0.5], -1.0, 0.5, 10)
    with pytest.raises(ValueError, match="g = 1"):
        exact.rough_half_space([0.5], 1.4, 0.5, 10, g=1.0)


def test_rough_half_space_is_reciprocal(rng):
    """The exact rough half-space's light from below the interface, collimated at 20 degrees and seen at 60,
    equals the swapped pair (its BRDF is reciprocal); mu0 out of range is refused."""
    mu20, mu60 = np.cos(np.radians(20.0)), np.cos(np.radians(60.0))
    a = [0.95]
    runs = []
    for mu_in, mu_out in ((mu20, mu60), (mu60, mu20)):
        r = exact.rough_half_space(a, 1.4, 0.6, 200_000, seed=int(rng.integers(1 << 31)), mu0=mu_in,
                                   exit_cosines=[mu_out - 0.02, mu_out + 0.02])
        runs.append((r.exit[0, 0], r.exit_se[0, 0]))
    (x, sx), (y, sy) = runs
    assert x > 0.05 and abs(x - y) < 4.5 * np.hypot(sx, sy), (x, y, sx, sy)
    with pytest.raises(ValueError, match="mu0"):
        exact.rough_half_space(a, 1.4, 0.6, 10, mu0=1.5)
