"""rtsss.imageio: EXR round trips, tone mapping, atomic writes, the RGBE reader."""

import os
import sys
from pathlib import Path

import numpy as np
import pytest

# The shared test assets: ../shared/assets beside the checkout, or $RTSSS_ASSETS (bench/asset_scenes.py).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import asset_scenes  # noqa: E402

from rtsss import imageio  # noqa: E402

VENICE = asset_scenes.ASSETS / "venice_sunset_1k.hdr"


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def folder_listing(folder):
    return sorted(p.name for p in Path(folder).iterdir())


# --------------------------------------------------------------------------------------------------------------------
# EXR


def random_aovs(rng, h=7, w=11):
    color = (rng.standard_normal((h, w, 3)) * 1e3).astype(np.float32)
    color.flat[:4] = [np.nan, np.inf, -np.inf, 3.4e38]
    color.flat[4] = np.float32(1e-45)  # a subnormal
    return {
        "color": color,
        "albedo": rng.random((h, w, 3), dtype=np.float32),
        "normal": rng.uniform(-1, 1, (h, w, 3)).astype(np.float32),
        "depth": rng.uniform(0, 100, (h, w, 1)).astype(np.float32),
        "specular": rng.random((h, w, 3), dtype=np.float32),
    }


def test_exr_round_trip_is_bitwise(tmp_path, rng):
    aovs = random_aovs(rng)
    path = tmp_path / "out.exr"
    imageio.write_exr(path, aovs)
    back = imageio.read_exr(path)
    assert sorted(back) == sorted(aovs)
    for name, a in aovs.items():
        assert back[name].dtype == np.float32 and back[name].shape == a.shape, name
        np.testing.assert_array_equal(bits(back[name]), bits(a), err_msg=name)
    assert folder_listing(tmp_path) == ["out.exr"]


def test_exr_layout_float_zip(tmp_path, rng):
    """color is the default layer; other AOVs are name.R/G/B or name.Y, depth.Z and normal.X/Y/Z (OpenEXR's and
    Nuke's names); FLOAT, ZIP."""
    import OpenEXR

    path = tmp_path / "out.exr"
    imageio.write_exr(path, random_aovs(rng))
    with OpenEXR.File(str(path), separate_channels=True) as f:
        channels = f.channels()
        assert f.header()["compression"] == OpenEXR.ZIP_COMPRESSION
        assert set(channels) == ({"R", "G", "B", "depth.Z", "normal.X", "normal.Y", "normal.Z"}
                                 | {f"{n}.{c}" for n in ("albedo", "specular") for c in "RGB"})
        assert all(ch.pixels.dtype == np.float32 for ch in channels.values())


def test_exr_accepts_2d_and_other_dtypes(tmp_path):
    depth = np.arange(12, dtype=np.float64).reshape(3, 4)
    imageio.write_exr(tmp_path / "d.exr", {"depth": depth, "color": np.ones((3, 4, 3), np.float16)})
    back = imageio.read_exr(tmp_path / "d.exr")
    assert back["depth"].shape == (3, 4, 1)
    np.testing.assert_array_equal(back["depth"][:, :, 0], depth)
    np.testing.assert_array_equal(back["color"], 1.0)


@pytest.mark.parametrize("aovs, message", [
    ({}, "no AOVs"),
    ({"color": np.zeros((4, 4, 3)), "depth": np.zeros((4, 5, 1))}, "5x4"),
    ({"color": np.zeros((4, 4, 2))}, "shape"),
    ({"color": np.zeros(4)}, "shape"),
    ({"bad name": np.zeros((4, 4, 3))}, "AOV name"),
    ({"color": np.array([["a", "b"]], dtype=object)}, "not a numeric array"),
])
def test_exr_rejects_bad_aovs(tmp_path, aovs, message):
    with pytest.raises(ValueError, match=message):
        imageio.write_exr(tmp_path / "x.exr", aovs)
    assert folder_listing(tmp_path) == []


# --------------------------------------------------------------------------------------------------------------------
# Tone mapping and PNG


def srgb_reference(x):
    """The sRGB OETF, one scalar at a time (independent of the vectorised one)."""
    return 12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055


