// rtsss._core.render and Session: the core-scene and options dicts read by scene_dict.h, then the CPU or
// CUDA render loop, and the tools' entry points. The binding only converts: what a material, an option or
// a limit means is decided in src/render.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "../cuda/render_cuda.h"
#include "../bench/bench_trace.h"
#include "../render/cwbvh.h"
#include "../render/embree_tracer.h"
#include "../render/option_table.h"
#include "../render/render.h"
#include "../validation/searchlight.h"
#include "scene_dict.h"

namespace nb = nanobind;

namespace rtsss::py {
namespace {

using namespace rtsss::render;

template <class T>
nb::ndarray<nb::numpy, float> image_out(const std::vector<T>& v, int h, int w, int c) {
    float* data = new float[v.size()];
    std::copy(v.begin(), v.end(), data);
    nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<float*>(p); });
    return nb::ndarray<nb::numpy, float>(data, {size_t(h), size_t(w), size_t(c)}, owner);
}

// A float layer handed to numpy without a copy (a 1080p frame's colour is 25 MB): the array owns the vector.
nb::ndarray<nb::numpy, float> image_out(std::vector<float>&& v, int h, int w, int c) {
    auto owned = std::make_unique<std::vector<float>>(std::move(v));
    float* data = owned->data();
    nb::capsule owner(owned.get(), [](void* p) noexcept { delete static_cast<std::vector<float>*>(p); });
    owned.release();  // (the capsule owns it now)
    return nb::ndarray<nb::numpy, float>(data, {size_t(h), size_t(w), size_t(c)}, owner);
}

// The four components of rtsss's image, by name (RenderOutput::component's order).
constexpr const char* kComponentNames[4] = {"specular", "diffusion", "transmission", "single_scattering"};

// A scene prepared once for repeated renders with fixed options (rtsss.Session, and each rtsss.render):
// the scene's arrays and its tracer (Embree or our BVH on the CPU, the device copy on the GPU).
struct Session {
    RenderSettings rs;
    std::unique_ptr<SceneData> scene;
    std::unique_ptr<CpuScene> cpu;
    std::unique_ptr<CudaScene> gpu;
    // One call at a time changes the kept film and the camera (renders run with the GIL released, so two
    // Python threads could otherwise reach them together). Taken after the GIL is released, never while
    // holding it: a render's progress callback takes the GIL under this lock.
    std::mutex mu;
    std::atomic<std::thread::id> owner{};  // the thread inside, while one is

    // The lock of one call; a progress callback that calls back into its own session (on the thread that
    // holds the lock) is refused instead of waiting for itself.
    struct Exclusive {
        Session& s;
        explicit Exclusive(Session& session) : s(session) {
            if (s.owner.load() == std::this_thread::get_id())
                throw std::runtime_error("a session's progress callback may not call the session");
            s.mu.lock();
            s.owner.store(std::this_thread::get_id());
        }
        ~Exclusive() {
            s.owner.store(std::thread::id{});
            s.mu.unlock();
        }
    };

    Session(nb::dict core, nb::dict opts) : rs(settings(opts)), scene(parse_scene(core, rs)) {
        const bool use_cuda = rs.backend.device == Device::cuda;
        if (use_cuda) {
            std::string why;
            if (!cuda_available(&why)) throw std::invalid_argument("device = 'cuda': " + why);
        }
        nb::gil_scoped_release release;
        if (use_cuda) gpu = std::make_unique<CudaScene>(*scene);
        else cpu = std::make_unique<CpuScene>(*scene, rs.backend.tracer);
    }

    // The progress callback in the core's terms (passes done, of total), called with the GIL held.
    std::function<bool(int, int)> callback(const nb::object& progress) const {
        const int pixels = scene->camera.width * scene->camera.height;
        return [&progress, pixels](int done, int total) -> bool {
            if (progress.is_none()) return true;
            nb::gil_scoped_acquire acquire;
            // 64-bit: a 64 x 64 render at 10^6 spp counts 4.1e9 samples (an int wrapped, issue 11).
            nb::object r = progress(int64_t(done) * int64_t(pixels), int64_t(total) * int64_t(pixels));
            return r.is_none() || nb::cast<bool>(r);
        };
    }

