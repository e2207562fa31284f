// The rtsss estimators of a subsurface material (docs/theory.md §3-§7), as
// the seed describes them: the diffusion profile by probe rays, ray-traced
// transmission through thin parts (the boundary term), and single
// scattering along the refraction ray. Each hands the exit vertices it finds
// to `emit` (subsurface.h) as it finds them.
#pragma once

#include "screen_space.h"

namespace rtsss::render {

// The thin-slab correction at a shading point (ThinSlabAt, screen_space.h): the thickness from one ray
// along the inward normal to the far side of the same object (and the probe disk prof's far-side spreads are
// normalised over: ThinSlabAt::far_weight).
template <class Tracer, class Policy>
RTSSS_HD ThinSlabAt thin_slab_weights(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh,
                                      const SubsurfaceCoefficients& k, const DiffusionProfile& prof,
                                      const ThinSlabTable& table, float entry_mu) {
    ThinSlabAt ts;
    ts.table = &table;
    ts.k = &k;
    ts.entry_mu = entry_mu;
    const Vec3 d = -sh.ng;
    const Hit far = it.trace_same_object(sh.p, d, 1e30f, sh.object, it.surface_tmin(sh.p, sh.ng, d));
    if (!far.valid()) return ts;
    if (dot(triangle_normal(it.s, far.tri), d) <= 0.f) return ts;  // not a way out: inconsistent winding
    ts.thickness = far.t;
    for (int c = 0; c < 3; ++c) {
        const ThinSlabKappa kc = thin_slab_kappa(table, k.albedo[c], k.g, far.t * k.sigma_t[c], entry_mu);
        ts.kR[c] = kc.R;
        ts.kT[c] = kc.T;
    }
    // Where the far side gets less than 1e-3 of what the half-space returns
    // (every part thicker than a few diffusion lengths), its hits are dropped:
    // they would each cost a light sample for nothing visible.
    if (max_component(ts.kT) < 1e-3f) ts.kT = Spectrum(0.f);
    ts.spread = it.opt.thin_slab_spread;
    ts.r_max = prof.r_max;
    return ts;
}

// The detour through the medium between a shading point p and a probe hit q (docs/theory.md §7.4): the
// extra length of the way round every gap of air the chord p -> q crosses. Both ends are moved in along
// their normals by a twentieth of the chord (so that a surface that bends away from the chord by less than
// that is not a gap), at most by `max_inset` (a quarter of the shortest mean free path, so that neither end
// leaves a thin part through its far side), and the object's surfaces between them come from one all-hits
// query, nearest first (at most kMaxGapCrossings of them).
// A gap from P1 (where the chord leaves the medium, normal n1) to P2 (where it comes back in, n2) has its
// bottom m' where a ray from its midpoint along -(n1 + n2) (into the gap, away from its opening) meets the
// medium; the way round it is P1 -> m' -> P2. Without such a bottom (the ray leaves the object) the way round
// is a half circle, (pi/2 - 1) |P2 - P1| longer. 0 when the medium holds the whole chord (a convex part, a
// thin part's far side): one traversal, and one more per gap.
constexpr int kMaxGapCrossings = 8;
constexpr float kGapInset = 0.05f;
template <class Tracer, class Policy>
RTSSS_HD float gap_detour_length(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, Vec3 q, Vec3 nq,
                                 float max_inset) {
    const float eps = fminf(kGapInset * length(q - sh.p), max_inset);
    const Vec3 a = sh.p - eps * sh.ng, ab = (q - eps * nq) - a;
    const float L = length(ab);
    if (!(L > 0.f)) return 0.f;
    const Vec3 u = ab / L;
    Hit c[kMaxGapCrossings];
    const int n = it.tr.intersect_all(a, u, 0.f, L, c, kMaxGapCrossings);
    float t1 = 0.f, t0 = 0.f, extra = 0.f;  // t1: where the current gap began; t0: past the last surface taken
    Vec3 n1(0.f);
    bool inside = true;
    for (int j = 0; j <= n; ++j) {
        const bool ended = j == n;
        if (ended && inside) break;
        if (!ended) {
            if (c[j].t <= t0 || it.s.tri_object[c[j].tri] != sh.object) continue;  // a shared edge; another object
            t0 = past_hit(a, u, c[j].t);
        }
        const float t = ended ? L : c[j].t;
        const Vec3 nn = ended ? nq : triangle_normal(it.s, c[j].tri);
        inside = !inside;
        if (!inside) {  // the chord leaves the medium: a gap begins
            t1 = t;
            n1 = nn;
            continue;
        }
        // The gap [t1, t] ends: round it at its bottom. Walls that face each other square (parallel sides) say
        // nothing of where the gap opens: then the two ends' normals, and failing those the half circle.
        const Vec3 sum = n1 + nn, ends_sum = sh.ng + nq;
        const Vec3 v = length_squared(sum) > 1e-4f        ? -normalize(sum)
                       : length_squared(ends_sum) > 1e-4f ? -normalize(ends_sum)
                                                          : Vec3(0.f);
        const Vec3 P1 = a + t1 * u, P2 = a + t * u, m = a + (0.5f * (t1 + t)) * u;
        const Hit h = length_squared(v) > 0.f ? it.trace_same_object(m, v, 2.f * L, sh.object) : Hit();
        const Vec3 bottom = m + h.t * v;
        extra += h.valid() && dot(triangle_normal(it.s, h.tri), v) < 0.f
                     ? length(bottom - P1) + length(P2 - bottom) - (t - t1)
                     : (0.5f * kPi - 1.f) * (t - t1);
    }
    return extra;
}

// Kept out of line on the GPU, as the far point it replaced was: inlined, a next-event estimate of its own moved
// the compiler's call boundaries in the screen kernels, and screen's real-time frames came out 8-10% slower, the
// head's hybrid 4% (which never runs it) (bench/RESULTS.md, the twenty-first session).
#ifdef __CUDACC__
#define RTSSS_FAR_PROBE_CALL __noinline__
#else
#define RTSSS_FAR_PROBE_CALL
#endif
// `screen`'s answer for a thin part's far side, which the camera cannot see (screen_space.h): one probe ray along
// the inward normal -n from a point of the tangent plane at a distance r from sh.p drawn from a flat far face's
// weights at the part's thickness (ThinSlabAt::sample_far_radius), within the probe ball; each far-facing hit
// of the material below the plane is an exit vertex of ThinSlabAt::far_weight at the draw's density per unit
// area of the surface (the plane's times |n_q . n|), times w_far: the far side's share of a normal-axis probe,
// importance-sampled by the far side's own weights. On a flat, evenly lit far face its weight is the face's
// whole weight in the drawn channel; a rod's far face, narrower than the spread and deeper at its middle, it
// meets where it is (a draw beyond the rod's flank meets nothing).
// The far probe takes the four nearest surfaces on its ray: enough for a part's own near face where the ray starts
// on it or comes back into it beside the shading point, its far face, and a second part's two faces below it (the
// other plate of a steep roof, whose outer face the screen leaves to it: with two, screen read 0.33x trace's red
// on tests/test_screen_space.py's roof, with three 0.76x). Deeper far faces, which trace's probes count at the
// deeper slab's kappa_T, it leaves out: an all-hits query for kMaxProbeHits (8) surfaces along the probe ball's
// chord made screen's 1080p frames 12% (head) and 31% (dragon) slower than the far point it replaced on an H100,
// and two surfaces 10% and 18% (bench/RESULTS.md, the twenty-third session; four is untimed).
constexpr int kFarProbeHits = 4;
template <class Tracer, class Policy, class Emit>
RTSSS_HD RTSSS_FAR_PROBE_CALL void screen_far_probe(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh,
                                                    const ThinSlabAt& ts, const DiffusionProfile& prof,
                                                    Spectrum w_far, Sampler& rng, const Emit& emit) {
    // No ray where the part is thicker along its normal than the probe ball: a flat far face lies outside the ball,
    // and a sphere's or a rod's far-facing half at least thickness / sqrt(2) from the shading point, where trace's
    // probes still find a little of it when the ball reaches that far (at depths of half the thickness or more,
    // each weighted by that slab's kappa_T), as the far point this replaced did not. Three quarters of the head's
    // thin shading points at real-time settings are skipped so (its red is thin at any thickness the ball holds);
    // few of the dragon's or the default scene's.
    if (!(ts.thickness < ts.r_max)) return;
    const float uc = rng.next(), ur = rng.next(), uphi = rng.next();
    const SlabSpread sp = ts.spread ? make_slab_spread(*ts.k, ts.table->extrapolation, ts.thickness, ts.r_max)
                                    : SlabSpread();
    if (ts.spread && !sp.valid) return;
    const float r = ts.sample_far_radius(prof, sp, uc, ur);
    const float pdf = ts.far_probe_pdf(prof, sp, r);
    if (!(r < ts.r_max) || !(pdf > 0.f)) return;
    const Frame fr = Frame::from_normal(sh.ng);
    const float phi = kTwoPi * uphi;
    const Vec3 o = sh.p + r * (cosf(phi) * fr.t + sinf(phi) * fr.b), d = -sh.ng;
    Hit hits[kFarProbeHits];
    const int n = it.tr.intersect_all(o, d, 0.f, sqrtf(ts.r_max * ts.r_max - r * r), hits, kFarProbeHits);
    float t0 = 0.f;
    for (int j = 0; j < n; ++j) {
        const Hit& h = hits[j];
        if (h.t <= t0) continue;  // the same surface again (a shared edge)
        t0 = past_hit(o, d, h.t);
        if (it.s.tri_material[h.tri] != sh.material || !(dot(triangle_normal(it.s, h.tri), sh.ng) < 0.f)) continue;
        const ExitVertex e = exit_at(it.s, h);
        const Spectrum w = ts.far_weight(prof, sh, e.q, pdf * fabsf(dot(e.ng, sh.ng)));
        if (is_black(w)) continue;
        ExitVertex x = make_exit(e.q, e.ng, e.ns, w * w_far, kDiffusion);
        x.far_side = true;
        emit(x);
    }
}

// Where the chord crosses air (a concave part: the cheek and the side of the nose), the light the
// profile carries between the two points must go round through the medium, or leave and come back in
// (an indirect bounce, which the path traces): the pair is weighted by the profile at the chord plus the
// detour (gap_detour_length) over the profile at the chord. 1 where the medium holds the chord.
template <class Tracer, class Policy>
RTSSS_HD Spectrum gap_detour_factor(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh,
                                    const DiffusionProfile& prof, const SubsurfaceCoefficients& k, Vec3 q, Vec3 nq) {
    const float extra = gap_detour_length(it, sh, q, nq, 0.25f / max_component(k.sigma_t));
    if (!(extra > 0.f)) return Spectrum(1.f);
    const float r = fmaxf(length(q - sh.p), profile_radius_floor(prof));
    const Spectrum r0 = eval_profile(prof, r), r1 = eval_profile(prof, r + extra);
    Spectrum f;
    for (int c = 0; c < 3; ++c) f[c] = r0[c] > 0.f ? fminf(r1[c] / r0[c], 1.f) : 0.f;
    return f;
}

// The weight of probe hit e of shading point sh, found by the probe ray pr (direction rd): the probe MIS
// weight, on a screen kernel's camera chord the screen's (screen_space.h); with the thin-slab correction
// times kR on the near side, and on the far side (n_q . n < 0) ThinSlabAt::far_weight at the probe density.
RTSSS_HD inline Spectrum probe_exit_weight(const SceneView& s, const SurfaceHit& sh, const ProbeFrame& f,
                                           const DiffusionProfile& prof, const ProbeRay& pr, Vec3 rd,
                                           const ExitVertex& e, bool on_screen, bool thin_slab, const ThinSlabAt& ts) {
    const bool far_side = dot(e.ng, sh.ng) < 0.f;
    if (on_screen) return screen_exit_weight(s, sh, f, prof, pr, rd, e.q, e.ng, far_side, thin_slab, ts);
    if (!thin_slab) return probe_hit_weight(f, prof, e.q, e.ng);
    return far_side ? ts.far_weight(prof, sh, e.q, pdf_probe_hit(f, prof, e.q, e.ng))
                    : ts.kR * probe_hit_weight(f, prof, e.q, e.ng);
}

// Diffusion profile: probe rays through a disk sample (probe.h), every hit on
// the same material an exit vertex weighted by the BSSRDF and the probe MIS,
// times the view's exit weight: w_out for the near side's hits (and the
// screen's), w_far for the far side's (rtsss_exits: they differ by the near
// side's incidence, near_entry.h).
// With the thin-slab correction, near-side hits are scaled by kR and far-side
// hits weighted by ThinSlabAt::far_weight; without it, far_side_hits says
// whether far-side hits count at all. At a camera-visible point of a Screen kernel (screen: its buffers are
// there) the screen answers the disk samples instead (screen_space.h), accepted ones lit by emit_lit.
template <class Tracer, class Policy, class Emit, class EmitLit>
RTSSS_HD void probe_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const DiffusionProfile& prof,
                          const ThinSlabTable& thin, const SubsurfaceCoefficients& k, float entry_mu, Vec3 wo,
                          Spectrum w_out, Spectrum w_far, Sampler& rng, const Emit& emit, bool screen, PixelSample& out,
                          const EmitLit& emit_lit) {
    const SceneView& s = it.s;
    const IntegratorOptions& opt = it.opt;
    const float inv = 1.f / float(opt.probe_samples);
    const bool on_screen = Policy::screen && screen;
    // The disk the samples are drawn on: the probe kernel's, or the screen kernel's (screen_space.h).
    const ProbeFrame pf = on_screen ? screen_frame(opt.screen_kernel, sh.p, sh.ng, wo, prof)
                                    : make_probe_frame(opt.probe_kernel, sh.p, sh.ng, wo, prof);
    const bool thin_slab = opt.thin_slab && !it.rtxcr_first_hit();
    const bool auto_skip = opt.far_side_hits == FarSide::automatic && (opt.transmission || opt.single_scattering);
    const bool skip_far_side = !thin_slab && (opt.far_side_hits == FarSide::skip || auto_skip);
    const ThinSlabAt ts = thin_slab ? thin_slab_weights(it, sh, k, prof, thin, entry_mu) : ThinSlabAt();
    // A thin part's far side, unseen: hybrid traces it per disk sample, screen with one probe for all of it.
    const bool thin_far = on_screen && thin_slab && !is_black(ts.kT);
    const bool trace_far = thin_far && opt.diffusion_lookup == DiffusionLookup::hybrid;
    const bool far_probe = thin_far && !trace_far;
    if (far_probe) screen_far_probe(it, sh, ts, prof, w_far, rng, emit);
    for (int i = 0; i < opt.probe_samples; ++i) {
        const float u0 = rng.next(), u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
        // RTXCR: the normal axis, or the camera-facing one with probability 1/2, each
        // weighted as if it were the only strategy.
        ProbeFrame f = pf;
        if (it.rtxcr_probe_axis())
            f = make_probe_frame(rng.next() < 0.5f ? ProbeKernel::normal : ProbeKernel::camera_facing, sh.p, sh.ng,
                                 wo, prof);
        const ProbeRay pr = sample_probe(f, prof, u0, u1, u2, u3);
        Vec3 ro = pr.origin, rd = pr.dir;
        float rt = pr.t_max;
        bool far_only = false;
        if (on_screen && !(screen_sample(it, sh, f, prof, pr, thin_slab, skip_far_side, trace_far, far_probe, ts,
                                         w_out * inv, out, emit_lit, far_only) &&  // answered, or its ray traced
                           camera_chord(s, sh.p, f.r_max, pr.disk_point, ro, rd, rt)))
            continue;
        // All surfaces along the chord in one query, nearest first.
        Hit hits[kMaxProbeHits];
        const int n_hits = it.tr.intersect_all(ro, rd, 0.f, rt, hits, it.rtxcr_first_hit() ? 1 : kMaxProbeHits);
        // First the hits that count (a bit each), then those in order: each lane of a GPU warp then takes its
        // k-th hit that counts with the others' k-th, and the chord queries and light samples of the hits run
        // side by side instead of one surface index at a time (the same exits, the same order).
        static_assert(kMaxProbeHits <= 32, "the hits that count are a 32-bit mask");
        unsigned counted = 0u;
        float t0 = 0.f;
        for (int j = 0; j < n_hits; ++j) {
            const Hit& h = hits[j];
            if (h.t <= t0) continue;  // the same surface again (a shared edge)
            t0 = past_hit(ro, rd, h.t);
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
            const bool far_side = dot(triangle_normal(s, h.tri), sh.ng) < 0.f;  // (exit_at's ng, without the rest)
            if ((skip_far_side && far_side) || (far_only && !far_side)) continue;
            if (thin_slab && far_side && is_black(ts.kT)) continue;  // (its weight is 0)
            counted |= 1u << j;
        }
        for (; counted != 0u; counted &= counted - 1u) {
            const ExitVertex e = exit_at(s, hits[lowest_bit(counted)]);
            Spectrum pw = probe_exit_weight(s, sh, f, prof, pr, rd, e, on_screen, thin_slab, ts);
            if (is_black(pw)) continue;
            if (it.opt.gap_detour && !on_screen) pw *= gap_detour_factor(it, sh, prof, k, e.q, e.ng);
            if (is_black(pw)) continue;
            const bool far_exit = thin_slab && dot(e.ng, sh.ng) < 0.f;
            ExitVertex x = make_exit(e.q, e.ng, e.ns, pw * (far_exit ? w_far : w_out) * inv, kDiffusion);
            x.fixed_light = it.rtxcr_center_light();
            x.far_side = far_exit;
            emit(x);
        }
    }
}

