// The CPU render loop: progressive passes over all pixels, tiles in
// parallel with TBB, one counter-based random stream per (pixel, pass).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "adaptive.h"
#include "integrator.h"
#include "scene_data.h"

namespace rtsss::render {

struct RenderOutput {
    int width = 0, height = 0;
    std::vector<float> color, albedo, normal, emission, depth;  // 3 channels each, depth 1
    std::vector<float> component[4];
    std::vector<int> sample_count;  // passes per pixel, with adaptive sampling only (adaptive.h)
    int spp = 0;                    // passes done (with adaptive sampling: the most any pixel got)
    bool stopped = false;
    // Screen-space diffusion (screen_space.h): disk samples looked up, those the lookup rejected, and those
    // whose camera chord was traced (PixelSample).
    uint64_t screen_lookups = 0, screen_fallbacks = 0, screen_traced = 0;
    int bvh_nodes = 0;  // the nodes of the BVH the CPU traversed (tracer "bvh"; 0 with Embree)
};

// The layers of a RenderOutput, a bit each: what a session's accumulate() averages and returns (a viewer
// shows the colour alone; the others cost their averaging and, on the GPU, their download).
enum RenderLayer : unsigned {
    kLayerColor = 1u,
    kLayerAlbedo = 2u,
    kLayerNormal = 4u,
    kLayerEmission = 8u,
    kLayerDepth = 16u,
    kLayerComponents = 32u,  // the four components (rtsss: specular, diffusion, transmission, single scattering)
    kAllLayers = 63u,
};

// Which tracer the CPU loop uses (CpuTracer, options.h): Embree (default), or
// the BVH that the GPU backend traverses (bvh.h), to check that backend's
// hits on the CPU.

// progress(done_passes, total_passes) is called between passes from the
// calling thread; returning false stops after the pass in progress. With
// adaptive sampling on (sched), a render whose pixels have all stopped ends
// early, reporting done_passes = total_passes. first_pass: the passes are
// first_pass .. first_pass + spp - 1 (their random streams), a batch of a
// longer render (docs/farm.md).
RenderOutput render_cpu(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                        int threads, const std::function<bool(int, int)>& progress,
                        CpuTracer tracer = CpuTracer::embree, const AdaptiveSchedule& sched = {}, int first_pass = 0);

// A scene prepared for repeated renders on the CPU, its ray tracer (Embree's BVH, or ours) built once: a
// viewer's session (rtsss.Session), which renders a few passes per frame and accumulates them. render()
// takes the scene it was built from (its camera may have moved since: the geometry may not change) and
// renders as render_cpu does.
class CpuScene {
public:
    CpuScene(const SceneData& scene, CpuTracer tracer);
    ~CpuScene();
    RenderOutput render(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed, int threads,
                        const std::function<bool(int, int)>& progress, const AdaptiveSchedule& sched = {},
                        int first_pass = 0) const;
    // A session's temporal accumulation: adds spp passes to the film this scene keeps between calls (passes
    // first_pass + passes() on) and returns the mean of every pass it holds, in the layers asked for
    // (RenderLayer bits), with spp = passes(). The film's sums are those of one render of as many passes, in
    // the same order, so its image is that render's to the bit. No adaptive sampling (a session refuses it).
    RenderOutput accumulate(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                            int threads, const std::function<bool(int, int)>& progress, int first_pass,
                            unsigned layers = kAllLayers);
    void reset();        // the kept film emptied (the camera moved)
    int passes() const;  // the passes the kept film holds

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rtsss::render
