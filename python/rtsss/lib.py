"""The rtsss material library, vectorised over numpy arrays.

Every function here calls one function of the C++ headers (``include/rtsss``)
once per element (methods and structs are flattened: ``ggx_D`` is
``GGX::D``, ``diffusion_profile`` is ``make_diffusion_profile``,
``boundary_entry_weight`` is ``SubsurfaceBoundary::entry_weight``), so what you test or prototype in Python is exactly what
runs in a renderer, on the CPU or the GPU. Arguments broadcast against each
other like numpy ufunc arguments; vector and RGB arguments have a trailing
axis of length 3. Computation is in float32, as in the library.

Conventions (see docs/library.md): directions are unit vectors; ``wo``/``wi``
point away from the surface; ``dir`` is a propagation direction; local
shading coordinates have the normal along +z; normals point out of the
volume; lengths are in scene units; ``eta`` is the ior of the volume relative
to the outside.

Invalid parameters raise ``ValueError`` naming the parameter and value.
"""

from __future__ import annotations

import numpy as np

from . import _core
from ._vectorize import (Arg, _fmt, anisotropy, boolean, cosine, enum, finite, ior_range, make, nonnegative,
                         nonnegative_or_inf, open_unit_interval, positive, positive_or_inf, unit_interval)

__all__ = []  # filled in by _def

# Enum names (name -> value) and the material check's wording: from the C++ (one place each).
_NAMES = _core.enum_names()
FITS = {n: i for i, n in enumerate(_NAMES["profile_fit"])}
PROFILE_ALBEDO = {n: i for i, n in enumerate(_NAMES["profile_albedo"])}
PROBE_KERNELS = {n: i for i, n in enumerate(_NAMES["probe_kernel"])}
_FIELD_NAMES = dict(enumerate(_NAMES["material_field"]))
_FIELD_EXPECTED = dict(enumerate(_NAMES["material_field_expected"]))


def _def(name, args, outputs, doc, **kw):
    fn = make(name, args, outputs, doc, **kw)
    globals()[name] = fn
    __all__.append(name)
    return fn


def _u(name):
    return Arg(name, 1, unit_interval)


def _v(name, check=finite):
    return Arg(name, 3, check)


def _s(name, check=finite, **kw):
    return Arg(name, 1, check, **kw)


# ------------------------------------------------------------------ material validation
MATERIAL = [_v("transmission_color", None), _v("scattering_color", None), _s("scale", None),
            _s("anisotropy", None)]


def validate_material(transmission_color, scattering_color, scale, anisotropy):
    """Raises ValueError naming the first out-of-range material parameter
    (checked by the C++ ``rtsss::validate``), e.g.
    ``scattering_color[1] = -0.5 is out of range: expected finite, > 0``."""
    from ._vectorize import pack
    x, batch = pack("validate_material", MATERIAL, [transmission_color, scattering_color, scale, anisotropy])
    y = _core.call("validate_material", x)
    bad = np.nonzero(y[:, 0])[0]
    if bad.size:
        field, channel, value = int(y[bad[0], 0]), int(y[bad[0], 1]), y[bad[0], 2]
        name = _FIELD_NAMES[field] + (f"[{channel}]" if channel >= 0 else "")
        where = f" (element {np.unravel_index(bad[0], batch)})" if batch else ""
        given = [transmission_color, scattering_color, scale, anisotropy][field - 1] if field >= 1 else None
        shown, note = _fmt(value), ""
        if not batch and given is not None:   # the value as given; the C++ check sees it in float32
            g = np.asarray(given, dtype=np.float64).reshape(-1)
            g = g[channel if channel >= 0 and g.size > 1 else 0]
            if g != np.float64(value) and not (np.isnan(g) and np.isnan(value)):
                shown, note = repr(float(g)), f" ({_fmt(value)} in float32, as the renderer reads it)"
        raise ValueError(f"{name} = {shown} is out of range{where}: expected {_FIELD_EXPECTED[field]}{note}")


__all__.append("validate_material")


def _check_material(values):
    validate_material(values["transmission_color"], values["scattering_color"], values["scale"],
                      values["anisotropy"])


