"""Material parameters -> volume coefficients (rtsss/material.h)."""

import numpy as np
import pytest

from rtsss import lib

C = np.linspace(0, 1, 201)
G = np.array([-0.95, -0.5, 0.0, 0.3, 0.8, 0.95])


def test_kulla_conty_formula_and_endpoints():
    c = C
    s = 4.09712 + 4.20863 * c - np.sqrt(9.59217 + 41.6808 * c + 17.7126 * c * c)
    assert np.allclose(lib.kulla_conty_s(c), np.clip(s, 0, 1), atol=3e-6)
    assert lib.single_scattering_albedo(0.0, 0.0) == pytest.approx(0.0, abs=1e-5)
    assert lib.single_scattering_albedo(1.0, 0.0) == pytest.approx(1.0, abs=1e-5)


def test_albedo_monotone_and_physical():
    cc, gg = np.meshgrid(C, G, indexing="ij")
    a = lib.single_scattering_albedo(cc, gg)
    assert np.all(np.isfinite(a)) and np.all((a >= 0) & (a <= 1))
    assert np.all(np.diff(a, axis=0) >= -1e-7)  # more colour -> more scattering
    # For the same surface colour, forward scattering needs a higher single-scattering albedo.
    assert np.all(np.diff(a[1:-1], axis=1) >= -1e-7)


def test_albedo_round_trip():
    cc, gg = np.meshgrid(C, G, indexing="ij")
    back = lib.transmission_color_from_albedo(lib.single_scattering_albedo(cc, gg), gg)
    # float32 through a square root of 1 - alpha: worst near c = 1 where alpha -> 1.
    assert np.max(np.abs(back - cc)) < 2e-3
    assert np.max(np.abs(back - cc)[cc < 0.98]) < 2e-4
    alpha = np.linspace(0, 1, 101)
    fwd = lib.single_scattering_albedo(lib.transmission_color_from_albedo(alpha, 0.0), 0.0)
    assert np.max(np.abs(fwd - alpha)) < 1e-4


def test_coefficients_over_parameter_box(rng):
    n = 20000
    tc = rng.random((n, 3))
    sc = 10 ** rng.uniform(-3, 2, (n, 3))
    scale = 10 ** rng.uniform(-3, 1, n)
    g = rng.uniform(-0.99, 0.99, n)
    k = lib.compute_coefficients(tc, sc, scale, g)
    for name in k._fields:
        v = getattr(k, name)
        assert np.all(np.isfinite(v)), name
        assert np.all(v >= 0), name
    assert np.allclose(k.sigma_t, k.sigma_s + k.sigma_a, rtol=1e-5)
    assert np.allclose(k.mfp, scale[:, None] * sc, rtol=1e-6)
    assert np.allclose(k.sigma_t * k.mfp, 1, rtol=1e-6)
    assert np.all((k.albedo >= 0) & (k.albedo <= 1))
    assert np.allclose(k.surface_albedo, tc, atol=1e-7)
    assert np.allclose(k.albedo, lib.albedo_map_single_scattering_albedo(tc, g[:, None], 1.0), atol=1e-6)
    # The RTXCR fit of the surface albedo, from coefficients, stays in [0, 0.88].
    k2 = lib.compute_coefficients(tc, sc, scale, g, profile_albedo="rtxcr_fit")
    assert np.all((k2.surface_albedo >= 0) & (k2.surface_albedo <= 0.88 + 1e-6))
    q = np.sqrt(k.sigma_a / k.sigma_t)
    assert np.allclose(k2.surface_albedo, 0.88 * (1 - q) / (1 + 1.5535 * q), atol=1e-5)


def test_rtxcr_fit_monotone():
    sa = np.linspace(0, 1, 101)
    A = lib.surface_albedo_from_coefficients(sa, 1.0)
    assert A[0] == pytest.approx(0.88)
    assert np.all(np.diff(A) < 0)


GOOD = dict(transmission_color=(0.8, 0.5, 0.4), scattering_color=(1.0, 0.5, 0.2), scale=0.01, anisotropy=0.0)


@pytest.mark.parametrize("field,value,message", [
    ("transmission_color", (0.8, -0.2, 0.4), r"transmission_color\[1\] = -0.2 is out of range: expected finite, in \[0, 1\]"),
    ("transmission_color", (1.5, 0.2, 0.4), r"transmission_color\[0\] = 1.5"),
    ("transmission_color", (0.5, 0.2, np.nan), r"transmission_color\[2\] = nan"),
    ("scattering_color", (1.0, 0.0, 0.2), r"scattering_color\[1\] = 0 is out of range: expected finite, > 0"),
    ("scattering_color", (1.0, 0.5, np.inf), r"scattering_color\[2\] = inf"),
    ("scale", 0.0, r"scale = 0 is out of range: expected finite, > 0"),
    ("scale", -1.0, r"scale = -1"),
    ("scale", np.nan, r"scale = nan"),
    ("anisotropy", 1.0, r"anisotropy = 1 is out of range: expected finite, in \(-1, 1\)"),
    ("anisotropy", -1.0, r"anisotropy = -1"),
    ("anisotropy", np.nan, r"anisotropy = nan"),
])
def test_invalid_parameters_name_field_and_value(field, value, message):
    params = dict(GOOD, **{field: value})
    with pytest.raises(ValueError, match=message):
        lib.validate_material(**params)
    with pytest.raises(ValueError, match=message):
        lib.compute_coefficients(**params)
    with pytest.raises(ValueError, match=message):
        lib.diffusion_profile(**params)


def test_valid_parameters_pass():
    lib.validate_material(**GOOD)
    lib.validate_material((0, 0, 0), (1e-6, 1e-6, 1e-6), 1e-6, -0.999)
    lib.validate_material((1, 1, 1), (1e6, 1e6, 1e6), 1e3, 0.999)


def test_shape_errors_are_clear():
    with pytest.raises(ValueError, match="transmission_color: expected a trailing dimension of 3"):
        lib.compute_coefficients((0.5, 0.5), (1, 1, 1), 1.0, 0.0)
    with pytest.raises(ValueError, match="do not broadcast"):
        lib.compute_coefficients(np.full((4, 3), 0.5), np.ones((5, 3)), 1.0, 0.0)
