"""Where a slab lets out the light it carries through (rtsss/slab_spread.h, docs/theory.md §7.2): the far
side's spread integrates to 1 over its disk, follows the converged multipole (Donner and Jensen 2005) where
diffusion holds, and a thin part of finite extent loses what spreads past its edges, as the walk does."""
from __future__ import annotations

import math
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from rtsss import lib

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))


def _material(rng):
    return dict(transmission_color=rng.uniform(0.3, 0.95, 3).tolist(), scattering_color=rng.uniform(0.3, 2.0, 3).tolist(),
                scale=1e-3, anisotropy=float(rng.uniform(-0.3, 0.8)), ior=float(rng.choice([1.0, 1.33, 1.4, 1.5])))


def _mass(m, L, rho, n=4001):
    """The spread's integral over its disk, by the trapezoid rule in log r (its core is flat, of width ~L)."""
    r = np.geomspace(1e-6 * L, rho, n)
    T = lib.slab_spread(**m, thickness=L, rho=rho, r=r).T
    return np.trapezoid(T * 2 * np.pi * r * r, np.log(r), axis=1) + T[:, 0] * np.pi * r[0] ** 2


def test_spread_integrates_to_one_over_its_disk(rng):
    for _ in range(12):
        m = _material(rng)
        L = float(rng.uniform(0.3e-3, 30e-3))
        rho = float(L * rng.uniform(0.5, 6.0))
        # trapezoid error at 4001 nodes: under 1e-5; float32 evaluation: 1e-6
        np.testing.assert_allclose(_mass(m, L, rho), 1.0, atol=1e-4, err_msg=f"{m}, L {L}, rho {rho}")


def _multipole(r, L, k, c, extrapolation, images=400):
    """Donner and Jensen's transmittance profile, its sum over 2 images + 1 converged (numpy, float64), with
    the source kept inside the slab as slab_spread.h keeps it."""
    stp = k.sigma_a[c] + (1 - k.g) * k.sigma_s[c]
    D = 1 / (3 * stp)
    s = math.sqrt(k.sigma_a[c] / D)
    zb = extrapolation * D
    l = min(1 / stp, 0.5 * L)
    T = np.zeros_like(r)
    for i in range(-images, images + 1):
        for h, sign in ((L - (2 * i * (L + 2 * zb) + l), 1.0), (L - (2 * i * (L + 2 * zb) - l - 2 * zb), -1.0)):
            d = np.sqrt(r * r + h * h)
            T += sign * h * (1 + s * d) * np.exp(-s * d) / d ** 3
    return T


def _mean_radius(r, T):
    w = T * r * r  # (2 pi r dr, in log r)
    return np.trapezoid(w * r, np.log(r)) / np.trapezoid(w, np.log(r))


def test_spread_follows_the_converged_multipole_where_diffusion_holds(rng):
    """docs/theory.md §7.2: the one-term spread's mean radius is 0.90-1.24 times the multipole's at 5-25 reduced
    mean free paths, for albedos 0.96-0.99999, g -0.3 to 0.8 and ior 1-1.5 (the diffusion regime, measured on
    a grid of 300 cases; thinner, both are a few mfp wide and diffusion does not hold). A model's stated
    error, deterministic: the bound is the grid's range, rounded out."""
    for _ in range(8):
        sigma_t = 1000.0
        albedo = 1 - 10 ** rng.uniform(-5, math.log10(0.04))
        g = float(rng.uniform(-0.3, 0.8))
        ior = float(rng.choice([1.0, 1.33, 1.4, 1.5]))
        k = SimpleNamespace(sigma_s=[albedo * sigma_t] * 3, sigma_a=[(1 - albedo) * sigma_t] * 3, g=g)
        stp = k.sigma_a[0] + (1 - g) * k.sigma_s[0]
        L = float(rng.uniform(5, 25)) / stp
        rho = 3 * L
        r = np.geomspace(1e-5 * L, rho, 3001)
        # the material whose coefficients these are: found by the map, so build the spread from them directly
        ours = _spread_from_coefficients(k, ior, L, rho, r)
        ref = _multipole(r, L, k, 0, float(lib.slab_extrapolation(ior)))
        ratio = _mean_radius(r, ours) / _mean_radius(r, ref)
        assert 0.88 < ratio < 1.26, f"albedo {albedo:.6f}, g {g:.2f}, ior {ior}, L {L * stp:.1f} mfp': {ratio:.3f}"