PROFILE = MATERIAL + [
    Arg("fit", 1, None, enum("fit", FITS), default="diffuse_transmission_mfp"),
    Arg("subtract_single_scattering", 1, None, boolean, default=False),
    Arg("quantile", 1, open_unit_interval, default=0.999),
    Arg("r_max", 1, nonnegative, default=0.0),
    # the interface the colour is defined under (compute_coefficients), and that widens the profile
    # (profile_length.h)
    Arg("ior", 1, ior_range, default=1.0),
]
PROBE = PROFILE + [
    Arg("kernel", 1, None, enum("kernel", PROBE_KERNELS), default="normal"),
    _v("p"), _v("ng"), Arg("to_camera", 3, finite, default=(0.0, 0.0, 1.0)),
]
BOUNDARY = [Arg("eta", 1, positive, default=1.4), Arg("fresnel", 1, None, boolean, default=False)]
_MAT = dict(pre=_check_material)

# ------------------------------------------------------------------ sampling
_def("sample_cosine_hemisphere", [_u("u1"), _u("u2")], [("w", 3)],
     "Cosine-weighted direction around +z (Malley's method). pdf: pdf_cosine_hemisphere(w.z).")
_def("pdf_cosine_hemisphere", [_s("cos_theta")], [("pdf", 1)], "cos/pi for cos > 0, else 0 (per steradian).")
_def("sample_uniform_sphere", [_u("u1"), _u("u2")], [("w", 3)], "Uniform direction; pdf 1/(4 pi).")
_def("sample_exponential", [_u("u"), _s("a", positive)], [("x", 1)], "Exponential of rate a: -log(1-u)/a.")
_def("pdf_exponential", [_s("x"), _s("a", positive)], [("pdf", 1)], "a exp(-a x) for x >= 0.")
_def("invert_exponential_sample", [_s("x"), _s("a", positive)], [("u", 1)], "The u that sample_exponential maps to x.")
_def("sample_truncated_exponential", [_u("u"), _s("a", positive), _s("L", positive_or_inf)], [("x", 1)],
     "Exponential of rate a truncated to [0, L] (L may be inf).")
_def("pdf_truncated_exponential", [_s("x"), _s("a", positive), _s("L", positive_or_inf)], [("pdf", 1)],
     "a exp(-a x) / (1 - exp(-a L)) on [0, L].")
_def("sample_discrete3", [_v("weights", nonnegative), _u("u")], [("index", 1), ("prob", 1), ("u_reused", 1)],
     "Picks one of three indices with probability proportional to weights; returns the index, its probability "
     "and the rescaled sample for reuse.", ints=("index",))
_def("frame_from_normal", [_v("n")], [("t", 3), ("b", 3)],
     "Orthonormal tangent and bitangent for unit normal n (Duff et al. 2017).")

# ------------------------------------------------------------------ fresnel
_def("fresnel_dielectric", [_s("cos_i", cosine), _s("eta", positive)], [("F", 1)],
     "Exact unpolarised Fresnel reflectance. cos_i < 0 means arrival from inside (eta flipped). 1 under TIR.")
_def("fresnel_f0", [_s("eta", positive)], [("F0", 1)], "((eta-1)/(eta+1))^2.")
_def("fresnel_schlick", [_s("f0", unit_interval), _s("cos_i", cosine)], [("F", 1)],
     "Schlick's approximation F0 + (1-F0)(1-|cos|)^5.")
_def("fresnel_diffuse_transmittance", [_s("eta", positive)], [("T_d", 1)],
     "Cosine-weighted hemispherical Fresnel transmittance 1 - 2 F1(eta) for light arriving from the normal's side.")
_def("refract", [_v("wi"), _v("n"), _s("eta", positive)], [("wt", 3), ("valid", 1)],
     "Refracts wi (away from the surface, on n's side) with eta = n_t/n_i; valid is False under TIR.")

# ------------------------------------------------------------------ lambert
_def("eval_lambert_reflection", [_v("albedo", nonnegative), _v("wo"), _v("wi")], [("f", 3)],
     "albedo/pi when wo and wi are both above the surface (local frame).")
