#!/usr/bin/env python3
"""Generates include/rtsss/profile_length_data.h: how much wider a smooth dielectric interface makes the
diffusion profile of a semi-infinite medium than Christensen-Burley's fit draws it (docs/theory.md §3.3).

The Christensen-Burley profile was fitted to media with no interface. Behind one of ior n the same colour
needs a higher single-scattering albedo (the boundary-aware colour map), and internal reflection carries
the light further before it leaves, so the light spreads wider than the fit's d = l / s(c) says: at ior
1.4 its mean exit radius is twice the fit's (docs/validation-library.md). For each (ior, g, colour) node
this script runs the searchlight walk (src/validation: uniform diffuse light outside, refracted in through
a smooth interface of ior n, Fresnel reflection and total internal reflection inside, HG scattering) at
the albedo the smooth colour map gives that colour, and stores

    v = ln( (<r>_n / l_n) / (<r>_1 / l_1) ),

<r> the walk's mean exit radius and l the transport mean free path 1 / (1 - g alpha) (in mean free paths),
at ior n and at ior 1 (no interface). The Christensen-Burley fit's mean radius is 2.5 d = 2.5 l / s(c) at
both, so e^v is the factor by which d must grow behind the interface to carry the light as far as the
walk does; s(c) cancels, so it holds for every fit. At ior 1 v = 0: the fit keeps its own shape there.
rtsss/profile_length.h reads the table (ProfileLengthRow, make_profile_length_row).

    .venv/bin/python bench/profile_length_table.py [--photons N] [--check N] [--out PATH]

--check N measures only: N random (ior, g, colour) off the nodes, the table's factor against a fresh walk.
"""

from __future__ import annotations

import argparse
import math
import re
import secrets
import sys
import time
from pathlib import Path

import numpy as np

from rtsss import lib, validation

ROOT = Path(__file__).resolve().parents[1]
IORS = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.8, 2.0, 2.5, 3.0]
GS = [-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.8, 0.9]
COLOURS = [j / 16 for j in range(1, 16)]  # clamped outside [1/16, 15/16]
EDGES = np.concatenate([[0.0], np.geomspace(0.01, 1e4, 240)])


def mean_radius(ior: float, g: float, c: float, photons: int, seed: int) -> float:
    """The searchlight walk's mean exit radius over transport mean free path (in mean free paths)."""
    a = float(lib.albedo_map_single_scattering_albedo(c, g, ior))
    r = validation.searchlight(a, g, "diffuse_dielectric", ior, photons=photons, seed=seed, r_edges=EDGES)
    e = r.R * np.pi * (EDGES[1:] ** 2 - EDGES[:-1] ** 2)
    mid = 0.5 * (EDGES[1:] + EDGES[:-1])
    return float((e * mid).sum() / e.sum()) * (1.0 - g * a)


def log_factor(ior: float, g: float, c: float, photons: int, seed: int, base: dict | None = None) -> float:
    key = (g, c)
    m1 = base[key] if base is not None and key in base else mean_radius(1.0, g, c, photons, seed + 1)
    return math.log(mean_radius(ior, g, c, photons, seed) / m1)


def table(photons: int, seed: int) -> np.ndarray:
    base = {(g, c): mean_radius(1.0, g, c, photons, seed + 7 * k) for k, (g, c) in
            enumerate((g, c) for g in GS for c in COLOURS)}
    out = np.zeros((len(IORS), len(GS), len(COLOURS)))
    for i, n in enumerate(IORS[1:], start=1):
        t0 = time.time()
        for j, g in enumerate(GS):
            for k, c in enumerate(COLOURS):
                out[i, j, k] = log_factor(n, g, c, photons, seed + 1000 * (i * 64 + j * 16 + k) + 3, base)
        print(f"ior {n}: {time.time() - t0:.0f} s, factor at g 0, c 0.5: {math.exp(out[i, 3, 7]):.3f}", flush=True)
    return out


def interp(tab: np.ndarray, ior: float, g: float, c: float) -> float:
    """What rtsss/profile_length.h computes: trilinear in (ior, g, colour), clamped to the nodes."""
    def axis(nodes, x):
        x = min(max(x, nodes[0]), nodes[-1])
        i = min(int(np.searchsorted(nodes, x, side="right")) - 1, len(nodes) - 2)
        return i, (x - nodes[i]) / (nodes[i + 1] - nodes[i])
    (i, ti), (j, tj), (k, tk) = axis(IORS, ior), axis(GS, g), axis(COLOURS, c)
    v = 0.0
    for a, wa in ((i, 1 - ti), (i + 1, ti)):
        for b, wb in ((j, 1 - tj), (j + 1, tj)):
            for d, wd in ((k, 1 - tk), (k + 1, tk)):
                v += wa * wb * wd * tab[a, b, d]
    return v


