// Searchlight random walk: the Monte Carlo ground truth the diffusion profile
// approximates (Christensen and Burley 2015, section 3; docs/theory.md §11).
//
// A pencil beam enters a homogeneous semi-infinite slab (z < 0) at the origin.
// Lengths are in mean free paths (sigma_t = 1). Photons are traced with analog
// absorption (survive each collision with probability `albedo`), scatter by the
// HG phase function and are tallied where they leave the surface, by exit
// radius, separately for all orders and for single scattering.
#pragma once

#include <cstdint>
#include <vector>

namespace rtsss::validation {

enum class SearchlightBoundary : int {
    index_matched = 0,  // normal incidence; every photon reaching z = 0 leaves
    dielectric = 1,     // normal incidence through a smooth boundary of ior eta:
                        // Fresnel loss at entry, Fresnel reflection / TIR inside
    diffuse = 2,        // diffuse transmission: entry direction cosine-distributed,
                        // every photon reaching z = 0 leaves
    diffuse_dielectric = 3,  // uniform diffuse light outside (cosine-distributed incidence) refracted
                             // through a smooth boundary of ior eta: Fresnel loss at entry (the
                             // photon's weight), Fresnel reflection / TIR inside
};

// Their names, in order (rtsss.validation reads them through rtsss._core.enum_names()).
inline constexpr const char* kSearchlightBoundaryNames[] = {"index_matched", "dielectric", "diffuse", "diffuse_dielectric"};

struct SearchlightConfig {
    float albedo = 0.9f;  // single-scattering albedo
    float g = 0.f;        // HG anisotropy
    SearchlightBoundary boundary = SearchlightBoundary::index_matched;
    float eta = 1.4f;     // used by the dielectric boundary
    uint64_t photons = 1000000;
    uint64_t seed = 1;
    int threads = 0;      // 0: hardware concurrency
    int max_scatters = 1 << 20;  // paths longer than this are dropped and counted
    std::vector<double> r_edges;  // increasing bin edges of the exit radius (mfp)
};

struct SearchlightResult {
    // Per bin: sum of photon weights (all orders / single scattering only) and
    // sum of squared weights, for the variance of the mean.
    std::vector<double> energy, energy_sq, single, single_sq;
    double reflectance = 0.0;         // all photons that left, per incident photon (after entry loss)
    double single_reflectance = 0.0;  // those that scattered exactly once
    double entry_reflection = 0.0;    // Fresnel reflection at entry (dielectric only)
    uint64_t photons = 0;
    uint64_t truncated = 0;  // paths dropped at max_scatters (their energy is missing)
};

SearchlightResult run_searchlight(const SearchlightConfig& config);

}  // namespace rtsss::validation
