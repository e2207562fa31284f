// A binned-SAH bounding volume hierarchy built on the host and laid out for
// stack-based traversal on the GPU (and the CPU): 32-byte nodes, triangles
// reordered into leaf order with precomputed edges. BvhTracer implements the
// tracing interface of tracer.h with RTSSS_HD methods, so the integrators run
// on it unchanged, on either side.
#pragma once

#include <vector>

#include "tracer.h"

namespace rtsss::render {

struct BvhNode {
    float bmin[3];
    int first;   // leaf: first triangle (leaf order); inner: index of the left child (right = first + 1)
    float bmax[3];
    int count;   // > 0: leaf with `count` triangles; 0: inner node
};

struct BvhTriangle {
    float v0[3], e1[3], e2[3];
    int tri;  // global triangle index (SceneView numbering)
};

struct BvhView {
    const BvhNode* nodes = nullptr;
    const BvhTriangle* tris = nullptr;
};

class Bvh {
public:
    // positions: 3 floats per vertex; indices: 3 ints per triangle (global).
    Bvh(const std::vector<float>& positions, const std::vector<int>& indices, int leaf_size = 4);
    BvhView view() const { return {nodes.data(), tris.data()}; }
    std::vector<BvhNode> nodes;
    std::vector<BvhTriangle> tris;
    int depth = 0;
};

struct BvhTracer {
    BvhView bvh;

    RTSSS_HD static bool hit_box(const BvhNode& n, Vec3 o, Vec3 inv, float tmin, float tmax, float& t_enter) {
        float t0 = tmin, t1 = tmax;
        for (int a = 0; a < 3; ++a) {
            float tn = (n.bmin[a] - o[a]) * inv[a], tf = (n.bmax[a] - o[a]) * inv[a];
            if (tn > tf) { const float x = tn; tn = tf; tf = x; }
            t0 = tn > t0 ? tn : t0;
            t1 = tf < t1 ? tf : t1;
        }
        t_enter = t0;
        return t0 <= t1 * 1.0000004f;  // robust against round-off at grazing box faces
    }

    // Moller-Trumbore; returns t in (tmin, tmax) or -1.
    RTSSS_HD static float hit_triangle(const BvhTriangle& tr, Vec3 o, Vec3 d, float tmin, float tmax, float& u,
                                       float& v) {
        const Vec3 e1(tr.e1[0], tr.e1[1], tr.e1[2]), e2(tr.e2[0], tr.e2[1], tr.e2[2]);
        const Vec3 p = cross(d, e2);
        const float det = dot(e1, p);
        if (det == 0.f) return -1.f;
        const float inv = 1.f / det;
        const Vec3 s = o - Vec3(tr.v0[0], tr.v0[1], tr.v0[2]);
        u = dot(s, p) * inv;
        if (u < 0.f || u > 1.f) return -1.f;
        const Vec3 q = cross(s, e1);
        v = dot(d, q) * inv;
        if (v < 0.f || u + v > 1.f) return -1.f;
        const float t = dot(e2, q) * inv;
        return (t > tmin && t < tmax) ? t : -1.f;
    }

    template <bool AnyHit>
    RTSSS_HD Hit traverse(Vec3 o, Vec3 d, float tmin, float tmax) const {
        Hit h;
        const Vec3 inv(1.f / d.x, 1.f / d.y, 1.f / d.z);
        int stack[64];
        int sp = 0;
        stack[sp++] = 0;
        float best = tmax;
        while (sp > 0) {
            const BvhNode& n = bvh.nodes[stack[--sp]];
            float te;
            if (!hit_box(n, o, inv, tmin, best, te)) continue;
            if (n.count > 0) {
                for (int i = n.first; i < n.first + n.count; ++i) {
                    float u, v;
                    const float t = hit_triangle(bvh.tris[i], o, d, tmin, best, u, v);
                    if (t > 0.f) {
                        best = t;
                        h.t = t;
                        h.tri = bvh.tris[i].tri;
                        h.u = u;
                        h.v = v;
                        if (AnyHit) return h;
                    }
                }
            } else {
                // Visit the nearer child first.
                const BvhNode& l = bvh.nodes[n.first];
                const BvhNode& r = bvh.nodes[n.first + 1];
                float tl, tr;
                const bool hl = hit_box(l, o, inv, tmin, best, tl), hr = hit_box(r, o, inv, tmin, best, tr);
                if (hl && hr) {
                    if (tl <= tr) { stack[sp++] = n.first + 1; stack[sp++] = n.first; }
                    else { stack[sp++] = n.first; stack[sp++] = n.first + 1; }
                } else if (hl) {
                    stack[sp++] = n.first;
                } else if (hr) {
                    stack[sp++] = n.first + 1;
                }
                if (sp > 62) sp = 62;  // depth is bounded by the builder; never reached
            }
        }
        return h;
    }

    RTSSS_HD Hit intersect(Vec3 o, Vec3 d, float tmin, float tmax) const { return traverse<false>(o, d, tmin, tmax); }
    RTSSS_HD bool occluded(Vec3 o, Vec3 d, float tmin, float tmax) const {
        return traverse<true>(o, d, tmin, tmax).valid();
    }
};

}  // namespace rtsss::render
