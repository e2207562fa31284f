// rtsss/near_entry.h - how much of a beam's light a thick medium returns, by
// the direction the beam enters or leaves through a refracting interface.
// The theory, in our words: docs/theory.md §5.5.
//
// The profile's BSSRDF is separable: the interface's transmittance where light
// enters, the profile, the transmittance where it leaves, normalised so that
// diffuse light gets the total albedo (transmission_color's meaning, §2). But a
// beam keeps its direction inside, and the deeper it first scatters the less of
// its light finds the way back. In diffusion theory a source at depth z returns
// in proportion to exp(-sigma_tr z) (with its image in the extrapolated
// boundary), and a beam at inside cosine mu has its first collisions spread as
// exp(-z / mu) over depth (reduced mean free paths), so it returns in
// proportion to
//
//     h(mu) = 1 / (1 + s mu),   s = sigma_tr / sigma_t' = sqrt(3 (1 - alpha')),
//
// alpha' the reduced albedo, per channel. By reciprocity the direction light
// leaves by weighs the same. rtsss weights each near-side profile hit's light,
// and the view's exit, by
//
//     factor(cos_out) = (1 + s mean) / (1 + s mu_in(cos_out)),
//
// mu_in the refracted cosine (Snell) and `mean` the entry lobe's average inside
// cosine: diffuse light gets what it got (h is nearly linear over the lobe's
// cosines, 0.70-1 at ior 1.4, so its mean is h(mean) to 3e-4), and a slab's
// colour under uniform white light keeps its meaning. Against adding-doubling
// (a half-space behind a smooth interface of ior 1.4, g 0), the reflectance at
// normal incidence over the diffuse one, each without the interface's own
// reflection and over what the interface lets in, is 0.950 / 0.966 / 0.982 /
// 0.994 at albedo 0.8 / 0.95 / 0.99 / 0.999, the factor at normal incidence
// 0.940 / 0.962 / 0.980 / 0.993; the separable BSSRDF says 1. Behind the
// `diffuse` boundary light enters along a cosine lobe whatever its direction,
// so there is no factor (mean 0).
//
// Usage: once per material (host), make_near_entry(boundary, albedo, g); per
// near-side light sample, per continuation and for the view,
// near_entry_factor(ne, cos).
#pragma once

#include "bssrdf.h"
#include "config.h"
#include "far_entry.h"
#include "vecmath.h"

#include <cmath>

namespace rtsss {

struct NearEntry {
    Spectrum s = Spectrum(0.f);  // sigma_tr / sigma_t' per channel
    float eta = 1.f;             // relative ior of the medium (Snell's refraction into it)
    float mean = 0.f;            // the entry lobe's mean inside cosine; 0: no factor
};

// The factor above per channel (1 where there is none).
RTSSS_FN Spectrum near_entry_factor(const NearEntry& n, float cos_out) {
    if (!(n.mean > 0.f)) return Spectrum(1.f);
    const float mu = far_entry_cosine(fminf(fmaxf(cos_out, 0.f), 1.f), n.eta);
    Spectrum f;
    for (int c = 0; c < 3; ++c) f[c] = (1.f + n.s[c] * n.mean) / (1.f + n.s[c] * mu);
    return f;
}

// Host, once per material: boundary b's lobe (its mean inside cosine,
// entry_lobe_mean_cosine, far_entry.h), and the medium's single-scattering
// albedo and anisotropy.
inline NearEntry make_near_entry(const SubsurfaceBoundary& b, Spectrum albedo, float g) {
    NearEntry n;
    if (!b.fresnel) return n;  // the diffuse boundary: a cosine lobe whatever the light's direction
    n.eta = b.eta;
    for (int c = 0; c < 3; ++c) {
        const float a = fminf(fmaxf(albedo[c], 0.f), 1.f);
        const float reduced = a * (1.f - g) / fmaxf(1.f - a * g, 1e-6f);
        n.s[c] = sqrtf(fmaxf(3.f * (1.f - reduced), 0.f));
    }
    n.mean = entry_lobe_mean_cosine(b);
    return n;
}

}  // namespace rtsss
