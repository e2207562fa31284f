// Host-side view of the option table of options.h: the rows, for front ends
// (the Python checks, the CLI, the docs), and one setter that converts and
// range-checks a value by name. Errors are std::invalid_argument with one line
// naming the option and the value.
#pragma once

#include <string>
#include <vector>

#include "options.h"

namespace rtsss::render {

enum class OptionKind : int { boolean = 0, integer = 1, number = 2, choice = 3 };

struct OptionSpec {
    const char* name;
    OptionKind kind;
    const char* group;    // "integrator", "material" or "backend"
    double default_value;  // boolean / integer / number (choice: index of the default name)
    double lo, hi;         // integer / number range (number: hi is +inf)
    EnumNames choices;     // choice only
    const char* applies;   // which integrators (or backends) read it
    const char* doc;
};

// Every option of RTSSS_*_OPTIONS, in table order, then the `rtxcr` switch
// (all five rtxcr_* at once).
const std::vector<OptionSpec>& option_table();

// A value as a front end hands it over, with its source type kept so that
// `true` is not taken for 1 nor 1.5 for an integer.
struct OptionValue {
    enum class Type : int { boolean, integer, number, string } type = Type::boolean;
    bool b = false;
    long long i = 0;
    double f = 0.0;
    std::string s;
    static OptionValue of(bool v) { OptionValue o; o.type = Type::boolean; o.b = v; return o; }
    static OptionValue of(long long v) { OptionValue o; o.type = Type::integer; o.i = v; return o; }
    static OptionValue of(double v) { OptionValue o; o.type = Type::number; o.f = v; return o; }
    static OptionValue of(std::string v) { OptionValue o; o.type = Type::string; o.s = std::move(v); return o; }
};

// Sets option `name` of `settings` (an option of the table, or `integrator`,
// `spp`, `seed`, `threads`). Throws std::invalid_argument for an unknown
// name, a wrong type, a value out of range or an unknown choice.
void set_option(RenderSettings& settings, const std::string& name, const OptionValue& value);

// Checks what no single option can: the rtxcr_* switches need integrator
// rtsss, the delta interfaces need randomwalk.
void check_settings(const RenderSettings& settings);

// The index of `value` in `names`, or an error naming `field` and the choices.
int parse_choice(const std::string& field, const std::string& value, EnumNames names);

template <int N>
constexpr EnumNames enum_names(const char* const (&names)[N]) {
    return {names, N};
}

}  // namespace rtsss::render
