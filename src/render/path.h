// The path loop of the three integrators (integrator.h has the model), as a
// sequence of named steps: find the next surface, add emitters it found,
// shade the surface lobes, run the subsurface estimator, continue from the
// surface or from one exit vertex, Russian roulette.
#pragma once

#include "subsurface_probe.h"
#include "subsurface_random_walk.h"

namespace rtsss::render {

// What a path carries from vertex to vertex.
struct PathState {
    Vec3 o, d;              // the ray to trace next
    Spectrum beta{1.f};     // throughput
    float prev_pdf = 0.f;   // solid-angle pdf of the last continuation, for emitter MIS
    bool prev_delta = true;  // camera ray (or a delta lobe): emitters found count fully
    Vec3 prev_p;            // the vertex the ray left
    int comp = kNone;       // component of the subsurface response this path belongs to
};

RTSSS_HD inline void accumulate(PixelSample& out, Spectrum L, int comp) {
    if (!is_finite(L)) return;
    out.color += L;
    if (comp != kNone) out.component[comp] += L;
}

// Step 1: emitters the ray found, or the environment past the scene. True
// when the path ends here (emitters are black: nothing continues from them).
template <class Tracer, class Policy>
RTSSS_HD bool add_emitters(const Integrator<Tracer, Policy>& it, const PathState& ps, const Hit& h, int depth,
                           PixelSample& out) {
    const SceneView& s = it.s;
    float t_light = h.valid() ? h.t : 1e30f;
    const int sphere = nearest_sphere_light(s, ps.o, ps.d, t_light);
    if (sphere >= 0) {
        const Light& L = s.lights[sphere];
        const float w = emitter_mis_weight(s, ps.prev_delta, ps.prev_pdf, [&] { return sphere_light_pdf(L, ps.prev_p); });
        accumulate(out, ps.beta * L.color * w, ps.comp);
        if (depth == 0) out.emission += L.color;
        return true;
    }
    if (!h.valid()) {  // every environment light adds its radiance, each MIS-weighted on its own
        for (int i = 0; i < s.light_count; ++i) {
            const Light& L = s.lights[i];
            if (L.type != LightType::constant && L.type != LightType::envmap) continue;
            const Spectrum Le = eval_environment(L, ps.d);
            const float w = emitter_mis_weight(s, ps.prev_delta, ps.prev_pdf, [&] { return environment_pdf(L, ps.d); });
            accumulate(out, ps.beta * Le * w, ps.comp);
            if (depth == 0) out.emission += Le;
        }
        return true;
    }
    const int light_id = s.tri_light[h.tri];
    if (light_id < 0) return false;
    const SurfaceHit sh = make_surface(s, h);
    if (dot(sh.ng, ps.d) < 0.f || s.lights[light_id].two_sided) {
        const Spectrum Le(s.tri_emission[3 * sh.tri], s.tri_emission[3 * sh.tri + 1], s.tri_emission[3 * sh.tri + 2]);
        const float w = emitter_mis_weight(s, ps.prev_delta, ps.prev_pdf, [&] {
            return mesh_light_pdf(s.lights[light_id], ps.prev_p, sh.p, sh.ng);
        });
        accumulate(out, ps.beta * Le * w, ps.comp);
        if (depth == 0) out.emission += Le;
    }
    return true;
}

// Step 2: the surface model at a vertex. A subsurface material whose volume
// an estimator handles here keeps its specular layer only (and none with
// randomwalk's smooth dielectric, which reflects by itself); elsewhere it is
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
    const bool smooth_interface = it.opt.type == IntegratorType::randomwalk &&
                                  it.opt.interface == InterfaceModel::smooth_dielectric && sss_here;
    const bool has_spec = (subsurface && it.opt.specular && !smooth_interface) || m.type == MaterialType::plastic ||
                          m.type == MaterialType::conductor;
    const bool has_diffuse = m.type == MaterialType::diffuse || m.type == MaterialType::plastic ||
                             (subsurface && !sss_here);
    return make_surface_bsdf(m, color, ns, ng, wo, has_spec, has_diffuse);
}

// Step 3: the subsurface estimator at a front-facing subsurface vertex. Every
// exit vertex is lit as it comes and offered to the reservoir.
template <class Tracer, class Policy>
RTSSS_HD void subsurface_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const Material& m,
                               Spectrum color, Vec3 ng, Vec3 wo, const PathState& ps, int depth, bool last,
                               Sampler& rng, PixelSample& out, ExitReservoir& res) {
    const IntegratorOptions& opt = it.opt;
    const SubsurfaceBoundary sb = it.boundary(m);
    SubsurfaceCoefficients k = m.coeffs;
    DiffusionProfile prof = opt.single_scattering ? m.profile : m.profile_full;
    if (m.texture.valid() && sh.has_uv) {  // per-point coefficients from the texture
        SubsurfaceMaterial sm = m.sss;
        sm.transmission_color = vmin(vmax(color, Spectrum(0.f)), Spectrum(1.f));
        k = compute_coefficients(sm);
        const float rmax = m.profile.r_max;
        prof = make_diffusion_profile(k, ProfileFit(m.profile_fit), opt.single_scattering, 0.999f, rmax, m.ss_scale);
        prof.ss_table = m.profile.ss_table;  // g is not textured: the material's table holds
    }
    CenterLight cl;
    if (it.rtxcr_center_light()) cl = center_light(it, sh.p, sh.ng, rng);
    auto emit = [&](const ExitVertex& e) {
        if (is_black(e.weight) || !is_finite(e.weight)) return;
        accumulate(out, ps.beta * exit_vertex_light(it, e, sb, rng, !last, cl), depth == 0 ? e.component : ps.comp);
        res.add(e, rng.next());
    };
    if (opt.type == IntegratorType::randomwalk) {
        randomwalk_exit(it, sh, m, k, wo, rng, emit);
    } else {
        const Spectrum w_out(sb.exit_weight(dot(ng, wo)));
        rtsss_exits(it, sh, m, k, prof, wo, w_out, rng, emit);
    }
}

