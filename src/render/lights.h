// Light sampling and evaluation (next-event estimation and MIS), shared by
// every integrator. Solid-angle pdfs throughout; delta lights have pdf 1 and
// `delta` set.
#pragma once

#include "scene.h"

namespace rtsss::render {

struct LightSample {
    Vec3 wi;          // unit direction from the shading point towards the light
    float dist;       // distance to the light point (inf for directional / environment)
    Spectrum Li;      // radiance (or irradiance-like value for delta lights), unoccluded
    float pdf;        // solid-angle pdf of wi for this light (1 for delta lights)
    bool delta;
    bool valid;
};

RTSSS_HD inline float luminance(Spectrum c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

// ---------------------------------------------------------------- environment
RTSSS_HD inline Vec3 env_rotate(const Light& L, Vec3 d, float sign) {
    const float c = cosf(sign * L.rotation), s = sinf(sign * L.rotation);
    return {c * d.x + s * d.z, d.y, -s * d.x + c * d.z};
}
// Lat-long mapping: +Y up, u = 0.5 looks down -Z, v = 0 is the top row.
RTSSS_HD inline void dir_to_latlong(Vec3 d, float& u, float& v) {
    u = 0.5f + atan2f(d.x, -d.z) * kInv2Pi;
    v = acosf(clampf(d.y, -1.f, 1.f)) * kInvPi;
}
RTSSS_HD inline Vec3 latlong_to_dir(float u, float v) {
    const float phi = (u - 0.5f) * kTwoPi, theta = v * kPi;
    const float st = sinf(theta);
    return {st * sinf(phi), cosf(theta), -st * cosf(phi)};
}

RTSSS_HD inline Spectrum eval_environment(const Light& L, Vec3 dir) {
    if (L.type == LightType::constant) return L.color;
    float u, v;
    dir_to_latlong(env_rotate(L, dir, -1.f), u, v);
    const int x = imax(0, imin(int(u * float(L.image.width)), L.image.width - 1));
    const int y = imax(0, imin(int(v * float(L.image.height)), L.image.height - 1));
    const float* p = L.image.data + 3 * (size_t(y) * size_t(L.image.width) + size_t(x));
    return Spectrum(p[0], p[1], p[2]) * L.strength;
}

RTSSS_HD inline int find_interval(const float* cdf, int n, float u) {  // cdf has n + 1 entries
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        const int mid = (lo + hi + 1) / 2;
        if (cdf[mid] <= u) lo = mid; else hi = mid - 1;
    }
    return lo;
}

RTSSS_HD inline float environment_pdf(const Light& L, Vec3 dir) {
    if (L.type == LightType::constant) return kInv4Pi;
    float u, v;
    dir_to_latlong(env_rotate(L, dir, -1.f), u, v);
    const int W = L.image.width, H = L.image.height;
    const int x = imax(0, imin(int(u * float(W)), W - 1)), y = imax(0, imin(int(v * float(H)), H - 1));
    const float p_row = L.marginal_cdf[y + 1] - L.marginal_cdf[y];
    const float* c = L.conditional_cdf + size_t(y) * size_t(W + 1);
    const float p_col = c[x + 1] - c[x];
    const float st = sinf(v * kPi);
    if (st <= 0.f) return 0.f;
    return p_row * p_col * float(W) * float(H) / (2.f * kPi * kPi * st);
}

RTSSS_HD inline LightSample sample_environment(const Light& L, float u1, float u2) {
    LightSample s;
    s.delta = false;
    s.dist = 1e30f;
    if (L.type == LightType::constant) {
        s.wi = sample_uniform_sphere(u1, u2);
        s.pdf = kInv4Pi;
        s.Li = L.color;
        s.valid = true;
        return s;
    }
    const int W = L.image.width, H = L.image.height;
    const int y = find_interval(L.marginal_cdf, H, u1);
    const float p_row = L.marginal_cdf[y + 1] - L.marginal_cdf[y];
    const float fy = p_row > 0.f ? (u1 - L.marginal_cdf[y]) / p_row : 0.5f;
    const float* c = L.conditional_cdf + size_t(y) * size_t(W + 1);
    const int x = find_interval(c, W, u2);
    const float p_col = c[x + 1] - c[x];
    const float fx = p_col > 0.f ? (u2 - c[x]) / p_col : 0.5f;
    const float u = (float(x) + clampf(fx, 0.f, 1.f)) / float(W);
    const float v = (float(y) + clampf(fy, 0.f, 1.f)) / float(H);
    s.wi = env_rotate(L, latlong_to_dir(u, v), 1.f);
    const float st = sinf(v * kPi);
    s.pdf = st > 0.f ? p_row * p_col * float(W) * float(H) / (2.f * kPi * kPi * st) : 0.f;
    const float* p = L.image.data + 3 * (size_t(y) * size_t(W) + size_t(x));
    s.Li = Spectrum(p[0], p[1], p[2]) * L.strength;
    s.valid = s.pdf > 0.f;
    return s;
}

// ---------------------------------------------------------------- sphere lights
// Ray-sphere: nearest t in (tmin, tmax), or -1.
RTSSS_HD inline float intersect_sphere(Vec3 c, float r, Vec3 o, Vec3 d, float tmin, float tmax) {
    const Vec3 oc = o - c;
    const float b = dot(oc, d);
    const float cc = dot(oc, oc) - r * r;
    const float disc = b * b - cc;
    if (disc < 0.f) return -1.f;
    const float sq = sqrtf(disc);
    float t = -b - sq;
    if (t <= tmin) t = -b + sq;
    return (t > tmin && t < tmax) ? t : -1.f;
}
// Solid-angle pdf of the cone sampling below (uniform over the visible cap).
RTSSS_HD inline float sphere_light_pdf(const Light& L, Vec3 p) {
    const float d2 = length_squared(L.position - p);
    const float r2 = L.radius * L.radius;
    if (d2 <= r2) return 0.f;
    const float cos_max = sqrtf(fmaxf(0.f, 1.f - r2 / d2));
    return 1.f / (kTwoPi * (1.f - cos_max));
}

// Solid-angle pdf of sampling point q (normal nq) on mesh light L from p.
RTSSS_HD inline float mesh_light_pdf(const Light& L, Vec3 p, Vec3 q, Vec3 nq) {
    const Vec3 d = q - p;
    const float d2 = length_squared(d);
    const float cosl = absdot(nq, d) / sqrtf(d2);
    if (cosl <= 0.f) return 0.f;
    return d2 / (cosl * L.area);
}

RTSSS_HD inline LightSample no_light_sample() {
    LightSample ls;
    ls.valid = false;
    ls.delta = false;
    ls.pdf = 0.f;
    ls.dist = 0.f;
    ls.Li = Spectrum(0.f);
    return ls;
}

// Point and spot lights (intensity; the spot's smoothstep falloff).
RTSSS_HD inline LightSample sample_point_light(const Light& L, Vec3 p) {
    LightSample ls = no_light_sample();
    const Vec3 d = L.position - p;
    const float d2 = length_squared(d);
    if (d2 <= 0.f) return ls;
    ls.dist = sqrtf(d2);
    ls.wi = d / ls.dist;
    float k = 1.f;
    if (L.type == LightType::spot) {
        const float c = dot(-ls.wi, L.direction);
        if (c <= L.cos_cone) k = 0.f;
        else if (c < L.cos_falloff_start) {
            const float t = (c - L.cos_cone) / (L.cos_falloff_start - L.cos_cone);
            k = t * t * (3.f - 2.f * t);  // smoothstep
        }
    }
    ls.Li = L.color * (k / d2);
    ls.pdf = 1.f;
    ls.delta = true;
    ls.valid = k > 0.f;
    return ls;
}

// Sphere lights: uniform over the cone of the visible cap.
RTSSS_HD inline LightSample sample_sphere_light(const Light& L, Vec3 p, float u1, float u2) {
    LightSample ls = no_light_sample();
    const Vec3 d = L.position - p;
    const float d2 = length_squared(d);
    const float r2 = L.radius * L.radius;
    if (d2 <= r2) return ls;
    const float dist_c = sqrtf(d2);
    const float cos_max = sqrtf(fmaxf(0.f, 1.f - r2 / d2));
    const float cos_t = 1.f - u1 * (1.f - cos_max);
    const float sin_t = safe_sqrt(1.f - cos_t * cos_t);
    const float phi = kTwoPi * u2;
    const Frame f = Frame::from_normal(d / dist_c);
    ls.wi = normalize(f.to_world(Vec3(sin_t * cosf(phi), sin_t * sinf(phi), cos_t)));
    const float t = intersect_sphere(L.position, L.radius, p, ls.wi, 0.f, 1e30f);
    ls.dist = t > 0.f ? t : dist_c - L.radius;
    ls.Li = L.color;
    ls.pdf = 1.f / (kTwoPi * (1.f - cos_max));
    ls.valid = true;
    return ls;
}

// Emissive meshes: a triangle by area (u3), then a uniform point on it.
RTSSS_HD inline LightSample sample_mesh_light(const SceneView& s, const Light& L, Vec3 p, float u1, float u2,
                                              float u3) {
    LightSample ls = no_light_sample();
    const float* cdf = s.emissive_cdf + L.cdf_offset;  // triangle_count + 1 entries
    int lo = 0, hi = L.triangle_count - 1;
    const float x = u3;
    while (lo < hi) {
        const int mid = (lo + hi) / 2;
        if (cdf[mid + 1] <= x) lo = mid + 1; else hi = mid;
    }
    const int tri = s.emissive_triangles[L.first_triangle + lo];
    const Vec3 a = vertex(s, s.indices[3 * tri]), b = vertex(s, s.indices[3 * tri + 1]),
               c = vertex(s, s.indices[3 * tri + 2]);
    const float su = sqrtf(u1);
    const Vec3 q = a * (1.f - su) + b * (su * (1.f - u2)) + c * (su * u2);
    const Vec3 nq = triangle_normal(s, tri);
    const Vec3 d = q - p;
    const float d2 = length_squared(d);
    if (d2 <= 0.f) return ls;
    ls.dist = sqrtf(d2);
    ls.wi = d / ls.dist;
    if (!L.two_sided && dot(nq, -ls.wi) <= 0.f) return ls;  // the back of a one-sided emitter
    ls.pdf = mesh_light_pdf(L, p, q, nq);
    ls.Li = Spectrum(s.tri_emission[3 * tri], s.tri_emission[3 * tri + 1], s.tri_emission[3 * tri + 2]);
    ls.valid = ls.pdf > 0.f;
    return ls;
}

// Samples the chosen light L from point p.
RTSSS_HD inline LightSample sample_light(const SceneView& s, const Light& L, Vec3 p, float u1, float u2, float u3) {
    switch (L.type) {
        case LightType::directional: {
            LightSample ls = no_light_sample();
            ls.wi = -L.direction;
            ls.dist = 1e30f;
            ls.Li = L.color;
            ls.pdf = 1.f;
            ls.delta = true;
            ls.valid = true;
            return ls;
        }
        case LightType::point:
        case LightType::spot: return sample_point_light(L, p);
        case LightType::sphere: return sample_sphere_light(L, p, u1, u2);
        case LightType::constant:
        case LightType::envmap: return sample_environment(L, u1, u2);
        case LightType::mesh: return sample_mesh_light(s, L, p, u1, u2, u3);
    }
    return no_light_sample();
}

// ---------------------------------------------------------------- emitters found by paths (MIS)
// Light selection is uniform: the probability of the light a sample uses.
RTSSS_HD inline float light_select_pdf(const SceneView& s) {
    return s.light_count > 0 ? 1.f / float(s.light_count) : 0.f;
}

// MIS weight (power heuristic) of an emitter that a path's continuation hit,
// against next-event estimation from the previous vertex: `light_pdf()` is
// the solid-angle pdf with which that light would have sampled the
// direction. A continuation with a delta lobe (and the camera ray) is the
// only strategy that can find it: weight 1.
template <class LightPdf>
RTSSS_HD float emitter_mis_weight(const SceneView& s, bool prev_delta, float prev_pdf, const LightPdf& light_pdf) {
    return prev_delta ? 1.f : power_heuristic(1.f, prev_pdf, 1.f, light_pdf() * light_select_pdf(s));
}

// The nearest analytic sphere light along the ray before t_max (they are not
// in the BVH), or -1; t_max becomes its distance.
RTSSS_HD inline int nearest_sphere_light(const SceneView& s, Vec3 o, Vec3 d, float& t_max) {
    int sphere = -1;
    for (int i = 0; i < s.light_count; ++i) {
        const Light& L = s.lights[i];
        if (L.type != LightType::sphere) continue;
        const float t = intersect_sphere(L.position, L.radius, o, d, 0.f, t_max);
        if (t > 0.f) { t_max = t; sphere = i; }
    }
    return sphere;
}

// Step 1 of every path: the emitters that the ray (o, d) found, its nearest
// surface being h. Each adds found(Le, w): its radiance and its MIS weight
// against next-event estimation from the previous vertex (prev_*). True
// when the path ends here: an analytic sphere light, the environment past
// the scene (every environment light, each weighted on its own), or an
// emissive triangle (emitters are black: nothing continues from them).
template <class Found>
RTSSS_STEP bool add_emitters(const SceneView& s, Vec3 o, Vec3 d, const Hit& h, bool prev_delta, float prev_pdf,
                           Vec3 prev_p, const Found& found) {
    float t_light = h.valid() ? h.t : 1e30f;
    const int sphere = nearest_sphere_light(s, o, d, t_light);
    if (sphere >= 0) {
        const Light& L = s.lights[sphere];
        found(L.color, emitter_mis_weight(s, prev_delta, prev_pdf, [&] { return sphere_light_pdf(L, prev_p); }));
        return true;
    }
    if (!h.valid()) {
        for (int i = 0; i < s.light_count; ++i) {
            const Light& L = s.lights[i];
            if (L.type != LightType::constant && L.type != LightType::envmap) continue;
            found(eval_environment(L, d), emitter_mis_weight(s, prev_delta, prev_pdf, [&] { return environment_pdf(L, d); }));
        }
        return true;
    }
    const int light_id = s.tri_light[h.tri];
    if (light_id < 0) return false;
    const SurfaceHit sh = make_surface(s, h);
    if (dot(sh.ng, d) < 0.f || s.lights[light_id].two_sided) {
        const Spectrum Le(s.tri_emission[3 * sh.tri], s.tri_emission[3 * sh.tri + 1], s.tri_emission[3 * sh.tri + 2]);
        found(Le, emitter_mis_weight(s, prev_delta, prev_pdf, [&] {
            return mesh_light_pdf(s.lights[light_id], prev_p, sh.p, sh.ng);
        }));
    }
    return true;
}

}  // namespace rtsss::render
