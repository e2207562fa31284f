// The integrators: `rtsss` (the method), `randomwalk` (ground truth) and
// `path` (no subsurface scattering), written once against SceneView and the
// tracing interface (tracer.h) so that CPU and GPU backends share them.
//
// Surface model of a subsurface material, shared by all three:
//   * an optional GGX specular layer (exact dielectric Fresnel, `ior`,
//     `roughness`), evaluated with next-event estimation and MIS;
//   * light crossing the surface with the boundary model of
//     rtsss::SubsurfaceBoundary: `diffuse` (Lambertian transmission, weight
//     1) or `dielectric` (Fresnel-weighted Lambertian transmission).
// `path` replaces the volume by a Lambertian lobe of albedo
// transmission_color; `rtsss` estimates it with the diffusion profile,
// transmission and single scattering; `randomwalk` traces it.
//
// Every subsurface estimator produces "exit vertices": points on the same
// object where light leaves the volume, with a path weight. Each exit vertex
// is lit by next-event estimation (its own light direction and shadow ray,
// MIS against a cosine continuation), and the path continues from ONE of them
// (or from the specular lobe), chosen in proportion to their weights, so the
// path never branches.
#pragma once

#include "lights.h"
#include "options.h"
#include "tracer.h"

namespace rtsss::render {

constexpr int kMaxProbeHits = 16;  // surfaces one probe (or same-object) query may pass

// Components of the subsurface material's response (AOVs).
enum Component : int { kSpecular = 0, kDiffusion = 1, kTransmission = 2, kSingleScattering = 3, kNone = 4 };

struct PixelSample {
    Spectrum color, albedo, normal, emission;
    float depth = 0.f;
    Spectrum component[4];
};

struct Sampler {
    Pcg32 rng;
    RTSSS_HD float next() { return rng.next_float(); }
};

// ---------------------------------------------------------------- geometry
struct SurfaceHit {
    Vec3 p, ng, ns;   // position, geometric normal (outward by winding), shading normal (ng's side)
    float u = 0.f, v = 0.f;
    int tri = -1, material = 0, object = 0;
    bool has_uv = false;
};

RTSSS_HD inline SurfaceHit make_surface(const SceneView& s, const Hit& h) {
    SurfaceHit sh;
    sh.tri = h.tri;
    const int i0 = s.indices[3 * h.tri], i1 = s.indices[3 * h.tri + 1], i2 = s.indices[3 * h.tri + 2];
    const float b0 = 1.f - h.u - h.v;
    sh.p = b0 * vertex(s, i0) + h.u * vertex(s, i1) + h.v * vertex(s, i2);
    sh.ng = triangle_normal(s, h.tri);
    sh.ns = sh.ng;
    if (s.tri_has_normals[h.tri]) {
        auto N = [&](int i) { return Vec3(s.normals[3 * i], s.normals[3 * i + 1], s.normals[3 * i + 2]); };
        const Vec3 n = b0 * N(i0) + h.u * N(i1) + h.v * N(i2);
        if (length_squared(n) > 0.f) {
            sh.ns = normalize(n);
            if (dot(sh.ns, sh.ng) < 0.f) sh.ns = -sh.ns;
        }
    }
    if (s.tri_has_uvs[h.tri]) {
        sh.has_uv = true;
        sh.u = b0 * s.uvs[2 * i0] + h.u * s.uvs[2 * i1] + h.v * s.uvs[2 * i2];
        sh.v = b0 * s.uvs[2 * i0 + 1] + h.u * s.uvs[2 * i1 + 1] + h.v * s.uvs[2 * i2 + 1];
    }
    sh.material = s.tri_material[h.tri];
    sh.object = s.tri_object[h.tri];
    return sh;
}

RTSSS_HD inline Spectrum base_color(const Material& m, const SurfaceHit& sh) {
    return (m.texture.valid() && sh.has_uv) ? m.texture.eval(sh.u, sh.v) : m.color;
}

// ---------------------------------------------------------------- the integrator
// Which estimator the integrator compiles. Production: the method as rtsss
// defines it; the rtxcr_* study switches are constant false, so none of
// their code (nor their registers) is in the production kernels. RtxcrStudy:
// the same source with the switches read from the options, for the study of
// NVIDIA RTXCR's estimator choices (docs/theory.md §9); a render with any
// rtxcr_* option on runs this instantiation.
struct Production {
    static constexpr bool study = false;
};
struct RtxcrStudy {
    static constexpr bool study = true;
};

// What every step of a path reads: the scene, the tracer, the options. The
// steps themselves are free functions, one file per strategy:
//   surface_bsdf.h             the surface lobes (GGX layer, Lambert, conductor, plastic)
//   direct_light.h             next-event estimation with MIS, shadow rays
//   subsurface.h               exit vertices, their lighting and the reservoir
//   subsurface_probe.h         rtsss: diffusion-profile probes, transmission, single scattering
//   subsurface_random_walk.h   randomwalk: the volumetric walk
//   path.h                     the path loop, as a sequence of named steps
template <class Tracer, class Policy = Production>
struct Integrator {
    const SceneView& s;
    const Tracer& tr;
    const IntegratorOptions& opt;

    // The study switches: constant false in the production instantiation.
    RTSSS_HD bool rtxcr_ss_uniform() const { return Policy::study && opt.rtxcr_ss_uniform; }
    RTSSS_HD bool rtxcr_probe_axis() const { return Policy::study && opt.rtxcr_probe_axis; }
    RTSSS_HD bool rtxcr_first_hit() const { return Policy::study && opt.rtxcr_first_hit; }
    RTSSS_HD bool rtxcr_center_light() const { return Policy::study && opt.rtxcr_center_light; }
    RTSSS_HD bool rtxcr_no_fresnel() const { return Policy::study && opt.rtxcr_no_fresnel; }

    // The light-crossing model of a subsurface material's surface.
    RTSSS_HD SubsurfaceBoundary boundary(const Material& m) const {
        return (opt.interface == InterfaceModel::dielectric && !rtxcr_no_fresnel())
                   ? SubsurfaceBoundary::dielectric(m.ior)
                   : SubsurfaceBoundary::diffuse();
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
};

}  // namespace rtsss::render
