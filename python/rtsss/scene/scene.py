"""The :class:`Scene` (and its :class:`Mesh`), its conversion to the core
scene dict of docs/core-scene.md, its ``info()`` summary and
:func:`load_scene`.

Rule: the state of a scene and what is done with validated values (the
closed-volume rule, fallbacks, warnings, output) belongs here; how a value
is checked (schema.py), read from a file (files.py, gltf.py) or turned into
triangles (geometry.py) does not.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from .. import lib
from ..options import DEFAULT_OPTIONS, INTEGRATORS, KNOWN_KEYS, MAX_COORDINATE, check_options, resolve_aliases
from ._messages import SceneError, _error, _invalid, _join, _unknown_name
from .files import (_check_image, _import_trimesh, _reason, _require_file, _resolve, read_json, read_mesh_file,
                    read_texture)
from .geometry import (_Geometry, _check_indices, _check_unit_normals, _check_world, _compact, _drop_degenerate,
                       _transform_geometry, float32_zero, icosphere, quad, unit_rows)
from .gltf import gltf_scene_dict
from .volumes import VolumeChecks
from .schema import (_check_envmap_peak, _check_mean_free_path, _renamed_envmap_key, _CAMERA, _FILM, _LIGHTS,
                     _MATERIALS, _SHAPES, _TOP, DEFAULT_FOV, MAX_PIXELS, UNIT, _check_keys, _check_subsurface_keys,
                     _check_range, _choice, _expect_list, _expect_object, _Range, _read_object, _read_typed,
                     _TextureRef)


# =================================================================== the scene
@dataclass(eq=False)
class Mesh:
    """One shape of a Scene as a world-space triangle mesh (float32 / int32),
    validated: indices in range, unit normals, no degenerate triangles."""
    label: str                            # "shapes[2]" or "shapes[2] (bunny.ply)", for messages
    positions: np.ndarray                 # float32 (N, 3)
    indices: np.ndarray                   # int32 (M, 3)
    normals: np.ndarray | None            # float32 (N, 3), unit
    uvs: np.ndarray | None                # float32 (N, 2)
    material: str                         # key into Scene.materials
    emission: tuple = (0.0, 0.0, 0.0)     # radiance; all zero = not a light
    object: str | None = None             # object group name (shapes sharing it share an object id)
    kind: str = "mesh"                    # what it was made from: mesh, mesh file, sphere, plane
    dropped: int = 0                      # degenerate triangles dropped
    two_sided: bool = False               # an emitter that emits from both faces (else the front, by winding)

    @property
    def num_triangles(self) -> int:
        """Triangle count."""
        return len(self.indices)

    @property
    def num_vertices(self) -> int:
        """Vertex count."""
        return len(self.positions)

    @property
    def is_emissive(self) -> bool:
        """True if the mesh emits light."""
        return any(c > 0 for c in self.emission)


def _f32(v) -> np.ndarray:
    """float32, C-contiguous."""
    return np.ascontiguousarray(v, dtype=np.float32)


def _tuple(a) -> tuple:
    """A vector as a tuple of Python floats."""
    return tuple(float(x) for x in a)


class Scene(VolumeChecks):
    """A validated scene: camera, film, integrator settings, materials,
    world-space triangle meshes and lights.

    Build one with :meth:`from_file` (JSON scene or glTF/GLB), :meth:`from_dict`
    or the builder methods; render it with ``rtsss.render(scene)``,
    which calls :meth:`to_core`. Relative file names resolve against
    ``base_dir`` (the scene file's folder)."""

    def __init__(self, base_dir: str | os.PathLike = "."):
        self.base_dir = Path(base_dir)
        self.source: str | None = None          # the file it was read from
        self.camera: dict | None = None         # None: frame the bounds when rendering
        self.width, self.height, self.spp = 512, 512, 16
        self.integrator_options: dict = {"type": "rtsss"}
        self.materials: dict[str, dict] = {}
        self.shapes: list[Mesh] = []
        self.lights: list[dict] = []
        self.warnings: list[str] = []
        self.input_files: list[Path] = []       # every file it was read from (outputs must not overwrite them)
        self._textures: dict[Path, np.ndarray] = {}
        self._checked: set[tuple] = set()         # object groups checked by check_volumes
        self._framed_fov: float | None = None     # the fov of a camera frame() placed (refitted by set_film)

    # ------------------------------------------------------------ loading
    @classmethod
    def from_file(cls, path: str | os.PathLike, material: dict | None = None) -> "Scene":
        """Reads a JSON scene (.json) or a glTF scene (.gltf/.glb); for a glTF, ``material`` (a material
        dict, e.g. ``{"type": "subsurface", "preset": "skin1"}``, or a preset's name) replaces every material of the
        file."""
        file = Path(path)
        ext = file.suffix.lower()
        if isinstance(material, str):   # a preset's name, as the CLI's --material takes it
            material = {"type": "subsurface", "preset": material}
        if material is not None and not isinstance(material, Mapping):
            _invalid("material", material, "a material dict or a preset name", wrong_type=True)
        if ext in (".gltf", ".glb"):
            return cls._from_gltf(file, material)
        if material is not None:
            _error(str(path), "material= replaces the materials of a glTF file; a JSON scene names its own")
        if ext != ".json":
            _invalid(str(path), file.name, "a .json, .gltf or .glb scene file", wrong_type=True)
        scene = cls.from_dict(read_json(file), base_dir=file.resolve().parent)
        scene.source = str(path)
        scene.input_files.insert(0, file.resolve())
        return scene

    @classmethod
    def _from_gltf(cls, file: Path, material: dict | None = None) -> "Scene":
        """Scene.from_file for .gltf/.glb (see gltf_scene_dict)."""
        _require_file(file, str(file), (".gltf", ".glb"), "glTF file")
        _import_trimesh(str(file), file)
        try:
            with warnings.catch_warnings(record=True) as caught:   # kept in scene.warnings too
                warnings.simplefilter("always")
                named = []   # the buffers and images its URIs name: inputs too
                d = gltf_scene_dict(file, material, named)
        except SceneError:
            raise
        except Exception as e:  # noqa: BLE001 - malformed glTF of any kind
            _error(str(file), f"cannot read glTF: {_reason(e)}")
        try:
            scene = cls.from_dict(d, base_dir=file.resolve().parent)
        except SceneError as e:
            raise SceneError(f"{file}: {e}", e.path) from None
        scene.source = str(file)
        scene.input_files[:0] = [file.resolve(), *dict.fromkeys(named)]
        for w in caught:
            scene._warn(str(w.message))
        return scene

    @classmethod
    def from_dict(cls, d: Mapping, base_dir: str | os.PathLike = ".") -> "Scene":
        """Reads a scene dict (the JSON schema of docs/scene.md; numpy arrays
        may stand for lists). Raises SceneError on any problem; recoverable
        ones are RuntimeWarnings, also listed in ``scene.warnings``."""
        d = _expect_object(d, "")
        _check_keys(d, "", _TOP)
        if "shapes" not in d:
            _error("", "missing required key 'shapes'")
        section = (lambda key, default: default if d.get(key) is None else d[key])
        scene = cls(base_dir)
        film = _read_object(section("film", {}), "film", _FILM)
        scene.set_film(film["width"], film["height"], film["spp"])
        scene._read_integrator(section("integrator", {}), "integrator")
        for name, m in _expect_object(section("materials", {}), "materials").items():
            scene._read_material(name, m, _join("materials", str(name)))
        shapes = _expect_list(d["shapes"], "shapes")
        if not shapes:
            _error("shapes", "expected at least one shape")
        for i, s in enumerate(shapes):
            scene._read_shape(s, f"shapes[{i}]", check_volume=False)
        scene.check_volumes()
        for i, light in enumerate(_expect_list(section("lights", []), "lights")):
            scene._read_light(light, f"lights[{i}]")
        if d.get("camera") is not None:
            scene._read_camera(d["camera"], "camera")
        else:
            scene.frame()
        if not scene.lights and not any(s.is_emissive for s in scene.shapes):
            scene._warn("lights: the scene has no lights and no emissive shapes; the image will be black")
        return scene

    # ------------------------------------------------------------ builder API
    def set_camera(self, position, look_at, up=(0.0, 1.0, 0.0), fov: float = DEFAULT_FOV):
        """Pinhole camera at `position` looking at `look_at`; `fov` is the
        vertical field of view in degrees."""
        self._read_camera({"position": position, "look_at": look_at, "up": up, "fov": fov}, "camera")

    def set_film(self, width: int = 512, height: int = 512, spp: int = 16):
        """Image size in pixels and samples per pixel."""
        film = _read_object({"width": width, "height": height, "spp": spp}, "film", _FILM)
        if film["width"] * film["height"] > MAX_PIXELS:
            _error("film", f"width x height = {film['width']} x {film['height']} = "
                           f"{film['width'] * film['height']} pixels is an absurd resolution: "
                           f"expected at most 2^27 = {MAX_PIXELS} pixels")
        refit = self._framed_fov is not None and (film["width"], film["height"]) != (self.width, self.height)
        self.width, self.height, self.spp = film["width"], film["height"], film["spp"]
        if refit:   # a camera that frame() placed fits the bounds to the new aspect too (a portrait film crops)
            self.frame(self._framed_fov)

    def set_integrator(self, type: str = "rtsss", **options):
        """Integrator ("rtsss", "randomwalk" or "path") and its options
        (keys of ``rtsss.options.DEFAULT_OPTIONS``)."""
        self._read_integrator({"type": type, **options}, "integrator")

    def add_material(self, name: str, type: str, **params) -> str:
        """Defines material `name` of `type` (subsurface, diffuse, conductor,
        plastic) with the parameters of docs/scene.md; returns the name."""
        self._read_material(name, {"type": type, **params}, _join("materials", str(name)))
        return name

    def add_mesh(self, positions, indices, material: str, normals=None, uvs=None, emission=None, transform=None,
                 object: str | None = None, two_sided: bool = False) -> Mesh:
        """Adds a triangle mesh from arrays (N x 3 positions, M x 3 indices,
        optional N x 3 normals and N x 2 uvs); `transform` is a transform dict
        or a 4x4 matrix. Returns the world-space Mesh."""
        return self.add_shape("mesh", positions=positions, indices=indices, material=material, normals=normals,
                              uvs=uvs, emission=emission, transform=transform, object=object, two_sided=two_sided)

    def add_shape(self, type: str, **params) -> Mesh:
        """Adds a shape of `type` (mesh, sphere, plane) with the keys of
        docs/scene.md, e.g. ``add_shape("sphere", radius=0.5, material="skin")``."""
        if isinstance(params.get("transform"), (np.ndarray, list, tuple)):
            params["transform"] = {"matrix": params["transform"]}
        return self._read_shape({"type": type, **params}, f"shapes[{len(self.shapes)}]")

    def add_light(self, type: str, **params) -> dict:
        """Adds a light of `type` (directional, point, spot, sphere, constant,
        envmap) with the keys of docs/scene.md; returns its core dict."""
        return self._read_light({"type": type, **params}, f"lights[{len(self.lights)}]")

    def frame(self, fov: float = DEFAULT_FOV) -> dict:
        """Points the camera at the centre of the bounds from +Z, far enough
        for the bounding sphere to fit the field of view; returns the camera."""
        lo, hi = self.bounds()
        centre, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2
        half = math.radians(fov) / 2
        if self.width < self.height:    # portrait: the horizontal field of view is the narrow one
            half = math.atan(math.tan(half) * self.width / self.height)
        distance = radius / math.sin(half)
        position = centre + (0, 0, distance)
        if not np.all(np.abs(position) <= MAX_COORDINATE):
            _error("camera", f"the scene gives no camera, and one framing its shapes would stand at z = {position[2]:g} "
                             f"m, beyond the world bound +-{MAX_COORDINATE:g} m: give a camera (docs/scene.md, Limits)")
        self.set_camera(position, centre, (0, 1, 0), fov)
        self._framed_fov = fov
        return self.camera

    # ------------------------------------------------------------ readers
    def _warn(self, message: str):
        """Records a warning and issues it as a RuntimeWarning."""
        self.warnings.append(message)
        warnings.warn(message, RuntimeWarning, stacklevel=4)

    def _read_camera(self, value, path: str):
        """Validates and sets the camera (path: its JSON path)."""
        cam = _read_object(value, path, _CAMERA)
        # As the renderer reads them (float32): a look_at 1e-12 from the position is the position there.
        view = cam["look_at"].astype(np.float32).astype(np.float64) - cam["position"].astype(np.float32)
        if not np.any(view):
            f32 = " (in float32, as the renderer reads it)" if np.any(cam["look_at"] != cam["position"]) else ""
            _invalid(_join(path, "look_at"), value["look_at"], f"a point different from {path}.position{f32}")
        if float32_zero(cam["up"]):
            _invalid(_join(path, "up"), value.get("up", cam["up"]), "a non-zero direction (in float32, as the "
                     "renderer reads it)")
        up = unit_rows(cam["up"])
        if np.linalg.norm(np.cross(up, unit_rows(view))) < 1e-6:
            _invalid(_join(path, "up"), value.get("up", cam["up"]),
                     "a direction not parallel to the view direction (look_at - position)")
        self.camera = {"position": _tuple(cam["position"]), "look_at": _tuple(cam["look_at"]), "up": _tuple(up),
                       "fov": cam["fov"]}
        self._framed_fov = None   # a given camera stays where it is when the film changes

    def _read_integrator(self, value, path: str):
        """Validates and sets the integrator type and options (rtsss.options.check_options)."""
        value = _expect_object(value, path)
        _check_keys(value, path, ("type", *KNOWN_KEYS))
        kind = _choice(INTEGRATORS)("rtsss" if value.get("type") is None else value["type"], _join(path, "type"))
        options = {k: v for k, v in value.items() if k != "type" and v is not None}   # null: the default
        try:
            options = resolve_aliases(options)
            check_options(kind, 1, 0, 0, options)
        except ValueError as e:   # "<option> = <value> ..." or a remark on a combination of options
            key = str(e).split(" ", 1)[0]
            if key in DEFAULT_OPTIONS:
                raise SceneError(f"{path}.{e}", _join(path, key)) from None
            _error(path, str(e))
        self.integrator_options = {"type": kind, **options}

    def _read_material(self, name, value, path: str):
        """Validates and adds material `name`; subsurface parameters via lib.validate_material."""
        if not isinstance(name, str) or not name:
            _invalid(path, name, "a non-empty string as material name", wrong_type=True)
        if name in self.materials:
            _error(path, "a material of this name is already defined")
        if isinstance(value, dict) and (value.get("type") == "subsurface" or
                                        (value.get("type") is None and value.get("preset") is not None)):
            _check_subsurface_keys(value, path)   # (a preset's material is subsurface)
        if isinstance(value, dict) and ("preset" in value or "units" in value):
            from ..presets import resolve
            try:
                value = resolve(value, path)
            except ValueError as e:
                raise SceneError(str(e), str(e).split(" ", 1)[0].rstrip(":")) from None
        m = _read_typed(value, path, _MATERIALS)
        if m["type"] == "subsurface":
            m["transmission_color"], m["transmission_texture"] = self._colour(
                m["transmission_color"], _join(path, "transmission_color"), UNIT)
            try:
                lib.validate_material(m["transmission_color"], m["scattering_color"], m["scale"], m["anisotropy"])
            except ValueError as e:
                field = str(e).split(" ", 1)[0]
                raise SceneError(f"{path}.{e}", f"{path}.{field}") from None
            _check_mean_free_path(m, path)
        elif m["type"] == "diffuse":
            m["color"], m["texture"] = self._colour(m["color"], _join(path, "color"), UNIT)
        self.materials[name] = m

    def _colour(self, value, path: str, rng: _Range) -> tuple:
        """(colour, texture or None) of a colour-or-texture field; the colour
        of a texture is its mean (used where a mesh has no UVs)."""
        if not isinstance(value, _TextureRef):
            return value, None
        if isinstance(value.source, np.ndarray):
            image = _check_image(value.path, value.source, rng)
        else:
            file = _resolve(self.base_dir, value.source, value.path)
            self.input_files.append(file)
            if file not in self._textures:
                self._textures[file] = read_texture(file, value.path)
            image = self._textures[file]
            _check_range(value.path, image, rng)
        return tuple(float(c) for c in image.reshape(-1, 3).mean(axis=0)), image

    def _read_shape(self, value, path: str, check_volume: bool = True) -> Mesh:
        """Validates a shape dict and adds it as a world-space Mesh."""
        s = _read_typed(value, path, _SHAPES)
        if s["material"] not in self.materials:
            _unknown_name(_join(path, "material"), "material", s["material"], list(self.materials), suggest=False)
        if s["two_sided"] and not any(c > 0 for c in s["emission"]):
            _error(_join(path, "two_sided"), "applies to emitters only: give the shape an emission (every face "
                                             "is shaded from both sides already)")
        name = Path(s["file"]).name if s.get("file") else s["object"]
        label = f"{path} ({name})" if name else path
        geometry, kind = self._shape_geometry(s, path, label)
        positions, normals, indices = geometry.positions, geometry.normals, geometry.indices
        if s["transform"] is not None:
            positions, normals, indices = _transform_geometry(s["transform"], positions, normals, indices)
        _check_world(label, positions)
        kept = _drop_degenerate(positions, indices)
        if len(kept) == 0:
            degenerate = {0: "", 1: " (its one triangle is degenerate)"}.get(
                len(indices), f" (all {len(indices)} are degenerate)")
            _error(label, "the mesh has no triangles" + degenerate)
        positions, normals, uvs, kept = _compact(positions, normals, geometry.uvs, kept)
        mesh = Mesh(label, _f32(positions), np.ascontiguousarray(kept, dtype=np.int32),
                    None if normals is None else _f32(normals), None if uvs is None else _f32(uvs),
                    s["material"], s["emission"], s["object"], kind, len(indices) - len(kept), s["two_sided"])
        self.shapes.append(mesh)
        if check_volume and mesh.object is None:   # its own object: complete already
            self.check_volumes()
        return mesh

    def _shape_geometry(self, s: dict, path: str, label: str) -> tuple[_Geometry, str]:
        """(object-space geometry, kind) of a shape dict."""
        if s["type"] == "sphere":
            p, i, n, uv = icosphere(s["subdivisions"])
            return _Geometry(p * s["radius"] + s["center"], i, n, uv), "sphere"
        if s["type"] == "plane":
            p, i, n, uv = quad(s["size"])
            return _Geometry(p + s["center"], i, n, uv), "plane"
        inline = [k for k in ("positions", "indices", "normals", "uvs") if s[k] is not None]
        if s["file"] is not None:
            if inline:
                _error(path, f"give either 'file' or inline arrays, not both (found 'file' and {inline[0]!r})")
            file = _resolve(self.base_dir, s["file"], _join(path, "file"))
            self.input_files.append(file)
            return self._usable(read_mesh_file(file, _join(path, "file"), self.input_files), label), "mesh file"
        for key in ("positions", "indices"):
            if s[key] is None:
                _error(path, f"missing required key {key!r} (a mesh needs 'file', or 'positions' and 'indices')")
        return self._inline_geometry(s, path), "mesh"

    def _usable(self, g: _Geometry, label: str) -> _Geometry:
        """A mesh file's normals and UVs, dropped (with a warning) if any is
        zero or not finite: a broken attribute should not stop a render."""
        if g.normals is not None and not np.all(np.isfinite(g.normals) & np.any(g.normals != 0, axis=1)[:, None]):
            self._warn(f"{label}: the file has zero or non-finite vertex normals; ignoring its normals")
            g = g._replace(normals=None)
        if g.uvs is not None and not np.all(np.isfinite(g.uvs)):
            self._warn(f"{label}: the file has non-finite texture coordinates; ignoring its UVs")
            g = g._replace(uvs=None)
        if g.normals is not None:
            g = g._replace(normals=unit_rows(g.normals))
        return g

    @staticmethod
    def _inline_geometry(s: dict, path: str) -> _Geometry:
        """The geometry of an inline mesh: indices in range, one normal and UV per vertex."""
        n = len(s["positions"])
        _check_indices(_join(path, "indices"), s["indices"], n)
        for key in ("normals", "uvs"):
            if s[key] is not None and len(s[key]) != n:
                _invalid(_join(path, key), s[key], f"{n} rows, one per vertex", wrong_type=True)
        normals = None if s["normals"] is None else _check_unit_normals(_join(path, "normals"), s["normals"])
        return _Geometry(s["positions"], s["indices"], normals, s["uvs"])

    def _read_light(self, value, path: str) -> dict:
        """Validates a light dict and adds it in core form."""
        value = _renamed_envmap_key(value, path)
        light = _read_typed(value, path, _LIGHTS)
        kind = light["type"]
        if kind == "directional":
            if float32_zero(light["direction"]):
                _invalid(_join(path, "direction"), value.get("direction"), "a non-zero direction (in float32, as "
                         "the renderer reads it)")
            light["direction"] = unit_rows(light["direction"])
        elif kind == "spot":
            self._spot_direction(light, value, path)
        elif kind == "envmap":
            self._envmap_image(light, path)
            light["rotation"] = math.fmod(light["rotation"], 360.0)   # 1.7e38 degrees made NaN directions
        light = {k: _tuple(v) if isinstance(v, np.ndarray) and v.ndim == 1 else v
                 for k, v in light.items() if v is not None}
        self.lights.append(light)
        return light

    @staticmethod
    def _spot_direction(light: dict, written: Mapping, path: str):
        """A spot light's unit axis from `direction` or `look_at` (`written`: the dict as given)."""
        if (light["look_at"] is None) == (light["direction"] is None):
            _error(path, "a spot light needs exactly one of 'look_at' and 'direction'")
        direction = light["direction"]
        if light["look_at"] is not None:
            direction = light.pop("look_at").astype(np.float32).astype(np.float64) - light["position"].astype(np.float32)
            if not np.any(direction):
                _invalid(_join(path, "look_at"), written["look_at"], f"a point different from {path}.position")
        elif float32_zero(direction):
            _invalid(_join(path, "direction"), written.get("direction"), "a non-zero direction (in float32, as "
                     "the renderer reads it)")
        light["direction"] = unit_rows(direction)
        if light["falloff_angle"] > light["cone_angle"]:
            _invalid(_join(path, "falloff_angle"), written["falloff_angle"],
                     _Range(0, light["cone_angle"]).text() + " (at most cone_angle)")

    def _envmap_image(self, light: dict, path: str):
        """An envmap light's image, from `file` or `image`."""
        if (light["file"] is None) == (light["image"] is None):
            _error(path, "an envmap light needs exactly one of 'file' and 'image'")
        if light["file"] is not None:
            file = _resolve(self.base_dir, light["file"], _join(path, "file"))
            self.input_files.append(file)
            light["image"] = read_texture(file, _join(path, "file"))
            light["file"] = str(file)
        else:
            light["image"] = _check_image(_join(path, "image"), light["image"])
        _check_envmap_peak(light["image"], light["strength"], path)

    # ------------------------------------------------------------ output
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) corners of all shapes, world space, float64."""
        if not self.shapes:
            _error("shapes", "the scene has no shapes")
        lo = np.min([s.positions.min(axis=0) for s in self.shapes], axis=0).astype(np.float64)
        hi = np.max([s.positions.max(axis=0) for s in self.shapes], axis=0).astype(np.float64)
        return lo, hi

    def object_ids(self) -> list[int]:
        """Object id of each shape: shapes with the same "object" name share
        one, every other shape has its own (ids in order of appearance)."""
        ids, named, count = [], {}, 0
        for s in self.shapes:
            if s.object is not None and s.object in named:
                ids.append(named[s.object])
                continue
            if s.object is not None:
                named[s.object] = count
            ids.append(count)
            count += 1
        return ids

    def to_core(self) -> dict:
        """The core scene of docs/core-scene.md: numpy float32 vectors and
        arrays, int32 indices, material indices, object ids, lights. The
        arrays are the scene's own (not copies); the core copies them."""
        if not self.shapes:
            _error("shapes", "expected at least one shape")
        self.check_volumes()
        camera = self.camera or self.frame()
        material_ids = {name: i for i, name in enumerate(self.materials)}
        return {
            "camera": {"position": _f32(camera["position"]), "look_at": _f32(camera["look_at"]),
                       "up": _f32(camera["up"]), "fov": float(camera["fov"]), "width": int(self.width),
                       "height": int(self.height)},
            "materials": [_core_material(m) for m in self.materials.values()],
            "meshes": [{"positions": s.positions, "indices": s.indices, "normals": s.normals, "uvs": s.uvs,
                        "material": material_ids[s.material], "object": oid, "emission": _f32(s.emission),
                        "two_sided": bool(s.two_sided)}
                       for s, oid in zip(self.shapes, self.object_ids())],
            "lights": [_core_light(light) for light in self.lights],
        }

    def info(self) -> str:
        """A human-readable summary (for ``rtsss info SCENE``): triangles and
        vertices per shape, lights by type, materials and their shapes,
        bounds, camera, film, integrator and warnings."""
        self.check_volumes()
        from .info import info_lines
        return "\n".join(info_lines(self))

    def __repr__(self) -> str:
        tris = sum(s.num_triangles for s in self.shapes)
        return (f"<Scene {self.source or ''}{' ' if self.source else ''}{len(self.shapes)} shapes, {tris} triangles, "
                f"{len(self.lights)} lights, {self.width}x{self.height} @ {self.spp} spp>")


