// Materials as a scene describes them, their one set of defaults, and their
// preparation for rendering: validation, then the volume coefficients and
// the diffusion profiles a subsurface material needs (profile.h). Front ends
// (the Python binding, a C++ program) fill a MaterialDesc and call
// prepare_material(); nothing else computes material data.
#pragma once

#include <string>

#include "options.h"
#include "scene.h"

namespace rtsss::render {

// The names of MaterialType's values (scene.h), in order.
inline constexpr const char* kMaterialTypeNames[] = {"subsurface", "diffuse", "conductor", "plastic"};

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
};

// The defaults of a material of this type.
MaterialDesc default_material(MaterialType type);

// Validates d and computes what the integrators read. Throws
// std::invalid_argument naming `path` and the field, e.g.
// "materials[2].scattering_color[1]: -1 is out of range: expected finite, > 0".
Material prepare_material(const MaterialDesc& d, const MaterialOptions& opts, const std::string& path);

}  // namespace rtsss::render
