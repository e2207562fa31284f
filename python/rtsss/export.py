"""``rtsss.export``: rtsss scenes as Mitsuba 3 scenes (docs/mitsuba.md).

* :func:`to_mitsuba` returns a scene dict for ``mitsuba.load_dict``;
* :func:`write_mitsuba_xml` writes a Mitsuba XML scene file, the meshes as
  binary PLY files and environment images as PFM files beside it
  (``rtsss export --mitsuba SCENE -o scene.xml``).

Both work from the core scene (``scene.to_core()``, docs/core-scene.md), so
every shape is already a world-space triangle mesh (transforms baked in,
normals transformed) and every light is resolved. Neither needs Mitsuba to
build the scene description; :func:`to_mitsuba` converts the few values that
``load_dict`` wants as Mitsuba objects (transforms, images) and so imports
``mitsuba`` (a variant must be set; ``scalar_rgb`` is set if none is).

A subsurface material becomes a ``homogeneous`` medium, the ``interior`` of
its shape, with *exactly* the coefficients of ``rtsss.lib.compute_coefficients``
for the interface's index of refraction and roughness (the colour-to-albedo
map depends on both, docs/scene.md), so the material is the same medium in
both renderers.
Its surface follows the integrator option ``interface``:

==================  ===============================================================
``index_matched``   ``null`` (no interface)
``smooth_dielectric`` ``dielectric`` (int_ior = the material's ior)
``rough_dielectric``  ``roughdielectric`` (GGX, alpha = roughness^2, int_ior = ior)
``diffuse``         ``null``, with a warning: Mitsuba has no Lambertian-transmission
                    boundary (nor our GGX specular layer on top of it)
``dielectric``      ``roughdielectric``, with a warning: rtsss's Fresnel-weighted
                    Lambertian transmission is approximated by its physical
                    counterpart, randomwalk's ``rough_dielectric``
==================  ===============================================================

What Mitsuba cannot express the same way gives one ``RuntimeWarning`` each
(also listed in the result's ``warnings``); nothing is changed silently.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import warnings
import weakref
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from . import lib

#: Interfaces (integrator option ``interface``) and the ior the colour map uses with each.
INTERFACES = ("index_matched", "diffuse", "smooth_dielectric", "rough_dielectric", "dielectric")
MITSUBA_INTEGRATORS = ("volpath", "volpathmis", "path")
# Envmaps are resampled so that one of our texels spans at least this many Mitsuba rows
# (Mitsuba interpolates bilinearly; we look up the nearest texel).
ENVMAP_MIN_ROWS = 512
ENVMAP_MAX_TEXELS = 1 << 23
# Mitsuba 3 offsets a ray leaving a surface at p by about this times (1 + max|p|) along the normal
# (measured in docs/mitsuba.md through its effect on media, not read from its source).
RAY_EPSILON = 1500 * 2.0 ** -24


class ExportError(ValueError):
    """A scene that cannot be exported; the message names the field and value."""


# ------------------------------------------------------------------------------------------------ placeholders
class _Matrix:
    """A 4 x 4 object-to-world matrix (row-major) in the description."""

    def __init__(self, m):
        self.m = np.asarray(m, dtype=float).reshape(4, 4)


class _MeshFile:
    """A world-space triangle mesh to be written as PLY."""

    def __init__(self, name, positions, indices, normals, uvs):
        self.name, self.positions, self.indices, self.normals, self.uvs = name, positions, indices, normals, uvs


class _Image:
    """A linear RGB image (H, W, 3) to be written as PFM (or handed over as a Bitmap)."""

    def __init__(self, name, array):
        self.name, self.array = name, np.ascontiguousarray(array, dtype=np.float32)


def _rgb(c):
    c = np.broadcast_to(np.asarray(c, dtype=float), (3,))
    return {"type": "rgb", "value": [float(x) for x in c]}


def _rotate_y(degrees):
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]], float)


def _look_at(origin, target, up):
    """Mitsuba's look-at frame (its sensor and spot light look down local +Z, +Y up),
    as a matrix, built here so that the XML and the dict carry the same numbers.
    The local +X axis is cross(up, dir): Mitsuba's own look_at convention
    (checked by tests/test_export_mitsuba.py: image orientation)."""
    o, t, u = (np.asarray(v, float) for v in (origin, target, up))
    d = t - o
    d /= np.linalg.norm(d)
    left = np.cross(u, d)
    n = np.linalg.norm(left)
    if n < 1e-12:
        raise ExportError(f"up = {list(map(float, up))} is parallel to the view direction")
    left /= n
    new_up = np.cross(d, left)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = left, new_up, d, o
    return m


def _any_perpendicular(d):
    d = np.asarray(d, float)
    a = np.array([0.0, 1.0, 0.0]) if abs(d[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    return np.cross(d, a)


# ------------------------------------------------------------------------------------------------ the description
class _Exporter:
    def __init__(self, core, options, interface, integrator, max_depth, spp, length_scale=1.0):
        self.core, self.options, self.k = core, options, float(length_scale)
        self.interface = interface
        self.warnings: list[str] = []
        self.integrator, self.max_depth, self.spp = integrator, max_depth, spp

    def warn(self, message):
        if message not in self.warnings:
            self.warnings.append(message)
            warnings.warn(f"Mitsuba export: {message}", RuntimeWarning, stacklevel=4)

    # -- top level
    def build(self) -> dict:
        core = self.core
        out = {"type": "scene"}
        has_volume = any(m["type"] == "subsurface" or (m["type"] == "dielectric" and _absorbs(m))
                         for m in core["materials"])
        if self.integrator not in MITSUBA_INTEGRATORS:
            raise ExportError(f"integrator = {self.integrator!r}: expected one of {', '.join(MITSUBA_INTEGRATORS)}")
        if self.max_depth is None:
            # Mitsuba counts every scattering event in a medium as a bounce, our max_depth counts surface
            # bounces only (the walk inside is bounded by max_scatter), so with media there is no limit.
            ours = int(self.options.get("max_depth", 8))
            self.max_depth = -1 if has_volume else ours + 2
        integ = {"type": self.integrator, "max_depth": int(self.max_depth)}
        if has_volume and self.integrator == "path":
            self.warn("integrator 'path' ignores media: subsurface materials render as their boundary only, "
                      "and dielectric ones without their absorption")
        out["integrator"] = integ
        out["sensor"] = self.sensor(core["camera"])
        for i, m in enumerate(core["meshes"]):
            out[f"shape_{i}"] = self.shape(i, m)
        for i, light in enumerate(core["lights"]):
            out[f"light_{i}"] = self.light(i, light)
        return out

    def sensor(self, cam):
        dist = self.k * float(np.linalg.norm(np.subtract(cam["look_at"], cam["position"])))
        return {
            "type": "perspective",
            "fov": float(cam["fov"]),
            "fov_axis": "y",  # ours is the vertical field of view (docs/scene.md, camera); Mitsuba's default is x
            "near_clip": 1e-4 * dist, "far_clip": 1e7 * dist,
            "to_world": _Matrix(_look_at(self.p(cam["position"]), self.p(cam["look_at"]), cam["up"])),
            "film": {"type": "hdrfilm", "width": int(cam["width"]), "height": int(cam["height"]),
                     "pixel_format": "rgb", "rfilter": {"type": "box"}},  # ours: box pixels (Mitsuba: gaussian)
            "sampler": {"type": "independent", "sample_count": int(self.spp)},
        }

    def p(self, x):
        """A position (or an array of them) in Mitsuba's units."""
        return np.asarray(x, np.float64) * self.k

    # -- materials
    def bsdf(self, mid, m, where):
        t = m["type"]
        if t == "diffuse":
            if m.get("texture") is not None:
                return {"type": "diffuse", "reflectance": {"type": "bitmap", "_image": _Image(f"texture_{mid}",
                                                          m["texture"]), "raw": True}}
            return {"type": "diffuse", "reflectance": _rgb(m["color"])}
        if t == "conductor":
            self.warn(f"{where}: conductor uses Schlick's Fresnel with F0 = color; exported as Mitsuba "
                      f"{'roughconductor' if m['roughness'] > 0 else 'conductor'} with material 'none' "
                      "(Fresnel 1) times specular_reflectance = color, exact at normal incidence only")
            if m["roughness"] <= 0:
                return {"type": "conductor", "material": "none", "specular_reflectance": _rgb(m["color"])}
            return {"type": "roughconductor", "distribution": "ggx", "alpha": _alpha(m["roughness"]),
                    "material": "none", "specular_reflectance": _rgb(m["color"])}
        if t == "plastic":
            self.warn(f"{where}: plastic exported as Mitsuba (rough)plastic: the same layers (GGX coat of ior over "
                      "a Lambertian base), but Mitsuba's coupling of coat and base differs from ours")
            b = {"type": "roughplastic" if m["roughness"] > 0 else "plastic", "int_ior": float(m["ior"]),
                 "ext_ior": 1.0, "diffuse_reflectance": _rgb(m["color"]), "nonlinear": False}
            if m["roughness"] > 0:
                b.update(distribution="ggx", alpha=_alpha(m["roughness"]))
            return b
        if t == "subsurface":
            return self.boundary(m, where)
        if t == "dielectric":   # the same GGX single-scattering interface (roughness 0: Mitsuba's smooth one)
            if m["roughness"] <= 0:
                return {"type": "dielectric", "int_ior": float(m["ior"]), "ext_ior": 1.0}
            return {"type": "roughdielectric", "distribution": "ggx", "alpha": _alpha(m["roughness"]),
                    "int_ior": float(m["ior"]), "ext_ior": 1.0}
        raise ExportError(f"{where}.type = {t!r}: no Mitsuba counterpart")

    def boundary(self, m, where):
        i = self.interface
        if i == "index_matched":
            return {"type": "null"}
        if i == "diffuse":
            self.warn(f"{where}: interface 'diffuse' (Lambertian transmission) has no Mitsuba counterpart; "
                      "exported as 'null' (index matched, light goes straight in and out), without the GGX "
                      "specular layer")
            return {"type": "null"}
        if i == "smooth_dielectric":
            return {"type": "dielectric", "int_ior": float(m["ior"]), "ext_ior": 1.0}
        if i == "dielectric":
            self.warn(f"{where}: interface 'dielectric' (rtsss's Fresnel-weighted Lambertian transmission) is "
                      "exported as its physical counterpart, randomwalk's 'rough_dielectric' (Mitsuba "
                      "roughdielectric, GGX); our energy compensation of the rough interface is not in Mitsuba")
        elif m["roughness"] > 0:
            self.warn(f"{where}: interface 'rough_dielectric' scales its lobes to carry what the whole GGX "
                      "microsurface reflects or transmits (energy compensation, docs/renderer.md); Mitsuba's "
                      "roughdielectric is single-scattering and loses that light")
        if m["roughness"] <= 0:
            return {"type": "dielectric", "int_ior": float(m["ior"]), "ext_ior": 1.0}
        return {"type": "roughdielectric", "distribution": "ggx", "alpha": _alpha(m["roughness"]),
                "int_ior": float(m["ior"]), "ext_ior": 1.0}

    def medium(self, m, where):
        ior = float(m["ior"]) if self.interface in ("smooth_dielectric", "rough_dielectric", "dielectric") else 1.0
        tc = np.asarray(m["transmission_color"], float)
        if m.get("transmission_texture") is not None:
            tex = np.asarray(m["transmission_texture"], float)
            tc = tex.reshape(-1, 3).mean(axis=0)
            self.warn(f"{where}.transmission_color: a texture cannot set a Mitsuba homogeneous medium; "
                      f"exported with the texture's mean {[round(float(x), 4) for x in tc]}")
        rough = float(m["roughness"]) if self.interface in ("rough_dielectric", "dielectric") else 0.0
        k = lib.compute_coefficients(transmission_color=tc, scattering_color=m["scattering_color"],
                                     scale=float(m["scale"]), anisotropy=float(m["anisotropy"]), ior=ior,
                                     roughness=rough)
        sigma_t = np.asarray(k.sigma_t, float).ravel() / self.k
        mfp = 1.0 / float(sigma_t.max())
        if RAY_EPSILON / mfp > 1e-3:
            self.warn(f"{where}.scale: the shortest mean free path is {mfp:.3g} Mitsuba units; Mitsuba moves every "
                      f"ray origin off a surface by about {RAY_EPSILON:.1e} x (1 + |position|) units, "
                      f"{RAY_EPSILON / mfp:.2g} mfp or more here, which darkens media (docs/mitsuba.md: 3-8% on "
                      "a millimetre slab); pass length_scale so that a mean free path is ~1 unit")
        albedo = np.asarray(k.albedo, float).ravel()
        # Mitsuba reads an rgb sigma_t as a reflectance (each channel in [0, 1]): the colour is sigma_t / max,
        # and the medium's scale is the max.
        top = float(sigma_t.max())
        return {"type": "homogeneous", "sigma_t": _rgb(sigma_t / top), "albedo": _rgb(albedo), "scale": top,
                "phase": {"type": "hg", "g": float(m["anisotropy"])}}

    def absorbing_medium(self, m):
        """A dielectric's Beer-Lambert inside: a homogeneous medium that only absorbs (albedo 0), sigma_t the
        material's -ln(attenuation_color) / attenuation_distance per Mitsuba unit."""
        sigma_a = -np.log(np.asarray(m["attenuation_color"], float)) / float(m["attenuation_distance"]) / self.k
        top = float(sigma_a.max())
        # A channel that does not absorb gets 1e-6 of the largest: Mitsuba's chromatic media sample distances by
        # one channel and divide by the others' density, and a density of 0 gave NaN (volpath) or half the
        # light (volpathmis) on a clear channel. 1e-6 of the strongest absorption is far below any test's noise.
        sigma_a = np.maximum(sigma_a, 1e-6 * top)
        return {"type": "homogeneous", "sigma_t": _rgb(sigma_a / top), "albedo": _rgb(0.0), "scale": top}

    # -- shapes
    def shape(self, i, mesh):
        where = f"meshes[{i}]"
        mats = self.core["materials"]
        mid = int(mesh["material"])
        m = mats[mid]
        normals, uvs = mesh.get("normals"), mesh.get("uvs")
        s = {"type": "ply", "_mesh": _MeshFile(f"mesh_{i}", self.p(mesh["positions"]), mesh["indices"], normals, uvs)}
        if normals is None:
            s["face_normals"] = True  # ours: a mesh without normals is flat shaded; Mitsuba would smooth it
        emission = np.asarray(mesh.get("emission", (0, 0, 0)), float)
        mwhere = f"materials[{mid}]"
        if np.any(emission > 0):
            s["emitter"] = {"type": "area", "radiance": _rgb(emission)}
            s["bsdf"] = {"type": "diffuse", "reflectance": _rgb(0.0)}  # ours: emitters are black
            if mesh.get("two_sided"):
                self.warn(f"{where}.two_sided: Mitsuba's area lights emit from the front face only; "
                          "exported one-sided")
            return s
        s["bsdf"] = self.bsdf(mid, m, mwhere)
        if m["type"] == "subsurface":
            s["interior"] = self.medium(m, mwhere)
        elif m["type"] == "dielectric" and _absorbs(m):
            s["interior"] = self.absorbing_medium(m)
        return s

    # -- lights
    def light(self, i, light):
        where = f"lights[{i}]"
        t = light["type"]
        if t == "directional":
            return {"type": "directional", "direction": _vec(light["direction"]),
                    "irradiance": _rgb(light["irradiance"])}
        if t == "point":
            # intensity / distance^2 is the irradiance: lengths times k, intensity times k^2
            return {"type": "point", "position": _vec(self.p(light["position"])),
                    "intensity": _rgb(np.asarray(light["intensity"], float) * self.k ** 2)}
        if t == "spot":
            cone, fall = float(light["cone_angle"]), float(light["falloff_angle"])
            if fall > 0:
                self.warn(f"{where}.falloff_angle = {fall:g}: our spot fades by a smoothstep in cos(angle) over the "
                          "edge, Mitsuba's linearly in the angle; the same inside cone_angle - falloff_angle and "
                          "outside cone_angle")
            p = self.p(light["position"])
            d = np.asarray(light["direction"], float)
            return {"type": "spot", "intensity": _rgb(np.asarray(light["intensity"], float) * self.k ** 2),
                    "cutoff_angle": cone,
                    "beam_width": cone - fall,
                    "to_world": _Matrix(_look_at(p, p + d, _any_perpendicular(d)))}
        if t == "sphere":
            return {"type": "sphere", "center": _vec(self.p(light["center"])), "radius": self.k * float(light["radius"]),
                    "emitter": {"type": "area", "radiance": _rgb(light["radiance"])},
                    "bsdf": {"type": "diffuse", "reflectance": _rgb(0.0)}}
        if t == "constant":
            return {"type": "constant", "radiance": _rgb(light["radiance"])}
        if t == "envmap":
            return {"type": "envmap", "_image": _Image(f"envmap_{i}", envmap_image(light["image"])),
                    "scale": float(light["strength"]),
                    "to_world": _Matrix(_rotate_y(float(light["rotation"]) + 180.0))}
        raise ExportError(f"{where}.type = {t!r}: no Mitsuba counterpart")


