// rtsss/slab_spread.h - where a slab lets out the light it carries through:
// the radial spread, over the far face, of the multiply scattered light that a
// slab of thickness L transmits from one point of its near face.
// The theory, in our words with the measurements: docs/theory.md §7.2.
//
// thin_slab.h's kappa_T says how much of the profile's light a thin part's far
// side gets; this says where. The half-space's profile spreads over a few
// diffusion widths whatever the thickness, but what a slab transmits spreads
// by about its thickness as well: through a 12.5 mm wall of skin (red, mfp
// 1 mm) the light reaching one point of the near face enters the far face
// 10 mm from it on average (the multipole: 11 mm), against the profile's 5 mm.
// A wall 15 x 40 mm across then passes 66% of what a wide one does in red, the
// walk 47-51%, the profile's spread 85% (docs/validation.md §3).
//
// Diffusion theory (Donner and Jensen 2005, the multipole): a point source at
// depth l = 1/sigma_t' below the near face, both faces extrapolated by
// z_b = 2 A D (D = 1/(3 sigma_t'), A = (1 + F_dr)/(1 - F_dr) with F_dr the
// interface's diffuse reflectance from inside), mirrored in both: the flux out
// of the far face at distance r from the source's axis is a sum over images of
// h (1 + s d) e^{-s d} / d^3 terms, d = sqrt(r^2 + h^2), s = sigma_tr. Far from
// the axis that sum decays as its first mode, exp(-kappa r) with
// kappa = sqrt(sigma_tr^2 + (pi / H)^2), H = L + 2 z_b; near it, the image
// nearest the far face dominates. One term keeps both:
//
//   T(r) ~ h (1 + kappa d) e^{-kappa d} / d^3,   h = L + z_b - l,
//
// the real source seen from the far face's extrapolated boundary, decaying as
// the first mode (l is kept within L / 2, inside the slab however thin). Its
// mean radius (over r < 3 L) is 0.90-1.24 times the converged multipole's (300
// images) at 5-25 reduced mean free paths, over albedos 0.96-0.99999, g -0.3 to
// 0.8 and ior 1-1.5; at 2 it is up to 1.6 times wider, where diffusion does not
// hold and both are a few mean free paths wide. The multipole itself needs
// hundreds of images to converge at low absorption; this costs an exponential
// and a square root per channel.
//
// Normalised to 1 over the disk of radius rho (the probe disk, rho = r_max),
// in closed form, since
// (1 + k d) e^{-k d} / d^2 = -d/dd (e^{-k d} / d):
//
//   integral_0^rho T(r) 2 pi r dr = 2 pi [e^{-k h} - (h / D) e^{-k D}],  D = sqrt(rho^2 + h^2).
//
// So a flat slab's far face still gets its whole kappa_T (less what lies
// outside the probe ball, r > sqrt(r_max^2 - L^2), as with the profile's
// spread), and only its spatial distribution changes. (Over the far face's
// part of the ball instead, a part as thick as r_max concentrated its whole
// mass on a vanishing disk, while its far-side hits off the axis still
// counted.)
//
// Usage: for a far-side probe hit at depth z below the shading point's tangent
// plane, make_slab_spread(k, extrapolation, z, r_max) with extrapolation =
// slab_extrapolation(ior) (once per material: ThinSlabTable keeps it), and
// eval(r_n), r_n its distance from the normal line (probe.h's
// probe_far_hit_weight; docs/library.md §4.16).
#pragma once

#include "fresnel.h"
#include "material.h"
#include "vecmath.h"

namespace rtsss {

// z_b / D for an interface of index ior (1: no interface, the diffuse
// boundary): 2 (1 + F_dr) / (1 - F_dr), F_dr the hemispherical-cosine
// reflectance of the interface from inside (fresnel_diffuse_transmittance at
// 1 / ior). 2 at ior 1, 6.49 at 1.4. Host and device; 16 Fresnel evaluations.
RTSSS_FN float slab_extrapolation(float ior) {
    const float F_dr = ior > 1.f ? 1.f - fresnel_diffuse_transmittance(1.f / ior) : 0.f;
    return 2.f * (1.f + F_dr) / (1.f - F_dr);
}

// The normalised spread of one material at one thickness, per channel.
struct SlabSpread {
    Spectrum h = Spectrum(0.f);       // L + z_b - l: the source's depth below the far face's extrapolated boundary
    Spectrum kappa = Spectrum(0.f);   // decay rate far from the axis (the first mode's)
    Spectrum scale = Spectrum(0.f);   // 1 / (2 pi [e^{-k h} - (h/D) e^{-k D}] e^{k h}): T is kept as e^{-k (d - h)}
    bool valid = false;               // false: no thickness, or no disk

