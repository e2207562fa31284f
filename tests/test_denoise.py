"""Denoising (rtsss.denoiser: Intel Open Image Denoise through pyoidn): an extra layer that is much closer to the
converged image than the raw colour, which stays as rendered; clear errors for bad input and a missing pyoidn."""

import subprocess
import sys
import warnings

import numpy as np
import pytest

from rtsss import _core, imageio, render
from rtsss.compare import compare_images
from rtsss.scene import Scene

from cli_util import block_imports
from scene_util import base_dict

pyoidn = pytest.importorskip("pyoidn")
import rtsss.denoiser as denoiser  # noqa: E402


def scene(width=64, height=48):
    d = base_dict()
    d["film"].update(width=width, height=height)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Scene.from_dict(d)


def rel_rms(image, ref):
    """The relative RMSE of rtsss compare (eps 0.01: near-black pixels do not dominate)."""
    return compare_images(image, ref, with_flip=False).relative_rmse_all


def test_denoised_layer_is_closer_to_the_converged_image_and_the_raw_colour_is_kept(rng):
    s = scene()
    s1, s2, s3 = (int(x) for x in rng.integers(0, 2**62, 3))
    ref = 0.5 * (render(s, spp=1024, seed=s1).color + render(s, spp=1024, seed=s2).color)
    r = render(s, spp=16, seed=s3, denoise=True)
    assert np.array_equal(r.color, render(s, spp=16, seed=s3).color)   # the raw colour, as rendered
    assert r.image is r.aovs["denoised"] and r.aovs["denoised"].shape == r.color.shape
    raw, den = rel_rms(r.color, ref), rel_rms(r.aovs["denoised"], ref)
    # Measured on this scene: raw 0.085, denoised 0.05 (the reference's own error, ~0.005, included).
    assert den < 0.75 * raw, (raw, den)
    # No overall darkening or brightening by the denoiser: its mean against the raw image it was given (against
    # the reference, the raw image's own noise of the mean, up to 1.4% at 16 spp, failed it once with OIDN's
    # -0.7%; OIDN measured -0.4 to -0.8% here).
    assert abs(r.aovs["denoised"].mean() / r.color.mean() - 1) < 0.02
    meta = r.metadata()["rtsss:denoiser"]
    assert "Open Image Denoise" in meta and "color+albedo+normal" in meta and r.denoiser["device"] == "cpu"


def test_denoise_function_checks_its_input():
    c = np.ones((8, 8, 3), np.float32)
    with pytest.raises(ValueError, match="albedo has shape"):
        denoiser.denoise(c, np.ones((8, 7, 3), np.float32))
    with pytest.raises(ValueError, match="color has shape"):
        denoiser.denoise(np.ones((8, 8), np.float32))
    with pytest.raises(ValueError, match="normal image needs an albedo"):
        denoiser.denoise(c, None, c)
    with pytest.raises(ValueError, match="quality = 'best'"):
        denoiser.denoise(c, quality="best")
    with pytest.raises(ValueError, match="device = 'gpu'"):
        denoiser.denoise(c, device="gpu")
    with pytest.raises(ValueError, match="denoise = 'yes'"):
        render(scene(8, 8), spp=1, denoise="yes")
    # NaN and infinity do not spread: they become 0 before OIDN sees them.
    bad = c.copy()
    bad[4, 4] = np.nan
    bad[2, 2] = np.inf
    assert np.isfinite(denoiser.denoise(bad)).all()


@pytest.mark.skipif(_core.cuda_available()[0] and pyoidn.Device.is_cuda_available(0), reason="OIDN has a GPU here")
def test_cuda_without_an_oidn_gpu_falls_back_to_the_cpu_with_a_warning():
    c = np.random.default_rng(0).random((16, 16, 3)).astype(np.float32)
    info = {}
    with pytest.warns(RuntimeWarning, match="denoising on the CPU"):
        out = denoiser.denoise(c, device="cuda", info=info)
    assert info["device"] == "cpu" and np.array_equal(out, denoiser.denoise(c))


