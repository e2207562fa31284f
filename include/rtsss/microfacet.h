// rtsss/microfacet.h - the GGX (Trowbridge-Reitz) microfacet distribution and
// the rough dielectric reflection lobe used as the specular layer of skin.
//
// Local shading coordinates: z is the macro normal; wo, wi point away from the
// surface. alpha_x, alpha_y are the GGX widths (alpha = roughness^2 is the
// usual artist mapping, see roughness_to_alpha).
//
// References: Walter et al. 2007 "Microfacet Models for Refraction through
// Rough Surfaces"; Heitz 2014 "Understanding the Masking-Shadowing Function";
// Heitz 2018 "Sampling the GGX Distribution of Visible Normals" (JCGT 7(4)).
#pragma once

#include "fresnel.h"

namespace rtsss {

RTSSS_FN float roughness_to_alpha(float roughness) { return fmaxf(roughness * roughness, 1e-4f); }

struct GGX {
    float alpha_x, alpha_y;

    RTSSS_HD GGX() : alpha_x(0.5f), alpha_y(0.5f) {}
    RTSSS_HD explicit GGX(float alpha) : alpha_x(alpha), alpha_y(alpha) {}
    RTSSS_HD GGX(float ax, float ay) : alpha_x(ax), alpha_y(ay) {}

    // Distribution of normals D(wm), per unit solid angle of wm, normalised so
    // that integral D(wm) cos(theta_m) dwm = 1.
    RTSSS_HD float D(Vec3 wm) const {
        if (wm.z <= 0.f) return 0.f;
        const float e = sqr(wm.x / alpha_x) + sqr(wm.y / alpha_y) + sqr(wm.z);
        return 1.f / (kPi * alpha_x * alpha_y * e * e);
    }
    // Smith's Lambda for GGX.
    RTSSS_HD float lambda(Vec3 w) const {
        if (w.z == 0.f) return 1e30f;
        const float a2t2 = (sqr(alpha_x * w.x) + sqr(alpha_y * w.y)) / sqr(w.z);
        return 0.5f * (sqrtf(1.f + a2t2) - 1.f);
    }
    RTSSS_HD float G1(Vec3 w) const { return 1.f / (1.f + lambda(w)); }
    // Height-correlated masking-shadowing.
    RTSSS_HD float G(Vec3 wo, Vec3 wi) const { return 1.f / (1.f + lambda(wo) + lambda(wi)); }
    // Distribution of visible normals from direction w:
    //   D_w(wm) = G1(w) max(0, w.wm) D(wm) / |w.z|, a pdf over solid angle of wm.
    RTSSS_HD float D_visible(Vec3 w, Vec3 wm) const {
        if (w.z == 0.f) return 0.f;
        return G1(w) / fabsf(w.z) * D(wm) * fmaxf(0.f, dot(w, wm));
    }
    // Samples wm from D_visible(w, .) for w.z > 0 (Heitz 2018).
    RTSSS_HD Vec3 sample_visible_normal(Vec3 w, float u1, float u2) const {
        const Vec3 vh = normalize(Vec3(alpha_x * w.x, alpha_y * w.y, w.z));
        const float lensq = vh.x * vh.x + vh.y * vh.y;
        const Vec3 t1 = lensq > 0.f ? Vec3(-vh.y, vh.x, 0.f) / sqrtf(lensq) : Vec3(1.f, 0.f, 0.f);
        const Vec3 t2 = cross(vh, t1);
        const float r = sqrtf(u1);
        const float phi = kTwoPi * u2;
        const float p1 = r * cosf(phi);
        float p2 = r * sinf(phi);
        const float s = 0.5f * (1.f + vh.z);
        p2 = (1.f - s) * safe_sqrt(1.f - p1 * p1) + s * p2;
        const Vec3 nh = p1 * t1 + p2 * t2 + safe_sqrt(1.f - p1 * p1 - p2 * p2) * vh;
        return normalize(Vec3(alpha_x * nh.x, alpha_y * nh.y, fmaxf(1e-6f, nh.z)));
    }
};

// Rough dielectric reflection (the specular layer): f = D G F / (4 cos_o cos_i)
// with exact Fresnel for relative ior `eta`. Directions in local coordinates.
RTSSS_FN float eval_ggx_reflection(const GGX& m, float eta, Vec3 wo, Vec3 wi) {
    if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
    Vec3 wm = wo + wi;
    if (length_squared(wm) == 0.f) return 0.f;
    wm = normalize(wm);
    const float F = fresnel_dielectric(dot(wo, wm), eta);
    return m.D(wm) * m.G(wo, wi) * F / (4.f * wo.z * wi.z);
}

// Solid-angle pdf of sample_ggx_reflection: D_visible(wo, wm) / (4 |wo.wm|).
RTSSS_FN float pdf_ggx_reflection(const GGX& m, Vec3 wo, Vec3 wi) {
    if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
    Vec3 wm = wo + wi;
    if (length_squared(wm) == 0.f) return 0.f;
    wm = normalize(wm);
    return m.D_visible(wo, wm) / (4.f * absdot(wo, wm));
}

// Samples wi by reflecting wo about a visible normal. Returns false when the
// reflected direction goes below the surface (the sample then carries zero).
// With pdf as above; the density of wi below the horizon is the missing mass.
// On failure wi = +z and pdf = 0.
RTSSS_FN bool sample_ggx_reflection(const GGX& m, Vec3 wo, float u1, float u2, Vec3& wi, float& pdf) {
    wi = Vec3(0.f, 0.f, 1.f);
    pdf = 0.f;
    if (wo.z <= 0.f) return false;
    const Vec3 wm = m.sample_visible_normal(wo, u1, u2);
    const Vec3 r = reflect(wo, wm);
    if (r.z <= 0.f) return false;
    wi = r;
    pdf = m.D_visible(wo, wm) / (4.f * absdot(wo, wm));
    return true;
}

}  // namespace rtsss
