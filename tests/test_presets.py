"""Named materials (rtsss.presets, docs/materials.md): the measured media of Jensen et al. 2001 keep their
coefficients and show, through their own interface, the colour their preset claims; presets in scene files,
in Python and on the command line; clear errors."""

import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from rtsss import lib, presets
from rtsss.scene import Scene, SceneError

from cli_util import run_cli
from scene_util import base_dict

JENSEN = sorted(presets.JENSEN_2001)


@pytest.mark.parametrize("name", JENSEN)
def test_measured_media_keep_their_coefficients(name):
    s, a, ior = presets.JENSEN_2001[name]
    m = presets.lookup(name)
    sigma_t = np.add(s, a)
    mfp_mm = np.array(m["scattering_color"]) * m["scale"] * 1e3
    assert np.allclose(mfp_mm, 1 / sigma_t, rtol=1e-3) and m["ior"] == ior and m["anisotropy"] == 0
    back = lib.albedo_map_single_scattering_albedo(np.array(m["transmission_color"]), 0.0, ior, m["roughness"])
    assert np.allclose(back, np.divide(s, sigma_t), atol=2e-3), (back, np.divide(s, sigma_t))


@pytest.mark.parametrize("name", [n for n in JENSEN if n != "spectralon"])
def test_measured_media_show_their_colour_through_their_interface(name):
    """The colour a thick slab of the medium shows under its own rough interface (ior, roughness 0.3),
    (URU - R_s) / (1 - R_s), is the preset's transmission_color (the map's promise: 2% or 0.005). The judge
    is bench/albedo_rough_table.py's adding of the medium's adding-doubling matrix and the whole microsurface,
    with fresh walks (tests/test_albedo_map_rough.py holds it to the exact rough half-space). Under a smooth
    interface (adding-doubling alone) the same media show up to 4.6% less (ketchup's blue)."""
    pytest.importorskip("iadpython")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    import albedo_rough_table as R
    s, a, ior = presets.JENSEN_2001[name]
    m = presets.lookup(name)
    ops = R.interface(ior, m["roughness"], seed=sum(map(ord, name)), walks=20_000)
    for c in range(3):
        shown = R.shown(R.medium(s[c] / (s[c] + a[c]), 0.0), ops)
        colour = m["transmission_color"][c]
        assert abs(shown - colour) <= max(0.02 * colour, 0.005), (name, c, shown, colour)


def load(d):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Scene.from_dict(d)


def test_preset_in_a_scene_with_overrides_and_units():
    d = base_dict()
    d["materials"]["skin"] = {"type": "subsurface", "preset": "Skin1", "roughness": 0.6}
    m = load(d).materials["skin"]
    ref = presets.lookup("skin1")
    assert m["roughness"] == 0.6 and np.allclose(m["transmission_color"], ref["transmission_color"])
    assert m["scale"] == pytest.approx(ref["scale"])
    d["materials"]["skin"] = {"type": "subsurface", "preset": "skin1", "units": "mm"}
    assert load(d).materials["skin"]["scale"] == pytest.approx(ref["scale"] * 1000)
    s = Scene()
    s.add_material("wax", "subsurface", preset="wax", scale=0.01)
    assert s.materials["wax"]["scale"] == 0.01


@pytest.mark.parametrize("material,field,text", [
    ({"type": "subsurface", "preset": "skinn1"}, "materials.skin.preset", "did you mean 'skin1'"),
    ({"type": "subsurface", "preset": 3}, "materials.skin.preset", "expected a preset name"),
    ({"type": "subsurface", "preset": "skin1", "units": "furlong"}, "materials.skin.units", "'mm'"),
    ({"type": "subsurface", "preset": "skin1", "units": ["mm"]}, "materials.skin.units", "'mm'"),   # fuzz: TypeError
    ({"type": "subsurface", "units": "mm"}, "materials.skin.units", "applies to a preset only"),
    ({"type": "diffuse", "preset": "skin1"}, "materials.skin.type", "a preset is a subsurface material"),
    ({"type": "subsurface", "name": "Skin1"}, "materials.skin.name", "\"preset\" here"),
])
def test_bad_presets_are_one_error_naming_the_field(material, field, text):
    d = base_dict()
    d["materials"]["skin"] = material
    with pytest.raises(SceneError, match=text) as e:
        load(d)
    assert e.value.path == field, e.value.path


def test_cli_presets_and_material_by_name(tmp_path):
    r = run_cli("presets")
    assert r.returncode == 0 and all(n in r.stdout for n in presets.names()) and "Jensen" in r.stdout
    j = run_cli("presets", "--json")
    assert json.loads(j.stdout)["ketchup"]["material"]["type"] == "subsurface"
    trimesh = pytest.importorskip("trimesh")
    trimesh.creation.icosphere(subdivisions=2, radius=0.05).export(tmp_path / "m.ply")
    ok = run_cli("render", str(tmp_path / "m.ply"), "--material", "jade",
                         "--spp", "1", "--width", "16", "--height", "16", "-o", str(tmp_path / "m.png"))
    assert ok.returncode == 0, ok.stderr
    bad = run_cli("render", str(tmp_path / "m.ply"), "--material", "jdae",
                          "-o", str(tmp_path / "n.png"))
    assert bad.returncode == 2 and "did you mean 'jade'" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.parametrize("name", presets.names())
