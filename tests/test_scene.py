"""Tests of the scene front end (rtsss.scene): the JSON/dict schema and its
error messages, transforms, primitives, mesh files, glTF scenes and the core
scene handed to the renderer (docs/core-scene.md)."""

import importlib.util
import json
import math
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from rtsss import scene as scene_module
from rtsss.scene import Scene, SceneError, closure, load_scene, signed_volume

trimesh = pytest.importorskip("trimesh")
Image = pytest.importorskip("PIL.Image")

REPO = Path(__file__).resolve().parents[1]
ASSETS = Path(__file__).resolve().parents[2] / "shared" / "assets"
needs_assets = pytest.mark.skipif(not ASSETS.exists(), reason="shared test assets not present")
needs_imageio = pytest.mark.skipif(importlib.util.find_spec("rtsss.imageio") is None, reason="rtsss.imageio missing")

BOX_POSITIONS = [[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
BOX_INDICES = trimesh.creation.box().faces  # outward winding, same vertex order as BOX_POSITIONS


def base_dict():
    """A small valid scene: a subsurface sphere on a diffuse floor."""
    return {
        "camera": {"position": [0, 1, 5], "look_at": [0, 0, 0]},
        "film": {"width": 64, "height": 48, "spp": 4},
        "integrator": {"type": "rtsss", "max_depth": 4},
        "materials": {
            "skin": {"type": "subsurface", "transmission_color": [0.85, 0.55, 0.45],
                     "scattering_color": [1.0, 0.35, 0.2], "scale": 0.01},
            "floor": {"type": "diffuse", "color": 0.5},
        },
        "shapes": [
            {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "skin", "subdivisions": 2},
            {"type": "plane", "size": [4, 4], "material": "floor"},
        ],
        "lights": [{"type": "directional", "direction": [0, -1, -1], "irradiance": 2.0}],
    }


def load(d, **kw):
    """Scene.from_dict with warnings turned into nothing (they are tested separately)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Scene.from_dict(d, **kw)


def mutated(path_and_value):
    """base_dict() with one change: ("a.b[0].c", value) or a callable."""
    d = base_dict()
    if callable(path_and_value):
        path_and_value(d)
        return d
    path, value = path_and_value
    keys = [int(k) if k.isdigit() else k for k in re.findall(r"[^.\[\]]+", path)]
    target = d
    for k in keys[:-1]:
        target = target[k]
    target[keys[-1]] = value
    return d


def inline_mesh(**kw):
    return {"type": "mesh", "positions": BOX_POSITIONS, "indices": BOX_INDICES.tolist(), "material": "floor", **kw}


def write_glb(path, gltf_edit=None, meshes=None):
    """A .glb written by trimesh, its JSON chunk optionally edited."""
    sc = trimesh.Scene()
    for name, mesh, matrix in meshes or []:
        sc.add_geometry(mesh, node_name=name, geom_name=name, transform=matrix)
    path.write_bytes(sc.export(file_type="glb"))
    if gltf_edit is not None:   # trimesh does not write material extras: edit the JSON chunk
        gltf, binary = scene_module.read_gltf_json(path)
        gltf_edit(gltf)
        path.write_bytes(scene_module.pack_glb(gltf, binary))
    return path


def pbr(name, color=(1, 1, 1, 1), texture=None):
    return trimesh.visual.material.PBRMaterial(name=name, baseColorFactor=list(color), baseColorTexture=texture)


def textured_box(material, uv=True):
    box = trimesh.creation.box()
    uvs = np.random.default_rng(0).random((len(box.vertices), 2)) if uv else None
    box.visual = trimesh.visual.TextureVisuals(uv=uvs, material=material)
    return box


# ===================================================================== errors
ERRORS = [
    (("shapes[0].material", "skn"), r"^shapes\[0\]\.material: unknown material 'skn' \(known: skin, floor\)$"),
    (("film.width", 0), r"^film\.width = 0 is out of range: expected an integer in \[1, 16384\]$"),
    (("film.height", 20000), r"^film\.height = 20000 is out of range: expected an integer in \[1, 16384\]$"),
    (("film.width", "512"), r"^film\.width = '512': expected an integer in \[1, 16384\]$"),
    (("film.width", 512.0), r"^film\.width = 512\.0: expected an integer in \[1, 16384\]$"),
    (("film", {"width": 16384, "height": 16384}), r"^film: .*268435456 pixels is an absurd resolution"),
    (("film.spp", 0), r"^film\.spp = 0 is out of range: expected an integer in \[1, 1000000\]$"),
    (("film.spp", 2_000_000), r"^film\.spp = 2000000 is out of range"),
    (("film.spp", True), r"^film\.spp = true: expected an integer"),
    (("materials.skin.scattering_color", [1, -0.5, 1]),
     r"^materials\.skin\.scattering_color\[1\] = -0\.5 is out of range: expected finite, > 0$"),
    (("materials.skin.transmission_color", 1.5),
     r"^materials\.skin\.transmission_color\[0\] = 1\.5 is out of range: expected finite, in \[0, 1\]$"),
    (("materials.skin.scale", float("nan")), r"^materials\.skin\.scale = nan is out of range: expected finite, > 0$"),
    (("materials.skin.anisotropy", 1.0),
     r"^materials\.skin\.anisotropy = 1 is out of range: expected finite, in \(-1, 1\)"),
    (("materials.skin.roughness", 1.5),
     r"^materials\.skin\.roughness = 1\.5 is out of range: expected finite, in \[0, 1\]$"),
    (("materials.skin.ior", 0.9), r"^materials\.skin\.ior = 0\.9 is out of range: expected finite, in \[1, 3\]$"),
    (("materials.skin.ior", float("inf")), r"^materials\.skin\.ior = inf is out of range"),
    (("materials.skin.scatering_color", 1),
     r"^materials\.skin: unknown key 'scatering_color' \(did you mean 'scattering_color'\?\)$"),
    (("materials.floor.type", "difuse"),
     r"^materials\.floor\.type = 'difuse': expected one of .*\(did you mean 'diffuse'\?\)$"),
    (("materials.floor", {"color": 0.5}), r"^materials\.floor: missing required key 'type'"),
    (("materials.floor.color", [0.5, 0.5]),
     r"^materials\.floor\.color = \[0\.5, 0\.5\]: expected a number or a list of 3 numbers$"),
    (("materials.floor.color", 1.2), r"^materials\.floor\.color = 1\.2 is out of range: expected finite, in \[0, 1\]$"),
    (("materials.floor.color", {"texture": "nope.png"}),
     r"^materials\.floor\.color\.texture: no such file '.*nope\.png'$"),
    (("materials.metal", {"type": "conductor", "roughness": -0.1}),
     r"^materials\.metal\.roughness = -0\.1 is out of range"),
    (("materials.my skin", {"type": "plastic", "ior": 5}), r'^materials\["my skin"\]\.ior = 5 is out of range'),
    (("camera.fvo", 30), r"^camera: unknown key 'fvo' \(did you mean 'fov'\?\)$"),
    (("camera.zoom", 30), r"^camera: unknown key 'zoom' \(known: position, look_at, up, fov\)$"),
    (("camera.fov", 0), r"^camera\.fov = 0 is out of range: expected finite, in \(0, 180\)$"),
    (("camera.fov", 180), r"^camera\.fov = 180 is out of range"),
    (("camera.fov", float("nan")), r"^camera\.fov = nan is out of range"),
    (("camera.look_at", [0, 1, 5]),
     r"^camera\.look_at = \[0, 1, 5\] is out of range: expected a point different from camera\.position$"),
    (("camera.up", [0, -2, -10]), r"^camera\.up = \[0, -2, -10\] is out of range: expected a direction not parallel"),
    (("camera.up", [0, 0, 0]), r"^camera\.up = \[0, 0, 0\] is out of range: expected a non-zero vector$"),
    (("camera.position", "abc"), r"^camera\.position = 'abc': expected a list of 3 numbers$"),
    (("camera.position", [0, 1]), r"^camera\.position = \[0, 1\]: expected a list of 3 numbers$"),
    (("camera.position", [0, float("inf"), 1]),
     r"^camera\.position\[1\] = inf is out of range: expected a finite number$"),
    (("camera.position", None), r"^camera\.position = null: expected a list of 3 numbers$"),
    (("camera", {"position": [0, 0, 1]}), r"^camera: missing required key 'look_at'$"),
    (("camera", [0, 0, 1]), r"^camera = \[0, 0, 1\]: expected an object$"),
    (("lihgts", []), r"^scene: unknown key 'lihgts' \(did you mean 'lights'\?\)$"),
    (("shapes", []), r"^shapes: expected at least one shape$"),
    (("shapes", {"type": "sphere"}), r"^shapes = \{\.\.\.\}: expected a list$"),
    (lambda d: d.pop("shapes"), r"^scene: missing required key 'shapes'$"),
    (("shapes[0].type", "cube"), r"^shapes\[0\]\.type = 'cube': expected one of 'mesh', 'sphere', 'plane'$"),
    (("shapes[0].type", "sphre"), r"\(did you mean 'sphere'\?\)$"),
    (("shapes[0].radius", 0), r"^shapes\[0\]\.radius = 0 is out of range: expected finite, > 0$"),
    (("shapes[0].radius", -1.5), r"^shapes\[0\]\.radius = -1\.5 is out of range"),
    (("shapes[0].subdivisions", 9),
     r"^shapes\[0\]\.subdivisions = 9 is out of range: expected an integer in \[0, 8\]$"),
    (("shapes[0].emission", [1, float("nan"), 0]),
     r"^shapes\[0\]\.emission\[1\] = nan is out of range: expected finite, >= 0$"),
    (("shapes[1].size", [4, 0]), r"^shapes\[1\]\.size\[1\] = 0 is out of range: expected finite, > 0$"),
    (("shapes[1].transform", {"scale": 0}),
     r"^shapes\[1\]\.transform\.scale = 0 is out of range: expected finite, != 0$"),
    (("shapes[1].transform", {"rotate": [0, 90]}),
     r"^shapes\[1\]\.transform\.rotate = \[0, 90\]: expected a list of 3 numbers$"),
    (("shapes[1].transform", {"matrix": np.zeros((4, 4))}),
     r"^shapes\[1\]\.transform\.matrix\[3\] = \[0\.0, 0\.0, 0\.0, 0\.0\] is out of range: expected \[0, 0, 0, 1\]"),
    (("shapes[1].transform", {"matrix": np.diag([1.0, 0.0, 1.0, 1.0])}),
     r"^shapes\[1\]\.transform\.matrix = .*singular"),
    (("shapes[1].transform", {"matrix": np.eye(4), "translate": [0, 1, 0]}),
     r"^shapes\[1\]\.transform: 'matrix' cannot be combined"),
    (("shapes[1].transform", {"translation": [0, 1, 0]}),
     r"^shapes\[1\]\.transform: unknown key 'translation' \(did you mean 'translate'\?\)$"),
    (("shapes[1]", inline_mesh(indices=[[0, 1, 17]])), r"^shapes\[1\]\.indices: index 17 out of range for 8 vertices$"),
    (("shapes[1]", inline_mesh(indices=[[0, -1, 2]])), r"^shapes\[1\]\.indices: index -1 out of range for 8 vertices$"),
    (("shapes[1]", inline_mesh(indices=[[0, 1.0, 2]])),
     r"^shapes\[1\]\.indices = \[\[0, 1\.0, 2\]\]|^shapes\[1\]\.indices = .*expected an M x 3 array of integers$"),
    (("shapes[1]", inline_mesh(indices=[])), r"^shapes\[1\]: the mesh has no triangles$"),
    (("shapes[1]", inline_mesh(indices=[[0, 1, 1], [2, 2, 2]])),
     r"^shapes\[1\]: the mesh has no triangles \(all 2 are degenerate\)$"),
    (("shapes[1]", inline_mesh(positions=[[0, 0, 0], [1, 0]], indices=[[0, 1, 0]])),
     r"^shapes\[1\]\.positions = .*expected an N x 3 array of numbers$"),
    (("shapes[1]", inline_mesh(positions=np.full((8, 3), np.nan))),
     r"^shapes\[1\]\.positions\[0\]\[0\] = nan is out of range: expected a finite number$"),
    (("shapes[1]", inline_mesh(normals=np.ones((7, 3)))),
     r"^shapes\[1\]\.normals = array of shape \(7, 3\): expected 8 rows, one per vertex$"),
    (("shapes[1]", inline_mesh(normals=np.zeros((8, 3)))),
     r"^shapes\[1\]\.normals\[0\] = \[0\.0, 0\.0, 0\.0\] is out of range: expected a non-zero vector$"),
    (("shapes[1]", inline_mesh(uvs=np.zeros((8, 3)))),
     r"^shapes\[1\]\.uvs = array of shape \(8, 3\): expected an N x 2 array of numbers$"),
    (("shapes[1]", inline_mesh(file="x.obj")), r"^shapes\[1\]: give either 'file' or inline arrays, not both"),
    (("shapes[1]", {"type": "mesh", "material": "floor"}),
     r"^shapes\[1\]: missing required key 'positions' \(a mesh needs 'file'"),
    (("shapes[1]", {"type": "mesh", "file": "missing.obj", "material": "floor"}),
     r"^shapes\[1\]\.file: no such file '/.*missing\.obj'$"),
    (("shapes[1]", {"type": "mesh", "file": "x.stl", "material": "floor"}),
     r"^shapes\[1\]\.file = 'x\.stl': expected a \.obj, \.ply, \.gltf, \.glb mesh file$"),
    (("shapes[1].material", None), r"^shapes\[1\]\.material = null: expected a non-empty string$"),
    (("lights[0].irradiance", -1), r"^lights\[0\]\.irradiance = -1 is out of range: expected finite, >= 0$"),
    (("lights[0].irradiance", [1, 1, float("inf")]), r"^lights\[0\]\.irradiance\[2\] = inf is out of range"),
    (("lights[0].direction", [0, 0, 0]),
     r"^lights\[0\]\.direction = \[0, 0, 0\] is out of range: expected a non-zero vector$"),
    (("lights[0].type", "sun"),
     r"^lights\[0\]\.type = 'sun': expected one of 'directional', 'point', 'spot', 'sphere', 'constant', 'envmap'$"),
    (("lights[0]", {"type": "point", "position": [0, 1, 0]}), r"^lights\[0\]: missing required key 'intensity'$"),
    (("lights[0]", {"type": "point", "position": [0, 1, 0], "intensity": [1, -2, 1]}),
     r"^lights\[0\]\.intensity\[1\] = -2 is out of range: expected finite, >= 0$"),
    (("lights[0]", {"type": "sphere", "center": [0, 1, 0], "radius": 0, "radiance": 1}),
     r"^lights\[0\]\.radius = 0 is out of range: expected finite, > 0$"),
    (("lights[0]", {"type": "spot", "position": [0, 1, 0], "look_at": [0, 0, 0], "intensity": 1, "cone_angle": 95}),
     r"^lights\[0\]\.cone_angle = 95 is out of range: expected finite, in \(0, 90\]$"),
    (("lights[0]", {"type": "spot", "position": [0, 1, 0], "look_at": [0, 0, 0], "intensity": 1, "cone_angle": 0}),
     r"^lights\[0\]\.cone_angle = 0 is out of range"),
    (("lights[0]", {"type": "spot", "position": [0, 1, 0], "look_at": [0, 0, 0], "intensity": 1, "falloff_angle": 40}),
     r"^lights\[0\]\.falloff_angle = 40 is out of range: expected finite, in \[0, 30\] \(at most cone_angle\)$"),
    (("lights[0]", {"type": "spot", "position": [0, 1, 0], "look_at": [0, 1, 0], "intensity": 1}),
     r"^lights\[0\]\.look_at = \[0, 1, 0\] is out of range: expected a point different from lights\[0\]\.position$"),
    (("lights[0]", {"type": "spot", "position": [0, 1, 0], "intensity": 1}),
     r"^lights\[0\]: a spot light needs exactly one of 'look_at' and 'direction'$"),
    (("lights[0]", {"type": "envmap", "file": "sky.tga"}), r"^lights\[0\]\.file = 'sky\.tga': expected a \.png"),
    (("lights[0]", {"type": "envmap", "file": "sky.hdr"}), r"^lights\[0\]\.file: no such file '/.*sky\.hdr'$"),
    (("integrator.type", "rtss"),
     r"^integrator\.type = 'rtss': expected one of 'rtsss', 'randomwalk', 'path' \(did you mean 'rtsss'\?\)$"),
    (("integrator.max_dpeth", 3), r"^integrator: unknown key 'max_dpeth' \(did you mean 'max_depth'\?\)$"),
    (("integrator.max_depth", -1), r"^integrator\.max_depth = -1 is out of range: expected an integer in \[0, 1000\]$"),
    (("integrator.probe_kernel", "disk"), r"^integrator\.probe_kernel = 'disk' is not one of"),
    (("integrator.specular", 1), r"^integrator\.specular = 1: expected true or false$"),
    (("integrator", {"type": "path", "interface": "index_matched"}), r"^integrator\.interface = 'index_matched' is only"),
    (("integrator", {"type": "path", "rtxcr": True}),
     r"^integrator: the rtxcr_\* options apply to integrator 'rtsss' only$"),
]


@pytest.mark.parametrize("change, message", ERRORS, ids=[f"{i}" for i in range(len(ERRORS))])
def test_error_messages(change, message, tmp_path):
    with pytest.raises(SceneError, match=message):
        load(mutated(change), base_dir=tmp_path)


def test_scene_error_is_a_value_error_with_path():
    with pytest.raises(ValueError) as info:
        load(mutated(("film.width", 0)))
    assert isinstance(info.value, SceneError) and info.value.path == "film.width"


def test_not_a_dict():
    with pytest.raises(SceneError, match=r"^scene = \[\]: expected an object$"):
        Scene.from_dict([])


def test_malformed_json(tmp_path):
    f = tmp_path / "scene.json"
    f.write_text('{\n  "film": {"width": 64}\n    "shapes": []\n}\n')
    with pytest.raises(SceneError, match=r"scene\.json: malformed JSON at line 3, column 5: Expecting ',' delimiter$"):
        Scene.from_file(f)


def test_json_top_level_must_be_an_object(tmp_path):
    f = tmp_path / "scene.json"
    f.write_text("[1, 2]")
    with pytest.raises(SceneError, match=r"scene\.json: expected a JSON object at the top level, got \[1, 2\]$"):
        Scene.from_file(f)


def test_json_duplicate_key(tmp_path):
    f = tmp_path / "scene.json"
    f.write_text('{"camera": {"fov": 30, "fov": 40}, "shapes": []}')
    with pytest.raises(SceneError, match=r"scene\.json: duplicate key 'fov' in an object$"):
        Scene.from_file(f)


def test_missing_and_unknown_scene_files(tmp_path):
    with pytest.raises(SceneError, match=r"nope\.json: no such file '/.*nope\.json'$"):
        Scene.from_file(tmp_path / "nope.json")
    with pytest.raises(SceneError, match=r"expected a \.json, \.gltf or \.glb scene file$"):
        Scene.from_file(tmp_path / "scene.yaml")
    with pytest.raises(SceneError, match=r"no such file"):
        Scene.from_file(tmp_path / "nope.glb")


@pytest.mark.parametrize("name, content", [("empty.obj", b""), ("empty.ply", b""),
                                           ("bad.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                       b"end_header\n1 2\n"),
                                           ("junk.obj", b"this is not an obj file\n"),
                                           ("junk.glb", b"glTF\x02\x00\x00\x00garbage")])
def test_corrupt_mesh_files(tmp_path, name, content):
    (tmp_path / name).write_bytes(content)
    d = mutated(("shapes[1]", {"type": "mesh", "file": name, "material": "floor"}))
    with pytest.raises(SceneError, match=rf"^shapes\[1\]\.file: cannot read mesh '/.*{re.escape(name)}': .+"):
        load(d, base_dir=tmp_path)


def test_corrupt_texture(tmp_path):
    (tmp_path / "bad.png").write_bytes(b"\x89PNG not really")
    d = mutated(("materials.floor.color", {"texture": "bad.png"}))
    with pytest.raises(SceneError, match=r"^materials\.floor\.color\.texture: cannot read image '/.*bad\.png': .+"):
        load(d, base_dir=tmp_path)


def test_builder_errors_use_the_same_paths():
    s = Scene()
    s.add_material("floor", "diffuse")
    with pytest.raises(SceneError, match=r"^materials\.floor: a material of this name is already defined$"):
        s.add_material("floor", "diffuse")
    with pytest.raises(SceneError, match=r"^shapes\[0\]\.material: unknown material 'skin' \(known: floor\)$"):
        s.add_mesh(BOX_POSITIONS, BOX_INDICES, "skin")
    s.add_mesh(BOX_POSITIONS, BOX_INDICES, "floor")
    with pytest.raises(SceneError, match=r"^shapes\[1\]\.indices: index 8 out of range for 8 vertices$"):
        s.add_mesh(BOX_POSITIONS, BOX_INDICES + 1, "floor")
    with pytest.raises(SceneError, match=r"^lights\[0\]\.radiance = -1 is out of range"):
        s.add_light("constant", radiance=-1)
    with pytest.raises(SceneError, match=r"^camera\.fov = 200 is out of range"):
        s.set_camera((0, 0, 3), (0, 0, 0), fov=200)
    with pytest.raises(SceneError, match=r"absurd resolution"):
        s.set_film(16384, 16384, 1)
    with pytest.raises(SceneError, match=r"^integrator: unknown key 'depth'"):
        s.set_integrator("path", depth=3)
    with pytest.raises(SceneError, match=r"^materials\.skin\.scale = -1 is out of range: expected finite, > 0$"):
        s.add_material("skin", "subsurface", scale=-1)
    assert len(s.shapes) == 1 and not s.lights


def test_empty_builder_scene_has_no_core():
    with pytest.raises(SceneError, match=r"^shapes: "):
        Scene().to_core()


# ===================================================================== warnings and fallbacks
def test_open_subsurface_mesh_warns_once_and_falls_back():
    d = mutated(("shapes[1].material", "skin"))   # the plane is open: 4 boundary edges
    with pytest.warns(RuntimeWarning) as record:
        s = Scene.from_dict(d)
    assert len(record) == 1
    message = str(record[0].message)
    assert message.startswith("shapes[1]: the mesh is not closed (4 boundary edges)") and "'skin'" in message
    assert s.warnings == [message]
    assert s.shapes[0].material == "skin"                      # the closed sphere keeps it
    fallback = s.materials[s.shapes[1].material]
    assert fallback["type"] == "diffuse" and fallback["color"] == s.materials["skin"]["transmission_color"]
    core = s.to_core()
    assert core["materials"][core["meshes"][1]["material"]]["type"] == "diffuse"
    assert core["materials"][core["meshes"][0]["material"]]["type"] == "subsurface"


def box_halves(**kw):
    """The box as two open shapes (6 triangles each) that close only together."""
    return [inline_mesh(indices=BOX_INDICES[:6], material="skin", **kw),
            inline_mesh(indices=BOX_INDICES[6:], material="skin", **kw)]


def test_shapes_of_one_object_close_together():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = Scene.from_dict(mutated(lambda d: d["shapes"].extend(box_halves(object="box"))))
    assert [m.material for m in s.shapes[2:]] == ["skin", "skin"]
    assert len({m["object"] for m in s.to_core()["meshes"][2:]}) == 1
    with pytest.warns(RuntimeWarning) as record:   # without the object name each half is open
        s = Scene.from_dict(mutated(lambda d: d["shapes"].extend(box_halves())))
    assert len(record) == 2 and all("not closed" in str(r.message) for r in record)
    assert [m.material for m in s.shapes[2:]] == ["skin (diffuse fallback)"] * 2


def test_builder_checks_named_objects_when_complete():
    s = Scene()
    s.add_material("skin", "subsurface")
    half, other = box_halves(object="box")
    s.add_mesh(half["positions"], half["indices"], "skin", object="box")   # open so far: no warning yet
    s.add_mesh(other["positions"], other["indices"], "skin", object="box")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.to_core()
    s.add_mesh(half["positions"], half["indices"], "skin", object="lid")
    with pytest.warns(RuntimeWarning, match=r"^shapes\[2\] \(lid\): the mesh is not closed \(6 boundary edges\)"):
        core = s.to_core()
    assert [core["materials"][m["material"]]["type"] for m in core["meshes"]] == ["subsurface"] * 2 + ["diffuse"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # checked once
        s.to_core()


def test_inward_closed_subsurface_mesh_warns():
    with pytest.warns(RuntimeWarning, match=r"point inward \(negative volume\)"):
        Scene.from_dict(mutated(("shapes[1]", inline_mesh(indices=BOX_INDICES[:, ::-1], material="skin"))))


def test_no_lights_warns():
    with pytest.warns(RuntimeWarning, match=r"^lights: the scene has no lights"):
        Scene.from_dict(mutated(("lights", [])))
    with warnings.catch_warnings():   # an emissive mesh is a light
        warnings.simplefilter("error")
        Scene.from_dict(mutated(lambda d: (d.update(lights=[]), d["shapes"][1].update(emission=[5, 5, 5]))))


def test_degenerate_triangles_are_dropped_silently():
    positions = np.vstack([BOX_POSITIONS, [[0.5, 0.5, 0.5]]])      # vertex 8 repeats vertex 7
    indices = np.vstack([BOX_INDICES, [[0, 0, 1], [7, 8, 6]]])      # a repeated index, a zero-area triangle
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = Scene.from_dict(mutated(("shapes[1]", inline_mesh(positions=positions, indices=indices, material="skin"))))
    mesh = s.shapes[1]
    assert mesh.num_triangles == 12 and mesh.dropped == 2 and mesh.num_vertices == 8
    assert s.materials[mesh.material]["type"] == "subsurface"


# ===================================================================== transforms
def box(**transform):
    s = load(mutated(("shapes[1]", inline_mesh(transform=transform or None))))
    return s.shapes[1]


def test_translate_rotate_scale_place_a_box():
    m = box(scale=[2, 1, 1], rotate=[0, 90, 0], translate=[1, 2, 3])
    lo, hi = m.positions.min(axis=0), m.positions.max(axis=0)
    # scale x by 2, then rotate +90 degrees about Y (x -> -z), then translate
    np.testing.assert_allclose(lo, [0.5, 1.5, 2.0], atol=1e-6)
    np.testing.assert_allclose(hi, [1.5, 2.5, 4.0], atol=1e-6)
    i = np.argmin(np.linalg.norm(m.positions - [1.5, 2.5, 2.0], axis=1))   # image of (0.5, 0.5, 0.5)
    np.testing.assert_allclose(m.positions[i], [1.5, 2.5, 2.0], atol=1e-6)
    assert signed_volume(m.positions, m.indices) == pytest.approx(2.0, rel=1e-6)


def test_euler_order_is_x_then_y_then_z():
    m = load(mutated(("shapes[1]", inline_mesh(positions=[[0, 1, 0], [1, 0, 0], [0, 0, 1]], indices=[[0, 1, 2]],
                                               transform={"rotate": [90, 90, 0]})))).shapes[1]
    # X first: (0,1,0) -> (0,0,1); then Y: (0,0,1) -> (1,0,0). (Y first would give (0,0,1).)
    np.testing.assert_allclose(m.positions[0], [1, 0, 0], atol=1e-6)


def test_matrix_equals_trs():
    trs = dict(scale=[1, 2, 3], rotate=[10, 20, 30], translate=[-1, 0.5, 2])
    matrix = scene_module._compose(np.array(trs["translate"]), np.array(trs["rotate"]), np.array(trs["scale"]))
    np.testing.assert_allclose(box(matrix=matrix.tolist()).positions, box(**trs).positions, atol=1e-6)
    s = Scene()
    s.add_material("m", "diffuse")
    np.testing.assert_allclose(s.add_mesh(BOX_POSITIONS, BOX_INDICES, "m", transform=matrix).positions,
                               box(**trs).positions, atol=1e-6)


def face_normals(m):
    p = m.positions.astype(np.float64)[m.indices]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def test_normals_transform_by_inverse_transpose():
    d = mutated(("shapes[0].transform", {"scale": [1, 2, 3], "rotate": [0, 0, 30]}))
    d["shapes"][0].update(center=[0, 0, 0], radius=1.0)
    m = load(d).shapes[0]
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1, atol=1e-6)
    # an ellipsoid's normal: inverse-transposed sphere normal, = A^-T p for the unit-sphere point p
    a = scene_module._rotation([0, 0, 30]) @ np.diag([1, 2, 3])
    sphere_points = m.positions @ np.linalg.inv(a).T
    expected = sphere_points @ np.linalg.inv(a)
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(m.normals, expected, atol=1e-5)
    assert np.all(np.einsum("ij,ij->i", m.normals, m.positions) > 0)   # outward


@pytest.mark.parametrize("scale", [[-1, 1, 1], [1, -2, 1], [-1, -1, -1], -0.5])
def test_negative_scale_keeps_outward_winding(scale):
    d = mutated(("shapes[0].transform", {"scale": scale, "translate": [3, 0, 0]}))
    m = load(d).shapes[0]
    assert signed_volume(m.positions, m.indices) > 0
    # shading normals agree with the winding's geometric normals
    vertex_normal = m.normals[m.indices].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", face_normals(m), vertex_normal) > 0.9)


# ===================================================================== primitives
@pytest.mark.parametrize("subdivisions", [0, 1, 3, 4])
def test_icosphere_is_closed_with_the_right_area(subdivisions):
    d = mutated(lambda d: d["shapes"][0].update(subdivisions=subdivisions, radius=2.0, center=[1, 2, 3]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # closed: no fallback warning
        m = Scene.from_dict(d).shapes[0]
    assert m.num_triangles == 20 * 4 ** subdivisions
    t = trimesh.Trimesh(m.positions, m.indices, process=False)
    t.merge_vertices(merge_tex=True, merge_norm=True)
    assert t.is_watertight and t.is_winding_consistent and t.volume > 0
    assert closure(m.positions, m.indices) == (0, 0)
    if subdivisions >= 3:
        assert t.area == pytest.approx(4 * math.pi * 2.0 ** 2, rel=1e-2)
    np.testing.assert_allclose(np.linalg.norm(m.positions - [1, 2, 3], axis=1), 2.0, rtol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(m.normals, (m.positions - [1, 2, 3]) / 2.0, atol=1e-6)
    assert m.uvs.shape == (m.num_vertices, 2) and m.uvs.min() >= 0 and m.uvs.max() <= 1.5
    if subdivisions >= 2:   # no triangle's UVs straddle the seam (the bare icosahedron's faces are too wide)
        tri_u = m.uvs[m.indices, 0]
        assert np.all(tri_u.max(axis=1) - tri_u.min(axis=1) < 0.25)


def test_plane_faces_up_then_transform():
    s = load(base_dict())
    plane = s.shapes[1]
    assert plane.num_triangles == 2
    np.testing.assert_allclose(face_normals(plane), [[0, 1, 0]] * 2, atol=1e-6)
    np.testing.assert_allclose(plane.normals, [[0, 1, 0]] * 4)
    np.testing.assert_allclose(plane.positions.min(axis=0), [-2, 0, -2])
    np.testing.assert_allclose(plane.positions.max(axis=0), [2, 0, 2])
    d = mutated(("shapes[1].transform", {"rotate": [90, 0, 0], "translate": [0, 0, -1]}))   # a wall facing +Z
    wall = load(d).shapes[1]
    np.testing.assert_allclose(face_normals(wall), [[0, 0, 1]] * 2, atol=1e-6)
    np.testing.assert_allclose(wall.normals, [[0, 0, 1]] * 4, atol=1e-6)
    np.testing.assert_allclose(wall.positions[:, 2], -1, atol=1e-6)


# ===================================================================== inline arrays and the builder
def test_inline_arrays_lists_numpy_and_flat_indices():
    for positions, indices in [(BOX_POSITIONS, BOX_INDICES.tolist()),
                               (np.array(BOX_POSITIONS, dtype=np.float32), BOX_INDICES.astype(np.uint32)),
                               (np.array(BOX_POSITIONS), BOX_INDICES.reshape(-1))]:
        m = load(mutated(("shapes[1]", inline_mesh(positions=positions, indices=indices)))).shapes[1]
        assert m.num_triangles == 12 and m.num_vertices == 8
        assert m.positions.dtype == np.float32 and m.indices.dtype == np.int32


def test_inline_normals_are_normalised_and_uvs_kept():
    normals = np.array(BOX_POSITIONS) * 3
    uvs = np.random.default_rng(1).random((8, 2))
    m = load(mutated(("shapes[1]", inline_mesh(normals=normals, uvs=uvs)))).shapes[1]
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1, atol=1e-6)
    np.testing.assert_allclose(m.uvs, uvs, atol=1e-6)


def test_builder_scene_frames_the_camera_and_renders_to_core():
    s = Scene()
    s.add_material("skin", "subsurface", transmission_color=[0.8, 0.5, 0.4], scale=0.02)
    s.add_mesh(BOX_POSITIONS, BOX_INDICES, "skin", transform={"translate": [0, 0.5, 0]})
    s.add_shape("sphere", center=(2, 0, 0), radius=0.5, material="skin", subdivisions=1)
    s.add_light("point", position=(0, 3, 0), intensity=10)
    s.set_film(32, 16, 2)
    s.set_integrator("path", max_depth=3)
    assert s.camera is None
    core = s.to_core()
    cam = core["camera"]
    lo, hi = s.bounds()
    np.testing.assert_allclose(cam["look_at"], (lo + hi) / 2, atol=1e-6)
    assert cam["position"][2] > hi[2] and (cam["width"], cam["height"]) == (32, 16)
    assert s.integrator_options == {"type": "path", "max_depth": 3} and s.spp == 2
    assert len(core["meshes"]) == 2 and core["lights"][0]["type"] == "point"


def test_frame_fits_the_bounding_sphere():
    s = load(base_dict())
    cam = s.frame(fov=40)
    lo, hi = s.bounds()
    radius = np.linalg.norm(hi - lo) / 2
    distance = np.linalg.norm(np.subtract(cam["position"], cam["look_at"]))
    assert math.degrees(math.asin(radius / distance)) == pytest.approx(20.0)
    np.testing.assert_allclose(np.subtract(cam["position"], cam["look_at"]), [0, 0, distance])


def test_scene_without_camera_is_framed():
    s = load(mutated(lambda d: d.pop("camera")))
    assert s.camera is not None and s.camera["fov"] == 40


# ===================================================================== mesh files
def write_box_files(folder):
    box = trimesh.creation.box(extents=[1, 2, 3])
    box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(2).random((8, 2)))
    box.vertex_normals  # noqa: B018 - computed, so the OBJ carries normals
    box.export(folder / "box.obj", include_normals=True, include_texture=True)
    trimesh.creation.box(extents=[1, 2, 3]).export(folder / "box.ply")
    return box


@pytest.mark.parametrize("name, has_normals", [("box.obj", True), ("box.ply", False)])
def test_mesh_files_relative_to_the_scene_file(tmp_path, name, has_normals):
    (tmp_path / "assets").mkdir()
    write_box_files(tmp_path / "assets")
    d = mutated(("shapes[1]", {"type": "mesh", "file": f"assets/{name}", "material": "skin",
                                "transform": {"translate": [0, 1, 0]}}))
    (tmp_path / "scene.json").write_text(json.dumps(d))
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # the box is closed
        s = Scene.from_file(tmp_path / "scene.json")
    m = s.shapes[1]
    assert m.label == f"shapes[1] ({name})" and m.kind == "mesh file"
    assert m.num_triangles == 12
    np.testing.assert_allclose(m.positions.min(axis=0), [-0.5, 0, -1.5], atol=1e-6)
    np.testing.assert_allclose(m.positions.max(axis=0), [0.5, 2, 1.5], atol=1e-6)
    assert (m.normals is not None) == has_normals
    assert (m.uvs is not None) == has_normals       # the OBJ has UVs too, the PLY neither
    assert signed_volume(m.positions, m.indices) == pytest.approx(6.0, rel=1e-5)
    assert s.materials[m.material]["type"] == "subsurface"


def test_mesh_file_from_glb(tmp_path):
    shifted = trimesh.transformations.translation_matrix([3, 0, 0])
    write_glb(tmp_path / "two.glb", meshes=[("a", trimesh.creation.box(), np.eye(4)),
                                            ("b", trimesh.creation.box(), shifted)])
    s = load(mutated(("shapes[1]", {"type": "mesh", "file": "two.glb", "material": "floor"})), base_dir=tmp_path)
    m = s.shapes[1]
    assert m.num_triangles == 24
    np.testing.assert_allclose(m.positions.max(axis=0), [3.5, 0.5, 0.5], atol=1e-6)


@needs_assets
def test_stanford_bunny_is_open_and_falls_back():
    d = mutated(("shapes[1]", {"type": "mesh", "file": str(ASSETS / "stanford_bunny.ply"), "material": "skin"}))
    with pytest.warns(RuntimeWarning) as record:
        s = Scene.from_dict(d)
    assert len(record) == 1
    assert re.match(r"shapes\[1\] \(stanford_bunny\.ply\): the mesh is not closed \(223 boundary edges\)",
                    str(record[0].message))
    m = s.shapes[1]
    assert m.num_triangles == 69451 and m.material == "skin (diffuse fallback)"
    assert s.materials[m.material] == {"type": "diffuse", "color": (0.85, 0.55, 0.45), "texture": None}
    t = trimesh.load(ASSETS / "stanford_bunny.ply")          # agrees with trimesh
    assert not t.is_watertight and closure(t.vertices, t.faces)[0] == 223


@needs_assets
def test_lps_head_is_closed():
    d = mutated(("shapes[1]", {"type": "mesh", "file": str(ASSETS / "lps_head.obj"), "material": "skin",
                                "transform": {"scale": 0.05}}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = Scene.from_dict(d)
    m = s.shapes[1]
    assert m.num_triangles == 17670 and m.material == "skin"
    assert m.normals is not None and m.uvs is not None
    np.testing.assert_allclose(m.positions.max(axis=0), np.array([4.281, 3.977, 2.593]) * 0.05, atol=1e-4)
    assert closure(m.positions, m.indices) == (0, 0)
    assert signed_volume(m.positions, m.indices) > 0


# ===================================================================== textures and environment maps
def write_png(path, rgb8):
    Image.fromarray(np.asarray(rgb8, dtype=np.uint8)).save(path)


def test_png_textures_are_srgb_decoded(tmp_path):
    write_png(tmp_path / "skin.png", [[[0, 128, 255], [255, 10, 0]]])
    d = mutated(("materials.skin.transmission_color", {"texture": "skin.png"}))
    s = load(d, base_dir=tmp_path)
    tex = s.materials["skin"]["transmission_texture"]
    assert tex.dtype == np.float32 and tex.shape == (1, 2, 3) and tex.flags.c_contiguous
    c = np.array([0, 128, 255, 255, 10, 0]) / 255
    expected = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    np.testing.assert_allclose(tex.reshape(-1), expected, rtol=1e-6)
    assert tex.reshape(-1)[1] == pytest.approx(0.2158605, rel=1e-6)
    np.testing.assert_allclose(s.materials["skin"]["transmission_color"], expected.reshape(2, 3).mean(axis=0),
                               rtol=1e-6)
    core = s.to_core()["materials"][0]
    assert core["transmission_texture"] is tex


def test_texture_values_are_checked():
    d = mutated(("materials.floor.color", {"texture": np.full((2, 2, 3), 1.5, dtype=np.float32)}))
    with pytest.raises(SceneError, match=r"^materials\.floor\.color\.texture\[0\]\[0\]\[0\] = 1\.5 is out of range: "
                                         r"expected finite, in \[0, 1\]$"):
        load(d)


def test_envmap_from_png(tmp_path):
    write_png(tmp_path / "sky.png", np.full((4, 8, 3), 255))
    d = mutated(("lights", [{"type": "envmap", "file": "sky.png", "scale": 2.0, "rotation": 90}]))
    light = load(d, base_dir=tmp_path).to_core()["lights"][0]
    assert set(light) == {"type", "image", "scale", "rotation"}
    assert light["image"].shape == (4, 8, 3) and light["image"].dtype == np.float32
    np.testing.assert_allclose(light["image"], 1.0)
    assert (light["scale"], light["rotation"]) == (2.0, 90.0)


@needs_imageio
@needs_assets
def test_envmap_from_hdr():
    d = mutated(("lights", [{"type": "envmap", "file": str(ASSETS / "venice_sunset_1k.hdr")}]))
    light = load(d).to_core()["lights"][0]
    assert light["image"].shape == (512, 1024, 3) and light["image"].dtype == np.float32


# ===================================================================== the core scene
def test_to_core_matches_the_core_scene_spec(tmp_path):
    write_png(tmp_path / "floor.png", np.full((2, 2, 3), 200))
    d = base_dict()
    d["materials"].update({"metal": {"type": "conductor"}, "shiny": {"type": "plastic", "color": [0.2, 0.3, 0.4]},
                           "tiles": {"type": "diffuse", "color": {"texture": "floor.png"}}})
    d["shapes"] += [
        inline_mesh(material="metal", object="statue", transform={"translate": [3, 0, 0]}),
        inline_mesh(material="shiny", object="statue", transform={"translate": [3, 1, 0]}, emission=[1, 2, 3]),
        {"type": "plane", "material": "tiles", "center": [0, -1, 0]},
    ]
    d["lights"] += [{"type": "point", "position": [0, 2, 0], "intensity": [1, 2, 3]},
                    {"type": "spot", "position": [0, 3, 0], "look_at": [0, 0, 0], "intensity": 5},
                    {"type": "sphere", "center": [1, 3, 0], "radius": 0.2, "radiance": 10},
                    {"type": "constant", "radiance": 0.1}]
    s = load(d, base_dir=tmp_path)
    core = s.to_core()
    assert set(core) == {"camera", "materials", "meshes", "lights"}
    cam = core["camera"]
    assert set(cam) == {"position", "look_at", "up", "fov", "width", "height"}
    for k in ("position", "look_at", "up"):
        assert cam[k].dtype == np.float32 and cam[k].shape == (3,)
    assert isinstance(cam["fov"], float) and (cam["width"], cam["height"]) == (64, 48)
    np.testing.assert_allclose(cam["up"], [0, 1, 0])

    keys = {"subsurface": {"type", "transmission_color", "transmission_texture", "scattering_color", "scale",
                           "anisotropy", "roughness", "ior"},
            "diffuse": {"type", "color", "texture"}, "conductor": {"type", "color", "roughness"},
            "plastic": {"type", "color", "roughness", "ior"}}
    names = list(s.materials)
    for name, m in zip(names, core["materials"]):
        assert set(m) == keys[m["type"]], name
        for k, v in m.items():
            if k.endswith("color"):
                assert v.dtype == np.float32 and v.shape == (3,)
            elif k in ("scale", "anisotropy", "roughness", "ior"):
                assert isinstance(v, float)
    assert core["materials"][names.index("metal")]["color"].tolist() == pytest.approx([0.9] * 3)
    assert core["materials"][names.index("tiles")]["texture"].shape == (2, 2, 3)
    assert core["materials"][names.index("floor")]["texture"] is None

    meshes = core["meshes"]
    assert len(meshes) == 5
    for mesh, shape in zip(meshes, d["shapes"]):
        assert set(mesh) == {"positions", "indices", "normals", "uvs", "material", "object", "emission", "two_sided"}
        assert mesh["positions"].dtype == np.float32 and mesh["positions"].ndim == 2 and mesh["positions"].shape[1] == 3
        assert mesh["indices"].dtype == np.int32 and mesh["indices"].shape[1] == 3
        assert mesh["positions"].flags.c_contiguous and mesh["indices"].flags.c_contiguous
        assert mesh["indices"].max() < len(mesh["positions"])
        assert mesh["normals"] is None or (mesh["normals"].dtype == np.float32 and
                                           mesh["normals"].shape == mesh["positions"].shape)
        assert mesh["uvs"] is None or mesh["uvs"].shape == (len(mesh["positions"]), 2)
        assert isinstance(mesh["material"], int) and names[mesh["material"]] == shape["material"]
        assert mesh["emission"].dtype == np.float32 and mesh["emission"].shape == (3,)
    assert [m["object"] for m in meshes] == [0, 1, 2, 2, 3]   # the two "statue" shapes share one id
    assert meshes[3]["emission"].tolist() == [1, 2, 3] and meshes[0]["emission"].tolist() == [0, 0, 0]

    lights = core["lights"]
    assert [light["type"] for light in lights] == ["directional", "point", "spot", "sphere", "constant"]
    expected_keys = {"directional": {"direction", "irradiance"}, "point": {"position", "intensity"},
                     "spot": {"position", "direction", "intensity", "cone_angle", "falloff_angle"},
                     "sphere": {"center", "radius", "radiance"}, "constant": {"radiance"}}
    for light in lights:
        assert set(light) == expected_keys[light["type"]] | {"type"}
    np.testing.assert_allclose(lights[0]["direction"], np.array([0, -1, -1]) / math.sqrt(2), rtol=1e-6)
    np.testing.assert_allclose(lights[2]["direction"], [0, -1, 0])
    assert (lights[2]["cone_angle"], lights[2]["falloff_angle"]) == (30.0, 5.0)
    assert lights[0]["irradiance"].dtype == np.float32 and lights[0]["irradiance"].tolist() == [2, 2, 2]


def test_to_core_is_accepted_by_render_options():
    from rtsss.rendering import check_options
    s = load(base_dict())
    opts = dict(s.integrator_options)
    assert check_options(opts.pop("type"), s.spp, 0, 0, opts)["max_depth"] == 4


def test_json_round_trip(tmp_path):
    d = base_dict()
    d["shapes"].append(inline_mesh(material="skin", transform={"rotate": [0, 45, 0], "translate": [2, 0.5, 0]}))
    (tmp_path / "scene.json").write_text(json.dumps(d, indent=2, default=lambda a: a.tolist()))
    from_file = load_scene(tmp_path / "scene.json")
    from_dict = load(d)
    assert from_file.source == str(tmp_path / "scene.json")
    a, b = from_file.to_core(), from_dict.to_core()
    assert (from_file.width, from_file.height, from_file.spp) == (64, 48, 4)
    for ma, mb in zip(a["meshes"], b["meshes"]):
        np.testing.assert_array_equal(ma["positions"], mb["positions"])
        np.testing.assert_array_equal(ma["indices"], mb["indices"])
        assert ma["material"] == mb["material"] and ma["object"] == mb["object"]
    np.testing.assert_array_equal(a["camera"]["position"], [0, 1, 5])
    assert a["materials"][0]["scattering_color"].tolist() == pytest.approx([1.0, 0.35, 0.2])


# ===================================================================== info
def test_info_reports_counts():
    d = base_dict()
    d["shapes"].append(inline_mesh(emission=5, object="lamp"))
    d["lights"].append({"type": "constant", "radiance": 0.2})
    s = load(d)
    text = s.info()
    assert "triangles: 334 in 3 shapes" in text                     # 320 + 2 + 12
    assert "shapes[0]: sphere, 320 triangles" in text
    assert "shapes[1]: plane, 2 triangles, 4 vertices, material 'floor'" in text
    assert "shapes[2] (lamp): mesh, 12 triangles" in text
    assert "lights: 3 (1 directional, 1 constant, 1 emissive mesh)" in text
    assert "skin: subsurface, used by shapes[0]" in text and "floor: diffuse, used by shapes[1], shapes[2]" in text
    assert "bounds: (-2, -0.5, -2) .. (2, 1, 2)" in text
    assert "camera: position (0, 1, 5), look_at (0, 0, 0), up (0, 1, 0), fov 40" in text
    assert "film: 64 x 48, 4 spp" in text and "integrator: rtsss (max_depth=4)" in text
    assert repr(s).startswith("<Scene 3 shapes, 334 triangles")


# ===================================================================== glTF scenes
EXACT_FACTORS = {"skin": [0.9, 0.5, 0.4, 1.0], "floor": [0.5, 1.0, 1.0, 1.0]}


def skin_extras(gltf):
    for m in gltf["materials"]:
        if m["name"] in EXACT_FACTORS:   # trimesh writes colours rounded to 8 bits: set exact ones
            m["pbrMetallicRoughness"]["baseColorFactor"] = EXACT_FACTORS[m["name"]]
        if m["name"] == "skin":
            m["extras"] = {"rtsss": {"type": "subsurface", "scattering_color": [1, 0.4, 0.2], "scale": 0.05,
                                     "anisotropy": 0.1, "roughness": 0.5, "ior": 1.33}}


def gltf_meshes():
    texture = Image.fromarray(np.array([[[255, 128, 0], [0, 0, 0]]], dtype=np.uint8))
    return [("Head", textured_box(pbr("skin", (0.9, 0.5, 0.4, 1)), uv=False),
             trimesh.transformations.translation_matrix([1, 0, 0])),
            ("Floor", textured_box(pbr("floor", (0.5, 1.0, 1.0, 1), texture)),
             trimesh.transformations.translation_matrix([0, -1, 0]) @ np.diag([4, 0.1, 4, 1]))]


def test_gltf_scene_with_extras(tmp_path):
    f = write_glb(tmp_path / "scene.glb", skin_extras, gltf_meshes())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = Scene.from_file(f)
    assert set(s.materials) == {"skin", "floor"}
    skin, floor = s.materials["skin"], s.materials["floor"]
    assert skin["type"] == "subsurface" and skin["scale"] == 0.05 and skin["ior"] == 1.33
    assert skin["transmission_color"] == pytest.approx((0.9, 0.5, 0.4), abs=1e-6)   # baseColorFactor, exactly
    assert skin["scattering_color"] == (1.0, 0.4, 0.2) and skin["anisotropy"] == 0.1
    assert floor["type"] == "diffuse"
    expected = np.array([[[1.0, 0.2158605 * 1.0, 0.0], [0, 0, 0]]]) * [0.5, 1.0, 1.0]
    np.testing.assert_allclose(floor["texture"], expected, rtol=1e-5, atol=1e-7)
    by_object = {m.object: m for m in s.shapes}
    head, ground = by_object["Head"], by_object["Floor"]
    assert head.material == "skin" and ground.material == "floor"
    np.testing.assert_allclose(head.positions.min(axis=0), [0.5, -0.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(ground.positions.max(axis=0), [2, -0.95, 2], atol=1e-6)
    assert ground.uvs is not None and head.uvs is None
    # no camera and no lights in the file: framed from +Z, constant 0.5 + one directional light
    assert [light["type"] for light in s.lights] == ["constant", "directional"]
    assert s.lights[0]["radiance"] == (0.5, 0.5, 0.5)
    lo, hi = s.bounds()
    np.testing.assert_allclose(s.camera["look_at"], (lo + hi) / 2, atol=1e-9)
    assert s.camera["fov"] == 40 and s.camera["position"][2] > hi[2]
    core = s.to_core()
    assert len(core["meshes"]) == 2 and len({m["object"] for m in core["meshes"]}) == 2


def test_gltf_camera_lights_and_emission(tmp_path):
    def edit(gltf):
        gltf["cameras"] = [{"type": "perspective", "perspective": {"yfov": math.radians(30), "aspectRatio": 2.0,
                                                                    "znear": 0.1}}]
        gltf["nodes"].append({"name": "cam", "camera": 0, "translation": [0, 0, 10]})
        gltf["extensionsUsed"] = ["KHR_lights_punctual"]
        gltf["extensions"] = {"KHR_lights_punctual": {"lights": [
            {"type": "spot", "color": [1, 0.5, 0.5], "intensity": 20,
             "spot": {"innerConeAngle": math.radians(20), "outerConeAngle": math.radians(30)}}]}}
        gltf["nodes"].append({"name": "lamp", "translation": [0, 5, 0],
                              "rotation": [-math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)],   # -Z -> -Y
                              "extensions": {"KHR_lights_punctual": {"light": 0}}})
        gltf["scenes"][0]["nodes"] += [len(gltf["nodes"]) - 2, len(gltf["nodes"]) - 1]
        for m in gltf["materials"]:
            if m["name"] == "floor":
                m["emissiveFactor"] = [1, 1, 0]
    f = write_glb(tmp_path / "scene.glb", edit, gltf_meshes())
    s = Scene.from_file(f)
    np.testing.assert_allclose(s.camera["position"], [0, 0, 10])
    np.testing.assert_allclose(s.camera["look_at"], [0, 0, 9])
    assert s.camera["fov"] == pytest.approx(30) and (s.width, s.height) == (1024, 512)
    assert len(s.lights) == 1
    spot = s.to_core()["lights"][0]
    assert spot["type"] == "spot" and spot["intensity"].tolist() == [20, 10, 10]
    np.testing.assert_allclose(spot["direction"], [0, -1, 0], atol=1e-6)
    np.testing.assert_allclose(spot["position"], [0, 5, 0])
    assert spot["cone_angle"] == pytest.approx(30) and spot["falloff_angle"] == pytest.approx(10)
    floor = next(m for m in s.shapes if m.material == "floor")
    assert floor.emission == (1.0, 1.0, 0.0)
    assert not floor.two_sided


def test_gltf_double_sided_emitter_is_two_sided(tmp_path):
    def edit(gltf):
        for m in gltf["materials"]:
            m["doubleSided"] = True
            if m["name"] == "floor":
                m["emissiveFactor"] = [1, 1, 1]
    s = Scene.from_file(write_glb(tmp_path / "scene.glb", edit, gltf_meshes()))
    # Only the emissive material's shapes become two-sided emitters; doubleSided alone changes nothing.
    assert {m.material: m.two_sided for m in s.shapes}["floor"] is True
    assert all(not m.two_sided for m in s.shapes if m.material != "floor")
    assert any(m["two_sided"] for m in s.to_core()["meshes"])


def test_gltf_open_subsurface_mesh_falls_back(tmp_path):
    plane = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 0, -1]], [[0, 1, 2]])
    plane.visual = trimesh.visual.TextureVisuals(material=pbr("skin", (0.9, 0.5, 0.4, 1)))
    f = write_glb(tmp_path / "open.glb", skin_extras, [("Sheet", plane, np.eye(4))])
    with pytest.warns(RuntimeWarning, match=r"^shapes\[0\] \(Sheet\): the mesh is not closed \(3 boundary edges\)"):
        s = Scene.from_file(f)
    assert s.materials[s.shapes[0].material]["type"] == "diffuse"


def test_gltf_bad_extras_name_the_file_and_field(tmp_path):
    def edit(gltf):
        skin_extras(gltf)
        gltf["materials"][0]["extras"]["rtsss"]["scale"] = -1
        gltf["materials"][0]["name"] = "skin"
    meshes = [("Head", textured_box(pbr("skin")), np.eye(4))]
    f = write_glb(tmp_path / "bad.glb", edit, meshes)
    with pytest.raises(SceneError,
                       match=r"bad\.glb: materials\.skin\.scale = -1 is out of range: expected finite, > 0$"):
        Scene.from_file(f)


def test_gltf_corrupt_file(tmp_path):
    (tmp_path / "junk.glb").write_bytes(b"not a glb at all")
    with pytest.raises(SceneError, match=r"junk\.glb: cannot read glTF: ValueError: not a GLB file"):
        Scene.from_file(tmp_path / "junk.glb")


def test_gltf_via_its_json_form(tmp_path):
    sc = trimesh.Scene()
    sc.add_geometry(textured_box(pbr("skin", (0.9, 0.5, 0.4, 1))), node_name="Head")
    files = sc.export(file_type="gltf")          # {"model.gltf": ..., "gltf_buffer_0.bin": ...}
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    gltf = json.loads((tmp_path / "model.gltf").read_text())
    skin_extras(gltf)
    (tmp_path / "model.gltf").write_text(json.dumps(gltf))
    s = Scene.from_file(tmp_path / "model.gltf")
    assert s.materials["skin"]["type"] == "subsurface" and s.shapes[0].num_triangles == 12


# ===================================================================== documentation
def test_docs_describe_every_key():
    doc = (REPO / "docs" / "scene.md").read_text()
    tables = {"camera": scene_module._CAMERA, "film": scene_module._FILM, "transform": scene_module._TRANSFORM,
              **{f"material {k}": v for k, v in scene_module._MATERIALS.items()},
              **{f"shape {k}": v for k, v in scene_module._SHAPES.items()},
              **{f"light {k}": v for k, v in scene_module._LIGHTS.items()}}
    for where, fields in tables.items():
        for key in fields:
            assert f"`{key}`" in doc, f"docs/scene.md does not mention {where} key {key!r}"
    # The integrator options are described once, in the generated table of docs/renderer.md
    # (tests/test_options.py checks it), to which scene.md points.
    assert "renderer.md#options" in doc


def test_docs_example_loads(tmp_path):
    doc = (REPO / "docs" / "scene.md").read_text()
    example = re.search(r"<!-- example -->\s*```json\n(.*?)```", doc, re.S).group(1)
    d = json.loads(example)
    # the example refers to files: supply stand-ins
    write_png(tmp_path / "skin_albedo.png", np.full((4, 4, 3), 200))
    write_png(tmp_path / "sky.png", np.full((4, 8, 3), 100))
    trimesh.creation.icosphere(2).export(tmp_path / "head.obj")
    for light in d["lights"]:
        if light["type"] == "envmap":
            light["file"] = "sky.png"
    s = load(d, base_dir=tmp_path)
    assert s.to_core()["meshes"]


# ===================================================================== optional dependencies
def test_module_imports_without_optional_dependencies():
    import subprocess
    import sys
    code = ("import sys; from rtsss.scene import Scene; "
            "assert not {'trimesh', 'PIL', 'rtsss.imageio'} & set(sys.modules), sorted(sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_missing_trimesh_and_pillow_are_clear_errors(tmp_path, monkeypatch):
    write_box_files(tmp_path)
    write_png(tmp_path / "a.png", np.zeros((1, 1, 3)))
    monkeypatch.setitem(sys.modules, "trimesh", None)    # makes "import trimesh" raise ImportError
    monkeypatch.setitem(sys.modules, "PIL", None)
    with pytest.raises(SceneError, match=r"^shapes\[1\]\.file: cannot read mesh '/.*box\.obj': reading \.obj files "
                                         r"needs trimesh \(pip install trimesh\)$"):
        load(mutated(("shapes[1]", {"type": "mesh", "file": "box.obj", "material": "floor"})), base_dir=tmp_path)
    with pytest.raises(SceneError, match=r"^materials\.floor\.color\.texture: cannot read image '/.*a\.png': "
                                         r"reading \.png files needs Pillow \(pip install pillow\)$"):
        load(mutated(("materials.floor.color", {"texture": "a.png"})), base_dir=tmp_path)


def test_two_sided_emitters():
    base = {"camera": {"position": [0, 0, 3], "look_at": [0, 0, 0]},
            "materials": {"lamp": {"type": "diffuse", "color": 0.0}}}
    lamp = {"type": "plane", "material": "lamp", "emission": 5}
    s = Scene.from_dict(dict(base, shapes=[dict(lamp, two_sided=True)]))
    assert s.shapes[0].two_sided and s.to_core()["meshes"][0]["two_sided"] is True
    assert "emission (5, 5, 5) (two-sided)" in s.info()
    assert Scene.from_dict(dict(base, shapes=[lamp])).to_core()["meshes"][0]["two_sided"] is False
    with pytest.raises(SceneError, match=r"^shapes\[0\]\.two_sided = 'yes': expected true or false$"):
        Scene.from_dict(dict(base, shapes=[dict(lamp, two_sided="yes")]))
    with pytest.raises(SceneError, match=r"^shapes\[0\]\.two_sided: applies to emitters only"):
        Scene.from_dict(dict(base, shapes=[{"type": "plane", "material": "lamp", "two_sided": True}]))
    # The core refuses a non-boolean with the field's path (the reader sends bools).
    from rtsss import _core
    from rtsss.rendering import check_options
    core = Scene.from_dict(dict(base, shapes=[dict(lamp, two_sided=True)])).to_core()
    core["meshes"][0]["two_sided"] = 1
    with pytest.raises(ValueError, match=r"^meshes\[0\]\.two_sided: expected true or false$"):
        _core.render(core, check_options("path", 1, 0, 1, {}))
    m = Scene.from_dict(dict(base, shapes=[lamp])).add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], "lamp", emission=1,
                                       two_sided=True)
    assert m.two_sided
