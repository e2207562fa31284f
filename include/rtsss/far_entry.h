// rtsss/far_entry.h - how a thin part's far side takes in light from the
// direction it comes from. The theory, in our words: docs/theory.md §7.2.
//
// The thin-slab correction's kappa_T (thin_slab.h) is what a slab passes on
// of diffuse light arriving at its far face, and the renderer lights each
// far-side point through the boundary's entry lobe, as a near-side one. Behind
// a refracting interface a collimated beam keeps its direction inside, and
// how deep it goes decides how much of it gets through: in diffusion theory
// (Donner and Jensen 2005; both faces extrapolated by z_b) a source at depth z
// below the far face of a thick slab sends to the other face in proportion to
// z + z_b, and a beam at inside cosine mu first scatters at depth mu (reduced
// mean free paths) on average. By reciprocity a far-side point then passes on
// light arriving from outside at cosine cos_out in proportion to
//
//     factor(cos_out) = (mu_in(cos_out) + z_b) / (mean + z_b),
//
// mu_in the refracted cosine (Snell), z_b = (z_b / D) / 3 in reduced mean
// free paths (slab_extrapolation), and `mean` the entry lobe's average inside
// cosine, so that diffuse light gets what it got (the factor averages to one
// over the lobe). At ior 1.4 (z_b 2.16) a beam along the normal gets 4% more
// than diffuse light, one 60 degrees off 3% less; a wide wall of skin 12.5 mm
// thick lit by either was -3.1% and +2.8% against the walk without it.
// Behind the `diffuse` boundary light enters along a cosine lobe whatever its
// direction, so there is no factor (norm 0).
//
// Usage: once per material (host), make_far_entry(boundary, extrapolation);
// per far-side light sample, entry_weight(cos) * far_entry_factor(fe, cos).
#pragma once

#include "bssrdf.h"
#include "config.h"

#include <cmath>

namespace rtsss {

struct FarEntry {
    float eta = 1.f;   // relative ior of the medium (Snell's refraction into it)
    float zb = 0.f;    // the extrapolation length, reduced mean free paths
    float norm = 0.f;  // mean + zb; 0: no factor (the diffuse boundary, or switched off)
};

// The refracted cosine inside of light arriving from outside at cosine cos_out.
RTSSS_FN float far_entry_cosine(float cos_out, float eta) {
    const float s2 = (1.f - cos_out * cos_out) / (eta * eta);
    return sqrtf(fmaxf(1.f - s2, 0.f));
}

// The factor above (1 where there is none).
RTSSS_FN float far_entry_factor(const FarEntry& f, float cos_out) {
    if (!(f.norm > 0.f)) return 1.f;
    return (far_entry_cosine(fminf(fmaxf(cos_out, 0.f), 1.f), f.eta) + f.zb) / f.norm;
}

// Host: the mean refracted cosine inside of light entering through boundary b's
// lobe (entry_weight, which averages to one against 2 cos dcos), by the
// midpoint rule over 512 cosines (entry_weight is piecewise linear in the
// cosine for a rough table; the error is below 1e-5). far_entry.h's and
// near_entry.h's factors both average to one over the lobe through it.
inline float entry_lobe_mean_cosine(const SubsurfaceBoundary& b) {
    const int n = 512;
    double mean = 0.0, lobe = 0.0;
    for (int i = 0; i < n; ++i) {
        const float c = (float(i) + 0.5f) / float(n);
        const double w = double(b.entry_weight(c)) * 2.0 * double(c) / double(n);
        mean += w * double(far_entry_cosine(c, b.eta));
        lobe += w;
    }
    return float(mean / lobe);
}

// Host, once per material: boundary b's lobe and the slab's extrapolation z_b / D.
inline FarEntry make_far_entry(const SubsurfaceBoundary& b, float extrapolation) {
    FarEntry f;
    if (!b.fresnel) return f;  // the diffuse boundary: a cosine lobe whatever the light's direction
    f.eta = b.eta;
    f.zb = extrapolation / 3.f;
    f.norm = entry_lobe_mean_cosine(b) + f.zb;
    return f;
}

}  // namespace rtsss
