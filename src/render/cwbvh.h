// An eight-wide BVH with compressed child boxes, for the GPU (and the CPU),
// after Ylitie, Karras and Laine, "Efficient incoherent ray traversal on GPUs
// through compressed wide BVHs" (HPG 2017). Option bvh_layout = "cwbvh".
//
// A node is 80 bytes (five 16-byte loads) and holds its eight children's
// boxes on a grid of 256 steps per axis: the node's corner p, a power-of-two
// step per axis (its exponent byte), and per child eight bits for each of its
// six planes, rounded outwards. Its inner children are stored one after the
// other from `first_child` and its children's triangles one after the other
// from `first_tri`, so a node needs no per-child index: a byte of `meta` per
// child says what it is (0: an empty slot; for a leaf, its triangles as a
// unary count in the top 3 bits and their offset past first_tri in the low 5;
// imask marks the inner children). Leaves hold at most 3 triangles, a node
// at most 24.
//
// Children are placed in the eight slots by where they lie from the node's
// centre: slot s holds the child that a ray travelling into octant s (bit 0:
// -x, bit 1: -y, bit 2: -z) meets first, by a greedy assignment. A ray of
// octant o then visits the children it hits in the order of slot XOR o, an
// approximate front-to-back order for no sorting. Its stack holds groups of
// children still to visit (their parent's first_child, and a hit mask), one
// per level at most.
//
// The triangles are bvh.h's (vertex and two edges), tested by the same
// function, so both layouts report the same hits and give the same image.
#pragma once

#include <cstring>
#include <memory>
#include <vector>

#include "bvh.h"

namespace rtsss::render {

struct CwbvhNode {
    BvhF4 p;     // xyz: the grid's corner; w: the bits of exponent x, y, z (bytes 0-2, biased by 127), imask
    BvhI4 refs;  // x: first_child, y: first_tri, z: meta of slots 0-3 (a byte each), w: of slots 4-7
    BvhI4 lo_xy;       // the quantized low planes: x, y of slots 0-3 / 4-7 in x; z, w in y
    BvhI4 lo_z_hi_x;   // low planes in z (x, y), high planes in x (z, w)
    BvhI4 hi_yz;       // high planes in y (x, y) and z (z, w)
};
static_assert(sizeof(CwbvhNode) == 80, "a CWBVH node is five 16-byte loads");

struct CwbvhView {
    const CwbvhNode* nodes = nullptr;
    const BvhTriangle* tris = nullptr;
    const int* tri_ids = nullptr;  // wide leaf order -> global triangle index
};

// Built from a binary BVH of at most 3 triangles a leaf (Bvh's strict_leaves): each wide node takes up to
// eight of the binary tree's nodes below it, always opening the largest child box next.
class Cwbvh {
public:
    explicit Cwbvh(const Bvh& binary);
    CwbvhView view() const { return {nodes.data(), tris.data(), tri_ids.data()}; }
    std::vector<CwbvhNode> nodes;  // nodes[0] is the root
    std::vector<BvhTriangle> tris;  // triangle references, each node's together
    std::vector<int> tri_ids;
    int depth = 0;
    // Expected per ray through the root's box, by surface area (as Bvh's): node visits (eight boxes each)
    // and triangle tests.
    double node_visits = 0.0, triangle_tests = 0.0;
    double build_ms = 0.0;  // the conversion (the binary build not included)
};

struct CwbvhTracer {
    CwbvhView bvh;
    using Mode = BvhTracer::Mode;

    RTSSS_HD static float bits_float(unsigned u) {
#if defined(__CUDA_ARCH__)
        return __uint_as_float(u);
#else
        float f;
        std::memcpy(&f, &u, 4);
        return f;
#endif
    }
    RTSSS_HD static unsigned float_bits(float f) {
#if defined(__CUDA_ARCH__)
        return __float_as_uint(f);
#else
        unsigned u;
        std::memcpy(&u, &f, 4);
        return u;
#endif
    }
    RTSSS_HD static int lowest_bit(unsigned x) { return render::lowest_bit(x); }
    RTSSS_HD static int popcount(unsigned x) {
#if defined(__CUDA_ARCH__)
        return __popc(x);
#else
        return __builtin_popcount(x);
#endif
    }
    // Byte k (0-7) of the pair (w0: bytes 0-3, w1: bytes 4-7), as a float.
    RTSSS_HD static float byte_of(unsigned w0, unsigned w1, int k) {
        return float(((k < 4 ? w0 : w1) >> (8 * (k & 3))) & 0xffu);
    }

