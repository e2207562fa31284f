// rtsss/profile.h - the Christensen-Burley normalized diffusion profile
// [Christensen and Burley 2015, "Approximate Reflectance Profiles for Efficient
// Subsurface Scattering", Pixar technical memo 15-04].
// The theory, in our words with the derivations: docs/theory.md §3, §7.1.
//
//   R(r) = A (exp(-r/d) + exp(-r/(3d))) / (8 pi d r)       per unit area
//
// integrates to A over the plane. The radial density 2 pi r R(r) / A is the
// mixture p(r) = (exp(-r/d) + exp(-r/(3d))) / (4d): an exponential of rate 1/d
// with probability 1/4 and of rate 1/(3d) with probability 3/4, which is how it
// is sampled exactly. d = l / s(A), l a mean free path (or, for the searchlight
// fit, a diffuse mean free path) and s one of the paper's three fits.
//
// DiffusionProfile bundles the RGB profile of one material with its sampling
// strategy: one channel is picked (probability proportional to A), a radius is
// drawn from that channel's profile truncated at r_max, and every estimate is
// divided by the mixture density over channels (one-sample MIS, balance
// heuristic), so no channel has unbounded variance.
#pragma once

#include "fresnel.h"
#include "material.h"
#include "phase.h"
#include "profile_length.h"
#include "quadrature.h"
#include "sampling.h"

