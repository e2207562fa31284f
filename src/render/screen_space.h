// Screen-space diffusion: the seed's real-time variant of the diffusion profile ("we implement the
// diffusion profile for real-time in screen space"; docs/renderer.md, "Screen-space diffusion"). With
// diffusion_lookup `screen` or `hybrid`, every sample pass of rtsss runs in two steps:
//
//   pass 1 (screen_texel)   each pixel's camera ray, and where it sees a subsurface point, the G-buffer
//                           (point, normals, object, material, depth) and the irradiance entering there
//                           (next-event estimation through the material's boundary, shadow rays, Fresnel
//                           entry, every light type): the seed's cached irradiance;
//   pass 2 (the path)       at the camera-visible shading point, the profile's disk samples are projected
//                           to the screen and read those buffers instead of tracing probe rays (here);
//                           transmission, single scattering, the specular layer and every deeper vertex
//                           are traced as with `trace`.
//
// The estimator. A disk sample X (radius r, density pdf_disk(r) per unit disk area, disk axis a: towards
// the camera, or the normal) names the camera ray through X. Where that ray meets the surface, at q with
// normal n_q, the density of q per unit surface area is pdf_disk(r) J, with the Jacobian of the camera's
// projection from the surface to the disk plane
//
//   J = dA_X / dA_q = (|n_q . w| / |a . w|) (|X - c|^2 / |q - c|^2)     (w the ray's direction, c the camera)
//
// so R(|q - p|) E(q) / (pdf_disk(r) J) estimates the profile's integral over the surface the camera sees
// (probe.h's estimator, with the probe along the camera ray). The screen does not hold q itself but the
// surface at the centre of the pixel that X projects to: q is taken on that texel's tangent plane (exact
// for a plane, second order in the pixel's footprint otherwise), its light is the texel's.
//
// A lookup is rejected where the screen cannot answer: X projects off the screen, the texel holds another
// object or material (an occluder, the background), or q lies outside the probe ball around the shading
// point (the depth test). `screen` drops a rejected sample, which loses the light of occluded folds, of
// silhouettes and of everything off-screen; `hybrid` traces the same camera ray through X instead, within
// the probe ball, and takes every hit on the material (as a probe ray does). Where the part is thin (the
// thin-slab correction's kappa_T > 0), its far side carries light the screen cannot see: `hybrid` traces the
// same ray for the far-side hits alone; `screen` traces one far-side probe per shading point instead
// (subsurface_probe.h's screen_far_probe): a ray along the inward normal through a point of the tangent plane
// drawn from the far-side weights of a flat far face at the part's thickness, its far-facing hits weighted as
// a normal-axis probe's. That is one ray and one light sample where hybrid traces a chord per disk sample, of no
// variance in its weight on a flat far face, and it finds a rod's far face as narrow and as curved as it is.
#pragma once

#include "subsurface.h"

namespace rtsss::render {

// The camera ray of pixel (x, y) through a point of it drawn from rng (two draws, the first of every path).
RTSSS_HD inline Vec3 camera_ray(const SceneView& v, int x, int y, Sampler& rng) {
    const float sx = (2.f * (float(x) + rng.next()) / float(v.width) - 1.f) * v.tan_half_fov * v.aspect;
    const float sy = (1.f - 2.f * (float(y) + rng.next()) / float(v.height)) * v.tan_half_fov;
    return normalize(v.cam_forward + sx * v.cam_right + sy * v.cam_up);
}

// The pixel whose footprint holds the projection of X; false when X is behind the camera or off the screen.
RTSSS_HD inline bool project_to_pixel(const SceneView& v, Vec3 X, int& px, int& py) {
    const Vec3 d = X - v.cam_pos;
    const float z = dot(d, v.cam_forward);
    if (!(z > 0.f)) return false;
    const float fx = 0.5f * (dot(d, v.cam_right) / (z * v.tan_half_fov * v.aspect) + 1.f) * float(v.width);
    const float fy = 0.5f * (1.f - dot(d, v.cam_up) / (z * v.tan_half_fov)) * float(v.height);
    if (!(fx >= 0.f && fx < float(v.width) && fy >= 0.f && fy < float(v.height))) return false;
    px = int(fx) < v.width ? int(fx) : v.width - 1;  // (fx just below width may round to it)
    py = int(fy) < v.height ? int(fy) : v.height - 1;
    return true;
}

// The random stream of pass 1's light samples: its own, beside the path's (seed, pixel, pass).
RTSSS_HD inline Pcg32 screen_light_stream(uint64_t seed, size_t pix, int pass) {
    return Pcg32::for_sample(seed ^ 0x5c5e3e5bd1ff05e1ull, pix, uint64_t(pass));
}

// Pass 1 at pixel (x, y) of sample pass `pass`: the camera ray (the same draws the path makes, so pass 2
// reuses its hit), and at a front-facing subsurface point the G-buffer and the cached irradiance, the
// light an exit vertex of unit weight there receives (exit_vertex_light, with MIS as a depth-0 exit has).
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
    return t;
}

