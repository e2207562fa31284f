"""glTF values that mean what they say (review of the glTF loader, tenth session): an ``extras.rtsss`` block
with a preset or of another type is that material whole; how much light a material's transmission lets
into its volume; images stored in buffer views; malformed values named by their glTF field; a material
given to replace the file's (``Scene.from_file(f, material)``, ``--material``) skips the file's own."""

import base64
import io
import json
import warnings

import numpy as np
import pytest

from rtsss import presets
from rtsss.scene import Scene, SceneError, pack_glb, read_gltf_json

from test_gltf_media import SKIN, load, trimesh_glb

trimesh = pytest.importorskip("trimesh")


def edited_glb(tmp_path, edit, ext=SKIN, name="t.glb", **kw):
    """trimesh_glb's box, its JSON then changed by edit(gltf)."""
    f = trimesh_glb(tmp_path, ext, name=name, **kw)
    gltf, binary = read_gltf_json(f)
    edit(gltf)
    f.write_bytes(pack_glb(gltf, binary))
    return f


def with_extras(extras):
    return lambda g: g["materials"][0].update({"extras": extras})


def test_a_preset_block_is_the_preset_whatever_the_extensions_say(tmp_path):
    """Found in review: the medium of the extensions and the base colour overrode the preset's keys."""
    s, _ = load(edited_glb(tmp_path, with_extras({"rtsss": {"preset": "jade", "roughness": 0.3}})))
    want = presets.resolve({"type": "subsurface", "preset": "jade", "roughness": 0.3}, "m")
    got = s.materials["m"]
    assert got["type"] == "subsurface"
    for key in ("transmission_color", "scattering_color", "scale", "anisotropy", "ior", "roughness"):
        assert np.allclose(got[key], want[key]), key


def test_a_block_of_another_type_takes_nothing_from_the_medium(tmp_path):
    """Found in review: a diffuse block on a volume_scatter material was refused ('unknown key
    transmission_color'), the medium's keys leaking into it."""
    s, warned = load(edited_glb(tmp_path, with_extras({"rtsss": {"type": "diffuse"}}),
                                pbr={"baseColorFactor": [0.2, 0.4, 0.6, 1]}))
    assert s.materials["m"]["type"] == "diffuse" and not warned, warned
    assert np.allclose(s.materials["m"]["color"], [0.2, 0.4, 0.6])


def test_extras_of_any_type_are_allowed_and_a_wrong_block_is_named(tmp_path):
    s, _ = load(edited_glb(tmp_path, with_extras([1, 2])))   # glTF: extras may be anything
    assert s.materials["m"]["type"] == "subsurface"
    with pytest.raises(SceneError, match=r"materials\[0\]\.extras\.rtsss = 'jade': expected an object"):
        Scene.from_file(edited_glb(tmp_path, with_extras({"rtsss": "jade"}), name="u.glb"))


def transmission(diffuse=None, clear=None, colour=None):
    ext = {k: v for k, v in SKIN.items() if k != "KHR_materials_diffuse_transmission"}
    if diffuse is not None or colour is not None:
        ext["KHR_materials_diffuse_transmission"] = {
            **({} if diffuse is None else {"diffuseTransmissionFactor": diffuse}),
            **({} if colour is None else {"diffuseTransmissionColorFactor": colour})}
    if clear is not None:
        ext["KHR_materials_transmission"] = {"transmissionFactor": clear}
    return ext


@pytest.mark.parametrize("ext", [transmission(), transmission(diffuse=0.0), transmission(clear=0.0),
                                 transmission(colour=[1, 1, 1])])
def test_a_surface_that_lets_no_light_in_is_opaque(tmp_path, ext):
    """glTF: without a transmission factor above 0, the volume is never entered. Found in review: such a
    material became a full subsurface one without a word."""
    s, warned = load(trimesh_glb(tmp_path, ext, required=list(ext)))
    assert s.materials["m"]["type"] == "diffuse"
    assert any("no light enters" in w for w in warned), warned


