"""Small scenes for renderer tests, built directly as core-scene dicts
(docs/core-scene.md), independent of the JSON front end."""

from __future__ import annotations

import numpy as np
import trimesh

from rtsss.rendering import CoreScene, render  # noqa: F401 (CoreScene: used by the tests and bench/)


def sphere_mesh(center=(0, 0, 0), radius=1.0, material=0, obj=0, subdivisions=4):
    s = trimesh.creation.icosphere(subdivisions, radius=radius)
    return {"positions": (s.vertices + np.asarray(center)).astype(np.float32), "indices": s.faces.astype(np.int32),
            "normals": s.vertex_normals.astype(np.float32), "uvs": None, "material": material, "object": obj,
            "emission": [0.0, 0.0, 0.0]}


def quad_mesh(center, half, material, obj, facing_down=False, emission=(0.0, 0.0, 0.0)):
    """Square in a horizontal plane, normal +y (or -y)."""
    cx, cy, cz = center
    p = np.array([[cx - half, cy, cz - half], [cx + half, cy, cz - half], [cx + half, cy, cz + half],
                  [cx - half, cy, cz + half]], np.float32)
    idx = np.array([[0, 2, 1], [0, 3, 2]], np.int32)
    if facing_down:
        idx = idx[:, ::-1].copy()
    return {"positions": p, "indices": idx, "normals": None, "uvs": None, "material": material, "object": obj,
            "emission": list(emission)}


def subsurface(tc=(0.8, 0.5, 0.4), sc=(1.0, 0.5, 0.25), scale=0.3, g=0.0, roughness=0.4, ior=1.4):
    return {"type": "subsurface", "transmission_color": list(tc), "transmission_texture": None,
            "scattering_color": list(sc), "scale": scale, "anisotropy": g, "roughness": roughness, "ior": ior}


def diffuse(color=(0.5, 0.5, 0.5)):
    return {"type": "diffuse", "color": list(color), "texture": None}


def camera(position, look_at, width=32, height=32, fov=40.0, up=(0, 1, 0)):
    return {"position": list(position), "look_at": list(look_at), "up": list(up), "fov": fov, "width": width,
            "height": height}


def run(core, integrator, spp, seed=1, threads=0, **opts):
    return render(CoreScene(core), spp=spp, integrator=integrator, seed=seed, threads=threads, **opts)