// RTSSS_SSS_NOINLINE (a build variant: RTSSS_CUDA_FLAGS=-DRTSSS_SSS_NOINLINE, bench/device_variants.sh's VARIANTS)
// keeps single scattering and transmission out of line on the GPU, to time where the compiler's inlining of them
// puts the traced kernels' code: 29744df (the roulette) made the traced frames 10-43% slower with the same queries,
// stack and spills (bench/RESULTS.md, the twenty-third session). Off by default: the kernels as they are.
#if defined(__CUDACC__) && defined(RTSSS_SSS_NOINLINE)
#define RTSSS_SSS_CALL __noinline__
#else
#define RTSSS_SSS_CALL
#endif

// Single scattering along one refraction ray o + t dir that leaves the
// object at distance L, through exit point eb: N distance samples, an HG
// direction each, traced to the boundary.
template <class Tracer, class Policy, class Emit>
RTSSS_HD RTSSS_SSS_CALL void single_scattering_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh,
                                                     const SubsurfaceCoefficients& k, Vec3 o,
                                                     const RefractionSample& rs, float L, const ExitVertex& eb,
                                                     float inv_t, const Material* rough, Sampler& rng,
                                                     const Emit& emit) {
    const int N = it.opt.scattering_samples;
    const float inv_s = inv_t / float(N);
    // Russian roulette (docs/theory.md §7.5) below tau times a sample's weight at the entry (t = 0, h = 0: about
    // twice the albedo on a thick part, sigma_s L on a thin one). (RTXCR's study keeps its own estimator.)
    const float tau = Policy::study || !(it.opt.sss_roulette > 0.f)
                          ? 0.f
                          : it.opt.sss_roulette *
                                max_component(single_scattering_weight(
                                    k.sigma_s, k.sigma_t, 0.f, 0.f,
                                    pdf_distance_two_sided(k.sigma_t, L, Spectrum(1.f), 0.f)));
    for (int j = 0; j < N; ++j) {
        const float uc = rng.next(), us = rng.next(), ud = rng.next(), ua = rng.next(), ub = rng.next();
        const float ur = tau > 0.f ? rng.next() : 0.f;
        DistanceSample ds = sample_distance_two_sided(k.sigma_t, L, Spectrum(1.f), uc, us, ud);
        if (it.rtxcr_ss_uniform()) {
            // RTXCR: step j + 1 of N + 1 along the ray, weight L / (N + 1), the sum
            // divided by N (inv_s below): an effective pdf of N (N + 1) / L / N.
            ds.t = float(j + 1) * L / float(N + 1);
            ds.pdf = float(N + 1) / L;
        }
        const Vec3 x = o + ds.t * rs.dir;
        const Vec3 dir_s = normalize(sample_hg(rs.dir, k.g, ua, ub));
        // The roulette (single_scattering.h, roulette_reach): the ray is traced only as far as the sample's weight
        // stays above ur * tau, and not at all where it starts below (a distance drawn from a thick part's far end).
        float reach = 1e30f;
        if (tau > 0.f) {
            reach = roulette_reach(single_scattering_weight(k.sigma_s, k.sigma_t, ds.t, 0.f, ds.pdf), k.sigma_t,
                                   ur * tau);
            if (!(reach > 0.f)) continue;
            reach = fminf(reach, 1e30f);
        }
        const Hit ex = it.trace_same_object(x, dir_s, reach, sh.object);
        if (!ex.valid()) continue;
        const ExitVertex ee = exit_at(it.s, ex);
        if (dot(ee.ng, dir_s) <= 0.f) continue;
        Spectrum pw = single_scattering_weight(k.sigma_s, k.sigma_t, ds.t, ex.t, ds.pdf);
        pw *= roulette_boost(max_component(pw), tau);
        // RTXCR lights the scattering sample from the back-face exit point.
        const Vec3 q = it.rtxcr_ss_uniform() ? eb.q : ee.q;
        const Vec3 qn = it.rtxcr_ss_uniform() ? eb.ng : ee.ng;
        Spectrum T = rs.weight * pw * inv_s;
        if (rough) {  // the dielectric: out through its rough interface, seen from inside along dir_s
            Vec3 d = dir_s;
            rough_boundary(*rough, ee, T, d, rng, emit, kSingleScattering);
        } else {
            emit(make_exit(q, qn, ee.ns, T, kSingleScattering));
        }
    }
}

