// The path loop of the three integrators (see integrator.h for the model).
#pragma once

#include "integrator.h"

namespace rtsss::render {

constexpr int kMaxProbeHits = 16;

struct ExitVertex {
    Vec3 q, ng, ns;  // point, outward geometric and shading normals
    Spectrum weight;
    int component;
    bool straight = false;  // index-matched boundary: light leaves along `dir`
    Vec3 dir;
    bool fixed_light = false;  // rtxcr_center_light: lit by the centre point's light sample
};

// A light sample taken once at the shading point (rtxcr_center_light).
struct CenterLight {
    Vec3 wi;
    Spectrum Li_over_pdf;  // shadowed from the centre, zero if occluded
    bool valid = false;
};

template <class Tracer>
struct Integrator {
    const SceneView& s;
    const Tracer& tr;
    const IntegratorOptions& opt;

    // ------------------------------------------------------------ helpers
    RTSSS_HD SubsurfaceBoundary boundary(const Material& m) const {
        return (opt.boundary == BoundaryModel::dielectric && !opt.rtxcr_no_fresnel)
                   ? SubsurfaceBoundary::dielectric(m.ior)
                   : SubsurfaceBoundary::diffuse();
    }

    // One light sample from p, shadowed, without MIS (rtxcr_center_light).
    RTSSS_HD CenterLight center_light(Vec3 p, Vec3 ng, Sampler& rng) const {
        CenterLight c;
        const float ul = rng.next(), u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
        if (s.light_count == 0) return c;
        const int li = imin(int(ul * float(s.light_count)), s.light_count - 1);
        const LightSample ls = sample_light(s, s.lights[li], p, u1, u2, u3);
        if (!ls.valid) return c;
        const Vec3 o = offset(p, dot(ls.wi, ng) >= 0.f ? ng : -ng);
        const float tmax = ls.dist >= 1e29f ? 1e30f : ls.dist * (1.f - 1e-4f) - ray_epsilon(p);
        c.wi = ls.wi;
        c.Li_over_pdf = shadowed(o, ls.wi, tmax, li) ? Spectrum(0.f) : ls.Li * (float(s.light_count) / ls.pdf);
        c.valid = true;
        return c;
    }

    RTSSS_HD Vec3 offset(Vec3 p, Vec3 n) const { return p + n * ray_epsilon(p); }

    // Shadow test: the scene's triangles (the tracer), and the analytic sphere
    // lights other than `except` (they are not in the BVH, but block light
    // from behind them as camera and bounce rays see them do).
    RTSSS_HD bool shadowed(Vec3 o, Vec3 d, float tmax, int except) const {
        for (int i = 0; i < s.light_count; ++i) {
            const Light& L = s.lights[i];
            if (i != except && L.type == LightType::sphere && intersect_sphere(L.position, L.radius, o, d, 0.f, tmax) > 0.f)
                return true;
        }
        return tr.occluded(o, d, 0.f, tmax);
    }

    // First hit on object `object` along the ray, skipping other objects.
    RTSSS_HD Hit trace_same_object(Vec3 o, Vec3 d, float tmax, int object) const {
        float t0 = 0.f;
        for (int i = 0; i < kMaxProbeHits; ++i) {
            Hit h = tr.intersect(o, d, t0, tmax);
            if (!h.valid() || s.tri_object[h.tri] == object) return h;
            t0 = past_hit(o, d, h.t);
        }
        return Hit();
    }

    // Light pdf (with selection) of a direction that hit an emitter, for MIS.
    RTSSS_HD float light_select_pdf() const { return s.light_count > 0 ? 1.f / float(s.light_count) : 0.f; }

