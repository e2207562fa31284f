// The tracing interface the integrators are written against. A backend
// (Embree on the CPU, a BVH kernel on the GPU) provides:
//   Hit  intersect(Vec3 o, Vec3 d, float tmin, float tmax) const;
//   bool occluded(Vec3 o, Vec3 d, float tmin, float tmax) const;
//   int  intersect_all(Vec3 o, Vec3 d, float tmin, float tmax, Hit* hits, int max_hits) const;
// with `tri` the GLOBAL triangle index (SceneView numbering). intersect_all
// gives the nearest hits in (tmin, tmax) sorted by t, at most max_hits, each
// triangle once; a surface crossed at a shared edge may appear twice (two
// triangles at equal t), which callers skip with ray_epsilon.
#pragma once

#include <rtsss/rtsss.h>

// The path loop's step functions, inlined into it on the host: g++ left them
// out of line once the loop was split into steps (bench/RESULTS.md, the CPU
// profile), which cost the CPU 5-10%. nvcc inlines device code by itself, so
// the GPU build is unchanged.
#if defined(__GNUC__) && !defined(__CUDACC__)
#define RTSSS_STEP RTSSS_HD inline __attribute__((always_inline))
#else
#define RTSSS_STEP RTSSS_HD inline
#endif

namespace rtsss::render {

// The index of the lowest set bit of a nonzero x.
RTSSS_HD inline int lowest_bit(unsigned x) {
#if defined(__CUDA_ARCH__)
    return __ffs(int(x)) - 1;
#else
    return __builtin_ctz(x);
#endif
}

struct Hit {
    float t = -1.f;
    int tri = -1;
    float u = 0.f, v = 0.f;  // barycentrics of vertices 1 and 2
    RTSSS_HD bool valid() const { return tri >= 0; }
};

// Offset that moves a ray origin off the surface at p (scaled to the
// coordinates' magnitude), and the gap after a hit before the next one:
// kRayEpsilonScale (1 + max |p_i|). (rtsss.options.RAY_EPSILON_SCALE: the
// scene check of media too dense to resolve reads it.)
constexpr float kRayEpsilonScale = 1e-5f;
RTSSS_HD inline float ray_epsilon(Vec3 p) {
    return kRayEpsilonScale * (1.f + fmaxf(fabsf(p.x), fmaxf(fabsf(p.y), fabsf(p.z))));
}

// Where the next surface along o + t d may begin after a hit at t: the hit's
// own surface, and a neighbour met at the same point (a shared edge), are
// skipped. The one rule for walking from surface to surface along a ray.
RTSSS_HD inline float past_hit(Vec3 o, Vec3 d, float t) { return t + ray_epsilon(o + t * d); }

}  // namespace rtsss::render
