"""Christensen-Burley diffusion profile, its sampling and the single-scattering
part (rtsss/profile.h)."""

import numpy as np
import pytest
from scipy import integrate

from rtsss import lib
from stats import assert_chi2, assert_mean, gauss_legendre, graded_edges

N = 400_000
MAT = dict(transmission_color=(0.85, 0.55, 0.35), scattering_color=(1.0, 0.45, 0.2), scale=0.01, anisotropy=0.0)


def radial_edges(hi, n=80):
    return graded_edges(0.0, hi, 0.0, n=n, smallest=1e-9)


@pytest.mark.parametrize("A", [0.05, 0.4, 0.8, 0.99])
@pytest.mark.parametrize("d", [0.01, 1.0, 30.0])
def test_profile_integrates_to_albedo(A, d):
    total = gauss_legendre(lambda r: lib.burley_profile(r, A, d) * 2 * np.pi * r, radial_edges(80 * d)).sum()
    assert abs(total - A) < 2e-5 * max(A, 1e-3) + 1e-6


@pytest.mark.parametrize("d", [0.02, 1.0, 7.0])
def test_pdf_cdf_consistent(d):
    e = radial_edges(80 * d)
    pdf_int = np.cumsum(gauss_legendre(lambda r: lib.pdf_burley(r, d), e))
    assert abs(pdf_int[-1] - 1) < 1e-5
    assert np.allclose(pdf_int, lib.burley_cdf(e[1:], d), atol=2e-6)
    # The pdf is the profile's radial density: 2 pi r R(r) / A.
    r = np.geomspace(1e-3 * d, 30 * d, 50)
    assert np.allclose(lib.pdf_burley(r, d), 2 * np.pi * r * lib.burley_profile(r, 0.6, d) / 0.6, rtol=1e-5)


@pytest.mark.parametrize("d", [0.05, 1.0])
def test_sampler_matches_cdf(rng, d):
    r = lib.sample_burley(rng.random(N), d)
    edges = np.concatenate([[0], np.geomspace(1e-3 * d, 40 * d, 50), [np.inf]])
    cdf = np.concatenate([[0], lib.burley_cdf(edges[1:-1], d).astype(np.float64), [1]])
    h, _ = np.histogram(r, edges)
    assert_chi2(h, np.diff(cdf), N, f"burley sample d={d}")


@pytest.mark.parametrize("d,r_max", [(1.0, 0.5), (1.0, 4.0), (0.3, 20.0)])
def test_truncated_sampler_matches_cdf(rng, d, r_max):
    r = lib.sample_burley_truncated(rng.random(N), d, r_max)
    assert np.all((r >= 0) & (r <= r_max))
    edges = np.linspace(0, r_max, 41)
    cdf = lib.burley_cdf(edges, d).astype(np.float64) / float(lib.burley_cdf(r_max, d))
    h, _ = np.histogram(r, edges)
    assert_chi2(h, np.diff(cdf), N, f"truncated burley d={d} r_max={r_max}")
    total = gauss_legendre(lambda x: lib.pdf_burley_truncated(x, d, r_max), radial_edges(r_max)).sum()
    assert abs(total - 1) < 1e-5


def test_quantile_inverts_cdf():
    q = np.array([0.01, 0.25, 0.5, 0.9, 0.99, 0.999, 0.9999])
    for d in (0.01, 1.0, 50.0):
        assert np.allclose(lib.burley_cdf(lib.burley_quantile(q, d), d), q, atol=2e-6)


def test_scaling_fits():
    A = np.linspace(0, 1, 11)
    assert np.allclose(lib.burley_scaling_factor(A, "perpendicular_mfp"), 1.85 - A + 7 * np.abs(A - 0.8) ** 3, atol=1e-6)
    assert np.allclose(lib.burley_scaling_factor(A, "diffuse_transmission_mfp"), 1.9 - A + 3.5 * (A - 0.8) ** 2,
                       atol=1e-6)
    assert np.allclose(lib.burley_scaling_factor(A, "searchlight_dmfp"), 3.5 + 100 * (A - 0.33) ** 4, atol=1e-5)
    assert np.allclose(lib.burley_d(2.0, A, "perpendicular_mfp"), 2.0 / lib.burley_scaling_factor(A), rtol=1e-6)
    with pytest.raises(ValueError, match="fit = 'nope'"):
        lib.burley_d(1.0, 0.5, "nope")


