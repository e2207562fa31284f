// Which subsurface estimator runs at a path vertex, with which coefficients
// (a texture may set them per point): rtsss's (subsurface_probe.h) or the
// random walk (subsurface_random_walk.h). Every exit vertex it finds is lit
// as it comes and offered to the reservoir that picks the continuation.
#pragma once

#include "subsurface_probe.h"
#include "subsurface_random_walk.h"

namespace rtsss::render {

// The coefficients and the profile of material m at surface point sh of base colour `color`: the material's,
// or where a texture sets the colour, the point's own.
template <class Tracer, class Policy>
RTSSS_HD void point_coefficients(const Integrator<Tracer, Policy>& it, const Material& m, const SurfaceHit& sh,
                                 Spectrum color, SubsurfaceCoefficients& k, DiffusionProfile& prof) {
    const IntegratorOptions& opt = it.opt;
    k = m.coeffs;
    prof = opt.single_scattering ? m.profile : m.profile_full;
    if (m.texture.valid() && sh.has_uv) {  // per-point coefficients from the texture
        SubsurfaceMaterial sm = m.sss;
        sm.transmission_color = vmin(vmax(color, Spectrum(0.f)), Spectrum(1.f));
        k = compute_coefficients(sm, m.albedo_map);
        const float rmax = m.profile.r_max;
        prof = make_diffusion_profile(k, ProfileFit(m.profile_fit), opt.single_scattering, 0.999f, rmax, m.ss_scale,
                                      &m.profile_length);
        prof.ss_table = m.profile.ss_table;  // g is not textured: the material's table holds
        prof.subtracted_scale = m.profile.subtracted_scale;  // (the material's colour's, per channel)
        prof.subtracted_per_albedo = m.profile.subtracted_per_albedo;
    }
}

// Step 3 of a path: the subsurface estimator at a front-facing subsurface vertex, through
// the material's interface sb (it.boundary(m), computed once per vertex by the caller). Every
// exit vertex is lit as it comes and offered to the reservoir. own: at the camera-visible vertex of a Screen
// kernel, its pixel's texel (pass 1's); else null.
template <class Tracer, class Policy>
RTSSS_HD void subsurface_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const Material& m,
                               const SubsurfaceBoundary& sb, Spectrum color, Vec3 ng, Vec3 wo, const PathState& ps, int depth, bool last,
                               Sampler& rng, PixelSample& out, ExitReservoir& res, const ScreenTexel* own = nullptr) {
    SubsurfaceCoefficients k;
    DiffusionProfile prof;
    point_coefficients(it, m, sh, color, k, prof);
    CenterLight cl;
    if (it.rtxcr_center_light()) cl = center_light(it, sh.p, sh.ng, rng);
    auto emit = [&](const ExitVertex& e) {
        if (is_black(e.weight) || !is_finite(e.weight)) return;
        WalkedMaterial<Policy> walked{};
        if constexpr (Policy::walk) walked = &m;
        accumulate(out, ps.beta * exit_vertex_light(it, e, sb, rng, !last, cl, walked, m.far_entry, m.near_entry),
                   depth == 0 ? e.component : ps.comp);
        if (!(Policy::rough && e.light_only)) res.add(e, rng.next());
    };
    // A screen-space exit (screen_space.h, depth 0 only): lit by its texel's cached irradiance E.
    auto emit_lit = [&](const ExitVertex& e, Spectrum E) {
        if (is_black(e.weight) || !is_finite(e.weight)) return;
        accumulate(out, ps.beta * e.weight * E, e.component);
        res.add(e, rng.next());
    };
    if (Policy::walk) {  // (the RandomWalk kernel is the one that runs integrator randomwalk)
        randomwalk_exit(it, sh, m, sb, k, wo, ps.beta, rng, emit);
    } else {
        const Spectrum w_out(sb.exit_weight(dot(ng, wo)));
        rtsss_exits(it, sh, sb, k, prof, m, wo, w_out, rng, emit, Policy::screen && depth == 0 ? own : nullptr, out,
                    emit_lit);
    }
}

