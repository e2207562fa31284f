// rtsss._core: the nanobind extension. Thin by design: numpy in, numpy out,
// the GIL released around every loop. Documentation lives on the Python side.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <rtsss/rtsss.h>

#include <cstring>
#include <memory>
#include <stdexcept>

#include "../validation/searchlight.h"
#include "kernels.h"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

template <class T>
nb::ndarray<nb::numpy, T> owned_array(std::unique_ptr<T[]> data, std::initializer_list<size_t> shape) {
    T* ptr = data.release();
    nb::capsule owner(ptr, [](void* p) noexcept { delete[] static_cast<T*>(p); });
    return nb::ndarray<nb::numpy, T>(ptr, shape, owner);
}

template <class T>
nb::ndarray<nb::numpy, T> vector_array(const std::vector<T>& v) {
    std::unique_ptr<T[]> data(new T[v.size()]);
    std::copy(v.begin(), v.end(), data.get());
    return owned_array(std::move(data), {v.size()});
}

using InArray = nb::ndarray<const float, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

nb::ndarray<nb::numpy, float> call_kernel(const std::string& name, InArray x) {
    const auto& table = rtsss::py::kernel_table();
    const auto it = table.find(name);
    if (it == table.end()) throw std::invalid_argument("unknown kernel: " + name);
    const rtsss::py::Kernel k = it->second;
    if (x.shape(1) != size_t(k.n_in))
        throw std::invalid_argument(name + ": expected " + std::to_string(k.n_in) + " input columns, got " +
                                    std::to_string(x.shape(1)));
    const size_t n = x.shape(0);
    std::unique_ptr<float[]> out(new float[n * size_t(k.n_out)]);
    const float* in = x.data();
    {
        nb::gil_scoped_release release;
        for (size_t i = 0; i < n; ++i) k.fn(in + i * size_t(k.n_in), out.get() + i * size_t(k.n_out));
    }
    return owned_array(std::move(out), {n, size_t(k.n_out)});
}

nb::dict kernel_signatures() {
    nb::dict d;
    for (const auto& [name, k] : rtsss::py::kernel_table()) d[name.c_str()] = nb::make_tuple(k.n_in, k.n_out);
    return d;
}

nb::ndarray<nb::numpy, float> pcg32_floats(uint64_t seed, uint64_t pixel, uint64_t sample, size_t count) {
    std::unique_ptr<float[]> out(new float[count]);
    rtsss::Pcg32 rng = rtsss::Pcg32::for_sample(seed, pixel, sample);
    for (size_t i = 0; i < count; ++i) out[i] = rng.next_float();
    return owned_array(std::move(out), {count});
}

nb::dict searchlight(float albedo, float g, int boundary, float eta, uint64_t photons, uint64_t seed,
                     std::vector<double> r_edges, int threads) {
    rtsss::validation::SearchlightConfig c;
    c.albedo = albedo;
    c.g = g;
    if (boundary < 0 || boundary > 3) throw std::invalid_argument("boundary: must be 0, 1, 2 or 3");
    c.boundary = rtsss::validation::SearchlightBoundary(boundary);
    c.eta = eta;
    c.photons = photons;
    c.seed = seed;
    c.r_edges = std::move(r_edges);
    c.threads = threads;
    rtsss::validation::SearchlightResult r;
    {
        nb::gil_scoped_release release;
        r = rtsss::validation::run_searchlight(c);
    }
    nb::dict d;
    d["energy"] = vector_array(r.energy);
    d["energy_sq"] = vector_array(r.energy_sq);
    d["single"] = vector_array(r.single);
    d["single_sq"] = vector_array(r.single_sq);
    d["reflectance"] = r.reflectance;
    d["single_reflectance"] = r.single_reflectance;
    d["entry_reflection"] = r.entry_reflection;
    d["photons"] = r.photons;
    d["truncated"] = r.truncated;
    return d;
}

}  // namespace

namespace rtsss::py {
void bind_render(nb::module_& m);
}

NB_MODULE(_core, m) {
    m.doc() = "rtsss native core (use the rtsss package, not this module directly)";
    m.attr("__version__") = RTSSS_VERSION_STRING;
    m.def("call", &call_kernel, "name"_a, "x"_a);
    m.def("kernels", &kernel_signatures);
    m.def("pcg32_floats", &pcg32_floats, "seed"_a, "pixel"_a, "sample"_a, "count"_a);
    m.def("searchlight", &searchlight, "albedo"_a, "g"_a, "boundary"_a, "eta"_a, "photons"_a, "seed"_a, "r_edges"_a,
          "threads"_a = 0);
    rtsss::py::bind_render(m);
}
