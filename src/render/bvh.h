// A binned-SAH bounding volume hierarchy built on the host and laid out for
// stack-based traversal on the GPU (and the CPU).
//
// Layout (after Aila & Laine, "Understanding the efficiency of ray traversal
// on GPUs", 2009): an inner node holds the boxes of BOTH its children, so one
// 64-byte fetch (four 16-byte loads) decides which children a ray enters and
// no box is tested twice. Child references are node indices (>= 0) or leaves
// (< 0: first triangle and count packed). Triangles are stored in leaf order
// as a vertex and two edges (Moller-Trumbore), 48 bytes each, with a table
// back to the global triangle index that is read once per hit.
//
// BvhTracer implements the tracing interface of tracer.h with RTSSS_HD
// methods, so the integrators run on it unchanged, on either side.
#pragma once

#include <vector>

#include "options.h"
#include "tracer.h"

#if defined(__CUDACC__)
#include <cuda_runtime.h>
#endif

namespace rtsss::render {

struct alignas(16) BvhF4 {
    float x, y, z, w;
};
struct alignas(16) BvhI4 {
    int x, y, z, w;
};

struct BvhNode {
    BvhF4 lxy;    // left child:  lo.x, hi.x, lo.y, hi.y
    BvhF4 rxy;    // right child: lo.x, hi.x, lo.y, hi.y
    BvhF4 z;      // left lo.z, hi.z; right lo.z, hi.z
    BvhI4 child;  // x: left, y: right (z, w: unused padding)
};

struct BvhTriangle {
    BvhF4 v0, e1, e2;  // xyz used
};

// Child reference of a leaf: ~(first << kLeafBits | count), count in [0, kMaxLeafSize].
constexpr int kLeafBits = 5;
constexpr int kMaxLeafSize = (1 << kLeafBits) - 1;
constexpr int kMaxBvhDepth = 80;  // bound on the traversal stack (see the builder)

RTSSS_HD inline int leaf_ref(int first, int count) { return ~((first << kLeafBits) | count); }

struct BvhView {
    const BvhNode* nodes = nullptr;
    const BvhTriangle* tris = nullptr;
    const int* tri_ids = nullptr;  // leaf order -> global triangle index (SceneView numbering)
};

// Who builds the tree (BvhBuilder, options.h; both are flattened into the same layout):
//   sah:    our binned SAH builder (16 bins on the widest centroid axis).
//   embree: Embree's builder API (rtcBuildBVH), high quality with spatial
//           splits: a triangle may be referenced from several leaves.

class Bvh {
public:
    // positions: 3 floats per vertex; indices: 3 ints per triangle (global).
    // strict_leaves: no leaf holds more than leaf_size triangles (else the SAH may keep up to 16 in one, and
    // coincident centroids up to kMaxLeafSize); the wide layout (cwbvh.h) needs at most 3.
    Bvh(const std::vector<float>& positions, const std::vector<int>& indices, int leaf_size = 4,
        BvhBuilder builder = BvhBuilder::sah, bool strict_leaves = false);
    BvhView view() const { return {nodes.data(), tris.data(), tri_ids.data()}; }
    std::vector<BvhNode> nodes;  // inner nodes; nodes[0] is the root
    std::vector<BvhTriangle> tris;  // triangle references in leaf order
    std::vector<int> tri_ids;
    int depth = 0;
    // Surface-area cost of the tree, relative to the root's area: the expected
    // node visits plus triangle tests of a ray through the scene's bounds
    // (a measure of tree quality, independent of the machine).
    double sah_cost = 0.0;
    double node_visits = 0.0, triangle_tests = 0.0;  // its two terms (a node visit tests two boxes)
    double build_ms = 0.0;
};

struct BvhTracer {
    BvhView bvh;

    enum class Mode { closest, any, all };