// The disk of the screen lookups at shading point p: towards the camera, or the geometric normal.
RTSSS_HD inline ProbeFrame screen_frame(ScreenKernel kernel, Vec3 p, Vec3 ng, Vec3 to_camera,
                                        const DiffusionProfile& prof) {
    return make_probe_frame(kernel == ScreenKernel::normal ? ProbeKernel::normal : ProbeKernel::camera_facing, p,
                            ng, to_camera, prof);
}

// pdf_disk(r) J: the density per unit area of a surface point q (normal nq) on the camera ray w through the
// disk point X of radius r (the file comment); 0 where the ray grazes either.
RTSSS_HD inline float screen_hit_pdf(const DiffusionProfile& prof, const ProbeFrame& f, Vec3 cam, Vec3 X, float r,
                                     Vec3 w, Vec3 q, Vec3 nq) {
    const float cos_x = fabsf(dot(f.axis[0].n, w));
    const float cos_q = fabsf(dot(nq, w));
    if (!(cos_x > 1e-4f) || !(cos_q > 1e-6f)) return 0.f;
    const float J = (cos_q / cos_x) * (length_squared(X - cam) / fmaxf(length_squared(q - cam), 1e-30f));
    const float floor_r = profile_radius_floor(prof);  // (profile.h: R and the density at one floor)
    return pdf_profile_area(prof, fmaxf(r, floor_r)) * J;
}
// R / (pdf_disk(r) J) for such a point, R at `dist` (|q - p|, or the far-side distance of the thin-slab
// correction).
RTSSS_HD inline Spectrum screen_hit_weight(const DiffusionProfile& prof, const ProbeFrame& f, Vec3 cam, Vec3 X,
                                           float r, Vec3 w, Vec3 q, Vec3 nq, float dist) {
    const float pdf = screen_hit_pdf(prof, f, cam, X, r, w, q, nq);
    if (!(pdf > 0.f)) return Spectrum(0.f);
    return eval_profile(prof, fmaxf(dist, profile_radius_floor(prof))) / pdf;
}

// The distance R is evaluated at for a hit q (normal nq) of the shading point p (normal n): |q - p| on
// the near side; with the thin-slab correction, on the far side, the distance from the line through p along
// n (probe.h, probe_far_hit_weight; ThinSlabAt::far_weight).
RTSSS_HD inline float profile_distance(Vec3 p, Vec3 n, Vec3 q, bool far_side) {
    const Vec3 d = q - p;
    if (!far_side) return length(d);
    const float z = dot(d, n);
    return safe_sqrt(length_squared(d) - z * z);
}

