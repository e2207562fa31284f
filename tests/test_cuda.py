"""The CUDA backend. On machines without a GPU (CI) only the clean refusal is
tested; with one, CPU/GPU parity (bench/gpu.sh runs the full set and the
timings, results in bench/RESULTS.md)."""

import copy
import subprocess
import sys

import numpy as np
import pytest

from rtsss import _core, render
from rtsss.default_scene import default_scene

AVAILABLE, WHY = _core.cuda_available()
needs_gpu = pytest.mark.skipif(not AVAILABLE, reason=f"CUDA backend unavailable: {WHY}")


def small_scene(w=32):
    s = default_scene()
    s.width = s.height = w
    return s


@pytest.mark.skipif(AVAILABLE, reason="a GPU is present")
def test_cuda_request_without_gpu_is_one_clear_error():
    with pytest.raises(ValueError, match="device = 'cuda'"):
        render(small_scene(8), spp=1, device="cuda")
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "render", "--device", "cuda", "--width", "8", "--height",
                        "8", "--spp", "1", "-o", "/tmp/rtsss-cuda-test.exr"], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert "device = 'cuda'" in r.stderr and "Traceback" not in r.stderr


@needs_gpu
@pytest.mark.parametrize("integrator, opts", [("rtsss", {}), ("randomwalk", {}), ("path", {}),
                                             ("rtsss", {"diffusion_lookup": "screen"}),
                                             ("rtsss", {"diffusion_lookup": "screen", "interface": "dielectric"}),
                                             ("rtsss", {"diffusion_lookup": "hybrid", "interface": "dielectric"})])
def test_gpu_matches_cpu_within_noise(integrator, opts):
    s = small_scene(48)
    a = render(s, spp=64, integrator=integrator, seed=1, device="cpu", **opts).color.mean(axis=2).ravel()
    b = render(s, spp=64, integrator=integrator, seed=2, device="cuda", **opts).color.mean(axis=2).ravel()
    d = a - b
    assert abs(d.mean()) < 5 * d.std(ddof=1) / np.sqrt(d.size)


@needs_gpu
@pytest.mark.parametrize("roughness", [0.0, 0.3])
def test_gpu_glass_matches_cpu_and_the_exact_slab(roughness):
    """The dielectric material on the GPU: the same image as the CPU's within noise (a glass sphere on the
    default scene's floor), and a smooth absorbing slab's transmittance as its Fresnel series says."""
    import test_dielectric as td
    s = small_scene(48)
    s.add_material("glass", "dielectric", ior=1.5, roughness=roughness, attenuation_color=(0.5, 0.8, 0.9),
                   attenuation_distance=0.1)
    s.add_shape("sphere", center=(0.05, 0.06, 0.05), radius=0.05, material="glass", subdivisions=4)
    a = render(s, spp=64, integrator="path", seed=1, device="cpu", max_depth=32).color.mean(axis=2).ravel()
    b = render(s, spp=64, integrator="path", seed=2, device="cuda", max_depth=32).color.mean(axis=2).ravel()
    d = a - b
    assert abs(d.mean()) < 5 * d.std(ddof=1) / np.sqrt(d.size)
    if roughness == 0.0:
        r = render(td.slab_scene(1.5, (0.5, 0.7, 0.9), 0.5, degrees=55.0), spp=1024, integrator="path", seed=3,
                   device="cuda", max_depth=64)
        got, se = td.mean_and_se(r)
        want = td.exact_transmittance(1.5, (0.5, 0.7, 0.9), 0.5, degrees=55.0)
        assert np.all(np.abs(got - want) < 4 * se + 1e-6), (got, want, se)


@needs_gpu
def test_gpu_screen_lookups_match_the_cpu():
    """The same seed: the CPU's BVH tracer and the GPU draw the same disk samples, and the screen rejects the
    same share of them (within a few texels whose float rounding differs)."""
    s = small_scene(64)
    a = render(s, spp=4, seed=3, device="cpu", tracer="bvh", diffusion_lookup="hybrid").stats
    b = render(s, spp=4, seed=3, device="cuda", diffusion_lookup="hybrid").stats
    assert b["screen_lookups"] > 0 and abs(a["screen_lookups"] - b["screen_lookups"]) <= 1e-3 * b["screen_lookups"]
    assert abs(a["screen_fallback_fraction"] - b["screen_fallback_fraction"]) < 0.01
    assert abs(a["screen_traced_fraction"] - b["screen_traced_fraction"]) < 0.01
    assert b["mean_screen_pass_ms"] > 0


