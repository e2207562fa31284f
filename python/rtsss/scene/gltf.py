"""glTF/GLB scenes: the JSON and binary chunks of a file, and its conversion
to an rtsss scene dict (meshes, materials, camera, lights).

Rule: everything that knows the glTF format belongs here; the dict it makes
is read by ``Scene.from_dict`` like any other.
"""

from __future__ import annotations

import copy
import io
import json
import math
import re
import struct
import urllib.parse
import warnings
from collections import Counter
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ._messages import _error
from .files import _concatenate, _pil_to_linear, _trimesh_parts
from .gltf_materials import MATERIAL_EXTENSIONS, _number, _vec3, gltf_image, subsurface_from_gltf
from .schema import DEFAULT_ENVIRONMENT, DEFAULT_FOV, DEFAULT_SUN, MAX_RESOLUTION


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


def _gltf_material(gm: dict, tm_material, where: str = "material", notes: list | None = None,
                   image=None) -> dict:
    """A glTF material as an rtsss material dict: its extras' ``rtsss`` block (whose keys win over the rest),
    else the subsurface medium its KHR_materials_volume_scatter & co describe (gltf_materials.py), else
    diffuse; the base colour (factor times texture, decoded to linear) is the transmission colour / colour
    where nothing else gives one. A block with a ``preset`` is the preset (its own keys winning), and a block
    of another type than subsurface is that material: neither takes the medium or the base colour's
    transmission colour. What the extensions say that is not honoured goes to `notes`."""
    extras = gm.get("extras")
    block = extras.get("rtsss") if isinstance(extras, dict) else None   # glTF's extras may be of any type
    if block is not None and not isinstance(block, dict):
        raise ValueError(f"{where}.extras.rtsss = {block!r}: expected an object (an rtsss material)")
    if block is not None and block.get("preset") is not None:
        return {"type": "subsurface", **block}
    kind = "subsurface" if block is None or block.get("type") is None else block["type"]
    medium = None
    if block is None or kind in ("subsurface", "dielectric"):
        medium, why = subsurface_from_gltf(gm, where, image)
        if notes is not None:
            notes.extend(why)
    pbr, factor = _base_colour(gm, where)
    colour: Any = tuple(factor)
    texture = getattr(tm_material, "baseColorTexture", None) if "baseColorTexture" in pbr else None
    if texture is not None:
        colour = {"texture": _pil_to_linear(texture) * factor.astype(np.float32)}
    if block is None:
        return dict(medium) if medium is not None else {"type": "diffuse", "color": colour}
    out = {**(medium or {}), "type": "subsurface", **block}
    if out["type"] == "dielectric":   # (glass has no colour: its block, or its extensions' medium, is all of it)
        return out
    key = "transmission_color" if out["type"] == "subsurface" else "color"
    if out["type"] in ("conductor", "plastic") and isinstance(colour, dict):
        colour = tuple(factor)
    out.setdefault(key, colour)
    return out


def _base_colour(gm: dict, where: str) -> tuple[dict, np.ndarray]:
    """(pbrMetallicRoughness, its baseColorFactor's RGB), checked (also before trimesh reads the file, whose
    messages name no field)."""
    pbr = gm.get("pbrMetallicRoughness") or {}
    if not isinstance(pbr, dict):
        raise ValueError(f"{where}.pbrMetallicRoughness = {pbr!r}: expected an object")
    try:
        factor = np.asarray(pbr.get("baseColorFactor", [1, 1, 1, 1]), dtype=np.float64)
    except (TypeError, ValueError):
        factor = None
    if factor is None or factor.shape != (4,) or not np.all(np.isfinite(factor)):
        raise ValueError(f"{where}.pbrMetallicRoughness.baseColorFactor = {pbr.get('baseColorFactor')!r}: expected "
                         f"4 finite numbers (RGBA)")
    return pbr, factor[:3]


def _gltf_emission(gm: dict, where: str) -> tuple:
    """emissiveFactor times KHR_materials_emissive_strength."""
    ext = gm.get("extensions") or {}
    strength = _number((ext.get("KHR_materials_emissive_strength") or {}).get("emissiveStrength"), 1.0,
                       f"{where}.extensions.KHR_materials_emissive_strength.emissiveStrength")
    if strength < 0:
        raise ValueError(f"{where}.extensions.KHR_materials_emissive_strength.emissiveStrength = {strength:g}: "
                         f"expected >= 0")
    factor = _vec3(gm.get("emissiveFactor"), (0, 0, 0), f"{where}.emissiveFactor")
    return tuple(float(c) * strength for c in factor)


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
    cameras = gltf.get("cameras") or []
    for i in sorted(world):
        node = gltf["nodes"][i]
        if "camera" not in node:
            continue
        ref = node["camera"]
        if isinstance(ref, bool) or not isinstance(ref, int) or not 0 <= ref < len(cameras):
            raise ValueError(f"nodes[{i}].camera = {ref!r}: not a camera of this file ({len(cameras)} cameras)")
        cam = cameras[ref]
        if cam.get("type") != "perspective":
            continue
        m = world[i]
        forward = m[:3, :3] @ (0, 0, -1.0)
        position = m[:3, 3]
        persp = cam.get("perspective") or {}
        yfov = _number(persp.get("yfov"), math.radians(DEFAULT_FOV), f"cameras[{ref}].perspective.yfov")
        if not 0 < yfov < math.pi:
            raise ValueError(f"cameras[{ref}].perspective.yfov = {yfov:g}: expected radians in (0, pi)")
        aspect = persp.get("aspectRatio")
        if aspect is not None and not _number(aspect, 1.0, f"cameras[{ref}].perspective.aspectRatio") > 0:
            raise ValueError(f"cameras[{ref}].perspective.aspectRatio = {aspect:g}: expected > 0")
        camera = {"position": position, "look_at": position + forward / np.linalg.norm(forward),
                  "up": m[:3, :3] @ (0, 1.0, 0), "fov": math.degrees(yfov)}
        return camera, aspect
    return None, None


