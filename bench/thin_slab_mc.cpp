// bench/thin_slab_mc.cpp - the one-dimensional transport behind the thin-slab
// table (bench/thin_slab_table.py, include/rtsss/thin_slab_data.h).
//
// A plane-parallel slab of optical thickness tau (or a half-space), albedo
// alpha, Henyey-Greenstein g, smooth interfaces of index n on both faces
// (outside index 1), lit by uniform diffuse light from above, or by a
// collimated beam already inside, travelling at cosine mu0 to the normal (the
// refracted view of rtsss's dielectric interface, by reciprocity). Photons are
// followed by scattering order: what leaves the top (R) and the bottom (T)
// after 0, 1 or at least 2 scattering events is tallied apart, so the
// renderer's estimators can each take their own part: the transmission ray
// the unscattered light, single scattering the first order, the diffusion
// profile the rest. Totals over all orders are exactly what adding-doubling
// computes (URU and UTU); thin_slab_table.py checks them against iadpython
// before it writes a table.
//
// Interfaces are Fresnel-exact (fresnel.h): a photon at a face reflects back
// with probability F(|mu|), else it leaves; phase sampling is phase.h's. One
// line of input per case on stdin: "n g alpha tau paths seed mu0" (tau < 0:
// the half-space; mu0 <= 0: diffuse light); one line out per case, in input order: "R0 R1 R2 T0 T1 T2 se_R2
// se_T2", fractions of the incident diffuse flux. With an argument FILE, each
// case is also appended to FILE as "index R0 ... se_T2" the moment it is done
// (flushed), so a long run that is cut keeps what it finished.
// Build: g++ -O2 -std=c++17 -pthread -Iinclude.
#include <rtsss/fresnel.h>
#include <rtsss/phase.h>
#include <rtsss/rng.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

namespace {

struct Case {
    double n, g, alpha, tau;
    long paths;
    double mu0;
    unsigned long long seed;
    double out[8];
};

void run(Case& c) {
    rtsss::Pcg32 rng(c.seed, 0x51ab);
    const bool semi = c.tau < 0.0;
    const float n = float(c.n), g = float(c.g);
    double sum[2][3] = {{0, 0, 0}, {0, 0, 0}}, sq[2] = {0, 0};
    for (long p = 0; p < c.paths; ++p) {
        // Diffuse incidence: mu outside cosine-distributed, weighted by the
        // Fresnel transmittance, refracted by Snell's law.
        const float mu_o = std::sqrt(rng.next_float());
        double w = 1.0 - rtsss::fresnel_dielectric(mu_o, n);
        double mu = std::sqrt(std::max(0.0, 1.0 - (1.0 - double(mu_o) * mu_o) / (c.n * c.n)));
        if (c.mu0 > 0.0) {  // a collimated beam inside (the entry's Fresnel factor is a constant: left out)
            w = 1.0;
            mu = c.mu0;
        }
        double z = 0.0;  // optical depth below the top face, mu > 0 downward
        int order = 0;
        double path_R2 = 0, path_T2 = 0;
        for (;;) {
            const double s = -std::log(1.0 - double(rng.next_float()) * 0.99999994);
            const double z1 = z + s * mu;
            int face = -1;  // 0: top, 1: bottom
            if (z1 < 0.0) face = 0;
            else if (!semi && z1 > c.tau) face = 1;
            if (face >= 0) {
                z = face == 0 ? 0.0 : c.tau;
                // Internal reflection with probability F, else out through this face.
                const float F = rtsss::fresnel_dielectric(float(std::fabs(mu)), 1.f / n);
                if (rng.next_float() < F) {
                    mu = -mu;
                    continue;
                }
                const int k = order < 2 ? order : 2;
                sum[face][k] += w;
                if (k == 2) (face == 0 ? path_R2 : path_T2) += w;
                break;
            }
            z = z1;
            w *= c.alpha;
            ++order;
            if (w < 1e-3) {  // Russian roulette
                if (rng.next_float() < 0.9f) break;
                w *= 10.0;
            }
            // New direction: cos theta to the old one from HG, azimuth uniform.
            const double ct = rtsss::sample_hg_cos_theta(rng.next_float(), g);
            const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
            const double cp = std::cos(2.0 * M_PI * double(rng.next_float()));
            mu = mu * ct + std::sqrt(std::max(0.0, 1.0 - mu * mu)) * st * cp;
            mu = std::max(-1.0, std::min(1.0, mu));
        }
        sq[0] += path_R2 * path_R2;
        sq[1] += path_T2 * path_T2;
    }
    const double N = double(c.paths);
    for (int f = 0; f < 2; ++f)
        for (int k = 0; k < 3; ++k) c.out[3 * f + k] = sum[f][k] / N;
    for (int f = 0; f < 2; ++f) {
        const double m = sum[f][2] / N;
        c.out[6 + f] = std::sqrt(std::max(0.0, sq[f] / N - m * m) / N);
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<Case> cases;
    Case c{};
    while (std::scanf("%lf %lf %lf %lf %ld %llu %lf", &c.n, &c.g, &c.alpha, &c.tau, &c.paths, &c.seed, &c.mu0) == 7)
        cases.push_back(c);
    std::FILE* log = argc > 1 ? std::fopen(argv[1], "a") : nullptr;
    std::mutex log_mutex;
    std::atomic<size_t> next{0};
    const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t)
        pool.emplace_back([&] {
            for (size_t i = next++; i < cases.size(); i = next++) {  // dynamic: the cases differ in cost by 1000x
                run(cases[i]);
                if (!log) continue;
                const double* o = cases[i].out;
                std::lock_guard<std::mutex> lock(log_mutex);
                std::fprintf(log, "%zu %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", i, o[0], o[1], o[2], o[3], o[4],
                             o[5], o[6], o[7]);
                std::fflush(log);
            }
        });
    for (auto& th : pool) th.join();
    if (log) std::fclose(log);
    for (const Case& k : cases)
        std::printf("%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", k.out[0], k.out[1], k.out[2], k.out[3], k.out[4],
                    k.out[5], k.out[6], k.out[7]);
    return 0;
}
