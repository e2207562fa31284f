#include "searchlight.h"

#include <rtsss/rtsss.h>

#include <algorithm>
#include <stdexcept>
#include <thread>

namespace rtsss::validation {
namespace {

struct Tally {
    std::vector<double> energy, energy_sq, single, single_sq;
    double reflectance = 0.0, single_reflectance = 0.0;
    uint64_t truncated = 0;
    explicit Tally(size_t bins) : energy(bins), energy_sq(bins), single(bins), single_sq(bins) {}
};

// Whether the boundary is a smooth interface of ior eta (Fresnel at entry and inside).
bool has_interface(SearchlightBoundary b) {
    return b == SearchlightBoundary::dielectric || b == SearchlightBoundary::diffuse_dielectric;
}

void walk(const SearchlightConfig& c, uint64_t first, uint64_t count, float normal_entry_weight, Tally& t) {
    const std::vector<double>& edges = c.r_edges;
    const bool fresnel = has_interface(c.boundary);
    for (uint64_t i = first; i < first + count; ++i) {
        Pcg32 rng(mix64(c.seed), i);
        Vec3 pos(0.f), dir(0.f, 0.f, -1.f);
        float entry_weight = normal_entry_weight;
        if (c.boundary == SearchlightBoundary::diffuse) {
            dir = sample_cosine_hemisphere(rng.next_float(), rng.next_float());
            dir.z = -dir.z;
        } else if (c.boundary == SearchlightBoundary::diffuse_dielectric) {
            // Incidence cosine-distributed outside, refracted in by Snell; the weight is what the
            // boundary lets in, 1 - F(mu), so the tally is per unit incident diffuse power.
            const Vec3 w = sample_cosine_hemisphere(rng.next_float(), rng.next_float());
            // (with eta < 1 light beyond the critical angle does not get in: F = 1, the weight below is 0)
            refract(w, Vec3(0.f, 0.f, 1.f), c.eta, dir);
            entry_weight = 1.f - fresnel_dielectric(w.z, c.eta);
        }
        int scatters = 0;
        for (;;) {
            const float dist = sample_exponential(rng.next_float(), 1.f);
            const Vec3 next = pos + dist * dir;
            if (next.z >= 0.f) {
                // Reaches the surface before the next collision.
                const float tz = -pos.z / dir.z;
                const Vec3 exit = pos + tz * dir;
                if (fresnel) {
                    // Light travels up (dir.z > 0) against the outward normal +z.
                    const float F = fresnel_dielectric(-dir.z, c.eta);
                    if (rng.next_float() < F) {
                        pos = Vec3(exit.x, exit.y, 0.f);
                        dir.z = -dir.z;
                        continue;
                    }
                }
                const double r = std::sqrt(double(exit.x) * exit.x + double(exit.y) * exit.y);
                const double w = entry_weight;
                t.reflectance += w;
                if (scatters == 1) t.single_reflectance += w;
                const auto it = std::upper_bound(edges.begin(), edges.end(), r);
                if (it != edges.begin() && it != edges.end()) {
                    const size_t b = size_t(it - edges.begin()) - 1;
                    t.energy[b] += w;
                    t.energy_sq[b] += w * w;
                    if (scatters == 1) {
                        t.single[b] += w;
                        t.single_sq[b] += w * w;
                    }
                }
                break;
            }
            pos = next;
            if (rng.next_float() >= c.albedo) break;  // absorbed
            if (++scatters > c.max_scatters) {        // only reachable for albedo ~ 1
                ++t.truncated;
                break;
            }
            dir = normalize(sample_hg(dir, c.g, rng.next_float(), rng.next_float()));
        }
    }
}

}  // namespace

SearchlightResult run_searchlight(const SearchlightConfig& c) {
    if (c.r_edges.size() < 2) throw std::invalid_argument("r_edges: need at least two bin edges");
    if (!std::is_sorted(c.r_edges.begin(), c.r_edges.end()) || c.r_edges.front() < 0.0)
        throw std::invalid_argument("r_edges: must be increasing and non-negative");
    if (!(c.albedo >= 0.f && c.albedo <= 1.f)) throw std::invalid_argument("albedo: must be in [0, 1]");
    if (!(c.g > -1.f && c.g < 1.f)) throw std::invalid_argument("g: must be in (-1, 1)");
    if (has_interface(c.boundary) && !(c.eta > 0.f && c.eta < 10.f))
        throw std::invalid_argument("eta: must be in (0, 10)");
    if (c.photons == 0) throw std::invalid_argument("photons: must be positive");

    const size_t bins = c.r_edges.size() - 1;
    const float entry_weight =
        c.boundary == SearchlightBoundary::dielectric ? 1.f - fresnel_dielectric(1.f, c.eta) : 1.f;
    int threads = c.threads > 0 ? c.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = int(std::min<uint64_t>(uint64_t(threads), c.photons));

    std::vector<Tally> tallies(size_t(threads), Tally{bins});
    std::vector<std::thread> pool;
    const uint64_t per = c.photons / uint64_t(threads), extra = c.photons % uint64_t(threads);
    uint64_t first = 0;
    for (int k = 0; k < threads; ++k) {
        const uint64_t count = per + (uint64_t(k) < extra ? 1 : 0);
        pool.emplace_back(walk, std::cref(c), first, count, entry_weight, std::ref(tallies[size_t(k)]));
        first += count;
    }
    for (auto& th : pool) th.join();

    SearchlightResult r;
    r.energy.assign(bins, 0.0); r.energy_sq.assign(bins, 0.0);
    r.single.assign(bins, 0.0); r.single_sq.assign(bins, 0.0);
    for (const Tally& t : tallies) {
        for (size_t b = 0; b < bins; ++b) {
            r.energy[b] += t.energy[b]; r.energy_sq[b] += t.energy_sq[b];
            r.single[b] += t.single[b]; r.single_sq[b] += t.single_sq[b];
        }
        r.reflectance += t.reflectance;
        r.single_reflectance += t.single_reflectance;
        r.truncated += t.truncated;
    }
    r.photons = c.photons;
    r.reflectance /= double(c.photons);
    r.single_reflectance /= double(c.photons);
    r.entry_reflection = c.boundary == SearchlightBoundary::diffuse_dielectric
                             ? 1.0 - double(fresnel_diffuse_transmittance(c.eta))  // outside, hemispherical
                             : 1.0 - double(entry_weight);
    return r;
}

}  // namespace rtsss::validation
