"""The ground-truth study: where the diffusion profile fails, and how much
ray-traced transmission and single scattering repair it (docs/validation.md
summarises; this script writes every number to docs/validation-data.md).

Renders each scene with every integrator variant of study_scenes.VARIANTS
and with the `randomwalk` ground truth (same boundary model, the diffuse
one, specular layer off), compares, and writes tables, plots and images.

    .dev/bin/python bench/study.py [--quick] [--out docs]      # needs matplotlib

Every number in docs/validation-data.md comes from one run of this script; the
command line and the machine are recorded at its top.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

import asset_scenes  # noqa: E402
from study_scenes import (MFP, VARIANTS, patch_mean, render_variant, shell_scene, slab_scene,  # noqa: E402
                          sphere_scene)

from rtsss import __version__  # noqa: E402
from rtsss.compare import compare_images, tonemap_srgb8  # noqa: E402

MAIN = ["diffusion", "diffusion+transmission", "rtsss", "diffusion (all hits)", "rtsss (all hits)", "rtxcr"]
RTXCR_SINGLE = ["rtsss+ss_uniform", "rtsss+probe_axis", "rtsss+first_hit", "rtsss+center_light"]


def rel(m, r):
    return (m - r) / r if r > 0 else float("nan")


def slab_study(thicknesses, spp_ref, spp):
    rows = []
    for backlit in (True, False):
        for T in thicknesses:
            core = slab_scene(T, backlit, pixels=16)
            ref = render_variant(core, "randomwalk", spp_ref, seed=1001)
            mr, sr = patch_mean(ref.color)
            for v in VARIANTS:
                r = render_variant(core, v, spp, seed=7)
                m, s = patch_mean(r.color)
                rows.append(dict(scene="slab", lit="back" if backlit else "front", T=T, variant=v, value=m,
                                 ref=mr, ref_se=sr, err=rel(m, mr), se=s, seconds=r.seconds,
                                 ref_seconds=ref.seconds, spp=spp, ref_spp=spp_ref))
            print(f"slab {'back' if backlit else 'front'}lit T={T}: ref {mr:.4g}", flush=True)
    return rows


def image_errors(img, ref, mask):
    """Mean relative error of the masked image sum (bias-like) and relative RMSE
    over masked pixels after 2x2 box filtering (noise reduced)."""
    bias = rel(float(img[mask].sum()), float(ref[mask].sum()))

    def box(a):
        h, w = a.shape[0] // 2 * 2, a.shape[1] // 2 * 2
        return a[:h, :w].reshape(h // 2, 2, w // 2, 2, -1).mean(axis=(1, 3))
    m = box(mask[..., None].astype(float))[..., 0] > 0.99
    bi, br = box(img), box(ref)
    c = compare_images(bi[m][None], br[m][None], with_flip=False)
    return bias, c.relative_rmse_all


def shell_study(ks, spp_ref, spp, pixels, images_out):
    rows, pics = [], {}
    t_ref = 3e-3  # the shell is 1-6 mm thick: thickness / mfp ~ 3 mm / mfp
    for k in ks:
        core = shell_scene(t_ref / k, pixels=pixels)
        ref = render_variant(core, "randomwalk", spp_ref, seed=2001)
        mask = ref.aovs["depth"][..., 0] > 0
        for v in VARIANTS:
            r = render_variant(core, v, spp, seed=9)
            bias, rrmse = image_errors(r.color, ref.color, mask)
            rows.append(dict(scene="shell", k=k, variant=v, bias=bias, rrmse=rrmse, seconds=r.seconds,
                             ref_seconds=ref.seconds))
            if k == ks[len(ks) // 2] and v in ("diffusion", "rtsss", "rtxcr", "diffusion (all hits)"):
                pics[v] = r.color
        if k == ks[len(ks) // 2]:
            pics["randomwalk"] = ref.color
        print(f"shell thickness/mfp ~{k}: done", flush=True)
    if pics:
        order = ["randomwalk", "rtsss", "diffusion", "diffusion (all hits)", "rtxcr"]
        scale = 0.8 / max(float(np.percentile(pics["randomwalk"], 99)), 1e-6)
        strip = np.concatenate([tonemap_srgb8(pics[n] * scale) for n in order if n in pics], axis=1)
        strip = np.repeat(np.repeat(strip, 4, axis=0), 4, axis=1)  # 4x nearest-neighbour, for reading
        from rtsss.imageio import write_png_srgb8
        write_png_srgb8(images_out / "validation_shell.png", strip)
    return rows


def sphere_study(spp_ref, spp):
    core = sphere_scene(20.0, pixels=32)
    ref = render_variant(core, "randomwalk", spp_ref, seed=3001)
    mask = ref.aovs["depth"][..., 0] > 0
    rows = []
    for v in VARIANTS:
        r = render_variant(core, v, spp, seed=11)
        bias, rrmse = image_errors(r.color, ref.color, mask)
        rows.append(dict(scene="sphere", variant=v, bias=bias, rrmse=rrmse, seconds=r.seconds))
    print("thick sphere: done", flush=True)
    return rows


def head_study(spp_ref, spp, pixels):
    d = asset_scenes.head_scene(pixels, pixels, env=False)
    if d is None:
        return []
    from rtsss import Scene
    core = Scene.from_dict(d).to_core()
    ref = render_variant(core, "randomwalk", spp_ref, seed=4001)
    mask = ref.aovs["depth"][..., 0] > 0
    rows = []
    for v in ("diffusion", "diffusion+transmission", "rtsss", "diffusion (all hits)", "rtxcr"):
        r = render_variant(core, v, spp, seed=13)
        bias, rrmse = image_errors(r.color, ref.color, mask)
        rows.append(dict(scene="head", variant=v, bias=bias, rrmse=rrmse, seconds=r.seconds, ref_seconds=ref.seconds))
    print("head: done", flush=True)
    return rows


def equal_time(spp_rtsss, spp_truth):
    """rtsss at spp_rtsss against randomwalk given the same wall time, both
    judged against a high-spp randomwalk: the backlit 1-mfp slab, the shell,
    and the thick front-lit sphere (long walks)."""
    out = []
    for name, core in (("slab 1 mfp backlit", slab_scene(1.0, True, pixels=32)),
                       ("shell ~2 mfp", shell_scene(1.5e-3, pixels=32)),
                       ("sphere 20 mfp front-lit", sphere_scene(20.0, pixels=32))):
        truth = render_variant(core, "randomwalk", spp_truth, seed=5001)
        mask = truth.aovs["depth"][..., 0] > 0
        a = render_variant(core, "rtsss", spp_rtsss, seed=21)
        # Calibrate randomwalk's spp to rtsss's time.
        probe = render_variant(core, "randomwalk", 8, seed=22)
        spp_rw = max(1, int(round(8 * a.seconds / probe.seconds)))
        b = render_variant(core, "randomwalk", spp_rw, seed=23)
        ea = image_errors(a.color, truth.color, mask)
        eb = image_errors(b.color, truth.color, mask)
        out.append(dict(scene=name, rtsss_spp=spp_rtsss, rtsss_s=a.seconds, rw_spp=spp_rw, rw_s=b.seconds,
                        rtsss_bias=ea[0], rtsss_rrmse=ea[1], rw_bias=eb[0], rw_rrmse=eb[1]))
    print("equal time: done", flush=True)
    return out


def plot(slab_rows, shell_rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, lit in zip(axes[:2], ("back", "front")):
        for v in MAIN:
            pts = sorted((r["T"], abs(r["err"])) for r in slab_rows if r["lit"] == lit and r["variant"] == v)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=v)
        ax.set_xscale("log"); ax.set_yscale("log")
        ax.set_xlabel("slab thickness (mean free paths)"); ax.set_ylabel("|relative error| of radiance")
        ax.set_title(f"slab, {lit}-lit"); ax.grid(True, which="both", alpha=0.3)
    for v in MAIN:
        pts = sorted((r["k"], r["rrmse"]) for r in shell_rows if r["variant"] == v)
        axes[2].plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=v)
    axes[2].set_xscale("log"); axes[2].set_yscale("log")
    axes[2].set_xlabel("shell thickness (~ mean free paths)"); axes[2].set_ylabel("relative RMSE (2x2 filtered)")
    axes[2].set_title("ear-like shell, backlit"); axes[2].grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def write_doc(out, meta, slab_rows, shell_rows, sphere_rows, head_rows, eq_rows):
    L = []
    w = L.append
    w("# Ground-truth study: the diffusion profile, transmission and single scattering\n")
    w(f"Generated by `{meta['command']}` on {meta['machine']} (rtsss {__version__}, {meta['seconds']:.0f} s). "
      "Ground truth: the `randomwalk` integrator (volumetric path tracing in the same homogeneous medium, "
      "HG phase, the same diffuse boundary model, next-event estimation at every exit). Specular layer off in "
      "every render, so only subsurface transport differs. Medium: grey, transmission_color 0.8 "
      "(single-scattering albedo 0.991), isotropic, mean free path 1 mm.\n")
    w("Variants (options of the `rtsss` integrator):\n")
    for v, o in VARIANTS.items():
        w(f"* `{v}`: `{o}`")
    w("")
    w("![error against thickness](img/validation_thickness.png)\n")
    w("## Slabs: relative error of the radiance seen head-on\n")
    w(f"Central 4 x 4 mfp patch of a 60 mfp wide slab, 16 x 16 pixels; variants at {slab_rows[0]['spp']} spp, "
      f"ground truth at {slab_rows[0]['ref_spp']} spp (its own relative standard error in the `truth` column). "
      "Signed errors: negative = too dark.\n")
    for lit in ("back", "front"):
        w(f"### {lit}-lit\n")
        Ts = sorted({r["T"] for r in slab_rows})
        w("| variant | " + " | ".join(f"T = {t:g}" for t in Ts) + " |")
        w("|---|" + "---|" * len(Ts))
        truth = {r["T"]: (r["ref"], r["ref_se"]) for r in slab_rows if r["lit"] == lit}
        w("| truth (radiance, rel. s.e.) | " + " | ".join(f"{truth[t][0]:.4g} ({truth[t][1] / truth[t][0]:.1%})"
                                                       for t in Ts) + " |")
        for v in VARIANTS:
            e = {r["T"]: r["err"] for r in slab_rows if r["lit"] == lit and r["variant"] == v}
            w(f"| {v} | " + " | ".join(f"{e[t]:+.1%}" for t in Ts) + " |")
        w("")
    w("## Ear-like shell (default scene), backlit\n")
    w("The shell is 1-6 mm thick; its medium's mean free path is set to 3 mm / k, so k is about its thickness "
      "in mean free paths. `bias`: relative error of the summed radiance over the shell; `rRMSE`: relative RMSE "
      "per pixel after 2 x 2 filtering (includes the noise of both images).\n")
    ks = sorted({r["k"] for r in shell_rows})
    w("| variant | " + " | ".join(f"k = {k:g} bias / rRMSE" for k in ks) + " | time (s, last k) |")
    w("|---|" + "---|" * (len(ks) + 1))
    for v in VARIANTS:
        e = {r["k"]: r for r in shell_rows if r["variant"] == v}
        w(f"| {v} | " + " | ".join(f"{e[k]['bias']:+.1%} / {e[k]['rrmse']:.2f}" for k in ks)
          + f" | {e[ks[-1]]['seconds']:.2f} |")
    w(f"\nGround-truth render time at the last k: {shell_rows[-1]['ref_seconds']:.1f} s.\n")
    w("![shell](img/validation_shell.png)\n")
    w("Left to right: ground truth, rtsss, diffusion only, diffusion with all hits, rtxcr (k in the middle of "
      "the sweep, same exposure).\n")
    w("## Thick sphere (radius 20 mfp), front-lit\n")
    w("| variant | bias | rRMSE | time (s) |")
    w("|---|---|---|---|")
    for r in sphere_rows:
        w(f"| {r['variant']} | {r['bias']:+.1%} | {r['rrmse']:.3f} | {r['seconds']:.2f} |")
    w("")
    if head_rows:
        w("## Head (../shared/assets/lps_head.obj), backlit\n")
        w("| variant | bias | rRMSE | time (s) |")
        w("|---|---|---|---|")
        for r in head_rows:
            w(f"| {r['variant']} | {r['bias']:+.1%} | {r['rrmse']:.3f} | {r['seconds']:.2f} |")
        w(f"\nGround truth: {head_rows[0]['ref_seconds']:.1f} s.\n")
    w("## Equal time: rtsss against the random walk\n")
    w("| scene | rtsss spp (s) | randomwalk spp (s) | rtsss bias / rRMSE | randomwalk bias / rRMSE |")
    w("|---|---|---|---|---|")
    for r in eq_rows:
        w(f"| {r['scene']} | {r['rtsss_spp']} ({r['rtsss_s']:.2f}) | {r['rw_spp']} ({r['rw_s']:.2f}) | "
          f"{r['rtsss_bias']:+.1%} / {r['rtsss_rrmse']:.3f} | {r['rw_bias']:+.1%} / {r['rw_rrmse']:.3f} |")
    w("")
    (out / "validation-data.md").write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer samples (a smoke run)")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs"))
    a = ap.parse_args()
    out = Path(a.out)
    (out / "img").mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    q = a.quick
    slabs = slab_study([0.5, 1, 2, 5, 10, 20], 64 if q else 4096, 16 if q else 256)
    shells = shell_study([0.5, 1, 2, 5, 10] if not q else [1, 2], 32 if q else 2048, 8 if q else 256,
                         24 if q else 48, out / "img")
    sphere = sphere_study(32 if q else 2048, 8 if q else 256)
    head = head_study(16 if q else 1024, 4 if q else 128, 24 if q else 64)
    eq = equal_time(4 if q else 64, 64 if q else 4096)
    plot(slabs, shells, out / "img" / "validation_thickness.png")
    meta = dict(command="bench/study.py" + (" --quick" if q else ""), seconds=time.time() - t0,
                machine=f"{platform.machine()}, {__import__('os').cpu_count()} cores")
    write_doc(out, meta, slabs, shells, sphere, head, eq)
    print(f"wrote {out / 'validation-data.md'} in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
