"""The colour a thick slab shows behind the walk's rough_dielectric interface, against its transmission_color
(docs/validation.md section 3, "The reference's interface"): URU by reciprocity (a camera at K = 4
Gauss-Legendre angles under an upper-hemisphere sky), the interface's own reflection R from a colour-0
render, shown = (URU - R) / (1 - R); colour (0.8, 0.5, 0.35), g 0, ior 1.4.

    python bench/rough_colour.py ROUGHNESS[,ROUGHNESS...] SPP

It measures the rtsss on the path (PYTHONPATH=SITE measures another build, as the tenth session's
experiment with the missing microfacet energy given to reflection only did).
"""

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))
from render_util import camera, run  # noqa: E402
from slab_scenes import MFP, TC, slab_scene  # noqa: E402

X, W = np.polynomial.legendre.leggauss(4)
MU, W = 0.5 * (X + 1), 0.5 * W


def tilted(core, mu):
    s = np.sqrt(max(0.0, 1 - mu * mu))
    core = dict(core)
    core["camera"] = camera((50 * MFP * s, 50 * MFP * mu, 0), (0, 0, 0), 8, 8, fov=0.5, up=(0, 0, 1))
    return core


def tilted_below(core, b, mu):
    """The camera of a slab b mfp thick (slab_scene's "T") at cosine mu below its lower face, 50 mfp away: it
    sees UT1(mu) by reciprocity (tilted's twin from below)."""
    s, t = np.sqrt(max(0.0, 1 - mu * mu)), b * MFP
    return dict(core, camera=camera((50 * MFP * s, -t - 50 * MFP * mu, 0), (0, -t, 0), 8, 8, fov=0.5, up=(0, 0, 1)))


def uru(core, spp, seed, integrator="randomwalk", interface="rough_dielectric", **opts):
    """(URU, its standard error) per channel; opts: more render options."""
    means, ses = [], []
    for k, mu in enumerate(MU):
        r = run(tilted(core, mu), integrator, spp, seed=seed + k, interface=interface, max_depth=64, **opts)
        px = r.color.reshape(-1, 3).astype(np.float64)
        means.append(px.mean(0))
        ses.append(px.std(0, ddof=1) / np.sqrt(len(px)))
    means, ses = np.array(means), np.array(ses)
    return 2 * np.sum((W * MU)[:, None] * means, 0), 2 * np.sqrt(np.sum(((W * MU)[:, None] * ses) ** 2, 0))


def main():
    roughness, spp = [float(a) for a in sys.argv[1].split(",")], int(sys.argv[2])
    tc = np.array(TC)
    for ro in roughness:
        q, q_se = uru(slab_scene(np.inf, 0.0, 1.4, "R", roughness=ro), spp, 11)
        black = slab_scene(np.inf, 0.0, 1.4, "R", roughness=ro)
        for m in black["materials"]:
            if m.get("type") == "subsurface":
                m["transmission_color"] = [0.0, 0.0, 0.0]
        q0, _ = uru(black, 64, 99)
        shown = (q - q0) / (1 - q0)
        print(f"roughness {ro}: shows {np.round(shown, 4)}: {np.round(100 * (shown / tc - 1), 2)} % of {TC} "
              f"(standard error {np.round(100 * q_se / (1 - q0) / tc, 2)} %)", flush=True)


if __name__ == "__main__":
    main()