    static void check_spp(int spp) {
        if (spp < 1 || spp > kMaxSpp) throw std::invalid_argument("spp = " + std::to_string(spp) + " is out of range");
    }

    // spp passes from pass first_pass on (the options' spp and first_pass when negative).
    nb::dict render(nb::object progress, int spp, int first_pass) {
        const IntegratorOptions& opt = rs.integrator;
        if (spp < 0) spp = rs.spp;
        if (first_pass < 0) first_pass = rs.backend.first_pass;
        check_spp(spp);
        CudaStats cuda_stats;
        RenderOutput out;
        {
            nb::gil_scoped_release release;
            const Exclusive lock(*this);
            const auto cb = callback(progress);
            const AdaptiveSchedule sched =
                adaptive_schedule(rs.backend.adaptive_threshold, rs.backend.adaptive_min_spp, spp);
            if (gpu) out = gpu->render(*scene, opt, spp, rs.seed, cb, &cuda_stats, rs.backend.count_queries, sched,
                                       first_pass);
            else out = cpu->render(*scene, opt, spp, rs.seed, rs.threads, cb, sched, first_pass);
        }
        return output(std::move(out), cuda_stats);
    }

    // Temporal accumulation (CpuScene::accumulate, CudaScene::accumulate): spp more passes into the film kept
    // between calls, from the options' first_pass plus the passes it holds; the mean of all of them, in the
    // layers named (render()'s names; the four components come together), spp = the passes it holds.
    nb::dict accumulate(nb::object progress, int spp, const std::vector<std::string>& layers) {
        check_spp(spp);
        unsigned mask = 0;
        for (const std::string& name : layers) mask |= layer_bit(name);
        if ((mask & kLayerComponents) && rs.integrator.type != IntegratorType::rtsss)
            throw std::invalid_argument("layers: the components (specular, diffusion, transmission, "
                                        "single_scattering) are layers of the rtsss integrator only");
        if (rs.backend.adaptive_threshold > 0.f)
            throw std::invalid_argument("adaptive_threshold: a session's film accumulates without adaptive sampling");
        CudaStats cuda_stats;
        RenderOutput out;
        {
            nb::gil_scoped_release release;
            const Exclusive lock(*this);
            const int held = held_passes();
            if (spp > kMaxSpp - held)
                throw std::invalid_argument("spp = " + std::to_string(spp) + ": the session's film holds " +
                                            std::to_string(held) + " passes, and holds at most " +
                                            std::to_string(kMaxSpp) + " (move the camera or reset it)");
            const auto cb = callback(progress);
            const int first = rs.backend.first_pass;
            if (gpu) out = gpu->accumulate(*scene, rs.integrator, spp, rs.seed, cb, &cuda_stats, first, mask);
            else out = cpu->accumulate(*scene, rs.integrator, spp, rs.seed, rs.threads, cb, first, mask);
        }
        return output(std::move(out), cuda_stats);
    }

    void reset() {
        nb::gil_scoped_release release;
        const Exclusive lock(*this);
        clear_film();
    }

    int passes() {
        nb::gil_scoped_release release;
        const Exclusive lock(*this);
        return held_passes();
    }

    // The kept film, under the lock.
    void clear_film() {
        if (gpu) gpu->reset();
        else cpu->reset();
    }
    int held_passes() const { return gpu ? gpu->passes() : cpu->passes(); }

    static unsigned layer_bit(const std::string& name) {
        if (name == "color") return kLayerColor;
        if (name == "albedo") return kLayerAlbedo;
        if (name == "normal") return kLayerNormal;
        if (name == "emission") return kLayerEmission;
        if (name == "depth") return kLayerDepth;
        for (const char* c : kComponentNames)
            if (name == c) return kLayerComponents;
        throw std::invalid_argument("layers: unknown layer '" + name + "' (expected color, albedo, normal, emission, "
                                    "depth, specular, diffusion, transmission or single_scattering)");
    }

