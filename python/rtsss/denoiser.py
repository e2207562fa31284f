"""Denoising with Intel Open Image Denoise (OIDN), through ``pyoidn``.

``rtsss.render(scene, denoise=True)`` and ``rtsss render --denoise`` call
:func:`denoise` on the render's colour with its ``albedo`` and ``normal``
AOVs (the first surface's base colour and shading normal, averaged over the
pixel's samples), and keep the result as the extra layer ``denoised``: the
raw ``color`` stays as rendered. OIDN's "RT" filter runs in HDR mode with
``cleanAux`` off: the auxiliary images are averages over the pixel's
jittered samples, exact inside a surface but mixing two at its edges, so
OIDN is told they may carry noise.

On the GPU (``device="cuda"``) the images go through OIDN's CUDA device
when this machine's OIDN build and driver support it; where they do not,
the CPU denoises and a warning says why.

pyoidn is an optional dependency (``pip install pyoidn``; ``./rtsss.sh setup``
installs it). Without it, asking to denoise is an error that says so.
"""

from __future__ import annotations

import atexit
import threading
import time
import warnings

import numpy as np

QUALITIES = ("high", "balanced", "fast")
MIN_SIDE = 8   # denoise: images narrower than this warn (OIDN's output measured 25-95% off below it)
DEVICES = ("cpu", "cuda")


def _pyoidn():
    try:
        import pyoidn
    except ImportError as e:
        raise ImportError(f"denoise: needs the pyoidn package (Intel Open Image Denoise), which is not installed "
                          f"({e}); install it with `pip install pyoidn`, or run ./rtsss.sh setup") from None
    return pyoidn


def available() -> tuple[bool, str]:
    """(True, OIDN's version) where pyoidn imports, else (False, why)."""
    try:
        pyoidn = _pyoidn()
    except ImportError as e:
        return False, str(e)
    return True, f"Open Image Denoise {pyoidn.version.oidn_version}"


def _image(name: str, image, shape=None) -> np.ndarray:
    """A finite (H, W, 3) float32 copy of image; NaN and infinity become 0 (OIDN would spread them)."""
    a = np.asarray(image, dtype=np.float32)
    if a.ndim != 3 or a.shape[2] != 3 or min(a.shape[:2]) == 0:
        raise ValueError(f"denoise: {name} has shape {a.shape}: expected (height, width, 3)")
    if shape is not None and a.shape != shape:
        raise ValueError(f"denoise: {name} has shape {a.shape}, and color {shape}: they must match")
    return np.ascontiguousarray(np.nan_to_num(a, nan=0.0, posinf=0.0, neginf=0.0))


class _NoCuda(Exception):
    """OIDN's CUDA device did not start here."""


class _CudaFilter:
    """OIDN's CUDA device, its RT filter and the filter's device buffers, kept for the next image of the same
    size, inputs and quality: a device and a committed filter cost more than denoising a 1080p frame (measured
    on an H200: 35-42 ms a call when each call made its own, bench/RESULTS.md), so a viewer denoising frame
    after frame pays them once. One at a time (the lock); released at exit, or when the key changes."""

    _lock = threading.Lock()
    _current: "_CudaFilter | None" = None

    def __init__(self, pyoidn, key):
        self.pyoidn, self.key = pyoidn, key
        self.device = pyoidn.Device(pyoidn.OIDN_DEVICE_TYPE_CUDA)
        self.filter, self.buffers = None, {}
        self.device.commit()
        if self.device.get_error():
            self.release()
            raise _NoCuda
        (h, w), names, quality = key
        from pyoidn.denoise import _QUALITIES
        nbytes = h * w * 3 * 4
        self.filter = pyoidn.Filter(self.device, pyoidn.OIDN_FILTER_TYPE_RT)
        for name in names + ("output",):
            self.buffers[name] = pyoidn.Buffer(self.device, nbytes)
            self.filter.set_image(name, self.buffers[name], pyoidn.OIDN_FORMAT_FLOAT3, w, h)
        self.filter.set_bool("hdr", True)
        self.filter.set_quality(_QUALITIES[quality])
        self.filter.commit()

    def run(self, images: dict) -> np.ndarray:
        nbytes = images["color"].nbytes
        for name, a in images.items():
            self.buffers[name].write(0, nbytes, a)
        self.filter.execute()
        out = np.empty_like(images["color"])
        self.buffers["output"].read(0, nbytes, out)
        self.device.wait()
        error = self.device.get_error()
        if error:
            raise OSError(f"denoise: Open Image Denoise (CUDA) failed: {error}")   # a device error: one line
        return out

    def release(self):
        if self.filter is not None:
            self.filter.release()
        for buf in self.buffers.values():
            buf.release()
        self.device.release()
        self.filter, self.buffers = None, {}

    @classmethod
    def denoise(cls, pyoidn, images: dict, quality: str) -> np.ndarray:
        key = (images["color"].shape[:2], tuple(images), quality)
        with cls._lock:
            if cls._current is not None and cls._current.key != key:
                cls._current.release()
                cls._current = None
            if cls._current is None:
                cls._current = cls(pyoidn, key)
            try:
                return cls._current.run(images)
            except BaseException:   # a failed device is not kept
                cls._current.release()
                cls._current = None
                raise

    @classmethod
    def release_all(cls):
        with cls._lock:
            if cls._current is not None:
                cls._current.release()
                cls._current = None


