// The rtsss estimators of a subsurface material (docs/theory.md §3-§7), as
// the seed describes them: the diffusion profile by probe rays, ray-traced
// transmission through thin parts (the boundary term), and single
// scattering along the refraction ray. Each hands the exit vertices it finds
// to `emit` (subsurface.h) as it finds them.
#pragma once

#include "subsurface.h"

namespace rtsss::render {

// Diffusion profile: probe rays through a disk sample (probe.h), every hit on
// the same material an exit vertex weighted by the BSSRDF and the probe MIS.
template <class Tracer, class Policy, class Emit>
RTSSS_HD void probe_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const DiffusionProfile& prof,
                          Vec3 wo, Spectrum w_out, Sampler& rng, const Emit& emit) {
    const SceneView& s = it.s;
    const IntegratorOptions& opt = it.opt;
    const float inv = 1.f / float(opt.probe_samples);
    const ProbeFrame pf = make_probe_frame(opt.probe_kernel, sh.p, sh.ng, wo, prof);
    const bool skip_far_side = opt.far_side_hits == FarSide::skip ||
                               (opt.far_side_hits == FarSide::automatic && (opt.transmission || opt.single_scattering));
    for (int i = 0; i < opt.probe_samples; ++i) {
        const float u0 = rng.next(), u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
        // RTXCR: the normal axis, or the camera-facing one with probability 1/2, each
        // weighted as if it were the only strategy.
        ProbeFrame f = pf;
        if (it.rtxcr_probe_axis())
            f = make_probe_frame(rng.next() < 0.5f ? ProbeKernel::normal : ProbeKernel::camera_facing, sh.p, sh.ng,
                                 wo, prof);
        const ProbeRay pr = sample_probe(f, prof, u0, u1, u2, u3);
        // All surfaces along the probe chord in one query, nearest first.
        Hit hits[kMaxProbeHits];
        const int n_hits = it.tr.intersect_all(pr.origin, pr.dir, 0.f, pr.t_max, hits,
                                               it.rtxcr_first_hit() ? 1 : kMaxProbeHits);
        float t0 = 0.f;
        for (int j = 0; j < n_hits; ++j) {
            const Hit& h = hits[j];
            if (h.t <= t0) continue;  // the same surface again (a shared edge)
            t0 = past_hit(pr.origin, pr.dir, h.t);
            if (it.rtxcr_first_hit()) {  // first hit only, rejected on another mesh part
                if (s.tri_object[h.tri] == sh.object && s.tri_material[h.tri] == sh.material) {
                    const ExitVertex e = exit_at(s, h);
                    ExitVertex x = make_exit(e.q, e.ng, e.ns, probe_hit_weight(f, prof, e.q, e.ng) * w_out * inv,
                                             kDiffusion);
                    x.fixed_light = it.rtxcr_center_light();
                    emit(x);
                }
                break;
            }
            if (s.tri_material[h.tri] != sh.material) continue;  // any surface of the same material
            const ExitVertex e = exit_at(s, h);
            if (skip_far_side && dot(e.ng, sh.ng) < 0.f) continue;
            ExitVertex x = make_exit(e.q, e.ng, e.ns, probe_hit_weight(f, prof, e.q, e.ng) * w_out * inv, kDiffusion);
            x.fixed_light = it.rtxcr_center_light();
            emit(x);
        }
    }
}

