#pragma once
#include <map>
#include <string>

namespace rtsss::py {

struct Kernel {
    int n_in, n_out;
    void (*fn)(const float* in, float* out);
};

const std::map<std::string, Kernel>& kernel_table();

}  // namespace rtsss::py
