"""The BVH the GPU backend traverses (src/render/bvh.h, and the wide layout
src/render/cwbvh.h), checked on the CPU: its hits agree with Embree's, and
the integrators give the same image on it."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import asset_scenes  # noqa: E402

from rtsss import Scene, _core, render  # noqa: E402
from rtsss.default_scene import default_scene  # noqa: E402
from rtsss.rendering import check_options  # noqa: E402


LAYOUTS = ["bvh2", "cwbvh"]


def agreement(scene, rays=100_000, seed=None, builder="sah", layout="bvh2"):
    seed = np.random.default_rng().integers(0, 2**62) if seed is None else seed
    opts = check_options("path", 1, 0, 0, {"bvh_builder": builder, "bvh_layout": layout})
    return _core.compare_tracers(scene.to_core(), opts, rays, int(seed))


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


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("builder", ["sah", "embree"])
def test_bvh_agrees_with_embree_on_default_scene(builder, layout):
    check(agreement(default_scene(), builder=builder, layout=layout))


@pytest.mark.skipif(not asset_scenes.ASSETS.exists(), reason="shared assets not present")
@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("builder", ["sah", "embree"])
@pytest.mark.parametrize("fn", ["head_scene", "dragon_scene"])
def test_bvh_agrees_with_embree_on_assets(fn, builder, layout):
    d = getattr(asset_scenes, fn)(env=False)
    check(agreement(Scene.from_dict(d), builder=builder, layout=layout))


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


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("n_tris", [1, 2, 3, 4, 9])
@pytest.mark.parametrize("builder", ["sah", "embree"])
def test_bvh_of_tiny_scenes(n_tris, builder, layout):
    # One to three triangles: the root must still be an inner node (a leaf and an empty sibling for one).
    from rtsss import Scene
    shapes = [{"type": "mesh", "positions": [[i, 0, 0], [i + 1, 0, 0], [i, 1, 0]], "indices": [[0, 1, 2]],
               "material": "m"} for i in range(n_tris)]
    s = Scene.from_dict({"camera": {"position": [0.5, 0.3, 3], "look_at": [0.5, 0.3, 0], "fov": 40},
                         "film": {"width": 8, "height": 8, "spp": 1},
                         "materials": {"m": {"type": "diffuse", "color": [0.5, 0.5, 0.5]}},
                         "shapes": shapes, "lights": [{"type": "constant", "radiance": [1, 1, 1]}]})
    d = agreement(s, rays=20_000, builder=builder, layout=layout)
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


def test_wide_bvh_info():
    """The wide layout (cwbvh.h): 80-byte nodes, at most eight children each, so far fewer and shallower
    nodes than the binary tree it is collapsed from; every triangle reference kept."""
    core = default_scene().to_core()
    for builder in ("sah", "embree"):
        two = _core.bvh_info(core, check_options("path", 1, 0, 0, {"bvh_builder": builder}))
        wide = _core.bvh_info(core, check_options("path", 1, 0, 0, {"bvh_builder": builder, "bvh_layout": "cwbvh"}))
        assert two["layout"] == "bvh2" and wide["layout"] == "cwbvh"
        assert wide["bytes"] == 80 * wide["inner_nodes"] + 52 * wide["references"]
        assert wide["references"] >= wide["triangles"] == two["triangles"]
        # n leaves of at most 3 triangles need at least n / 8 nodes of eight children.
        assert wide["references"] / 24 <= wide["inner_nodes"] < two["inner_nodes"] / 1.5, (two, wide)
        assert wide["depth"] <= (wide["binary_depth"] + 2) // 2, wide


def grazing_floor_scene():
    """A closed black floor of 1 mm tiles (z = 0.5) with a thin upright triangle every 8 tiles, under a white
    sky, seen by a camera 20 um above it looking along it: the floor hides the sky below the horizon, so a
    lit pixel there is a camera ray that slipped through it. The upright triangles make the BVH's nodes much
    taller than the floor, so the floor's planes sit inside their boxes' grids (the wide layout's hard case),
    and the camera's far-from-origin, soon-hitting rays are the binary FMA slab test's hard case."""
    from rtsss import Scene
    c, z = 1e-3, 0.5
    pos, idx = [], []
    for i in range(24, 40):
        for j in range(512):
            b = len(pos)
            pos += [[i * c, j * c, z], [(i + 1) * c, j * c, z], [i * c, (j + 1) * c, z], [(i + 1) * c, (j + 1) * c, z]]
            idx += [[b, b + 1, b + 2], [b + 1, b + 3, b + 2]]
            if i % 8 == 0 and j % 8 == 0:
                b = len(pos)
                pos += [[i * c, j * c, 0], [i * c + 1e-4, j * c, 0], [i * c, j * c, 1]]
                idx += [[b, b + 1, b + 2]]
    return Scene.from_dict({
        "camera": {"position": [0.032, 0.002, z + 2e-5], "look_at": [0.032, 1.002, z + 2e-5 - 0.003],
                   "up": [0, 0, 1], "fov": 0.5},
        "film": {"width": 96, "height": 96, "spp": 1},
        "materials": {"m": {"type": "diffuse", "color": [0, 0, 0]}},
        "shapes": [{"type": "mesh", "positions": pos, "indices": idx, "material": "m"}],
        "lights": [{"type": "constant", "radiance": [1, 1, 1]}]})


def floor_leaks(scene, **opts):
    """Lit pixels of a render with opts in the rows where every camera ray meets the floor: those whose rays
    all descend at least 6e-5 rad (from 20 um up, the floor's 0.51 m then ends 1.5x beyond the hit)."""
    h = scene.height
    tan_half = np.tan(np.radians(0.25))
    pitch = 0.003 / np.hypot(1, 0.003)
    rows = [r for r in range(h) if pitch - (1 - 2 * r / h) * tan_half >= 6e-5]
    assert len(rows) > h // 2, rows
    img = render(scene, spp=8, seed=1, integrator="path", **opts).color[..., 0]
    return int((img[rows] > 0).sum())


@pytest.mark.parametrize("opts", [{"tracer": "embree"}, {"tracer": "bvh", "bvh_layout": "bvh2"},
                                  {"tracer": "bvh", "bvh_layout": "cwbvh"}])
def test_tracers_are_closed_for_grazing_rays(opts):
    """No camera ray slips through a closed floor at grazing incidence. Measured before the fixes at 128^2
    and 16 spp: Embree's default (non-robust) traversal lit pixels in 22 of the 107 floor rows, and the wide
    layout before its planes were padded lit 79 pixels; the binary layout on the CPU none."""
    s = grazing_floor_scene()
    s.width = s.height = 128
    assert floor_leaks(s, **opts) == 0


def test_render_stats_name_the_layout_traversed():
    """A render with tracer="bvh" reports its BVH's nodes: the wide tree has fewer, so the option reached the
    tracer (an image test alone cannot tell, the layouts giving the same image)."""
    s = default_scene()
    s.width = s.height = 8
    two = render(s, spp=1, tracer="bvh").stats["bvh_nodes"]
    wide = render(s, spp=1, tracer="bvh", bvh_layout="cwbvh").stats["bvh_nodes"]
    core = s.to_core()
    assert two == _core.bvh_info(core, check_options("path", 1, 0, 0, {}))["inner_nodes"]
    assert wide == _core.bvh_info(core, check_options("path", 1, 0, 0, {"bvh_layout": "cwbvh"}))["inner_nodes"]
    assert wide < two
    assert "bvh_nodes" not in render(s, spp=1).stats  # Embree


def test_wide_bvh_gives_the_binary_bvhs_images():
    """Both layouts report the same hits (the same triangle test on the same triangles), so every integrator
    draws the same random numbers along the same paths: the images are equal to the bit. (Not guaranteed
    where two triangles lie at exactly the same distance, coincident copies, where the layouts' different
    visiting orders may pick different ones; the default scene has none.)"""
    s = default_scene()
    s.width = s.height = 40
    for integrator, opts in [("rtsss", {}), ("randomwalk", {}), ("rtsss", {"diffusion_lookup": "hybrid"})]:
        for builder in ("sah", "embree"):
            a = render(s, spp=2, seed=5, integrator=integrator, tracer="bvh", bvh_builder=builder, **opts)
            b = render(s, spp=2, seed=5, integrator=integrator, tracer="bvh", bvh_builder=builder,
                       bvh_layout="cwbvh", **opts)
            for layer in a.aovs:
                assert np.array_equal(a.aovs[layer], b.aovs[layer]), (integrator, opts, builder, layer)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_bvh_of_degenerate_geometry(layout):
    """Boxes with no extent on an axis (a flat grid of triangles), and many triangles sharing one centroid
    (copies of one triangle): the quantized boxes of the wide layout still hold every triangle."""
    from rtsss import Scene
    n = 12
    grid = [[x, y, 0] for y in range(n + 1) for x in range(n + 1)]
    quads = [[y * (n + 1) + x, y * (n + 1) + x + 1, (y + 1) * (n + 1) + x] for y in range(n) for x in range(n)]
    fan = [[[0.5, 0.5, 1], [5.5, 0.5, 1], [0.5, 5.5, 1]] for _ in range(20)]  # one triangle, 20 times
    shapes = [{"type": "mesh", "positions": grid, "indices": quads, "material": "m"}]
    shapes += [{"type": "mesh", "positions": f, "indices": [[0, 1, 2]], "material": "m"} for f in fan]
    s = Scene.from_dict({"camera": {"position": [6, 6, 30], "look_at": [6, 6, 0], "fov": 40},
                         "film": {"width": 8, "height": 8, "spp": 1},
                         "materials": {"m": {"type": "diffuse", "color": [0.5, 0.5, 0.5]}},
                         "shapes": shapes, "lights": [{"type": "constant", "radiance": [1, 1, 1]}]})
    for builder in ("sah", "embree"):
        d = agreement(s, rays=20_000, builder=builder, layout=layout)
        assert d["hits"] > 0.05 * d["rays"], d
        assert (d["same_triangle"] + d["same_distance"]) / d["rays"] >= 1 - 1e-3, d
        assert d["occlusion_agree"] / d["rays"] >= 1 - 1e-3, d
