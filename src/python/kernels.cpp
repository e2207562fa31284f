// Every function of the rtsss material library as a "kernel": a fixed number
// of float inputs mapped to a fixed number of float outputs. The Python
// package (python/rtsss/lib.py) names the columns, broadcasts numpy arrays,
// validates parameters and documents each function; here is only the
// dispatch, so that the library itself is what the tests exercise.
#include "kernels.h"

#include <rtsss/rtsss.h>
#include <tuple>

namespace rtsss::py {
namespace {

inline Vec3 V(const float* a) { return {a[0], a[1], a[2]}; }
inline void W(float* o, Vec3 v) { o[0] = v.x; o[1] = v.y; o[2] = v.z; }

// Material block: transmission_color(3) scattering_color(3) scale anisotropy.
inline SubsurfaceMaterial material_at(const float* a) {
    SubsurfaceMaterial m;
    m.transmission_color = V(a);
    m.scattering_color = V(a + 3);
    m.scale = a[6];
    m.anisotropy = a[7];
    return m;
}
// The single-scattering table of the last g asked for (one per thread).
inline const SingleScatteringTable& table_for(float g) {
    thread_local SingleScatteringTable t{2.f, 0.f, 0.f, {}};
    if (t.g != g) build_single_scattering_table(t, g);
    return t;
}
// What make(key...) builds, for the last key asked for (one per thread and table).
template <class T, auto make, class... K>
inline const T& cached_by_key(K... key) {
    thread_local T t{};
    thread_local bool made = false;
    thread_local std::tuple<K...> last{};
    if (!made || last != std::tuple<K...>(key...)) {
        t = make(key...);
        last = std::tuple<K...>(key...);
        made = true;
    }
    return t;
}
// The boundary-aware albedo map and the thin-slab table (material.h, thin_slab.h).
inline const AlbedoMap& albedo_map_for(float ior, float g, float roughness = 0.f) {
    return cached_by_key<AlbedoMap, make_albedo_map>(ior, g, roughness);
}
inline const ThinSlabTable& thin_slab_table_for(float ior, float g) {
    return cached_by_key<ThinSlabTable, make_thin_slab_table>(ior, g);
}
// Profile block: material(8) fit subtract_single_scattering quantile r_max_override ior.
constexpr int kProfileCols = 13;
// Behind an interface of ior a[12] the profile spreads as the medium there does (profile_length.h), as the
// renderer's `dielectric` draws it; at ior 1 the row is 1.
inline DiffusionProfile profile_at(const float* a) {
    const SubsurfaceCoefficients k = compute_coefficients(material_at(a), albedo_map_for(a[12], a[7]));
    const ProfileLengthRow row = make_profile_length_row(a[12], a[7]);
    return make_diffusion_profile(k, ProfileFit(int(a[8])), a[9] != 0.f, a[10], a[11], 1.f, &row);
}
// Probe block: profile(12) kernel p(3) ng(3) to_camera(3).
constexpr int kProbeCols = kProfileCols + 10;
inline ProbeFrame probe_frame_at(const float* a, const DiffusionProfile& prof) {
    const float* b = a + kProfileCols;
    return make_probe_frame(ProbeKernel(int(b[0])), V(b + 1), V(b + 4), V(b + 7), prof);
}
// Boundary block: eta fresnel.
inline SubsurfaceBoundary boundary_at(const float* a) {
    return a[1] != 0.f ? SubsurfaceBoundary::dielectric(a[0]) : SubsurfaceBoundary::diffuse();
}

#define K(name, nin, nout, ...) \
    {#name, {nin, nout, [](const float* a, float* o) { (void)a; (void)o; __VA_ARGS__; }}}

const std::map<std::string, Kernel> kTable = {
    // -------------------------------------------------------------- sampling
    K(sample_cosine_hemisphere, 2, 3, W(o, sample_cosine_hemisphere(a[0], a[1]))),
    K(pdf_cosine_hemisphere, 1, 1, o[0] = pdf_cosine_hemisphere(a[0])),
    K(sample_uniform_sphere, 2, 3, W(o, sample_uniform_sphere(a[0], a[1]))),
    K(sample_exponential, 2, 1, o[0] = sample_exponential(a[0], a[1])),
    K(pdf_exponential, 2, 1, o[0] = pdf_exponential(a[0], a[1])),
    K(invert_exponential_sample, 2, 1, o[0] = invert_exponential_sample(a[0], a[1])),
    K(sample_truncated_exponential, 3, 1, o[0] = sample_truncated_exponential(a[0], a[1], a[2])),
    K(pdf_truncated_exponential, 3, 1, o[0] = pdf_truncated_exponential(a[0], a[1], a[2])),
    K(sample_discrete3, 4, 3, float u = a[3]; float p = 0.f; const int i = sample_discrete3(V(a), u, p);
      o[0] = float(i); o[1] = p; o[2] = u),
    K(frame_from_normal, 3, 6, const Frame f = Frame::from_normal(V(a)); W(o, f.t); W(o + 3, f.b)),
    // -------------------------------------------------------------- fresnel
    K(fresnel_dielectric, 2, 1, o[0] = fresnel_dielectric(a[0], a[1])),
    K(fresnel_f0, 1, 1, o[0] = fresnel_f0(a[0])),
    K(fresnel_schlick, 2, 1, o[0] = fresnel_schlick(a[0], a[1])),
    K(fresnel_diffuse_transmittance, 1, 1, o[0] = fresnel_diffuse_transmittance(a[0])),
    K(refract, 7, 4, Vec3 wt(0.f); const bool ok = refract(V(a), V(a + 3), a[6], wt); W(o, wt);
      o[3] = ok ? 1.f : 0.f),
    // -------------------------------------------------------------- lambert
    K(eval_lambert_reflection, 9, 3, W(o, eval_lambert_reflection(V(a), V(a + 3), V(a + 6)))),
    K(pdf_lambert_reflection, 6, 1, o[0] = pdf_lambert_reflection(V(a), V(a + 3))),
    K(sample_lambert_reflection, 5, 3, W(o, sample_lambert_reflection(V(a), a[3], a[4]))),
    K(eval_lambert_transmission, 9, 3, W(o, eval_lambert_transmission(V(a), V(a + 3), V(a + 6)))),
    K(pdf_lambert_transmission, 6, 1, o[0] = pdf_lambert_transmission(V(a), V(a + 3))),
    K(sample_lambert_transmission, 5, 3, W(o, sample_lambert_transmission(V(a), a[3], a[4]))),
    // -------------------------------------------------------------- microfacet
    K(roughness_to_alpha, 1, 1, o[0] = roughness_to_alpha(a[0])),
    K(ggx_D, 5, 1, o[0] = GGX(a[0], a[1]).D(V(a + 2))),
    K(ggx_lambda, 5, 1, o[0] = GGX(a[0], a[1]).lambda(V(a + 2))),
    K(ggx_G1, 5, 1, o[0] = GGX(a[0], a[1]).G1(V(a + 2))),
    K(ggx_G, 8, 1, o[0] = GGX(a[0], a[1]).G(V(a + 2), V(a + 5))),
    K(ggx_D_visible, 8, 1, o[0] = GGX(a[0], a[1]).D_visible(V(a + 2), V(a + 5))),
    K(sample_ggx_visible_normal, 7, 3, W(o, GGX(a[0], a[1]).sample_visible_normal(V(a + 2), a[5], a[6]))),
    K(eval_ggx_reflection, 9, 1, o[0] = eval_ggx_reflection(GGX(a[0], a[1]), a[2], V(a + 3), V(a + 6))),
    K(pdf_ggx_reflection, 8, 1, o[0] = pdf_ggx_reflection(GGX(a[0], a[1]), V(a + 2), V(a + 5))),
    K(sample_ggx_reflection, 7, 5, Vec3 wi(0.f); float pdf = 0.f;
      const bool ok = sample_ggx_reflection(GGX(a[0], a[1]), V(a + 2), a[5], a[6], wi, pdf); W(o, wi);
      o[3] = ok ? pdf : 0.f; o[4] = ok ? 1.f : 0.f),
    K(eval_ggx_dielectric, 9, 1, o[0] = eval_ggx_dielectric(GGX(a[0], a[1]), a[2], V(a + 3), V(a + 6))),
    K(pdf_ggx_dielectric, 9, 1, o[0] = pdf_ggx_dielectric(GGX(a[0], a[1]), a[2], V(a + 3), V(a + 6))),
    K(ggx_dielectric_albedo, 5, 1, o[0] = ggx_dielectric_albedo(GGX(a[0], a[1]), a[2], a[3], int(a[4]))),
    K(sample_ggx_dielectric, 9, 8, const DielectricSample ds = sample_ggx_dielectric(GGX(a[0], a[1]), a[2], V(a + 3),
                                                                                    a[6], a[7], a[8]);
      W(o, ds.wi); o[3] = ds.pdf; o[4] = ds.weight; o[5] = ds.reflected ? 1.f : 0.f; o[6] = ds.valid ? 1.f : 0.f;
      o[7] = ds.delta ? 1.f : 0.f),
    K(ggx_dielectric_albedo_split, 5, 2, ggx_dielectric_albedo_split(GGX(a[0], a[1]), a[2], a[3], int(a[4]), o[0], o[1])),
    // -------------------------------------------------------------- microsurface
    K(ggx_lambda_signed, 5, 1, o[0] = ggx_lambda_signed(GGX(a[0], a[1]), V(a + 2))),
    K(sample_ggx_visible_normal_any, 7, 3, W(o, sample_ggx_visible_normal_any(GGX(a[0], a[1]), V(a + 2), a[5], a[6]))),
    K(microsurface_dielectric_walk, 9, 5, Pcg32 rng{uint64_t(a[6]), uint64_t(a[7])};
      const MicrosurfaceExit x = microsurface_dielectric_walk(GGX(a[0], a[1]), a[2], V(a + 3), rng, int(a[8]));
      W(o, x.w); o[3] = float(x.order); o[4] = x.transmitted ? 1.f : 0.f),
    K(microsurface_dielectric_split, 7, 5, const MicrosurfaceSplit x = microsurface_dielectric_split(
          GGX(a[0], a[1]), a[2], a[3], int(a[4]), uint64_t(a[5]), int(a[6]));
      o[0] = x.R1; o[1] = x.R2; o[2] = x.T1; o[3] = x.T2; o[4] = x.lost),
    K(rough_interface_scales, 7, 2, const RoughInterfaceScales k = rough_interface_scales(
          GGX(a[0], a[1]), a[2], a[3], int(a[4]), uint64_t(a[5]), int(a[6]));
      o[0] = k.reflect; o[1] = k.transmit),
    // -------------------------------------------------------------- phase
    K(eval_hg, 2, 1, o[0] = eval_hg(a[0], a[1])),
    K(sample_hg_cos_theta, 2, 1, o[0] = sample_hg_cos_theta(a[0], a[1])),
    K(sample_hg, 6, 4, float pdf = 0.f; W(o, sample_hg(V(a), a[3], a[4], a[5], &pdf)); o[3] = pdf),
    K(pdf_hg, 7, 1, o[0] = pdf_hg(V(a), V(a + 3), a[6])),
    // -------------------------------------------------------------- material
    K(validate_material, 8, 3, const MaterialCheck c = validate(material_at(a)); o[0] = float(int(c.field));
      o[1] = float(c.channel); o[2] = c.value),
    K(compute_coefficients, 11, 18,
      const SubsurfaceCoefficients k =
          compute_coefficients(material_at(a), albedo_map_for(a[9], a[7], a[10]), ProfileAlbedo(int(a[8])));
      W(o, k.sigma_s); W(o + 3, k.sigma_a); W(o + 6, k.sigma_t); W(o + 9, k.albedo); W(o + 12, k.mfp);
      W(o + 15, k.surface_albedo)),
    K(kulla_conty_s, 1, 1, o[0] = kulla_conty_s(a[0])),
    K(single_scattering_albedo, 2, 1, o[0] = single_scattering_albedo(a[0], a[1])),
    K(transmission_color_from_albedo, 2, 1, o[0] = transmission_color_from_albedo(a[0], a[1])),
    K(kulla_conty_color, 1, 1, o[0] = kulla_conty_color(a[0])),
    K(albedo_map_single_scattering_albedo, 4, 1, o[0] = albedo_map_for(a[2], a[1], a[3]).single_scattering_albedo(a[0])),
    K(albedo_map_color, 4, 1, o[0] = albedo_map_for(a[2], a[1], a[3]).color(a[0])),
    K(thin_slab_kappa, 5, 2,
      const ThinSlabKappa k = thin_slab_kappa(thin_slab_table_for(a[3], a[1]), a[0], a[1], a[2], a[4]);
      o[0] = k.R; o[1] = k.T),
    K(slab_extrapolation, 1, 1, o[0] = slab_extrapolation(a[0])),
    K(slab_spread, 12, 3,
      const SubsurfaceCoefficients k = compute_coefficients(material_at(a), albedo_map_for(a[8], a[7]));
      W(o, make_slab_spread(k, slab_extrapolation(a[8]), a[9], a[10]).eval(a[11]))),
    K(slab_spread_mass_within, 12, 3,
      const SubsurfaceCoefficients k = compute_coefficients(material_at(a), albedo_map_for(a[8], a[7]));
      W(o, make_slab_spread(k, slab_extrapolation(a[8]), a[9], a[10]).mass_within(a[11]))),
    K(sample_slab_spread_radius, 14, 1,
      const SubsurfaceCoefficients k = compute_coefficients(material_at(a), albedo_map_for(a[8], a[7]));
      o[0] = make_slab_spread(k, slab_extrapolation(a[8]), a[9], a[10]).sample_radius(int(a[11]), a[12], a[13])),
    K(surface_albedo_from_coefficients, 2, 1, o[0] = surface_albedo_from_coefficients(a[0], a[1])),
    K(profile_length_factor, 3, 1, o[0] = make_profile_length_row(a[2], a[1]).factor(a[0])),
    // -------------------------------------------------------------- profile
    K(burley_scaling_factor, 2, 1, o[0] = burley_scaling_factor(a[0], ProfileFit(int(a[1])))),
    K(burley_d, 3, 1, o[0] = burley_d(a[0], a[1], ProfileFit(int(a[2])))),
    K(burley_profile, 3, 1, o[0] = burley_profile(a[0], a[1], a[2])),
    K(pdf_burley, 2, 1, o[0] = pdf_burley(a[0], a[1])),
    K(burley_cdf, 2, 1, o[0] = burley_cdf(a[0], a[1])),
    K(sample_burley, 2, 1, o[0] = sample_burley(a[0], a[1])),
    K(burley_quantile, 2, 1, o[0] = burley_quantile(a[0], a[1])),
    K(pdf_burley_truncated, 3, 1, o[0] = pdf_burley_truncated(a[0], a[1], a[2])),
    K(sample_burley_truncated, 3, 1, o[0] = sample_burley_truncated(a[0], a[1], a[2])),
    K(single_scattering_profile, 4, 1, o[0] = single_scattering_profile(a[0], a[1], a[2], a[3])),
    K(single_scattering_integral, 2, 1, o[0] = single_scattering_integral(a[0], a[1])),
    K(single_scattering_profile_tabulated, 4, 1, o[0] = single_scattering_profile(a[0], a[1], a[2], table_for(a[3]))),
    K(single_scattering_at_incidence, 3, 1, o[0] = single_scattering_at_incidence(a[0], a[1], a[2])),
    K(single_scattering_diffuse_scale, 1, 1, o[0] = single_scattering_diffuse_scale(a[0])),
    K(diffusion_profile, kProfileCols, 10, const DiffusionProfile p = profile_at(a); W(o, p.A); W(o + 3, p.d);
      W(o + 6, p.channel_prob); o[9] = p.r_max),
    K(eval_profile, kProfileCols + 1, 3, W(o, eval_profile(profile_at(a), a[kProfileCols]))),
    K(pdf_profile_radius, kProfileCols + 1, 1, o[0] = pdf_profile_radius(profile_at(a), a[kProfileCols])),
    K(pdf_profile_area, kProfileCols + 1, 1, o[0] = pdf_profile_area(profile_at(a), a[kProfileCols])),
    K(sample_profile, kProfileCols + 3, 7,
      const ProfileSample s = sample_profile(profile_at(a), a[kProfileCols], a[kProfileCols + 1], a[kProfileCols + 2]);
      o[0] = s.r; o[1] = s.phi; o[2] = s.pdf_area; W(o + 3, s.weight); o[6] = float(s.channel)),
    // -------------------------------------------------------------- probe
    K(sample_probe, kProbeCols + 4, 13, const DiffusionProfile p = profile_at(a);
      const ProbeFrame f = probe_frame_at(a, p); const float* u = a + kProbeCols;
      const ProbeRay r = sample_probe(f, p, u[0], u[1], u[2], u[3]); W(o, r.origin); W(o + 3, r.dir);
      o[6] = r.t_max; W(o + 7, r.disk_point); o[10] = r.r; o[11] = float(r.axis); o[12] = float(r.channel)),
    K(pdf_probe_hit, kProbeCols + 6, 1, const DiffusionProfile p = profile_at(a);
      o[0] = pdf_probe_hit(probe_frame_at(a, p), p, V(a + kProbeCols), V(a + kProbeCols + 3))),
    K(probe_hit_weight, kProbeCols + 6, 3, const DiffusionProfile p = profile_at(a);
      W(o, probe_hit_weight(probe_frame_at(a, p), p, V(a + kProbeCols), V(a + kProbeCols + 3)))),
    // -------------------------------------------------------------- bssrdf / boundary
    K(boundary_entry_weight, 3, 1, o[0] = boundary_at(a + 1).entry_weight(a[0])),
    K(boundary_exit_weight, 3, 1, o[0] = boundary_at(a + 1).exit_weight(a[0])),
    K(eval_bssrdf, 9, 3, W(o, eval_bssrdf(V(a), V(a + 3), a[6], boundary_at(a + 7)))),
    // -------------------------------------------------------------- transmission
    K(sample_refraction_diffuse, 10, 8,
      const RefractionSample s = sample_refraction_diffuse(V(a), V(a + 3), a[6], a[7], boundary_at(a + 8));
      W(o, s.dir); o[3] = s.pdf; W(o + 4, s.weight); o[7] = s.valid ? 1.f : 0.f),
    K(pdf_refraction_diffuse, 6, 1, o[0] = pdf_refraction_diffuse(V(a), V(a + 3))),
    K(sample_refraction_specular, 7, 8, const RefractionSample s = sample_refraction_specular(V(a), V(a + 3), a[6]);
      W(o, s.dir); o[3] = s.pdf; W(o + 4, s.weight); o[7] = s.valid ? 1.f : 0.f),
    K(beer_lambert, 4, 3, W(o, beer_lambert(V(a), a[3]))),
    K(eval_transmission, 13, 3,
      W(o, eval_transmission(V(a), V(a + 3), a[6], V(a + 7), a[10], boundary_at(a + 11)))),
    // -------------------------------------------------------------- single scattering
    K(sample_distance, 9, 3, const DistanceSample s = sample_distance(V(a), a[3], V(a + 4), a[7], a[8]);
      o[0] = s.t; o[1] = s.pdf; o[2] = float(s.channel)),
    K(pdf_distance, 8, 1, o[0] = pdf_distance(V(a), a[3], V(a + 4), a[7])),
    K(sample_distance_two_sided, 10, 3,
      const DistanceSample s = sample_distance_two_sided(V(a), a[3], V(a + 4), a[7], a[8], a[9]);
      o[0] = s.t; o[1] = s.pdf; o[2] = float(s.channel)),
    K(pdf_distance_two_sided, 8, 1, o[0] = pdf_distance_two_sided(V(a), a[3], V(a + 4), a[7])),
    K(sample_distance_segment, 10, 3,
      const DistanceSample s = sample_distance_segment(V(a), a[3], V(a + 4), a[7], a[8], a[9]);
      o[0] = s.t; o[1] = s.pdf; o[2] = float(s.channel)),
    K(pdf_distance_segment, 8, 1, o[0] = pdf_distance_segment(V(a), a[3], V(a + 4), a[7])),
    K(single_scattering_weight, 10, 3, W(o, single_scattering_weight(V(a), V(a + 3), a[6], a[7], a[8], a[9]))),
    K(roulette_reach, 7, 1, o[0] = roulette_reach(V(a), V(a + 3), a[6])),
    K(roulette_boost, 2, 1, o[0] = roulette_boost(a[0], a[1])),
    K(eval_single_scattering, 12, 3,
      W(o, eval_single_scattering(V(a), V(a + 3), V(a + 6), a[9], boundary_at(a + 10)))),
};
#undef K

}  // namespace

const std::map<std::string, Kernel>& kernel_table() { return kTable; }

}  // namespace rtsss::py
