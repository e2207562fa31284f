// Runs exercise() (tests/cpp/all_headers.cpp) on the GPU and the host and
// compares: the library must give the same numbers on both (up to the
// last-bit differences of fused multiply-add and the device math library).
#define RTSSS_NO_MAIN
#include "all_headers.cpp"

#include <cmath>
#include <cstdio>

int main() {
    float* d_out = nullptr;
    if (cudaMalloc(&d_out, 64 * sizeof(float)) != cudaSuccess) { std::printf("no CUDA device\n"); return 2; }
    exercise_kernel<<<1, 64>>>(d_out);
    float out[64];
    if (cudaMemcpy(out, d_out, sizeof out, cudaMemcpyDeviceToHost) != cudaSuccess) {
        std::printf("kernel failed: %s\n", cudaGetErrorString(cudaGetLastError()));
        return 2;
    }
    cudaFree(d_out);
    double worst = 0.0;
    for (int i = 0; i < 64; ++i) {
        const float host = exercise(float(i) / 64.f, 0.3f, 0.6f, 0.9f);
        const double rel = std::fabs(double(out[i]) - double(host)) / std::fmax(std::fabs(double(host)), 1e-30);
        if (rel > worst) worst = rel;
    }
    std::printf("device/host worst relative difference over 64 inputs: %.3g\n", worst);
    return worst < 1e-4 ? 0 : 1;
}
