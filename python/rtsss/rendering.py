"""``rtsss.render`` (defined here, in ``rtsss.rendering``): render a Scene with one of the integrators.

The native core (src/render) takes a plain "core scene" dict of numpy arrays
(see ``rtsss.scene.Scene.to_core``) and an options dict; this module fills
in defaults, validates the options and wraps the result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

INTEGRATORS = ("rtsss", "randomwalk", "path")
PROBE_KERNELS = ("normal", "camera_facing", "three_axis")
BOUNDARIES = ("diffuse", "dielectric", "index_matched", "smooth_dielectric")
PROFILE_FITS = ("diffuse_transmission_mfp", "perpendicular_mfp", "searchlight_dmfp")

# Integrator options, their defaults and their checks. Every rtsss part can be
# switched off; randomwalk and path use the shared ones.
DEFAULT_OPTIONS = {
    "max_depth": 8,               # indirect bounces (all integrators)
    "specular": True,             # rtsss: GGX specular layer of subsurface materials
    "diffusion": True,            # rtsss: diffusion-profile multiple scattering
    "transmission": True,         # rtsss: ray-traced transmission boundary term
    "single_scattering": True,    # rtsss: single scattering along the refraction ray
    "sss_indirect": True,         # rtsss: subsurface scattering also at indirect vertices
    "profile_samples": 1,         # rtsss: probe rays per shading point
    "transmission_samples": 1,    # rtsss: refraction rays per shading point
    "scattering_samples": 1,      # rtsss: distance samples per refraction ray
    "probe_kernel": "three_axis",  # rtsss: normal | camera_facing | three_axis
    "max_radius": 0.0,            # rtsss: probe radius in scene units (0: the profile's own r_max)
    "profile_fit": "diffuse_transmission_mfp",
    "far_side_hits": "auto",      # rtsss: probe hits on the object's far side: auto (skip while transmission
                                  # or single scattering is on) | keep | skip
    "boundary": "diffuse",        # diffuse | dielectric (rtsss, randomwalk) | index_matched, smooth_dielectric (randomwalk)
    "max_scatter": 100000,        # randomwalk: scattering events before a path is dropped
    "tracer": "embree",           # CPU ray tracer: embree | bvh (the GPU backend's BVH, traversed on the CPU)
    "device": "cpu",              # cpu | cuda (the same integrators on the GPU; the image matches within noise)
    "bvh_builder": "sah",         # BVH of the GPU (and tracer="bvh"): sah (ours) | embree (rtcBuildBVH, spatial splits)
    "count_queries": False,       # cuda: one extra, untimed pass counting traversals (stats rays_*)
    # Reproductions of the RTXCR estimator's choices (REFERENCE.md section 8), for the study;
    # "rtxcr": true switches all five on.
    "rtxcr": False,
    "rtxcr_ss_uniform": False,    # single scattering by N uniform steps weighted L/(N+1), then / N
    "rtxcr_probe_axis": False,    # one probe axis: normal or camera-facing with probability 1/2, no MIS
    "rtxcr_first_hit": False,     # first probe hit only, rejected on other mesh parts
    "rtxcr_center_light": False,  # probe hits reuse the centre point's light direction and shadow
    "rtxcr_no_fresnel": False,    # no Fresnel at entry or exit
}
RTXCR_SWITCHES = ("rtxcr_ss_uniform", "rtxcr_probe_axis", "rtxcr_first_hit", "rtxcr_center_light",
                  "rtxcr_no_fresnel")


@dataclass
class RenderResult:
    color: np.ndarray                      # (H, W, 3) linear radiance
    aovs: dict = field(default_factory=dict)  # name -> (H, W, C) float32, "color" included
    spp: int = 0                           # samples per pixel actually rendered (less if stopped)
    seconds: float = 0.0
    integrator: str = ""
    stopped: bool = False                  # True if the progress callback asked to stop
    device: str = "cpu"
    stats: dict = field(default_factory=dict)  # CUDA: device name, frame times (ms), device memory


def check_options(integrator: str, spp: int, seed: int, threads: int, options: dict) -> dict:
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator = {integrator!r} is not one of {', '.join(map(repr, INTEGRATORS))}")
    if not isinstance(spp, (int, np.integer)) or isinstance(spp, bool) or not (1 <= spp <= 1_000_000):
        raise ValueError(f"spp = {spp!r} is out of range: expected an integer in [1, 1000000]")
    if not isinstance(seed, (int, np.integer)) or not (0 <= seed < 2 ** 63):
        raise ValueError(f"seed = {seed!r} is out of range: expected an integer in [0, 2^63)")
    if not isinstance(threads, (int, np.integer)) or not (0 <= threads <= 4096):
        raise ValueError(f"threads = {threads!r} is out of range: expected an integer in [0, 4096] (0: all cores)")
    unknown = set(options) - set(DEFAULT_OPTIONS)
    if unknown:
        raise ValueError(f"unknown integrator option(s): {', '.join(sorted(unknown))}; "
                         f"known: {', '.join(DEFAULT_OPTIONS)}")
    opts = dict(DEFAULT_OPTIONS, **options)
    for k in ("specular", "diffusion", "transmission", "single_scattering", "sss_indirect", "rtxcr",
              "count_queries") + RTXCR_SWITCHES:
        if not isinstance(opts[k], (bool, np.bool_)):
            raise ValueError(f"{k} = {opts[k]!r}: expected true or false")
        opts[k] = bool(opts[k])
    for k, lo, hi in (("max_depth", 0, 1000), ("profile_samples", 0, 1024), ("transmission_samples", 0, 1024),
                      ("scattering_samples", 0, 1024), ("max_scatter", 1, 100_000_000)):
        v = opts[k]
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not (lo <= v <= hi):
            raise ValueError(f"{k} = {v!r} is out of range: expected an integer in [{lo}, {hi}]")
        opts[k] = int(v)
    mr = opts["max_radius"]
    if not isinstance(mr, (int, float, np.floating)) or not np.isfinite(mr) or mr < 0:
        raise ValueError(f"max_radius = {mr!r} is out of range: expected finite, >= 0")
    opts["max_radius"] = float(mr)
    for k, allowed in (("probe_kernel", PROBE_KERNELS), ("boundary", BOUNDARIES), ("profile_fit", PROFILE_FITS),
                       ("far_side_hits", ("auto", "keep", "skip")), ("tracer", ("embree", "bvh")),
                       ("device", ("cpu", "cuda")), ("bvh_builder", ("sah", "embree"))):
        if opts[k] not in allowed:
            raise ValueError(f"{k} = {opts[k]!r} is not one of {', '.join(map(repr, allowed))}")
    if opts.pop("rtxcr"):
        for k in RTXCR_SWITCHES:
            opts[k] = True
    if any(opts[k] for k in RTXCR_SWITCHES) and integrator != "rtsss":
        raise ValueError("the rtxcr_* options apply to integrator 'rtsss' only")
    if opts["boundary"] in ("index_matched", "smooth_dielectric") and integrator != "randomwalk":
        raise ValueError(f"boundary = {opts['boundary']!r} is only available with integrator 'randomwalk' "
                         "(the rtsss estimators assume a diffuse or dielectric boundary)")
    opts.update(integrator=integrator, spp=int(spp), seed=int(seed), threads=int(threads))
    return opts


def render(scene, *, spp: int | None = None, integrator: str | None = None, seed: int = 0, threads: int = 0,
           progress=None, **options) -> RenderResult:
    """Renders `scene` (an ``rtsss.Scene``) and returns a RenderResult.

    spp and integrator default to the scene's film and integrator settings;
    further keyword arguments are integrator options (see DEFAULT_OPTIONS)
    and override the scene's. ``progress(done_samples, total_samples)`` is
    called from the calling thread during rendering; returning False stops
    the render after the pass in progress, and the result then holds the
    passes completed so far (``result.stopped`` is True). The image is a pure
    function of (scene, options, seed): the thread count does not change it.
    """
    from . import _core

    scene_opts = dict(getattr(scene, "integrator_options", {}) or {})
    integ = integrator or scene_opts.pop("type", None) or "rtsss"
    scene_opts.pop("type", None)
    n = spp if spp is not None else getattr(scene, "spp", 16)
    opts = check_options(integ, n, seed, threads, dict(scene_opts, **options))
    core = scene.to_core()
    t0 = time.perf_counter()
    out = _core.render(core, opts, progress)
    seconds = time.perf_counter() - t0
    aovs = {k: v for k, v in out.items() if isinstance(v, np.ndarray)}
    return RenderResult(color=aovs["color"], aovs=aovs, spp=int(out["spp"]), seconds=seconds, integrator=integ,
                        stopped=bool(out["stopped"]), device=opts["device"], stats=dict(out.get("cuda", {})))
