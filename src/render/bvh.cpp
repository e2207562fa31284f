#include "bvh.h"

#include <algorithm>
#include <stdexcept>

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
constexpr int kMaxDepth = 60;

struct Builder {
    std::vector<Prim>& prims;
    std::vector<BvhNode>& nodes;
    int leaf_size;
    int max_depth = 0;

    void make_leaf(BvhNode& n, int begin, int end) {
        n.first = begin;
        n.count = end - begin;
    }

    void build(int node, int begin, int end, int depth) {
        max_depth = std::max(max_depth, depth);
        Box b, cb;
        for (int i = begin; i < end; ++i) { b.grow(prims[size_t(i)].box); cb.grow(prims[size_t(i)].centroid); }
        BvhNode& n = nodes[size_t(node)];
        for (int a = 0; a < 3; ++a) { n.bmin[a] = b.lo[a]; n.bmax[a] = b.hi[a]; }
        const int count = end - begin;
        if (count <= leaf_size || depth >= kMaxDepth) return make_leaf(nodes[size_t(node)], begin, end);
        // Binned SAH over the axis of largest centroid extent.
        const Vec3 ext = cb.hi - cb.lo;
        const int axis = ext.x > ext.y ? (ext.x > ext.z ? 0 : 2) : (ext.y > ext.z ? 1 : 2);
        if (!(ext[axis] > 0.f)) return make_leaf(nodes[size_t(node)], begin, end);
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
        int mid;
        if (best < 0 || (best_cost + b.area() >= leaf_cost && count <= 16)) {
            if (best < 0) {  // all centroids in one bin: split in the middle of the list
                mid = begin + count / 2;
                std::nth_element(prims.begin() + begin, prims.begin() + mid, prims.begin() + end,
                                 [&](const Prim& x, const Prim& y) { return x.centroid[axis] < y.centroid[axis]; });
            } else {
                return make_leaf(nodes[size_t(node)], begin, end);
            }
        } else {
            mid = int(std::partition(prims.begin() + begin, prims.begin() + end,
                                     [&](const Prim& p) { return bin_of(p) <= best; }) - prims.begin());
            if (mid == begin || mid == end) mid = begin + count / 2;
        }
        const int left = int(nodes.size());
        nodes.emplace_back();
        nodes.emplace_back();
        nodes[size_t(node)].first = left;
        nodes[size_t(node)].count = 0;
        build(left, begin, mid, depth + 1);
        build(left + 1, mid, end, depth + 1);
    }
};

}  // namespace

Bvh::Bvh(const std::vector<float>& positions, const std::vector<int>& indices, int leaf_size) {
    const size_t n = indices.size() / 3;
    if (n == 0) throw std::invalid_argument("bvh: no triangles");
    std::vector<Prim> prims(n);
    auto P = [&](int v) { return Vec3(positions[3 * size_t(v)], positions[3 * size_t(v) + 1], positions[3 * size_t(v) + 2]); };
    for (size_t t = 0; t < n; ++t) {
        Prim& p = prims[t];
        for (int k = 0; k < 3; ++k) p.box.grow(P(indices[3 * t + size_t(k)]));
        p.centroid = 0.5f * (p.box.lo + p.box.hi);
        p.tri = int(t);
    }
    nodes.reserve(2 * n / size_t(std::max(1, leaf_size)) + 2);
    nodes.emplace_back();
    Builder b{prims, nodes, std::max(1, leaf_size)};
    b.build(0, 0, int(n), 0);
    depth = b.max_depth;
    tris.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const int t = prims[i].tri;
        const Vec3 a = P(indices[3 * size_t(t)]), bb = P(indices[3 * size_t(t) + 1]), c = P(indices[3 * size_t(t) + 2]);
        const Vec3 e1 = bb - a, e2 = c - a;
        BvhTriangle& tr = tris[i];
        for (int k = 0; k < 3; ++k) { tr.v0[k] = a[k]; tr.e1[k] = e1[k]; tr.e2[k] = e2[k]; }
        tr.tri = t;
    }
}

}  // namespace rtsss::render
