"""Scenes with the meshes and the environment map in ../shared/assets render
(skipped when the folder is absent, as on a clean clone elsewhere)."""

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import asset_scenes  # noqa: E402

from rtsss import Scene, render  # noqa: E402

pytestmark = pytest.mark.skipif(not asset_scenes.ASSETS.exists(), reason=f"{asset_scenes.ASSETS} not found")


def small(d, w=40):
    if d is None:
        pytest.skip("asset missing")
    d["film"].update(width=w, height=w)
    return d


@pytest.mark.parametrize("name", ["head", "dragon", "bunny"])
def test_asset_scene_renders(name):
    d = small(getattr(asset_scenes, f"{name}_scene")())
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # watertight meshes: no fallback warning
        scene = Scene.from_dict(d)
    r = render(scene, spp=2, seed=1)
    assert r.color.shape == (40, 40, 3)
    assert np.all(np.isfinite(r.color)) and r.color.mean() > 0
    # The subsurface estimators contribute on the mesh.
    assert r.aovs["diffusion"].mean() > 0 and r.aovs["transmission"].mean() > 0


def test_open_bunny_scan_falls_back_with_warning():
    d = small(asset_scenes.bunny_scene(watertight=False))
    with pytest.warns(RuntimeWarning, match="boundary edges"):
        scene = Scene.from_dict(d)
    r = render(scene, spp=1, seed=1)
    assert np.all(np.isfinite(r.color))
    assert r.aovs["diffusion"].max() == 0  # no subsurface material left


def test_hdr_environment_lights_the_scene():
    d = small(asset_scenes.head_scene(env=True))
    assert any(l["type"] == "envmap" for l in d["lights"])
    d["lights"] = [l for l in d["lights"] if l["type"] == "envmap"]
    r = render(Scene.from_dict(d), spp=2, seed=1, integrator="path")
    assert np.all(np.isfinite(r.color)) and r.color.mean() > 0.01
