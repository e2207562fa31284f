"""glTF materials that describe subsurface media, to rtsss materials and back (docs/scene.md, "glTF materials").

Read: a material with ``KHR_materials_volume_scatter`` (the in-progress Khronos extension for dense scattering
media, on top of ``KHR_materials_volume`` and ``KHR_materials_diffuse_transmission`` or ``_transmission``)
becomes a subsurface material:

* ``transmission_color`` = ``multiscatterColor`` (the colour after many scattering events, as rtsss's colour is);
* mean free path per channel = 1 / sigma_t, sigma_t = -ln(``attenuationColor``) / ``attenuationDistance``
  (``KHR_materials_volume``'s extinction, in world units: ``scattering_color`` its shape, ``scale`` its largest);
* ``anisotropy`` = ``scatterAnisotropy``; ``ior`` = ``KHR_materials_ior``'s ``ior`` (glTF's default 1.5);
  ``roughness`` = ``roughnessFactor``;
* ``KHR_materials_specular``: rtsss's specular layer is the Fresnel reflectance of ``ior``, so a
  ``specularFactor`` (times the largest channel of ``specularColorFactor``) is folded into the ior of the same
  normal-incidence reflectance F0 = specular ((n - 1) / (n + 1))^2, when no KHR_materials_ior is given.

What cannot be honoured is named in a warning, per material, and the material renders from its core glTF
parameters (diffuse): clear transmission without scattering (glass), diffuse transmission without a volume
(thin translucent sheets), a volume with no extinction or with ``thicknessFactor`` 0 (thin-walled), and
the textures of these extensions other than ``multiscatterColorTexture`` (their factors are used). A file whose ``extensionsRequired`` names an extension
some material uses in a way that is not honoured is refused.

Write: ``gltf_material(material)`` is the inverse, with the rtsss keys also in ``extras.rtsss`` so that rtsss
reads its own files exactly; ``export_gltf(scene, path)`` writes a whole scene (meshes through trimesh).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

VOLUME, SCATTER = "KHR_materials_volume", "KHR_materials_volume_scatter"
DIFFUSE_TRANSMISSION, TRANSMISSION = "KHR_materials_diffuse_transmission", "KHR_materials_transmission"
IOR, SPECULAR = "KHR_materials_ior", "KHR_materials_specular"
MATERIAL_EXTENSIONS = (SCATTER, VOLUME, DIFFUSE_TRANSMISSION, TRANSMISSION, IOR, SPECULAR)
_TEXTURES = ((SCATTER, "multiscatterColorTexture"), (VOLUME, "thicknessTexture"),
             (DIFFUSE_TRANSMISSION, "diffuseTransmissionTexture"),
             (DIFFUSE_TRANSMISSION, "diffuseTransmissionColorTexture"), (TRANSMISSION, "transmissionTexture"),
             (SPECULAR, "specularTexture"), (SPECULAR, "specularColorTexture"))


def _vec3(value, default, where):
    v = value if value is not None else default
    try:
        a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != (3,):
        raise ValueError(f"{where} = {v!r}: expected 3 numbers")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{where} = {v!r}: expected finite numbers")
    return a


def _number(value, default, where):
    """value, a finite number, or the default where it is absent (None)."""
    if value is None:
        return float(default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where} = {value!r}: expected a finite number")
    return float(value)


def _ior(ext: dict, where: str, notes: list) -> float:
    """KHR_materials_ior's ior (glTF's default 1.5), with KHR_materials_specular folded in when ior is not given.
    glTF allows any ior >= 1; rtsss's interface takes [1, 3] (docs/scene.md), so a larger one renders as 3, with
    a note (refused where the extension is required)."""
    n = _number(ext.get(IOR, {}).get("ior"), 1.5, f"{where}.extensions.{IOR}.ior")
    if n < 1.0:
        raise ValueError(f"{where}.extensions.{IOR}.ior = {n:g} is out of range: glTF's ior is >= 1")
    if n > 3.0:
        notes.append((IOR, f"{IOR}.ior {n:g} is rendered as 3 (rtsss takes an ior in [1, 3])"))
        n = 3.0
    spec = ext.get(SPECULAR)
    if spec is None or IOR in ext:
        return n
    factor = _number(spec.get("specularFactor"), 1.0, f"{where}.extensions.{SPECULAR}.specularFactor")
    if factor < 0:
        raise ValueError(f"{where}.extensions.{SPECULAR}.specularFactor = {factor:g}: expected >= 0")
    colour = _vec3(spec.get("specularColorFactor"), (1, 1, 1), f"{where}.extensions.{SPECULAR}.specularColorFactor")
    f0 = ((n - 1) / (n + 1)) ** 2 * factor * float(colour.max())
    if f0 > 0.25:   # the F0 of ior 3, rtsss's bound
        notes.append((SPECULAR, f"{SPECULAR}: the specular reflectance {f0:g} at normal incidence is rendered as "
                                f"0.25 (ior 3, rtsss's largest)"))
        f0 = 0.25
    r = math.sqrt(max(f0, 0.0))
    return max(1.0, (1 + r) / (1 - r))


def gltf_image(gltf: dict, binary: bytes | None, folder: Path, texture_index) -> np.ndarray:
    """The linear float32 (H, W, 3) image of glTF texture `texture_index` (an sRGB colour texture): from the
    GLB's binary chunk, a data: URI or a file beside the glTF (its URIs checked by check_uris before)."""
    import io

    from PIL import Image

    from .files import _pil_to_linear
    try:
        source = gltf["textures"][int(texture_index)]["source"]
        image = gltf["images"][source]
    except (KeyError, IndexError, TypeError):
        raise ValueError(f"texture {texture_index!r}: not a texture of this file (textures[{texture_index}] or its "
                         f"image is missing)") from None
    if "bufferView" in image:
        try:
            view = gltf["bufferViews"][image["bufferView"]]
            start, length = int(view.get("byteOffset", 0)), int(view["byteLength"])
            data = _uri_or_chunk(gltf["buffers"][int(view.get("buffer", 0))], binary, folder)[start:start + length]
        except (KeyError, IndexError, TypeError, ValueError):
            raise ValueError(f"images[{source}].bufferView = {image['bufferView']!r}: not a buffer view of this file "
                             f"(the view or its buffer is missing)") from None
    else:
        data = _uri_or_chunk(image, None, folder)
    with Image.open(io.BytesIO(data)) as img:
        return _pil_to_linear(img)