    RTSSS_HD static BvhF4 load(const BvhF4* p) {
#if defined(__CUDA_ARCH__)
        const float4 v = __ldg(reinterpret_cast<const float4*>(p));
        return {v.x, v.y, v.z, v.w};
#else
        return *p;
#endif
    }
    RTSSS_HD static BvhI4 load(const BvhI4* p) {
#if defined(__CUDA_ARCH__)
        const int4 v = __ldg(reinterpret_cast<const int4*>(p));
        return {v.x, v.y, v.z, v.w};
#else
        return *p;
#endif
    }
    // min / max: one instruction on the GPU; on the CPU the ternary form (minss),
    // since fminf's NaN rules keep compilers from inlining it.
    RTSSS_HD static float mn(float a, float b) {
#if defined(__CUDA_ARCH__)
        return fminf(a, b);
#else
        return a < b ? a : b;
#endif
    }
    RTSSS_HD static float mx(float a, float b) {
#if defined(__CUDA_ARCH__)
        return fmaxf(a, b);
#else
        return a > b ? a : b;
#endif
    }
    RTSSS_HD static float safe_inverse(float x) {
        // Zero components become a tiny number of the same sign: slabs stay finite (no 0 * inf).
        return 1.f / (fabsf(x) > 1e-24f ? x : copysignf(1e-24f, x));
    }

    // Moller-Trumbore; returns t in (tmin, tmax) or -1.
    RTSSS_HD static float hit_triangle(const BvhTriangle* trp, Vec3 o, Vec3 d, float tmin, float tmax, float& u,
                                       float& v) {
        const BvhF4 a = load(&trp->v0), b = load(&trp->e1), c = load(&trp->e2);
        const Vec3 e1(b.x, b.y, b.z), e2(c.x, c.y, c.z);
        const Vec3 p = cross(d, e2);
        const float det = dot(e1, p);
        if (det == 0.f) return -1.f;
        const float inv = 1.f / det;
        const Vec3 s = o - Vec3(a.x, a.y, a.z);
        u = dot(s, p) * inv;
        if (u < 0.f || u > 1.f) return -1.f;
        const Vec3 q = cross(s, e1);
        v = dot(d, q) * inv;
        if (v < 0.f || u + v > 1.f) return -1.f;
        const float t = dot(e2, q) * inv;
        return (t > tmin && t < tmax) ? t : -1.f;
    }

    // Slab test of one child box: entry distance, or > exit distance when missed.
    // On the GPU one FMA per plane, (x - o) / d = x * (1/d) - o/d; on the CPU
    // the subtraction first (no FMA unit assumed).
    RTSSS_HD static float plane(float x, float o, float inv, float o_inv) {
#if defined(__CUDA_ARCH__)
        (void)o;
        return fmaf(x, inv, -o_inv);
#else
        (void)o_inv;
        return (x - o) * inv;
#endif
    }
    // The FMA form's planes carry the rounding of o/d, an error of up to 2^-24 |o/d| whatever t is (large for
    // a ray that starts far from the origin and meets a box soon, as a grazing ray along a floor does); the
    // GPU's slab test allows twice the largest of it, once a ray. (The CPU's form errs relative to t alone.)
    RTSSS_HD static float plane_slack(Vec3 oi) {
#if defined(__CUDA_ARCH__)
        return 0x1p-22f * fmaxf(fabsf(oi.x), fmaxf(fabsf(oi.y), fabsf(oi.z)));
#else
        (void)oi;
        return 0.f;
#endif
    }
    RTSSS_HD static bool slab(float x0, float x1, float y0, float y1, float z0, float z1, Vec3 o, Vec3 inv,
                              Vec3 oi, float slack, float tmin, float tmax, float& t_enter) {
        const float ax = plane(x0, o.x, inv.x, oi.x), bx = plane(x1, o.x, inv.x, oi.x);
        const float ay = plane(y0, o.y, inv.y, oi.y), by = plane(y1, o.y, inv.y, oi.y);
        const float az = plane(z0, o.z, inv.z, oi.z), bz = plane(z1, o.z, inv.z, oi.z);
        const float t0 = mx(mx(mn(ax, bx), mn(ay, by)), mx(mn(az, bz), tmin));
        const float t1 = mn(mn(mx(ax, bx), mx(ay, by)), mn(mx(az, bz), tmax));
        t_enter = t0;
        // Robust against round-off at grazing box faces: relative to t, and (GPU) the planes' absolute error.
#if defined(__CUDA_ARCH__)
        return t0 <= fmaf(t1, 1.0000004f, slack);
#else
        (void)slack;
        return t0 <= t1 * 1.0000004f;
#endif
    }