// The thin-slab correction at a shading point (thin_slab.h, docs/theory.md §7.2; subsurface_probe.h's
// thin_slab_weights finds it): the part's thickness along the inward normal to the far side of the same
// object, and for the entry the estimators take (entry_mu: 0 the cosine lobe, else the refracted view's
// cosine) kappa_R and kappa_T per channel; no far side (an open mesh) leaves the half-space's 1 and 0.
struct ThinSlabAt {
    Spectrum kR = Spectrum(1.f), kT = Spectrum(0.f);
    float thickness = 0.f;
    const ThinSlabTable* table = nullptr;  // (with k and entry_mu: for the far side's points at their depth)
    const SubsurfaceCoefficients* k = nullptr;
    float entry_mu = 0.f;
    // Option thin_slab_spread: every far-side point is weighted as the far face of a slab as deep as it lies
    // (its kappa_T and where that slab lets its light out, slab_spread.h over the probe disk of radius r_max);
    // without it, the profile at its distance from the normal line times kappa_T (the part's, or deeper than
    // the part at its own depth: far()).
    bool spread = false;
    float r_max = 0.f;
    // kappa_T of the slab of thickness z.
    RTSSS_HD Spectrum kappa_T(float z) const {
        Spectrum t;
        for (int c = 0; c < 3; ++c) t[c] = thin_slab_kappa(*table, k->albedo[c], k->g, z * k->sigma_t[c], entry_mu).T;
        return t;
    }
    // kappa_T for a far-side point at depth z below the shading point's tangent plane: the part's own where
    // z is within its thickness; deeper, the slab's of thickness z. A point deeper than the far side lies
    // beyond it (across air, as the inner wall of a hollow head's far side does for its cheek), or on a far
    // side that bends away; either way its light crosses at least z of medium, not the thickness.
    RTSSS_HD Spectrum far(float z) const {
        if (!(z > thickness) || is_black(kT)) return kT;
        return kappa_T(z);
    }
    // The weight of a far-side point q of shading point sh found with density pdf (per unit area): with the
    // spread, kappa_T(z) profile_mass spread_z(r_n) / pdf for its depth z and distance r_n from the normal line
    // (0 at or above the tangent plane: no medium lies between along the normal); without, far(z) R(r_n) / pdf.
    // (The numerator is probe.h's far_hit_profile, written out: calling it, and normal_line_distance, changed the
    // kernels' code and cost the GPU's traced frames 2-3.5% in one H200 lease, bench/RESULTS.md.)
    RTSSS_HD Spectrum far_weight(const DiffusionProfile& prof, const SurfaceHit& sh, Vec3 q, float pdf) const {
        if (!(pdf > 0.f)) return Spectrum(0.f);
        const float z = dot(sh.p - q, sh.ng);
        const float r_n = profile_distance(sh.p, sh.ng, q, true);
        if (!spread) return far(z) * (eval_profile(prof, fmaxf(r_n, profile_radius_floor(prof))) / pdf);
        if (!(z > 0.f)) return Spectrum(0.f);
        const SlabSpread sp = make_slab_spread(*k, table->extrapolation, z, r_max);
        return kappa_T(z) * (profile_mass(prof) * sp.eval(r_n) / pdf);
    }
    // screen's far probe (screen_far_probe): a distance from the normal line drawn from the far-side weights of a
    // flat far face at the part's thickness over the probe disk (the channel by the profile's channel_prob; with
    // the spread that face's SlabSpread, `sp`, else the profile), and that draw's density per unit area of the
    // tangent plane. On a flat far face far_weight / far_probe_pdf is then the face's weight in every channel
    // the draw's channel shares a density with, with no variance in one channel.
    RTSSS_HD float sample_far_radius(const DiffusionProfile& prof, const SlabSpread& sp, float u_channel,
                                     float u_radius) const {
        if (!spread) return sample_profile_radius(prof, u_channel, u_radius);
        float prob;
        const int c = sample_discrete3(prof.channel_prob, u_channel, prob);
        return sp.sample_radius(c, u_radius, r_max);
    }
    RTSSS_HD float far_probe_pdf(const DiffusionProfile& prof, const SlabSpread& sp, float r) const {
        if (!spread) return pdf_profile_area(prof, fmaxf(r, profile_radius_floor(prof)));
        return dot(discrete3_probabilities(prof.channel_prob), sp.eval(r));  // (sample_far_radius's channels)
    }
};

// The weight of a surface point q (normal nq) on the camera ray w through the disk sample pr of shading point
// sh, found by the screen or by hybrid's traced ray: screen_hit_weight with R at the near-side distance, times
// kR with the thin-slab correction; on the far side with it, ThinSlabAt::far_weight at the screen's density.
RTSSS_HD inline Spectrum screen_exit_weight(const SceneView& s, const SurfaceHit& sh, const ProbeFrame& f,
                                            const DiffusionProfile& prof, const ProbeRay& pr, Vec3 w, Vec3 q, Vec3 nq,
                                            bool far_side, bool thin_slab, const ThinSlabAt& ts) {
    if (!(thin_slab && far_side)) {
        const Spectrum pw = screen_hit_weight(prof, f, s.cam_pos, pr.disk_point, pr.r, w, q, nq, length(q - sh.p));
        return !thin_slab ? pw : pw * ts.kR;
    }
    return ts.far_weight(prof, sh, q, screen_hit_pdf(prof, f, s.cam_pos, pr.disk_point, pr.r, w, q, nq));
}

// What the screen answers for one disk sample.
struct ScreenLookup {
    bool accepted = false;
    int texel = -1;
    Vec3 q;  // the point on the texel's tangent plane under the sample
    Vec3 w;  // the direction of the camera ray through the sample
};