@pytest.mark.skipif(not (_core.cuda_available()[0] and pyoidn.Device.is_cuda_available(0)),
                    reason="needs a CUDA GPU that OIDN supports")
def test_gpu_denoiser_agrees_with_the_cpu_one():
    r = render(scene(), spp=8, seed=3, device="cuda", denoise=True)
    assert r.denoiser["device"] == "cuda"
    cpu = denoiser.denoise(r.color, r.aovs["albedo"], r.aovs["normal"])
    assert rel_rms(r.aovs["denoised"], cpu) < 0.02


@pytest.mark.skipif(not (_core.cuda_available()[0] and pyoidn.Device.is_cuda_available(0)),
                    reason="needs a CUDA GPU that OIDN supports")
def test_the_kept_gpu_filter_gives_what_a_fresh_one_gives(rng):
    """The CUDA device and filter are kept between calls (denoiser._CudaFilter). The same image twice comes back
    the same from the kept filter as from a new one; an image of another size, or with other inputs, gets a
    filter of its own: it agrees with the CPU's denoiser as a new filter does (a filter kept with the previous
    call's size or inputs would read the wrong pixels)."""
    seed = int(rng.integers(2**31))
    imgs = []
    for w, h in ((64, 48), (40, 24)):
        r = render(scene(w, h), spp=4, seed=seed)
        imgs.append((r.color, r.aovs["albedo"], r.aovs["normal"]))
    (c1, a1, n1), (c2, a2, n2) = imgs
    denoiser._CudaFilter.release_all()
    fresh = denoiser.denoise(c1, a1, n1, device="cuda")
    kept = denoiser.denoise(c1, a1, n1, device="cuda")
    assert np.allclose(kept, fresh, rtol=1e-5, atol=1e-6)
    for args in ((c2, a2, n2), (c1,), (c1, a1, n1)):   # another size, other inputs, and back
        assert rel_rms(denoiser.denoise(*args, device="cuda"), denoiser.denoise(*args)) < 0.02, [a.shape for a in args]


def test_missing_pyoidn_is_one_clear_error_before_rendering(monkeypatch, tmp_path):
    block_imports(monkeypatch, "pyoidn")
    calls = []
    with pytest.raises(ImportError, match="pip install pyoidn"):
        render(scene(8, 8), spp=1, denoise=True, progress=lambda *a: calls.append(a))
    assert not calls   # refused before the render, not after it
    assert not denoiser.available()[0]


def test_cli_denoise_writes_the_layer_and_a_denoised_png(tmp_path):
    out = tmp_path / "d.exr"
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "render", "--width", "48", "--height", "32", "--spp", "4",
                        "--denoise", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "denoised with Open Image Denoise" in r.stdout
    layers = imageio.read_exr(out)
    assert "denoised" in layers and "color" in layers
    assert not np.array_equal(layers["denoised"], layers["color"])
    from PIL import Image
    png = np.asarray(Image.open(out.with_suffix(".png")).convert("RGB"))
    assert np.array_equal(png, imageio.to_srgb8(layers["denoised"]))   # the PNG shows the denoised image
    assert "denoiser" in " ".join(imageio.read_exr_metadata(out))



def test_an_image_too_small_for_oidn_warns():
    """Found in review: rtsss.denoise returned a constant 1.0 as 0.185 at 1x1 without a word (OIDN's filters
    need context). Under denoiser.MIN_SIDE pixels a side it now warns; at 16x16 it does not."""
    pytest.importorskip("pyoidn")
    import warnings

    from rtsss import denoiser
    with pytest.warns(RuntimeWarning, match="too small for Open Image Denoise"):
        denoiser.denoise(np.ones((4, 4, 3), np.float32))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        denoiser.denoise(np.ones((16, 16, 3), np.float32))
