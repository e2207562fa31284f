"""The shadow-edge set-up, shared by tests/test_profile_spread.py and bench/profile_spread.py: how far
the diffusion profile carries light, judged on a flat surface where nothing else differs. A thick slab
(mfp 1 mm) is lit by a directional light at 45 degrees past a thin black wall standing on it, whose
shadow covers the half x < 0; a camera straight above the wall sees the lit half and the shadowed one.
Light that enters the lit half and leaves in the shadow is the profile's spread, so the mean radiance
over the shadowed strip x in [-S, -1] mfp over that of the lit strip [2, S] is a moment of the profile,
the same for every renderer whose profile spreads as the medium does."""

from __future__ import annotations

import numpy as np

from slab_scenes import MFP, box
from render_util import camera, subsurface

S = 40.0        # half width of the window the camera sees, mfp
WIDE = 600.0    # half width of the slab, mfp
DEEP = 600.0    # its depth, mfp
WALL = 400.0    # the wall's height (its shadow reaches 400 mfp), mfp


def edge_scene(tc, g=0.0, ior=1.4, roughness=0.4, px=64):
    """The slab of transmission_color tc (scattering_color 1) and the wall, lit from +x at 45 degrees."""
    slab = box((-WIDE * MFP, -DEEP * MFP, -WIDE * MFP), (WIDE * MFP, 0.0, WIDE * MFP))
    wall = box((0.0, 0.5 * MFP, -WIDE * MFP), (1.0 * MFP, WALL * MFP, WIDE * MFP))
    wall.update(material=1, object=1)
    # Straight down from 4000 mfp: the window [-S, S] fills the image's width.
    h = 4000.0
    fov = float(np.degrees(2 * np.arctan(S / h / 8)))  # vertical; the image is 8 times wider than high
    cam = camera((0.5 * MFP, h * MFP, 0.0), (0.5 * MFP, 0.0, 0.0), px, px // 8, fov=fov, up=(0, 0, 1))
    return {"camera": cam,
            "materials": [subsurface(tc=tc, sc=(1, 1, 1), scale=MFP, g=g, ior=ior, roughness=roughness),
                          {"type": "diffuse", "color": [0.0, 0.0, 0.0]}],
            "meshes": [slab, wall],
            "lights": [{"type": "directional", "direction": [-1.0, -1.0, 0.0], "irradiance": [1.0, 1.0, 1.0]}]}


def strips(img: np.ndarray):
    """(shadowed, lit) mean radiance per channel: the columns 1.5 to S - 1 mfp either side of the wall's
    centre line (which side of the image is x < 0 follows from the camera's frame: the darker one)."""
    w = img.shape[1]
    u = np.abs((np.arange(w) + 0.5) / w * 2 * S - S)  # distance of each column's centre from the wall, mfp
    keep = (u > 1.5) & (u < S - 1)
    left, right = np.arange(w) < w // 2, np.arange(w) >= w // 2
    a, b = img[:, keep & left].reshape(-1, 3).mean(0), img[:, keep & right].reshape(-1, 3).mean(0)
    return (a, b) if a.sum() < b.sum() else (b, a)
