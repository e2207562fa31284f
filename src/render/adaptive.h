// Adaptive sampling, shared by the CPU loop (render.cpp) and the CUDA one
// (render_cuda.cu), so that both stop the same pixels by the same rule
// (docs/renderer.md, "Adaptive sampling").
//
// Every pixel keeps, besides its colour sums S_c over n passes, the sum Q of
// the squares of its samples' channel sums (x_i = sum_c L_ic, Q = sum_i x_i^2).
// With S = sum_c S_c, the sample variance of x is (Q - S^2/n) / (n - 1), and
// the pixel's relative error
//
//     err = sqrt((n Q - S^2) / (n - 1)) / (S + 3 n floor)
//
// is the relative standard error of its mean, sigma(x) / (sqrt(n) mean(x))
// (floor: a radiance below which the error is measured against floor instead
// of the pixel, so that near-black pixels are not sampled for ever; it is
// 1% of the image's mean at the first check). An earlier rule took one draw
// of that error, half the difference of the even and the odd passes' means:
// an estimate of one degree of freedom, below a tenth of the truth one time
// in twelve, so that a pixel whose two halves each held one firefly could
// stop 48% bright (tests/test_adaptive.py). The sample variance has n - 1.
// What no pixel estimate can see is a tail none of its samples has reached,
// so a pixel still stops only when it and its 8 neighbours are below the
// threshold at two checks in a row (its neighbours: as Cycles dilates its
// unconverged pixels), and the checks are spaced geometrically (n grows by a
// quarter each time: a dozen checks from 16 to 256 passes, not sixty). A
// stopped pixel stays stopped: its passes are its first n passes, the same
// samples (the same random streams, path.h) as a render of n spp without
// adaptive sampling, so its value is that render's to the last bit (CPU).
//
// Checks are due at n = min_spp, then at next_check(n), n always even.
#pragma once

#include <rtsss/config.h>

#include <cmath>

namespace rtsss::render {

struct AdaptiveSchedule {
    float threshold = 0.f;  // 0: adaptive sampling off
    int spp = 0;            // the most passes a pixel gets
    int min_spp = 0;        // passes every pixel gets (even, or spp): the first check
    bool on() const { return threshold > 0.f && min_spp < spp; }
    // The check after the one at n passes: n grown by a quarter, rounded up to even (at least n + 2).
    int next_check(int n) const {
        int m = n + (n + 3) / 4;
        m += m & 1;
        return m;
    }
};

// Pixel states (the loops' `active` arrays): stopped; sampling; sampling, below the threshold at the last check.
enum : unsigned char { kPixelStopped = 0, kPixelSampling = 1, kPixelBelowOnce = 2 };

// The schedule of options adaptive_threshold and adaptive_min_spp (0: automatic, spp / 8 but at least 16)
// for a render of spp passes.
inline AdaptiveSchedule adaptive_schedule(float threshold, int min_spp, int spp) {
    AdaptiveSchedule s;
    s.threshold = threshold;
    s.spp = spp;
    int m = min_spp > 0 ? min_spp : (spp / 8 > 16 ? spp / 8 : 16);
    m += m & 1;  // even: the two halves hold the same number of passes
    s.min_spp = m < spp ? m : spp;
    return s;
}

// The relative error of one pixel after n passes (above); sum: its 3 channel sums, sq: Q, its samples' squared
// channel sums summed.
template <class T>
RTSSS_HD inline float adaptive_pixel_error(const T* sum, T sq, int n, double floor) {
    const double S = double(sum[0]) + double(sum[1]) + double(sum[2]);
    const double denom = S + 3.0 * double(n) * floor;
    if (n < 2) return INFINITY;       // (no variance from one sample; checks come at 2 passes or more)
    if (!(denom > 0.0)) return 0.f;   // a black pixel (floor 0 in a black image) has converged
    const double spread = double(n) * double(sq) - S * S;  // n (n - 1) times the sample variance (rounding: >= 0)
    return float(sqrt(fmax(spread, 0.0) / double(n - 1)) / denom);
}

// Whether pixel (x, y) is below the threshold at this check: every pixel of its 3 x 3 neighbourhood (clipped at
// the image's edges) has an error below it. err: the last error of every pixel (a stopped one keeps its last).
RTSSS_HD inline bool adaptive_below(const float* err, int W, int H, int x, int y, float threshold) {
    for (int dy = -1; dy <= 1; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= H) continue;
        for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx;
            if (xx < 0 || xx >= W) continue;
            if (!(err[size_t(yy) * size_t(W) + size_t(xx)] < threshold)) return false;
        }
    }
    return true;
}

// A sampling pixel's state after a check (kPixelStopped: it stops here): below the threshold twice in a row.
RTSSS_HD inline unsigned char adaptive_next_state(unsigned char state, bool below) {
    return !below ? kPixelSampling : state == kPixelBelowOnce ? kPixelStopped : kPixelBelowOnce;
}

}  // namespace rtsss::render
