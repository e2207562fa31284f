"""Monte Carlo references for the material library.

``searchlight`` runs the C++ searchlight random walk (src/validation): a
pencil beam at normal incidence (or diffuse entry) into a homogeneous
semi-infinite slab, with the exit radius of the emerging energy tallied per
unit area. Lengths are in mean free paths (sigma_t = 1). ``profile_error``
compares such a tally with the Christensen-Burley profile, bin-averaged
exactly through the profile's CDF.
"""

from __future__ import annotations

import secrets
from dataclasses import dataclass

import numpy as np

from . import _core, lib

BOUNDARIES = {n: i for i, n in enumerate(_core.enum_names()["searchlight_boundary"])}


@dataclass
class SearchlightProfile:
    r_edges: np.ndarray        # bin edges (mfp)
    r_mid: np.ndarray          # geometric bin centres
    R: np.ndarray              # exitance per unit area and unit incident power, all orders
    R_err: np.ndarray          # its standard error
    R_single: np.ndarray       # single scattering only
    R_single_err: np.ndarray
    reflectance: float         # total diffuse reflectance (all radii)
    single_reflectance: float
    entry_reflection: float    # specular loss at entry (dielectric boundary)
    photons: int
    seed: int
    truncated: int             # paths dropped after 2^20 scatterings (energy missing)


def default_edges(r_min: float = 0.01, r_max: float = 30.0, bins: int = 64) -> np.ndarray:
    return np.geomspace(r_min, r_max, bins + 1)


def searchlight(albedo: float, g: float = 0.0, boundary: str = "index_matched", eta: float = 1.4,
                photons: int = 1_000_000, seed: int | None = None, r_edges=None,
                threads: int = 0) -> SearchlightProfile:
    """Runs the searchlight random walk. A fresh random seed is drawn unless
    one is given (the seed used is returned in the result)."""
    if boundary not in BOUNDARIES:
        raise ValueError(f"boundary = {boundary!r} is not one of {', '.join(map(repr, BOUNDARIES))}")
    if not (0.0 <= albedo <= 1.0):
        raise ValueError(f"albedo = {albedo!r} is out of range: expected finite, in [0, 1]")
    if not (-1.0 < g < 1.0):
        raise ValueError(f"g = {g!r} is out of range: expected finite, in (-1, 1)")
    if int(photons) <= 0:
        raise ValueError(f"photons = {photons!r} is out of range: expected > 0")
    edges = default_edges() if r_edges is None else np.asarray(r_edges, dtype=np.float64)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0) or edges[0] < 0:
        raise ValueError("r_edges: expected an increasing 1-D array of at least two non-negative edges")
    seed = secrets.randbits(63) if seed is None else int(seed)
    res = _core.searchlight(float(albedo), float(g), BOUNDARIES[boundary], float(eta), int(photons), seed,
                            edges.tolist(), int(threads))
    n = float(res["photons"])
    area = np.pi * (edges[1:] ** 2 - edges[:-1] ** 2)

    def per_area(s, s2):
        mean = s / n
        var = np.maximum(s2 / n - mean ** 2, 0.0) / n
        return mean / area, np.sqrt(var) / area

    R, R_err = per_area(res["energy"], res["energy_sq"])
    R1, R1_err = per_area(res["single"], res["single_sq"])
    return SearchlightProfile(edges, np.sqrt(edges[1:] * np.maximum(edges[:-1], edges[1] * 1e-3)), R, R_err, R1,
                              R1_err, res["reflectance"], res["single_reflectance"], res["entry_reflection"],
                              int(n), seed, int(res["truncated"]))


def burley_bin_average(r_edges: np.ndarray, A: float, d: float) -> np.ndarray:
    """Exact average of the Burley profile R over each annulus of r_edges:
    A (F(r1) - F(r0)) / (pi (r1^2 - r0^2))."""
    F = lib.burley_cdf(r_edges, d).astype(np.float64)
    return A * np.diff(F) / (np.pi * np.diff(r_edges ** 2))


def single_scattering_bin_average(r_edges: np.ndarray, sigma_t: float, alpha: float, g: float,
                                  points: int = 16) -> np.ndarray:
    """Average of lib.single_scattering_profile over each annulus (Gauss-Legendre in r, weight 2 pi r)."""
    x, w = np.polynomial.legendre.leggauss(points)
    r0, r1 = r_edges[:-1, None], r_edges[1:, None]
    r = 0.5 * (r1 - r0) * x[None] + 0.5 * (r1 + r0)
    vals = lib.single_scattering_profile(r, sigma_t, alpha, g).astype(np.float64)
    integral = np.sum(0.5 * (r1 - r0) * w[None] * vals * 2 * np.pi * r, axis=1)
    return integral / (np.pi * np.diff(r_edges ** 2))


@dataclass
class ProfileError:
    mean_relative: float   # mean of |model - mc| / mc over the bins in range (log-spaced bins)
    max_relative: float
    noise_relative: float  # mean relative standard error of the Monte Carlo tally over the same bins
    bins: int


def profile_error(sl: SearchlightProfile, model: np.ndarray, r_range=(0.1, 10.0)) -> ProfileError:
    """Relative error of a bin-averaged model profile against a searchlight
    tally, over bins entirely inside r_range (in mfp)."""
    sel = (sl.r_edges[:-1] >= r_range[0] * (1 - 1e-9)) & (sl.r_edges[1:] <= r_range[1] * (1 + 1e-9))
    rel = np.abs(model[sel] - sl.R[sel]) / sl.R[sel]
    noise = sl.R_err[sel] / sl.R[sel]
    return ProfileError(float(np.mean(rel)), float(np.max(rel)), float(np.mean(noise)), int(sel.sum()))


def transport_mfp(albedo: float, g: float) -> float:
    """Transport mean free path in mfp units (sigma_t = 1): 1 / (1 - g albedo)."""
    return 1.0 / (1.0 - g * albedo)


def burley_error(sl: SearchlightProfile, A: float, g: float, albedo: float, fit: str,
                 r_range=(0.1, 10.0)) -> ProfileError:
    """Error of the Burley profile with albedo A and the given fit, using the
    length rtsss uses (the transport mean free path), against a tally."""
    d = float(lib.burley_d(transport_mfp(albedo, g), A, fit))
    return profile_error(sl, burley_bin_average(sl.r_edges, A, d), r_range)


def single_scattering_zscores(sl: SearchlightProfile, albedo: float, g: float, r_range=(0.01, 10.0),
                              min_relative_error: float = 0.2):
    """Per-bin z-scores of the single-scattering tally against
    lib.single_scattering_profile (index-matched model), over bins in r_range
    whose tally is resolved (relative standard error below min_relative_error)."""
    model = single_scattering_bin_average(sl.r_edges, 1.0, albedo, g)
    sel = (sl.r_edges[:-1] >= r_range[0]) & (sl.r_edges[1:] <= r_range[1]) & (sl.R_single_err > 0) & \
        (sl.R_single_err < min_relative_error * np.maximum(sl.R_single, 1e-300))
    return (sl.R_single[sel] - model[sel]) / sl.R_single_err[sel]
