"""Image comparison metrics (rtsss/compare.py)."""

import json

import numpy as np
import pytest

from rtsss.compare import compare_images, error_heatmap, side_by_side


def test_identical_images_have_zero_error(rng):
    a = rng.random((16, 20, 3))
    c = compare_images(a, a, with_flip=False)
    assert c.relative_rmse == [0, 0, 0] and c.mean_relative_error_all == 0


def test_known_values():
    r = np.ones((4, 4, 3))
    t = r.copy()
    t[..., 0] = 1.1
    c = compare_images(t, r, with_flip=False)
    assert c.mean_relative_error == pytest.approx([0.1, 0, 0])
    assert c.rmse == pytest.approx([0.1, 0, 0])
    assert c.relative_rmse[0] == pytest.approx(0.1 / np.sqrt(1 + 1e-2))
    assert json.loads(c.to_json())["shape"] == [4, 4, 3]


def test_flip_when_available(rng):
    pytest.importorskip("flip_evaluator")
    a = rng.random((32, 32, 3)).astype(np.float32)
    assert compare_images(a, a).flip == pytest.approx(0, abs=1e-6)
    assert compare_images(a * 2, a).flip > 0.05


def test_flip_of_a_mostly_black_reference_ignores_residues_of_1e_6(rng):
    """A reference that is 70% black: HDR-FLIP's own exposure range then reaches ~24 stops above the image, and
    values of 1e-6 on the black (a denoiser's residue) dominated the score (0.17 against 0.02); compare takes
    the range of the lit pixels there, so the residue counts for nothing and real errors still count."""
    pytest.importorskip("flip_evaluator")
    ref = np.zeros((64, 64, 3))
    ref[20:40] = rng.uniform(0.2, 0.6, (20, 64, 3))
    residue = ref + np.where(ref == 0, 1e-6, 0)
    c = compare_images(residue, ref)
    assert c.flip < 1e-3 and "black" in c.flip_note
    assert compare_images(ref * 1.5, ref).flip > 0.02
    lit = ref + 0.1
    assert compare_images(lit + np.where(ref == 0, 1e-6, 0), lit).flip_note == ""   # its own range otherwise


def test_errors_and_images(rng):
    with pytest.raises(ValueError, match="sizes differ"):
        compare_images(np.zeros((4, 4, 3)), np.zeros((4, 5, 3)))
    with pytest.raises(ValueError, match="NaN"):
        compare_images(np.full((2, 2, 3), np.nan), np.zeros((2, 2, 3)))
    a = rng.random((8, 8, 3))
    panels = side_by_side(a, a)
    assert panels.shape == (14 + 8 + 22, 3 * 8 + 4, 3)
    assert error_heatmap(a, a).max() == 0


def test_cli_compare(tmp_path):
    import subprocess
    import sys

    from rtsss.imageio import write_exr
    a = np.ones((8, 8, 3), np.float32)
    b = a * 1.2
    write_exr(tmp_path / "a.exr", {"color": a})
    write_exr(tmp_path / "b.exr", {"color": b})
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "compare", str(tmp_path / "b.exr"), str(tmp_path / "a.exr"),
                        "--json", "--no-flip", "--heatmap", str(tmp_path / "h.png"), "--side-by-side",
                        str(tmp_path / "s.png")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["mean_relative_error"] == pytest.approx([0.2, 0.2, 0.2], rel=1e-5)
    assert (tmp_path / "h.png").exists() and (tmp_path / "s.png").exists()
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "compare", str(tmp_path / "nope.exr"),
                        str(tmp_path / "a.exr")], capture_output=True, text=True)
    assert r.returncode == 2 and "no such file" in r.stderr and "Traceback" not in r.stderr


def test_side_by_side_tone_maps_as_render_and_labels_its_panels(rng):
    """Issue 12: compare drew three unlabelled panels with clamp + sRGB while render uses ACES. Now the panels
    are render's PNG pixels, under labels, with a colour bar and the metrics."""
    from rtsss import imageio
    t, r = rng.uniform(0, 4, (40, 64, 3)), rng.uniform(0, 4, (40, 64, 3))
    c = compare_images(t, r, with_flip=False)
    img = side_by_side(t, r, exposure=-1.0, comparison=c)
    head = 14
    assert np.array_equal(img[head:head + 40, :64], imageio.to_srgb8(r, exposure=-1.0))      # the reference first
    assert np.array_equal(img[head:head + 40, 66:130], imageio.to_srgb8(t, exposure=-1.0))
    assert np.array_equal(img[head:head + 40, 132:196], error_heatmap(t, r))
    assert len(np.unique(img[:head].reshape(-1, 3), axis=0)) > 2          # label text
    assert img.shape[0] == head + 40 + 22 + 3 * 14                        # the caption, a metric a line at 196 px
    assert len(np.unique(img[-14:].reshape(-1, 3), axis=0)) > 2           # metrics caption
    bar = img[head + 40 + 2:head + 40 + 10, 132:196]
    assert bar[:, 0].max() < 10 and bar[:, -1].min() > 245                # black (0) to white (vmax)


def test_compare_refuses_and_warns_as_a_user_needs(tmp_path):
    """Found in review: --heatmap hm.exr wrote PNG bytes under .exr; comparing rtsss's tone-mapped PNG with its
    own EXR reported a 38% error without a word; error_heatmap(vmax=0) gave a white image with a
    divide-by-zero warning; a black reference gave a mean relative error of 1e12 (a floor) for any error."""
    import subprocess
    import sys

    from rtsss.imageio import write_exr, write_png
    a = np.full((8, 8, 3), 0.5, np.float32)
    write_exr(tmp_path / "a.exr", {"color": a})
    write_png(tmp_path / "a.png", a)
    cli = [sys.executable, "-m", "rtsss.cli", "compare"]
    r = subprocess.run(cli + [str(tmp_path / "a.exr"), str(tmp_path / "a.exr"), "--no-flip", "--heatmap",
                              str(tmp_path / "h.exr")], capture_output=True, text=True)
    assert r.returncode == 2 and "--heatmap" in r.stderr and "name it .png" in r.stderr
    assert not (tmp_path / "h.exr").exists()
    r = subprocess.run(cli + [str(tmp_path / "a.png"), str(tmp_path / "a.exr"), "--no-flip"], capture_output=True,
                       text=True)
    assert r.returncode == 0 and "is a display image" in r.stderr, r.stderr
    r = subprocess.run(cli + [str(tmp_path / "a.exr"), str(tmp_path / "a.exr"), "--no-flip"], capture_output=True,
                       text=True)
    assert r.returncode == 0 and "display image" not in r.stderr
    for vmax in (0, -1, float("nan"), True):
        with pytest.raises(ValueError, match="vmax"):
            error_heatmap(a, a, vmax=vmax)
    black = np.zeros_like(a)
    c = compare_images(a, black, with_flip=False)
    assert c.mean_relative_error_all == float("inf") and json.loads(c.to_json())["mean_relative_error_all"] is None
    assert compare_images(black, black, with_flip=False).mean_relative_error_all == 0


def test_side_by_side_labels_fit_their_panels(rng):
    """Found in review: at 128 px the error panel's label ran past its panel's edge into the margin."""
    t = rng.uniform(0, 1, (16, 128, 3))
    img = side_by_side(t, t)
    w = 128
    assert img.shape[1] == 3 * w + 4
    for x0 in (w, 2 * w + 2, 3 * w + 2):   # the label row holds no text in the 2 pixels after each panel
        gap = img[:14, x0:x0 + 2]
        assert len(np.unique(gap.reshape(-1, 3), axis=0)) == 1, x0
