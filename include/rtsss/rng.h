// rtsss/rng.h - random numbers that work the same on CPU and GPU.
//
// Pcg32 is O'Neill's PCG-XSH-RR generator (64-bit state, 32-bit output). A
// renderer gives every (pixel, sample) pair its own stream with
// `Pcg32::for_sample`, so images do not depend on thread count or scheduling:
// the stream is a pure function of (seed, pixel, sample), i.e. counter-based.
#pragma once

#include "config.h"

namespace rtsss {

// SplitMix64 finaliser: a bijective 64-bit mixer (Steele et al. 2014).
RTSSS_FN uint64_t mix64(uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

// Maps 32 random bits to a float uniform in [0, 1), never 1.
RTSSS_FN float bits_to_unit_float(uint32_t bits) { return float(bits >> 8) * 0x1p-24f; }

struct Pcg32 {
    uint64_t state;
    uint64_t inc;  // stream selector, always odd

    RTSSS_HD Pcg32() : state(0x853c49e6748fea9bull), inc(0xda3e39cb94b95bdbull) {}
    RTSSS_HD Pcg32(uint64_t seed, uint64_t stream) { seed_stream(seed, stream); }

    RTSSS_HD void seed_stream(uint64_t seed, uint64_t stream) {
        state = 0u;
        inc = (stream << 1u) | 1u;
        next_u32();
        state += seed;
        next_u32();
    }

    // An independent stream for sample `sample` of pixel `pixel`.
    RTSSS_HD static Pcg32 for_sample(uint64_t seed, uint64_t pixel, uint64_t sample) {
        return Pcg32(mix64(seed ^ mix64(sample)), mix64(pixel + 0x632be59bd9b4e019ull * seed));
    }

    RTSSS_HD uint32_t next_u32() {
        const uint64_t old = state;
        state = old * 6364136223846793005ull + inc;
        const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
        const uint32_t rot = uint32_t(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
    }

    RTSSS_HD float next_float() { return bits_to_unit_float(next_u32()); }
};

}  // namespace rtsss