// The screen's answer for the disk sample X of shading point sh (probe ball radius r_max), object and
// material `object`/`material`: the texel X projects to, and the point under X on its tangent plane, where
// the texel holds the same object and material and that point lies in the probe ball.
RTSSS_HD inline ScreenLookup screen_lookup(const SceneView& s, const ScreenTexel* screen, Vec3 p, float r_max,
                                           int object, int material, Vec3 X) {
    ScreenLookup L;
    int px, py;
    if (!project_to_pixel(s, X, px, py)) return L;
    const int j = py * s.width + px;
    const ScreenTexel& t = screen[j];
    if (t.object != object || t.material != material) return L;
    const Vec3 w = normalize(X - s.cam_pos);
    const float dn = dot(w, t.ng);
    // The camera ray through X on the texel's tangent plane (its own point where the ray grazes the plane).
    Vec3 q = t.q;
    if (fabsf(dn) > 1e-3f) {
        const float tq = dot(t.q - s.cam_pos, t.ng) / dn;
        if (tq > 0.f) q = s.cam_pos + tq * w;
    }
    if (length_squared(q - p) > r_max * r_max) return L;  // the depth test: outside the probe ball
    L.accepted = true;
    L.texel = j;
    L.q = q;
    L.w = w;
    return L;
}

// The camera ray through the disk point X, as the chord (origin o, direction d, length t) of the probe
// ball around p (radius r_max) it crosses: what hybrid traces for a sample the screen cannot answer. Its
// hits are weighted as screen hits (screen_hit_weight, with this d), so both answers estimate one
// integral; false when the ray misses the ball.
RTSSS_HD inline bool camera_chord(const SceneView& s, Vec3 p, float r_max, Vec3 X, Vec3& o, Vec3& d, float& t) {
    d = normalize(X - s.cam_pos);
    const Vec3 oc = s.cam_pos - p;
    const float b = dot(oc, d), c = length_squared(oc) - r_max * r_max;
    const float disc = b * b - c;
    if (!(disc > 0.f)) return false;
    const float h = sqrtf(disc);
    const float t0 = fmaxf(-b - h, 0.f), t1 = -b + h;
    if (!(t1 > t0)) return false;
    o = s.cam_pos + t0 * d;
    t = t1 - t0;
    return true;
}

// One disk sample pr of shading point sh, asked of the screen (the file comment). Accepted: an exit vertex
// at its texel, lit by the texel's cached irradiance (emit_lit(exit, E)). Returns whether the camera ray
// through the sample must be traced (camera_chord; probe_exits traces it): `hybrid` for a rejected sample,
// and, with trace_far (a thin part), for an accepted one too, then for its far-side hits alone (far_only).
// `screen` drops rejected samples; with far_probe (`screen` on a thin part) it leaves out the far-facing texels
// below the tangent plane, which its far probe takes (screen_far_probe). The counts: out.screen_lookups,
// out.screen_fallbacks (rejected), out.screen_traced (the samples whose chord is traced, either way; not the far
// probe, which is the thin-slab correction's, as its thickness ray is).
template <class Tracer, class Policy, class EmitLit>
RTSSS_HD bool screen_sample(const Integrator<Tracer, Policy>& it, const SurfaceHit& sh, const ProbeFrame& f,
                            const DiffusionProfile& prof, const ProbeRay& pr, bool thin_slab, bool skip_far_side,
                            bool trace_far, bool far_probe, const ThinSlabAt& ts, Spectrum w, PixelSample& out,
                            const EmitLit& emit_lit, bool& far_only) {
    const SceneView& s = it.s;
    ++out.screen_lookups;
    const ScreenLookup L = screen_lookup(s, it.screen, sh.p, f.r_max, sh.object, sh.material, pr.disk_point);
    if (!L.accepted) {
        ++out.screen_fallbacks;
        const bool traced = it.opt.diffusion_lookup == DiffusionLookup::hybrid;
        out.screen_traced += traced ? 1 : 0;
        return traced;
    }
    const ScreenTexel& t = it.screen[L.texel];
    const bool far_side = dot(t.ng, sh.ng) < 0.f;  // a fold facing the shading point
    // (trace_far: the traced ray takes the far side, this one included. The far probe takes the far side below the
    // tangent plane, where it starts; a far-facing fold above it, such as the other page of an open book, is
    // weighted without thin_slab_spread as a probe hit there is, and with it its weight is 0, as a probe hit's,
    // so it is skipped as well.)
    const bool covered = skip_far_side || trace_far || (far_probe && (ts.spread || dot(sh.p - L.q, sh.ng) > 0.f));
    if (!(covered && far_side)) {
        const Spectrum pw = screen_exit_weight(s, sh, f, prof, pr, L.w, L.q, t.ng, far_side, thin_slab, ts);
        if (!is_black(pw)) emit_lit(make_exit(t.q, t.ng, t.ns, pw * w, kDiffusion), t.E);
    }
    far_only = true;
    out.screen_traced += trace_far ? 1 : 0;
    return trace_far;
}

}  // namespace rtsss::render
