// Compile check: every public function of the rtsss material library, called
// from one host function and, under nvcc, from one CUDA kernel. Built by
// tests/test_compile.py with -Wall -Wextra -Werror (g++) and nvcc when present.
#include <rtsss/rtsss.h>

using namespace rtsss;

// Each "acc +=" also records its term in terms[] (when given), so that a
// host/device mismatch can be traced to the function that produced it.
struct Acc {
    float sum = 0.f;
    float* terms = nullptr;
    int n = 0;
    RTSSS_HD Acc& operator+=(float v) {
        if (terms && n < 64) terms[n] = v;
        ++n;
        sum += v;
        return *this;
    }
};

// The thin-slab correction (thin_slab.h), on a table filled by hand
// (make_thin_slab_table is host only: main() calls it), and the rough
// refraction sampler of the dielectric boundary's transmission ray.
RTSSS_HD void exercise_thin_slab(Acc& acc, Vec3 n, Vec3 wo, float u0, float u1) {
    const RefractionSample rs = sample_refraction_rough(n, wo, GGX(0.16f), 1.4f, u0, u1);
    acc += rs.weight.x + rs.pdf;
    ThinSlabTable thin;
    for (int j = 0; j < kThinYs; ++j) {
        thin.y[j] = 0.01f + 0.08f * float(j);
        for (int u = 0; u < kThinMus; ++u)
            for (int v = 0; v < kThinVs; ++v) {
                thin.kappa[j][u][v][0] = float(v) / float(kThinVs - 1);
                thin.kappa[j][u][v][1] = 0.5f * float(v) / float(kThinVs - 1);
            }
    }
    const ThinSlabKappa kap = thin_slab_kappa(thin, 0.9f, 0.3f, 2.f);
    const ThinSlabKappa kab = thin_slab_kappa(thin, 0.9f, 0.3f, 2.f, 0.8f);
    acc += kap.R + kap.T + kab.R + kab.T;
}

// The diffuse boundary, and the one behind a rough specular layer (bssrdf.h) on a transmittance table filled
// by hand.
// Where a slab lets the light it carries through out (slab_spread.h), and the far-side probe weight with it.
RTSSS_HD void exercise_slab_spread(Acc& acc, const ProbeFrame& pf, const DiffusionProfile& prof, Vec3 q, Vec3 n) {
    SubsurfaceCoefficients kc;
    kc.sigma_s = Spectrum(90.f);
    kc.sigma_a = Spectrum(1.f, 2.f, 3.f);
    kc.sigma_t = kc.sigma_s + kc.sigma_a;
    kc.g = 0.2f;
    const SlabSpread spread = make_slab_spread(kc, slab_extrapolation(1.4f), 0.05f, 0.2f);
    acc += spread.eval(0.01f).x + probe_far_hit_weight(pf, prof, q, -n, n, spread).z + profile_mass(prof).y +
           far_hit_profile(prof, normal_line_distance(pf.center, n, q), spread).x;
}

RTSSS_HD void exercise_boundaries(Acc& acc, float u0, float u1, float u2) {
    acc += SubsurfaceBoundary::diffuse().entry_lobe(0.5f);
    float table[17];
    for (int i = 0; i < 17; ++i) table[i] = 0.98f - 0.3f * (1.f - float(i) / 16.f) * (1.f - float(i) / 16.f) - 0.01f * u0;
    const SubsurfaceBoundary br =
        SubsurfaceBoundary::rough_dielectric(1.4f, table, 17, rough_transmittance_average(table, 17));
    acc += br.entry_weight(0.5f) + br.exit_weight(u1) + br.transmit(-0.3f) + br.entry_lobe(u2);
}

