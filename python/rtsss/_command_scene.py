"""The scene a command names (rtsss.cli, rtsss.farm): a scene file, a bare mesh framed and lit in a material, or
the bundled default scene; the material --material gives, checked on its own; the film --width/--height set."""

from __future__ import annotations

from pathlib import Path

from ._outputs import CliError

DEFAULT_SCENE_STEM = "default"   # the name outputs of the default scene take


# A bare mesh given as the scene: this material (skin-like, mean free paths of 1 / 0.35 / 0.2 mm: a mesh in
# metres; --material replaces it), framed from +Z and lit by the default rig of files without lights.
MESH_MATERIAL = {"type": "subsurface", "transmission_color": [0.85, 0.55, 0.45], "scattering_color": [1.0, 0.35, 0.2],
                 "scale": 0.001, "roughness": 0.4, "ior": 1.4}


def open_scene(path, material=None):
    """The scene a command names: a scene file (JSON, glTF), a bare mesh (.obj, .ply: framed, lit by the
    default rig, in ``material`` or MESH_MATERIAL), or the bundled default scene for None (a CLI helper, not
    ``rtsss.load_scene``, which takes a scene file only)."""
    if path is None:
        if material is not None:
            raise CliError("--material applies to a bare mesh (.obj, .ply) or a glTF (replacing its materials); the "
                           "default scene names its own materials")
        from .default_scene import default_scene

        return default_scene()
    if not Path(path).is_file():
        raise CliError(f"{path}: no such scene file")
    from .scene import Scene

    kind = Path(path).suffix.lower()
    if material is not None and kind not in (".obj", ".ply", ".gltf", ".glb"):
        raise CliError("--material applies to a bare mesh (.obj, .ply) or a glTF (replacing its materials); a JSON "
                       "scene names its own materials")
    if material is not None:
        material = checked_material(material)
    if kind in (".obj", ".ply"):
        from .scene.schema import DEFAULT_ENVIRONMENT, DEFAULT_SUN
        file = Path(path).resolve()
        scene = Scene.from_dict({"materials": {"material": material or MESH_MATERIAL},
                                 "shapes": [{"type": "mesh", "file": str(file), "material": "material"}],
                                 "lights": [{"type": "constant", "radiance": DEFAULT_ENVIRONMENT},
                                            {"type": "directional", **DEFAULT_SUN}]}, base_dir=file.parent)
        scene.source = str(path)
        scene.input_files.insert(0, file)
        return scene
    return Scene.from_file(path, material)


def checked_material(material: dict) -> dict:
    """--material checked on its own, its errors naming --material, its texture files made absolute against the
    current folder (where they were typed; the scene's folder is the mesh's)."""
    from .scene import Scene, SceneError

    m = {k: {**v, "texture": str(Path(v["texture"]).resolve())} if isinstance(v, dict) and
         isinstance(v.get("texture"), str) else v for k, v in material.items()}
    try:
        Scene()._read_material("--material", dict(m), "--material")
    except SceneError as e:
        raise CliError(str(e)) from None
    return m


def scene_stem(path) -> str:
    """The name outputs are named after: the scene file's stem, or "default"."""
    return DEFAULT_SCENE_STEM if path is None else Path(path).stem


def override_film(scene, width=None, height=None):
    """Replaces the film width and/or height of ``scene`` (None: keep)."""
    if width is not None or height is not None:
        scene.set_film(width or scene.width, height or scene.height, scene.spp)