def _uri_or_chunk(item: dict, binary: bytes | None, folder: Path) -> bytes:
    """The bytes of a glTF buffer or image: its data: URI, the file its relative URI names beside the glTF, or,
    without a URI, the GLB's binary chunk."""
    import base64
    import urllib.parse
    uri = item.get("uri")
    if uri is None:
        return binary or b""
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    return (Path(folder) / urllib.parse.unquote(uri)).read_bytes()


def subsurface_from_gltf(gm: dict, where: str, image=None) -> tuple[dict | None, list[str]]:
    """(the subsurface material of glTF material gm, or None; notes on what is not honoured). image(index):
    the linear image of a glTF texture, for multiscatterColorTexture (through TEXCOORD_0, times the factor);
    without it that texture is a note like the others."""
    ext = gm.get("extensions") or {}
    if not isinstance(ext, dict):
        raise ValueError(f"{where}.extensions = {ext!r}: expected an object")
    for name in MATERIAL_EXTENSIONS:
        if name in ext and not isinstance(ext[name], dict):
            raise ValueError(f"{where}.extensions.{name} = {ext[name]!r}: expected an object")
    scatter_texture = ext.get(SCATTER, {}).get("multiscatterColorTexture") if image is not None else None
    if scatter_texture is not None and not (isinstance(scatter_texture, dict) and
                                            isinstance(scatter_texture.get("index"), int) and
                                            not isinstance(scatter_texture.get("index"), bool)):
        raise ValueError(f"{where}.extensions.{SCATTER}.multiscatterColorTexture = {scatter_texture!r}: expected "
                         f"a texture reference {{\"index\": N}}")
    notes = [(name, f"{name}.{tex} is not supported (its factor is used)") for name, tex in _TEXTURES
             if tex in ext.get(name, {}) and not (name == SCATTER and scatter_texture is not None)]
    if SCATTER not in ext:
        return _without_scatter(gm, ext, where, notes), notes
    volume, scatter = ext.get(VOLUME), ext[SCATTER]
    if volume is None:
        return None, notes + [(SCATTER, f"{SCATTER} without {VOLUME} gives no extinction")]
    entry, entry_ext, entry_key = _entry(ext, where)
    if entry == 0:   # glTF: a surface that transmits nothing is opaque, its volume never entered (honoured as such)
        return None, notes + [(None, f"no light enters its {VOLUME} (neither {DIFFUSE_TRANSMISSION} nor "
                                     f"{TRANSMISSION} has a factor above 0): opaque in glTF, rendered diffuse")]
    if entry < 1:
        notes.append((entry_ext, f"{entry_ext}.{entry_key} {entry:g} is rendered as 1 (a subsurface material lets "
                                 f"all the light its surface does not reflect into the medium)"))
    tint = ext.get(DIFFUSE_TRANSMISSION, {}).get("diffuseTransmissionColorFactor")
    if tint is not None and not np.all(_vec3(tint, None, f"{where}.extensions.{DIFFUSE_TRANSMISSION}."
                                                         f"diffuseTransmissionColorFactor") == 1):
        notes.append((DIFFUSE_TRANSMISSION, f"{DIFFUSE_TRANSMISSION}.diffuseTransmissionColorFactor {list(tint)} is "
                                            f"not supported (the medium's colours alone tint the light)"))
    thickness = _number(volume.get("thicknessFactor"), 0.0, f"{where}.extensions.{VOLUME}.thicknessFactor")
    if thickness < 0:
        raise ValueError(f"{where}.extensions.{VOLUME}.thicknessFactor = {thickness:g}: expected >= 0")
    colour = _vec3(volume.get("attenuationColor"), (1, 1, 1), f"{where}.extensions.{VOLUME}.attenuationColor")
    distance = _number(volume.get("attenuationDistance"), math.inf, f"{where}.extensions.{VOLUME}.attenuationDistance")
    if thickness <= 0:
        return None, notes + [(VOLUME, f"{VOLUME}.thicknessFactor 0 (thin-walled) disables the volume")]
    with np.errstate(all="ignore"):
        sigma_t = -np.log(colour) / distance if distance > 0 else np.full(3, np.nan)
        mfp = 1.0 / sigma_t
    if not (0 < distance < math.inf) or np.any(colour <= 0) or np.any(colour >= 1) or \
            not np.all(np.isfinite(mfp) & (mfp > 0)):
        return None, notes + [(VOLUME, f"{VOLUME}: attenuationColor {colour.tolist()} over attenuationDistance "
                                       f"{distance:g} gives no extinction, or an infinite one, in some channel (each "
                                       f"channel must be in (0, 1), the distance finite and > 0)")]
    top = float(mfp.max())
    pbr = gm.get("pbrMetallicRoughness") or {}
    colour = _vec3(scatter.get("multiscatterColor"), (0, 0, 0), f"{where}.extensions.{SCATTER}.multiscatterColor")
    if np.any(colour < 0) or np.any(colour > 1):
        raise ValueError(f"{where}.extensions.{SCATTER}.multiscatterColor = {colour.tolist()}: expected each channel "
                         f"in [0, 1]")
    if scatter_texture is not None:   # texture times factor; the factor defaults to 0 (black) in the extension
        if "multiscatterColor" not in scatter:
            colour = np.ones(3)
        uv = scatter_texture.get("texCoord", 0)
        if isinstance(uv, bool) or not isinstance(uv, int) or uv < 0:
            raise ValueError(f"{where}.extensions.{SCATTER}.multiscatterColorTexture.texCoord = {uv!r}: expected an "
                             f"integer >= 0")
        if uv != 0:
            notes.append((SCATTER, f"{SCATTER}.multiscatterColorTexture uses texCoord "
                                   f"{scatter_texture['texCoord']}: rtsss reads TEXCOORD_0"))
        colour = {"texture": np.clip(image(scatter_texture["index"]) * colour.astype(np.float32), 0, 1)}
    m = {"type": "subsurface",
         "transmission_color": colour if isinstance(colour, dict) else tuple(colour),
         "scattering_color": tuple(mfp / top), "scale": top,
         "anisotropy": _number(scatter.get("scatterAnisotropy"), 0.0, f"{where}.extensions.{SCATTER}.scatterAnisotropy"),
         "roughness": min(max(_number(pbr.get("roughnessFactor"), 1.0, f"{where}.pbrMetallicRoughness.roughnessFactor"),
                              0.0), 1.0),
         "ior": _ior(ext, where, notes)}
    return m, notes


