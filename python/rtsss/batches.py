"""Batches of one render, and their exact merge (docs/farm.md): ``rtsss render --batch K/N`` and
``rtsss merge``.

A render of S samples per pixel is S passes, pass p drawing from its own random stream (seed, pixel, p)
(path.h). Batch K of N renders the passes [floor(K S / N), floor((K + 1) S / N)) (the core option
``first_pass``), so the N batches are disjoint pieces of the same S passes, wherever they run. A batch file
is an EXR with every layer (the means over its passes) and a header saying which batch it is, how many
passes it holds, and the fingerprints of its scene and options. The merge is the pass-weighted mean of the
batches, layer by layer, in float64 and in batch order: the same batch files always merge to the same image,
to the bit, and N batches merge to the S-pass render up to float rounding (~1e-7 relative). With adaptive
sampling each batch adapts on its own: the weights are then its per-pixel ``sample_count``.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import warnings

import numpy as np

# Options that change how a render runs but not what it estimates: they may differ between batches.
RUN_ONLY = ("threads", "device", "tracer", "bvh_builder", "count_queries", "first_pass", "spp")
NOT_MERGED = ("denoised",)   # a denoised layer is not a mean of samples: the merge drops it (merge --denoise)


def parse_batch(text: str) -> tuple[int, int]:
    """"K/N" -> (K, N): batch K (from 0) of N."""
    m = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", str(text))
    if not m:
        raise ValueError(f"--batch {text!r}: expected K/N, batch K (0 to N - 1) of N, e.g. 0/4")
    k, n = int(m.group(1)), int(m.group(2))
    if n < 1 or k >= n:
        raise ValueError(f"--batch {text!r}: K must be in 0 .. N - 1 and N at least 1")
    return k, n


def batch_range(k: int, n: int, spp: int) -> tuple[int, int]:
    """(first pass, passes) of batch k of n of a render of spp passes; every batch holds at least one."""
    if n > spp:
        raise ValueError(f"--batch {k}/{n}: {n} batches of a {spp}-spp render leave some empty; give at most "
                         f"{spp} batches, or more spp")
    first, last = (k * spp) // n, ((k + 1) * spp) // n
    return first, last - first


def _feed(h, value):
    if isinstance(value, dict):
        h.update(b"{")
        for key in sorted(value):
            h.update(repr(key).encode())
            _feed(h, value[key])
        h.update(b"}")
    elif isinstance(value, (list, tuple)):
        h.update(b"[")
        for v in value:
            _feed(h, v)
        h.update(b"]")
    elif isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    else:
        h.update(repr(value).encode())


def fingerprint(value) -> str:
    """A SHA-256 of a scene's core dict or an options dict (arrays by their bytes, dicts by sorted keys)."""
    h = hashlib.sha256()
    _feed(h, value)
    return h.hexdigest()[:32]


def options_fingerprint(options: dict, total_spp: int, n: int) -> str:
    return fingerprint({**{k: v for k, v in options.items() if k not in RUN_ONLY}, "total_spp": total_spp,
                        "batches": n})


def batch_metadata(result, k: int, n: int, total_spp: int, scene_core: dict) -> dict:
    """The header of batch k's file: the render's metadata and what the merge checks."""
    meta = result.metadata()
    meta.update({"rtsss:batch": f"{k}/{n}", "rtsss:first_pass": int(result.options.get("first_pass", 0)),
                 "rtsss:total_spp": int(total_spp), "rtsss:scene_hash": fingerprint(scene_core),
                 "rtsss:options_hash": options_fingerprint(result.options, total_spp, n)})
    return meta


def _check_same(batches, key, what, describe=None):
    values = {b[1].get(key) for b in batches}
    if len(values) > 1:
        shown = (describe(batches) if describe else "") or "; ".join(f"{b[0]}: {b[1].get(key)}" for b in batches)
        raise ValueError(f"merge: the batches are of different {what} ({shown})")


def _settings(meta: dict) -> dict:
    """What a batch header says its image depends on, besides the scene: seed, integrator, total spp and the
    options (those of RUN_ONLY left out)."""
    try:
        options = json.loads(meta.get("rtsss:options", "{}"))
    except ValueError:
        options = {}
    options = {k: v for k, v in (options if isinstance(options, dict) else {}).items() if k not in RUN_ONLY}
    return {"seed": meta.get("rtsss:seed"), "integrator": meta.get("rtsss:integrator"),
            "spp": meta.get("rtsss:total_spp"), **options}


