"""Forward scattering on a curved object (docs/validation.md section 4; the scene check's warning,
rtsss.scene.geometry.mean_free_path_note): a unit sphere of transmission_color 1 under a constant white sky,
specular off, rtsss against the random walk, the mean over the sphere's pixels, for g in {0, 0.5, 0.9} and
transport mean free paths 0.1, 0.3 and 1.

    python bench/forward_scattering.py [--size 24] [--spp 16] [--seed 1]
"""

import argparse
import warnings

import rtsss


def furnace(mat, integrator, size, spp, seed):
    s = rtsss.Scene()
    s.add_material("m", "subsurface", **mat)
    s.add_shape("sphere", radius=1, material="m", subdivisions=3)
    s.add_light("constant", radiance=1)
    s.set_camera((0, 0, 4), (0, 0, 0), fov=40)
    s.set_film(size, size, spp)
    r = rtsss.render(s, seed=seed, integrator=integrator, specular=False)
    return float(r.color[r.aovs["depth"][..., 0] > 0].mean())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=24)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    warnings.simplefilter("ignore")   # the scene check's own note on these materials
    print("| g | mfp | transport mfp | rtsss | walk |\n|---|---|---|---|---|")
    for g in (0.0, 0.5, 0.9):
        for transport in (0.1, 0.3, 1.0):
            m = dict(transmission_color=1.0, scattering_color=1.0, scale=transport * (1 - g), anisotropy=g)
            row = [furnace(m, i, a.size, a.spp, a.seed) for i in ("rtsss", "randomwalk")]
            print(f"| {g:g} | {transport * (1 - g):.3g} | {transport:g} | {row[0]:.3f} | {row[1]:.3f} |", flush=True)


if __name__ == "__main__":
    main()