def _without_scatter(gm: dict, ext: dict, where: str, notes: list) -> dict | None:
    """A glTF material with no KHR_materials_volume_scatter: glass (a dielectric) where clear transmission enters a
    volume, else None, with a note for each transmission that cannot be honoured."""
    glass = _dielectric_from_gltf(gm, ext, where, notes)
    if glass is not None:
        return glass
    for name, key in ((TRANSMISSION, "transmissionFactor"), (DIFFUSE_TRANSMISSION, "diffuseTransmissionFactor")):
        if name in ext and _number(ext[name].get(key), 0.0, f"{where}.extensions.{name}.{key}") > 0:
            why = (f"without {VOLUME} of thicknessFactor > 0 (a thin-walled clear surface) or {SCATTER}"
                   if name == TRANSMISSION else f"without {SCATTER} (a thin translucent material)")
            notes.append((name, f"{name} {why} is not supported"))
    return None


def _dielectric_from_gltf(gm: dict, ext: dict, where: str, notes: list) -> dict | None:
    """The dielectric (glass) material of a glTF material whose KHR_materials_transmission lets light into a
    KHR_materials_volume of thicknessFactor > 0 with no scattering (no KHR_materials_volume_scatter): its ior,
    roughness and Beer-Lambert attenuation (attenuationColor over attenuationDistance; glTF's default distance,
    infinity, absorbs nothing). None for any other material (thin-walled transmission among them)."""
    factor = _number(ext.get(TRANSMISSION, {}).get("transmissionFactor"), 0.0,
                     f"{where}.extensions.{TRANSMISSION}.transmissionFactor")
    volume = ext.get(VOLUME)
    if TRANSMISSION not in ext or not factor > 0 or volume is None:
        return None
    thickness = _number(volume.get("thicknessFactor"), 0.0, f"{where}.extensions.{VOLUME}.thicknessFactor")
    if thickness < 0:
        raise ValueError(f"{where}.extensions.{VOLUME}.thicknessFactor = {thickness:g}: expected >= 0")
    if thickness == 0:
        return None
    if not factor <= 1:
        raise ValueError(f"{where}.extensions.{TRANSMISSION}.transmissionFactor = {factor:g}: expected a factor in "
                         f"[0, 1]")
    if factor < 1:
        notes.append((TRANSMISSION, f"{TRANSMISSION}.transmissionFactor {factor:g} is rendered as 1 (a dielectric "
                                    f"refracts all the light its surface does not reflect)"))
    if DIFFUSE_TRANSMISSION in ext:
        notes.append((DIFFUSE_TRANSMISSION, f"{DIFFUSE_TRANSMISSION} beside {TRANSMISSION} without {SCATTER} is not "
                                            f"supported (rendered as clear glass)"))
    colour = _vec3(volume.get("attenuationColor"), (1, 1, 1), f"{where}.extensions.{VOLUME}.attenuationColor")
    if np.any(colour <= 0) or np.any(colour > 1):
        raise ValueError(f"{where}.extensions.{VOLUME}.attenuationColor = {colour.tolist()}: expected each channel "
                         f"in (0, 1]")
    distance = _number(volume.get("attenuationDistance"), math.inf, f"{where}.extensions.{VOLUME}.attenuationDistance")
    if not distance > 0:
        raise ValueError(f"{where}.extensions.{VOLUME}.attenuationDistance = {distance:g}: expected > 0")
    if not math.isfinite(distance):   # (no absorption: colour 1 over any distance)
        colour, distance = np.ones(3), 1.0
    pbr = gm.get("pbrMetallicRoughness") or {}
    roughness = _number(pbr.get("roughnessFactor"), 1.0, f"{where}.pbrMetallicRoughness.roughnessFactor")
    return {"type": "dielectric", "ior": _ior(ext, where, notes), "roughness": min(max(roughness, 0.0), 1.0),
            "attenuation_color": tuple(float(c) for c in colour), "attenuation_distance": float(distance)}


