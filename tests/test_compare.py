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


def test_errors_and_images(rng):
    with pytest.raises(ValueError, match="sizes differ"):
        compare_images(np.zeros((4, 4, 3)), np.zeros((4, 5, 3)))
    with pytest.raises(ValueError, match="NaN"):
        compare_images(np.full((2, 2, 3), np.nan), np.zeros((2, 2, 3)))
    a = rng.random((8, 8, 3))
    assert side_by_side(a, a).shape == (8, 24, 3)
    assert error_heatmap(a, a).max() == 0
