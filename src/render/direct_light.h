// Next-event estimation: one light sample from a point, its shadow ray, and
// its MIS weight against the lobe's own continuation (docs/theory.md §5.3;
// Veach 1997). Shared by the surface lobes and every subsurface exit vertex.
#pragma once

#include "surface_bsdf.h"

namespace rtsss::render {

// The shadow ray's origin off the surface at p, on the side wi leaves by,
// and its length: just short of the light point.
template <class Tracer, class Policy>
RTSSS_HD void shadow_ray(const Integrator<Tracer, Policy>& it, Vec3 p, Vec3 ng, const LightSample& ls, Vec3& o,
                         float& tmax) {
    o = it.offset(p, dot(ls.wi, ng) >= 0.f ? ng : -ng);
    tmax = ls.dist >= 1e29f ? 1e30f : ls.dist * (1.f - 1e-4f) - ray_epsilon(p);
}

// Next-event estimation for a lobe given by eval(wi) -> BsdfEval, at point p
// with geometric normal ng (the side light may come from is decided by eval).
// Returns the MIS-weighted estimate of the direct light. With use_mis false
// (the last vertex of a path, whose continuation is never traced) the light
// sample carries the full weight.
template <class Tracer, class Policy, class Eval>
RTSSS_STEP Spectrum next_event(const Integrator<Tracer, Policy>& it, Vec3 p, Vec3 ng, const Eval& eval, Sampler& rng,
                             bool use_mis = true) {
    const SceneView& s = it.s;
    if (s.light_count == 0) return Spectrum(0.f);
    const float ul = rng.next(), u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
    const int li = imin(int(ul * float(s.light_count)), s.light_count - 1);
    const Light& L = s.lights[li];
    const LightSample ls = sample_light(s, L, p, u1, u2, u3);
    if (!ls.valid || is_black(ls.Li)) return Spectrum(0.f);
    const BsdfEval be = eval(ls.wi);
    if (is_black(be.f_cos)) return Spectrum(0.f);
    Vec3 o;
    float tmax;
    shadow_ray(it, p, ng, ls, o, tmax);
    if (it.shadowed(o, ls.wi, tmax, li)) return Spectrum(0.f);
    const float psel = light_select_pdf(s);
    if (ls.delta) return be.f_cos * ls.Li / psel;
    const float lp = ls.pdf * psel;
    const float w = use_mis ? power_heuristic(1.f, lp, 1.f, be.pdf) : 1.f;
    return be.f_cos * ls.Li * (w / lp);
}

// A light sample taken once at the shading point (rtxcr_center_light: the
// study's probe hits reuse it).
struct CenterLight {
    Vec3 wi;
    Spectrum Li_over_pdf;  // shadowed from the centre, zero if occluded
    bool valid = false;
};

// One light sample from p, shadowed, without MIS.
template <class Tracer, class Policy>
RTSSS_HD CenterLight center_light(const Integrator<Tracer, Policy>& it, Vec3 p, Vec3 ng, Sampler& rng) {
    const SceneView& s = it.s;
    CenterLight c;
    const float ul = rng.next(), u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
    if (s.light_count == 0) return c;
    const int li = imin(int(ul * float(s.light_count)), s.light_count - 1);
    const LightSample ls = sample_light(s, s.lights[li], p, u1, u2, u3);
    if (!ls.valid) return c;
    Vec3 o;
    float tmax;
    shadow_ray(it, p, ng, ls, o, tmax);
    c.wi = ls.wi;
    c.Li_over_pdf = it.shadowed(o, ls.wi, tmax, li) ? Spectrum(0.f) : ls.Li * (float(s.light_count) / ls.pdf);
    c.valid = true;
    return c;
}

}  // namespace rtsss::render
