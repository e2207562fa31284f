#include "bvh.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <chrono>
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
    bool strict;  // no leaf above leaf_size (Bvh's strict_leaves)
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
        // (A tiny extent would overflow the bin scale: those take the median split.)
        if (depth < kSahDepth && ext[axis] > 1e-30f) {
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
            if (best >= 0 && may_leaf && best_cost + b.area() >= leaf_cost && count <= (strict ? leaf_size : 16))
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
            if (may_leaf && count <= (strict ? leaf_size : kMaxLeafSize) && (depth >= kSahDepth || !(ext[axis] > 0.f)))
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

// ---------------------------------------------------------------- Embree's builder
// rtcBuildBVH calls back to create nodes and leaves in Embree's thread-local
// memory; the tree is then copied into BuildNode form (the same as our
// builder's), so both go through one flattening step.
struct EmbreeNode {
    bool leaf;
    EmbreeNode* child[2];
    RTCBounds bounds[2];
    unsigned count;
    unsigned prim[1];  // leaf: `count` primitive ids (allocated with the leaf)
};

void* embree_create_node(RTCThreadLocalAllocator alloc, unsigned, void*) {
    void* p = rtcThreadLocalAlloc(alloc, sizeof(EmbreeNode), 16);
    EmbreeNode* n = static_cast<EmbreeNode*>(p);
    n->leaf = false;
    n->child[0] = n->child[1] = nullptr;
    n->count = 0;
    return n;
}
void embree_set_children(void* node, void** children, unsigned count, void*) {
    EmbreeNode* n = static_cast<EmbreeNode*>(node);
    for (unsigned i = 0; i < count && i < 2; ++i) n->child[i] = static_cast<EmbreeNode*>(children[i]);
}
void embree_set_bounds(void* node, const RTCBounds** bounds, unsigned count, void*) {
    EmbreeNode* n = static_cast<EmbreeNode*>(node);
    for (unsigned i = 0; i < count && i < 2; ++i) n->bounds[i] = *bounds[i];
}
void* embree_create_leaf(RTCThreadLocalAllocator alloc, const RTCBuildPrimitive* prims, size_t count, void*) {
    void* p = rtcThreadLocalAlloc(alloc, sizeof(EmbreeNode) + sizeof(unsigned) * count, 16);
    EmbreeNode* n = static_cast<EmbreeNode*>(p);
    n->leaf = true;
    n->child[0] = n->child[1] = nullptr;
    n->count = unsigned(count);
    for (size_t i = 0; i < count; ++i) n->prim[i] = prims[i].primID;
    return n;
}
// Bounds of the two parts of triangle `primID`'s box clipped at a plane: the
// triangle's own vertices and its edges' crossings of the plane, per side.
struct EmbreeSplitData {
    const std::vector<float>* positions;
    const std::vector<int>* indices;
};
void embree_split(const RTCBuildPrimitive* prim, unsigned dim, float pos, RTCBounds* lb, RTCBounds* rb, void* user) {
    const EmbreeSplitData& d = *static_cast<const EmbreeSplitData*>(user);
    Box L, R;
    Vec3 v[3];
    for (int k = 0; k < 3; ++k) {
        const size_t vi = 3 * size_t((*d.indices)[3 * size_t(prim->primID) + size_t(k)]);
        v[k] = Vec3((*d.positions)[vi], (*d.positions)[vi + 1], (*d.positions)[vi + 2]);
    }
    for (int k = 0; k < 3; ++k) {
        const Vec3 a = v[k], b = v[(k + 1) % 3];
        if (a[int(dim)] <= pos) L.grow(a);
        if (a[int(dim)] >= pos) R.grow(a);
        if ((a[int(dim)] < pos && b[int(dim)] > pos) || (a[int(dim)] > pos && b[int(dim)] < pos)) {
            const float t = (pos - a[int(dim)]) / (b[int(dim)] - a[int(dim)]);
            Vec3 c = a + t * (b - a);
            c[int(dim)] = pos;
            L.grow(c);
            R.grow(c);
        }
    }
    // Clip to the primitive's current box (it may already be a split part).
    const Vec3 lo(prim->lower_x, prim->lower_y, prim->lower_z), hi(prim->upper_x, prim->upper_y, prim->upper_z);
    L.lo = vmax(L.lo, lo); L.hi = vmin(L.hi, hi);
    R.lo = vmax(R.lo, lo); R.hi = vmin(R.hi, hi);
    L.hi[int(dim)] = std::min(L.hi[int(dim)], pos);
    R.lo[int(dim)] = std::max(R.lo[int(dim)], pos);
    *lb = {L.lo.x, L.lo.y, L.lo.z, 0.f, L.hi.x, L.hi.y, L.hi.z, 0.f};
    *rb = {R.lo.x, R.lo.y, R.lo.z, 0.f, R.hi.x, R.hi.y, R.hi.z, 0.f};
}

// Copies an Embree tree into build nodes; leaf triangles are appended to `refs`.
int copy_embree(const EmbreeNode* e, const Box& box, std::vector<BuildNode>& out, std::vector<int>& refs, int depth,
                int& max_depth) {
    max_depth = std::max(max_depth, depth);
    const int node = int(out.size());
    out.emplace_back();
    out[size_t(node)].box = box;
    if (e->leaf) {
        if (e->count > unsigned(kMaxLeafSize)) throw std::runtime_error("bvh: Embree made a leaf too large");
        out[size_t(node)].first = int(refs.size());
        out[size_t(node)].count = int(e->count);
        for (unsigned i = 0; i < e->count; ++i) refs.push_back(int(e->prim[i]));
        return node;
    }
    Box cb[2];
    for (int i = 0; i < 2; ++i) {
        const RTCBounds& b = e->bounds[i];
        cb[i].lo = Vec3(b.lower_x, b.lower_y, b.lower_z);
        cb[i].hi = Vec3(b.upper_x, b.upper_y, b.upper_z);
    }
    const int l = copy_embree(e->child[0], cb[0], out, refs, depth + 1, max_depth);
    const int r = copy_embree(e->child[1], cb[1], out, refs, depth + 1, max_depth);
    out[size_t(node)].left = l;
    out[size_t(node)].right = r;
    return node;
}

// Embree's builder (rtcBuildBVH, spatial splits), copied into BuildNodes and
// leaf-ordered references; returns the depth.
int build_with_embree(const std::vector<Prim>& prims, const std::vector<float>& positions,
                      const std::vector<int>& indices, int leaf_size, std::vector<BuildNode>& bn,
                      std::vector<int>& refs) {
    const size_t n = prims.size();
    // Embree's device and BVH are released however this block is left.
    struct EmbreeHandles {
        RTCDevice dev = nullptr;
        RTCBVH bvh = nullptr;
        ~EmbreeHandles() {
            if (bvh) rtcReleaseBVH(bvh);
            if (dev) rtcReleaseDevice(dev);
        }
    } handles;
    handles.dev = rtcNewDevice(nullptr);
    if (!handles.dev) throw std::runtime_error("bvh: rtcNewDevice failed");
    RTCDevice dev = handles.dev;
    handles.bvh = rtcNewBVH(dev);
    RTCBVH ebvh = handles.bvh;
    // Spatial splits need room for the extra references: twice the triangles.
    std::vector<RTCBuildPrimitive> ep(2 * n);
    for (size_t t = 0; t < n; ++t) {
        const Box& bx = prims[t].box;
        ep[t] = {bx.lo.x, bx.lo.y, bx.lo.z, 0u, bx.hi.x, bx.hi.y, bx.hi.z, unsigned(t)};
    }
    EmbreeSplitData split{&positions, &indices};
    RTCBuildArguments a = rtcDefaultBuildArguments();
    a.buildQuality = RTC_BUILD_QUALITY_HIGH;
    a.maxBranchingFactor = 2;
    a.maxDepth = 48;
    a.minLeafSize = 1;
    a.maxLeafSize = unsigned(leaf_size);
    a.traversalCost = 1.f;
    a.intersectionCost = 1.f;
    a.bvh = ebvh;
    a.primitives = ep.data();
    a.primitiveCount = n;
    a.primitiveArrayCapacity = ep.size();
    a.createNode = embree_create_node;
    a.setNodeChildren = embree_set_children;
    a.setNodeBounds = embree_set_bounds;
    a.createLeaf = embree_create_leaf;
    a.splitPrimitive = embree_split;
    a.userPtr = &split;
    const EmbreeNode* root = static_cast<const EmbreeNode*>(rtcBuildBVH(&a));
    if (!root || rtcGetDeviceError(dev) != RTC_ERROR_NONE) throw std::runtime_error("bvh: Embree's builder failed");
    Box all;
    for (size_t t = 0; t < n; ++t) all.grow(prims[t].box);
    int md = 0;
    if (root->leaf) {  // the root must be an inner node: a leaf and an empty sibling
        bn.emplace_back();
        bn[0].box = all;
        const int l = copy_embree(root, all, bn, refs, 1, md);
        const int r = int(bn.size());
        bn.emplace_back();
        bn[size_t(r)].box = all;
        bn[size_t(r)].first = 0;
        bn[size_t(r)].count = 0;
        bn[0].left = l;
        bn[0].right = r;
    } else {
        copy_embree(root, all, bn, refs, 0, md);
    }
    return md;
}

// Inner nodes in depth-first order (children of a node follow it closely),
// each holding both children's boxes.
void flatten_nodes(const std::vector<BuildNode>& bn, std::vector<BvhNode>& nodes) {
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
}

// Surface-area costs: the inner nodes and the triangles a ray through the root's box meets, expected.
void sah_costs_of(const std::vector<BuildNode>& bn, double& nodes, double& tris) {
    const double root_area = double(bn[0].box.area());
    nodes = tris = 0.0;
    for (const BuildNode& b : bn) {
        if (b.left >= 0) nodes += double(b.box.area());
        else tris += double(b.box.area()) * double(b.count);
    }
    if (root_area > 0.0) { nodes /= root_area; tris /= root_area; }
}

}  // namespace

