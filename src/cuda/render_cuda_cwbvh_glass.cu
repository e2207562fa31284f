// The CUDA passes (passes.cuh) of scenes that hold a dielectric (integrator.h's WithGlass), for the wide BVH
// (cwbvh.h), beside render_cuda_cwbvh.cu.
#include "passes.cuh"

namespace rtsss::render::gpu {

RTSSS_CUDA_GLASS_POLICIES(RTSSS_CUDA_RENDER_WITH, CwbvhTracer)

}  // namespace rtsss::render::gpu
