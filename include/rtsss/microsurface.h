// rtsss/microsurface.h - the GGX dielectric microsurface followed bounce by
// bounce: the reference for the light that the single-scattering interface
// (microfacet.h) drops, and for how that light divides between reflection
// and transmission.
//
// The microsurface is Smith's: uncorrelated heights, here uniform on
// [-1, 1] (the results do not depend on the height distribution), and GGX
// slopes. A ray meets it at a height drawn from Smith's masking, scatters
// off a visible microfacet (reflected with the Fresnel probability, else
// refracted to the other side, where the same statistics hold upside down)
// and goes on until it escapes. Its first bounce is the microfacet BSDF
// with height-correlated masking-shadowing (reflection: 1 / (1 + L_o + L_i);
// transmission: the Beta function B(1 + L_o, 1 + L_i)); the later bounces
// are what that BSDF leaves out.
//
// References: Heitz, Hanika, d'Eon and Dachsbacher 2016 "Multiple-scattering
// microfacet BSDFs with the Smith model" (the random walk, its height
// sampling and the dielectric's two sides); Heitz 2014 "Understanding the
// masking-shadowing function" (height-correlated G2 for transmission);
// Dupuy and Benyoub 2023 "Sound and complete visible-normal sampling with
// spherical caps" (visible normals from any direction, the horizon's far
// side included); Kulla and Conty 2017 "Revisiting physically based shading
// at Imageworks" (a tabulated split of the multiply scattered energy).
// docs/theory.md §8 says how the random walk's rough interface uses it.
#pragma once

#include "microfacet.h"
#include "rng.h"