atexit.register(_CudaFilter.release_all)


def _denoise_cuda(pyoidn, images: dict, quality: str) -> np.ndarray | None:
    """OIDN's CUDA device on the host arrays (copied to the kept filter's device buffers and back), or None
    where this OIDN build or machine has no CUDA device."""
    if not pyoidn.Device.is_cuda_available(0):
        return None
    try:
        return _CudaFilter.denoise(pyoidn, images, quality)
    except _NoCuda:
        return None


def denoise(color, albedo=None, normal=None, *, device: str = "cpu", quality: str = "high",
            info: dict | None = None) -> np.ndarray:
    """The denoised colour of an (H, W, 3) linear HDR image, with its optional albedo and normal AOVs (same
    shape; albedo in [0, 1], normals in [-1, 1], world space). ``device``: ``"cpu"`` or ``"cuda"`` (falls back
    to the CPU, with a warning, where OIDN has no CUDA device here). ``quality``: ``"high"`` (default),
    ``"balanced"`` or ``"fast"``. ``info``, when given, receives what ran: the device used, OIDN's version and
    the seconds taken."""
    if device not in DEVICES:
        raise ValueError(f"denoise: device = {device!r} is not one of {', '.join(map(repr, DEVICES))}")
    if quality not in QUALITIES:
        raise ValueError(f"denoise: quality = {quality!r} is not one of {', '.join(map(repr, QUALITIES))}")
    if normal is not None and albedo is None:
        raise ValueError("denoise: a normal image needs an albedo image too (Open Image Denoise takes the normal "
                         "only with the albedo)")
    pyoidn = _pyoidn()
    images = {"color": np.maximum(_image("color", color), 0.0)}
    if albedo is not None:
        images["albedo"] = np.clip(_image("albedo", albedo, images["color"].shape), 0.0, 1.0)
    if normal is not None:
        images["normal"] = np.clip(_image("normal", normal, images["color"].shape), -1.0, 1.0)
    h, w = images["color"].shape[:2]
    if min(h, w) < MIN_SIDE:   # (found in review: a constant 1 came back 0.19 at 1x1, 0.6-0.7 at 2x2 to 4x4)
        warnings.warn(f"denoise: a {w}x{h} image is too small for Open Image Denoise, whose filters need "
                      f"context: under {MIN_SIDE} pixels a side a constant image came back 25-95% off (measured); "
                      f"the result is unreliable", RuntimeWarning, stacklevel=2)
    t0 = time.perf_counter()
    out, used = None, "cpu"
    if device == "cuda":
        out = _denoise_cuda(pyoidn, images, quality)
        if out is None:
            warnings.warn("denoise: Open Image Denoise has no CUDA device on this machine; denoising on the CPU",
                          RuntimeWarning, stacklevel=2)
        else:
            used = "cuda"
    if out is None:
        out = pyoidn.denoise(images["color"], images.get("albedo"), images.get("normal"), hdr=True,
                             quality=quality)
    if info is not None:
        info.update({"device": used, "oidn": pyoidn.version.oidn_version, "quality": quality,
                     "seconds": time.perf_counter() - t0, "inputs": "+".join(images)})
    return out
