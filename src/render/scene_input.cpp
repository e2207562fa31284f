#include "scene_input.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>

namespace rtsss::render {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
    throw std::invalid_argument(path + ": " + what);
}

void check_finite(float v, const std::string& path) {
    if (!std::isfinite(v)) fail(path, "not a finite number");
}

std::string show(float v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", double(v));
    return b;
}

}  // namespace

void check_coordinate(float v, const std::string& path) {
    check_finite(v, path);
    if (!(fabsf(v) <= kMaxCoordinate))
        fail(path, show(v) + " is out of range: expected a coordinate within +-" + show(kMaxCoordinate) + " m");
}

namespace {

// Walks per cosine and side of a rough_dielectric interface's energy compensation (rough_interface_scales,
// microsurface.h): the multiply reflected fraction R2 to about sqrt(R2 / kRoughWalks), at most 0.006; and the
// quadrature of the lobes' own albedos, whose midpoint rule meets the edge of total internal reflection (64
// x 64 was 0.003 off there, 128 x 128 under 0.0005).
constexpr int kRoughWalks = 16384;
constexpr int kRoughQuadrature = 128;

// Material::rough_compensation for a rough_dielectric interface of this roughness and ior: the cosines and
// sides in parallel, each from a stream of its own (so the same at any thread count), and kept for the
// process, as a Session or a sweep builds the same material again and again.
using RoughTable = float[2][2][Material::kRoughNodes];
// The walk's compensation factors (out) and the whole microsurface's reflectance from outside at the same
// cosines (reflect_out), cached per (roughness, ior).
void rough_interface_table(float roughness, float ior, RoughTable& out, float reflect_out[Material::kRoughNodes]) {
    constexpr int N = Material::kRoughNodes;
    struct Entry { RoughTable v; float r_out[N]; };  // (arrays in a struct, which the map can copy)
    static std::mutex mutex;
    static std::map<std::pair<float, float>, Entry> cache;
    const std::pair<float, float> key(roughness, ior);
    {
        std::lock_guard<std::mutex> lock(mutex);
        const auto it = cache.find(key);
        if (it != cache.end()) {
            std::memcpy(out, it->second.v, sizeof(RoughTable));
            std::memcpy(reflect_out, it->second.r_out, sizeof(it->second.r_out));
            return;
        }
    }
    const GGX ggx(roughness_to_alpha(roughness));
    float Kr[2][N][N], Kt[2][N][N], R_true[2][N];
    tbb::parallel_for(0, 2 * N, [&](int j) {
        const int side = j / N, i = j % N;
        const float mu = fmaxf(float(i) / float(N - 1), 0.02f);
        rough_interface_pair_row<N>(ggx, side == 0 ? ior : 1.f / ior, mu, kRoughWalks, uint64_t(j), kRoughQuadrature,
                                    Kr[side][i], Kt[side][i], R_true[side][i]);
    });
    RoughPairFactors<N> f;
    rough_interface_pair_solve<N>(Kr, Kt, R_true, f);
    Entry e;
    for (int i = 0; i < N; ++i) {
        e.v[0][0][i] = f.reflect_out_direct[i];
        e.v[0][1][i] = f.transmit_out[i];
        e.v[1][0][i] = f.reflect_in[i];
        e.v[1][1][i] = f.transmit_in[i];
        e.r_out[i] = R_true[0][i];
    }
    std::memcpy(out, e.v, sizeof(RoughTable));
    std::memcpy(reflect_out, e.r_out, sizeof(e.r_out));
    std::lock_guard<std::mutex> lock(mutex);
    cache.emplace(key, e);
}

// The emitted bound of options.h: an emitted quantity at most kMaxRadiance.
void check_emitted(Spectrum c, const std::string& path) {
    for (int i = 0; i < 3; ++i) {
        check_finite(c[i], path);
        if (!(c[i] <= kMaxRadiance))
            fail(path + "[" + std::to_string(i) + "]",
                 show(c[i]) + " is out of range: expected at most " + show(kMaxRadiance));
    }
}

// The subsurface part: the albedo map of its interface and the coefficients
// (material.h), both profiles (with and without the single-scattered part
// subtracted, profile.h), and a probe radius wide enough for every colour a
// texture may give.
void prepare_subsurface(Material& m, const MaterialOptions& opts, const IntegratorOptions& io, const std::string& path) {
    const InterfaceModel iface = io.interface;
    const MaterialCheck c = validate(m.sss);
    if (!c.ok())
        fail(path + "." + c.field_name() + (c.channel >= 0 ? "[" + std::to_string(c.channel) + "]" : ""),
             std::to_string(c.value) + " is out of range: expected " + c.expected());
    for (int i = 0; i < 3; ++i)
        if (!(m.sss.scale * m.sss.scattering_color[i] <= kMaxMeanFreePath))
            fail(path + ".scattering_color[" + std::to_string(i) + "]",
                 "the mean free path scale x scattering_color = " + show(m.sss.scale * m.sss.scattering_color[i]) +
                     " m is out of range: expected at most " + show(kMaxMeanFreePath) + " m");
    if (!(opts.max_radius <= kMaxCoordinate))
        fail("max_radius", show(opts.max_radius) + " is out of range: expected at most " + show(kMaxCoordinate) + " m");
    m.color = m.sss.transmission_color;
    const ProfileFit fit = opts.profile_fit;
    m.profile_fit = int(fit);
    const float r_max = opts.max_radius;
    m.albedo_map = make_albedo_map(mapping_ior(iface, m.ior), m.sss.anisotropy,
                                   mapping_roughness(iface, io.type, m.roughness));
    m.thin_slab = make_thin_slab_table(mapping_ior(iface, m.ior), m.sss.anisotropy);
    for (int i = 0; i < Material::kRoughNodes; ++i)
        m.ss_incidence[i] = single_scattering_at_incidence(float(i) / float(Material::kRoughNodes - 1),
                                                           m.sss.anisotropy, mapping_ior(iface, m.ior));
    m.ss_normal = single_scattering_at_incidence(1.f, m.sss.anisotropy);
    for (auto& side : m.rough_compensation)
        for (auto& lobe : side)
            for (float& v : lobe) v = 1.f;
    // rtsss's dielectric over a rough layer (not the rtxcr study's diffuse boundary): the layer's factor only,
    // [0][0], and what it does not reflect as the entry and exit (Integrator::boundary); its probes keep the
    // other factors at 1 (rough_boundary<false>).
    const bool method_rough = iface == InterfaceModel::dielectric && io.type == IntegratorType::rtsss &&
                              !io.rtxcr_no_fresnel && m.roughness > 0.f && m.ior != 1.f;
    if (iface == InterfaceModel::rough_dielectric || method_rough) {
        RoughTable t;
        float reflect_out[Material::kRoughNodes];
        rough_interface_table(m.roughness, m.ior, t, reflect_out);
        if (iface == InterfaceModel::rough_dielectric) {
            std::memcpy(m.rough_compensation, t, sizeof(RoughTable));
        } else {
            for (int i = 0; i < Material::kRoughNodes; ++i) {
                m.rough_compensation[0][0][i] = t[0][0][i];
                m.spec_transmit[i] = 1.f - reflect_out[i];
            }
            m.spec_t_d = rough_transmittance_average(m.spec_transmit, Material::kRoughNodes);
        }
    }
    m.coeffs = compute_coefficients(m.sss, m.albedo_map);
    // The far side's and the near side's incidence (far_entry.h, near_entry.h; a texture keeps its material's),
    // through the boundary Integrator::boundary gives the method's dielectric: the rough layer's
    // transmittance, or Fresnel's.
    if (io.type == IntegratorType::rtsss && !io.any_rtxcr() && iface == InterfaceModel::dielectric) {
        const SubsurfaceBoundary b =
            m.spec_t_d > 0.f
                ? SubsurfaceBoundary::rough_dielectric(m.ior, m.spec_transmit, Material::kRoughNodes, m.spec_t_d)
                : SubsurfaceBoundary::dielectric(m.ior);
        if (io.thin_slab && io.thin_slab_incidence) m.far_entry = make_far_entry(b, m.thin_slab.extrapolation);
        if (io.near_side_incidence) m.near_entry = make_near_entry(b, m.coeffs.albedo, m.sss.anisotropy);
    }
    m.ss_scale = single_scattering_diffuse_scale(m.sss.anisotropy);
    // The profile spreads as far as the medium behind the interface carries light (profile_length.h); the
    // rtxcr study keeps RTXCR's profile, and without an interface (mapping ior 1) the row is 1.
    if (io.type == IntegratorType::rtsss && !io.any_rtxcr() && opts.interface_spread)
        m.profile_length = make_profile_length_row(mapping_ior(iface, m.ior), m.sss.anisotropy);
    m.profile = make_diffusion_profile(m.coeffs, fit, true, 0.999f, r_max, m.ss_scale, &m.profile_length);
    m.profile.subtracted_scale = subtracted_profile_scale(m.profile);
    m.profile.subtracted_per_albedo = m.ss_scale * m.ss_normal;
    m.profile_full = make_diffusion_profile(m.coeffs, fit, false, 0.999f, r_max, 1.f, &m.profile_length);
    // Textured materials: a radius that covers the widest colour of the texture too.
    if (m.texture.image >= 0 && r_max <= 0.f) {
        SubsurfaceMaterial wide = m.sss;
        wide.transmission_color = Spectrum(1.f);
        const float r = make_diffusion_profile(compute_coefficients(wide, m.albedo_map), fit, false, 0.999f, 0.f, 1.f,
                                               &m.profile_length).r_max;
        m.profile.r_max = m.profile_full.r_max = fmaxf(m.profile.r_max, r);
    }
}

}  // namespace

