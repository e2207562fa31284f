// The renderer's scene, flattened for the integrators: plain structs and raw
// pointers, so the same integrator source can run on the CPU and, copied to
// device memory, on the GPU. The host-side owner is SceneData (scene_data.h).
#pragma once

#include <rtsss/rtsss.h>

#include "tracer.h"

namespace rtsss::render {

RTSSS_HD inline int imin(int a, int b) { return a < b ? a : b; }
RTSSS_HD inline int imax(int a, int b) { return a > b ? a : b; }

// dielectric: a clear solid behind a GGX (smooth at roughness 0) interface of index `ior`, which reflects and
// refracts (microfacet.h's rough dielectric), absorbing inside by Beer-Lambert (its coeffs.sigma_a).
enum class MaterialType : int { subsurface = 0, diffuse = 1, conductor = 2, plastic = 3, dielectric = 4 };

struct Texture {
    const float* data = nullptr;  // RGB float, row-major, top row first
    int width = 0, height = 0;
    int image = -1;  // host side: index into SceneData::images

    RTSSS_HD bool valid() const { return data != nullptr; }
    // Bilinear lookup with wrap-around. OBJ convention: v points up, and the
    // image is stored top row first, so v = 1 is row 0 (glTF UVs are flipped
    // to this convention by the loader).
    RTSSS_HD Spectrum eval(float u, float v) const {
        const float x = (u - floorf(u)) * float(width) - 0.5f;
        const float y = (1.f - (v - floorf(v))) * float(height) - 0.5f;
        const float fx = floorf(x), fy = floorf(y);
        const float tx = x - fx, ty = y - fy;
        auto at = [&](int i, int j) {
            i = ((i % width) + width) % width;
            j = ((j % height) + height) % height;
            const float* p = data + 3 * (size_t(j) * size_t(width) + size_t(i));
            return Spectrum(p[0], p[1], p[2]);
        };
        const int i0 = int(fx), j0 = int(fy);
        return (1.f - ty) * ((1.f - tx) * at(i0, j0) + tx * at(i0 + 1, j0)) +
               ty * ((1.f - tx) * at(i0, j0 + 1) + tx * at(i0 + 1, j0 + 1));
    }
};

struct Material {
    MaterialType type = MaterialType::diffuse;
    Spectrum color = Spectrum(0.8f);  // diffuse / conductor F0 / plastic base / subsurface transmission_color
    Texture texture;                  // replaces `color` where the mesh has UVs
    float roughness = 0.4f;
    float ior = 1.4f;
    // Subsurface only: coefficients and profile from the material library.
    SubsurfaceMaterial sss;
    AlbedoMap albedo_map;              // colour -> albedo under the material's interface
    ThinSlabTable thin_slab;           // kappa_R, kappa_T under the same interface (thin_slab.h)
    SubsurfaceCoefficients coeffs;     // (a dielectric's: sigma_a = -ln(attenuation_color) / distance, the rest 0)
    DiffusionProfile profile;          // with single scattering subtracted
    DiffusionProfile profile_full;     // without
    ProfileLengthRow profile_length;   // the profile's widening behind the interface (1: none; profile_length.h)
    int profile_fit = 1;               // rtsss::ProfileFit
    float ss_scale = 1.f;              // single_scattering_diffuse_scale(anisotropy)
    FarEntry far_entry;                // the far side's incidence (far_entry.h; norm 0: none)
    NearEntry near_entry;              // the near side's incidence (near_entry.h; mean 0: none)
    // randomwalk's rough dielectric: the energy compensation of its lobes, at
    // kRoughNodes cosines uniform in [0, 1] (rough_interface_pair_solve,
    // microsurface.h; docs/theory.md §8): [0][0] the outside reflection's
    // factor for its outgoing direction (the specular layer), [0][1] and
    // [1][1] the transmission's factors for its outside and inside directions,
    // [1][0] the inside reflection's factor for each of its two directions. A
    // lobe between two directions takes the product of their factors, so the
    // interface stays reciprocal, and from every direction it carries the
    // energy the whole microsurface reflects or transmits. 1 for every other
    // interface.
    static constexpr int kRoughNodes = 17;
    float rough_compensation[2][2][kRoughNodes] = {};
    RTSSS_HD float rough_scale(int inside, int transmitted, float cos_o) const {
        return at_cosine(rough_compensation[inside][transmitted], cos_o);
    }
    // rtsss's dielectric interface of roughness > 0: what its specular layer
    // (compensated by [0][0], as the walk's) does not reflect, 1 - E(mu), at
    // kRoughNodes cosines, and its average t_d; the entry and exit weights
    // (SubsurfaceBoundary::rough_dielectric). t_d 0: smooth Fresnel instead.
    float spec_transmit[kRoughNodes] = {};
    float spec_t_d = 0.f;
    // Single scattering per unit albedo at entry cosine mu that leaves through
    // the interface, T_F(mu) (single_scattering_at_incidence with the
    // interface's ior, profile.h), at kRoughNodes cosines uniform in [0, 1]:
    // rtsss's dielectric interface, whose transmission ray refracts the view
    // (subsurface_probe.h, view_profile_scale).
    float ss_incidence[kRoughNodes] = {};
    float ss_normal = 0.f;  // T(1) without the interface: what the subtracted profile left out (times s alpha)
    RTSSS_HD float ss_at_incidence(float mu) const { return at_cosine(ss_incidence, mu); }
    // Linear interpolation of a table at kRoughNodes cosines uniform in [0, 1], at |c|.
    RTSSS_HD static float at_cosine(const float* table, float c) { return table_at_cosine(table, kRoughNodes, c); }
};

enum class LightType : int { directional = 0, point = 1, spot = 2, sphere = 3, constant = 4, envmap = 5, mesh = 6 };

struct Light {
    LightType type = LightType::point;
    Vec3 position, direction;  // direction: the way light travels (directional, spot axis)
    Spectrum color;            // irradiance / intensity / radiance, by type
    float radius = 0.f;
    float cos_cone = 0.f, cos_falloff_start = 1.f;  // spot
    // envmap: image, rotation and the sampling tables (marginal over rows,
    // conditional over columns within each row).
    Texture image;
    float strength = 1.f, rotation = 0.f;  // radiance multiplier; rotation in radians about +Y
    const float* marginal_cdf = nullptr;     // height + 1 entries
    const float* conditional_cdf = nullptr;  // height * (width + 1) entries
    float distribution_integral = 0.f;
    // mesh: triangles [first_triangle, first_triangle + triangle_count) of the
    // global emissive-triangle table, sampled by area.
    int first_triangle = 0, triangle_count = 0, cdf_offset = 0;
    float area = 0.f;
    bool two_sided = false;  // mesh: emits from both faces (else from the front, by winding)
};

// Global triangle data (all meshes concatenated).
struct SceneView {
    const float* positions = nullptr;   // 3 per vertex
    const float* normals = nullptr;     // 3 per vertex, or null
    const float* uvs = nullptr;         // 2 per vertex, or null
    const int* indices = nullptr;       // 3 per triangle (global vertex indices)
    const int* tri_material = nullptr;  // per triangle
    const int* tri_object = nullptr;    // per triangle
    const int* tri_light = nullptr;     // per triangle: index of its mesh light, or -1
    const unsigned char* tri_has_normals = nullptr;
    const unsigned char* tri_has_uvs = nullptr;
    const int* mesh_first_triangle = nullptr;  // per mesh (Embree geometry id)
    const Material* materials = nullptr;
    int material_count = 0;
    const Light* lights = nullptr;
    int light_count = 0;
    // Emissive triangles (global triangle ids) and their area CDF per light.
    const int* emissive_triangles = nullptr;
    const float* emissive_cdf = nullptr;
    const float* tri_emission = nullptr;  // 3 per triangle (radiance)
    // Camera.
    Vec3 cam_pos, cam_forward, cam_right, cam_up;
    float tan_half_fov = 0.f, aspect = 1.f;
    int width = 0, height = 0;
};

// ---------------------------------------------------------------- triangles and hits
RTSSS_HD inline Vec3 vertex(const SceneView& s, int v) { return {s.positions[3 * v], s.positions[3 * v + 1], s.positions[3 * v + 2]}; }
RTSSS_HD inline float triangle_area(const SceneView& s, int tri) {
    const Vec3 a = vertex(s, s.indices[3 * tri]), b = vertex(s, s.indices[3 * tri + 1]), c = vertex(s, s.indices[3 * tri + 2]);
    return 0.5f * length(cross(b - a, c - a));
}
RTSSS_HD inline Vec3 triangle_normal(const SceneView& s, int tri) {
    const Vec3 a = vertex(s, s.indices[3 * tri]), b = vertex(s, s.indices[3 * tri + 1]), c = vertex(s, s.indices[3 * tri + 2]);
    return normalize(cross(b - a, c - a));
}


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

}  // namespace rtsss::render