def test_every_preset_is_a_valid_material(name):
    m = presets.lookup(name)
    lib.validate_material(m["transmission_color"], m["scattering_color"], m["scale"], m["anisotropy"])


def test_the_json_of_docs_materials_loads():
    """The scene-file snippets of docs/materials.md are materials as written."""
    import re
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "docs" / "materials.md").read_text()
    blocks = re.findall(r"^```json\n(.*?)^```", text, re.S | re.M)
    assert len(blocks) == 2
    for b in blocks:
        body = json.loads("{" + b + "}" if b.lstrip().startswith('"materials"') else '{"m": ' + b + "}")
        mats = body.get("materials", body)
        d = base_dict()
        d["materials"].update(mats)
        scene = load(d)
        assert all(k in scene.materials for k in mats)


def test_render_preset_flag_is_now_settings(tmp_path):
    """`render --preset realtime` (integrator settings) read like `rtsss presets` (materials): it is
    `--settings` now; the old spelling still works, with a warning that says so."""
    r = run_cli("render", "--preset", "realtime", "--width", "8",
                        "--height", "8", "--spp", "1", "-o", str(tmp_path / "a.png"))
    assert r.returncode == 0 and "--preset is now --settings" in r.stderr, r.stderr
    ok = run_cli("render", "--settings", "realtime", "--width", "8",
                         "--height", "8", "--spp", "1", "-o", str(tmp_path / "b.png"))
    assert ok.returncode == 0 and "warning" not in ok.stderr, ok.stderr


def test_material_replaces_every_material_of_a_gltf(tmp_path):
    """`rtsss render model.glb --material skin1` (issue 12: mesh.obj|ply|glb --material): the glTF's
    materials are all the preset; a JSON scene still refuses it."""
    from pathlib import Path
    ex = Path(__file__).resolve().parents[1] / "examples"
    s = Scene.from_file(ex / "media.glb", material={"type": "subsurface", "preset": "skin1"})
    skin1 = presets.lookup("skin1")
    for name in ("skin", "jade", "marble", "wax", "ketchup"):   # the floor, an open plane, falls back to diffuse
        m = s.materials[name]
        assert m["type"] == "subsurface" and np.allclose(m["transmission_color"], skin1["transmission_color"])
    r = run_cli("render", str(ex / "media.glb"), "--material", "jade",
                        "--spp", "1", "--width", "16", "--height", "8", "-o", str(tmp_path / "g.png"))
    assert r.returncode == 0, r.stderr
    bad = run_cli("render", str(ex / "scene.json"), "--material", "jade",
                          "-o", str(tmp_path / "j.png"))
    assert bad.returncode == 2 and "names its own materials" in bad.stderr


def test_null_beside_a_preset_means_absent():
    """Review finding: {"preset": "jade", "roughness": null} gave the schema's default roughness, not jade's."""
    d = base_dict()
    d["materials"]["skin"] = {"type": "subsurface", "preset": "jade", "roughness": None, "ior": None}
    m = load(d).materials["skin"]
    jade = presets.lookup("jade")
    assert m["roughness"] == jade["roughness"] and m["ior"] == jade["ior"]


@pytest.mark.parametrize("key,source", [("radius", "Cycles' Subsurface Radius"),
                                        ("subsurface_radius", "Cycles' Subsurface Radius"),
                                        ("mfp", "pbrt-v4's mfp")])
def test_keys_from_cycles_and_pbrt_name_what_they_are_here(key, source):
    """Cycles' radius and pbrt-v4's mfp in a subsurface material: one error naming the key, what it is in rtsss
    (scattering_color times scale), docs/materials.md and every key a subsurface material takes, preset and
    units included; the same beside a preset and through Scene.add_material. Mutation check: with the hint
    table emptied, the error is the bare "unknown key 'radius' (known: ...)" on materials.skin, and this fails."""
    for material in ({"type": "subsurface", key: [1.0, 0.2, 0.1]}, {"preset": "skin1", key: 0.004}):
        d = base_dict()
        d["materials"]["skin"] = material
        with pytest.raises(SceneError) as e:
            load(d)
        text = str(e.value)
        assert e.value.path == f"materials.skin.{key}" and text.startswith(f"materials.skin.{key}: unknown key"), text
        assert source in text and "scattering_color times scale" in text and "docs/materials.md" in text, text
        assert text.endswith("known keys: type, transmission_color, scattering_color, scale, anisotropy, roughness, "
                             "ior, preset, units)"), text
    with pytest.raises(SceneError, match=source):
        Scene().add_material("skin", "subsurface", **{key: 0.5})


def test_an_unknown_subsurface_key_lists_preset_and_units():
    """The list of known keys an unknown key of a subsurface material gets names preset and units too (they are
    keys of a subsurface material as written). Mutation check: checking the keys against the schema's table
    alone (before the preset is applied) drops them from the list, and this fails."""
    d = base_dict()
    d["materials"]["skin"] = {"type": "subsurface", "sigma_x": 1.0}
    with pytest.raises(SceneError) as e:
        load(d)
    assert str(e.value) == ("materials.skin: unknown key 'sigma_x' (known: type, transmission_color, "
                            "scattering_color, scale, anisotropy, roughness, ior, preset, units)"), str(e.value)
    d["materials"]["skin"] = {"type": "subsurface", "unit": "mm", "preset": "skin1"}
    with pytest.raises(SceneError, match=r"unknown key 'unit' \(did you mean 'units'\?\)"):
        load(d)
