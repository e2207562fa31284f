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

// ---------------------------------------------------------------- rough dielectric interface
// The whole GGX dielectric interface, reflection and transmission (Walter et
// al. 2007), for the random walk's `rough_dielectric` boundary (docs/theory.md
// §8). Local frame: z is the macro normal on the side of relative index 1
// (the outside); `eta` = n_inside / n_outside. wo and wi point away from the
// surface, each on either side.
//
// Transmission is written in its symmetric-in-importance form, without the
// radiance factor 1/eta'^2 (eta' the relative index seen from wo): a path
// through a medium crosses its interface once in and once out, and the two
// factors cancel. It obeys f(wi, wo) = f(wo, wi) / eta'^2.

// The generalised half vector of (wo, wi), facing +z, and eta' (1 for a
// reflection). False where it is degenerate or a microfacet faces away from
// either direction (those pairs carry no light).
RTSSS_FN bool ggx_dielectric_half_vector(float eta, Vec3 wo, Vec3 wi, Vec3& wm, float& etap) {
    const bool reflect_pair = wo.z * wi.z > 0.f;
    etap = reflect_pair ? 1.f : (wo.z > 0.f ? eta : 1.f / eta);
    wm = wi * etap + wo;
    if (wo.z == 0.f || wi.z == 0.f || length_squared(wm) == 0.f) return false;
    wm = normalize(wm);
    if (wm.z < 0.f) wm = -wm;
    return !(dot(wm, wi) * wi.z < 0.f || dot(wm, wo) * wo.z < 0.f);
}

// An interface of eta = 1 has no optical effect: it reflects nothing, and its transmission is a delta
// straight through (wi = -wo, whatever the microfacet), which sample_ggx_dielectric returns as such and
// eval / pdf, being densities, give as 0 (pbrt-v4's dielectric has the same special case).
RTSSS_FN float eval_ggx_dielectric(const GGX& m, float eta, Vec3 wo, Vec3 wi) {
    Vec3 wm;
    float etap;
    if (eta == 1.f || !ggx_dielectric_half_vector(eta, wo, wi, wm, etap)) return 0.f;
    const float F = fresnel_dielectric(dot(wo, wm), eta);
    if (wo.z * wi.z > 0.f) return m.D(wm) * m.G(wo, wi) * F / fabsf(4.f * wo.z * wi.z);
    const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap) * wo.z * wi.z;
    return m.D(wm) * (1.f - F) * m.G(wo, wi) * fabsf(dot(wi, wm) * dot(wo, wm) / denom);
}

// Solid-angle pdf of sample_ggx_dielectric: a visible normal from wo, then
// reflection with probability F, else refraction.
RTSSS_FN float pdf_ggx_dielectric(const GGX& m, float eta, Vec3 wo, Vec3 wi) {
    Vec3 wm;
    float etap;
    if (eta == 1.f || !ggx_dielectric_half_vector(eta, wo, wi, wm, etap)) return 0.f;
    const Vec3 wv = wo.z < 0.f ? -wo : wo;  // visible normals are sampled from wo's mirror above
    const float F = fresnel_dielectric(dot(wo, wm), eta);
    const float dv = m.D_visible(wv, wm);
    if (wo.z * wi.z > 0.f) return dv / (4.f * absdot(wo, wm)) * F;
    return dv * absdot(wi, wm) / sqr(dot(wi, wm) + dot(wo, wm) / etap) * (1.f - F);
}

struct DielectricSample {
    Vec3 wi;
    float pdf = 0.f;     // pdf_ggx_dielectric(wo, wi); 1 for a delta
    float weight = 0.f;  // eval |cos wi| / pdf = G(wo, wi) / G1(wo)
    float F = 0.f;       // Fresnel reflectance at the sampled microfacet normal (the lobe choice's probability)
    bool reflected = false;
    bool valid = false;  // false where the sampled direction leaves its hemisphere
    bool delta = false;  // eta = 1: straight through, a direction no density describes
};

