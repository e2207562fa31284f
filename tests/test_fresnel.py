"""Dielectric Fresnel, Schlick and refraction (rtsss/fresnel.h)."""

import numpy as np
import pytest
from scipy import integrate

from rtsss import lib


def reference_fresnel(cos_i, eta):
    """Textbook s/p reflectances through Snell's law, in float64."""
    cos_i = np.asarray(cos_i, float)
    eta = np.where(cos_i < 0, 1 / eta, eta)
    ci = np.abs(cos_i)
    st2 = (1 - ci ** 2) / eta ** 2
    tir = st2 >= 1
    ct = np.sqrt(np.maximum(0, 1 - st2))
    rs = ((ci - eta * ct) / (ci + eta * ct)) ** 2
    rp = ((eta * ci - ct) / (eta * ci + ct)) ** 2
    return np.where(tir, 1.0, 0.5 * (rs + rp))


@pytest.mark.parametrize("eta", [1.0, 1.33, 1.4, 1.5, 2.4, 1 / 1.4])
def test_matches_textbook(eta):
    c = np.linspace(-1, 1, 2001)
    c = c[c != 0]  # grazing incidence: the limit is 1 for eta != 1 and undefined for eta = 1
    assert np.allclose(lib.fresnel_dielectric(c, eta), reference_fresnel(c, eta), atol=2e-6)


def test_special_values():
    assert np.isclose(lib.fresnel_dielectric(1.0, 1.5), lib.fresnel_f0(1.5), atol=1e-7)
    assert np.isclose(lib.fresnel_f0(1.5), 0.04, atol=1e-7)
    assert lib.fresnel_dielectric(0.0, 1.4) == pytest.approx(1.0)
    assert lib.fresnel_dielectric(0.7, 1.0) == pytest.approx(0.0, abs=1e-7)
    # Total internal reflection from inside skin beyond the critical angle.
    crit = np.sqrt(1 - (1 / 1.4) ** 2)
    assert lib.fresnel_dielectric(-(crit - 1e-3), 1.4) == 1.0
    assert lib.fresnel_dielectric(-(crit + 1e-2), 1.4) < 1.0


def test_reciprocity():
    # F is the same for the incident and the refracted direction.
    eta = 1.4
    # From inside, F has an infinite slope at the critical angle, so float32
    # rounding of cos_t moves it by ~1e-5 at grazing incidence: start at 0.05.
    ci = np.linspace(0.05, 1, 500)
    ct = np.sqrt(1 - (1 - ci ** 2) / eta ** 2)
    assert np.allclose(lib.fresnel_dielectric(ci, eta), lib.fresnel_dielectric(-ct, eta), atol=2e-6)


def test_schlick_close_to_exact_for_glass():
    c = np.linspace(0, 1, 200)
    exact = lib.fresnel_dielectric(c, 1.5)
    approx = lib.fresnel_schlick(lib.fresnel_f0(1.5), c)
    # Schlick's known worst case for glass is ~0.036 absolute near cos = 0.09.
    assert np.max(np.abs(exact - approx)) < 0.04
    assert np.allclose(approx, 0.04 + 0.96 * (1 - c) ** 5, atol=1e-6)
    assert lib.fresnel_schlick(0.04, 0.0) == pytest.approx(1.0)


@pytest.mark.parametrize("eta", [1.0, 1.3, 1.4, 1.5, 1 / 1.3, 1 / 1.4, 1 / 1.5])
def test_diffuse_transmittance(eta):
    crit = np.sqrt(1 - eta ** 2) if eta < 1 else 0.0
    ref, _ = integrate.quad(lambda m: 2 * (1 - reference_fresnel(m, eta)) * m, crit, 1, limit=200)
    assert abs(float(lib.fresnel_diffuse_transmittance(eta)) - ref) < 2e-4
    # Detailed balance between the two sides: T_d(eta) = eta^2 T_d(1/eta).
    assert np.isclose(lib.fresnel_diffuse_transmittance(eta), eta ** 2 * lib.fresnel_diffuse_transmittance(1 / eta),
                      rtol=5e-4)


def test_refract_obeys_snell(rng):
    n = np.array([0.0, 0.0, 1.0])
    wi = lib.sample_cosine_hemisphere(rng.random(5000), rng.random(5000))
    for eta in (1.4, 1 / 1.4):
        wt, ok = lib.refract(wi, n, eta)
        # Sines from the tangential components, in float64: sqrt(1 - z^2) of a
        # float32 z near 1 would carry the test's own round-off of ~1e-5.
        sin_i = np.hypot(wi[:, 0].astype(np.float64), wi[:, 1])
        sin_t = np.hypot(wt[:, 0].astype(np.float64), wt[:, 1])
        assert np.allclose(np.linalg.norm(wt[ok], axis=1), 1, atol=1e-5)
        assert np.all(wt[ok, 2] < 0)
        assert np.allclose(sin_i[ok], eta * sin_t[ok], atol=2e-5)
        # Plane of incidence kept: wt, wi and n coplanar.
        assert np.allclose(np.einsum("ij,ij->i", np.cross(wi[ok], wt[ok]), np.broadcast_to(n, wt[ok].shape)), 0,
                           atol=1e-5)
        clear = np.abs(sin_i / eta - 1) > 1e-5  # away from the critical angle, where float32 decides either way
        assert np.array_equal(~ok[clear], (sin_i / eta >= 1)[clear])
