// The path loop of the three integrators (integrator.h has the model), as a
// sequence of named steps, each in the file of its concept:
//   1. the next surface, and the emitters the ray found    lights.h           add_emitters
//   2. the surface lobes there, lit by next-event          surface_bsdf.h     surface_lobes, next_event
//   3. the subsurface estimator, its exit vertices lit      subsurface_estimator.h  subsurface_exits
//   4. the next ray: the surface lobes or one exit vertex   here               continue_path
//   5. Russian roulette                                     here               russian_roulette
#pragma once

#include "subsurface_estimator.h"

namespace rtsss::render {

// Step 4: the next ray, from the surface lobes (probability p_surface) or
// from the exit vertex the reservoir kept.
enum class Next : int { stop, bounce, delta_exit };  // delta_exit: no Russian roulette after it

template <class Tracer, class Policy>
RTSSS_HD Next continue_path(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const SurfaceBsdf& bsdf,
                            const ExitReservoir& res, const SubsurfaceBoundary& sb, bool subsurface, int depth,
                            Sampler& rng, PathState& ps, const FarEntry& far, const NearEntry& near) {
    const float p_surface = bsdf.any() ? (res.count > 0 ? (bsdf.has_diffuse ? 0.5f : clampf(bsdf.F_o * 2.f, 0.1f, 0.5f))
                                                         : 1.f)
                                       : 0.f;
    const float u = rng.next();
    // Glass (p_surface is 1: no exits): reflected or refracted, never lit by a light sample there. Compiled only
    // into the kernels of scenes with a dielectric (Policy::glass, integrator.h's WithGlass).
    if (Policy::glass && bsdf.has_glass()) {
        const float u1 = rng.next(), u2 = rng.next();
        const DielectricSample ds = bsdf.sample_glass(u1, u2, rng.next());
        const bool through = !ds.reflected;
        if (!ds.valid || !(dot(ds.wi, bsdf.ng) * (through ? -1.f : 1.f) > 0.f)) return Next::stop;
        ps.beta = ps.beta * ds.weight;
        ps.prev_pdf = ds.pdf;
        ps.prev_delta = true;  // no light sample competes for the light it finds (trace_path lights no glass vertex)
        ps.prev_p = sh.p;
        ps.o = it.offset(sh.p, through ? -bsdf.ng : bsdf.ng);
        ps.d = ds.wi;
        return Next::bounce;
    }
    if (u < p_surface) {
        const float u1 = rng.next(), u2 = rng.next();
        Vec3 wi;
        if (!bsdf.sample(u1, u2, rng.next(), wi)) return Next::stop;
        const BsdfEval be = bsdf.eval(wi);
        if (!(be.pdf > 0.f) || is_black(be.f_cos)) return Next::stop;
        ps.beta = ps.beta * be.f_cos / (be.pdf * p_surface);
        ps.prev_pdf = be.pdf;
        ps.prev_delta = false;
        ps.prev_p = sh.p;
        if (depth == 0 && subsurface) ps.comp = kSpecular;
        ps.o = it.offset(sh.p, bsdf.ng);
        ps.d = wi;
        return Next::bounce;
    }
    if (res.empty()) return Next::stop;
    const ExitVertex& e = res.chosen;
    const float p_pick = (1.f - p_surface) * max_component(e.weight) / res.weight_sum;
    if (Policy::rough && e.straight) {  // continue along the exit's direction: a delta exit, or a rough one of density dir_pdf
        ps.beta = ps.beta * e.weight / p_pick;
        ps.prev_delta = !(e.dir_pdf > 0.f);
        ps.prev_pdf = e.dir_pdf;
        ps.prev_p = e.q;
        if (depth == 0) ps.comp = e.component;
        ps.o = it.offset(e.q, e.ng);
        ps.d = e.dir;
        return Next::delta_exit;
    }
    const Frame fe = Frame::from_normal(e.ns);
    // Two draws, each its own statement: C++ leaves the order of a call's
    // arguments open, so rng.next() twice in one call gave different paths
    // under g++ and nvcc. u2 first: the order g++ drew them in.
    const float u2 = rng.next();
    const float u1 = rng.next();
    const Vec3 wl = sample_cosine_hemisphere(u1, u2);
    const Vec3 wi = fe.to_world(wl);
    if (dot(wi, e.ng) <= 0.f || wl.z <= 0.f) return Next::stop;
    // (a far-side hit's lobe takes its incidence factor, as its light sample does: far_entry.h)
    const float w_in = e.far_side && far.norm > 0.f ? sb.entry_weight(wl.z) * far_entry_factor(far, wl.z)
                                                    : sb.entry_weight(wl.z);
    // (a near-side profile sample's takes the near side's, as its light sample does: near_entry.h)
    ps.beta = near_entry_applies(e, near) ? ps.beta * e.weight * (near_entry_factor(near, wl.z) * (w_in / p_pick))
                                          : ps.beta * e.weight * (w_in / p_pick);
    // A fixed-light vertex has no MIS partner: emitters found next carry no weight.
    ps.prev_pdf = (Policy::study && e.fixed_light) ? 0.f : wl.z * kInvPi;
    ps.prev_delta = false;
    ps.prev_p = e.q;
    if (depth == 0) ps.comp = e.component;
    ps.o = it.offset(e.q, e.ng);
    ps.d = wi;
    return Next::bounce;
}

// Step 5: Russian roulette from depth 3 on. False when the path ends.
RTSSS_HD inline bool russian_roulette(PathState& ps, int depth, Sampler& rng) {
    if (depth < 3) return true;
    const float q = fminf(max_component(ps.beta), 0.95f);
    if (rng.next() >= q) return false;
    ps.beta = ps.beta / q;
    return true;
}

// One path from the camera ray (o, d); first: its first hit, where already traced (the screen's pass 1).
template <class Tracer, class Policy>
RTSSS_HD PixelSample trace_path(const Integrator<Tracer, Policy>& it, Vec3 o, Vec3 d, Sampler& rng,
                                const Hit* first = nullptr) {
    const SceneView& s = it.s;
    PixelSample out;
    PathState ps;
    ps.o = o;
    ps.d = d;
    ps.prev_p = o;
    for (int depth = 0;; ++depth) {
        const Hit h = depth == 0 && first ? *first : it.tr.intersect(ps.o, ps.d, 0.f, 1e30f);
        auto found = [&](Spectrum Le, float w) {
            accumulate(out, ps.beta * Le * w, ps.comp);
            if (depth == 0) out.emission += Le;
        };
        if (add_emitters(s, ps.o, ps.d, h, ps.prev_delta, ps.prev_pdf, ps.prev_p, found)) break;
        const SurfaceHit sh = make_surface(s, h);
        const Material& m = s.materials[sh.material];
        const Vec3 wo = -ps.d;
        // Two-sided shading: work on the side the ray arrived from.
        const bool front = dot(sh.ng, wo) >= 0.f;
        const Vec3 ng = front ? sh.ng : -sh.ng;
        Vec3 ns = front ? sh.ns : -sh.ns;
        if (dot(ns, wo) <= 0.f) ns = ng;  // shading normal facing away: fall back
        // Inside a dielectric (its back face reached): Beer-Lambert over the chord. (An emitter inside one is
        // not attenuated: what holds it is not known at the emitter's hit.)
        const bool glass = Policy::glass && m.type == MaterialType::dielectric;  // (only WithGlass kernels meet one)
        if (glass && !front) ps.beta = ps.beta * exp(-m.coeffs.sigma_a * h.t);
        const Spectrum color = base_color(m, sh);
        if (depth == 0) {
            out.albedo = color;
            out.normal = sh.ns;
            out.depth = h.t;
        }
        const bool subsurface = m.type == MaterialType::subsurface;
        const bool sss_here = runs_subsurface(it, m, front, depth);
        SurfaceBsdf bsdf = surface_lobes(it, m, color, ns, ng, wo, sss_here);
        if (glass && !front) bsdf.ior = 1.f / m.ior;  // leaving the dielectric (its ior seen from wo)
        const bool last = depth >= it.opt.max_depth;
        if (bsdf.any() && !glass) {  // direct light through the surface lobes (glass: its own sample)
            const Spectrum Ld = ps.beta * next_event(it, sh.p, ng, [&](Vec3 wi) { return bsdf.eval(wi); }, rng, !last);
            accumulate(out, Ld, depth == 0 && subsurface ? kSpecular : ps.comp);
        }
        ExitReservoir res;
        SubsurfaceBoundary sb = SubsurfaceBoundary::diffuse();
        if (sss_here) {
            sb = it.boundary(m);
            subsurface_exits(it, sh, m, sb, color, ng, wo, ps, depth, last, rng, out, res);
        }
        if (last) break;
        const Next next = continue_path(it, sh, bsdf, res, sb, subsurface, depth, rng, ps, m.far_entry, m.near_entry);
        if (next == Next::stop || !is_finite(ps.beta)) break;
        if (next == Next::bounce && !russian_roulette(ps, depth, rng)) break;
    }
    return out;
}

// One sample of pixel (x, y) in pass `pass`: its own counter-based random
// stream, the camera ray through a jittered point of the pixel, and the path.
// The CPU loop and the CUDA kernel both call this, so they sample alike. With
// the screen's buffers (a Screen policy), the camera ray's hit is pass 1's.
template <class Tracer, class Policy>
RTSSS_HD PixelSample render_pixel_sample(const Integrator<Tracer, Policy>& it, int x, int y, uint64_t seed, int pass) {
    const SceneView& v = it.s;
    const size_t pix = size_t(y) * size_t(v.width) + size_t(x);
    Sampler rng{Pcg32::for_sample(seed, pix, uint64_t(pass))};
    const Vec3 dir = camera_ray(v, x, y, rng);
    const Hit* first = Policy::screen && it.screen ? &it.screen[pix].hit : nullptr;
    return trace_path(it, v.cam_pos, dir, rng, first);
}

}  // namespace rtsss::render