@needs_gpu
@pytest.mark.parametrize("layout", ["bvh2", "cwbvh"])
def test_gpu_hits_match_embree(layout):
    s = small_scene()
    rng = np.random.default_rng(1)
    o = rng.uniform(-0.2, 0.2, (100_000, 3)).astype(np.float32)
    d = rng.normal(size=(100_000, 3))
    d = (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)
    from rtsss.rendering import check_options
    opts = check_options("path", 1, 0, 0, {"bvh_layout": layout})
    tg, ig, _ = _core.trace_rays(s.to_core(), opts, o, d, 1e30, False, 1, "cuda")
    te, ie, _ = _core.trace_rays(s.to_core(), opts, o, d, 1e30, False, 1, "cpu")
    same = (ig == ie) | (np.abs(tg - te) <= 1e-4 * np.maximum(np.abs(te), 1e-30))
    assert same.mean() > 1 - 1e-4


@needs_gpu
def test_gpu_wide_bvh_gives_the_binary_bvhs_images():
    """bvh_layout "cwbvh" on the GPU: the same hits as "bvh2", so the same image to the bit, for the kernels
    of each integrator and lookup (the CPU's test_bvh.py checks the same on the CPU)."""
    s = small_scene(48)
    for integrator, opts in [("rtsss", {}), ("randomwalk", {}), ("rtsss", {"diffusion_lookup": "hybrid"}),
                             ("rtsss", {"interface": "dielectric"})]:
        a = render(s, spp=2, seed=6, integrator=integrator, device="cuda", **opts)
        b = render(s, spp=2, seed=6, integrator=integrator, device="cuda", bvh_layout="cwbvh", **opts)
        assert b.stats["bvh_nodes"] < a.stats["bvh_nodes"]  # the wide tree was the one traversed
        for layer in a.aovs:
            assert np.array_equal(a.aovs[layer], b.aovs[layer]), (integrator, opts, layer)


@needs_gpu
@pytest.mark.parametrize("layout", ["bvh2", "cwbvh"])
def test_gpu_bvh_is_closed_for_grazing_rays(layout):
    """tests/test_bvh.py's grazing floor on the GPU, whose binary slab test forms planes by FMA from o/d
    (an error of 2^-24 |o/d|, absolute; the slab test allows for it): no camera ray slips through."""
    from test_bvh import floor_leaks, grazing_floor_scene
    assert floor_leaks(grazing_floor_scene(), device="cuda", bvh_layout=layout) == 0


@needs_gpu
def test_gpu_adaptive_sampling_follows_the_cpu_rule():
    """Adaptive sampling on the GPU (adaptive.h, the CPU loop's rule): each pixel is the GPU's own fixed-spp
    render of its sample count, bit for bit, and the counts agree with the CPU's to within the float sums'
    differences (a pixel near the threshold may stop a check earlier or later)."""
    s = small_scene(48)
    a = render(s, spp=64, seed=3, device="cuda", adaptive_threshold=0.05)
    n = a.aovs["sample_count"][..., 0]
    counts = np.unique(n)
    assert len(counts) >= 2 and a.stats["adaptive_checks"] >= 1, counts
    for k in (counts[0], counts[-1]):
        fixed = render(s, spp=int(k), seed=3, device="cuda")
        m = n == k
        assert np.array_equal(fixed.color[m], a.color[m]), k
    cpu = render(s, spp=64, seed=3, device="cpu", adaptive_threshold=0.05).aovs["sample_count"][..., 0]
    assert np.mean(cpu == n) > 0.9 and abs(cpu.mean() - n.mean()) < 0.05 * cpu.mean()


@needs_gpu
def test_gpu_session_frames_accumulate_to_one_render():
    """rtsss.Session on the GPU keeps the scene's device copy and the accumulating film on the device between
    frames (CudaScene::accumulate) and moves its camera: four one-pass frames, and two of two passes, are the
    render of four passes bit for bit (the film's sums are that render's); a frame of layers=["color"]
    downloads the colour alone."""
    import rtsss
    s = small_scene(40)
    ref = render(s, spp=4, seed=4, device="cuda", diffusion_lookup="hybrid")
    for per_frame in (1, 2):
        session = rtsss.Session(s, seed=4, device="cuda", diffusion_lookup="hybrid", passes_per_frame=per_frame)
        for _ in range(4 // per_frame):
            r = session.frame()
        assert r.spp == 4
        for layer in ref.aovs:
            assert np.array_equal(r.aovs[layer], ref.aovs[layer]), (per_frame, layer)
        assert r.stats["screen_lookups"] == ref.stats["screen_lookups"]
    cam = s.camera or s.frame()
    session.set_camera([p + 0.05 for p in cam["position"]], cam["look_at"])
    r = session.frame(layers=["color"])
    assert r.spp == 2 and sorted(r.aovs) == ["color"]
    moved = copy.copy(s)
    moved.set_camera([p + 0.05 for p in cam["position"]], cam["look_at"], fov=cam["fov"])
    assert np.array_equal(r.color, render(moved, spp=2, seed=4, device="cuda", diffusion_lookup="hybrid").color)