Bvh::Bvh(const std::vector<float>& positions, const std::vector<int>& indices, int leaf_size, BvhBuilder builder,
         bool strict_leaves) {
    const auto t_start = std::chrono::steady_clock::now();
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
    std::vector<int> refs;  // triangle references in leaf order (global triangle indices)
    if (builder == BvhBuilder::embree && n > 1) {
        depth = build_with_embree(prims, positions, indices, leaf_size, bn, refs);
    } else {
        bn.reserve(2 * n / size_t(leaf_size) + 3);
        Builder b{prims, bn, leaf_size, strict_leaves};
        b.build(0, int(n), 0);
        depth = b.max_depth;
        refs.resize(n);
        for (size_t i = 0; i < n; ++i) refs[i] = prims[i].tri;
    }
    if (depth >= kMaxBvhDepth) throw std::runtime_error("bvh: depth " + std::to_string(depth) + " exceeds the stack");
    if (refs.size() >= (size_t(1) << (31 - kLeafBits)))
        throw std::invalid_argument("bvh: too many triangle references (" + std::to_string(refs.size()) + ")");
    flatten_nodes(bn, nodes);
    sah_costs_of(bn, node_visits, triangle_tests);
    sah_cost = node_visits + triangle_tests;
    const size_t nr = refs.size();
    tris.resize(nr);
    tri_ids.resize(nr);
    for (size_t i = 0; i < nr; ++i) {
        const int t = refs[i];
        const Vec3 a = P(indices[3 * size_t(t)]), bb = P(indices[3 * size_t(t) + 1]), c = P(indices[3 * size_t(t) + 2]);
        const Vec3 e1 = bb - a, e2 = c - a;
        tris[i] = {{a.x, a.y, a.z, 0.f}, {e1.x, e1.y, e1.z, 0.f}, {e2.x, e2.y, e2.z, 0.f}};
        tri_ids[i] = t;
    }
    build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
}

}  // namespace rtsss::render