    // A new camera pose and field of view (the film's size stays; a different one is an error); the kept
    // film starts over.
    void set_camera(nb::dict cam) {
        const CameraInput c = camera_input(cam);
        if (c.width != scene->camera.width || c.height != scene->camera.height)
            throw std::invalid_argument("camera: a session's film is " + std::to_string(scene->camera.width) + "x" +
                                        std::to_string(scene->camera.height) + ", not " + std::to_string(c.width) +
                                        "x" + std::to_string(c.height) + " (start another session)");
        nb::gil_scoped_release release;
        const Exclusive lock(*this);
        scene->set_camera(c);
        clear_film();
    }

    nb::dict output(RenderOutput&& out, const CudaStats& cuda_stats) const {
        const IntegratorOptions& opt = rs.integrator;
        const bool use_cuda = bool(gpu);
        nb::dict res;
        const int H = out.height, W = out.width;
        // (a session's accumulate() leaves the layers it was not asked for empty)
        if (!out.color.empty()) res["color"] = image_out(std::move(out.color), H, W, 3);
        if (!out.albedo.empty()) res["albedo"] = image_out(std::move(out.albedo), H, W, 3);
        if (!out.normal.empty()) res["normal"] = image_out(std::move(out.normal), H, W, 3);
        if (!out.depth.empty()) res["depth"] = image_out(std::move(out.depth), H, W, 1);
        if (!out.emission.empty()) res["emission"] = image_out(std::move(out.emission), H, W, 3);
        if (opt.type == IntegratorType::rtsss && !out.component[0].empty()) {
            for (int k = 0; k < 4; ++k) res[kComponentNames[k]] = image_out(std::move(out.component[k]), H, W, 3);
        }
        if (!out.sample_count.empty()) res["sample_count"] = image_out(out.sample_count, H, W, 1);
        res["spp"] = out.spp;
        res["stopped"] = out.stopped;
        if (out.bvh_nodes > 0) res["bvh_nodes"] = out.bvh_nodes;
        if (out.screen_lookups > 0) {  // screen-space diffusion (screen_space.h)
            nb::dict sc;
            sc["screen_lookups"] = out.screen_lookups;
            sc["screen_fallbacks"] = out.screen_fallbacks;
            sc["screen_traced"] = out.screen_traced;
            res["screen"] = sc;
        }
        if (use_cuda) {
            nb::dict c;
            c["device"] = cuda_stats.device;
            c["build_ms"] = cuda_stats.build_ms;
            c["upload_ms"] = cuda_stats.upload_ms;
            c["first_frame_ms"] = cuda_stats.first_frame_ms;
            c["mean_frame_ms"] = cuda_stats.mean_frame_ms;
            c["min_frame_ms"] = cuda_stats.min_frame_ms;
            if (uses_screen_kernel(opt)) {
                c["mean_screen_pass_ms"] = cuda_stats.mean_screen_pass_ms;
                c["min_screen_pass_ms"] = cuda_stats.min_screen_pass_ms;
            }
            c["download_ms"] = cuda_stats.download_ms;
            c["adaptive_checks"] = cuda_stats.adaptive_checks;
            c["device_bytes"] = cuda_stats.device_bytes;
            c["scene_bytes"] = cuda_stats.scene_bytes;
            c["bvh_nodes"] = cuda_stats.bvh_nodes;
            c["kernel_registers"] = cuda_stats.kernel_registers;
            c["kernel_local_bytes"] = cuda_stats.kernel_local_bytes;
            c["rays_closest"] = cuda_stats.rays_closest;
            c["rays_shadow"] = cuda_stats.rays_shadow;
            c["rays_all"] = cuda_stats.rays_all;
            res["cuda"] = c;
        }
        return res;
    }
};

nb::dict render(nb::dict core, nb::dict opts, nb::object progress) {
    Session session(core, opts);
    return session.render(progress, -1, -1);
}

}  // namespace

