"""The random walk's rough_dielectric interface against the exact rough half-space (docs/validation.md section
3, "The reference's interface"): a thick slab under an upper-hemisphere sky, its diffuse-incidence reflectance
URU (by reciprocity, a camera at K = 4 Gauss-Legendre angles) and the interface's own reflection R0 (a colour-0
render), against rtsss.exact.rough_half_space (the whole microsurface bounce by bounce, 1-D transport, Monte
Carlo noise only) at the same single-scattering albedo; colour (0.8, 0.5, 0.35), g 0, ior IOR (1.4).

    python bench/rough_reference.py ROUGHNESS[,ROUGHNESS...] SPP [PHOTONS [IOR]]
"""

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))
from rough_colour import uru  # noqa: E402
from slab_scenes import TC, albedo, slab_scene  # noqa: E402

from rtsss import exact  # noqa: E402


def main():
    roughness, spp = [float(a) for a in sys.argv[1].split(",")], int(sys.argv[2])
    photons = int(sys.argv[3]) if len(sys.argv) > 3 else 400_000
    ior = float(sys.argv[4]) if len(sys.argv) > 4 else 1.4
    tc = np.array(TC)
    for ro in roughness:
        t0 = time.time()
        q, q_se = uru(slab_scene(np.inf, 0.0, ior, "R", roughness=ro), spp, 11)
        black = slab_scene(np.inf, 0.0, ior, "R", roughness=ro)
        for m in black["materials"]:
            if m.get("type") == "subsurface":
                m["transmission_color"] = [0.0, 0.0, 0.0]
        q0, q0_se = uru(black, 64, 99)
        t1 = time.time()
        ref = exact.rough_half_space(albedo(0.0, ior, ro), ior, ro, photons, seed=int(1000 * ro) + 7)
        t2 = time.time()
        z = (q - ref.URU) / np.hypot(q_se, ref.URU_se)
        shown, shown_ref = (q - q0) / (1 - q0), (ref.URU - ref.R0) / (1 - ref.R0)
        print(f"ior {ior}, roughness {ro}: walk URU {np.round(q, 4)} (se {np.round(q_se, 4)}), R0 {np.round(q0.mean(), 4)}; "
              f"exact URU {np.round(ref.URU, 4)} (se {np.round(ref.URU_se, 4)}), R0 {ref.R0:.4f}; "
              f"walk - exact {np.round(100 * (q / ref.URU - 1), 2)} % (z {np.round(z, 1)}); colour shown: walk "
              f"{np.round(100 * (shown / tc - 1), 2)} %, exact {np.round(100 * (shown_ref / tc - 1), 2)} % of {TC}; "
              f"{t1 - t0:.0f} s + {t2 - t1:.0f} s", flush=True)


if __name__ == "__main__":
    main()
