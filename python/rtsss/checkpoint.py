"""Checkpoint and resume of one render (docs/farm.md): ``rtsss render ... --checkpoint DIR [--resume]``.

The render runs as consecutive chunks of ``every`` passes (default 1), each a call of the core with its
``first_pass`` (rtsss.batches: each pass its own random stream). After a chunk, the float64 sums of every
layer over the passes done are written to ``DIR/checkpoint.npz``, atomically (a temporary file, fsynced,
renamed over the old one), with the pass count and the fingerprints of the scene and options. A write is due
after the first chunk, then once ``interval`` seconds have passed since the last one ended; by default
(interval None) once the render has run OVERHEAD_RATIO times as long as the last write took, so that writing
costs at most 1/OVERHEAD_RATIO of the render (a 4K checkpoint is 1.7 GB: written after every pass, it would
cost more than the pass). A stop (Ctrl-C) writes what is done. A render killed at any moment (SIGKILL
included) resumes with ``--resume`` from the last checkpoint: at most the passes since it are lost, and the
result is bit-identical to an uninterrupted run of the same command. With one pass
per chunk it is also bit-identical to a plain render (each chunk's mean is then its one sample, exact in
float32, and the sums add them in pass order in float64, as the core does). The checkpoint is removed once
the outputs are written. A checkpoint of another scene, other options or another spp is refused, and a
checkpoint is never overwritten by a new render without ``--resume``.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

FILE = "checkpoint.npz"
VERSION = 1
OVERHEAD_RATIO = 20   # the default write schedule's render seconds per second of writing (at most 5 % overhead)


def _state_id(core, options: dict, spp: int, every: int) -> dict:
    from .batches import RUN_ONLY, fingerprint
    return {"version": VERSION, "scene_hash": fingerprint(core), "spp": int(spp), "every": int(every),
            "options_hash": fingerprint({k: v for k, v in options.items() if k not in RUN_ONLY})}


def _load(path: Path, expect: dict, shape: tuple):
    """(passes done, sums, header) of the checkpoint at path, checked against `expect` and the image `shape`
    (H, W); ValueError naming what is wrong: a file that is not a whole checkpoint, or one of another render."""
    def unreadable(why):
        return ValueError(f"--resume: {path} is not a readable checkpoint ({why}); remove it to start again")
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(bytes(z["meta"]).decode())
            sums = {k[4:]: z[k].astype(np.float64) for k in z.files if k.startswith("sum_")}
    except Exception as e:  # noqa: BLE001 - a truncated or foreign file, whatever the decoder says
        raise unreadable(type(e).__name__) from None
    if not isinstance(meta, dict):
        raise unreadable("its header is not an object")
    for key in ("version", "scene_hash", "options_hash", "spp", "every"):
        if meta.get(key) != expect[key]:
            what = {"scene_hash": "another scene", "options_hash": "other options or seed", "spp": "another spp",
                    "every": "another --checkpoint-every", "version": "another rtsss version"}[key]
            raise ValueError(f"--resume: {path} is a checkpoint of {what} ({key} {meta.get(key)!r}, this render "
                             f"{expect[key]!r}); resume with the same command, or remove it")
    done = meta.get("done")
    if isinstance(done, bool) or not isinstance(done, int) or not 1 <= done <= expect["spp"]:
        raise unreadable(f"passes done {done!r}, for a render of {expect['spp']}")
    if "color" not in sums or any(a.ndim != 3 or a.shape[:2] != shape for a in sums.values()):
        raise unreadable("its layers are missing or of another image size")
    return done, sums, meta
def _save(path: Path, done: int, sums: dict, ident: dict, extra: dict):
    from .imageio import _atomic_target
    meta = json.dumps({**ident, **extra, "done": int(done)}).encode()
    with _atomic_target(path) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, meta=np.frombuffer(meta, dtype=np.uint8), **{f"sum_{k}": v for k, v in sums.items()})


class _Schedule:
    """When a checkpoint write is due (module docstring): after the first chunk, then after `interval` seconds
    since the last write ended, or by default after OVERHEAD_RATIO times the last write's duration."""

    def __init__(self, interval):
        if interval is not None and (isinstance(interval, bool) or not isinstance(interval, (int, float)) or
                                     not interval >= 0 or interval == float("inf")):
            raise ValueError(f"--checkpoint-interval {interval!r}: expected a finite number of seconds >= 0")
        self.interval, self.last_end, self.took, self.saved = interval, None, 0.0, -1

    def due(self) -> bool:
        if self.last_end is None:
            return True
        wait = self.interval if self.interval is not None else OVERHEAD_RATIO * self.took
        return time.perf_counter() - self.last_end >= wait

    def save(self, path, done, sums, ident, extra):
        t0 = time.perf_counter()
        _save(path, done, sums, ident, extra)
        self.last_end = time.perf_counter()
        self.took, self.saved = self.last_end - t0, done


