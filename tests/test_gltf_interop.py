"""glTF written and read by another tool: pygltflib (a glTF 2.0 library of its own reader and writer, with no
code of ours) writes a file whose geometry, buffers, materials and extensions it builds itself, and rtsss reads
its subsurface media (docs/scene.md "glTF materials with subsurface media"); and pygltflib reads back what
rtsss.scene.gltf_materials.export_gltf writes, extension by extension. tests/test_gltf_media.py's files come from
trimesh with their extension JSON added by our own packer; these do not."""

import numpy as np
import pytest

from rtsss.scene import Scene, SceneError
from rtsss.scene.gltf_materials import export_gltf
from test_gltf_media import load   # (a scene and the warnings its reading gave)

pygltflib = pytest.importorskip("pygltflib")
trimesh = pytest.importorskip("trimesh")

SKIN = {"KHR_materials_volume_scatter": {"multiscatterColor": [0.7, 0.35, 0.2], "scatterAnisotropy": 0.1},
        "KHR_materials_volume": {"thicknessFactor": 1.0, "attenuationColor": [0.8, 0.6, 0.5],
                                 "attenuationDistance": 0.02},
        "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 1.0},
        "KHR_materials_ior": {"ior": 1.33}}


def pygltflib_glb(path, extensions, required=(), roughness=0.3):
    """A closed icosphere 10 cm across, one material of `extensions`, written by pygltflib alone."""
    g = pygltflib
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.05)
    pos = np.ascontiguousarray(mesh.vertices, dtype=np.float32)
    idx = np.ascontiguousarray(mesh.faces.reshape(-1), dtype=np.uint32)
    blob = idx.tobytes() + pos.tobytes()
    gltf = g.GLTF2(
        scene=0, scenes=[g.Scene(nodes=[0])], nodes=[g.Node(mesh=0)],
        meshes=[g.Mesh(primitives=[g.Primitive(attributes=g.Attributes(POSITION=1), indices=0, material=0)])],
        accessors=[g.Accessor(bufferView=0, componentType=g.UNSIGNED_INT, count=idx.size, type=g.SCALAR),
                   g.Accessor(bufferView=1, componentType=g.FLOAT, count=len(pos), type=g.VEC3,
                              min=pos.min(axis=0).tolist(), max=pos.max(axis=0).tolist())],
        bufferViews=[g.BufferView(buffer=0, byteOffset=0, byteLength=idx.nbytes, target=g.ELEMENT_ARRAY_BUFFER),
                     g.BufferView(buffer=0, byteOffset=idx.nbytes, byteLength=pos.nbytes, target=g.ARRAY_BUFFER)],
        buffers=[g.Buffer(byteLength=len(blob))],
        materials=[g.Material(name="m", extensions=extensions,
                              pbrMetallicRoughness=g.PbrMetallicRoughness(roughnessFactor=roughness,
                                                                          metallicFactor=0.0))],
        extensionsUsed=sorted(extensions), extensionsRequired=list(required))   # ([]: none required)
    gltf.set_binary_blob(blob)
    gltf.save_binary(str(path))
    return path


def test_a_pygltflib_file_with_a_scattering_medium_is_a_subsurface_material(tmp_path):
    s, warned = load(pygltflib_glb(tmp_path / "skin.glb", SKIN, required=sorted(SKIN)))
    m = s.materials["m"]
    assert m["type"] == "subsurface" and not warned, warned
    assert np.allclose(m["transmission_color"], [0.7, 0.35, 0.2])
    mfp = np.array(m["scattering_color"]) * m["scale"]
    assert np.allclose(mfp, 0.02 / -np.log([0.8, 0.6, 0.5]), rtol=1e-6)   # 1 / sigma_t, sigma_t = -ln(c) / d
    assert m["anisotropy"] == pytest.approx(0.1) and m["ior"] == pytest.approx(1.33)
    assert m["roughness"] == pytest.approx(0.3)
    mesh = s.to_core()["meshes"][0]   # the geometry pygltflib wrote: the icosphere's 320 triangles, 10 cm across
    assert np.asarray(mesh["indices"]).shape == (320, 3) and np.asarray(mesh["positions"]).shape == (162, 3)
    assert np.allclose(np.ptp(np.asarray(mesh["positions"]), axis=0), 0.1, atol=1e-6)


