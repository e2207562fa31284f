// The CUDA passes (passes.cuh) of scenes that hold a dielectric (integrator.h's WithGlass), for the binary BVH,
// beside render_cuda.cu: their own translation unit, compiled side by side with the others.
#include "passes.cuh"

namespace rtsss::render::gpu {

RTSSS_CUDA_GLASS_POLICIES(RTSSS_CUDA_RENDER_WITH, BvhTracer)

}  // namespace rtsss::render::gpu
