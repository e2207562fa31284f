"""glTF materials that describe subsurface media (rtsss.scene.gltf_materials, docs/scene.md "glTF materials"):
files written by another tool (trimesh) with each extension, what is honoured and what is named, and the
round trip of rtsss's own materials through glTF."""

import math
import warnings

import numpy as np
import pytest

from rtsss import presets
from rtsss.scene import Scene, SceneError, pack_glb, read_gltf_json
from rtsss.scene.gltf_materials import export_gltf, gltf_material

trimesh = pytest.importorskip("trimesh")


def trimesh_glb(tmp_path, material_ext=None, required=(), name="t.glb", pbr=None):
    """A closed box written by trimesh, its one material given `material_ext` as its extensions."""
    f = tmp_path / name
    box = trimesh.creation.box((0.2, 0.2, 0.2))
    box.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(name="m"))
    f.write_bytes(trimesh.Scene(box).export(file_type="glb"))
    gltf, binary = read_gltf_json(f)
    m = gltf["materials"][0]
    if pbr:
        m.setdefault("pbrMetallicRoughness", {}).update(pbr)
    if material_ext is not None:
        m["extensions"] = material_ext
        gltf["extensionsUsed"] = sorted(material_ext)
    if required:
        gltf["extensionsRequired"] = list(required)
    f.write_bytes(pack_glb(gltf, binary))
    return f


SKIN = {"KHR_materials_volume_scatter": {"multiscatterColor": [0.572, 0.227, 0.075], "scatterAnisotropy": 0.3},
        "KHR_materials_volume": {"thicknessFactor": 1.0, "attenuationColor": [0.9, 0.8, 0.7],
                                 "attenuationDistance": 0.01},
        "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 1.0},
        "KHR_materials_ior": {"ior": 1.4}}


def load(f):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = Scene.from_file(f)
    return s, [str(w.message) for w in caught]


def test_volume_scatter_becomes_a_subsurface_material(tmp_path):
    s, warned = load(trimesh_glb(tmp_path, SKIN, required=list(SKIN), pbr={"roughnessFactor": 0.4}))
    m = s.materials["m"]
    assert m["type"] == "subsurface" and not warned, warned
    assert np.allclose(m["transmission_color"], [0.572, 0.227, 0.075])
    mfp = np.array(m["scattering_color"]) * m["scale"]
    assert np.allclose(mfp, 0.01 / -np.log([0.9, 0.8, 0.7]), rtol=1e-6)   # 1 / sigma_t
    assert m["anisotropy"] == 0.3 and m["ior"] == 1.4 and m["roughness"] == 0.4


def test_specular_is_folded_into_the_ior():
    ext = {k: v for k, v in SKIN.items() if k != "KHR_materials_ior"}
    ext["KHR_materials_specular"] = {"specularFactor": 0.5}
    from rtsss.scene.gltf_materials import subsurface_from_gltf
    m, _ = subsurface_from_gltf({"extensions": ext}, "materials[0]")
    f0 = ((m["ior"] - 1) / (m["ior"] + 1)) ** 2
    assert f0 == pytest.approx(0.5 * 0.04)   # glTF's default ior 1.5 has F0 0.04


