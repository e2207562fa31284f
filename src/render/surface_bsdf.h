// The surface lobes of every material, and their sampling: the GGX specular
// layer (dielectric Fresnel) of subsurface and plastic materials, the GGX
// conductor, the Lambertian lobe of diffuse and plastic materials, and of a
// subsurface material where no subsurface estimator runs (docs/theory.md §5).
// A SurfaceBsdf is built once per path vertex in the shading frame and
// evaluated for light samples and the continuation alike.
#pragma once

#include "integrator.h"

namespace rtsss::render {

struct BsdfEval {
    Spectrum f_cos;  // f * |cos| at wi
    float pdf;       // solid-angle pdf of the continuation sampler at wi
};

RTSSS_HD inline float schlick_weight(float c) {
    const float m = clampf(1.f - c, 0.f, 1.f);
    return m * m * m * m * m;
}

// GGX with per-channel Schlick Fresnel (conductor); local directions.
RTSSS_HD inline Spectrum eval_ggx_conductor(const GGX& g, Spectrum f0, Vec3 wo, Vec3 wi) {
    if (wo.z <= 0.f || wi.z <= 0.f) return Spectrum(0.f);
    Vec3 wm = wo + wi;
    if (length_squared(wm) == 0.f) return Spectrum(0.f);
    wm = normalize(wm);
    const float w = schlick_weight(dot(wo, wm));
    const Spectrum F = f0 + (Spectrum(1.f) - f0) * w;
    return F * (g.D(wm) * g.G(wo, wi) / (4.f * wo.z * wi.z));
}

// The dielectric material's sampler, kept out of line on the GPU, and no light samples at its vertices (the
// path's own sample finds the light through it and off it). Only the kernels of scenes with a dielectric
// compile it (integrator.h's WithGlass): in every kernel, its first versions ran the frames of scenes without
// glass 4-10% slower (bench/RESULTS.md, the nineteenth and twentieth sessions).
#ifdef __CUDACC__
#define RTSSS_GLASS_CALL __noinline__
#else
#define RTSSS_GLASS_CALL
#endif

RTSSS_HD RTSSS_GLASS_CALL inline DielectricSample sample_glass_local(const GGX& g, float eta, Vec3 wol, float u1,
                                                                     float u2, float u_lobe) {
    return sample_ggx_dielectric(g, eta, wol, u1, u2, u_lobe);
}

struct SurfaceBsdf {
    Frame fr;        // around the shading normal, on wo's side
    Vec3 ng;         // geometric normal on wo's side
    Vec3 wol;        // wo in the local frame
    Spectrum color;  // base colour at the hit (texture applied)
    MaterialType type;
    float ior;
    GGX ggx;
    bool has_spec, has_diffuse;
    float F_o;            // dielectric Fresnel reflectance at wo
    float diffuse_scale;  // plastic: (1 - F_o); else 1
    float p_spec;         // probability of sampling the specular lobe
    float spec_scale;     // over a rough interface (the walk's, rtsss's dielectric): its compensation at wo; else 1
    // The dielectric material (type): GGX reflection and refraction (microfacet.h), alone, of index `ior`
    // across the surface as seen from wo (the material's from outside, its inverse from inside: trace_path).
    // No fields of its own: a larger SurfaceBsdf cost every GPU kernel 16 bytes of stack.
    RTSSS_HD bool has_glass() const { return type == MaterialType::dielectric; }

    RTSSS_HD bool any() const { return has_spec || has_diffuse || has_glass(); }

    RTSSS_STEP BsdfEval eval(Vec3 wi) const {
        BsdfEval be;
        be.f_cos = Spectrum(0.f);
        be.pdf = 0.f;
        const Vec3 wil = fr.to_local(wi);
        if (wil.z <= 0.f || dot(wi, ng) <= 0.f) return be;
        if (has_spec) {
            const Spectrum fs = type == MaterialType::conductor ? eval_ggx_conductor(ggx, color, wol, wil)
                                                                : Spectrum(eval_ggx_reflection(ggx, ior, wol, wil));
            be.f_cos += fs * (wil.z * spec_scale);
            be.pdf += p_spec * pdf_ggx_reflection(ggx, wol, wil);
        }
        if (has_diffuse) {
            const float fd = type == MaterialType::plastic ? (1.f - fresnel_dielectric(wil.z, ior)) : 1.f;
            be.f_cos += color * (diffuse_scale * fd * kInvPi * wil.z);
            be.pdf += (1.f - p_spec) * wil.z * kInvPi;
        }
        return be;
    }