// Russian roulette on the unscattered light's exit of transmittance w (its light sample, and behind the
// dielectric its internal reflections): it lives with probability min(1, max_c w_c / tau). Returns 0 where it
// dies, else what it is weighted by (roulette_boost). One draw whenever tau > 0 (none at 0), so that the random
// streams of the CPU and the GPU do not part where their exp rounds w to either side of tau.
RTSSS_HD inline float roulette_keep(Spectrum w, float tau, Sampler& rng) {
    if (!(tau > 0.f)) return 1.f;
    const float u = rng.next();
    const float m = max_component(w);
    return !(m < tau) || u * tau < m ? roulette_boost(m, tau) : 0.f;
}

// Whether rtsss's transmission ray refracts the view through the interface's
// microfacets (the dielectric interface, kernel ProductionRough) rather than
// entering by the seed's cosine lobe (the diffuse one, and RTXCR's study).
RTSSS_HD inline bool refracts_view(const SubsurfaceBoundary& b, bool rough_kernel) { return b.fresnel && rough_kernel; }

// The cosine to the inward normal of the view refracted by the smooth
// interface (Snell): the entry of the dielectric interface's estimators.
RTSSS_HD inline float refracted_view_cosine(const SubsurfaceBoundary& b, Vec3 ng, Vec3 wo) {
    const float mu_o = clampf(dot(ng, wo), 0.f, 1.f);
    return safe_sqrt(1.f - (1.f - mu_o * mu_o) / (b.eta * b.eta));
}