def test_srgb_curves_are_exact_inverses():
    x = np.concatenate([np.linspace(0, 0.01, 1001), np.linspace(0, 1, 1001)])
    np.testing.assert_allclose(imageio.srgb_to_linear(imageio.linear_to_srgb(x)), x, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(imageio.linear_to_srgb(x), [srgb_reference(v) for v in x], rtol=1e-13, atol=1e-15)
    # The two pieces meet (continuity at the breakpoint, to the standard's 4 digits).
    assert abs(12.92 * 0.0031308 - (1.055 * 0.0031308 ** (1 / 2.4) - 0.055)) < 1e-7


def test_tone_map_values():
    aces_1 = 1.0 * (2.51 + 0.03) / (2.43 + 0.59 + 0.14)  # 0.8038
    cases = {  # linear radiance -> expected uint8 for (clamp, aces)
        0.0: (0, 0),
        0.18: (round(255 * srgb_reference(0.18)), round(255 * srgb_reference(_aces(0.18)))),
        1.0: (255, round(255 * srgb_reference(aces_1))),
        5.0: (255, round(255 * srgb_reference(_aces(5.0)))),
        -1.0: (0, 0), np.nan: (0, 0), np.inf: (255, 255), -np.inf: (0, 0),
    }
    x = np.array(list(cases), dtype=np.float32).reshape(1, -1, 1).repeat(3, axis=2)
    for k, op in enumerate(("clamp", "aces")):
        got = imageio.to_srgb8(x, tonemap=op)[0, :, 0]
        assert got.tolist() == [v[k] for v in cases.values()], op
    assert imageio.to_srgb8(x, tonemap="clamp")[0, 1, 0] == 118  # 18% grey
    assert imageio.to_srgb8(np.full((1, 1, 3), 1.0), tonemap="aces")[0, 0, 0] == 232  # ACES(1) = 0.8038


def _aces(x):
    return x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)


def test_exposure_is_in_stops():
    x = np.full((2, 2, 3), 0.05)
    np.testing.assert_array_equal(imageio.to_srgb8(x, exposure=2.0), imageio.to_srgb8(4 * x))
    np.testing.assert_array_equal(imageio.to_srgb8(x, exposure=-1.0), imageio.to_srgb8(x / 2))


def test_tone_map_rejects_bad_arguments():
    with pytest.raises(ValueError, match="tonemap"):
        imageio.tone_map(np.zeros((1, 1, 3)), tonemap="reinhard")
    with pytest.raises(ValueError, match="exposure"):
        imageio.tone_map(np.zeros((1, 1, 3)), exposure=np.nan)
    with pytest.raises(ValueError, match="shape"):
        imageio.to_srgb8(np.zeros((2, 2, 2)))


def test_png_written_and_read_back(tmp_path, rng):
    color = rng.gamma(1.0, 0.5, (9, 13, 3))
    path = tmp_path / "out.png"
    imageio.write_png(path, color, exposure=0.5)
    from PIL import Image

    with Image.open(path) as im:
        assert im.mode == "RGB" and im.size == (13, 9)
        stored = np.asarray(im)
    np.testing.assert_array_equal(stored, imageio.to_srgb8(color, exposure=0.5))
    back = imageio.read_image(path)
    np.testing.assert_allclose(back, imageio.srgb_to_linear(stored / 255.0), rtol=1e-6, atol=1e-7)
    assert folder_listing(tmp_path) == ["out.png"]


def test_png_accepts_grey(tmp_path):
    from PIL import Image

    imageio.write_png(tmp_path / "g.png", np.full((3, 4), 0.18), tonemap="clamp")
    with Image.open(tmp_path / "g.png") as im:
        assert im.mode == "RGB" and np.all(np.asarray(im) == 118)


# --------------------------------------------------------------------------------------------------------------------
# Atomic writes


def write_both(folder, value):
    imageio.write_exr(folder / "a.exr", {"color": value})
    imageio.write_png(folder / "a.png", value)