def _differences(batches) -> str:
    """The settings in which the batches differ from the first, each named with its values:
    ``seed: b0.exr 0, s1.exr 1``."""
    first = _settings(batches[0][1])
    out = []
    for b in batches[1:]:
        mine = _settings(b[1])
        for key in sorted(set(first) | set(mine)):
            if first.get(key) != mine.get(key):
                out.append(f"{key}: {batches[0][0]} {first.get(key)!r}, {b[0]} {mine.get(key)!r}")
    return "; ".join(dict.fromkeys(out))


def merge(paths) -> tuple[dict, dict]:
    """(layers, header) of the merge of batch files `paths` (module docstring). Refuses, naming the files:
    files that are not batches, batches of different scenes, options, batch counts or image sizes, and the
    same batch twice. Missing batches are merged without, with a warning naming them."""
    from . import imageio
    if not paths:
        raise ValueError("merge: no batch files given")
    batches = []
    for p in paths:
        meta = imageio.read_exr_metadata(p)
        if "rtsss:batch" not in meta:
            raise ValueError(f"merge: {p} is not a batch file (no rtsss:batch in its header; render it with "
                             f"--batch K/N)")
        try:
            k, n = parse_batch(meta["rtsss:batch"])
        except ValueError:
            raise ValueError(f"merge: {p}: its header's rtsss:batch = {meta['rtsss:batch']!r} is not K/N with K "
                             f"in 0 .. N - 1") from None
        spp = meta.get("rtsss:spp")
        if isinstance(spp, bool) or not isinstance(spp, int) or spp < 1:
            raise ValueError(f"merge: {p}: its header's rtsss:spp = {spp!r} is not a pass count >= 1")
        batches.append((str(p), meta, k, n))
    counts = {b[3] for b in batches}
    if len(counts) > 1:
        raise ValueError("merge: the batches split the render differently: " +
                         "; ".join(f"{b[0]}: {b[2]}/{b[3]}" for b in batches))
    _check_same(batches, "software", "rtsss versions (the image of one version is not another's)")
    _check_same(batches, "rtsss:scene_hash", "scenes (scene fingerprints)")
    _check_same(batches, "rtsss:options_hash", "options, spp or seed", _differences)
    seen = {}
    for b in batches:
        if b[2] in seen:
            raise ValueError(f"merge: batch {b[2]}/{b[3]} given twice ({seen[b[2]]} and {b[0]}): each batch "
                             f"counts once")
        seen[b[2]] = b[0]
    batches.sort(key=lambda b: b[2])
    n = batches[0][3]
    missing = sorted(set(range(n)) - set(seen))
    short = [f"{b[0]} ({b[2]}/{n}: {b[1]['rtsss:spp']} of {batch_range(b[2], n, b[1]['rtsss:total_spp'])[1]} "
             f"passes)" for b in batches if int(b[1].get("rtsss:stopped", 0)) and
             isinstance(b[1].get("rtsss:total_spp"), int)]
    if short:   # a batch stopped early (Ctrl-C, --time-limit): merged with the passes it holds
        warnings.warn(f"merge: batch(es) stopped before their passes were done: {', '.join(short)}", RuntimeWarning,
                      stacklevel=2)
    if missing:
        warnings.warn(f"merge: {len(batches)} of {n} batches; missing {', '.join(f'{k}/{n}' for k in missing)}",
                      RuntimeWarning, stacklevel=2)
    return _average(batches, imageio), _merged_header(batches, n, missing)


def _average(batches, imageio) -> dict:
    return merge_layers((path, imageio.read_exr(path), float(meta.get("rtsss:spp", 0)))
                        for path, meta, k, n in batches)


def merge_layers(items) -> dict:
    """The pass-weighted mean of batches given as (name, layers, passes), in the order given (the batch order):
    every layer in float64, weighted by the passes or by the per-pixel ``sample_count`` layer."""
    sums = LayerSums()
    for path, layers, spp in items:
        sums.add(path, layers, spp)
    return sums.mean()