// With the view refracted, single scattering enters at the refracted view's
// cosine mu_t and leaves through the rough interface (total internal
// reflection keeps part of it in), so it returns alpha T_F(mu_t)
// (Material::ss_incidence) instead of the diffuse entry's s alpha T(1), which
// the subtracted profile was normalised to leave out (subtracted_profile_scale).
// This rescales the profile per channel to A - alpha T_F(mu_t), so that the two
// still sum to A (docs/theory.md §7.1), times h, the view's near-side incidence
// factor for the multiply scattered light (near_entry.h; 1 without it); h
// without the subtraction.
RTSSS_HD inline Spectrum view_profile_scale(const Material& m, const DiffusionProfile& prof, float mu_t,
                                           Spectrum h = Spectrum(1.f)) {
    if (!prof.subtract_single_scattering) return h;
    const float t_view = m.ss_at_incidence(mu_t);
    const float t_diffuse = prof.single_scattering_scale * m.ss_normal;
    Spectrum f(1.f);
    for (int c = 0; c < 3; ++c) {
        const float have = prof.A[c] - t_diffuse * prof.albedo[c];
        if (have > 1e-6f) f[c] = h[c] * fmaxf(prof.A[c] - t_view * prof.albedo[c], 0.f) / have;
    }
    return f;
}

