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
"""

from __future__ import annotations

import copy
import difflib
import io
import json
import math
import os
import re
import struct
import warnings
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, NamedTuple, Sequence

import numpy as np

from . import lib
from .rendering import DEFAULT_OPTIONS, INTEGRATORS, check_options

__all__ = ["Scene", "Mesh", "SceneError", "load_scene"]

MAX_RESOLUTION = 16384          # pixels per side
MAX_PIXELS = 2 ** 27            # width * height
MAX_SPP = 1_000_000
MAX_SUBDIVISIONS = 8            # icosphere: 20 * 4^8 = 1.3M triangles
MESH_EXTENSIONS = (".obj", ".ply", ".gltf", ".glb")
LDR_EXTENSIONS = (".png", ".jpg", ".jpeg")
HDR_EXTENSIONS = (".exr", ".hdr")

# Lighting and framing for scenes that bring none (glTF files; JSON without "camera").
DEFAULT_FOV = 40.0
DEFAULT_ENVIRONMENT = 0.5                                        # constant radiance
DEFAULT_SUN = {"direction": (-1.0, -1.0, -1.0), "irradiance": 2.0}  # travels down, left and away from +Z


class SceneError(ValueError):
    """An invalid scene. ``str(err)`` is one message naming the field's JSON
    path and the bad value; ``err.path`` holds the path alone."""

    def __init__(self, message: str, path: str = ""):
        super().__init__(message)
        self.path = path


# =================================================================== messages
def _show(v) -> str:
    """Short, JSON-flavoured text for a value in an error message."""
    if isinstance(v, np.ndarray):
        return _show(v.tolist()) if v.ndim <= 1 and v.size <= 4 else f"array of shape {v.shape}"
    if v is None:
        return "null"
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, np.float32):
        return np.format_float_positional(v, trim="-") if np.isfinite(v) else str(float(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))       # as written: 512.0 stays 512.0, so a type error is visible
    if isinstance(v, str):
        return repr(v)
    if isinstance(v, Mapping):
        return "{...}"
    if isinstance(v, (list, tuple)):
        items = [_show(x) for x in v[:4]] + (["..."] if len(v) > 4 else [])
        return "[" + ", ".join(items) + "]"
    return f"<{type(v).__name__}>"


def _join(path: str, key) -> str:
    """``path.key`` (or ``path["odd key"]`` for keys that are not identifiers)."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    if not key.isidentifier():
        return f"{path}[{json.dumps(key)}]"
    return f"{path}.{key}" if path else key


def _error(path: str, message: str):
    """Raises SceneError ``'<path>: <message>'``."""
    raise SceneError(f"{path or 'scene'}: {message}", path)


def _invalid(path: str, value, expected: str, *, wrong_type: bool = False):
    """Raises the one value error of this module:
    ``'<path> = <value> is out of range: expected <expected>'``, or for a value
    of the wrong kind ``'<path> = <value>: expected <expected>'``."""
    problem = "" if wrong_type else " is out of range"
    raise SceneError(f"{path or 'scene'} = {_show(value)}{problem}: expected {expected}", path)


def _did_you_mean(name, known: Sequence[str]) -> str:
    """``" (did you mean 'x'?)"`` for the closest of `known`, or ``""``."""
    close = difflib.get_close_matches(name, list(known), n=1) if isinstance(name, str) else []
    return f" (did you mean {close[0]!r}?)" if close else ""


def _unknown_name(path: str, what: str, name, known: Sequence[str], *, suggest: bool = True):
    """Raises ``"<path>: unknown <what> 'x' (did you mean 'y'?)"``, or with
    the list of known names when nothing is close (or suggest is False)."""
    hint = _did_you_mean(name, known) if suggest else ""
    _error(path, f"unknown {what} {name!r}" + (hint or f" (known: {', '.join(known) if known else 'none'})"))


# =================================================================== value readers
# A reader takes (value, path), checks the value and returns it converted.

class _Range:
    """A closed, open or half-open interval of finite numbers and its
    description for messages ("finite, in (0, 180)", "finite, > 0", ...)."""

    def __init__(self, lo=None, hi=None, lo_open=False, hi_open=False, nonzero=False):
        self.lo, self.hi, self.lo_open, self.hi_open, self.nonzero = lo, hi, lo_open, hi_open, nonzero

    def text(self) -> str:
        lo, hi = (None if x is None else f"{x:g}" for x in (self.lo, self.hi))
        if lo is not None and hi is not None:
            return f"finite, in {'(' if self.lo_open else '['}{lo}, {hi}{')' if self.hi_open else ']'}"
        if lo is not None:
            return f"finite, {'>' if self.lo_open else '>='} {lo}"
        if hi is not None:
            return f"finite, {'<' if self.hi_open else '<='} {hi}"
        return "finite, != 0" if self.nonzero else "a finite number"

    def ok(self, a) -> np.ndarray:
        a = np.asarray(a, dtype=np.float64)
        good = np.isfinite(a)
        if self.lo is not None:
            good &= (a > self.lo) if self.lo_open else (a >= self.lo)
        if self.hi is not None:
            good &= (a < self.hi) if self.hi_open else (a <= self.hi)
        if self.nonzero:
            good &= a != 0
        return good


FINITE = _Range()
POSITIVE = _Range(0, lo_open=True)
NONNEGATIVE = _Range(0)
UNIT = _Range(0, 1)
NONZERO = _Range(nonzero=True)


