"""GPU checks and timings for bench/gpu.sh (run on the device machine).

1. Hits: the GPU BVH traversal against Embree on random rays.
2. Parity: the same integrators on CPU and GPU: with the same seed and the
   BVH tracer on the CPU the paths are the same (pixels agree to round-off);
   with Embree on the CPU, image means agree within Monte Carlo noise.
3. Timings on the GPU: rtsss frames at 1920x1080 (head, dragon), ray
   throughput (primary and incoherent secondary rays), randomwalk paths/s
   against the CPU, device memory per million triangles.
Prints a table last and writes the numbers as JSON to $OUT/gpu.json.

--frames-only: the frames alone (bench/frame_ab.py times two builds with it). --split: the real-time
frame's cost by pass (the time each pass saves when switched off; pass 1 timed directly), for each of
diffusion_lookup trace, hybrid and screen.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import asset_scenes  # noqa: E402

from rtsss import Scene, _core, render  # noqa: E402
from rtsss.default_scene import default_scene  # noqa: E402
from rtsss.rendering import DEFAULT_OPTIONS, check_options  # noqa: E402

try:  # the real-time settings (rtsss render --settings realtime; not in builds before them)
    from rtsss.cli import PRESETS  # noqa: E402
except ImportError:
    PRESETS = {}

RESULTS = {}
# RTSSS_BVH_BUILDER=embree times the frames and rays with Embree's BVH builder instead of ours;
# RTSSS_BVH_LAYOUT=cwbvh with the wide BVH (option bvh_layout) instead of the binary one.
BUILDER = {k: os.environ[e] for k, e in (("bvh_builder", "RTSSS_BVH_BUILDER"), ("bvh_layout", "RTSSS_BVH_LAYOUT"))
           if os.environ.get(e)}
# RTSSS_BENCH_OPTIONS='{"thin_slab": false}' (JSON) adds render options to the timed frames (not to the
# rtxcr frame, which sets its own): the split of a change's cost by its switch (bench/device_ab.sh).
FRAME_OPTIONS = json.loads(os.environ.get("RTSSS_BENCH_OPTIONS") or "{}")


def scene_named(name):
    if name == "default":
        return default_scene()
    d = getattr(asset_scenes, f"{name}_scene")(env=True)
    return None if d is None else Scene.from_dict(d)


def hits_agreement(scene, n=1_000_000, seed=1):
    rng = np.random.default_rng(seed)
    core = scene.to_core()
    pos = np.concatenate([m["positions"] for m in core["meshes"]])
    lo, hi = pos.min(0), pos.max(0)
    c, R = (lo + hi) / 2, 0.75 * np.linalg.norm(hi - lo)
    o = (c + R * rng.uniform(-1, 1, (n, 3))).astype(np.float32)
    target = pos[rng.integers(0, len(pos), n)]
    d = target - o + 1e-3 * R * rng.normal(size=(n, 3))
    d = (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)
    opts = check_options("path", 1, 0, 0, {})
    tg, ig, _ = _core.trace_rays(core, opts, o, d, 1e30, False, 1, "cuda")
    te, ie, _ = _core.trace_rays(core, opts, o, d, 1e30, False, 1, "cpu")
    same = (ig == ie) | ((tg > 0) & (te > 0) & (np.abs(tg - te) <= 1e-4 * np.maximum(te, 1e-30)))
    return dict(rays=n, hit_fraction=float((te > 0).mean()), agree=float(same.mean()))


def incoherent_rays(scene, n, seed=2):
    """Points on the surfaces (area-weighted), cosine directions around the normal."""
    rng = np.random.default_rng(seed)
    core = scene.to_core()
    P = np.concatenate([m["positions"] for m in core["meshes"]])
    offs = np.cumsum([0] + [len(m["positions"]) for m in core["meshes"]])[:-1]
    F = np.concatenate([m["indices"] + off for m, off in zip(core["meshes"], offs)])
    a, b, cc = P[F[:, 0]], P[F[:, 1]], P[F[:, 2]]
    nrm = np.cross(b - a, cc - a)
    area = np.linalg.norm(nrm, axis=1)
    tri = rng.choice(len(F), n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    p = a[tri] + u[:, None] * (b - a)[tri] + v[:, None] * (cc - a)[tri]
    nn = nrm[tri] / area[tri, None]
    # cosine hemisphere around nn
    r1, r2 = rng.random(n), rng.random(n)
    t = np.where(np.abs(nn[:, :1]) > 0.9, [[0, 1, 0]], [[1, 0, 0]])
    t = np.cross(nn, t)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    bb = np.cross(nn, t)
    rr, phi = np.sqrt(r1), 2 * np.pi * r2
    d = rr[:, None] * (np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * bb) + np.sqrt(1 - r1)[:, None] * nn
    ext = np.linalg.norm(P.max(0) - P.min(0))
    o = p + nn * 1e-5 * ext
    return o.astype(np.float32), d.astype(np.float32)


def primary_rays(scene, w, h, spp=4, seed=3):
    rng = np.random.default_rng(seed)
    cam = scene.to_core()["camera"]
    pos, look, up = (np.asarray(cam[k], np.float64) for k in ("position", "look_at", "up"))
    f = (look - pos) / np.linalg.norm(look - pos)
    r = np.cross(f, up); r /= np.linalg.norm(r)
    u = np.cross(r, f)
    th = np.tan(np.radians(cam["fov"]) / 2)
    ys, xs = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    xs = np.repeat(xs.ravel(), spp) + rng.random(w * h * spp)
    ys = np.repeat(ys.ravel(), spp) + rng.random(w * h * spp)
    sx = (2 * xs / w - 1) * th * w / h
    sy = (1 - 2 * ys / h) * th
    d = f + sx[:, None] * r + sy[:, None] * u
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.broadcast_to(pos, d.shape).astype(np.float32).copy(), d.astype(np.float32)


def throughput(scene, name):
    opts = check_options("path", 1, 0, 0, dict(BUILDER))
    if hasattr(_core, "bvh_info"):
        info = _core.bvh_info(scene.to_core(), opts)
        RESULTS[f"{name}_bvh_sah_cost"] = info["sah_cost"]
        RESULTS[f"{name}_bvh_references_per_triangle"] = info["references"] / info["triangles"]
    core = scene.to_core()
    o, d = incoherent_rays(scene, 16_000_000)
    _, _, ms = _core.trace_rays(core, opts, o, d, 1e30, False, 5, "cuda")
    _, _, ms_any = _core.trace_rays(core, opts, o, d, 1e30, True, 5, "cuda")
    po, pd = primary_rays(scene, 1920, 1080, spp=4)
    _, _, ms_p = _core.trace_rays(core, opts, po, pd, 1e30, False, 5, "cuda")
    RESULTS[f"{name}_incoherent_grays"] = len(o) / ms / 1e6
    RESULTS[f"{name}_incoherent_anyhit_grays"] = len(o) / ms_any / 1e6
    RESULTS[f"{name}_primary_grays"] = len(po) / ms_p / 1e6


FRAME_CONFIGS = {
    # The configuration with the renderer's defaults (8 bounces, SSS at every vertex).
    "full": dict(),
    # Real-time use: direct subsurface response, one indirect bounce without SSS.
    "realtime": dict(max_depth=1, sss_indirect=False),
    "direct": dict(max_depth=0),
}
if "diffusion_lookup" in DEFAULT_OPTIONS:  # screen-space diffusion (issue 13; not in older builds)
    FRAME_CONFIGS["realtime_screen"] = dict(FRAME_CONFIGS["realtime"], diffusion_lookup="screen")
    FRAME_CONFIGS["realtime_hybrid"] = dict(FRAME_CONFIGS["realtime"], diffusion_lookup="hybrid")


# probe_samples was profile_samples before 0.2 (bench/gpu.sh times older builds too)
PROBES = "probe_samples" if "probe_samples" in DEFAULT_OPTIONS else "profile_samples"


def frame_options(cfg: str) -> dict:
    """The render options of the timed frame `cfg` (FRAME_CONFIGS): the issue's 4 / 1 / 4 samples, 17 passes, with
    the queries counted where the build can (bench/frames_quick.py times the same frames)."""
    extra = dict(FRAME_CONFIGS[cfg])
    if "count_queries" in DEFAULT_OPTIONS:  # (not in builds before it: bench/gpu.sh baseline runs)
        extra["count_queries"] = True
    return dict(spp=17, integrator="rtsss", seed=1, device="cuda", **{PROBES: 4}, transmission_samples=1,
                scattering_samples=4, **extra, **BUILDER, **FRAME_OPTIONS)


def frame_times(scene, name):
    scene.width, scene.height = 1920, 1080
    tris = sum(len(m["indices"]) for m in scene.to_core()["meshes"])
    for cfg in FRAME_CONFIGS:
        r = render(scene, **frame_options(cfg))
        st = r.stats
        RESULTS[f"{name}_{cfg}_frame_ms"] = st["mean_frame_ms"]
        RESULTS[f"{name}_{cfg}_frame_min_ms"] = st["min_frame_ms"]
        if "mean_screen_pass_ms" in st:  # its pass 1 (G-buffer and cached irradiance), within the frame
            RESULTS[f"{name}_{cfg}_screen_pass_ms"] = st["mean_screen_pass_ms"]
            RESULTS[f"{name}_{cfg}_screen_fallback_fraction"] = st.get("screen_fallback_fraction")
        if not st.get("rays_closest"):  # not counted (older builds)
            continue
        # Queries per pixel in one counted pass, and the rate the megakernel traces them at.
        rays = st["rays_closest"] + st["rays_shadow"] + st["rays_all"]
        npix = scene.width * scene.height
        RESULTS[f"{name}_{cfg}_rays_per_pixel"] = rays / npix
        RESULTS[f"{name}_{cfg}_rays_split_closest_shadow_probe"] = (
            f"{st['rays_closest'] / npix:.2f} / {st['rays_shadow'] / npix:.2f} / {st['rays_all'] / npix:.2f}")
        RESULTS[f"{name}_{cfg}_megakernel_grays"] = rays / st["mean_frame_ms"] / 1e6
    if "kernel_registers" in st:
        RESULTS["render_kernel_registers"] = st["kernel_registers"]
        RESULTS["render_kernel_local_bytes"] = st["kernel_local_bytes"]
        # The RTXCR study switches: their own kernel since 0.2 (the same one before). Its
        # registers, and its frame at real-time settings with every switch on.
        rs = render(scene, spp=9, integrator="rtsss", seed=1, device="cuda", rtxcr=True, **{PROBES: 4},
                    transmission_samples=1, scattering_samples=4, **FRAME_CONFIGS["realtime"], **BUILDER)
        RESULTS["study_kernel_registers"] = rs.stats["kernel_registers"]
        RESULTS["study_kernel_local_bytes"] = rs.stats["kernel_local_bytes"]
        RESULTS[f"{name}_realtime_rtxcr_frame_ms"] = rs.stats["mean_frame_ms"]
    RESULTS[f"{name}_first_frame_ms"] = st["first_frame_ms"]
    RESULTS[f"{name}_bvh_build_ms"] = st["build_ms"]
    RESULTS[f"{name}_device_mib"] = st["device_bytes"] / 2**20
    RESULTS[f"{name}_scene_mib"] = st["scene_bytes"] / 2**20
    RESULTS[f"{name}_triangles"] = tris
    RESULTS[f"{name}_scene_mib_per_mtri"] = st["scene_bytes"] / 2**20 / (tris / 1e6)
    RESULTS["gpu"] = st["device"]


# The split of a real-time frame by pass (issue 13: "report the time of every pass"): the frame with
# each pass switched off in turn; a pass's cost is the full frame's time less the frame without it. Pass 1
# (G-buffer and cached irradiance) is timed directly by the renderer (mean_screen_pass_ms).
SPLIT_OFF = {
    "without_probes": dict(probe_samples=0),                 # pass 2: the diffusion profile's lookups
    "without_transmission": dict(transmission_samples=0),    # pass 3: ray-traced transmission
    "without_scattering": dict(scattering_samples=0),        # pass 3: single scattering
    "without_sss": dict(probe_samples=0, transmission_samples=0, scattering_samples=0),
    "without_bounce": dict(max_depth=0),                     # the one indirect bounce
    "without_thin_slab": dict(thin_slab=False),              # the thin-slab correction's thickness rays
}


def frame_split(scene, name, lookup):
    scene.width, scene.height = 1920, 1080
    base = dict(PRESETS["realtime"], diffusion_lookup=lookup, **BUILDER)  # the CLI's --settings realtime
    def ms(**over):
        r = render(scene, spp=17, integrator="rtsss", seed=1, device="cuda", **dict(base, **over))
        return r.stats
    full = ms()
    tag = f"{name}_{lookup}"
    RESULTS[f"{tag}_split_frame_ms"] = full["mean_frame_ms"]
    if "mean_screen_pass_ms" in full:
        RESULTS[f"{tag}_split_pass1_ms"] = full["mean_screen_pass_ms"]
    for key, over in SPLIT_OFF.items():
        RESULTS[f"{tag}_split_{key}_saves_ms"] = full["mean_frame_ms"] - ms(**over)["mean_frame_ms"]


def parity(name, integrator, w=96, spp=64):
    s = scene_named(name)
    s.width = s.height = w
    a = render(s, spp=spp, integrator=integrator, seed=5, device="cpu", tracer="bvh")
    b = render(s, spp=spp, integrator=integrator, seed=5, device="cuda")
    close = float(np.all(np.isclose(a.color, b.color, rtol=1e-3, atol=1e-5), axis=2).mean())
    c = render(s, spp=spp, integrator=integrator, seed=6, device="cpu")
    z, rel = mean_difference(c.color, b.color)
    RESULTS[f"parity_{name}_{integrator}_same_seed_close"] = close
    RESULTS[f"parity_{name}_{integrator}_embree_vs_gpu_z"] = z
    RESULTS[f"parity_{name}_{integrator}_mean_rel"] = rel


def mean_difference(a, b):
    """z-score of the mean per-pixel difference of two independent renders a - b
    (pixels as independent samples), and the relative difference of their means."""
    d = (a - b).mean(axis=2).ravel()
    return float(d.mean() / (d.std(ddof=1) / np.sqrt(d.size))), float(abs(a.mean() - b.mean()) / a.mean())


def cpu_gpu_parity(tag, scene, integrators, seed):
    """Each integrator on the CPU (seed) and the GPU (seed + 1), 64 spp: z and relative difference."""
    for integ in integrators:
        a = render(scene, spp=64, integrator=integ, seed=seed, device="cpu")
        b = render(scene, spp=64, integrator=integ, seed=seed + 1, device="cuda")
        RESULTS[f"parity_{tag}_{integ}_z"], RESULTS[f"parity_{tag}_{integ}_mean_rel"] = mean_difference(a.color, b.color)


def randomwalk_speed(name):
    s = scene_named(name)
    s.width = s.height = 256
    g = render(s, spp=32, integrator="randomwalk", seed=1, device="cuda")
    c = render(s, spp=8, integrator="randomwalk", seed=1, device="cpu")
    RESULTS[f"{name}_randomwalk_gpu_paths_per_s"] = 256 * 256 * 32 / g.seconds
    RESULTS[f"{name}_randomwalk_cpu_paths_per_s"] = 256 * 256 * 8 / c.seconds
    RESULTS["cpu_threads"] = os.cpu_count()


def textured_parity():
    """A textured quad under an environment map: texture and envmap lookups on the GPU."""
    from rtsss import Scene
    tex = np.random.default_rng(4).random((64, 64, 3)).astype(np.float32)
    env = np.random.default_rng(5).random((32, 64, 3)).astype(np.float32)
    s = Scene.from_dict({
        "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "fov": 40},
        "film": {"width": 64, "height": 64, "spp": 64},
        "materials": {"t": {"type": "diffuse", "color": {"texture": tex}},
                      "skin": dict(asset_scenes.SKIN, transmission_color={"texture": tex}, scale=0.05)},
        "shapes": [{"type": "plane", "center": [0, -0.5, 0], "size": [3, 3], "material": "t"},
                   {"type": "sphere", "center": [0, 0.2, 0], "radius": 0.6, "material": "skin"}],
        "lights": [{"type": "envmap", "image": env, "strength": 1.0, "rotation": 30.0}]})
    cpu_gpu_parity("textured", s, ("path", "rtsss"), seed=7)


def lights_parity():
    """Every light type (two environments, a two-sided lamp seen from its back) and every material type."""
    from rtsss import Scene
    s = Scene.from_dict({
        "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 45},
        "film": {"width": 64, "height": 64, "spp": 64},
        "materials": {"d": {"type": "diffuse", "color": [0.6, 0.5, 0.4]},
                      "c": {"type": "conductor", "color": [0.9, 0.7, 0.4], "roughness": 0.3},
                      "p": {"type": "plastic", "color": [0.2, 0.4, 0.7], "roughness": 0.2, "ior": 1.5},
                      "skin": dict(asset_scenes.SKIN, scale=0.05),
                      "lamp": {"type": "diffuse", "color": 0.0}},
        "shapes": [{"type": "plane", "center": [0, -0.6, 0], "size": [4, 4], "material": "d"},
                   {"type": "sphere", "center": [-0.7, -0.2, 0], "radius": 0.35, "material": "c"},
                   {"type": "sphere", "center": [0.7, -0.2, 0], "radius": 0.35, "material": "p"},
                   {"type": "sphere", "center": [0, 0.1, -0.3], "radius": 0.45, "material": "skin"},
                   {"type": "plane", "size": [0.5, 0.5], "material": "lamp", "emission": 8,
                    "transform": {"rotate": [180, 0, 0], "translate": [0, 1.4, 0]}},
                   # a two-sided lamp that the camera sees from its back
                   {"type": "plane", "size": [0.4, 0.4], "material": "lamp", "emission": 6, "two_sided": True,
                    "transform": {"rotate": [-60, 0, 0], "translate": [0.9, 0.6, -0.6]}}],
        "lights": [{"type": "point", "position": [1.2, 1.0, 1.0], "intensity": [2, 2, 2]},
                   {"type": "spot", "position": [-1.2, 1.2, 1.0], "look_at": [0, 0, 0], "intensity": [4, 3, 2],
                    "cone_angle": 25, "falloff_angle": 5},
                   {"type": "directional", "direction": [0.3, -1, -0.4], "irradiance": [0.5, 0.5, 0.5]},
                   {"type": "sphere", "center": [0, 0.5, -1.5], "radius": 0.2, "radiance": [20, 18, 15]},
                   {"type": "constant", "radiance": [0.05, 0.06, 0.08]},
                   {"type": "envmap", "image": np.random.default_rng(6).random((16, 32, 3)).astype(np.float32) * 0.2,
                    "strength": 1.0, "rotation": 45.0}]})
    cpu_gpu_parity("lights", s, ("path", "rtsss", "randomwalk"), seed=9)


def main():
    ok, why = _core.cuda_available()
    if not ok:
        sys.exit(f"no CUDA: {why}")
    if "--parity-only" in sys.argv:
        for fn in (textured_parity, lights_parity):
            fn()
        for k, v in RESULTS.items():
            print(f"| {k} | {v:.4g} |")
        return
    if "--split" in sys.argv:  # the real-time frame's cost by pass, each lookup
        for n in ("head", "dragon"):
            if scene_named(n) is not None:
                for lookup in ("trace", "hybrid", "screen"):
                    frame_split(scene_named(n), n, lookup)
        for k, v in RESULTS.items():
            print(f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |")
        return
    if "--frames-only" in sys.argv or "--frames-and-rays" in sys.argv:
        for n in ("head", "dragon"):
            if scene_named(n) is not None:
                frame_times(scene_named(n), n)
                if "--frames-and-rays" in sys.argv:
                    throughput(scene_named(n), n)
        for k, v in RESULTS.items():
            print(f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |")
        summary()
        return
    steps = [("textured parity", textured_parity), ("lights parity", lights_parity), ("hits default", lambda: RESULTS.update({f"hits_default_{k}": v for k, v in hits_agreement(scene_named("default")).items()}))]
    for n in ("head", "dragon"):
        if scene_named(n) is not None:
            steps.append((f"hits {n}", lambda n=n: RESULTS.update({f"hits_{n}_{k}": v for k, v in hits_agreement(scene_named(n)).items()})))
    for integ in ("rtsss", "randomwalk", "path"):
        steps.append((f"parity default {integ}", lambda i=integ: parity("default", i)))
    if scene_named("head") is not None:
        steps.append(("parity head rtsss", lambda: parity("head", "rtsss")))
    for n in ("head", "dragon"):
        if scene_named(n) is not None:
            steps.append((f"frames {n}", lambda n=n: frame_times(scene_named(n), n)))
            steps.append((f"throughput {n}", lambda n=n: throughput(scene_named(n), n)))
    if scene_named("head") is not None:
        steps.append(("randomwalk head", lambda: randomwalk_speed("head")))
    for label, fn in steps:
        t0 = time.time()
        try:
            fn()
            print(f"[ok] {label} ({time.time() - t0:.1f} s)", flush=True)
        except Exception as e:  # report and go on: one failing step should not hide the others
            print(f"[FAIL] {label}: {type(e).__name__}: {e}", flush=True)
    out = os.environ.get("OUT")
    if out:
        Path(out, "gpu.json").write_text(json.dumps(RESULTS, indent=2))
    print("\n| measurement | value |\n|---|---|")
    for k, v in RESULTS.items():
        print(f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |")
    summary()


def summary():
    """The issue's targets, last."""
    R = RESULTS
    rows = []
    for n in ("head", "dragon"):
        if f"{n}_realtime_frame_ms" in R:
            rows.append((f"{n} 1080p frame, real-time settings (target <= 16 ms)", f"{R[f'{n}_realtime_frame_ms']:.2f} ms"))
            rows.append((f"{n} 1080p frame, renderer defaults", f"{R[f'{n}_full_frame_ms']:.2f} ms"))
        if f"{n}_incoherent_grays" in R:
            rows.append((f"{n} incoherent rays (target >= 1 Gray/s) / primary",
                         f"{R[f'{n}_incoherent_grays']:.2f} / {R[f'{n}_primary_grays']:.1f} Gray/s"))
        if f"{n}_scene_mib_per_mtri" in R:
            rows.append((f"{n} scene on the GPU", f"{R[f'{n}_scene_mib_per_mtri']:.0f} MiB per million triangles"))
    if "head_randomwalk_gpu_paths_per_s" in R:
        g, c = R["head_randomwalk_gpu_paths_per_s"], R["head_randomwalk_cpu_paths_per_s"]
        rows.append(("randomwalk paths/s, GPU / CPU", f"{g / 1e6:.2f} M / {c / 1e6:.2f} M ({g / c:.1f}x)"))
    zs = [v for k, v in R.items() if k.endswith("_z")]
    if zs:
        rows.append(("parity z-scores, CPU vs GPU (all scenes)", f"{min(zs):+.2f} .. {max(zs):+.2f}"))
    if rows:
        print(f"\n| target | value ({R.get('gpu', 'GPU')}) |\n|---|---|")
        for a, b in rows:
            print(f"| {a} | {b} |")


if __name__ == "__main__":
    main()
