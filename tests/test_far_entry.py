"""The far side's incidence (include/rtsss/far_entry.h, option thin_slab_incidence; docs/theory.md §7.2).

A thin part's far side passes on more of a beam refracted in along its normal than of one at a slant, which goes
less deep: diffusion theory puts the light a source at depth z sends through a thick slab in proportion to z + z_b.
rtsss lit its far-side points through the entry lobe alone, as if all light arrived diffuse. Set-up: a wall 5 mm
thick and 200 mm wide of a grey material (mfp 1 mm, ior 1.2, roughness 0.9: a wide lobe, so that the walk's noise
is small), seen at the centre of its near face and lit on its far face by a directional light, along the normal
or 75 degrees off it, max_depth 0. Without the factor rtsss's ratio of the two was 20% below the walk's; with it
6% (bench: 128 batches of 256 spp each).
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from render_util import run, subsurface

WALL = 0.005


def wall_scene(light_deg):
    box = trimesh.creation.box(extents=(WALL, 0.2, 0.2))
    mesh = {"positions": box.vertices.astype(np.float32), "indices": box.faces.astype(np.int32), "normals": None,
            "uvs": None, "material": 0, "object": 0, "emission": [0.0, 0.0, 0.0]}
    if light_deg is None:  # light from every direction: diffuse on the far face (and on the near one)
        lights = [{"type": "constant", "radiance": [1, 1, 1]}]
    else:
        a = math.radians(light_deg)
        lights = [{"type": "directional", "direction": [-math.cos(a), -math.sin(a), 0.0], "irradiance": [1, 1, 1]}]
    return {"camera": {"position": [-0.06, 0, 0], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 4.0, "width": 8,
                       "height": 8},
            "materials": [subsurface(tc=(0.7, 0.7, 0.7), sc=(1, 1, 1), scale=1e-3, g=0.0, roughness=0.9, ior=1.2)],
            "meshes": [mesh], "lights": lights}


def batch_means(core, integrator, batches, spp, seed, **opts):
    return np.array([run(core, integrator, spp, seed=seed + i, max_depth=0, **opts).color.mean()
                     for i in range(batches)])


def test_a_beam_along_the_normal_gets_through_more_than_a_slant_one(rng):
    """rtsss's ratio of the wall's light under the beam along the normal to that under the beam 75 degrees off
    must close at least half of its gap to the walk's ratio without the factor (log ratios; the walk's noise is
    shared by both, so the test fails by chance only for a walk 3-4 standard errors off)."""
    seed = int(rng.integers(2**40))
    log_w, log_on, log_off = [], [], []
    for k, deg in enumerate((0.0, 75.0)):
        core = wall_scene(deg)
        w = batch_means(core, "randomwalk", 256, 256, seed + 1000 * k, interface="rough_dielectric")
        on = batch_means(core, "rtsss", 8, 256, seed + 1000 * k + 500, interface="dielectric")
        off = batch_means(core, "rtsss", 8, 256, seed + 1000 * k + 500, interface="dielectric",
                          thin_slab_incidence=False)
        log_w.append(math.log(w.mean()))
        log_on.append(math.log(on.mean()))
        log_off.append(math.log(off.mean()))
    walk = log_w[0] - log_w[1]
    gap_on, gap_off = (log_on[0] - log_on[1]) - walk, (log_off[0] - log_off[1]) - walk
    assert abs(gap_on) <= 0.5 * abs(gap_off), (f"log-ratio gap to the walk: {gap_on:+.3f} with the factor, "
                                               f"{gap_off:+.3f} without")


def test_diffuse_light_is_unchanged(rng):
    """The factor averages to one over the entry lobe: under diffuse light (a constant one, from every direction)
    the far side's light is what it was without the factor, to the paired renders' noise (the same seeds: the
    factor changes weights, not random numbers). (A sphere light 3.5 mm behind the far face missed the last few
    degrees above it, where the factor is below its mean: 0.1% more with it, which a seed found at 4.8 standard
    errors.)"""
    seed = int(rng.integers(2**40))
    core = wall_scene(None)
    on = batch_means(core, "rtsss", 16, 64, seed, interface="dielectric")
    off = batch_means(core, "rtsss", 16, 64, seed, interface="dielectric", thin_slab_incidence=False)
    d = on / off - 1
    se = d.std(ddof=1) / math.sqrt(len(d))
    assert abs(d.mean()) <= max(4.5 * se, 1e-4), (d.mean(), se)

