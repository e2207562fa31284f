"""The world-space bounds (src/render/options.h, docs/scene.md "Limits"):
values past them get one clear error naming the field, before anything
reaches the ray tracer (which aborted the process on some of them: issue
11), and a scene reaching them still renders what it renders at unit scale.

Mutation checks (run by hand): without the Python range of camera.position
the CLI case of 1e19 died by SIGABRT inside Embree; with kMaxCoordinate
raised to 1e10 the scaled-scene test renders at ~5e9 m, where a plane's
normal overflows, and fails."""

from __future__ import annotations

import copy
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from rtsss import Scene, render
from rtsss.options import MAX_COORDINATE, MAX_MEAN_FREE_PATH, MAX_RADIANCE
from rtsss.rendering import render as render_core
from render_util import CoreScene

BASE = {"camera": {"position": [0.0, 0.3, 3.0], "look_at": [0.0, 0.0, 0.0], "fov": 40},
        "film": {"width": 12, "height": 12, "spp": 1},
        "materials": {"skin": {"type": "subsurface", "transmission_color": [0.8, 0.5, 0.4],
                               "scattering_color": [1, 0.4, 0.2], "scale": 0.05},
                      "d": {"type": "diffuse", "color": 0.5}},
        "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.5, "material": "skin"},
                   {"type": "plane", "center": [0, -0.5, 0], "size": [3, 3], "material": "d"}],
        "lights": [{"type": "sphere", "center": [1, 2, 1], "radius": 0.2, "radiance": [30, 30, 30]},
                   {"type": "constant", "radiance": 0.2}]}


def with_value(path, value, base=BASE):
    d = copy.deepcopy(base)
    o = d
    for k in path[:-1]:
        o = o[k]
    if value is None:
        del o[path[-1]]
    else:
        o[path[-1]] = value
    return d


TETRA = {"type": "mesh", "positions": [[1e38, 0, 0], [1e38 + 1e33, 0, 0], [1e38, 1e33, 0], [1e38, 0, 1e33]],
         "indices": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], "material": "skin"}

# (JSON path, value, the path the error names, a word of its message): the crashes of issue 11 first.
OUT_OF_RANGE = [
    (("camera", "position"), [0, 0, 1e19], "camera.position[2]", "1e+08"),
    (("camera", "look_at"), [1e20, 0, 0], "camera.look_at[0]", "1e+08"),
    (("lights", 0, "center"), [1e29, 0, 0], "lights[0].center[0]", "1e+08"),
    (("materials", "skin", "scattering_color"), [1e30, 1, 1], "materials.skin.scattering_color[0]", "mean free path"),
    (("materials", "skin", "scale"), 1e25, "materials.skin.scale", "mean free path"),
    (("shapes", 0, "radius"), 1e30, "shapes[0].radius", "1e+08"),
    (("shapes", 1, "size"), [1e30, 1e30], "shapes[1].size[0]", "1e+08"),
    (("shapes", 1, "transform"), {"translate": [0, 2e8, 0]}, "shapes[1].transform.translate[1]", "1e+08"),
    (("shapes", 1, "transform"), {"scale": 1e9}, "shapes[1]", "after its transform"),
    (("lights", 0, "radius"), 1e25, "lights[0].radius", "1e+08"),
    (("lights", 1, "radiance"), 1.7e38, "lights[1].radiance", "1e+20"),
    (("shapes", 0, "emission"), 1e21, "shapes[0].emission", "1e+20"),
]


@pytest.mark.parametrize("path,value,named,word", OUT_OF_RANGE, ids=[c[2] for c in OUT_OF_RANGE])
def test_values_past_the_bounds_get_one_error_naming_the_field(tmp_path, path, value, named, word):
    """Through the real CLI, in a subprocess: exit status 2 and one line naming the field, never a signal."""
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps(with_value(path, value)))
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "render", str(scene), "-o", str(tmp_path / "o.exr")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("rtsss: error")]
    assert len(lines) == 1 and named in lines[0] and word in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "o.exr").exists()