_def("pdf_lambert_reflection", [_v("wo"), _v("wi")], [("pdf", 1)], "cos(wi)/pi above the surface.")
_def("sample_lambert_reflection", [_v("wo"), _u("u1"), _u("u2")], [("wi", 3)], "Cosine-distributed wi on wo's side.")
_def("eval_lambert_transmission", [_v("transmittance", nonnegative), _v("wo"), _v("wi")], [("f", 3)],
     "transmittance/pi when wo and wi are on opposite sides.")
_def("pdf_lambert_transmission", [_v("wo"), _v("wi")], [("pdf", 1)], "|cos(wi)|/pi on the side opposite wo.")
_def("sample_lambert_transmission", [_v("wo"), _u("u1"), _u("u2")], [("wi", 3)],
     "Cosine-distributed wi on the side opposite wo.")

# ------------------------------------------------------------------ microfacet
_ax = [_s("alpha_x", positive), _s("alpha_y", positive)]
_def("roughness_to_alpha", [_s("roughness", nonnegative)], [("alpha", 1)], "alpha = roughness^2 (>= 1e-4).")
_def("ggx_D", _ax + [_v("wm")], [("D", 1)], "GGX normal distribution, per steradian of wm; int D cos = 1.")
_def("ggx_lambda", _ax + [_v("w")], [("lambda_", 1)], "Smith Lambda for GGX.")
_def("ggx_G1", _ax + [_v("w")], [("G1", 1)], "Smith masking 1/(1+Lambda).")
_def("ggx_G", _ax + [_v("wo"), _v("wi")], [("G", 1)], "Height-correlated masking-shadowing.")
_def("ggx_D_visible", _ax + [_v("w"), _v("wm")], [("pdf", 1)],
     "Visible-normal density G1(w) max(0, w.wm) D(wm) / |w.z|, per steradian of wm.")
_def("sample_ggx_visible_normal", _ax + [_v("w"), _u("u1"), _u("u2")], [("wm", 3)],
     "Samples wm from ggx_D_visible(w, .) (Heitz 2018).")
_def("eval_ggx_reflection", _ax + [_s("eta", positive), _v("wo"), _v("wi")], [("f", 1)],
     "Rough dielectric reflection D G F / (4 cos_o cos_i) with exact Fresnel.")
_def("pdf_ggx_reflection", _ax + [_v("wo"), _v("wi")], [("pdf", 1)], "pdf of sample_ggx_reflection per steradian.")
_def("sample_ggx_reflection", _ax + [_v("wo"), _u("u1"), _u("u2")], [("wi", 3), ("pdf", 1), ("valid", 1)],
     "Reflects wo about a sampled visible normal; valid is False below the horizon.")
_eta = _s("eta", positive)
_def("eval_ggx_dielectric", _ax + [_eta, _v("wo"), _v("wi")], [("f", 1)],
     "The rough dielectric interface, reflection and transmission (Walter 2007); z on the outside, "
     "eta = n_in / n_out; transmission without the radiance factor 1/eta'^2.")
_def("pdf_ggx_dielectric", _ax + [_eta, _v("wo"), _v("wi")], [("pdf", 1)],
     "pdf of sample_ggx_dielectric per steradian (either hemisphere).")
_def("ggx_dielectric_albedo", _ax + [_eta, _s("cos_o", cosine), Arg("n", 1, positive, default=16)], [("E", 1)],
     "Directional albedo (reflection + refraction) of the GGX dielectric from cos_o > 0, by n x n midpoint "
     "quadrature over visible normals: 1 when smooth, less where single scattering drops light.")
_def("sample_ggx_dielectric", _ax + [_eta, _v("wo"), _u("u1"), _u("u2"), _u("u_lobe")],
     [("wi", 3), ("pdf", 1), ("weight", 1), ("reflected", 1), ("valid", 1), ("delta", 1)],
     "A visible normal from wo, then reflection with probability F, else refraction; weight = f |cos| / pdf; "
     "eta = 1 passes straight through (delta).")

_def("ggx_dielectric_albedo_split", _ax + [_eta, _s("cos_o", cosine), Arg("n", 1, positive, default=16)],
     [("R", 1), ("T", 1)],
     "ggx_dielectric_albedo split into the reflected part R and the transmitted part T.")

