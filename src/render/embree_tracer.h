// Embree 3 backend of the tracing interface (tracer.h).
#pragma once

#include <embree3/rtcore.h>

#include <vector>

#include "scene.h"
#include "tracer.h"

namespace rtsss::render {

class EmbreeTracer {
public:
    // positions: 3 floats per vertex (global); indices: 3 per triangle;
    // mesh_first_triangle / mesh_first_vertex: where each mesh starts.
    EmbreeTracer(const std::vector<float>& positions, const std::vector<int>& indices,
                 const std::vector<int>& mesh_first_vertex, const std::vector<int>& mesh_first_triangle);
    ~EmbreeTracer();
    EmbreeTracer(const EmbreeTracer&) = delete;
    EmbreeTracer& operator=(const EmbreeTracer&) = delete;

    Hit intersect(Vec3 o, Vec3 d, float tmin, float tmax) const;
    bool occluded(Vec3 o, Vec3 d, float tmin, float tmax) const;
    // Successive closest hits, each ray_epsilon past the last (Embree has no
    // all-hits query without a filter callback; probe rays find a few).
    int intersect_all(Vec3 o, Vec3 d, float tmin, float tmax, Hit* hits, int max_hits) const {
        int n = 0;
        float t0 = tmin;
        while (n < max_hits) {
            const Hit h = intersect(o, d, t0, tmax);
            if (!h.valid()) break;
            hits[n++] = h;
            t0 = past_hit(o, d, h.t);
        }
        return n;
    }

private:
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
    std::vector<int> mesh_first_triangle_;
};

}  // namespace rtsss::render
