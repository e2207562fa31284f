// rtsss/profile_length.h - the diffusion profile's length behind a dielectric interface
// (docs/theory.md §3.3).
//
// Christensen and Burley fitted their profile to media with no interface: its shape parameter
// d = l / s(A) reproduces how far light spreads there. Behind a smooth or rough dielectric of ior n
// the same colour needs a higher single-scattering albedo (the boundary-aware colour map,
// material.h) and internal reflection sends the light back in before it leaves, so it spreads
// further: at ior 1.4 the exit radius of diffuse light is twice the fit's on average (measured by
// the searchlight walk; bench/profile_length_table.py). On a flat, uniformly lit surface the
// spread does not matter, but wherever light varies over the profile's width (a shadow edge, a
// curved or concave part lit from one side) a too-narrow profile keeps too much light where it
// entered.
//
// ProfileLengthRow holds, for one (ior, g), the factor e^v by which d grows, as a function of the
// colour (profile_length_data.h: v at colours j / 16, j = 1..15, clamped outside); at ior 1 it is
// 1. make_diffusion_profile (profile.h) applies it when given a row.
#pragma once

#include "profile_length_data.h"
#include "vecmath.h"

namespace rtsss {

struct ProfileLengthRow {
    float v[kProfileLengthColourCount] = {};  // ln of the factor at colours (j + 1) / 16

    // The factor for colour c (clamped to [1/16, 15/16]), linear in c between the nodes.
    RTSSS_HD float factor(float c) const {
        const float u = clampf(c * 16.f - 1.f, 0.f, float(kProfileLengthColourCount - 1));
        const int i = u >= float(kProfileLengthColourCount - 2) ? kProfileLengthColourCount - 2 : int(u);
        const float t = u - float(i);
        return expf((1.f - t) * v[i] + t * v[i + 1]);
    }
};

// The row of a material of interface ior `ior` (the one its colour map uses: 1 without an
// interface) and HG anisotropy g, bilinear in (ior, g), clamped to the table's nodes
// (ior 1..3, g -0.9..0.9). Host only: the table is host data.
inline ProfileLengthRow make_profile_length_row(float ior, float g) {
    ProfileLengthRow row;
    float ti, tg;
    const int i = node_bracket(kProfileLengthIors, kProfileLengthIorCount, ior, ti);
    const int j = node_bracket(kProfileLengthGs, kProfileLengthGCount, g, tg);
    for (int k = 0; k < kProfileLengthColourCount; ++k)
        row.v[k] = (1.f - ti) * ((1.f - tg) * kProfileLengthTable[i][j][k] + tg * kProfileLengthTable[i][j + 1][k]) +
                   ti * ((1.f - tg) * kProfileLengthTable[i + 1][j][k] + tg * kProfileLengthTable[i + 1][j + 1][k]);
    return row;
}

}  // namespace rtsss
