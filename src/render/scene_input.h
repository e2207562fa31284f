// Materials and lights as a scene describes them (the units of a scene file:
// degrees, unnormalised directions), the one set of material defaults, and
// their preparation for rendering: validation, then what the integrators
// read (for a subsurface material its volume coefficients and diffusion
// profiles, profile.h). Front ends (the Python binding, a C++ program) fill
// a MaterialDesc or LightDesc and call prepare_*(); nothing else computes
// material or light data.
#pragma once

#include <string>

#include "options.h"
#include "scene.h"

namespace rtsss::render {

// The names of MaterialType's and LightType's values (scene.h), in order.
inline constexpr const char* kMaterialTypeNames[] = {"subsurface", "diffuse", "conductor", "plastic", "dielectric"};
inline constexpr int kMaterialTypes = int(sizeof(kMaterialTypeNames) / sizeof(kMaterialTypeNames[0]));
inline constexpr const char* kLightTypeNames[] = {"directional", "point", "spot", "sphere", "constant", "envmap",
                                                  "mesh"};

// The defaults of every material field, for every front end (the JSON
// schema reads them through rtsss._core.material_defaults()). The
// subsurface ones are the SDK's (rtsss::SubsurfaceMaterial, a skin).
struct MaterialDefaults {
    Spectrum diffuse_color = Spectrum(0.8f);
    Spectrum conductor_color = Spectrum(0.9f);
    float conductor_roughness = 0.3f;
    Spectrum plastic_color = Spectrum(0.5f);
    float plastic_roughness = 0.3f, plastic_ior = 1.5f;
    SubsurfaceMaterial subsurface;  // transmission_color, scattering_color, scale, anisotropy
    float subsurface_roughness = 0.4f, subsurface_ior = 1.4f;
    float dielectric_roughness = 0.f, dielectric_ior = 1.5f;  // glass; attenuation: none (colour 1 over 1 unit)
};
inline constexpr MaterialDefaults kMaterialDefaults{};

// What a scene says of one material. `texture`, where set, replaces `color`
// (diffuse) or transmission_color (subsurface) where the mesh has UVs; its
// `image` indexes the scene's images.
struct MaterialDesc {
    MaterialType type = MaterialType::diffuse;
    Spectrum color = kMaterialDefaults.diffuse_color;  // diffuse, conductor (F0), plastic
    SubsurfaceMaterial sss;                            // subsurface
    float roughness = kMaterialDefaults.subsurface_roughness;
    float ior = kMaterialDefaults.subsurface_ior;
    Texture texture;
    // dielectric: what is left of light after attenuation_distance (scene units) inside, per channel
    Spectrum attenuation_color = Spectrum(1.f);
    float attenuation_distance = 1.f;
};

// The defaults of a material of this type.
MaterialDesc default_material(MaterialType type);

// Validates d and computes what the integrators read (a subsurface
// material's albedo map follows the interface of rs.integrator: see
// mapping_ior in options.h). Throws
// std::invalid_argument naming `path` and the field, e.g.
// "materials[2].scattering_color[1]: -1 is out of range: expected finite, > 0".
Material prepare_material(const MaterialDesc& d, const RenderSettings& rs, const std::string& path);

// What a scene says of one light (mesh lights come from a mesh's emission,
// not from here). `color` is the irradiance (directional), intensity (point,
// spot) or radiance (sphere, constant) by type.
struct LightDesc {
    LightType type = LightType::point;
    Vec3 position, direction;  // direction: the way light travels, any length > 0
    Spectrum color;
    float radius = 0.f;                             // sphere
    float cone_angle = 30.f, falloff_angle = 5.f;   // spot, degrees
    Texture image;                                  // envmap (image indexes the scene's images)
    float strength = 1.f, rotation = 0.f;           // envmap: radiance multiplier; degrees about +Y
};

// Validates d and converts it to what the integrators read (unit
// directions, cosines of the spot's cone, radians). Throws
// std::invalid_argument naming `path` and the field.
Light prepare_light(const LightDesc& d, const std::string& path);

// The world-space bound of options.h: `v` finite and within +-kMaxCoordinate, or std::invalid_argument
// naming `path`, the value and the bound. Every front end's coordinates and lengths pass through it.
void check_coordinate(float v, const std::string& path);

}  // namespace rtsss::render
