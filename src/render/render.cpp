#include "render.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

#include "adaptive.h"
#include "cwbvh.h"
#include "embree_tracer.h"
#include "path.h"

namespace rtsss::render {

namespace {

// The film's sums over the passes, in double; sq: each pixel's samples' squared channel sums, summed (adaptive
// sampling).
// A session keeps one between renders (CpuScene::accumulate): `passes` counts what it holds.
struct CpuFilm {
    size_t N;
    int passes = 0;
    std::vector<double> color, albedo, normal, emission, depth, comp[4], sq;
    std::vector<uint64_t> lookups, fallbacks, traced;  // per pixel, Screen policies only (screen_space.h)
    explicit CpuFilm(size_t n, bool adaptive) : N(n) {
        for (auto* v : {&color, &albedo, &normal, &emission, &comp[0], &comp[1], &comp[2], &comp[3]})
            v->assign(3 * N, 0.0);
        depth.assign(N, 0.0);
        if (adaptive) sq.assign(N, 0.0);
    }
    void count_screen() { lookups.assign(N, 0); fallbacks.assign(N, 0); traced.assign(N, 0); }
    void clear() {
        for (auto* v : {&color, &albedo, &normal, &emission, &depth, &comp[0], &comp[1], &comp[2], &comp[3], &sq})
            std::fill(v->begin(), v->end(), 0.0);
        std::fill(lookups.begin(), lookups.end(), uint64_t(0));
        std::fill(fallbacks.begin(), fallbacks.end(), uint64_t(0));
        std::fill(traced.begin(), traced.end(), uint64_t(0));
        passes = 0;
    }
    void add(size_t pix, const PixelSample& ps) {
        for (int c = 0; c < 3; ++c) {
            const size_t i = 3 * pix + size_t(c);
            color[i] += ps.color[c];
            albedo[i] += ps.albedo[c];
            normal[i] += ps.normal[c];
            emission[i] += ps.emission[c];
            for (int k = 0; k < 4; ++k) comp[k][i] += ps.component[k][c];
        }
        if (!sq.empty()) {
            const double x = double(ps.color[0]) + double(ps.color[1]) + double(ps.color[2]);
            sq[pix] += x * x;
        }
        depth[pix] += ps.depth;
        if (!lookups.empty()) {
            lookups[pix] += uint64_t(ps.screen_lookups);
            fallbacks[pix] += uint64_t(ps.screen_fallbacks);
            traced[pix] += uint64_t(ps.screen_traced);
        }
    }
    // The means into out, of the layers asked for (RenderLayer bits): pixel p over samples[p] passes (or
    // `done` for every pixel when samples is empty).
    void average(RenderOutput& out, int done, const std::vector<int>& samples, unsigned layers) const {
        auto avg = [&](const std::vector<double>& s, size_t ch) {
            std::vector<float> v(s.size());
            for (size_t i = 0; i < s.size(); ++i) {
                const int n = samples.empty() ? done : samples[i / ch];
                v[i] = n > 0 ? float(s[i] * (1.0 / double(n))) : 0.f;
            }
            return v;
        };
        if (layers & kLayerColor) out.color = avg(color, 3);
        if (layers & kLayerAlbedo) out.albedo = avg(albedo, 3);
        if (layers & kLayerNormal) out.normal = avg(normal, 3);
        if (layers & kLayerEmission) out.emission = avg(emission, 3);
        if (layers & kLayerDepth) out.depth = avg(depth, 1);
        if (layers & kLayerComponents)
            for (int k = 0; k < 4; ++k) out.component[k] = avg(comp[k], 3);
        if (!samples.empty()) out.sample_count.assign(samples.begin(), samples.end());
        for (size_t p = 0; p < lookups.size(); ++p) {
            out.screen_lookups += lookups[p];
            out.screen_fallbacks += fallbacks[p];
            out.screen_traced += traced[p];
        }
    }
};

// Adaptive sampling's state on the CPU (adaptive.h): which pixels sample on, their last errors, and the passes
// each stopped one got.
struct CpuAdaptive {
    AdaptiveSchedule sched;
    std::vector<unsigned char> active;
    std::vector<float> err;
    std::vector<int> samples;
    double floor = -1.0;  // set at the first check
    size_t n_active;
    CpuAdaptive(const AdaptiveSchedule& s, size_t N) : sched(s), n_active(N), due(s.min_spp) {
        if (!s.on()) return;
        active.assign(N, kPixelSampling);
        err.assign(N, INFINITY);
        samples.assign(N, 0);
    }
    int due;  // the pass count of the next check
    bool skips(size_t pix) const { return !active.empty() && active[pix] == kPixelStopped; }
    // After `done` passes: the errors of the sampling pixels, then which of them stop (in two sweeps, so that
    // no pixel reads a neighbour's error of this check before it is written).
    template <class Arena>
    void check(Arena& arena, const CpuFilm& film, int W, int H, int done) {
        due = sched.next_check(done);
        if (floor < 0.0) {
            double total = 0.0;
            for (double v : film.color) total += v;
            floor = 0.01 * total / (double(done) * double(film.color.size()));
        }
        const size_t N = film.N;
        arena.execute([&] {
            tbb::parallel_for(size_t(0), N, [&](size_t p) {
                if (active[p]) err[p] = adaptive_pixel_error(&film.color[3 * p], film.sq[p], done, floor);
            });
        });
        std::vector<unsigned char> next(active);
        arena.execute([&] {
            tbb::parallel_for(0, H, [&](int y) {
                for (int x = 0; x < W; ++x) {
                    const size_t p = size_t(y) * size_t(W) + size_t(x);
                    if (active[p] == kPixelStopped) continue;
                    next[p] = adaptive_next_state(active[p], adaptive_below(err.data(), W, H, x, y, sched.threshold));
                    if (next[p] == kPixelStopped) samples[p] = done;
                }
            });
        });
        active.swap(next);
        n_active = N - size_t(std::count(active.begin(), active.end(), kPixelStopped));
    }
    // The sample counts, after the last pass (`done`): those still sampling got every pass.
    void finish(int done) {
        for (size_t p = 0; p < active.size(); ++p)
            if (active[p] != kPixelStopped) samples[p] = done;
    }
};

// spp passes (from pass first_pass on) added to `film` (fresh, or a session's), and the mean of every pass
// it holds in the layers asked for. screen: pass 1's buffers, sized here when the policy needs them.
template <class Tracer, class Policy>
RenderOutput render_with(const SceneData& scene, const Tracer& tracer, const IntegratorOptions& options,
                         const AdaptiveSchedule& sched, int spp, uint64_t seed, int threads,
                         const std::function<bool(int, int)>& progress, int first_pass, CpuFilm& film,
                         std::vector<ScreenTexel>& screen, unsigned layers) {
    const SceneView view = scene.view();
    const int W = view.width, H = view.height;
    CpuAdaptive adaptive(sched, film.N);

    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    // Screen-space diffusion (screen_space.h): pass 1 of every sample pass fills these for every pixel
    // (those adaptive sampling stopped included: their neighbours look them up).
    if (Policy::screen && screen.size() != film.N) screen.resize(film.N);
    if (Policy::screen && film.lookups.empty()) film.count_screen();
    const Integrator<Tracer, Policy> integ{view, tracer, options, Policy::screen ? screen.data() : nullptr};
    auto each_pixel = [&](auto&& f) {
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range2d<int>(0, H, 16, 0, W, 16), [&](const tbb::blocked_range2d<int>& r) {
                for (int y = r.rows().begin(); y < r.rows().end(); ++y)
                    for (int x = r.cols().begin(); x < r.cols().end(); ++x) f(x, y, size_t(y) * size_t(W) + size_t(x));
            });
        });
    };
    int done = 0;
    bool stopped = false;
    for (int pass = 0; pass < spp; ++pass) {
        const int p = first_pass + pass;  // the pass's own random stream
        if (Policy::screen)
            each_pixel([&](int x, int y, size_t pix) { screen[pix] = screen_texel(integ, x, y, seed, p); });
        each_pixel([&](int x, int y, size_t pix) {
            if (!adaptive.skips(pix)) film.add(pix, render_pixel_sample(integ, x, y, seed, p));
        });
        done = pass + 1;
        ++film.passes;  // counted before progress runs: an exception there leaves the film consistent
        if (sched.on() && done == adaptive.due && done < spp) adaptive.check(arena, film, W, H, done);
        const bool converged = adaptive.n_active == 0;
        if (progress && !progress(converged ? spp : done, spp)) {
            stopped = done < spp && !converged;
            break;
        }
        if (converged) break;
    }
    RenderOutput out;
    out.width = W;
    out.height = H;
    out.spp = film.passes;
    out.stopped = stopped;
    if (sched.on()) adaptive.finish(done);
    film.average(out, film.passes, adaptive.samples, layers);
    return out;
}

