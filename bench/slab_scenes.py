"""The exact-slab set-up, shared by tests/test_exact_slabs.py and
bench/exact_slabs.py: a slab as a box far wider (4000 mfp) than light spreads
in it, at millimetre scale (mfp 1 mm, the scale of skin), under an
upper-hemisphere sky of radiance 1. By reciprocity a camera looking along the
normal sees UR1 from above ("R") and UT1 from below ("T"): collimated normal
incidence, all orders of scattering, the interface's own reflection included
(rtsss.exact). A box only 100 mfp wide is not enough: at albedo 0.998 and
g = 0.8 (diffusion length 30 mfp) light entering its sides from the sky adds
0.3%."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from render_util import camera, subsurface  # noqa: E402

from rtsss import lib  # noqa: E402

TC = (0.8, 0.5, 0.35)   # transmission_color of the slab (scattering_color 1: one mfp per channel)
MFP = 1e-3              # scene units per mean free path
HALF = 2000.0           # half width of the box, mfp (side leakage below 1e-4 even at albedo 0.998, g 0.8)
DEEP = 2000.0           # the semi-infinite case's thickness, mfp


def box(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    v = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])], np.float32)
    f = np.array([(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6),
                  (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)], np.int32)
    c = v.mean(axis=0)
    for i, (a, b, d) in enumerate(f):  # wind every face outward
        if np.dot(np.cross(v[b] - v[a], v[d] - v[a]), (v[a] + v[b] + v[d]) / 3 - c) < 0:
            f[i] = (a, d, b)
    return {"positions": v, "indices": f, "normals": None, "uvs": None, "material": 0, "object": 0,
            "emission": [0.0, 0.0, 0.0]}


def upper_sky():
    img = np.zeros((8, 16, 3), np.float32)
    img[:4] = 1.0  # rows of the upper hemisphere (lat-long, +Y up)
    return {"type": "envmap", "image": img, "strength": 1.0, "rotation": 0.0}


def slab_scene(thickness, g, ior, side, roughness=0.4):
    t = (DEEP if math.isinf(thickness) else thickness) * MFP
    y = 50 * MFP if side == "R" else -t - 50 * MFP
    cam = camera((0, y, 0), (0, -t / 2, 0), 8, 8, fov=0.5, up=(0, 0, 1))
    return {"camera": cam, "materials": [subsurface(tc=TC, sc=(1, 1, 1), scale=MFP, g=g, ior=ior, roughness=roughness)],
            "meshes": [box((-HALF * MFP, -t, -HALF * MFP), (HALF * MFP, 0, HALF * MFP))], "lights": [upper_sky()]}


def albedo(g, ior=1.0, roughness=0.0):
    """The single-scattering albedo per channel that the renderer derives from TC
    when the slab's interface has index ior (1: none, or a diffuse one) and
    GGX roughness (0: smooth): the map of docs/theory.md §2 depends on both.
    With roughness 0 it is the smooth slab of the same colour, the exact
    judge of adding-doubling."""
    k = lib.compute_coefficients(transmission_color=TC, scattering_color=(1, 1, 1), scale=MFP, anisotropy=g, ior=ior,
                                 roughness=roughness)
    return np.asarray(k.albedo).ravel()


