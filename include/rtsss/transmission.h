// rtsss/transmission.h - the ray-traced transmission path for thin geometry.
// The theory, in our words with the derivations: docs/theory.md §6.
//
// At the shading point p (outward normal n, viewer direction wo) a direction
// is sampled INTO the volume, the engine traces it to the far side of the same
// object (distance `thickness`, exit point p_b with outward normal n_b) and
// lights p_b there. The "boundary term" of that path is
//
//   L = W_out(wo) * [f_entry cos / pdf] * exp(-sigma_t thickness) * sum_lights Li cos_b lobe(cos_b) / pdf_light
//
// with lobe() the boundary's entry lobe at p_b (bssrdf.h). exp(-sigma_t t) is
// Beer-Lambert for light that crosses unscattered (the light that scatters is
// the business of the single-scattering and diffusion estimators).
//
// Samplers return a RefractionSample; a user who wants specular (or rough)
// transmission replaces sample_refraction_diffuse by another sampler with the
// same result type, and the rest of the path is unchanged.
#pragma once

#include "bssrdf.h"
#include "microfacet.h"
#include "sampling.h"

namespace rtsss {

struct RefractionSample {
    Vec3 dir;         // propagation direction into the volume (dot(dir, n) < 0)
    float pdf;        // solid-angle pdf (1 for a delta lobe)
    Spectrum weight;  // f |cos| / pdf of the front boundary, exit weight included
    bool delta;       // true for a specular (delta) lobe
    bool valid;       // false if no direction could be generated (e.g. TIR)
};

// Default sampler: diffuse transmission, a cosine lobe around -n. With the
// diffuse boundary the weight is 1; with the fresnel boundary it carries the
// front exit weight 1 - F(wo).
RTSSS_FN RefractionSample sample_refraction_diffuse(Vec3 n, Vec3 wo, float u1, float u2,
                                                    const SubsurfaceBoundary& boundary = SubsurfaceBoundary::diffuse()) {
    RefractionSample s;
    const Vec3 local = sample_cosine_hemisphere(u1, u2);
    s.dir = Frame::from_normal(-n).to_world(local);
    s.pdf = pdf_cosine_hemisphere(local.z);
    s.weight = Spectrum(boundary.exit_weight(dot(n, wo)));
    s.delta = false;
    s.valid = local.z > 0.f;
    return s;
}
RTSSS_FN float pdf_refraction_diffuse(Vec3 n, Vec3 dir) { return pdf_cosine_hemisphere(-dot(n, dir)); }

// Drop-in alternative: smooth dielectric refraction of wo with relative ior
// eta (volume / outside). The weight is the Fresnel transmittance 1 - F; the
// radiance scaling eta^2 at entry cancels with 1 / eta^2 at exit and is left out.
RTSSS_FN RefractionSample sample_refraction_specular(Vec3 n, Vec3 wo, float eta) {
    RefractionSample s;
    Vec3 wt;
    // wo below the surface (shading normals): no entry, as sample_refraction_rough has it; refract() would
    // flip sides and return a direction out of the volume.
    s.valid = dot(n, wo) > 0.f && refract(wo, n, eta, wt);
    s.dir = s.valid ? wt : -n;
    s.pdf = 1.f;
    s.weight = Spectrum(s.valid ? 1.f - fresnel_dielectric(dot(n, wo), eta) : 0.f);
    s.delta = true;
    return s;
}

// Drop-in alternative: refraction through a rough (GGX) dielectric interface
// of relative ior eta (volume / outside), as the `dielectric` boundary of a
// renderer has it: a visible normal m from wo (microfacet.h), then refraction
// through m (Walter et al. 2007). The weight is the expectation of what
// crosses, (1 - F(wo . m)) G(wo, wi) / G1(wo); the radiance factor 1/eta^2 at
// entry cancels at the exit and is left out, as above. It tends to
// sample_refraction_specular as the roughness goes to 0 (docs/theory.md §6).
RTSSS_FN RefractionSample sample_refraction_rough(Vec3 n, Vec3 wo, const GGX& ggx, float eta, float u1, float u2) {
    RefractionSample s;
    s.delta = false;
    s.valid = false;
    s.pdf = 0.f;
    s.weight = Spectrum(0.f);
    s.dir = -n;
    const Frame f = Frame::from_normal(n);
    const Vec3 wl = f.to_local(wo);
    if (wl.z <= 0.f) return s;
    const DielectricSample d = sample_ggx_dielectric(ggx, eta, wl, u1, u2, kOneMinusEpsilon);
    const float F = d.F;
    if (!d.valid || d.reflected || !(F < 1.f)) return s;
    s.delta = d.delta;  // eta = 1: straight through
    s.dir = f.to_world(d.wi);
    s.pdf = d.pdf / (1.f - F);  // the density of the refracted direction alone
    s.weight = Spectrum((1.f - F) * d.weight);
    s.valid = true;
    return s;
}

// Beer-Lambert transmittance over distance `dist`.
RTSSS_FN Spectrum beer_lambert(Spectrum sigma_t, float dist) { return exp(-sigma_t * dist); }

// Boundary term of one transmission path and one light sample at the far
// side: `entry` the RefractionSample weight, `light_over_pdf` Li / pdf_light
// (shadowed), `cos_b` the cosine between the far side's outward normal and the
// light direction.
RTSSS_FN Spectrum eval_transmission(Spectrum entry, Spectrum sigma_t, float thickness, Spectrum light_over_pdf,
                                    float cos_b, const SubsurfaceBoundary& boundary) {
    if (cos_b <= 0.f) return Spectrum(0.f);
    return entry * beer_lambert(sigma_t, thickness) * light_over_pdf * (cos_b * boundary.entry_lobe(cos_b));
}

}  // namespace rtsss