// The unscattered light behind the dielectric interface, from the first
// boundary point e it meets travelling along d with throughput T: lit through
// the rough interface there and, where the interface reflects it back in,
// followed (Beer-Lambert) to the next boundary point, up to three internal
// reflections; on a 0.5 mfp slab the first of them is a tenth of what the slab
// reflects (docs/theory.md §6).
template <class Tracer, class Policy, class Emit>
RTSSS_HD void unscattered_rough_exit(const Integrator<Tracer, Policy>& it, int object, const Material& m,
                                     const SubsurfaceCoefficients& k, ExitVertex e, Vec3 d, Spectrum T, Sampler& rng,
                                     const Emit& emit) {
    for (int bounce = 0; bounce < 4; ++bounce) {
        if (!rough_boundary(m, e, T, d, rng, emit, kTransmission) || bounce == 3) return;
        const Hit h = it.trace_same_object(e.q, d, 1e30f, object, it.surface_tmin(e.q, e.ng, d));
        if (!h.valid()) return;
        e = exit_at(it.s, h);
        if (dot(e.ng, d) <= 0.f) return;
        T = T * beer_lambert(k.sigma_t, h.t);
    }
}

// Transmission: refraction rays into the object, traced to the far side on
// the same object; the exit there weighted by Beer-Lambert, and single
// scattering along the way (docs/theory.md §6-§7). The diffuse interface
// refracts into the seed's cosine lobe and lights the exit through it. The
// dielectric one refracts through its GGX microfacets (rough_entry), as the
// physical interface does, and lights the unscattered light's exit through
// the same rough interface seen from inside (rough_boundary; the share it
// reflects back in is dropped); the profile's single-scattering subtraction
// follows the view's entry cosine (view_profile_scale). RTXCR's study keeps the
// cosine lobe (it has no ior).
template <class Tracer, class Policy, class Emit>
RTSSS_HD RTSSS_SSS_CALL void transmission_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh,
                                                const Material& m, const SubsurfaceCoefficients& k,
                                                const SubsurfaceBoundary& b, Vec3 wo, Sampler& rng,
                                                const Emit& emit) {
    const IntegratorOptions& opt = it.opt;
    const float inv_t = 1.f / float(opt.transmission_samples);
    const bool rough = refracts_view(b, Policy::rough && !Policy::walk);
    for (int i = 0; i < opt.transmission_samples; ++i) {
        RefractionSample rs;
        if (rough) {
            rs = rough_entry(sh, m, wo, rng);
        } else {
            const float u0 = rng.next(), u1 = rng.next();
            rs = sample_refraction_diffuse(sh.ng, wo, u0, u1, b);
        }
        if (!rs.valid) continue;
        const Vec3 o = sh.p;  // from the interface itself (integrator.h, surface_tmin)
        const Hit far = it.trace_same_object(o, rs.dir, 1e30f, sh.object, it.surface_tmin(sh.p, sh.ng, rs.dir));
        if (!far.valid()) continue;
        ExitVertex eb = exit_at(it.s, far);
        if (dot(eb.ng, rs.dir) <= 0.f) continue;  // not a way out: inconsistent winding
        const float L = far.t;
        const float tau_t = Policy::study ? 0.f : opt.sss_roulette;  // (the study keeps its estimator)
        const Spectrum tr = beer_lambert(k.sigma_t, L);
        const float keep = opt.transmission ? roulette_keep(tr, tau_t, rng) : 0.f;
        if (keep > 0.f) {
            Spectrum T = rs.weight * tr * inv_t;
            T *= keep;
            if (rough) {
                unscattered_rough_exit(it, sh.object, m, k, eb, rs.dir, T, rng, emit);
            } else {
                emit(make_exit(eb.q, eb.ng, eb.ns, T, kTransmission));
            }
        }
        if (opt.single_scattering && opt.scattering_samples > 0)
            single_scattering_exits(it, sh, k, o, rs, L, eb, inv_t, rough ? &m : nullptr, rng, emit);
    }
}