MaterialDesc default_material(MaterialType type) {
    const MaterialDefaults& D = kMaterialDefaults;
    MaterialDesc d;
    d.type = type;
    switch (type) {
        case MaterialType::subsurface:
            d.sss = D.subsurface;
            d.color = D.subsurface.transmission_color;
            d.roughness = D.subsurface_roughness;
            d.ior = D.subsurface_ior;
            break;
        case MaterialType::diffuse: d.color = D.diffuse_color; break;
        case MaterialType::conductor:
            d.color = D.conductor_color;
            d.roughness = D.conductor_roughness;
            break;
        case MaterialType::plastic:
            d.color = D.plastic_color;
            d.roughness = D.plastic_roughness;
            d.ior = D.plastic_ior;
            break;
        case MaterialType::dielectric:
            d.color = Spectrum(1.f);
            d.roughness = D.dielectric_roughness;
            d.ior = D.dielectric_ior;
            break;
    }
    return d;
}

Material prepare_material(const MaterialDesc& d, const RenderSettings& rs, const std::string& path) {
    Material m;
    m.type = d.type;
    m.color = d.color;
    m.texture = d.texture;
    m.roughness = d.roughness;
    m.ior = d.ior;
    check_finite(d.roughness, path + ".roughness");
    check_finite(d.ior, path + ".ior");
    if (!(d.roughness >= 0.f && d.roughness <= 1.f)) fail(path + ".roughness", "must be in [0, 1]");
    if (!(d.ior >= 1.f && d.ior <= 3.f)) fail(path + ".ior", "must be in [1, 3]");
    for (int i = 0; i < 3; ++i) check_finite(d.color[i], path + ".color");
    if (d.type == MaterialType::subsurface) {
        m.sss = d.sss;
        // (A dielectric of ior exactly 1 is no interface: the GGX sampler passes light straight through,
        // microfacet.h, and the walk takes it as index_matched, Integrator::walk_interface.)
        prepare_subsurface(m, rs.material, rs.integrator, path);
    }
    if (d.type == MaterialType::dielectric) {
        const float dist = d.attenuation_distance;
        check_finite(dist, path + ".attenuation_distance");
        if (!(dist > 0.f)) fail(path + ".attenuation_distance", show(dist) + " is out of range: expected > 0");
        for (int i = 0; i < 3; ++i) {
            const float c = d.attenuation_color[i];
            const std::string at = path + ".attenuation_color[" + std::to_string(i) + "]";
            check_finite(c, at);
            if (!(c > 0.f && c <= 1.f)) fail(at, show(c) + " is out of range: expected in (0, 1] (1: no absorption)");
            m.coeffs.sigma_a[i] = m.coeffs.sigma_t[i] = -logf(c) / dist;
        }
    }
    return m;
}

