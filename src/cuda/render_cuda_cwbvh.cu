// The CUDA passes (passes.cuh) compiled for the wide BVH (bvh_layout "cwbvh", cwbvh.h), beside render_cuda.cu.
#include "passes.cuh"

namespace rtsss::render::gpu {

RTSSS_CUDA_POLICIES(RTSSS_CUDA_RENDER_WITH, CwbvhTracer)

}  // namespace rtsss::render::gpu
