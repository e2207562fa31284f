// rtsss/fresnel.h - reflection and refraction at a smooth dielectric boundary.
//
// `eta` is always the relative index of refraction n_t / n_i across the
// boundary for light arriving from the side the normal points to (for skin in
// air, eta = 1.4 when light arrives from outside). A negative cosine means the
// light arrives from the other side, and the functions flip eta accordingly.
#pragma once

#include "vecmath.h"
#include "quadrature.h"

namespace rtsss {

// Exact unpolarised Fresnel reflectance (average of the s and p terms);
// returns 1 under total internal reflection.
RTSSS_FN float fresnel_dielectric(float cos_i, float eta) {
    cos_i = clampf(cos_i, -1.f, 1.f);
    if (cos_i < 0.f) {
        eta = 1.f / eta;
        cos_i = -cos_i;
    }
    // cos_t^2 = 1 - (1 - cos_i^2) / eta^2, written without the cancellation
    // that 1 - sin^2 suffers at grazing angles.
    const float cos2_t_eta2 = cos_i * cos_i + (eta * eta - 1.f);
    if (cos2_t_eta2 <= 0.f) return 1.f;
    const float cos_t = sqrtf(cos2_t_eta2) / eta;
    const float r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    const float r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5f * (r_parl * r_parl + r_perp * r_perp);
}

// Reflectance at normal incidence, ((eta - 1) / (eta + 1))^2.
RTSSS_FN float fresnel_f0(float eta) { return sqr((eta - 1.f) / (eta + 1.f)); }

// Schlick's approximation F0 + (1 - F0)(1 - cos)^5 [Schlick 1994]. Only used
// where the caller asks for it explicitly; it ignores total internal reflection.
RTSSS_FN float fresnel_schlick(float f0, float cos_i) {
    const float m = clampf(1.f - fabsf(cos_i), 0.f, 1.f);
    const float m2 = m * m;
    return f0 + (1.f - f0) * m2 * m2 * m;
}

// Refracts direction `wi` (pointing away from the boundary) with relative
// index eta = n_t / n_i for light arriving from the side `n` points to. If
// wi is on the other side, n and eta are flipped, as in fresnel_dielectric.
// Returns false under total internal reflection; otherwise `wt` points away
// from the boundary on the side opposite wi.
RTSSS_FN bool refract(Vec3 wi, Vec3 n, float eta, Vec3& wt) {
    float cos_i = dot(n, wi);
    if (cos_i < 0.f) {
        eta = 1.f / eta;
        cos_i = -cos_i;
        n = -n;
    }
    const float cos2_t_eta2 = cos_i * cos_i + (eta * eta - 1.f);
    if (cos2_t_eta2 <= 0.f) return false;
    const float cos_t = sqrtf(cos2_t_eta2) / eta;
    wt = -wi / eta + (cos_i / eta - cos_t) * n;
    return true;
}

// Hemispherical-cosine average of the Fresnel transmittance,
//   T_d(eta) = 2 * integral_0^1 (1 - F(mu, eta)) mu dmu = 1 - 2 F_1(eta),
// where F_1 is the first Fresnel moment. It is the fraction of a uniform
// (Lambertian) radiance field that crosses the boundary, and normalises the
// Fresnel-weighted diffuse lobe (1 - F(mu)) / (pi T_d) to unit albedo.
// Evaluated numerically: for eta < 1 the part beyond the critical angle is
// exactly reflected, and the substitution mu = mu_c + (1 - mu_c) s^2 removes
// the square-root kink at the critical angle from the remaining integrand.
RTSSS_FN float fresnel_diffuse_transmittance(float eta) {
    const float mu_c = eta < 1.f ? safe_sqrt(1.f - eta * eta) : 0.f;
    const float span = 1.f - mu_c;
    auto integrand = [&](float s) {
        const float mu = mu_c + span * s * s;
        return (1.f - fresnel_dielectric(mu, eta)) * mu * 2.f * span * s;
    };
    return 2.f * integrate_gauss_legendre16(integrand, 0.f, 1.f);
}

}  // namespace rtsss
