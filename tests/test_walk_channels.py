"""The random walk's channel sampling behind a bounce (src/render/subsurface_random_walk.h).

Each free flight is sampled in one colour channel and weighted by one-sample MIS over the three. The channel
used to be drawn by the walk's own throughput: then a walk could raise its surviving channel to the sum of its
entry weight's three, 3x once the other two are absorbed, and behind a bounce those gains multiplied. On the
front-lit head a red throughput of 200-400 at depth 3-4 gave single samples worth 1e5 and batch means skewed 2.8
(docs/validation.md §3, "5. The walk's heavy tail"). It is drawn by the whole path's throughput now, which keeps
the sum of the path's three channels from growing within a walk.

Set-up: a slot 1 mfp wide between two blocks of a chromatic, index-matched material (red's mean free path 8
times blue's), looked into from above under a constant sky of radiance 1, so that paths pass from wall to wall.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from render_util import camera, run, subsurface

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from slab_scenes import box  # noqa: E402

MFP = 1e-3
Z_MAX = 4.5


def slot_scene(tc, sc, ior=1.0, n=40):
    w, gap, d = 20 * MFP, 1.0 * MFP, 20 * MFP
    a = box((-w - gap / 2, -d, -w), (-gap / 2, 0, w))
    b = box((gap / 2, -d, -w), (w + gap / 2, 0, w))
    b["object"] = 1
    return {"camera": camera((0, 6 * MFP, 0), (0, -d / 2, 0), n, n, fov=12.0, up=(0, 0, 1)),
            "materials": [subsurface(tc=tc, sc=sc, scale=MFP, g=0.0, ior=ior, roughness=0.4)],
            "meshes": [a, b], "lights": [{"type": "constant", "radiance": [1.0, 1.0, 1.0]}]}


CHROMATIC = dict(tc=(0.95, 0.3, 0.05), sc=(4.0, 1.0, 0.5))
RED_ONLY = dict(tc=(0.95, 0.95, 0.95), sc=(4.0, 4.0, 4.0))  # red's coefficients in every channel


def test_no_sample_outgrows_the_paths_three_channels(rng):
    """Behind the index-matched boundary, with no surface lobes and a sky of radiance 1, a path's value is its
    throughput where it leaves. The camera's walk starts with weight 1 per channel, so it ends with at most 3 in
    all; each later walk starts from the path's throughput and keeps its sum. Path Russian roulette (from depth 3)
    is out of reach at max_depth 3, so no sample may exceed 3. With the walk's own throughput choosing the
    channel, samples reached 27 in 16 passes of this image (134 at max_depth 32)."""
    core = slot_scene(**CHROMATIC)
    seed = int(rng.integers(2**62))
    hi = np.zeros(3)
    for p in range(16):
        r = run(core, "randomwalk", 1, seed=seed, interface="index_matched", max_depth=3, first_pass=p)
        hi = np.maximum(hi, r.color.reshape(-1, 3).max(axis=0))
    assert np.all(hi <= 3.0 * (1 + 1e-5)), f"largest sample per channel {hi}"
    assert hi[0] > 1.5, f"the slot should carry red well past 1 (largest {hi[0]}): the test would be empty"


@pytest.mark.parametrize("interface", ["index_matched", "rough_dielectric"])
def test_red_is_the_red_only_materials_red(interface, rng):
    """Unbiased: the colour channels do not interact, so red's image of the chromatic material is that of the
    material with red's coefficients in every channel (whose walk's channel draw cannot matter)."""
    seed = int(rng.integers(2**62))
    ior = 1.0 if interface == "index_matched" else 1.4
    out = []
    for i, mat in enumerate((CHROMATIC, RED_ONLY)):
        r = run(slot_scene(**mat, ior=ior), "randomwalk", 16, seed=seed + i, interface=interface, max_depth=8)
        px = r.color.reshape(-1, 3)[:, 0].astype(np.float64)
        out.append((px.mean(), px.std(ddof=1) / np.sqrt(len(px))))
    (m1, s1), (m2, s2) = out
    z = (m1 - m2) / np.hypot(s1, s2)
    assert abs(z) < Z_MAX, f"chromatic red {m1:.5f} +- {s1:.5f}, red-only {m2:.5f} +- {s2:.5f} (z {z:.1f})"
