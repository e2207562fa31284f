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
// exact there, and the error stays ~1e-7 for every g (tests/test_sampling.py).
RTSSS_FN float sample_hg_cos_theta_nonnegative_g(float u, float g) {
    const float d = 1.f - g + 2.f * g * u;
    const float num = 2.f * u * (1.f + g * g) * (1.f - g + g * u) - (1.f - g) * (1.f - g);
    return clampf(num / (d * d), -1.f, 1.f);
}

RTSSS_FN float sample_hg_cos_theta(float u, float g) {
    return g < 0.f ? -sample_hg_cos_theta_nonnegative_g(1.f - u, -g) : sample_hg_cos_theta_nonnegative_g(u, g);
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

}  // namespace rtsss
