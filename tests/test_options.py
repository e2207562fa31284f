"""The option table of the core (src/render/options.h) is the one source of
every option: its defaults, checks, enum names, the docs' table, the CLI and
the scene reader all derive from it; unknown names are errors everywhere."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from rtsss import _core, options
from rtsss.cli import main as cli_main
from rtsss.scene import schema
from render_util import camera, run, sphere_mesh, subsurface

REPO = Path(__file__).resolve().parents[1]


def tiny_scene():
    return {"camera": camera((0, 0, 3.0), (0, 0, 0), 8, 8), "materials": [subsurface(scale=0.2)],
            "meshes": [sphere_mesh(radius=1.0, subdivisions=2)],
            "lights": [{"type": "constant", "radiance": [1, 1, 1]}]}


def test_docs_table_is_generated_from_the_core_table():
    doc = (REPO / "docs" / "renderer.md").read_text()
    table = options.doc_table(doc)
    assert table is not None, "docs/renderer.md lost its options markers"
    assert table == options.markdown_table(), \
        "docs/renderer.md's option table is out of date: run `rtsss options --update docs/renderer.md`"
    for o in options.OPTION_TABLE:
        assert f"| `{o['name']}` |" in table


def test_table_rows_are_complete():
    names = [o["name"] for o in options.OPTION_TABLE]
    assert len(names) == len(set(names))
    for o in options.OPTION_TABLE:
        assert o["doc"] and o["applies"] and o["group"] in ("integrator", "material", "backend")
        options.check_value(o["name"], o["default"])  # every default passes its own check
        if o["kind"] == "choice":
            assert o["default"] in o["choices"] and o["name"] in options.ENUM_NAMES


@pytest.mark.parametrize("o", options.OPTION_TABLE, ids=lambda o: o["name"])
def test_core_rejects_a_wrong_value_by_name(o):
    """Bypassing the Python checks, the core's own setter names the option:
    no option is known to one side only, and no value falls back silently."""
    bad = {"boolean": 2, "integer": 1.5, "number": "x", "choice": "no_such_name"}[o["kind"]]
    opts = options.check_options("rtsss", 1, 0, 1, {})
    opts[o["name"]] = bad
    with pytest.raises(ValueError, match=rf"^{o['name']} "):
        _core.render(tiny_scene(), opts)


def test_core_rejects_unknown_names():
    opts = options.check_options("rtsss", 1, 0, 1, {})
    with pytest.raises(ValueError, match="no_such_option"):
        _core.render(tiny_scene(), dict(opts, no_such_option=True))
    with pytest.raises(ValueError, match="integrator = 'nope' is not one of 'rtsss', 'randomwalk', 'path'"):
        _core.render(tiny_scene(), dict(opts, integrator="nope"))
    core = tiny_scene()
    core["materials"][0]["type"] = "velvet"
    with pytest.raises(ValueError, match=r"materials\[0\]\.type = 'velvet' is not one of"):
        _core.render(core, opts)
    for kind, message in (("laser", r"lights\[0\]\.type = 'laser' is not one of 'directional'"),
                          ("mesh", r"lights\[0\]\.type: mesh lights come from a mesh's emission")):
        core = tiny_scene()
        core["lights"][0]["type"] = kind
        with pytest.raises(ValueError, match=message):
            _core.render(core, opts)


def test_core_checks_combinations():
    opts = options.check_options("rtsss", 1, 0, 1, {})
    with pytest.raises(ValueError, match="interface = 'index_matched' is only available"):
        _core.render(tiny_scene(), dict(opts, interface="index_matched"))
    with pytest.raises(ValueError, match="rtxcr"):
        _core.render(tiny_scene(), dict(opts, integrator="path", rtxcr_first_hit=True))


@pytest.mark.parametrize("old, new, value", [("boundary", "interface", "dielectric"),
                                             ("profile_samples", "probe_samples", 3)])
def test_deprecated_aliases_warn_and_mean_the_same(old, new, value):
    with pytest.warns(FutureWarning, match=f"'{old}' is deprecated: it is now called '{new}'"):
        a = run(tiny_scene(), "rtsss", 2, seed=4, **{old: value})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b = run(tiny_scene(), "rtsss", 2, seed=4, **{new: value})
    assert np.array_equal(a.color, b.color)
    with pytest.raises(ValueError, match=f"{old} and {new} are the same option"):
        options.check_options("rtsss", 1, 0, 0, {old: value, new: value})


def test_limits_are_the_cores():
    lim = _core.limits()
    assert (schema.MAX_RESOLUTION, schema.MAX_PIXELS, schema.MAX_SPP) == \
        (lim["max_resolution"], lim["max_pixels"], lim["max_spp"])
    core = tiny_scene()
    core["camera"]["width"] = lim["max_resolution"] + 1
    with pytest.raises(ValueError, match=rf"camera.width: {lim['max_resolution'] + 1} is out of range"):
        _core.render(core, options.check_options("path", 1, 0, 1, {}))


def test_material_defaults_are_the_cores():
    core = _core.material_defaults()
    for mtype, fields in schema._MATERIALS.items():
        for key, field in fields.items():
            if key == "type":
                continue
            want = core[mtype][key]
            got = field.default
            assert np.allclose(np.broadcast_to(got, np.shape(want)), want), (mtype, key, got, want)


def test_cli_lists_every_option(capsys):
    assert cli_main(["options"]) == 0
    out = capsys.readouterr().out
    for o in options.OPTION_TABLE:
        assert o["name"] in out
    assert cli_main(["options", "--markdown"]) == 0
    assert capsys.readouterr().out.strip() == options.markdown_table().strip()


def test_docs_material_defaults_are_the_cores():
    """docs/scene.md's material tables show the core's defaults (one set of defaults)."""
    import json
    import re
    doc = (REPO / "docs" / "scene.md").read_text()
    core = _core.material_defaults()
    for mtype, fields in core.items():
        section = re.search(rf"### `{mtype}`\n(.*?)\n###", doc, re.S).group(1)
        for key, want in fields.items():
            row = re.search(rf"^\| `{key}` \| [^|]* \| `([^`]*)` \|", section, re.M)
            assert row, f"docs/scene.md: material {mtype} has no row for {key}"
            got = json.loads(row.group(1))
            assert np.allclose(np.broadcast_to(got, np.shape(want)), want, atol=5e-7), (mtype, key, got, want)


def test_envmap_scale_is_a_deprecated_name_of_strength():
    from rtsss import Scene
    env = np.ones((4, 8, 3), np.float32)
    base = {"camera": {"position": [0, 0, 3], "look_at": [0, 0, 0]}, "film": {"width": 4, "height": 4},
            "materials": {"d": {"type": "diffuse"}}, "shapes": [{"type": "sphere", "material": "d"}]}
    with pytest.warns(FutureWarning, match=r"lights\[0\]\.scale is deprecated for an envmap: it is now called "
                                           "'strength'"):
        old = Scene.from_dict(dict(base, lights=[{"type": "envmap", "image": env, "scale": 2.0}]))
    new = Scene.from_dict(dict(base, lights=[{"type": "envmap", "image": env, "strength": 2.0}]))
    assert old.lights == new.lights or str(old.lights) == str(new.lights)
    with pytest.raises(ValueError, match="give 'strength' only"):
        Scene.from_dict(dict(base, lights=[{"type": "envmap", "image": env, "scale": 2.0, "strength": 1.0}]))
