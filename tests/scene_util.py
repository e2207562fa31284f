"""Shared helpers of the tests/test_scene_*.py files: a small valid scene and ways to change and load it."""

import re
import warnings

import numpy as np
import pytest

from rtsss import scene as scene_module
from rtsss.scene import Scene

trimesh = pytest.importorskip("trimesh")
Image = pytest.importorskip("PIL.Image")

BOX_POSITIONS = [[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
BOX_INDICES = trimesh.creation.box().faces  # outward winding, same vertex order as BOX_POSITIONS


def base_dict():
    """A small valid scene: a subsurface sphere on a diffuse floor."""
    return {
        "camera": {"position": [0, 1, 5], "look_at": [0, 0, 0]},
        "film": {"width": 64, "height": 48, "spp": 4},
        "integrator": {"type": "rtsss", "max_depth": 4},
        "materials": {
            "skin": {"type": "subsurface", "transmission_color": [0.85, 0.55, 0.45],
                     "scattering_color": [1.0, 0.35, 0.2], "scale": 0.01},
            "floor": {"type": "diffuse", "color": 0.5},
        },
        "shapes": [
            {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "skin", "subdivisions": 2},
            {"type": "plane", "size": [4, 4], "material": "floor"},
        ],
        "lights": [{"type": "directional", "direction": [0, -1, -1], "irradiance": 2.0}],
    }


def load(d, **kw):
    """Scene.from_dict with warnings turned into nothing (they are tested separately)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Scene.from_dict(d, **kw)


def mutated(path_and_value):
    """base_dict() with one change: ("a.b[0].c", value) or a callable."""
    d = base_dict()
    if callable(path_and_value):
        path_and_value(d)
        return d
    path, value = path_and_value
    keys = [int(k) if k.isdigit() else k for k in re.findall(r"[^.\[\]]+", path)]
    target = d
    for k in keys[:-1]:
        target = target[k]
    target[keys[-1]] = value
    return d


def inline_mesh(**kw):
    return {"type": "mesh", "positions": BOX_POSITIONS, "indices": BOX_INDICES.tolist(), "material": "floor", **kw}


def write_glb(path, gltf_edit=None, meshes=None):
    """A .glb written by trimesh, its JSON chunk optionally edited."""
    sc = trimesh.Scene()
    for name, mesh, matrix in meshes or []:
        sc.add_geometry(mesh, node_name=name, geom_name=name, transform=matrix)
    path.write_bytes(sc.export(file_type="glb"))
    if gltf_edit is not None:   # trimesh does not write material extras: edit the JSON chunk
        gltf, binary = scene_module.read_gltf_json(path)
        gltf_edit(gltf)
        path.write_bytes(scene_module.pack_glb(gltf, binary))
    return path


def write_png(path, rgb8):
    Image.fromarray(np.asarray(rgb8, dtype=np.uint8)).save(path)