def test_framing_a_scene_past_the_bound_names_the_camera():
    d = with_value(("camera",), None)
    d["shapes"] = [dict(TETRA, positions=[[9e7, 0, 0], [9e7 + 1e7, 0, 0], [9e7, 1e7, 0], [9e7, 0, 1e7]])]
    d["shapes"][0]["positions"] = [[0, 0, 9.9e7], [1e7, 0, 9.9e7], [0, 1e7, 9.9e7], [0, 0, 8e7]]
    with pytest.raises(Exception, match=r"^camera: the scene gives no camera"):
        Scene.from_dict(d)
    d["shapes"] = [TETRA]  # issue 11's mesh at 1e38 with the camera framed automatically
    with pytest.raises(Exception, match=r"shapes\[0\].*1e\+38.*1e\+08"):
        Scene.from_dict(d)


def test_envmap_brighter_than_the_bound_is_refused():
    d = with_value(("lights",), [{"type": "envmap", "image": np.full((4, 8, 3), 2.0, np.float32),
                                  "strength": 0.6 * MAX_RADIANCE}])
    with pytest.raises(Exception, match=r"lights\[0\]\.strength: the brightest texel times strength is 1\.2e\+20"):
        Scene.from_dict(d)
    d["lights"][0]["strength"] = 0.4 * MAX_RADIANCE   # 0.8e20: allowed
    Scene.from_dict(d)


def test_the_core_checks_the_bounds_itself():
    """A C++ caller bypasses the JSON schema: the core refuses the same values (invalid_argument -> ValueError)."""
    core = Scene.from_dict(BASE).to_core()
    for key, bad, where in ((("camera", "position"), [0.0, 0.0, 1e19], "camera.position[2]"),
                            (("lights", 0, "center"), [1e29, 0.0, 0.0], "lights[0].center[0]"),
                            (("lights", 1, "radiance"), [1e30, 0.0, 0.0], "lights[1].radiance[0]")):
        c = copy.deepcopy(core)
        o = c
        for k in key[:-1]:
            o = o[k]
        o[key[-1]] = np.asarray(bad, np.float32)
        with pytest.raises(ValueError, match=re.escape(where)):
            render_core(CoreScene(c), spp=1)
    c = copy.deepcopy(core)
    c["meshes"][0]["positions"] = c["meshes"][0]["positions"] + np.float32(2 * MAX_COORDINATE)
    with pytest.raises(ValueError, match=r"meshes\[0\]\.positions"):
        render_core(CoreScene(c), spp=1)
    c = copy.deepcopy(core)
    c["materials"][0]["scale"] = 10 * MAX_MEAN_FREE_PATH
    with pytest.raises(ValueError, match=r"mean free path"):
        render_core(CoreScene(c), spp=1)


def scaled(d, k):
    """The scene with every length times k (the medium's mean free path too): the same image."""
    d = copy.deepcopy(d)
    cam = d["camera"]
    cam["position"], cam["look_at"] = [k * x for x in cam["position"]], [k * x for x in cam["look_at"]]
    for s in d["shapes"]:
        s["center"] = [k * x for x in s["center"]]
        if "radius" in s:
            s["radius"] *= k
        if "size" in s:
            s["size"] = [k * x for x in s["size"]]
    light = d["lights"][0]
    light["center"], light["radius"] = [k * x for x in light["center"]], k * light["radius"]
    d["materials"]["skin"]["scale"] *= k
    return d


@pytest.mark.parametrize("integrator", ["path", "rtsss", "randomwalk"])
def test_a_scene_at_the_bound_renders_as_at_unit_scale(integrator):
    """The scene scaled until a coordinate reaches half the bound (its plane's corners at 0.5 MAX_COORDINATE
    along x): same seed, same image up to float rounding; every layer finite. The tolerance (2% of the mean,
    10% per pixel) covers rounding that flips a few paths (measured 0.0-0.3% mean at 1e8)."""
    k = 0.5 * MAX_COORDINATE / 1.5
    d = copy.deepcopy(BASE)
    d["film"].update(width=24, height=24)
    a = render(Scene.from_dict(d), spp=16, integrator=integrator, seed=3)
    b = render(Scene.from_dict(scaled(d, k)), spp=16, integrator=integrator, seed=3)
    for layer in [b.color, *b.aovs.values()]:
        assert np.all(np.isfinite(layer))
    ma, mb = a.color.mean(axis=(0, 1)), b.color.mean(axis=(0, 1))
    assert np.all(np.abs(mb / ma - 1) < 0.02), (ma, mb)
    far = np.abs(b.color - a.color) > 0.1 * np.maximum(a.color, 0.05)
    assert far.mean() < 0.05, far.mean()


