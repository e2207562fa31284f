"""sss_roulette (docs/theory.md §7.5) on the CPU: the render time of the real-time settings with the roulette off
(0) and on (the default 1/16, and others given), and the means of the transmission and single-scattering AOVs with
their standard errors over seeds, so that the saving and the unbiasedness are read in one run.

    .venv/bin/python bench/roulette.py [--scenes head,dragon,default] [--size 128] [--spp 8] [--seeds 4]
        [--taus 0,0.0625,0.25] [--lookup screen] [--no-diffusion]

--no-diffusion times transmission and single scattering alone (the profile's lookups off), the part the roulette
acts on.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rtsss  # noqa: E402
from screen_space import ratio, scene_named  # noqa: E402

REALTIME = rtsss.settings("realtime")  # (its lookup replaced by --lookup)
AOVS = ("transmission", "single_scattering", "color")


def run(scene, tau: float, spp: int, seeds: int, seed0: int, lookup: str, diffusion: bool = True):
    """Per seed: the object's mean of each AOV (per channel); the per-pixel variance over the seeds of the
    single-scattering layer (mean over the object and the channels); the total render time."""
    out, took, ss = {a: [] for a in AOVS}, 0.0, []
    for s in range(seeds):
        t0 = time.perf_counter()
        r = rtsss.render(scene, spp=spp, seed=seed0 + s, **dict(REALTIME, diffusion_lookup=lookup),
                         sss_roulette=tau, diffusion=diffusion)
        took += time.perf_counter() - t0
        hit = r.aovs["depth"][..., 0] > 0
        for a in AOVS:
            out[a].append(r.aovs[a][hit].mean(0))
        ss.append(r.aovs["single_scattering"])
    var = np.var(ss, axis=0, ddof=1)
    return {a: np.array(v) for a, v in out.items()}, (float(var.mean()), float(np.median(var[var > 0]))), took


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="head,dragon,default")
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--spp", type=int, default=8)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--seed", type=int, default=5000)
    ap.add_argument("--taus", default="0,0.0625,0.25")
    ap.add_argument("--lookup", default="screen", choices=("trace", "screen", "hybrid"))
    ap.add_argument("--no-diffusion", action="store_true")
    a = ap.parse_args(argv)
    taus = [float(t) for t in a.taus.split(",")]
    print(f"{a.size}x{a.size}, {a.spp} spp x {a.seeds} seeds, lookup {a.lookup}, real-time settings {REALTIME}"
          + (", diffusion off" if a.no_diffusion else ""))
    print("| scene | sss_roulette | time / time at 0 | transmission, % of 0 (R/G/B, s.e.) | single scattering | "
          "colour | single scattering's per-pixel variance / at 0: mean / median over the pixels |")
    print("|---|---|---|---|---|---|---|")
    for name in a.scenes.split(","):
        scene = scene_named(name, a.size)
        if scene is None:
            print(f"| {name} | (asset missing) |")
            continue
        base, v_base, t_base = run(scene, 0.0, a.spp, a.seeds, a.seed, a.lookup, not a.no_diffusion)
        for tau in taus:
            got, v, took = (base, v_base, t_base) if tau == 0 else run(scene, tau, a.spp, a.seeds, a.seed + 100, a.lookup,
                                                                     not a.no_diffusion)
            cells = []
            for aov in AOVS:
                d, e = ratio(got[aov], base[aov])
                cells.append(" / ".join(f"{100 * x:+.1f}" for x in d) + " (" + " / ".join(f"{100 * x:.1f}" for x in e)
                             + ")")
            print(f"| {name} | {tau:g} | {took / t_base:.3f} | " + " | ".join(cells) +
                  f" | {v[0] / v_base[0]:.2f} / {v[1] / v_base[1]:.2f} |")


if __name__ == "__main__":
    main()
