"""Progressive rendering for a viewer's loop: ``rtsss.Session`` keeps one scene prepared (its ray tracer, or
its copy on the GPU, built once) and renders a few passes per call, accumulating them while the camera stays
still (temporal accumulation) and starting over when it moves (docs/renderer.md, "Sessions").

    session = rtsss.Session(scene, passes_per_frame=1, device="cuda", diffusion_lookup="hybrid")
    while viewing:
        result = session.frame()          # the image of every pass so far
        show(result.image)
        if camera_moved:
            session.set_camera(position, look_at)

Frame k renders the passes [n, n + passes) of the scene's random streams (n the passes so far) into a film
the core keeps between frames (on the GPU, in device memory), so after any number of frames the image is the
one ``rtsss.render`` gives for that many passes, bit for bit: the film's sums are that render's. A frame
returns the layers asked for (``layers=("color",)`` for a viewer: only those are averaged and, on the GPU,
downloaded). The options are fixed for the session's life; adaptive sampling, whose stopping rule belongs to
one render, is refused.
"""

from __future__ import annotations

import copy
import time

import numpy as np

from .options import MAX_SPP
from .rendering import RenderResult, _stats, _stop_on_interrupt, check_denoise, check_memory, render_options

# Every layer a frame can return (rtsss.render's AOVs); the four components come for rtsss only.
COMPONENTS = ("specular", "diffusion", "transmission", "single_scattering")
LAYERS = ("color", "albedo", "normal", "emission", "depth") + COMPONENTS

class Session:
    """One scene, fixed options, frames that accumulate (the module docstring)."""

    def __init__(self, scene, *, passes_per_frame: int = 1, integrator: str | None = None, seed: int = 0,
                 threads: int = 0, **options):
        from . import _core

        if isinstance(passes_per_frame, bool) or not isinstance(passes_per_frame, int) or passes_per_frame < 1:
            raise ValueError(f"passes_per_frame = {passes_per_frame!r}: expected an integer >= 1")
        self._scene = copy.copy(scene)  # (set_camera replaces its camera, never the caller's)
        self._opts = render_options(self._scene, passes_per_frame, integrator, seed, threads, options)
        if self._opts["adaptive_threshold"] > 0:
            raise ValueError(f"adaptive_threshold = {self._opts['adaptive_threshold']!r}: adaptive sampling "
                             "stops pixels within one render; a Session accumulates many (use rtsss.render)")
        core = self._scene.to_core()
        self._film = (int(core["camera"]["width"]), int(core["camera"]["height"]))
        check_memory(*self._film, screen=self._opts["diffusion_lookup"] != "trace")
        self._core = _core.Session(core, self._opts)
        self.passes_per_frame = passes_per_frame
        self.reset()

    @property
    def passes(self) -> int:
        """Passes accumulated since the camera last moved."""
        return self._core.passes

    def reset(self):
        """Starts the accumulation over (the next frame renders the first passes_per_frame passes again, from
        the options' first_pass)."""
        self._core.reset()
        self._seconds = 0.0

    def set_camera(self, position, look_at, up=(0.0, 1.0, 0.0), fov: float | None = None):
        """Moves the camera (Scene.set_camera's arguments; fov: the current one unless given) and resets."""
        old = self._scene.camera or self._scene.frame()
        self._scene.set_camera(position, look_at, up, old["fov"] if fov is None else fov)
        cam = self._scene.camera
        self._core.set_camera({"position": np.asarray(cam["position"], np.float32),
                               "look_at": np.asarray(cam["look_at"], np.float32),
                               "up": np.asarray(cam["up"], np.float32), "fov": float(cam["fov"]),
                               "width": self._film[0], "height": self._film[1]})
        self.reset()

    def frame(self, passes: int | None = None, *, denoise: bool = False, layers=None) -> RenderResult:
        """Renders `passes` more passes (passes_per_frame by default) and returns the accumulated image:
        ``spp`` is the passes so far, ``stats`` the last call's (GPU frame times; the screen lookups of
        every pass so far). ``layers``: the AOVs to return (names of LAYERS; every one by default; the colour
        always). ``denoise=True`` adds the ``denoised`` layer of the accumulated colour (rtsss.denoiser)."""
        n = self.passes_per_frame if passes is None else passes
        if isinstance(n, np.integer):
            n = int(n)
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_SPP:
            raise ValueError(f"passes = {n!r}: expected an integer in [1, {MAX_SPP}]")
        check_denoise(denoise)   # as rtsss.render checks it ("no" denoised, being truthy)
        names = _layer_names(layers, denoise, self._opts["integrator"])
        t0 = time.perf_counter()
        with _stop_on_interrupt(None) as callback:   # Ctrl-C: the frame ends after the pass in progress
            out = self._core.accumulate(callback, n, names)
        self._seconds += time.perf_counter() - t0
        aovs = {k: v for k, v in out.items() if isinstance(v, np.ndarray)}
        stats = _stats(out)
        info = {}
        if denoise:
            from .denoiser import denoise as run_denoiser
            aovs["denoised"] = run_denoiser(aovs["color"], aovs["albedo"], aovs["normal"],
                                            device=self._opts["device"], info=info)
        return RenderResult(color=aovs["color"], aovs=aovs, spp=int(out["spp"]), seconds=self._seconds,
                            stopped=bool(out["stopped"]),
                            integrator=self._opts["integrator"], device=self._opts["device"], stats=stats,
                            seed=int(self._opts["seed"]), options=dict(self._opts), denoiser=info)


def _layer_names(layers, denoise: bool, integrator: str) -> list[str]:
    """The layers a frame asks the core for: `layers` (every one of the integrator's when None) with the
    colour, and the albedo and normal the denoiser reads."""
    known = LAYERS if integrator == "rtsss" else tuple(x for x in LAYERS if x not in COMPONENTS)
    if layers is None:
        return list(known)
    try:
        names = None if isinstance(layers, str) else list(layers)
    except TypeError:
        names = None
    if names is None or not all(isinstance(x, str) for x in names):
        raise ValueError(f"layers = {layers!r}: expected a list of layer names ({', '.join(known)})")
    bad = [x for x in names if x not in known]
    if bad:
        why = f"a layer of the rtsss integrator only (integrator = {integrator!r})" if bad[0] in LAYERS else \
            f"expected {', '.join(known)}"
        raise ValueError(f"layers: unknown layer {bad[0]!r} ({why})")
    need = ["color"] + (["albedo", "normal"] if denoise else [])
    return list(dict.fromkeys(need + names))
