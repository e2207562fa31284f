"""The BVH the GPU backend traverses (src/render/bvh.h), checked on the CPU:
its hits agree with Embree's, and the integrators give the same image on it."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import asset_scenes  # noqa: E402

from rtsss import Scene, _core, render  # noqa: E402
from rtsss.default_scene import default_scene  # noqa: E402
from rtsss.rendering import check_options  # noqa: E402


def agreement(scene, rays=100_000, seed=None, builder="sah"):
    seed = np.random.default_rng().integers(0, 2**62) if seed is None else seed
    d = _core.compare_tracers(scene.to_core(), check_options("path", 1, 0, 0, {"bvh_builder": builder}), rays,
                              int(seed))
    return d


def check(d):
    # Closest hits: the same triangle, or one at the same distance (a tie at a
    # shared edge). Embree's test is watertight, Moller-Trumbore is not: rays
    # through an edge or vertex can slip between two triangles, which happens
    # for a few rays in 10^5 here; we allow 1 in 10^4.
    agree = (d["same_triangle"] + d["same_distance"]) / d["rays"]
    assert agree >= 1 - 1e-4, d
    assert d["occlusion_agree"] / d["rays"] >= 1 - 1e-4, d
    # All hits along a ray in one traversal (the probe query) against Embree's
    # successive closest hits: the same surfaces at the same distances; a ray
    # crosses several surfaces, so a slip at an edge is a few times likelier.
    assert d["all_hits_agree"] / d["rays"] >= 1 - 3e-4, d
    assert d["all_hits_total"] > d["hits"], d
    # Each triangle once in a hit list, even where spatial splits reference it from several leaves.
    assert d["all_hits_duplicates"] == 0, d
    assert d["hits"] > 0.2 * d["rays"], d


@pytest.mark.parametrize("builder", ["sah", "embree"])
def test_bvh_agrees_with_embree_on_default_scene(builder):
    check(agreement(default_scene(), builder=builder))


@pytest.mark.skipif(not asset_scenes.ASSETS.exists(), reason="shared assets not present")
@pytest.mark.parametrize("builder", ["sah", "embree"])
@pytest.mark.parametrize("fn", ["head_scene", "dragon_scene"])
def test_bvh_agrees_with_embree_on_assets(fn, builder):
    d = getattr(asset_scenes, fn)(env=False)
    check(agreement(Scene.from_dict(d), builder=builder))


def test_bvh_info_of_both_builders():
    core = default_scene().to_core()
    sah = _core.bvh_info(core, check_options("path", 1, 0, 0, {"bvh_builder": "sah"}))
    emb = _core.bvh_info(core, check_options("path", 1, 0, 0, {"bvh_builder": "embree"}))
    # Our builder references each triangle once; Embree's spatial splits add references.
    assert sah["references"] == sah["triangles"] == emb["triangles"]
    assert emb["references"] >= emb["triangles"]
    for d in (sah, emb):
        # The SAH cost counts at least the root's children and one triangle per ray through the bounds.
        assert 1.0 < d["sah_cost"] < 100.0 and 0 < d["depth"] < 80
        assert d["bytes"] == 64 * d["inner_nodes"] + 52 * d["references"]


@pytest.mark.parametrize("n_tris", [1, 2, 3])
@pytest.mark.parametrize("builder", ["sah", "embree"])
def test_bvh_of_tiny_scenes(n_tris, builder):
    # One to three triangles: the root must still be an inner node (a leaf and an empty sibling for one).
    from rtsss import Scene
    shapes = [{"type": "mesh", "positions": [[i, 0, 0], [i + 1, 0, 0], [i, 1, 0]], "indices": [[0, 1, 2]],
               "material": "m"} for i in range(n_tris)]
    s = Scene.from_dict({"camera": {"position": [0.5, 0.3, 3], "look_at": [0.5, 0.3, 0], "fov": 40},
                         "film": {"width": 8, "height": 8, "spp": 1},
                         "materials": {"m": {"type": "diffuse", "color": [0.5, 0.5, 0.5]}},
                         "shapes": shapes, "lights": [{"type": "constant", "radiance": [1, 1, 1]}]})
    d = agreement(s, rays=20_000, builder=builder)
    assert (d["same_triangle"] + d["same_distance"]) / d["rays"] >= 1 - 1e-3, d
    assert d["all_hits_agree"] / d["rays"] >= 1 - 1e-3, d


def test_integrators_run_on_the_bvh_tracer():
    scene = default_scene()
    scene.width = scene.height = 48
    a = render(scene, spp=2, seed=3, tracer="embree")
    b = render(scene, spp=2, seed=3, tracer="bvh")
    # Same hits consume the same random numbers, so each pixel follows the same
    # paths; the two intersection routines differ in the last bits of t and
    # the barycentrics, so values agree to float round-off, not bit for bit
    # (measured: 99.5% of pixels within 1e-4, all within 1e-3).
    close = np.all(np.isclose(a.color, b.color, rtol=1e-3, atol=1e-6), axis=2).mean()
    assert close > 0.99, close
    assert np.allclose(a.color.mean(), b.color.mean(), rtol=1e-3)
