// rtsss/quadrature.h - fixed-order Gauss-Legendre quadrature, for the few
// integrals the library evaluates numerically (the diffuse Fresnel
// transmittance and the single-scattering radial profile). Fixed order means
// no allocation and a constant cost, on the GPU too.
#pragma once

#include "config.h"

namespace rtsss {

// Integral of f over [a, b] with the 16-point Gauss-Legendre rule (exact for
// polynomials up to degree 31).
template <class F>
RTSSS_FN float integrate_gauss_legendre16(const F& f, float a, float b) {
    // Nodes and weights on [0, 1].
    const float x[16] = {5.299532504e-03f, 2.771248846e-02f, 6.718439881e-02f, 1.222977958e-01f,
                         1.910618778e-01f, 2.709916112e-01f, 3.591982246e-01f, 4.524937451e-01f,
                         5.475062549e-01f, 6.408017754e-01f, 7.290083888e-01f, 8.089381222e-01f,
                         8.777022042e-01f, 9.328156012e-01f, 9.722875115e-01f, 9.947004675e-01f};
    const float w[16] = {1.357622971e-02f, 3.112676197e-02f, 4.757925584e-02f, 6.231448563e-02f,
                         7.479799441e-02f, 8.457825970e-02f, 9.130170752e-02f, 9.472530523e-02f,
                         9.472530523e-02f, 9.130170752e-02f, 8.457825970e-02f, 7.479799441e-02f,
                         6.231448563e-02f, 4.757925584e-02f, 3.112676197e-02f, 1.357622971e-02f};
    const float h = b - a;
    float sum = 0.f;
    for (int i = 0; i < 16; ++i) sum += w[i] * f(a + h * x[i]);
    return sum * h;
}

}  // namespace rtsss
