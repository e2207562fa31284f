#include "embree_tracer.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rtsss::render {

EmbreeTracer::EmbreeTracer(const std::vector<float>& positions, const std::vector<int>& indices,
                           const std::vector<int>& mesh_first_vertex, const std::vector<int>& mesh_first_triangle)
    : mesh_first_triangle_(mesh_first_triangle) {
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw std::runtime_error("Embree: cannot create device (error " +
                                           std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    // Robust traversal: no ray slips between the boxes or triangles of a closed surface at grazing incidence
    // (in the default mode camera rays slipped through a closed floor seen at 1e-4 rad: tests/test_bvh.py).
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    const size_t meshes = mesh_first_triangle.size();
    const size_t total_vertices = positions.size() / 3, total_triangles = indices.size() / 3;
    for (size_t m = 0; m < meshes; ++m) {
        const size_t v0 = size_t(mesh_first_vertex[m]);
        const size_t v1 = m + 1 < meshes ? size_t(mesh_first_vertex[m + 1]) : total_vertices;
        const size_t t0 = size_t(mesh_first_triangle[m]);
        const size_t t1 = m + 1 < meshes ? size_t(mesh_first_triangle[m + 1]) : total_triangles;
        RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        // Embree reads vertex buffers 16 bytes at a time: its own buffer is padded.
        float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                3 * sizeof(float), v1 - v0));
        unsigned* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                                      RTC_FORMAT_UINT3, 3 * sizeof(unsigned), t1 - t0));
        if (!vb || !ib) throw std::runtime_error("Embree: out of memory for geometry buffers");
        for (size_t i = 0; i < 3 * (v1 - v0); ++i) vb[i] = positions[3 * v0 + i];
        for (size_t i = 0; i < 3 * (t1 - t0); ++i) ib[i] = unsigned(indices[3 * t0 + i] - int(v0));
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(scene_, geom, unsigned(m));
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(scene_);
    const RTCError err = rtcGetDeviceError(device_);
    if (err != RTC_ERROR_NONE) throw std::runtime_error("Embree: scene build failed (error " + std::to_string(int(err)) + ")");
}

EmbreeTracer::~EmbreeTracer() {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
}

namespace {

// Embree asserts that a ray is valid (RayK::valid: every origin and direction component within
// FLT_LARGE = 1.844e18, tnear and tfar not NaN) and aborts the process otherwise. The scene's bounds
// (options.h) keep every ray we build inside; this guard is the defence in depth, so that a ray made
// invalid by a bug shows as a miss (and the NaN it came from as a non-finite pixel, which the fuzzer
// reports) instead of killing the host (issue 11).
inline bool embree_valid(Vec3 o, Vec3 d, float tmin, float tmax) {
    constexpr float kLarge = 1.844e18f;
    return fabsf(o.x) <= kLarge && fabsf(o.y) <= kLarge && fabsf(o.z) <= kLarge && fabsf(d.x) <= kLarge &&
           fabsf(d.y) <= kLarge && fabsf(d.z) <= kLarge && !std::isnan(tmin) && !std::isnan(tmax);
}

}  // namespace

Hit EmbreeTracer::intersect(Vec3 o, Vec3 d, float tmin, float tmax) const {
    if (!embree_valid(o, d, tmin, tmax)) return Hit{};
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = o.x; rh.ray.org_y = o.y; rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
    rh.ray.tnear = tmin;
    rh.ray.tfar = tmax;
    rh.ray.time = 0.f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &ctx, &rh);
    Hit h;
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        h.t = rh.ray.tfar;
        h.tri = mesh_first_triangle_[rh.hit.geomID] + int(rh.hit.primID);
        h.u = rh.hit.u;
        h.v = rh.hit.v;
    }
    return h;
}

bool EmbreeTracer::occluded(Vec3 o, Vec3 d, float tmin, float tmax) const {
    if (!embree_valid(o, d, tmin, tmax)) return true;  // no light along a ray that is not one
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    r.org_x = o.x; r.org_y = o.y; r.org_z = o.z;
    r.dir_x = d.x; r.dir_y = d.y; r.dir_z = d.z;
    r.tnear = tmin;
    r.tfar = tmax;
    r.time = 0.f;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(scene_, &ctx, &r);
    return r.tfar < 0.f;
}

}  // namespace rtsss::render
