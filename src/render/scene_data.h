// Host-side owner of a renderable scene: the arrays a SceneView points into.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bvh.h"
#include "scene.h"

namespace rtsss::render {

struct MeshInput {
    std::vector<float> positions, normals, uvs;  // normals / uvs may be empty
    std::vector<int> indices;
    int material = 0, object = 0;
    Spectrum emission;
    bool two_sided = false;  // an emitter that emits from both faces
};

struct CameraInput {
    Vec3 position, look_at, up;
    float fov = 40.f;
    int width = 0, height = 0;
};

class SceneData {
public:
    // Builds the flattened arrays, the emissive-triangle tables and the
    // environment sampling tables. Throws std::invalid_argument naming the
    // offending field on inconsistent input.
    SceneData(const CameraInput& camera, std::vector<Material> materials, const std::vector<MeshInput>& meshes,
              std::vector<Light> lights, std::vector<std::vector<float>> images);

    // Materials and lights point into this object's arrays: not copyable.
    SceneData(const SceneData&) = delete;
    SceneData& operator=(const SceneData&) = delete;

    SceneView view() const;
    // Whether a material is a dielectric (glass): its kernels are integrator.h's WithGlass ones.
    bool holds_dielectric() const {
        for (const Material& m : materials)
            if (m.type == MaterialType::dielectric) return true;
        return false;
    }
    // A new camera (checked as the constructor checks it): a session's view moves; the geometry stays.
    void set_camera(const CameraInput& camera);

    std::vector<float> positions, normals, uvs, tri_emission, emissive_cdf;
    std::vector<int> indices, tri_material, tri_object, tri_light, emissive_triangles;
    std::vector<int> mesh_first_vertex, mesh_first_triangle;
    std::vector<unsigned char> tri_has_normals, tri_has_uvs;
    std::vector<Material> materials;
    std::vector<Light> lights;
    std::vector<std::vector<float>> images;  // texture / environment pixels, referenced by pointer
    std::vector<std::vector<float>> env_tables;
    std::vector<SingleScatteringTable> ss_tables;  // per material, referenced by its profiles
    BvhBuilder bvh_builder = BvhBuilder::sah;      // for the BVH of the GPU (and tracer="bvh")
    BvhLayout bvh_layout = BvhLayout::bvh2;         // its nodes (bvh.h or cwbvh.h)
    CameraInput camera;

private:
    void bind_image(Texture& t, const std::string& what);
    void add_mesh(const MeshInput& mi, const std::string& path);
    void add_mesh_light(const MeshInput& mi, const std::string& path, int first_tri, int count);
};

}  // namespace rtsss::render
