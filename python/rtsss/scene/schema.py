"""The scene schema: value readers, the limits and defaults, and the table
of keys of every JSON object (camera, film, transform, materials, shapes,
lights).

Rule: checking and converting a value as written in a scene dict belongs
here (a reader takes ``(value, path)``); what is then done with the
checked values does not. The transform readers live here, not in
geometry.py, because the schema tables use them.
"""

from __future__ import annotations

import os
import warnings
from typing import Any, Callable, Mapping, NamedTuple, Sequence

import numpy as np

from .. import _core
from ..options import (MAX_COORDINATE, MAX_MEAN_FREE_PATH, MAX_PIXELS, MAX_RADIANCE,  # noqa: F401 (the core's limits)
                       MAX_RESOLUTION, MAX_SPP)
from ._messages import _did_you_mean, _error, _invalid, _join, _show, _unknown_name
from .geometry import _compose

MAX_SUBDIVISIONS = 8            # icosphere: 20 * 4^8 = 1.3M triangles

# Lighting and framing for scenes that bring none (glTF files; JSON without "camera").
DEFAULT_FOV = 40.0
DEFAULT_ENVIRONMENT = 0.5                                        # constant radiance
DEFAULT_SUN = {"direction": (-1.0, -1.0, -1.0), "irradiance": 2.0}  # travels down, left and away from +Z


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
# The world-space bounds (src/render/options.h): a coordinate, a size or radius, an emitted quantity.
COORDINATE = _Range(-MAX_COORDINATE, MAX_COORDINATE)
LENGTH = _Range(0, MAX_COORDINATE, lo_open=True)
EMITTED = _Range(0, MAX_RADIANCE)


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


def _holds_bool(v) -> bool:
    """Whether a nested list of an inline array holds a bool anywhere (JSON true/false are not numbers)."""
    stack = [v]
    while stack:
        x = stack.pop()
        if isinstance(x, (bool, np.bool_)):
            return True
        if isinstance(x, (list, tuple)):
            stack.extend(x)
    return False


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
        if a.dtype.kind not in kinds or (not isinstance(v, np.ndarray) and _holds_bool(v)):
            _invalid(path, v, expected, wrong_type=True)   # (numpy reads [true, 0, 0] as [1, 0, 0])
        if a.dtype.kind == "u" and a.size and int(a.max()) > np.iinfo(np.int64).max:
            big = int(a.max())   # shown as written, not wrapped to a negative int64
            _error(path, f"index {big} out of range")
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


def _check_mean_free_path(m: dict, path: str):
    """A subsurface material's mean free path, scale x scattering_color, within the bound (options.h)."""
    mfp = m["scale"] * np.asarray(m["scattering_color"], np.float64)
    if np.any(mfp > MAX_MEAN_FREE_PATH):
        c = int(np.argmax(mfp))
        where = (_join(path, "scale") if m["scale"] >= m["scattering_color"][c]
                 else f"{_join(path, 'scattering_color')}[{c}]")
        _error(where, f"the mean free path scale x scattering_color[{c}] = {mfp[c]:g} m is out of range: expected "
                      f"at most {MAX_MEAN_FREE_PATH:g} m (the probe radius, ~200 mean free paths, must stay inside "
                      f"the world bound {MAX_COORDINATE:g} m; docs/scene.md, Limits)")


def _check_envmap_peak(image: np.ndarray, strength: float, path: str):
    """An envmap's brightest texel times its strength within the emitted bound (options.h)."""
    peak = float(image.max(initial=0.0)) * strength
    if not peak <= MAX_RADIANCE:
        _error(_join(path, "strength"), f"the brightest texel times strength is {peak:g}: expected at most "
                                        f"{MAX_RADIANCE:g} (float32 sums of the film and the envmap's sampling "
                                        f"table would overflow; docs/scene.md, Limits)")


