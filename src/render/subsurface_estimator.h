// Which subsurface estimator runs at a path vertex, with which coefficients
// (a texture may set them per point): rtsss's (subsurface_probe.h) or the
// random walk (subsurface_random_walk.h). Every exit vertex it finds is lit
// as it comes and offered to the reservoir that picks the continuation.
#pragma once

#include "subsurface_probe.h"
#include "subsurface_random_walk.h"

namespace rtsss::render {

// Step 3 of a path: the subsurface estimator at a front-facing subsurface vertex, through
// the material's interface sb (it.boundary(m), computed once per vertex by the caller). Every
// exit vertex is lit as it comes and offered to the reservoir.
template <class Tracer, class Policy>
RTSSS_HD void subsurface_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const Material& m,
                               const SubsurfaceBoundary& sb, Spectrum color, Vec3 ng, Vec3 wo, const PathState& ps, int depth, bool last,
                               Sampler& rng, PixelSample& out, ExitReservoir& res) {
    const IntegratorOptions& opt = it.opt;
    SubsurfaceCoefficients k = m.coeffs;
    DiffusionProfile prof = opt.single_scattering ? m.profile : m.profile_full;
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
        const bool screen = Policy::screen && depth == 0 && it.screen != nullptr;
        rtsss_exits(it, sh, sb, k, prof, m, wo, w_out, rng, emit, screen, out, emit_lit);
    }
}

}  // namespace rtsss::render
