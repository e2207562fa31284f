"""The diffusion profile and the single-scattering profile against the
searchlight random walk (src/validation/searchlight.cpp).

Tolerances and why:
* Kulla-Conty inversion: the diffuse-entry walk must return the artist's
  colour to within 0.01 absolute (the accuracy rtsss promises for its colour
  mapping) plus 5 standard errors of the tally.
* Profile shape, index-matched pencil beam, perpendicular fit, single-
  scattering albedo 0.95-0.99: Christensen and Burley report this fit within
  a few percent, and an independent walk found 4-5% mean relative error over
  0.1-10 mfp (docs/theory.md §3). We allow 5% plus three times the
  tally's own mean relative noise.
* rtsss's default chain (transmission_color -> Kulla-Conty -> diffuse-
  transmission fit, diffuse entry): 10% mean relative error over 0.1-10 mfp
  for isotropic media, the accuracy we require of the default profile, plus
  three times the tally's own mean relative noise (the mean of |error| is
  biased upward by noise; at c = 0.95 the converged error is 9.5%, so a
  bare 10% bound failed about one run in ten). For
  g = 0.8 the profile is a poor model near the beam (the table in
  docs/validation-library.md shows ~20-30%); the test bounds it at 50% to
  lock in the transport-mean-free-path length (1/sigma_t instead gives
  errors above 200%).
* Single-scattering profile: it is exact up to quadrature, so the per-bin
  z-scores of the tally against it must be chi-square distributed.
"""

import numpy as np
import pytest
from scipy import stats as sps

from rtsss import lib, validation as V
from stats import P_MIN

PHOTONS = 400_000
EDGES = V.default_edges(0.01, 30.0, 48)


def walk(c, g, boundary, photons=PHOTONS):
    alpha = float(lib.single_scattering_albedo(c, g))
    return alpha, V.searchlight(alpha, g, boundary, photons=photons, r_edges=EDGES)


@pytest.mark.parametrize("c", [0.3, 0.6, 0.8])
@pytest.mark.parametrize("g", [0.0, 0.8])
def test_kulla_conty_inversion_returns_the_colour(c, g):
    _, sl = walk(c, g, "diffuse")
    se = np.sqrt(sl.reflectance * (1 - sl.reflectance) / sl.photons)
    assert abs(sl.reflectance - c) < 0.01 + 5 * se, f"seed {sl.seed}: total albedo {sl.reflectance:.4f} for c={c}"


@pytest.mark.parametrize("c", [0.6, 0.8])
def test_profile_shape_matches_published_accuracy(c):
    alpha, sl = walk(c, 0.0, "index_matched")
    e = V.burley_error(sl, sl.reflectance, 0.0, alpha, "perpendicular_mfp")
    assert e.mean_relative < 0.05 + 3 * e.noise_relative, f"seed {sl.seed}: {e}"


@pytest.mark.parametrize("c", [0.3, 0.6, 0.8, 0.95])
def test_default_chain_matches_walk(c):
    alpha, sl = walk(c, 0.0, "diffuse", photons=PHOTONS if c < 0.9 else PHOTONS // 2)
    e = V.burley_error(sl, c, 0.0, alpha, "diffuse_transmission_mfp")
    assert e.mean_relative < 0.10 + 3 * e.noise_relative, f"seed {sl.seed}: {e}"


@pytest.mark.parametrize("g", [-0.3, 0.8])
def test_anisotropic_profile_uses_transport_length(g):
    alpha, sl = walk(0.6, g, "diffuse")
    e = V.burley_error(sl, 0.6, g, alpha, "diffuse_transmission_mfp")
    assert e.mean_relative < 0.5, f"seed {sl.seed}: {e}"
    if g > 0:  # the plain mean free path is far worse: the length matters
        d = float(lib.burley_d(1.0, 0.6, "diffuse_transmission_mfp"))
        wrong = V.profile_error(sl, V.burley_bin_average(EDGES, 0.6, d))
        assert wrong.mean_relative > 2 * e.mean_relative


@pytest.mark.parametrize("g", [0.0, 0.6, -0.5])
def test_single_scattering_tally_matches_profile(g):
    alpha, sl = walk(0.6, g, "index_matched")
    z = V.single_scattering_zscores(sl, alpha, g)
    assert z.size >= 20
    p = sps.chi2.sf(np.sum(z ** 2), z.size)
    assert p > P_MIN, f"seed {sl.seed}: chi2 p={p:.3g}, worst z={z[np.argmax(np.abs(z))]:.2f}"
    if g == 0.0:  # total single scattering of a normal pencil beam: (alpha/2)(1 - ln 2)
        se = np.sqrt(sl.single_reflectance * (1 - sl.single_reflectance) / sl.photons)
        assert abs(sl.single_reflectance - alpha / 2 * (1 - np.log(2))) < 5 * se


def test_dielectric_boundary_loses_energy_consistently():
    alpha, sl = walk(0.8, 0.0, "dielectric", photons=100_000)
    assert sl.entry_reflection == pytest.approx(float(lib.fresnel_f0(1.4)), rel=1e-5)
    _, im = walk(0.8, 0.0, "index_matched", photons=100_000)
    # Internal reflection gives absorption more chances: less comes out than index-matched.
    assert sl.reflectance < im.reflectance * (1 - sl.entry_reflection)
    assert sl.truncated == 0 and im.truncated == 0


def test_deterministic_for_seed_and_thread_count():
    a = V.searchlight(0.9, 0.3, "index_matched", photons=20_000, seed=42, r_edges=EDGES, threads=1)
    b = V.searchlight(0.9, 0.3, "index_matched", photons=20_000, seed=42, r_edges=EDGES, threads=2)
    assert np.array_equal(a.R, b.R) or np.allclose(a.R, b.R, rtol=1e-12)
    assert a.reflectance == pytest.approx(b.reflectance, rel=1e-12)


def test_bad_arguments():
    with pytest.raises(ValueError, match="boundary"):
        V.searchlight(0.5, 0.0, "glass")
    with pytest.raises(ValueError, match="albedo"):
        V.searchlight(1.5, 0.0)
    with pytest.raises(ValueError, match="r_edges"):
        V.searchlight(0.5, 0.0, r_edges=[1.0, 0.5])
