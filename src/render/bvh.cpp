#include "bvh.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rtsss::render {

namespace {

struct Box {
    Vec3 lo{1e30f}, hi{-1e30f};
    void grow(Vec3 p) { lo = vmin(lo, p); hi = vmax(hi, p); }
    void grow(const Box& b) { lo = vmin(lo, b.lo); hi = vmax(hi, b.hi); }
    float area() const {
        const Vec3 e = hi - lo;
        return (e.x < 0.f) ? 0.f : 2.f * (e.x * e.y + e.y * e.z + e.z * e.x);
    }
};

struct Prim {
    Box box;
    Vec3 centroid;
    int tri;
};

constexpr int kBins = 16;
// SAH splits down to this depth; below it (never seen in practice) object-median
// splits, whose depth is at most log2(triangles / leaf size) more: the
// traversal stack holds kMaxBvhDepth entries, enough for 2^26 triangles.
constexpr int kSahDepth = 48;

// A binary node of the build; converted to the two-boxes-per-node layout after.
struct BuildNode {
    Box box;
    int left = -1, right = -1;  // children (build node indices), -1 for a leaf
    int first = 0, count = 0;   // leaf: triangles [first, first + count) in prims order
};

struct Builder {
    std::vector<Prim>& prims;
    std::vector<BuildNode>& nodes;
    int leaf_size;
    int max_depth = 0;

    // Object-median split of [begin, end) along the axis of largest centroid extent.
    int median(int begin, int end, int axis) {
        const int mid = begin + (end - begin) / 2;
        std::nth_element(prims.begin() + begin, prims.begin() + mid, prims.begin() + end,
                         [&](const Prim& x, const Prim& y) { return x.centroid[axis] < y.centroid[axis]; });
        return mid;
    }

    int build(int begin, int end, int depth) {
        max_depth = std::max(max_depth, depth);
        const int node = int(nodes.size());
        nodes.emplace_back();
        Box b, cb;
        for (int i = begin; i < end; ++i) { b.grow(prims[size_t(i)].box); cb.grow(prims[size_t(i)].centroid); }
        nodes[size_t(node)].box = b;
        const int count = end - begin;
        // The root is always split so that it is an inner node (the traversal starts there).
        const bool may_leaf = depth > 0;
        if (may_leaf && count <= leaf_size) return make_leaf(node, begin, end);
        const Vec3 ext = cb.hi - cb.lo;
        const int axis = ext.x > ext.y ? (ext.x > ext.z ? 0 : 2) : (ext.y > ext.z ? 1 : 2);
        int mid = -1;
        if (depth < kSahDepth && ext[axis] > 0.f) {
            // Binned SAH over the axis of largest centroid extent.
            Box bins[kBins];
            int counts[kBins] = {};
            const float scale = float(kBins) / ext[axis];
            auto bin_of = [&](const Prim& p) {
                return std::min(kBins - 1, int((p.centroid[axis] - cb.lo[axis]) * scale));
            };
            for (int i = begin; i < end; ++i) {
                const int k = bin_of(prims[size_t(i)]);
                bins[k].grow(prims[size_t(i)].box);
                ++counts[k];
            }
            float left_area[kBins], right_area[kBins];
            int left_count[kBins], right_count[kBins];
            Box acc;
            int c = 0;
            for (int k = 0; k < kBins; ++k) { acc.grow(bins[k]); c += counts[k]; left_area[k] = acc.area(); left_count[k] = c; }
            acc = Box();
            c = 0;
            for (int k = kBins - 1; k >= 0; --k) { acc.grow(bins[k]); c += counts[k]; right_area[k] = acc.area(); right_count[k] = c; }
            float best_cost = 1e30f;
            int best = -1;
            for (int k = 0; k < kBins - 1; ++k) {
                if (left_count[k] == 0 || right_count[k + 1] == 0) continue;
                const float cost = left_area[k] * float(left_count[k]) + right_area[k + 1] * float(right_count[k + 1]);
                if (cost < best_cost) { best_cost = cost; best = k; }
            }
            // SAH with traversal cost 1 and intersection cost 1 per triangle.
            const float leaf_cost = b.area() * float(count);
            if (best >= 0 && may_leaf && best_cost + b.area() >= leaf_cost && count <= 16)
                return make_leaf(node, begin, end);
            if (best >= 0) {
                mid = int(std::partition(prims.begin() + begin, prims.begin() + end,
                                         [&](const Prim& p) { return bin_of(p) <= best; }) - prims.begin());
                if (mid == begin || mid == end) mid = -1;
            }
        }
        if (mid < 0) {
            if (count == 1) {  // only at the root of a one-triangle scene: a leaf and an empty sibling
                nodes[size_t(node)].left = build_leaf_node(begin, end, b);
                nodes[size_t(node)].right = build_leaf_node(begin, begin, b);  // no triangles
                return node;
            }
            if (may_leaf && count <= kMaxLeafSize && (depth >= kSahDepth || !(ext[axis] > 0.f)))
                return make_leaf(node, begin, end);
            mid = median(begin, end, axis);
        }
        const int l = build(begin, mid, depth + 1);
        const int r = build(mid, end, depth + 1);
        nodes[size_t(node)].left = l;
        nodes[size_t(node)].right = r;
        return node;
    }