def _alpha(roughness):
    """GGX alpha = roughness^2 (include/rtsss/microfacet.h, roughness_to_alpha)."""
    return float(max(roughness * roughness, 1e-4))


def _vec(v):
    return [float(x) for x in np.asarray(v, float).ravel()[:3]]


def envmap_image(image) -> np.ndarray:
    """Our lat-long image resampled for Mitsuba's envmap.

    Ours (docs/core-scene.md) looks up the nearest texel, texel centres at
    ``(x + 1/2) / W`` and ``(y + 1/2) / H``. Mitsuba's envmap interpolates
    bilinearly, with column centres at ``(x + 1/2) / W`` but its first and
    last rows *on* the poles (row y at ``v = y / (H - 1)``), measured by
    tests/test_export_mitsuba.py. So each of our texels becomes an f x f
    block (f chosen so that a texel spans >= ENVMAP_MIN_ROWS / H rows), and
    the image gets f*H + 1 rows, row j holding our row floor(j / f): Mitsuba
    then sees our piecewise-constant map except within 1/(f*H) of a texel
    edge."""
    img = np.asarray(image, np.float32)
    h, w = img.shape[:2]
    f = max(1, math.ceil(ENVMAP_MIN_ROWS / h))
    while f > 1 and (f * h + 1) * f * w > ENVMAP_MAX_TEXELS:
        f -= 1
    rows = np.minimum(np.arange(f * h + 1) // f, h - 1)
    cols = np.arange(f * w) // f
    return np.ascontiguousarray(img[rows][:, cols])


# ------------------------------------------------------------------------------------------------ the entry points
def _core_of(scene):
    core = scene.to_core() if hasattr(scene, "to_core") else scene
    opts = dict(getattr(scene, "integrator_options", None) or {})
    return core, opts


def _describe(scene, interface, integrator, max_depth, spp, length_scale=1.0):
    core, opts = _core_of(scene)
    if interface is None:
        interface = opts.get("interface", opts.get("boundary", "diffuse"))
    if interface not in INTERFACES:
        raise ExportError(f"interface = {interface!r}: expected one of {', '.join(INTERFACES)}")
    if spp is None:
        spp = int(getattr(scene, "spp", 16))
    if int(spp) < 1:
        raise ExportError(f"spp = {spp!r} is out of range: expected an integer >= 1")
    if not (np.isfinite(length_scale) and length_scale > 0):
        raise ExportError(f"length_scale = {length_scale!r} is out of range: expected finite, > 0")
    ex = _Exporter(core, opts, interface, integrator, max_depth, int(spp), length_scale)
    return ex.build(), ex.warnings


class MitsubaScene(dict):
    """The dict :func:`to_mitsuba` returns: a ``mitsuba.load_dict`` scene, plus
    ``warnings`` (what was approximated) and ``directory`` (where its PLY files are)."""

    warnings: list
    directory: str


def _absorbs(m) -> bool:
    """Whether a dielectric material absorbs inside (an attenuation_color below 1)."""
    return bool(np.any(np.asarray(m["attenuation_color"], float) < 1.0))


def to_mitsuba(scene, *, interface=None, integrator="volpathmis", max_depth=None, spp=None, directory=None,
               length_scale=1.0) -> dict:
    """``scene`` (an ``rtsss.Scene``, or anything with ``to_core()``, or a core dict)
    as a Mitsuba 3 scene dict for ``mitsuba.load_dict``.

    ``interface``: the subsurface boundary (default: the scene's integrator
    option, else ``diffuse``). ``integrator``: ``volpath`` (default),
    ``volpathmis`` or ``path``. ``max_depth``: Mitsuba's (default: -1, no
    limit, when there are media, whose scattering events Mitsuba counts as
    bounces; else ours + 2). ``spp``: the sampler's sample count (default
    the scene's). ``length_scale``: Mitsuba units per scene unit (every
    length times it, media's coefficients divided by it, point and spot
    intensities times its square, so the image is the same); Mitsuba's ray
    offsets are not scale-invariant, so media want a mean free path of about
    one unit (docs/mitsuba.md). The meshes are written as PLY files into ``directory``
    (default: a temporary folder removed when the returned dict is garbage
    collected); ``mitsuba.load_dict`` reads them.
    """
    import mitsuba as mi

    if mi.variant() is None:
        mi.set_variant("scalar_rgb")
    desc, warned = _describe(scene, interface, integrator, max_depth, spp, length_scale)
    temp = directory is None
    folder = Path(tempfile.mkdtemp(prefix="rtsss-mitsuba-") if temp else directory)
    folder.mkdir(parents=True, exist_ok=True)

    def convert(v):
        if isinstance(v, dict):
            out = {}
            for k, x in v.items():
                if k == "_mesh":
                    path = folder / f"{x.name}.ply"
                    write_ply(path, x.positions, x.indices, x.normals, x.uvs)
                    out["filename"] = str(path)
                elif k == "_image":
                    out["bitmap"] = mi.Bitmap(x.array)
                else:
                    out[k] = convert(x)
            return out
        if isinstance(v, _Matrix):
            return mi.ScalarTransform4f(v.m.tolist())
        return v

    result = MitsubaScene(convert(desc))
    result.warnings, result.directory = warned, str(folder)
    if temp:
        weakref.finalize(result, shutil.rmtree, str(folder), True)
    return result


def write_mitsuba_xml(scene, path, *, force=False, interface=None, integrator="volpathmis", max_depth=None,
                      spp=None, length_scale=1.0) -> list:
    """Writes ``scene`` as a Mitsuba 3 XML file ``path``, its meshes as
    ``<stem>_meshes/mesh_<i>.ply`` and images as ``.pfm`` beside it (the same
    description as :func:`to_mitsuba`; Mitsuba itself is not needed).
    Refuses to overwrite existing files unless ``force``. Returns the
    written paths (the XML first) and the warnings: ``(paths, warnings)``."""
    path = Path(path)
    if path.suffix.lower() != ".xml":
        raise ExportError(f"{path}: the output is a Mitsuba XML file and must end in .xml")
    desc, warned = _describe(scene, interface, integrator, max_depth, spp, length_scale)
    folder = path.parent / f"{path.stem}_meshes"
    files = []

    def collect(v):
        if isinstance(v, dict):
            for x in v.values():
                collect(x)
            if "_mesh" in v:
                files.append(folder / f"{v['_mesh'].name}.ply")
            if "_image" in v:
                files.append(folder / f"{v['_image'].name}.pfm")

    collect(desc)
    if not force:
        for p in [path, *files]:
            if p.exists():
                raise ExportError(f"{p}: already exists (use --force / force=True to overwrite)")
    path.parent.mkdir(parents=True, exist_ok=True)
    if files:
        folder.mkdir(parents=True, exist_ok=True)
    lines = ['<?xml version="1.0" encoding="utf-8"?>', "<!-- exported by rtsss (rtsss.export, docs/mitsuba.md) -->",
             '<scene version="3.0.0">']
    for key, value in desc.items():
        if key != "type":
            lines += _xml_element(key, value, folder, path.parent, 1, top=True)
    lines.append("</scene>")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return [path, *files], warned


# Mitsuba XML tags by plugin type.
_TAGS = {"perspective": "sensor", "hdrfilm": "film", "box": "rfilter", "independent": "sampler",
         "volpath": "integrator", "volpathmis": "integrator", "path": "integrator", "ply": "shape",
         "sphere": "shape", "diffuse": "bsdf", "null": "bsdf", "dielectric": "bsdf", "roughdielectric": "bsdf",
         "conductor": "bsdf", "roughconductor": "bsdf", "plastic": "bsdf", "roughplastic": "bsdf",
         "homogeneous": "medium", "hg": "phase", "area": "emitter", "point": "emitter", "spot": "emitter",
         "directional": "emitter", "constant": "emitter", "envmap": "emitter", "bitmap": "texture"}
_POINTS = {"position", "center"}
_VECTORS = {"direction"}


def _num(x):
    return repr(float(x))


def _xml_element(name, value, folder, base, depth, top=False):
    pad = "    " * depth
    if isinstance(value, dict) and value.get("type") == "rgb":
        return [f'{pad}<rgb name={quoteattr(name)} value="{", ".join(_num(v) for v in value["value"])}"/>']
    if isinstance(value, dict):
        t = value["type"]
        tag = _TAGS[t]
        attr = f' id={quoteattr(name)}' if top else f' name={quoteattr(name)}'
        out = [f"{pad}<{tag} type={quoteattr(t)}{attr}>"]
        for k, v in value.items():
            if k == "type":
                continue
            if k == "_mesh":
                rel = os.path.relpath(folder / f"{v.name}.ply", base)
                write_ply(folder / f"{v.name}.ply", v.positions, v.indices, v.normals, v.uvs)
                out.append(f'{pad}    <string name="filename" value={quoteattr(rel)}/>')
            elif k == "_image":
                rel = os.path.relpath(folder / f"{v.name}.pfm", base)
                write_pfm(folder / f"{v.name}.pfm", v.array)
                out.append(f'{pad}    <string name="filename" value={quoteattr(rel)}/>')
            else:
                out += _xml_element(k, v, folder, base, depth + 1)
        out.append(f"{pad}</{tag}>")
        return out
    if isinstance(value, _Matrix):
        vals = " ".join(_num(x) for x in value.m.ravel())
        return [f"{pad}<transform name={quoteattr(name)}>", f'{pad}    <matrix value="{vals}"/>', f"{pad}</transform>"]
    if isinstance(value, bool):
        return [f'{pad}<boolean name={quoteattr(name)} value="{"true" if value else "false"}"/>']
    if isinstance(value, (int, np.integer)):
        return [f'{pad}<integer name={quoteattr(name)} value="{int(value)}"/>']
    if isinstance(value, (float, np.floating)):
        return [f'{pad}<float name={quoteattr(name)} value="{_num(value)}"/>']
    if isinstance(value, str):
        return [f"{pad}<string name={quoteattr(name)} value={quoteattr(value)}/>"]
    if isinstance(value, list) and len(value) == 3:
        tag = "point" if name in _POINTS else "vector"
        x, y, z = (_num(v) for v in value)
        return [f'{pad}<{tag} name={quoteattr(name)} x="{x}" y="{y}" z="{z}"/>']
    raise ExportError(f"{name} = {value!r}: cannot write as Mitsuba XML")  # pragma: no cover - a bug of ours


# ------------------------------------------------------------------------------------------------ files
def write_ply(path, positions, indices, normals=None, uvs=None):
    """A binary little-endian PLY: float x y z [nx ny nz] [u v], faces as uchar/int lists."""
    p = np.asarray(positions, "<f4").reshape(-1, 3)
    cols, names = [p], ["x", "y", "z"]
    if normals is not None:
        cols.append(np.asarray(normals, "<f4").reshape(-1, 3))
        names += ["nx", "ny", "nz"]
    if uvs is not None:
        cols.append(np.asarray(uvs, "<f4").reshape(-1, 2))
        names += ["u", "v"]
    verts = np.ascontiguousarray(np.concatenate(cols, axis=1), "<f4")
    f = np.asarray(indices, "<i4").reshape(-1, 3)
    faces = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"], faces["i"] = 3, f
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(p)}",
              *[f"property float {n}" for n in names], f"element face {len(f)}",
              "property list uchar int vertex_indices", "end_header"]
    with open(path, "wb") as fh:
        fh.write(("\n".join(header) + "\n").encode("ascii"))
        fh.write(verts.tobytes())
        fh.write(faces.tobytes())


def write_pfm(path, image):
    """A colour PFM (little-endian float32; PFM stores the bottom row first)."""
    img = np.ascontiguousarray(np.asarray(image, "<f4")[::-1])
    h, w = img.shape[:2]
    with open(path, "wb") as fh:
        fh.write(f"PF\n{w} {h}\n-1.0\n".encode("ascii"))
        fh.write(img.tobytes())