// The kernel of the options (integrator.h, with_base_policy), glass-capable always: the CPU builds one kernel of each
// estimator, no slower without glass in the scene (bench/RESULTS.md).
template <class Tracer>
RenderOutput render_policy(const SceneData& scene, const Tracer& tracer, const IntegratorOptions& options,
                           const AdaptiveSchedule& sched, int spp, uint64_t seed, int threads,
                           const std::function<bool(int, int)>& progress, int first_pass, CpuFilm& film,
                           std::vector<ScreenTexel>& screen, unsigned layers) {
    return with_base_policy(options, [&](auto policy) {
        return render_with<Tracer, WithGlass<decltype(policy)>>(scene, tracer, options, sched, spp, seed, threads, progress,
                                                     first_pass, film, screen, layers);
    });
}

}  // namespace

struct CpuScene::Impl {
    std::unique_ptr<SceneBvh> bvh;  // tracer bvh
    std::unique_ptr<EmbreeTracer> embree;
    // A session's film (accumulate), and its pass 1 buffers; made at the first call.
    std::unique_ptr<CpuFilm> film;
    std::vector<ScreenTexel> screen;

    RenderOutput run(const SceneData& scene, const IntegratorOptions& options, const AdaptiveSchedule& sched, int spp,
                     uint64_t seed, int threads, const std::function<bool(int, int)>& progress, int first_pass,
                     CpuFilm& f, std::vector<ScreenTexel>& sc, unsigned layers) const {
        if (bvh) {
            RenderOutput out = bvh->with_tracer([&](const auto& tracer) {
                return render_policy(scene, tracer, options, sched, spp, seed, threads, progress, first_pass, f, sc,
                                     layers);
            });
            out.bvh_nodes = int(bvh->nodes());
            return out;
        }
        return render_policy(scene, *embree, options, sched, spp, seed, threads, progress, first_pass, f, sc, layers);
    }
};

