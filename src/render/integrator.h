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

// (kMaxProbeHits, the surfaces one probe or same-object query may pass: rtsss/probe.h)

// Components of the subsurface material's response (AOVs).
enum Component : int { kSpecular = 0, kDiffusion = 1, kTransmission = 2, kSingleScattering = 3, kNone = 4 };

struct PixelSample {
    Spectrum color, albedo, normal, emission;
    float depth = 0.f;
    Spectrum component[4];
    // Screen-space diffusion (screen_space.h): disk samples looked up in the G-buffer, those of them the
    // lookup rejected (dropped by `screen`, traced by `hybrid`), and those whose camera chord was traced
    // (hybrid's rejected ones, and with the thin-slab correction accepted ones on thin parts, for their
    // far side).
    // (16 bits for the two shares: at most probe_samples <= 1024 a sample; the struct keeps two ints' size,
    // as every kernel carries it)
    int screen_lookups = 0;
    unsigned short screen_fallbacks = 0, screen_traced = 0;
};

// One pixel of screen-space diffusion's buffers (screen_space.h), written by the first pass of each sample
// pass: the G-buffer (the camera ray's hit, its point, outward geometric and shading normals, object and
// material; object -1 where no subsurface point is there to look up) and the cached irradiance E, the light
// entering the surface there through the material's boundary.
struct ScreenTexel {
    Hit hit;
    Vec3 q, ng, ns;
    Spectrum E;
    int object = -1, material = -1;
};

struct Sampler {
    Pcg32 rng;
    RTSSS_HD float next() { return rng.next_float(); }
};

// What a path carries from vertex to vertex.
struct PathState {
    Vec3 o, d;              // the ray to trace next
    Spectrum beta{1.f};     // throughput
    float prev_pdf = 0.f;   // solid-angle pdf of the last continuation, for emitter MIS
    bool prev_delta = true;  // camera ray (or a delta lobe): emitters found count fully
    Vec3 prev_p;            // the vertex the ray left
    int comp = kNone;       // component of the subsurface response this path belongs to
};

RTSSS_STEP void accumulate(PixelSample& out, Spectrum L, int comp) {
    if (!is_finite(L)) return;
    out.color += L;
    if (comp != kNone) out.component[comp] += L;
}

// ---------------------------------------------------------------- the integrator
// Which estimator the integrator compiles, one kernel each (render.cpp and
// render_cuda.cu pick it from the options):
//   Production       the method (rtsss) with the diffuse interface, and the
//                    plain path tracer (path);
//   ProductionRough  the method with the dielectric interface, whose
//                    transmission and single-scattering rays refract through
//                    its GGX microfacets and leave through them (rough exits);
//   RandomWalk       the volumetric ground truth (randomwalk) and its interfaces;
//   RtxcrStudy       rtsss with the rtxcr_* switches read from the options (the
//                    study of NVIDIA RTXCR's estimator choices, docs/theory.md §9).
// What a policy leaves out is constant false, so none of its code (nor its
// registers) is in the other kernels: the rough interface's exits do not slow
// the diffuse interface's frames, nor the study's switches the method's.
// (bench/RESULTS.md run 11: with the rough exits in the one production kernel
// its spill went from 1136 to 2096 bytes per thread.)
template <bool Rough, bool Screen>
struct Method {
    static constexpr bool study = false;
    static constexpr bool walk = false;
    static constexpr bool rough = Rough;
    static constexpr bool screen = Screen;  // the depth-0 profile looks up the screen (screen_space.h)
    static constexpr bool glass = false;
};
using Production = Method<false, false>;
using ProductionRough = Method<true, false>;
using ProductionScreen = Method<false, true>;
using ProductionRoughScreen = Method<true, true>;
struct RandomWalk {
    static constexpr bool study = false;
    static constexpr bool walk = true;
    static constexpr bool rough = true;
    static constexpr bool screen = false;
    static constexpr bool glass = false;
};
struct RtxcrStudy {
    static constexpr bool study = true;
    static constexpr bool walk = false;
    static constexpr bool rough = false;
    static constexpr bool screen = false;
    static constexpr bool glass = false;
};
// Any of the above in a scene that holds a dielectric material (glass): its reflection and refraction
// (path.h) are compiled into these kernels alone. In every other kernel they are constant false: with them in,
// the GPU frames of scenes without glass ran 4-10% slower (bench/RESULTS.md, the nineteenth session's glass).
// The CPU compiles only these (render.cpp): one build of each estimator, no slower there (bench/RESULTS.md).
template <class Base>
struct WithGlass : Base {
    static constexpr bool glass = true;
};