# ------------------------------------------------------------------ microsurface
_seed = Arg("seed", 1, nonnegative, default=0)
_def("ggx_lambda_signed", _ax + [_v("w")], [("lambda_", 1)],
     "Smith Lambda extended below the horizon: -1 - Lambda(-w) for w.z < 0.")
_def("sample_ggx_visible_normal_any", _ax + [_v("w"), _u("u1"), _u("u2")], [("wm", 3)],
     "A visible normal from w on either side of the horizon, of density max(0, w.wm) D(wm) / "
     "((1 + lambda_signed(w)) w.z) (spherical caps, Dupuy and Benyoub 2023).")
_def("microsurface_dielectric_walk", _ax + [_eta, _v("wo"), _seed, Arg("stream", 1, nonnegative, default=0),
                                            Arg("max_order", 1, positive, default=256)],
     [("w", 3), ("order", 1), ("transmitted", 1)],
     "One random walk of light from wo (wo.z > 0) on the GGX dielectric microsurface (Heitz et al. 2016): "
     "the exit direction, the number of bounces (0: cut off at max_order) and whether it was transmitted.")
_def("microsurface_dielectric_split", _ax + [_eta, _s("cos_o", cosine), Arg("n", 1, positive), _seed,
                                             Arg("max_order", 1, positive, default=256)],
     [("R1", 1), ("R2", 1), ("T1", 1), ("T2", 1), ("lost", 1)],
     "Fractions of n microsurface walks from cos_o reflected (R) or transmitted (T) at the first bounce (1) or "
     "after more (2), and cut off (lost).")
_def("rough_interface_scales", _ax + [_eta, _s("cos_o", cosine), Arg("walks", 1, positive), _seed,
                                      Arg("n", 1, positive, default=128)],
     [("reflect", 1), ("transmit", 1)],
     "Factors for the single-scattering reflection and transmission lobes that give each the energy the whole "
     "microsurface reflects (R_ss + R2) or transmits (the rest); the random walk's rough_dielectric interface.")

# ------------------------------------------------------------------ phase
_g = Arg("g", 1, anisotropy)
_def("eval_hg", [_s("cos_theta", cosine), _g], [("p", 1)],
     "Henyey-Greenstein phase function; theta between propagation directions, g > 0 forward.")
_def("sample_hg_cos_theta", [_u("u"), _g], [("cos_theta", 1)],
     "Inverse-CDF sample of cos theta (accurate to ~3e-7 for every g).")
_def("sample_hg", [_v("dir_in"), _g, _u("u1"), _u("u2")], [("dir_out", 3), ("pdf", 1)],
     "Samples a scattered propagation direction around dir_in; pdf = eval_hg.")
_def("pdf_hg", [_v("dir_in"), _v("dir_out"), _g], [("pdf", 1)], "eval_hg(dot(dir_in, dir_out), g).")

# ------------------------------------------------------------------ material
_ior = Arg("ior", 1, ior_range, default=1.0)
_map_roughness = Arg("roughness", 1, unit_interval, default=0.0)
_def("compute_coefficients", MATERIAL + [Arg("profile_albedo", 1, None, enum("profile_albedo", PROFILE_ALBEDO),
                                             default="transmission_color"), _ior, _map_roughness],
     [("sigma_s", 3), ("sigma_a", 3), ("sigma_t", 3), ("albedo", 3), ("mfp", 3), ("surface_albedo", 3)],
     "Material parameters -> volume coefficients, the albedo from the boundary-aware map of the material's "
     "interface of index ior (1: none, or the diffuse interface) and GGX roughness (0: smooth; docs/theory.md §2); mfp = scale * "
     "scattering_color; sigma_t = 1/mfp. albedo is the single-scattering albedo, surface_albedo the "
     "profile's multiple-scattering albedo.", **_MAT)
_def("kulla_conty_s", [_s("c", unit_interval)], [("s", 1)], "s(c) of the Kulla-Conty albedo inversion.")
_def("kulla_conty_color", [_s("s", unit_interval)], [("c", 1)], "Inverse of kulla_conty_s.")
_def("single_scattering_albedo", [_s("c", unit_interval), _g], [("alpha", 1)],
     "Kulla-Conty's fit for an index-matched boundary: (1 - s^2) / (1 - g s^2) with s = kulla_conty_s(c).")
