"""Scenes of the ground-truth study (bench/study.py) and of its regression
tests, as core-scene dicts (docs/core-scene.md) built directly.

Medium: grey, transmission_color 0.8 (single-scattering albedo 0.991),
isotropic, mean free path MFP = 1 mm (scene units are metres), so a
thickness in mean free paths is the thickness in millimetres.
"""

from __future__ import annotations

import numpy as np

MFP = 1e-3
MEDIUM = {"type": "subsurface", "transmission_color": [0.8, 0.8, 0.8], "transmission_texture": None,
          "scattering_color": [1.0, 1.0, 1.0], "scale": MFP, "anisotropy": 0.0, "roughness": 0.4, "ior": 1.4}

# The integrator configurations compared (all with the specular layer off, so
# that only subsurface transport differs). The study measures the seed's
# estimators, with the half-space profile everywhere (thin_slab off); the
# thin-slab correction (docs/theory.md §7.2) is its own variant.
COMMON = dict(specular=False, max_depth=2, thin_slab=False)
VARIANTS = {
    # The diffusion estimator of rtsss alone (near-side probe hits, as inside rtsss).
    "diffusion": dict(transmission=False, single_scattering=False, far_side_hits="skip"),
    "diffusion+transmission": dict(single_scattering=False),
    "rtsss": dict(),
    "rtsss+thin_slab": dict(thin_slab=True),
    # pbrt-style: the profile with every probe hit, far side included, and nothing else.
    "diffusion (all hits)": dict(transmission=False, single_scattering=False, far_side_hits="keep"),
    "rtsss (all hits)": dict(far_side_hits="keep"),
    "rtxcr": dict(rtxcr=True),
    "rtsss+ss_uniform": dict(rtxcr_ss_uniform=True),
    "rtsss+probe_axis": dict(rtxcr_probe_axis=True, probe_kernel="normal"),
    "rtsss+first_hit": dict(rtxcr_first_hit=True),
    "rtsss+center_light": dict(rtxcr_center_light=True),
}


def box(size, center=(0.0, 0.0, 0.0), material=0, obj=0):
    """Closed, outward-wound box with per-face normals (flat)."""
    sx, sy, sz = (s / 2 for s in size)
    c = np.asarray(center, np.float64)
    faces = []  # (normal, u, v)
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3); n[axis] = sign
            u = np.zeros(3); u[(axis + 1) % 3] = 1.0
            v = np.cross(n, u)
            faces.append((n, u, v))
    half = np.array([sx, sy, sz])
    pos, nrm, idx = [], [], []
    for n, u, v in faces:
        base = len(pos)
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append(c + half * (n + a * u + b * v))
            nrm.append(n)
        idx += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return {"positions": np.array(pos, np.float32), "indices": np.array(idx, np.int32),
            "normals": np.array(nrm, np.float32), "uvs": None, "material": material, "object": obj,
            "emission": [0.0, 0.0, 0.0]}


def slab_scene(thickness_mfp: float, backlit: bool, pixels: int = 24, lateral_mfp: float = 60.0):
    """A slab of the given thickness (in mean free paths), 60 mfp wide, seen
    head-on through a narrow field of view covering its central 4 x 4 mfp;
    lit by a directional light from behind (backlit) or from the front."""
    T = thickness_mfp * MFP
    W = lateral_mfp * MFP
    d = 0.5
    fov = float(np.degrees(2 * np.arctan(2 * MFP / d)))
    direction = [0.25, 0.0, 1.0] if backlit else [0.25, 0.0, -1.0]
    return {"camera": {"position": [0.0, 0.0, T / 2 + d], "look_at": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0],
                       "fov": fov, "width": pixels, "height": pixels},
            "materials": [MEDIUM],
            "meshes": [box((W, W, T))],
            "lights": [{"type": "directional", "direction": direction, "irradiance": [1.0, 1.0, 1.0]}]}


def sphere_scene(radius_mfp: float = 20.0, pixels: int = 32):
    """A thick sphere, front-lit from the camera's side."""
    import trimesh
    R = radius_mfp * MFP
    s = trimesh.creation.icosphere(5, radius=R)
    mesh = {"positions": s.vertices.astype(np.float32), "indices": s.faces.astype(np.int32),
            "normals": s.vertex_normals.astype(np.float32), "uvs": None, "material": 0, "object": 0,
            "emission": [0.0, 0.0, 0.0]}
    return {"camera": {"position": [0.0, 0.0, 4 * R], "look_at": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0],
                       "fov": 20.0, "width": pixels, "height": pixels},
            "materials": [MEDIUM], "meshes": [mesh],
            "lights": [{"type": "directional", "direction": [-0.3, -0.3, -1.0], "irradiance": [1.0, 1.0, 1.0]}]}


def shell_scene(mfp_scale: float, pixels: int = 48):
    """The default scene's ear-like shell (1-6 mm thick) alone, backlit as in
    the default scene, with the medium's mean free path = mfp_scale metres."""
    from rtsss.default_scene import default_scene_dict
    from rtsss.scene import Scene

    d = default_scene_dict()
    d["shapes"] = [s for s in d["shapes"] if s.get("material") == d["shapes"][0].get("material")][:1]
    d["film"].update(width=pixels, height=pixels)
    core = Scene.from_dict(d).to_core()
    m = dict(MEDIUM, scale=mfp_scale)
    core["materials"] = [m]
    for mesh in core["meshes"]:
        mesh["material"] = 0
    return core


class _Scene:
    def __init__(self, core):
        self.core, self.spp, self.integrator_options = core, 1, {}

    def to_core(self):
        return self.core


def render_variant(core, variant: str, spp: int, seed: int = 1, threads: int = 0, **extra):
    from rtsss import render
    if variant == "randomwalk":
        walk = {k: v for k, v in COMMON.items() if k != "thin_slab"}  # (an rtsss option)
        return render(_Scene(core), spp=spp, integrator="randomwalk", seed=seed, threads=threads,
                      **dict(walk, **extra))
    return render(_Scene(core), spp=spp, integrator="rtsss", seed=seed, threads=threads,
                  **dict(COMMON, **VARIANTS[variant], **extra))


def patch_mean(img):
    """Mean radiance of the image and its standard error over pixels (grey medium: channels averaged)."""
    x = img.mean(axis=2).ravel()
    return float(x.mean()), float(x.std(ddof=1) / np.sqrt(x.size))