# =================================================================== transform readers
def _as_matrix(v, path) -> np.ndarray:
    """Reader of a 4x4 affine matrix (row-major lists or an array)."""
    m = _as_numbers(v, (4, 4))
    if m is None:
        _invalid(path, v, "a 4 x 4 matrix (a list of 4 rows of 4 numbers)", wrong_type=True)
    _check_range(path, v, FINITE)
    if not np.array_equal(m[3], [0, 0, 0, 1]):
        _invalid(f"{path}[3]", v[3], "[0, 0, 0, 1] (an affine transform)")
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
    "position": _Field(_vector(3, COORDINATE)),
    "look_at": _Field(_vector(3, COORDINATE)),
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
    "translate": _Field(_vector(3, COORDINATE), None),
    "rotate": _Field(_vector(), None),
    "scale": _Field(_rgb(NONZERO), None),
}
# Subsurface colours, scale and anisotropy are range-checked by lib.validate_material.
# The defaults are the core's (src/render/scene_input.h, kMaterialDefaults): one set for every front end.
_MD = _core.material_defaults()
_MATERIALS = {
    "subsurface": _typed({
        "transmission_color": _Field(_color_or_texture(None), tuple(_MD["subsurface"]["transmission_color"])),
        "scattering_color": _Field(_rgb(None), tuple(_MD["subsurface"]["scattering_color"])),
        "scale": _Field(_number(None), _MD["subsurface"]["scale"]),
        "anisotropy": _Field(_number(None), _MD["subsurface"]["anisotropy"]),
        "roughness": _Field(_number(UNIT), _MD["subsurface"]["roughness"]),
        "ior": _Field(_number(_Range(1, 3)), _MD["subsurface"]["ior"]),
    }),
    "diffuse": _typed({"color": _Field(_color_or_texture(UNIT), tuple(_MD["diffuse"]["color"]))}),
    "conductor": _typed({"color": _Field(_rgb(UNIT), tuple(_MD["conductor"]["color"])),
                         "roughness": _Field(_number(UNIT), _MD["conductor"]["roughness"])}),
    "plastic": _typed({"color": _Field(_rgb(UNIT), tuple(_MD["plastic"]["color"])),
                       "roughness": _Field(_number(UNIT), _MD["plastic"]["roughness"]),
                       "ior": _Field(_number(_Range(1, 3)), _MD["plastic"]["ior"])}),
    # glass: a clear solid behind its interface, absorbing to attenuation_color over attenuation_distance
    "dielectric": _typed({"ior": _Field(_number(_Range(1, 3)), _MD["dielectric"]["ior"]),
                          "roughness": _Field(_number(UNIT), _MD["dielectric"]["roughness"]),
                          "attenuation_color": _Field(_rgb(_Range(0, 1, lo_open=True)),
                                                      tuple(_MD["dielectric"]["attenuation_color"])),
                          "attenuation_distance": _Field(_number(LENGTH),
                                                         _MD["dielectric"]["attenuation_distance"])}),
}
# Keys of other renderers' subsurface materials, each with what it is here (docs/materials.md has the tables).
_CYCLES_RADIUS = ("Cycles' Subsurface Radius (RGB) times Subsurface Scale, the mean free path per channel, is "
                  "rtsss's scattering_color times scale")
_FOREIGN_SUBSURFACE_KEYS = {
    "radius": _CYCLES_RADIUS,
    "subsurface_radius": _CYCLES_RADIUS,
    "mfp": "pbrt-v4's mfp, the mean free path per channel, is rtsss's scattering_color times scale, and its "
           "reflectance is transmission_color",
    "name": "a named medium (pbrt's \"name\") is \"preset\" here, e.g. {\"type\": \"subsurface\", \"preset\": "
            "\"skin1\"}; rtsss presets lists them",
}
# The keys a subsurface material may have as written: the schema's, and the preset it starts from, in its units.
SUBSURFACE_KEYS = (*_MATERIALS["subsurface"], "preset", "units")


