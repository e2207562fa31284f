"""sss_roulette (docs/theory.md §7.5): Russian roulette on the transmission and single-scattering samples leaves
their images' expectation where it was. Each case renders the layers with the roulette off (0) and at a
threshold of 1 (every sample below weight 1 played for, far harsher than the default 1/16, so that a wrong
survival probability or reach shows), on seeds of its own, and holds the difference within the seeds' own
standard errors (Welch's t at tests/stats.py's P_MIN). Scenes: a slab lit from behind (transmission through 2
and 5 mfp) and lit from the front, and a sphere under two lights, each in a colour of its own and behind both
interfaces."""

import warnings

import numpy as np
import pytest

import rtsss
from rtsss.scene import Scene

from scipy import stats as sps

from stats import P_MIN
from test_screen_space import box

LAYERS = ("transmission", "single_scattering")
ONLY = dict(specular=False, diffusion=False, max_depth=0, transmission_samples=1, scattering_samples=4)


def medium(tc, sc, interface_scale, g):
    return {"type": "subsurface", "transmission_color": tc, "scattering_color": sc, "scale": interface_scale,
            "anisotropy": g}


def slab_scene(thickness, mat, light):
    d = {"camera": {"position": [0, 3.0, 0.01], "look_at": [0, 0, 0], "fov": 30},
         "film": {"width": 24, "height": 24, "spp": 4}, "integrator": {"type": "rtsss"},
         "materials": {"m": mat},
         "shapes": [dict(box([-4, -thickness, -4], [4, 0, 4]), material="m")],
         "lights": [light]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Scene.from_dict(d)


def sphere_scene(mat):
    import trimesh
    s = trimesh.creation.icosphere(4, radius=1.0)
    d = {"camera": {"position": [0, 0.5, 4.0], "look_at": [0, 0, 0], "fov": 35},
         "film": {"width": 24, "height": 24, "spp": 4}, "integrator": {"type": "rtsss"},
         "materials": {"m": mat},
         "shapes": [{"type": "mesh", "positions": s.vertices.tolist(), "indices": s.faces.tolist(), "material": "m"}],
         "lights": [{"type": "point", "position": [2, 3, 2], "intensity": 20.0},
                    {"type": "directional", "direction": [-0.3, 0.2, 1.0], "irradiance": 1.5}]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Scene.from_dict(d)


BACK = {"type": "directional", "direction": [0.1, 1.0, 0.05], "irradiance": 2.0}   # from below, through the slab
FRONT = {"type": "directional", "direction": [0.3, -1.0, 0.2], "irradiance": 1.0}
CASES = {
    # name: (scene, interface, the layers it judges: a front-lit thick slab lets through ~1e-11, which a roulette
    # at threshold 1 plays for with that probability, so 12 seeds of it see none)
    "slab 2 mfp, backlit": (lambda: slab_scene(0.2, medium([0.9, 0.7, 0.5], [1.0, 1.0, 1.0], 0.1, 0.0), BACK),
                            "diffuse", LAYERS),
    "slab 5 mfp, backlit, dielectric": (lambda: slab_scene(0.5, medium([0.85, 0.6, 0.4], [1.0, 0.6, 0.3], 0.1, 0.5),
                                                           BACK), "dielectric", LAYERS),
    "slab, front-lit": (lambda: slab_scene(2.0, medium([0.8, 0.5, 0.35], [1.0, 0.5, 0.25], 0.2, 0.0), FRONT),
                        "dielectric", ("single_scattering",)),
    "sphere, two lights": (lambda: sphere_scene(medium([0.7, 0.8, 0.6], [0.4, 1.0, 0.6], 0.3, -0.3)), "diffuse", LAYERS),
}


def layer_means(sc, tau, seeds, base, interface):
    """Per seed: the mean of each layer over the object's pixels, per channel (seeds base, base + 1, ...)."""
    out = {k: [] for k in LAYERS}
    for s in range(seeds):
        r = rtsss.render(sc, spp=16, seed=base + s, sss_roulette=tau, interface=interface, **ONLY)
        hit = r.aovs["depth"][..., 0] > 0
        for k in LAYERS:
            out[k].append(r.aovs[k][hit].mean(0))
    return {k: np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("case", list(CASES))
def test_the_roulette_keeps_the_layers_expectation(case, rng):
    make, interface, layers = CASES[case]
    sc = make()
    seeds = 12
    base = int(rng.integers(1 << 20))
    off = layer_means(sc, 0.0, seeds, base, interface)
    on = layer_means(sc, 1.0, seeds, base + seeds, interface)
    for k in layers:
        a, b = off[k], on[k]
        assert a.mean() > 1e-3, (case, k, a.mean(0))   # the layer is there to be judged
        va, vb = a.var(0, ddof=1) / seeds, b.var(0, ddof=1) / seeds
        se = np.sqrt(va + vb)
        z = (b.mean(0) - a.mean(0)) / np.maximum(se, 1e-30)
        # Welch's t with its degrees of freedom (12 seeds a side: a normal bound of 5 would fail 1 run in 250-500
        # of the 21 checks), at tests/stats.py's false-failure rate per check.
        df = (va + vb) ** 2 / np.maximum(va ** 2 / (seeds - 1) + vb ** 2 / (seeds - 1), 1e-300)
        t_max = sps.t.isf(P_MIN / 2, np.maximum(df, 1.0))
        assert np.all(np.abs(z) < t_max), (case, k, a.mean(0), b.mean(0), z, t_max)


def test_a_bad_threshold_is_one_clear_error():
    sc = slab_scene(1.0, medium([0.8, 0.5, 0.35], [1.0, 0.5, 0.25], 0.2, 0.0), FRONT)
    for bad in (-0.1, float("nan"), float("inf"), 1e39, "x"):   # (1e39: finite, but inf as the float it is held in)
        with pytest.raises((ValueError, TypeError), match="sss_roulette"):
            rtsss.render(sc, spp=1, sss_roulette=bad)


def test_the_reach_is_where_the_largest_channel_meets_the_cut(rng):
    """roulette_reach against its definition (the SDK's, single_scattering.h): just inside the reach some channel
    is still at or above the cut, just beyond every channel is below; a channel already below at h = 0, or at 0,
    takes no part; one without extinction never falls (inf). And roulette_boost is 1 / min(1, w / tau)."""
    from rtsss import lib
    n = 2000
    w0 = rng.uniform(0.0, 2.0, (n, 3)) * (rng.random((n, 3)) > 0.1)
    sigma_t = rng.uniform(0.1, 50.0, (n, 3))
    cut = rng.uniform(0.0, 1.0, n)
    h = lib.roulette_reach(w0=w0, sigma_t=sigma_t, cut=cut)
    alive = (w0 >= cut[:, None]) & (w0 > 0)
    assert np.array_equal(h >= 0, alive.any(1))
    some = h > 0
    at = lambda x: (w0 * np.exp(-sigma_t * x[:, None])).max(1)  # noqa: E731
    # A step of 1 % of the smallest extinction's length beyond drops every channel by at least 1 %; one of 1 % of
    # the largest's inside leaves the channel that sets the reach at or above the cut.
    beyond = at(np.where(some, h + 0.01 / sigma_t.min(1), 0.0))
    inside = at(np.where(some, np.maximum(h - 0.01 / sigma_t.max(1), 0.0), 0.0))
    assert np.all(beyond[some] < cut[some] * 0.995), "a channel still above the cut beyond the reach"
    assert np.all(inside[some] >= cut[some] * (1 - 1e-5)), "every channel below the cut inside the reach"
    w0[0], sigma_t[0] = [0.5, 0.2, 0.1], [0.0, 3.0, 3.0]
    assert np.isinf(lib.roulette_reach(w0=w0[0], sigma_t=sigma_t[0], cut=0.3))
    w = rng.uniform(0.0, 1.0, n)
    tau = rng.uniform(0.0, 1.0, n)
    want = np.where((w > 0) & (w < tau), tau / np.maximum(w, 1e-30), 1.0)
    np.testing.assert_allclose(lib.roulette_boost(w=w, tau=tau), want, rtol=1e-6)
