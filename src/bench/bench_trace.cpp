#include "bench_trace.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "../render/cwbvh.h"
#include "../render/embree_tracer.h"
#include "../render/integrator.h"

namespace rtsss::render {

namespace {
double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

namespace {

// The same scene as a bare Embree scene, built the same way as EmbreeTracer's.
RTCScene bare_embree_scene(RTCDevice dev, const SceneData& scene) {
    RTCScene es = rtcNewScene(dev);
    rtcSetSceneBuildQuality(es, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), scene.positions.size() / 3));
    unsigned* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), scene.indices.size() / 3));
    for (size_t i = 0; i < scene.positions.size(); ++i) vb[i] = scene.positions[i];
    for (size_t i = 0; i < scene.indices.size(); ++i) ib[i] = unsigned(scene.indices[i]);
    rtcCommitGeometry(g);
    rtcAttachGeometry(es, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(es);
    return es;
}

// The rays, generated once: primary, then one cosine bounce from each hit.
void benchmark_rays(const SceneView& v, const EmbreeTracer& tracer, uint64_t primary, uint64_t seed,
                    std::vector<Vec3>& org, std::vector<Vec3>& dir) {
    org.reserve(2 * primary);
    dir.reserve(2 * primary);
    Pcg32 rng(seed, 7);
    for (uint64_t i = 0; i < primary; ++i) {
        const float sx = (2.f * rng.next_float() - 1.f) * v.tan_half_fov * v.aspect;
        const float sy = (1.f - 2.f * rng.next_float()) * v.tan_half_fov;
        const Vec3 d = normalize(v.cam_forward + sx * v.cam_right + sy * v.cam_up);
        org.push_back(v.cam_pos);
        dir.push_back(d);
        const Hit h = tracer.intersect(v.cam_pos, d, 0.f, 1e30f);
        if (h.valid()) {
            const SurfaceHit sh = make_surface(v, h);
            const Vec3 n = dot(sh.ng, d) < 0.f ? sh.ng : -sh.ng;
            org.push_back(sh.p + n * ray_epsilon(sh.p));
            dir.push_back(Frame::from_normal(n).to_world(sample_cosine_hemisphere(rng.next_float(), rng.next_float())));
        }
    }
}

// An Embree ray from o along d over (0, 1e30).
RTCRay bare_ray(Vec3 o, Vec3 d) {
    RTCRay ray;
    ray.org_x = o.x; ray.org_y = o.y; ray.org_z = o.z;
    ray.dir_x = d.x; ray.dir_y = d.y; ray.dir_z = d.z;
    ray.tnear = 0.f; ray.tfar = 1e30f; ray.time = 0.f; ray.mask = 0xffffffffu; ray.id = 0; ray.flags = 0;
    return ray;
}

uint64_t bare_intersect(RTCScene es, const std::vector<Vec3>& org, const std::vector<Vec3>& dir) {
    uint64_t hits = 0;
    for (size_t i = 0; i < org.size(); ++i) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh;
        rh.ray = bare_ray(org[i], dir[i]);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(es, &ctx, &rh);
        hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? 1 : 0;
    }
    return hits;
}

uint64_t bare_occluded(RTCScene es, const std::vector<Vec3>& org, const std::vector<Vec3>& dir) {
    uint64_t hits = 0;
    for (size_t i = 0; i < org.size(); ++i) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRay ray = bare_ray(org[i], dir[i]);
        rtcOccluded1(es, &ctx, &ray);
        hits += ray.tfar < 0.f ? 1 : 0;
    }
    return hits;
}

}  // namespace

TraceBenchmark benchmark_tracing(const SceneData& scene, uint64_t primary, int rounds, uint64_t seed) {
    const SceneView v = scene.view();
    const EmbreeTracer tracer(scene.positions, scene.indices, scene.mesh_first_vertex, scene.mesh_first_triangle);
    RTCDevice dev = rtcNewDevice(nullptr);
    RTCScene es = bare_embree_scene(dev, scene);
    std::vector<Vec3> org, dir;
    benchmark_rays(v, tracer, primary, seed, org, dir);
    TraceBenchmark b;
    b.rays = uint64_t(org.size()) * uint64_t(rounds);
    // Interleave the loops round by round so that machine noise hits them alike.
    for (int r = 0; r < rounds; ++r) {
        double t0 = now();
        uint64_t hits = 0;
        for (size_t i = 0; i < org.size(); ++i) hits += tracer.intersect(org[i], dir[i], 0.f, 1e30f).valid() ? 1 : 0;
        b.tracer_seconds += now() - t0;
        b.hits += hits;
        t0 = now();
        uint64_t bare_hits = bare_intersect(es, org, dir);
        b.bare_seconds += now() - t0;
        t0 = now();
        for (size_t i = 0; i < org.size(); ++i) b.hits += tracer.occluded(org[i], dir[i], 0.f, 1e30f) ? 1 : 0;
        b.tracer_shadow_seconds += now() - t0;
        t0 = now();
        bare_hits += bare_occluded(es, org, dir);
        b.bare_shadow_seconds += now() - t0;
        b.bare_hits += bare_hits;
    }
    rtcReleaseScene(es);
    rtcReleaseDevice(dev);
    return b;
}