@pytest.mark.parametrize("ext,why", [
    ({"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_volume": {"thicknessFactor": 0}},
     "thin-walled clear surface"),
    ({"KHR_materials_transmission": {"transmissionFactor": 1.0}}, "thin-walled clear surface"),
    ({"KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 0.5}}, "thin translucent"),
    ({**SKIN, "KHR_materials_volume": {"thicknessFactor": 0.0, "attenuationDistance": 0.01,
                                       "attenuationColor": [0.5, 0.5, 0.5]}}, "thin-walled"),
    ({**SKIN, "KHR_materials_volume": {"thicknessFactor": 1.0}}, "no extinction"),
])
def test_what_is_not_honoured_is_named_and_renders_diffuse(tmp_path, ext, why):
    s, warned = load(trimesh_glb(tmp_path, ext))
    assert s.materials["m"]["type"] == "diffuse"
    assert any(why in w and "material 'm'" in w for w in warned), warned
    with pytest.raises(SceneError, match="requires"):
        Scene.from_file(trimesh_glb(tmp_path, ext, required=sorted(ext), name="r.glb"))


def test_bad_extension_values_name_the_field(tmp_path):
    ext = {**SKIN, "KHR_materials_volume_scatter": {"multiscatterColor": [0.5, "red", 0.5]}}
    with pytest.raises(SceneError, match=r"materials\[0\].extensions.KHR_materials_volume_scatter.multiscatterColor"):
        Scene.from_file(trimesh_glb(tmp_path, ext))


@pytest.mark.parametrize("extras", [True, False])
def test_round_trip_of_rtsss_materials_through_gltf(tmp_path, extras):
    s = Scene()
    for i, name in enumerate(("skin1", "jade", "wholemilk")):
        s.add_material(name, "subsurface", preset=name)
        s.add_shape("sphere", center=[0.3 * i, 0, 0], radius=0.1, material=name, subdivisions=2)
    f = export_gltf(s, tmp_path / "out.glb", extras=extras)
    gltf, _ = read_gltf_json(f)
    assert "KHR_materials_volume_scatter" in gltf["extensionsUsed"]
    back, warned = load(f)
    assert not warned, warned
    for name, m in s.materials.items():
        b = back.materials[name]
        assert b["type"] == "subsurface"
        for key in ("transmission_color", "scattering_color"):
            assert np.allclose(b[key], m[key], rtol=1e-5, atol=1e-6), (name, key)
        for key in ("scale", "anisotropy", "roughness", "ior"):
            assert b[key] == pytest.approx(m[key], rel=1e-5), (name, key)


def test_gltf_material_of_a_preset_is_its_medium():
    m = presets.lookup("skin1")
    g = gltf_material(m, "skin")
    vol = g["extensions"]["KHR_materials_volume"]
    sigma_t = -np.log(vol["attenuationColor"]) / vol["attenuationDistance"]
    s, a, _ = presets.JENSEN_2001["skin1"]
    assert np.allclose(sigma_t, np.add(s, a) * 1e3, rtol=1e-3)   # per metre
    assert math.isclose(g["extensions"]["KHR_materials_ior"]["ior"], 1.3)


def test_export_keeps_the_camera_and_punctual_lights(tmp_path):
    from rtsss import load_scene
    from pathlib import Path
    src = load_scene(Path(__file__).resolve().parents[1] / "examples" / "presets.json")
    with pytest.warns(RuntimeWarning, match="no constant light"):
        f = export_gltf(src, tmp_path / "p.glb")
    back, _ = load(f)
    assert np.allclose(back.camera["position"], src.camera["position"], atol=1e-6)
    view = np.subtract(src.camera["look_at"], src.camera["position"])
    assert np.allclose(np.subtract(back.camera["look_at"], back.camera["position"]), view / np.linalg.norm(view),
                       atol=1e-6)
    assert back.camera["fov"] == pytest.approx(src.camera["fov"]) and back.width / back.height == 2
    (sun,) = back.lights
    assert sun["type"] == "directional" and np.allclose(sun["irradiance"], src.lights[0]["irradiance"])
    assert np.allclose(sun["direction"], src.lights[0]["direction"], atol=1e-6)
    assert back.shapes[0].normals is not None


def test_the_example_glb_carries_its_media_by_extensions_alone():
    """examples/media.glb (examples/make_media_glb.py, extras=False) reads back as examples/presets.json's
    materials."""
    from pathlib import Path
    from rtsss import load_scene
    from rtsss.scene import read_gltf_json
    ex = Path(__file__).resolve().parents[1] / "examples"
    gltf, _ = read_gltf_json(ex / "media.glb")
    assert not any("extras" in m for m in gltf["materials"])
    glb, src = load_scene(ex / "media.glb"), load_scene(ex / "presets.json")
    for name, m in src.materials.items():
        for key in ("transmission_color", "scattering_color", "scale", "anisotropy", "roughness", "ior"):
            if m["type"] == "subsurface":
                assert np.allclose(glb.materials[name][key], m[key], rtol=1e-5, atol=1e-6), (name, key)


def test_multiscatter_color_texture_is_the_transmission_texture(tmp_path):
    """multiscatterColorTexture (times multiscatterColor) becomes the transmission_color texture, through
    TEXCOORD_0; read from the GLB's own image."""
    from PIL import Image
    rgb8 = np.array([[[255, 128, 0], [0, 64, 255]], [[10, 20, 30], [200, 200, 200]]], dtype=np.uint8)
    box = trimesh.creation.box((0.2, 0.2, 0.2))
    uv = np.random.default_rng(0).random((len(box.vertices), 2))
    box.visual = trimesh.visual.TextureVisuals(uv=uv, material=trimesh.visual.material.PBRMaterial(
        name="m", baseColorTexture=Image.fromarray(rgb8)))
    f = tmp_path / "tex.glb"
    f.write_bytes(trimesh.Scene(box).export(file_type="glb"))
    gltf, binary = read_gltf_json(f)
    ext = {**SKIN, "KHR_materials_volume_scatter": {"multiscatterColor": [1.0, 0.5, 1.0],
                                                    "multiscatterColorTexture": {"index": 0}}}
    gltf["materials"][0]["extensions"] = ext
    gltf["extensionsUsed"] = sorted(ext)
    f.write_bytes(pack_glb(gltf, binary))
    s, warned = load(f)
    m = s.materials["m"]
    assert m["type"] == "subsurface" and not warned, warned
    from rtsss.imageio import srgb_to_linear
    expect = srgb_to_linear(rgb8 / 255.0) * np.array([1.0, 0.5, 1.0])
    assert np.allclose(m["transmission_texture"], expect, atol=1e-6)


@pytest.mark.parametrize("edit,field", [
    ({"KHR_materials_volume": [1, 2]}, "extensions.KHR_materials_volume = [1, 2]: expected an object"),
    ({"KHR_materials_ior": {"ior": 0.5}}, "ior = 0.5 is out of range"),
    ({"KHR_materials_volume": {"thicknessFactor": 1, "attenuationColor": [[0.5, 0.5, 0.5]],
                               "attenuationDistance": 0.01}}, "attenuationColor"),
    ({"KHR_materials_volume_scatter": {"multiscatterColorTexture": {"index": 99}}}, "texture 99"),
    ({"KHR_materials_volume_scatter": {"multiscatterColorTexture": {}}}, "multiscatterColorTexture"),
])
def test_wrong_extension_values_name_the_field(tmp_path, edit, field):
    """Review findings: wrong-typed extension values gave AttributeError/KeyError messages naming no field."""
    with pytest.raises(SceneError, match=re_escape(field)):
        Scene.from_file(trimesh_glb(tmp_path, {**SKIN, **edit}))


def re_escape(text):
    import re
    return re.escape(text)


def test_required_extensions_refuse_only_the_materials_that_need_them(tmp_path):
    """Review finding: extensionsRequired was matched as a substring of the warning, so a file requiring
    KHR_materials_volume was refused for a glass material that does not use it."""
    glass = {"KHR_materials_transmission": {"transmissionFactor": 1.0}}
    s, warned = load(trimesh_glb(tmp_path, glass, required=["KHR_materials_volume"]))
    assert s.materials["m"]["type"] == "diffuse" and any("not supported" in w for w in warned)
