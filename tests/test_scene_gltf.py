"""Tests of glTF scenes: materials and their rtsss extras, cameras, lights, emission and bad files."""

import json
import math
import warnings

import numpy as np
import pytest

from rtsss.scene import Scene, SceneError
from scene_util import write_glb

trimesh = pytest.importorskip("trimesh")
Image = pytest.importorskip("PIL.Image")


def pbr(name, color=(1, 1, 1, 1), texture=None):
    return trimesh.visual.material.PBRMaterial(name=name, baseColorFactor=list(color), baseColorTexture=texture)


def textured_box(material, uv=True):
    box = trimesh.creation.box()
    uvs = np.random.default_rng(0).random((len(box.vertices), 2)) if uv else None
    box.visual = trimesh.visual.TextureVisuals(uv=uvs, material=material)
    return box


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


# ------------------------------------------------------------------------------------------------ extensions
def _trimesh_glb_with(tmp_path, used=(), required=()):
    """A glTF written by another tool (trimesh), then given extension lists."""
    import trimesh
    from rtsss.scene import pack_glb, read_gltf_json
    f = tmp_path / "t.glb"
    f.write_bytes(trimesh.Scene(trimesh.creation.box((0.2, 0.2, 0.2))).export(file_type="glb"))
    gltf, binary = read_gltf_json(f)
    if used:
        gltf["extensionsUsed"] = list(used)
    if required:
        gltf["extensionsRequired"] = list(required)
    f.write_bytes(pack_glb(gltf, binary))
    return f


def test_gltf_extensions_used_but_unsupported_are_named(tmp_path):
    """Issue 12: extensions rendered without a word. Mutation check: with check_extensions a no-op both tests
    fail. (The subsurface media extensions are honoured now: tests/test_gltf_media.py.)"""
    f = _trimesh_glb_with(tmp_path, used=["KHR_materials_sheen", "KHR_materials_clearcoat",
                                         "KHR_lights_punctual"])
    with pytest.warns(RuntimeWarning, match=r"KHR_materials_sheen, KHR_materials_clearcoat ignored"):
        s = Scene.from_file(f)
    assert any("KHR_materials_sheen" in w for w in s.warnings)
    assert not any("KHR_lights_punctual" in w for w in s.warnings)   # supported: not named


def test_gltf_extensions_required_but_unsupported_refuse_the_file(tmp_path):
    f = _trimesh_glb_with(tmp_path, used=["KHR_materials_sheen"], required=["KHR_materials_sheen"])
    with pytest.raises(SceneError, match=r"requires the glTF extension KHR_materials_sheen"):
        Scene.from_file(f)
    ok = _trimesh_glb_with(tmp_path, used=["KHR_lights_punctual"], required=["KHR_lights_punctual"])
    Scene.from_file(ok)
