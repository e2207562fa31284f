"""``rtsss.render`` (defined here, in ``rtsss.rendering``): render a Scene with one of the integrators.

The native core (src/render) takes a plain "core scene" dict of numpy arrays
(see ``rtsss.scene.Scene.to_core``) and an options dict; this module fills
in defaults, validates the options (``rtsss.options``, derived from the
core's option table) and wraps the result.
"""

from __future__ import annotations

import contextlib
import json
import math
import signal
import threading
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from .options import (DEFAULT_OPTIONS, DEPRECATED_ALIASES, ENUM_NAMES, INTEGRATORS,  # noqa: F401 (re-exported)
                      MAX_SPP, RTXCR_SWITCHES, check_options)

PROBE_KERNELS = ENUM_NAMES["probe_kernel"]
INTERFACES = ENUM_NAMES["interface"]
PROFILE_FITS = ENUM_NAMES["profile_fit"]


@dataclass(repr=False)
class RenderResult:
    color: np.ndarray                      # (H, W, 3) linear radiance
    aovs: dict = field(default_factory=dict)  # name -> (H, W, C) float32, "color" included
    spp: int = 0                           # samples per pixel actually rendered (less if stopped)
    seconds: float = 0.0
    integrator: str = ""
    stopped: bool = False                  # True if stopped early (a progress callback, or Ctrl-C)
    device: str = "cpu"
    stats: dict = field(default_factory=dict)  # CUDA: device name, frame times (ms), memory; screen lookups
    seed: int = 0
    options: dict = field(default_factory=dict)  # the integrator options it was rendered with
    denoiser: dict = field(default_factory=dict)  # denoise=True: what denoised it (rtsss.denoiser), and how long

    @property
    def image(self) -> np.ndarray:
        """The image to show: the ``denoised`` layer where the render was denoised, else the raw ``color``."""
        return self.aovs.get("denoised", self.color)

    def __repr__(self) -> str:
        h, w = self.color.shape[:2]
        return (f"<RenderResult {w}x{h}, {self.spp} spp{' (stopped)' if self.stopped else ''}, integrator "
                f"{self.integrator}, {self.device}, {self.seconds:.2f} s, layers {', '.join(self.aovs)}>")

    def _repr_png_(self) -> bytes:
        """The image (denoised where it was), tone-mapped as ``rtsss render`` writes its PNG (Jupyter shows it)."""
        import io

        from PIL import Image

        from .imageio import to_srgb8
        buf = io.BytesIO()
        Image.fromarray(to_srgb8(self.image)).save(buf, format="PNG")
        return buf.getvalue()

    def metadata(self) -> dict:
        """What produced the image, for the EXR header (``imageio.write_exr(..., metadata=)``)."""
        from ._core import __version__
        meta = {"software": f"rtsss {__version__}", "rtsss:integrator": self.integrator, "rtsss:spp": int(self.spp),
                "rtsss:seed": str(self.seed), "rtsss:device": self.device, "rtsss:seconds": float(self.seconds),
                "rtsss:stopped": int(self.stopped),
                "rtsss:options": json.dumps({k: v for k, v in self.options.items()
                                             if k not in ("spp", "seed", "integrator")}, sort_keys=True, default=str)}
        if "sample_count" in self.aovs:
            meta["rtsss:mean_spp"] = float(np.mean(self.aovs["sample_count"]))
        if self.denoiser:
            d = self.denoiser
            meta["rtsss:denoiser"] = (f"Open Image Denoise {d['oidn']} (pyoidn), {d['device']}, {d['inputs']}, "
                                      f"quality {d['quality']}, {d['seconds']:.3f} s; layer 'denoised'")
        return meta


_DELTA_LIGHTS = ("directional", "point", "spot")


NARROW_LOBE_IOR = 1.2   # below it a rough interface's transmission lobe is too narrow for delta lights (measured)


