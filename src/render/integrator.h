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
#include "tracer.h"

namespace rtsss::render {

enum class IntegratorType : int { rtsss = 0, randomwalk = 1, path = 2 };
// index_matched and smooth_dielectric: randomwalk only (their lobes are deltas,
// which the rtsss estimators cannot light by next-event estimation).
enum class BoundaryModel : int { diffuse = 0, dielectric = 1, index_matched = 2, smooth_dielectric = 3 };

struct IntegratorOptions {
    IntegratorType type = IntegratorType::rtsss;
    int max_depth = 8;
    bool specular = true, diffusion = true, transmission = true, single_scattering = true, sss_indirect = true;
    int profile_samples = 1, transmission_samples = 1, scattering_samples = 1;
    ProbeKernel probe_kernel = ProbeKernel::three_axis;
    BoundaryModel boundary = BoundaryModel::diffuse;
    int max_scatter = 100000;
    // Reproductions of the RTXCR estimator's choices (REFERENCE.md section 8),
    // each switchable, for the ground-truth study; all off by default.
    // Probe hits on the far side of the object (normal facing away from the
    // shading normal) carry light through the object, which the transmission
    // estimators also carry. auto: skipped while transmission or single
    // scattering is on, kept otherwise (as pbrt does); keep; skip.
    enum class FarSide : int { automatic = 0, keep = 1, skip = 2 } far_side_hits = FarSide::automatic;
    bool rtxcr_ss_uniform = false;    // single scattering: N uniform steps, weight L/(N+1), then / N
    bool rtxcr_probe_axis = false;    // one probe axis: normal, or camera-facing with probability 1/2, no MIS
    bool rtxcr_first_hit = false;     // keep the first probe hit only, and only on the same object
    bool rtxcr_center_light = false;  // probe hits reuse the centre point's light direction and shadow ray
    bool rtxcr_no_fresnel = false;    // no Fresnel at entry or exit, whatever the boundary
};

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

// ---------------------------------------------------------------- BSDF values
struct BsdfEval {
    Spectrum f_cos;  // f * |cos| at wi
    float pdf;       // solid-angle pdf of the continuation sampler at wi
};

// Local frame around shading normal n (on wo's side).
struct ShadingFrame {
    Frame f;
    Vec3 ng;  // geometric normal on wo's side
};

RTSSS_HD inline float schlick_weight(float c) {
    const float m = clampf(1.f - c, 0.f, 1.f);
    return m * m * m * m * m;
}

// GGX with per-channel Schlick Fresnel (conductor); local directions.
RTSSS_HD inline Spectrum ggx_conductor_eval(const GGX& g, Spectrum f0, Vec3 wo, Vec3 wi) {
    if (wo.z <= 0.f || wi.z <= 0.f) return Spectrum(0.f);
    Vec3 wm = wo + wi;
    if (length_squared(wm) == 0.f) return Spectrum(0.f);
    wm = normalize(wm);
    const float w = schlick_weight(dot(wo, wm));
    const Spectrum F = f0 + (Spectrum(1.f) - f0) * w;
    return F * (g.D(wm) * g.G(wo, wi) / (4.f * wo.z * wi.z));
}

}  // namespace rtsss::render