    // Next-event estimation for a lobe given by eval(wi) -> BsdfEval, at
    // point p with geometric normal ng (the side light may come from is
    // decided by eval). Returns the MIS-weighted estimate of the direct light.
    // With use_mis false (the last vertex of a path, whose continuation is
    // never traced) the light sample carries the full weight.
    template <class Eval>
    RTSSS_HD Spectrum next_event(Vec3 p, Vec3 ng, const Eval& eval, Sampler& rng, bool use_mis = true) const {
        if (s.light_count == 0) return Spectrum(0.f);
        const float ul = rng.next(), u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
        const int li = imin(int(ul * float(s.light_count)), s.light_count - 1);
        const Light& L = s.lights[li];
        const LightSample ls = sample_light(s, L, p, u1, u2, u3);
        if (!ls.valid || is_black(ls.Li)) return Spectrum(0.f);
        const BsdfEval be = eval(ls.wi);
        if (is_black(be.f_cos)) return Spectrum(0.f);
        const Vec3 o = offset(p, dot(ls.wi, ng) >= 0.f ? ng : -ng);
        const float tmax = ls.dist >= 1e29f ? 1e30f : ls.dist * (1.f - 1e-4f) - ray_epsilon(p);
        if (shadowed(o, ls.wi, tmax, li)) return Spectrum(0.f);
        const float psel = light_select_pdf();
        if (ls.delta) return be.f_cos * ls.Li / psel;
        const float lp = ls.pdf * psel;
        const float w = use_mis ? power_heuristic(1.f, lp, 1.f, be.pdf) : 1.f;
        return be.f_cos * ls.Li * (w / lp);
    }

    // Cosine lobe of an exit vertex: light arriving from outside at q.
    RTSSS_HD Spectrum exit_vertex_light(const ExitVertex& e, const SubsurfaceBoundary& b, Sampler& rng,
                                        bool use_mis, const CenterLight& cl) const {
        if (e.straight) return Spectrum(0.f);  // index-matched exit: a delta lobe, found by the continuation
        if (e.fixed_light) {
            const float c = dot(e.ns, cl.wi);
            if (!cl.valid || c <= 0.f) return Spectrum(0.f);
            return e.weight * cl.Li_over_pdf * (c * b.entry_lobe(c));
        }
        auto eval = [&](Vec3 wi) {
            BsdfEval be;
            const float c = dot(e.ns, wi);
            if (c <= 0.f || dot(e.ng, wi) <= 0.f) { be.f_cos = Spectrum(0.f); be.pdf = 0.f; return be; }
            be.f_cos = Spectrum(c * b.entry_lobe(c));
            be.pdf = c * kInvPi;
            return be;
        };
        return e.weight * next_event(e.q, e.ng, eval, rng, use_mis);
    }

    // ------------------------------------------------------------ subsurface estimators
    RTSSS_HD static ExitVertex make_exit(Vec3 q, Vec3 ng, Vec3 ns, Spectrum w, int comp) {
        ExitVertex e;
        e.q = q; e.ng = ng; e.ns = ns; e.weight = w; e.component = comp;
        return e;
    }

    RTSSS_HD ExitVertex exit_at(const Hit& h) const {
        const SurfaceHit sh = make_surface(s, h);
        ExitVertex e;
        e.q = sh.p; e.ng = sh.ng; e.ns = sh.ns;
        return e;
    }