    // One plane of a child box in ray distance, q * s + o: one FMA on the GPU (fmaf on the host is a call).
    RTSSS_HD static float plane(float q, float s, float o) {
#if defined(__CUDA_ARCH__)
        return fmaf(q, s, o);
#else
        return q * s + o;
#endif
    }

    // The children of node n that the ray enters before `best`: inner ones as bits (24 + slot XOR oct) of
    // `nodes_hit` (with the node's imask in bits 0-7), triangles as bits past first_tri in `tris_hit`.
    RTSSS_HD void visit(const CwbvhNode* n, Vec3 o, Vec3 inv, unsigned oct, float tmin, float best,
                        unsigned& first_child, unsigned& nodes_hit, unsigned& first_tri, unsigned& tris_hit) const {
        const BvhF4 P = BvhTracer::load(&n->p);
        const BvhI4 R = BvhTracer::load(&n->refs), A = BvhTracer::load(&n->lo_xy);
        const BvhI4 B = BvhTracer::load(&n->lo_z_hi_x), C = BvhTracer::load(&n->hi_yz);
        const unsigned e = float_bits(P.w), imask = e >> 24;
        // The planes, in ray distance: t = q * (step / d) + (p - o) / d.
        const float sx = bits_float((e & 0xffu) << 23) * inv.x, sy = bits_float(((e >> 8) & 0xffu) << 23) * inv.y;
        const float sz = bits_float(((e >> 16) & 0xffu) << 23) * inv.z;
        const float ox = (P.x - o.x) * inv.x, oy = (P.y - o.y) * inv.y, oz = (P.z - o.z) * inv.z;
        // The near plane of each axis is the low one where the ray goes up that axis.
        const bool fx = inv.x < 0.f, fy = inv.y < 0.f, fz = inv.z < 0.f;
        const unsigned nx0 = fx ? unsigned(B.z) : unsigned(A.x), nx1 = fx ? unsigned(B.w) : unsigned(A.y);
        const unsigned xx0 = fx ? unsigned(A.x) : unsigned(B.z), xx1 = fx ? unsigned(A.y) : unsigned(B.w);
        const unsigned ny0 = fy ? unsigned(C.x) : unsigned(A.z), ny1 = fy ? unsigned(C.y) : unsigned(A.w);
        const unsigned xy0 = fy ? unsigned(A.z) : unsigned(C.x), xy1 = fy ? unsigned(A.w) : unsigned(C.y);
        const unsigned nz0 = fz ? unsigned(C.z) : unsigned(B.x), nz1 = fz ? unsigned(C.w) : unsigned(B.y);
        const unsigned xz0 = fz ? unsigned(B.x) : unsigned(C.z), xz1 = fz ? unsigned(B.y) : unsigned(C.w);
        unsigned hits = 0, tris = 0;
#if defined(__CUDA_ARCH__)
#pragma unroll
#endif
        for (int k = 0; k < 8; ++k) {
            const unsigned meta = ((k < 4 ? unsigned(R.z) : unsigned(R.w)) >> (8 * (k & 3))) & 0xffu;
            if (meta == 0u) continue;
            float t0 = BvhTracer::mx(plane(byte_of(nx0, nx1, k), sx, ox), plane(byte_of(ny0, ny1, k), sy, oy));
            t0 = BvhTracer::mx(t0, BvhTracer::mx(plane(byte_of(nz0, nz1, k), sz, oz), tmin));
            float t1 = BvhTracer::mn(plane(byte_of(xx0, xx1, k), sx, ox), plane(byte_of(xy0, xy1, k), sy, oy));
            t1 = BvhTracer::mn(t1, BvhTracer::mn(plane(byte_of(xz0, xz1, k), sz, oz), best));
            if (!(t0 <= t1 * 1.0000004f)) continue;  // the binary slab test's allowance for round-off
            if (imask & (1u << k)) hits |= 1u << (unsigned(k) ^ oct);
            else tris |= (meta >> 5) << (meta & 31u);
        }
        first_child = unsigned(R.x);
        nodes_hit = (hits << 24) | imask;
        first_tri = unsigned(R.y);
        tris_hit = tris;
    }