def _check_subsurface_keys(value: Mapping, path: str):
    """Rejects a key a subsurface material (as written, before its preset is applied) does not have: one from
    Cycles or pbrt-v4 with what it is in rtsss, any other with the closest key or the list of keys."""
    for key, hint in _FOREIGN_SUBSURFACE_KEYS.items():
        if key in value:
            _error(_join(path, key), f"unknown key in a subsurface material: {hint} (docs/materials.md; known "
                                     f"keys: {', '.join(SUBSURFACE_KEYS)})")
    _check_keys(value, path, SUBSURFACE_KEYS)


_SHAPE_COMMON = {
    "material": _Field(_string),
    "transform": _Field(_read_transform, None),
    "emission": _Field(_rgb(EMITTED), 0.0),
    "two_sided": _Field(_boolean, False),
    "object": _Field(_string, None),
}
_SHAPES = {
    "mesh": _typed({"file": _Field(_string, None), "positions": _Field(_array(3), None),
                    "indices": _Field(_array(3, integer=True, rows="M"), None),
                    "normals": _Field(_array(3), None), "uvs": _Field(_array(2), None), **_SHAPE_COMMON}),
    "sphere": _typed({"center": _Field(_vector(3, COORDINATE), (0.0, 0.0, 0.0)),
                      "radius": _Field(_number(LENGTH), 1.0),
                      "subdivisions": _Field(_integer(0, MAX_SUBDIVISIONS), 4), **_SHAPE_COMMON}),
    "plane": _typed({"center": _Field(_vector(3, COORDINATE), (0.0, 0.0, 0.0)),
                     "size": _Field(_vector(2, LENGTH), (1.0, 1.0)),
                     **_SHAPE_COMMON}),
}
_LIGHTS = {
    "directional": _typed({"direction": _Field(_vector(nonzero=True)), "irradiance": _Field(_rgb(EMITTED))}),
    "point": _typed({"position": _Field(_vector(3, COORDINATE)), "intensity": _Field(_rgb(EMITTED))}),
    "spot": _typed({"position": _Field(_vector(3, COORDINATE)), "look_at": _Field(_vector(3, COORDINATE), None),
                    "direction": _Field(_vector(nonzero=True), None), "intensity": _Field(_rgb(EMITTED)),
                    "cone_angle": _Field(_number(_Range(0, 90, lo_open=True)), 30.0),
                    "falloff_angle": _Field(_number(_Range(0, 90)), 5.0)}),
    "sphere": _typed({"center": _Field(_vector(3, COORDINATE)), "radius": _Field(_number(LENGTH)),
                      "radiance": _Field(_rgb(EMITTED))}),
    "constant": _typed({"radiance": _Field(_rgb(EMITTED))}),
    "envmap": _typed({"file": _Field(_string, None), "image": _Field(_anything, None),
                      "strength": _Field(_number(EMITTED), 1.0), "rotation": _Field(_number(), 0.0)}),
}
def _renamed_envmap_key(value, path: str):
    """An envmap's radiance multiplier was `scale` before 0.2 (a third meaning of
    `scale` in one file, beside the material's mean free path and the
    transform's size): read it as `strength`, with a FutureWarning."""
    if not isinstance(value, Mapping) or value.get("type") != "envmap" or "scale" not in value:
        return value
    if "strength" in value:
        _error(path, "give 'strength' only ('scale' is its deprecated name)")
    warnings.warn(f"{path}.scale is deprecated for an envmap: it is now called 'strength'", FutureWarning,
                  stacklevel=5)
    value = dict(value)
    value["strength"] = value.pop("scale")
    return value


_TOP = ("camera", "film", "integrator", "materials", "shapes", "lights")
MATERIAL_TYPES, SHAPE_TYPES, LIGHT_TYPES = tuple(_MATERIALS), tuple(_SHAPES), tuple(_LIGHTS)