def _warn_blind_delta_lights(core, opts):
    """Delta lights (a point in direction or position) that the estimators cannot connect through the
    interface (docs/theory.md §8), named in a warning instead of a silently darker image:

    * randomwalk through a smooth dielectric: light enters and leaves the medium only along Snell
      directions, so a delta light never reaches a vertex inside (Mitsuba's volpath has the same blind spot);
    * a rough dielectric (randomwalk's rough_dielectric, rtsss's dielectric) of ior in (1, 1.2): its
      transmission lobe narrows to a delta as ior goes to 1 (a microfacet barely bends the light), so a delta
      light is met only by rare, huge samples (tenth session: the walk's image of a sphere under a
      directional light came out 0.02-0.33 at ior 1.02-1.05 where a sphere light gave 0.14-0.21, and agreed
      from ior 1.2 on).

    An interface of ior exactly 1 is none: the walk takes it as index_matched, which sees delta lights; rtsss's
    dielectric of ior 1 passes light straight through, a delta lobe no delta light is found through."""
    kinds = sorted({str(l.get("type")) for l in core.get("lights", []) if l.get("type") in _DELTA_LIGHTS})
    iors = sorted({float(m.get("ior", 1.4)) for m in core.get("materials", []) if m.get("type") == "subsurface"})
    interface, integrator = opts.get("interface"), opts.get("integrator")
    if not kinds or not iors:
        return
    if integrator == "randomwalk" and interface == "smooth_dielectric" and any(n != 1.0 for n in iors):
        warnings.warn(f"interface = 'smooth_dielectric': the random walk cannot see the {', '.join(kinds)} "
                      "light(s) through a smooth interface, so their light into subsurface objects is missing; "
                      "use 'rough_dielectric' (or 'index_matched') for delta lights", RuntimeWarning, stacklevel=3)
        return
    rough = (integrator == "randomwalk" and interface == "rough_dielectric") or \
            (integrator in (None, "rtsss") and interface == "dielectric")
    walk = integrator == "randomwalk"   # (the walk takes ior 1 as index_matched; rtsss has no such fallback)
    narrow = [n for n in iors if (1.0 < n if walk else n >= 1.0) and n < NARROW_LOBE_IOR]
    if rough and narrow:
        what = "the random walk" if walk else "transmission and single scattering"
        warnings.warn(f"interface = {interface!r} with subsurface ior {', '.join(f'{n:g}' for n in narrow)}: below "
                      f"ior {NARROW_LOBE_IOR:g} the rough interface barely bends light, and {what} rarely meets "
                      f"the {', '.join(kinds)} light(s) through it (their light is noisy and slow to converge); "
                      f"use " + ("ior 1 (no interface) or " if walk else "the 'diffuse' interface, or ior ") +
                      f"at least {NARROW_LOBE_IOR:g}, or area lights", RuntimeWarning, stacklevel=3)


def _warn_inside_media(core, shapes=None):
    """Lights, emissive shapes and the camera inside a closed subsurface object, named in a warning: both
    integrators light a medium through its surface from outside and shade surfaces seen from outside, so a
    lamp inside wax lights nothing and a camera inside sees its medium black (found in review; docs/scene.md).
    A malformed core dict is left to the core, which names what is wrong."""
    try:
        _inside_media(core, shapes)
    except (IndexError, KeyError, TypeError, ValueError, AttributeError):
        return


def _inside_media(core, shapes):
    from .scene.geometry import inside_closed_mesh
    materials = core.get("materials", [])
    volumes: dict = {}
    for mesh in core.get("meshes", []):
        if materials[int(mesh["material"])].get("type") == "subsurface":
            volumes.setdefault(int(mesh.get("object", 0)), []).append(mesh)
    if not volumes:
        return
    what = [(f"lights[{i}] ({light['type']})", light["position" if "position" in light else "center"])
            for i, light in enumerate(core.get("lights", [])) if light.get("type") in ("point", "spot", "sphere")]
    what += [(f"emissive mesh {i}", np.asarray(m["positions"], np.float64).mean(0))
             for i, m in enumerate(core.get("meshes", [])) if np.any(np.asarray(m.get("emission", 0)) > 0)
             and materials[int(m["material"])].get("type") != "subsurface"]
    what.append(("the camera", core["camera"]["position"]))
    labels = [getattr(x, "label", None) for x in shapes] if shapes is not None else None
    points = np.array([p for _, p in what], dtype=np.float64)
    for oid, meshes in volumes.items():
        lo = np.min([np.asarray(m["positions"]).min(0) for m in meshes], axis=0)
        hi = np.max([np.asarray(m["positions"]).max(0) for m in meshes], axis=0)
        if not np.any(np.all((points >= lo) & (points <= hi), axis=1)):
            continue   # (no point within the object's box: nothing to gather or trace)
        named = [labels[i] for i, m in enumerate(core["meshes"]) if any(m is x for x in meshes)] if labels else []
        who = f"subsurface object {', '.join(map(str, named))}" if named and all(named) else f"subsurface object {oid}"
        offsets = np.cumsum([0] + [len(m["positions"]) for m in meshes[:-1]])
        positions = np.concatenate([np.asarray(m["positions"]) for m in meshes])
        indices = np.concatenate([np.asarray(m["indices"]) + o for m, o in zip(meshes, offsets)])
        inside = inside_closed_mesh(positions, indices, points)
        for (name, _), hit in zip(what, inside):
            if hit:
                effect = "sees its medium black (surfaces are shaded as seen from outside)" if name == "the camera" \
                    else "lights nothing (a subsurface medium is lit through its surface, from outside)"
                warnings.warn(f"{name} is inside {who}: it {effect}", RuntimeWarning, stacklevel=3)


