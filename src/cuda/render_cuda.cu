#include "render_cuda.h"

#include <cuda_runtime.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "passes.cuh"

namespace rtsss::render {

namespace gpu {

// Adaptive sampling's check after n passes, in two launches (so that no pixel reads a neighbour's error of this
// check before it is written): the errors of the sampling pixels, then which of them stop; n_active counts
// those that sample on.
__global__ void adaptive_errors(Accum acc, int W, int H, int n, double floor) {
    const int x = int(blockIdx.x * blockDim.x + threadIdx.x), y = int(blockIdx.y * blockDim.y + threadIdx.y);
    if (x >= W || y >= H) return;
    const size_t p = size_t(y) * size_t(W) + size_t(x);
    if (acc.active[p] != kPixelStopped) acc.err[p] = adaptive_pixel_error(acc.color + 3 * p, acc.sq[p], n, floor);
}

__global__ void adaptive_stops(Accum acc, int W, int H, int n, float threshold, unsigned* n_active) {
    const int x = int(blockIdx.x * blockDim.x + threadIdx.x), y = int(blockIdx.y * blockDim.y + threadIdx.y);
    if (x >= W || y >= H) return;
    const size_t p = size_t(y) * size_t(W) + size_t(x);
    const unsigned char state = acc.active[p];
    if (state == kPixelStopped) return;
    const unsigned char next = adaptive_next_state(state, adaptive_below(acc.err, W, H, x, y, threshold));
    acc.active[p] = next;
    if (next == kPixelStopped) acc.samples[p] = n;
    else atomicAdd(n_active, 1u);
}

template <class Tracer>
__global__ void trace_kernel(Tracer tr, const float* org, const float* dir, size_t n, float tmax, bool any_hit,
                             float* t_out, int* tri_out) {
    const size_t i = size_t(blockIdx.x) * blockDim.x + threadIdx.x;
    if (i >= n) return;
    const Vec3 o(org[3 * i], org[3 * i + 1], org[3 * i + 2]), d(dir[3 * i], dir[3 * i + 1], dir[3 * i + 2]);
    Hit h;
    if (any_hit) {
        h = tr.template traverse<BvhTracer::Mode::any>(o, d, 0.f, tmax);
    } else {
        h = tr.intersect(o, d, 0.f, tmax);
    }
    t_out[i] = h.valid() ? h.t : -1.f;
    tri_out[i] = h.tri;
}

double now_ms() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The film's accumulators (and a Screen policy's counts) zeroed.
void zero_accum(const Accum& acc, size_t N) {
    for (float* p : {acc.color, acc.albedo, acc.normal, acc.emission, acc.comp})
        check(cudaMemset(p, 0, (p == acc.comp ? 12 : 3) * N * sizeof(float)), "cudaMemset");
    check(cudaMemset(acc.depth, 0, N * sizeof(float)), "cudaMemset");
    if (acc.lookups) check(cudaMemset(acc.lookups, 0, N * sizeof(unsigned long long)), "cudaMemset");
    if (acc.fallbacks) check(cudaMemset(acc.fallbacks, 0, N * sizeof(unsigned long long)), "cudaMemset");
    if (acc.traced) check(cudaMemset(acc.traced, 0, N * sizeof(unsigned long long)), "cudaMemset");
}

// The film's accumulators on the device, zeroed; screen: with screen-space diffusion's buffers.
Accum alloc_accum(DeviceArena& arena, size_t N, bool screen) {
    Accum acc;
    acc.color = arena.alloc<float>(3 * N);
    acc.albedo = arena.alloc<float>(3 * N);
    acc.normal = arena.alloc<float>(3 * N);
    acc.emission = arena.alloc<float>(3 * N);
    acc.depth = arena.alloc<float>(N);
    acc.comp = arena.alloc<float>(12 * N);
    if (screen) {
        acc.screen = arena.alloc<ScreenTexel>(N);
        acc.lookups = arena.alloc<unsigned long long>(N);
        acc.fallbacks = arena.alloc<unsigned long long>(N);
        acc.traced = arena.alloc<unsigned long long>(N);
    }
    zero_accum(acc, N);
    return acc;
}

// Adaptive sampling's buffers (adaptive.h): every pixel sampling, no error yet.
void alloc_adaptive(DeviceArena& arena, Accum& acc, size_t N) {
    acc.sq = arena.alloc<float>(N);
    acc.active = arena.alloc<unsigned char>(N);
    acc.err = arena.alloc<float>(N);
    acc.samples = arena.alloc<int>(N);
    check(cudaMemset(acc.sq, 0, N * sizeof(float)), "cudaMemset");
    check(cudaMemset(acc.active, kPixelSampling, N), "cudaMemset");
    check(cudaMemset(acc.err, 0x7f, N * sizeof(float)), "cudaMemset");  // 3.4e38: above any threshold
    check(cudaMemset(acc.samples, 0, N * sizeof(int)), "cudaMemset");
}

// Adaptive sampling's check after `done` passes (adaptive.h); floor: below 0 before the first check, then set
// (1% of the image's mean then, summed on the host in a fixed order). Returns the pixels that sample on.
unsigned adaptive_check(DeviceArena& arena, const Accum& acc, int W, int H, int done, float threshold, double& floor,
                        unsigned*& n_active) {
    const size_t N = size_t(W) * size_t(H);
    if (floor < 0.0) {
        std::vector<float> h(3 * N);
        check(cudaMemcpy(h.data(), acc.color, h.size() * sizeof(float), cudaMemcpyDeviceToHost), "cudaMemcpy to host");
        double total = 0.0;
        for (float v : h) total += double(v);
        floor = 0.01 * total / (double(done) * double(h.size()));
        n_active = arena.alloc<unsigned>(1);
    }
    check(cudaMemset(n_active, 0, sizeof(unsigned)), "cudaMemset");
    const dim3 block(16, 8);
    const dim3 grid(unsigned((W + 15) / 16), unsigned((H + 7) / 8));
    adaptive_errors<<<grid, block>>>(acc, W, H, done, floor);
    check(cudaGetLastError(), "adaptive kernel launch");
    adaptive_stops<<<grid, block>>>(acc, W, H, done, threshold, n_active);
    check(cudaGetLastError(), "adaptive kernel launch");
    unsigned h = 0;
    check(cudaMemcpy(&h, n_active, sizeof(h), cudaMemcpyDeviceToHost), "cudaMemcpy to host");
    return h;
}

// The screen lookups' three per-pixel counts summed on the device (sums of integers: the same in any order),
// so that a frame downloads 24 bytes of them instead of 24 bytes a pixel (50 MB at 1080p).
__global__ void sum_screen_counts(const unsigned long long* l, const unsigned long long* f, const unsigned long long* t,
                                  size_t n, unsigned long long* total) {
    unsigned long long s[3] = {0ull, 0ull, 0ull};
    for (size_t i = size_t(blockIdx.x) * blockDim.x + threadIdx.x; i < n; i += size_t(gridDim.x) * blockDim.x) {
        s[0] += l[i];
        s[1] += f[i];
        s[2] += t[i];
    }
    for (int k = 0; k < 3; ++k) {
        for (int o = 16; o > 0; o >>= 1) s[k] += __shfl_down_sync(0xffffffffu, s[k], o);
        if ((threadIdx.x & 31u) == 0u) atomicAdd(total + k, s[k]);
    }
}

constexpr unsigned kCountSumThreads = 256;
static_assert(kCountSumThreads % 32 == 0, "sum_screen_counts' full-mask shuffle needs blocks of whole warps");

void download_screen_counts(const Accum& acc, size_t N, RenderOutput& out) {
    DeviceArena scratch;  // the three totals (freed on every path out, a throw's too)
    unsigned long long* d = scratch.zeros<unsigned long long>(3);
    sum_screen_counts<<<264, kCountSumThreads>>>(acc.lookups, acc.fallbacks, acc.traced, N, d);
    check(cudaGetLastError(), "count sum kernel launch");
    const auto h = download_array<unsigned long long, 3>(d);
    out.screen_lookups = h[0];
    out.screen_fallbacks = h[1];
    out.screen_traced = h[2];
}

// n sums times inv (1 / the passes), on the device: the same float multiply as the host loop (under fast math a
// product below 1.2e-38 flushes to 0).
__global__ void scale_kernel(const float* src, float* dst, size_t n, float inv) {
    const size_t i = size_t(blockIdx.x) * blockDim.x + threadIdx.x;
    if (i < n) dst[i] = src[i] * inv;
}

// A session's way to the host for its layers when every pixel has the same passes (no adaptive sampling):
// averaged on the device into `dev`, one copy at the bus's speed into the page-locked `host`, then into the
// image; kept for the session's life and sized once for the largest layer asked for (a viewer's frame at 1080p:
// 25 MB of colour each time; a pageable copy and a host loop over it took about as long as the frame's kernels,
// bench/RESULTS.md). Where either buffer cannot be had, reserve says so and the caller takes the host path.
struct Staging {
    float* dev = nullptr;
    float* host = nullptr;
    size_t n = 0;
    Staging() = default;
    Staging(const Staging&) = delete;
    Staging& operator=(const Staging&) = delete;
    ~Staging() { release(); }
    void release() {
        if (dev) cudaFree(dev);
        if (host) cudaFreeHost(host);
        dev = host = nullptr;
        n = 0;
    }
    size_t bytes() const { return n * sizeof(float); }
    bool reserve(size_t need) {
        if (need <= n) return true;
        release();
        if (cudaMalloc(&dev, need * sizeof(float)) != cudaSuccess ||
            cudaMallocHost(&host, need * sizeof(float)) != cudaSuccess) {
            cudaGetLastError();  // (clears the failed allocation's error)
            release();
            return false;
        }
        n = need;
        return true;
    }
};

// dst = src * inv over n values on the device (dst may be src).
inline void scale_on_device(const float* src, float* dst, size_t n, float inv) {
    const unsigned threads = 256;
    scale_kernel<<<unsigned((n + threads - 1) / threads), threads>>>(src, dst, n, inv);
    check(cudaGetLastError(), "average kernel");
}

// The accumulators, averaged over `done` passes (with adaptive sampling: each pixel over its own passes),
// into the host image: the layers asked for (RenderLayer bits). A session passes its staging (its film stays
// as it is); a one-shot render passes none and its accumulators, discarded next, are averaged in place and
// copied from there. Every way computes the same float product sum * (1 / done) (on the device under fast math,
// where a product below 1.2e-38 flushes to 0).
RenderOutput download_film(const Accum& acc, int W, int H, int done, bool stopped, unsigned layers,
                           Staging* staging = nullptr) {
    const size_t N = size_t(W) * size_t(H);
    RenderOutput out;
    out.width = W;
    out.height = H;
    out.spp = done;
    out.stopped = stopped;
    if (acc.samples) {
        std::vector<unsigned char> active(N);
        out.sample_count.resize(N);
        check(cudaMemcpy(active.data(), acc.active, N, cudaMemcpyDeviceToHost), "cudaMemcpy to host");
        check(cudaMemcpy(out.sample_count.data(), acc.samples, N * sizeof(int), cudaMemcpyDeviceToHost),
              "cudaMemcpy to host");
        for (size_t p = 0; p < N; ++p)
            if (active[p] != kPixelStopped) out.sample_count[p] = done;  // those still sampling got every pass
    }
    const float inv = done > 0 ? 1.f / float(done) : 0.f;
    const bool uniform = out.sample_count.empty();
    const bool staged = uniform && staging && staging->reserve(((layers & kLayerComponents) ? 12 : 3) * N);
    // n values per pixel of a buffer of N pixels, sized n * N (the components: 4 such images back to back).
    const bool in_place = uniform && !staging;  // (a one-shot render's accumulators)
    auto download = [&](float* d, size_t n) {
        if (staged) {
            scale_on_device(d, staging->dev, n, inv);
            check(cudaMemcpy(staging->host, staging->dev, n * sizeof(float), cudaMemcpyDeviceToHost),
                  "cudaMemcpy to host");
            return std::vector<float>(staging->host, staging->host + n);  // (one pass over the image, no zeros first)
        }
        std::vector<float> h(n);
        if (in_place) scale_on_device(d, d, n, inv);
        check(cudaMemcpy(h.data(), d, n * sizeof(float), cudaMemcpyDeviceToHost), "cudaMemcpy to host");
        if (in_place) return h;
        if (uniform) {
            for (float& x : h) x *= inv;
            return h;
        }
        const size_t per = n % (3 * N) == 0 ? 3 : 1;  // channels per pixel
        for (size_t i = 0; i < n; ++i) {
            const int k = out.sample_count[(i / per) % N];
            h[i] = k > 0 ? h[i] / float(k) : 0.f;
        }
        return h;
    };
    if (layers & kLayerColor) out.color = download(acc.color, 3 * N);
    if (layers & kLayerAlbedo) out.albedo = download(acc.albedo, 3 * N);
    if (layers & kLayerNormal) out.normal = download(acc.normal, 3 * N);
    if (layers & kLayerEmission) out.emission = download(acc.emission, 3 * N);
    if (layers & kLayerDepth) out.depth = download(acc.depth, N);
    if (layers & kLayerComponents) {
        const std::vector<float> comp = download(acc.comp, 12 * N);
        for (int k = 0; k < 4; ++k)
            out.component[k].assign(comp.begin() + long(3 * N * size_t(k)), comp.begin() + long(3 * N * size_t(k + 1)));
    }
    if (acc.lookups) download_screen_counts(acc, N, out);
    return out;
}

// The wide BVH's passes are compiled in render_cuda_cwbvh.cu, the glass-capable ones in the *_glass.cu twins.
RTSSS_CUDA_POLICIES(RTSSS_CUDA_EXTERN_RENDER_WITH, CwbvhTracer)
RTSSS_CUDA_GLASS_POLICIES(RTSSS_CUDA_EXTERN_RENDER_WITH, BvhTracer)
RTSSS_CUDA_GLASS_POLICIES(RTSSS_CUDA_EXTERN_RENDER_WITH, CwbvhTracer)

}  // namespace gpu

