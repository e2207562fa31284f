"""``rtsss farm``: the batches of one render (rtsss.batches) as Ray tasks, merged exactly (docs/farm.md).

    rtsss farm SCENE --spp N --batches B [--address auto|ray://HOST:PORT] [--device cpu|cuda]
               [--threads-per-task T] [--retries R] [--cameras FRAMES.json | --sweep OPTIONS.json] [-o OUT.exr]

Frames (``--cameras``: a JSON list of cameras, as a scene file writes one) and sweeps (``--sweep``: a JSON
list of option objects) are jobs of B batches each, all scheduled at once; job j writes OUT's
``<stem>.frame<j>.exr`` or ``<stem>.sweep<j>.exr``.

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

import json
import os
import sys
import time

import numpy as np

from .batches import RUN_ONLY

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


# The scene this worker process prepared last, for the next batch of the same job: Ray runs a worker's tasks in
# one process, so the batches after its first skip the scene's preparation (its tracer, or its GPU copy).
_PREPARED: dict = {}


def _session(scene_key: str, scene, count: int, first: int, kwargs: dict, camera):
    """(options, rtsss._core.Session) of this batch's scene and options, prepared once per worker."""
    from . import _core
    from .batches import fingerprint
    from .rendering import check_memory, render_options
    kw = dict(kwargs)
    opts = render_options(scene, count, kw.pop("integrator", None), kw.pop("seed", 0), kw.pop("threads", 0), kw)
    key = (scene_key, fingerprint(camera) if camera is not None else "",
           fingerprint({k: v for k, v in opts.items() if k not in ("spp", "first_pass")}))
    if key not in _PREPARED:
        _PREPARED.clear()
        cam = scene.to_core()["camera"]
        check_memory(int(cam["width"]), int(cam["height"]), adaptive=opts["adaptive_threshold"] > 0,
                     screen=opts["diffusion_lookup"] != "trace")
        _PREPARED[key] = (opts, _core.Session(scene.to_core(), opts))
    return _PREPARED[key]


