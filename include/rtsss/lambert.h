// rtsss/lambert.h - the Lambertian lobes: diffuse reflection, and diffuse
// transmission (the boundary model of the transmission path: light crossing
// the surface leaves in a cosine-distributed direction on the other side).
// Local coordinates, z = shading normal; wo and wi point away from the surface.
#pragma once

#include "sampling.h"

namespace rtsss {

// Two-sided: wo and wi on the same side of the surface, either side.
RTSSS_FN Spectrum eval_lambert_reflection(Spectrum albedo, Vec3 wo, Vec3 wi) {
    return (wo.z * wi.z > 0.f) ? albedo * kInvPi : Spectrum(0.f);
}
RTSSS_FN float pdf_lambert_reflection(Vec3 wo, Vec3 wi) {
    return (wo.z * wi.z > 0.f) ? fabsf(wi.z) * kInvPi : 0.f;
}
// wi on the side of wo, cosine-distributed.
RTSSS_FN Vec3 sample_lambert_reflection(Vec3 wo, float u1, float u2) {
    Vec3 wi = sample_cosine_hemisphere(u1, u2);
    if (wo.z < 0.f) wi.z = -wi.z;
    return wi;
}

// Diffuse transmission with transmittance T: f = T / pi for wo, wi on opposite sides.
RTSSS_FN Spectrum eval_lambert_transmission(Spectrum transmittance, Vec3 wo, Vec3 wi) {
    return (wo.z * wi.z < 0.f) ? transmittance * kInvPi : Spectrum(0.f);
}
RTSSS_FN float pdf_lambert_transmission(Vec3 wo, Vec3 wi) {
    return (wo.z * wi.z < 0.f) ? fabsf(wi.z) * kInvPi : 0.f;
}
// wi on the side opposite wo, cosine-distributed.
RTSSS_FN Vec3 sample_lambert_transmission(Vec3 wo, float u1, float u2) {
    Vec3 wi = sample_cosine_hemisphere(u1, u2);
    if (wo.z > 0.f) wi.z = -wi.z;
    return wi;
}

}  // namespace rtsss
