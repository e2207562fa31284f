// randomwalk: the brute-force volumetric estimator of a subsurface material
// (docs/theory.md §8), the ground truth the rtsss estimators are judged by.
// One path inside the object: analog in direction (HG), one-sample spectral
// MIS in distance, through the chosen interface, ending where it leaves.
#pragma once

#include "subsurface.h"

namespace rtsss::render {

// The shading frame of the interface at sh, as the surface lobes take it
// (path.h): the shading normal, or the geometric one where that faces away.
RTSSS_HD inline Frame interface_frame(Vec3 ns, Vec3 ng, Vec3 w) {
    return Frame::from_normal(dot(ns, w) > 0.f ? ns : ng);
}

// Rough dielectric entry: refraction through a visible microfacet, always
// (its reflection is the GGX layer of the surface lobes), weighted by
// (1 - F) G / G1: the transmitted part of sample_ggx_dielectric, divided by
// the interface's albedo from wo (Material::rough_scale, energy compensation).
RTSSS_HD inline RefractionSample rough_entry(const SurfaceHit& sh, const Material& m, Vec3 wo, Sampler& rng) {
    RefractionSample rs;
    rs.valid = false;
    rs.delta = false;
    rs.pdf = 0.f;
    const Frame fr = interface_frame(sh.ns, sh.ng, wo);
    const GGX ggx(roughness_to_alpha(m.roughness));
    const Vec3 wo_l = fr.to_local(wo);
    const float u1 = rng.next();
    const float u2 = rng.next();
    const DielectricSample s = sample_ggx_dielectric(ggx, m.ior, wo_l, u1, u2, 1.f);  // u_lobe 1: refract
    Vec3 wm;
    float etap;
    if (!s.valid || s.reflected || !ggx_dielectric_half_vector(m.ior, wo_l, s.wi, wm, etap)) return rs;
    rs.dir = fr.to_world(s.wi);
    rs.weight = Spectrum(s.weight * (1.f - fresnel_dielectric(dot(wo_l, wm), m.ior)) * m.rough_scale(0, wo_l.z));
    rs.pdf = s.pdf;
    rs.valid = dot(rs.dir, sh.ng) < 0.f;
    return rs;
}

// Entry through the interface at sh: the refracted direction and weight; a
// smooth dielectric may reflect instead (emitted as a delta exit vertex).
template <class Tracer, class Policy, class Emit>
RTSSS_HD bool random_walk_entry(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const Material& m,
                                const SubsurfaceBoundary& b, Vec3 wo, Sampler& rng, const Emit& emit,
                                RefractionSample& rs) {
    const bool matched = it.opt.interface == InterfaceModel::index_matched;
    const bool smooth = it.opt.interface == InterfaceModel::smooth_dielectric;
    const float u1 = rng.next();  // (one statement each: see continue_path in path.h)
    const float u0 = rng.next();
    rs = sample_refraction_diffuse(sh.ng, wo, u0, u1, b);
    if (matched) {  // no interface: light goes straight in
        rs.dir = -wo;
        rs.weight = Spectrum(1.f);
        rs.valid = dot(rs.dir, sh.ng) < 0.f;
    }
    if (smooth) {  // smooth dielectric: Fresnel reflection or refraction, both deltas, chosen by F
        const float F = fresnel_dielectric(dot(sh.ng, wo), m.ior);
        if (rng.next() < F) {
            ExitVertex x = make_exit(sh.p, sh.ng, sh.ns, Spectrum(1.f), kSpecular);
            x.straight = true;
            x.dir = reflect(wo, sh.ng);
            emit(x);
            return false;
        }
        rs.valid = refract(wo, sh.ng, m.ior, rs.dir);
        rs.weight = Spectrum(1.f);
    }
    if (it.opt.interface == InterfaceModel::rough_dielectric) rs = rough_entry(sh, m, wo, rng);
    return rs.valid;
}

// The walk meets the rough interface at e travelling along d with throughput
// T, which is first divided by the interface's albedo from inside along -d
// (energy compensation, Material::rough_scale): next-event estimation through
// its transmission lobe (a light-only exit vertex), then one sample of the
// whole interface. Reflected: true, with d
// and T updated (the walk goes on). Refracted: the exit vertex the path
// continues from, of density pdf, is emitted; false (the walk ends).
template <class Emit>
RTSSS_HD bool rough_boundary(const Material& m, const ExitVertex& e, Spectrum& T, Vec3& d, Sampler& rng,
                             const Emit& emit) {
    const Frame fe = interface_frame(e.ns, e.ng, d);  // d leaves: it faces the outward normal
    const Vec3 wo_l = fe.to_local(-d);
    const float alpha = roughness_to_alpha(m.roughness);
    T = T * m.rough_scale(1, wo_l.z);
    ExitVertex lit = make_exit(e.q, e.ng, fe.n, T, kDiffusion);
    lit.rough = true;
    lit.light_only = true;
    lit.alpha = alpha;
    lit.dir = -d;
    emit(lit);
    const float u1 = rng.next();
    const float u2 = rng.next();
    const float ul = rng.next();
    const DielectricSample s = sample_ggx_dielectric(GGX(alpha), m.ior, wo_l, u1, u2, ul);
    if (!s.valid) return false;
    const Vec3 wi = normalize(fe.to_world(s.wi));
    T = T * s.weight;
    if (s.reflected) {
        if (dot(wi, e.ng) >= 0.f) return false;  // reflected out of the medium by the shading frame
        d = wi;
        return true;
    }
    if (dot(wi, e.ng) <= 0.f) return false;
    ExitVertex out = make_exit(e.q, e.ng, fe.n, T, kDiffusion);
    out.straight = true;
    out.dir = wi;
    out.dir_pdf = s.pdf;
    emit(out);
    return false;
}

template <class Tracer, class Policy, class Emit>
RTSSS_HD void randomwalk_exit(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const Material& m,
                              const SubsurfaceBoundary& b, const SubsurfaceCoefficients& k, Vec3 wo, Sampler& rng, const Emit& emit) {
    const bool matched = it.opt.interface == InterfaceModel::index_matched;
    const bool smooth = it.opt.interface == InterfaceModel::smooth_dielectric;
    const bool rough = it.opt.interface == InterfaceModel::rough_dielectric;
    RefractionSample rs;
    if (!random_walk_entry(it, sh, m, b, wo, rng, emit, rs)) return;
    Spectrum T = rs.weight;
    Vec3 x = sh.p, d = rs.dir;
    float tmin = it.surface_tmin(sh.p, sh.ng, d);  // the walk starts on the interface
    for (int scatter = 0; scatter <= it.opt.max_scatter; ++scatter) {
        const Hit h = it.trace_same_object(x, d, 1e30f, sh.object, tmin);
        tmin = 0.f;
        if (!h.valid()) return;  // leaked out of a non-closed mesh
        const float L = h.t;
        // Channel by throughput; untruncated free flight; one-sample MIS.
        const Spectrum P = discrete3_probabilities(T);
        float uc = rng.next(), prob;
        const int c = sample_discrete3(T, uc, prob);
        const float t = sample_exponential(rng.next(), k.sigma_t[c]);
        if (t < L) {  // scatter inside
            const Spectrum tr_t = beer_lambert(k.sigma_t, t);
            const float pdf = dot(P, k.sigma_t * tr_t);
            T = T * k.sigma_s * tr_t / pdf;
            x = x + t * d;
            const float u2 = rng.next();  // (one statement each: see continue_path in path.h)
            const float u1 = rng.next();
            d = normalize(sample_hg(d, k.g, u1, u2));
        } else {  // reach the boundary: reflect back in, or leave
            const Spectrum tr_L = beer_lambert(k.sigma_t, L);
            T = T * tr_L / dot(P, tr_L);
            const ExitVertex e = exit_at(it.s, h);
            const float cos_in = dot(e.ng, d);
            if (cos_in <= 0.f) return;
            if (rough) {  // the rough interface: lit through it, then reflected back in or left through it
                if (!rough_boundary(m, e, T, d, rng, emit)) return;
                x = e.q;
                tmin = it.surface_tmin(e.q, e.ng, d);
                continue;
            }
            if ((b.fresnel || smooth) && rng.next() < fresnel_dielectric(-cos_in, m.ior)) {
                d = normalize(d - 2.f * cos_in * e.ng);  // internal reflection (total beyond the critical angle)
                x = e.q;
                tmin = it.surface_tmin(e.q, e.ng, d);
                continue;
            }
            ExitVertex xv = make_exit(e.q, e.ng, e.ns, T, kDiffusion);
            xv.straight = matched || smooth;
            xv.dir = d;
            if (smooth && !refract(-d, e.ng, m.ior, xv.dir)) return;  // (TIR was handled above)
            emit(xv);
            return;
        }
        // Russian roulette once the throughput is small.
        const float mx = max_component(T);
        if (scatter > 8 && mx < 0.5f) {
            const float q = fmaxf(mx * 2.f, 0.05f);
            if (rng.next() >= q) return;
            T = T / q;
        }
    }
}

}  // namespace rtsss::render
