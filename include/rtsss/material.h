// rtsss/material.h - the subsurface material as artists set it, and its
// mapping to the volume coefficients every estimator of rtsss uses.
// The theory, in our words with the derivations: docs/theory.md §1-§2.
//
// Parameters (names as in the RTXCR material and most DCC tools):
//   transmission_color  RGB in [0, 1]. The multiple-scattering ("surface")
//                       albedo: the colour a thick, evenly lit object has.
//                       May come from a texture.
//   scattering_color    RGB > 0. Mean free path 1/sigma_t per channel, in scene
//                       units, before `scale`. Larger values let that colour
//                       travel further under the surface.
//   scale               > 0. Multiplies scattering_color: mfp = scale * scattering_color.
//                       (RTXCR multiplies by 0.01 on top, i.e. its scattering
//                       colour is in centimetres for a scene in metres; use
//                       scale = 0.01 * rtxcr_scale to match.)
//   anisotropy          g in (-1, 1) of the Henyey-Greenstein phase function.
//
// Mapping (Kulla and Conty 2017, "Revisiting Physically Based Shading at
// Imageworks", SIGGRAPH course), per channel, with c = transmission_color:
//   s     = 4.09712 + 4.20863 c - sqrt(9.59217 + 41.6808 c + 17.7126 c^2)
//   alpha = (1 - s^2) / (1 - g s^2)     single-scattering albedo sigma_s/sigma_t
//   sigma_t = 1 / mfp,  sigma_s = alpha sigma_t,  sigma_a = sigma_t - sigma_s.
// The same sigma_t is the extinction of Beer-Lambert, of distance sampling and
// of the random walk: mfp is a mean free path everywhere in rtsss, and the
// diffusion profile converts it to its shape parameter with a mean-free-path
// fit (profile.h), never by treating it as a diffuse mean free path.
#pragma once

#include "vecmath.h"

namespace rtsss {

struct SubsurfaceMaterial {
    Spectrum transmission_color = Spectrum(0.85f, 0.55f, 0.45f);
    Spectrum scattering_color = Spectrum(1.0f, 0.4f, 0.2f);
    float scale = 1.f;
    float anisotropy = 0.f;
};

// Volume coefficients of a material, per channel (1 / scene unit).
struct SubsurfaceCoefficients {
    Spectrum sigma_s;         // scattering
    Spectrum sigma_a;         // absorption
    Spectrum sigma_t;         // extinction, sigma_s + sigma_a
    Spectrum albedo;          // single-scattering albedo sigma_s / sigma_t
    Spectrum mfp;             // mean free path 1 / sigma_t
    Spectrum surface_albedo;  // multiple-scattering albedo A of the diffusion profile
    float g;                  // HG anisotropy
};

// ---------------------------------------------------------------- validation
enum class MaterialField : int { none = 0, transmission_color, scattering_color, scale, anisotropy };

// Result of validate(): which field is out of range, in which channel (-1 for
// scalars), with what value. No exceptions: callers turn it into their error.
struct MaterialCheck {
    MaterialField field = MaterialField::none;
    int channel = -1;
    float value = 0.f;