    // Mode::all's list: a hit at t of triangle id inserted into the sorted list hits[0, n_hits), the farthest
    // dropped when max_hits are listed (best: then the farthest listed). A triangle referenced from several
    // leaves (spatial splits) is listed once.
    RTSSS_HD static void list_hit(Hit* hits, int& n_hits, int max_hits, float t, int id, float u, float v,
                                  float& best) {
        for (int k = 0; k < n_hits; ++k)
            if (hits[k].tri == id) return;
        int k = n_hits < max_hits ? n_hits++ : max_hits - 1;
        while (k > 0 && hits[k - 1].t > t) { hits[k] = hits[k - 1]; --k; }
        hits[k].t = t;
        hits[k].tri = id;
        hits[k].u = u;
        hits[k].v = v;
        if (n_hits == max_hits) best = hits[max_hits - 1].t;
    }

    // Closest hit, any hit, or (Mode::all) the nearest `max_hits` hits in
    // (tmin, tmax), sorted by t, into `hits`; returns the count in `count`.
    template <Mode M>
    RTSSS_HD Hit traverse(Vec3 o, Vec3 d, float tmin, float tmax, Hit* hits = nullptr, int max_hits = 0,
                          int* count = nullptr) const {
        Hit h;
        const Vec3 inv(safe_inverse(d.x), safe_inverse(d.y), safe_inverse(d.z));
        const Vec3 oi = o * inv;
        const float slack = plane_slack(oi);
        int stack[kMaxBvhDepth];
        int sp = 0;
        int node = 0;  // the root is always an inner node
        float best = tmax;
        int best_i = -1, n_hits = 0;
        for (;;) {
            // Inner nodes: descend into the nearer child entered, keep the other.
            while (node >= 0) {
                const BvhNode* n = bvh.nodes + node;
                const BvhF4 a = load(&n->lxy), b = load(&n->rxy), z = load(&n->z);
                const BvhI4 c = load(&n->child);
                float tl, tr;
                const bool hl = slab(a.x, a.y, a.z, a.w, z.x, z.y, o, inv, oi, slack, tmin, best, tl);
                const bool hr = slab(b.x, b.y, b.z, b.w, z.z, z.w, o, inv, oi, slack, tmin, best, tr);
                if (hl && hr) {
                    const bool left_first = tl <= tr;
                    stack[sp++] = left_first ? c.y : c.x;
                    node = left_first ? c.x : c.y;
                } else if (hl || hr) {
                    node = hl ? c.x : c.y;
                } else {
                    if (sp == 0) break;
                    node = stack[--sp];
                }
            }
            if (node >= 0) break;  // nothing left to visit
            // A leaf.
            const int code = ~node;
            const int first = code >> kLeafBits, end = first + (code & kMaxLeafSize);
            for (int i = first; i < end; ++i) {
                float u, v;
                const float t = hit_triangle(bvh.tris + i, o, d, tmin, best, u, v);
                if (!(t > 0.f)) continue;
                if (M == Mode::all) {
                    list_hit(hits, n_hits, max_hits, t, bvh.tri_ids[i], u, v, best);
                    continue;
                }
                best = t;
                best_i = i;
                h.u = u;
                h.v = v;
                if (M == Mode::any) break;
            }
            if (M == Mode::any && best_i >= 0) break;
            if (sp == 0) break;
            node = stack[--sp];
        }
        if (M == Mode::all) *count = n_hits;
        if (best_i >= 0) {
            h.t = best;
            h.tri = bvh.tri_ids[best_i];
        }
        return h;
    }

    RTSSS_HD Hit intersect(Vec3 o, Vec3 d, float tmin, float tmax) const {
        return traverse<Mode::closest>(o, d, tmin, tmax);
    }
    RTSSS_HD bool occluded(Vec3 o, Vec3 d, float tmin, float tmax) const {
        return traverse<Mode::any>(o, d, tmin, tmax).valid();
    }
    // The nearest max_hits hits in (tmin, tmax), sorted by t (one traversal).
    RTSSS_HD int intersect_all(Vec3 o, Vec3 d, float tmin, float tmax, Hit* hits, int max_hits) const {
        int n = 0;
        if (max_hits > 0) traverse<Mode::all>(o, d, tmin, tmax, hits, max_hits, &n);
        return n;
    }
};

}  // namespace rtsss::render
