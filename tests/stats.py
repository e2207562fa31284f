"""Statistical checks shared by the tests.

Thresholds: every test draws fresh random samples, so its statistic is random
too. Each check fails with probability about 1e-6 when the code is right
(chi-square p-value below 1e-6, or a mean more than 5 standard errors from
its expectation), so a full suite run of ~100 such checks has a false-failure
rate near 1e-4; a real bug of the size the tests target moves the statistic
by many standard errors.
"""

from __future__ import annotations

import numpy as np
from scipy import stats as sps

P_MIN = 1e-6
Z_MAX = 5.0


def chi2_pvalue(observed: np.ndarray, expected_prob: np.ndarray, n: int, min_expected: float = 20.0) -> float:
    """Pearson chi-square p-value of counts `observed` against bin
    probabilities `expected_prob` (which may sum to less than one: the rest is
    an implicit 'outside' bin). Bins with too small an expectation are pooled."""
    observed = np.asarray(observed, dtype=np.float64).ravel()
    expected = np.asarray(expected_prob, dtype=np.float64).ravel() * n
    rest_obs, rest_exp = n - observed.sum(), n - expected.sum()
    order = np.argsort(expected)
    obs, exp = [], []
    acc_o = acc_e = 0.0
    for i in order:
        acc_o += observed[i]
        acc_e += expected[i]
        if acc_e >= min_expected:
            obs.append(acc_o)
            exp.append(acc_e)
            acc_o = acc_e = 0.0
    if rest_exp > 1e-9 * n or rest_obs > 0:
        acc_o += rest_obs
        acc_e += rest_exp
    if acc_e > 0 or acc_o > 0:
        if exp and acc_e < min_expected:
            obs[-1] += acc_o
            exp[-1] += acc_e
        else:
            obs.append(acc_o)
            exp.append(acc_e)
    obs, exp = np.array(obs), np.array(exp)
    if np.any(exp <= 0) and np.any(obs[exp <= 0] > 0):
        return 0.0  # samples where the pdf says none can be
    keep = exp > 0
    chi2 = np.sum((obs[keep] - exp[keep]) ** 2 / exp[keep])
    dof = max(int(keep.sum()) - 1, 1)
    return float(sps.chi2.sf(chi2, dof))


def assert_chi2(observed, expected_prob, n, what: str):
    p = chi2_pvalue(observed, expected_prob, n)
    assert p > P_MIN, f"{what}: chi-square p-value {p:.3g} < {P_MIN}"


def assert_mean(samples: np.ndarray, expected: float, what: str, z_max: float = Z_MAX, rel_floor: float = 0.0):
    """|mean - expected| within z_max standard errors (estimated from the
    samples themselves); rel_floor adds a relative allowance for a known,
    documented deterministic error such as float32 round-off or quadrature."""
    samples = np.asarray(samples, dtype=np.float64)
    mean = samples.mean()
    se = samples.std(ddof=1) / np.sqrt(samples.size)
    tol = z_max * se + rel_floor * abs(expected)
    assert abs(mean - expected) <= tol, (f"{what}: mean {mean:.6g} vs expected {expected:.6g} "
                                         f"(|diff| {abs(mean - expected):.3g} > {tol:.3g}, se {se:.3g})")


def sphere_bins(n_theta: int = 16, n_phi: int = 16):
    """Equal-area bins on the sphere: edges in cos(theta) and phi."""
    return np.linspace(-1, 1, n_theta + 1), np.linspace(-np.pi, np.pi, n_phi + 1)


def direction_histogram(w: np.ndarray, cos_edges, phi_edges):
    phi = np.arctan2(w[..., 1], w[..., 0])
    h, _, _ = np.histogram2d(np.clip(w[..., 2], -1, 1), phi, bins=[cos_edges, phi_edges])
    return h


def integrate_over_bins(pdf, cos_edges, phi_edges, sub: int = 8):
    """Probability of each (cos theta, phi) bin under pdf(w) (per steradian),
    by Gauss-Legendre sub-quadrature in cos theta and phi."""
    x, wt = np.polynomial.legendre.leggauss(sub)
    c0, c1 = cos_edges[:-1], cos_edges[1:]
    p0, p1 = phi_edges[:-1], phi_edges[1:]
    cc = (0.5 * (c1 - c0)[:, None] * x[None] + 0.5 * (c1 + c0)[:, None])  # (nc, sub)
    pp = (0.5 * (p1 - p0)[:, None] * x[None] + 0.5 * (p1 + p0)[:, None])  # (np, sub)
    C = cc[:, None, :, None]
    P = pp[None, :, None, :]
    s = np.sqrt(np.maximum(0, 1 - C ** 2))
    w = np.stack(np.broadcast_arrays(s * np.cos(P), s * np.sin(P), C), axis=-1)
    vals = pdf(w.reshape(-1, 3)).reshape(w.shape[:-1]).astype(np.float64)
    wts = (0.5 * (c1 - c0))[:, None, None, None] * (0.5 * (p1 - p0))[None, :, None, None] * \
        wt[None, None, :, None] * wt[None, None, None, :]
    return np.sum(vals * wts, axis=(2, 3))


def gauss_legendre(f, edges, points: int = 16):
    """Integral of vectorised f over each interval of `edges` (Gauss-Legendre,
    float64 accumulation). Returns one value per interval."""
    edges = np.asarray(edges, dtype=np.float64)
    x, w = np.polynomial.legendre.leggauss(points)
    a, b = edges[:-1, None], edges[1:, None]
    t = 0.5 * (b - a) * x[None] + 0.5 * (b + a)
    vals = np.asarray(f(t.ravel()), dtype=np.float64).reshape(t.shape)
    return np.sum(0.5 * (b - a) * w[None] * vals, axis=1)


def graded_edges(lo: float, hi: float, toward: float, n: int = 60, smallest: float = 1e-7):
    """Panel edges on [lo, hi] graded geometrically toward the endpoint `toward`
    (for integrands with a sharp peak or a singularity there)."""
    span = hi - lo
    steps = np.concatenate([[0.0], np.geomspace(smallest * span, span, n)])
    return np.sort(toward - steps if toward == hi else toward + steps)
