"""``rtsss.exact``: exact solutions of 1-D transport, the judges of the random walk.

* :func:`half_space_reflectance`: the index-matched semi-infinite medium
  with isotropic scattering, from Chandrasekhar's H-function (no dependency):
  the light returned for collimated incidence at direction cosine ``mu0`` is
  ``1 - H(mu0) sqrt(1 - albedo)`` (Chandrasekhar 1960, *Radiative Transfer*,
  ch. V; docs/theory.md §10).
* :func:`slab`: any slab, any g, any index of refraction, by adding-doubling
  (Prahl's ``iadpython``, a test dependency): ``UR1``/``UT1`` (collimated
  normal incidence, total reflected and transmitted) and ``URU``/``UTU``
  (diffuse incidence), the interface's own reflection included.
* :func:`rough_half_space`: the half-space behind a rough GGX dielectric
  interface, under diffuse incidence, by Monte Carlo of the whole
  microsurface and 1-D transport (exact but for the noise; at roughness 0 it
  is :func:`slab`'s smooth half-space).

By reciprocity, a camera looking along a slab's normal under a uniform white
sky of radiance 1 sees ``UR1`` in reflection and ``UT1`` from behind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _gauss_legendre_01(n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def chandrasekhar_h(mu, albedo: float, nodes: int = 96, tol: float = 1e-13, max_iter: int = 100_000):
    """Chandrasekhar's H-function for isotropic scattering of single-scattering
    albedo ``albedo`` in [0, 1]: the solution of
    ``1/H(mu) = sqrt(1 - albedo) + (albedo/2) int_0^1 mu' H(mu') / (mu + mu') dmu'``,
    the form whose fixed-point iteration converges fast even at albedo 1
    (Chandrasekhar 1960, eq. V.33). ``mu`` may be an array."""
    if not (0.0 <= albedo <= 1.0):
        raise ValueError(f"albedo = {albedo!r} is out of range: expected a number in [0, 1]")
    x, w = _gauss_legendre_01(nodes)
    root = np.sqrt(1.0 - albedo)
    h = np.ones_like(x)
    for _ in range(max_iter):
        new = 1.0 / (root + 0.5 * albedo * (w * x * h / (x[:, None] + x)).sum(axis=1))
        if np.max(np.abs(new - h)) < tol:
            h = new
            break
        h = new
    mu = np.asarray(mu, dtype=float)
    return 1.0 / (root + 0.5 * albedo * (w * x * h / (mu[..., None] + x)).sum(axis=-1))


def half_space_reflectance(albedo, mu0: float = 1.0) -> np.ndarray:
    """Total reflectance of an index-matched, isotropically scattering
    half-space for collimated light at direction cosine ``mu0`` (all
    orders of scattering): ``1 - H(mu0) sqrt(1 - albedo)``; per channel if
    ``albedo`` is an array."""
    a = np.atleast_1d(np.asarray(albedo, dtype=float))
    out = np.array([1.0 - chandrasekhar_h(mu0, float(ai)) * np.sqrt(1.0 - ai) for ai in a])
    return out.reshape(np.shape(albedo))


@dataclass(frozen=True)
class SlabResult:
    UR1: float  # collimated normal incidence: total reflectance (specular reflection included)
    UT1: float  # collimated normal incidence: total transmittance (unscattered included)
    URU: float  # diffuse incidence: total reflectance
    UTU: float  # diffuse incidence: total transmittance


def slab(albedo: float, g: float, optical_thickness: float, ior: float = 1.0, quad_pts: int = 16,
         mu0: float = 1.0) -> SlabResult:
    """A slab of optical thickness ``optical_thickness`` (np.inf: semi-infinite)
    between two media of index 1, its own index ``ior``, single-scattering
    albedo ``albedo`` and Henyey-Greenstein ``g``, by adding-doubling
    (iadpython). The interfaces are smooth (Fresnel) unless ``ior`` is 1.
    ``UR1``/``UT1`` are for collimated light at direction cosine ``mu0``
    outside (1: normal incidence); by reciprocity, what a camera at that
    cosine sees under a uniform sky.

    Oblique incidence: iadpython 0.5.3's ``rt_matrices`` refuses a cone of
    incidence (``nu_0`` other than 1), but its reflection and transmission
    matrices hold every quadrature angle's column. So the quadrature is made
    with ``nu_0`` = ``mu0`` (it then holds mu0's refracted cosine), and the
    matrices with ``nu_0`` 1; UR1 and UT1 are the sums of that column, as
    iadpython's ``UX1_and_UXU`` sums the normal's. Checked against the
    H-function at ior 1 (to 1e-7) and against Fresnel's reflectance at albedo
    0 (tests/test_exact_oblique.py). Between 24 and 48 quadrature points
    thick slabs' UR1 moves by up to 5e-4 (relative) near mu0 = 1 (a third of
    the points fall in the narrow interval above mu0's refracted cosine),
    2e-4 at 0.7, 7e-5 at 0.5 and 3e-5 or less from 0.25 to 0.1; mu0 below
    0.001 is refused."""
    if not (1e-3 <= float(mu0) <= 1.0):
        raise ValueError(f"mu0 = {mu0!r} is out of range: expected a direction cosine in [0.001, 1] (more grazing, "
                         f"the cone's quadrature collapses)")
    try:
        import iadpython
    except ImportError as e:  # pragma: no cover - the test extra installs it
        raise ImportError("rtsss.exact.slab needs iadpython (pip install 'rtsss[test]')") from e
    b = float(optical_thickness)
    if mu0 == 1.0:
        ur1, ut1, uru, utu = iadpython.Sample(a=float(albedo), b=b, g=float(g), n=float(ior), n_above=1.0,
                                              n_below=1.0, quad_pts=quad_pts).rt()
        return SlabResult(float(ur1), float(ut1), float(uru), float(utu))
    # (a half-space as 1e6, iadpython's largest thickness, AD_MAX_THICKNESS: UR1 within 2e-6 of the half-space's
    # at albedo 1; the quadrature points a multiple of 6, as a cone's splits them in thirds, or halves at ior 1)
    s = iadpython.Sample(a=float(albedo), b=1e6 if math.isinf(b) else b, g=float(g), n=float(ior), n_above=1.0,
                         n_below=1.0, quad_pts=-(-int(quad_pts) // 6) * 6)
    s.nu_0 = float(mu0)
    s.update_quadrature()    # quadrature angles that include mu0's cosine inside the slab
    s.nu_0 = 1.0             # (rt_matrices returns zeros for a cone; the matrices are the same for every column)
    R, _, T, _ = s.rt_matrices()
    k = int(np.min(np.where(s.nu > s.nu_c()))) if float(ior) != 1.0 else 0
    ur, ut = np.dot(s.twonuw[k:], R[k:, k:]), np.dot(s.twonuw[k:], T[k:, k:])
    nu_in = iadpython.fresnel.cos_snell(1.0, float(mu0), float(ior))
    j = int(np.argmin(np.abs(s.nu[k:] - nu_in)))
    assert abs(s.nu[k + j] - nu_in) < 1e-9, "iadpython's quadrature lost the incidence cosine"
    uru = float(np.dot(s.twonuw[k:], ur)) * float(ior) ** 2
    utu = float(np.dot(s.twonuw[k:], ut)) * float(ior) ** 2
    return SlabResult(float(ur[j]), float(ut[j]), uru, utu)


@dataclass(frozen=True)
class RoughHalfSpace:
    URU: np.ndarray     # diffuse incidence: total reflectance, per albedo given
    URU_se: np.ndarray  # its standard error
    R0: float           # the interface's own reflectance for diffuse incidence (the first bounce off it and on)
    R0_se: float
    exit: np.ndarray | None = None     # with exit_cosines: the light from below per bin and albedo (see there)
    exit_se: np.ndarray | None = None  # its standard error


def rough_half_space(albedo, ior: float, roughness: float, photons: int = 200_000, seed: int = 0,
                     max_events: int = 100_000, mu0: float | None = None, exit_cosines=None,
                     g: float = 0.0) -> RoughHalfSpace:
    """A semi-infinite medium of index ``ior`` (Henyey-Greenstein phase function of anisotropy ``g``) behind
    a rough GGX dielectric interface of ``roughness``, under diffuse
    incidence: its total reflectance ``URU`` per single-scattering albedo
    given, by Monte Carlo with no approximation but the noise. Both ends are
    exact: the interface is the whole Smith microsurface followed bounce by
    bounce (``lib.microsurface_dielectric_walk``, Heitz et al. 2016: its
    multiple scattering and its split into reflection and transmission
    included), the medium 1-D transport (the GGX microsurface is isotropic,
    so only direction cosines matter; each albedo is a weight on the same
    paths). At roughness 0 it is the smooth Fresnel half-space of
    adding-doubling (``slab``), which tests/test_microsurface.py holds it to.
    It judges the random walk's ``rough_dielectric`` interface (docs/validation.md).

    ``mu0``: collimated incidence at that direction cosine instead of diffuse.
    ``exit_cosines``: bin edges in the cosine of the direction light leaves
    along; the result's ``exit`` is then the light returned from below the
    interface (R0 excluded) per bin and albedo, as radiance per unit incident
    flux density, p / (2 pi mu d mu) (azimuth-averaged; for isotropic
    scattering the light from below has no azimuthal dependence)."""
    from . import lib

    a = np.atleast_1d(np.asarray(albedo, dtype=float))
    if not (np.all(a >= 0) and np.all(a < 1)):
        raise ValueError(f"albedo = {albedo!r}: expected values in [0, 1)")
    if not (ior > 0 and np.isfinite(ior)):
        raise ValueError(f"ior = {ior!r}: expected a positive number")
    if not (-1 < g < 1):
        raise ValueError(f"g = {g!r}: expected an anisotropy in (-1, 1)")
    rng = np.random.default_rng(seed)
    alpha = float(np.asarray(lib.roughness_to_alpha(roughness)).ravel()[0])

    def walk(eta, cos):  # one microsurface walk per cosine: (exit cosine, transmitted)
        s = np.sqrt(np.maximum(0.0, 1.0 - cos * cos))
        wo = np.stack([s, np.zeros_like(s), cos], -1).astype(np.float32)
        w, _, t = lib.microsurface_dielectric_walk(alpha, alpha, eta, wo, float(rng.integers(1 << 24)),
                                                   np.arange(len(cos), dtype=np.float32))
        return np.asarray(w)[:, 2].astype(float), np.asarray(t).ravel() > 0.5

    if mu0 is not None and not (0 < mu0 <= 1):
        raise ValueError(f"mu0 = {mu0!r}: expected a direction cosine in (0, 1]")
    mu_in = np.sqrt(rng.random(photons)) if mu0 is None else np.full(photons, float(mu0))
    wz, through = walk(ior, mu_in)
    reflected0 = ~through
    out = np.zeros((photons, len(a)))                     # each photon's light returned, per albedo
    edges = None if exit_cosines is None else np.asarray(exit_cosines, float)
    tally = None if edges is None else np.zeros((len(edges) - 1, len(a)))
    tally2 = None if edges is None else np.zeros((len(edges) - 1, len(a)))  # a photon leaves once: sum of w^2
    _below_the_interface(walk, rng, ior, a, np.nonzero(through)[0], -wz[through], out, edges, tally, tally2,
                         max_events, float(g))
    total = out + reflected0[:, None]
    n = float(photons)
    uru = total.mean(0)
    ex = ex_se = None
    if edges is not None:
        mid, width = 0.5 * (edges[1:] + edges[:-1]), np.diff(edges)
        norm = 2 * np.pi * (mid * width)[:, None]
        ex = tally / n / norm
        ex_se = np.sqrt(np.maximum(tally2 / n - (tally / n) ** 2, 0) / n) / norm
    return RoughHalfSpace(uru, total.std(0, ddof=1) / np.sqrt(n), float(reflected0.mean()),
                          float(reflected0.std(ddof=1) / np.sqrt(n)), ex, ex_se)


def _below_the_interface(walk, rng, ior, a, idx, mu, out, edges, tally, tally2, max_events, g=0.0):
    """rough_half_space's 1-D transport: the photons idx, just refracted in at cosines mu (> 0: going deeper),
    scatter (HG of g; weights per albedo a, Russian roulette) until the microsurface (walk) lets them out;
    their light goes into out (and the exit-cosine tallies)."""
    from . import lib
    # The photons inside: depth, direction cosine (> 0 going deeper), weight per albedo.
    z, wt = np.zeros(len(idx)), np.ones((len(idx), len(a)))
    for _ in range(max_events):
        if len(idx) == 0:
            break
        z = z + mu * -np.log1p(-rng.random(len(idx)))
        up = z < 0                                        # back at the interface, from inside
        alive = np.ones(len(idx), bool)
        if np.any(up):
            k = np.nonzero(up)[0]
            ez, esc = walk(1.0 / ior, -mu[k])
            out[idx[k[esc]]] += wt[k[esc]]
            if edges is not None:
                b = np.searchsorted(edges, -ez[esc]) - 1      # the exit direction's cosine outside
                ok = (b >= 0) & (b < len(edges) - 1)
                np.add.at(tally, b[ok], wt[k[esc]][ok])
                np.add.at(tally2, b[ok], wt[k[esc]][ok] ** 2)
            alive[k[esc]] = False
            z[k], mu[k] = 0.0, ez                         # reflected back in: from the interface, at its cosine
        sc = ~up                                          # scattering events: HG, weighted by albedo
        wt[sc] *= a
        m_sc = int(sc.sum())
        if g == 0.0:
            mu[sc] = 2.0 * rng.random(m_sc) - 1.0
        else:  # the new direction's cosine: the old one turned by theta (HG) at a uniform azimuth
            ct = np.asarray(lib.sample_hg_cos_theta(rng.random(m_sc), g), dtype=float).ravel()
            st, m0 = np.sqrt(np.maximum(0.0, 1.0 - ct * ct)), mu[sc]
            mu[sc] = np.clip(m0 * ct + np.sqrt(np.maximum(0.0, 1.0 - m0 * m0)) * st
                             * np.cos(2 * np.pi * rng.random(m_sc)), -1.0, 1.0)
        m = wt.max(1)                                     # Russian roulette on the largest weight
        low = np.nonzero(sc & (m < 0.05))[0]
        if len(low):
            live = rng.random(len(low)) < m[low] / 0.05
            wt[low[live]] /= (m[low[live]] / 0.05)[:, None]
            alive[low[~live]] = False
        idx, z, mu, wt = idx[alive], z[alive], mu[alive], wt[alive]