    int make_leaf(int node, int begin, int end) {
        nodes[size_t(node)].first = begin;
        nodes[size_t(node)].count = end - begin;
        return node;
    }
    int build_leaf_node(int begin, int end, const Box& b) {
        const int node = int(nodes.size());
        nodes.emplace_back();
        nodes[size_t(node)].box = b;
        return make_leaf(node, begin, end);
    }
};

}  // namespace

Bvh::Bvh(const std::vector<float>& positions, const std::vector<int>& indices, int leaf_size) {
    const size_t n = indices.size() / 3;
    if (n == 0) throw std::invalid_argument("bvh: no triangles");
    if (n >= (size_t(1) << (31 - kLeafBits)))
        throw std::invalid_argument("bvh: " + std::to_string(n) + " triangles; at most " +
                                    std::to_string((size_t(1) << (31 - kLeafBits)) - 1) + " are supported");
    leaf_size = std::min(std::max(1, leaf_size), kMaxLeafSize);
    std::vector<Prim> prims(n);
    auto P = [&](int v) { return Vec3(positions[3 * size_t(v)], positions[3 * size_t(v) + 1], positions[3 * size_t(v) + 2]); };
    for (size_t t = 0; t < n; ++t) {
        Prim& p = prims[t];
        for (int k = 0; k < 3; ++k) p.box.grow(P(indices[3 * t + size_t(k)]));
        p.centroid = 0.5f * (p.box.lo + p.box.hi);
        p.tri = int(t);
    }
    std::vector<BuildNode> bn;
    bn.reserve(2 * n / size_t(leaf_size) + 3);
    Builder b{prims, bn, leaf_size};
    b.build(0, int(n), 0);
    depth = b.max_depth;
    if (depth >= kMaxBvhDepth) throw std::runtime_error("bvh: depth " + std::to_string(depth) + " exceeds the stack");

    // Inner nodes in depth-first order (children of a node follow it closely).
    std::vector<int> inner_index(bn.size(), -1);
    int n_inner = 0;
    for (size_t i = 0; i < bn.size(); ++i)
        if (bn[i].left >= 0) inner_index[i] = n_inner++;
    nodes.resize(size_t(n_inner));
    auto ref = [&](int c) { return bn[size_t(c)].left >= 0 ? inner_index[size_t(c)] : leaf_ref(bn[size_t(c)].first, bn[size_t(c)].count); };
    for (size_t i = 0; i < bn.size(); ++i) {
        if (bn[i].left < 0) continue;
        const Box& L = bn[size_t(bn[i].left)].box;
        const Box& R = bn[size_t(bn[i].right)].box;
        BvhNode& o = nodes[size_t(inner_index[i])];
        o.lxy = {L.lo.x, L.hi.x, L.lo.y, L.hi.y};
        o.rxy = {R.lo.x, R.hi.x, R.lo.y, R.hi.y};
        o.z = {L.lo.z, L.hi.z, R.lo.z, R.hi.z};
        o.child = {ref(bn[i].left), ref(bn[i].right), 0, 0};
    }
    tris.resize(n);
    tri_ids.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const int t = prims[i].tri;
        const Vec3 a = P(indices[3 * size_t(t)]), bb = P(indices[3 * size_t(t) + 1]), c = P(indices[3 * size_t(t) + 2]);
        const Vec3 e1 = bb - a, e2 = c - a;
        tris[i] = {{a.x, a.y, a.z, 0.f}, {e1.x, e1.y, e1.z, 0.f}, {e2.x, e2.y, e2.z, 0.f}};
        tri_ids[i] = t;
    }
}

}  // namespace rtsss::render
