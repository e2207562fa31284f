"""Tests of the Scene Python API's results: the core scene dicts, info(), two-sided emitters and the docs."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from rtsss import scene as scene_module
from rtsss.scene import Scene, SceneError, load_scene
from scene_util import base_dict, inline_mesh, load, write_png

trimesh = pytest.importorskip("trimesh")

REPO = Path(__file__).resolve().parents[1]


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


# ===================================================================== two-sided emitters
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