    // A continuation direction: the specular lobe with probability p_spec
    // (u_lobe), else the cosine lobe, from (u1, u2). False where the GGX
    // sample leaves the hemisphere.
    RTSSS_STEP bool sample(float u1, float u2, float u_lobe, Vec3& wi) const {
        Vec3 wil;
        if (u_lobe < p_spec) {
            float pdf;
            if (!sample_ggx_reflection(ggx, wol, u1, u2, wil, pdf)) return false;
        } else {
            wil = sample_cosine_hemisphere(u1, u2);
        }
        wi = fr.to_world(wil);
        return true;
    }

    // The dielectric's continuation: a visible normal, then reflection with probability F, else refraction
    // (sample_ggx_dielectric), its direction in world space.
    RTSSS_HD DielectricSample sample_glass(float u1, float u2, float u_lobe) const {
        DielectricSample s = sample_glass_local(ggx, ior, wol, u1, u2, u_lobe);
        s.wi = fr.to_world(s.wi);
        return s;
    }
};

// The lobes of material m at a vertex: has_spec / has_diffuse say which the
// integrator keeps there (a subsurface material whose volume is estimated
// keeps only its specular layer; see path.h).
RTSSS_HD inline SurfaceBsdf make_surface_bsdf(const Material& m, Spectrum color, Vec3 ns, Vec3 ng, Vec3 wo,
                                              bool has_spec, bool has_diffuse) {
    SurfaceBsdf b;
    b.fr = Frame::from_normal(ns);
    b.ng = ng;
    b.wol = b.fr.to_local(wo);
    b.color = color;
    b.type = m.type;
    b.ior = m.ior;
    b.ggx = GGX(roughness_to_alpha(m.roughness));
    b.has_spec = has_spec;
    b.has_diffuse = has_diffuse;
    b.F_o = fresnel_dielectric(b.wol.z, m.ior);
    // Diffuse part of plastic is Fresnel-weighted; of the "no SSS" subsurface fallback, not.
    b.diffuse_scale = m.type == MaterialType::plastic ? (1.f - b.F_o) : 1.f;
    b.p_spec = has_spec ? (has_diffuse ? clampf(b.F_o * 2.f + 0.1f, 0.1f, 0.9f) : 1.f) : 0.f;
    b.spec_scale = 1.f;
    return b;
}

// The surface model at a vertex (step 2 of a path). A subsurface material whose volume
// an estimator handles here keeps its specular layer only (and none with
// randomwalk's smooth dielectric or index-matched interface); elsewhere it is
// Lambertian with albedo transmission_color.
template <class Tracer, class Policy>
RTSSS_HD bool runs_subsurface(const Integrator<Tracer, Policy>& it, const Material& m, bool front, int depth) {
    const IntegratorOptions& opt = it.opt;
    return m.type == MaterialType::subsurface && opt.type != IntegratorType::path && front &&
           (depth == 0 || opt.sss_indirect) &&
           (opt.type == IntegratorType::randomwalk || opt.diffusion || opt.transmission || opt.single_scattering);
}

template <class Tracer, class Policy>
RTSSS_HD SurfaceBsdf surface_lobes(const Integrator<Tracer, Policy>& it, const Material& m, Spectrum color, Vec3 ns,
                                   Vec3 ng, Vec3 wo, bool sss_here) {
    const bool subsurface = m.type == MaterialType::subsurface;
    // randomwalk's delta interfaces are the whole surface: a smooth dielectric
    // reflects by itself, and an index-matched one has no surface to reflect.
    const InterfaceModel walked = it.walk_interface(m);
    const bool delta_interface = it.opt.type == IntegratorType::randomwalk && sss_here &&
                                 (walked == InterfaceModel::smooth_dielectric ||
                                  walked == InterfaceModel::index_matched);
    // randomwalk's rough dielectric: the GGX layer is its reflection, always there.
    const bool rough_interface = it.opt.type == IntegratorType::randomwalk && sss_here &&
                                 walked == InterfaceModel::rough_dielectric;
    const bool has_spec = (subsurface && (it.opt.specular || rough_interface) && !delta_interface) ||
                          m.type == MaterialType::plastic || m.type == MaterialType::conductor;
    const bool has_diffuse = m.type == MaterialType::diffuse || m.type == MaterialType::plastic ||
                             (subsurface && !sss_here);
    SurfaceBsdf b = make_surface_bsdf(m, color, ns, ng, wo, has_spec, has_diffuse);
    // The layer over a rough interface reflects what the whole microsurface does: the walk's rough
    // dielectric, and rtsss's dielectric (spec_t_d > 0: prepared for it), whose entry and exit take the rest
    // (boundary()).
    if (rough_interface || (subsurface && sss_here && it.opt.interface == InterfaceModel::dielectric &&
                            m.spec_t_d > 0.f && !it.rtxcr_no_fresnel()))
        b.spec_scale = m.rough_scale(0, 0, b.wol.z);
    return b;
}

}  // namespace rtsss::render
