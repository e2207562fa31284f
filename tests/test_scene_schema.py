"""Tests of the scene schema's value readers and their error messages (rtsss.scene)."""

import re

import numpy as np
import pytest

from rtsss.scene import Scene, SceneError
from scene_util import BOX_INDICES, BOX_POSITIONS, inline_mesh, load, mutated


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
     r"^camera\.position\[1\] = inf is out of range: expected finite, in \[-1e\+08, 1e\+08\]$"),
    (("camera.position", None), r"^camera\.position = null: expected a list of 3 numbers$"),
    (("camera", {"position": [0, 0, 1]}), r"^camera: missing required key 'look_at'$"),
    (("camera", [0, 0, 1]), r"^camera = \[0, 0, 1\]: expected an object$"),
    (("lihgts", []), r"^scene: unknown key 'lihgts' \(did you mean 'lights'\?\)$"),
    (("shapes", []), r"^shapes: expected at least one shape$"),
    (("shapes", {"type": "sphere"}), r"^shapes = \{\.\.\.\}: expected a list$"),
    (lambda d: d.pop("shapes"), r"^scene: missing required key 'shapes'$"),
    (("shapes[0].type", "cube"), r"^shapes\[0\]\.type = 'cube': expected one of 'mesh', 'sphere', 'plane'$"),
    (("shapes[0].type", "sphre"), r"\(did you mean 'sphere'\?\)$"),
    (("shapes[0].radius", 0), r"^shapes\[0\]\.radius = 0 is out of range: expected finite, in \(0, 1e\+08\]$"),
    (("shapes[0].radius", -1.5), r"^shapes\[0\]\.radius = -1\.5 is out of range"),
    (("shapes[0].subdivisions", 9),
     r"^shapes\[0\]\.subdivisions = 9 is out of range: expected an integer in \[0, 8\]$"),
    (("shapes[0].emission", [1, float("nan"), 0]),
     r"^shapes\[0\]\.emission\[1\] = nan is out of range: expected finite, in \[0, 1e\+20\]$"),
    (("shapes[1].size", [4, 0]), r"^shapes\[1\]\.size\[1\] = 0 is out of range: expected finite, in \(0, 1e\+08\]$"),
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
    (("lights[0].irradiance", -1), r"^lights\[0\]\.irradiance = -1 is out of range: expected finite, in \[0, 1e\+20\]$"),
    (("lights[0].irradiance", [1, 1, float("inf")]), r"^lights\[0\]\.irradiance\[2\] = inf is out of range"),
    (("lights[0].direction", [0, 0, 0]),
     r"^lights\[0\]\.direction = \[0, 0, 0\] is out of range: expected a non-zero vector$"),
    (("lights[0].type", "sun"),
     r"^lights\[0\]\.type = 'sun': expected one of 'directional', 'point', 'spot', 'sphere', 'constant', 'envmap'$"),
    (("lights[0]", {"type": "point", "position": [0, 1, 0]}), r"^lights\[0\]: missing required key 'intensity'$"),
    (("lights[0]", {"type": "point", "position": [0, 1, 0], "intensity": [1, -2, 1]}),
     r"^lights\[0\]\.intensity\[1\] = -2 is out of range: expected finite, in \[0, 1e\+20\]$"),
    (("lights[0]", {"type": "sphere", "center": [0, 1, 0], "radius": 0, "radiance": 1}),
     r"^lights\[0\]\.radius = 0 is out of range: expected finite, in \(0, 1e\+08\]$"),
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