    RTSSS_HD bool ok() const { return field == MaterialField::none; }
    RTSSS_HD const char* field_name() const {
        switch (field) {
            case MaterialField::transmission_color: return "transmission_color";
            case MaterialField::scattering_color: return "scattering_color";
            case MaterialField::scale: return "scale";
            case MaterialField::anisotropy: return "anisotropy";
            default: return "";
        }
    }
    // Human-readable valid range of the offending field.
    RTSSS_HD const char* expected() const {
        switch (field) {
            case MaterialField::transmission_color: return "finite, in [0, 1]";
            case MaterialField::scattering_color: return "finite, > 0";
            case MaterialField::scale: return "finite, > 0";
            case MaterialField::anisotropy: return "finite, in (-1, 1)";
            default: return "";
        }
    }
};

RTSSS_FN MaterialCheck validate(const SubsurfaceMaterial& m) {
    MaterialCheck c;
    for (int i = 0; i < 3; ++i) {
        const float v = m.transmission_color[i];
        if (!(is_finite(v) && v >= 0.f && v <= 1.f)) {
            c.field = MaterialField::transmission_color; c.channel = i; c.value = v;
            return c;
        }
    }
    for (int i = 0; i < 3; ++i) {
        const float v = m.scattering_color[i];
        if (!(is_finite(v) && v > 0.f)) {
            c.field = MaterialField::scattering_color; c.channel = i; c.value = v;
            return c;
        }
    }
    if (!(is_finite(m.scale) && m.scale > 0.f)) {
        c.field = MaterialField::scale; c.value = m.scale;
        return c;
    }
    if (!(is_finite(m.anisotropy) && m.anisotropy > -1.f && m.anisotropy < 1.f)) {
        c.field = MaterialField::anisotropy; c.value = m.anisotropy;
        return c;
    }
    return c;
}

// ---------------------------------------------------------------- albedo maps
// Kulla-Conty albedo inversion: the s of the formula above, in [0, 1].
RTSSS_FN float kulla_conty_s(float c) {
    const float s = 4.09712f + 4.20863f * c - sqrtf(9.59217f + 41.6808f * c + 17.7126f * c * c);
    return clampf(s, 0.f, 1.f);
}

// Single-scattering albedo for multiple-scattering albedo c and anisotropy g.
RTSSS_FN float single_scattering_albedo(float c, float g) {
    const float s2 = sqr(kulla_conty_s(c));
    return clampf((1.f - s2) / (1.f - g * s2), 0.f, 1.f);
}

// Inverse of single_scattering_albedo: the multiple-scattering albedo c whose
// mapping gives single-scattering albedo alpha. From alpha = (1 - s^2)/(1 - g s^2),
// s^2 = (1 - alpha) / (1 - g alpha); then the Kulla-Conty relation, squared, is
// the quadratic k2 c^2 + k1 c + k0 = 0 with a = 4.09712 - s:
//   k2 = 17.7126 - 4.20863^2 = 3.35231e-5 (exact decimal difference),
//   k1 = 41.6808 - 2 * 4.20863 a,  k0 = 9.59217 - a^2,
// whose root near -k0/k1 is taken in the cancellation-free form.
RTSSS_FN float transmission_color_from_albedo(float alpha, float g) {
    alpha = clampf(alpha, 0.f, 1.f);
    const float s = safe_sqrt((1.f - alpha) / (1.f - g * alpha));
    const float a = 4.09712f - s;
    const float k2 = 3.35231e-5f;
    const float k1 = 41.6808f - 2.f * 4.20863f * a;
    const float k0 = 9.59217f - a * a;
    const float c = -2.f * k0 / (k1 + safe_sqrt(k1 * k1 - 4.f * k2 * k0));
    return clampf(c, 0.f, 1.f);
}

// Multiple-scattering albedo predicted from the coefficients by RTXCR's fit to
// isotropic Monte Carlo with diffuse entry and Fresnel at ior 1.4:
//   A = 0.88 (1 - q) / (1 + 1.5535 q),  q = sqrt(sigma_a / sigma_t).
RTSSS_FN float surface_albedo_from_coefficients(float sigma_a, float sigma_t) {
    const float q = safe_sqrt(sigma_a / sigma_t);
    return 0.88f * (1.f - q) / (1.f + 1.5535f * q);
}

// Which multiple-scattering albedo the diffusion profile is given.
enum class ProfileAlbedo : int {
    transmission_color = 0,  // the artist's colour itself (default)
    rtxcr_fit = 1,           // surface_albedo_from_coefficients (RTXCR's choice)
};

// Material -> coefficients. Call validate() first: out-of-range input gives
// clamped but meaningless coefficients, never NaN from this function alone.
RTSSS_FN SubsurfaceCoefficients compute_coefficients(const SubsurfaceMaterial& m,
                                                     ProfileAlbedo which = ProfileAlbedo::transmission_color) {
    SubsurfaceCoefficients k;
    k.g = m.anisotropy;
    for (int i = 0; i < 3; ++i) {
        const float c = clampf(m.transmission_color[i], 0.f, 1.f);
        const float mfp = fmaxf(m.scale * m.scattering_color[i], 1e-30f);
        const float alpha = single_scattering_albedo(c, m.anisotropy);
        const float st = 1.f / mfp;
        k.mfp[i] = mfp;
        k.sigma_t[i] = st;
        k.albedo[i] = alpha;
        k.sigma_s[i] = alpha * st;
        k.sigma_a[i] = (1.f - alpha) * st;
        k.surface_albedo[i] = which == ProfileAlbedo::rtxcr_fit
                                  ? surface_albedo_from_coefficients(k.sigma_a[i], st)
                                  : c;
    }
    return k;
}

}  // namespace rtsss