def _is_number(v) -> bool:
    """A real number (bools are not numbers here, though Python says so)."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _check_range(path: str, values, rng: _Range | None):
    """Checks every element of `values` (a number, nested lists or an array)
    against `rng`; the first bad one is reported as written, with its index
    appended to the path (``positions[4][2]``)."""
    if rng is None:
        return
    a = np.asarray(values, dtype=np.float64)
    bad = ~rng.ok(a)
    if np.any(bad):
        idx = tuple(np.argwhere(bad)[0]) if a.ndim else ()
        written = np.asarray(values, dtype=object) if isinstance(values, (list, tuple)) else np.asarray(values)
        _invalid(path + "".join(f"[{int(i)}]" for i in idx), written[idx] if idx else values, rng.text())


def _as_numbers(v, shape: tuple) -> np.ndarray | None:
    """`v` (nested lists or a numpy array of numbers) as a float64 array of the
    given shape, or None if it is anything else."""
    if isinstance(v, np.ndarray):
        if v.dtype.kind not in "iuf" or v.shape != shape:
            return None
        return v.astype(np.float64)
    if not isinstance(v, (list, tuple)):
        return None
    if len(shape) == 1:
        if len(v) != shape[0] or not all(_is_number(x) for x in v):
            return None
        return np.array(v, dtype=np.float64)
    rows = [_as_numbers(x, shape[1:]) for x in v] if len(v) == shape[0] else [None]
    return None if any(r is None for r in rows) else np.stack(rows)


def _number(rng: _Range | None = FINITE) -> Callable:
    """Reader of one number; rng None checks the type only."""

    def read(v, path):
        if not _is_number(v):
            _invalid(path, v, "a number", wrong_type=True)
        _check_range(path, v, rng)
        return float(v)

    return read


def _integer(lo: int, hi: int) -> Callable:
    """Reader of an integer in [lo, hi]."""
    expected = f"an integer in [{lo}, {hi}]"

    def read(v, path):
        if not isinstance(v, (int, np.integer)) or isinstance(v, (bool, np.bool_)):
            _invalid(path, v, expected, wrong_type=True)
        if not lo <= v <= hi:
            _invalid(path, v, expected)
        return int(v)

    return read


def _vector(n: int = 3, rng: _Range | None = FINITE, nonzero: bool = False) -> Callable:
    """Reader of a list of n numbers, each in rng; returns a float64 array."""

    def read(v, path):
        a = _as_numbers(v, (n,))
        if a is None:
            _invalid(path, v, f"a list of {n} numbers", wrong_type=True)
        _check_range(path, v, rng)
        if nonzero and not np.any(a):
            _invalid(path, v, "a non-zero vector")
        return a

    return read


def _rgb(rng: _Range | None = NONNEGATIVE) -> Callable:
    """Reader of a colour: a list of 3 numbers or one number (grey)."""

    def read(v, path):
        if _is_number(v):
            _check_range(path, v, rng)
            return (float(v),) * 3
        a = _as_numbers(v, (3,))
        if a is None:
            _invalid(path, v, "a number or a list of 3 numbers", wrong_type=True)
        _check_range(path, v, rng)
        return tuple(float(x) for x in a)

    return read


def _choice(options: Sequence[str]) -> Callable:
    """Reader of one of the strings in options."""

    def read(v, path):
        if not isinstance(v, str) or v not in options:
            _invalid(path, v, f"one of {', '.join(map(repr, options))}{_did_you_mean(v, options)}", wrong_type=True)
        return v

    return read


def _boolean(v, path):
    """Reader of true / false."""
    if not isinstance(v, (bool, np.bool_)):
        _invalid(path, v, "true or false", wrong_type=True)
    return bool(v)


def _string(v, path):
    """Reader of a non-empty string (or path)."""
    if not isinstance(v, (str, os.PathLike)) or not str(v):
        _invalid(path, v, "a non-empty string", wrong_type=True)
    return str(v)


def _array(cols: int, integer: bool = False, rows: str = "N") -> Callable:
    """Reader of an (rows x cols) array of numbers (integers: also a flat list
    of rows*cols); the result is float64 or int64."""
    expected = f"an {rows} x {cols} array of {'integers' if integer else 'numbers'}"
    kinds = "iu" if integer else "iuf"

    def read(v, path):
        if not isinstance(v, (list, tuple, np.ndarray)):
            _invalid(path, v, expected, wrong_type=True)
        try:
            a = np.asarray(v)
        except (ValueError, TypeError):   # ragged nested lists
            _invalid(path, v, expected, wrong_type=True)
        if a.size == 0:
            a = a.reshape(0, cols).astype(np.int64 if integer else np.float64)
        if a.dtype.kind not in kinds:
            _invalid(path, v, expected, wrong_type=True)
        if integer and a.ndim == 1 and a.size % cols == 0:
            a = a.reshape(-1, cols)
        if a.ndim != 2 or a.shape[1] != cols:
            _invalid(path, a, expected, wrong_type=True)
        if integer:
            return a.astype(np.int64)
        _check_range(path, a, FINITE)
        return a.astype(np.float64)

    return read


class _TextureRef(NamedTuple):
    """A texture named in a colour field, loaded later (it needs base_dir)."""
    source: Any        # file name, or a linear float (H, W, 3) array
    path: str          # JSON path of the "texture" key


def _color_or_texture(rng: _Range | None) -> Callable:
    """Reader of a colour or ``{"texture": "file.png"}`` (in Python also a
    linear float (H, W, 3) array)."""
    rgb = _rgb(rng)

    def read(v, path):
        if not isinstance(v, Mapping):
            return rgb(v, path)
        _check_keys(v, path, ("texture",))
        if "texture" not in v:
            _error(path, "missing required key 'texture'")
        src = v["texture"]
        if not isinstance(src, np.ndarray):
            src = _string(src, _join(path, "texture"))
        return _TextureRef(src, _join(path, "texture"))

    return read


# =================================================================== transforms
def _as_matrix(v, path) -> np.ndarray:
    """Reader of a 4x4 affine matrix (row-major lists or an array)."""
    m = _as_numbers(v, (4, 4))
    if m is None:
        _invalid(path, v, "a 4 x 4 matrix (a list of 4 rows of 4 numbers)", wrong_type=True)
    _check_range(path, v, FINITE)
    if not np.array_equal(m[3], [0, 0, 0, 1]):
        _invalid(f"{path}[3]", v[3], "[0, 0, 0, 1] (an affine transform)")
    return m


def _rotation(degrees) -> np.ndarray:
    """Euler rotation applied about X, then Y, then Z (R = Rz Ry Rx)."""
    rx, ry, rz = np.radians(degrees)

    def axis(a, i, j):
        r = np.eye(3)
        r[i, i] = r[j, j] = math.cos(a)
        r[j, i], r[i, j] = math.sin(a), -math.sin(a)
        return r

    return axis(rz, 0, 1) @ axis(ry, 2, 0) @ axis(rx, 1, 2)


def _compose(translate=None, rotate=None, scale=None) -> np.ndarray:
    """4x4 matrix applying scale, then rotate, then translate."""
    m = np.eye(4)
    m[:3, :3] = _rotation(rotate if rotate is not None else (0, 0, 0)) @ np.diag(
        scale if scale is not None else (1.0, 1.0, 1.0))
    if translate is not None:
        m[:3, 3] = translate
    return m


def _read_transform(v, path) -> np.ndarray:
    """Reader of a transform object (a matrix, or translate/rotate/scale)."""
    t = _read_object(v, path, _TRANSFORM)
    if t["matrix"] is not None:
        if any(t[k] is not None for k in ("translate", "rotate", "scale")):
            _error(path, "'matrix' cannot be combined with 'translate', 'rotate' or 'scale'")
        m = t["matrix"]
        if np.linalg.cond(m[:3, :3]) > 1e12:
            _invalid(_join(path, "matrix"), m, "an invertible transform (this one is singular)")
        return m
    return _compose(t["translate"], t["rotate"], t["scale"])


def _transform_geometry(m: np.ndarray, positions, normals, indices):
    """Applies the affine matrix m: positions directly, normals by the inverse
    transpose (renormalised); a mirroring m flips the winding so that faces
    keep pointing outward."""
    a = m[:3, :3]
    positions = positions @ a.T + m[:3, 3]
    if normals is not None:
        normals = normals @ np.linalg.inv(a)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    if np.linalg.det(a) < 0:
        indices = indices[:, ::-1].copy()
    return positions, normals, indices


# =================================================================== objects and schemas
_REQUIRED = object()


class _Field(NamedTuple):
    """One key of a JSON object: its reader and default (_REQUIRED: must be
    given; None: optional, absent). Defaults pass through the reader too."""
    read: Callable
    default: Any = _REQUIRED


def _check_keys(value: Mapping, path: str, allowed):
    """Rejects keys not in `allowed`, suggesting the closest one."""
    for key in value:
        if key not in allowed:
            if not isinstance(key, str):
                _error(path, f"keys must be strings, got {_show(key)}")
            _unknown_name(path, "key", key, list(allowed))


def _expect_object(value, path: str) -> Mapping:
    """`value` if it is a JSON object (a Mapping), else a SceneError."""
    if not isinstance(value, Mapping):
        _invalid(path, value, "an object", wrong_type=True)
    return value


def _expect_list(value, path: str) -> Sequence:
    """`value` if it is a JSON list, else a SceneError."""
    if not isinstance(value, (list, tuple)):
        _invalid(path, value, "a list", wrong_type=True)
    return value


def _read_object(value, path: str, fields: Mapping[str, _Field]) -> dict:
    """Checks `value` against a schema (unknown keys, missing keys, each
    field's reader) and returns the fields converted, defaults filled in.
    An explicit null counts as absent for optional fields."""
    value = _expect_object(value, path)
    _check_keys(value, path, fields)
    out = {}
    for key, field in fields.items():
        given = key in value and not (value[key] is None and field.default is not _REQUIRED)
        if not given and field.default is _REQUIRED:
            _error(path, f"missing required key {key!r}")
        raw = value[key] if given else field.default
        out[key] = field.read(raw, _join(path, key)) if given or raw is not None else None
    return out


def _read_typed(value, path: str, tables: Mapping[str, Mapping[str, _Field]]) -> dict:
    """Reads an object whose "type" picks its schema from `tables`."""
    value = _expect_object(value, path)
    if "type" not in value:
        _error(path, f"missing required key 'type' (one of {', '.join(map(repr, tables))})")
    kind = _choice(list(tables))(value["type"], _join(path, "type"))
    return _read_object(value, path, tables[kind])


def _anything(v, path):
    """Reader that takes the value as it is (checked later by its user)."""
    return v


def _typed(fields: dict) -> dict:
    """A schema with its "type" key (checked by _read_typed) in front."""
    return {"type": _Field(_string), **fields}


_CAMERA = {
    "position": _Field(_vector()),
    "look_at": _Field(_vector()),
    "up": _Field(_vector(nonzero=True), (0.0, 1.0, 0.0)),
    "fov": _Field(_number(_Range(0, 180, True, True)), DEFAULT_FOV),
}
_FILM = {
    "width": _Field(_integer(1, MAX_RESOLUTION), 512),
    "height": _Field(_integer(1, MAX_RESOLUTION), 512),
    "spp": _Field(_integer(1, MAX_SPP), 16),
}
_TRANSFORM = {
    "matrix": _Field(_as_matrix, None),
    "translate": _Field(_vector(), None),
    "rotate": _Field(_vector(), None),
    "scale": _Field(_rgb(NONZERO), None),
}
# Subsurface colours, scale and anisotropy are range-checked by lib.validate_material.
_MATERIALS = {
    "subsurface": _typed({
        "transmission_color": _Field(_color_or_texture(None), 0.8),
        "scattering_color": _Field(_rgb(None), 1.0),
        "scale": _Field(_number(None), 1.0),
        "anisotropy": _Field(_number(None), 0.0),
        "roughness": _Field(_number(UNIT), 0.4),
        "ior": _Field(_number(_Range(1, 3)), 1.4),
    }),
    "diffuse": _typed({"color": _Field(_color_or_texture(UNIT), 0.8)}),
    "conductor": _typed({"color": _Field(_rgb(UNIT), 0.9), "roughness": _Field(_number(UNIT), 0.3)}),
    "plastic": _typed({"color": _Field(_rgb(UNIT), 0.5), "roughness": _Field(_number(UNIT), 0.3),
                       "ior": _Field(_number(_Range(1, 3)), 1.5)}),
}
_SHAPE_COMMON = {
    "material": _Field(_string),
    "transform": _Field(_read_transform, None),
    "emission": _Field(_rgb(NONNEGATIVE), 0.0),
    "two_sided": _Field(_boolean, False),
    "object": _Field(_string, None),
}
_SHAPES = {
    "mesh": _typed({"file": _Field(_string, None), "positions": _Field(_array(3), None),
                    "indices": _Field(_array(3, integer=True, rows="M"), None),
                    "normals": _Field(_array(3), None), "uvs": _Field(_array(2), None), **_SHAPE_COMMON}),
    "sphere": _typed({"center": _Field(_vector(), (0.0, 0.0, 0.0)), "radius": _Field(_number(POSITIVE), 1.0),
                      "subdivisions": _Field(_integer(0, MAX_SUBDIVISIONS), 4), **_SHAPE_COMMON}),
    "plane": _typed({"center": _Field(_vector(), (0.0, 0.0, 0.0)), "size": _Field(_vector(2, POSITIVE), (1.0, 1.0)),
                     **_SHAPE_COMMON}),
}
_LIGHTS = {
    "directional": _typed({"direction": _Field(_vector(nonzero=True)), "irradiance": _Field(_rgb())}),
    "point": _typed({"position": _Field(_vector()), "intensity": _Field(_rgb())}),
    "spot": _typed({"position": _Field(_vector()), "look_at": _Field(_vector(), None),
                    "direction": _Field(_vector(nonzero=True), None), "intensity": _Field(_rgb()),
                    "cone_angle": _Field(_number(_Range(0, 90, lo_open=True)), 30.0),
                    "falloff_angle": _Field(_number(_Range(0, 90)), 5.0)}),
    "sphere": _typed({"center": _Field(_vector()), "radius": _Field(_number(POSITIVE)),
                      "radiance": _Field(_rgb())}),
    "constant": _typed({"radiance": _Field(_rgb())}),
    "envmap": _typed({"file": _Field(_string, None), "image": _Field(_anything, None),
                      "scale": _Field(_number(NONNEGATIVE), 1.0), "rotation": _Field(_number(), 0.0)}),
}
_TOP = ("camera", "film", "integrator", "materials", "shapes", "lights")
MATERIAL_TYPES, SHAPE_TYPES, LIGHT_TYPES = tuple(_MATERIALS), tuple(_SHAPES), tuple(_LIGHTS)


# =================================================================== mesh processing
def _check_indices(path: str, indices: np.ndarray, n_vertices: int):
    """Every index of a mesh in [0, n_vertices)."""
    bad = (indices < 0) | (indices >= n_vertices)
    if np.any(bad):
        _error(path, f"index {int(indices[bad][0])} out of range for {n_vertices} vertices")


def _check_unit_normals(path: str, normals: np.ndarray):
    """Inline normals normalised; a zero one is an error."""
    length = np.linalg.norm(normals, axis=1)
    if np.any(length == 0):
        i = int(np.argmax(length == 0))
        _invalid(f"{path}[{i}]", normals[i], "a non-zero vector")
    return normals / length[:, None]


def _drop_degenerate(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """The triangles with non-zero area at float32 precision."""
    p = positions.astype(np.float32).astype(np.float64)[indices]
    e1, e2, e3 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 2] - p[:, 1]
    twice_area = np.linalg.norm(np.cross(e1, e2), axis=1)
    longest = np.max([np.einsum("ij,ij->i", e, e) for e in (e1, e2, e3)], axis=0)
    return indices[twice_area > 1e-9 * longest]


def _compact(positions, normals, uvs, indices):
    """Drops vertices no triangle uses."""
    used = np.unique(indices)
    if len(used) == len(positions):
        return positions, normals, uvs, indices
    remap = np.full(len(positions), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    pick = (lambda a: None if a is None else a[used])
    return positions[used], pick(normals), pick(uvs), remap[indices]


def closure(positions: np.ndarray, indices: np.ndarray) -> tuple[int, int]:
    """(boundary edges, non-manifold edges) of a triangle mesh after merging
    duplicate vertex positions; (0, 0) means closed (trimesh's
    ``is_watertight``: every edge shared by exactly two triangles)."""
    pos = np.ascontiguousarray(positions, dtype=np.float32) + np.float32(0)  # -0.0 -> 0.0
    _, merged = np.unique(pos, axis=0, return_inverse=True)
    tri = merged.reshape(-1)[indices]
    edges = np.sort(tri[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return int(np.sum(counts == 1)), int(np.sum(counts > 2))


def signed_volume(positions: np.ndarray, indices: np.ndarray) -> float:
    """Volume enclosed by a closed mesh; positive when faces point outward."""
    p = positions.astype(np.float64)[indices]
    return float(np.einsum("ij,ij->", p[:, 0], np.cross(p[:, 1], p[:, 2])) / 6.0)


# =================================================================== primitives
_PHI = (1 + 5 ** 0.5) / 2
_ICOSAHEDRON_V = [(-1, _PHI, 0), (1, _PHI, 0), (-1, -_PHI, 0), (1, -_PHI, 0), (0, -1, _PHI), (0, 1, _PHI),
                  (0, -1, -_PHI), (0, 1, -_PHI), (_PHI, 0, -1), (_PHI, 0, 1), (-_PHI, 0, -1), (-_PHI, 0, 1)]
_ICOSAHEDRON_F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
                  (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
                  (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]


def icosphere(subdivisions: int):
    """Unit icosphere: (positions, indices, normals, uvs), outward winding.
    UVs are longitude/latitude (u = 0.5 faces +Z, v = 1 at +Y); vertices on
    the seam and at the poles are split, so the mesh is closed only after
    merging duplicate positions (which the closure check does)."""
    v = np.array(_ICOSAHEDRON_V, dtype=np.float64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array(_ICOSAHEDRON_F, dtype=np.int64)
    for _ in range(subdivisions):
        edges = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        mid = v[unique].sum(axis=1)
        v = np.vstack([v, mid / np.linalg.norm(mid, axis=1, keepdims=True)])
        ab, bc, ca = (len(v) - len(unique) + inverse.reshape(-1, 3)).T
        a, b, c = f.T
        f = np.stack([np.stack(t, axis=1) for t in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))],
                     axis=1).reshape(-1, 3)
    return _split_sphere_uvs(v, f)


def _split_sphere_uvs(v: np.ndarray, f: np.ndarray):
    """Per-corner lat-long UVs with the seam and pole fixed, corners with the
    same (vertex, uv) merged again."""
    p = v[f]
    u = 0.5 + np.arctan2(p[..., 0] + 0.0, p[..., 2]) / (2 * np.pi)
    w = 0.5 + np.arcsin(np.clip(p[..., 1], -1, 1)) / np.pi
    pole = (np.abs(p[..., 0]) < 1e-12) & (np.abs(p[..., 2]) < 1e-12)
    u[pole] = np.nan
    wraps = np.nanmax(u, axis=1) - np.nanmin(u, axis=1) > 0.5
    u[wraps] = np.where(u[wraps] < 0.5, u[wraps] + 1.0, u[wraps])
    rows = np.nonzero(pole.any(axis=1))[0]
    u[rows] = np.where(pole[rows], np.nanmean(u[rows], axis=1, keepdims=True), u[rows])
    corners = np.column_stack([f.reshape(-1), u.reshape(-1), w.reshape(-1)])
    unique, inverse = np.unique(corners, axis=0, return_inverse=True)
    positions = v[unique[:, 0].astype(np.int64)]
    return positions, inverse.reshape(-1, 3), positions.copy(), unique[:, 1:]


def quad(size) -> tuple:
    """A quad in the XZ plane facing +Y: (positions, indices, normals, uvs);
    u runs along +X, v along -Z."""
    sx, sz = np.asarray(size, dtype=np.float64) / 2
    positions = np.array([(-sx, 0, sz), (sx, 0, sz), (sx, 0, -sz), (-sx, 0, -sz)])
    normals = np.tile([0.0, 1.0, 0.0], (4, 1))
    uvs = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
    return positions, np.array([(0, 1, 2), (0, 2, 3)]), normals, uvs


# =================================================================== files
def _resolve(base_dir: Path, name: str) -> Path:
    """`name` as an absolute path, relative names against base_dir."""
    p = Path(os.path.expanduser(name))
    return (p if p.is_absolute() else base_dir / p).resolve()


def _require_file(file: Path, path: str, extensions: Sequence[str], what: str):
    """Checks a referenced file's extension, then that it exists."""
    if file.suffix.lower() not in extensions:
        _invalid(path, str(file.name), f"a {', '.join(extensions)} {what}", wrong_type=True)
    if not file.is_file():
        _error(path, f"no such file '{file}'")


def _reason(e: BaseException) -> str:
    """An exception as a one-line reason for a message."""
    text = str(e).strip().splitlines()[0] if str(e).strip() else ""
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """The exact sRGB decoding curve (IEC 61966-2-1), for values in [0, 1]."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _pil_to_linear(img) -> np.ndarray:
    """An 8- or 16-bit sRGB Pillow image as linear float32 (H, W, 3)."""
    if img.mode.startswith("I;16") or img.mode == "I":
        grey = np.asarray(img, dtype=np.float64) / 65535.0
        a = np.repeat(grey[..., None], 3, axis=2)
    else:
        a = np.asarray(img.convert("RGB"), dtype=np.float64) / 255.0
    return srgb_to_linear(np.clip(a, 0, 1)).astype(np.float32)


def read_texture(file: Path, path: str = "texture") -> np.ndarray:
    """Reads an image as linear float32 (H, W, 3): PNG/JPG decoded from sRGB
    (Pillow), EXR/HDR linear (``rtsss.imageio.read_image``)."""
    file = Path(file)
    _require_file(file, path, LDR_EXTENSIONS + HDR_EXTENSIONS, "image")
    reader = _image_reader(file, path)
    try:
        image = np.asarray(reader(), dtype=np.float32)
    except Exception as e:  # noqa: BLE001 - any decoder failure is a bad file
        _error(path, f"cannot read image '{file}': {_reason(e)}")
    return _check_image(path, image)


def _image_reader(file: Path, path: str) -> Callable[[], np.ndarray]:
    """The function that decodes `file` (Pillow for PNG/JPG, rtsss.imageio
    for EXR/HDR), imported now so that a missing one is named."""
    if file.suffix.lower() in LDR_EXTENSIONS:
        try:
            from PIL import Image
        except ImportError:
            _error(path, f"cannot read image '{file}': reading {file.suffix} files needs Pillow (pip install pillow)")

        def read_ldr():
            with Image.open(file) as img:
                return _pil_to_linear(img)

        return read_ldr
    try:
        from .imageio import read_image
    except ImportError:
        _error(path, f"cannot read image '{file}': reading {file.suffix} files needs rtsss.imageio")
    return lambda: read_image(str(file))


def _check_image(path: str, image, rng: _Range = NONNEGATIVE) -> np.ndarray:
    """A texture or environment image: float32 C-contiguous (H, W, 3), each
    value in rng."""
    a = np.asarray(image) if isinstance(image, np.ndarray) else None
    if a is None or a.dtype.kind not in "iuf" or a.ndim != 3 or a.shape[2] != 3 or a.size == 0:
        _invalid(path, image, "an H x W x 3 float image", wrong_type=True)
    _check_range(path, a, rng)
    return np.ascontiguousarray(a, dtype=np.float32)


def _import_trimesh(path: str, file: Path):
    """trimesh, or a SceneError saying that reading `file` needs it."""
    try:
        import trimesh
    except ImportError:
        _error(path, f"cannot read mesh '{file}': reading {file.suffix} files needs trimesh (pip install trimesh)")
    return trimesh


def _file_normals(mesh) -> np.ndarray | None:
    """Vertex normals the file itself gave (trimesh keeps them in its cache
    until the mesh is modified), or None: trimesh would otherwise compute
    smooth ones on access, which must not replace a file's flat shading."""
    return np.asarray(mesh.vertex_normals) if "vertex_normals" in mesh._cache else None


def _file_uvs(mesh) -> np.ndarray | None:
    """The mesh's per-vertex UVs, if it has them."""
    uv = getattr(mesh.visual, "uv", None)
    return np.asarray(uv, dtype=np.float64) if uv is not None and len(uv) == len(mesh.vertices) else None


def _trimesh_parts(scene) -> list:
    """[(node name, trimesh.Trimesh, world matrix)] of a trimesh Scene, triangles only."""
    import trimesh
    parts = []
    for node in scene.graph.nodes_geometry:
        matrix, name = scene.graph[node]
        mesh = scene.geometry.get(name)
        if isinstance(mesh, trimesh.Trimesh) and len(mesh.faces):
            parts.append((node, mesh, np.asarray(matrix, dtype=np.float64)))
    return parts


class _Geometry(NamedTuple):
    """Object-space triangle mesh before validation (float64 / int64)."""
    positions: np.ndarray
    indices: np.ndarray
    normals: np.ndarray | None = None
    uvs: np.ndarray | None = None


def _concatenate(parts: list) -> _Geometry:
    """One mesh from [(trimesh.Trimesh, matrix)]; normals and UVs are kept
    only if every part has them."""
    pos, idx, nrm, uvs, offset = [], [], [], [], 0
    for mesh, matrix in parts:
        p, n, i = _transform_geometry(matrix, np.asarray(mesh.vertices, dtype=np.float64), _file_normals(mesh),
                                      np.asarray(mesh.faces, dtype=np.int64))
        pos.append(p), idx.append(i + offset), nrm.append(n), uvs.append(_file_uvs(mesh))
        offset += len(p)
    join = (lambda xs: None if any(x is None for x in xs) else np.concatenate(xs))
    return _Geometry(np.concatenate(pos), np.concatenate(idx), join(nrm), join(uvs))


def read_mesh_file(file: Path, path: str = "file") -> _Geometry:
    """Reads an OBJ, PLY or glTF/GLB file with trimesh into one mesh
    (glTF node transforms baked in; materials ignored)."""
    file = Path(file)
    _require_file(file, path, MESH_EXTENSIONS, "mesh file")
    trimesh = _import_trimesh(path, file)
    try:
        scene = trimesh.load(str(file), force="scene", process=False)
        parts = [(mesh, matrix) for _, mesh, matrix in _trimesh_parts(scene)]
    except Exception as e:  # noqa: BLE001 - any parser failure is a bad file
        _error(path, f"cannot read mesh '{file}': {_reason(e)}")
    if not parts:
        _error(path, f"cannot read mesh '{file}': the file holds no triangles")
    geometry = _concatenate(parts)
    bad = ~np.isfinite(geometry.positions).all(axis=1)
    if np.any(bad):
        _error(path, f"cannot read mesh '{file}': vertex {int(np.argmax(bad))} is not finite")
    return geometry


def read_json(file: Path) -> dict:
    """Parses a JSON scene file; malformed JSON names the line and column."""
    name = str(file)
    try:
        text = Path(file).read_text(encoding="utf-8")
    except FileNotFoundError:
        _error(name, f"no such file '{Path(file).resolve()}'")
    except (OSError, UnicodeDecodeError) as e:
        _error(name, f"cannot read the scene file: {_reason(e)}")
    try:
        data = json.loads(text, object_pairs_hook=_no_duplicate_keys)
    except json.JSONDecodeError as e:
        _error(name, f"malformed JSON at line {e.lineno}, column {e.colno}: {e.msg}")
    except RecursionError:
        _error(name, "malformed JSON: nested too deeply")
    except SceneError as e:
        _error(name, str(e))
    if not isinstance(data, dict):
        _error(name, f"expected a JSON object at the top level, got {_show(data)}")
    return data


def _no_duplicate_keys(pairs):
    """json object_pairs_hook: a key given twice is an error, not silently the last."""
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise SceneError(f"duplicate key {key!r} in an object")
        seen[key] = value
    return seen


# =================================================================== glTF scenes
_GLB_MAGIC, _CHUNK_JSON, _CHUNK_BIN = b"glTF", 0x4E4F534A, 0x004E4942
_TOKEN_MATERIAL, _TOKEN_NODE = "rtsss-material-", "rtsss-node-"


def read_gltf_json(file: Path) -> tuple[dict, bytes | None]:
    """The JSON part of a .gltf or .glb file (and a .glb's binary chunk);
    trimesh does not keep material extras, so rtsss reads them here."""
    data = Path(file).read_bytes()
    if Path(file).suffix.lower() != ".glb":
        return json.loads(data), None
    if len(data) < 20 or data[:4] != _GLB_MAGIC:
        raise ValueError("not a GLB file (bad magic)")
    length, kind = struct.unpack_from("<II", data, 12)
    if kind != _CHUNK_JSON:
        raise ValueError("the first GLB chunk is not JSON")
    gltf = json.loads(data[20:20 + length])
    binary, offset = None, 20 + length
    if offset + 8 <= len(data):
        n, kind = struct.unpack_from("<II", data, offset)
        if kind == _CHUNK_BIN:
            binary = data[offset + 8:offset + 8 + n]
    return gltf, binary


def pack_glb(gltf: dict, binary: bytes | None = None) -> bytes:
    """A .glb file from its JSON and binary chunk."""
    text = json.dumps(gltf, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<II", len(text), _CHUNK_JSON) + text
    if binary is not None:
        binary = binary + b"\0" * (-len(binary) % 4)
        chunks += struct.pack("<II", len(binary), _CHUNK_BIN) + binary
    return _GLB_MAGIC + struct.pack("<II", 2, 12 + len(chunks)) + chunks


def _load_gltf_tagged(file: Path, gltf: dict, binary):
    """Loads a glTF with trimesh after renaming its materials and nodes to
    index tokens, so each trimesh geometry can be traced back to its glTF
    material and node."""
    import trimesh
    tagged = copy.deepcopy(gltf)
    for i, m in enumerate(tagged.get("materials", [])):
        m["name"] = f"{_TOKEN_MATERIAL}{i}"
        m.pop("extras", None)
    for k, n in enumerate(tagged.get("nodes", [])):
        n["name"] = f"{_TOKEN_NODE}{k}"
    if file.suffix.lower() == ".glb":
        return trimesh.load(io.BytesIO(pack_glb(tagged, binary)), file_type="glb", force="scene", process=False)
    return trimesh.load(io.BytesIO(json.dumps(tagged).encode()), file_type="gltf", force="scene", process=False,
                        resolver=trimesh.resolvers.FilePathResolver(str(file)))


def _token(name, prefix: str) -> int | None:
    """The index in a token name (``rtsss-node-3_ab12`` -> 3), or None."""
    match = re.match(re.escape(prefix) + r"(\d+)", str(name or ""))
    return int(match.group(1)) if match else None


def _unique_names(names: Sequence[str | None], fallback: str) -> list[str]:
    """`names` made unique (``name#2``), unnamed ones ``fallback<i>``."""
    out, seen = [], Counter()
    for i, name in enumerate(names):
        base = name or f"{fallback}{i}"
        seen[base] += 1
        out.append(base if seen[base] == 1 else f"{base}#{seen[base]}")
    return out


def _gltf_material(gm: dict, tm_material) -> dict:
    """A glTF material as an rtsss material dict: subsurface if its extras hold
    an ``rtsss`` block (whose keys win), else diffuse; the base colour (factor
    times texture, decoded to linear) is the transmission colour / colour."""
    pbr = gm.get("pbrMetallicRoughness", {})
    factor = np.asarray(pbr.get("baseColorFactor", [1, 1, 1, 1]), dtype=np.float64)[:3]
    colour: Any = tuple(factor)
    texture = getattr(tm_material, "baseColorTexture", None) if "baseColorTexture" in pbr else None
    if texture is not None:
        colour = {"texture": _pil_to_linear(texture) * factor.astype(np.float32)}
    block = (gm.get("extras") or {}).get("rtsss")
    if not isinstance(block, dict):
        return {"type": "diffuse", "color": colour}
    out = {"type": "subsurface", **block}
    key = "transmission_color" if out["type"] == "subsurface" else "color"
    if out["type"] in ("conductor", "plastic") and isinstance(colour, dict):
        colour = tuple(factor)
    out.setdefault(key, colour)
    return out


def _gltf_emission(gm: dict) -> tuple:
    """emissiveFactor times KHR_materials_emissive_strength."""
    strength = gm.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
    return tuple(float(c) * strength for c in gm.get("emissiveFactor", (0, 0, 0)))


def _node_matrix(node: dict) -> np.ndarray:
    """A glTF node's local matrix (column-major `matrix`, or T R S)."""
    if "matrix" in node:
        return np.asarray(node["matrix"], dtype=np.float64).reshape(4, 4).T
    x, y, z, w = node.get("rotation", (0, 0, 0, 1))
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r @ np.diag(node.get("scale", (1, 1, 1)))
    m[:3, 3] = node.get("translation", (0, 0, 0))
    return m


def _gltf_world_matrices(gltf: dict) -> dict[int, np.ndarray]:
    """World matrix of every node reachable from the default scene."""
    nodes = gltf.get("nodes", [])
    scenes = gltf.get("scenes")
    if scenes:
        roots = scenes[gltf.get("scene", 0)].get("nodes", [])
    else:
        children = {c for n in nodes for c in n.get("children", [])}
        roots = [i for i in range(len(nodes)) if i not in children]
    world, stack = {}, [(i, np.eye(4)) for i in roots]
    while stack:
        i, parent = stack.pop()
        if i in world:
            continue
        world[i] = parent @ _node_matrix(nodes[i])
        stack.extend((c, world[i]) for c in nodes[i].get("children", []))
    return world


def _gltf_camera(gltf: dict, world: dict) -> tuple[dict | None, float | None]:
    """The first perspective camera as (rtsss camera, aspect ratio)."""
    for i in sorted(world):
        node = gltf["nodes"][i]
        if "camera" not in node:
            continue
        cam = gltf["cameras"][node["camera"]]
        if cam.get("type") != "perspective":
            continue
        m = world[i]
        forward = m[:3, :3] @ (0, 0, -1.0)
        position = m[:3, 3]
        persp = cam.get("perspective", {})
        camera = {"position": position, "look_at": position + forward / np.linalg.norm(forward),
                  "up": m[:3, :3] @ (0, 1.0, 0), "fov": math.degrees(persp.get("yfov", math.radians(DEFAULT_FOV)))}
        return camera, persp.get("aspectRatio")
    return None, None


def _gltf_lights(gltf: dict, world: dict) -> list[dict]:
    """KHR_lights_punctual lights (photometric numbers are used as they are:
    intensity -> W/sr for point and spot lights, lux -> irradiance)."""
    defs = gltf.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    lights = []
    for i in sorted(world):
        ref = gltf["nodes"][i].get("extensions", {}).get("KHR_lights_punctual")
        if not ref:
            continue
        d, m = defs[ref["light"]], world[i]
        colour = tuple(float(c) * d.get("intensity", 1.0) for c in d.get("color", (1, 1, 1)))
        direction = m[:3, :3] @ (0, 0, -1.0)
        if d["type"] == "directional":
            lights.append({"type": "directional", "direction": direction, "irradiance": colour})
        elif d["type"] == "point":
            lights.append({"type": "point", "position": m[:3, 3], "intensity": colour})
        elif d["type"] == "spot":
            spot = d.get("spot", {})
            outer, inner = spot.get("outerConeAngle", math.pi / 4), spot.get("innerConeAngle", 0.0)
            lights.append({"type": "spot", "position": m[:3, 3], "direction": direction, "intensity": colour,
                           "cone_angle": math.degrees(outer), "falloff_angle": math.degrees(outer - inner)})
    return lights


def gltf_scene_dict(file: Path) -> dict:
    """Converts a glTF/GLB file to an rtsss scene dict (world-space inline
    meshes, materials, camera and lights), to be read by Scene.from_dict."""
    gltf, binary = read_gltf_json(file)
    tm_scene = _load_gltf_tagged(file, gltf, binary)
    world = _gltf_world_matrices(gltf)
    gl_materials = gltf.get("materials", [])
    gl_nodes = gltf.get("nodes", [])
    mat_names = _unique_names([m.get("name") for m in gl_materials] + ["default"], "material")
    node_names = _unique_names([n.get("name") for n in gl_nodes], "node")
    materials, shapes = {}, []
    for node, mesh, matrix in _trimesh_parts(tm_scene):
        mi = _token(getattr(getattr(mesh.visual, "material", None), "name", None), _TOKEN_MATERIAL)
        name = mat_names[mi if mi is not None else -1]
        if name not in materials:
            materials[name] = _gltf_material(gl_materials[mi], mesh.visual.material) if mi is not None \
                else {"type": "diffuse"}
        ni = _token(node, _TOKEN_NODE)
        g = _concatenate([(mesh, matrix)])
        shapes.append({"type": "mesh", "positions": g.positions, "indices": g.indices, "normals": g.normals,
                       "uvs": g.uvs, "material": name, "object": node_names[ni] if ni is not None else str(node),
                       "emission": _gltf_emission(gl_materials[mi]) if mi is not None else 0.0})
        # glTF's doubleSided: an emissive double-sided material emits from both faces.
        if mi is not None and gl_materials[mi].get("doubleSided") and np.any(shapes[-1]["emission"]):
            shapes[-1]["two_sided"] = True
    scene = {"materials": materials, "shapes": shapes, "lights": _gltf_lights(gltf, world)}
    camera, aspect = _gltf_camera(gltf, world)
    if camera is not None:
        scene["camera"] = camera
        if aspect:
            scene["film"] = {"width": max(1, min(MAX_RESOLUTION, round(512 * aspect))), "height": 512}
    if not scene["lights"] and not any(np.any(s["emission"]) for s in shapes):
        scene["lights"] = [{"type": "constant", "radiance": DEFAULT_ENVIRONMENT},
                           {"type": "directional", **DEFAULT_SUN}]
    return scene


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


class Scene:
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
        self._textures: dict[Path, np.ndarray] = {}
        self._checked: set[tuple] = set()         # object groups checked by check_volumes

    # ------------------------------------------------------------ loading
    @classmethod
    def from_file(cls, path: str | os.PathLike) -> "Scene":
        """Reads a JSON scene (.json) or a glTF scene (.gltf/.glb)."""
        file = Path(path)
        ext = file.suffix.lower()
        if ext in (".gltf", ".glb"):
            return cls._from_gltf(file)
        if ext != ".json":
            _invalid(str(path), file.name, "a .json, .gltf or .glb scene file", wrong_type=True)
        scene = cls.from_dict(read_json(file), base_dir=file.resolve().parent)
        scene.source = str(path)
        return scene

    @classmethod
    def _from_gltf(cls, file: Path) -> "Scene":
        """Scene.from_file for .gltf/.glb (see gltf_scene_dict)."""
        if not file.is_file():
            _error(str(file), f"no such file '{file.resolve()}'")
        _import_trimesh(str(file), file)
        try:
            d = gltf_scene_dict(file)
        except SceneError:
            raise
        except Exception as e:  # noqa: BLE001 - malformed glTF of any kind
            _error(str(file), f"cannot read glTF: {_reason(e)}")
        try:
            scene = cls.from_dict(d, base_dir=file.resolve().parent)
        except SceneError as e:
            raise SceneError(f"{file}: {e}", e.path) from None
        scene.source = str(file)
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
        self.width, self.height, self.spp = film["width"], film["height"], film["spp"]

    def set_integrator(self, type: str = "rtsss", **options):
        """Integrator ("rtsss", "randomwalk" or "path") and its options
        (keys of ``rtsss.rendering.DEFAULT_OPTIONS``)."""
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
        self.set_camera(centre + (0, 0, distance), centre, (0, 1, 0), fov)
        return self.camera

    # ------------------------------------------------------------ readers
    def _warn(self, message: str):
        """Records a warning and issues it as a RuntimeWarning."""
        self.warnings.append(message)
        warnings.warn(message, RuntimeWarning, stacklevel=4)

    def _read_camera(self, value, path: str):
        """Validates and sets the camera (path: its JSON path)."""
        cam = _read_object(value, path, _CAMERA)
        view = cam["look_at"] - cam["position"]
        if not np.any(view):
            _invalid(_join(path, "look_at"), value["look_at"], f"a point different from {path}.position")
        up = cam["up"] / np.linalg.norm(cam["up"])
        if np.linalg.norm(np.cross(up, view / np.linalg.norm(view))) < 1e-6:
            _invalid(_join(path, "up"), value.get("up", cam["up"]),
                     "a direction not parallel to the view direction (look_at - position)")
        self.camera = {"position": _tuple(cam["position"]), "look_at": _tuple(cam["look_at"]), "up": _tuple(up),
                       "fov": cam["fov"]}

    def _read_integrator(self, value, path: str):
        """Validates and sets the integrator type and options (rtsss.rendering.check_options)."""
        value = _expect_object(value, path)
        _check_keys(value, path, ("type", *DEFAULT_OPTIONS))
        kind = _choice(INTEGRATORS)("rtsss" if value.get("type") is None else value["type"], _join(path, "type"))
        options = {k: v for k, v in value.items() if k != "type" and v is not None}   # null: the default
        try:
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
        m = _read_typed(value, path, _MATERIALS)
        if m["type"] == "subsurface":
            m["transmission_color"], m["transmission_texture"] = self._colour(
                m["transmission_color"], _join(path, "transmission_color"), UNIT)
            try:
                lib.validate_material(m["transmission_color"], m["scattering_color"], m["scale"], m["anisotropy"])
            except ValueError as e:
                field = str(e).split(" ", 1)[0]
                raise SceneError(f"{path}.{e}", f"{path}.{field}") from None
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
            file = _resolve(self.base_dir, value.source)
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
            file = _resolve(self.base_dir, s["file"])
            return self._usable(read_mesh_file(file, _join(path, "file")), label), "mesh file"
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
            g = g._replace(normals=g.normals / np.linalg.norm(g.normals, axis=1, keepdims=True))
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

    def check_volumes(self):
        """Applies the closed-volume rule: the subsurface shapes of each object
        (one shape, or all shapes sharing an ``object`` name) must together
        form a closed surface, or they cannot hold a volume. Those of an open
        object fall back to a diffuse material of their transmission colour,
        with one warning per object. Called when a scene is read, when an
        unnamed shape is added and by ``to_core()``; objects already checked
        in their present form are skipped."""
        groups: dict[int, list[Mesh]] = {}
        for mesh, oid in zip(self.shapes, self.object_ids()):
            groups.setdefault(oid, []).append(mesh)
        for members in groups.values():
            key = tuple(id(m) for m in members)
            if key in self._checked:
                continue
            self._checked.add(key)
            volume = [m for m in members if self.materials[m.material]["type"] == "subsurface"]
            if volume:
                self._check_volume(volume)

    def _check_volume(self, meshes: list[Mesh]):
        """The closed-volume rule for the subsurface shapes of one object."""
        offsets = np.cumsum([0] + [m.num_vertices for m in meshes[:-1]])
        positions = np.concatenate([m.positions for m in meshes])
        indices = np.concatenate([m.indices + o for m, o in zip(meshes, offsets)])
        boundary, nonmanifold = closure(positions, indices)
        names = ", ".join(dict.fromkeys(repr(m.material) for m in meshes))
        who = ", ".join(m.label for m in meshes)
        if len(meshes) > 1:
            who += f" (object {meshes[0].object!r})"
        if boundary == 0 and nonmanifold == 0:
            if signed_volume(positions, indices) < 0:
                self._warn(f"{who}: the faces of this closed mesh point inward (negative volume), "
                           f"so subsurface material {names} sees it inside out")
            return
        for m in meshes:
            m.material = self._fallback_material(m.material)
        what = f"{boundary} boundary edges" + (f", {nonmanifold} non-manifold edges" if nonmanifold else "")
        self._warn(f"{who}: the mesh is not closed ({what}), so it cannot hold the volume of subsurface "
                   f"material {names}; rendering it with a diffuse material of its transmission_color")

    def _fallback_material(self, name: str) -> str:
        """The diffuse stand-in of subsurface material `name` (created once)."""
        fallback = f"{name} (diffuse fallback)"
        if fallback not in self.materials:
            m = self.materials[name]
            self.materials[fallback] = {"type": "diffuse", "color": m["transmission_color"],
                                        "texture": m["transmission_texture"]}
        return fallback

    def _read_light(self, value, path: str) -> dict:
        """Validates a light dict and adds it in core form."""
        light = _read_typed(value, path, _LIGHTS)
        kind = light["type"]
        if kind == "directional":
            light["direction"] = light["direction"] / np.linalg.norm(light["direction"])
        elif kind == "spot":
            self._spot_direction(light, value, path)
        elif kind == "envmap":
            self._envmap_image(light, path)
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
            direction = light.pop("look_at") - light["position"]
            if not np.any(direction):
                _invalid(_join(path, "look_at"), written["look_at"], f"a point different from {path}.position")
        light["direction"] = direction / np.linalg.norm(direction)
        if light["falloff_angle"] > light["cone_angle"]:
            _invalid(_join(path, "falloff_angle"), written["falloff_angle"],
                     _Range(0, light["cone_angle"]).text() + " (at most cone_angle)")

    def _envmap_image(self, light: dict, path: str):
        """An envmap light's image, from `file` or `image`."""
        if (light["file"] is None) == (light["image"] is None):
            _error(path, "an envmap light needs exactly one of 'file' and 'image'")
        if light["file"] is not None:
            file = _resolve(self.base_dir, light["file"])
            light["image"] = read_texture(file, _join(path, "file"))
            light["file"] = str(file)
        else:
            light["image"] = _check_image(_join(path, "image"), light["image"])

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
        return "\n".join(_info_lines(self))

    def __repr__(self) -> str:
        tris = sum(s.num_triangles for s in self.shapes)
        return (f"<Scene {self.source or ''}{' ' if self.source else ''}{len(self.shapes)} shapes, {tris} triangles, "
                f"{len(self.lights)} lights, {self.width}x{self.height} @ {self.spp} spp>")


# =================================================================== core dicts and info
_CORE_MATERIAL_KEYS = {
    "subsurface": ("transmission_color", "transmission_texture", "scattering_color", "scale", "anisotropy",
                   "roughness", "ior"),
    "diffuse": ("color", "texture"),
    "conductor": ("color", "roughness"),
    "plastic": ("color", "roughness", "ior"),
}
_CORE_LIGHT_KEYS = {
    "directional": ("direction", "irradiance"),
    "point": ("position", "intensity"),
    "spot": ("position", "direction", "intensity", "cone_angle", "falloff_angle"),
    "sphere": ("center", "radius", "radiance"),
    "constant": ("radiance",),
    "envmap": ("image", "scale", "rotation"),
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


def _vec(v) -> str:
    """A vector for info(): (1, 2.5, 3)."""
    return "(" + ", ".join(f"{float(x):.4g}" for x in v) + ")"


def _info_lines(scene: Scene) -> list[str]:
    """The lines of Scene.info()."""
    tris = sum(s.num_triangles for s in scene.shapes)
    verts = sum(s.num_vertices for s in scene.shapes)
    lines = [f"scene: {scene.source or '(built in Python)'}",
             f"triangles: {tris:,} in {len(scene.shapes)} shape{'s' if len(scene.shapes) != 1 else ''}, "
             f"vertices: {verts:,}"]
    for s, oid in zip(scene.shapes, scene.object_ids()):
        extras = [f"emission {_vec(s.emission)}" + (" (two-sided)" if s.two_sided else "")] if s.is_emissive else []
        extras += [f"{s.dropped} degenerate dropped"] if s.dropped else []
        lines.append(f"  {s.label}: {s.kind}, {s.num_triangles:,} triangles, {s.num_vertices:,} vertices, "
                     f"material {s.material!r}, object {oid}{''.join(', ' + e for e in extras)}")
    by_type = Counter(light["type"] for light in scene.lights)
    emissive = sum(s.is_emissive for s in scene.shapes)
    parts = [f"{n} {t}" for t, n in by_type.items()] + ([f"{emissive} emissive mesh{'es' if emissive > 1 else ''}"]
                                                        if emissive else [])
    lines.append(f"lights: {len(scene.lights) + emissive}" + (f" ({', '.join(parts)})" if parts else ""))
    lines.append(f"materials: {len(scene.materials)}")
    for name, m in scene.materials.items():
        users = [s.label.split(" ")[0] for s in scene.shapes if s.material == name]
        lines.append(f"  {name}: {m['type']}, " + (f"used by {', '.join(users)}" if users else "unused"))
    if scene.shapes:
        lo, hi = scene.bounds()
        lines.append(f"bounds: {_vec(lo)} .. {_vec(hi)}")
    cam = scene.camera
    lines.append("camera: automatic (frames the bounds)" if cam is None else
                 f"camera: position {_vec(cam['position'])}, look_at {_vec(cam['look_at'])}, "
                 f"up {_vec(cam['up'])}, fov {cam['fov']:.4g}")
    lines.append(f"film: {scene.width} x {scene.height}, {scene.spp} spp")
    opts = {k: v for k, v in scene.integrator_options.items() if k != "type"}
    lines.append(f"integrator: {scene.integrator_options.get('type', 'rtsss')}"
                 + (f" ({', '.join(f'{k}={v}' for k, v in opts.items())})" if opts else ""))
    lines += [f"warning: {w}" for w in scene.warnings]
    return lines


def load_scene(path: str | os.PathLike) -> Scene:
    """Reads a scene file (JSON, glTF or GLB); same as ``Scene.from_file``."""
    return Scene.from_file(path)
