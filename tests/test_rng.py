"""The counter-based random number streams of rtsss/rng.h."""

import numpy as np

from rtsss import lib
from stats import assert_chi2


def test_uniform(rng):
    seed = int(rng.integers(0, 2**62))
    x = lib.pcg32_floats(seed, 17, 3, 500_000)
    assert x.min() >= 0 and x.max() < 1
    h, _ = np.histogram(x, np.linspace(0, 1, 101))
    assert_chi2(h, np.full(100, 0.01), x.size, "pcg32 uniformity")
    # Pairs (x_i, x_{i+1}) fill the unit square uniformly (serial test).
    h2, _, _ = np.histogram2d(x[0::2], x[1::2], bins=16, range=[[0, 1], [0, 1]])
    assert_chi2(h2, np.full(h2.shape, 1 / 256), x.size // 2, "pcg32 serial pairs")


def test_streams_are_deterministic_and_distinct(rng):
    seed = int(rng.integers(0, 2**62))
    a = lib.pcg32_floats(seed, 5, 9, 1000)
    assert np.array_equal(a, lib.pcg32_floats(seed, 5, 9, 1000))
    others = [lib.pcg32_floats(seed, 6, 9, 1000), lib.pcg32_floats(seed, 5, 10, 1000),
              lib.pcg32_floats(seed + 1, 5, 9, 1000)]
    for b in others:
        assert not np.array_equal(a, b)
        # Independent uniforms: correlation ~ N(0, 1/1000); 5 sigma bound.
        assert abs(np.corrcoef(a, b)[0, 1]) < 5 / np.sqrt(1000)


def test_neighbouring_pixels_uncorrelated(rng):
    seed = int(rng.integers(0, 2**62))
    first = np.array([lib.pcg32_floats(seed, p, 0, 1)[0] for p in range(20000)])
    h, _ = np.histogram(first, np.linspace(0, 1, 51))
    assert_chi2(h, np.full(50, 0.02), first.size, "first sample across pixels")
    assert abs(np.corrcoef(first[:-1], first[1:])[0, 1]) < 5 / np.sqrt(first.size)
