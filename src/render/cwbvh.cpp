#include "cwbvh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rtsss::render {

namespace {

// A child of the binary tree as a wide node collects them: its box and its reference (bvh.h: a node index,
// or a leaf when negative).
struct Child {
    Vec3 lo, hi;
    int ref;
    float area() const { return box_area(lo, hi); }
    static float box_area(Vec3 lo, Vec3 hi) {
        const Vec3 e = hi - lo;
        return e.x < 0.f ? 0.f : 2.f * (e.x * e.y + e.y * e.z + e.z * e.x);
    }
};

// The pad of every quantized plane, in grid steps. The traversal computes a plane as q * (step / d) +
// (p - o) / d in float, whose error is about 2^-23 of the node's 255 steps (3e-5 of a step) where the ray
// starts inside the node (beyond it, the error is relative to t and the slab test's allowance covers it);
// 2^-8 of a step leaves a hundredfold margin.
constexpr double kPad = 0x1p-8;

int leaf_count(int ref) { return (~ref) & kMaxLeafSize; }
int leaf_first(int ref) { return (~ref) >> kLeafBits; }

struct Converter {
    const Bvh& bin;
    Cwbvh& out;
    std::vector<int> below;  // triangle references below each binary inner node

    int count_below(int ref) {
        if (ref < 0) return leaf_count(ref);
        const BvhNode& n = bin.nodes[size_t(ref)];
        return below[size_t(ref)] = count_below(n.child.x) + count_below(n.child.y);
    }
    // The triangles below binary node ref, in leaf order, appended to the wide arrays.
    void append_tris(int ref) {
        if (ref >= 0) {
            append_tris(bin.nodes[size_t(ref)].child.x);
            append_tris(bin.nodes[size_t(ref)].child.y);
            return;
        }
        for (int t = leaf_first(ref); t < leaf_first(ref) + leaf_count(ref); ++t) {
            out.tris.push_back(bin.tris[size_t(t)]);
            out.tri_ids.push_back(bin.tri_ids[size_t(t)]);
        }
    }
    // A wide child is a leaf where at most 3 triangles lie below it.
    bool is_leaf(int ref) const { return ref < 0 || below[size_t(ref)] <= 3; }
    int tris_below(int ref) const { return ref < 0 ? leaf_count(ref) : below[size_t(ref)]; }

    // The two children of binary inner node i.
    void children_of(int i, Child* c) const {
        const BvhNode& n = bin.nodes[size_t(i)];
        c[0] = {Vec3(n.lxy.x, n.lxy.z, n.z.x), Vec3(n.lxy.y, n.lxy.w, n.z.y), n.child.x};
        c[1] = {Vec3(n.rxy.x, n.rxy.z, n.z.z), Vec3(n.rxy.y, n.rxy.w, n.z.w), n.child.y};
    }

    // Up to eight binary nodes below binary inner node i, found by opening the inner child of the largest
    // box until there are eight or only leaves; leaves without triangles are left out. Returns the count.
    int collapse(int i, Child* c) const {
        Child two[2];
        children_of(i, two);
        int n = 0;
        for (const Child& k : two)
            if (tris_below(k.ref) > 0) c[n++] = k;
        for (;;) {
            int open = -1;
            for (int k = 0; k < n; ++k)
                if (!is_leaf(c[k].ref) && (open < 0 || c[k].area() > c[open].area())) open = k;
            if (open < 0 || n == 8) return n;
            children_of(c[open].ref, two);
            c[open] = c[--n];
            for (const Child& k : two)
                if (tris_below(k.ref) > 0) c[n++] = k;
        }
    }

    // Slots for the n children: slot s to the child that a ray into octant s meets first (the least
    // distance from the centre of their box along the octant's diagonal), greedily, the best pair first.
    static void assign_slots(const Child* c, int n, Vec3 centre, int* slot_of) {
        float cost[8][8];
        for (int k = 0; k < n; ++k) {
            const Vec3 off = 0.5f * (c[k].lo + c[k].hi) - centre;
            for (int s = 0; s < 8; ++s)
                cost[k][s] = ((s & 1) ? -off.x : off.x) + ((s & 2) ? -off.y : off.y) + ((s & 4) ? -off.z : off.z);
        }
        bool slot_used[8] = {};
        for (int k = 0; k < n; ++k) slot_of[k] = -1;
        for (int round = 0; round < n; ++round) {
            int bk = -1, bs = -1;
            for (int k = 0; k < n; ++k) {
                if (slot_of[k] >= 0) continue;
                for (int s = 0; s < 8; ++s)
                    if (!slot_used[s] && (bk < 0 || cost[k][s] < cost[bk][bs])) { bk = k; bs = s; }
            }
            slot_of[bk] = bs;
            slot_used[bs] = true;
        }
    }

    double root_area = 0.0;  // of the root's box (node_visits and triangle_tests are relative to it)

