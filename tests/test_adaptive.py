"""Adaptive sampling (src/render/adaptive.h, docs/renderer.md "Adaptive sampling"): off, it changes nothing; on,
each pixel is exactly a fixed-spp render of its own sample count, the pixels it stops meet the noise threshold
against a converged reference, and a noise-free image stops at the minimum."""

import subprocess
import sys
import warnings

import numpy as np
import pytest

from rtsss import render
from rtsss.scene import Scene

from scene_util import base_dict


def scene(width=48, height=36, **change):
    d = base_dict()
    d["film"].update(width=width, height=height)
    d.update(change)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Scene.from_dict(d)


def seeds(rng, n):
    return [int(s) for s in rng.integers(0, 2**62, n)]


def test_off_changes_nothing(rng):
    s = scene()
    seed, = seeds(rng, 1)
    a = render(s, spp=8, seed=seed)
    b = render(s, spp=8, seed=seed, adaptive_threshold=0.0)
    assert np.array_equal(a.color, b.color) and "sample_count" not in b.aovs


def test_each_pixel_is_a_fixed_spp_render_of_its_own_count(rng):
    s = scene()
    seed, = seeds(rng, 1)
    a = render(s, spp=64, seed=seed, adaptive_threshold=0.05)
    n = a.aovs["sample_count"][..., 0]
    counts = np.unique(n)
    assert counts.min() >= 20 and counts.max() <= 64 and len(counts) >= 3, counts   # it did adapt
    assert a.spp == int(counts.max()) and not a.stopped
    # Thread count does not change which pixels stop.
    assert np.array_equal(render(s, spp=64, seed=seed, adaptive_threshold=0.05, threads=1).color, a.color)
    for k in (counts[0], counts[len(counts) // 2], counts[-1]):
        fixed = render(s, spp=int(k), seed=seed)
        m = n == k
        for layer in ("color", "albedo", "normal", "depth", "diffusion"):
            assert np.array_equal(fixed.aovs[layer][m], a.aovs[layer][m]), (k, layer)


# Seeds of this test's rng on which a pixel stopped far too bright under the earlier error estimate (one draw:
# half the difference of the even and odd passes' means), each of its two halves holding one firefly: at seed
# 2781279143053322202 an edge pixel stopped after 80 passes 48% above the reference (RMS 0.062 against the bound
# 0.043); they failed in 3 of 43 fresh seeds. Kept as a regression check beside a fresh seed.
KNOWN_BAD = [2781279143053322202, 55, 5678]


@pytest.mark.parametrize("known", [None] + KNOWN_BAD)
def test_stopped_pixels_meet_the_threshold_against_a_converged_reference(known, rng):
    """The relative RMS error of the pixels stopped before the last pass, against a 2048-spp reference, is at
    most the threshold (in quadrature with the reference's own error, measured from two half references)."""
    s = scene(32, 24)
    s1, s2, s3 = seeds(rng if known is None else np.random.default_rng(known), 3)
    h1, h2 = render(s, spp=1024, seed=s1).color.sum(-1), render(s, spp=1024, seed=s2).color.sum(-1)
    ref = 0.5 * (h1 + h2)
    lit = ref > 0.01 * ref.mean()
    for t in (0.1, 0.04):
        a = render(s, spp=256, seed=s3, adaptive_threshold=t)
        n = a.aovs["sample_count"][..., 0]
        stopped = (n < 256) & lit
        assert stopped.sum() >= 50 and (n == 256).any(), (t, stopped.sum())
        rel = (a.color.sum(-1) - ref)[stopped] / ref[stopped]
        ref_rel = (0.5 * (h1 - h2))[stopped] / ref[stopped]   # the reference's error, one draw per pixel
        rms, ref_rms = np.sqrt(np.mean(rel ** 2)), np.sqrt(np.mean(ref_rel ** 2))
        assert rms <= np.hypot(t, 2 * ref_rms), (t, rms, ref_rms)


def test_a_noise_free_image_stops_at_the_minimum():
    """A diffuse plane under a directional light, no bounces: every sample of a pixel is the same, so every
    pixel is below the threshold at the first check (10 passes) and stops at the second (14 = 10 + ceil(10/4),
    even); the render ends there, reported complete to the progress callback."""
    d = base_dict()
    d["shapes"] = [{"type": "plane", "size": [40, 40], "material": "floor"}]
    d["integrator"] = {"type": "path", "max_depth": 0}
    d["camera"] = {"position": [0, 3, 0.01], "look_at": [0, 0, 0]}
    d["film"].update(width=24, height=16)
    s = Scene.from_dict(d)
    calls = []
    r = render(s, spp=200, adaptive_threshold=0.01, adaptive_min_spp=10, progress=lambda a, b: calls.append((a, b)))
    assert r.spp == 14 and not r.stopped and np.all(r.aovs["sample_count"] == 14)
    assert calls[-1] == (calls[-1][1], calls[-1][1]) and len(calls) == 14


@pytest.mark.parametrize("key,value", [("adaptive_threshold", -0.1), ("adaptive_threshold", float("nan")),
                                       ("adaptive_threshold", "high"), ("adaptive_min_spp", -1),
                                       ("adaptive_min_spp", 2.5)])
def test_bad_values_are_one_error_naming_the_option(key, value):
    with pytest.raises(ValueError, match=key):
        render(scene(8, 8), spp=4, **{key: value})


def test_cli_flags(tmp_path):
    out = tmp_path / "a.exr"
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "render", "--width", "32", "--height", "24", "--spp",
                        "40", "--adaptive", "0.05", "--min-spp", "8", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "adaptive:" in r.stdout and "spp on average (10 to " in r.stdout   # the second check after 8
    from rtsss import imageio
    assert imageio.read_exr(out)["sample_count"].min() == 10
    assert 10 < imageio.read_exr_metadata(out)["rtsss:mean_spp"] <= 40
    bad = subprocess.run([sys.executable, "-m", "rtsss.cli", "render", "--min-spp", "8", "-o",
                          str(tmp_path / "b.exr")], capture_output=True, text=True)
    assert bad.returncode == 2 and "--min-spp" in bad.stderr and "Traceback" not in bad.stderr
