"""Scenes built around the meshes in ../shared/assets (for tests and
benchmarks on the development machines only; the meshes are never copied
into the repository). Each function returns a scene dict in the JSON scene
schema (docs/scene.md), or None when the asset is absent.

Units are metres; docs/theory.md §12 (Test assets) lists the scale factors.
"""

from __future__ import annotations

import os
from pathlib import Path

# RTSSS_ASSETS overrides the location (e.g. a copy carried to the GPU machine).
ASSETS = Path(os.environ.get("RTSSS_ASSETS", Path(__file__).resolve().parents[2] / "shared" / "assets"))

SKIN = {"type": "subsurface", "transmission_color": [0.85, 0.55, 0.45], "scattering_color": [1.0, 0.35, 0.2],
        "scale": 0.004, "anisotropy": 0.0, "roughness": 0.45, "ior": 1.4}
JADE = {"type": "subsurface", "transmission_color": [0.55, 0.85, 0.6], "scattering_color": [1.0, 1.0, 1.0],
        "scale": 0.003, "anisotropy": 0.2, "roughness": 0.25, "ior": 1.5}


def _envmap_strength_key() -> str:
    """'strength' since 0.2, 'scale' before (bench/gpu.sh times older builds with these scenes)."""
    import rtsss.scene
    return "strength" if "strength" in getattr(rtsss.scene, "_LIGHTS", {}).get("envmap", {"strength": 0}) else "scale"


ENVMAP_STRENGTH = _envmap_strength_key()


def asset(name: str) -> Path | None:
    p = ASSETS / name
    return p if p.exists() else None


def _lights(backlight_at, env=True):
    lights = [{"type": "sphere", "center": backlight_at, "radius": 0.05, "radiance": [400.0, 380.0, 340.0]},
              {"type": "directional", "direction": [-0.3, -0.5, -1.0], "irradiance": [1.5, 1.5, 1.5]}]
    hdr = asset("venice_sunset_1k.hdr")
    if env and hdr is not None:
        lights.append({"type": "envmap", "file": str(hdr), ENVMAP_STRENGTH: 0.3, "rotation": 0.0})
    else:
        lights.append({"type": "constant", "radiance": [0.1, 0.1, 0.12]})
    return lights


def head_scene(width=512, height=512, spp=16, env=True):
    """The Lee Perry-Smith head, 0.05 m per unit (chin to crown ~22 cm), backlit to show the ears."""
    obj = asset("lps_head.obj")
    if obj is None:
        return None
    return {"camera": {"position": [0.28, 0.04, 0.5], "look_at": [0.0, 0.01, 0.0], "fov": 35},
            "film": {"width": width, "height": height, "spp": spp},
            "integrator": {"type": "rtsss"},
            "materials": {"skin": SKIN},
            "shapes": [{"type": "mesh", "file": str(obj), "material": "skin", "transform": {"scale": 0.05}}],
            "lights": _lights([-0.35, 0.1, -0.35], env)}


def dragon_scene(width=512, height=512, spp=16, env=True):
    """The Stanford dragon (100 k triangles), 0.015 m per unit (~21 cm long), in jade."""
    ply = asset("stanford_dragon_100k.ply")
    if ply is None:
        return None
    return {"camera": {"position": [0.05, 0.12, 0.4], "look_at": [0.0, 0.07, 0.0], "fov": 40},
            "film": {"width": width, "height": height, "spp": spp},
            "integrator": {"type": "rtsss"},
            "materials": {"jade": JADE, "floor": {"type": "diffuse", "color": [0.5, 0.5, 0.5]}},
            "shapes": [{"type": "mesh", "file": str(ply), "material": "jade", "transform": {"scale": 0.015}},
                       {"type": "plane", "center": [0, 0, 0], "size": [2, 2], "material": "floor"}],
            "lights": _lights([0.0, 0.3, -0.4], env)}


def bunny_scene(width=256, height=256, spp=16, watertight=True, env=True):
    """The Stanford bunny: the watertight remesh (0.078 m per unit) or the original scan (metres, not closed)."""
    name = "stanford_bunny_watertight.ply" if watertight else "stanford_bunny.ply"
    ply = asset(name)
    if ply is None:
        return None
    s = 0.078 if watertight else 1.0
    return {"camera": {"position": [0.0, 0.15, 0.45], "look_at": [0.0, 0.08 if not watertight else 0.0, 0.0],
                       "fov": 35},
            "film": {"width": width, "height": height, "spp": spp},
            "integrator": {"type": "rtsss"},
            "materials": {"skin": SKIN},
            "shapes": [{"type": "mesh", "file": str(ply), "material": "skin", "transform": {"scale": s}}],
            "lights": _lights([0.0, 0.2, -0.4], env)}
