// The CUDA backend: the same integrators (src/render/path.h) on the
// GPU, traversing the host-built BVH (src/render/bvh.h). One thread per
// pixel, one kernel launch per pass (a "megakernel": see docs/renderer.md
// for why), accumulation on the device.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "../render/render.h"

namespace rtsss::render {

struct CudaStats {
    std::string device;           // GPU name
    double build_ms = 0.0;        // BVH build on the host
    double upload_ms = 0.0;       // scene and BVH to the device
    double first_frame_ms = 0.0;  // first pass (includes lazy module load)
    double mean_frame_ms = 0.0;   // mean of the other passes (kernel time, CUDA events)
    double min_frame_ms = 0.0;
    // Screen-space diffusion (diffusion_lookup screen or hybrid): each frame above includes its pass 1
    // (G-buffer and cached irradiance), whose mean and minimum over the same passes are these.
    double mean_screen_pass_ms = 0.0, min_screen_pass_ms = 0.0;
    double download_ms = 0.0;     // the film's layers averaged and brought to the host (host wall time)
    size_t device_bytes = 0;      // device memory the render allocated (scene + film)
    size_t scene_bytes = 0;       // of which the scene: geometry, BVH, materials, lights, images
    int bvh_nodes = 0;
    int kernel_registers = 0;     // of the render kernel, per thread
    int kernel_local_bytes = 0;   // its local memory (stack frame), per thread
    int adaptive_checks = 0;      // adaptive sampling's convergence checks (two small kernels each)
    // Traversals in one extra counted pass (not timed; count_queries):
    // closest-hit, shadow (any-hit) and all-hits (probe) queries.
    uint64_t rays_closest = 0, rays_shadow = 0, rays_all = 0;
};

// True if this build has CUDA and a device is present; `why` says otherwise.
bool cuda_available(std::string* why);

// count_queries: after the timed passes, one more pass counting the
// traversal queries into stats (its image is discarded). sched: adaptive
// sampling (adaptive.h), the same rule as the CPU loop's.
RenderOutput render_cuda(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                         const std::function<bool(int, int)>& progress, CudaStats* stats, bool count_queries = false,
                         const AdaptiveSchedule& sched = {}, int first_pass = 0);

// A scene on the GPU for repeated renders (a viewer's session, rtsss.Session): its BVH built and everything
// uploaded once. render() takes the scene it was built from, whose camera may have moved since (the
// geometry, materials and lights may not change), and renders as render_cuda does, on that copy.
class CudaScene {
public:
    explicit CudaScene(const SceneData& scene);  // throws std::invalid_argument without a CUDA device
    ~CudaScene();
    RenderOutput render(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                        const std::function<bool(int, int)>& progress, CudaStats* stats, bool count_queries = false,
                        const AdaptiveSchedule& sched = {}, int first_pass = 0);
    // A session's temporal accumulation, on the device (CpuScene::accumulate says what it returns): the film
    // stays on the GPU between calls, and only the layers asked for are averaged and downloaded.
    RenderOutput accumulate(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                            const std::function<bool(int, int)>& progress, CudaStats* stats, int first_pass,
                            unsigned layers = kAllLayers);
    void reset();        // the kept film zeroed (the camera moved)
    int passes() const;  // the passes it holds

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Traces n rays (origins, directions: 3 floats each) on the GPU with the BVH,
// closest hit (any_hit false) or any hit; writes t (-1 for a miss) and the
// global triangle index per ray, and returns the best kernel time in ms over
// `repeats` launches (transfers excluded).
double trace_cuda(const SceneData& scene, const float* origins, const float* directions, size_t n, float tmax,
                  bool any_hit, int repeats, float* t_out, int* tri_out);

}  // namespace rtsss::render