@pytest.mark.parametrize("ext,named", [
    (transmission(diffuse=0.3), "diffuseTransmissionFactor 0.3 is rendered as 1"),
    (transmission(clear=0.2), "KHR_materials_transmission.transmissionFactor 0.2 is rendered as 1"),
    (transmission(diffuse=1.0, colour=[1, 0.5, 0.5]), "diffuseTransmissionColorFactor [1, 0.5, 0.5] is not"),
])
def test_a_partial_or_tinted_transmission_is_named_and_refused_when_required(tmp_path, ext, named):
    s, warned = load(trimesh_glb(tmp_path, ext))
    assert s.materials["m"]["type"] == "subsurface"
    assert any(named in w for w in warned), warned
    with pytest.raises(SceneError, match="a loader must refuse it"):
        Scene.from_file(trimesh_glb(tmp_path, ext, required=list(ext), name="r.glb"))


def scatter_texture_gltf(tmp_path, in_buffer_view: bool):
    """A .gltf (not a .glb) whose multiscatterColorTexture image is a data: URI, or lies in a buffer view of
    its data: URI buffer."""
    from PIL import Image
    f = trimesh_glb(tmp_path, SKIN)
    gltf, binary = read_gltf_json(f)
    rgb8 = np.array([[[255, 128, 0], [0, 64, 255]], [[10, 20, 30], [200, 200, 200]]], dtype=np.uint8)
    png = io.BytesIO()
    Image.fromarray(rgb8).save(png, format="PNG")
    png = png.getvalue()
    if in_buffer_view:
        start = len(binary) + (-len(binary) % 4)
        binary = binary + b"\0" * (start - len(binary)) + png
        gltf["bufferViews"].append({"buffer": 0, "byteOffset": start, "byteLength": len(png)})
        gltf["images"] = [{"bufferView": len(gltf["bufferViews"]) - 1, "mimeType": "image/png"}]
    else:
        gltf["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(png).decode()}]
    gltf["buffers"] = [{"byteLength": len(binary),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(binary).decode()}]
    gltf["textures"] = [{"source": 0}]
    gltf["materials"][0]["extensions"]["KHR_materials_volume_scatter"] = {"multiscatterColorTexture": {"index": 0}}
    out = tmp_path / f"tex{int(in_buffer_view)}.gltf"
    out.write_text(json.dumps(gltf))
    return out


def test_an_image_in_a_buffer_view_of_a_gltf_is_read(tmp_path):
    """Found in review: only a .glb's binary chunk was read for a buffer view (UnidentifiedImageError)."""
    a, _ = load(scatter_texture_gltf(tmp_path, in_buffer_view=True))
    b, _ = load(scatter_texture_gltf(tmp_path, in_buffer_view=False))
    tex = a.materials["m"]["transmission_texture"]
    assert tex is not None and tex.shape == (2, 2, 3)
    assert np.array_equal(tex, b.materials["m"]["transmission_texture"])


def light_node(gltf, light):
    gltf.setdefault("extensions", {})["KHR_lights_punctual"] = {"lights": [light]}
    gltf["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": 0}}})
    gltf["scenes"][0]["nodes"].append(len(gltf["nodes"]) - 1)


def camera_node(gltf, perspective):
    gltf["cameras"] = [{"type": "perspective", "perspective": perspective}]
    gltf["nodes"].append({"camera": 0, "translation": [0, 0, 1]})
    gltf["scenes"][0]["nodes"].append(len(gltf["nodes"]) - 1)


def set_ext(key, value):
    return lambda g: g["materials"][0]["extensions"][key].update(value)