def read_table(path: Path = ROOT / "include/rtsss/profile_length_data.h") -> np.ndarray:
    """The shipped table, parsed from the header."""
    text = Path(path).read_text()
    body = text[text.index("kProfileLengthTable"):]
    nums = [float(x.rstrip("f")) for x in re.findall(r"-?\d+\.\d+f", body[body.index("= {"):])]
    return np.array(nums).reshape(len(IORS), len(GS), len(COLOURS))


def check(n: int, photons: int, seed: int, path: Path = ROOT / "include/rtsss/profile_length_data.h") -> str:
    tab = read_table(path)
    rng = np.random.default_rng(seed)
    errs = []
    for _ in range(n):
        ior, g, c = rng.uniform(1.0, 2.0), rng.uniform(-0.6, 0.6), rng.uniform(0.1, 0.85)
        want = log_factor(ior, g, c, photons, int(rng.integers(1 << 40)))
        errs.append(math.exp(interp(tab, ior, g, c) - want) - 1)
    e = np.abs(errs)
    return (f"factor against a fresh walk at {n} random (ior in [1, 2], g in [-0.6, 0.6], colour in [0.1, 0.85]; "
            f"seed {seed}, {photons} photons): mean {100 * e.mean():.2f}%, max {100 * e.max():.2f}%")


def header(tab: np.ndarray, photons: int, seed: int, seconds: float, measured: str) -> str:
    fmt = lambda xs: "{" + ", ".join(f"{x:.5f}f" for x in xs) + "}"  # noqa: E731
    rows = []
    for i, n in enumerate(IORS):
        rows.append(f"    {{  // ior {n:g}")
        for j, g in enumerate(GS):
            rows.append(f"        {fmt(tab[i, j])},  // g {g:g}")
        rows.append("    },")
    return f"""// rtsss/profile_length_data.h - GENERATED by bench/profile_length_table.py; do not edit.
// How much a smooth dielectric interface widens the diffusion profile of a semi-infinite medium
// (docs/theory.md §3.3): v = ln of the searchlight walk's mean exit radius per transport mean free
// path behind an interface of ior n over the same without one (ior 1), for uniform diffuse light
// outside, at the albedo the smooth colour map gives each colour; e^v scales the profile's d.
// Nodes: kProfileLengthIors x kProfileLengthGs x kProfileLengthColours ({photons} photons a walk, seed {seed},
// {seconds:.0f} s). rtsss/profile_length.h reads it, trilinearly, clamped to the nodes.
// Measured: {measured}.
#pragma once

namespace rtsss {{

constexpr int kProfileLengthIorCount = {len(IORS)};
constexpr int kProfileLengthGCount = {len(GS)};
constexpr int kProfileLengthColourCount = {len(COLOURS)};
inline constexpr float kProfileLengthIors[kProfileLengthIorCount] = {fmt(IORS)};
inline constexpr float kProfileLengthGs[kProfileLengthGCount] = {fmt(GS)};
// colour nodes j / 16, j = 1 .. 15
// [ior][g][colour]
inline constexpr float kProfileLengthTable[kProfileLengthIorCount][kProfileLengthGCount][kProfileLengthColourCount] = {{
{chr(10).join(rows)}
}};

}}  // namespace rtsss
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--photons", type=int, default=60000)
    ap.add_argument("--seed", type=int, default=secrets.randbits(30))
    ap.add_argument("--check", type=int, default=0, help="measure only, at N random points")
    ap.add_argument("--stamp", action="store_true", help="with --check: write the measurement into the header")
    ap.add_argument("--out", default=str(ROOT / "include/rtsss/profile_length_data.h"))
    a = ap.parse_args(argv)
    if a.check:
        measured = check(a.check, 4 * a.photons, a.seed, Path(a.out))
        print(measured)
        if a.stamp:
            text = Path(a.out).read_text()
            text = re.sub(r"// Measured: .*\n", lambda _: f"// Measured: {measured}.\n", text, count=1)
            Path(a.out).write_text(text)
        return 0
    t0 = time.time()
    tab = table(a.photons, a.seed)
    seconds = time.time() - t0
    Path(a.out).write_text(header(tab, a.photons, a.seed, seconds, "(being measured)"))
    measured = check(24, a.photons, a.seed + 1, Path(a.out))
    Path(a.out).write_text(header(tab, a.photons, a.seed, seconds, measured))
    print(f"wrote {a.out} ({seconds:.0f} s); {measured}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