_def("transmission_color_from_albedo", [_s("alpha", unit_interval), _g], [("c", 1)],
     "Inverse of single_scattering_albedo.")
_def("albedo_map_single_scattering_albedo", [_s("c", unit_interval), _g, _ior, _map_roughness], [("alpha", 1)],
     "The boundary-aware map (AlbedoMap, make_albedo_map(ior, g, roughness)): the single-scattering albedo whose "
     "thick slab behind an interface of index ior and GGX roughness (0: smooth) shows colour "
     "c = (URU - R_s) / (1 - R_s).")
_def("albedo_map_color", [_s("alpha", unit_interval), _g, _ior, _map_roughness], [("c", 1)],
     "Inverse of albedo_map_single_scattering_albedo.")
_def("thin_slab_kappa", [_s("alpha", unit_interval), _g, _s("tau", nonnegative_or_inf), _ior,
                         Arg("mu", 1, unit_interval, default=0.0)], [("kappa_R", 1), ("kappa_T", 1)],
     "The thin-slab correction (thin_slab.h): of the multiply scattered light a half-space reflects, the fraction "
     "a slab of optical thickness tau (inf: the half-space) reflects, and the fraction it transmits, under a smooth "
     "interface of index ior; mu = 0 diffuse light, else a beam inside at cosine mu (the refracted view; clamped "
     "to [mu_c + 0.1 (1 - mu_c), 1], mu_c the critical cosine).")
_def("slab_extrapolation", [_ior], [("zb_over_D", 1)],
     "The diffusion boundary's extrapolation z_b / D = 2 (1 + F_dr) / (1 - F_dr) of an interface of index ior "
     "(slab_spread.h): 2 without one.")
_def("slab_spread", MATERIAL + [_ior, _s("thickness", positive), _s("rho", positive), _s("r", nonnegative)],
     [("T", 3)],
     "Where a slab of the material, of that thickness, behind an interface of index ior, lets out the light it "
     "carries through (slab_spread.h): the density per unit area of the far face at distance r from the axis, "
     "normalised over the disk of radius rho.", **_MAT)
_def("slab_spread_mass_within", MATERIAL + [_ior, _s("thickness", positive), _s("rho", positive),
                                            _s("r", nonnegative)], [("share", 3)],
     "The share of slab_spread's density (normalised over the disk of radius rho) within radius r of the axis, in "
     "closed form (SlabSpread::mass_within): 1 at r = rho.", **_MAT)
_def("sample_slab_spread_radius", MATERIAL + [_ior, _s("thickness", positive), _s("rho", positive),
                                              Arg("channel", 1, None, enum("channel", {"r": 0, "g": 1, "b": 2})),
                                              _u("u"), _s("rho_within", positive)], [("r", 1)],
     "A distance from the axis drawn from channel's slab_spread density (normalised over the disk of radius rho) "
     "restricted to the disk of radius rho_within <= rho (SlabSpread::sample_radius): slab_spread_mass_within(r) = "
     "u slab_spread_mass_within(rho_within).", **_MAT)
_def("profile_length_factor", [Arg("c", 1, unit_interval), _g, _ior], [("factor", 1)],
     "How much wider than the Christensen-Burley fit's d the profile of colour c is behind a dielectric of index "
     "ior (profile_length.h: the searchlight walk's mean exit radius behind it over the same without; 1 at ior 1).")
_def("surface_albedo_from_coefficients", [_s("sigma_a", nonnegative), _s("sigma_t", positive)], [("A", 1)],
     "RTXCR's fit 0.88 (1 - q) / (1 + 1.5535 q), q = sqrt(sigma_a / sigma_t).")