using namespace gpu;

bool cuda_available(std::string* why) {
    int n = 0;
    const cudaError_t e = cudaGetDeviceCount(&n);
    if (e != cudaSuccess || n == 0) {
        if (why) *why = std::string("no CUDA device is available (") +
                        (e != cudaSuccess ? cudaGetErrorString(e) : "no devices") + ")";
        return false;
    }
    return true;
}

struct CudaScene::Impl {
    DeviceArena arena;  // the scene's copy and its BVH, for the session's life
    SceneView v;
    DeviceBvh bvh;
    CudaStats st;  // device, build and upload times, sizes
    // A session's film (accumulate), kept on the device between calls: its buffers, their pixels, the passes
    // it holds; made at the first call (with screen-space diffusion's buffers when its options need them).
    std::unique_ptr<DeviceArena> film;
    Staging staging;  // its layers' way to the host
    Accum acc{};
    size_t film_pixels = 0;
    int passes = 0;

    // The device copy, with the scene's camera of now (SceneView holds it by value; the arrays are the copy's).
    SceneView view(const SceneData& scene) const {
        SceneView out = v;
        const SceneView now = scene.view();
        out.cam_pos = now.cam_pos;
        out.cam_forward = now.cam_forward;
        out.cam_right = now.cam_right;
        out.cam_up = now.cam_up;
        out.tan_half_fov = now.tan_half_fov;
        out.aspect = now.aspect;
        return out;
    }
};

