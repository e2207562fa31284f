// rtsss/deprecated.h - the names of functions before the 0.2 naming scheme
// (verb first: sample_X draws from X, pdf_X is the density of that sampler,
// eval_X evaluates X; docs/library.md, "Naming"). Each old name forwards to
// the new one and warns at compile time; they will be removed in 0.3.
#pragma once

#include "bssrdf.h"
#include "lambert.h"
#include "microfacet.h"
#include "phase.h"
#include "probe.h"
#include "profile.h"

namespace rtsss {

#define RTSSS_RENAMED(old, now)                                                               \
    template <class... A>                                                                     \
    [[deprecated("rtsss: " #old " is now " #now)]] RTSSS_FN auto old(A&&... a)                \
        -> decltype(now(static_cast<A&&>(a)...)) {                                            \
        return now(static_cast<A&&>(a)...);                                                   \
    }

RTSSS_RENAMED(profile_eval, eval_profile)
RTSSS_RENAMED(profile_sample, sample_profile)
RTSSS_RENAMED(profile_sample_radius, sample_profile_radius)
RTSSS_RENAMED(profile_pdf_area, pdf_profile_area)
RTSSS_RENAMED(profile_pdf_radius, pdf_profile_radius)
RTSSS_RENAMED(probe_hit_pdf, pdf_probe_hit)
RTSSS_RENAMED(hg_sample, sample_hg)
RTSSS_RENAMED(hg_pdf, pdf_hg)
RTSSS_RENAMED(hg_phase, eval_hg)
RTSSS_RENAMED(hg_sample_cos_theta, sample_hg_cos_theta)
RTSSS_RENAMED(burley_sample, sample_burley)
RTSSS_RENAMED(burley_pdf, pdf_burley)
RTSSS_RENAMED(burley_sample_truncated, sample_burley_truncated)
RTSSS_RENAMED(burley_pdf_truncated, pdf_burley_truncated)
RTSSS_RENAMED(ggx_reflection_eval, eval_ggx_reflection)
RTSSS_RENAMED(ggx_reflection_pdf, pdf_ggx_reflection)
RTSSS_RENAMED(ggx_reflection_sample, sample_ggx_reflection)
RTSSS_RENAMED(lambert_reflection_eval, eval_lambert_reflection)
RTSSS_RENAMED(lambert_reflection_pdf, pdf_lambert_reflection)
RTSSS_RENAMED(lambert_reflection_sample, sample_lambert_reflection)
RTSSS_RENAMED(lambert_transmission_eval, eval_lambert_transmission)
RTSSS_RENAMED(lambert_transmission_pdf, pdf_lambert_transmission)
RTSSS_RENAMED(lambert_transmission_sample, sample_lambert_transmission)

#undef RTSSS_RENAMED

}  // namespace rtsss