def check_denoise(denoise):
    """A render's (or a Session frame's) denoise argument: a bool, and where True, pyoidn importable, checked
    before any pass is rendered (a missing pyoidn would otherwise lose the passes)."""
    if not isinstance(denoise, bool):
        raise ValueError(f"denoise = {denoise!r}: expected True or False")
    if denoise:
        from .denoiser import _pyoidn
        _pyoidn()


def _warn_idle_adaptive(opts):
    """Adaptive sampling that cannot stop a pixel before spp (the core's schedule, src/render/adaptive.h: the
    first check after adaptive_min_spp passes, 0 meaning spp / 8 but at least 16, rounded up to even; a pixel
    stops at the second check at the earliest), and adaptive_min_spp without a threshold: each named, not
    silently ignored."""
    from . import _core
    threshold, given, spp = opts["adaptive_threshold"], int(opts["adaptive_min_spp"]), int(opts["spp"])
    if threshold <= 0:
        if given > 0:
            warnings.warn(f"adaptive_min_spp = {given} has no effect: adaptive sampling is off "
                          f"(adaptive_threshold 0)", RuntimeWarning, stacklevel=3)
        return
    first, second = _core.adaptive_checks(float(threshold), given, spp)
    if second >= spp:
        auto = "" if given else " (adaptive_min_spp 0: spp / 8, at least 16)"
        warnings.warn(f"adaptive_threshold = {threshold:g} has no effect at spp {spp}: every pixel gets all {spp} "
                      f"passes (its first check is after {first} passes{auto}, and a pixel stops at the second, "
                      f"after {second}); give more spp or a smaller adaptive_min_spp", RuntimeWarning, stacklevel=3)


# Peak host memory of a render per pixel: 300 bytes measured at 2048 x 2048 on the CPU for every integrator,
# in Python and through the CLI with its EXR and PNG (bench/RESULTS.md, "Memory"); 320 with a margin.
BYTES_PER_PIXEL = 320
# Adaptive sampling's buffers (src/render/render.cpp): the samples' squared sums (8 bytes; 24 for the even passes'
# colour before), two activity masks (2), the errors (4), the sample counts (4) and their output layer (4 + 4 in
# Python): 26, kept at 48.
ADAPTIVE_BYTES_PER_PIXEL = 48
# Screen-space diffusion's buffers (diffusion_lookup screen or hybrid): a 72-byte texel (ScreenTexel) and two
# 8-byte counters per pixel on the CPU.
SCREEN_BYTES_PER_PIXEL = 88


def available_memory() -> int | None:
    """Bytes this process may still allocate: the smaller of the system's available memory
    (/proc/meminfo MemAvailable) and the cgroup's limit less its usage (v2 memory.max, or v1); None
    where neither can be read."""
    found = []
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
    except (OSError, ValueError, IndexError):
        pass
    for limit, usage in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                         ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit) as f:
                text = f.read().strip()
            if text == "max":
                continue
            with open(usage) as f:
                found.append(int(text) - int(f.read().strip()))
        except (OSError, ValueError):
            continue
    return min(found) if found else None


def check_memory(width: int, height: int, available: int | None = None, adaptive: bool = False,
                 screen: bool = False):
    """Refuses, before any work, a film whose render would not fit in memory (a render at the documented
    limit of 2^27 pixels needs ~43 GB, and died after 33 s under a 12 GB cap: issue 11). Adaptive sampling
    and the screen-space lookups add their buffers (ADAPTIVE_BYTES_PER_PIXEL, SCREEN_BYTES_PER_PIXEL)."""
    per_pixel = (BYTES_PER_PIXEL + (ADAPTIVE_BYTES_PER_PIXEL if adaptive else 0) +
                 (SCREEN_BYTES_PER_PIXEL if screen else 0))
    need = int(width) * int(height) * per_pixel
    have = available_memory() if available is None else available
    if have is not None and need > have:
        raise MemoryError(f"film: {width} x {height} = {width * height} pixels needs about {need / 1e9:.2g} GB to "
                          f"render ({per_pixel} bytes per pixel), and {max(have, 0) / 1e9:.2g} GB is available: "
                          f"render a smaller film")


