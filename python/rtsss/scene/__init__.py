"""``rtsss.scene``: scene description, validation and the core scene.

A :class:`Scene` is read from a JSON scene file (``Scene.from_file``), a
glTF/GLB file, a plain dict with the same schema (``Scene.from_dict``; numpy
arrays allowed) or built step by step (``add_material``, ``add_mesh``,
``add_light``, ...). Every shape becomes a world-space triangle mesh when it is
added, so what ``to_core()`` hands the native renderer (docs/core-scene.md) is
only a repacking. The file format is documented in docs/scene.md.

Everything is validated on the way in. A problem raises :class:`SceneError`
(a ``ValueError``) with one message that names the JSON path of the field and
the bad value, e.g.::

    film.width = 0 is out of range: expected an integer in [1, 16384]
    shapes[2].material: unknown material 'skn' (known: skin, floor)
    camera: unknown key 'fvo' (did you mean 'fov'?)

Recoverable problems (an open mesh with a subsurface material, which falls
back to a diffuse material) give one ``RuntimeWarning`` each and are kept in
``Scene.warnings``.

Mesh files (OBJ, PLY, glTF/GLB) need trimesh; PNG/JPG textures need Pillow;
EXR/HDR images need ``rtsss.imageio``. All three are imported only when a
scene uses them.

The package is split by what each part knows; every name is importable from
``rtsss.scene`` itself, as when it was one module:

- ``_messages``: SceneError and the wording of every error message;
- ``schema``: the value readers, limits, defaults and the key tables;
- ``geometry``: transforms, mesh clean-up, closure and volume, primitives;
- ``files``: file names, JSON scene files, images and mesh files;
- ``gltf``: glTF/GLB files as scene dicts;
- ``volumes``: the closed-volume rule and the diffuse stand-ins of media that cannot be rendered as media;
- ``scene``: Scene, Mesh, the core dict, ``info()`` and ``load_scene``.
"""

# Names that were public in the single-module rtsss.scene, and the private
# ones that the tests import, re-exported so that no import changes.
from ..rendering import DEFAULT_OPTIONS, INTEGRATORS, check_options  # noqa: F401
from ._messages import SceneError
from .files import (HDR_EXTENSIONS, LDR_EXTENSIONS, MESH_EXTENSIONS, read_json, read_mesh_file,  # noqa: F401
                    read_texture, srgb_to_linear)
from .geometry import _compose, _rotation, closure, icosphere, quad, signed_volume  # noqa: F401
from .gltf import gltf_scene_dict, pack_glb, read_gltf_json  # noqa: F401
from .schema import (_CAMERA, _FILM, _LIGHTS, _MATERIALS, _SHAPES, _TRANSFORM, DEFAULT_ENVIRONMENT,  # noqa: F401
                     DEFAULT_FOV, DEFAULT_SUN, FINITE, LIGHT_TYPES, MATERIAL_TYPES, MAX_PIXELS, MAX_RESOLUTION,
                     MAX_SPP, MAX_SUBDIVISIONS, NONNEGATIVE, NONZERO, POSITIVE, SHAPE_TYPES, UNIT)
from .scene import Mesh, Scene, load_scene

__all__ = ["Scene", "Mesh", "SceneError", "load_scene"]