CudaScene::CudaScene(const SceneData& scene) : impl_(new Impl) {
    std::string why;
    if (!cuda_available(&why)) throw std::invalid_argument("device = 'cuda': " + why);
    CudaStats& st = impl_->st;
    cudaDeviceProp prop;
    check(cudaGetDeviceProperties(&prop, 0), "cudaGetDeviceProperties");
    st.device = prop.name;
    double t0 = now_ms();
    const SceneBvh bvh(scene.positions, scene.indices, scene.bvh_builder, scene.bvh_layout);
    st.build_ms = now_ms() - t0;
    st.bvh_nodes = int(bvh.nodes());
    t0 = now_ms();
    impl_->v = upload_scene(impl_->arena, scene);
    impl_->bvh = DeviceBvh(impl_->arena, bvh);
    st.scene_bytes = impl_->arena.bytes;
    check(cudaDeviceSynchronize(), "upload");
    st.upload_ms = now_ms() - t0;
}

CudaScene::~CudaScene() = default;

RenderOutput CudaScene::render(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                               const std::function<bool(int, int)>& progress, CudaStats* stats, bool count_queries,
                               const AdaptiveSchedule& sched, int first_pass) {
    const SceneView v = impl_->view(scene);
    CudaStats st = impl_->st;
    DeviceArena film;  // this render's buffers
    const size_t N = size_t(v.width) * size_t(v.height);
    Accum acc = alloc_accum(film, N, uses_screen_kernel(options));
    if (sched.on()) alloc_adaptive(film, acc, N);
    bool stopped = false;
    // The kernel of the options, as render.cpp picks it (integrator.h, with_policy), glass-capable for glass.
    const int done = with_policy(options, scene.holds_dielectric(), [&](auto policy) {
        return impl_->bvh.with_tracer([&](const auto& tracer) {
            return render_with<decltype(policy)>(film, v, tracer, options, sched, spp, seed, progress, st,
                                                 count_queries, first_pass, acc, stopped);
        });
    });
    const double t_download = now_ms();
    RenderOutput out = download_film(acc, v.width, v.height, done, stopped, kAllLayers);
    st.download_ms = now_ms() - t_download;
    st.device_bytes = st.scene_bytes + film.bytes;
    if (stats) *stats = st;
    return out;
}

