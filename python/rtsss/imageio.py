"""``rtsss.imageio``: the image files rtsss reads and writes.

Writing
    ``write_exr`` stores a render's AOVs in one multi-layer OpenEXR file
    (float32, ZIP); ``write_png`` stores a tone-mapped 8-bit sRGB preview.
    Both writes are atomic: the image goes to a temporary file in the target's
    folder, is flushed to disk and then renamed over the target, so a reader
    never sees a half-written file and an error leaves the folder as it was.

Reading
    ``read_exr`` is the inverse of ``write_exr``; ``read_hdr`` reads Radiance
    RGBE (.hdr) files; ``read_image`` reads any of .exr, .hdr, .png and .jpg
    as linear float32 RGB (e.g. for environment maps and textures).

Every reader raises ``ValueError`` naming the path for a missing,
unsupported or corrupt file.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import re
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["check_writers", "write_exr", "read_exr", "read_exr_metadata", "write_hdr", "write_png_srgb8", "write_png", "to_srgb8", "tone_map", "linear_to_srgb", "srgb_to_linear", "read_hdr",
           "read_image", "TONEMAPS", "IMAGE_EXTENSIONS"]

TONEMAPS = ("aces", "clamp")
# Exposure in stops: 2^100 ~ 1e30 already maps every pixel brighter than 1e-30 to white (2^1100 overflowed).
MAX_EXPOSURE = 100
IMAGE_EXTENSIONS = (".exr", ".hdr", ".png", ".jpg", ".jpeg")

# EXR channel suffixes by channel count. "color" is the default layer (bare R, G, B);
# every other AOV is the layer "<name>.<suffix>".
_EXR_SUFFIXES = {1: ("Y",), 3: ("R", "G", "B"), 4: ("R", "G", "B", "A")}
_DEFAULT_LAYER = "color"



def _read_umask() -> int:
    """The process umask: from /proc on Linux (no side effect), else by setting and restoring it."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# Temporary files are created 0600; the finished file gets the permissions a
# plain open() would have given it.
_UMASK = _read_umask()


# --------------------------------------------------------------------------------------------------------------------
# Optional dependencies (imported when first needed)


def _require(module, package, purpose):
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"{purpose} needs the {package} package (pip install {package})") from None


def _openexr():
    return _require("OpenEXR", "OpenEXR", "reading and writing .exr files")


def _pil_image():
    return _require("PIL.Image", "Pillow", "reading and writing .png and .jpg files")


def check_writers() -> None:
    """Raises ImportError (with the package to install) unless ``write_exr``
    and ``write_png`` can work: call it before a long render."""
    _openexr()
    _pil_image()


# --------------------------------------------------------------------------------------------------------------------
# Atomic writes


# A temporary file of a write in progress: ".<name>.<writer's PID>@<its host>.<random>.tmp", beside its target
# (the host: a folder shared between machines, as batch and checkpoint folders on NFS are, holds other machines'
# writes in progress, whose PIDs mean nothing here). A name without a host is an older rtsss's, of this machine.
_TMP_NAME = re.compile(r"^\..+\.(?P<pid>[0-9]+)(@(?P<host>[A-Za-z0-9-]+))?\.[A-Za-z0-9_]{8}\.tmp$")


def _host() -> str:
    """This machine's name as a temporary's name carries it (letters, digits and '-', at most 40)."""
    import socket
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname())[:40] or "host"