def test_material_profile_and_rmax():
    p = lib.diffusion_profile(**MAT)
    k = lib.compute_coefficients(**MAT)
    assert np.allclose(p.A, MAT["transmission_color"], atol=1e-7)
    assert np.allclose(p.d, k.mfp / lib.burley_scaling_factor(p.A, "diffuse_transmission_mfp"), rtol=1e-6)
    # With anisotropy the profile takes the transport mean free path 1 / (sigma_a + (1 - g) sigma_s).
    pg = lib.diffusion_profile(**dict(MAT, anisotropy=0.7))
    kg = lib.compute_coefficients(**dict(MAT, anisotropy=0.7))
    ltr = 1 / (kg.sigma_a + 0.3 * kg.sigma_s)
    assert np.allclose(pg.d, ltr / lib.burley_scaling_factor(pg.A, "diffuse_transmission_mfp"), rtol=1e-5)
    assert np.allclose(p.channel_prob, np.array(MAT["transmission_color"]) / sum(MAT["transmission_color"]))
    # r_max holds 99.9% of the widest channel.
    assert lib.burley_cdf(p.r_max, p.d.max()) == pytest.approx(0.999, abs=2e-6)
    p2 = lib.diffusion_profile(**MAT, r_max=0.5)
    assert p2.r_max == pytest.approx(0.5)


@pytest.mark.parametrize("subtract", [False, True])
def test_profile_sample_matches_pdf_and_is_unbiased(rng, subtract):
    kw = dict(MAT, subtract_single_scattering=subtract)
    p = lib.diffusion_profile(**kw)
    u = rng.random((N, 3))
    s = lib.sample_profile(**kw, u_channel=u[:, 0], u_radius=u[:, 1], u_phi=u[:, 2])
    assert np.all((s.r >= 0) & (s.r <= p.r_max * (1 + 1e-6)))
    # phi = 2 pi u_phi for u_phi in [0, 1]: a float64 u within 2^-25 of 1 becomes 1.0f when packed (1 in
    # ~2e7 draws; 400,000 per run made this fail now and then with "< 2 pi"), and then phi = float32(2 pi).
    assert np.all((s.phi >= 0) & (s.phi <= np.float32(2 * np.pi)))
    floor = 1e-4 * float(np.min(p.d))   # profile_radius_floor: R and the density evaluated there below it
    assert np.allclose(s.pdf_area, lib.pdf_profile_area(**kw, r=np.maximum(s.r, floor)), rtol=1e-5)
    # At the smallest radii the weight tends to its limit. Found in review: R's and the density's own floors
    # differed, and the weight spiked to 150x at u_radius = 0.
    # (The subtracted profile is 0 there: R1 exceeds R near the entry point.)
    tiny = lib.sample_profile(**kw, u_channel=0.5, u_radius=np.array([0.0, 1e-7, 1e-6]), u_phi=0.3)
    near = lib.sample_profile(**kw, u_channel=0.5, u_radius=1e-5, u_phi=0.3)
    assert np.allclose(tiny.weight, near.weight, rtol=0.02) and (subtract or np.all(near.weight > 0))
    # Radii follow the channel-mixture density.
    edges = np.concatenate([[0], np.geomspace(1e-4 * p.r_max, p.r_max, 40)])
    prob = [gauss_legendre(lambda r: lib.pdf_profile_radius(**kw, r=r), radial_edges(b - a, 20) + a).sum()
            for a, b in zip(edges[:-1], edges[1:])]
    assert abs(sum(prob) - 1) < 1e-4
    h, _ = np.histogram(s.r, edges)
    assert_chi2(h, np.array(prob), N, "sample_profile radii")
    # One-sample MIS over channels: the mean weight of every channel is the
    # profile's integral over the disk, whichever channel drew the radius.
    e = radial_edges(float(p.r_max), 120)
    for c in range(3):
        exact = gauss_legendre(lambda r: lib.eval_profile(**kw, r=r)[..., c] * 2 * np.pi * r, e).sum()
        if not subtract:
            assert exact == pytest.approx(p.A[c] * lib.burley_cdf(p.r_max, p.d[c]), rel=1e-4)
        assert_mean(s.weight[:, c], exact, f"profile weight channel {c} (subtract={subtract})", rel_floor=1e-4)