def render_options(scene, spp: int | None, integrator: str | None, seed: int, threads: int, options: dict) -> dict:
    """The checked options a render of `scene` runs with (rtsss.options.check_options): the scene's integrator
    block, overridden by `options`; integrator and spp default to the scene's."""
    scene_opts = dict(getattr(scene, "integrator_options", {}) or {})
    integ = integrator or scene_opts.pop("type", None) or "rtsss"
    scene_opts.pop("type", None)
    n = spp if spp is not None else getattr(scene, "spp", 16)
    return check_options(integ, n, seed, threads, dict(scene_opts, **options))


class CoreScene:
    """A scene already converted to its core dict (Scene.to_core), for renders that share one conversion:
    checkpoint chunks, farm tasks. spp and integrator_options as the Scene it came from had them."""

    def __init__(self, core: dict, spp: int = 16, integrator_options: dict | None = None):
        self.core, self.spp, self.integrator_options = core, spp, dict(integrator_options or {})

    @classmethod
    def of(cls, scene) -> "CoreScene":
        return cls(scene.to_core(), getattr(scene, "spp", 16), getattr(scene, "integrator_options", {}))

    def to_core(self) -> dict:
        return self.core


def render(scene, *, spp: int | None = None, integrator: str | None = None, seed: int = 0, threads: int = 0,
           progress=None, time_limit: float | None = None, denoise: bool = False, **options) -> RenderResult:
    """Renders `scene` (an ``rtsss.Scene``) and returns a RenderResult.

    spp and integrator default to the scene's film and integrator settings;
    further keyword arguments are integrator options (see DEFAULT_OPTIONS)
    and override the scene's. ``progress``: None (the default) draws a
    progress bar through ``tqdm.auto`` where tqdm is installed and the output
    is a terminal or a notebook (a widget in Jupyter; tqdm's own
    ``disable=None`` leaves it out elsewhere, as under pytest or in a log);
    True draws it wherever the output goes (tqdm must be installed); False
    draws none; a callable ``progress(done_samples, total_samples)`` is
    called from the calling thread during rendering instead, and returning
    False stops the render after the pass in progress: the result then holds
    the passes completed so far (``result.stopped`` is True). ``time_limit``
    (seconds) stops it the same way once that much time has passed: passes
    of one sample per pixel are rendered until the limit (at least one). With
    spp given too, the first of the two reached stops the render; without
    spp, passes go on until the limit (up to MAX_SPP), not the scene's spp,
    and adaptive sampling's ``adaptive_min_spp`` 0 counts from the scene's
    spp. The image is a pure function of (scene, options, seed, passes done):
    the thread count does not change it. ``denoise=True`` runs Intel
    Open Image Denoise (``rtsss.denoiser``, needs pyoidn) on the colour with
    the albedo and normal AOVs, on the render's device, into the extra layer
    ``denoised``; ``color`` stays raw, and ``result.image`` is the denoised
    one. Adaptive sampling: the options ``adaptive_threshold`` and
    ``adaptive_min_spp`` (docs/renderer.md); the layer ``sample_count``
    then holds each pixel's passes.
    """
    from . import _core

    if time_limit is not None and not (isinstance(time_limit, (int, float)) and not isinstance(time_limit, bool)
                                       and math.isfinite(time_limit) and time_limit > 0):
        raise ValueError(f"time_limit = {time_limit!r} is out of range: expected seconds, finite, > 0")
    until_limit = time_limit is not None and spp is None   # passes until the clock stops them
    opts = render_options(scene, MAX_SPP if until_limit else spp, integrator, seed, threads, options)
    if until_limit and opts["adaptive_threshold"] > 0 and opts["adaptive_min_spp"] == 0:
        opts["adaptive_min_spp"] = max(16, int(getattr(scene, "spp", 16)) // 8)   # not MAX_SPP / 8
    integ = opts["integrator"]
    check_denoise(denoise)
    core = scene.to_core()
    check_memory(core["camera"]["width"], core["camera"]["height"], adaptive=opts["adaptive_threshold"] > 0,
                 screen=opts["diffusion_lookup"] != "trace")
    _warn_blind_delta_lights(core, opts)
    _warn_inside_media(core, getattr(scene, "shapes", None))
    _warn_idle_adaptive(opts)
    bar = None
    if progress is None or progress is True:   # a progress bar: tqdm.auto (Jupyter's widget, else text on stderr)
        total = None if until_limit else core["camera"]["width"] * core["camera"]["height"] * opts["spp"]
        progress, bar = _tqdm_progress(total, required=progress is True)
    elif progress is False:
        progress = None
    t0 = time.perf_counter()
    begin = getattr(progress, "begin", None)   # a reporter with a clock (the CLI's): its clock starts with t0's
    if callable(begin):
        begin()
    if time_limit is not None:
        progress = _with_time_limit(progress, t0 + float(time_limit))
    try:
        with _stop_on_interrupt(progress) as callback:
            out = _core.render(core, opts, callback)
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    aovs = {k: v for k, v in out.items() if isinstance(v, np.ndarray)}
    info = {}
    if denoise and int(out["spp"]) > 0:
        from .denoiser import denoise as run_denoiser
        aovs["denoised"] = run_denoiser(aovs["color"], aovs["albedo"], aovs["normal"], device=opts["device"],
                                        info=info)
    return RenderResult(color=aovs["color"], aovs=aovs, spp=int(out["spp"]), seconds=seconds, integrator=integ,
                        stopped=bool(out["stopped"]), device=opts["device"], stats=_stats(out),
                        seed=int(seed), options=dict(opts), denoiser=info)


def add_passes(sums: dict, out: dict, passes: int) -> None:
    """Adds a core render's layers (every array of its output dict), each times its passes, to the float64 sums
    in `sums`: renders of consecutive pass ranges then average as one render does (a Session's frames, a
    checkpoint's chunks)."""
    for name, a in out.items():
        if isinstance(a, np.ndarray):
            part = a.astype(np.float64) * passes
            sums[name] = part if name not in sums else sums[name] + part


def _stats(out: dict) -> dict:
    """RenderResult.stats: the CUDA backend's (device, frame times, memory), the nodes of the BVH a CPU render
    with tracer="bvh" traversed, and screen-space diffusion's lookups (diffusion_lookup screen or hybrid):
    how many disk samples read the screen, the share of them it rejected (dropped by 'screen', traced by
    'hybrid'), and the share whose camera chord was traced (hybrid's rejected ones, and with the thin-slab
    correction accepted ones on thin parts too, for their far side: what hybrid's cost follows)."""
    stats = dict(out.get("cuda", {}))
    if "bvh_nodes" in out:
        stats["bvh_nodes"] = out["bvh_nodes"]
    screen = out.get("screen")
    if screen:
        stats.update(screen)
        stats["screen_fallback_fraction"] = screen["screen_fallbacks"] / max(screen["screen_lookups"], 1)
        stats["screen_traced_fraction"] = screen.get("screen_traced", 0) / max(screen["screen_lookups"], 1)
    return stats


def _tqdm_progress(total: int | None, required: bool):
    """(a progress callback, its bar) drawing through tqdm.auto; total None: a count without an end (a render
    until its time limit). required (progress=True): tqdm must be installed, and the bar is drawn wherever the
    output goes; else (None, None) without tqdm, and no bar where tqdm's disable=None finds no terminal."""
    with warnings.catch_warnings():
        if not required:   # (tqdm.auto in Jupyter without ipywidgets warns, and draws text: not unasked)
            warnings.simplefilter("ignore")
        try:
            from tqdm.auto import tqdm
        except ImportError:
            if not required:
                return None, None
            raise ImportError("progress=True draws a progress bar with tqdm, which is not installed (pip install "
                              "tqdm); or pass a callback progress(done, total)") from None
        bar = tqdm(total=None if total is None else int(total), unit="sample", unit_scale=True, desc="rtsss",
                   leave=False, disable=False if required else None)
    if bar.disable:   # (not a terminal, nor a notebook)
        bar.close()
        return None, None

    def callback(done, total):
        if bar.total is not None or done < total:   # (an endless count skips adaptive sampling's "all done")
            bar.update(int(done) - bar.n)
    return callback, bar


def _with_time_limit(progress, deadline: float):
    """A progress callback that also stops the render once time.perf_counter() passes deadline."""
    def callback(done, total):
        go = True if progress is None else progress(done, total)
        return (go is None or bool(go)) and time.perf_counter() < deadline
    return callback


@contextlib.contextmanager
def _stop_on_interrupt(progress):
    """Ctrl-C (Jupyter's interrupt) stops a render after the pass in progress, like a progress callback
    returning False: the result holds the passes done, ``stopped=True``. Only where Python's own SIGINT
    handler is in place (the main thread, no handler of the caller's, such as the CLI's); a second
    Ctrl-C then raises KeyboardInterrupt as usual. Yields the callback to give the core."""
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield progress
        return
    asked = []

    def note(signum, frame):
        asked.append(True)
        signal.signal(signal.SIGINT, signal.default_int_handler)   # the second one interrupts at once

    def callback(done, total):
        go = True if progress is None else progress(done, total)
        return not asked and (go is None or bool(go))

    signal.signal(signal.SIGINT, note)
    try:
        yield callback
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
