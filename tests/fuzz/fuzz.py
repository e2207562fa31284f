"""Mutation fuzzing of rtsss's inputs (issue 11): scene JSON, and the bytes of
the mesh and image files a scene reads (PLY, OBJ, GLB, HDR, EXR, PNG).

Every mutant is read and rendered (8 x 8, 1 spp, a random integrator) in a
worker process; the parent watches it. Outcomes:

* ``ok``: rendered, every output layer finite;
* ``error``: a clean refusal, one exception the API documents
  (``SceneError``/``ValueError``, ``OSError``, ``MemoryError``) whose message
  is one line of at most 1100 characters;
* ``traceback``: any other exception (a bug: it would reach a user as a
  traceback);
* ``nonfinite``: rendered, with NaN or Inf in some layer;
* ``crash``: the worker died (SIGABRT, SIGSEGV);
* ``hang``: no answer within the per-mutant time limit.

The last four are findings. Each is saved as ``<out>/<kind>-<n>/`` (the
scene and its files) after a greedy minimisation (keys and list items
removed while the outcome stays the same), ready to become a regression
test.

    python tests/fuzz/fuzz.py --scenes 300 --files 100 [--seed S] [--out DIR] [--workers 2]

tests/test_fuzz.py runs a few hundred mutants in CI; bench/RESULTS.md
records the long runs.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import multiprocessing as mp
import os
import queue
import shutil
import struct
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

CLEAN = ("SceneError", "ValueError", "OSError", "MemoryError", "FileNotFoundError", "IsADirectoryError",
         "PermissionError", "NotADirectoryError", "UnicodeDecodeError")
FINDINGS = ("traceback", "nonfinite", "crash", "hang")


# ------------------------------------------------------------------------------------------------ the base inputs
def write_inputs(folder: Path, rng: np.random.Generator):
    """The files the base scene reads: a PLY (ascii), an OBJ, a GLB, an HDR envmap, an EXR and a PNG texture."""
    import trimesh
    from PIL import Image

    from rtsss import imageio

    box = trimesh.creation.box((0.6, 0.6, 0.6))
    (folder / "box.ply").write_bytes(trimesh.exchange.ply.export_ply(box, encoding="ascii"))
    (folder / "ico.obj").write_text(trimesh.exchange.obj.export_obj(trimesh.creation.icosphere(1, 0.3)))
    (folder / "cyl.glb").write_bytes(trimesh.Scene(trimesh.creation.cylinder(0.2, 0.5, sections=8)).export(
        file_type="glb"))
    env = (rng.random((8, 16, 3)) * 2).astype(np.float32)
    imageio.write_hdr(folder / "sky.hdr", env)
    imageio.write_exr(folder / "sky.exr", {"color": env})
    Image.fromarray((rng.random((8, 8, 3)) * 255).astype(np.uint8)).save(folder / "tex.png")


# The glTF materials of the glTF-scene mutants: subsurface media through the KHR extensions (issue 12).
MEDIA_EXTENSIONS = {
    "KHR_materials_volume_scatter": {"multiscatterColor": [0.6, 0.3, 0.2], "scatterAnisotropy": 0.2,
                                     "multiscatterColorTexture": {"index": 0}},
    "KHR_materials_volume": {"thicknessFactor": 1.0, "attenuationColor": [0.9, 0.8, 0.7], "attenuationDistance": 0.05},
    "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 1.0},
    "KHR_materials_ior": {"ior": 1.4},
    "KHR_materials_specular": {"specularFactor": 0.8, "specularColorFactor": [1, 1, 1]}}


def media_gltf(folder: Path) -> tuple[dict, bytes]:
    """The JSON and binary chunks of a textured box whose material carries MEDIA_EXTENSIONS."""
    import trimesh
    from PIL import Image

    from rtsss.scene import read_gltf_json
    box = trimesh.creation.box((0.3, 0.3, 0.3))
    box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(1).random((8, 2)),
                                               material=trimesh.visual.material.PBRMaterial(
                                                   name="skin", baseColorTexture=Image.open(folder / "tex.png")))
    (folder / "media.glb").write_bytes(trimesh.Scene(box).export(file_type="glb"))
    gltf, binary = read_gltf_json(folder / "media.glb")
    gltf["materials"][0]["extensions"] = copy.deepcopy(MEDIA_EXTENSIONS)
    gltf["extensionsUsed"] = sorted(MEDIA_EXTENSIONS)
    return gltf, binary


def base_scene() -> dict:
    """Every shape, light and material type, and an integrator block."""
    return {
        "camera": {"position": [0.0, 0.6, 3.0], "look_at": [0.0, 0.0, 0.0], "up": [0, 1, 0], "fov": 45},
        "film": {"width": 8, "height": 8, "spp": 1},
        "integrator": {"type": "rtsss", "max_depth": 2, "probe_samples": 1, "interface": "dielectric"},
        "materials": {
            "skin": {"type": "subsurface", "transmission_color": [0.8, 0.5, 0.4], "scattering_color": [1, 0.4, 0.2],
                     "scale": 0.05, "anisotropy": 0.2, "roughness": 0.4, "ior": 1.4},
            "jade": {"type": "subsurface", "transmission_color": {"texture": "tex.png"}, "scale": 0.02},
            "floor": {"type": "diffuse", "color": {"texture": "tex.png"}},
            "gold": {"type": "conductor", "color": [0.9, 0.7, 0.3], "roughness": 0.3},
            "red": {"type": "plastic", "color": [0.7, 0.1, 0.1], "roughness": 0.2, "ior": 1.5},
            "lamp": {"type": "diffuse", "color": 0.0},
            "wax": {"type": "subsurface", "preset": "wax", "units": "m", "roughness": 0.3}},
        "shapes": [
            {"type": "sphere", "center": [0, 0, 0], "radius": 0.4, "subdivisions": 2, "material": "skin"},
            {"type": "plane", "center": [0, -0.5, 0], "size": [4, 4], "material": "floor"},
            {"type": "mesh", "file": "box.ply", "material": "jade", "transform": {"translate": [-1, 0, 0]}},
            {"type": "mesh", "file": "ico.obj", "material": "gold", "transform": {"rotate": [0, 30, 0],
                                                                                  "scale": 1.2}},
            {"type": "sphere", "center": [1, 0, 0], "radius": 0.2, "subdivisions": 1, "material": "wax"},
            {"type": "mesh", "file": "cyl.glb", "material": "red",
             "transform": {"matrix": [[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}},
            {"type": "mesh", "positions": [[0, 1.5, 0], [0.3, 1.5, 0], [0, 1.5, 0.3]], "indices": [[0, 2, 1]],
             "normals": [[0, -1, 0], [0, -1, 0], [0, -1, 0]], "uvs": [[0, 0], [1, 0], [0, 1]],
             "material": "lamp", "emission": [5, 5, 5], "two_sided": True}],
        "lights": [
            {"type": "directional", "direction": [-0.3, -1, -0.5], "irradiance": [1, 1, 1]},
            {"type": "point", "position": [1, 2, 1], "intensity": [3, 3, 3]},
            {"type": "spot", "position": [-1, 2, 1], "look_at": [0, 0, 0], "intensity": [5, 4, 3],
             "cone_angle": 30, "falloff_angle": 5},
            {"type": "sphere", "center": [0, 2, -1], "radius": 0.2, "radiance": [10, 10, 10]},
            {"type": "constant", "radiance": [0.1, 0.1, 0.12]},
            {"type": "envmap", "file": "sky.hdr", "strength": 0.5, "rotation": 30},
            {"type": "envmap", "file": "sky.exr", "strength": 0.2}]}


# ------------------------------------------------------------------------------------------------ mutators
EXTREMES = [0, -0.0, 1, -1, 1e-45, 1e-320, 1e38, 3.5e38, 1e308, -1e308, 1.7e38, 2**31, 2**63, -2**63, 10**30,
            0.5, 1e9, 1e19, -1e19, 1e-30, float("inf"), float("-inf"), float("nan")]
RETYPES = [None, True, False, "", "x", "sphere", [], [1], [1, 2], [1, 2, 3], [[1, 2, 3]], {}, {"texture": "tex.png"},
           {"type": "sphere"}, "tex.png", "box.ply", "../../etc/passwd", "/dev/zero", "\u00e9\u4e2d", "a" * 300]


def _paths(d, prefix=()):
    """Every (path, value) of a nested dict/list."""
    yield prefix, d
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield from _paths(v, prefix + (i,))


def _get(d, path):
    for k in path:
        d = d[k]
    return d


def mutate_scene(d: dict, rng: np.random.Generator, n: int) -> dict:
    """n random mutations: delete, duplicate, retype, scale, extreme value, swap, list growth/shrink, rename."""
    d = copy.deepcopy(d)
    for _ in range(n):
        paths = [p for p, _ in _paths(d) if p]
        if not paths:
            break
        path = paths[rng.integers(len(paths))]
        parent, key = _get(d, path[:-1]), path[-1]
        value = parent[key]
        op = rng.integers(9)
        if op == 0:  # delete
            del parent[key]
        elif op == 1:  # retype
            parent[key] = copy.deepcopy(RETYPES[rng.integers(len(RETYPES))])
        elif op == 2 and isinstance(value, (int, float)) and not isinstance(value, bool):  # scale
            parent[key] = value * float(10.0 ** rng.integers(-40, 40)) * (-1 if rng.random() < 0.2 else 1)
        elif op == 3:  # extreme number
            parent[key] = EXTREMES[rng.integers(len(EXTREMES))]
        elif op == 4 and isinstance(value, list):  # grow or shrink a list
            if value and rng.random() < 0.5:
                value.pop(rng.integers(len(value)))
            else:
                value.append(copy.deepcopy(value[rng.integers(len(value))]) if value else 0)
        elif op == 5 and isinstance(parent, dict):  # rename the key (a typo or a new key)
            parent[str(key) + rng.choice(["s", "_", "X", ""]) if rng.random() < 0.7 else "z"] = parent.pop(key)
        elif op == 6:  # swap with another value
            other = paths[rng.integers(len(paths))]
            try:
                o_parent = _get(d, other[:-1])
                parent[key], o_parent[other[-1]] = copy.deepcopy(o_parent[other[-1]]), copy.deepcopy(value)
            except (KeyError, IndexError, TypeError):
                pass
        elif op == 7 and isinstance(parent, list):  # duplicate an item
            parent.append(copy.deepcopy(value))
        elif op == 8 and isinstance(value, str):
            parent[key] = value[: rng.integers(len(value) + 1)] + "".join(rng.choice(list("abc./\\\0 ")) for _ in
                                                                          range(rng.integers(3)))
    return d


def mutate_bytes(data: bytes, rng: np.random.Generator) -> bytes:
    """Flip bytes, truncate, insert junk, duplicate or delete a chunk, overwrite numbers in text."""
    b = bytearray(data)
    for _ in range(rng.integers(1, 4)):
        if not b:
            b = bytearray(rng.bytes(rng.integers(1, 64)))
        op = rng.integers(6)
        i = int(rng.integers(len(b)))
        if op == 0:
            for _ in range(rng.integers(1, 9)):
                b[int(rng.integers(len(b)))] = int(rng.integers(256))
        elif op == 1:
            b = b[:i]
        elif op == 2:
            b[i:i] = rng.bytes(rng.integers(1, 32))
        elif op == 3:
            j = min(len(b), i + int(rng.integers(1, 64)))
            b[i:i] = b[i:j]
        elif op == 4:
            del b[i:i + int(rng.integers(1, 64))]
        elif op == 5:  # a number of an ASCII header or body replaced by an extreme one
            text = rng.choice([b"-1", b"0", b"99999999999", b"1e39", b"nan", b"-2147483648", b"4294967296"])
            b[i:i + int(rng.integers(1, 8))] = text
    return bytes(b)


INPUT_FILES = ("box.ply", "ico.obj", "cyl.glb", "sky.hdr", "sky.exr", "tex.png")


# ------------------------------------------------------------------------------------------------ the worker
def _run_one(folder: str, integrator: str, threads: int = 1):
    """Reads and renders the mutant in `folder`; returns (outcome, detail). The folders "::abort::",
    "::hang::" and "::raise::" plant a crash, a hang and an unexpected exception (tests/test_fuzz.py)."""
    from rtsss import Scene, render

    if folder == "::abort::":
        os.abort()
    if folder == "::hang::":
        time.sleep(3600)
    try:
        if folder == "::raise::":
            raise RuntimeError("planted")
        glb = Path(folder) / "scene.glb"
        scene = Scene.from_file(glb if glb.exists() else Path(folder) / "scene.json")
        r = render(scene, integrator=integrator, spp=1, threads=threads,
                   **({"max_depth": 2} if integrator != "rtsss" else {}))
    except Exception as e:  # noqa: BLE001 - classified below
        name, msg = type(e).__name__, str(e)
        if any(c == name or c in [t.__name__ for t in type(e).__mro__] for c in CLEAN):
            one_line = "\n" not in msg and len(msg) <= 1100 and msg.strip() != ""
            return ("error", msg[:200]) if one_line else ("traceback", f"{name}: unclear message {msg[:200]!r}")
        import traceback
        return "traceback", f"{name}: {msg[:300]}\n" + "".join(traceback.format_exc(limit=6))[-1500:]
    bad = [k for k, v in r.aovs.items() if not np.all(np.isfinite(v))]
    return ("nonfinite", f"layers {bad}") if bad else ("ok", "")


def _worker(jobs, results):
    import warnings
    warnings.simplefilter("ignore")
    while True:
        job = jobs.get()
        if job is None:
            return
        key, folder, integrator = job
        results.put((key, "started", ""))
        results.put((key, *_run_one(folder, integrator)))


class Pool:
    """Workers fed one mutant at a time; a dead or hung worker is recorded and replaced."""

    def __init__(self, workers: int, timeout: float):
        self.ctx = mp.get_context("spawn")
        self.timeout, self.workers = timeout, [self._start() for _ in range(workers)]

    def _start(self):
        jobs, results = self.ctx.Queue(), self.ctx.Queue()
        p = self.ctx.Process(target=_worker, args=(jobs, results), daemon=True)
        p.start()
        return {"p": p, "jobs": jobs, "results": results, "job": None, "t": 0.0}

    def run(self, jobs):
        """jobs: iterable of (key, folder, integrator); yields (key, outcome, detail)."""
        jobs = iter(jobs)
        pending = True
        while pending or any(w["job"] for w in self.workers):
            for i, w in enumerate(self.workers):
                if w["job"] is None and pending:
                    job = next(jobs, None)
                    if job is None:
                        pending = False
                        continue
                    w["job"], w["t"] = job, time.monotonic()
                    w["jobs"].put(job)
                if w["job"] is None:
                    continue
                try:
                    key, outcome, detail = w["results"].get(timeout=0.01)
                    if outcome == "started":
                        w["t"] = time.monotonic()
                        continue
                    w["job"] = None
                    yield key, outcome, detail
                except queue.Empty:
                    dead = not w["p"].is_alive()
                    if dead or time.monotonic() - w["t"] > self.timeout:
                        key = w["job"][0]
                        code = w["p"].exitcode
                        w["p"].kill()
                        self.workers[i] = self._start()
                        yield key, "crash" if dead else "hang", f"exit code {code}" if dead else ""

    def close(self):
        for w in self.workers:
            w["jobs"].put(None)
        for w in self.workers:
            w["p"].join(timeout=5)
            if w["p"].is_alive():
                w["p"].kill()


# ------------------------------------------------------------------------------------------------ the campaign
def make_mutants(work: Path, base_files: Path, n_scenes: int, n_files: int, rng):
    """Writes the mutants into work/<k>/ (scene.json and the input files, one of them mutated for file
    mutants); yields (key, folder, integrator, what)."""
    from rtsss.scene import pack_glb
    base = base_scene()
    gltf, binary = media_gltf(base_files)
    integrators = ("rtsss", "randomwalk", "path")
    for k in range(n_scenes + n_files):
        folder = work / str(k)
        folder.mkdir()
        for f in INPUT_FILES:
            os.link(base_files / f, folder / f) if hasattr(os, "link") else shutil.copy(base_files / f, folder / f)
        if k < n_scenes:
            d = mutate_scene(base, rng, int(rng.integers(1, 5)))
            what = "scene"
        else:
            d = base
            f = INPUT_FILES[int(rng.integers(len(INPUT_FILES)))]
            data = (base_files / f).read_bytes()
            (folder / f).unlink()
            (folder / f).write_bytes(mutate_bytes(data, rng))
            what = f
        if k < n_scenes and k % 8 == 7:   # a glTF scene: its JSON chunk mutated (the media extensions above)
            (folder / "scene.glb").write_bytes(pack_glb(mutate_scene(gltf, rng, int(rng.integers(1, 4))), binary))
        text = json.dumps(d, allow_nan=True)
        if k < n_scenes and rng.random() < 0.05:  # a duplicated key at the text level
            text = text.replace('"film": {', '"film": {"spp": 2, ', 1).replace('"spp": 2, "width"', '"spp": 2, "spp": 3, "width"', 1)
        (folder / "scene.json").write_text(text)
        yield str(k), str(folder), integrators[int(rng.integers(3))], what


def minimise(folder: Path, integrator: str, outcome: str, budget: int = 60) -> dict:
    """Greedy: remove keys and list items from the mutant scene while the outcome stays; returns the scene."""
    d = json.loads((folder / "scene.json").read_text())
    trial = folder.parent / (folder.name + "-min")
    shutil.copytree(folder, trial, dirs_exist_ok=True)
    pool = Pool(1, timeout=60)
    try:
        changed, tries = True, 0
        while changed and tries < budget:
            changed = False
            for path, _ in list(_paths(d)):
                if not path or tries >= budget:
                    continue
                cand = copy.deepcopy(d)
                try:
                    parent = _get(cand, path[:-1])
                    del parent[path[-1]]
                except (KeyError, IndexError, TypeError):
                    continue
                (trial / "scene.json").write_text(json.dumps(cand, allow_nan=True))
                tries += 1
                (_, got, _), = list(pool.run([("m", str(trial), integrator)]))
                if got == outcome:
                    d, changed = cand, True
                    break
    finally:
        pool.close()
        shutil.rmtree(trial, ignore_errors=True)
    return d


def campaign(n_scenes: int, n_files: int, seed: int, workers: int = 2, timeout: float = 60.0, out: Path | None = None,
             minimise_findings: bool = True, log=print) -> dict:
    rng = np.random.default_rng(seed)
    counts = {k: 0 for k in ("ok", "error") + FINDINGS}
    findings = []
    with tempfile.TemporaryDirectory(prefix="rtsss-fuzz-") as tmp:
        tmp = Path(tmp)
        (tmp / "base").mkdir()
        write_inputs(tmp / "base", np.random.default_rng(seed + 1))
        (tmp / "work").mkdir()
        meta = {}

        def jobs():
            for key, folder, integ, what in make_mutants(tmp / "work", tmp / "base", n_scenes, n_files, rng):
                meta[key] = (folder, integ, what)
                yield key, folder, integ

        pool = Pool(workers, timeout)
        t0 = time.monotonic()
        try:
            for key, outcome, detail in pool.run(jobs()):
                counts[outcome] += 1
                folder, integ, what = meta[key]
                if outcome in FINDINGS:
                    findings.append((key, outcome, detail, integ, what))
                    log(f"finding {outcome} in mutant {key} ({what}, {integ}): {detail.splitlines()[0] if detail else ''}")
                    if out is not None:
                        dest = out / f"{outcome}-{key}"
                        shutil.copytree(folder, dest, dirs_exist_ok=True)
                        (dest / "outcome.txt").write_text(f"{outcome} ({integ}, mutated {what})\n{detail}\n")
                        if minimise_findings and what == "scene":
                            (dest / "minimal.json").write_text(json.dumps(
                                minimise(Path(folder), integ, outcome), indent=1, allow_nan=True))
                else:
                    shutil.rmtree(folder, ignore_errors=True)
        finally:
            pool.close()
        counts["seconds"] = round(time.monotonic() - t0, 1)
    counts["findings"] = findings
    return counts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=300, help="scene-JSON mutants")
    ap.add_argument("--files", type=int, default=100, help="mesh and image byte mutants")
    ap.add_argument("--seed", type=int, default=int.from_bytes(os.urandom(4), "little"))
    ap.add_argument("--workers", type=int, default=max(1, (os.cpu_count() or 2)))
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds per mutant before it counts as a hang")
    ap.add_argument("--out", type=Path, default=Path("out/fuzz"), help="where findings are saved")
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    c = campaign(a.scenes, a.files, a.seed, a.workers, a.timeout, a.out)
    summary = {k: v for k, v in c.items() if k != "findings"}
    print(json.dumps({"seed": a.seed, "scenes": a.scenes, "files": a.files, **summary}))
    return 1 if c["findings"] else 0


if __name__ == "__main__":
    sys.exit(main())
