// rtsss/config.h - build configuration shared by every header of the library.
//
// Every function of the rtsss material library is marked RTSSS_FN, which makes
// it an inline function callable from host code and, under nvcc, from CUDA
// device code. The library allocates nothing, throws nothing and depends on
// nothing beyond <math.h> and <stdint.h>.
#pragma once

#include <math.h>
#include <stdint.h>
#include <string.h>

#if defined(__CUDACC__) || defined(__HIPCC__)
#define RTSSS_HD __host__ __device__
#else
#define RTSSS_HD
#endif

#define RTSSS_FN RTSSS_HD inline

#define RTSSS_VERSION_MAJOR 0
#define RTSSS_VERSION_MINOR 2
#define RTSSS_VERSION_PATCH 0
#define RTSSS_VERSION_STRING "0.2.0"

namespace rtsss {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kTwoPi = 6.28318530717958647692f;
constexpr float kInvPi = 0.31830988618379067154f;
constexpr float kInv2Pi = 0.15915494309189533577f;
constexpr float kInv4Pi = 0.07957747154594766788f;
// Largest float strictly below one: uniform samples are clamped to it so that
// log(1 - u) and friends stay finite.
constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;

}  // namespace rtsss
