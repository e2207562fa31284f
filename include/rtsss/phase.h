// rtsss/phase.h - the Henyey-Greenstein phase function [Henyey and Greenstein
// 1941].
//
// Convention: theta is the angle between the propagation direction of the
// light before scattering (`dir_in`, pointing the way light travels) and after
// it (`dir_out`). g > 0 scatters forward (cos theta > 0 on average), g < 0
// backward; the mean cosine equals g.
#pragma once

#include "vecmath.h"

namespace rtsss {

// p(cos theta) = (1 - g^2) / (4 pi (1 + g^2 - 2 g cos theta)^(3/2)), per unit
// solid angle; integrates to one over the sphere.
// The denominator 1 + g^2 - 2 g cos is evaluated as (1 - g)^2 + 2 g (1 - cos)
// (or its mirror for g < 0), which keeps full float precision at the peak of
// strongly anisotropic lobes where the textbook form cancels.
RTSSS_FN float eval_hg(float cos_theta, float g) {
    const float denom = g >= 0.f ? sqr(1.f - g) + 2.f * g * (1.f - cos_theta)
                                 : sqr(1.f + g) - 2.f * g * (1.f + cos_theta);
    return kInv4Pi * (1.f - g * g) / (denom * safe_sqrt(denom));
}

// Inverse-CDF sample of cos theta. The textbook inversion
//   cos = (1 + g^2 - ((1 - g^2) / (1 - g + 2 g u))^2) / (2 g)
// divides by g; multiplied out, the factor g cancels and we get a form that is
// defined for every g in (-1, 1), g = 0 included (where it reduces to 2u - 1):
//   cos = (2 u (1 + g^2)(1 - g + g u) - (1 - g)^2) / (1 - g + 2 g u)^2.
// In float it is accurate for g >= 0, but for g < 0 its numerator cancels as
// u -> 1 (cos error 5e-5 at g = -0.9, 0.4 at g = -0.999). HG is symmetric,
// p(cos; -g) = p(-cos; g), so g < 0 uses cos(u; g) = -cos(1 - u; -g): 1 - u is
// exact there, and the error stays below 3.5e-7 for every g (tests/test_phase.py).
namespace detail {
RTSSS_FN float hg_cos_theta_forward(float u, float g) {  // the form above, for g >= 0
    const float d = 1.f - g + 2.f * g * u;
    const float num = 2.f * u * (1.f + g * g) * (1.f - g + g * u) - (1.f - g) * (1.f - g);
    return clampf(num / (d * d), -1.f, 1.f);
}
}  // namespace detail

RTSSS_FN float sample_hg_cos_theta(float u, float g) {
    return g < 0.f ? -detail::hg_cos_theta_forward(1.f - u, -g) : detail::hg_cos_theta_forward(u, g);
}

// Samples a scattered propagation direction around `dir_in`; `pdf` (optional)
// receives the solid-angle density, equal to the phase function value.
RTSSS_FN Vec3 sample_hg(Vec3 dir_in, float g, float u1, float u2, float* pdf = nullptr) {
    const float cos_t = sample_hg_cos_theta(u1, g);
    const float sin_t = safe_sqrt(1.f - cos_t * cos_t);
    const float phi = kTwoPi * u2;
    const Frame f = Frame::from_normal(dir_in);
    if (pdf) *pdf = eval_hg(cos_t, g);
    return f.to_world(Vec3(sin_t * cosf(phi), sin_t * sinf(phi), cos_t));
}

RTSSS_FN float pdf_hg(Vec3 dir_in, Vec3 dir_out, float g) { return eval_hg(dot(dir_in, dir_out), g); }

// The complete elliptic integral of the second kind E(m) of the complementary parameter m1 = 1 - m in [0, 1],
// by the arithmetic-geometric mean (Abramowitz & Stegun 17.6): E = K (1 - sum_n 2^(n-1) c_n^2), K = pi / (2 a_N).
// Taking m1 keeps its digits where m -> 1 (a sharp phase lobe).
RTSSS_FN float elliptic_e_complementary(float m1) {
    m1 = clampf(m1, 0.f, 1.f);
    float a = 1.f, b = sqrtf(m1), sum = 0.5f * (1.f - m1), weight = 0.5f;
    for (int i = 0; i < 12 && a - b > 1e-7f * a; ++i) {
        const float c = 0.5f * (a - b);
        const float next = 0.5f * (a + b);
        b = sqrtf(a * b);
        a = next;
        weight *= 2.f;
        sum += weight * c * c;
    }
    return kPi / (2.f * a) * (1.f - sum);
}

// HG integrated over the azimuth of one direction about another: int_0^2pi p(c0 + c1 cos phi; g) dphi, the
// directions' cosine c = c0 + c1 cos phi. Given as D = min over phi of 1 + g^2 - 2 g c (> 0; the caller
// forms it without cancellation, e.g. (1 - |g|)^2 + 4 |g| sin^2(...)) and S = 4 |g c1|, so that
// 1 + g^2 - 2 g c = D + S (1 - cos phi') / 2. In closed form: (1 - g^2) E(m) / (pi D sqrt(D + S)),
// m = S / (D + S) (Gradshteyn & Ryzhik 2.575); exact where a 16-point rule in phi missed the lobe of g -> -1.
RTSSS_FN float hg_azimuthal_integral(float g, float D, float S) {
    return (1.f - g * g) * elliptic_e_complementary(D / (D + S)) / (kPi * D * sqrtf(D + S));
}

}  // namespace rtsss
