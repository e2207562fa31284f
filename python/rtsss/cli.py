"""The ``rtsss`` command line."""

from __future__ import annotations

import argparse
import sys

import numpy as np


def _selfcheck() -> int:
    """Quick numerical self-check of the material library (seconds)."""
    from . import lib, validation

    rng = np.random.default_rng()
    checks = []
    # The profile integrates to its albedo.
    A, d = 0.8, 0.37
    r = np.geomspace(1e-6, 60 * d, 200001)
    integral = np.trapezoid(lib.burley_profile(r, A, d) * 2 * np.pi * r, r)
    checks.append(("Burley profile integrates to A", abs(integral - A) < 2e-3 * A))
    # HG mean cosine is g.
    g = 0.7
    cos = lib.hg_sample_cos_theta(rng.random(400000), g)
    checks.append(("HG mean cosine equals g", abs(cos.mean() - g) < 5 * cos.std() / np.sqrt(cos.size)))
    # Albedo mapping round-trips.
    c = np.linspace(0, 1, 101)
    back = lib.transmission_color_from_albedo(lib.single_scattering_albedo(c, 0.3), 0.3)
    checks.append(("albedo mapping round-trips", float(np.max(np.abs(back - c))) < 2e-3))
    # A small searchlight walk agrees with the profile's total albedo order of magnitude.
    sl = validation.searchlight(0.99, photons=20000, threads=1)
    checks.append(("searchlight walk runs", 0.5 < sl.reflectance < 1.0))
    ok = True
    for name, passed in checks:
        print(f"  [{'ok' if passed else 'FAIL'}] {name}")
        ok &= bool(passed)
    return 0 if ok else 1


def main(argv=None) -> int:
    from . import __version__

    parser = argparse.ArgumentParser(prog="rtsss", description="Ray-traced subsurface scattering.")
    parser.add_argument("--version", action="version", version=f"rtsss {__version__}")
    sub = parser.add_subparsers(dest="command")
    sub.add_parser("selfcheck", help="run a quick numerical self-check of the material library")
    sub.add_parser("render", help="render a scene (the renderer is not built yet: runs the self-check)")
    args = parser.parse_args(argv)
    if args.command in (None, "render", "selfcheck"):
        print(f"rtsss {__version__}: material library self-check")
        return _selfcheck()
    parser.print_help()
    return 2


if __name__ == "__main__":
    sys.exit(main())