class LayerSums:
    """merge_layers's float64 sums, batch by batch (add, in batch order), so that a caller that receives the
    batches one at a time (the farm) holds one image of sums, not every batch."""

    def __init__(self):
        self.sums, self.weights, self.shape, self.names = {}, None, None, None

    def add(self, path, layers: dict, spp):
        size = next(iter(layers.values())).shape[:2]
        if self.shape is not None and size != self.shape:
            raise ValueError(f"merge: {path} is {size[1]}x{size[0]}, the others {self.shape[1]}x{self.shape[0]}")
        self.shape = size
        w = layers["sample_count"].astype(np.float64) if "sample_count" in layers else np.full(size + (1,), spp)
        self.weights = w if self.weights is None else self.weights + w
        for name, a in layers.items():
            if name in NOT_MERGED:
                continue
            part = a.astype(np.float64) if name == "sample_count" else a.astype(np.float64) * w
            if name in self.sums and self.sums[name].shape != part.shape:
                raise ValueError(f"merge: {path}: layer {name!r} has {a.shape[2]} channels, the others "
                                 f"{self.sums[name].shape[2]}")
            self.sums[name] = part if name not in self.sums else self.sums[name] + part
        names = {n for n in layers if n not in NOT_MERGED}
        if self.names is not None and names != self.names:
            raise ValueError(f"merge: {path} has the layers {', '.join(sorted(names))}, the others "
                             f"{', '.join(sorted(self.names))}")
        self.names = names

    def mean(self) -> dict:
        w = self.weights
        return {name: (total if name == "sample_count" else
                       np.divide(total, w, out=np.zeros_like(total), where=w > 0)).astype(np.float32)
                for name, total in self.sums.items()}


def _merged_header(batches, n: int, missing) -> dict:
    first = batches[0][1]
    spp = sum(int(b[1].get("rtsss:spp", 0)) for b in batches)
    meta = {k: v for k, v in first.items() if k.startswith("rtsss:") or k == "software"}
    for key in ("rtsss:batch", "rtsss:first_pass", "rtsss:seconds", "rtsss:denoiser", "rtsss:mean_spp",
                "rtsss:device"):
        meta.pop(key, None)
    try:
        options = {k: v for k, v in json.loads(first.get("rtsss:options", "{}")).items() if k not in RUN_ONLY}
        meta["rtsss:options"] = json.dumps(options, sort_keys=True)
    except (ValueError, AttributeError):
        pass
    meta.update({"rtsss:spp": spp, "rtsss:merged": json.dumps([f"{b[2]}/{n}" for b in batches]),
                 "rtsss:batches_missing": json.dumps([f"{k}/{n}" for k in missing]),
                 "rtsss:seconds_total": float(sum(float(b[1].get("rtsss:seconds", 0.0)) for b in batches)),
                 "rtsss:devices": ",".join(sorted({str(b[1].get("rtsss:device", "unknown")) for b in batches})),
                 "rtsss:stopped": int(any(int(b[1].get("rtsss:stopped", 0)) for b in batches) or bool(missing))})
    if not math.isfinite(meta["rtsss:seconds_total"]):
        meta["rtsss:seconds_total"] = 0.0
    return meta


def run_merge(args) -> int:
    """``rtsss merge BATCH... -o OUT.exr [--denoise] [--force]``."""
    from pathlib import Path

    from . import imageio
    out = Path(args.output)
    if out.suffix.lower() != ".exr":
        raise ValueError(f"-o {out}: the merge is an EXR (every layer)")
    for p in args.batches:
        if not Path(p).is_file():
            raise ValueError(f"{p}: no such batch file")
    if out.is_dir():
        raise ValueError(f"-o {out}: is a directory; name the output file")
    if out.exists() and not args.force:
        raise ValueError(f"{out}: exists (--force overwrites it)")
    if any(Path(p).resolve() == out.resolve() for p in args.batches):
        raise ValueError(f"{out}: is one of the batches; write the merge elsewhere")
    from ._outputs import check_outputs
    check_outputs([out], args.batches)   # its folder made and writable before the batches are read
    layers, meta = merge(args.batches)
    if args.denoise:
        from .denoiser import denoise
        info = {}
        layers["denoised"] = denoise(layers["color"], layers.get("albedo"), layers.get("normal"), info=info)
        meta["rtsss:denoiser"] = f"Open Image Denoise {info['oidn']} (pyoidn), {info['device']}, {info['inputs']}"
    imageio.write_exr(out, layers, metadata=meta)
    print(f"wrote {out}: {len(json.loads(meta['rtsss:merged']))} batches, {meta['rtsss:spp']} spp")
    return 0