def _entry(ext: dict, where: str) -> tuple[float, str | None, str | None]:
    """(the share of light the surface lets into the volume, the extension and key that say so): the larger of
    KHR_materials_diffuse_transmission's and KHR_materials_transmission's factors (glTF's default 0; without
    either extension the surface is opaque)."""
    best = (0.0, None, None)
    for name, key in ((DIFFUSE_TRANSMISSION, "diffuseTransmissionFactor"), (TRANSMISSION, "transmissionFactor")):
        if name in ext:
            f = _number(ext[name].get(key), 0.0, f"{where}.extensions.{name}.{key}")
            if not 0 <= f <= 1:
                raise ValueError(f"{where}.extensions.{name}.{key} = {f:g}: expected a factor in [0, 1]")
            best = max(best, (f, name, key), key=lambda t: t[0])
    return best


def gltf_material(m: dict, name: str) -> dict:
    """A glTF material for an rtsss material dict (as a scene file writes it): a subsurface one with the
    extensions above (attenuationDistance = the largest mean free path), and every material with its rtsss keys
    in extras.rtsss."""
    keys = {k: (list(v) if isinstance(v, (tuple, np.ndarray)) else v) for k, v in m.items()
            if v is not None and not k.endswith("texture")}
    out = {"name": name, "extras": {"rtsss": keys}}
    if m["type"] == "dielectric":   # glass: clear transmission into an absorbing volume
        out["pbrMetallicRoughness"] = {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                                       "roughnessFactor": float(m.get("roughness", 0.0))}
        out["extensions"] = {
            TRANSMISSION: {"transmissionFactor": 1.0},
            VOLUME: {"thicknessFactor": 1.0, "attenuationDistance": float(m.get("attenuation_distance", 1.0)),
                     "attenuationColor": [float(c) for c in np.broadcast_to(
                         np.asarray(m.get("attenuation_color", (1.0, 1.0, 1.0)), float), 3)]},
            IOR: {"ior": float(m.get("ior", 1.5))},
        }
        return out
    if m["type"] != "subsurface":
        colour = keys.get("color", [0.5, 0.5, 0.5])
        colour = [colour] * 3 if isinstance(colour, (int, float)) else colour
        out["pbrMetallicRoughness"] = {"baseColorFactor": [*map(float, colour), 1.0], "metallicFactor":
                                       1.0 if m["type"] == "conductor" else 0.0,
                                       "roughnessFactor": float(keys.get("roughness", 1.0))}
        return out
    tc = [float(c) for c in np.broadcast_to(np.asarray(m["transmission_color"], float), 3)]
    mfp = np.broadcast_to(np.asarray(m["scattering_color"], float), 3) * float(m["scale"])
    distance = float(mfp.max())
    out["pbrMetallicRoughness"] = {"baseColorFactor": [*tc, 1.0], "metallicFactor": 0.0,
                                   "roughnessFactor": float(m.get("roughness", 1.0))}
    out["extensions"] = {
        SCATTER: {"multiscatterColor": tc, "scatterAnisotropy": float(m.get("anisotropy", 0.0))},
        VOLUME: {"thicknessFactor": 1.0, "attenuationDistance": distance,
                 "attenuationColor": [float(math.exp(-distance / x)) for x in mfp]},
        DIFFUSE_TRANSMISSION: {"diffuseTransmissionFactor": 1.0},
        IOR: {"ior": float(m.get("ior", 1.5))},
    }
    return out