def render_checkpointed(scene, folder, resume: bool, every: int = 1, spp: int | None = None, progress=None,
                        interval: float | None = None, **kwargs):
    """rtsss.render in chunks of `every` passes, checkpointed on the schedule of `interval` (module docstring);
    returns the RenderResult of all the passes done (stopped=True if the render was stopped before spp)."""
    from . import _core
    from .rendering import (CoreScene, RenderResult, _stats, _stop_on_interrupt, _warn_blind_delta_lights,
                            _warn_inside_media, add_passes, check_memory, render_options)
    if kwargs.get("denoise") or kwargs.get("time_limit"):
        raise ValueError("--checkpoint: --denoise and --time-limit are not checkpointed yet (denoise the output "
                         "afterwards, or render without --checkpoint)")
    schedule = _Schedule(interval)
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"--checkpoint {folder}: is a file, not a folder")
    path = folder / FILE
    prepared = CoreScene.of(scene)   # one conversion for all the chunks
    total = int(spp if spp is not None else prepared.spp)
    opts = render_options(prepared, total, kwargs.get("integrator"), kwargs.get("seed", 0), kwargs.get("threads", 0),
                          {k: v for k, v in kwargs.items()
                           if k not in ("integrator", "seed", "threads", "denoise", "time_limit")})
    if opts["adaptive_threshold"] > 0:   # given on the command line or in the scene's integrator block
        raise ValueError("--checkpoint: adaptive sampling is not checkpointed yet (its state is the pixels' "
                         "history): render without --checkpoint, or with adaptive_threshold 0")
    folder.mkdir(parents=True, exist_ok=True)   # once the render is known to be checkpointable
    ident = _state_id(prepared.to_core(), opts, total, every)
    done, sums, seconds = 0, {}, 0.0
    if path.exists() and not resume:
        raise ValueError(f"--checkpoint: {path} exists (a render stopped before it finished): --resume continues "
                         f"it; remove it to start again")
    cam = prepared.to_core()["camera"]
    if resume and path.exists():
        done, sums, meta = _load(path, ident, (int(cam["height"]), int(cam["width"])))
        seconds = float(meta.get("seconds", 0.0))
    stats = {}
    pixels = int(cam["width"]) * int(cam["height"])   # the core's progress counts pixel samples
    session = None
    if done < total:   # the scene prepared once for every chunk, with render's checks
        check_memory(int(cam["width"]), int(cam["height"]), screen=opts["diffusion_lookup"] != "trace")
        _warn_blind_delta_lights(prepared.to_core(), opts)
        _warn_inside_media(prepared.to_core(), getattr(scene, "shapes", None))
        session = _core.Session(prepared.to_core(), opts)
    while done < total:
        n = min(every, total - done)
        chunk = None if progress is None else (lambda d, t, base=done: progress(base * pixels + d, total * pixels))
        t0 = time.perf_counter()
        with _stop_on_interrupt(chunk) as callback:
            out = session.render(callback, n, done)
        seconds += time.perf_counter() - t0
        passes = int(out["spp"])
        if passes == n:   # whole chunks only, so that the chunks of a resumed render are those of an uninterrupted one
            add_passes(sums, out, passes)
            done += passes
            if done < total and schedule.due():   # (a finished render writes its outputs instead)
                schedule.save(path, done, sums, ident, {"seconds": seconds})
        stats = _stats(out)
        # Stopped in the chunk, or asked to stop at its end (a one-pass chunk always ends complete):
        # (A stop that came as the last pass finished leaves a complete render: stopped is done < total.)
        if out["stopped"] or (progress is not None and done < total and progress(done * pixels, total * pixels) is False):
            break
    if 0 < done < total and schedule.saved != done:   # stopped: what is done is kept for --resume
        schedule.save(path, done, sums, ident, {"seconds": seconds})
    if done == 0:
        return RenderResult(color=np.zeros((1, 1, 3), np.float32), spp=0, stopped=True)
    aovs = {k: (v / done).astype(np.float32) for k, v in sums.items()}
    return RenderResult(color=aovs["color"], aovs=aovs, spp=done, seconds=seconds, integrator=opts["integrator"],
                        stopped=done < total, device=opts["device"], stats=stats, seed=opts["seed"],
                        options=opts)


def finish(folder):
    """Removes the checkpoint once the outputs are written (they hold everything it did), and its folder when
    that is left empty."""
    path = Path(folder) / FILE
    if path.exists():
        os.unlink(path)
    try:
        Path(folder).rmdir()
    except OSError:   # not empty: other files of the user's
        pass
