// The renderer's options: ONE table of every option a user can set (name,
// type, default, range or choices, which integrators read it, a one-line
// doc), and every enum's names. The C++ structs below are generated from it;
// the Python checks (rtsss.options), the CLI's --opt and the option tables of
// docs/renderer.md are derived from it through rtsss._core.option_table(), and
// tests/test_options.py fails when a doc table disagrees with it.
//
// To add an option: one line in RTSSS_OPTIONS below, then read it where it
// acts, then run `python -m rtsss.options --markdown` to refresh the docs.
#pragma once

#include <rtsss/rtsss.h>

#include <cstdint>

namespace rtsss::render {

// ---------------------------------------------------------------- enums and their names
// Each enum's names, in the order of its values. Names are the only spelling
// accepted anywhere (scene files, Python, the CLI); an unknown name is an
// error naming the field and the choices.
enum class IntegratorType : int { rtsss = 0, randomwalk = 1, path = 2 };
// The interface of a subsurface object, between the outside and the medium
// (docs/theory.md §5). index_matched, smooth_dielectric and rough_dielectric:
// randomwalk only (the physical interfaces, which the rtsss estimators do not
// model).
enum class InterfaceModel : int {
    diffuse = 0, dielectric = 1, index_matched = 2, smooth_dielectric = 3, rough_dielectric = 4
};
// The index of refraction a subsurface material's colour is defined under
// (docs/theory.md §2): its own ior behind a dielectric interface (rtsss's
// `dielectric`, the walk's smooth and rough ones), 1 without one.
RTSSS_HD inline float mapping_ior(InterfaceModel iface, float ior) {
    return iface == InterfaceModel::dielectric || iface == InterfaceModel::smooth_dielectric ||
                   iface == InterfaceModel::rough_dielectric
               ? ior
               : 1.f;
}
// The roughness a subsurface material's colour is defined under: its own
// behind a rough interface (the walk's `rough_dielectric`, and rtsss's
// `dielectric`, whose physical counterpart it is), 0 behind a smooth one or
// none (the walk's `dielectric`, Lambertian in and smooth Fresnel inside,
// is a smooth interface to the medium).
RTSSS_HD inline float mapping_roughness(InterfaceModel iface, IntegratorType type, float roughness) {
    return iface == InterfaceModel::rough_dielectric ||
                   (iface == InterfaceModel::dielectric && type == IntegratorType::rtsss)
               ? roughness
               : 0.f;
}
// Probe hits on the far side of the object. automatic: skipped while
// transmission or single scattering is on (their paths carry that light),
// kept otherwise, as pbrt does.
enum class FarSide : int { automatic = 0, keep = 1, skip = 2 };
enum class CpuTracer : int { embree = 0, bvh = 1 };
enum class Device : int { cpu = 0, cuda = 1 };
enum class BvhBuilder : int { sah = 0, embree = 1 };
// The node layout of that BVH: two children a node (bvh.h), or eight with quantized boxes (cwbvh.h).
enum class BvhLayout : int { bvh2 = 0, cwbvh = 1 };
// How rtsss's diffusion profile finds the surface at its disk samples (screen_space.h): probe rays, the
// camera's G-buffer (the seed's real-time path), or the G-buffer with probe rays where it cannot see.
enum class DiffusionLookup : int { trace = 0, screen = 1, hybrid = 2 };
// The disk of the screen-space lookups: facing the camera (the seed's), or the surface's normal.
enum class ScreenKernel : int { camera_facing = 0, normal = 1 };

struct EnumNames {
    const char* const* names;
    int count;
};
inline constexpr const char* kIntegratorNames[] = {"rtsss", "randomwalk", "path"};
inline constexpr const char* kInterfaceNames[] = {"diffuse", "dielectric", "index_matched", "smooth_dielectric",
                                                  "rough_dielectric"};
inline constexpr const char* kFarSideNames[] = {"auto", "keep", "skip"};
inline constexpr const char* kProbeKernelNames[] = {"normal", "camera_facing", "three_axis"};
inline constexpr const char* kProfileFitNames[] = {"perpendicular_mfp", "diffuse_transmission_mfp",
                                                   "searchlight_dmfp"};
inline constexpr const char* kTracerNames[] = {"embree", "bvh"};
inline constexpr const char* kDeviceNames[] = {"cpu", "cuda"};
inline constexpr const char* kBvhBuilderNames[] = {"sah", "embree"};
inline constexpr const char* kBvhLayoutNames[] = {"bvh2", "cwbvh"};
inline constexpr const char* kDiffusionLookupNames[] = {"trace", "screen", "hybrid"};
inline constexpr const char* kScreenKernelNames[] = {"camera_facing", "normal"};
inline constexpr const char* kProfileAlbedoNames[] = {"transmission_color", "rtxcr_fit"};  // rtsss::ProfileAlbedo
static_assert(int(ProbeKernel::three_axis) == 2 && int(ProfileFit::searchlight_dmfp) == 2 &&
                  int(ProfileAlbedo::rtxcr_fit) == 1,
              "the name tables above follow the enums' values");

// ---------------------------------------------------------------- the table
// B(name, default, applies, doc)                 boolean
// I(name, default, lo, hi, applies, doc)         integer in [lo, hi]
// F(name, default, lo, applies, doc)             finite number >= lo
// E(name, Type, default, names, applies, doc)    one of names (Type's values)
// `applies`: which integrators (or backends) read it. The `group` macro
// argument G(...) below splits the table by the struct that holds the value.
#define RTSSS_INTEGRATOR_OPTIONS(B, I, F, E)                                                                       \
    I(max_depth, 8, 0, 1000, "all", "indirect bounces")                                                            \
    B(specular, true, "rtsss, randomwalk", "the GGX specular layer of subsurface materials")                       \
    B(diffusion, true, "rtsss", "diffusion-profile multiple scattering")                                           \
    B(transmission, true, "rtsss", "ray-traced transmission through thin parts (the seed's boundary term)")        \
    B(single_scattering, true, "rtsss", "single scattering along the refraction ray")                              \
    B(sss_indirect, true, "rtsss, randomwalk", "subsurface scattering also at indirect path vertices")             \
    I(probe_samples, 1, 0, 1024, "rtsss", "probe rays per shading point (diffusion profile)")                      \
    I(transmission_samples, 1, 0, 1024, "rtsss", "refraction rays per shading point")                              \
    I(scattering_samples, 1, 0, 1024, "rtsss", "distance samples per refraction ray")                              \
    F(sss_roulette, 0.0625, 0.0, "rtsss",                                                                         \
      "Russian roulette on transmission and single-scattering samples: one whose weight w (largest channel; "     \
      "the unscattered light's transmittance, a scattering sample's weight over its weight at the entry) is "      \
      "below this lives with probability w / sss_roulette and is then divided by it (unbiased), so that deep "     \
      "samples of thick parts trace no ray to the boundary and no light; 0: every sample traced and lit "          \
      "(docs/theory.md §7.5)")                                                                                     \
    E(probe_kernel, ProbeKernel, three_axis, kProbeKernelNames, "rtsss",                                           \
      "probe axes: `normal`, `camera_facing`, or `three_axis` (1/2, 1/4, 1/4 with MIS over axes)")                 \
    E(diffusion_lookup, DiffusionLookup, trace, kDiffusionLookupNames, "rtsss",                                    \
      "how the profile's disk samples find the surface at camera-visible points: `trace` (probe rays), `screen` "  \
      "(the camera's G-buffer and its cached irradiance, the seed's real-time path; samples it cannot see are "    \
      "dropped, a thin part's far side found by one probe) or `hybrid` (screen, with a probe ray where the "      \
      "lookup is rejected or the part is thin; docs/renderer.md, \"Screen-space diffusion\")")                    \
    E(screen_kernel, ScreenKernel, camera_facing, kScreenKernelNames, "rtsss",                                     \
      "the disk of the screen-space lookups: `camera_facing` (the seed's) or `normal` (the tangent plane)")         \
    E(far_side_hits, FarSide, automatic, kFarSideNames, "rtsss",                                                   \
      "probe hits on the object's far side: `auto` (skipped while transmission or single scattering is on), "      \
      "`keep`, `skip` (read only with `thin_slab` off)")                                                           \
    B(thin_slab, true, "rtsss",                                                                                    \
      "the profile corrected for the local thickness: near-side probe hits scaled by kappa_R, far-side hits "      \
      "weighted by kappa_T (docs/theory.md §7.2)")                                                                 \
    B(thin_slab_spread, true, "rtsss",                                                                             \
      "with thin_slab, the far side's light spread as a slab of the part's thickness transmits it (multipole "     \
      "diffusion, about the thickness wide; docs/theory.md §7.2); false spreads it as the half-space's profile")  \
    B(thin_slab_incidence, true, "rtsss",                                                                          \
      "with thin_slab and the dielectric interface, a far-side hit's light weighted by its direction there: a "    \
      "beam refracted in along the normal goes deeper than diffuse light and more of it gets through (diffusion: "\
      "the depth plus the extrapolation length; docs/theory.md §7.2); diffuse light is unchanged")                 \
    B(near_side_incidence, true, "rtsss",                                                                          \
      "with the dielectric interface, the profile's light weighted by the directions it enters and leaves by: a "  \
      "beam refracted in along the normal first scatters deeper than diffuse light and less of it comes back "     \
      "(diffusion: 1 / (1 + s mu); docs/theory.md §5.5); diffuse light is unchanged")                              \
    B(gap_detour, true, "rtsss",                                                                                   \
      "probe hits reached from the shading point only through air (a concave part) weighted by the profile at "    \
      "the chord plus the way round through the medium (docs/theory.md §7.4); one more traversal per probe hit "  \
      "and one per gap, measured 1.1-1.3x the render time on the CPU and 2.2-4.5x on the GPU's trace lookup "     \
      "(bench/RESULTS.md)")                                                                                        \
    E(interface, InterfaceModel, diffuse, kInterfaceNames, "rtsss, randomwalk",                                    \
      "the surface of a subsurface object: `diffuse` or `dielectric`; with randomwalk only, `index_matched` (no "  \
      "interface at all), `smooth_dielectric` (Fresnel reflection and refraction, delta lobes) or "                \
      "`rough_dielectric` (GGX of the material's roughness, reflection and refraction)")                           \
    I(max_scatter, 100000, 1, 100000000, "randomwalk", "scattering events before a path is dropped")               \
    B(rtxcr_ss_uniform, false, "rtsss", "single scattering by N uniform steps weighted L/(N+1), then / N")         \
    B(rtxcr_probe_axis, false, "rtsss", "one probe axis (normal or camera-facing, probability 1/2 each), no MIS")  \
    B(rtxcr_first_hit, false, "rtsss", "first probe hit only, rejected on other mesh parts")                       \
    B(rtxcr_center_light, false, "rtsss", "probe hits reuse the centre point's light direction and shadow")        \
    B(rtxcr_no_fresnel, false, "rtsss", "no Fresnel at entry or exit")

// Options read when the scene's materials are prepared (prepare_material).
#define RTSSS_MATERIAL_OPTIONS(B, I, F, E)                                                                         \
    F(max_radius, 0.0, 0.0, "rtsss",                                                                              \
      "probe radius in scene units (0: the profile's own r_max; beyond 64 d, the profile's support, taken there)") \
    E(profile_fit, ProfileFit, diffuse_transmission_mfp, kProfileFitNames, "rtsss",                                \
      "the Christensen-Burley scaling fit: `diffuse_transmission_mfp`, `perpendicular_mfp` or `searchlight_dmfp`") \
    B(interface_spread, true, "rtsss",                                                                             \
      "the `dielectric` interface's profile as wide as the medium behind it spreads light (about twice the fit's " \
      "at ior 1.4; docs/theory.md §3.3); off: the fit's own width")

// Options of the render loop and the backends.
#define RTSSS_BACKEND_OPTIONS(B, I, F, E)                                                                          \
    E(tracer, CpuTracer, embree, kTracerNames, "all",                                                              \
      "CPU ray tracer: `embree`, or `bvh` (the GPU backend's BVH traversed on the CPU)")                           \
    E(device, Device, cpu, kDeviceNames, "all", "`cpu`, or `cuda` (the same integrators on the GPU)")              \
    E(bvh_builder, BvhBuilder, sah, kBvhBuilderNames, "all (cuda, `tracer=\"bvh\"`)",                              \
      "who builds the GPU BVH: `sah` (our binned SAH builder) or `embree` (Embree's `rtcBuildBVH`, high quality "  \
      "with spatial splits); the same node layout either way")                                                     \
    E(bvh_layout, BvhLayout, bvh2, kBvhLayoutNames, "all (cuda, `tracer=\"bvh\"`)",                               \
      "the GPU BVH's nodes: `bvh2` (two children, 64 bytes) or `cwbvh` (eight children with 8-bit quantized "      \
      "boxes, 80 bytes; Ylitie et al. 2017); the same hits, so the same image, either way (save exact "            \
      "ties)")                                                                                                     \
    B(count_queries, false, "all (cuda)",                                                                          \
      "after the timed passes, one untimed pass that counts the traversal queries (closest-hit, shadow, probe) "   \
      "into the render's stats")                                                                                   \
    F(adaptive_threshold, 0.0, 0.0, "all",                                                                         \
      "adaptive sampling: a pixel stops once its relative noise, estimated from its samples' variance, and its "  \
      "neighbours' are below this (e.g. 0.02; 0: off; docs/renderer.md, \"Adaptive sampling\")")                  \
    I(adaptive_min_spp, 0, 0, 1000000, "all",                                                                      \
      "adaptive sampling: passes every pixel gets before it may stop (0: spp / 8, at least 16)")                   \
    I(first_pass, 0, 0, 1000000000, "all",                                                                         \
      "the index of the first pass: a render of passes [first_pass, first_pass + spp), each pass its own random "  \
      "stream, so that renders of disjoint ranges merge exactly (docs/farm.md; rtsss render --batch)")

// ---------------------------------------------------------------- the structs
#define RTSSS_FIELD_B(name, def, applies, doc) bool name = def;
#define RTSSS_FIELD_I(name, def, lo, hi, applies, doc) int name = def;
#define RTSSS_FIELD_F(name, def, lo, applies, doc) float name = float(def);
#define RTSSS_FIELD_E(name, Type, def, names, applies, doc) Type name = Type::def;

// What the integrators read (passed by value to the GPU kernels).
struct IntegratorOptions {
    IntegratorType type = IntegratorType::rtsss;
    RTSSS_INTEGRATOR_OPTIONS(RTSSS_FIELD_B, RTSSS_FIELD_I, RTSSS_FIELD_F, RTSSS_FIELD_E)
    // True when any rtxcr_* study switch is on: the render then runs the
    // study instantiation of the integrator (integrator.h, RtxcrStudy).
    RTSSS_HD bool any_rtxcr() const {
        return rtxcr_ss_uniform || rtxcr_probe_axis || rtxcr_first_hit || rtxcr_center_light || rtxcr_no_fresnel;
    }
};

struct MaterialOptions {
    RTSSS_MATERIAL_OPTIONS(RTSSS_FIELD_B, RTSSS_FIELD_I, RTSSS_FIELD_F, RTSSS_FIELD_E)
};

struct BackendOptions {
    RTSSS_BACKEND_OPTIONS(RTSSS_FIELD_B, RTSSS_FIELD_I, RTSSS_FIELD_F, RTSSS_FIELD_E)
};

// Everything a render takes besides the scene.
struct RenderSettings {
    IntegratorOptions integrator;
    MaterialOptions material;
    BackendOptions backend;
    int spp = 16;
    uint64_t seed = 0;
    int threads = 0;  // 0: all cores
};

// Limits shared by every front end (scene files, Python, the CLI, the core).
inline constexpr int kMaxResolution = 16384;           // pixels per side
inline constexpr int64_t kMaxPixels = int64_t(1) << 27;  // width * height
inline constexpr int kMaxSpp = 1000000;
inline constexpr int kMaxThreads = 4096;

// World-space bounds, checked by every front end (docs/scene.md, "Limits", derives them). Float32 ray
// tracing fails long before float32's 3.4e38. The tightest product is a triangle's normal and area,
// normalize(cross(e1, e2)): its squared length is a fourth power of the edge length, infinite past
// 1.36e9 m (measured: a plane of 1e9 m edges lost its shading normal, with Embree and with our BVH). With
// every coordinate within B, an edge or any distance in the scene is at most 2 sqrt(3) B, so B = 1e8 m
// keeps that fourth power at 1.5e34, four orders inside; the intersection's third powers, Embree's
// |origin| <= 1.8e18 and the squared distances are then far inside too. (1e8 m is 16 Earth radii: a
// scene in astronomical units must be rescaled. A small part far from the origin loses precision first:
// the ray offset is 1e-5 of the coordinate.)
inline constexpr float kMaxCoordinate = 1e8f;      // |x|, |y|, |z| of every point, every size and radius (m)
// A subsurface material's probe ball reaches ~200 mean free paths (g = 0.9, colour 1), so with its mean free
// path (scale x scattering_color) at most a tenth of B a probe starts within ~2e9 m, where the probe's products
// (squared distances, the intersection's third powers; no fourth powers) stay far inside float32:
inline constexpr float kMaxMeanFreePath = 1e7f;
// Emitted radiance, irradiance, intensity and emission, after any strength: a pixel sums up to kMaxSpp
// samples, each an emitted value over a pdf that can be 1e-6, and an envmap's sampling table sums up to
// 2^27 texels, all in float32 (3.4e38); 1e20 leaves 1e6 of headroom past that (the Sun's radiance is 2e7).
inline constexpr float kMaxRadiance = 1e20f;

}  // namespace rtsss::render
