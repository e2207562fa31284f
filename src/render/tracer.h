// The tracing interface the integrators are written against. A backend
// (Embree on the CPU, a BVH kernel on the GPU) provides:
//   Hit  intersect(Vec3 o, Vec3 d, float tmin, float tmax) const;
//   bool occluded(Vec3 o, Vec3 d, float tmin, float tmax) const;
// with `tri` the GLOBAL triangle index (SceneView numbering).
#pragma once

#include <rtsss/rtsss.h>

namespace rtsss::render {

struct Hit {
    float t = -1.f;
    int tri = -1;
    float u = 0.f, v = 0.f;  // barycentrics of vertices 1 and 2
    RTSSS_HD bool valid() const { return tri >= 0; }
};

}  // namespace rtsss::render