_LIGHT_TYPES = ("directional", "point", "spot")


def _gltf_lights(gltf: dict, world: dict) -> list[dict]:
    """KHR_lights_punctual lights (photometric numbers are used as they are:
    intensity -> W/sr for point and spot lights, lux -> irradiance)."""
    defs = (gltf.get("extensions") or {}).get("KHR_lights_punctual", {}).get("lights", [])
    lights = []
    for i in sorted(world):
        ref = (gltf["nodes"][i].get("extensions") or {}).get("KHR_lights_punctual")
        if not ref:
            continue
        k = ref.get("light") if isinstance(ref, dict) else None
        if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < len(defs):
            raise ValueError(f"nodes[{i}].extensions.KHR_lights_punctual.light = {k!r}: not a light of this file "
                             f"({len(defs)} in extensions.KHR_lights_punctual.lights)")
        d, m, where = defs[k], world[i], f"extensions.KHR_lights_punctual.lights[{k}]"
        if d.get("type") not in _LIGHT_TYPES:
            raise ValueError(f"{where}.type = {d.get('type')!r}: expected one of {', '.join(_LIGHT_TYPES)}")
        intensity = _number(d.get("intensity"), 1.0, f"{where}.intensity")
        colour = tuple(float(c) * intensity for c in _vec3(d.get("color"), (1, 1, 1), f"{where}.color"))
        direction = m[:3, :3] @ (0, 0, -1.0)
        if d["type"] == "directional":
            lights.append({"type": "directional", "direction": direction, "irradiance": colour})
        elif d["type"] == "point":
            lights.append({"type": "point", "position": m[:3, 3], "intensity": colour})
        else:
            spot = d.get("spot") or {}
            outer = _number(spot.get("outerConeAngle"), math.pi / 4, f"{where}.spot.outerConeAngle")
            inner = _number(spot.get("innerConeAngle"), 0.0, f"{where}.spot.innerConeAngle")
            if not 0 <= inner < outer <= math.pi / 2:
                raise ValueError(f"{where}.spot: innerConeAngle {inner:g} and outerConeAngle {outer:g}: expected "
                                 f"0 <= inner < outer <= pi/2 (glTF)")
            lights.append({"type": "spot", "position": m[:3, 3], "direction": direction, "intensity": colour,
                           "cone_angle": math.degrees(outer), "falloff_angle": math.degrees(outer - inner)})
    return lights


def check_uris(gltf: dict, file: Path) -> list[Path]:
    """The rule of browser loaders for a downloaded file (docs/scene.md, glTF scenes): every buffer and
    image URI is a ``data:`` URI or a relative path that stays inside the file's own folder. Refused, as a
    ValueError naming the URI: a scheme (``file://``, ``http(s)://``, any other), an absolute path, and a
    relative path that leaves the folder by ``..`` or through a symlink. Returns the files the URIs name
    (the scene's inputs, which no output may overwrite)."""
    folder = Path(file).resolve().parent
    named = []
    for kind in ("buffers", "images"):
        items = gltf.get(kind, [])
        for i, item in enumerate(items if isinstance(items, list) else []):
            uri = item.get("uri") if isinstance(item, dict) else None
            if uri is None:
                continue
            where = f"{kind}[{i}].uri"
            if not isinstance(uri, str):
                raise ValueError(f"{where} is not a string")
            if uri.startswith("data:"):
                continue
            shown = uri if len(uri) <= 120 else uri[:120] + "..."
            if re.match(r"^[A-Za-z][A-Za-z0-9+.-]*:", uri):
                raise ValueError(f"{where} = {shown!r}: a URI with a scheme is refused (only data: URIs and paths "
                                 f"inside the file's folder are read)")
            rel = urllib.parse.unquote(uri)
            if rel.startswith(("/", "\\")) or Path(rel).is_absolute():
                raise ValueError(f"{where} = {shown!r}: an absolute path is refused (only paths inside the file's "
                                 f"folder are read)")
            try:
                target = (folder / rel).resolve()
            except (RuntimeError, OSError):
                raise ValueError(f"{where} = {shown!r}: cannot be resolved (a symlink loop)") from None
            if target != folder and folder not in target.parents:
                raise ValueError(f"{where} = {shown!r} leaves the file's folder ({folder}): refused (by '..' or a "
                                 f"symlink)")
            named.append(target)
    return named


