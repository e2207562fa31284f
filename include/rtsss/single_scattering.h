// rtsss/single_scattering.h - single scattering along the refraction ray.
// The theory, in our words with the derivations: docs/theory.md §7.
//
// Along the refraction ray (direction dir, length L to the far side) a
// distance t is importance-sampled from the extinction, the light scatters
// there by the HG phase function into dir_s, the engine traces dir_s to the
// boundary (distance h, exit point p_e, outward normal n_e) and lights p_e:
//
//   L = entry * sigma_s exp(-sigma_t (t + h)) / pdf(t) * p(dir, dir_s) / pdf(dir_s)
//       * sum_lights Li cos_e lobe(cos_e) / pdf_light
//
// With HG sampling p / pdf = 1. The shadow rays start at p_e, the scattering
// ray's own boundary hit. Distances are sampled (sample_distance, or the
// two-sided variant below that rtsss uses) per channel from exponentials
// of rate sigma_t[c] truncated to [0, L], the channel picked with probability
// proportional to `channel_weights` (typically the path throughput), and the
// pdf is the mixture over channels (one-sample MIS), so no channel whose
// extinction differs from the picked one has unbounded variance.
#pragma once

#include "bssrdf.h"
#include "phase.h"
#include "sampling.h"

namespace rtsss {

struct DistanceSample {
    float t;      // distance along the ray, in [0, L]
    float pdf;    // mixture density per unit length
    int channel;  // channel that generated t
};

// Density of sample_distance at t (mixture over channels).
RTSSS_FN float pdf_distance(Spectrum sigma_t, float L, Spectrum channel_weights, float t) {
    const Spectrum P = discrete3_probabilities(channel_weights);
    float pdf = 0.f;
    for (int c = 0; c < 3; ++c)
        if (P[c] > 0.f) pdf += P[c] * pdf_truncated_exponential(t, sigma_t[c], L);
    return pdf;
}

// L may be +inf (untruncated free flight).
RTSSS_FN DistanceSample sample_distance(Spectrum sigma_t, float L, Spectrum channel_weights, float u_channel,
                                        float u) {
    DistanceSample s;
    float prob;
    s.channel = sample_discrete3(channel_weights, u_channel, prob);
    s.t = sample_truncated_exponential(u, sigma_t[s.channel], L);
    s.pdf = pdf_distance(sigma_t, L, channel_weights, s.t);
    return s;
}

// Two-sided distance sampling on a segment of finite length L: with
// probability 1/2 from the extinction seen from the start (light entering
// where the ray enters, as in front-lit parts), otherwise from the end
// (t = L - x: light arriving through the far side, as in back-lit thin
// parts, where the integrand is nearly flat in t and one-sided sampling
// wastes most samples near the entry). The pdf is the mixture of the two
// (one-sample MIS), each itself the channel mixture of pdf_distance.
// L must be finite here (an infinite one gives t = inf and a NaN pdf): where the far side may be missing,
// sample_distance_segment below picks the sampler.
RTSSS_FN float pdf_distance_two_sided(Spectrum sigma_t, float L, Spectrum channel_weights, float t) {
    return 0.5f * (pdf_distance(sigma_t, L, channel_weights, t) + pdf_distance(sigma_t, L, channel_weights, L - t));
}

RTSSS_FN DistanceSample sample_distance_two_sided(Spectrum sigma_t, float L, Spectrum channel_weights,
                                                  float u_channel, float u_side, float u) {
    DistanceSample s = sample_distance(sigma_t, L, channel_weights, u_channel, u);
    if (u_side >= 0.5f) s.t = fmaxf(L - s.t, 0.f);
    s.pdf = pdf_distance_two_sided(sigma_t, L, channel_weights, s.t);
    return s;
}

// A distance along a refraction ray whose far side may be missing: two-sided on the segment [0, L] when L is
// finite, one-sided along the ray when it is not (no second boundary found, as docs/library.md 5.c leaves
// thickness INFINITY), so never t = inf. (The two-sided functions themselves stay free of the test, which the
// renderer's kernels, always knowing L, never need.)
RTSSS_FN DistanceSample sample_distance_segment(Spectrum sigma_t, float L, Spectrum channel_weights,
                                                float u_channel, float u_side, float u) {
    return is_finite(L) ? sample_distance_two_sided(sigma_t, L, channel_weights, u_channel, u_side, u)
                        : sample_distance(sigma_t, L, channel_weights, u_channel, u);
}
RTSSS_FN float pdf_distance_segment(Spectrum sigma_t, float L, Spectrum channel_weights, float t) {
    return is_finite(L) ? pdf_distance_two_sided(sigma_t, L, channel_weights, t)
                        : pdf_distance(sigma_t, L, channel_weights, t);
}

// Path weight of one single-scattering sample, before the light at p_e:
// sigma_s exp(-sigma_t (t + h)) / pdf_t * phase_over_pdf.
RTSSS_FN Spectrum single_scattering_weight(Spectrum sigma_s, Spectrum sigma_t, float t, float h, float pdf_t,
                                           float phase_over_pdf = 1.f) {
    if (!(pdf_t > 0.f)) return Spectrum(0.f);
    return sigma_s * exp(-sigma_t * (t + h)) * (phase_over_pdf / pdf_t);
}

// Russian roulette on a sample whose weight falls with the distance h still to travel, w_c(h) = w0_c
// exp(-sigma_t[c] h) per channel (a single-scattering sample's before its ray to the boundary, w0 its weight at
// h = 0; docs/theory.md §7.5). With u uniform in [0, 1) and threshold tau, the sample lives iff max_c w_c(h) >= u
// tau, i.e. iff h <= roulette_reach(w0, sigma_t, u * tau): the ray need not be traced past that reach (nor at
// all when it is negative), and a sample that lives is divided by its probability, min(1, max_c w_c(h) / tau),
// roulette_boost below. Unbiased for every tau >= 0 and every u (the samples of weight above tau always live).
RTSSS_FN float roulette_reach(Spectrum w0, Spectrum sigma_t, float cut) {
    float reach = -1.f;
    for (int c = 0; c < 3; ++c) {
        if (!(w0[c] >= cut) || !(w0[c] > 0.f)) continue;  // this channel is below the cut already at h = 0
        if (!(sigma_t[c] > 0.f)) return INFINITY;         // (no extinction: its weight never falls)
        reach = fmaxf(reach, logf(w0[c] / cut) / sigma_t[c]);
    }
    return reach;
}

// The factor 1 / min(1, w / tau) by which a sample of largest channel w that lived through the roulette is
// weighted (1 for tau 0, the roulette off).
RTSSS_FN float roulette_boost(float w, float tau) { return w < tau && w > 0.f ? tau / w : 1.f; }

// Full contribution of one single-scattering sample and one light sample at
// the exit point p_e: `entry` from the RefractionSample, `light_over_pdf` Li /
// pdf_light (shadowed from p_e), `cos_e` between n_e and the light direction.
RTSSS_FN Spectrum eval_single_scattering(Spectrum entry, Spectrum path_weight, Spectrum light_over_pdf, float cos_e,
                                         const SubsurfaceBoundary& boundary) {
    if (cos_e <= 0.f) return Spectrum(0.f);
    return entry * path_weight * light_over_pdf * (cos_e * boundary.entry_lobe(cos_e));
}

}  // namespace rtsss
