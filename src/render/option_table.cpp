#include "option_table.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace rtsss::render {

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
    throw std::invalid_argument(name + " " + what);
}

std::string show(const OptionValue& v) {
    switch (v.type) {
        case OptionValue::Type::boolean: return v.b ? "true" : "false";
        case OptionValue::Type::integer: return std::to_string(v.i);
        case OptionValue::Type::number: {  // the shortest text that reads back as the value, "8.0" not "8"
            char buf[40];
            for (int p = 1; p <= 17; ++p) {
                std::snprintf(buf, sizeof buf, "%.*g", p, v.f);
                if (std::strtod(buf, nullptr) == v.f) break;
            }
            std::string t = buf;
            if (std::isfinite(v.f) && t.find_first_of(".eE") == std::string::npos) t += ".0";
            return t;
        }
        default: return "'" + (v.s.size() > 40 ? v.s.substr(0, 40) + "..." : v.s) + "'";
    }
}

bool as_bool(const std::string& name, const OptionValue& v) {
    if (v.type != OptionValue::Type::boolean) fail(name, "= " + show(v) + ": expected true or false");
    return v.b;
}

long long as_int(const std::string& name, const OptionValue& v, long long lo, long long hi) {
    if (v.type != OptionValue::Type::integer)
        fail(name, "= " + show(v) + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                       "]");
    if (v.i < lo || v.i > hi)
        fail(name, "= " + show(v) + " is out of range: expected an integer in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    return v.i;
}

double as_number(const std::string& name, const OptionValue& v, double lo) {
    const double x = v.type == OptionValue::Type::number ? v.f : v.type == OptionValue::Type::integer ? double(v.i)
                                                                                                       : NAN;
    if (!std::isfinite(x) || !std::isfinite(float(x)) || x < lo)  // (the options hold floats: 1e39 would be inf)
        fail(name, "= " + show(v) + " is out of range: expected a finite number >= " + std::to_string(int(lo)));
    return x;
}

template <class T>
T as_choice(const std::string& name, const OptionValue& v, EnumNames names) {
    if (v.type != OptionValue::Type::string) fail(name, "= " + show(v) + ": expected a name");
    return T(parse_choice(name, v.s, names));
}

// Assigns the option called `name` in one of the option structs, if it is there.
#define RTSSS_SET_B(n, def, applies, doc) \
    if (name == #n) { opts.n = as_bool(name, v); return true; }
#define RTSSS_SET_I(n, def, lo, hi, applies, doc) \
    if (name == #n) { opts.n = int(as_int(name, v, lo, hi)); return true; }
#define RTSSS_SET_F(n, def, lo, applies, doc) \
    if (name == #n) { opts.n = float(as_number(name, v, lo)); return true; }
#define RTSSS_SET_E(n, Type, def, names, applies, doc) \
    if (name == #n) { opts.n = as_choice<Type>(name, v, enum_names(names)); return true; }

bool set_in(IntegratorOptions& opts, const std::string& name, const OptionValue& v) {
    RTSSS_INTEGRATOR_OPTIONS(RTSSS_SET_B, RTSSS_SET_I, RTSSS_SET_F, RTSSS_SET_E)
    return false;
}
bool set_in(MaterialOptions& opts, const std::string& name, const OptionValue& v) {
    RTSSS_MATERIAL_OPTIONS(RTSSS_SET_B, RTSSS_SET_I, RTSSS_SET_F, RTSSS_SET_E)
    return false;
}
bool set_in(BackendOptions& opts, const std::string& name, const OptionValue& v) {
    RTSSS_BACKEND_OPTIONS(RTSSS_SET_B, RTSSS_SET_I, RTSSS_SET_F, RTSSS_SET_E)
    return false;
}

template <class T>
double index_of(T v) { return double(int(v)); }

std::vector<OptionSpec> build_table() {
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::vector<OptionSpec> t;
    const char* group = "";
#define RTSSS_ROW_B(n, def, applies, doc) t.push_back({#n, OptionKind::boolean, group, def ? 1.0 : 0.0, 0, 1, {}, applies, doc});
#define RTSSS_ROW_I(n, def, lo, hi, applies, doc) t.push_back({#n, OptionKind::integer, group, double(def), double(lo), double(hi), {}, applies, doc});
#define RTSSS_ROW_F(n, def, lo, applies, doc) t.push_back({#n, OptionKind::number, group, double(def), double(lo), inf, {}, applies, doc});
#define RTSSS_ROW_E(n, Type, def, names, applies, doc) t.push_back({#n, OptionKind::choice, group, index_of(Type::def), 0, 0, enum_names(names), applies, doc});
    group = "integrator";
    RTSSS_INTEGRATOR_OPTIONS(RTSSS_ROW_B, RTSSS_ROW_I, RTSSS_ROW_F, RTSSS_ROW_E)
    t.push_back({"rtxcr", OptionKind::boolean, group, 0.0, 0, 1, {}, "rtsss", "switches on all five `rtxcr_*` options"});
    group = "material";
    RTSSS_MATERIAL_OPTIONS(RTSSS_ROW_B, RTSSS_ROW_I, RTSSS_ROW_F, RTSSS_ROW_E)
    group = "backend";
    RTSSS_BACKEND_OPTIONS(RTSSS_ROW_B, RTSSS_ROW_I, RTSSS_ROW_F, RTSSS_ROW_E)
    return t;
}

}  // namespace

const std::vector<OptionSpec>& option_table() {
    static const std::vector<OptionSpec> table = build_table();
    return table;
}

int parse_choice(const std::string& field, const std::string& value, EnumNames names) {
    for (int i = 0; i < names.count; ++i)
        if (value == names.names[i]) return i;
    std::string list;
    for (int i = 0; i < names.count; ++i) list += std::string(i ? ", '" : "'") + names.names[i] + "'";
    fail(field, "= " + show(OptionValue::of(value)) + " is not one of " + list);
}

void set_option(RenderSettings& s, const std::string& name, const OptionValue& v) {
    if (name == "integrator") {
        s.integrator.type = as_choice<IntegratorType>(name, v, enum_names(kIntegratorNames));
    } else if (name == "spp") {
        s.spp = int(as_int(name, v, 1, kMaxSpp));
    } else if (name == "seed") {
        s.seed = uint64_t(as_int(name, v, 0, std::numeric_limits<long long>::max()));
    } else if (name == "threads") {
        s.threads = int(as_int(name, v, 0, kMaxThreads));
    } else if (name == "rtxcr") {
        if (as_bool(name, v)) {
            IntegratorOptions& o = s.integrator;
            o.rtxcr_ss_uniform = o.rtxcr_probe_axis = o.rtxcr_first_hit = o.rtxcr_center_light =
                o.rtxcr_no_fresnel = true;
            o.thin_slab = false;  // RTXCR's profile is the half-space's everywhere
        }
    } else if (!set_in(s.integrator, name, v) && !set_in(s.material, name, v) && !set_in(s.backend, name, v)) {
        fail(name, ": unknown option");
    }
}

void check_settings(const RenderSettings& s) {
    const IntegratorOptions& o = s.integrator;
    if (o.any_rtxcr() && o.type != IntegratorType::rtsss)
        throw std::invalid_argument("the rtxcr_* options apply to integrator 'rtsss' only");
    if (o.any_rtxcr() && o.diffusion_lookup != DiffusionLookup::trace)
        throw std::invalid_argument(std::string("diffusion_lookup = '") + kDiffusionLookupNames[int(o.diffusion_lookup)] +
                                    "' and the rtxcr_* study switches cannot be combined (the study traces its probes)");
    if ((o.interface == InterfaceModel::index_matched || o.interface == InterfaceModel::smooth_dielectric ||
         o.interface == InterfaceModel::rough_dielectric) &&
        o.type != IntegratorType::randomwalk)
        throw std::invalid_argument(std::string("interface = '") + kInterfaceNames[int(o.interface)] +
                                    "' is only available with integrator 'randomwalk' (the rtsss estimators "
                                    "assume a diffuse or dielectric interface)");
}

}  // namespace rtsss::render
