// randomwalk: the brute-force volumetric estimator of a subsurface material
// (docs/theory.md §8), the ground truth the rtsss estimators are judged by.
// One path inside the object: analog in direction (HG), one-sample spectral
// MIS in distance, through the chosen interface, ending where it leaves.
// The channel that samples each free flight is drawn in proportion to the
// whole path's throughput (the path's beta times the walk's own), as Cycles'
// random walk does: drawn by the walk's throughput alone, each walk could
// raise its surviving channel up to the sum of its entry weight's three (3x
// in red once green and blue are absorbed), and behind a bounce that gain
// compounded: paths of red throughput 200-400 at depth 3-4 (green 1e-20),
// one sample worth 1e5 on the front-lit head, and batch means skewed 2.8
// (docs/validation.md §3 "5."). Any channel probabilities give an unbiased
// estimate; these keep the path's throughput within its sum at the walk's
// start. At the camera vertex (beta 1) the draw is the same as before.
#pragma once

#include "subsurface.h"

namespace rtsss::render {

// Entry through the interface at sh: the refracted direction and weight; a
// smooth dielectric may reflect instead (emitted as a delta exit vertex).
template <class Tracer, class Policy, class Emit>
RTSSS_HD bool random_walk_entry(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const Material& m,
                                const SubsurfaceBoundary& b, Vec3 wo, Sampler& rng, const Emit& emit,
                                RefractionSample& rs) {
    const InterfaceModel interface = it.walk_interface(m);
    const bool matched = interface == InterfaceModel::index_matched;
    const bool smooth = interface == InterfaceModel::smooth_dielectric;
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
    if (interface == InterfaceModel::rough_dielectric) rs = rough_entry(sh, m, wo, rng);
    return rs.valid;
}

// Index-matched boundary: next-event estimation of the delta lights
// (directional, point, spot) from a scattering vertex x of the walk (direction
// d), through the boundary, which does not bend the light: the transmittance
// to the boundary, then a shadow ray outside, weighted by the phase function.
// The walk's exits are straight (delta) here, so no light sample at an exit
// can reach the medium, and no continuation can hit a delta light: without
// this the walk missed their light altogether (a half-space under the sun came
// out black; docs/theory.md §8). Area lights and environments stay with the
// continuation, which finds them, so nothing is counted twice and no MIS weight
// is needed. A light inside the object is not handled.
template <class Tracer, class Policy>
RTSSS_HD Spectrum medium_delta_light(const Integrator<Tracer, Policy>& it, Vec3 x, Vec3 d,
                                     const SubsurfaceCoefficients& k, int object, Sampler& rng) {
    const SceneView& s = it.s;
    if (s.light_count == 0) return Spectrum(0.f);
    const float ul = rng.next();
    const int li = imin(int(ul * float(s.light_count)), s.light_count - 1);
    const Light& L = s.lights[li];
    if (L.type != LightType::directional && L.type != LightType::point && L.type != LightType::spot)
        return Spectrum(0.f);
    const LightSample ls = sample_light(s, L, x, 0.f, 0.f, 0.f);
    if (!ls.valid || is_black(ls.Li)) return Spectrum(0.f);
    const Hit hb = it.trace_same_object(x, ls.wi, ls.dist, object);
    if (!hb.valid()) return Spectrum(0.f);
    const ExitVertex eb = exit_at(s, hb);
    const Vec3 o = it.offset(eb.q, dot(ls.wi, eb.ng) >= 0.f ? eb.ng : -eb.ng);
    const float tmax = ls.dist >= 1e29f ? 1e30f : (ls.dist - hb.t) * (1.f - 1e-4f) - ray_epsilon(eb.q);
    if (it.shadowed(o, ls.wi, tmax, li)) return Spectrum(0.f);
    return beer_lambert(k.sigma_t, hb.t) * ls.Li * (eval_hg(dot(d, ls.wi), k.g) / light_select_pdf(s));
}

template <class Tracer, class Policy, class Emit>
RTSSS_HD void randomwalk_exit(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const Material& m,
                              const SubsurfaceBoundary& b, const SubsurfaceCoefficients& k, Vec3 wo, Spectrum path_beta,
                              Sampler& rng, const Emit& emit) {
    const InterfaceModel interface = it.walk_interface(m);
    const bool matched = interface == InterfaceModel::index_matched;
    const bool smooth = interface == InterfaceModel::smooth_dielectric;
    const bool rough = interface == InterfaceModel::rough_dielectric;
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
        // Channel by the path's throughput; untruncated free flight; one-sample MIS.
        const Spectrum W = path_beta * T;
        const Spectrum P = discrete3_probabilities(W);
        float uc = rng.next(), prob;
        const int c = sample_discrete3(W, uc, prob);
        const float t = sample_exponential(rng.next(), k.sigma_t[c]);
        if (t < L) {  // scatter inside
            const Spectrum tr_t = beer_lambert(k.sigma_t, t);
            const float pdf = dot(P, k.sigma_t * tr_t);
            T = T * k.sigma_s * tr_t / pdf;
            x = x + t * d;
            if (matched) {  // delta lights through the index-matched boundary
                const Spectrum Ld = medium_delta_light(it, x, d, k, sh.object, rng);
                if (!is_black(Ld)) {
                    ExitVertex lv = make_exit(x, sh.ng, sh.ns, T * Ld, kDiffusion);
                    lv.light_only = true;
                    lv.medium_lit = true;
                    emit(lv);
                }
            }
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
                if (!rough_boundary<true>(m, e, T, d, rng, emit)) return;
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