    // The density per unit area of the far face at distance r from the axis
    // (1 over the disk of radius rho), per channel.
    RTSSS_FN Spectrum eval(float r) const {
        Spectrum t(0.f);
        if (!valid) return t;
        for (int c = 0; c < 3; ++c) {
            const float d = sqrtf(r * r + h[c] * h[c]);
            t[c] = scale[c] * h[c] * (1.f + kappa[c] * d) * expf(-kappa[c] * (d - h[c])) / (d * d * d);
        }
        return t;
    }
    // The share of the spread within radius rho of the axis (1 at the disk it
    // was normalised over), per channel: the closed form above at rho, times
    // scale, written as (u + h (1 - e^{-k u})) / D with u = D - h = rho^2 / (D + h),
    // which keeps its digits where rho is small against h (1 - (h/D) e^{-k u}
    // lost 4e-4 of a share of 0.01 in float). 0 where rho is not positive or the
    // spread is invalid.
    RTSSS_FN Spectrum mass_within(float rho) const {
        Spectrum m(0.f);
        if (!valid || !(rho > 0.f)) return m;
        for (int c = 0; c < 3; ++c) {
            const float D = sqrtf(rho * rho + h[c] * h[c]);
            const float u = rho * rho / (D + h[c]);
            m[c] = scale[c] * kTwoPi * (u - h[c] * expm1f(-kappa[c] * u)) / D;
        }
        return m;
    }
    // A distance r from the axis drawn from channel c's spread restricted to the disk of radius rho (at most the
    // disk it was normalised over): mass_within(r) = u mass_within(rho). With D = sqrt(r^2 + h^2) = x h the share
    // is 2 pi scale (1 - e^{-kappa h (x - 1)} / x), so x solves ln x + kappa h (x - 1) = -ln(1 - u mass / (2 pi
    // scale)): increasing and concave in x, so Newton's method from x = 1 climbs to the root without overshoot
    // (16 steps, or until a step is below 1e-6 x). 0 where the spread is invalid or rho not positive.
    RTSSS_FN float sample_radius(int c, float u, float rho) const {
        if (!valid || !(rho > 0.f)) return 0.f;
        const float hc = h[c], a = kappa[c] * hc;
        const float D = sqrtf(rho * rho + hc * hc);
        const float m = (rho * rho / (D + hc) - hc * expm1f(-kappa[c] * (D - hc))) / D;  // mass_within(rho)'s bracket
        const float b = -log1pf(-fminf(u, 1.f) * m);
        float x = 1.f;
        for (int i = 0; i < 16; ++i) {
            const float step = (logf(x) + a * (x - 1.f) - b) / (1.f / x + a);
            x -= step;
            if (fabsf(step) < 1e-6f * x) break;
        }
        return fminf(hc * safe_sqrt((x - 1.f) * (x + 1.f)), rho);
    }
};

// The spread of the coefficients k through a slab of thickness L behind an
// interface of extrapolation z_b / D = `extrapolation`, normalised over the
// disk of radius rho. Invalid (eval gives 0) where L or rho is not positive.
RTSSS_FN SlabSpread make_slab_spread(const SubsurfaceCoefficients& k, float extrapolation, float L, float rho) {
    SlabSpread s;
    if (!(L > 0.f) || !(rho > 0.f)) return s;
    for (int c = 0; c < 3; ++c) {
        const float sigma_tp = k.sigma_a[c] + (1.f - k.g) * k.sigma_s[c];  // reduced extinction
        if (!(sigma_tp > 0.f)) return SlabSpread();
        const float D = 1.f / (3.f * sigma_tp);
        const float sigma_tr = sqrtf(fmaxf(k.sigma_a[c], 0.f) / D);
        const float zb = extrapolation * D;
        const float l = fminf(1.f / sigma_tp, 0.5f * L);  // (inside the slab, however thin)
        const float H = L + 2.f * zb;
        const float kap = sqrtf(sigma_tr * sigma_tr + (kPi / H) * (kPi / H));
        const float h = L + zb - l;
        const float Dr = sqrtf(rho * rho + h * h);
        const float mass = kTwoPi * (1.f - (h / Dr) * expf(-kap * (Dr - h)));  // (times e^{-k h})
        if (!(mass > 0.f)) return SlabSpread();
        s.h[c] = h;
        s.kappa[c] = kap;
        s.scale[c] = 1.f / mass;
    }
    s.valid = true;
    return s;
}

}  // namespace rtsss