# ------------------------------------------------------------------ profile
_fit = Arg("fit", 1, None, enum("fit", FITS), default="perpendicular_mfp")
_def("burley_scaling_factor", [_s("A", unit_interval), _fit], [("s", 1)], "Christensen-Burley scaling fit s(A).")
_def("burley_d", [_s("length", positive), _s("A", unit_interval), _fit], [("d", 1)], "d = length / s(A).")
_def("burley_profile", [_s("r", nonnegative), _s("A", unit_interval), _s("d", positive)], [("R", 1)],
     "R(r) = A (exp(-r/d) + exp(-r/3d)) / (8 pi d r), per unit area.")
_def("pdf_burley", [_s("r"), _s("d", positive)], [("pdf", 1)], "Radial density (exp(-r/d) + exp(-r/3d)) / 4d.")
_def("burley_cdf", [_s("r"), _s("d", positive)], [("cdf", 1)], "1 - exp(-r/d)/4 - 3 exp(-r/3d)/4.")
_def("sample_burley", [_u("u"), _s("d", positive)], [("r", 1)], "Exact mixture sample of pdf_burley.")
_def("burley_quantile", [_u("q"), _s("d", positive)], [("r", 1)], "Inverse CDF (Newton).")
_def("pdf_burley_truncated", [_s("r"), _s("d", positive), _s("r_max", positive)], [("pdf", 1)],
     "pdf_burley / burley_cdf(r_max) on [0, r_max].")
_def("sample_burley_truncated", [_u("u"), _s("d", positive), _s("r_max", positive)], [("r", 1)],
     "Exact sample of the radial density truncated to [0, r_max].")
_def("single_scattering_profile", [_s("r", nonnegative), _s("sigma_t", positive), _s("alpha", unit_interval), _g],
     [("R1", 1)], "Single-scattering radial exitance of a normal pencil beam into an index-matched half-space.")
_def("single_scattering_integral", [_s("rho", nonnegative), _g], [("J", 1)],
     "The dimensionless integral J(rho; g) of the single-scattering profile: R1(r) = alpha sigma_t J(sigma_t r) / r.")
_def("single_scattering_profile_tabulated",
     [_s("r", nonnegative), _s("sigma_t", positive), _s("alpha", unit_interval), _g], [("R1", 1)],
     "single_scattering_profile from the renderer's SingleScatteringTable (built once per g).")
_def("single_scattering_at_incidence", [_s("mu_i", unit_interval), _g, Arg("eta", 1, ior_range, default=1.0)],
     [("T", 1)],
     "Total single scattering of a half-space per unit albedo for entry direction cosine mu_i (HG phase); with "
     "eta > 1, only what leaves through a smooth interface of that index (1 - F from inside).")
_def("single_scattering_diffuse_scale", [_g], [("scale", 1)],
     "Single scattering under diffuse entry relative to normal incidence (4/3 for g = 0).")
_def("diffusion_profile", PROFILE, [("A", 3), ("d", 3), ("channel_prob", 3), ("r_max", 1)],
     "The RGB profile a material gets: albedo, shape, channel probabilities and sampling radius.", **_MAT)
_def("eval_profile", PROFILE + [_s("r", nonnegative)], [("R", 3)],
     "The material's profile at distance r (single scattering subtracted if asked).", **_MAT)
_def("pdf_profile_radius", PROFILE + [_s("r")], [("pdf", 1)], "Channel-mixture radial density of sample_profile.",
     **_MAT)
_def("pdf_profile_area", PROFILE + [_s("r")], [("pdf", 1)], "pdf_profile_radius / (2 pi r).", **_MAT)
_def("sample_profile", PROFILE + [_u("u_channel"), _u("u_radius"), _u("u_phi")],
     [("r", 1), ("phi", 1), ("pdf_area", 1), ("weight", 3), ("channel", 1)],
     "Samples a disk point: weight = eval_profile(r) / pdf_area.", ints=("channel",), **_MAT)

# ------------------------------------------------------------------ probe
_def("sample_probe", PROBE + [_u("u_axis"), _u("u_channel"), _u("u_radius"), _u("u_phi")],
     [("origin", 3), ("dir", 3), ("t_max", 1), ("disk_point", 3), ("r", 1), ("axis", 1), ("channel", 1)],
     "Samples a probe segment for shading point p with geometric normal ng.", ints=("axis", "channel"), **_MAT)
