// The core-scene and options dicts into the renderer's types (scene_dict.h).
#include "scene_dict.h"

#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace nb = nanobind;

namespace rtsss::py {

using namespace rtsss::render;

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw std::invalid_argument(path + ": " + what); }

namespace {

using FloatArray = nb::ndarray<const float, nb::c_contig, nb::device::cpu>;
using IntArray = nb::ndarray<const int32_t, nb::c_contig, nb::device::cpu>;


nb::handle item(nb::handle d, const char* key, const std::string& path) {
    nb::dict dict = nb::cast<nb::dict>(d);
    if (!dict.contains(key)) fail(path, std::string("missing key '") + key + "'");
    return dict[key];
}
bool has(nb::handle d, const char* key) {
    nb::dict dict = nb::cast<nb::dict>(d);
    return dict.contains(key) && !dict[key].is_none();
}
float number(nb::handle d, const char* key, const std::string& path) {
    const float v = nb::cast<float>(item(d, key, path));
    if (!std::isfinite(v)) fail(path + "." + key, "not a finite number");
    return v;
}
Vec3 vec3(nb::handle d, const char* key, const std::string& path) {
    nb::handle h = item(d, key, path);
    if (nb::len(h) != 3) fail(path + "." + key, "expected 3 numbers");
    Vec3 v(nb::cast<float>(h[0]), nb::cast<float>(h[1]), nb::cast<float>(h[2]));
    if (!is_finite(v)) fail(path + "." + key, "not finite");
    return v;
}
std::vector<float> floats(nb::handle h, size_t cols, const std::string& path) {
    FloatArray a = nb::cast<FloatArray>(h);
    if (a.ndim() != 2 || a.shape(1) != cols) fail(path, "expected a float32 array of shape (N, " + std::to_string(cols) + ")");
    return std::vector<float>(a.data(), a.data() + a.size());
}
std::string str(nb::handle d, const char* key, const std::string& path) { return nb::cast<std::string>(item(d, key, path)); }

// Image (H, W, 3) float32 -> index into images.
Texture image(nb::handle h, std::vector<std::vector<float>>& images, const std::string& path) {
    FloatArray a = nb::cast<FloatArray>(h);
    if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) == 0 || a.shape(1) == 0)
        fail(path, "expected a float32 image of shape (H, W, 3)");
    Texture t;
    t.height = int(a.shape(0));
    t.width = int(a.shape(1));
    t.image = int(images.size());
    images.emplace_back(a.data(), a.data() + a.size());
    return t;
}

// A material dict (docs/core-scene.md) -> MaterialDesc; prepare_material
// (src/render/scene_input.h) validates it and computes the rest.
Material material(nb::handle d, const std::string& path, std::vector<std::vector<float>>& images,
                  const RenderSettings& rs) {
    const std::string type = str(d, "type", path);
    const MaterialType t = MaterialType(parse_choice(path + ".type", type, enum_names(kMaterialTypeNames)));
    MaterialDesc m = default_material(t);
    if (t == MaterialType::subsurface) {
        m.sss.transmission_color = vec3(d, "transmission_color", path);
        m.sss.scattering_color = vec3(d, "scattering_color", path);
        m.sss.scale = number(d, "scale", path);
        m.sss.anisotropy = number(d, "anisotropy", path);
        m.roughness = number(d, "roughness", path);
        m.ior = number(d, "ior", path);
        if (has(d, "transmission_texture")) m.texture = image(item(d, "transmission_texture", path), images, path + ".transmission_texture");
    } else if (t == MaterialType::dielectric) {
        m.ior = number(d, "ior", path);
        m.roughness = number(d, "roughness", path);
        m.attenuation_color = vec3(d, "attenuation_color", path);
        m.attenuation_distance = number(d, "attenuation_distance", path);
    } else {
        m.color = vec3(d, "color", path);
        if (t == MaterialType::diffuse && has(d, "texture")) m.texture = image(item(d, "texture", path), images, path + ".texture");
        if (t != MaterialType::diffuse) m.roughness = number(d, "roughness", path);
        if (t == MaterialType::plastic) m.ior = number(d, "ior", path);
    }
    return prepare_material(m, rs, path);
}

// A light dict (docs/core-scene.md) -> LightDesc; prepare_light
// (src/render/scene_input.h) validates it and converts its units.
Light light(nb::handle d, const std::string& path, std::vector<std::vector<float>>& images) {
    LightDesc L;
    L.type = LightType(parse_choice(path + ".type", str(d, "type", path), enum_names(kLightTypeNames)));
    switch (L.type) {
        case LightType::directional:
            L.direction = vec3(d, "direction", path);
            L.color = vec3(d, "irradiance", path);
            break;
        case LightType::spot:
            L.direction = vec3(d, "direction", path);
            L.cone_angle = number(d, "cone_angle", path);
            L.falloff_angle = number(d, "falloff_angle", path);
            [[fallthrough]];
        case LightType::point:
            L.position = vec3(d, "position", path);
            L.color = vec3(d, "intensity", path);
            break;
        case LightType::sphere:
            L.position = vec3(d, "center", path);
            L.radius = number(d, "radius", path);
            L.color = vec3(d, "radiance", path);
            break;
        case LightType::constant: L.color = vec3(d, "radiance", path); break;
        case LightType::envmap:
            L.image = image(item(d, "image", path), images, path + ".image");
            L.strength = number(d, "strength", path);
            L.rotation = number(d, "rotation", path);
            break;
        case LightType::mesh: break;  // refused by prepare_light
    }
    return prepare_light(L, path);
}

