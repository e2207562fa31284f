// rtsss/thin_slab.h - the diffusion profile on parts of finite thickness.
// The theory, in our words with the measurements: docs/theory.md §7.2.
//
// The Christensen-Burley profile is fitted to a half-space. Where the object
// is a slab of optical thickness tau (an ear, a nostril, a leaf, a shell),
// light that scattered at least twice splits: less of it comes back up than
// the half-space returns, and the rest leaves through the far side. With
// R_ms and T_ms the reflectance and transmittance of scattering orders >= 2
// of a flat slab under diffuse light through the material's own interface,
//
//   kappa_R(tau) = R_ms(tau) / R_ms(inf)   scales the profile's near-side hits,
//   kappa_T(tau) = T_ms(tau) / R_ms(inf)   weights its far-side hits.
//
// Orders 0 and 1 are not in these: the transmission ray (Beer-Lambert) and
// the single-scattering estimator carry them, so nothing is counted twice.
// The numbers come from a one-dimensional Monte Carlo tallied by order
// (bench/thin_slab_table.py, thin_slab_data.h), whose sums over orders agree
// with adding-doubling; the renderer measures tau along the inward normal.
//
// Usage: once per material (host), make_thin_slab_table(ior, g) fixes the
// interface and the phase function; per shading point, thin_slab_kappa(t,
// alpha, g, tau) per channel (host and device).
#pragma once

#include "slab_spread.h"
#include "thin_slab_data.h"
#include "vecmath.h"

