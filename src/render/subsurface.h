// What every subsurface estimator produces: exit vertices, points on the
// same object where light leaves the volume, each with a path weight
// (docs/theory.md §4-§8). Each is lit by next-event estimation as it is
// found, and ONE is kept by weighted reservoir sampling for the path's
// continuation, so a path never branches and no list of them is stored.
#pragma once

#include <type_traits>

#include "direct_light.h"

namespace rtsss::render {

struct ExitVertex {
    Vec3 q, ng, ns;  // point, outward geometric and shading normals
    Spectrum weight;
    int component;
    bool straight = false;  // delta exit (index-matched, smooth dielectric): light leaves along `dir`
    Vec3 dir;
    bool fixed_light = false;  // rtxcr_center_light: lit by the centre point's light sample
    // randomwalk's rough dielectric: a vertex lit through the GGX transmission
    // lobe seen from `dir` (pointing into the medium), or, with `straight`, a
    // continuation along `dir` of density dir_pdf (not a delta).
    bool light_only = false;  // lit, never continued from
    bool rough = false;
    float alpha = 0.f;
    float dir_pdf = 0.f;
    // randomwalk, index_matched: a scattering vertex's delta-light sample, already
    // shadowed and weighted (`weight` is the contribution); lit, never continued from.
    bool medium_lit = false;
    // rtsss, thin_slab: a far-side probe hit, lit through the entry lobe times far_entry_factor (far_entry.h).
    bool far_side = false;
};

RTSSS_HD inline ExitVertex make_exit(Vec3 q, Vec3 ng, Vec3 ns, Spectrum w, int comp) {
    ExitVertex e;
    e.q = q; e.ng = ng; e.ns = ns; e.weight = w; e.component = comp;
    return e;
}

// The exit vertex at a hit, weight not yet set.
RTSSS_HD inline ExitVertex exit_at(const SceneView& s, const Hit& h) {
    const SurfaceHit sh = make_surface(s, h);
    ExitVertex e;
    e.q = sh.p; e.ng = sh.ng; e.ns = sh.ns;
    return e;
}

// The shading frame of the interface at sh, as the surface lobes take it
// (path.h): the shading normal, or the geometric one where that faces away.
RTSSS_HD inline Frame interface_frame(Vec3 ns, Vec3 ng, Vec3 w) {
    return Frame::from_normal(dot(ns, w) > 0.f ? ns : ng);
}

// Rough dielectric entry: refraction through a visible microfacet, always
// (its reflection is the GGX layer of the surface lobes), weighted by
// (1 - F) G / G1 (sample_refraction_rough, transmission.h), times the
// transmission lobe's energy compensation from wo (Material::rough_scale;
// 1 unless the interface is randomwalk's rough_dielectric).
RTSSS_HD inline RefractionSample rough_entry(const SurfaceHit& sh, const Material& m, Vec3 wo, Sampler& rng) {
    const Frame fr = interface_frame(sh.ns, sh.ng, wo);
    const GGX ggx(roughness_to_alpha(m.roughness));
    const float u1 = rng.next();
    const float u2 = rng.next();
    RefractionSample rs = sample_refraction_rough(fr.n, wo, ggx, m.ior, u1, u2);
    rs.weight = rs.weight * (m.rough_scale(0, 1, dot(fr.n, wo)) * m.rough_scale(1, 1, dot(fr.n, rs.dir)));
    rs.valid = rs.valid && dot(rs.dir, sh.ng) < 0.f;
    return rs;
}

// The walk meets the rough interface at e travelling along d with throughput
// T: next-event estimation through its transmission lobe (a light-only exit
// vertex), then one sample of the whole interface, each lobe times its
// energy compensation from inside along -d (Material::rough_scale: the
// energy the whole microsurface reflects or transmits). Reflected: true, with d
// and T updated (the walk goes on). Refracted: the exit vertex the path
// continues from, of density pdf, is emitted; false (the walk ends).
// Walk: the random walk's rough_dielectric, whose lobes take the factors of
// both their directions (reciprocal); rtsss's probes pass false (their
// material's factors are 1, and the second lookups are left out of them).
template <bool Walk = false, class Emit>
RTSSS_HD bool rough_boundary(const Material& m, const ExitVertex& e, Spectrum& T, Vec3& d, Sampler& rng,
                             const Emit& emit, int component = kDiffusion) {
    const Frame fe = interface_frame(e.ns, e.ng, d);  // d leaves: it faces the outward normal
    const Vec3 wo_l = fe.to_local(-d);
    const float alpha = roughness_to_alpha(m.roughness);
    const float scale_t = m.rough_scale(1, 1, wo_l.z);  // (times the outside direction's, exit_vertex_light)
    ExitVertex lit = make_exit(e.q, e.ng, fe.n, T * scale_t, component);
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
    if constexpr (Walk) {
        const float k = s.reflected ? m.rough_scale(1, 0, wo_l.z) * m.rough_scale(1, 0, s.wi.z)
                                    : scale_t * m.rough_scale(0, 1, s.wi.z);
        T = T * (s.weight * k);
    } else {
        T = T * (s.weight * (s.reflected ? m.rough_scale(1, 0, wo_l.z) : scale_t));
    }
    if (s.reflected) {
        if (dot(wi, e.ng) >= 0.f) return false;  // reflected out of the medium by the shading frame
        d = wi;
        return true;
    }
    if (dot(wi, e.ng) <= 0.f) return false;
    ExitVertex out = make_exit(e.q, e.ng, fe.n, T, component);
    out.straight = true;
    out.dir = wi;
    out.dir_pdf = s.delta ? 0.f : s.pdf;  // (0: a delta, path.h)
    emit(out);
    return false;
}

// Whether exit vertex e takes the near side's incidence factor (near_entry.h): a profile sample on the near
// side (not a far-side hit, which takes far_entry.h's, nor a transmission or single-scattering exit, whose
// directions are traced), where the material has the factor.
RTSSS_HD inline bool near_entry_applies(const ExitVertex& e, const NearEntry& near) {
    return !e.far_side && e.component == kDiffusion && near.mean > 0.f;
}

// Light arriving from outside at exit vertex e, through the cosine-weighted
// entry lobe of boundary b (walked: the random walk's material, whose rough
// transmission lobe takes its outside direction's factor here; for the other
// kernels an empty type, so that their code is as it was).
struct NoWalkedMaterial {};
template <class Policy>
using WalkedMaterial = std::conditional_t<Policy::walk, const Material*, NoWalkedMaterial>;

template <class Tracer, class Policy>
RTSSS_HD Spectrum exit_vertex_light(const Integrator<Tracer, Policy>& it, const ExitVertex& e,
                                    const SubsurfaceBoundary& b, Sampler& rng, bool use_mis, const CenterLight& cl,
                                    WalkedMaterial<Policy> walked = {}, const FarEntry& far = FarEntry{},
                                    const NearEntry& near = NearEntry{}) {
    if (Policy::walk && e.medium_lit) return e.weight;
    if (Policy::rough && e.straight) return Spectrum(0.f);  // a delta lobe (or a rough exit already lit)
    if (Policy::rough && e.rough) {  // light from outside through the rough interface, seen from inside along -dir
        const Frame fe = Frame::from_normal(e.ns);
        const Vec3 wo_l = fe.to_local(e.dir);
        const GGX ggx(e.alpha);
        auto eval = [&](Vec3 wi) {
            BsdfEval be;
            const Vec3 wl = fe.to_local(wi);
            if (wl.z <= 0.f || dot(e.ng, wi) <= 0.f) { be.f_cos = Spectrum(0.f); be.pdf = 0.f; return be; }
            float f = eval_ggx_dielectric(ggx, b.eta, wo_l, wl) * wl.z;
            if constexpr (Policy::walk) {  // (if constexpr: the other kernels' closure does not hold `walked`)
                if (walked) f *= walked->rough_scale(0, 1, wl.z);  // the outside direction's factor
            }
            be.f_cos = Spectrum(f);
            be.pdf = pdf_ggx_dielectric(ggx, b.eta, wo_l, wl);
            return be;
        };
        return e.weight * next_event(it, e.q, e.ng, eval, rng, use_mis);
    }
    if (Policy::study && e.fixed_light) {
        const float c = dot(e.ns, cl.wi);
        if (!cl.valid || c <= 0.f) return Spectrum(0.f);
        return e.weight * cl.Li_over_pdf * (c * b.entry_lobe(c));
    }
    const bool far_factor = e.far_side && far.norm > 0.f;  // (far_entry.h)
    const bool near_factor = near_entry_applies(e, near);
    auto eval = [&](Vec3 wi) {
        BsdfEval be;
        const float c = dot(e.ns, wi);
        if (c <= 0.f || dot(e.ng, wi) <= 0.f) { be.f_cos = Spectrum(0.f); be.pdf = 0.f; return be; }
        be.f_cos = Spectrum(far_factor ? c * b.entry_lobe(c) * far_entry_factor(far, c) : c * b.entry_lobe(c));
        if (near_factor) be.f_cos = be.f_cos * near_entry_factor(near, c);
        be.pdf = c * kInvPi;
        return be;
    };
    return e.weight * next_event(it, e.q, e.ng, eval, rng, use_mis);
}

// Weighted reservoir over the exit vertices of one shading point: each is
// kept with probability proportional to its largest channel.
struct ExitReservoir {
    ExitVertex chosen;
    float weight_sum = 0.f;
    int count = 0;

    RTSSS_HD void add(const ExitVertex& e, float u) {
        const float mw = max_component(e.weight);
        weight_sum += mw;
        ++count;
        if (u * weight_sum < mw) chosen = e;
    }
    RTSSS_HD bool empty() const { return count == 0 || !(weight_sum > 0.f); }
};

}  // namespace rtsss::render