RenderOutput CudaScene::accumulate(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                                   const std::function<bool(int, int)>& progress, CudaStats* stats, int first_pass,
                                   unsigned layers) {
    Impl& I = *impl_;
    const SceneView v = I.view(scene);
    const size_t N = size_t(v.width) * size_t(v.height);
    const bool screen = uses_screen_kernel(options);
    if (!I.film || I.film_pixels != N || (screen && !I.acc.screen)) {
        I.film = std::make_unique<DeviceArena>();
        I.acc = alloc_accum(*I.film, N, screen);
        I.film_pixels = N;
        I.passes = 0;
    }
    CudaStats st = I.st;
    DeviceArena scratch;  // what the passes allocate besides the film
    bool stopped = false;
    const int first = first_pass + I.passes;
    with_policy(options, scene.holds_dielectric(), [&](auto policy) {
        return I.bvh.with_tracer([&](const auto& tracer) {
            return render_with<decltype(policy)>(scratch, v, tracer, options, AdaptiveSchedule{}, spp, seed, progress,
                                                 st, false, first, I.acc, stopped, &I.passes);
        });
    });
    const double t_download = now_ms();
    RenderOutput out = download_film(I.acc, v.width, v.height, I.passes, stopped, layers, &I.staging);
    st.download_ms = now_ms() - t_download;
    st.device_bytes = st.scene_bytes + I.film->bytes + scratch.bytes + I.staging.bytes();
    if (stats) *stats = st;
    return out;
}

