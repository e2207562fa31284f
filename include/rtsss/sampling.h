// rtsss/sampling.h - warping functions from uniform samples in [0,1) to the
// distributions the method needs. Every sampler has its pdf beside it, and the
// pdf is in the measure named in its comment (solid angle, length, ...).
#pragma once

#include "vecmath.h"

namespace rtsss {

// ---------------------------------------------------------------- hemisphere
// Cosine-weighted hemisphere around +z (local coordinates), Malley's method
// with the concentric disk map [Shirley and Chiu 1997].
RTSSS_FN Vec3 sample_cosine_hemisphere(float u1, float u2) {
    const float a = 2.f * u1 - 1.f, b = 2.f * u2 - 1.f;
    float r = 0.f, phi = 0.f;
    if (a != 0.f || b != 0.f) {
        if (fabsf(a) > fabsf(b)) {
            r = a;
            phi = (kPi / 4.f) * (b / a);
        } else {
            r = b;
            phi = (kPi / 2.f) - (kPi / 4.f) * (a / b);
        }
    }
    const float x = r * cosf(phi), y = r * sinf(phi);
    return {x, y, safe_sqrt(1.f - x * x - y * y)};
}
// pdf per unit solid angle of sample_cosine_hemisphere; cos_theta = w.z.
RTSSS_FN float pdf_cosine_hemisphere(float cos_theta) { return cos_theta > 0.f ? cos_theta * kInvPi : 0.f; }

// Uniform direction on the unit sphere; pdf 1/(4 pi) per unit solid angle.
RTSSS_FN Vec3 sample_uniform_sphere(float u1, float u2) {
    const float z = 1.f - 2.f * u1;
    const float r = safe_sqrt(1.f - z * z);
    const float phi = kTwoPi * u2;
    return {r * cosf(phi), r * sinf(phi), z};
}
RTSSS_FN float pdf_uniform_sphere() { return kInv4Pi; }

// ---------------------------------------------------------------- exponential
// Exponential of rate a > 0: pdf a exp(-a x) per unit length on [0, inf).
RTSSS_FN float sample_exponential(float u, float a) { return -log1pf(-fminf(u, kOneMinusEpsilon)) / a; }
RTSSS_FN float pdf_exponential(float x, float a) { return x >= 0.f ? a * expf(-a * x) : 0.f; }
// Inverse of sample_exponential: the u that maps to x.
RTSSS_FN float invert_exponential_sample(float x, float a) { return -expm1f(-a * x); }

// Exponential of rate a truncated to [0, L]: pdf a exp(-a x) / (1 - exp(-a L)).
// L may be +inf, which gives the untruncated distribution.
RTSSS_FN float sample_truncated_exponential(float u, float a, float L) {
    const float mass = -expm1f(-a * L);  // 1 - exp(-a L), accurate for small a L
    const float x = -log1pf(-fminf(u, kOneMinusEpsilon) * mass) / a;
    return fminf(x, L);
}
RTSSS_FN float pdf_truncated_exponential(float x, float a, float L) {
    if (x < 0.f || x > L) return 0.f;
    return a * expf(-a * x) / -expm1f(-a * L);
}

// ---------------------------------------------------------------- discrete
// Picks index i of three with probability w[i] / sum(w) (uniform when all w
// are zero). Returns the index; `prob` receives its probability, and `u` is
// rescaled to a fresh uniform sample in [0,1) so it can be reused.
RTSSS_FN int sample_discrete3(Vec3 w, float& u, float& prob) {
    float sum = w.x + w.y + w.z;
    if (!(sum > 0.f)) {
        w = Vec3(1.f);
        sum = 3.f;
    }
    const float p0 = w.x / sum, p1 = w.y / sum;
    int i;
    if (u < p0) {
        i = 0; prob = p0; u = u / p0;
    } else if (u < p0 + p1 || w.z == 0.f) {
        i = 1; prob = p1; u = (u - p0) / p1;
    } else {
        i = 2; prob = w.z / sum; u = (u - p0 - p1) / prob;
    }
    u = fminf(fmaxf(u, 0.f), kOneMinusEpsilon);
    return i;
}
// Probabilities sample_discrete3 uses for weights w.
RTSSS_FN Vec3 discrete3_probabilities(Vec3 w) {
    const float sum = w.x + w.y + w.z;
    if (!(sum > 0.f)) return Vec3(1.f / 3.f);
    return w / sum;
}

// ---------------------------------------------------------------- MIS
RTSSS_FN float power_heuristic(float nf, float f_pdf, float ng, float g_pdf) {
    const float f = nf * f_pdf, g = ng * g_pdf;
    if (f == 0.f) return 0.f;
    return (f * f) / (f * f + g * g);
}
RTSSS_FN float balance_heuristic(float nf, float f_pdf, float ng, float g_pdf) {
    const float f = nf * f_pdf, g = ng * g_pdf;
    if (f == 0.f) return 0.f;
    return f / (f + g);
}

}  // namespace rtsss
