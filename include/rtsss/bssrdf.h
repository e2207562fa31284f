// rtsss/bssrdf.h - evaluating the separable BSSRDF from a probe hit and the
// light arriving there.
// The theory, in our words with the derivations: docs/theory.md §5.
//
//   S(p_o, w_o; p_i, w_i) = W_out(w_o) R(|p_o - p_i|) W_in(w_i) / pi
//
// (the separable form of Jensen et al. 2001 and pbrt). The boundary model sets
// W_in and W_out:
//   diffuse:  W_in = W_out = 1 (diffuse transmission through the surface);
//   fresnel:  W_in(w) = (1 - F(cos, eta)) / T_d(eta), W_out(w) = 1 - F(cos, eta),
//             with T_d from fresnel.h so that W_in / pi integrates to one
//             against cos over the hemisphere (no energy gain at entry);
//             behind a rough interface, 1 - F is the transmittance 1 - E(cos)
//             the renderer tabulates, E the specular layer's directional
//             albedo, and T_d its hemispherical average: what the layer does
//             not reflect goes in (docs/theory.md §5.1).
// Outgoing radiance at p_o is then
//   L_o = W_out(w_o) * sum over probe hits of
//         probe_hit_weight * sum over light samples of Li cos_i W_in(w_i) / (pi pdf_light).
// Each probe hit is lit with ITS OWN light direction and shadow ray.
#pragma once

#include "fresnel.h"

namespace rtsss {

struct SubsurfaceBoundary {
    float eta;     // relative ior of the volume to the outside (1.4 for skin)
    float t_d;     // fresnel_diffuse_transmittance(eta), or the rough table's average
    bool fresnel;  // false: diffuse transmission boundary (weights 1)
    // A rough interface: its transmittance at `nodes` cosines uniform in [0, 1]
    // (linear between them; the caller owns the table); null: smooth Fresnel.
    const float* transmittance = nullptr;
    int nodes = 0;

    RTSSS_HD static SubsurfaceBoundary diffuse() { return {1.f, 1.f, false}; }
    RTSSS_HD static SubsurfaceBoundary dielectric(float eta) {
        return {eta, fresnel_diffuse_transmittance(eta), true};
    }
    // t_d: the table's hemispherical average, 2 int T(mu) mu dmu of the linear
    // interpolation (rough_transmittance_average).
    RTSSS_HD static SubsurfaceBoundary rough_dielectric(float eta, const float* table, int nodes, float t_d) {
        return {eta, t_d, true, table, nodes};
    }
    // The fraction of light crossing at angle acos(cos) to the normal.
    RTSSS_HD float transmit(float cos) const {
        return transmittance ? table_at_cosine(transmittance, nodes, cos)
                             : 1.f - fresnel_dielectric(clampf(fabsf(cos), 0.f, 1.f), eta);
    }
    // Light entering the volume from outside at angle acos(cos_i) to the normal.
    RTSSS_HD float entry_weight(float cos_i) const { return fresnel ? transmit(cos_i) / t_d : 1.f; }
    // Light leaving the volume towards a viewer at angle acos(cos_o).
    RTSSS_HD float exit_weight(float cos_o) const { return fresnel ? transmit(cos_o) : 1.f; }
    // Lobe that carries outside light into the volume, per steradian:
    // entry_weight / pi. Integrates to one against cos over the hemisphere.
    RTSSS_HD float entry_lobe(float cos_i) const { return entry_weight(cos_i) * kInvPi; }
};

// 2 int_0^1 T(mu) mu dmu of a table at `nodes` cosines uniform in [0, 1],
// linear between them (exactly: two-point Gauss per interval), the t_d that
// makes rough_dielectric's entry lobe integrate to one.
RTSSS_FN float rough_transmittance_average(const float* table, int nodes) {
    const float h = 1.f / float(nodes - 1), g = 0.5f / 1.7320508f;  // nodes at 1/2 -+ 1/(2 sqrt 3)
    float sum = 0.f;
    for (int i = 0; i + 1 < nodes; ++i)
        for (int k = 0; k < 2; ++k) {
            const float u = k ? 0.5f + g : 0.5f - g;
            sum += ((1.f - u) * table[i] + u * table[i + 1]) * (float(i) + u) * h;
        }
    return sum * h;  // 2 x (h / 2 per Gauss node) x sum
}

// Contribution of one light sample at a probe hit: hit_weight (R / pdf_A)
// times Li cos_i W_in / pi. `light_over_pdf` is Li / pdf of the light sample
// (shadowed already), `cos_i` the cosine between the hit's shading normal and
// the light direction (<= 0 contributes nothing).
RTSSS_FN Spectrum eval_bssrdf(Spectrum hit_weight, Spectrum light_over_pdf, float cos_i,
                              const SubsurfaceBoundary& boundary) {
    if (cos_i <= 0.f) return Spectrum(0.f);
    return hit_weight * light_over_pdf * (cos_i * boundary.entry_lobe(cos_i));
}

}  // namespace rtsss
