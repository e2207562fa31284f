"""How `screen`'s far probe holds on thin parts (issue 13): thin parts of skin (the head's, mean free path 4 / 1.4 /
0.8 mm), a flat sheet and round rods of several radii, lit from behind only, so that all the diffusion the camera
sees comes through the far side. The diffusion layer of `screen` and `hybrid` against `trace` over the middle of the
part's top, per channel, with the standard error over seeds.

    python bench/screen_thin_parts.py [--seeds 6] [--spp 16] [--size 64]

`screen` traces one far-side probe per thin shading point, its distance drawn from a flat far face's weights
(screen_far_probe, docs/renderer.md "Thin parts"); the one point it replaced, where the thickness ray met the far
side, weighted by what a flat far face as wide as the probe ball would give, read 1.5-3.4x `trace`'s red on rods,
whose far face is only as wide as the rod. Results in docs/validation.md §5 and bench/RESULTS.md."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from rtsss.scene import Scene  # noqa: E402
from test_screen_space import PROFILE_ONLY, SKIN, rod, seed_means  # noqa: E402  (each lookup on seeds of its own)


def part(kind: str, size: float):
    """A sheet `size` thick below the plane y = 0, or a rod of radius `size` along x with its top at y = 0."""
    import trimesh
    if kind == "rod":
        return rod(size)
    m = trimesh.creation.box(bounds=[[-4, -size, -4], [4, 0, 4]])
    return {"type": "mesh", "positions": m.vertices.tolist(), "indices": m.faces.tolist(), "material": "skin"}


def scene(kind: str, size: float, px: int):
    # Looking straight down on the part's top, the frame 8 radii (or 2 cm) across; the light from below.
    half = 4.0 * (size if kind == "rod" else 0.0025)
    fov = float(np.degrees(2 * np.arctan(half / 0.5)))
    d = {"camera": {"position": [0, 0.5, 1e-4], "look_at": [0, 0, 0], "fov": fov},
         "film": {"width": px, "height": px, "spp": 4}, "integrator": {"type": "rtsss"},
         "materials": {"skin": dict(SKIN, scale=0.004)}, "shapes": [part(kind, size)],
         "lights": [{"type": "directional", "direction": [0, 1, 0], "irradiance": 1.0}]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Scene.from_dict(d)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--size", type=int, default=64)
    a = ap.parse_args(argv)
    c, w = a.size // 2, max(1, a.size // 24)
    region = np.s_[c - w:c + w, c - a.size // 4:c + a.size // 4]  # the rod's top: a third of its radius either side
    print(f"# {a.size}x{a.size}, {a.spp} spp x {a.seeds} seeds, the diffusion layer of the middle "
          f"{2 * w}x{a.size // 2} pixels, profile only, lit from below")
    print("| part | screen / trace (R G B) | hybrid / trace (R G B) |")
    print("|---|---|---|")
    for kind, size in (("sheet", 0.002), ("rod", 0.001), ("rod", 0.002), ("rod", 0.004), ("rod", 0.008)):
        sc = scene(kind, size, a.size)
        tr = seed_means(sc, a.seeds, region, spp=a.spp, probe_kernel="normal", **PROFILE_ONLY)
        cells = []
        for lookup in ("screen", "hybrid"):
            got = seed_means(sc, a.seeds, region, spp=a.spp, diffusion_lookup=lookup, **PROFILE_ONLY)
            r = got.mean(0) / tr.mean(0)
            se = r * np.sqrt(got.var(0, ddof=1) / got.mean(0) ** 2 / a.seeds
                             + tr.var(0, ddof=1) / tr.mean(0) ** 2 / a.seeds)
            cells.append(" ".join(f"{x:.2f}±{e:.2f}" for x, e in zip(r, se)))
        name = f"{kind} {size * 1000:g} mm" + (" radius" if kind == "rod" else " thick")
        print(f"| {name} | {cells[0]} | {cells[1]} |", flush=True)


if __name__ == "__main__":
    main()
