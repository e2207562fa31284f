// Tracing throughput: the renderer's tracer (EmbreeTracer) against a bare
// Embree loop over the same rays, in one run (bench/, not a test).
#pragma once

#include <cstdint>

#include "scene_data.h"

namespace rtsss::render {

struct TraceBenchmark {
    uint64_t rays = 0;
    double tracer_seconds = 0.0, bare_seconds = 0.0;  // closest hit
    double tracer_shadow_seconds = 0.0, bare_shadow_seconds = 0.0;  // any hit
    uint64_t hits = 0;
};

// Rays: camera rays through jittered pixels (primary) followed by one
// diffuse bounce from each hit (secondary), `rounds` times each, on one thread.
TraceBenchmark benchmark_tracing(const SceneData& scene, uint64_t primary, int rounds, uint64_t seed);

}  // namespace rtsss::render
