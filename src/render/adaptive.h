// Adaptive sampling, shared by the CPU loop (render.cpp) and the CUDA one
// (render_cuda.cu), so that both stop the same pixels by the same rule
// (docs/renderer.md, "Adaptive sampling").
//
// Every pixel keeps, besides its colour sum S over n passes, the sum E over
// its even passes (0, 2, 4, ...); the odd passes' sum is O = S - E. The two
// half means a = 2E/n and b = 2O/n are independent estimates of the pixel,
// each with twice the variance of the full mean I = S/n, so |a - b| / 2 is a
// draw of the full mean's error, of expected value sqrt(2/pi) sigma_I for
// Gaussian noise. The pixel's relative error
//
//     err = sqrt(pi/2) * sum_c |E_c - O_c| / (sum_c S_c + 3 n floor)
//
// is then, on average, its relative standard error sum_c sigma_c / sum_c I_c
// (floor: a radiance below which the error is measured against floor instead
// of the pixel, so that near-black pixels are not sampled for ever; it is
// 1% of the image's mean at the first check). One draw per pixel is a
// noisy estimate: two half means that agree by chance (a pixel on an edge
// whose halves saw as many hits) give an error of 0, and a rule tested
// again and again stops such pixels early. So a pixel stops only when it
// and its 8 neighbours are below the threshold at two checks in a row (its
// neighbours: as Cycles dilates its unconverged pixels), and the checks are
// spaced geometrically (n grows by a quarter each time: a dozen checks from
// 16 to 256 passes, not sixty). A stopped pixel stays stopped: its passes
// are its first n passes, the same samples (the same random streams,
// path.h) as a render of n spp without adaptive sampling, so its value is
// that render's to the last bit (CPU).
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

// The relative error of one pixel after n passes (above); sum and even: its 3 channel sums.
template <class T>
RTSSS_HD inline float adaptive_pixel_error(const T* sum, const T* even, int n, double floor) {
    double diff = 0.0, total = 0.0;
    for (int c = 0; c < 3; ++c) {
        const double s = double(sum[c]), e = double(even[c]);
        diff += fabs(2.0 * e - s);  // |E - O|, O = S - E
        total += s;
    }
    const double denom = total + 3.0 * double(n) * floor;
    if (!(denom > 0.0)) return 0.f;  // a black pixel (floor 0 in a black image) has converged
    return float(1.2533141373155003 * diff / denom);  // sqrt(pi / 2)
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