_def("pdf_probe_hit", PROBE + [_v("q"), _v("n_q")], [("pdf", 1)],
     "Area density of finding surface point q (normal n_q) with the probe strategy (MIS over axes).", **_MAT)
_def("probe_hit_weight", PROBE + [_v("q"), _v("n_q")], [("weight", 3)],
     "eval_profile(|q - p|) / pdf_probe_hit: the weight of one probe hit.", **_MAT)

# ------------------------------------------------------------------ bssrdf
_def("boundary_entry_weight", [_s("cos_i", cosine)] + BOUNDARY, [("w", 1)],
     "W_in: 1, or (1 - F(cos_i)) / T_d(eta) with fresnel.")
_def("boundary_exit_weight", [_s("cos_o", cosine)] + BOUNDARY, [("w", 1)], "W_out: 1, or 1 - F(cos_o) with fresnel.")
_def("eval_bssrdf", [_v("hit_weight"), _v("light_over_pdf"), _s("cos_i", cosine)] + BOUNDARY, [("L", 3)],
     "hit_weight * Li/pdf * cos_i * W_in(cos_i) / pi.")

# ------------------------------------------------------------------ transmission
_def("sample_refraction_diffuse", [_v("n"), _v("wo"), _u("u1"), _u("u2")] + BOUNDARY,
     [("dir", 3), ("pdf", 1), ("weight", 3), ("valid", 1)],
     "Cosine-lobe direction into the volume (around -n), with its pdf and weight.")
_def("pdf_refraction_diffuse", [_v("n"), _v("dir")], [("pdf", 1)], "pdf of sample_refraction_diffuse.")
_def("sample_refraction_specular", [_v("n"), _v("wo"), _s("eta", positive)],
     [("dir", 3), ("pdf", 1), ("weight", 3), ("valid", 1)],
     "Smooth dielectric refraction of wo (delta lobe), weight 1 - F.")
_def("beer_lambert", [_v("sigma_t", nonnegative), _s("dist", nonnegative)], [("T", 3)], "exp(-sigma_t dist).")
_def("eval_transmission", [_v("entry"), _v("sigma_t", nonnegative), _s("thickness", nonnegative),
                           _v("light_over_pdf"), _s("cos_b", cosine)] + BOUNDARY, [("L", 3)],
     "Boundary term: entry * exp(-sigma_t thickness) * Li/pdf * cos_b * W_in(cos_b) / pi.")

# ------------------------------------------------------------------ single scattering
_def("sample_distance", [_v("sigma_t", positive), _s("L", positive_or_inf), _v("channel_weights", nonnegative),
                         _u("u_channel"), _u("u")], [("t", 1), ("pdf", 1), ("channel", 1)],
     "Truncated-exponential distance along the ray, channel picked by weight, mixture pdf.", ints=("channel",))
_def("pdf_distance", [_v("sigma_t", positive), _s("L", positive_or_inf), _v("channel_weights", nonnegative),
                      _s("t")], [("pdf", 1)], "Mixture density of sample_distance.")
_def("sample_distance_two_sided", [_v("sigma_t", positive), _s("L", positive), _v("channel_weights", nonnegative),
                                   _u("u_channel"), _u("u_side"), _u("u")], [("t", 1), ("pdf", 1), ("channel", 1)],
     "Half from the start, half from the end of [0, L] (t = L - x); mixture pdf.", ints=("channel",))
_def("pdf_distance_two_sided", [_v("sigma_t", positive), _s("L", positive), _v("channel_weights", nonnegative),
                                _s("t")], [("pdf", 1)], "Mixture density of sample_distance_two_sided.")
_def("sample_distance_segment", [_v("sigma_t", positive), _s("L", positive_or_inf),
                                 _v("channel_weights", nonnegative), _u("u_channel"), _u("u_side"), _u("u")],
     [("t", 1), ("pdf", 1), ("channel", 1)],
     "Two-sided on [0, L] for a finite L, one-sided along the ray for L = inf (no far side).", ints=("channel",))
_def("pdf_distance_segment", [_v("sigma_t", positive), _s("L", positive_or_inf), _v("channel_weights", nonnegative),
                              _s("t")], [("pdf", 1)], "Density of sample_distance_segment.")