// The options dict -> RenderSettings, each value by its Python type (a bool
// is not taken for an integer), named and range-checked by the option table
// (src/render/options.h).
OptionValue option_value(nb::handle v, const std::string& name) {
    if (nb::isinstance<nb::bool_>(v)) return OptionValue::of(nb::cast<bool>(v));
    if (nb::isinstance<nb::int_>(v)) return OptionValue::of(nb::cast<long long>(v));
    if (nb::isinstance<nb::float_>(v)) return OptionValue::of(nb::cast<double>(v));
    if (nb::isinstance<nb::str>(v)) return OptionValue::of(nb::cast<std::string>(v));
    throw std::invalid_argument(name + " = " + nb::cast<std::string>(nb::repr(v)) + ": unsupported value type");
}

}  // namespace

RenderSettings settings(const nb::dict& o) {
    RenderSettings rs;
    for (auto [k, v] : o) {
        const std::string name = nb::cast<std::string>(k);
        set_option(rs, name, option_value(v, name));
    }
    check_settings(rs);
    return rs;
}

CameraInput camera_input(nb::handle cam) {
    CameraInput camera;
    camera.position = vec3(cam, "position", "camera");
    camera.look_at = vec3(cam, "look_at", "camera");
    camera.up = vec3(cam, "up", "camera");
    camera.fov = number(cam, "fov", "camera");
    camera.width = nb::cast<int>(item(cam, "width", "camera"));
    camera.height = nb::cast<int>(item(cam, "height", "camera"));
    return camera;
}

std::unique_ptr<SceneData> parse_scene(nb::dict core, const RenderSettings& rs) {
    const CameraInput camera = camera_input(item(core, "camera", "camera"));

    std::vector<std::vector<float>> images;
    std::vector<Material> materials;
    nb::list mats = nb::cast<nb::list>(item(core, "materials", "materials"));
    for (size_t i = 0; i < nb::len(mats); ++i) materials.push_back(material(mats[i], "materials[" + std::to_string(i) + "]", images, rs));
    std::vector<MeshInput> meshes;
    nb::list ms = nb::cast<nb::list>(item(core, "meshes", "meshes"));
    for (size_t i = 0; i < nb::len(ms); ++i) {
        const std::string path = "meshes[" + std::to_string(i) + "]";
        nb::handle md = ms[i];
        MeshInput mi;
        mi.positions = floats(item(md, "positions", path), 3, path + ".positions");
        IntArray idx = nb::cast<IntArray>(item(md, "indices", path));
        if (idx.ndim() != 2 || idx.shape(1) != 3) fail(path + ".indices", "expected an int32 array of shape (M, 3)");
        mi.indices.assign(idx.data(), idx.data() + idx.size());
        if (has(md, "normals")) mi.normals = floats(item(md, "normals", path), 3, path + ".normals");
        if (has(md, "uvs")) mi.uvs = floats(item(md, "uvs", path), 2, path + ".uvs");
        mi.material = nb::cast<int>(item(md, "material", path));
        mi.object = has(md, "object") ? nb::cast<int>(item(md, "object", path)) : int(i);
        mi.emission = has(md, "emission") ? vec3(md, "emission", path) : Spectrum(0.f);
        if (has(md, "two_sided")) {
            nb::handle f = item(md, "two_sided", path);
            if (!nb::isinstance<nb::bool_>(f)) fail(path + ".two_sided", "expected true or false");
            mi.two_sided = nb::cast<bool>(f);
        }
        meshes.push_back(std::move(mi));
    }
    std::vector<Light> lights;
    nb::list ls = nb::cast<nb::list>(item(core, "lights", "lights"));
    for (size_t i = 0; i < nb::len(ls); ++i) lights.push_back(light(ls[i], "lights[" + std::to_string(i) + "]", images));

    const BvhBuilder builder = rs.backend.bvh_builder;
    const BvhLayout layout = rs.backend.bvh_layout;
    nb::gil_scoped_release release;
    auto scene = std::make_unique<SceneData>(camera, std::move(materials), meshes, std::move(lights), std::move(images));
    scene->bvh_builder = builder;
    scene->bvh_layout = layout;
    return scene;
}

}  // namespace rtsss::py