void CudaScene::reset() {
    if (impl_->film) zero_accum(impl_->acc, impl_->film_pixels);
    impl_->passes = 0;
}

int CudaScene::passes() const { return impl_->passes; }

RenderOutput render_cuda(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                         const std::function<bool(int, int)>& progress, CudaStats* stats, bool count_queries,
                         const AdaptiveSchedule& sched, int first_pass) {
    return CudaScene(scene).render(scene, options, spp, seed, progress, stats, count_queries, sched, first_pass);
}

double trace_cuda(const SceneData& scene, const float* origins, const float* directions, size_t n, float tmax,
                  bool any_hit, int repeats, float* t_out, int* tri_out) {
    std::string why;
    if (!cuda_available(&why)) throw std::invalid_argument("device = 'cuda': " + why);
    const SceneBvh bvh(scene.positions, scene.indices, scene.bvh_builder, scene.bvh_layout);
    DeviceArena arena;
    const DeviceBvh dbvh(arena, bvh);
    const float* o = arena.upload(origins, 3 * n);
    const float* d = arena.upload(directions, 3 * n);
    float* t = arena.alloc<float>(n);
    int* tri = arena.alloc<int>(n);
    cudaEvent_t e0, e1;
    check(cudaEventCreate(&e0), "event");
    check(cudaEventCreate(&e1), "event");
    const unsigned threads = 128, blocks = unsigned((n + threads - 1) / threads);
    float best = 1e30f;
    for (int r = 0; r < repeats + 1; ++r) {  // the first launch warms up and is not counted
        check(cudaEventRecord(e0), "event");
        dbvh.with_tracer([&](const auto& tr) { trace_kernel<<<blocks, threads>>>(tr, o, d, n, tmax, any_hit, t, tri); });
        check(cudaGetLastError(), "trace kernel");
        check(cudaEventRecord(e1), "event");
        check(cudaEventSynchronize(e1), "trace kernel");
        float ms = 0.f;
        check(cudaEventElapsedTime(&ms, e0, e1), "event time");
        if (r > 0 && ms < best) best = ms;
    }
    cudaEventDestroy(e0);
    cudaEventDestroy(e1);
    check(cudaMemcpy(t_out, t, n * sizeof(float), cudaMemcpyDeviceToHost), "cudaMemcpy to host");
    check(cudaMemcpy(tri_out, tri, n * sizeof(int), cudaMemcpyDeviceToHost), "cudaMemcpy to host");
    return double(best);
}

}  // namespace rtsss::render