@pytest.mark.parametrize("edit,field", [
    (lambda g: g["materials"][0].update(pbrMetallicRoughness={"baseColorFactor": "red"}),
     "materials[0].pbrMetallicRoughness.baseColorFactor = 'red'"),
    (lambda g: g["materials"][0].update(emissiveFactor=[1, 1, 1], extensions={
        "KHR_materials_emissive_strength": {"emissiveStrength": "5"}}), "emissiveStrength = '5'"),
    (lambda g: light_node(g, {"type": "point"}) or g["nodes"][-1]["extensions"]["KHR_lights_punctual"].update(
        light=3), "KHR_lights_punctual.light = 3: not a light of this file"),
    (lambda g: light_node(g, {"intensity": 2}), "lights[0].type = None: expected one of"),
    (lambda g: light_node(g, {"type": "spot", "spot": {"innerConeAngle": 0.9, "outerConeAngle": 0.5}}),
     "innerConeAngle 0.9 and outerConeAngle 0.5"),
    (lambda g: camera_node(g, {"yfov": "1"}), "cameras[0].perspective.yfov = '1'"),
    (set_ext("KHR_materials_volume_scatter", {"multiscatterColor": [1.8, 0.5, 0.5]}),
     "multiscatterColor = [1.8, 0.5, 0.5]: expected each channel in [0, 1]"),
    (set_ext("KHR_materials_volume", {"thicknessFactor": -1}), "thicknessFactor = -1: expected >= 0"),
    (set_ext("KHR_materials_volume_scatter", {"multiscatterColorTexture": {"index": 0, "texCoord": "a"}}),
     "texCoord = 'a': expected an integer"),
    (lambda g: g.update(extensionsRequired="KHR_materials_volume"), "extensionsRequired = 'KHR_materials_volume'"),
])
def test_malformed_values_name_their_field(tmp_path, edit, field):
    """Found in review: these gave IndexError, KeyError, TypeError or numpy messages naming no field, or
    (multiscatterColor, thicknessFactor) were clipped or misreported without a word."""
    def add_texture(g):
        g["textures"], g["images"] = [{"source": 0}], [{"uri": "data:image/png;base64,"}]
        edit(g)
    with pytest.raises(SceneError, match=re_escape(field)):
        Scene.from_file(edited_glb(tmp_path, add_texture))


def re_escape(text):
    import re
    return re.escape(text)


def test_a_replacing_material_skips_the_files_own(tmp_path):
    """Found in review: --material on a glTF still warned about, or refused, the materials it replaces."""
    bad = {"KHR_materials_volume_scatter": {"multiscatterColor": [0.5, 0.5, 0.5]},
           "KHR_materials_ior": {"ior": 7}}
    f = trimesh_glb(tmp_path, bad, required=list(bad))
    with pytest.raises(SceneError):
        Scene.from_file(f)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = Scene.from_file(f, "wax")   # a preset's name, as --material takes it
    assert np.allclose(s.materials["m"]["transmission_color"], presets.lookup("wax")["transmission_color"])
    with pytest.raises(SceneError, match="material = 3: expected a material dict or a preset name"):
        Scene.from_file(f, 3)


def test_null_preset_and_units_mean_absent():
    """docs/scene.md: null is the same as absent. Found in review: both were errors."""
    s = Scene()
    s.add_material("a", "subsurface", preset=None, units=None)
    s.add_material("b", "subsurface")
    assert s.materials["a"] == s.materials["b"]


def test_a_framed_camera_refits_a_new_film_aspect():
    """Found in review: a camera framed for 512x512 cropped a portrait film set afterwards (the CLI's
    --width/--height on a mesh or a file without a camera)."""
    def framed(width, height, later):
        s = Scene()
        if not later:
            s.set_film(width, height)
        s.add_material("m", "diffuse")
        s.add_shape("sphere", center=[0, 0, 0], radius=1.0, material="m")
        s.frame()
        if later:
            s.set_film(width, height)
        return s.camera
    assert framed(16, 64, later=True) == framed(16, 64, later=False)
    assert framed(64, 16, later=True) == framed(512, 512, later=False)   # landscape: the vertical fov fits
    s = Scene()   # a camera that was given stays where it is
    s.set_camera([0, 0, 5], [0, 0, 0])
    s.set_film(16, 64)
    assert s.camera["position"] == (0.0, 0.0, 5.0)