    // rtsss: diffusion profile, transmission, single scattering.
    // Each estimator hands every exit vertex to `emit` as it is found, so no
    // list of them is kept (a few registers instead of an array on the GPU).
    template <class Emit>
    RTSSS_HD void rtsss_exits(const SurfaceHit& sh, const Material& m, const SubsurfaceCoefficients& k,
                              const DiffusionProfile& prof, Vec3 wo, Spectrum w_out, Sampler& rng,
                              const Emit& emit) const {
        const SubsurfaceBoundary b = boundary(m);
        if (opt.diffusion && opt.profile_samples > 0) {
            const float inv = 1.f / float(opt.profile_samples);
            const ProbeFrame pf = make_probe_frame(opt.probe_kernel, sh.p, sh.ng, wo, prof);
            const bool skip_far_side =
                opt.far_side_hits == IntegratorOptions::FarSide::skip ||
                (opt.far_side_hits == IntegratorOptions::FarSide::automatic &&
                 (opt.transmission || opt.single_scattering));
            for (int i = 0; i < opt.profile_samples; ++i) {
                const float u0 = rng.next(), u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
                // RTXCR: the normal axis, or the camera-facing one with probability 1/2, each
                // weighted as if it were the only strategy.
                ProbeFrame f = pf;
                if (opt.rtxcr_probe_axis)
                    f = make_probe_frame(rng.next() < 0.5f ? ProbeKernel::normal : ProbeKernel::camera_facing, sh.p,
                                         sh.ng, wo, prof);
                const ProbeRay pr = sample_probe(f, prof, u0, u1, u2, u3);
                // All surfaces along the probe chord in one query, nearest first.
                Hit hits[kMaxProbeHits];
                const int n_hits = tr.intersect_all(pr.origin, pr.dir, 0.f, pr.t_max, hits,
                                                    opt.rtxcr_first_hit ? 1 : kMaxProbeHits);
                float t0 = 0.f;
                for (int j = 0; j < n_hits; ++j) {
                    const Hit& h = hits[j];
                    if (h.t <= t0) continue;  // the same surface again (a shared edge)
                    t0 = past_hit(pr.origin, pr.dir, h.t);
                    if (opt.rtxcr_first_hit) {  // first hit only, rejected on another mesh part
                        if (s.tri_object[h.tri] == sh.object && s.tri_material[h.tri] == sh.material) {
                            const ExitVertex e = exit_at(h);
                            ExitVertex x = make_exit(e.q, e.ng, e.ns, probe_hit_weight(f, prof, e.q, e.ng) * w_out * inv,
                                                     kDiffusion);
                            x.fixed_light = opt.rtxcr_center_light;
                            emit(x);
                        }
                        break;
                    }
                    if (s.tri_material[h.tri] != sh.material) continue;  // any surface of the same material
                    const ExitVertex e = exit_at(h);
                    if (skip_far_side && dot(e.ng, sh.ng) < 0.f) continue;
                    ExitVertex x = make_exit(e.q, e.ng, e.ns, probe_hit_weight(f, prof, e.q, e.ng) * w_out * inv,
                                             kDiffusion);
                    x.fixed_light = opt.rtxcr_center_light;
                    emit(x);
                }
            }
        }
        if ((opt.transmission || opt.single_scattering) && opt.transmission_samples > 0) {
            const float inv_t = 1.f / float(opt.transmission_samples);
            for (int i = 0; i < opt.transmission_samples; ++i) {
                const float u0 = rng.next(), u1 = rng.next();
                const RefractionSample rs = sample_refraction_diffuse(sh.ng, wo, u0, u1, b);
                if (!rs.valid) continue;
                const Vec3 o = offset(sh.p, -sh.ng);
                const Hit far = trace_same_object(o, rs.dir, 1e30f, sh.object);
                if (!far.valid()) continue;
                const ExitVertex eb = exit_at(far);
                if (dot(eb.ng, rs.dir) <= 0.f) continue;  // not a way out: inconsistent winding
                const float L = far.t;
                if (opt.transmission)
                    emit(make_exit(eb.q, eb.ng, eb.ns, rs.weight * beer_lambert(k.sigma_t, L) * inv_t, kTransmission));
                if (opt.single_scattering && opt.scattering_samples > 0) {
                    const int N = opt.scattering_samples;
                    const float inv_s = inv_t / float(N);
                    for (int j = 0; j < N; ++j) {
                        const float uc = rng.next(), us = rng.next(), ud = rng.next(), ua = rng.next(), ub = rng.next();
                        DistanceSample ds = sample_distance_two_sided(k.sigma_t, L, Spectrum(1.f), uc, us, ud);
                        if (opt.rtxcr_ss_uniform) {
                            // RTXCR: step j + 1 of N + 1 along the ray, weight L / (N + 1), the sum
                            // divided by N (inv_s below): an effective pdf of N (N + 1) / L / N.
                            ds.t = float(j + 1) * L / float(N + 1);
                            ds.pdf = float(N + 1) / L;
                        }
                        const Vec3 x = o + ds.t * rs.dir;
                        const Vec3 dir_s = normalize(hg_sample(rs.dir, k.g, ua, ub));
                        const Hit ex = trace_same_object(x, dir_s, 1e30f, sh.object);
                        if (!ex.valid()) continue;
                        const ExitVertex ee = exit_at(ex);
                        if (dot(ee.ng, dir_s) <= 0.f) continue;
                        const Spectrum pw = single_scattering_weight(k.sigma_s, k.sigma_t, ds.t, ex.t, ds.pdf);
                        // RTXCR lights the scattering sample from the back-face exit point.
                        const Vec3 q = opt.rtxcr_ss_uniform ? eb.q : ee.q;
                        const Vec3 qn = opt.rtxcr_ss_uniform ? eb.ng : ee.ng;
                        emit(make_exit(q, qn, ee.ns, rs.weight * pw * inv_s, kSingleScattering));
                    }
                }
            }
        }
    }