@pytest.mark.parametrize("make,field", [
    (lambda s: s.set_camera((0, 0, 4), (0, 0, 0), up=(0, 1e-300, 0)), "camera.up"),
    (lambda s: s.set_camera((0, 0, 4), (0, 0, 4 - 1e-12)), "camera.look_at"),
    (lambda s: s.add_light("directional", direction=(1e-300, 0, 0), irradiance=1), "lights[0].direction"),
    (lambda s: s.add_light("spot", position=(0, 0, 3), direction=(0, 0, -1e-300), intensity=1),
     "lights[0].direction"),
])
def test_vectors_zero_in_float32_are_refused_when_read(make, field):
    """Found in review: these passed the scene (info printed numpy warnings and NaN), then the core refused
    them at render time ('camera.up: not finite'), naming no value. They are zero as the renderer reads
    them (float32), so the scene refuses them, naming the field and the value."""
    from rtsss.scene import Scene, SceneError
    s = Scene()
    with pytest.raises(SceneError, match=re.escape(field) + r" = .*in float32"):
        make(s)


def test_huge_and_tiny_directions_are_normalised_exactly():
    """Found in review: a spot direction of 1e300 overflowed its norm ('overflow encountered'), and inline
    normals of length 1e160 (finite) became zero and were dropped, those of 1e-170 refused as zero."""
    from rtsss.scene import Scene
    s = Scene()
    s.add_material("d", "diffuse")
    s.add_light("spot", position=(0, 0, 3), direction=(0, 0, -1e300), intensity=1)
    assert np.allclose(s.lights[0]["direction"], (0, 0, -1))
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    for length in (1e160, 1e-170):
        s.add_shape("mesh", positions=p, indices=[[0, 1, 2]], normals=np.tile([0, 0, length], (3, 1)), material="d")
        assert np.allclose(s.shapes[-1].normals, [[0, 0, 1]] * 3), length


def test_values_are_shown_as_written():
    """Found in review: indices of 2**63 (uint64) were reported as index -9223372036854775808, a scale of
    1e-300 as 'scale = 0' (its float32 value), and positions [[true, 0, 0], ...] were read as 1.0."""
    from rtsss.scene import Scene, SceneError
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    s = Scene()
    s.add_material("d", "diffuse")
    with pytest.raises(SceneError, match=r"index 9223372036854775808 out of range"):
        s.add_shape("mesh", positions=p, indices=np.full((1, 3), 2**63, dtype=np.uint64), material="d")
    with pytest.raises(SceneError, match=r"positions = .*expected an N x 3 array of numbers"):
        s.add_shape("mesh", positions=[[True, 0, 0], [1, 0, 0], [0, 1, 0]], indices=[[0, 1, 2]], material="d")
    with pytest.raises(SceneError, match=re.escape("scale = 1e-300 is out of range: expected finite, > 0 (0 in "
                                                   "float32, as the renderer reads it)")):
        s.add_material("m", "subsurface", scale=1e-300)


def test_triangles_too_small_for_float32_normals_are_degenerate():
    """Found in review: a sphere of radius 1e-11 m rendered black without a word (its normals square the
    doubled area, 1e-44 m², which underflows float32). Such triangles are dropped as degenerate: a mesh of
    only those is one error; at radius 1e-7 m the sphere still renders."""
    from rtsss.scene import Scene, SceneError
    s = Scene()
    s.add_material("d", "diffuse")
    with pytest.raises(SceneError, match="the mesh has no triangles"):
        s.add_shape("sphere", radius=1e-11, material="d")
    s.add_shape("sphere", radius=1e-7, material="d")
    assert s.shapes[-1].num_triangles > 0
