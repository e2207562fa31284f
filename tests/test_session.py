"""rtsss.Session, progressive rendering for a viewer's loop (issue 13): frames accumulate, in a film the core
keeps between frames, to the image of one render of as many passes (bit for bit, any passes per frame), a
frame returns the layers asked for, a camera move starts over at the new view, and bad input is one clear
error; a stopped or failing frame leaves the film consistent. Mutation checks (each caught): with the first pass not advanced per frame,
test_frames_accumulate_to_one_render fails; without the reset in set_camera, test_a_camera_move fails; with
the kept film's sums cleared between frames (CpuFilm::clear in accumulate), test_frames_accumulate fails;
with the layer mask ignored (every layer averaged and returned), test_a_frame_returns_the_layers_asked_for
fails; with the film's passes counted after the loop instead of per pass (render.cpp),
test_a_stopped_or_failing_frame fails; without the reset in the core's set_camera, the same test fails;
without the re-entry check of the binding's Session lock, it hangs (the callback waits for its own call)."""

import numpy as np
import pytest

import rtsss
from rtsss.scene import Scene

SCENE = {"camera": {"position": [0, 0.3, 3], "look_at": [0, 0, 0]}, "film": {"width": 24, "height": 20, "spp": 4},
         "materials": {"skin": {"type": "subsurface", "transmission_color": [0.8, 0.5, 0.4], "scale": 0.05}},
         "shapes": [{"type": "sphere", "radius": 0.5, "material": "skin"}],
         "lights": [{"type": "directional", "direction": [0.3, -1, -0.5], "irradiance": 2.0},
                    {"type": "constant", "radiance": 0.2}]}


@pytest.mark.parametrize("lookup", ["trace", "hybrid"])
def test_frames_accumulate_to_one_render(lookup):
    scene = Scene.from_dict(SCENE)
    s = rtsss.Session(scene, seed=5, diffusion_lookup=lookup)
    for k in range(1, 5):
        r = s.frame()
        assert r.spp == k == s.passes
    ref = rtsss.render(scene, spp=4, seed=5, diffusion_lookup=lookup)
    for layer in ("color", "albedo", "diffusion", "depth"):
        assert np.array_equal(r.aovs[layer], ref.aovs[layer]), layer
    if lookup == "hybrid":
        assert r.stats["screen_lookups"] == ref.stats["screen_lookups"]
    two = rtsss.Session(scene, seed=5, passes_per_frame=2, diffusion_lookup=lookup)
    two.frame()
    r2 = two.frame()
    for layer in ref.aovs:
        assert np.array_equal(r2.aovs[layer], ref.aovs[layer]), layer
    if lookup == "hybrid":  # the counts of every pass the film holds
        assert r2.stats["screen_lookups"] == ref.stats["screen_lookups"]


def test_a_frame_returns_the_layers_asked_for():
    scene = Scene.from_dict(SCENE)
    s = rtsss.Session(scene, seed=3)
    r = s.frame(2, layers=["depth"])
    assert sorted(r.aovs) == ["color", "depth"]  # the colour always
    ref = rtsss.render(scene, spp=3, seed=3)
    r = s.frame(1, layers=["diffusion"])
    assert set(r.aovs) == {"color", "specular", "diffusion", "transmission", "single_scattering"}
    assert np.array_equal(r.color, ref.color) and np.array_equal(r.aovs["diffusion"], ref.aovs["diffusion"])
    with pytest.raises(ValueError, match="layers: unknown layer 'colour'"):
        s.frame(layers=["colour"])
    with pytest.raises(ValueError, match="layers = 'color': expected a list"):
        s.frame(layers="color")


def test_a_camera_move_starts_over_at_the_new_view():
    scene = Scene.from_dict(SCENE)
    s = rtsss.Session(scene, seed=2, diffusion_lookup="hybrid")
    s.frame(3)
    s.set_camera([1.5, 0.5, 2.5], [0, 0, 0])
    assert s.passes == 0
    r = s.frame(2)
    moved = Scene.from_dict(dict(SCENE, camera={"position": [1.5, 0.5, 2.5], "look_at": [0, 0, 0]}))
    ref = rtsss.render(moved, spp=2, seed=2, diffusion_lookup="hybrid")
    for layer in ref.aovs:  # every layer of the film starts over, and the screen counts
        assert np.array_equal(r.aovs[layer], ref.aovs[layer]), layer
    assert r.stats["screen_lookups"] == ref.stats["screen_lookups"]
    assert scene.camera["position"] == (0.0, 0.3, 3.0)  # the caller's scene is not moved


def _core_session(scene, integrator=None, seed=0, **options):
    from rtsss import _core
    from rtsss.rendering import render_options
    return _core.Session(scene.to_core(), render_options(scene, 1, integrator, seed, 0, options))