# =================================================================== core dicts
_CORE_MATERIAL_KEYS = {
    "subsurface": ("transmission_color", "transmission_texture", "scattering_color", "scale", "anisotropy",
                   "roughness", "ior"),
    "diffuse": ("color", "texture"),
    "conductor": ("color", "roughness"),
    "plastic": ("color", "roughness", "ior"),
    "dielectric": ("ior", "roughness", "attenuation_color", "attenuation_distance"),
}
_CORE_LIGHT_KEYS = {
    "directional": ("direction", "irradiance"),
    "point": ("position", "intensity"),
    "spot": ("position", "direction", "intensity", "cone_angle", "falloff_angle"),
    "sphere": ("center", "radius", "radiance"),
    "constant": ("radiance",),
    "envmap": ("image", "strength", "rotation"),
}


def _core_value(v):
    """A stored value in core form: tuples -> float32 arrays, numbers -> float."""
    if isinstance(v, tuple):
        return _f32(v)
    if isinstance(v, np.ndarray):
        return v
    return None if v is None else float(v)


def _core_material(m: dict) -> dict:
    """A material with exactly the core keys of its type."""
    return {"type": m["type"], **{k: _core_value(m[k]) for k in _CORE_MATERIAL_KEYS[m["type"]]}}


def _core_light(light: dict) -> dict:
    """A light with exactly the core keys of its type."""
    return {"type": light["type"], **{k: _core_value(light[k]) for k in _CORE_LIGHT_KEYS[light["type"]]}}


def load_scene(path: str | os.PathLike) -> Scene:
    """Reads a scene file (JSON, glTF or GLB); same as ``Scene.from_file``."""
    return Scene.from_file(path)
