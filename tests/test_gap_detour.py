"""rtsss's probe hits across air (gap_detour, src/render/subsurface_probe.h, docs/theory.md §7.4): where the
medium holds the chord (a convex part, a thin part's far side) nothing changes, to the bit; across a slot the
light the profile carries drops, towards what the certified walk renders."""

from __future__ import annotations

import secrets
import sys
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from method_vs_walk import SKIN_MFP  # noqa: E402

from render_util import run  # noqa: E402


def _mesh(m: trimesh.Trimesh) -> dict:
    return {"positions": m.vertices.astype(np.float32), "indices": m.faces.astype(np.int32), "normals": None,
            "uvs": None, "material": 0, "object": 0, "emission": [0.0, 0.0, 0.0]}


def u_block(unit=5e-3, depth=8.0) -> trimesh.Trimesh:
    """A closed U: a block 6 x 4 units with a slot 1 unit wide and 3 deep cut from its top (+y), depth units long."""
    v2 = np.array([(-3, 0), (3, 0), (3, 1), (3, 4), (0.5, 4), (0.5, 1), (-0.5, 1), (-0.5, 4), (-3, 4), (-3, 1)],
                  float)
    f2 = np.array([(0, 1, 2), (0, 2, 5), (0, 5, 6), (0, 6, 9), (9, 6, 7), (9, 7, 8), (5, 2, 3), (5, 3, 4)])
    m = trimesh.creation.extrude_triangulation(v2 * unit, f2, depth * unit)
    m.apply_translation([0, 0, -depth * unit / 2])
    return m


def slot_scene(px=32):
    """The U lit from +x: the slot's left wall in the light, its right wall (normal -x) in shadow, seen from above."""
    cam = {"position": [-0.012, 0.08, 0.0], "look_at": [0.0025, 0.012, 0.0], "up": [0, 0, 1], "fov": 14.0,
           "width": px, "height": px}
    return {"camera": cam, "materials": [dict(SKIN_MFP)], "meshes": [_mesh(u_block())],
            "lights": [{"type": "directional", "direction": [-1.0, -0.25, 0.0], "irradiance": [1, 1, 1]}]}


def test_the_u_block_is_closed():
    m = u_block()
    assert m.is_watertight and m.volume > 0


def test_convex_and_thin_parts_are_unchanged_to_the_bit():
    sphere = trimesh.creation.icosphere(4, radius=0.01)
    sheet = trimesh.creation.box(extents=(0.08, 0.001, 0.08))  # 1 mm: chords of 20 mm would leave it
    for m, light in ((sphere, [-0.3, -0.3, -1.0]), (sheet, [0.0, 1.0, 0.0])):
        core = {"camera": {"position": [0.0, 0.03, 0.04], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 40.0,
                           "width": 24, "height": 24},
                "materials": [dict(SKIN_MFP)], "meshes": [_mesh(m)],
                "lights": [{"type": "directional", "direction": light, "irradiance": [1, 1, 1]}]}
        seed = secrets.randbits(20)
        on = run(core, "rtsss", 16, seed=seed, max_depth=0, interface="dielectric")
        off = run(core, "rtsss", 16, seed=seed, max_depth=0, interface="dielectric", gap_detour=False)
        assert np.array_equal(on.color, off.color)


def test_light_across_a_slot_drops_towards_the_walk():
    core = slot_scene()
    seed = secrets.randbits(20)
    walks = [run(core, "randomwalk", 384, seed=seed + k, max_depth=0, interface="rough_dielectric") for k in (0, 1)]
    wall = (walks[0].aovs["normal"][..., 0] < -0.9) & (walks[0].aovs["depth"][..., 0] > 0)
    assert wall.sum() > 50
    walk = 0.5 * (walks[0].color[wall].mean(0) + walks[1].color[wall].mean(0))
    # The detour alone: with the far side weighted by the profile (thin_slab_spread off), the slot's facing
    # walls are far-side hits of each other, and their chords cross the slot.
    on = run(core, "rtsss", 128, seed=seed + 2, max_depth=0, interface="dielectric", thin_slab_spread=False)
    off = run(core, "rtsss", 128, seed=seed + 2, max_depth=0, interface="dielectric", gap_detour=False,
              thin_slab_spread=False)
    # Same samples: every hit's weight is at most what it was, and the shadowed wall's red (the longest
    # profile, which reaches across the slot) loses a share of it.
    assert np.all(on.color <= off.color + 1e-7)
    r_on, r_off = on.color[wall].mean(0)[0], off.color[wall].mean(0)[0]
    assert r_on < 0.97 * r_off, (r_on, r_off)
    # Without the detour rtsss is brighter than the walk there (the light it carries straight through the
    # slot); with it, closer (measured: +42% and +34% in red; the walk's noise in its mean is 2-3%).
    assert r_off > walk[0] and abs(r_on / walk[0] - 1) < abs(r_off / walk[0] - 1), (r_on, r_off, walk)
    # The default: a far-side hit above the shading point's tangent plane (the facing wall, across the slot) is
    # no slab's far face and takes nothing (ThinSlabAt::far_weight), which is closer still (measured: +10%
    # against the detour's +30%).
    r_default = run(core, "rtsss", 128, seed=seed + 3, max_depth=0, interface="dielectric").color[wall].mean(0)[0]
    assert abs(r_default / walk[0] - 1) < abs(r_on / walk[0] - 1), (r_default, r_on, walk)