def _look_matrix(position, look_at, up) -> list:
    """The column-major glTF node matrix of a camera at `position` looking at `look_at` (glTF cameras look
    down their -Z, +Y up)."""
    p, f = np.asarray(position, float), np.asarray(look_at, float) - np.asarray(position, float)
    f /= np.linalg.norm(f)
    r = np.cross(f, np.asarray(up, float))
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, u, -f, p
    return [float(x) for x in m.T.ravel()]


def _export_camera_and_lights(scene, gltf: dict) -> list:
    """Adds the scene's camera and its punctual lights (directional, point, spot: KHR_lights_punctual) to
    `gltf`; returns the lights glTF cannot carry (sphere, constant, envmap), for a warning."""
    nodes, roots = gltf.setdefault("nodes", []), gltf["scenes"][gltf.get("scene", 0)].setdefault("nodes", [])
    if getattr(scene, "camera", None):
        c = scene.camera
        gltf["cameras"] = [{"type": "perspective", "perspective": {
            "yfov": math.radians(c["fov"]), "aspectRatio": scene.width / scene.height, "znear": 1e-4}}]
        nodes.append({"name": "camera", "camera": 0, "matrix": _look_matrix(c["position"], c["look_at"], c["up"])})
        roots.append(len(nodes) - 1)
    defs, dropped = [], []
    for light in scene.lights:
        kind = light["type"]
        if kind not in ("directional", "point", "spot"):
            dropped.append(kind)
            continue
        power = np.asarray(light.get("irradiance", light.get("intensity")), float) * np.ones(3)
        top = float(power.max()) or 1.0
        d = {"type": kind, "color": [float(x / top) for x in power], "intensity": top}
        if kind == "directional":
            node = {"matrix": _look_matrix((0, 0, 0), light["direction"], _any_up(light["direction"]))}
        else:
            node = {"translation": [float(x) for x in light["position"]]}
        if kind == "spot":
            outer = math.radians(light["cone_angle"])
            d["spot"] = {"outerConeAngle": outer, "innerConeAngle": max(0.0, outer - math.radians(
                light["falloff_angle"]))}
            node = {"matrix": _look_matrix(light["position"], np.add(light["position"], light["direction"]),
                                           _any_up(light["direction"]))}
        defs.append(d)
        nodes.append({"name": f"light{len(defs) - 1}", **node,
                      "extensions": {"KHR_lights_punctual": {"light": len(defs) - 1}}})
        roots.append(len(nodes) - 1)
    if defs:
        gltf.setdefault("extensions", {})["KHR_lights_punctual"] = {"lights": defs}
    return dropped


