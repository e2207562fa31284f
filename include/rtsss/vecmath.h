// rtsss/vecmath.h - the small vector algebra the library needs: a three-component
// float vector (also used as an RGB spectrum) and an orthonormal frame.
//
// Conventions used throughout rtsss:
//  * Directions are unit vectors. A direction named `wo`/`wi` points AWAY from
//    the surface point (towards the viewer / the light), as in pbrt.
//  * A "propagation" direction (named `dir`, used for rays and inside the
//    medium) points the way light travels.
//  * Normals passed to the library point OUT of the subsurface volume.
#pragma once

#include "config.h"

namespace rtsss {

struct Vec3 {
    float x, y, z;

    RTSSS_HD constexpr Vec3() : x(0.f), y(0.f), z(0.f) {}
    RTSSS_HD constexpr explicit Vec3(float v) : x(v), y(v), z(v) {}
    RTSSS_HD constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}

    RTSSS_HD float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    RTSSS_HD float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

// An RGB quantity (colour, coefficient per channel). Same algebra as Vec3.
using Spectrum = Vec3;

RTSSS_FN Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
RTSSS_FN Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
RTSSS_FN Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
RTSSS_FN Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
RTSSS_FN Vec3 operator/(Vec3 a, Vec3 b) { return {a.x / b.x, a.y / b.y, a.z / b.z}; }
RTSSS_FN Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
RTSSS_FN Vec3 operator*(float s, Vec3 a) { return {a.x * s, a.y * s, a.z * s}; }
RTSSS_FN Vec3 operator/(Vec3 a, float s) { return a * (1.f / s); }
RTSSS_FN Vec3& operator+=(Vec3& a, Vec3 b) { a = a + b; return a; }
RTSSS_FN Vec3& operator-=(Vec3& a, Vec3 b) { a = a - b; return a; }
RTSSS_FN Vec3& operator*=(Vec3& a, Vec3 b) { a = a * b; return a; }
RTSSS_FN Vec3& operator*=(Vec3& a, float s) { a = a * s; return a; }

RTSSS_FN float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
RTSSS_FN float absdot(Vec3 a, Vec3 b) { return fabsf(dot(a, b)); }
RTSSS_FN Vec3 cross(Vec3 a, Vec3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
RTSSS_FN float length_squared(Vec3 a) { return dot(a, a); }
RTSSS_FN float length(Vec3 a) { return sqrtf(dot(a, a)); }
RTSSS_FN Vec3 normalize(Vec3 a) { return a / length(a); }
RTSSS_FN Vec3 exp(Vec3 a) { return {expf(a.x), expf(a.y), expf(a.z)}; }
RTSSS_FN Vec3 vmin(Vec3 a, Vec3 b) { return {fminf(a.x, b.x), fminf(a.y, b.y), fminf(a.z, b.z)}; }
RTSSS_FN Vec3 vmax(Vec3 a, Vec3 b) { return {fmaxf(a.x, b.x), fmaxf(a.y, b.y), fmaxf(a.z, b.z)}; }
RTSSS_FN float max_component(Vec3 a) { return fmaxf(a.x, fmaxf(a.y, a.z)); }
RTSSS_FN float min_component(Vec3 a) { return fminf(a.x, fminf(a.y, a.z)); }
RTSSS_FN float average(Vec3 a) { return (a.x + a.y + a.z) * (1.f / 3.f); }
RTSSS_FN bool is_black(Vec3 a) { return a.x == 0.f && a.y == 0.f && a.z == 0.f; }
// False for NaN and +-inf. Tests the exponent bits, so that fast-math
// compilation (which may assume no NaNs) cannot fold the check away.
RTSSS_FN bool is_finite(float v) {
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    return (bits & 0x7f800000u) != 0x7f800000u;
}
RTSSS_FN bool is_finite(Vec3 a) { return is_finite(a.x) && is_finite(a.y) && is_finite(a.z); }

RTSSS_FN float clampf(float v, float lo, float hi) { return fminf(fmaxf(v, lo), hi); }
RTSSS_FN float sqr(float v) { return v * v; }

// Where |c|, clamped to [0, 1], falls on `nodes` cosines uniform in [0, 1]:
// the lower node i (at most nodes - 2) and the fraction towards i + 1.
RTSSS_FN float cosine_node(float c, int nodes, int& i) {
    const float x = clampf(fabsf(c), 0.f, 1.f) * float(nodes - 1);
    i = x >= float(nodes - 2) ? nodes - 2 : int(x);
    return x - float(i);
}
// A table at `nodes` cosines uniform in [0, 1], linearly interpolated at |c|.
RTSSS_FN float table_at_cosine(const float* table, int nodes, float c) {
    int i;
    const float t = cosine_node(c, nodes, i);
    return (1.f - t) * table[i] + t * table[i + 1];
}
// Index i and weight t of the linear interpolation of x between increasing nodes[i] and nodes[i + 1],
// clamped to the table (x below it, or NaN: node 0; above it: the last node).
RTSSS_FN int node_bracket(const float* nodes, int count, float x, float& t) {
    if (!(x > nodes[0])) { t = 0.f; return 0; }
    if (x >= nodes[count - 1]) { t = 1.f; return count - 2; }
    int i = 0;
    while (i < count - 2 && x >= nodes[i + 1]) ++i;
    t = (x - nodes[i]) / (nodes[i + 1] - nodes[i]);
    return i;
}
// sqrt that returns 0 for slightly negative arguments produced by round-off.
RTSSS_FN float safe_sqrt(float v) { return sqrtf(fmaxf(v, 0.f)); }

// Reflect `w` (pointing away from the surface) about `n`.
RTSSS_FN Vec3 reflect(Vec3 w, Vec3 n) { return 2.f * dot(w, n) * n - w; }

// Orthonormal frame (t, b, n): `n` is the z axis of local coordinates.
struct Frame {
    Vec3 t, b, n;

    // Builds a frame around unit vector n without branches on the hemisphere
    // [Duff et al. 2017, "Building an Orthonormal Basis, Revisited", JCGT 6(1)].
    RTSSS_HD static Frame from_normal(Vec3 n) {
        const float sign = copysignf(1.f, n.z);
        const float a = -1.f / (sign + n.z);
        const float b = n.x * n.y * a;
        Frame f;
        f.t = Vec3(1.f + sign * n.x * n.x * a, sign * b, -sign * n.x);
        f.b = Vec3(b, sign + n.y * n.y * a, -n.y);
        f.n = n;
        return f;
    }
    RTSSS_HD Vec3 to_local(Vec3 v) const { return {dot(v, t), dot(v, b), dot(v, n)}; }
    RTSSS_HD Vec3 to_world(Vec3 v) const { return t * v.x + b * v.y + n * v.z; }
};

}  // namespace rtsss
