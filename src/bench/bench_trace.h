// Tracing throughput: the renderer's tracer (EmbreeTracer) against a bare
// Embree loop over the same rays, in one run (bench/, not a test).
#pragma once

#include <cstdint>

#include "../render/scene_data.h"

namespace rtsss::render {

struct TraceBenchmark {
    uint64_t rays = 0;
    double tracer_seconds = 0.0, bare_seconds = 0.0;  // closest hit
    double tracer_shadow_seconds = 0.0, bare_shadow_seconds = 0.0;  // any hit
    uint64_t hits = 0;       // tracer: closest hits, then occluded rays, over all rounds
    uint64_t bare_hits = 0;  // bare Embree: the same counts, for comparison
};

// Rays: camera rays through jittered pixels (primary) followed by one
// diffuse bounce from each hit (secondary), `rounds` times each, on one thread.
TraceBenchmark benchmark_tracing(const SceneData& scene, uint64_t primary, int rounds, uint64_t seed);

// Agreement of the BVH tracer (bvh.h) with Embree on random rays through the
// scene's bounds (closest hit: same triangle, or same distance where two
// triangles tie at an edge; any-hit: same answer; all hits along the ray,
// as the probe loop reads them: the same number of surfaces at the same
// distances).
struct TracerAgreement {
    uint64_t rays = 0, hits = 0, same_triangle = 0, same_distance = 0, occlusion_agree = 0;
    uint64_t all_hits_agree = 0, all_hits_total = 0;  // rays, and surfaces found by Embree
    uint64_t all_hits_duplicates = 0;                 // rays whose BVH hit list repeats a triangle
    double max_relative_t_error = 0.0;
    int bvh_nodes = 0, bvh_depth = 0;
};
TracerAgreement compare_tracers(const SceneData& scene, uint64_t rays, uint64_t seed);

}  // namespace rtsss::render