// rtsss at one shading point: the three estimators in turn (the profile's from the screen where `screen`).
template <class Tracer, class Policy, class Emit, class EmitLit>
RTSSS_HD void rtsss_exits(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const SubsurfaceBoundary& b,
                          const SubsurfaceCoefficients& k, const DiffusionProfile& prof, const Material& m,
                          Vec3 wo, Spectrum w_out, Sampler& rng, const Emit& emit, bool screen, PixelSample& out,
                          const EmitLit& emit_lit) {
    const IntegratorOptions& opt = it.opt;
    if (opt.diffusion && opt.probe_samples > 0) {
        const bool view = refracts_view(b, Policy::rough && !Policy::walk);
        const float mu_t = view ? refracted_view_cosine(b, sh.ng, wo) : 0.f;
        const Spectrum wv = view ? w_out * view_profile_scale(m, prof, mu_t) : w_out;
        // The view's exit of the near side's light takes the near side's incidence (near_entry.h) on the
        // profile's part; single scattering keeps its exact angular share. The far side's light reaches the
        // view from deep inside, as no half-space's reflection does, and keeps wv (with h, the exact slabs'
        // transmission at 1-5 mfp came out 1-4% darker).
        const Spectrum h = near_entry_factor(m.near_entry, dot(sh.ng, wo));
        const Spectrum wn = view && m.near_entry.mean > 0.f ? w_out * view_profile_scale(m, prof, mu_t, h) : wv;
        probe_exits(it, sh, prof, m.thin_slab, k, mu_t, wo, wn, wv, rng, emit, screen, out, emit_lit);
    }
    if ((opt.transmission || opt.single_scattering) && opt.transmission_samples > 0)
        transmission_exits(it, sh, m, k, b, wo, rng, emit);
}

}  // namespace rtsss::render