    // BvhTracer::traverse's contract, on the wide layout.
    template <Mode M>
    RTSSS_HD Hit traverse(Vec3 o, Vec3 d, float tmin, float tmax, Hit* hits = nullptr, int max_hits = 0,
                          int* count = nullptr) const {
        Hit h;
        const Vec3 inv(BvhTracer::safe_inverse(d.x), BvhTracer::safe_inverse(d.y), BvhTracer::safe_inverse(d.z));
        const unsigned oct = (inv.x < 0.f ? 1u : 0u) | (inv.y < 0.f ? 2u : 0u) | (inv.z < 0.f ? 4u : 0u);
        unsigned stack_base[kMaxBvhDepth], stack_mask[kMaxBvhDepth];
        int sp = 0;
        // The group being visited: the root, as slot 0 of a parent with one inner child.
        unsigned group_base = 0, group = (1u << (24 + oct)) | 1u;
        float best = tmax;
        int best_i = -1, n_hits = 0;
        for (;;) {
            // The group's next child in the ray's order; the rest of the group waits on the stack.
            const int rank = lowest_bit(group >> 24);
            group &= ~(1u << (24 + rank));
            const unsigned slot = unsigned(rank) ^ oct;
            const unsigned node = group_base + unsigned(popcount(group & ((1u << slot) - 1u) & 0xffu));
            if (group >> 24) {
                stack_base[sp] = group_base;
                stack_mask[sp++] = group;
            }
            unsigned first_tri, tris_hit;
            visit(bvh.nodes + node, o, inv, oct, tmin, best, group_base, group, first_tri, tris_hit);
            while (tris_hit) {
                const int i = int(first_tri) + lowest_bit(tris_hit);
                tris_hit &= tris_hit - 1u;
                float u, v;
                const float t = BvhTracer::hit_triangle(bvh.tris + i, o, d, tmin, best, u, v);
                if (!(t > 0.f)) continue;
                if (M == Mode::all) {
                    BvhTracer::list_hit(hits, n_hits, max_hits, t, bvh.tri_ids[i], u, v, best);
                    continue;
                }
                best = t;
                best_i = i;
                h.u = u;
                h.v = v;
                if (M == Mode::any) break;
            }
            if (M == Mode::any && best_i >= 0) break;
            if (!(group >> 24)) {
                if (sp == 0) break;
                group_base = stack_base[--sp];
                group = stack_mask[sp];
            }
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
    RTSSS_HD int intersect_all(Vec3 o, Vec3 d, float tmin, float tmax, Hit* hits, int max_hits) const {
        int n = 0;
        if (max_hits > 0) traverse<Mode::all>(o, d, tmin, tmax, hits, max_hits, &n);
        return n;
    }
};

// The BVH that a scene's options ask for (bvh_builder, bvh_layout): the binary tree, and for the wide
// layout its conversion (the binary tree then built with at most 3 triangles a leaf).
struct SceneBvh {
    SceneBvh(const std::vector<float>& positions, const std::vector<int>& indices, BvhBuilder builder,
             BvhLayout layout);
    Bvh binary;
    std::unique_ptr<Cwbvh> wide;  // bvh_layout "cwbvh" only
    // Of the tree traversed (the wide one where there is one): its nodes, depth and bytes (nodes, triangle
    // references and their indices), and the surface-area expectations per ray (Bvh's, Cwbvh's).
    size_t nodes() const { return wide ? wide->nodes.size() : binary.nodes.size(); }
    int depth() const { return wide ? wide->depth : binary.depth; }
    size_t bytes() const {
        const size_t refs = wide ? wide->tris.size() : binary.tris.size();
        return nodes() * (wide ? sizeof(CwbvhNode) : sizeof(BvhNode)) + refs * (sizeof(BvhTriangle) + sizeof(int));
    }
    double node_visits() const { return wide ? wide->node_visits : binary.node_visits; }
    double triangle_tests() const { return wide ? wide->triangle_tests : binary.triangle_tests; }
    // f(tracer) with the tracer of the layout.
    template <class F>
    auto with_tracer(F&& f) const {
        return wide ? f(CwbvhTracer{wide->view()}) : f(BvhTracer{binary.view()});
    }
};

}  // namespace rtsss::render
