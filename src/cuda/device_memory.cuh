// The CUDA backend's device memory (render_cuda.cu): allocations freed together, and the device copies
// of a scene and its BVH. Included by render_cuda.cu and passes.cuh (namespace gpu, inline).
#pragma once

#include <cuda_runtime.h>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "../render/cwbvh.h"
#include "../render/scene_data.h"

namespace rtsss::render {

namespace gpu {

inline void check(cudaError_t e, const char* what) {
    if (e != cudaSuccess) throw std::runtime_error(std::string("CUDA: ") + what + ": " + cudaGetErrorString(e));
}

// Device allocations of one render, freed together.
struct DeviceArena {
    std::vector<void*> blocks;
    size_t bytes = 0;
    ~DeviceArena() {
        for (void* p : blocks) cudaFree(p);
    }
    template <class T>
    T* alloc(size_t n) {
        if (n == 0) return nullptr;
        void* p = nullptr;
        check(cudaMalloc(&p, n * sizeof(T)), "cudaMalloc");
        blocks.push_back(p);
        bytes += n * sizeof(T);
        return static_cast<T*>(p);
    }
    template <class T>
    T* upload(const T* data, size_t n) {
        T* d = alloc<T>(n);
        if (n) check(cudaMemcpy(d, data, n * sizeof(T), cudaMemcpyHostToDevice), "cudaMemcpy to device");
        return d;
    }
    template <class T>
    T* upload(const std::vector<T>& v) { return upload(v.data(), v.size()); }
    // n values of 0 (counters a kernel adds to).
    template <class T>
    T* zeros(size_t n) {
        T* d = alloc<T>(n);
        if (n) check(cudaMemset(d, 0, n * sizeof(T)), "cudaMemset");
        return d;
    }
};

// N values back from the device (a kernel's totals).
template <class T, size_t N>
std::array<T, N> download_array(const T* d) {
    std::array<T, N> h;
    check(cudaMemcpy(h.data(), d, sizeof(h), cudaMemcpyDeviceToHost), "cudaMemcpy to host");
    return h;
}

// Device copies of a BVH's arrays (Bvh or Cwbvh: nodes, triangles, their global indices).
template <class B>
auto upload_bvh(DeviceArena& arena, const B& bvh) {
    decltype(bvh.view()) bv;
    bv.nodes = arena.upload(bvh.nodes);
    bv.tris = arena.upload(bvh.tris);
    bv.tri_ids = arena.upload(bvh.tri_ids);
    return bv;
}

// The device copy of a scene's BVH in the layout its options ask for, and its tracer.
struct DeviceBvh {
    BvhView bv;    // bvh_layout "bvh2",
    CwbvhView wv;  // or "cwbvh"
    bool wide = false;

    DeviceBvh() = default;
    DeviceBvh(DeviceArena& arena, const SceneBvh& bvh) : wide(bool(bvh.wide)) {
        if (wide) wv = upload_bvh(arena, *bvh.wide);
        else bv = upload_bvh(arena, bvh.binary);
    }
    // f(tracer) with the tracer of the layout.
    template <class F>
    auto with_tracer(F&& f) const {
        return wide ? f(CwbvhTracer{wv}) : f(BvhTracer{bv});
    }
};

// Device copies of the scene's arrays; materials and lights re-pointed to the
// device copies of their images and tables.
inline SceneView upload_scene(DeviceArena& arena, const SceneData& scene) {
    SceneView v = scene.view();
    v.positions = arena.upload(scene.positions);
    v.normals = arena.upload(scene.normals);
    v.uvs = arena.upload(scene.uvs);
    v.indices = arena.upload(scene.indices);
    v.tri_material = arena.upload(scene.tri_material);
    v.tri_object = arena.upload(scene.tri_object);
    v.tri_light = arena.upload(scene.tri_light);
    v.tri_has_normals = arena.upload(scene.tri_has_normals);
    v.tri_has_uvs = arena.upload(scene.tri_has_uvs);
    v.mesh_first_triangle = arena.upload(scene.mesh_first_triangle);
    v.emissive_triangles = arena.upload(scene.emissive_triangles);
    v.emissive_cdf = arena.upload(scene.emissive_cdf);
    v.tri_emission = arena.upload(scene.tri_emission);
    std::vector<const float*> image_dev(scene.images.size());
    for (size_t i = 0; i < scene.images.size(); ++i) image_dev[i] = arena.upload(scene.images[i]);
    std::vector<Material> mats = scene.materials;
    const SingleScatteringTable* ss_dev = arena.upload(scene.ss_tables);
    auto to_device = [&](const SingleScatteringTable* t) {
        return t ? ss_dev + (t - scene.ss_tables.data()) : nullptr;
    };
    for (Material& m : mats) {
        if (m.texture.image >= 0) m.texture.data = image_dev[size_t(m.texture.image)];
        if (m.type != MaterialType::subsurface) continue;
        m.profile.ss_table = to_device(m.profile.ss_table);
        m.profile_full.ss_table = to_device(m.profile_full.ss_table);
    }
    std::vector<Light> lights = scene.lights;
    for (Light& L : lights) {
        if (L.image.image >= 0) L.image.data = image_dev[size_t(L.image.image)];
        for (const std::vector<float>& t : scene.env_tables) {
            if (L.marginal_cdf == t.data()) L.marginal_cdf = arena.upload(t);
            if (L.conditional_cdf == t.data()) L.conditional_cdf = arena.upload(t);
        }
    }
    v.materials = arena.upload(mats);
    v.lights = arena.upload(lights);
    return v;
}

}  // namespace gpu

}  // namespace rtsss::render
