#include "scene_data.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "options.h"
#include "scene_input.h"

namespace rtsss::render {

namespace {

std::string at(const char* what, size_t i) { return std::string(what) + "[" + std::to_string(i) + "]"; }

[[noreturn]] void fail_at(const std::string& path, const std::string& what) {
    throw std::invalid_argument(path + ": " + what);
}

// The limits every front end shares (options.h), and a view that exists.
void check_camera(const CameraInput& cam) {
    const std::string res_range = " is out of range [1, " + std::to_string(kMaxResolution) + "]";
    if (cam.width < 1 || cam.width > kMaxResolution) fail_at("camera.width", std::to_string(cam.width) + res_range);
    if (cam.height < 1 || cam.height > kMaxResolution) fail_at("camera.height", std::to_string(cam.height) + res_range);
    if (int64_t(cam.width) * int64_t(cam.height) > kMaxPixels)
        fail_at("camera", std::to_string(cam.width) + " x " + std::to_string(cam.height) + " is more than " +
                           std::to_string(kMaxPixels) + " pixels");
    if (!(cam.fov > 0.f && cam.fov < 180.f)) fail_at("camera.fov", "must be in (0, 180)");
    for (int i = 0; i < 3; ++i) {
        check_coordinate(cam.position[i], at("camera.position", size_t(i)));
        check_coordinate(cam.look_at[i], at("camera.look_at", size_t(i)));
    }
    const Vec3 fwd = cam.look_at - cam.position;
    if (!(length(fwd) > 0.f) || !(length(cross(fwd, cam.up)) > 0.f)) fail_at("camera", "degenerate view (look_at = position, or up parallel to the view)");
}

// Marginal (rows) and conditional (columns) CDFs of luminance * sin(theta).
void build_env_tables(Light& L, std::vector<float>& marginal, std::vector<float>& conditional) {
    const int W = L.image.width, H = L.image.height;
    conditional.assign(size_t(H) * size_t(W + 1), 0.f);
    marginal.assign(size_t(H) + 1, 0.f);
    std::vector<double> row_sum(size_t(H), 0.0);
    for (int y = 0; y < H; ++y) {
        const double st = std::sin(kPi * (double(y) + 0.5) / double(H));
        double acc = 0.0;
        std::vector<double> cum(size_t(W) + 1, 0.0);
        for (int x = 0; x < W; ++x) {
            const float* p = L.image.data + 3 * (size_t(y) * size_t(W) + size_t(x));
            const double lum = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
            acc += std::max(lum, 0.0) * st;
            cum[size_t(x) + 1] = acc;
        }
        row_sum[size_t(y)] = acc;
        float* c = conditional.data() + size_t(y) * size_t(W + 1);
        for (int x = 0; x <= W; ++x) c[x] = acc > 0.0 ? float(cum[size_t(x)] / acc) : float(x) / float(W);
        c[W] = 1.f;
    }
    double total = 0.0;
    for (double r : row_sum) total += r;
    double acc = 0.0;
    for (int y = 0; y < H; ++y) {
        acc += row_sum[size_t(y)];
        marginal[size_t(y) + 1] = total > 0.0 ? float(acc / total) : float(y + 1) / float(H);
    }
    marginal[size_t(H)] = 1.f;
    L.marginal_cdf = marginal.data();
    L.conditional_cdf = conditional.data();
    L.distribution_integral = float(total);
}

}  // namespace

SceneData::SceneData(const CameraInput& cam, std::vector<Material> mats, const std::vector<MeshInput>& meshes,
                     std::vector<Light> ls, std::vector<std::vector<float>> imgs)
    : materials(std::move(mats)), lights(std::move(ls)), images(std::move(imgs)), camera(cam) {
    check_camera(cam);
    if (materials.empty()) throw std::invalid_argument("materials: at least one material is required");
    for (size_t i = 0; i < materials.size(); ++i) bind_image(materials[i].texture, at("materials", i) + ".texture");
    // The single-scattering tables of the subsurface profiles (one per material).
    ss_tables.resize(materials.size());
    for (size_t i = 0; i < materials.size(); ++i) {
        Material& m = materials[i];
        if (m.type != MaterialType::subsurface) continue;
        build_single_scattering_table(ss_tables[i], m.coeffs.g);
        m.profile.ss_table = m.profile_full.ss_table = &ss_tables[i];
    }
    for (size_t i = 0; i < lights.size(); ++i) {
        Light& L = lights[i];
        bind_image(L.image, at("lights", i) + ".image");
        if (L.type != LightType::envmap || !L.image.data) continue;
        const size_t n = size_t(L.image.width) * size_t(L.image.height) * 3;
        for (size_t k = 0; k < n; ++k)
            if (!(L.image.data[k] >= 0.f && double(L.image.data[k]) * double(L.strength) <= double(kMaxRadiance)))
                throw std::invalid_argument(at("lights", i) + ".image: a texel times strength is negative, not finite "
                                            "or above 1e20 (options.h, kMaxRadiance)");
    }
    if (meshes.empty()) throw std::invalid_argument("meshes: the scene has no geometry");
    for (size_t m = 0; m < meshes.size(); ++m) add_mesh(meshes[m], at("meshes", m));
    // Sampling tables of the environment maps (reserved: the lights point into them).
    env_tables.reserve(2 * lights.size());
    for (size_t i = 0; i < lights.size(); ++i) {
        Light& L = lights[i];
        if (L.type == LightType::envmap) {
            env_tables.emplace_back();
            env_tables.emplace_back();
            build_env_tables(L, env_tables[env_tables.size() - 2], env_tables.back());
        }
    }
}

void SceneData::bind_image(Texture& t, const std::string& what) {
    if (t.image < 0) return;
    if (size_t(t.image) >= images.size() || images[size_t(t.image)].size() != size_t(t.width) * size_t(t.height) * 3)
        throw std::invalid_argument(what + ": image size does not match its width and height");
    t.data = images[size_t(t.image)].data();
}

void SceneData::add_mesh(const MeshInput& mi, const std::string& path) {
    const size_t nv = mi.positions.size() / 3, nt = mi.indices.size() / 3;
    if (nt == 0) throw std::invalid_argument(path + ".indices: no triangles");
    if (mi.material < 0 || size_t(mi.material) >= materials.size())
        throw std::invalid_argument(path + ".material = " + std::to_string(mi.material) +
                                    " is not a material index (have " + std::to_string(materials.size()) + ")");
    if (!mi.normals.empty() && mi.normals.size() != mi.positions.size())
        throw std::invalid_argument(path + ".normals: expected one normal per vertex");
    if (!mi.uvs.empty() && mi.uvs.size() / 2 != nv) throw std::invalid_argument(path + ".uvs: expected one uv per vertex");
    for (float v : mi.positions) check_coordinate(v, path + ".positions");
    for (int i = 0; i < 3; ++i)
        if (!(mi.emission[i] >= 0.f && mi.emission[i] <= kMaxRadiance))
            throw std::invalid_argument(path + ".emission: expected in [0, 1e20] (options.h, kMaxRadiance)");
    const int v0 = int(positions.size() / 3);
    const int first_tri = int(indices.size() / 3);
    mesh_first_vertex.push_back(v0);
    mesh_first_triangle.push_back(first_tri);
    positions.insert(positions.end(), mi.positions.begin(), mi.positions.end());
    if (mi.normals.empty()) normals.insert(normals.end(), mi.positions.size(), 0.f);
    else normals.insert(normals.end(), mi.normals.begin(), mi.normals.end());
    if (mi.uvs.empty()) uvs.insert(uvs.end(), 2 * nv, 0.f);
    else uvs.insert(uvs.end(), mi.uvs.begin(), mi.uvs.end());
    const bool emissive = mi.emission.x > 0.f || mi.emission.y > 0.f || mi.emission.z > 0.f;
    const int light_id = emissive ? int(lights.size()) : -1;
    for (size_t t = 0; t < nt; ++t) {
        for (int k = 0; k < 3; ++k) {
            const int idx = mi.indices[3 * t + size_t(k)];
            if (idx < 0 || size_t(idx) >= nv)
                throw std::invalid_argument(path + ".indices: index " + std::to_string(idx) + " out of range for " +
                                            std::to_string(nv) + " vertices");
            indices.push_back(v0 + idx);
        }
        tri_material.push_back(mi.material);
        tri_object.push_back(mi.object);
        tri_light.push_back(light_id);
        tri_has_normals.push_back(mi.normals.empty() ? 0 : 1);
        tri_has_uvs.push_back(mi.uvs.empty() ? 0 : 1);
        tri_emission.push_back(mi.emission.x);
        tri_emission.push_back(mi.emission.y);
        tri_emission.push_back(mi.emission.z);
    }
    if (emissive) add_mesh_light(mi, path, first_tri, int(nt));
}

// The mesh light of triangles [first_tri, first_tri + count): sampled by
// area through a CDF over its triangles.
void SceneData::add_mesh_light(const MeshInput& mi, const std::string& path, int first_tri, int count) {
    Light ml;
    ml.type = LightType::mesh;
    ml.first_triangle = int(emissive_triangles.size());
    ml.cdf_offset = int(emissive_cdf.size());
    emissive_cdf.push_back(0.f);
    auto P = [&](int i) { return Vec3(positions[3 * size_t(i)], positions[3 * size_t(i) + 1], positions[3 * size_t(i) + 2]); };
    double area = 0.0;
    for (int tri = first_tri; tri < first_tri + count; ++tri) {
        const Vec3 a = P(indices[3 * size_t(tri)]), b = P(indices[3 * size_t(tri) + 1]), c = P(indices[3 * size_t(tri) + 2]);
        area += 0.5 * double(length(cross(b - a, c - a)));
        emissive_triangles.push_back(tri);
        emissive_cdf.push_back(float(area));
    }
    if (!(area > 0.0)) throw std::invalid_argument(path + ": emissive mesh has zero area");
    for (size_t i = size_t(ml.cdf_offset); i < emissive_cdf.size(); ++i) emissive_cdf[i] = float(emissive_cdf[i] / area);
    emissive_cdf.back() = 1.f;
    ml.triangle_count = count;
    ml.area = float(area);
    ml.color = mi.emission;
    ml.two_sided = mi.two_sided;
    lights.push_back(ml);
}

void SceneData::set_camera(const CameraInput& cam) {
    check_camera(cam);
    camera = cam;
}

SceneView SceneData::view() const {
    SceneView v;
    v.positions = positions.data();
    v.normals = normals.data();
    v.uvs = uvs.data();
    v.indices = indices.data();
    v.tri_material = tri_material.data();
    v.tri_object = tri_object.data();
    v.tri_light = tri_light.data();
    v.tri_has_normals = tri_has_normals.data();
    v.tri_has_uvs = tri_has_uvs.data();
    v.mesh_first_triangle = mesh_first_triangle.data();
    v.materials = materials.data();
    v.material_count = int(materials.size());
    v.lights = lights.data();
    v.light_count = int(lights.size());
    v.emissive_triangles = emissive_triangles.data();
    v.emissive_cdf = emissive_cdf.data();
    v.tri_emission = tri_emission.data();
    const Vec3 fwd = normalize(camera.look_at - camera.position);
    const Vec3 right = normalize(cross(fwd, camera.up));
    v.cam_pos = camera.position;
    v.cam_forward = fwd;
    v.cam_right = right;
    v.cam_up = cross(right, fwd);
    v.tan_half_fov = std::tan(0.5f * camera.fov * kPi / 180.f);
    v.aspect = float(camera.width) / float(camera.height);
    v.width = camera.width;
    v.height = camera.height;
    return v;
}

}  // namespace rtsss::render