    // randomwalk: one volumetric path inside the object, analog in
    // direction, spectral MIS in distance, ending where it leaves.
    template <class Emit>
    RTSSS_HD void randomwalk_exit(const SurfaceHit& sh, const Material& m, const SubsurfaceCoefficients& k, Vec3 wo,
                                  Sampler& rng, const Emit& emit) const {
        const SubsurfaceBoundary b = boundary(m);
        const bool matched = opt.boundary == BoundaryModel::index_matched;
        const bool smooth = opt.boundary == BoundaryModel::smooth_dielectric;
        RefractionSample rs = sample_refraction_diffuse(sh.ng, wo, rng.next(), rng.next(), b);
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
                return;
            }
            rs.valid = refract(wo, sh.ng, m.ior, rs.dir);
            rs.weight = Spectrum(1.f);
        }
        if (!rs.valid) return;
        Spectrum T = rs.weight;
        Vec3 x = offset(sh.p, -sh.ng), d = rs.dir;
        for (int scatter = 0; scatter <= opt.max_scatter; ++scatter) {
            const Hit h = trace_same_object(x, d, 1e30f, sh.object);
            if (!h.valid()) return;  // leaked out of a non-closed mesh
            const float L = h.t;
            // Channel by throughput; untruncated free flight; one-sample MIS.
            const Spectrum P = discrete3_probabilities(T);
            float uc = rng.next(), prob;
            const int c = sample_discrete3(T, uc, prob);
            const float t = sample_exponential(rng.next(), k.sigma_t[c]);
            if (t < L) {
                const Spectrum tr_t = beer_lambert(k.sigma_t, t);
                const float pdf = dot(P, k.sigma_t * tr_t);
                T = T * k.sigma_s * tr_t / pdf;
                x = x + t * d;
                d = normalize(hg_sample(d, k.g, rng.next(), rng.next()));
            } else {
                const Spectrum tr_L = beer_lambert(k.sigma_t, L);
                T = T * tr_L / dot(P, tr_L);
                const ExitVertex e = exit_at(h);
                const float cos_in = dot(e.ng, d);
                if (cos_in <= 0.f) return;
                if ((b.fresnel || smooth) && rng.next() < fresnel_dielectric(-cos_in, m.ior)) {
                    d = normalize(d - 2.f * cos_in * e.ng);  // internal reflection (total beyond the critical angle)
                    x = offset(e.q, -e.ng);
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

    // ------------------------------------------------------------ the path loop
    RTSSS_HD PixelSample trace(Vec3 o, Vec3 d, Sampler& rng) const {
        PixelSample out;
        Spectrum beta(1.f);
        float prev_pdf = 0.f;
        bool prev_delta = true;  // camera ray: emitters seen directly count fully
        Vec3 prev_p = o;
        int comp = kNone;        // component of the subsurface response this path belongs to
        auto add = [&](Spectrum L, int c) {
            if (!is_finite(L)) return;
            out.color += L;
            if (c != kNone) out.component[c] += L;
        };
        for (int depth = 0;; ++depth) {
            const Hit h = tr.intersect(o, d, 0.f, 1e30f);
            // Sphere lights are analytic: are they closer than the surface?
            float t_light = h.valid() ? h.t : 1e30f;
            int sphere = -1;
            for (int i = 0; i < s.light_count; ++i) {
                const Light& L = s.lights[i];
                if (L.type != LightType::sphere) continue;
                const float t = intersect_sphere(L.position, L.radius, o, d, 0.f, t_light);
                if (t > 0.f) { t_light = t; sphere = i; }
            }
            if (sphere >= 0) {
                const Light& L = s.lights[sphere];
                const float w = prev_delta ? 1.f
                                           : power_heuristic(1.f, prev_pdf, 1.f,
                                                             sphere_light_pdf(L, prev_p) * light_select_pdf());
                add(beta * L.color * w, comp);
                if (depth == 0) out.emission += L.color;
                break;
            }
            if (!h.valid()) {
                // Every environment light (constant, envmap) adds its radiance, each
                // MIS-weighted against its own light-sampling strategy.
                for (int i = 0; i < s.light_count; ++i) {
                    const Light& L = s.lights[i];
                    if (L.type != LightType::constant && L.type != LightType::envmap) continue;
                    const Spectrum Le = eval_environment(L, d);
                    const float w = prev_delta ? 1.f
                                               : power_heuristic(1.f, prev_pdf, 1.f,
                                                                 environment_pdf(L, d) * light_select_pdf());
                    add(beta * Le * w, comp);
                    if (depth == 0) out.emission += Le;
                }
                break;
            }
            const SurfaceHit sh = make_surface(s, h);
            const int light_id = s.tri_light[sh.tri];
            if (light_id >= 0) {  // emitters are black: add their radiance and stop
                if (dot(sh.ng, d) < 0.f || s.lights[light_id].two_sided) {
                    const Spectrum Le(s.tri_emission[3 * sh.tri], s.tri_emission[3 * sh.tri + 1],
                                      s.tri_emission[3 * sh.tri + 2]);
                    const float w = prev_delta ? 1.f
                                               : power_heuristic(1.f, prev_pdf, 1.f,
                                                                 mesh_light_pdf(s.lights[light_id], prev_p, sh.p, sh.ng) *
                                                                     light_select_pdf());
                    add(beta * Le * w, comp);
                    if (depth == 0) out.emission += Le;
                }
                break;
            }
            const Material& m = s.materials[sh.material];
            const Vec3 wo = -d;
            // Two-sided shading: work on the side the ray arrived from.
            const bool front = dot(sh.ng, wo) >= 0.f;
            const Vec3 ng = front ? sh.ng : -sh.ng;
            Vec3 ns = front ? sh.ns : -sh.ns;
            if (dot(ns, wo) <= 0.f) ns = ng;  // shading normal facing away: fall back
            const Frame fr = Frame::from_normal(ns);
            const Vec3 wol = fr.to_local(wo);
            const Spectrum color = base_color(m, sh);
            if (depth == 0) {
                out.albedo = color;
                out.normal = sh.ns;
                out.depth = h.t;
            }

            // Which surface model applies here.
            const bool subsurface = m.type == MaterialType::subsurface;
            const bool sss_here = subsurface && opt.type != IntegratorType::path && front &&
                                  (depth == 0 || opt.sss_indirect) &&
                                  (opt.type == IntegratorType::randomwalk ||
                                   opt.diffusion || opt.transmission || opt.single_scattering);
            // A smooth dielectric boundary reflects by itself: no separate specular layer.
            const bool smooth_boundary = opt.type == IntegratorType::randomwalk &&
                                         opt.boundary == BoundaryModel::smooth_dielectric && sss_here;
            const bool has_spec = (subsurface && opt.specular && !smooth_boundary) || m.type == MaterialType::plastic ||
                                  m.type == MaterialType::conductor;
            const bool has_diffuse = m.type == MaterialType::diffuse || m.type == MaterialType::plastic ||
                                     (subsurface && !sss_here);
            const GGX ggx(roughness_to_alpha(m.roughness));
            const float F_o = fresnel_dielectric(wol.z, m.ior);
            // Diffuse part of plastic is Fresnel-weighted; of the "no SSS" subsurface fallback, not.
            const float diffuse_scale = m.type == MaterialType::plastic ? (1.f - F_o) : 1.f;
            const float p_spec = has_spec ? (has_diffuse ? clampf(F_o * 2.f + 0.1f, 0.1f, 0.9f) : 1.f) : 0.f;

            auto eval_surface = [&](Vec3 wi) {
                BsdfEval be;
                be.f_cos = Spectrum(0.f);
                be.pdf = 0.f;
                const Vec3 wil = fr.to_local(wi);
                if (wil.z <= 0.f || dot(wi, ng) <= 0.f) return be;
                if (has_spec) {
                    const Spectrum fs = m.type == MaterialType::conductor ? ggx_conductor_eval(ggx, color, wol, wil)
                                                                          : Spectrum(ggx_reflection_eval(ggx, m.ior, wol, wil));
                    be.f_cos += fs * wil.z;
                    be.pdf += p_spec * ggx_reflection_pdf(ggx, wol, wil);
                }
                if (has_diffuse) {
                    const float fd = m.type == MaterialType::plastic ? (1.f - fresnel_dielectric(wil.z, m.ior)) : 1.f;
                    be.f_cos += color * (diffuse_scale * fd * kInvPi * wil.z);
                    be.pdf += (1.f - p_spec) * wil.z * kInvPi;
                }
                return be;
            };

            // Direct light at the surface (specular layer and/or diffuse lobe).
            const bool last = depth >= opt.max_depth;
            if (has_spec || has_diffuse) {
                const Spectrum Ld = beta * next_event(sh.p, ng, eval_surface, rng, !last);
                add(Ld, depth == 0 && subsurface ? kSpecular : comp);
            }

            // Subsurface exit vertices.
            // Exit vertices: lit as they come, and one kept for the continuation by
            // weighted reservoir sampling (probability proportional to its weight).
            ExitVertex chosen;
            float m_sum = 0.f;
            int n_exit = 0;
            SubsurfaceBoundary sb = SubsurfaceBoundary::diffuse();
            if (sss_here) {
                sb = boundary(m);
                SubsurfaceCoefficients k = m.coeffs;
                DiffusionProfile prof = opt.single_scattering ? m.profile : m.profile_full;
                if (m.texture.valid() && sh.has_uv) {  // per-point coefficients from the texture
                    SubsurfaceMaterial sm = m.sss;
                    sm.transmission_color = vmin(vmax(color, Spectrum(0.f)), Spectrum(1.f));
                    k = compute_coefficients(sm);
                    const float rmax = m.profile.r_max;
                    prof = make_diffusion_profile(k, ProfileFit(int(m.profile_fit)), opt.single_scattering, 0.999f, rmax,
                                                  m.ss_scale);
                    prof.ss_table = m.profile.ss_table;  // g is not textured: the material's table holds
                }
                CenterLight cl;
                if (opt.rtxcr_center_light) cl = center_light(sh.p, sh.ng, rng);
                auto emit = [&](const ExitVertex& e) {
                    if (is_black(e.weight) || !is_finite(e.weight)) return;
                    add(beta * exit_vertex_light(e, sb, rng, !last, cl), depth == 0 ? e.component : comp);
                    const float mw = max_component(e.weight);
                    m_sum += mw;
                    ++n_exit;
                    if (rng.next() * m_sum < mw) chosen = e;
                };
                if (opt.type == IntegratorType::randomwalk) {
                    randomwalk_exit(sh, m, k, wo, rng, emit);
                } else {
                    const Spectrum w_out(sb.exit_weight(dot(ng, wo)));
                    rtsss_exits(sh, m, k, prof, wo, w_out, rng, emit);
                }
            }

            if (last) break;

            // Continue from the surface lobe or the chosen exit vertex.
            const bool surface_lobes = has_spec || has_diffuse;
            const float p_surface = surface_lobes ? (n_exit > 0 ? (has_diffuse ? 0.5f : clampf(F_o * 2.f, 0.1f, 0.5f)) : 1.f)
                                                  : 0.f;
            const float u = rng.next();
            if (u < p_surface) {
                const float u1 = rng.next(), u2 = rng.next();
                Vec3 wil;
                if (rng.next() < p_spec) {
                    float pdf;
                    if (!ggx_reflection_sample(ggx, wol, u1, u2, wil, pdf)) break;
                } else {
                    wil = sample_cosine_hemisphere(u1, u2);
                }
                const Vec3 wi = fr.to_world(wil);
                const BsdfEval be = eval_surface(wi);
                if (!(be.pdf > 0.f) || is_black(be.f_cos)) break;
                beta = beta * be.f_cos / (be.pdf * p_surface);
                prev_pdf = be.pdf;
                prev_delta = false;
                prev_p = sh.p;
                if (depth == 0 && subsurface) comp = kSpecular;
                o = offset(sh.p, ng);
                d = wi;
            } else {
                if (n_exit == 0 || !(m_sum > 0.f)) break;
                const ExitVertex& e = chosen;
                const float p_pick = (1.f - p_surface) * max_component(e.weight) / m_sum;
                if (e.straight) {  // index-matched exit: continue along the walk's direction
                    beta = beta * e.weight / p_pick;
                    prev_delta = true;
                    prev_p = e.q;
                    if (depth == 0) comp = e.component;
                    o = offset(e.q, e.ng);
                    d = e.dir;
                    if (!is_finite(beta)) break;
                    continue;
                }
                const Frame fe = Frame::from_normal(e.ns);
                const Vec3 wl = sample_cosine_hemisphere(rng.next(), rng.next());
                const Vec3 wi = fe.to_world(wl);
                if (dot(wi, e.ng) <= 0.f || wl.z <= 0.f) break;
                beta = beta * e.weight * (sb.entry_weight(wl.z) / p_pick);
                // A fixed-light vertex has no MIS partner: emitters found next carry no weight.
                prev_pdf = e.fixed_light ? 0.f : wl.z * kInvPi;
                prev_delta = false;
                prev_p = e.q;
                if (depth == 0) comp = e.component;
                o = offset(e.q, e.ng);
                d = wi;
            }
            if (!is_finite(beta)) break;
            // Russian roulette.
            if (depth >= 3) {
                const float q = fminf(max_component(beta), 0.95f);
                if (rng.next() >= q) break;
                beta = beta / q;
            }
        }
        return out;
    }
};

// One sample of pixel (x, y) in pass `pass`: its own counter-based random
// stream, the camera ray through a jittered point of the pixel, and the path.
// The CPU loop and the CUDA kernel both call this, so they sample alike.
template <class Tracer>
RTSSS_HD PixelSample render_pixel_sample(const Integrator<Tracer>& integ, int x, int y, uint64_t seed, int pass) {
    const SceneView& v = integ.s;
    const size_t pix = size_t(y) * size_t(v.width) + size_t(x);
    Sampler rng{Pcg32::for_sample(seed, pix, uint64_t(pass))};
    const float sx = (2.f * (float(x) + rng.next()) / float(v.width) - 1.f) * v.tan_half_fov * v.aspect;
    const float sy = (1.f - 2.f * (float(y) + rng.next()) / float(v.height)) * v.tan_half_fov;
    const Vec3 d = normalize(v.cam_forward + sx * v.cam_right + sy * v.cam_up);
    return integ.trace(v.cam_pos, d, rng);
}

}  // namespace rtsss::render
