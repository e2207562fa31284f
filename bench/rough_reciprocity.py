"""Reciprocity of the random walk's rough_dielectric interface on a thick slab (docs/validation.md section 1):
a directional light at THETA_L and a camera at THETA_C (degrees from the normal, opposite azimuths), then
swapped. For a reciprocal BSSRDF the slab's effective BRDF f(l, c) = value / (E cos theta_l) is the same both
ways; the walk's energy compensation depends on the outgoing direction only, so it need not be. Colour (0.8,
0.5, 0.35), g 0, ior 1.4, irradiance 1. The light from below the interface (the render minus a colour-0
render) is also held against rtsss.exact.rough_half_space at the same angles (an exit-cosine bin of +-0.01).

    python bench/rough_reciprocity.py ROUGHNESS[,ROUGHNESS...] SPP [THETA_L THETA_C]
"""

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))
from render_util import camera, run  # noqa: E402
from slab_scenes import MFP, albedo, slab_scene  # noqa: E402

from rtsss import exact  # noqa: E402


def brdf(roughness, theta_l, theta_c, spp, seed, black=False):
    """f(l, c) per channel and its standard error: the camera at theta_c on +x, the light from theta_l on -x
    (black: transmission_color 0, the interface's own reflection alone)."""
    core = slab_scene(np.inf, 0.0, 1.4, "R", roughness=roughness)
    if black:
        core["materials"][0]["transmission_color"] = [0.0, 0.0, 0.0]
    tc, tl = math.radians(theta_c), math.radians(theta_l)
    core["camera"] = camera((50 * MFP * math.sin(tc), 50 * MFP * math.cos(tc), 0), (0, 0, 0), 8, 8, fov=0.5,
                            up=(0, 0, 1))
    core["lights"] = [{"type": "directional", "direction": [math.sin(tl), -math.cos(tl), 0.0],
                       "irradiance": [1.0, 1.0, 1.0]}]
    r = run(core, "randomwalk", spp, seed=seed, interface="rough_dielectric", max_depth=64, specular=False)
    px = r.color.reshape(-1, 3).astype(np.float64)
    c = math.cos(tl)
    return px.mean(0) / c, px.std(0, ddof=1) / math.sqrt(len(px)) / c


def main():
    roughness, spp = [float(a) for a in sys.argv[1].split(",")], int(sys.argv[2])
    tl, tcam = (float(sys.argv[3]), float(sys.argv[4])) if len(sys.argv) > 4 else (20.0, 60.0)
    mu_l, mu_c = math.cos(math.radians(tl)), math.cos(math.radians(tcam))
    for ro in roughness:
        a, sa = brdf(ro, tl, tcam, spp, 5)
        b, sb = brdf(ro, tcam, tl, spp, 6)
        z = (a - b) / np.hypot(sa, sb)
        print(f"roughness {ro}: f(light {tl}, camera {tcam}) {np.round(a, 4)}, swapped {np.round(b, 4)}: "
              f"{np.round(100 * (a / b - 1), 2)} % (z {np.round(z, 1)})", flush=True)
        # The light from below the interface alone, against the exact rough half-space (azimuth-averaged,
        # which for isotropic scattering is the whole of it): the walk's render minus its colour-0 render.
        for (l, c, mc, seed, (v, sv)) in ((tl, tcam, mu_c, 7, (a, sa)), (tcam, tl, mu_l, 9, (b, sb))):
            v0, s0 = brdf(ro, l, c, spp, seed, black=True)
            ref = exact.rough_half_space(albedo(0.0, 1.4, ro), 1.4, ro, 400_000, seed=seed, mu0=math.cos(math.radians(l)),
                                         exit_cosines=[mc - 0.01, mc + 0.01])
            sub = v - v0
            print(f"  below the interface, light {l}, camera {c}: walk {np.round(sub, 4)} (se "
                  f"{np.round(np.hypot(sv, s0), 4)}), exact {np.round(ref.exit[0], 4)}: "
                  f"{np.round(100 * (sub / ref.exit[0] - 1), 1)} %", flush=True)


if __name__ == "__main__":
    main()