// Step 4: the next ray, from the surface lobes (probability p_surface) or
// from the exit vertex the reservoir kept.
enum class Next : int { stop, bounce, delta_exit };  // delta_exit: no Russian roulette after it

template <class Tracer, class Policy>
RTSSS_HD Next continue_path(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const SurfaceBsdf& bsdf,
                            const ExitReservoir& res, const SubsurfaceBoundary& sb, bool subsurface, int depth,
                            Sampler& rng, PathState& ps) {
    const float p_surface = bsdf.any() ? (res.count > 0 ? (bsdf.has_diffuse ? 0.5f : clampf(bsdf.F_o * 2.f, 0.1f, 0.5f))
                                                         : 1.f)
                                       : 0.f;
    const float u = rng.next();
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
    if (e.straight) {  // delta exit: continue along the walk's direction
        ps.beta = ps.beta * e.weight / p_pick;
        ps.prev_delta = true;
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
    ps.beta = ps.beta * e.weight * (sb.entry_weight(wl.z) / p_pick);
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

// One path from the camera ray (o, d).
template <class Tracer, class Policy>
RTSSS_HD PixelSample trace_path(const Integrator<Tracer, Policy>& it, Vec3 o, Vec3 d, Sampler& rng) {
    const SceneView& s = it.s;
    PixelSample out;
    PathState ps;
    ps.o = o;
    ps.d = d;
    ps.prev_p = o;
    for (int depth = 0;; ++depth) {
        const Hit h = it.tr.intersect(ps.o, ps.d, 0.f, 1e30f);
        if (add_emitters(it, ps, h, depth, out)) break;
        const SurfaceHit sh = make_surface(s, h);
        const Material& m = s.materials[sh.material];
        const Vec3 wo = -ps.d;
        // Two-sided shading: work on the side the ray arrived from.
        const bool front = dot(sh.ng, wo) >= 0.f;
        const Vec3 ng = front ? sh.ng : -sh.ng;
        Vec3 ns = front ? sh.ns : -sh.ns;
        if (dot(ns, wo) <= 0.f) ns = ng;  // shading normal facing away: fall back
        const Spectrum color = base_color(m, sh);
        if (depth == 0) {
            out.albedo = color;
            out.normal = sh.ns;
            out.depth = h.t;
        }
        const bool subsurface = m.type == MaterialType::subsurface;
        const bool sss_here = runs_subsurface(it, m, front, depth);
        const SurfaceBsdf bsdf = surface_lobes(it, m, color, ns, ng, wo, sss_here);
        const bool last = depth >= it.opt.max_depth;
        if (bsdf.any()) {  // direct light through the surface lobes
            const Spectrum Ld = ps.beta * next_event(it, sh.p, ng, [&](Vec3 wi) { return bsdf.eval(wi); }, rng, !last);
            accumulate(out, Ld, depth == 0 && subsurface ? kSpecular : ps.comp);
        }
        ExitReservoir res;
        SubsurfaceBoundary sb = SubsurfaceBoundary::diffuse();
        if (sss_here) {
            sb = it.boundary(m);
            subsurface_exits(it, sh, m, color, ng, wo, ps, depth, last, rng, out, res);
        }
        if (last) break;
        const Next next = continue_path(it, sh, bsdf, res, sb, subsurface, depth, rng, ps);
        if (next == Next::stop || !is_finite(ps.beta)) break;
        if (next == Next::bounce && !russian_roulette(ps, depth, rng)) break;
    }
    return out;
}

// One sample of pixel (x, y) in pass `pass`: its own counter-based random
// stream, the camera ray through a jittered point of the pixel, and the path.
// The CPU loop and the CUDA kernel both call this, so they sample alike.
template <class Tracer, class Policy>
RTSSS_HD PixelSample render_pixel_sample(const Integrator<Tracer, Policy>& it, int x, int y, uint64_t seed, int pass) {
    const SceneView& v = it.s;
    const size_t pix = size_t(y) * size_t(v.width) + size_t(x);
    Sampler rng{Pcg32::for_sample(seed, pix, uint64_t(pass))};
    const float sx = (2.f * (float(x) + rng.next()) / float(v.width) - 1.f) * v.tan_half_fov * v.aspect;
    const float sy = (1.f - 2.f * (float(y) + rng.next()) / float(v.height)) * v.tan_half_fov;
    const Vec3 dir = normalize(v.cam_forward + sx * v.cam_right + sy * v.cam_up);
    return trace_path(it, v.cam_pos, dir, rng);
}

}  // namespace rtsss::render
