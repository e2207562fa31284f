"""Tests of the files a scene refers to: mesh files, textures, environment maps, optional readers."""

import importlib.util
import json
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from rtsss.scene import Scene, SceneError, closure, signed_volume
from scene_util import load, mutated, write_glb, write_png

trimesh = pytest.importorskip("trimesh")

ASSETS = Path(__file__).resolve().parents[2] / "shared" / "assets"
needs_assets = pytest.mark.skipif(not ASSETS.exists(), reason="shared test assets not present")
needs_imageio = pytest.mark.skipif(importlib.util.find_spec("rtsss.imageio") is None, reason="rtsss.imageio missing")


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
    d = mutated(("lights", [{"type": "envmap", "file": "sky.png", "strength": 2.0, "rotation": 90}]))
    light = load(d, base_dir=tmp_path).to_core()["lights"][0]
    assert set(light) == {"type", "image", "strength", "rotation"}
    assert light["image"].shape == (4, 8, 3) and light["image"].dtype == np.float32
    np.testing.assert_allclose(light["image"], 1.0)
    assert (light["strength"], light["rotation"]) == (2.0, 90.0)


@needs_imageio
@needs_assets
def test_envmap_from_hdr():
    d = mutated(("lights", [{"type": "envmap", "file": str(ASSETS / "venice_sunset_1k.hdr")}]))
    light = load(d).to_core()["lights"][0]
    assert light["image"].shape == (512, 1024, 3) and light["image"].dtype == np.float32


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


PLY_HEADER = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              "element face {faces}\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n")


@pytest.mark.parametrize("name,text,message", [
    ("t.ply", PLY_HEADER.format(faces=3) + "3 0 1 2\n", "its header declares 3 face elements and the file holds 1"),
    ("h.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", "its header is malformed"),
    ("i.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "a face refers to a vertex the file does not have"),
])
def test_truncated_and_broken_mesh_files_are_named(tmp_path, name, text, message):
    """Found in review: a truncated ASCII PLY rendered the faces it still held without a word; an OBJ face
    index past its vertices and a cut PLY header gave bare IndexErrors."""
    from rtsss.scene import read_mesh_file
    f = tmp_path / name
    f.write_text(text)
    with pytest.raises(SceneError, match=re.escape(message)):
        read_mesh_file(f)
    if name == "t.ply":   # the whole file reads
        f.write_text(PLY_HEADER.format(faces=1) + "3 0 1 2\n")
        assert len(read_mesh_file(f).indices) == 1