def _alive(pid: int) -> bool:
    """Whether process `pid` exists (on this machine)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True   # it exists, under another user (or we cannot tell: keep its file)
    return True


def remove_stale_temporaries(folder) -> list:
    """Removes the temporary files that writers of this machine left in `folder` when they died (SIGKILL, a
    power cut): those whose PID is not a running process here. Another machine's are left alone. Returns the
    paths removed. Called before every write."""
    removed, host = [], _host()
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = _TMP_NAME.match(name)
        if m and m.group("host") in (None, host) and not _alive(int(m.group("pid"))):
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(folder, name))
                removed.append(os.path.join(folder, name))
    return removed


@contextlib.contextmanager
def _atomic_target(path):
    """Yields a temporary path in ``path``'s folder, named with this process's PID; on success the file
    written there is fsynced and renamed over ``path``, on any error (KeyboardInterrupt and SystemExit
    included) it is removed. Temporaries of dead writers in that folder are removed first."""
    path = Path(path)
    remove_stale_temporaries(path.parent)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{os.getpid()}@{_host()}.", suffix=".tmp")
    os.close(fd)
    try:
        yield tmp
        _fsync_file(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


def _fsync_file(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder):
    """Makes the rename durable (POSIX only; a no-op where folders can't be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _check_writable_folder(path):
    folder = Path(path).parent
    if not folder.is_dir():
        raise ValueError(f"{path}: folder {str(folder)!r} does not exist")


# --------------------------------------------------------------------------------------------------------------------
# OpenEXR


def _as_float_image(name, value):
    """``value`` as a C-contiguous float32 (H, W, C) array with C in 1, 3, 4."""
    try:
        a = np.asarray(value, dtype=np.float32)
    except (TypeError, ValueError) as e:
        raise ValueError(f"AOV {name!r} is not a numeric array: {e}") from None
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in _EXR_SUFFIXES or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"AOV {name!r} has shape {a.shape}: expected (H, W) or (H, W, C) with C in 1, 3, 4")
    return np.ascontiguousarray(a)


# Channel names by the OpenEXR conventions that compositors and viewers read (OpenEXR's "Technical
# Introduction": Z is depth, Y a grey value; Nuke's depth layer is depth.Z, and renderers such as Cycles write
# normals as X/Y/Z): a layer whose name is here takes these suffixes.
_NAMED_SUFFIXES = {("depth", 1): ("Z",), ("normal", 3): ("X", "Y", "Z")}


def _exr_channel_names(name, channels):
    suffixes = _NAMED_SUFFIXES.get((name, channels), _EXR_SUFFIXES[channels])
    if name == _DEFAULT_LAYER and channels != 1:
        return list(suffixes)
    return [f"{name}.{s}" for s in suffixes]


def _exr_channels(aovs):
    """The EXR channel dict {channel name: (H, W) float32} for ``aovs``."""
    if not aovs:
        raise ValueError("no AOVs to write")
    channels, shape = {}, None
    for name, value in aovs.items():
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_]+(\.[A-Za-z0-9_]+)*", name):
            raise ValueError(f"AOV name {name!r}: expected letters, digits and '_' (dots separate sub-layers)")
        a = _as_float_image(name, value)
        if shape is None:
            shape = a.shape[:2]
        elif a.shape[:2] != shape:
            raise ValueError(f"AOV {name!r} is {a.shape[1]}x{a.shape[0]} but the others are {shape[1]}x{shape[0]}")
        for c, channel in enumerate(_exr_channel_names(name, a.shape[2])):
            channels[channel] = np.ascontiguousarray(a[:, :, c])
    return channels


def write_exr(path, aovs: dict, metadata: dict | None = None) -> None:
    """Writes ``aovs`` ({name: (H, W, C) array}) to ``path`` as one OpenEXR file.

    All channels are 32-bit float (radiance does not fit HALF), ZIP compressed,
    in one scanline part. ``aovs["color"]`` is the default layer (channels R,
    G, B), which every EXR viewer shows first; any other AOV ``name`` is the
    layer ``name.R``, ``name.G``, ``name.B`` (3 channels) or ``name.Y`` (1
    channel; 2-D arrays count as 1 channel), except ``depth.Z`` and
    ``normal.X/Y/Z``, as OpenEXR, Nuke and tev name them. The write is atomic.

    ``metadata`` ({name: value}) goes into the header as attributes: strings,
    integers and floats as they are, anything else as JSON text
    (``RenderResult.metadata()`` gives a render's: ``rtsss:spp``, ``:integrator``,
    ``:seed``, ``:options``, ``:device``, ``:seconds``, ``software``). ``read_exr_metadata``
    reads them back.
    """
    OpenEXR = _openexr()
    channels = _exr_channels(aovs)
    _check_writable_folder(path)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    for key, value in (metadata or {}).items():
        if not isinstance(key, str) or not key or key in EXR_STANDARD_ATTRIBUTES:
            raise ValueError(f"metadata key {key!r}: expected a non-empty string other than OpenEXR's own "
                             f"attributes ({', '.join(EXR_STANDARD_ATTRIBUTES)})")
        if isinstance(value, (np.integer, np.floating)) and not isinstance(value, np.bool_):
            value = value.item()   # numpy scalars as the Python numbers they are (they came back as JSON text)
        header[key] = value if isinstance(value, (str, float)) or (isinstance(value, int) and not isinstance(
            value, bool) and abs(value) < 2**31) else json.dumps(value, default=str)
    with _atomic_target(path) as tmp:
        with OpenEXR.File(header, channels) as f:
            f.write(tmp)


