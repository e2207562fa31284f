// rtsss/rtsss.h - the whole rtsss material library.
//
//   config.h             host/device macro, constants, version
//   vecmath.h            Vec3 / Spectrum, Frame
//   rng.h                Pcg32, counter-based streams
//   sampling.h           hemisphere, sphere, exponential, discrete, MIS
//   quadrature.h         fixed Gauss-Legendre rule
//   fresnel.h            exact dielectric Fresnel, Schlick, refraction
//   lambert.h            diffuse reflection and transmission lobes
//   microfacet.h         GGX, visible-normal sampling, specular layer
//   microsurface.h       the GGX dielectric microsurface as a random walk (multiple scattering)
//   phase.h              Henyey-Greenstein
//   material.h           artist parameters -> volume coefficients
//   profile.h            Christensen-Burley diffusion profile and sampling
//   probe.h              probe rays, axis MIS, hit densities
//   slab_spread.h        where a slab lets the light it carries through out (multipole diffusion)
//   thin_slab.h          the profile on finite thickness (kappa_R, kappa_T)
//   bssrdf.h             boundary model, BSSRDF evaluation
//   far_entry.h          a thin part's far side: the light's incidence there
//   transmission.h       refraction sampling, boundary term
//   single_scattering.h  distance sampling, single-scattering contribution
//   deprecated.h         the function names before 0.2, forwarding (with a warning)
//
// Naming: sample_X draws from X, pdf_X is the density of that sampler,
// eval_X evaluates X (a lobe, a phase function, a profile); functions that
// compute a named quantity are nouns (fresnel_dielectric, burley_cdf).
#pragma once

#include "config.h"
#include "vecmath.h"
#include "rng.h"
#include "sampling.h"
#include "quadrature.h"
#include "fresnel.h"
#include "lambert.h"
#include "microfacet.h"
#include "microsurface.h"
#include "phase.h"
#include "material.h"
#include "profile.h"
#include "probe.h"
#include "slab_spread.h"
#include "thin_slab.h"
#include "bssrdf.h"
#include "far_entry.h"
#include "near_entry.h"
#include "transmission.h"
#include "single_scattering.h"
#include "deprecated.h"  // the names before 0.2, forwarding to the new ones