// The GGX lobes and the rough dielectric interface (microfacet.h), in local coordinates.
RTSSS_HD void exercise_microfacet(Acc& acc, Vec3 lo, float u0, float u1) {
    const GGX ggx(roughness_to_alpha(0.4f), roughness_to_alpha(0.5f));
    acc += ggx.D(Vec3(0, 0, 1)) + ggx.G1(lo) + ggx.G(lo, lo) + ggx.lambda(lo) + ggx.D_visible(lo, Vec3(0, 0, 1));
    acc += ggx.sample_visible_normal(lo, u0, u1).z + eval_ggx_reflection(ggx, 1.4f, lo, lo) +
           pdf_ggx_reflection(ggx, lo, lo);
    Vec3 wi;
    float pdf;
    acc += sample_ggx_reflection(ggx, lo, u0, u1, wi, pdf) ? pdf : 0.f;
    const Vec3 below(lo.x, lo.y, -lo.z);  // a transmission pair of the rough dielectric interface
    const DielectricSample dsd = sample_ggx_dielectric(ggx, 1.4f, lo, u0, u1, 0.5f);
    Vec3 wm_d;
    float etap_d;
    acc += eval_ggx_dielectric(ggx, 1.4f, lo, below) + pdf_ggx_dielectric(ggx, 1.4f, lo, below) +
           (dsd.valid ? dsd.weight + dsd.pdf : 0.f) +
           (ggx_dielectric_half_vector(1.4f, lo, below, wm_d, etap_d) ? wm_d.z + etap_d : 0.f);
}

