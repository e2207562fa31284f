"""Files a scene refers to: name resolution, JSON scene files, textures and
environment images, and mesh files read with trimesh.

Rule: opening, decoding and checking a file belongs here; trimesh, Pillow
and ``rtsss.imageio`` are imported only here, and only when a scene uses
them.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ._messages import SceneError, _error, _invalid, _show
from .geometry import _Geometry, _transform_geometry
from .schema import NONNEGATIVE, _check_range, _Range

MESH_EXTENSIONS = (".obj", ".ply", ".gltf", ".glb")
LDR_EXTENSIONS = (".png", ".jpg", ".jpeg")
HDR_EXTENSIONS = (".exr", ".hdr")


# =================================================================== files
def _resolve(base_dir: Path, name: str, path: str = "file") -> Path:
    """`name` as an absolute path, relative names against base_dir (`path`: the JSON path, for errors)."""
    p = Path(os.path.expanduser(name))
    try:
        return (p if p.is_absolute() else base_dir / p).resolve()
    except (RuntimeError, OSError) as e:   # a symlink loop (RuntimeError before Python 3.13, OSError after)
        _error(path, f"cannot resolve '{p}': {'a symlink loop' if 'loop' in str(e).lower() else _reason(e)}")


def _require_file(file: Path, path: str, extensions: Sequence[str], what: str):
    """Checks a referenced file's extension, then that it is a regular, non-empty file."""
    if file.suffix.lower() not in extensions:
        _invalid(path, str(file.name), f"a {', '.join(extensions)} {what}", wrong_type=True)
    try:
        st = file.stat()
    except FileNotFoundError:
        _error(path, f"no such file '{file}'")
    except OSError as e:
        _error(path, f"cannot open '{file}': {_reason(e)}")
    if file.is_dir():
        _error(path, f"'{file}' is a directory, not a {what}")
    if not file.is_file():
        _error(path, f"'{file}' is not a regular file (a FIFO, socket or device), not a {what}")
    if st.st_size == 0:
        _error(path, f"cannot read {'mesh' if 'mesh' in what else what} '{file}': the file is empty (0 bytes)")


def _reason(e: BaseException) -> str:
    """An exception as a one-line reason for a message."""
    text = str(e).strip().splitlines()[0] if str(e).strip() else ""
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """The exact sRGB decoding curve (IEC 61966-2-1), for values in [0, 1]: rtsss.imageio's, the one copy."""
    from ..imageio import srgb_to_linear as decode
    return decode(c)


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
        from ..imageio import read_image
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


def _concatenate(parts: list) -> _Geometry:
    """One mesh from [(trimesh.Trimesh, matrix)]; normals and UVs are kept
    only if every part has them."""
    pos, idx, nrm, uvs, offset = [], [], [], [], 0
    for mesh, matrix in parts:
        faces, nv = np.asarray(mesh.faces), len(mesh.vertices)
        if faces.size and (faces.min() < 0 or faces.max() >= nv):   # numpy would wrap negatives around
            bad = int(faces[(faces < 0) | (faces >= nv)][0])
            raise ValueError(f"a face refers to vertex {bad}, and the file has {nv} vertices (0 to {nv - 1})")
        p, n, i = _transform_geometry(matrix, np.asarray(mesh.vertices, dtype=np.float64), _file_normals(mesh),
                                      np.asarray(mesh.faces, dtype=np.int64))
        pos.append(p), idx.append(i + offset), nrm.append(n), uvs.append(_file_uvs(mesh))
        offset += len(p)
    join = (lambda xs: None if any(x is None for x in xs) else np.concatenate(xs))
    return _Geometry(np.concatenate(pos), np.concatenate(idx), join(nrm), join(uvs))


def _ply_declared(file: Path) -> dict:
    """The element counts a PLY header declares ({"vertex": n, "face": m, ...}); {} if it has none to read."""
    counts = {}
    with open(file, "rb") as f:
        for _ in range(1000):   # a header is a few dozen lines
            line = f.readline()
            if not line or line.strip() == b"end_header":
                break
            words = line.split()
            if len(words) == 3 and words[0] == b"element" and words[2].isdigit():
                counts[words[1].decode(errors="replace")] = int(words[2])
    return counts


def _check_ply_counts(file: Path, parts, path: str):
    """A PLY whose body holds fewer vertices or faces than its header declares is truncated: refused (trimesh
    reads a truncated ASCII body without a word; found in review)."""
    declared = _ply_declared(file)
    vertices = sum(len(mesh.vertices) for mesh, _ in parts)
    faces = sum(len(mesh.faces) for mesh, _ in parts)   # (polygons become several triangles: at least as many)
    for name, have in (("vertex", vertices), ("face", faces)):
        if name in declared and have < declared[name]:
            _error(path, f"cannot read mesh '{file}': its header declares {declared[name]} {name} elements and "
                         f"the file holds {have} (truncated?)")


def read_mesh_file(file: Path, path: str = "file", inputs: list | None = None) -> _Geometry:
    """Reads an OBJ, PLY or glTF/GLB file with trimesh into one mesh
    (glTF node transforms baked in; materials ignored). `inputs`: a list the files a glTF's URIs name are
    appended to (inputs no output may overwrite)."""
    file = Path(file)
    _require_file(file, path, MESH_EXTENSIONS, "mesh file")
    trimesh = _import_trimesh(path, file)
    try:
        if file.suffix.lower() in (".gltf", ".glb"):   # its URIs stay inside its folder (gltf.check_uris)
            from .gltf import check_uris, read_gltf_json
            named = check_uris(read_gltf_json(file)[0], file)
            if inputs is not None:
                inputs.extend(named)
        scene = trimesh.load(str(file), force="scene", process=False)
        parts = [(mesh, matrix) for _, mesh, matrix in _trimesh_parts(scene)]
    except Exception as e:  # noqa: BLE001 - any parser failure is a bad file
        suffix = file.suffix.lower()
        hint = ("a face refers to a vertex the file does not have (OBJ indices count from 1): "
                if suffix == ".obj" and isinstance(e, IndexError) else
                "its header is malformed or incomplete: " if suffix == ".ply" and isinstance(e, IndexError) else "")
        _error(path, f"cannot read mesh '{file}': {hint}{_reason(e)}")
    if not parts:
        _error(path, f"cannot read mesh '{file}': the file holds no triangles")
    if file.suffix.lower() == ".ply":
        _check_ply_counts(file, parts, path)
    try:
        geometry = _concatenate(parts)
    except ValueError as e:
        _error(path, f"cannot read mesh '{file}': {e}")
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
        data = json.loads(text, object_pairs_hook=_no_duplicate_keys, parse_int=_json_int)
    except json.JSONDecodeError as e:
        _error(name, f"malformed JSON at line {e.lineno}, column {e.colno}: {e.msg}")
    except RecursionError:
        _error(name, "malformed JSON: nested too deeply")
    except SceneError as e:
        _error(name, str(e))
    if not isinstance(data, dict):
        _error(name, f"expected a JSON object at the top level, got {_show(data)}")
    return data


def _json_int(text: str):
    """json parse_int: an integer too long for Python's int() (4300 digits) or for any range of a scene
    becomes +-inf, which the field's reader then reports with its JSON path."""
    if len(text) > 400:
        return float("-inf") if text.startswith("-") else float("inf")
    return int(text)


def _no_duplicate_keys(pairs):
    """json object_pairs_hook: a key given twice is an error, not silently the last."""
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise SceneError(f"duplicate key {key!r} in an object")
        seen[key] = value
    return seen