def test_export_without_extras_warns_that_conductors_read_back_as_diffuse(tmp_path):
    """docs/scene.md: only extras.rtsss carries conductor and plastic materials. Found in review: the doc said
    every material came back, and the export said nothing."""
    from rtsss.scene.gltf_materials import export_gltf
    s = Scene()
    s.add_material("metal", "conductor")
    s.add_shape("sphere", center=[0, 0, 0], radius=0.1, material="metal", subdivisions=1)
    with pytest.warns(RuntimeWarning, match="metal are written as core glTF PBR only"):
        export_gltf(s, tmp_path / "x.glb", extras=False)
    back, _ = load(tmp_path / "x.glb")
    assert back.materials["metal"]["type"] == "diffuse"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        export_gltf(s, tmp_path / "y.glb")
    assert load(tmp_path / "y.glb")[0].materials["metal"]["type"] == "conductor"


def test_an_ior_above_rtsss_range_renders_as_3_with_a_warning(tmp_path):
    """Found in review: glTF allows any ior >= 1 (KHR_materials_ior's schema has no maximum), but a valid file
    with ior 3.5 was refused. It now renders as 3 and says so; a required extension still refuses it, and an
    ior below 1 (invalid glTF) is an error naming the field."""
    s, warned = load(trimesh_glb(tmp_path, {**SKIN, "KHR_materials_ior": {"ior": 3.5}}))
    assert s.materials["m"]["ior"] == 3.0
    assert any("KHR_materials_ior.ior 3.5 is rendered as 3" in w for w in warned), warned
    with pytest.raises(SceneError, match="KHR_materials_ior"):
        Scene.from_file(trimesh_glb(tmp_path, {**SKIN, "KHR_materials_ior": {"ior": 3.5}}, name="r.glb",
                                    required=["KHR_materials_ior"]))
    spec = {k: v for k, v in SKIN.items() if k != "KHR_materials_ior"}
    spec["KHR_materials_specular"] = {"specularFactor": 40.0}   # F0 = 40 * 0.04 = 1.6, above ior 3's 0.25
    s, warned = load(trimesh_glb(tmp_path, spec, name="s.glb"))
    assert s.materials["m"]["ior"] == pytest.approx(3.0)
    assert any("specular reflectance 1.6 at normal incidence is rendered as 0.25" in w for w in warned), warned


def test_render_never_overwrites_the_files_a_gltf_names(tmp_path, capsys):
    """Found in review: a .gltf's images and buffers were not inputs of the scene, so `rtsss render
    model.gltf -o tex.png` replaced the scene's own texture with the render."""
    from rtsss import cli
    f = scatter_texture_gltf(tmp_path, in_buffer_view=False)
    gltf = json.loads(f.read_text())
    (tmp_path / "tex.png").write_bytes(base64.b64decode(gltf["images"][0]["uri"].split(",", 1)[1]))
    (tmp_path / "geo.bin").write_bytes(base64.b64decode(gltf["buffers"][0]["uri"].split(",", 1)[1]))
    gltf["images"][0]["uri"], gltf["buffers"][0]["uri"] = "tex.png", "geo.bin"
    f.write_text(json.dumps(gltf))
    s, _ = load(f)
    assert {p.name for p in s.input_files} >= {f.name, "tex.png", "geo.bin"}
    before = (tmp_path / "tex.png").read_bytes()
    for out in ("tex.png", "tex.exr"):   # -o tex.exr writes tex.png beside it
        assert cli.main(["render", str(f), "--spp", "1", "--width", "8", "--height", "8", "-o",
                         str(tmp_path / out)]) == 2
        assert "would overwrite an input" in capsys.readouterr().err
    assert (tmp_path / "tex.png").read_bytes() == before
    scene = tmp_path / "s.json"   # a JSON scene's glTF mesh file: its buffers are inputs too
    scene.write_text(json.dumps({"shapes": [{"type": "mesh", "file": f.name, "material": "m"}],
                                 "lights": [{"type": "constant", "radiance": 1}],
                                 "materials": {"m": {"type": "diffuse"}}}))
    assert (tmp_path / "geo.bin").resolve() in Scene.from_file(scene).input_files