# The extensions whose meaning the conversion honours (docs/scene.md, glTF scenes); the material ones where a
# material uses them as gltf_materials.py describes (else that material is named in a warning).
SUPPORTED_EXTENSIONS = ("KHR_lights_punctual", "KHR_materials_emissive_strength", *MATERIAL_EXTENSIONS)


def check_extensions(gltf: dict, file: Path):
    """glTF 2.0 §3.12: a loader must refuse a file whose ``extensionsRequired`` names an extension it does
    not support; one only used is ignored, with a RuntimeWarning naming it (KHR_materials_volume,
    _transmission, _diffuse_transmission and _ior used to turn a subsurface material into a diffuse one
    without a word)."""
    def names(key):
        v = gltf.get(key, [])
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            _error(str(file), f"{key} = {v!r}: expected a list of extension names")
        return v
    required = [x for x in names("extensionsRequired") if x not in SUPPORTED_EXTENSIONS]
    if required:
        _error(str(file), f"the file requires the glTF extension{'s' if len(required) > 1 else ''} "
                          f"{', '.join(required)}, which rtsss does not support (supported: "
                          f"{', '.join(SUPPORTED_EXTENSIONS)}); a loader must refuse it")
    ignored = [x for x in names("extensionsUsed") if x not in SUPPORTED_EXTENSIONS]
    if ignored:
        warnings.warn(f"{file}: glTF extension{'s' if len(ignored) > 1 else ''} {', '.join(ignored)} "
                      f"ignored: rtsss does not support {'them' if len(ignored) > 1 else 'it'} (materials that "
                      f"use {'them' if len(ignored) > 1 else 'it'} render from their core glTF parameters)",
                      RuntimeWarning, stacklevel=3)


def _report_material_notes(gltf: dict, file: Path, name: str, notes: list):
    """A material's extensions that are not honoured: refused where the file requires one of them, else one
    RuntimeWarning naming the material and each."""
    if not notes:
        return
    listed = gltf.get("extensionsRequired", [])
    required = sorted({ext for ext, _ in notes if isinstance(listed, list) and ext in listed})
    text = "; ".join(t for _, t in notes)
    if required:
        _error(str(file), f"material {name!r}: {text}, and the file requires {', '.join(required)}: a loader must "
                          f"refuse it")
    warnings.warn(f"{file}: material {name!r}: {text}; it renders from its core glTF parameters where these are "
                  f"not honoured", RuntimeWarning, stacklevel=4)


def gltf_scene_dict(file: Path, material: dict | None = None, inputs: list | None = None) -> dict:
    """Converts a glTF/GLB file to an rtsss scene dict (world-space inline
    meshes, materials, camera and lights), to be read by Scene.from_dict.
    `material`: every material of the file replaced by this one (the file's own are then not read at all).
    `inputs`: a list the files that the file's URIs name (buffers, images) are appended to."""
    gltf, binary = read_gltf_json(file)
    named = check_uris(gltf, file)
    if inputs is not None:
        inputs.extend(named)
    check_extensions(gltf, file)
    gl_materials = gltf.get("materials", [])
    for i, gm in enumerate(gl_materials):
        if not isinstance(gm, dict):
            raise ValueError(f"materials[{i}] = {gm!r}: expected an object")
        _base_colour(gm, f"materials[{i}]")
    tm_scene = _load_gltf_tagged(file, gltf, binary)
    world = _gltf_world_matrices(gltf)
    gl_nodes = gltf.get("nodes", [])
    mat_names = _unique_names([m.get("name") for m in gl_materials] + ["default"], "material")
    node_names = _unique_names([n.get("name") for n in gl_nodes], "node")
    materials, shapes = {}, []
    for node, mesh, matrix in _trimesh_parts(tm_scene):
        mi = _token(getattr(getattr(mesh.visual, "material", None), "name", None), _TOKEN_MATERIAL)
        name = mat_names[mi if mi is not None else -1]
        if name not in materials and material is not None:
            materials[name] = dict(material)
        elif name not in materials:
            notes = []
            materials[name] = _gltf_material(gl_materials[mi], mesh.visual.material, f"materials[{mi}]", notes,
                                             lambda i: gltf_image(gltf, binary, file.parent, i)) \
                if mi is not None else {"type": "diffuse"}
            _report_material_notes(gltf, file, name, notes)
        ni = _token(node, _TOKEN_NODE)
        g = _concatenate([(mesh, matrix)])
        shapes.append({"type": "mesh", "positions": g.positions, "indices": g.indices, "normals": g.normals,
                       "uvs": g.uvs, "material": name, "object": node_names[ni] if ni is not None else str(node),
                       "emission": _gltf_emission(gl_materials[mi], f"materials[{mi}]") if mi is not None else 0.0})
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