def render_batch(core, scene_spp, integrator_options, k: int, n: int, total_spp: int, kwargs: dict,
                 camera=None, job: int = 0, scene_key: str = ""):
    """Batch k of n of job `job`, in a worker (camera: the job's core camera, else the scene's; scene_key: the
    core's fingerprint): (job, k, its layers, its passes, its seconds, its device)."""
    from .batches import batch_range
    from .rendering import CoreScene, render
    fault = os.environ.get(FAULT_ENV)
    marker = os.path.join(fault, f"kill-{k}") if fault else None
    first, count = batch_range(k, n, total_spp)
    scene = CoreScene(core if camera is None else {**core, "camera": camera}, scene_spp, integrator_options)
    if marker and os.path.exists(marker):   # tests: die in the middle of this batch, once
        os.unlink(marker)
        render(scene, spp=max(1, count // 2), **{**kwargs, "first_pass": first})
        os._exit(1)
    t0 = time.perf_counter()
    opts, session = _session(scene_key, scene, count, first, kwargs, camera)
    out = session.render(None, count, first)
    layers = {name: v for name, v in out.items() if isinstance(v, np.ndarray)}
    return job, k, layers, int(out["spp"]), time.perf_counter() - t0, opts["device"]


def farm(scene, spp: int, batches: int, **kwargs):
    """Renders `scene` as `batches` Ray tasks and merges them; returns (layers, header). kwargs: as
    farm_jobs."""
    return farm_jobs(scene, spp, batches, [{}], **kwargs)[0]


def job_cameras(scene, cameras) -> list:
    """The jobs of an animated camera: one per camera dict (position, look_at, up, fov), checked as a scene
    file's camera; errors name cameras[i]."""
    import copy

    from .scene import SceneError
    if not isinstance(cameras, list) or not cameras:
        raise ValueError(f"cameras: expected a non-empty list of cameras, got {type(cameras).__name__}")
    jobs = []
    for i, cam in enumerate(cameras):
        probe = copy.copy(scene)
        try:
            probe._read_camera(cam, f"cameras[{i}]")
        except SceneError as e:
            raise ValueError(str(e)) from None
        c = probe.camera
        jobs.append({"camera": {"position": np.asarray(c["position"], np.float32),
                                "look_at": np.asarray(c["look_at"], np.float32),
                                "up": np.asarray(c["up"], np.float32), "fov": float(c["fov"]),
                                "width": int(scene.width), "height": int(scene.height)}})
    return jobs


# Options a sweep entry may not set: the farm sets them per task (its batches' passes, the threads Ray reserves).
_FARM_SET = {"first_pass": "each batch's first pass", "spp": "--spp", "threads": "--threads-per-task"}


def job_sweep(sweep) -> list:
    """The jobs of a sweep: one per option dict (render options, as --opt gives them)."""
    if not isinstance(sweep, list) or not sweep or not all(isinstance(o, dict) for o in sweep):
        raise ValueError("sweep: expected a non-empty list of option objects, e.g. [{\"max_depth\": 1}, {}]")
    for i, o in enumerate(sweep):
        for key in sorted(set(o) & set(_FARM_SET)):
            raise ValueError(f"sweep[{i}].{key}: set by the farm for every task ({_FARM_SET[key]}), not per entry")
    return [{"options": dict(o)} for o in sweep]


def farm_jobs(scene, spp: int, batches: int, jobs: list, *, address=None, workers=None, device: str = "cpu",
              threads_per_task: int = 1, retries: int = 3, progress=None, stop=None, **kwargs) -> list:
    """Renders each job (a frame's camera, or a sweep's options, or {} for the scene as it is) as `batches`
    Ray tasks, all scheduled at once, and merges each job's batches; returns [(layers, header)] in job order.
    kwargs: as rtsss.render (integrator, seed, options). progress(tasks done, tasks, pixel samples per second).
    stop(): polled while waiting; once True the tasks left are cancelled and each job is the merge of its
    batches done (in batch order; the header's rtsss:batches_missing names the others; no layers if none)."""
    from .batches import LayerSums, fingerprint
    from .rendering import render_options
    ray = _ray()
    if batches > spp:   # every batch holds a pass
        raise ValueError(f"--batches {batches}: more batches than the {spp} passes of the render; give at most {spp}")
    integ_opts = dict(getattr(scene, "integrator_options", {}) or {})
    base = dict(kwargs, threads=threads_per_task, **({"device": "cuda"} if device == "cuda" else {}))
    job_kw, job_opts = [], []
    for i, job in enumerate(jobs):
        kw = {**base, **job.get("options", {})}
        try:
            job_opts.append(render_options(scene, spp, kw.get("integrator"), kw.get("seed", 0), threads_per_task,
                                           {k: v for k, v in kw.items() if k not in ("integrator", "seed",
                                                                                     "threads")}))
        except ValueError as e:
            raise ValueError(f"sweep[{i}]: {e}" if "options" in job else str(e)) from None
        job_kw.append(kw)
    core = scene.to_core()
    # A failed batch is reported as one line below; Ray's own "Unhandled error" dumps of the refs left would
    # add its remote traceback to stderr.
    os.environ.setdefault("RAY_IGNORE_UNHANDLED_ERRORS", "1")
    _start_ray(ray, address, workers)
    gpu = device == "cuda" or any(o.get("device") == "cuda" for o in job_opts)
    resources = {"num_gpus": 1, "num_cpus": 1} if gpu else {"num_cpus": threads_per_task}
    _check_cluster(ray, resources)
    task = ray.remote(max_retries=retries, **resources)(render_batch)
    core_ref = ray.put(core)
    scene_key = fingerprint(core)
    which = {task.remote(core_ref, getattr(scene, "spp", 16), integ_opts, k, batches, spp, job_kw[j],
                         jobs[j].get("camera"), j, scene_key): (j, k)
             for j in range(len(jobs)) for k in range(batches)}
    pending = list(which)
    results, t0, total = {}, time.perf_counter(), len(pending)
    # Per job: the sums of its batches 0 .. merged - 1, and the batches that came before their turn (the driver
    # holds one image of sums per job, not every batch: 64 batches at 4K are ~57 GB of layers).
    sums, merged, waiting = [LayerSums() for _ in jobs], [0] * len(jobs), [{} for _ in jobs]

    def fold(j, k):   # batch k of job j into the job's sums
        sums[j].add(f"batch {k}", waiting[j].pop(k), results[(j, k)][0])
    pixels = int(core["camera"]["width"]) * int(core["camera"]["height"])
    while pending:
        ready, pending = ray.wait(pending, num_returns=1, timeout=None if stop is None else 0.2)
        if stop is not None and stop():
            for ref in pending:
                ray.cancel(ref)
            break
        if not ready:
            continue
        try:
            j, k, layers, passes, seconds, dev = ray.get(ready[0])
        except ray.exceptions.RayError as e:
            for ref in pending:
                ray.cancel(ref)
            _raise_failed(ray, e, *which[ready[0]], len(jobs), retries)
        if (j, k) in results:   # each batch once
            continue
        results[(j, k)] = (passes, seconds, dev)
        waiting[j][k] = layers   # added to the sums in batch order, as soon as the batches before it are
        while merged[j] in waiting[j]:
            fold(j, merged[j])
            merged[j] += 1
        if progress is not None:
            done_passes = sum(r[0] for r in results.values())
            progress(len(results), total, done_passes * pixels / max(time.perf_counter() - t0, 1e-9))
    for j in range(len(jobs)):   # stopped: the batches that came after a gap, still in batch order
        for k in sorted(waiting[j]):
            fold(j, k)
    return [(sums[j].mean(), _job_header(core, job, job_opts[j], spp, batches,
                                         {k: results[(j, k)] for k in range(batches) if (j, k) in results},
                                         time.perf_counter() - t0))
            for j, job in enumerate(jobs)]


def _raise_failed(ray, e, j: int, k: int, jobs: int, retries: int):
    """A batch that failed, as one error: the worker's own error (RayTaskError), or the worker lost (killed,
    out of memory) more often than --retries allowed."""
    if isinstance(e, ray.exceptions.RayTaskError):
        cause = getattr(e, "cause", None)
        if isinstance(cause, (ValueError, OSError, MemoryError, ImportError)):
            raise type(cause)(f"farm: {cause}") from None
        raise ValueError(f"farm: a batch failed in its worker: {type(cause).__name__}: {cause}") from None
    first = (str(e).strip().splitlines() or [""])[0]
    raise ValueError(f"farm: batch {k}{f' of job {j}' if jobs > 1 else ''} was lost with its worker "
                     f"{retries + 1} time(s) (--retries {retries}): {type(e).__name__}: {first}") from None


def _job_header(core, job: dict, opts: dict, spp: int, batches: int, finished: dict, seconds: float) -> dict:
    """The EXR header of a job's merged image; finished: {batch index: (passes, seconds, device)}."""
    from .batches import fingerprint, options_fingerprint
    camera_core = {**core, "camera": job["camera"]} if "camera" in job else core
    done, missing = list(finished.values()), [f"{k}/{batches}" for k in range(batches) if k not in finished]
    return {"software": f"rtsss {_version()}", "rtsss:spp": sum(r[0] for r in done), "rtsss:total_spp": spp,
            "rtsss:batches": batches, "rtsss:batches_missing": json.dumps(missing),
            "rtsss:stopped": int(bool(missing)), "rtsss:scene_hash": fingerprint(camera_core),
            "rtsss:options_hash": options_fingerprint(opts, spp, batches), "rtsss:seed": str(opts["seed"]),
            "rtsss:integrator": opts["integrator"],
            "rtsss:options": json.dumps({k: v for k, v in opts.items() if k not in RUN_ONLY}, sort_keys=True,
                                        default=str),
            "rtsss:farm_seconds": seconds, "rtsss:seconds_total": float(sum(r[1] for r in done)),
            "rtsss:devices": ",".join(sorted({r[2] for r in done}))}


def _start_ray(ray, address, workers):
    """Ray, started unless it already is: a local instance of its own for address None (never a cluster that
    RAY_ADDRESS or `ray start` left behind), else the cluster at `address`, checked to answer first."""
    if ray.is_initialized():
        return
    if address is not None and workers is not None:
        raise ValueError(f"--workers {workers}: sizes the local Ray instance; a cluster given by --address "
                         f"{address} has its own workers")
    _check_reachable(address)
    ray.init(address="local" if address is None else address, num_cpus=workers if address is None else None,
             include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {k: os.environ[k] for k in (FAULT_ENV,) if k in os.environ}})


def _check_reachable(address):
    """A cluster given as HOST:PORT answers there within 5 s (ray.init would wait for it for ever)."""
    import socket
    if address is None or address in ("auto", "local") or "://" in address:
        return
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise ValueError(f"--address {address!r}: expected auto, HOST:PORT or ray://HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=5).close()
    except OSError as e:
        raise ValueError(f"--address {address}: no Ray cluster answers there ({e.strerror or e}); start one with "
                         f"`ray start --head`, or leave out --address for a local instance") from None


def _check_cluster(ray, resources: dict):
    """Refuses, before scheduling, tasks that no node of the cluster can run (Ray would wait for ever)."""
    nodes = [n.get("Resources", {}) for n in ray.nodes() if n.get("Alive")]
    if resources.get("num_gpus") and not any(n.get("GPU", 0) >= 1 for n in nodes):
        raise ValueError("--device cuda: no node of the Ray cluster has a GPU (ray start --num-gpus, or render "
                         "on the CPU)")
    cpus = max((n.get("CPU", 0) for n in nodes), default=0)
    if resources.get("num_cpus", 1) > cpus:
        raise ValueError(f"--threads-per-task {resources['num_cpus']}: no node of the Ray cluster has that many "
                         f"CPUs (the largest has {cpus:g}; see --workers)")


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
    out.parent.mkdir(parents=True, exist_ok=True)
    scene = open_scene(args.scene)
    spp = args.spp if args.spp is not None else int(scene.spp)

    def report(done, total, rate):
        print(f"rtsss farm: {done}/{total} batches, {rate / 1e6:.2f} M samples/s", file=sys.stderr, flush=True)

    jobs, kind = [{}], ""
    if args.cameras or args.sweep:
        if args.cameras and args.sweep:
            raise ValueError("--cameras and --sweep: give one of the two")
        kind = "frame" if args.cameras else "sweep"
        try:
            listed = json.loads(Path(args.cameras or args.sweep).read_text())
        except (OSError, ValueError) as e:
            raise ValueError(f"--{'cameras' if args.cameras else 'sweep'} {args.cameras or args.sweep}: {e}") \
                from None
        jobs = job_cameras(scene, listed) if args.cameras else job_sweep(listed)
    paths = [out] if not kind else [out.with_name(f"{out.stem}.{kind}{j:04d}.exr") for j in range(len(jobs))]
    from .cli import check_outputs
    for p in paths:
        for q in (p, p.with_suffix(".png")):
            if q.exists() and not args.force:
                raise ValueError(f"{q}: exists (--force overwrites it)")
    check_outputs([q for p in paths for q in (p, p.with_suffix(".png"))], getattr(scene, "input_files", ()))
    from ._signals import Interrupts, StopOnCtrlC
    with StopOnCtrlC(action="stopping: the batches done are merged, the others cancelled") as ctrl_c:
        results = farm_jobs(scene, spp, args.batches, jobs, address=args.address, workers=args.workers,
                            device=args.device, threads_per_task=args.threads_per_task, retries=args.retries,
                            progress=report, seed=args.seed, stop=lambda: ctrl_c.requested,
                            **({"integrator": args.integrator} if args.integrator else {}))
    with Interrupts.writing():
        for p, (layers, header) in zip(paths, results):
            missing = json.loads(header["rtsss:batches_missing"])
            if not layers:
                print(f"rtsss farm: {p} not written: no batch of it finished", file=sys.stderr)
                continue
            imageio.write_exr(p, layers, metadata=header)
            imageio.write_png(p.with_suffix(".png"), layers["color"])
            print(f"wrote {p} ({args.batches - len(missing)} of {args.batches} batches, {header['rtsss:spp']} spp"
                  + (f"; missing {', '.join(missing)})" if missing else ")"))
    if ctrl_c.requested or Interrupts.requested:
        print("rtsss farm: stopped; the images hold the batches done", file=sys.stderr)
        return 130
    return 0
