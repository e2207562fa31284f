"""``rtsss farm``: the batches of one render (rtsss.batches) as Ray tasks, merged exactly (docs/farm.md).

    rtsss farm SCENE --spp N --batches B [--address auto|ray://HOST:PORT] [--device cpu|cuda]
               [--threads-per-task T] [--retries R] [-o OUT.exr]

The scene's core dict (meshes, textures and environment images as arrays) goes into Ray's object store
once, so workers need no shared filesystem and no copy of the scene's files. Each batch is a task: T CPU
threads (default 1) on the CPU, or one GPU with ``--device cuda``. A worker that dies mid-batch has its
batch run again by Ray (``max_retries``); the driver keeps each batch's first result, by batch index, so
every batch is merged exactly once, in batch order, by ``batches.merge_layers``: the image is the one a
single process gives by rendering the same batches and merging them, to the bit.

Needs Ray (``pip install 'rtsss[cluster]'``, or ``pip install ray``). Without ``--address`` a local Ray
instance is started with the machine's cores (``--workers`` limits them).
"""

from __future__ import annotations

import os
import sys
import time

RAY_MISSING = ("rtsss farm needs Ray, which is not installed: pip install 'rtsss[cluster]' (or pip install ray); "
               "to render without a cluster, use rtsss render --batch K/N and rtsss merge")
# Fault injection for tests/test_farm.py: a file FAULT_DIR/kill-<k> makes the first attempt of batch k kill
# its worker process mid-batch (the file is removed first, so Ray's retry completes).
FAULT_ENV = "RTSSS_FARM_FAULT_DIR"


def _ray():
    try:
        import ray
    except ImportError:
        raise ImportError(RAY_MISSING) from None
    return ray


class _Core:
    """A scene that is already a core dict (what the workers receive)."""

    def __init__(self, core, spp, integrator_options):
        self.core, self.spp, self.integrator_options = core, spp, integrator_options

    def to_core(self):
        return self.core


def render_batch(core, scene_spp, integrator_options, k: int, n: int, total_spp: int, kwargs: dict):
    """Batch k of n, in a worker: (k, its layers, its passes, its seconds, its device)."""
    from .batches import batch_range
    from .rendering import render
    fault = os.environ.get(FAULT_ENV)
    marker = os.path.join(fault, f"kill-{k}") if fault else None
    first, count = batch_range(k, n, total_spp)
    scene = _Core(core, scene_spp, integrator_options)
    if marker and os.path.exists(marker):   # tests: die in the middle of this batch, once
        os.unlink(marker)
        render(scene, spp=max(1, count // 2), **{**kwargs, "first_pass": first})
        os._exit(1)
    r = render(scene, spp=count, **{**kwargs, "first_pass": first})
    return k, r.aovs, int(r.spp), float(r.seconds), r.device


def farm(scene, spp: int, batches: int, *, address=None, workers=None, device: str = "cpu",
         threads_per_task: int = 1, retries: int = 3, progress=None, **kwargs):
    """Renders `scene` as `batches` Ray tasks and merges them; returns (layers, header). kwargs: as
    rtsss.render (integrator, seed, options). progress(batches done, batches, pixel samples per second)."""
    from .batches import batch_range, fingerprint, merge_layers, options_fingerprint
    from .rendering import check_options
    ray = _ray()
    batch_range(batches - 1, batches, spp)   # every batch holds a pass: refuse too many batches up front
    integ_opts = dict(getattr(scene, "integrator_options", {}) or {})
    kw = dict(kwargs, threads=threads_per_task, **({"device": "cuda"} if device == "cuda" else {}))
    opts = check_options(kw.get("integrator") or integ_opts.get("type", "rtsss"), spp, kw.get("seed", 0),
                         threads_per_task, {**{k: v for k, v in integ_opts.items() if k != "type"},
                                            **{k: v for k, v in kw.items() if k not in ("integrator", "seed",
                                                                                      "threads")}})
    core = scene.to_core()
    if not ray.is_initialized():
        ray.init(address=address, num_cpus=workers if address is None else None, include_dashboard=False,
                 log_to_driver=False, runtime_env={"env_vars": {k: os.environ[k] for k in (FAULT_ENV,)
                                                                if k in os.environ}})
    resources = {"num_gpus": 1, "num_cpus": 1} if device == "cuda" else {"num_cpus": threads_per_task}
    task = ray.remote(max_retries=retries, **resources)(render_batch)
    core_ref = ray.put(core)
    pending = [task.remote(core_ref, getattr(scene, "spp", 16), integ_opts, k, batches, spp, kw)
               for k in range(batches)]
    results, t0 = {}, time.perf_counter()
    pixels = int(core["camera"]["width"]) * int(core["camera"]["height"])
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        k, layers, passes, seconds, dev = ray.get(ready[0])
        results.setdefault(k, (layers, passes, seconds, dev))   # each batch once
        if progress is not None:
            done_passes = sum(r[1] for r in results.values())
            progress(len(results), batches, done_passes * pixels / max(time.perf_counter() - t0, 1e-9))
    layers = merge_layers((f"batch {k}", results[k][0], results[k][1]) for k in sorted(results))
    header = {"software": f"rtsss {_version()}", "rtsss:spp": sum(r[1] for r in results.values()),
              "rtsss:total_spp": spp, "rtsss:batches": batches, "rtsss:scene_hash": fingerprint(core),
              "rtsss:options_hash": options_fingerprint(opts, spp, batches), "rtsss:seed": str(opts["seed"]),
              "rtsss:integrator": opts["integrator"], "rtsss:farm_seconds": time.perf_counter() - t0,
              "rtsss:seconds_total": float(sum(r[2] for r in results.values())),
              "rtsss:devices": ",".join(sorted({r[3] for r in results.values()}))}
    return layers, header


def _version() -> str:
    from ._core import __version__
    return __version__


def run_command(args) -> int:
    """``rtsss farm`` (arguments parsed by rtsss.cli)."""
    from pathlib import Path

    from . import imageio
    from .cli import open_scene
    _ray()
    out = Path(args.output) if args.output else Path("out") / f"{Path(args.scene).stem}.exr"
    if out.suffix.lower() != ".exr":
        raise ValueError(f"-o {out}: the farm writes an EXR (every layer)")
    if out.exists() and not args.force:
        raise ValueError(f"{out}: exists (--force overwrites it)")
    out.parent.mkdir(parents=True, exist_ok=True)
    scene = open_scene(args.scene)
    spp = args.spp if args.spp is not None else int(scene.spp)

    def report(done, total, rate):
        print(f"rtsss farm: {done}/{total} batches, {rate / 1e6:.2f} M samples/s", file=sys.stderr, flush=True)

    layers, header = farm(scene, spp, args.batches, address=args.address, workers=args.workers,
                          device=args.device, threads_per_task=args.threads_per_task, retries=args.retries,
                          progress=report, seed=args.seed, **({"integrator": args.integrator} if args.integrator
                                                              else {}))
    imageio.write_exr(out, layers, metadata=header)
    imageio.write_png(out.with_suffix(".png"), layers["color"])
    print(f"wrote {out} ({args.batches} batches, {header['rtsss:spp']} spp, {header['rtsss:farm_seconds']:.1f} s)")
    return 0
