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
                     for a in albedo(0.0, 1.4)])
    r = run(slab_scene(b, 0.0, 1.4, side, roughness=0.03), "randomwalk", 2048, seed=int(rng.integers(2**62)),
            interface="rough_dielectric", max_depth=64)
    mean, se = pixels(r)
    assert np.all(np.abs(mean - want) <= np.maximum(Z_MAX * se, REL_MIN * want)), (mean, se, want)


def furnace(roughness, seed):
    core = {"camera": camera((0, 0, 3.0), (0, 0, 0), 16, 16, fov=12),
            "materials": [subsurface(tc=(1, 1, 1), sc=(1, 1, 1), scale=0.25, roughness=roughness)],
            "meshes": [sphere_mesh(radius=1.0)], "lights": [{"type": "constant", "radiance": [1, 1, 1]}]}
    return pixels(run(core, "randomwalk", 64, seed=seed, interface="rough_dielectric", max_depth=200))


@pytest.mark.parametrize("roughness", [0.1, 0.4, 0.8])
def test_furnace(roughness, rng):
    """A lossless medium behind the interface returns all light at every roughness: the lobes are
    divided by the interface's directional albedo (energy compensation; without it 0.70 came back at
    roughness 0.6). Bound: 5 standard errors plus 1.5%, the accuracy of the albedo table's quadrature
    (64 x 64 visible normals; against 96 x 96 it differs by up to 1%)."""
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
    """ior 1 behind the rough interface is (almost) no interface: the index-matched half-space's
    exact UR1 within 3% (the rough microfacets still bend light a little) plus 4 standard errors.
    Taken literally, ior 1 has no refraction half vector: the image came out 15x too bright."""
    want = exact.half_space_reflectance(albedo(0.0, 1.0))
    r = run(slab_scene(math.inf, 0.0, 1.0, "R", roughness=0.4), "randomwalk", 512, seed=int(rng.integers(2**62)),
            interface="rough_dielectric", max_depth=64)
    mean, se = pixels(r)
    assert np.all(np.abs(mean - want) <= 0.03 * want + 4 * se), (mean, se, want)
