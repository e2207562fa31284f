"""The command line's inputs as a new user types them (review of the CLI, tenth session): --material with no
scene or with relative texture files, --min-spp against the scene's own adaptive sampling, adaptive sampling
that cannot stop a pixel, -o naming a folder, and compare's outputs, RGBA inputs and --vmax."""

import json
import warnings

import numpy as np
import pytest

from rtsss import cli, imageio

from cli_util import example_scene_file


def run(argv):
    return cli.main([str(a) for a in argv])


def error_line(capsys, argv):
    """The one `rtsss: error:` line of a refused command (exit status 2)."""
    try:
        rc = run(argv)
    except SystemExit as e:   # argparse's refusals
        rc = e.code
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = [ln for ln in err.splitlines() if ln.startswith("rtsss: error:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def tiny(tmp_path, name="o.exr"):
    return ["--spp", "1", "--width", "8", "--height", "8", "-o", tmp_path / name]


def test_material_without_a_scene_is_refused(tmp_path, capsys):
    """Found in review: `rtsss render --material ketchup` rendered the default scene as if it were not given."""
    line = error_line(capsys, ["render", "--material", "ketchup", *tiny(tmp_path)])
    assert "--material applies to a bare mesh" in line and "default scene" in line
    assert not (tmp_path / "o.exr").exists()


@pytest.fixture
def mesh_in_a_subfolder(tmp_path, monkeypatch):
    trimesh = pytest.importorskip("trimesh")
    (tmp_path / "sub").mkdir()
    trimesh.creation.icosphere(2, radius=0.05).export(tmp_path / "sub" / "m.ply")
    monkeypatch.chdir(tmp_path)
    return "sub/m.ply"


def test_material_textures_resolve_against_the_current_folder(tmp_path, capsys, mesh_in_a_subfolder):
    """Found in review: a texture named in --material was looked for beside the mesh, and the error named
    materials.material, a path the user never wrote."""
    from PIL import Image
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tmp_path / "tex.png")
    material = json.dumps({"type": "diffuse", "color": {"texture": "tex.png"}})
    assert run(["render", mesh_in_a_subfolder, "--material", material, *tiny(tmp_path)]) == 0
    line = error_line(capsys, ["render", mesh_in_a_subfolder, "--material", material.replace("tex.png", "no.png"),
                               *tiny(tmp_path, "p.exr")])
    assert line.startswith("rtsss: error: --material.color.texture: no such file") and str(tmp_path / "no.png") in line


def test_min_spp_goes_with_the_scenes_own_adaptive_threshold(tmp_path, capsys):
    """Found in review: --min-spp was refused when the scene file, not the command line, turned adaptive
    sampling on."""
    d = json.loads(example_scene_file(tmp_path, 8).read_text())
    d["integrator"] = {"type": "rtsss", "adaptive_threshold": 0.05}
    f = tmp_path / "a.json"
    f.write_text(json.dumps(d))
    out = tmp_path / "a.exr"
    assert run(["render", f, "--min-spp", "8", "--spp", "64", "-o", out]) == 0
    assert "sample_count" in imageio.read_exr(out)
    line = error_line(capsys, ["render", f, "--min-spp", "8", "--opt", "adaptive_threshold=0", *tiny(tmp_path)])
    assert "--min-spp: applies to adaptive sampling only" in line


@pytest.mark.parametrize("options,named", [
    ({"adaptive_threshold": 0.05}, "has no effect at spp 16"),                          # first check at 16
    ({"adaptive_threshold": 0.05, "adaptive_min_spp": 14}, "has no effect at spp 16"),   # second at 18
    ({"adaptive_min_spp": 4}, "adaptive_min_spp = 4 has no effect"),
])
def test_adaptive_sampling_that_cannot_stop_a_pixel_says_so(options, named):
    """Found in review: --adaptive 0.05 --spp 16 rendered plainly, with no sample_count layer and no word."""
    from rtsss.default_scene import default_scene
    import rtsss
    scene = default_scene()
    scene.set_film(8, 8)
    with pytest.warns(RuntimeWarning, match=named):
        rtsss.render(scene, spp=16, **options)
    with warnings.catch_warnings():   # where it can stop pixels, no warning
        warnings.simplefilter("error")
        rtsss.render(scene, spp=16, adaptive_threshold=0.05, adaptive_min_spp=4)


def test_output_naming_a_folder_is_refused(tmp_path, capsys):
    """Found in review: -o DIR, DIR an existing folder, wrote DIR.exr beside it."""
    (tmp_path / "dd").mkdir()
    line = error_line(capsys, ["render", *tiny(tmp_path)[:-1], tmp_path / "dd"])
    assert "dd: is a directory" in line and not (tmp_path / "dd.exr").exists()


@pytest.fixture
def two_images(tmp_path):
    rng = np.random.default_rng(7)
    a, b = rng.random((6, 5, 3)) + 0.1, rng.random((6, 5, 3)) + 0.1
    imageio.write_exr(tmp_path / "a.exr", {"color": a})
    imageio.write_exr(tmp_path / "b.exr", {"color": b})
    return tmp_path / "a.exr", tmp_path / "b.exr"


@pytest.mark.parametrize("flag", ["--heatmap", "--side-by-side"])
def test_compare_never_writes_over_its_inputs(two_images, capsys, flag):
    """Found in review: `compare t.exr r.exr --heatmap t.exr` replaced t.exr with a PNG."""
    a, b = two_images
    before = a.read_bytes()
    line = error_line(capsys, ["compare", a, b, flag, a])
    assert "would overwrite an input" in line and a.read_bytes() == before
    line = error_line(capsys, ["compare", a, b, "--heatmap", a.with_suffix(".png"), "--side-by-side",
                               a.with_suffix(".png")])
    assert "name the same file" in line


def test_compare_takes_rgba_images_and_refuses_a_vmax_of_zero(two_images, tmp_path, capsys):
    """Found in review: an RGBA EXR (other renderers' usual output) was refused; --vmax 0 drew a garbage
    heatmap after numpy's divide warnings."""
    a, b = two_images
    rgba = np.concatenate([imageio.read_exr(a)["color"], np.ones((6, 5, 1))], axis=2)
    imageio.write_exr(tmp_path / "rgba.exr", {"color": rgba})
    assert run(["compare", tmp_path / "rgba.exr", a, "--json", "--no-flip"]) == 0
    assert json.loads(capsys.readouterr().out)["relative_rmse_all"] == 0
    assert "--vmax: 0 is out of range" in error_line(capsys, ["compare", a, b, "--vmax", "0"])