RTSSS_HD float exercise(float u0, float u1, float u2, float u3, float* terms = nullptr) {
    Acc acc;
    acc.terms = terms;
    Pcg32 rng = Pcg32::for_sample(1, 2, 3);
    acc += rng.next_float() + bits_to_unit_float(rng.next_u32()) + float(mix64(5) & 1u);

    const Vec3 n = normalize(Vec3(0.2f, 0.3f, 0.9f));
    const Frame f = Frame::from_normal(n);
    const Vec3 wo = f.to_world(sample_cosine_hemisphere(u0, u1));
    acc += pdf_cosine_hemisphere(f.to_local(wo).z) + pdf_uniform_sphere() + sample_uniform_sphere(u0, u1).x;
    acc += sample_exponential(u0, 2.f) + pdf_exponential(0.3f, 2.f) + invert_exponential_sample(0.3f, 2.f);
    acc += sample_truncated_exponential(u0, 2.f, 1.f) + pdf_truncated_exponential(0.3f, 2.f, 1.f);
    float u = u2, prob = 0.f;
    acc += float(sample_discrete3(Vec3(1.f, 2.f, 3.f), u, prob)) + prob + discrete3_probabilities(Vec3(1.f)).x;
    acc += power_heuristic(1.f, 0.5f, 1.f, 0.25f) + balance_heuristic(1.f, 0.5f, 1.f, 0.25f);
    acc += fresnel_dielectric(0.5f, 1.4f) + fresnel_f0(1.4f) + fresnel_schlick(0.04f, 0.5f) +
           fresnel_diffuse_transmittance(1.4f);
    Vec3 wt;
    acc += refract(wo, n, 1.4f, wt) ? wt.z : 0.f;
    acc += eval_lambert_reflection(Vec3(0.5f), Vec3(0, 0, 1), Vec3(0, 0, 1)).x +
           pdf_lambert_reflection(Vec3(0, 0, 1), Vec3(0, 0, 1)) + sample_lambert_reflection(Vec3(0, 0, 1), u0, u1).z;
    acc += eval_lambert_transmission(Vec3(0.5f), Vec3(0, 0, 1), Vec3(0, 0, -1)).x +
           pdf_lambert_transmission(Vec3(0, 0, 1), Vec3(0, 0, -1)) +
           sample_lambert_transmission(Vec3(0, 0, 1), u0, u1).z;
    exercise_microfacet(acc, f.to_local(wo), u0, u1);

    float hg_pdf_value = 0.f;
    acc += eval_hg(0.3f, 0.5f) + sample_hg_cos_theta(u0, 0.5f) + sample_hg(n, 0.5f, u0, u1, &hg_pdf_value).x +
           hg_pdf_value + pdf_hg(n, n, 0.5f);

    SubsurfaceMaterial m;
    const MaterialCheck check = validate(m);
    acc += check.ok() ? 1.f : float(check.channel) + check.value + float(check.field_name()[0] + check.expected()[0]);
    const SubsurfaceCoefficients k = compute_coefficients(m, ProfileAlbedo::rtxcr_fit);
    acc += kulla_conty_s(0.5f) + single_scattering_albedo(0.5f, 0.2f) + transmission_color_from_albedo(0.9f, 0.2f) +
           surface_albedo_from_coefficients(0.1f, 1.f) + k.sigma_t.x + kulla_conty_color(0.3f);
    AlbedoMap amap;  // make_albedo_map is host only: main() calls it
    amap.g = 0.3f;
    for (int j = 0; j < kAlbedoMapNodes; ++j) amap.y[j] = float(j) / float(kAlbedoMapNodes - 1);
    const SubsurfaceCoefficients km = compute_coefficients(m, amap);
    acc += amap.single_scattering_albedo(u0) + amap.color(u1) + km.albedo.y + albedo_variable(0.5f, 0.3f) +
           albedo_from_variable(0.5f, 0.3f);

    acc += burley_scaling_factor(0.5f, ProfileFit::searchlight_dmfp) + burley_d(1.f, 0.5f, ProfileFit::perpendicular_mfp);
    acc += burley_profile(0.3f, 0.5f, 1.f) + pdf_burley(0.3f, 1.f) + burley_cdf(0.3f, 1.f) + sample_burley(u0, 1.f) +
           burley_quantile(0.9f, 1.f) + pdf_burley_truncated(0.3f, 1.f, 2.f) + sample_burley_truncated(u0, 1.f, 2.f);
    acc += single_scattering_profile(0.3f, 1.f, 0.9f, 0.3f) + transport_mfp(k, 0);
    const DiffusionProfile prof = make_diffusion_profile(k, ProfileFit::diffuse_transmission_mfp, true);
    acc += eval_profile(prof, 0.3f).y + pdf_profile_radius(prof, 0.3f) + pdf_profile_area(prof, 0.3f);
    acc += subtracted_profile_scale(prof).z;
    acc += float(sample_profile_radius(prof, u0, u1)) + sample_profile(prof, u0, u1, u2).weight.z;

    const ProbeFrame pf = make_probe_frame(ProbeKernel::three_axis, Vec3(0.f), n, wo, prof);
    const ProbeRay ray = sample_probe(pf, prof, u0, u1, u2, u3);
    acc += ray.t_max + pdf_probe_hit(pf, prof, ray.disk_point, n) + probe_hit_weight(pf, prof, ray.disk_point, n).x +
           probe_far_hit_weight(pf, prof, ray.disk_point, -n, n).y;
    exercise_slab_spread(acc, pf, prof, ray.disk_point, n);
    exercise_thin_slab(acc, n, wo, u0, u1);

    const SubsurfaceBoundary b = SubsurfaceBoundary::dielectric(1.4f);
    acc += b.entry_weight(0.5f) + b.exit_weight(0.5f);
    exercise_boundaries(acc, u0, u1, u2);
    acc += eval_bssrdf(Vec3(1.f), Vec3(1.f), 0.5f, b).x;

    const RefractionSample rs = sample_refraction_diffuse(n, wo, u0, u1, b);
    const RefractionSample rs2 = sample_refraction_specular(n, wo, 1.4f);
    acc += rs.pdf + rs2.weight.x + pdf_refraction_diffuse(n, rs.dir) + beer_lambert(k.sigma_t, 0.1f).x;
    acc += eval_transmission(rs.weight, k.sigma_t, 0.1f, Vec3(1.f), 0.5f, b).x;

    const DistanceSample ds = sample_distance(k.sigma_t, 1.f, Vec3(1.f), u0, u1);
    acc += ds.pdf + pdf_distance(k.sigma_t, 1.f, Vec3(1.f), ds.t);
    const DistanceSample d2 = sample_distance_two_sided(k.sigma_t, 1.f, Vec3(1.f), u0, u1, u2);
    acc += d2.pdf + pdf_distance_two_sided(k.sigma_t, 1.f, Vec3(1.f), d2.t);
    acc += single_scattering_at_incidence(0.5f, 0.3f) + single_scattering_diffuse_scale(0.3f);
    const Spectrum w = single_scattering_weight(k.sigma_s, k.sigma_t, ds.t, 0.2f, ds.pdf);
    acc += eval_single_scattering(rs.weight, w, Vec3(1.f), 0.5f, b).x;
    acc += integrate_gauss_legendre16([](float x) { return x * x; }, 0.f, 1.f);
    acc += is_finite(acc.sum) ? 0.f : 1.f;
    return acc.sum;
}