def _group_exr_channels(channels):
    """{channel name: (H, W) array} -> {AOV name: {suffix: (H, W) array}}."""
    layers = {}
    for channel, pixels in channels.items():
        layer, _, suffix = channel.rpartition(".")
        if not layer:
            layer, suffix = (_DEFAULT_LAYER, channel) if channel in ("R", "G", "B", "A") else (channel, "")
        layers.setdefault(layer, {})[suffix] = pixels
    return layers


def _stack_layer(path, layer, parts):
    for suffixes in (*_EXR_SUFFIXES.values(), ("X", "Y", "Z")):
        if set(parts) == set(suffixes):
            return np.stack([parts[s] for s in suffixes], axis=-1).astype(np.float32, copy=False)
    if len(parts) == 1:  # one channel of any name: "depth", "depth.Z", "Y"
        return next(iter(parts.values())).astype(np.float32, copy=False)[:, :, None]
    raise ValueError(f"{path}: layer {layer!r} has channels {sorted(parts)}, expected one of "
                     + ", ".join("/".join(s) for s in _EXR_SUFFIXES.values()))


def _flush_c_stdio():
    try:
        import ctypes
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


class _Printed:
    text = ""


@contextlib.contextmanager
def _captured_stdout():
    """Captures what C or C++ code prints to file descriptors 1 and 2 while the block runs (OpenEXR prints
    "Warning: ..." to stdout and "(EXR_ERR_...)" lines to stderr for corrupt files): stdout is the user's,
    and a message belongs in the one error raised. Yields an object whose ``text`` holds it afterwards."""
    import io
    import sys
    printed = _Printed()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = [os.dup(1), os.dup(2)]
    except (OSError, ValueError, AttributeError):   # no fds 1 and 2 (an embedding host): nothing to capture
        yield printed
        return
    python_side = io.StringIO()   # the binding may print through Python's sys.stdout (pybind11's py::print)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            with contextlib.redirect_stdout(python_side), contextlib.redirect_stderr(python_side):
                yield printed
        finally:
            _flush_c_stdio()   # C/C++ buffers (std::cout syncs with C stdio) go to the capture, not later to the user
            for fd, old in ((1, saved[0]), (2, saved[1])):
                os.dup2(old, fd)
                os.close(old)
            sink.seek(0)
            printed.text = python_side.getvalue()[:4096] + sink.read(4096).decode("utf-8", errors="replace")


# The attributes OpenEXR itself defines (the file's layout): not metadata, and not to be overwritten by it.
EXR_STANDARD_ATTRIBUTES = ("channels", "chunkCount", "compression", "dataWindow", "displayWindow", "lineOrder",
                           "maxSamplesPerPixel", "name", "pixelAspectRatio", "screenWindowCenter",
                           "screenWindowWidth", "tiles", "type", "version")


def read_exr_metadata(path) -> dict:
    """The header attributes of an OpenEXR file other than OpenEXR's own layout (EXR_STANDARD_ATTRIBUTES):
    what ``write_exr``'s ``metadata`` wrote (rtsss's ``rtsss:`` keys, ``software``, and any other), values as
    written (JSON text is not decoded)."""
    OpenEXR = _openexr()
    _check_readable(path)
    try:
        with _captured_stdout(), OpenEXR.File(str(path)) as f:
            header = dict(f.header())
    except Exception as e:  # noqa: BLE001 - a corrupt file
        raise ValueError(f"{path}: not a readable OpenEXR file ({e})") from None
    return {k: v for k, v in header.items() if k not in EXR_STANDARD_ATTRIBUTES}