def _spread_from_coefficients(k, ior, L, rho, r):
    """slab_spread.h's formula for coefficients given directly (the lib entry takes artist parameters), as
    the header writes it: one term, decaying as the first mode, normalised over the disk."""
    stp = k.sigma_a[0] + (1 - k.g) * k.sigma_s[0]
    D = 1 / (3 * stp)
    zb = float(lib.slab_extrapolation(ior)) * D
    l = min(1 / stp, 0.5 * L)
    kap = math.sqrt(k.sigma_a[0] / D + (math.pi / (L + 2 * zb)) ** 2)
    h = L + zb - l
    d = np.sqrt(r * r + h * h)
    return h * (1 + kap * d) * np.exp(-kap * d) / d ** 3


def test_lib_spread_is_the_headers_formula(rng):
    """The compiled spread (lib.slab_spread) against the formula above, for the coefficients its material maps
    to: the two tests above then judge the header."""
    for _ in range(6):
        m = _material(rng)
        k = lib.compute_coefficients(m["transmission_color"], m["scattering_color"], m["scale"], m["anisotropy"],
                                     ior=m["ior"])
        L = float(rng.uniform(1e-3, 20e-3))
        rho = 2.5 * L
        r = np.geomspace(1e-4 * L, rho, 400)
        T = lib.slab_spread(**m, thickness=L, rho=rho, r=r).T
        for c in range(3):
            kc = SimpleNamespace(sigma_a=[float(k.sigma_a[c])], sigma_s=[float(k.sigma_s[c])], g=m["anisotropy"])
            shape = _spread_from_coefficients(kc, m["ior"], L, rho, r)
            fine = np.geomspace(1e-6 * L, rho, 4001)
            full = _spread_from_coefficients(kc, m["ior"], L, rho, fine)
            mass = np.trapezoid(full * 2 * np.pi * fine * fine, np.log(fine)) + full[0] * np.pi * fine[0] ** 2
            np.testing.assert_allclose(T[c], shape / mass, rtol=2e-4, err_msg=f"{m}, channel {c}")


def _wall_scene(extents):
    """A box of skin (SKIN_MFP: mfp 1 / 0.35 / 0.2 mm), seen at the centre of one face (8 px, 2 degrees: the
    centre 2 x 2 mm) and lit on the opposite face by a directional light along the view."""
    trimesh = pytest.importorskip("trimesh")
    from method_vs_walk import SKIN_MFP
    m = trimesh.creation.box(extents=extents)
    return {"camera": {"position": [-0.06, 0, 0], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 2.0,
                       "width": 8, "height": 8},
            "materials": [dict(SKIN_MFP)],
            "meshes": [{"positions": m.vertices.astype(np.float32), "indices": m.faces.astype(np.int32),
                        "normals": None, "uvs": None, "material": 0, "object": 0, "emission": [0.0, 0.0, 0.0]}],
            "lights": [{"type": "directional", "direction": [-1.0, 0.0, 0.0], "irradiance": [1, 1, 1]}]}