# -------------------------------------------------------------- single scattering profile
def reference_single_scattering(r, sigma_t, alpha, g):
    """The defining depth integral, by adaptive quadrature in float64."""
    def hg(c):
        return (1 - g * g) / (4 * np.pi * (1 + g * g - 2 * g * c) ** 1.5)

    def f(z):
        s = np.hypot(r, z)
        return sigma_t * np.exp(-sigma_t * z) * alpha * hg(-z / s) * np.exp(-sigma_t * s) * z / s ** 3

    pts = [r * 0.1, r, 3 * r] if r < 10 / sigma_t else None
    val, _ = integrate.quad(f, 0, np.inf if pts is None else 60 / sigma_t + 10 * r, points=pts, limit=400)
    return val


@pytest.mark.parametrize("g", [-0.7, 0.0, 0.5, 0.9])
@pytest.mark.parametrize("sigma_t", [1.0, 25.0])
def test_single_scattering_profile_matches_depth_integral(g, sigma_t):
    r = np.geomspace(1e-3, 20, 25) / sigma_t
    ours = lib.single_scattering_profile(r, sigma_t, 0.9, g)
    ref = np.array([reference_single_scattering(x, sigma_t, 0.9, g) for x in r])
    assert np.allclose(ours, ref, rtol=2e-3, atol=1e-30)


@pytest.mark.parametrize("g", [-0.7, 0.0, 0.3, 0.8, 0.95])
def test_single_scattering_table_matches_quadrature(g):
    # The renderer's table against the quadrature it tabulates, over the whole
    # range (rho = sigma_t r from 1e-5 to 30, zero beyond), plus the same through r and sigma_t.
    rng = np.random.default_rng()
    rho = np.concatenate([np.geomspace(1e-5, 29.9, 400), np.exp(rng.uniform(np.log(1e-5), np.log(30), 400))])
    exact = lib.single_scattering_profile(rho, 1.0, 1.0, g)
    tab = lib.single_scattering_profile_tabulated(rho, 1.0, 1.0, g)
    assert np.max(np.abs(tab / exact - 1)) < 1e-3
    far = np.linspace(30, 40, 50)
    assert np.all(lib.single_scattering_profile_tabulated(far, 1.0, 1.0, g) == 0.0)
    assert np.all(lib.single_scattering_profile(far, 1.0, 1.0, g) * far < 1e-12)
    r = rng.uniform(0, 0.05, 200)
    assert np.allclose(lib.single_scattering_profile_tabulated(r, 300.0, 0.7, g),
                       lib.single_scattering_profile(r, 300.0, 0.7, g), rtol=1e-3, atol=0)
    assert lib.single_scattering_profile_tabulated(41.0, 1.0, 1.0, g) == 0.0
    # Below the table's range J is held: the 1/r singularity is kept.
    tiny = np.array([1e-7, 1e-6])
    assert np.allclose(lib.single_scattering_profile_tabulated(tiny, 1.0, 1.0, g),
                       lib.single_scattering_profile(tiny, 1.0, 1.0, g), rtol=2e-3)


def test_single_scattering_profile_limits():
    # Near the beam R1 ~ alpha sigma_t p(-1) / r; its total is (alpha/2)(1 - ln 2) for g = 0.
    r = 1e-4
    assert lib.single_scattering_profile(r, 1.0, 1.0, 0.0) * r == pytest.approx(1 / (4 * np.pi), rel=2e-3)
    total = gauss_legendre(lambda x: lib.single_scattering_profile(x, 1.0, 0.8, 0.0) * 2 * np.pi * x,
                           radial_edges(45.0, 120)).sum()
    assert total == pytest.approx(0.4 * (1 - np.log(2)), rel=1e-3)
    assert lib.single_scattering_profile(41.0, 1.0, 1.0, 0.0) == 0.0


