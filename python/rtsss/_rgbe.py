"""Reading Radiance RGBE (.hdr) images: ``read_hdr`` (re-exported by ``rtsss.imageio``)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np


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
    from .imageio import _check_readable
    _check_readable(path)
    data = Path(path).read_bytes()
    height, width, pos = _parse_hdr_header(path, data)
    rgbe = _decode_rgbe_bytes(path, data, pos, height, width).transpose(0, 2, 1)
    e = rgbe[:, :, 3:4].astype(np.int32)
    scale = np.where(e == 0, 0.0, np.ldexp(1.0 / 256.0, e - 128))
    return ((rgbe[:, :, :3] + 0.5) * scale).astype(np.float32)