def test_a_finite_wall_loses_what_spreads_past_its_edges(rng):
    """A wall 12.5 mm thick (12.5 red mfp) and 15 x 40 mm across passes, in red, about half of what a wide one
    does (the walk: what reaches the far face beyond its edges never enters): the light a slab carries through
    spreads by about its thickness. With the profile's spread (thin_slab_spread false) rtsss lost 13% and
    rendered the wall +60% bright; with the slab's, it loses 33% (+24%), where the walk loses 49% (docs/
    validation.md §3). The claim held: at least half of the walk's loss, the walk's ratio from 4 seeds (its
    standard error ~4%). Mutation check: thin_slab_spread off fails it."""
    from render_util import run
    seed = int(rng.integers(2**62))
    finite, wide = _wall_scene((0.0125, 0.015, 0.04)), _wall_scene((0.0125, 0.2, 0.2))
    walk = lambda sc: np.mean([run(sc, "randomwalk", 4096, seed=seed + i, max_depth=0,  # noqa: E731
                                   interface="rough_dielectric").color[..., 0].mean() for i in range(4)])
    ours = lambda sc: run(sc, "rtsss", 2048, seed=seed + 9, max_depth=0,  # noqa: E731
                          interface="dielectric").color[..., 0].mean()
    walk_loss = 1 - walk(finite) / walk(wide)
    our_loss = 1 - ours(finite) / ours(wide)
    assert walk_loss > 0.3, walk_loss  # (the set-up: the wall really is narrow for its thickness)
    assert our_loss > 0.5 * walk_loss, (our_loss, walk_loss)


def test_mass_within_is_the_spreads_integral_to_that_radius(rng):
    """SlabSpread::mass_within, the closed form of the spread's share within a radius (once `screen`'s far point's
    weight, renderer.md "Thin parts"; sample_radius inverts it), against the trapezoid integral of the density over the inner disk: 1 at rho, and below it the
    share inside (a wrong share made the backlit sheet of tests/test_screen_space.py 1.2-1.7x too bright)."""
    for _ in range(12):
        m = _material(rng)
        L = float(rng.uniform(0.3e-3, 30e-3))
        rho = float(L * rng.uniform(0.5, 6.0))
        np.testing.assert_allclose(lib.slab_spread_mass_within(**m, thickness=L, rho=rho, r=rho), 1.0,
                                   rtol=1e-5)
        for frac in (0.1, 0.5, 0.9):
            r = np.geomspace(1e-6 * L, frac * rho, 4001)
            T = lib.slab_spread(**m, thickness=L, rho=rho, r=r).T
            want = np.trapezoid(T * 2 * np.pi * r * r, np.log(r), axis=1) + T[:, 0] * np.pi * r[0] ** 2
            got = lib.slab_spread_mass_within(**m, thickness=L, rho=rho, r=frac * rho)
            np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-6, err_msg=f"{m}, L {L}, rho {rho}, {frac}")


def test_sample_radius_follows_the_spread(rng):
    """SlabSpread::sample_radius, which `screen`'s far probe draws its distance with (renderer.md, "Thin parts"),
    against its own density: a chi-square of the drawn radii over bins of equal share by mass_within,
    for random materials, thicknesses, channels and truncation disks; and every radius inside the disk. (Radii
    drawn 3% too wide fail it.)"""
    from stats import assert_chi2
    for _ in range(8):
        m = _material(rng)
        L = float(rng.uniform(0.3e-3, 30e-3))
        rho = float(L * rng.uniform(0.5, 6.0))
        within = float(rho * rng.uniform(0.2, 1.0))
        c = int(rng.integers(3))
        n = 20000
        r = lib.sample_slab_spread_radius(**m, thickness=L, rho=rho, channel=c, u=rng.random(n), rho_within=within)
        assert np.all((r >= 0) & (r <= within * (1 + 1e-5))), (m, L, rho, within)
        edges = np.linspace(0.0, within, 41)
        F = lib.slab_spread_mass_within(**m, thickness=L, rho=rho, r=np.maximum(edges, 1e-30))[:, c]
        F[0] = 0.0
        prob = np.diff(F) / F[-1]
        assert_chi2(np.histogram(r, edges)[0], prob, n, f"sample_radius {m}, L {L}, rho {rho}, {within}, {c}")