def test_subtracted_profile_is_nonnegative_and_smaller():
    r = np.geomspace(1e-5, 0.2, 400)
    R = lib.eval_profile(**MAT, r=r[:, None][:, 0])
    R_ms = lib.eval_profile(**MAT, r=r, subtract_single_scattering=True)
    assert np.all(R_ms >= 0)
    assert np.all(R_ms <= R + 1e-6 * R)
    assert np.any(R_ms < 0.99 * R)


def test_single_scattering_incidence_and_diffuse_scale():
    # Isotropic closed forms: T(1) = (1 - ln 2) / 2, and diffuse / normal = 4/3 exactly.
    assert lib.single_scattering_at_incidence(1.0, 0.0) == pytest.approx(0.5 * (1 - np.log(2)), rel=1e-4)
    assert lib.single_scattering_diffuse_scale(0.0) == pytest.approx(4 / 3, rel=1e-4)
    # Against adaptive quadrature of the defining integral for anisotropic media.
    for g in (-0.5, 0.5, 0.8):
        def hg(c):
            return (1 - g * g) / (4 * np.pi * (1 + g * g - 2 * g * c) ** 1.5)

        def T(mi):
            si = np.sqrt(1 - mi * mi)
            val, _ = integrate.dblquad(lambda phi, mo: hg(-mi * mo + si * np.sqrt(1 - mo * mo) * np.cos(phi))
                                       * mo / (mi + mo), 0, 1, 0, 2 * np.pi)
            return val
        ref = integrate.quad(lambda m: 2 * m * T(m), 0, 1, limit=50)[0] / T(1.0)
        assert lib.single_scattering_diffuse_scale(g) == pytest.approx(ref, rel=2e-3)
        # The total of single_scattering_profile equals alpha T(1).
        tot = gauss_legendre(lambda x: lib.single_scattering_profile(x, 1.0, 1.0, g) * 2 * np.pi * x,
                             radial_edges(45.0, 120)).sum()
        assert tot == pytest.approx(float(lib.single_scattering_at_incidence(1.0, g)), rel=2e-3)


def test_burley_cdf_keeps_its_digits_at_small_radii():
    """Found in review: 1 - e^-x/4 - 3e^(-x/3)/4 cancelled for small x = r / d (4.6 % off at 1e-6, 19 % at
    1e-7), so pdf_burley_truncated disagreed with its sampler for a small r_max."""
    x = np.geomspace(1e-9, 1e-2, 50)
    exact = -0.25 * np.expm1(-x) - 0.75 * np.expm1(-x / 3)
    assert np.max(np.abs(lib.burley_cdf(x, 1.0) / exact - 1)) < 1e-5


@pytest.mark.parametrize("g", [-0.999, -0.99, -0.95, -0.9, 0.95, 0.99])
def test_single_scattering_at_incidence_resolves_sharp_lobes(g):
    """Against adaptive quadrature of the defining integral in the exit angle, with the lobe's point given to
    quad. Found in review: a 16 x 16 rule in mu_o and phi missed the backward lobe (T(1) 0.085 against 0.497
    at g = -0.99), zeroing the subtracted diffusion profile through subtracted_profile_scale."""
    def hg(c):
        return (1 - g * g) / (4 * np.pi * (1 + g * g - 2 * g * c) ** 1.5)

    def T(mi):
        ti, si = np.arccos(mi), np.sqrt(1 - mi * mi)

        def over_theta(t):
            mo, so = np.cos(t), np.sin(t)
            inner = integrate.quad(lambda p: hg(-mi * mo + si * so * np.cos(p)), 0, np.pi, limit=200,
                                   epsabs=0, epsrel=1e-10)[0]
            return 2 * inner * mo / (mi + mo) * so
        peak = min(ti if g < 0 else np.pi - ti, np.pi / 2)
        return integrate.quad(over_theta, 0, np.pi / 2, points=[peak] if 0 < peak < np.pi / 2 else None,
                              limit=400, epsabs=0, epsrel=1e-9)[0]
    for mi in (1.0, 0.5, 0.05):
        assert float(lib.single_scattering_at_incidence(mi, g)) == pytest.approx(T(mi), rel=2e-5), mi
    scale = float(lib.single_scattering_diffuse_scale(g))
    assert 0.98 < scale < 1.0 if g < 0 else scale > 4 / 3