def test_a_pygltflib_file_with_clear_transmission_into_a_volume_is_glass(tmp_path):
    """KHR_materials_transmission into a KHR_materials_volume of thickness > 0 with no scattering: a dielectric,
    absorbing attenuationColor over attenuationDistance; required, it is honoured."""
    ext = {"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_ior": {"ior": 1.45},
           "KHR_materials_volume": {"thicknessFactor": 0.1, "attenuationColor": [0.5, 0.8, 0.9],
                                    "attenuationDistance": 0.05}}
    s, warned = load(pygltflib_glb(tmp_path / "glass.glb", ext, required=sorted(ext), roughness=0.05))
    m = s.materials["m"]
    assert m["type"] == "dielectric" and not warned, warned
    assert m["ior"] == pytest.approx(1.45) and m["roughness"] == pytest.approx(0.05)
    assert np.allclose(m["attenuation_color"], [0.5, 0.8, 0.9]) and m["attenuation_distance"] == pytest.approx(0.05)
    clear = {k: v for k, v in ext.items()}
    clear["KHR_materials_volume"] = {"thicknessFactor": 0.1}   # glTF's default distance: infinite, no absorption
    s, _ = load(pygltflib_glb(tmp_path / "clear.glb", clear))
    assert np.allclose(s.materials["m"]["attenuation_color"], 1.0)


def test_a_pygltflib_file_requiring_what_rtsss_cannot_honour_is_refused(tmp_path):
    glass = {"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_ior": {"ior": 1.5}}
    s, warned = load(pygltflib_glb(tmp_path / "glass.glb", glass))
    assert s.materials["m"]["type"] == "diffuse"
    assert any("thin-walled" in w and "material 'm'" in w for w in warned), warned   # (no volume: thin-walled)
    with pytest.raises(SceneError, match="requires"):
        Scene.from_file(pygltflib_glb(tmp_path / "glass_required.glb", glass, required=sorted(glass)))


def test_pygltflib_reads_rtsss_exports_extension_by_extension(tmp_path):
    s = Scene()
    s.add_material("skin", "subsurface", transmission_color=[0.8, 0.45, 0.3], scattering_color=[1.0, 0.4, 0.25],
                   scale=0.003, anisotropy=0.2, ior=1.4, roughness=0.35)
    s.add_shape("sphere", center=[0, 0, 0], radius=0.05, material="skin", subdivisions=2)
    f = export_gltf(s, tmp_path / "out.glb", extras=False)
    gltf = pygltflib.GLTF2().load(str(f))
    ext = gltf.materials[0].extensions
    assert set(gltf.extensionsUsed) >= {"KHR_materials_volume_scatter", "KHR_materials_volume", "KHR_materials_ior"}
    assert np.allclose(ext["KHR_materials_volume_scatter"]["multiscatterColor"], [0.8, 0.45, 0.3], atol=1e-6)
    assert ext["KHR_materials_volume_scatter"]["scatterAnisotropy"] == pytest.approx(0.2)
    vol = ext["KHR_materials_volume"]
    sigma_t = -np.log(vol["attenuationColor"]) / vol["attenuationDistance"]
    assert np.allclose(1.0 / sigma_t, np.array([1.0, 0.4, 0.25]) * 0.003, rtol=1e-5)
    assert ext["KHR_materials_ior"]["ior"] == pytest.approx(1.4)
    assert gltf.materials[0].pbrMetallicRoughness.roughnessFactor == pytest.approx(0.35)
    # the geometry pygltflib reads: as many positions as the accessor says, inside the sphere's bounds
    acc = gltf.accessors[gltf.meshes[0].primitives[0].attributes.POSITION]
    view = gltf.bufferViews[acc.bufferView]
    blob = gltf.binary_blob()
    start = view.byteOffset + (acc.byteOffset or 0)
    pos = np.frombuffer(blob[start:start + 12 * acc.count], dtype=np.float32).reshape(-1, 3)
    assert acc.count > 100 and np.all(np.abs(pos) <= 0.0501)


@pytest.mark.parametrize("extras", [True, False])
def test_glass_goes_to_gltf_and_back(tmp_path, extras):
    """A dielectric exported (transmission, volume, ior) reads back as the same glass, with or without its
    extras, and pygltflib reads the extensions it was written with."""
    s = Scene()
    s.add_material("glass", "dielectric", ior=1.45, roughness=0.1, attenuation_color=(0.5, 0.8, 0.9),
                   attenuation_distance=0.2)
    s.add_shape("sphere", center=[0, 0, 0], radius=0.1, material="glass", subdivisions=2)
    f = export_gltf(s, tmp_path / "glass.glb", extras=extras)
    ext = pygltflib.GLTF2().load(str(f)).materials[0].extensions
    assert ext["KHR_materials_transmission"]["transmissionFactor"] == 1.0 and "KHR_materials_volume_scatter" not in ext
    back, warned = load(f)
    assert not warned, warned
    b = back.materials["glass"]
    assert b["type"] == "dielectric" and b["ior"] == pytest.approx(1.45) and b["roughness"] == pytest.approx(0.1)
    assert np.allclose(b["attenuation_color"], (0.5, 0.8, 0.9)) and b["attenuation_distance"] == pytest.approx(0.2)