namespace {

// compare_tracers on one BVH tracer.
template <class Tracer>
TracerAgreement agreement(const SceneData& scene, const Tracer& bt, uint64_t rays, uint64_t seed) {
    const EmbreeTracer embree(scene.positions, scene.indices, scene.mesh_first_vertex, scene.mesh_first_triangle);
    Vec3 lo(1e30f), hi(-1e30f);
    for (size_t i = 0; i < scene.positions.size(); i += 3) {
        const Vec3 p(scene.positions[i], scene.positions[i + 1], scene.positions[i + 2]);
        lo = vmin(lo, p);
        hi = vmax(hi, p);
    }
    const Vec3 c = 0.5f * (lo + hi);
    const float R = 0.75f * length(hi - lo);
    TracerAgreement a;
    Pcg32 rng(seed, 11);
    for (uint64_t i = 0; i < rays; ++i) {
        // Origins in a ball around the bounds (inside and outside the meshes), uniform directions;
        // every fourth ray aims at a random vertex so that most rays hit.
        const Vec3 o = c + R * std::cbrt(rng.next_float()) * sample_uniform_sphere(rng.next_float(), rng.next_float());
        Vec3 d = sample_uniform_sphere(rng.next_float(), rng.next_float());
        if (i % 4 == 0) {
            const size_t v = size_t(rng.next_u32() % uint32_t(scene.positions.size() / 3));
            const Vec3 q(scene.positions[3 * v], scene.positions[3 * v + 1], scene.positions[3 * v + 2]);
            if (length(q - o) > 0.f) d = normalize(q - o + 1e-3f * R * sample_uniform_sphere(rng.next_float(), rng.next_float()));
        }
        const float tmax = (i % 3 == 0) ? R * rng.next_float() : 1e30f;
        const Hit he = embree.intersect(o, d, 0.f, tmax), hb = bt.intersect(o, d, 0.f, tmax);
        ++a.rays;
        if (he.valid()) ++a.hits;
        if (he.valid() == hb.valid()) {
            if (!he.valid() || he.tri == hb.tri) {
                ++a.same_triangle;
            } else {
                const double rel = std::fabs(double(he.t) - double(hb.t)) / std::max(double(he.t), 1e-30);
                if (rel < 1e-4) ++a.same_distance;
            }
            if (he.valid() && hb.valid())
                a.max_relative_t_error = std::max(a.max_relative_t_error,
                                                  std::fabs(double(he.t) - double(hb.t)) / std::max(double(he.t), 1e-30));
        }
        if (embree.occluded(o, d, 0.f, tmax) == bt.occluded(o, d, 0.f, tmax)) ++a.occlusion_agree;
        // All hits, with the probe loop's skip of repeats within ray_epsilon.
        Hit ha[16], hb2[16];
        auto surfaces = [&](const Hit* hs, int n, float* ts) {
            int k = 0;
            float t0 = 0.f;
            for (int j = 0; j < n; ++j) {
                if (hs[j].t <= t0) continue;
                t0 = past_hit(o, d, hs[j].t);
                ts[k++] = hs[j].t;
            }
            return k;
        };
        float ta[16], tb[16];
        const int na = surfaces(ha, embree.intersect_all(o, d, 0.f, tmax, ha, 16), ta);
        const int nraw = bt.intersect_all(o, d, 0.f, tmax, hb2, 16);
        bool dup = false;
        for (int j = 0; j < nraw; ++j)
            for (int k = 0; k < j; ++k) dup = dup || hb2[j].tri == hb2[k].tri;
        a.all_hits_duplicates += dup ? 1 : 0;
        const int nb = surfaces(hb2, nraw, tb);
        bool same = na == nb;
        for (int j = 0; same && j < na; ++j) same = std::fabs(ta[j] - tb[j]) <= 1e-4f * std::max(ta[j], 1e-30f);
        a.all_hits_agree += same ? 1 : 0;
        a.all_hits_total += uint64_t(na);
    }
    return a;
}

}  // namespace

TracerAgreement compare_tracers(const SceneData& scene, uint64_t rays, uint64_t seed) {
    const SceneBvh bvh(scene.positions, scene.indices, scene.bvh_builder, scene.bvh_layout);
    TracerAgreement a = bvh.with_tracer([&](const auto& bt) { return agreement(scene, bt, rays, seed); });
    a.bvh_nodes = int(bvh.nodes());
    a.bvh_depth = bvh.depth();
    return a;
}

}  // namespace rtsss::render
