// Runs exercise() (tests/cpp/all_headers.cpp) on the GPU and the host and
// compares: the library must give the same numbers on both (up to the
// last-bit differences of fused multiply-add and the device math library).
#define RTSSS_NO_MAIN
#include "all_headers.cpp"

#include <cmath>
#include <cstdio>

int main() {
    float* d_out = nullptr;
    float* d_terms = nullptr;
    if (cudaMalloc(&d_out, 64 * sizeof(float)) != cudaSuccess ||
        cudaMalloc(&d_terms, 64 * 64 * sizeof(float)) != cudaSuccess) {
        std::printf("no CUDA device\n");
        return 2;
    }
    cudaMemset(d_terms, 0, 64 * 64 * sizeof(float));
    exercise_kernel<<<1, 64>>>(d_out, d_terms);
    static float out[64], terms[64 * 64];
    if (cudaMemcpy(out, d_out, sizeof out, cudaMemcpyDeviceToHost) != cudaSuccess ||
        cudaMemcpy(terms, d_terms, sizeof terms, cudaMemcpyDeviceToHost) != cudaSuccess) {
        std::printf("kernel failed: %s\n", cudaGetErrorString(cudaGetLastError()));
        return 2;
    }
    cudaFree(d_out);
    cudaFree(d_terms);
    double worst = 0.0;
    int reported = 0;
    for (int i = 0; i < 64; ++i) {
        float host_terms[64] = {};
        const float host = exercise((float(i) + 0.5f) / 64.f, 0.3f, 0.6f, 0.9f, host_terms);
        const double rel = std::fabs(double(out[i]) - double(host)) / std::fmax(std::fabs(double(host)), 1e-30);
        if (rel > worst) worst = rel;
        for (int t = 0; t < 64; ++t) {
            const double a = terms[64 * i + t], b = host_terms[t];
            if (std::fabs(a - b) > 1e-4 * std::fmax(std::fabs(b), 1e-3) && reported < 20) {
                std::printf("input %d term %d: device %.9g host %.9g\n", i, t, a, b);
                ++reported;
            }
        }
    }
    std::printf("device/host worst relative difference over 64 inputs: %.3g\n", worst);
    return worst < 1e-4 ? 0 : 1;
}