_def("single_scattering_weight", [_v("sigma_s", nonnegative), _v("sigma_t", nonnegative), _s("t", nonnegative),
                                  _s("h", nonnegative), _s("pdf_t", nonnegative),
                                  Arg("phase_over_pdf", 1, nonnegative, default=1.0)], [("w", 3)],
     "sigma_s exp(-sigma_t (t + h)) phase_over_pdf / pdf_t.")
_def("roulette_reach", [_v("w0", nonnegative), _v("sigma_t", nonnegative), _s("cut", nonnegative)], [("h", 1)],
     "Russian roulette's reach (single_scattering.h, docs/theory.md §7.5): the largest h with max_c w0_c "
     "exp(-sigma_t_c h) >= cut; negative where no channel reaches the cut at h = 0, inf where such a channel has "
     "no extinction.")
_def("roulette_boost", [_s("w", nonnegative), _s("tau", nonnegative)], [("boost", 1)],
     "1 / min(1, w / tau) for 0 < w < tau, else 1: what a sample of largest channel w that lived through the "
     "roulette is multiplied by.")
_def("eval_single_scattering", [_v("entry"), _v("path_weight"), _v("light_over_pdf"), _s("cos_e", cosine)]
     + BOUNDARY, [("L", 3)], "entry * path_weight * Li/pdf * cos_e * W_in(cos_e) / pi.")


def pcg32_floats(seed: int, pixel: int, sample: int, count: int) -> np.ndarray:
    """The first `count` floats of the counter-based stream for (seed, pixel, sample)."""
    for name, v in (("seed", seed), ("pixel", pixel), ("sample", sample), ("count", count)):
        if int(v) < 0:
            raise ValueError(f"{name} = {v} is out of range: expected >= 0")
    return _core.pcg32_floats(int(seed), int(pixel), int(sample), int(count))


__all__.append("pcg32_floats")


# ------------------------------------------------------------------ names before 0.2
# The naming scheme: sample_X draws from X, pdf_X is that sampler's density,
# eval_X evaluates X. The old names still work, with a DeprecationWarning.
RENAMED = {
    "ggx_sample_visible_normal": "sample_ggx_visible_normal",
    "profile_eval": "eval_profile",
    "profile_sample": "sample_profile",
    "profile_sample_radius": "sample_profile_radius",
    "profile_pdf_area": "pdf_profile_area",
    "profile_pdf_radius": "pdf_profile_radius",
    "probe_hit_pdf": "pdf_probe_hit",
    "hg_sample": "sample_hg",
    "hg_pdf": "pdf_hg",
    "hg_phase": "eval_hg",
    "hg_sample_cos_theta": "sample_hg_cos_theta",
    "burley_sample": "sample_burley",
    "burley_pdf": "pdf_burley",
    "burley_sample_truncated": "sample_burley_truncated",
    "burley_pdf_truncated": "pdf_burley_truncated",
    "ggx_reflection_eval": "eval_ggx_reflection",
    "ggx_reflection_pdf": "pdf_ggx_reflection",
    "ggx_reflection_sample": "sample_ggx_reflection",
    "lambert_reflection_eval": "eval_lambert_reflection",
    "lambert_reflection_pdf": "pdf_lambert_reflection",
    "lambert_reflection_sample": "sample_lambert_reflection",
    "lambert_transmission_eval": "eval_lambert_transmission",
    "lambert_transmission_pdf": "pdf_lambert_transmission",
    "lambert_transmission_sample": "sample_lambert_transmission"
}


def _deprecated(old: str, new: str):
    import functools
    import warnings

    target = globals()[new]

    @functools.wraps(target)
    def alias(*args, **kwargs):
        warnings.warn(f"rtsss.lib.{old} is deprecated: it is now rtsss.lib.{new}", DeprecationWarning, stacklevel=2)
        return target(*args, **kwargs)

    alias.__name__ = alias.__qualname__ = old
    alias.__doc__ = f"Deprecated name of :func:`{new}` (renamed in 0.2)."
    return alias


for _old, _new in RENAMED.items():
    if _new in globals():
        globals()[_old] = _deprecated(_old, _new)