// rtsss with the dielectric interface runs ProductionRough (the caller has
// already sent the rtxcr study and the random walk to their own kernels).
RTSSS_HD inline bool uses_rough_kernel(const IntegratorOptions& o) {
    return o.type == IntegratorType::rtsss && o.interface == InterfaceModel::dielectric;
}
// rtsss with diffusion_lookup `screen` or `hybrid` runs a Screen kernel, after the G-buffer pass of each sample.
RTSSS_HD inline bool uses_screen_kernel(const IntegratorOptions& o) {
    return o.type == IntegratorType::rtsss && !o.any_rtxcr() && o.diffusion && o.probe_samples > 0 &&
           o.diffusion_lookup != DiffusionLookup::trace;
}

// Calls f(Policy{}) with the policy (kernel) of the options: the study's when any rtxcr_* switch is on, the
// random walk's for randomwalk, else the method's, rough with the dielectric interface and Screen with a
// screen-space lookup. with_policy adds WithGlass where the scene holds a dielectric (the CUDA loop,
// render_cuda.cu); the CPU loop (render.cpp) wraps every one in WithGlass itself.
template <class F>
auto with_base_policy(const IntegratorOptions& o, F&& f) {
    if (o.any_rtxcr()) return f(RtxcrStudy{});
    if (o.type == IntegratorType::randomwalk) return f(RandomWalk{});
    const bool screen = uses_screen_kernel(o);
    if (uses_rough_kernel(o)) return screen ? f(ProductionRoughScreen{}) : f(ProductionRough{});
    return screen ? f(ProductionScreen{}) : f(Production{});
}
template <class F>
auto with_policy(const IntegratorOptions& o, bool glass, F&& f) {
    return with_base_policy(o, [&](auto p) { return glass ? f(WithGlass<decltype(p)>{}) : f(p); });
}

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
    // The screen-space buffers of this sample pass (Screen policies only; s.width x s.height texels).
    const ScreenTexel* screen = nullptr;

    // The study switches: constant false in the production instantiation.
    RTSSS_HD bool rtxcr_ss_uniform() const { return Policy::study && opt.rtxcr_ss_uniform; }
    RTSSS_HD bool rtxcr_probe_axis() const { return Policy::study && opt.rtxcr_probe_axis; }
    RTSSS_HD bool rtxcr_first_hit() const { return Policy::study && opt.rtxcr_first_hit; }
    RTSSS_HD bool rtxcr_center_light() const { return Policy::study && opt.rtxcr_center_light; }
    RTSSS_HD bool rtxcr_no_fresnel() const { return Policy::study && opt.rtxcr_no_fresnel; }

    // randomwalk's interface for material m: a dielectric of ior 1 is no interface at all, so it is walked
    // as index_matched (which also lights the medium by the delta lights, medium_delta_light; through a
    // dielectric of ior 1 they would meet a delta lobe and be lost).
    RTSSS_HD InterfaceModel walk_interface(const Material& m) const {
        const bool dielectric =
            opt.interface == InterfaceModel::smooth_dielectric || opt.interface == InterfaceModel::rough_dielectric;
        return dielectric && m.ior == 1.f ? InterfaceModel::index_matched : opt.interface;
    }

    // The light-crossing model of a subsurface material's surface.
    // rtsss's dielectric of roughness > 0 transmits what its compensated specular layer does not reflect.
    RTSSS_HD SubsurfaceBoundary boundary(const Material& m) const {
        if (!(opt.interface == InterfaceModel::dielectric || opt.interface == InterfaceModel::rough_dielectric) ||
            rtxcr_no_fresnel())
            return SubsurfaceBoundary::diffuse();
        return opt.interface == InterfaceModel::dielectric && m.spec_t_d > 0.f
                   ? SubsurfaceBoundary::rough_dielectric(m.ior, m.spec_transmit, Material::kRoughNodes, m.spec_t_d)
                   : SubsurfaceBoundary::dielectric(m.ior);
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

    // The distance along d within which a ray leaving the surface at p (normal
    // n) could re-hit that surface by round-off. Rays into a medium start AT
    // the interface and skip this much, so every distance in the medium is
    // measured from the true surface: an origin moved inside by ray_epsilon
    // instead cut each first flight by ray_epsilon / |cos|, 1% of a mean free
    // path for skin at millimetre scale, and made the walk 0.6% dark
    // (docs/theory.md §8).
    RTSSS_HD float surface_tmin(Vec3 p, Vec3 n, Vec3 d) const {
        return ray_epsilon(p) / fmaxf(fabsf(dot(n, d)), 1e-3f);
    }

    // First hit on object `object` along the ray beyond tmin, skipping other objects.
    RTSSS_HD Hit trace_same_object(Vec3 o, Vec3 d, float tmax, int object, float tmin = 0.f) const {
        float t0 = tmin;
        for (int i = 0; i < kMaxProbeHits; ++i) {
            Hit h = tr.intersect(o, d, t0, tmax);
            if (!h.valid() || s.tri_object[h.tri] == object) return h;
            t0 = past_hit(o, d, h.t);
        }
        return Hit();
    }
};

}  // namespace rtsss::render