namespace rtsss {

// The three scaling fits of the paper (its eqs. 3, 5 and 6).
enum class ProfileFit : int {
    perpendicular_mfp = 0,         // s = 1.85 - A + 7 |A - 0.8|^3     (RTXCR's choice)
    diffuse_transmission_mfp = 1,  // s = 1.9 - A + 3.5 (A - 0.8)^2    (Cycles' choice; rtsss default,
                                   // closest to our diffuse-entry walk: docs/validation-library.md)
    searchlight_dmfp = 2,          // s = 3.5 + 100 (A - 0.33)^4, l a diffuse mfp: with this fit
                                   // make_diffusion_profile reads the material's length as a
                                   // diffuse mean free path (the Unreal-style artist convention)
};

RTSSS_FN float burley_scaling_factor(float A, ProfileFit fit) {
    switch (fit) {
        case ProfileFit::diffuse_transmission_mfp: return 1.9f - A + 3.5f * sqr(A - 0.8f);
        case ProfileFit::searchlight_dmfp: return 3.5f + 100.f * sqr(sqr(A - 0.33f));
        default: {
            const float t = fabsf(A - 0.8f);
            return 1.85f - A + 7.f * t * t * t;
        }
    }
}

// Shape parameter d from a length l (mfp or dmfp, as the fit requires).
RTSSS_FN float burley_d(float l, float A, ProfileFit fit) { return l / burley_scaling_factor(A, fit); }

// ---------------------------------------------------------------- one channel
// R(r), per unit area. r > 0 (R has an integrable 1/r singularity at 0).
RTSSS_FN float burley_profile(float r, float A, float d) {
    r = fmaxf(r, 1e-7f * d);
    return A * (expf(-r / d) + expf(-r / (3.f * d))) / (8.f * kPi * d * r);
}
// Radial density p(r) = 2 pi r R(r) / A on [0, inf), per unit length.
RTSSS_FN float pdf_burley(float r, float d) {
    if (r < 0.f) return 0.f;
    return (expf(-r / d) + expf(-r / (3.f * d))) / (4.f * d);
}
RTSSS_FN float burley_cdf(float r, float d) {
    if (r <= 0.f) return 0.f;
    // 1 - e^-x / 4 - 3 e^(-x/3) / 4, x = r / d, cancels for small x (19 % off at 1e-7), where sample_burley
    // (expm1f) and pdf_burley_truncated must agree: there its series x/2 - x^2/6 + 5 x^3/108 (error ~x^4/50).
    // (Not expm1f throughout: it has no fast-math intrinsic, and the kernels call this at every probe.)
    const float x = r / d;
    if (x < 1e-2f) return x * (0.5f - x * (1.f / 6.f - x * (5.f / 108.f)));
    return 1.f - 0.25f * expf(-x) - 0.75f * expf(-x * (1.f / 3.f));
}
// Exact sample of p(r): the component is chosen with the first 1/4 of u, and
// u is rescaled and reused for that exponential.
RTSSS_FN float sample_burley(float u, float d) {
    if (u < 0.25f) return sample_exponential(u * 4.f, 1.f / d);
    return sample_exponential((u - 0.25f) * (4.f / 3.f), 1.f / (3.f * d));
}
// Inverse CDF by Newton's method from a bracketing start (used for r_max, not
// per sample). Converges in a few iterations: F is smooth and monotone.
RTSSS_FN float burley_quantile(float q, float d) {
    q = clampf(q, 0.f, 0.999999f);
    // The slow component dominates the tail: 3/4 exp(-r/3d) = 1 - q.
    float r = fmaxf(3.f * d * logf(0.75f / fmaxf(1.f - q, 1e-12f)), 0.1f * d);
    for (int i = 0; i < 20; ++i) {
        const float f = burley_cdf(r, d) - q;
        const float df = pdf_burley(r, d);
        if (!(df > 0.f)) break;
        const float next = fmaxf(r - f / df, 0.5f * r);
        if (fabsf(next - r) <= 1e-6f * r) { r = next; break; }
        r = next;
    }
    return r;
}
// p(r) truncated to [0, r_max]: density p(r) / F(r_max).
RTSSS_FN float pdf_burley_truncated(float r, float d, float r_max) {
    if (r < 0.f || r > r_max) return 0.f;
    return pdf_burley(r, d) / burley_cdf(r_max, d);
}
// Exact sample of the truncated mixture: each component is a truncated
// exponential, chosen with its share of the truncated mass.
RTSSS_FN float sample_burley_truncated(float u, float d, float r_max) {
    const float m1 = -0.25f * expm1f(-r_max / d);
    const float m2 = -0.75f * expm1f(-r_max / (3.f * d));
    const float x = u * (m1 + m2);
    if (x < m1) return sample_truncated_exponential(x / m1, 1.f / d, r_max);
    return sample_truncated_exponential(fminf((x - m1) / m2, kOneMinusEpsilon), 1.f / (3.f * d), r_max);
}

// ---------------------------------------------------------------- single scattering part
// Radial exitance of single scattering for a pencil beam at normal incidence
// into an index-matched half-space with extinction sigma_t, single-scattering
// albedo alpha and HG anisotropy g, per unit area and unit incident power:
//   R1(r) = integral_0^inf sigma_t e^{-sigma_t z} alpha p(-z/s) e^{-sigma_t s} z / s^3 dz,
//   s = sqrt(r^2 + z^2).
// With z = r sinh(t) this becomes the smooth, doubly-exponentially decaying
//   R1(r) = alpha sigma_t / r * integral_0^inf e^{-sigma_t r e^t} p(-tanh t) tanh t sech t dt,
// integrated here with Gauss-Legendre over [0, ln(40 / (sigma_t r))] in three
// panels (beyond it the integrand is below e^-40). Exact up to quadrature
// error; the test suite checks it against adaptive quadrature and against
// the single-scattered photons of the searchlight random walk.
//
// The integral depends on rho = sigma_t r and g only: J(rho; g), with
// R1(r) = alpha sigma_t J(rho; g) / r.
RTSSS_FN float single_scattering_integral(float rho, float g) {
    rho = fmaxf(rho, 1e-7f);
    if (rho >= 40.f) return 0.f;
    const float t_max = logf(40.f / rho);
    auto f = [&](float t) {
        const float et = expf(t);
        const float sech = 2.f / (et + 1.f / et);
        const float th = tanhf(t);
        return expf(-rho * et) * eval_hg(-th, g) * th * sech;
    };
    const float a = t_max * 0.15f, b = t_max * 0.45f;
    return integrate_gauss_legendre16(f, 0.f, a) + integrate_gauss_legendre16(f, a, b) +
           integrate_gauss_legendre16(f, b, t_max);
}
RTSSS_FN float single_scattering_profile(float r, float sigma_t, float alpha, float g) {
    r = fmaxf(r, 1e-7f / sigma_t);
    return alpha * sigma_t / r * single_scattering_integral(sigma_t * r, g);
}

// The same profile from a table, for renderers that evaluate it at every
// probe hit: the quadrature above costs 48 phase-function evaluations per
// channel, the table one logarithm, one exponential and a lerp. It holds
// ln(J(rho; g) e^rho) (smooth, slowly varying) at rho log-spaced on
// [1e-5, 30], for one g, and interpolates it linearly in ln rho; build it
// once per material (on the host, or on the device into memory the caller
// owns). Below rho = 1e-5 J is held at its value there (J tends to a
// constant there); beyond rho = 30, where R1 r < 1e-13, it is zero.
// tests/test_profile.py measures the error against the quadrature: below
// 1e-3 relative.
constexpr int kSingleScatteringTableSize = 128;
constexpr float kSingleScatteringRhoMin = 1e-5f, kSingleScatteringRhoMax = 30.f;
struct SingleScatteringTable {
    float g;
    float log_rho_min, inv_step;          // x = (ln rho - log_rho_min) * inv_step indexes v
    float v[kSingleScatteringTableSize];  // ln(J(rho_i) e^{rho_i})
};
RTSSS_FN void build_single_scattering_table(SingleScatteringTable& t, float g) {
    t.g = g;
    t.log_rho_min = logf(kSingleScatteringRhoMin);
    const float step = (logf(kSingleScatteringRhoMax) - t.log_rho_min) / float(kSingleScatteringTableSize - 1);
    t.inv_step = 1.f / step;
    for (int i = 0; i < kSingleScatteringTableSize; ++i) {
        const float rho = expf(t.log_rho_min + float(i) * step);
        t.v[i] = logf(fmaxf(single_scattering_integral(rho, g), 1e-37f)) + rho;
    }
}
RTSSS_FN float single_scattering_integral(float rho, const SingleScatteringTable& t) {
    if (!(rho < kSingleScatteringRhoMax)) return 0.f;
    const float x = fmaxf((logf(fmaxf(rho, kSingleScatteringRhoMin)) - t.log_rho_min) * t.inv_step, 0.f);
    const int i = int(x) < kSingleScatteringTableSize - 2 ? int(x) : kSingleScatteringTableSize - 2;
    const float f = x - float(i);
    return expf((1.f - f) * t.v[i] + f * t.v[i + 1] - rho);
}
RTSSS_FN float single_scattering_profile(float r, float sigma_t, float alpha, const SingleScatteringTable& t) {
    r = fmaxf(r, 1e-7f / sigma_t);
    return alpha * sigma_t / r * single_scattering_integral(sigma_t * r, t);
}

// Total single scattering of a half-space for light entering at direction
// cosine mu_i, per unit single-scattering albedo (index-matched, HG phase):
//   T(mu_i) = integral over the upper hemisphere of p(cos theta) mu_o / (mu_i + mu_o) dw_o,
// where theta is the angle between the inward and the outgoing propagation
// directions. T(1) is the integral of single_scattering_profile / alpha;
// for g = 0, T(1) = (1 - ln 2) / 2. With eta > 1 (the medium's index relative
// to the outside) the integrand also carries the smooth interface's
// transmittance 1 - F(mu_o) from inside: what leaves after one scattering
// (total internal reflection keeps the rest in; docs/theory.md §7.1).
//
// Computed in the exit angle theta_o, the azimuth in closed form (hg_azimuthal_integral). The integrand peaks
// where the lobe points: backward (g < 0) at theta_o = theta_i, forward (g > 0) at theta_o = pi - theta_i (the
// grazing edge, for grazing entry), with a width ~ 1 - |g|; 16-point panels graded geometrically towards that
// point keep it resolved for every g. (A 16 x 16 rule in mu_o and phi missed the lobe for g <= -0.9: T(1) 0.085
// against 0.497 at g = -0.99; review finding.) About 200-500 phase evaluations: once per material.
RTSSS_FN float single_scattering_at_incidence(float mu_i, float g, float eta = 1.f) {
    mu_i = clampf(mu_i, 0.f, 1.f);
    const float theta_i = acosf(mu_i), si = safe_sqrt(1.f - mu_i * mu_i), ag = fabsf(g);
    // Nothing leaves below the critical cosine: exit angles up to it only.
    const float theta_max = eta > 1.f ? asinf(1.f / eta) : 0.5f * kPi;
    auto at = [&](float theta_o) {
        const float mu_o = cosf(theta_o), so = sinf(theta_o);
        const float s = g < 0.f ? sinf(0.5f * (theta_i - theta_o)) : cosf(0.5f * (theta_i + theta_o));
        const float D = (1.f - ag) * (1.f - ag) + 4.f * ag * s * s;
        const float out = eta != 1.f ? 1.f - fresnel_dielectric(-mu_o, eta) : 1.f;
        return hg_azimuthal_integral(g, D, 4.f * ag * si * so) * mu_o / fmaxf(mu_i + mu_o, 1e-30f) * out * so;
    };
    const float peak = clampf(g < 0.f ? theta_i : kPi - theta_i, 0.f, theta_max);
    const float w = fmaxf(1.f - ag, 1e-4f);
    float total = 0.f;
    for (int side = 0; side < 2; ++side) {   // panels from the peak, each twice as wide, down to 0 and up to the end
        const float end = side == 0 ? 0.f : theta_max;
        float from = peak;
        for (float width = w; side == 0 ? from > end : from < end; width *= 2.f) {
            const float to = side == 0 ? fmaxf(peak - width, end) : fminf(peak + width, end);
            total += integrate_gauss_legendre16(at, fminf(from, to), fmaxf(from, to));
            from = to;
        }
    }
    return total;
}

// Ratio of single scattering under diffuse (cosine-distributed) entry to
// single scattering under normal incidence: 2 int_0^1 T(mu) mu dmu / T(1).
// Exactly 4/3 for isotropic scattering. single_scattering_profile models a
// normal pencil beam; rtsss's single-scattering estimator, like its boundary
// model, couples light diffusely, so the part of the diffusion profile it
// replaces is this much larger. Costs 17 single_scattering_at_incidence calls
// (a few thousand phase evaluations): compute it once per material, not per
// shading point.
RTSSS_FN float single_scattering_diffuse_scale(float g) {
    auto weighted = [&](float mu) { return 2.f * mu * single_scattering_at_incidence(mu, g); };
    return integrate_gauss_legendre16(weighted, 0.f, 1.f) / single_scattering_at_incidence(1.f, g);
}

// ---------------------------------------------------------------- RGB profile
// The length the profile's fits take. The fits were made for isotropic
// scattering, where it is the mean free path 1/sigma_t. For anisotropic media
// the similarity relation (sigma_s' = (1 - g) sigma_s) maps the medium to an
// isotropic one with the same diffusion, so the length is the transport mean
// free path 1 / (sigma_a + (1 - g) sigma_s); for g = 0 the two are equal. The
// searchlight tests show the profile missing the g = 0.8 walk by a factor of
// several with 1/sigma_t, and agreeing with it with this length.
RTSSS_FN float transport_mfp(const SubsurfaceCoefficients& k, int channel) {
    return 1.f / (k.sigma_a[channel] + (1.f - k.g) * k.sigma_s[channel]);
}

struct DiffusionProfile {
    Spectrum A;             // multiple-scattering albedo per channel
    Spectrum d;             // shape parameter per channel (scene units)
    Spectrum channel_prob;  // channel selection probabilities, sum 1
    float r_max;            // sampling radius: disk samples and probes stay within it
    // Single-scattering correction (used when single scattering is rendered
    // explicitly): R - R1 is evaluated instead of R, clamped at zero.
    bool subtract_single_scattering;
    float single_scattering_scale;  // multiplies R1 (1: normal incidence; see single_scattering_diffuse_scale)
    // Multiplies the subtracted profile so that it integrates to A minus the
    // single scattering it stands in for (subtracted_profile_scale); 1 until set.
    Spectrum subtracted_scale = Spectrum(1.f);
    // single_scattering_scale times T(1) (single_scattering_at_incidence(1, g)): what the subtracted profile
    // leaves out per unit single-scattering albedo, so that it integrates to A - albedo times this
    // (subtracted_profile_scale, profile_mass). Set it with subtracted_scale; 0 until then.
    float subtracted_per_albedo = 0.f;
    Spectrum sigma_t, albedo;
    float g;
    // Optional: a table of the single-scattering integral for g (built by
    // build_single_scattering_table); null evaluates the quadrature. On a GPU
    // it must point to device memory.
    const SingleScatteringTable* ss_table = nullptr;
};

// The radius beyond which no channel of a profile of shape parameters up to d_widest holds more than
// 5e-10 of its integral (1 - burley_cdf(64 d, d) = 0.25 e^-64 + 0.75 e^-21.3).
constexpr float kProfileSupport = 64.f;

// Builds the profile of a material. r_max is the radius that holds fraction
// `quantile` of the widest channel's radial distribution, unless
// `r_max_override` > 0 is given; an override beyond the profile's support (kProfileSupport times the
// widest d) is taken at the support: a larger disk and probe ball hold nothing more, and probes that
// start that far away lose the float precision the profile's core needs (a unit sphere of mean free path
// 0.01 came out 6% dark at r_max 1e3 and 18% bright at 1e6). `subtract_single_scattering` selects the
// corrected profile for use together with the single-scattering estimator,
// with R1 scaled by `single_scattering_scale` (pass
// single_scattering_diffuse_scale(g) when single scattering is estimated
// with diffuse coupling, as rtsss does; 1 for a normal pencil beam). `length`, the
// row of the material's interface (make_profile_length_row), widens each channel's d
// by its factor at the channel's profile albedo A (the colour): the spread behind a
// dielectric; null keeps the fit's d (no interface).
RTSSS_FN DiffusionProfile make_diffusion_profile(const SubsurfaceCoefficients& k,
                                                 ProfileFit fit = ProfileFit::diffuse_transmission_mfp,
                                                 bool subtract_single_scattering = false,
                                                 float quantile = 0.999f, float r_max_override = 0.f,
                                                 float single_scattering_scale = 1.f,
                                                 const ProfileLengthRow* length = nullptr) {
    DiffusionProfile p;
    p.A = k.surface_albedo;
    float widest = 0.f;
    for (int i = 0; i < 3; ++i) {
        p.d[i] = burley_d(transport_mfp(k, i), p.A[i], fit);
        if (length) p.d[i] *= length->factor(p.A[i]);  // behind a dielectric (profile_length.h)
        widest = fmaxf(widest, p.d[i]);
    }
    p.channel_prob = discrete3_probabilities(p.A);
    p.r_max = r_max_override > 0.f ? fminf(r_max_override, kProfileSupport * widest)
                                   : burley_quantile(quantile, widest);
    p.subtract_single_scattering = subtract_single_scattering;
    p.single_scattering_scale = single_scattering_scale;
    p.sigma_t = k.sigma_t;
    p.albedo = k.albedo;
    p.g = k.g;
    p.ss_table = nullptr;
    return p;
}

// The profile value per channel at distance r (per unit area).
RTSSS_FN Spectrum eval_profile(const DiffusionProfile& p, float r) {
    Spectrum R;
    for (int i = 0; i < 3; ++i) {
        float v = burley_profile(r, p.A[i], p.d[i]);
        if (p.subtract_single_scattering) {
            const float r1 = p.ss_table ? single_scattering_profile(r, p.sigma_t[i], p.albedo[i], *p.ss_table)
                                        : single_scattering_profile(r, p.sigma_t[i], p.albedo[i], p.g);
            v = fmaxf(v - p.single_scattering_scale * r1, 0.f) * p.subtracted_scale[i];
        }
        R[i] = v;
    }
    return R;
}

// Radial density of sample_profile_radius: the channel mixture of truncated
// radial densities, sum_c P_c p_c(r) / F_c(r_max).
RTSSS_FN float pdf_profile_radius(const DiffusionProfile& p, float r) {
    float pdf = 0.f;
    for (int i = 0; i < 3; ++i)
        if (p.channel_prob[i] > 0.f) pdf += p.channel_prob[i] * pdf_burley_truncated(r, p.d[i], p.r_max);
    return pdf;
}
// The radius below which a hit's weight R / pdf is evaluated at this radius, for R and the density alike:
// 1e-4 of the shortest shape parameter. Both are singular as 1/r, so their ratio has a finite limit at 0,
// which one common floor keeps; burley_profile's and pdf_profile_area's own floors (1e-7 d and 1e-7 r_max)
// differ, and a hit that round-off put exactly on the shading point got up to r_max / d (~180 for skin's
// blue) times its weight, 0.25-0.65 % too much blue on a flat slab (docs/theory.md §4). Samples inside it
// are 1e-4 / 2 of all, and their ratio is within 1e-4 of the limit.
RTSSS_FN float profile_radius_floor(const DiffusionProfile& p) {
    return 1e-4f * fminf(p.d[0], fminf(p.d[1], p.d[2]));
}

// The same density per unit area of the disk: p(r) / (2 pi r), its 1/r held below 1e-7 r_max or the radius
// floor, whichever is smaller. (1e-7 r_max alone, with a large max_radius, lay beyond the profile's core: at
// r_max 1e6 d nearly every sample's density was divided by a radius 0.1 d too large, the image 5-20x too
// bright.)
RTSSS_FN float pdf_profile_area(const DiffusionProfile& p, float r) {
    return pdf_profile_radius(p, r) / (kTwoPi * fmaxf(r, fminf(1e-7f * p.r_max, profile_radius_floor(p))));
}

// Samples a radius: u_channel picks the channel, u_radius the radius.
RTSSS_FN float sample_profile_radius(const DiffusionProfile& p, float u_channel, float u_radius,
                                     int* channel = nullptr) {
    float prob;
    const int c = sample_discrete3(p.channel_prob, u_channel, prob);
    if (channel) *channel = c;
    return sample_burley_truncated(u_radius, p.d[c], p.r_max);
}

// A point on the disk around the shading point, in the disk's polar
// coordinates, with the profile's weight R(r) / pdf_area(r) for the case where
// the surface really is that disk (a flat semi-infinite slab).
struct ProfileSample {
    float r, phi;
    float pdf_area;   // density per unit disk area
    Spectrum weight;  // eval_profile(r) / pdf_area
    int channel;
};

RTSSS_FN ProfileSample sample_profile(const DiffusionProfile& p, float u_channel, float u_radius, float u_phi) {
    ProfileSample s;
    s.r = sample_profile_radius(p, u_channel, u_radius, &s.channel);
    s.phi = kTwoPi * u_phi;
    // R and the density at one floor, as probe_hit_weight has them: their own floors differ, and a radius
    // below both gave up to r_max / d times the weight (150x at u_radius = 0; review finding).
    const float r = fmaxf(s.r, profile_radius_floor(p));
    s.pdf_area = pdf_profile_area(p, r);
    s.weight = s.pdf_area > 0.f ? eval_profile(p, r) / s.pdf_area : Spectrum(0.f);
    return s;
}

// The subtracted profile max(R - s R1, 0) loses part of what it subtracts
// where s R1 > R near the entry point, so with the single-scattering
// estimator added back (which returns s alpha T(1) in all) the total
// exceeds A. This returns, per channel, the factor that makes the clamped
// profile integrate to max(A - s alpha T(1), 0) over its disk of radius
// r_max (docs/theory.md §7): 96-point midpoint quadrature in r = r_max x^3,
// dense near the entry point. Costs 96 profile evaluations per channel:
// once per material (a texture reuses its material's factor). 1 where the
// profile is not subtracted.
RTSSS_FN Spectrum subtracted_profile_scale(const DiffusionProfile& p) {
    Spectrum out(1.f);
    if (!p.subtract_single_scattering) return out;
    DiffusionProfile q = p;
    q.subtracted_scale = Spectrum(1.f);
    const float t1 = single_scattering_at_incidence(1.f, p.g);
    Spectrum integral(0.f);
    const int n = 96;
    // Beyond the support (kProfileSupport d of the widest channel) the profile holds under 1e-9 of its
    // integral, so a larger r_max is integrated to there: over the whole of a huge r_max, the nodes missed
    // the profile's core (at r_max 1e8 d the first node lies at 10 d) and the image came out 20x too bright.
    const float R = fminf(p.r_max, kProfileSupport * fmaxf(p.d[0], fmaxf(p.d[1], p.d[2])));
    for (int k = 0; k < n; ++k) {
        const float x = (float(k) + 0.5f) / float(n);
        const float r = R * x * x * x;
        const float dr = R * 3.f * x * x / float(n);
        integral += eval_profile(q, r) * (kTwoPi * r * dr);
    }
    for (int i = 0; i < 3; ++i) {
        const float want = fmaxf(p.A[i] - p.single_scattering_scale * p.albedo[i] * t1, 0.f);
        out[i] = integral[i] > 1e-12f ? want / integral[i] : 1.f;
    }
    return out;
}

// The profile's integral over the plane, per channel: A, or for the subtracted profile what
// subtracted_profile_scale normalises it to, max(A - albedo subtracted_per_albedo, 0). The far side of a thin
// part gets kappa_T of it (thin_slab.h, slab_spread.h).
RTSSS_FN Spectrum profile_mass(const DiffusionProfile& p) {
    if (!p.subtract_single_scattering) return p.A;
    Spectrum m;
    for (int i = 0; i < 3; ++i) m[i] = fmaxf(p.A[i] - p.albedo[i] * p.subtracted_per_albedo, 0.f);
    return m;
}

}  // namespace rtsss