// Pass 1's part of the thin-slab correction at the camera-visible point sh (seen from wo) of its texel t: the
// thickness ray as probe_exits would trace it there (the same coefficients, entry cosine and ray, so pass 2
// reads its results instead: texel_thin_slab), and for `screen` the light of the far side's point, per unit
// weight, as emit would light a far-side hit there. Pass 1 is a small kernel: the far side's light sample
// and the thickness ray cost less there than in the path's (bench/RESULTS.md, the twenty-first session).
template <class Tracer, class Policy>
RTSSS_HD void screen_thin_slab(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const Material& m,
                               Vec3 wo, Sampler& light_rng, ScreenTexel& t) {
    SubsurfaceCoefficients k;
    DiffusionProfile prof;
    point_coefficients(it, m, sh, base_color(m, sh), k, prof);
    const SubsurfaceBoundary b = it.boundary(m);
    const float mu = refracts_view(b, Policy::rough && !Policy::walk) ? refracted_view_cosine(b, sh.ng, wo) : 0.f;
    const ThinSlabAt ts = thin_slab_weights(it, sh, k, prof, m.thin_slab, mu, &t.far);
    t.thickness = ts.thickness;
    t.kR = ts.kR;
    t.kT = ts.kT;
    if (it.opt.diffusion_lookup != DiffusionLookup::screen || !t.far.valid() || is_black(ts.far_mass(prof))) return;
    const SurfaceHit fs = make_surface(it.s, t.far);
    ExitVertex x = make_exit(fs.p, fs.ng, fs.ns, Spectrum(1.f), kDiffusion);
    x.far_side = true;
    t.far_E = exit_vertex_light(it, x, b, light_rng, it.opt.max_depth > 0, CenterLight{}, WalkedMaterial<Policy>{},
                                m.far_entry, m.near_entry);
    if (!is_finite(t.far_E)) t.far_E = Spectrum(0.f);
}

// Pass 1 at pixel (x, y) of sample pass `pass`: the camera ray (the same draws the path makes, so pass 2
// reuses its hit), and at a front-facing subsurface point the G-buffer and the cached irradiance, the
// light an exit vertex of unit weight there receives (exit_vertex_light, with MIS as a depth-0 exit has),
// then the thin-slab correction's ray (screen_thin_slab).
template <class Tracer, class Policy>
RTSSS_HD ScreenTexel screen_texel(const Integrator<Tracer, Policy>& it, int x, int y, uint64_t seed, int pass) {
    const SceneView& s = it.s;
    const size_t pix = size_t(y) * size_t(s.width) + size_t(x);
    Sampler rng{Pcg32::for_sample(seed, pix, uint64_t(pass))};
    const Vec3 d = camera_ray(s, x, y, rng);
    ScreenTexel t;
    t.hit = it.tr.intersect(s.cam_pos, d, 0.f, 1e30f);
    if (!t.hit.valid()) return t;
    for (int i = 0; i < s.light_count; ++i) {  // an analytic sphere light in front hides the surface
        const Light& L = s.lights[i];
        if (L.type == LightType::sphere && intersect_sphere(L.position, L.radius, s.cam_pos, d, 0.f, t.hit.t) > 0.f)
            return t;
    }
    const SurfaceHit sh = make_surface(s, t.hit);
    const Material& m = s.materials[sh.material];
    if (!runs_subsurface(it, m, dot(sh.ng, d) <= 0.f, 0)) return t;
    t.q = sh.p;
    t.ng = sh.ng;
    t.ns = sh.ns;
    t.object = sh.object;
    t.material = sh.material;
    Sampler light_rng{screen_light_stream(seed, pix, pass)};
    const ExitVertex e = make_exit(sh.p, sh.ng, sh.ns, Spectrum(1.f), kDiffusion);
    t.E = exit_vertex_light(it, e, it.boundary(m), light_rng, it.opt.max_depth > 0, CenterLight{},
                            WalkedMaterial<Policy>{}, FarEntry{}, m.near_entry);
    if (!is_finite(t.E)) t.E = Spectrum(0.f);
    if (it.opt.thin_slab && it.opt.diffusion && it.opt.probe_samples > 0) screen_thin_slab(it, sh, m, -d, light_rng, t);
    return t;
}

}  // namespace rtsss::render