Light prepare_light(const LightDesc& d, const std::string& path) {
    Light L;
    L.type = d.type;
    L.color = d.color;
    // The names of docs/core-scene.md (the same as the JSON scene's).
    const bool sphere = d.type == LightType::sphere;
    const char* color_key = d.type == LightType::directional                          ? ".irradiance"
                            : (d.type == LightType::point || d.type == LightType::spot) ? ".intensity"
                                                                                       : ".radiance";
    if (d.type != LightType::envmap) check_emitted(d.color, path + color_key);
    auto unit = [&](Vec3 v, const char* field) {
        if (!is_finite(v) || !(length(v) > 0.f)) fail(path + "." + field, "expected a finite, non-zero direction");
        return normalize(v);
    };
    switch (d.type) {
        case LightType::directional: L.direction = unit(d.direction, "direction"); break;
        case LightType::spot:
            L.direction = unit(d.direction, "direction");
            L.cos_cone = std::cos(d.cone_angle * kPi / 180.f);
            L.cos_falloff_start = std::cos(fmaxf(d.cone_angle - d.falloff_angle, 0.f) * kPi / 180.f);
            [[fallthrough]];
        case LightType::point:
        case LightType::sphere:
            for (int i = 0; i < 3; ++i)
                check_coordinate(d.position[i], path + (sphere ? ".center[" : ".position[") + std::to_string(i) + "]");
            L.position = d.position;
            if (!sphere) break;
            L.radius = d.radius;
            if (!(L.radius > 0.f) || !std::isfinite(L.radius)) fail(path + ".radius", "must be > 0");
            check_coordinate(d.radius, path + ".radius");
            break;
        case LightType::constant: break;
        case LightType::envmap:
            check_finite(d.strength, path + ".strength");
            if (!(d.strength >= 0.f && d.strength <= kMaxRadiance))
                fail(path + ".strength", show(d.strength) + " is out of range: expected in [0, " + show(kMaxRadiance) + "]");
            L.image = d.image;
            L.strength = d.strength;
            check_finite(d.rotation, path + ".rotation");
            // Reduced first: 1.7e38 degrees times pi overflowed to inf, and cos(inf) made NaN directions.
            L.rotation = float(std::fmod(double(d.rotation), 360.0)) * kPi / 180.f;
            break;
        case LightType::mesh: fail(path + ".type", "mesh lights come from a mesh's emission, not from a light");
    }
    return L;
}

}  // namespace rtsss::render