namespace rtsss {

// kappa over (y, entry, w) for one material's ior and g:
// kappa[y][entry][w][R or T], with its albedo nodes (a copy of kThinY, so that
// device code reads only the struct), its ior's critical cosine mu_c and
// extrapolation z_b / D (slab_spread.h, for where the far side's light goes).
// Entry 0 is diffuse light (the seed's cosine-lobe entry), 1..3 a collimated
// beam inside at the cosines mu_c + (1 - mu_c) s, s = kThinEntry = 1, 0.55,
// 0.1 (the refracted view of a dielectric interface, by reciprocity, which
// never goes beyond mu_c).
struct ThinSlabTable {
    float y[kThinYs];
    float mu_c;
    float extrapolation;
    float kappa[kThinYs][kThinMus][kThinVs][2];
};

struct ThinSlabKappa {
    float R = 1.f;  // near side: the half-space's profile times R
    float T = 0.f;  // far side: the profile's mass times T
};

// Host: bilinear in ior and g between the table's nodes (clamped: ior 1-2.5,
// g -0.5..0.9; docs/theory.md §7.2 gives the error this leaves).
inline ThinSlabTable make_thin_slab_table(float ior, float g) {
    float ti, tg;
    const int i = node_bracket(kThinIor, kThinIors, ior, ti);
    const int j = node_bracket(kThinG, kThinGs, g, tg);
    ThinSlabTable t;
    const int row = kThinYs * kThinMus * kThinVs * 2;
    auto at = [&](int ii, int jj) { return kThinKappa + (ii * kThinGs + jj) * row; };
    const float* c00 = at(i, j);
    const float* c01 = at(i, j + 1);
    const float* c10 = at(i + 1, j);
    const float* c11 = at(i + 1, j + 1);
    for (int k = 0; k < kThinYs; ++k) t.y[k] = kThinY[k];
    t.mu_c = ior > 1.f ? sqrtf(1.f - 1.f / (ior * ior)) : 0.f;
    t.extrapolation = slab_extrapolation(ior);
    float* out = &t.kappa[0][0][0][0];
    for (int k = 0; k < row; ++k)
        out[k] = (1.f - ti) * ((1.f - tg) * c00[k] + tg * c01[k]) + ti * ((1.f - tg) * c10[k] + tg * c11[k]);
    return t;
}

// kappa_R and kappa_T of one channel: single-scattering albedo alpha,
// anisotropy g, optical thickness tau (sigma_t times the thickness; infinite,
// or negative, for no far side found), and the entry: mu <= 0 diffuse light,
// else a beam inside at cosine mu to the normal (the refracted view; clamped
// to [mu_c + 0.1 (1 - mu_c), 1]).
RTSSS_FN ThinSlabKappa thin_slab_kappa(const ThinSlabTable& t, float alpha, float g, float tau, float mu = 0.f) {
    ThinSlabKappa k;
    if (!(tau >= 0.f) || !(tau < 3.0e38f)) return k;  // no far side: the half-space
    const float one_minus_ga = fmaxf(1.f - g * alpha, 1e-6f);
    const float y = sqrtf(fmaxf(1.f - alpha, 0.f) / one_minus_ga);
    float ty;
    const int iy = node_bracket(t.y, kThinYs, y, ty);
    // The entry slots: diffuse (0), or the two collimated nodes around
    // s = (mu - mu_c) / (1 - mu_c) (kThinEntry[1..] = 1, 0.55, 0.1: a step of 0.45).
    int iu = 0;
    float tu = 0.f;
    const float span = 1.f - t.mu_c;
    const float s_entry = fminf(fmaxf((mu - t.mu_c) / fmaxf(span, 1e-6f), 0.1f), 1.f);
    const float mu_e = t.mu_c + span * s_entry;  // mu, clamped to the nodes
    if (mu > 0.f) {
        const float x = (1.f - s_entry) / 0.45f;
        const int j = x >= float(kThinMus - 3) ? kThinMus - 3 : int(x);
        iu = 1 + j;
        tu = fminf(x - float(j), 1.f);
    }
    // At each of the two albedo nodes, w = sqrt(tau' / (tau' + l)) with that
    // node's diffusion length l = 1 + 1 / (sqrt(3) y), as the table was made;
    // linear in w between thickness nodes. Between two entry nodes the beam's
    // slant depth tau / mu is what matters most at thin slabs, so each node is
    // read at the thickness that gives the same slant depth, tau mu_node / mu,
    // then the two are blended linearly in mu; then linear in y.
    float out[2] = {0.f, 0.f};
    for (int n = 0; n < 2; ++n) {
        const float ell = 1.f + 0.57735027f / t.y[iy + n];
        const float wn = n == 0 ? 1.f - ty : ty;
        for (int s = 0; s < (iu == 0 ? 1 : 2); ++s) {
            const int u = iu + s;
            const float mu_node = t.mu_c + span * (1.f - 0.45f * float(u - 1));  // kThinEntry[u]
            // tp is capped: a finite tau near FLT_MAX (an engine's "no hit" distance times sigma_t) made it
            // inf, v = sqrt(inf / inf) NaN and int(NaN) an index far out of the table. 1e30 is the half-space.
            const float tp = fminf(one_minus_ga * tau * (iu == 0 ? 1.f : mu_node / mu_e), 1e30f);
            const float v = sqrtf(tp / (tp + ell)) * float(kThinVs - 1);
            const int iv = !(v < float(kThinVs - 1)) ? kThinVs - 2 : int(v);
            const float tv = fminf(v - float(iv), 1.f);
            const float wu = iu == 0 ? 1.f : (s == 0 ? 1.f - tu : tu);
            out[0] += wn * wu * ((1.f - tv) * t.kappa[iy + n][u][iv][0] + tv * t.kappa[iy + n][u][iv + 1][0]);
            // kappa_T falls off exponentially with thickness past its peak: where it
            // falls between two positive nodes it is interpolated geometrically
            // (linear in its log), which a line between them overestimates (by up
            // to 0.04 of the half-space's return at 5-20 mfp of a low-albedo
            // medium); where it rises, linearly.
            const float ka = t.kappa[iy + n][u][iv][1], kb = t.kappa[iy + n][u][iv + 1][1];
            float kt = ka > kb && kb > 1e-6f ? ka * expf(tv * logf(kb / ka)) : (1.f - tv) * ka + tv * kb;
            if (iv == kThinVs - 2) {
                // Beyond the last thickness node (the next is the half-space's 0)
                // the decay is the diffusion attenuation, sqrt(3) y per reduced
                // mean free path.
                const float w_last = float(kThinVs - 2) / float(kThinVs - 1);
                const float tp_last = ell * w_last * w_last / (1.f - w_last * w_last);
                kt = t.kappa[iy + n][u][iv][1] * expf(-1.7320508f * t.y[iy + n] * fmaxf(tp - tp_last, 0.f));
            }
            out[1] += wn * wu * kt;
        }
    }
    // Without an interface (ior 1, mu_c 0) a slab reflects at most what the half-space does (medium added
    // below only adds light), so kappa_R <= 1; the table's Monte Carlo noise read up to 1.07 there (+0.16 %
    // blue on a 1 m slab). Behind an interface it may exceed 1, and does: the back face reflects light in
    // (kappa_R reaches 2 at ior 1.4, g 0.8, a few mfp), so it is left as the table has it.
    k.R = fmaxf(out[0], 0.f);
    if (t.mu_c == 0.f) k.R = fminf(k.R, 1.f);
    k.T = fmaxf(out[1], 0.f);
    return k;
}

}  // namespace rtsss