CpuScene::CpuScene(const SceneData& scene, CpuTracer tracer) : impl_(new Impl) {
    if (tracer == CpuTracer::bvh)
        impl_->bvh = std::make_unique<SceneBvh>(scene.positions, scene.indices, scene.bvh_builder, scene.bvh_layout);
    else impl_->embree = std::make_unique<EmbreeTracer>(scene.positions, scene.indices, scene.mesh_first_vertex,
                                                         scene.mesh_first_triangle);
}

CpuScene::~CpuScene() = default;

RenderOutput CpuScene::render(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                              int threads, const std::function<bool(int, int)>& progress,
                              const AdaptiveSchedule& sched, int first_pass) const {
    const SceneView v = scene.view();
    CpuFilm film(size_t(v.width) * size_t(v.height), sched.on());
    std::vector<ScreenTexel> screen;
    return impl_->run(scene, options, sched, spp, seed, threads, progress, first_pass, film, screen, kAllLayers);
}

RenderOutput CpuScene::accumulate(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                                  int threads, const std::function<bool(int, int)>& progress, int first_pass,
                                  unsigned layers) {
    const SceneView v = scene.view();
    const size_t N = size_t(v.width) * size_t(v.height);
    if (!impl_->film || impl_->film->N != N) impl_->film = std::make_unique<CpuFilm>(N, false);
    CpuFilm& film = *impl_->film;
    return impl_->run(scene, options, AdaptiveSchedule{}, spp, seed, threads, progress, first_pass + film.passes,
                      film, impl_->screen, layers);
}

void CpuScene::reset() {
    if (impl_->film) impl_->film->clear();
}

int CpuScene::passes() const { return impl_->film ? impl_->film->passes : 0; }

RenderOutput render_cpu(const SceneData& scene, const IntegratorOptions& options, int spp, uint64_t seed,
                        int threads, const std::function<bool(int, int)>& progress, CpuTracer tracer,
                        const AdaptiveSchedule& sched, int first_pass) {
    return CpuScene(scene, tracer).render(scene, options, spp, seed, threads, progress, sched, first_pass);
}

}  // namespace rtsss::render
