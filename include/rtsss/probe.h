// rtsss/probe.h - turning profile samples into probe rays, and the density of
// the surface points that probe rays find.
// The theory, in our words with the derivations: docs/theory.md §4.
//
// A probe is a segment through a point of the disk of radius r_max around the
// shading point, along the disk's axis, clipped to the sphere of radius r_max
// (as in pbrt-v4 and Cycles). The engine traces it and keeps EVERY hit on the
// same subsurface material. For a hit q with normal n_q, the density per unit
// surface area with which the strategy below produces q is
//
//   pdf_A(q) = sum_a P_a * pdf_disk(r_a(q)) * |n_q . axis_a|    (|q - p| <= r_max)
//
// where r_a(q) is the distance from the shading point p to q projected onto
// the plane of axis a and pdf_disk the profile's density per unit disk area.
// Summing R(|q - p|) / pdf_A(q) over all hits of one probe is an unbiased
// estimate of the integral of R over the surface inside the sphere: each
// point is counted once by its projection, and the sum over axes is the
// one-sample MIS (balance heuristic) of the axis choice.
//
// Kernels:
//   normal         one axis, the geometric normal (the usual choice);
//   camera_facing  one axis, towards the camera (a world-space analogue of a
//                  screen-space kernel);
//   three_axis     normal, tangent and bitangent with probabilities 1/2, 1/4,
//                  1/4 (as Cycles), which finds the surface where it curves
//                  away from the tangent plane.
#pragma once

#include "profile.h"
#include "slab_spread.h"