    // Wide node `index` from binary inner node `bi`, then its inner children, depth first.
    void emit(int index, int bi, int depth) {
        out.depth = std::max(out.depth, depth);
        if (depth >= kMaxBvhDepth) throw std::runtime_error("bvh: the wide tree is deeper than its stack");
        Child c[8];
        const int n = collapse(bi, c);
        Vec3 lo(1e30f), hi(-1e30f);
        for (int k = 0; k < n; ++k) { lo = vmin(lo, c[k].lo); hi = vmax(hi, c[k].hi); }
        if (n == 0) lo = hi = Vec3(0.f);
        int slot_of[8];
        assign_slots(c, n, 0.5f * (lo + hi), slot_of);
        int in_slot[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
        for (int k = 0; k < n; ++k) in_slot[slot_of[k]] = k;
        const double area = double(Child::box_area(lo, hi));
        out.node_visits += area;
        if (index == 0) root_area = area;
        // The grid: from the corner lo, a power-of-two step per axis with 255 steps covering the box and the
        // pad below.
        int exponent[3];
        double step[3];
        for (int a = 0; a < 3; ++a) {
            const double ext = double(hi[a]) - double(lo[a]);
            int e = ext > 0.0 ? int(std::ceil(std::log2(ext / 255.0))) : -126;
            e = std::min(std::max(e, -126), 127);
            while (e < 127 && double(lo[a]) + (255.0 - kPad) * std::ldexp(1.0, e) < double(hi[a])) ++e;
            exponent[a] = e;
            step[a] = std::ldexp(1.0, e);
        }
        unsigned q[6][8] = {};  // lo x, y, z, hi x, y, z by slot
        unsigned meta[8] = {}, imask = 0;
        const unsigned first_child = unsigned(out.nodes.size()), first_tri = unsigned(out.tris.size());
        int inner[8], n_inner = 0;
        for (int s = 0; s < 8; ++s) {
            if (in_slot[s] < 0) continue;
            const Child& k = c[in_slot[s]];
            for (int a = 0; a < 3; ++a) {
                // Rounded outwards past a pad: the grid's box holds the child's with room for the traversal's
                // float error (a plane on the grid exactly would otherwise have none).
                const double l = std::floor((double(k.lo[a]) - double(lo[a])) / step[a] - kPad);
                const double h = std::ceil((double(k.hi[a]) - double(lo[a])) / step[a] + kPad);
                q[a][s] = unsigned(std::min(std::max(l, 0.0), 255.0));
                q[3 + a][s] = unsigned(std::min(std::max(h, 0.0), 255.0));
            }
            if (!is_leaf(k.ref)) {
                imask |= 1u << s;
                meta[s] = (1u << 5) | unsigned(24 + s);
                inner[n_inner++] = k.ref;
            } else {
                const int count = tris_below(k.ref);
                out.triangle_tests += double(k.area()) * double(count);
                if (count > 3) throw std::runtime_error("bvh: a leaf of " + std::to_string(count) + " triangles");
                meta[s] = (((1u << count) - 1u) << 5) | (unsigned(out.tris.size()) - first_tri);
                append_tris(k.ref);
            }
        }
        auto pack = [&](const unsigned* b) { return int(b[0] | (b[1] << 8) | (b[2] << 16) | (b[3] << 24)); };
        CwbvhNode& node = out.nodes[size_t(index)];
        const unsigned bits = unsigned(exponent[0] + 127) | (unsigned(exponent[1] + 127) << 8) |
                              (unsigned(exponent[2] + 127) << 16) | (imask << 24);
        node.p = {lo.x, lo.y, lo.z, CwbvhTracer::bits_float(bits)};
        node.refs = {int(first_child), int(first_tri), pack(meta), pack(meta + 4)};
        node.lo_xy = {pack(q[0]), pack(q[0] + 4), pack(q[1]), pack(q[1] + 4)};
        node.lo_z_hi_x = {pack(q[2]), pack(q[2] + 4), pack(q[3]), pack(q[3] + 4)};
        node.hi_yz = {pack(q[4]), pack(q[4] + 4), pack(q[5]), pack(q[5] + 4)};
        out.nodes.resize(out.nodes.size() + size_t(n_inner));  // (node is not used past here)
        for (int k = 0; k < n_inner; ++k) emit(int(first_child) + k, inner[k], depth + 1);
    }
};

}  // namespace

Cwbvh::Cwbvh(const Bvh& binary) {
    const auto t_start = std::chrono::steady_clock::now();
    nodes.reserve(binary.nodes.size() / 3 + 1);
    tris.reserve(binary.tris.size());
    tri_ids.reserve(binary.tris.size());
    nodes.emplace_back();
    Converter conv{binary, *this, std::vector<int>(binary.nodes.size(), 0)};
    conv.count_below(0);
    conv.emit(0, 0, 0);
    if (conv.root_area > 0.0) {
        node_visits /= conv.root_area;
        triangle_tests /= conv.root_area;
    }
    build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
}

SceneBvh::SceneBvh(const std::vector<float>& positions, const std::vector<int>& indices, BvhBuilder builder,
                   BvhLayout layout)
    : binary(positions, indices, layout == BvhLayout::cwbvh ? 3 : 4, builder, layout == BvhLayout::cwbvh) {
    if (layout == BvhLayout::cwbvh) wide = std::make_unique<Cwbvh>(binary);
}

}  // namespace rtsss::render
