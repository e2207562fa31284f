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
//             against cos over the hemisphere (no energy gain at entry).
// Outgoing radiance at p_o is then
//   L_o = W_out(w_o) * sum over probe hits of
//         probe_hit_weight * sum over light samples of Li cos_i W_in(w_i) / (pi pdf_light).
// Each probe hit is lit with ITS OWN light direction and shadow ray.
#pragma once

#include "fresnel.h"

namespace rtsss {

struct SubsurfaceBoundary {
    float eta;     // relative ior of the volume to the outside (1.4 for skin)
    float t_d;     // fresnel_diffuse_transmittance(eta)
    bool fresnel;  // false: diffuse transmission boundary (weights 1)

    RTSSS_HD static SubsurfaceBoundary diffuse() { return {1.f, 1.f, false}; }
    RTSSS_HD static SubsurfaceBoundary dielectric(float eta) {
        return {eta, fresnel_diffuse_transmittance(eta), true};
    }
    // Light entering the volume from outside at angle acos(cos_i) to the normal.
    RTSSS_HD float entry_weight(float cos_i) const {
        return fresnel ? (1.f - fresnel_dielectric(fabsf(cos_i), eta)) / t_d : 1.f;
    }
    // Light leaving the volume towards a viewer at angle acos(cos_o).
    RTSSS_HD float exit_weight(float cos_o) const {
        return fresnel ? 1.f - fresnel_dielectric(fabsf(cos_o), eta) : 1.f;
    }
    // Lobe that carries outside light into the volume, per steradian:
    // entry_weight / pi. Integrates to one against cos over the hemisphere.
    RTSSS_HD float entry_lobe(float cos_i) const { return entry_weight(cos_i) * kInvPi; }
};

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
