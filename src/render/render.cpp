#include "render.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "bvh.h"
#include "embree_tracer.h"
#include "path.h"

namespace rtsss::render {

namespace {

template <class Tracer, class Policy>
RenderOutput render_with(const SceneData& scene, const Tracer& tracer, const IntegratorOptions& options, int spp,
                         uint64_t seed, int threads, const std::function<bool(int, int)>& progress) {
    const SceneView view = scene.view();
    const Integrator<Tracer, Policy> integ{view, tracer, options};
    const int W = view.width, H = view.height;
    const size_t N = size_t(W) * size_t(H);
    std::vector<double> sum_color(3 * N, 0.0), sum_comp[4];
    for (auto& c : sum_comp) c.assign(3 * N, 0.0);
    std::vector<double> sum_albedo(3 * N, 0.0), sum_normal(3 * N, 0.0), sum_emission(3 * N, 0.0), sum_depth(N, 0.0);

    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    int done = 0;
    bool stopped = false;
    for (int pass = 0; pass < spp; ++pass) {
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range2d<int>(0, H, 16, 0, W, 16), [&](const tbb::blocked_range2d<int>& r) {
                for (int y = r.rows().begin(); y < r.rows().end(); ++y) {
                    for (int x = r.cols().begin(); x < r.cols().end(); ++x) {
                        const size_t pix = size_t(y) * size_t(W) + size_t(x);
                        const PixelSample ps = render_pixel_sample(integ, x, y, seed, pass);
                        for (int c = 0; c < 3; ++c) {
                            sum_color[3 * pix + size_t(c)] += ps.color[c];
                            sum_albedo[3 * pix + size_t(c)] += ps.albedo[c];
                            sum_normal[3 * pix + size_t(c)] += ps.normal[c];
                            sum_emission[3 * pix + size_t(c)] += ps.emission[c];
                            for (int k = 0; k < 4; ++k) sum_comp[k][3 * pix + size_t(c)] += ps.component[k][c];
                        }
                        sum_depth[pix] += ps.depth;
                    }
                }
            });
        });
        done = pass + 1;
        if (progress && !progress(done, spp)) {
            stopped = done < spp;
            break;
        }
    }
    RenderOutput out;
    out.width = W;
    out.height = H;
    out.spp = done;
    out.stopped = stopped;
    const double inv = done > 0 ? 1.0 / double(done) : 0.0;
    auto avg = [&](const std::vector<double>& s) {
        std::vector<float> v(s.size());
        for (size_t i = 0; i < s.size(); ++i) v[i] = float(s[i] * inv);
        return v;
    };
    out.color = avg(sum_color);
    out.albedo = avg(sum_albedo);
    out.normal = avg(sum_normal);
    out.emission = avg(sum_emission);
    out.depth = avg(sum_depth);
    for (int k = 0; k < 4; ++k) out.component[k] = avg(sum_comp[k]);
    return out;
}

// The kernel of the options (integrator.h): the study's when any rtxcr_* switch
// is on, the random walk's for randomwalk, the rough production one for rtsss
// with the dielectric interface, else the production one.
template <class Tracer>
RenderOutput render_policy(const SceneData& scene, const Tracer& tracer, const IntegratorOptions& options, int spp,
                           uint64_t seed, int threads, const std::function<bool(int, int)>& progress) {
    if (options.any_rtxcr())
        return render_with<Tracer, RtxcrStudy>(scene, tracer, options, spp, seed, threads, progress);
    if (options.type == IntegratorType::randomwalk)
        return render_with<Tracer, RandomWalk>(scene, tracer, options, spp, seed, threads, progress);
    if (uses_rough_kernel(options))
        return render_with<Tracer, ProductionRough>(scene, tracer, options, spp, seed, threads, progress);
    return render_with<Tracer, Production>(scene, tracer, options, spp, seed, threads, progress);
}

}  // namespace

RenderOutput render_cpu(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                        int threads, const std::function<bool(int, int)>& progress, CpuTracer tracer) {
    if (tracer == CpuTracer::bvh) {
        const Bvh bvh(scene.positions, scene.indices, 4, scene.bvh_builder);
        return render_policy(scene, BvhTracer{bvh.view()}, options, spp, seed, threads, progress);
    }
    const EmbreeTracer embree(scene.positions, scene.indices, scene.mesh_first_vertex, scene.mesh_first_triangle);
    return render_policy(scene, embree, options, spp, seed, threads, progress);
}

}  // namespace rtsss::render