def read_exr(path) -> dict:
    """Reads an OpenEXR file into {AOV name: float32 (H, W, C)}: the inverse of
    ``write_exr``. The default layer (bare R, G, B[, A]) is ``"color"``;
    one-channel layers come back as (H, W, 1). HALF and UINT channels are
    converted to float32. Only the first part of a multi-part file is read.
    """
    OpenEXR = _openexr()
    _check_readable(path)
    try:
        with _captured_stdout() as printed, OpenEXR.File(str(path), separate_channels=True) as f:
            channels = {name: ch.pixels for name, ch in f.channels().items()}
    except Exception as e:  # OpenEXR raises RuntimeError (and others) for corrupt files
        said = " ".join(printed.text.split())   # what the C++ library printed to stdout, in the message instead
        raise ValueError(f"{path}: not a readable OpenEXR file ({e}{'; ' + said[:300] if said else ''})") from None
    layers = _group_exr_channels(channels)
    return {layer: _stack_layer(path, layer, parts) for layer, parts in sorted(layers.items())}


# --------------------------------------------------------------------------------------------------------------------
# Tone mapping and PNG


def linear_to_srgb(x):
    """The exact sRGB OETF (IEC 61966-2-1): linear [0, 1] -> encoded [0, 1]."""
    x = np.asarray(x, dtype=np.float64)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(np.maximum(x, 0.0031308), 1 / 2.4) - 0.055)


def srgb_to_linear(v):
    """The exact inverse of ``linear_to_srgb``: encoded [0, 1] -> linear [0, 1]."""
    v = np.asarray(v, dtype=np.float64)
    return np.where(v <= 0.04045, v / 12.92, np.power((np.maximum(v, 0.04045) + 0.055) / 1.055, 2.4))


def _aces_narkowicz(x):
    """Narkowicz's fit of the ACES RRT+ODT ("ACES Filmic Tone Mapping Curve",
    blog post, January 2016), pre-exposed as published: 1 -> ~0.80, and
    x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) per channel."""
    return x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)


def tone_map(color, exposure: float = 0.0, tonemap: str = "aces"):
    """Linear radiance -> display-linear [0, 1], float64, per channel.

    The radiance is scaled by ``2**exposure`` (stops), then mapped by the
    operator ``tonemap``: "aces" (``_aces_narkowicz``) or "clamp" (identity).
    The result is clamped to [0, 1]; NaN and -inf map to 0, +inf to 1.
    """
    if tonemap not in TONEMAPS:
        raise ValueError(f"tonemap = {tonemap!r} is not one of {', '.join(map(repr, TONEMAPS))}")
    if not (np.isfinite(exposure) and abs(exposure) <= MAX_EXPOSURE):
        raise ValueError(f"exposure = {exposure!r} is out of range: expected a number of stops in "
                         f"[-{MAX_EXPOSURE}, {MAX_EXPOSURE}]")
    x = np.asarray(color, dtype=np.float64) * 2.0 ** float(exposure)
    x = np.nan_to_num(x, nan=0.0, posinf=1e30, neginf=0.0).clip(0.0, 1e30)
    if tonemap == "aces":
        x = _aces_narkowicz(x)
    return np.clip(x, 0.0, 1.0)


def _as_rgb(color):
    """``color`` as (H, W, 3): (H, W) and (H, W, 1) are grey."""
    try:
        a = np.asarray(color, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"color is not a numeric array: {e}") from None
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 3) or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"color has shape {a.shape}: expected (H, W, 3), (H, W, 1) or (H, W)")
    return np.broadcast_to(a, a.shape[:2] + (3,))


def to_srgb8(color, exposure: float = 0.0, tonemap: str = "aces"):
    """Linear radiance (H, W, 3) -> uint8 sRGB (H, W, 3): ``tone_map`` with
    operator ``tonemap``, then the exact sRGB OETF, rounded to nearest."""
    v = linear_to_srgb(tone_map(_as_rgb(color), exposure, tonemap))
    return np.rint(v * 255.0).astype(np.uint8)


def write_png(path, color, exposure: float = 0.0, tonemap: str = "aces") -> None:
    """Writes linear radiance ``color`` (H, W, 3) as an 8-bit sRGB PNG (see
    ``to_srgb8`` for the mapping; ``exposure`` in stops). The write is atomic."""
    write_png_srgb8(path, to_srgb8(color, exposure, tonemap))