def _any_up(direction):
    d = np.asarray(direction, float)
    return (1.0, 0.0, 0.0) if abs(d[1]) > 0.9 * np.linalg.norm(d) else (0.0, 1.0, 0.0)


def export_gltf(scene, path, extras: bool = True) -> Path:
    """Writes `scene` (an rtsss.Scene) as a .glb: its meshes in world space with their normals (trimesh), one
    glTF material per rtsss material (gltf_material; extras=False leaves out the extras.rtsss blocks, so that
    only the extensions carry the media), the camera, and the directional, point and spot lights
    (KHR_lights_punctual). Left out, each with a warning: sphere lights and environments (glTF has none),
    textures (their mean colour is written) and shape emission."""
    import warnings

    import trimesh

    from .gltf import pack_glb, read_gltf_json
    path = Path(path)
    if path.suffix.lower() != ".glb":
        raise ValueError(f"{path}: export_gltf writes .glb files")
    sc = trimesh.Scene()
    for i, mesh in enumerate(scene.shapes):
        tm = trimesh.Trimesh(np.asarray(mesh.positions), np.asarray(mesh.indices), process=False,
                             vertex_normals=None if mesh.normals is None else np.asarray(mesh.normals))
        tm.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(name=mesh.material))
        sc.add_geometry(tm, node_name=f"shape{i}", geom_name=f"shape{i}")
    gltf, binary = read_gltf_json_bytes(sc.export(file_type="glb", include_normals=True), read_gltf_json, path)
    used = set()
    for gm in gltf.get("materials", []):
        mine = gltf_material(scene.materials[gm["name"]], gm["name"])
        if not extras:
            mine.pop("extras")
        gm.clear()
        gm.update(mine)
        used.update(mine.get("extensions", {}))
    dropped = _export_camera_and_lights(scene, gltf)
    core_only = sorted(n for n, m in scene.materials.items() if m["type"] in ("conductor", "plastic"))
    if core_only and not extras:
        warnings.warn(f"{path}: material(s) {', '.join(core_only)} are written as core glTF PBR only (extras=False): "
                      f"they read back as diffuse; only extras.rtsss carries conductor and plastic materials",
                      RuntimeWarning, stacklevel=2)
    textured = sorted(n for n, m in scene.materials.items()
                      if m.get("transmission_texture") is not None or m.get("texture") is not None)
    if textured:
        warnings.warn(f"{path}: the textures of material(s) {', '.join(textured)} are not exported: their mean "
                      f"colour is", RuntimeWarning, stacklevel=2)
    if any(np.any(np.asarray(m.emission) > 0) for m in scene.shapes):
        warnings.warn(f"{path}: emissive shapes are exported without their emission (rtsss's is per shape, "
                      f"glTF's per material)", RuntimeWarning, stacklevel=2)
    if "extensions" in gltf:
        used.add("KHR_lights_punctual")
    if used:
        gltf["extensionsUsed"] = sorted(used)
    if dropped:
        warnings.warn(f"{path}: glTF has no {', '.join(sorted(set(dropped)))} light: left out", RuntimeWarning,
                      stacklevel=2)
    path.write_bytes(pack_glb(gltf, binary))
    return path


def read_gltf_json_bytes(data: bytes, read_gltf_json, near: Path):
    """read_gltf_json of GLB bytes (through a temporary file beside `near`)."""
    tmp = near.with_name(f".{near.name}.tmp.glb")
    try:
        tmp.write_bytes(data)
        return read_gltf_json(tmp)
    finally:
        tmp.unlink(missing_ok=True)
