"""Writes examples/media.glb: the spheres of examples/presets.json as a glTF whose subsurface materials are
carried by KHR_materials_volume_scatter, _volume, _diffuse_transmission and _ior alone (no extras), the way
another tool would write them (docs/scene.md, "glTF materials").

    python examples/make_media_glb.py        # then: rtsss render examples/media.glb
"""

from pathlib import Path

from rtsss import load_scene
from rtsss.scene.gltf_materials import export_gltf

HERE = Path(__file__).resolve().parent

if __name__ == "__main__":
    scene = load_scene(HERE / "presets.json")
    print(export_gltf(scene, HERE / "media.glb", extras=False))
