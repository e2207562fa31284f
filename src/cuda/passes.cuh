// The CUDA backend's passes: the film's device buffers, the per-pixel kernels and the loop of timed passes,
// templated on the estimator policy (integrator.h) and the tracer (bvh_layout: BvhTracer, CwbvhTracer).
// render_cuda.cu compiles them for the binary BVH and render_cuda_cwbvh.cu for the wide one: two translation
// units built side by side, so that the second layout does not double the build's longest step.
#pragma once

#include <cuda_runtime.h>

#include <functional>
#include <type_traits>

#include "../render/adaptive.h"
#include "../render/cwbvh.h"
#include "../render/path.h"
#include "device_memory.cuh"
#include "render_cuda.h"

namespace rtsss::render {

namespace gpu {

struct Accum {
    float *color, *albedo, *normal, *emission, *depth, *comp;  // comp: 4 x 3 per pixel
    // Adaptive sampling only (else null): each pixel's samples' squared channel sums, summed; which pixels sample
    // on, the last error of each pixel and the passes each stopped pixel got (adaptive.h).
    float* sq = nullptr;
    unsigned char* active = nullptr;
    float* err = nullptr;
    int* samples = nullptr;
    // Screen-space diffusion only (else null): its buffers (screen_space.h) and, per pixel, the disk samples
    // looked up, those the lookup rejected and those whose camera chord was traced.
    ScreenTexel* screen = nullptr;
    unsigned long long *lookups = nullptr, *fallbacks = nullptr, *traced = nullptr;
};

// A BVH tracer with per-thread counts of its queries (the counted pass).
template <class Tracer>
struct CountingTracer {
    Tracer t;
    mutable unsigned closest = 0, shadow = 0, all = 0;
    __host__ __device__ Hit intersect(Vec3 o, Vec3 d, float tmin, float tmax) const {
        ++closest;
        return t.intersect(o, d, tmin, tmax);
    }
    __host__ __device__ bool occluded(Vec3 o, Vec3 d, float tmin, float tmax) const {
        ++shadow;
        return t.occluded(o, d, tmin, tmax);
    }
    __host__ __device__ int intersect_all(Vec3 o, Vec3 d, float tmin, float tmax, Hit* hits, int max_hits) const {
        ++all;
        return t.intersect_all(o, d, tmin, tmax, hits, max_hits);
    }
};

template <class T>
struct is_counting : std::false_type {};
template <class T>
struct is_counting<CountingTracer<T>> : std::true_type {};

// Screen-space diffusion's pass 1 (screen_space.h), for every pixel: the G-buffer and cached irradiance.
// Tracer: BvhTracer or CwbvhTracer (the layouts, bvh_layout), or a CountingTracer of one.
template <class Policy, class Tracer>
__global__ void screen_pass(SceneView s, Tracer tracer, IntegratorOptions opt, uint64_t seed, int pass,
                            ScreenTexel* screen, unsigned long long* counts = nullptr) {
    const int x = int(blockIdx.x * blockDim.x + threadIdx.x), y = int(blockIdx.y * blockDim.y + threadIdx.y);
    if (x >= s.width || y >= s.height) return;
    const Integrator<Tracer, Policy> integ{s, tracer, opt};
    screen[size_t(y) * size_t(s.width) + size_t(x)] = screen_texel(integ, x, y, seed, pass);
    if constexpr (is_counting<Tracer>::value) {  // the counted pass
        atomicAdd(counts + 0, (unsigned long long)tracer.closest);
        atomicAdd(counts + 1, (unsigned long long)tracer.shadow);
        atomicAdd(counts + 2, (unsigned long long)tracer.all);
    }
}

// One sample per pixel. Policy: one of integrator.h's (a kernel each, so the
// production kernel carries none of the others' code); a Screen policy reads
// the buffers its screen_pass wrote.
template <class Policy, class Tracer>
__global__ void render_pass(SceneView s, Tracer tracer, IntegratorOptions opt, uint64_t seed, int pass, Accum acc) {
    const int x = int(blockIdx.x * blockDim.x + threadIdx.x), y = int(blockIdx.y * blockDim.y + threadIdx.y);
    if (x >= s.width || y >= s.height) return;
    const size_t pix = size_t(y) * size_t(s.width) + size_t(x);
    if (acc.active && acc.active[pix] == kPixelStopped) return;
    const Integrator<Tracer, Policy> integ{s, tracer, opt, Policy::screen ? acc.screen : nullptr};
    const PixelSample ps = render_pixel_sample(integ, x, y, seed, pass);
    if (Policy::screen) {
        acc.lookups[pix] += (unsigned long long)ps.screen_lookups;
        acc.fallbacks[pix] += (unsigned long long)ps.screen_fallbacks;
        acc.traced[pix] += (unsigned long long)ps.screen_traced;
    }
    for (int c = 0; c < 3; ++c) {
        acc.color[3 * pix + c] += ps.color[c];
        acc.albedo[3 * pix + c] += ps.albedo[c];
        acc.normal[3 * pix + c] += ps.normal[c];
        acc.emission[3 * pix + c] += ps.emission[c];
        for (int k = 0; k < 4; ++k) acc.comp[(size_t(k) * size_t(s.width) * size_t(s.height) + pix) * 3 + c] += ps.component[k][c];
    }
    acc.depth[pix] += ps.depth;
    if (acc.sq) {
        const float v = ps.color[0] + ps.color[1] + ps.color[2];
        acc.sq[pix] += v * v;
    }
}

// One pass that only counts the queries (its image is discarded); screen: its pass 1's buffers.
template <class Policy, class Tracer>
__global__ void count_pass(SceneView s, Tracer bvh, IntegratorOptions opt, uint64_t seed, int pass,
                           unsigned long long* counts, const ScreenTexel* screen) {
    const int x = int(blockIdx.x * blockDim.x + threadIdx.x), y = int(blockIdx.y * blockDim.y + threadIdx.y);
    if (x >= s.width || y >= s.height) return;
    const CountingTracer<Tracer> tracer{bvh};
    const Integrator<CountingTracer<Tracer>, Policy> integ{s, tracer, opt, screen};
    const PixelSample ps = render_pixel_sample(integ, x, y, seed, pass);
    (void)ps;
    atomicAdd(counts + 0, (unsigned long long)tracer.closest);
    atomicAdd(counts + 1, (unsigned long long)tracer.shadow);
    atomicAdd(counts + 2, (unsigned long long)tracer.all);
}

// Adaptive sampling's check after `done` passes (render_cuda.cu).
unsigned adaptive_check(DeviceArena& arena, const Accum& acc, int W, int H, int done, float threshold, double& floor,
                        unsigned*& n_active);

// The timed passes of one policy's kernel: frame times into st; the passes done.
// With adaptive sampling, a check follows the passes it is due after (adaptive.h), outside the frame times.
template <class Policy, class Tracer>
int timed_passes(DeviceArena& arena, const SceneView& v, const Tracer& bv, const IntegratorOptions& options,
                 const AdaptiveSchedule& sched, int spp, uint64_t seed, const Accum& acc,
                 const std::function<bool(int, int)>& progress, CudaStats& st, bool& stopped, int first_pass,
                 int* kept_passes) {
    cudaEvent_t e0, e1, es;  // es: the end of the screen pass
    check(cudaEventCreate(&e0), "event");
    check(cudaEventCreate(&e1), "event");
    check(cudaEventCreate(&es), "event");
    const dim3 block(16, 8);
    const dim3 grid(unsigned((v.width + 15) / 16), unsigned((v.height + 7) / 8));
    int done = 0;
    double sum_ms = 0.0, min_ms = 1e30, floor = -1.0;
    unsigned* n_active = nullptr;
    int due = sched.min_spp;  // the pass count of the next adaptive check
    double sum_screen = 0.0, min_screen = 1e30;
    for (int pass = 0; pass < spp; ++pass) {
        check(cudaEventRecord(e0), "event");
        if constexpr (Policy::screen) {
            screen_pass<Policy, Tracer><<<grid, block>>>(v, bv, options, seed, first_pass + pass, acc.screen);
            check(cudaGetLastError(), "screen kernel launch");
            check(cudaEventRecord(es), "event");
        }
        render_pass<Policy, Tracer><<<grid, block>>>(v, bv, options, seed, first_pass + pass, acc);
        check(cudaGetLastError(), "kernel launch");
        check(cudaEventRecord(e1), "event");
        check(cudaEventSynchronize(e1), "kernel");
        float ms = 0.f, ms_screen = 0.f;
        check(cudaEventElapsedTime(&ms, e0, e1), "event time");
        if (Policy::screen) check(cudaEventElapsedTime(&ms_screen, e0, es), "event time");
        if (pass == 0) {
            st.first_frame_ms = ms;
            st.mean_screen_pass_ms = st.min_screen_pass_ms = ms_screen;  // (kept when it is the only pass)
        } else {
            sum_ms += ms;
            min_ms = ms < min_ms ? ms : min_ms;
            sum_screen += ms_screen;
            min_screen = ms_screen < min_screen ? ms_screen : min_screen;
        }
        done = pass + 1;
        if (kept_passes) ++*kept_passes;  // a session's count, before progress runs (which may throw)
        bool converged = false;
        if (sched.on() && done == due && done < spp) {
            due = sched.next_check(done);
            converged = adaptive_check(arena, acc, v.width, v.height, done, sched.threshold, floor, n_active) == 0;
            ++st.adaptive_checks;
        }
        if (progress && !progress(converged ? spp : done, spp)) {
            stopped = done < spp && !converged;
            break;
        }
        if (converged) break;
    }
    cudaEventDestroy(e0);
    cudaEventDestroy(e1);
    cudaEventDestroy(es);
    if (Policy::screen && done > 1) {
        st.mean_screen_pass_ms = sum_screen / double(done - 1);
        st.min_screen_pass_ms = min_screen;
    }
    cudaFuncAttributes fa;
    check(cudaFuncGetAttributes(&fa, render_pass<Policy, Tracer>), "cudaFuncGetAttributes");
    st.kernel_registers = fa.numRegs;
    st.kernel_local_bytes = int(fa.localSizeBytes);
    st.mean_frame_ms = done > 1 ? sum_ms / double(done - 1) : st.first_frame_ms;
    st.min_frame_ms = done > 1 ? min_ms : st.first_frame_ms;
    return done;
}

// One untimed pass counting the traversal queries (a Screen policy's pass 1 among them).
template <class Policy, class Tracer>
void count_queries_pass(DeviceArena& arena, const SceneView& v, const Tracer& bv, const IntegratorOptions& options,
                        uint64_t seed, ScreenTexel* screen, CudaStats& st) {
    unsigned long long* counts = arena.zeros<unsigned long long>(3);
    const dim3 block(16, 8);
    const dim3 grid(unsigned((v.width + 15) / 16), unsigned((v.height + 7) / 8));
    if constexpr (Policy::screen) {
        screen_pass<Policy, CountingTracer<Tracer>><<<grid, block>>>(v, CountingTracer<Tracer>{bv}, options, seed, 0, screen,
                                                                    counts);
        check(cudaGetLastError(), "count kernel launch");
    }
    count_pass<Policy, Tracer><<<grid, block>>>(v, bv, options, seed, 0, counts, screen);
    check(cudaGetLastError(), "count kernel launch");
    const auto h = download_array<unsigned long long, 3>(counts);
    st.rays_closest = h[0];
    st.rays_shadow = h[1];
    st.rays_all = h[2];
}

// spp passes with one policy's kernels (integrator.h) into the accumulators acc (arena: what the passes
// allocate besides), from pass first_pass on; the passes done.
template <class Policy, class Tracer>
int render_with(DeviceArena& arena, const SceneView& v, const Tracer& bv, const IntegratorOptions& options,
                const AdaptiveSchedule& sched, int spp, uint64_t seed, const std::function<bool(int, int)>& progress,
                CudaStats& st, bool count_queries, int first_pass, const Accum& acc, bool& stopped,
                int* kept_passes = nullptr) {
    check(cudaDeviceSynchronize(), "upload");
    stopped = false;
    const int done = timed_passes<Policy, Tracer>(arena, v, bv, options, sched, spp, seed, acc, progress, st, stopped,
                                                  first_pass, kept_passes);
    if (count_queries && !stopped) count_queries_pass<Policy, Tracer>(arena, v, bv, options, seed, acc.screen, st);
    return done;
}

// The policies the kernels are compiled for (integrator.h's with_policy), and one explicit instantiation of
// the passes. One translation unit each, compiled side by side: render_cuda.cu (BvhTracer), render_cuda_cwbvh.cu
// (CwbvhTracer), and their glass-capable twins render_cuda_glass.cu and render_cuda_cwbvh_glass.cu (WithGlass,
// for scenes that hold a dielectric); render_cuda.cu declares the other three's extern.
#define RTSSS_CUDA_POLICIES(X, T) \
    X(Production, T) X(ProductionRough, T) X(ProductionScreen, T) X(ProductionRoughScreen, T) X(RandomWalk, T) \
    X(RtxcrStudy, T)
#define RTSSS_CUDA_GLASS_POLICIES(X, T)                                                                       \
    X(WithGlass<Production>, T) X(WithGlass<ProductionRough>, T) X(WithGlass<ProductionScreen>, T)             \
    X(WithGlass<ProductionRoughScreen>, T) X(WithGlass<RandomWalk>, T) X(WithGlass<RtxcrStudy>, T)
#define RTSSS_CUDA_RENDER_WITH(P, T)                                                                               \
    template int render_with<P, T>(DeviceArena&, const SceneView&, const T&, const IntegratorOptions&,             \
                                   const AdaptiveSchedule&, int, uint64_t, const std::function<bool(int, int)>&,   \
                                   CudaStats&, bool, int, const Accum&, bool&, int*);
#define RTSSS_CUDA_EXTERN_RENDER_WITH(P, T) extern RTSSS_CUDA_RENDER_WITH(P, T)

}  // namespace gpu

}  // namespace rtsss::render