def test_a_stopped_or_failing_frame_leaves_the_film_consistent():
    """A progress callback returning False ends the frame after its pass (stopped); one that raises (a
    second Ctrl-C) leaves the passes it saw in the film, counted: the next frames still add up to one
    render."""
    scene = Scene.from_dict(SCENE)
    core = _core_session(scene, seed=6)
    out = core.accumulate(lambda done, total: False, 3, ["color"])
    assert out["spp"] == 1 and out["stopped"] and core.passes == 1

    def boom(done, total):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        core.accumulate(boom, 3, ["color"])
    assert core.passes == 2
    out = core.accumulate(None, 2, ["color"])
    assert out["spp"] == 4
    assert np.array_equal(out["color"], rtsss.render(scene, spp=4, seed=6).color)
    core.set_camera(scene.to_core()["camera"])  # the core's own camera move starts over too
    assert core.passes == 0
    # a callback that calls its own session is refused, not left waiting for itself
    with pytest.raises(RuntimeError, match="progress callback may not call the session"):
        core.accumulate(lambda done, total: core.passes, 2, ["color"])
    assert core.passes == 1


def test_layers_follow_the_integrator():
    scene = Scene.from_dict(SCENE)
    s = rtsss.Session(scene, integrator="path")
    assert "diffusion" not in s.frame().aovs and "albedo" in s.frame().aovs
    with pytest.raises(ValueError, match="'diffusion' .*rtsss integrator only"):
        s.frame(layers=["diffusion"])
    assert sorted(s.frame(layers=(x for x in ["depth"])).aovs) == ["color", "depth"]  # any iterable
    with pytest.raises(ValueError, match="layers = 3: expected a list"):
        s.frame(layers=3)
    with pytest.raises(ValueError, match="rtsss integrator only"):
        _core_session(scene, integrator="path").accumulate(None, 1, ["specular"])


@pytest.mark.parametrize("make, message", [
    (lambda sc: rtsss.Session(sc, passes_per_frame=0), "passes_per_frame = 0: expected an integer >= 1"),
    (lambda sc: rtsss.Session(sc, adaptive_threshold=0.05), "adaptive_threshold = 0.05: adaptive sampling"),
    (lambda sc: rtsss.Session(sc).frame(-1), r"passes = -1: expected an integer in \[1, "),
    (lambda sc: rtsss.Session(sc).set_camera([0, 0, 3], [0, 0, 0], fov=500), "fov"),
    (lambda sc: rtsss.Session(sc, diffusion_lookup="screne"), "diffusion_lookup = 'screne'"),
])
def test_bad_input_is_one_clear_error(make, message):
    with pytest.raises(ValueError, match=message):
        make(Scene.from_dict(SCENE))


def test_the_core_session_checks_what_it_is_given():
    from rtsss import _core
    from rtsss.rendering import render_options
    scene = Scene.from_dict(SCENE)
    core = scene.to_core()
    s = _core.Session(core, render_options(scene, 1, None, 0, 0, {}))
    bad = dict(core["camera"], fov=500.0)
    with pytest.raises(ValueError, match="camera.fov: must be in"):
        s.set_camera(bad)
    with pytest.raises(ValueError, match="a session's film is 24x20"):
        s.set_camera(dict(core["camera"], width=32))
    with pytest.raises(ValueError, match="spp = 0 is out of range"):
        s.render(None, 0, 0)


def test_frame_checks_its_arguments_as_render_does(monkeypatch):
    """Found in review: frame(denoise="no") denoised; frame(denoise=True) without pyoidn rendered its passes
    into the film, then failed, losing that image; frame(passes=np.int64(2)) was refused and passes=2**40
    gave nanobind's raw TypeError."""
    import builtins
    s = rtsss.Session(Scene.from_dict(SCENE), seed=1)
    assert s.frame(passes=np.int64(2)).spp == 2
    for bad in (2**40, 0, 1.5, True):
        with pytest.raises(ValueError, match=r"passes = .*expected an integer in \[1, "):
            s.frame(passes=bad)
    with pytest.raises(ValueError, match="denoise = 'no': expected True or False"):
        s.frame(denoise="no")
    real_import = builtins.__import__

    def no_pyoidn(name, *args, **kw):
        if name == "pyoidn":
            raise ImportError("No module named 'pyoidn'")
        return real_import(name, *args, **kw)
    monkeypatch.setattr(builtins, "__import__", no_pyoidn)
    with pytest.raises(ImportError, match="pyoidn"):
        s.frame(denoise=True)
    assert s.frame().spp == 3   # (passes_per_frame 1: the failed frame added none)


def test_the_realtime_settings_are_in_the_python_api():
    """Found in review: the real-time option set existed only as rtsss.cli.PRESETS; a viewer loop had to copy
    it by hand. rtsss.settings gives it (a copy), the one the command line uses."""
    from rtsss import cli
    opts = rtsss.settings("realtime")
    assert opts == cli.PRESETS["realtime"] and opts is not cli.PRESETS["realtime"]
    s = rtsss.Session(Scene.from_dict(SCENE), **opts)
    assert s.frame().stats["screen_lookups"] > 0   # screen lookups, as the settings ask
    with pytest.raises(ValueError, match="settings = 'fast'"):
        rtsss.settings("fast")
