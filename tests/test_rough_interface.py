"""randomwalk's rough dielectric interface (`interface = "rough_dielectric"`):
GGX of the material's roughness, refraction in and out, internal reflection,
and next-event estimation through its transmission lobe, so that delta
lights are seen through it. No exact 1-D solution exists for it, so it is
checked three ways: its smooth limit against adding-doubling, a furnace,
and that it sees what a smooth interface cannot. (The lobe itself is tested
in tests/test_microfacet.py: sampler against pdf, reciprocity, smooth limit.)"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from rtsss import exact
from render_util import camera, run, sphere_mesh, subsurface

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from rough_colour import uru  # noqa: E402  (URU by reciprocity, as bench/rough_reference.py measures it)
from slab_scenes import albedo, slab_scene  # noqa: E402

Z_MAX, REL_MIN = 4.5, 0.005


def pixels(r):
    px = r.color.reshape(-1, 3).astype(np.float64)
    return px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px))


@pytest.mark.parametrize("b, side", [(math.inf, "R"), (2.0, "R"), (2.0, "T")])
def test_smooth_limit_is_adding_doubling(b, side, rng):
    """At roughness 0.03 (alpha 9e-4) the rough interface is the smooth one: exact UR1 / UT1 of ior 1.4."""
    pytest.importorskip("iadpython")
    want = np.array([(lambda s: s.UR1 if side == "R" else s.UT1)(exact.slab(a, 0.0, b, 1.4, quad_pts=16))
                     for a in albedo(0.0, 1.4, 0.03)])
    r = run(slab_scene(b, 0.0, 1.4, side, roughness=0.03), "randomwalk", 2048, seed=int(rng.integers(2**62)),
            interface="rough_dielectric", max_depth=64)
    mean, se = pixels(r)
    assert np.all(np.abs(mean - want) <= np.maximum(Z_MAX * se, REL_MIN * want)), (mean, se, want)


def furnace_core(roughness, ior=1.4, tc=(1, 1, 1)):
    return {"camera": camera((0, 0, 3.0), (0, 0, 0), 16, 16, fov=12),
            "materials": [subsurface(tc=tc, sc=(1, 1, 1), scale=0.25, roughness=roughness, ior=ior)],
            "meshes": [sphere_mesh(radius=1.0)], "lights": [{"type": "constant", "radiance": [1, 1, 1]}]}


def furnace(roughness, seed):
    return pixels(run(furnace_core(roughness), "randomwalk", 64, seed=seed, interface="rough_dielectric",
                      max_depth=200))


@pytest.mark.parametrize("roughness", [0.1, 0.4, 0.8])
def test_furnace(roughness, rng):
    """A lossless medium behind the interface returns all light at every roughness: each lobe carries
    what the whole microsurface reflects or transmits (energy compensation; without it 0.70 came back at
    roughness 0.6). Bound: 5 standard errors plus 1.5%, for the lobes' albedos by quadrature (128 x 128
    visible normals, within 5e-4 of the integral at each of the many boundary hits of a path)."""
    mean, se = furnace(roughness, int(rng.integers(2**62)))
    assert np.all(np.abs(mean - 1) <= 5 * se + 0.015), (mean, se)


def test_delta_lights_are_seen_through_it():
    """A directional light alone: the smooth interface cannot light the medium by next-event estimation
    (its lobes are deltas), the rough one can; both see the same surface otherwise."""
    core = slab_scene(math.inf, 0.0, 1.4, "R", roughness=0.3)
    core["camera"] = camera((0, 0.05, 0), (0, 0, 0), 4, 4, fov=0.5, up=(0, 0, 1))
    core["lights"] = [{"type": "directional", "direction": [0.3, -1.0, 0.2], "irradiance": [1, 1, 1]}]
    rough = run(core, "randomwalk", 64, seed=2, interface="rough_dielectric", max_depth=16).color
    smooth = run(core, "randomwalk", 64, seed=2, interface="smooth_dielectric", max_depth=16).color
    assert np.all(np.isfinite(rough)) and rough.mean() > 0.05
    assert smooth.mean() == 0.0


def test_ior_one_is_no_interface(rng):
    """ior 1 behind a dielectric is no interface at all: the walk takes it as index_matched, image for image
    (directional light included, which a dielectric would hide), and meets the index-matched half-space's
    exact UR1 within the certified walk's bound (4 standard errors or 0.5%). Found in review: the walk took
    ior 1 as 1.001 (3% off the exact value, and a smooth interface of ior 1 hid the sun), and rtsss's
    dielectric lost 85% of its single scattering at ior 1 (its GGX sampler returned nothing there)."""
    want = exact.half_space_reflectance(albedo(0.0, 1.0))
    seed = int(rng.integers(2**62))
    r = run(slab_scene(math.inf, 0.0, 1.0, "R", roughness=0.4), "randomwalk", 512, seed=seed,
            interface="rough_dielectric", max_depth=64)
    mean, se = pixels(r)
    assert np.all(np.abs(mean - want) <= np.maximum(4 * se, 0.005 * want)), (mean, se, want)
    core = furnace_core(0.4, ior=1.0)
    core["lights"].append({"type": "directional", "direction": [0.3, -1.0, -0.5], "irradiance": [2, 2, 2]})
    matched = run(core, "randomwalk", 8, seed=seed, interface="index_matched").color
    for interface in ("rough_dielectric", "smooth_dielectric"):
        assert np.array_equal(run(core, "randomwalk", 8, seed=seed, interface=interface).color, matched), interface


def test_rtsss_dielectric_is_continuous_at_ior_one(rng):
    """rtsss's dielectric interface at ior 1 renders what it renders at ior 1.000001 (the same interface,
    to float precision), single scattering and transmission included: their per-pixel means within 4
    standard errors. Before, ior 1 lost 85% of the single scattering (0.026 against 0.163)."""
    seeds = [int(x) for x in rng.integers(2**62, size=2)]
    out = []
    for ior, seed in zip((1.0, 1.000001), seeds):
        a = run(furnace_core(0.4, ior=ior, tc=(0.9, 0.6, 0.4)), "rtsss", 48, seed=seed, interface="dielectric").aovs
        out.append({k: pixels_of(a[k]) for k in ("color", "single_scattering")})
    for k in ("color", "single_scattering"):
        (m0, s0), (m1, s1) = out[0][k], out[1][k]
        assert np.all(np.abs(m0 - m1) <= 4 * np.hypot(s0, s1) + 1e-6), (k, m0, m1, s0, s1)


def pixels_of(image):
    """(mean, standard error) per channel of the central 8 x 8 pixels."""
    c = image[4:12, 4:12].reshape(-1, image.shape[-1]).astype(np.float64)
    return c.mean(0), c.std(0, ddof=1) / math.sqrt(len(c))


@pytest.mark.parametrize("integrator,interface,ior,warned", [
    ("randomwalk", "rough_dielectric", 1.1, True), ("randomwalk", "rough_dielectric", 1.3, False),
    ("randomwalk", "rough_dielectric", 1.0, False), ("randomwalk", "smooth_dielectric", 1.0, False),
    ("randomwalk", "smooth_dielectric", 1.4, True), ("rtsss", "dielectric", 1.0, True),
    ("rtsss", "dielectric", 1.1, True), ("rtsss", "dielectric", 1.4, False), ("rtsss", "diffuse", 1.1, False)])
def test_delta_lights_through_a_narrow_lobe_are_named(integrator, interface, ior, warned):
    """Found in review: at ior 1.0001-1.05 the walk's image under a directional light came out 0 to 0.33
    where a sphere light gave 0.14-0.21, with no word (the rough lobe narrows to a delta as ior -> 1)."""
    import warnings
    core = furnace_core(0.4, ior=ior)
    core["camera"] = camera((0, 0, 3.0), (0, 0, 0), 2, 2, fov=12)
    core["lights"] = [{"type": "directional", "direction": [0, 0, -1], "irradiance": [1, 1, 1]}]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run(core, integrator, 1, interface=interface)
    said = [str(w.message) for w in caught if "light(s)" in str(w.message)]
    assert bool(said) == warned, said


def test_thick_slab_is_the_exact_rough_half_space(rng):
    """The walk behind the rough interface at the default roughness 0.4 against the exact rough half-space
    (rtsss.exact.rough_half_space: the whole microsurface bounce by bounce, 1-D transport; certified against
    adding-doubling at roughness 0 in tests/test_microsurface.py): diffuse-incidence reflectance, per channel,
    within 4.5 combined standard errors (docs/validation.md section 3: within noise to roughness 0.4). The
    old compensation (both lobes divided by their albedo) was +0.7 / +1.3 / +1.5% off here."""
    seed = int(rng.integers(2**62))
    got, got_se = uru(slab_scene(math.inf, 0.0, 1.4, "R", roughness=0.4), 1024, seed)
    ref = exact.rough_half_space(albedo(0.0, 1.4, 0.4), 1.4, 0.4, 300_000, seed=int(rng.integers(2**31)))
    z = (got - ref.URU) / np.hypot(got_se, ref.URU_se)
    assert np.all(np.abs(z) < Z_MAX), (got, ref.URU, z)


@pytest.mark.parametrize("roughness", [0.8])
def test_reciprocity(roughness, rng):
    """Swapping a directional light at 20 degrees and a camera at 60 over a thick slab leaves the slab's
    effective BRDF (pixel / (E cos theta_light)) unchanged, per channel within 4.5 combined standard errors:
    each lobe of the interface takes the factors of both its directions (docs/theory.md §8). With one
    direction's factor per lobe it changed by 17% here."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    from rough_reciprocity import brdf
    seed = int(rng.integers(2**40))
    a, sa = brdf(roughness, 20.0, 60.0, 2048, seed)
    b, sb = brdf(roughness, 60.0, 20.0, 2048, seed + 1)
    z = (a - b) / np.hypot(sa, sb)
    assert np.all(np.abs(z) < Z_MAX), (a, b, z)