nb::dict bench_trace(nb::dict core, nb::dict opts, uint64_t primary, int rounds, uint64_t seed) {
    std::unique_ptr<SceneData> scene = parse_scene(core, settings(opts));
    TraceBenchmark b;
    {
        nb::gil_scoped_release release;
        b = benchmark_tracing(*scene, primary, rounds, seed);
    }
    nb::dict d;
    d["rays"] = b.rays;
    d["hits"] = b.hits;
    d["bare_hits"] = b.bare_hits;
    d["tracer_seconds"] = b.tracer_seconds;
    d["bare_seconds"] = b.bare_seconds;
    d["tracer_shadow_seconds"] = b.tracer_shadow_seconds;
    d["bare_shadow_seconds"] = b.bare_shadow_seconds;
    d["triangles"] = scene->indices.size() / 3;
    return d;
}

nb::dict compare_tracers_py(nb::dict core, nb::dict opts, uint64_t rays, uint64_t seed) {
    std::unique_ptr<SceneData> scene = parse_scene(core, settings(opts));
    TracerAgreement a;
    {
        nb::gil_scoped_release release;
        a = compare_tracers(*scene, rays, seed);
    }
    nb::dict d;
    d["rays"] = a.rays;
    d["hits"] = a.hits;
    d["same_triangle"] = a.same_triangle;
    d["same_distance"] = a.same_distance;
    d["occlusion_agree"] = a.occlusion_agree;
    d["all_hits_agree"] = a.all_hits_agree;
    d["all_hits_total"] = a.all_hits_total;
    d["all_hits_duplicates"] = a.all_hits_duplicates;
    d["max_relative_t_error"] = a.max_relative_t_error;
    d["bvh_nodes"] = a.bvh_nodes;
    d["bvh_depth"] = a.bvh_depth;
    return d;
}

nb::dict bvh_info_py(nb::dict core, nb::dict opts) {
    std::unique_ptr<SceneData> scene = parse_scene(core, settings(opts));
    std::unique_ptr<SceneBvh> bvh;
    {
        nb::gil_scoped_release release;
        bvh = std::make_unique<SceneBvh>(scene->positions, scene->indices, scene->bvh_builder, scene->bvh_layout);
    }
    const Bvh& b = bvh->binary;
    nb::dict d;
    d["layout"] = bvh->wide ? "cwbvh" : "bvh2";
    d["triangles"] = scene->indices.size() / 3;
    d["references"] = b.tris.size();
    d["sah_cost"] = b.sah_cost;  // of the binary tree (the wide one's is built from it)
    d["node_visits"] = bvh->node_visits();
    d["triangle_tests"] = bvh->triangle_tests();
    d["inner_nodes"] = bvh->nodes();
    d["depth"] = bvh->depth();
    d["bytes"] = bvh->bytes();
    d["build_ms"] = b.build_ms + (bvh->wide ? bvh->wide->build_ms : 0.0);
    if (bvh->wide) d["binary_depth"] = b.depth;
    return d;
}

using Rays = nb::ndarray<const float, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

