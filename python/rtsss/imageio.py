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

__all__ = ["check_writers", "write_exr", "read_exr", "read_exr_metadata", "write_png", "to_srgb8", "tone_map", "linear_to_srgb", "srgb_to_linear", "read_hdr",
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


# A temporary file of a write in progress: ".<name>.<writer's PID>.<random>.tmp", beside its target.
_TMP_NAME = re.compile(r"^\..+\.(?P<pid>[0-9]+)\.[A-Za-z0-9_]{8}\.tmp$")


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
    """Removes the temporary files that writers left in `folder` when they died (SIGKILL, a power cut):
    those whose PID is not a running process. Returns the paths removed. Called before every write."""
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = _TMP_NAME.match(name)
        if m and not _alive(int(m.group("pid"))):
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
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp")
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


def _exr_channel_names(name, channels):
    suffixes = _EXR_SUFFIXES[channels]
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
    channel, e.g. depth; 2-D arrays count as 1 channel). The write is atomic.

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
        if not isinstance(key, str) or not key or key in header:
            raise ValueError(f"metadata key {key!r}: expected a non-empty string other than {', '.join(header)}")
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
    for suffixes in _EXR_SUFFIXES.values():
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


def read_exr_metadata(path) -> dict:
    """The header attributes of an OpenEXR file that ``write_exr``'s ``metadata`` wrote (names with a
    ``rtsss:`` prefix, and ``software``), values as written (JSON text is not decoded)."""
    OpenEXR = _openexr()
    _check_readable(path)
    try:
        with _captured_stdout(), OpenEXR.File(str(path)) as f:
            header = dict(f.header())
    except Exception as e:  # noqa: BLE001 - a corrupt file
        raise ValueError(f"{path}: not a readable OpenEXR file ({e})") from None
    return {k: v for k, v in header.items() if k.startswith("rtsss:") or k == "software"}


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
    """Writes an already display-encoded uint8 (H, W, 3) image as a PNG, atomically."""
    Image = _pil_image()
    a = np.asarray(rgb8)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"{path}: expected a uint8 image of shape (H, W, 3), got {a.dtype} {a.shape}")
    image = Image.fromarray(a)
    _check_writable_folder(path)
    with _atomic_target(path) as tmp:
        image.save(tmp, format="PNG")


# --------------------------------------------------------------------------------------------------------------------
# Radiance RGBE (.hdr)


