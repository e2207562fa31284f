"""Probe rays and the area density of their hits (rtsss/probe.h).

The decisive test: on a sphere, the sum over ALL probe hits of
R(|q - p|) / pdf_A(q) must average to the integral of R over the part of
the sphere inside the probe ball, for every kernel. A wrong MIS weight, a
missing |n.axis| factor or a wrong axis probability biases it."""

import numpy as np
import pytest

from rtsss import lib
from stats import assert_mean, gauss_legendre, graded_edges

N = 200_000
MAT = dict(transmission_color=(0.85, 0.55, 0.35), scattering_color=(1.0, 0.45, 0.2), scale=1.0, anisotropy=0.0)


def sphere_hits(origin, direction, t_max, center, radius):
    """All intersections of the probe segments with the sphere, in float64."""
    oc = origin.astype(np.float64) - center
    d = direction.astype(np.float64)
    b = np.sum(oc * d, 1)
    c = np.sum(oc * oc, 1) - radius ** 2
    disc = b * b - c
    ok = disc > 0
    sq = np.sqrt(np.where(ok, disc, 0))
    hits = []
    for t in (-b - sq, -b + sq):
        m = ok & (t >= 0) & (t <= t_max)
        q = origin + t[:, None] * d
        hits.append((m, q, (q - center) / radius))
    return hits


def sphere_integral(radius, r_max, kw):
    """Integral of R(chord) over the sphere cap within r_max of the top point."""
    theta_max = 2 * np.arcsin(min(r_max / (2 * radius), 1.0))
    e = graded_edges(0.0, theta_max, 0.0, n=100, smallest=1e-9)
    out = []
    for c in range(3):
        out.append(gauss_legendre(lambda th: lib.eval_profile(**kw, r=2 * radius * np.sin(th / 2))[..., c]
                                  * 2 * np.pi * radius ** 2 * np.sin(th), e).sum())
    return np.array(out)


@pytest.mark.parametrize("kernel,radius_over_rmax,tilt", [
    ("normal", 2.0, 0.0),          # silhouette outside the ball: bounded weights
    ("camera_facing", 2.0, 0.5),   # axis tilted by ~29 degrees from the normal
    ("three_axis", 2.0, 0.0),
    ("three_axis", 0.4, 0.0),      # whole sphere inside the ball: two hits per probe, grazing axes
])
def test_all_hits_estimator_is_unbiased_on_sphere(rng, kernel, radius_over_rmax, tilt):
    p_prof = lib.diffusion_profile(**MAT)
    r_max = float(p_prof.r_max)
    radius = radius_over_rmax * r_max
    center = np.array([0.0, 0.0, -radius])
    p, ng = np.zeros(3), np.array([0.0, 0.0, 1.0])
    to_cam = np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    kw = dict(MAT, kernel=kernel, p=p, ng=ng, to_camera=to_cam)
    u = rng.random((N, 4))
    pr = lib.sample_probe(**kw, u_axis=u[:, 0], u_channel=u[:, 1], u_radius=u[:, 2], u_phi=u[:, 3])
    assert np.allclose(np.linalg.norm(pr.origin - p, axis=1), r_max, rtol=1e-4)  # starts on the ball
    total = np.zeros((N, 3))
    for m, q, n in sphere_hits(pr.origin, pr.dir, pr.t_max, center, radius):
        w = lib.probe_hit_weight(**{k: v for k, v in kw.items()}, q=q[m], n_q=n[m])
        total[m] += w
    exact = sphere_integral(radius, r_max, MAT)
    for c in range(3):
        assert_mean(total[:, c], exact[c], f"{kernel} sphere R={radius_over_rmax} r_max, channel {c}",
                    rel_floor=2e-4)


def test_plane_density_is_disk_density(rng):
    kw = dict(MAT, kernel="normal", p=np.zeros(3), ng=np.array([0, 0, 1.0]))
    r = np.geomspace(1e-4, 0.99, 50) * float(lib.diffusion_profile(**MAT).r_max)
    phi = rng.random(50) * 2 * np.pi
    q = np.stack([r * np.cos(phi), r * np.sin(phi), 0 * r], 1)
    pdf = lib.pdf_probe_hit(**kw, q=q, n_q=np.array([0, 0, 1.0]))
    assert np.allclose(pdf, lib.pdf_profile_area(**MAT, r=r), rtol=1e-4)
    # Outside the ball there is no density.
    assert lib.pdf_probe_hit(**kw, q=np.array([2 * r[-1], 0, 0]), n_q=np.array([0, 0, 1.0])) == 0


def test_three_axis_probabilities(rng):
    kw = dict(MAT, kernel="three_axis", p=np.zeros(3), ng=np.array([0, 0, 1.0]))
    u = rng.random((N, 4))
    pr = lib.sample_probe(**kw, u_axis=u[:, 0], u_channel=u[:, 1], u_radius=u[:, 2], u_phi=u[:, 3])
    freq = np.bincount(pr.axis, minlength=3) / N
    assert np.all(np.abs(freq - [0.5, 0.25, 0.25]) < 5 * np.sqrt(0.25 / N))
    # Axis 0 probes run along -ng; the others lie in the tangent plane.
    assert np.allclose(pr.dir[pr.axis == 0], [0, 0, -1], atol=1e-6)
    assert np.allclose(pr.dir[pr.axis > 0][:, 2], 0, atol=1e-6)
    # Disk points lie in the plane perpendicular to their axis, at the sampled radius.
    assert np.allclose(np.sum((pr.disk_point - 0) * pr.dir, 1), 0, atol=1e-5)
    assert np.allclose(np.linalg.norm(pr.disk_point, axis=1), pr.r, rtol=1e-4, atol=1e-7)


@pytest.mark.parametrize("kernel", ["normal", "camera_facing", "three_axis"])
def test_a_hit_on_the_shading_point_keeps_the_weights_limit(kernel):
    # R and the density are both singular as 1/r; a hit that round-off puts exactly on p must weigh what
    # the hits just beside it weigh. With different floors in R and the density it weighed up to
    # r_max / d (~180 for blue here) times more, which put 0.25-0.65 % too much blue on a flat slab.
    kw = dict(MAT, kernel=kernel, p=np.zeros(3), ng=np.array([0, 0, 1.0]), to_camera=np.array([0.0, 0.0, 1.0]))
    d = np.asarray(lib.diffusion_profile(**MAT).d, dtype=float)
    n = np.array([0, 0, 1.0])
    at_p = lib.probe_hit_weight(**kw, q=np.zeros(3), n_q=n)
    beside = lib.probe_hit_weight(**kw, q=np.array([1e-3 * d.min(), 0, 0]), n_q=n)
    assert np.allclose(at_p, beside, rtol=2e-3), (at_p, beside)