// (t, tri, best kernel ms) of tracing rays on the GPU; and the same rays with Embree for comparison.
nb::tuple trace_rays_py(nb::dict core, nb::dict opts, Rays origins, Rays directions, float tmax, bool any_hit,
                        int repeats, std::string device) {
    if (origins.shape(1) != 3 || directions.shape(1) != 3 || origins.shape(0) != directions.shape(0))
        fail("origins, directions", "expected two float32 arrays of shape (N, 3)");
    std::unique_ptr<SceneData> scene = parse_scene(core, settings(opts));
    const size_t n = origins.shape(0);
    float* t = new float[n];
    int* tri = new int[n];
    double ms = 0.0;
    {
        nb::gil_scoped_release release;
        if (device == "cuda") {
            ms = trace_cuda(*scene, origins.data(), directions.data(), n, tmax, any_hit, repeats, t, tri);
        } else {
            const EmbreeTracer tracer(scene->positions, scene->indices, scene->mesh_first_vertex,
                                      scene->mesh_first_triangle);
            const float* o = origins.data();
            const float* d = directions.data();
            for (size_t i = 0; i < n; ++i) {
                const Vec3 oo(o[3 * i], o[3 * i + 1], o[3 * i + 2]), dd(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
                if (any_hit) {
                    const bool occ = tracer.occluded(oo, dd, 0.f, tmax);
                    t[i] = occ ? 0.f : -1.f;
                    tri[i] = -1;
                } else {
                    const Hit h = tracer.intersect(oo, dd, 0.f, tmax);
                    t[i] = h.valid() ? h.t : -1.f;
                    tri[i] = h.tri;
                }
            }
        }
    }
    nb::capsule ot(t, [](void* p) noexcept { delete[] static_cast<float*>(p); });
    nb::capsule oi(tri, [](void* p) noexcept { delete[] static_cast<int*>(p); });
    return nb::make_tuple(nb::ndarray<nb::numpy, float>(t, {n}, ot), nb::ndarray<nb::numpy, int>(tri, {n}, oi), ms);
}

nb::tuple cuda_available_py() {
    std::string why;
    const bool ok = cuda_available(&why);
    return nb::make_tuple(ok, why);
}

nb::list spectrum(Spectrum c) {
    nb::list l;
    for (int i = 0; i < 3; ++i) l.append(c[i]);
    return l;
}

// The option table (src/render/options.h) as a list of dicts, in table order.
nb::list option_table_py() {
    nb::list rows;
    for (const OptionSpec& o : option_table()) {
        nb::dict d;
        static const char* kinds[] = {"boolean", "integer", "number", "choice"};
        d["name"] = o.name;
        d["kind"] = kinds[int(o.kind)];
        d["group"] = o.group;
        d["applies"] = o.applies;
        d["doc"] = o.doc;
        switch (o.kind) {
            case OptionKind::boolean: d["default"] = o.default_value != 0.0; break;
            case OptionKind::integer:
                d["default"] = (long long)o.default_value;
                d["min"] = (long long)o.lo;
                d["max"] = (long long)o.hi;
                break;
            case OptionKind::number: d["default"] = o.default_value; d["min"] = o.lo; break;
            case OptionKind::choice: {
                nb::list names;
                for (int i = 0; i < o.choices.count; ++i) names.append(o.choices.names[i]);
                d["choices"] = names;
                d["default"] = o.choices.names[int(o.default_value)];
                break;
            }
        }
        rows.append(d);
    }
    return rows;
}

nb::dict enum_names_py() {
    auto list = [](EnumNames e) {
        nb::list l;
        for (int i = 0; i < e.count; ++i) l.append(e.names[i]);
        return l;
    };
    nb::dict d;
    d["integrator"] = list(enum_names(kIntegratorNames));
    d["material"] = list(enum_names(kMaterialTypeNames));
    d["light"] = list(enum_names(kLightTypeNames));
    d["profile_albedo"] = list(enum_names(kProfileAlbedoNames));
    d["searchlight_boundary"] = list(enum_names(validation::kSearchlightBoundaryNames));
    // MaterialCheck's fields (index = MaterialField value) and their valid ranges
    nb::list fields, expected;
    for (int f = 0; f <= int(MaterialField::anisotropy); ++f) {
        MaterialCheck c;
        c.field = MaterialField(f);
        fields.append(c.field_name());
        expected.append(c.expected());
    }
    d["material_field"] = fields;
    d["material_field_expected"] = expected;
    for (const OptionSpec& o : option_table())
        if (o.kind == OptionKind::choice) d[o.name] = list(o.choices);
    return d;
}

nb::dict limits_py() {
    nb::dict d;
    d["max_resolution"] = kMaxResolution;
    d["max_pixels"] = kMaxPixels;
    d["max_spp"] = kMaxSpp;
    d["max_threads"] = kMaxThreads;
    d["max_coordinate"] = double(kMaxCoordinate);
    d["max_mean_free_path"] = double(kMaxMeanFreePath);
    d["max_radiance"] = double(kMaxRadiance);
    d["ray_epsilon_scale"] = double(kRayEpsilonScale);   // (tracer.h's ray_epsilon)
    return d;
}

nb::dict material_defaults_py() {
    nb::dict out;
    for (int t = 0; t < kMaterialTypes; ++t) {
        const MaterialDesc m = default_material(MaterialType(t));
        nb::dict d;
        if (m.type == MaterialType::subsurface) {
            d["transmission_color"] = spectrum(m.sss.transmission_color);
            d["scattering_color"] = spectrum(m.sss.scattering_color);
            d["scale"] = m.sss.scale;
            d["anisotropy"] = m.sss.anisotropy;
        } else if (m.type == MaterialType::dielectric) {
            d["attenuation_color"] = spectrum(m.attenuation_color);
            d["attenuation_distance"] = m.attenuation_distance;
        } else {
            d["color"] = spectrum(m.color);
        }
        if (m.type != MaterialType::diffuse) d["roughness"] = m.roughness;
        if (m.type != MaterialType::diffuse && m.type != MaterialType::conductor) d["ior"] = m.ior;
        out[kMaterialTypeNames[t]] = d;
    }
    return out;
}

void bind_render(nb::module_& m) {
    m.def("option_table", &option_table_py,
          "Every render option (name, kind, group, default, min/max or choices, applies, doc), in table order.");
    m.def("enum_names", &enum_names_py, "The names of every enum value a scene or option may name.");
    m.def("limits", &limits_py, "Resolution, pixel, spp and thread limits shared by every front end.");
    m.def("material_defaults", &material_defaults_py, "The default of every material field, by material type.");
    m.def("cuda_available", &cuda_available_py, "(available, reason) of the CUDA backend in this build.");
    m.def("adaptive_checks",
          [](float threshold, int min_spp, int spp) {
              const AdaptiveSchedule s = adaptive_schedule(threshold, min_spp, spp);
              return nb::make_tuple(s.min_spp, s.next_check(s.min_spp));
          },
          nb::arg("threshold"), nb::arg("min_spp"), nb::arg("spp"),
          "(first, second) check of adaptive sampling's schedule (src/render/adaptive.h): a pixel stops at the "
          "second at the earliest.");
    m.def("trace_rays", &trace_rays_py, nb::arg("core"), nb::arg("options"), nb::arg("origins"),
          nb::arg("directions"), nb::arg("tmax"), nb::arg("any_hit"), nb::arg("repeats"), nb::arg("device"),
          "Traces rays with the GPU BVH (device 'cuda') or Embree ('cpu'): (t, tri, best kernel ms).");
    m.def("bvh_info", &bvh_info_py, nb::arg("core"), nb::arg("options"),
          "The GPU BVH of a scene (options['bvh_builder']): nodes, references, depth, SAH cost, build time.");
    m.def("compare_tracers", &compare_tracers_py, nb::arg("core"), nb::arg("options"), nb::arg("rays"),
          nb::arg("seed"), "Agreement of the GPU-layout BVH tracer with Embree on random rays.");
    m.def("bench_trace", &bench_trace, nb::arg("core"), nb::arg("options"), nb::arg("primary"), nb::arg("rounds"),
          nb::arg("seed"), "Tracing throughput of the renderer's tracer against a bare Embree loop (one thread).");
    m.def("render", &render, nb::arg("core"), nb::arg("options"), nb::arg("progress").none() = nb::none(),
          "Renders a core scene (docs/core-scene.md) with options (rtsss.options.check_options).");
    nb::class_<Session>(m, "Session", "A core scene prepared once for repeated renders with fixed options.")
        .def(nb::init<nb::dict, nb::dict>(), nb::arg("core"), nb::arg("options"))
        .def("render", &Session::render, nb::arg("progress").none() = nb::none(), nb::arg("spp") = -1,
             nb::arg("first_pass") = -1, "spp passes from first_pass on; render()'s output dict.")
        .def("accumulate", &Session::accumulate, nb::arg("progress").none(), nb::arg("spp"), nb::arg("layers"),
             "spp more passes into the film the session keeps; the mean of all it holds, in the layers named.")
        .def("reset", &Session::reset, "Empties the kept film (accumulate starts over).")
        .def_prop_ro("passes", &Session::passes, "The passes the kept film holds.")
        .def("set_camera", &Session::set_camera, nb::arg("camera"), "A new camera (a core scene's camera dict).");
}

}  // namespace rtsss::py