def _parse_hdr_header(path, data):
    """Returns (height, width, offset of the first scanline byte)."""
    if not data.startswith(b"#?"):
        raise ValueError(f"{path}: not a Radiance .hdr file (no '#?' signature)")
    end = data.find(b"\n\n")
    if end < 0:
        raise ValueError(f"{path}: truncated .hdr header")
    for line in data[:end].split(b"\n")[1:]:
        key, _, value = line.partition(b"=")
        if key.strip() == b"FORMAT" and value.strip() != b"32-bit_rle_rgbe":
            raise ValueError(f"{path}: FORMAT={value.strip().decode(errors='replace')} is not supported "
                             "(only 32-bit_rle_rgbe)")
    eol = data.find(b"\n", end + 2)
    resolution = data[end + 2:eol if eol >= 0 else len(data)].decode("ascii", errors="replace").strip()
    m = re.fullmatch(r"-Y (\d+) \+X (\d+)", resolution)
    if eol < 0 or not m:
        raise ValueError(f"{path}: resolution line {resolution!r} is not supported: only '-Y <height> +X <width>' "
                         "(top-to-bottom, left-to-right scanlines)")
    height, width = int(m.group(1)), int(m.group(2))
    if height < 1 or width < 1:
        raise ValueError(f"{path}: empty image ({resolution!r})")
    # The fewest bytes a scanline can take (flat, or RLE of runs of 127), so that a
    # corrupt size fails here rather than allocating the claimed image.
    fewest = height * min(4 * width, 4 + 8 * -(-width // 127))
    if len(data) - (eol + 1) < fewest:
        raise ValueError(f"{path}: truncated .hdr pixel data ({width}x{height} needs at least {fewest} bytes)")
    return height, width, eol + 1


def _is_rle_scanline(data, pos, width):
    """New-style RLE scanlines start with 2, 2, width >> 8, width & 255."""
    return (8 <= width < 32768 and pos + 4 <= len(data) and data[pos] == 2 and data[pos + 1] == 2
            and (data[pos + 2] << 8 | data[pos + 3]) == width)


def _rle_segments(path, data, pos, width, segments):
    """Appends the runs of one RLE scanline (4 channel planes of ``width``
    bytes) to ``segments`` as (source offset, length, step) and returns the
    offset after the scanline. step 0 repeats one byte, step 1 copies bytes."""
    n = len(data)
    for _ in range(4):
        x = 0
        while x < width:
            if pos >= n:
                raise ValueError(f"{path}: truncated .hdr pixel data")
            count = data[pos]
            if count > 128:
                count -= 128
                segments.append((pos + 1, count, 0))
                pos += 2
            else:
                segments.append((pos + 1, count, 1))
                pos += 1 + count
            x += count
            if count == 0 or x > width:
                raise ValueError(f"{path}: corrupt RLE scanline in .hdr pixel data")
    return pos


def _gather(path, buf, segments):
    """The bytes of (offset, length, step) ``segments`` concatenated: output
    byte k of a segment is ``buf[offset + k * step]`` (step 0: a run, 1: the
    literal bytes of an RLE plane, 4: one channel of a flat scanline)."""
    src, length, step = (np.array(s, dtype=np.int64) for s in zip(*segments))
    starts = np.cumsum(length) - length
    k = np.arange(int(length.sum()), dtype=np.int64) - np.repeat(starts, length)
    index = np.repeat(src, length) + k * np.repeat(step, length)
    if index.max() >= buf.size:
        raise ValueError(f"{path}: truncated .hdr pixel data")
    return buf[index]


_HDR_BLOCK_ROWS = 64  # scanlines gathered at a time: bounds the index arrays' memory


def _decode_rgbe_bytes(path, data, pos, height, width):
    """The pixel bytes as uint8 (H, 4, W) planes (R, G, B, E per scanline).

    The only Python loop walks the RLE run headers; the bytes themselves are
    gathered by numpy indexing, a block of scanlines at a time.
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    out = np.empty((height, 4, width), dtype=np.uint8)
    for y0 in range(0, height, _HDR_BLOCK_ROWS):
        y1 = min(y0 + _HDR_BLOCK_ROWS, height)
        segments = []
        for _ in range(y0, y1):
            if _is_rle_scanline(data, pos, width):
                pos = _rle_segments(path, data, pos + 4, width, segments)
            else:  # flat RGBE quadruples
                segments.extend((pos + c, width, 4) for c in range(4))
                pos += 4 * width
        out[y0:y1] = _gather(path, buf, segments).reshape(y1 - y0, 4, width)
    return out


def read_hdr(path) -> np.ndarray:
    """Reads a Radiance RGBE (.hdr / .pic) file as float32 (H, W, 3).

    Written here (about 80 lines, numpy only) because no well-kept PyPI
    package reads .hdr without a native download (imageio needs the FreeImage
    binary). Supports FORMAT=32-bit_rle_rgbe with flat and new-style RLE
    scanlines in the standard orientation "-Y H +X W"; other orientations,
    XYZE files and old-style (1, 1, 1, n) run-length scanlines are rejected or,
    for the latter, read as flat pixels (as stb_image does). A pixel (r, g, b, e)
    decodes as (c + 0.5) / 256 * 2^(e - 128), and e = 0 as black, as in
    Radiance's colr_color. EXPOSURE= header lines are ignored, as in most
    renderers.
    """
    _check_readable(path)
    data = Path(path).read_bytes()
    height, width, pos = _parse_hdr_header(path, data)
    rgbe = _decode_rgbe_bytes(path, data, pos, height, width).transpose(0, 2, 1)
    e = rgbe[:, :, 3:4].astype(np.int32)
    scale = np.where(e == 0, 0.0, np.ldexp(1.0 / 256.0, e - 128))
    return ((rgbe[:, :, :3] + 0.5) * scale).astype(np.float32)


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