// Single scattering along one refraction ray o + t dir that leaves the
// object at distance L, through exit point eb: N distance samples, an HG
// direction each, traced to the boundary.
template <class Tracer, class Policy, class Emit>
RTSSS_HD void single_scattering_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh,
                                      const SubsurfaceCoefficients& k, Vec3 o, const RefractionSample& rs, float L,
                                      const ExitVertex& eb, float inv_t, Sampler& rng, const Emit& emit) {
    const int N = it.opt.scattering_samples;
    const float inv_s = inv_t / float(N);
    for (int j = 0; j < N; ++j) {
        const float uc = rng.next(), us = rng.next(), ud = rng.next(), ua = rng.next(), ub = rng.next();
        DistanceSample ds = sample_distance_two_sided(k.sigma_t, L, Spectrum(1.f), uc, us, ud);
        if (it.rtxcr_ss_uniform()) {
            // RTXCR: step j + 1 of N + 1 along the ray, weight L / (N + 1), the sum
            // divided by N (inv_s below): an effective pdf of N (N + 1) / L / N.
            ds.t = float(j + 1) * L / float(N + 1);
            ds.pdf = float(N + 1) / L;
        }
        const Vec3 x = o + ds.t * rs.dir;
        const Vec3 dir_s = normalize(sample_hg(rs.dir, k.g, ua, ub));
        const Hit ex = it.trace_same_object(x, dir_s, 1e30f, sh.object);
        if (!ex.valid()) continue;
        const ExitVertex ee = exit_at(it.s, ex);
        if (dot(ee.ng, dir_s) <= 0.f) continue;
        const Spectrum pw = single_scattering_weight(k.sigma_s, k.sigma_t, ds.t, ex.t, ds.pdf);
        // RTXCR lights the scattering sample from the back-face exit point.
        const Vec3 q = it.rtxcr_ss_uniform() ? eb.q : ee.q;
        const Vec3 qn = it.rtxcr_ss_uniform() ? eb.ng : ee.ng;
        emit(make_exit(q, qn, ee.ns, rs.weight * pw * inv_s, kSingleScattering));
    }
}

// Transmission: refraction rays into the object (diffuse transmission lobe),
// traced to the far side on the same object; the exit there weighted by
// Beer-Lambert, and single scattering along the way.
template <class Tracer, class Policy, class Emit>
RTSSS_HD void transmission_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh,
                                 const SubsurfaceCoefficients& k, const SubsurfaceBoundary& b, Vec3 wo, Sampler& rng,
                                 const Emit& emit) {
    const IntegratorOptions& opt = it.opt;
    const float inv_t = 1.f / float(opt.transmission_samples);
    for (int i = 0; i < opt.transmission_samples; ++i) {
        const float u0 = rng.next(), u1 = rng.next();
        const RefractionSample rs = sample_refraction_diffuse(sh.ng, wo, u0, u1, b);
        if (!rs.valid) continue;
        const Vec3 o = sh.p;  // from the interface itself (integrator.h, surface_tmin)
        const Hit far = it.trace_same_object(o, rs.dir, 1e30f, sh.object, it.surface_tmin(sh.p, sh.ng, rs.dir));
        if (!far.valid()) continue;
        const ExitVertex eb = exit_at(it.s, far);
        if (dot(eb.ng, rs.dir) <= 0.f) continue;  // not a way out: inconsistent winding
        const float L = far.t;
        if (opt.transmission)
            emit(make_exit(eb.q, eb.ng, eb.ns, rs.weight * beer_lambert(k.sigma_t, L) * inv_t, kTransmission));
        if (opt.single_scattering && opt.scattering_samples > 0)
            single_scattering_exits(it, sh, k, o, rs, L, eb, inv_t, rng, emit);
    }
}

// rtsss at one shading point: the three estimators in turn.
template <class Tracer, class Policy, class Emit>
RTSSS_HD void rtsss_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const SubsurfaceBoundary& b,
                          const SubsurfaceCoefficients& k, const DiffusionProfile& prof, Vec3 wo, Spectrum w_out,
                          Sampler& rng, const Emit& emit) {
    const IntegratorOptions& opt = it.opt;
    if (opt.diffusion && opt.probe_samples > 0) probe_exits(it, sh, prof, wo, w_out, rng, emit);
    if ((opt.transmission || opt.single_scattering) && opt.transmission_samples > 0)
        transmission_exits(it, sh, k, b, wo, rng, emit);
}

}  // namespace rtsss::render
