// Built when no CUDA compiler was found: the CUDA backend reports itself
// unavailable with a clear reason.
#include <stdexcept>

#include "render_cuda.h"

namespace rtsss::render {

bool cuda_available(std::string* why) {
    if (why) *why = "this build of rtsss has no CUDA backend (nvcc was not found when it was built)";
    return false;
}

RenderOutput render_cuda(const SceneData&, const IntegratorOptions&, int, uint64_t, const std::function<bool(int, int)>&,
                         CudaStats*, bool, const AdaptiveSchedule&, int) {
    std::string why;
    cuda_available(&why);
    throw std::invalid_argument("device = 'cuda': " + why);
}

struct CudaScene::Impl {};

CudaScene::CudaScene(const SceneData&) {
    std::string why;
    cuda_available(&why);
    throw std::invalid_argument("device = 'cuda': " + why);
}

CudaScene::~CudaScene() = default;

RenderOutput CudaScene::render(const SceneData&, const IntegratorOptions&, int, uint64_t,
                               const std::function<bool(int, int)>&, CudaStats*, bool, const AdaptiveSchedule&, int) {
    throw std::invalid_argument("device = 'cuda': no CUDA backend in this build");
}

RenderOutput CudaScene::accumulate(const SceneData&, const IntegratorOptions&, int, uint64_t,
                                   const std::function<bool(int, int)>&, CudaStats*, int, unsigned) {
    throw std::invalid_argument("device = 'cuda': no CUDA backend in this build");
}

void CudaScene::reset() {}

int CudaScene::passes() const { return 0; }

double trace_cuda(const SceneData&, const float*, const float*, size_t, float, bool, int, float*, int*) {
    std::string why;
    cuda_available(&why);
    throw std::invalid_argument("device = 'cuda': " + why);
}

}  // namespace rtsss::render