RTSSS_FN DielectricSample sample_ggx_dielectric(const GGX& m, float eta, Vec3 wo, float u1, float u2, float u_lobe) {
    DielectricSample s;
    s.wi = Vec3(0.f, 0.f, 1.f);
    if (wo.z == 0.f) return s;
    if (eta == 1.f) {  // no interface (see eval_ggx_dielectric): the light goes on unchanged
        s.wi = -wo;
        s.pdf = 1.f;
        s.weight = 1.f;
        s.valid = s.delta = true;
        return s;
    }
    const Vec3 wv = wo.z < 0.f ? -wo : wo;
    const Vec3 wm = m.sample_visible_normal(wv, u1, u2);
    const float F = fresnel_dielectric(dot(wo, wm), eta);
    s.F = F;
    if (u_lobe < F) {
        s.wi = reflect(wo, wm);
        s.reflected = true;
        if (s.wi.z * wo.z <= 0.f) return s;
    } else {
        if (!refract(wo, wm, eta, s.wi) || s.wi.z * wo.z >= 0.f) return s;
        s.wi = normalize(s.wi);
    }
    s.pdf = pdf_ggx_dielectric(m, eta, wo, s.wi);
    if (!(s.pdf > 0.f)) return s;
    s.weight = eval_ggx_dielectric(m, eta, wo, s.wi) * fabsf(s.wi.z) / s.pdf;
    s.valid = true;
    return s;
}

// The quadrature behind ggx_dielectric_albedo_split (below), for callers that want
// more than the sums (microsurface.h tallies the outgoing cosines): for each
// of the n x n visible normals from cos_o, on_reflection(wi, F w_r) and
// on_transmission(wi, (1 - F) w_t) with the sampled direction and weight
// where that lobe's sample is valid; each value is one node's, to be divided
// by n * n.
template <class OnReflection, class OnTransmission>
RTSSS_FN void ggx_dielectric_quadrature(const GGX& m, float eta, float cos_o, int n, const OnReflection& on_reflection,
                                        const OnTransmission& on_transmission) {
    const float c = clampf(cos_o, 1e-3f, 1.f);
    const Vec3 wo(safe_sqrt(1.f - c * c), 0.f, c);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const float u1 = (float(i) + 0.5f) / float(n), u2 = (float(j) + 0.5f) / float(n);
            const DielectricSample r = sample_ggx_dielectric(m, eta, wo, u1, u2, 0.f);
            const DielectricSample t = sample_ggx_dielectric(m, eta, wo, u1, u2, kOneMinusEpsilon);
            const float F = r.F;  // the same visible normal for both
            if (F > 0.f && r.valid && r.reflected) on_reflection(r.wi, F * r.weight);
            if (F < 1.f && t.valid && !t.reflected) on_transmission(t.wi, (1.f - F) * t.weight);
        }
}

// Directional albedo of the GGX dielectric for light arriving from a direction
// at cosine cos_o (> 0) on the side of the normal that eta is relative to
// (eta = n_other / n_this), split into its reflected part R and transmitted
// part T: the expectation of sample_ggx_dielectric's weight, by midpoint
// quadrature over n x n visible normals with the lobe choice taken in
// expectation (F and 1 - F). R + T is 1 for a smooth interface and falls
// with roughness: the single-scattering model drops the light that would
// meet the microsurface again (microsurface.h follows it; docs/theory.md §8
// says how the random walk's rough interface puts it back).
RTSSS_FN void ggx_dielectric_albedo_split(const GGX& m, float eta, float cos_o, int n, float& R, float& T) {
    float sr = 0.f, st = 0.f;
    ggx_dielectric_quadrature(m, eta, cos_o, n, [&](Vec3, float w) { sr += w; }, [&](Vec3, float w) { st += w; });
    R = sr / float(n * n);
    T = st / float(n * n);
}

// R + T of ggx_dielectric_albedo_split: the interface's whole directional albedo.
RTSSS_FN float ggx_dielectric_albedo(const GGX& m, float eta, float cos_o, int n = 16) {
    float R, T;
    ggx_dielectric_albedo_split(m, eta, cos_o, n, R, T);
    return R + T;
}

}  // namespace rtsss