namespace rtsss {

// Smith's Lambda extended to directions below the horizon (w.z < 0), where
// it is -1 - Lambda(-w): the projected area of the microsurface seen along
// w is (1 + Lambda(w)) w.z on either side.
RTSSS_FN float ggx_lambda_signed(const GGX& m, Vec3 w) {
    return w.z >= 0.f ? m.lambda(w) : -1.f - m.lambda(w);
}

// A normal of the microsurface visible from w, whichever side of the
// horizon w is on, of density max(0, w.wm) D(wm) / ((1 + Lambda(w)) w.z):
// the visible part of the unit hemisphere in GGX's stretched space is a
// spherical cap about the stretched w, which is sampled uniformly.
RTSSS_FN Vec3 sample_ggx_visible_normal_any(const GGX& m, Vec3 w, float u1, float u2) {
    const Vec3 ws = normalize(Vec3(m.alpha_x * w.x, m.alpha_y * w.y, w.z));
    const float phi = kTwoPi * u1;
    const float z = (1.f - u2) * (1.f + ws.z) - ws.z;
    const float s = safe_sqrt(1.f - z * z);
    const Vec3 h = Vec3(s * cosf(phi), s * sinf(phi), z) + ws;
    return normalize(Vec3(m.alpha_x * h.x, m.alpha_y * h.y, fmaxf(h.z, 1e-7f)));
}

constexpr float kMicrosurfaceEscaped = 3.0e38f;  // the height of a ray that leaves the microsurface

// The height at which a ray travelling along w from height h next meets the
// microsurface, or kMicrosurfaceEscaped. The heights' CDF is
// C1(h) = (h + 1) / 2 on [-1, 1]; a ray going up escapes with probability
// C1(h)^Lambda(w), one going down meets it with certainty.
RTSSS_FN float microsurface_next_height(const GGX& m, Vec3 w, float h, float u) {
    const float c = clampf(0.5f * (h + 1.f), 0.f, 1.f);
    if (w.z > 0.9999f) return kMicrosurfaceEscaped;
    if (w.z < -0.9999f) return clampf(2.f * u * c - 1.f, -1.f, 1.f);
    if (fabsf(w.z) < 1e-4f) return h;
    const float lambda = ggx_lambda_signed(m, w);
    if (w.z > 0.f && u >= 1.f - powf(c, lambda)) return kMicrosurfaceEscaped;
    return clampf(2.f * c / powf(1.f - u, 1.f / lambda) - 1.f, -1.f, 1.f);
}

struct MicrosurfaceExit {
    Vec3 w;                    // the direction the light leaves along, in the frame of wo
    int order = 0;             // the number of bounces; 0 when the walk was cut off at max_order
    bool transmitted = false;  // whether it left on the far side (w.z < 0)
};

// One random walk of light arriving from wo (wo.z > 0, pointing away from the
// surface) on the side of relative index eta = n_far / n_near.
template <class Rng>
RTSSS_FN MicrosurfaceExit microsurface_dielectric_walk(const GGX& m, float eta, Vec3 wo, Rng& rng,
                                                       int max_order = 256) {
    MicrosurfaceExit out;
    Vec3 w = -wo;     // the direction of travel, in the frame of the side the light is on
    float h = 2.f;    // above the highest microfacet
    float e = eta;    // n_other / n_this for the side the light is on
    bool far = false; // on the far side: that side's frame is the near one upside down
    for (int order = 0; order <= max_order; ++order) {
        h = microsurface_next_height(m, w, h, rng.next_float());
        if (h == kMicrosurfaceEscaped) {
            out.w = far ? -w : w;
            out.order = order;
            out.transmitted = far;
            return out;
        }
        if (order == max_order) break;
        const Vec3 wi = -w;  // towards where the light came from
        const float u1 = rng.next_float();
        const float u2 = rng.next_float();
        const Vec3 wm = sample_ggx_visible_normal_any(m, wi, u1, u2);
        const float F = fresnel_dielectric(dot(wi, wm), e);
        Vec3 wt;
        if (rng.next_float() < F || !refract(wi, wm, e, wt)) {
            w = reflect(wi, wm);
        } else {  // to the other side, whose frame is this one turned over
            w = -normalize(wt);
            h = -h;
            e = 1.f / e;
            far = !far;
        }
    }
    out.w = Vec3(0.f, 0.f, 1.f);
    out.order = 0;
    return out;
}

// How the light arriving at cosine cos_o divides, by n walks from stream
// `seed`: R1 the fraction reflected at the first bounce, R2 the fraction
// reflected after two or more, T1 and T2 likewise for transmission, and
// lost the fraction cut off at max_order (R1 + R2 + T1 + T2 + lost = 1).
struct MicrosurfaceSplit {
    float R1 = 0.f, R2 = 0.f, T1 = 0.f, T2 = 0.f, lost = 0.f;
};

RTSSS_FN MicrosurfaceSplit microsurface_dielectric_split(const GGX& m, float eta, float cos_o, int n,
                                                         uint64_t seed, int max_order = 256) {
    const float c = clampf(cos_o, 1e-3f, 1.f);
    const Vec3 wo(safe_sqrt(1.f - c * c), 0.f, c);
    Pcg32 rng(seed, 0x6d73706c6974ull);  // "mssplit"
    float count[5] = {0.f, 0.f, 0.f, 0.f, 0.f};
    for (int i = 0; i < n; ++i) {
        const MicrosurfaceExit x = microsurface_dielectric_walk(m, eta, wo, rng, max_order);
        count[x.order == 0 ? 4 : (x.transmitted ? 2 : 0) + (x.order > 1 ? 1 : 0)] += 1.f;
    }
    MicrosurfaceSplit s;
    const float inv = 1.f / float(n > 0 ? n : 1);
    s.R1 = count[0] * inv;
    s.R2 = count[1] * inv;
    s.T1 = count[2] * inv;
    s.T2 = count[3] * inv;
    s.lost = count[4] * inv;
    return s;
}

// Factors for the single-scattering lobes of the GGX dielectric
// (microfacet.h) that give each the energy the whole microsurface sends its
// way, for light arriving at cosine cos_o: reflection R = R_ss + R2 and
// transmission T = 1 - R, with R_ss and T_ss the lobes' own albedos
// (ggx_dielectric_albedo_split, by quad_n x quad_n quadrature), R2 the
// light the microsurface reflects after two or more bounces (`walks` walks
// from stream `seed`; the first bounce is R_ss exactly, so only the smaller,
// multiply scattered part is estimated) and the interface lossless. This
// is a split of the dropped energy in the manner of Kulla and Conty 2017,
// tabulated from the microsurface itself; scaling both lobes by 1 / (R_ss +
// T_ss) instead gives the dropped light to transmission in the proportion
// of single scattering, which a rough interface does not. Each factor is at
// most 20 (a lobe of almost no energy is left as it is).
struct RoughInterfaceScales {
    float reflect = 1.f, transmit = 1.f;
};

RTSSS_FN RoughInterfaceScales rough_interface_scales(const GGX& m, float eta, float cos_o, int walks, uint64_t seed,
                                                     int quad_n = 128) {
    RoughInterfaceScales k;
    float R_ss, T_ss;
    ggx_dielectric_albedo_split(m, eta, cos_o, quad_n, R_ss, T_ss);
    if (eta == 1.f) return k;
    const MicrosurfaceSplit s = microsurface_dielectric_split(m, eta, cos_o, walks, seed);
    const float R = fminf(R_ss + s.R2, 1.f);
    if (R_ss > 1e-6f) k.reflect = fminf(R / R_ss, 20.f);
    if (T_ss > 1e-6f) k.transmit = fminf((1.f - R) / T_ss, 20.f);
    return k;
}

// Reciprocal factors for the two sides' lobes, at N cosines uniform in [0, 1]
// (linear in between, mu at the first node taken as 0.02): a lobe between
// directions of cosines mu and nu is multiplied by a(mu) b(nu), the same
// whichever way light crosses, so the interface stays reciprocal (one
// direction's factor, as in rough_interface_scales, is not: under a
// directional light at roughness 0.8 a slab was 6-10% off exact either way).
// a and b are solved by matrix scaling (Sinkhorn's iteration) of the lobes'
// albedo kernels K(mu_k, node j) (n x n quadrature over visible normals, the
// outgoing cosine spread over its two nodes as the lookup interpolates) so
// that from every node the lobe carries the microsurface's energy: R_ss + R2
// in reflection, the rest in transmission (walks per node from stream seed +
// node). reflect_in: the inside reflection's factor, d(mu) d(mu') for a pair;
// transmit_out / transmit_in: the transmission's outside and inside factors.
// The outside reflection keeps a per-direction factor, that of
// rough_interface_scales, in reflect_out_direct (the specular layer's
// evaluation sees one direction only, so no pair is solved for it).
template <int N>
struct RoughPairFactors {
    float reflect_out_direct[N], transmit_out[N], reflect_in[N], transmit_in[N];
};

template <int N>
RTSSS_FN void rough_interface_pair_row(const GGX& m, float eta, float mu, int walks, uint64_t seed, int quad_n,
                                       float* Kr, float* Kt, float& R_true) {
    for (int j = 0; j < N; ++j) Kr[j] = Kt[j] = 0.f;
    auto spread = [&](float* K, float cos_i, float w) {  // as table_at_cosine reads it back
        int i;
        const float t = cosine_node(cos_i, N, i);
        K[i] += (1.f - t) * w;
        K[i + 1] += t * w;
    };
    const float inv = 1.f / float(quad_n * quad_n);
    float R_ss = 0.f;
    ggx_dielectric_quadrature(
        m, eta, mu, quad_n,
        [&](Vec3 wi, float w) {
            spread(Kr, wi.z, w * inv);
            R_ss += w * inv;
        },
        [&](Vec3 wi, float w) { spread(Kt, wi.z, w * inv); });
    const MicrosurfaceSplit s = microsurface_dielectric_split(m, eta, mu, walks, seed);
    R_true = fminf(R_ss + s.R2, 1.f);
}

// Sinkhorn's iteration for the factors, given each node's kernel rows and
// targets (R_true per side; T = 1 - R). Kr[s][k][j], Kt[s][k][j]: side s (0
// outside, 1 inside), from node k, to node j.
template <int N>
RTSSS_FN void rough_interface_pair_solve(const float (&Kr)[2][N][N], const float (&Kt)[2][N][N],
                                         const float (&R_true)[2][N], RoughPairFactors<N>& f, int iters = 400) {
    float d[N], a[N], b[N];  // the inside reflection's, the transmission's outside and inside factors
    for (int k = 0; k < N; ++k) d[k] = a[k] = b[k] = 1.f;
    auto clamp_f = [](float v) { return clampf(v, 0.05f, 20.f); };
    for (int it = 0; it < iters; ++it) {
        for (int k = 0; k < N; ++k) {
            float sum = 0.f;
            for (int j = 0; j < N; ++j) sum += Kr[1][k][j] * d[j];
            if (sum > 1e-8f) d[k] = clamp_f(sqrtf(d[k] * R_true[1][k] / sum));
        }
        for (int k = 0; k < N; ++k) {
            float sum = 0.f;
            for (int j = 0; j < N; ++j) sum += Kt[0][k][j] * b[j];
            if (sum > 1e-8f) a[k] = clamp_f(sqrtf(a[k] * (1.f - R_true[0][k]) / sum));
        }
        for (int k = 0; k < N; ++k) {
            float sum = 0.f;
            for (int j = 0; j < N; ++j) sum += Kt[1][k][j] * a[j];
            if (sum > 1e-8f) b[k] = clamp_f(sqrtf(b[k] * (1.f - R_true[1][k]) / sum));
        }
        // a -> c a, b -> b / c leaves every pair a(mu) b(nu) unchanged. The two transmission constraints are
        // consistent only up to the kernels' noise, so without this the iteration drifts along that scale
        // (to the clamps, 0.05 and 20, in a few thousand rounds); with it, it converges.
        float la = 0.f, lb = 0.f;
        for (int k = 0; k < N; ++k) la += logf(a[k]), lb += logf(b[k]);
        const float c = expf((lb - la) / float(2 * N));
        for (int k = 0; k < N; ++k) a[k] *= c, b[k] /= c;
    }
    for (int k = 0; k < N; ++k) {
        float rs = 0.f;
        for (int j = 0; j < N; ++j) rs += Kr[0][k][j];
        f.reflect_out_direct[k] = rs > 1e-6f ? clamp_f(R_true[0][k] / rs) : 1.f;
        f.reflect_in[k] = d[k];
        f.transmit_out[k] = a[k];
        f.transmit_in[k] = b[k];
    }
}

}  // namespace rtsss