def test_unconvertible_array_leaves_existing_files_untouched(tmp_path):
    write_both(tmp_path, np.ones((4, 4, 3)))
    before = {p: p.read_bytes() for p in tmp_path.iterdir()}
    bad = np.array([[object()] * 4] * 4)
    with pytest.raises(ValueError):
        imageio.write_exr(tmp_path / "a.exr", {"color": bad})
    with pytest.raises(ValueError):
        imageio.write_png(tmp_path / "a.png", bad)
    assert {p: p.read_bytes() for p in tmp_path.iterdir()} == before


@pytest.mark.parametrize("error", [OSError("disk full"), KeyboardInterrupt()])
def test_failure_after_writing_removes_the_temporary(tmp_path, monkeypatch, error):
    """A failure after the bytes hit the temporary file (here: in fsync) keeps
    the old file and removes the temporary, for errors and for Ctrl-C."""
    write_both(tmp_path, np.ones((4, 4, 3)))
    before = {p: p.read_bytes() for p in tmp_path.iterdir()}
    seen = []

    def failing_fsync(path):
        seen.append(Path(path))
        assert Path(path).stat().st_size > 0 and Path(path).parent == tmp_path
        raise error

    monkeypatch.setattr(imageio, "_fsync_file", failing_fsync)
    for target in ("a.exr", "a.png", "new.exr"):
        with pytest.raises(type(error)):
            if target.endswith(".png"):
                imageio.write_png(tmp_path / target, np.zeros((4, 4, 3)))
            else:
                imageio.write_exr(tmp_path / target, {"color": np.zeros((4, 4, 3))})
    assert len(seen) == 3
    assert {p: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_half_written_png_never_replaces_the_old_one(tmp_path, monkeypatch):
    from PIL import Image

    imageio.write_png(tmp_path / "a.png", np.ones((4, 4, 3)))
    before = (tmp_path / "a.png").read_bytes()

    def half_save(self, fp, format=None, **params):
        Path(fp).write_bytes(b"\x89PNG\r\n\x1a\n half")
        raise OSError("device went away")

    monkeypatch.setattr(Image.Image, "save", half_save)
    with pytest.raises(OSError, match="went away"):
        imageio.write_png(tmp_path / "a.png", np.zeros((4, 4, 3)))
    assert folder_listing(tmp_path) == ["a.png"] and (tmp_path / "a.png").read_bytes() == before


def test_written_files_get_umask_permissions(tmp_path):
    write_both(tmp_path, np.ones((2, 2, 3)))
    umask = os.umask(0)
    os.umask(umask)
    for p in tmp_path.iterdir():
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask, p


@pytest.mark.parametrize("module, package", [("OpenEXR", "OpenEXR"), ("PIL.Image", "Pillow")])
def test_missing_packages_are_named(tmp_path, monkeypatch, module, package):
    monkeypatch.setitem(sys.modules, module, None)
    with pytest.raises(ImportError, match=f"pip install {package}"):
        imageio.check_writers()
    with pytest.raises(ImportError, match=f"pip install {package}"):
        write_both(tmp_path, np.ones((2, 2, 3)))


def test_missing_folder_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        imageio.write_exr(tmp_path / "nope" / "a.exr", {"color": np.zeros((2, 2, 3))})


# --------------------------------------------------------------------------------------------------------------------
# Radiance .hdr: a small writer for the tests (flat and new-style RLE)


def encode_rgbe(rgb):
    """float (H, W, 3) -> uint8 (H, W, 4) as Radiance's setcolr does."""
    m = rgb.max(axis=2)
    mant, e = np.frexp(m)
    scale = np.where(m > 1e-32, mant * 256.0 / np.where(m > 0, m, 1), 0.0)
    rgbe = np.zeros(rgb.shape[:2] + (4,), np.uint8)
    rgbe[..., :3] = np.clip(rgb * scale[..., None], 0, 255).astype(np.uint8)
    rgbe[..., 3] = np.where(m > 1e-32, e + 128, 0)
    return rgbe


def rle_plane(b):
    """Radiance's run-length code of one channel plane: runs of 3..127 equal
    bytes as (128 + n, byte), everything else as literals (n <= 128, bytes)."""
    out, i, n = bytearray(), 0, len(b)
    while i < n:
        j = i
        while j < n and j - i < 127 and b[j] == b[i]:
            j += 1
        if j - i >= 3:
            out += bytes([128 + j - i, b[i]])
            i = j
            continue
        j = i + 1
        while j < n and j - i < 128 and not (j + 2 < n and b[j] == b[j + 1] == b[j + 2]):
            j += 1
        out += bytes([j - i]) + bytes(b[i:j])
        i = j
    return bytes(out)


def hdr_bytes(rgbe, rle, resolution=None, header=b"FORMAT=32-bit_rle_rgbe\n"):
    h, w = rgbe.shape[:2]
    head = b"#?RADIANCE\n# rtsss test\n" + header + b"\n" + (resolution or f"-Y {h} +X {w}".encode()) + b"\n"
    if not rle:
        return head + rgbe.tobytes()
    rows = [bytes([2, 2, w >> 8, w & 255]) + b"".join(rle_plane(row[:, c].tobytes()) for c in range(4))
            for row in rgbe]
    return head + b"".join(rows)


def random_rgbe(rng, h, w):
    """Random pixels with runs (constant stretches) so that RLE uses runs and literals."""
    rgbe = rng.integers(0, 256, (h, w, 4), dtype=np.uint8)
    rgbe[..., 3] = rng.integers(100, 160, (h, w))
    rgbe[:, w // 3: w // 3 + 140] = rgbe[:, w // 3: w // 3 + 1]  # long runs (> 127)
    rgbe[0, :5, 3] = 0  # black pixels
    return rgbe


def rgbe_reference(rgbe):
    e = rgbe[..., 3:4].astype(np.float64)
    return np.where(e == 0, 0.0, (rgbe[..., :3] + 0.5) / 256.0 * 2.0 ** (e - 128)).astype(np.float32)


@pytest.mark.parametrize("rle", [False, True], ids=["flat", "rle"])
def test_read_hdr_written_files(tmp_path, rng, rle):
    rgbe = random_rgbe(rng, 5, 300)
    (tmp_path / "t.hdr").write_bytes(hdr_bytes(rgbe, rle))
    img = imageio.read_hdr(tmp_path / "t.hdr")
    assert img.dtype == np.float32 and img.shape == (5, 300, 3)
    np.testing.assert_array_equal(img, rgbe_reference(rgbe))
    assert np.all(img[0, :5] == 0)


def test_rle_encoder_really_compresses(rng):
    rgbe = random_rgbe(rng, 5, 300)
    assert len(hdr_bytes(rgbe, True)) < len(hdr_bytes(rgbe, False))


def test_read_hdr_float_round_trip_and_narrow_images(tmp_path, rng):
    """Values survive encode/decode to RGBE precision; widths < 8 are always flat."""
    for w in (3, 8, 257):
        rgb = rng.lognormal(0, 3, (4, w, 3))
        (tmp_path / "f.hdr").write_bytes(hdr_bytes(encode_rgbe(rgb), rle=w >= 8))
        img = imageio.read_hdr(tmp_path / "f.hdr")
        assert np.all(np.abs(img - rgb) <= rgb.max(axis=2, keepdims=True) / 256), w


@pytest.mark.skipif(not VENICE.is_file(), reason="shared asset venice_sunset_1k.hdr not present")
def test_read_hdr_venice():
    img = imageio.read_hdr(VENICE)
    assert img.shape == (512, 1024, 3) and img.dtype == np.float32
    assert np.all(np.isfinite(img)) and img.min() >= 0
    assert 6.0e3 < img.max() < 7.0e3          # the sun
    assert abs(img.mean() - 0.46) < 0.02
    np.testing.assert_array_equal(imageio.read_image(VENICE), img)


@pytest.mark.parametrize("content, message", [
    (b"P6\n4 4\n255\n", "not a Radiance"),
    (b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", "truncated .hdr header"),
    (b"#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n\0\0\0\0", "xyze is not supported"),
    (b"#?RADIANCE\n\n+Y 1 +X 1\n\0\0\0\0", "only '-Y"),
    (b"#?RADIANCE\n\n-Y 2 -X 1\n\0\0\0\0", "only '-Y"),
    (b"#?RADIANCE\n\n-Y 100000 +X 100000\n\0\0\0\0", "truncated .hdr pixel data"),
    (b"#?RADIANCE\n\n-Y 1 +X 2\n\1\1\1\1", "truncated .hdr pixel data"),
    (b"#?RADIANCE\n\n-Y 1 +X 8\n\2\2\0\x08\x05" + bytes(40), "corrupt RLE"),
])
def test_read_hdr_errors_name_the_file(tmp_path, content, message):
    path = tmp_path / "bad.hdr"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=message) as e:
        imageio.read_hdr(path)
    assert str(path) in str(e.value)


def test_truncated_rle_file(tmp_path, rng):
    data = hdr_bytes(random_rgbe(rng, 3, 200), rle=True)
    (tmp_path / "t.hdr").write_bytes(data[:-10])
    with pytest.raises(ValueError, match="truncated"):
        imageio.read_hdr(tmp_path / "t.hdr")


# --------------------------------------------------------------------------------------------------------------------
# read_image


def test_read_image_exr_and_jpeg(tmp_path, rng):
    color = rng.random((6, 5, 3), dtype=np.float32) * 10
    imageio.write_exr(tmp_path / "c.exr", {"color": color, "depth": np.zeros((6, 5, 1))})
    np.testing.assert_array_equal(imageio.read_image(tmp_path / "c.exr"), color)
    from PIL import Image

    Image.fromarray(np.full((4, 4, 3), 188, np.uint8)).save(tmp_path / "c.jpg", quality=100)
    np.testing.assert_allclose(imageio.read_image(tmp_path / "c.jpg"), imageio.srgb_to_linear(188 / 255), atol=0.01)


def test_read_image_exr_without_color(tmp_path):
    imageio.write_exr(tmp_path / "d.exr", {"depth": np.zeros((2, 2, 1))})
    with pytest.raises(ValueError, match="colour layer"):
        imageio.read_image(tmp_path / "d.exr")


@pytest.mark.parametrize("name, content, message", [
    ("missing.png", None, "no such file"),
    ("image.tga", b"whatever", "unsupported image format '.tga'"),
    ("broken.png", b"not a png", "not a readable image"),
    ("broken.jpg", b"\xff\xd8\xff junk", "not a readable image"),
    ("broken.exr", b"v/1\x01 not an exr", "not a readable OpenEXR file"),
    ("broken.hdr", b"junk", "not a Radiance"),
])
def test_read_image_errors_name_the_file(tmp_path, name, content, message):
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ValueError, match=message) as e:
        imageio.read_image(path)
    assert str(path) in str(e.value)


def test_exr_files_of_the_old_names_still_read(tmp_path):
    """depth.Y and normal.R/G/B (before the OpenEXR names) read as before."""
    import OpenEXR
    d, n = np.full((2, 3), 2.0, np.float32), np.random.default_rng(0).random((2, 3, 3)).astype(np.float32)
    channels = {"R": d, "G": d, "B": d, "depth.Y": d, **{f"normal.{c}": np.ascontiguousarray(n[..., k]) for k, c in enumerate("RGB")}}
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, channels) as f:
        f.write(str(tmp_path / "old.exr"))
    back = imageio.read_exr(tmp_path / "old.exr")
    np.testing.assert_array_equal(back["normal"], n)
    np.testing.assert_array_equal(back["depth"][..., 0], d)


def test_exr_metadata_round_trips_as_documented(tmp_path):
    """Found in review: numpy scalars came back as JSON strings ('"7"'), keys without the rtsss: prefix were
    written but not read back, and OpenEXR's own attribute names raised a raw RuntimeError."""
    import numpy as np

    from rtsss import imageio
    f = tmp_path / "m.exr"
    imageio.write_exr(f, {"color": np.ones((2, 2, 3))},
                      {"rtsss:n": np.int64(7), "rtsss:x": np.float32(0.5), "author": "me", "software": "x"})
    meta = imageio.read_exr_metadata(f)
    assert meta == {"rtsss:n": 7, "rtsss:x": 0.5, "author": "me", "software": "x"}
    for key in ("lineOrder", "channels", "pixelAspectRatio"):
        with pytest.raises(ValueError, match=f"metadata key '{key}'"):
            imageio.write_exr(tmp_path / "r.exr", {"color": np.ones((2, 2, 3))}, {key: 1})