#ifdef __CUDACC__
__global__ void exercise_kernel(float* out, float* terms) {
    const float u = (float(threadIdx.x) + 0.5f) / 64.f;  // u = 0 puts wo on the horizon: ill-conditioned
    out[threadIdx.x] = exercise(u, 0.3f, 0.6f, 0.9f, terms + 64 * threadIdx.x);
}
#endif

#ifndef RTSSS_NO_MAIN
#include <cstdio>
int main() {
    // rough_transmittance_average is exact for the linear interpolation: T = 0.9 - 0.3 mu averages 0.7.
    float lin[17];
    for (int i = 0; i < 17; ++i) lin[i] = 0.9f - 0.3f * float(i) / 16.f;
    if (fabsf(rough_transmittance_average(lin, 17) - 0.7f) > 1e-6f) {
        std::printf("rough_transmittance_average: %.8f, expected 0.7\n", double(rough_transmittance_average(lin, 17)));
        return 1;
    }
    // The reciprocal pair factors (microsurface.h) meet their constraints: from every node, each lobe's
    // factors times its albedo kernel give the microsurface's energy (Sinkhorn's fixed point): the
    // reflections exactly, the transmission as the best compromise between its two sides' constraints (they
    // agree to the kernels' noise, 0.5%), and no factor at a clamp (without the solver's rebalancing of the
    // transmission's free scale they ran to 0.05 and 20 in a few thousand rounds).
    {
        constexpr int N = 9;
        const GGX ggx(roughness_to_alpha(0.8f));
        float Kr[2][N][N], Kt[2][N][N], R_true[2][N];
        for (int side = 0; side < 2; ++side)
            for (int i = 0; i < N; ++i)
                rough_interface_pair_row<N>(ggx, side ? 1.f / 1.4f : 1.4f, fmaxf(float(i) / float(N - 1), 0.02f), 2048,
                                            uint64_t(side * N + i), 32, Kr[side][i], Kt[side][i], R_true[side][i]);
        RoughPairFactors<N> f;
        rough_interface_pair_solve<N>(Kr, Kt, R_true, f, 4000);
        float worst = 0.f, worst_t = 0.f;
        for (int k = 0; k < N; ++k) {
            if (!(f.transmit_out[k] > 0.06f && f.transmit_out[k] < 19.f && f.transmit_in[k] > 0.06f &&
                  f.transmit_in[k] < 19.f)) {
                std::printf("rough_interface_pair_solve: a transmission factor at its clamp\n");
                return 1;
            }
            float rin = 0.f, tout = 0.f, tin = 0.f, rout = 0.f;
            for (int j = 0; j < N; ++j) {
                rin += Kr[1][k][j] * f.reflect_in[k] * f.reflect_in[j];
                tout += Kt[0][k][j] * f.transmit_out[k] * f.transmit_in[j];
                tin += Kt[1][k][j] * f.transmit_in[k] * f.transmit_out[j];
                rout += Kr[0][k][j] * f.reflect_out_direct[k];
            }
            worst = fmaxf(worst, fmaxf(fabsf(rin - R_true[1][k]), fabsf(rout - R_true[0][k])));
            worst_t = fmaxf(worst_t, fmaxf(fabsf(tout - (1.f - R_true[0][k])), fabsf(tin - (1.f - R_true[1][k]))));
        }
        if (!(worst < 1e-4f && worst_t < 1e-2f)) {
            std::printf("rough_interface_pair_solve: off by %.5f (reflection), %.5f (transmission)\n", double(worst),
                        double(worst_t));
            return 1;
        }
    }
    const AlbedoMap amap = make_albedo_map(1.4f, 0.3f, 0.6f);
    const ThinSlabKappa kap = thin_slab_kappa(make_thin_slab_table(1.4f, 0.3f), 0.9f, 0.3f, 2.f);
    const float v = exercise(0.1f, 0.3f, 0.6f, 0.9f) + amap.single_scattering_albedo(0.5f) + amap.color(0.9f) +
                    kap.R + kap.T;
    std::printf("%g\n", double(v));
    return is_finite(v) ? 0 : 1;
}
#endif