namespace rtsss {

// The surfaces one probe query keeps (intersect_all's capacity): the renderer's, and a good size for the
// hit array an engine passes its trace_all (docs/library.md, section 5.a).
constexpr int kMaxProbeHits = 16;

enum class ProbeKernel : int { normal = 0, camera_facing = 1, three_axis = 2 };

struct ProbeFrame {
    Vec3 center;       // shading point p
    Frame axis[3];     // disk frames; axis[a].n is the probe direction's axis
    float prob[3];     // axis selection probabilities
    int count;         // number of axes in use
    float r_max;
};

// `ng` the geometric normal at p; `to_camera` a unit vector from p towards the
// camera (used by camera_facing only). The probe ball is the profile's r_max.
RTSSS_FN ProbeFrame make_probe_frame(ProbeKernel kernel, Vec3 p, Vec3 ng, Vec3 to_camera,
                                     const DiffusionProfile& prof) {
    ProbeFrame f;
    f.center = p;
    f.r_max = prof.r_max;
    const Frame base = Frame::from_normal(ng);
    f.axis[0] = base;
    f.axis[1] = Frame::from_normal(base.t);
    f.axis[2] = Frame::from_normal(base.b);
    f.prob[0] = 1.f; f.prob[1] = 0.f; f.prob[2] = 0.f;
    f.count = 1;
    if (kernel == ProbeKernel::camera_facing) {
        f.axis[0] = Frame::from_normal(to_camera);
    } else if (kernel == ProbeKernel::three_axis) {
        f.prob[0] = 0.5f; f.prob[1] = 0.25f; f.prob[2] = 0.25f;
        f.count = 3;
    }
    return f;
}

struct ProbeRay {
    Vec3 origin, dir;  // ray origin on the sphere, unit direction
    float t_max;       // segment length
    Vec3 disk_point;   // the sampled point of the disk
    float r;           // its radius
    int axis;          // chosen axis
    int channel;       // chosen colour channel
};

// Samples a probe: u_axis picks the axis, u_channel the colour channel,
// u_radius and u_phi the point on that axis's disk.
RTSSS_FN ProbeRay sample_probe(const ProbeFrame& f, const DiffusionProfile& prof, float u_axis, float u_channel,
                               float u_radius, float u_phi) {
    ProbeRay ray;
    ray.axis = 0;
    if (f.count > 1) {
        float prob;
        ray.axis = sample_discrete3(Vec3(f.prob[0], f.prob[1], f.prob[2]), u_axis, prob);
    }
    const Frame& fr = f.axis[ray.axis];
    ray.r = sample_profile_radius(prof, u_channel, u_radius, &ray.channel);
    const float phi = kTwoPi * u_phi;
    ray.disk_point = f.center + ray.r * (cosf(phi) * fr.t + sinf(phi) * fr.b);
    const float h = safe_sqrt(f.r_max * f.r_max - ray.r * ray.r);
    ray.origin = ray.disk_point + h * fr.n;
    ray.dir = -fr.n;
    ray.t_max = 2.f * h;
    return ray;
}

// Density per unit surface area of finding hit point q (normal n_q) with the
// probes of frame f (see the file comment). Zero outside the sphere.
RTSSS_FN float pdf_probe_hit(const ProbeFrame& f, const DiffusionProfile& prof, Vec3 q, Vec3 n_q) {
    const Vec3 d = q - f.center;
    if (length_squared(d) > f.r_max * f.r_max) return 0.f;
    const float floor_r = profile_radius_floor(prof);  // (profile.h: R and the density at one floor)
    float pdf = 0.f;
    for (int a = 0; a < f.count; ++a) {
        const Frame& fr = f.axis[a];
        const float z = dot(d, fr.n);
        const float r_proj = fmaxf(safe_sqrt(length_squared(d) - z * z), floor_r);
        pdf += f.prob[a] * pdf_profile_area(prof, r_proj) * absdot(n_q, fr.n);
    }
    return pdf;
}

// R(|q - p|) / pdf_A(q): the weight of one probe hit, per channel. Multiply by
// the irradiance-like term of bssrdf.h and sum over every hit of the probe.
RTSSS_FN Spectrum probe_hit_weight(const ProbeFrame& f, const DiffusionProfile& prof, Vec3 q, Vec3 n_q) {
    const float pdf = pdf_probe_hit(f, prof, q, n_q);
    if (!(pdf > 0.f)) return Spectrum(0.f);
    return eval_profile(prof, fmaxf(length(q - f.center), profile_radius_floor(prof))) / pdf;
}

// The distance of a point q from the line through p along the unit vector n:
// where on a thin part's far side q lies, seen from the shading point p of
// normal n (the far-side weights below and the renderer's screen lookups).
RTSSS_FN float normal_line_distance(Vec3 p, Vec3 n, Vec3 q) {
    const Vec3 d = q - p;
    const float z = dot(d, n);
    return safe_sqrt(length_squared(d) - z * z);
}

// Per unit area, what a far-side point at distance r_n from the normal line
// gets of the profile before kappa_T (thin_slab.h, docs/theory.md §7.2): the
// profile's mass spread as a slab lets its light out, profile_mass(prof)
// spread.eval(r_n) (slab_spread.h, made for the slab the point sees, with the
// probe disk's radius r_max); without a valid spread, R(r_n), the transmitted
// light spread as the reflected one (the same mass; as before slab_spread.h).
RTSSS_FN Spectrum far_hit_profile(const DiffusionProfile& prof, float r_n, const SlabSpread& spread = SlabSpread()) {
    if (spread.valid) return profile_mass(prof) * spread.eval(r_n);
    return eval_profile(prof, fmaxf(r_n, profile_radius_floor(prof)));
}

// The weight of a probe hit on the object's far side (n_q . n < 0) for the
// thin-slab correction: far_hit_profile at q's distance from the normal line
// through the shading point, over pdf_A(q). Summed over a flat slab's far face
// it gives the profile's whole mass (within the probe ball), which kappa_T then
// scales.
RTSSS_FN Spectrum probe_far_hit_weight(const ProbeFrame& f, const DiffusionProfile& prof, Vec3 q, Vec3 n_q, Vec3 n,
                                       const SlabSpread& spread = SlabSpread()) {
    const float pdf = pdf_probe_hit(f, prof, q, n_q);
    if (!(pdf > 0.f)) return Spectrum(0.f);
    return far_hit_profile(prof, normal_line_distance(f.center, n, q), spread) / pdf;
}

}  // namespace rtsss
