// The CPU render loop: progressive passes over all pixels, tiles in
// parallel with TBB, one counter-based random stream per (pixel, pass).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "integrator.h"
#include "scene_data.h"

namespace rtsss::render {

struct RenderOutput {
    int width = 0, height = 0;
    std::vector<float> color, albedo, normal, emission, depth;  // 3 channels each, depth 1
    std::vector<float> component[4];
    int spp = 0;
    bool stopped = false;
};

// Which tracer the CPU loop uses (CpuTracer, options.h): Embree (default), or
// the BVH that the GPU backend traverses (bvh.h), to check that backend's
// hits on the CPU.

// progress(done_passes, total_passes) is called between passes from the
// calling thread; returning false stops after the pass in progress.
RenderOutput render_cpu(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                        int threads, const std::function<bool(int, int)>& progress,
                        CpuTracer tracer = CpuTracer::embree);

}  // namespace rtsss::render