def write_png_srgb8(path, rgb8) -> None:
    """Writes an already display-encoded uint8 (H, W, 3) image as a PNG (or, for a .jpg/.jpeg path, a
    JPEG of quality 95), atomically."""
    Image = _pil_image()
    a = np.asarray(rgb8)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"{path}: expected a uint8 image of shape (H, W, 3), got {a.dtype} {a.shape}")
    image = Image.fromarray(a)
    _check_writable_folder(path)
    jpeg = Path(path).suffix.lower() in (".jpg", ".jpeg")
    with _atomic_target(path) as tmp:
        if jpeg:
            image.save(tmp, format="JPEG", quality=95)
        else:
            image.save(tmp, format="PNG")


def write_hdr(path, color) -> None:
    """Writes linear radiance (H, W, 3) as a Radiance RGBE file (uncompressed scanlines, which every
    reader takes; ``read_hdr`` reads it back to within RGBE's 8-bit mantissa), atomically. Negative and
    non-finite values are written as 0."""
    a = np.nan_to_num(np.asarray(_as_rgb(color), dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0).clip(0, None)
    h, w, _ = a.shape
    m = a.max(axis=2)
    mant, e = np.frexp(m)                      # m = mant * 2^e, mant in [0.5, 1)
    ok = m > 1e-38
    scale = np.where(ok, mant * 256.0 / np.maximum(m, 1e-300), 0.0)
    rgbe = np.zeros((h, w, 4), np.uint8)
    rgbe[..., :3] = np.where(ok[..., None], np.floor(a * scale[..., None]), 0).clip(0, 255).astype(np.uint8)
    rgbe[..., 3] = np.where(ok, e + 128, 0).clip(0, 255).astype(np.uint8)
    _check_writable_folder(path)
    with _atomic_target(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {h} +X {w}\n".encode() + rgbe.tobytes())


# Radiance RGBE (.hdr) reading lives in rtsss._rgbe (read_hdr, re-exported here).
from ._rgbe import read_hdr  # noqa: E402


# --------------------------------------------------------------------------------------------------------------------
# Any image


def _check_readable(path):
    if not Path(path).is_file():
        raise ValueError(f"{path}: no such file")


def _read_ldr(path) -> np.ndarray:
    """An 8- or 16-bit sRGB-encoded image (PNG, JPEG) as linear float32 RGB."""
    Image = _pil_image()
    try:
        with Image.open(path) as im:
            im.load()
            if im.mode.startswith("I;16") or im.mode == "I":  # 16-bit grey
                v = np.asarray(im, dtype=np.float64) / 65535.0
                v = np.repeat(v[:, :, None], 3, axis=2)
            else:
                v = np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0
    except (OSError, ValueError, SyntaxError) as e:  # PIL.UnidentifiedImageError is an OSError
        raise ValueError(f"{path}: not a readable image ({e})") from None
    return srgb_to_linear(np.clip(v, 0.0, 1.0)).astype(np.float32)


def _read_exr_color(path) -> np.ndarray:
    layers = read_exr(path)
    color = layers.get(_DEFAULT_LAYER)
    if color is None or color.shape[2] < 3:
        raise ValueError(f"{path}: no R, G, B colour layer (layers: {', '.join(layers)})")
    return np.ascontiguousarray(color[:, :, :3])


_READERS = {".exr": _read_exr_color, ".hdr": read_hdr, ".pic": read_hdr, ".png": _read_ldr, ".jpg": _read_ldr,
            ".jpeg": _read_ldr}


def read_image(path) -> np.ndarray:
    """Reads an image as linear float32 RGB (H, W, 3), by file extension:
    .exr (the colour layer), .hdr (``read_hdr``), .png/.jpg (sRGB decoded
    with the exact curve; alpha is dropped). Raises ValueError naming the
    path for a missing file, an unknown extension or a corrupt file."""
    reader = _READERS.get(Path(path).suffix.lower())
    if reader is None:
        raise ValueError(f"{path}: unsupported image format {Path(path).suffix!r} "
                         f"(expected one of {', '.join(IMAGE_EXTENSIONS)})")
    _check_readable(path)
    return reader(path)
