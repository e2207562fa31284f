"""RenderResult for people in Python and notebooks (issue 12): a compact repr, a
PNG for Jupyter, Ctrl-C without a progress callback, and the EXR header that
records what produced the image.

Mutation checks (run by hand, each caught): with the dataclass's own repr the
repr test fails (thousands of characters); without _stop_on_interrupt the
SIGINT test renders all 4000 passes and then raises KeyboardInterrupt; with
metadata dropped in cmd_render the header test finds no rtsss:spp."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

from rtsss import Scene, imageio, render
from rtsss import cli

SCENE = {"camera": {"position": [0, 0.3, 3], "look_at": [0, 0, 0]}, "film": {"width": 24, "height": 24, "spp": 4},
         "materials": {"skin": {"type": "subsurface", "transmission_color": [0.8, 0.5, 0.4], "scale": 0.05}},
         "shapes": [{"type": "sphere", "radius": 0.5, "material": "skin"}],
         "lights": [{"type": "constant", "radiance": 0.5}]}


def test_repr_is_one_short_line_and_png_is_the_tone_mapped_colour():
    r = render(Scene.from_dict(SCENE), spp=2, seed=7)
    text = repr(r)
    assert len(text) < 300 and "\n" not in text and "24x24" in text and "2 spp" in text, text
    png = r._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    from io import BytesIO

    from PIL import Image
    img = np.asarray(Image.open(BytesIO(png)))
    assert img.shape == (24, 24, 3) and np.array_equal(img, imageio.to_srgb8(r.color))


def test_ctrl_c_stops_a_render_without_a_callback():
    """SIGINT during rtsss.render (Jupyter's interrupt): the passes done come back, stopped=True."""
    d = dict(SCENE, film={"width": 32, "height": 32, "spp": 1})
    scene = Scene.from_dict(d)
    # Python's own handler, as in a terminal or Jupyter (a background job inherits SIGINT ignored, where
    # rtsss.render rightly leaves it alone).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    try:
        r = render(scene, spp=4000, integrator="randomwalk")   # ~5 s if it does not stop (2 cores)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert r.stopped and 1 <= r.spp < 4000 and time.perf_counter() - t0 < 30
    assert np.all(np.isfinite(r.color))


def test_exr_header_records_what_produced_the_image(tmp_path):
    (tmp_path / "s.json").write_text(json.dumps(SCENE))
    assert cli.main(["render", str(tmp_path / "s.json"), "-o", str(tmp_path / "o.exr"), "--seed", "5",
                     "--spp", "3", "--opt", "max_depth=2"]) == 0
    meta = imageio.read_exr_metadata(tmp_path / "o.exr")
    assert meta["rtsss:spp"] == 3 and meta["rtsss:integrator"] == "rtsss" and meta["rtsss:seed"] == "5"
    assert meta["rtsss:device"] == "cpu" and meta["rtsss:seconds"] > 0 and meta["software"].startswith("rtsss ")
    assert json.loads(meta["rtsss:options"])["max_depth"] == 2


def test_write_exr_metadata_types_and_bad_keys(tmp_path):
    img = {"color": np.zeros((2, 2, 3), np.float32)}
    imageio.write_exr(tmp_path / "a.exr", img, metadata={"rtsss:n": 3, "rtsss:x": 0.5, "rtsss:s": "t",
                                                          "rtsss:big": 2**40, "rtsss:d": {"k": [1, 2]}})
    m = imageio.read_exr_metadata(tmp_path / "a.exr")
    assert m == {"rtsss:n": 3, "rtsss:x": 0.5, "rtsss:s": "t", "rtsss:big": str(2**40), "rtsss:d": '{"k": [1, 2]}'}
    with pytest.raises(ValueError, match="metadata key 'compression'"):
        imageio.write_exr(tmp_path / "b.exr", img, metadata={"compression": 1})


def test_time_limit_renders_passes_until_the_limit(tmp_path):
    """Mutation check: with _with_time_limit ignoring its deadline the render runs all 4000 passes (~5 s) and
    the assertions on stopped and the elapsed time fail."""
    scene = Scene.from_dict(dict(SCENE, film={"width": 32, "height": 32, "spp": 1}))
    t0 = time.perf_counter()
    r = render(scene, spp=4000, integrator="randomwalk", time_limit=0.3)
    elapsed = time.perf_counter() - t0
    assert r.stopped and 1 <= r.spp < 4000 and elapsed < 3, (r.spp, elapsed)
    quick = render(scene, spp=2, time_limit=60)   # the limit not reached: every pass, not stopped
    assert quick.spp == 2 and not quick.stopped
    for bad in (0, -1, float("nan"), float("inf"), "1", True):
        with pytest.raises(ValueError, match="time_limit"):
            render(scene, spp=1, time_limit=bad)
    (tmp_path / "s.json").write_text(json.dumps(SCENE))
    assert cli.main(["render", str(tmp_path / "s.json"), "-o", str(tmp_path / "o.exr"), "--spp", "100000",
                     "--time-limit", "0.5"]) == 0
    meta = imageio.read_exr_metadata(tmp_path / "o.exr")
    assert meta["rtsss:stopped"] == 1 and 1 <= meta["rtsss:spp"] < 100000


@pytest.mark.parametrize("ext", [".png", ".jpg", ".hdr"])
def test_output_format_by_extension(tmp_path, ext):
    """-o picks the format (issue 12): only that file is written, and it reads back as the render's colour."""
    (tmp_path / "s.json").write_text(json.dumps(SCENE))
    out = tmp_path / f"o{ext}"
    assert cli.main(["render", str(tmp_path / "s.json"), "-o", str(out), "--spp", "2", "--seed", "3"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["s.json", out.name])
    got = imageio.read_image(out)
    want = render(Scene.from_dict(SCENE), spp=2, seed=3).color
    if ext == ".hdr":   # linear, to RGBE's 8-bit mantissa (relative to each pixel's largest channel)
        assert np.all(np.abs(got - want) <= want.max(axis=2, keepdims=True) * 1.5 / 128 + 1e-6)
    elif ext == ".png":
        assert np.array_equal(np.rint(imageio.linear_to_srgb(got) * 255).astype(np.uint8), imageio.to_srgb8(want))
    else:   # JPEG: lossy (chroma subsampling at the sphere's edge on a 24 x 24 image); the mean level holds
        assert abs((imageio.linear_to_srgb(got) * 255).mean() - imageio.to_srgb8(want).mean()) < 2


def test_compare_reads_hdr_and_png_too(tmp_path):
    """Issue 12: `rtsss compare` refused PNG inputs. Mutation check: with read_exr for every input the HDR
    and PNG comparisons exit 2."""
    color = np.random.default_rng(3).random((16, 16, 3)).astype(np.float32)
    imageio.write_exr(tmp_path / "a.exr", {"color": color})
    imageio.write_hdr(tmp_path / "a.hdr", color)
    imageio.write_png(tmp_path / "a.png", color, tonemap="clamp")
    import subprocess
    import sys
    for other, small in (("a.hdr", 0.02), ("a.png", 0.05)):
        r = subprocess.run([sys.executable, "-m", "rtsss.cli", "compare", other, "a.exr", "--json", "--no-flip"],
                           capture_output=True, text=True, cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        assert json.loads(r.stdout)["mean_relative_error_all"] < small, (other, r.stdout)
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "compare", "a.png", "a.exr", "--layer", "depth"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "needs an EXR" in r.stderr


def test_render_a_bare_mesh(tmp_path):
    """Issue 12: `rtsss render lps_head.obj` was refused. A bare .obj/.ply is framed and lit by the default
    rig, in a skin-like material or --material's. Mutation check: without the mesh branch in open_scene the
    render exits 2 ("expected a .json, .gltf or .glb scene file")."""
    import trimesh
    box = trimesh.creation.icosphere(2, radius=0.05)
    (tmp_path / "ball.ply").write_bytes(trimesh.exchange.ply.export_ply(box))
    (tmp_path / "ball.obj").write_text(trimesh.exchange.obj.export_obj(box))
    for name in ("ball.ply", "ball.obj"):
        assert cli.main(["render", str(tmp_path / name), "-o", str(tmp_path / f"{name}.png"), "--spp", "2",
                         "--width", "32", "--height", "32"]) == 0
        img = imageio.read_image(tmp_path / f"{name}.png")
        corner = img[0, 0]   # the sky; the ball, framed in the middle, is not
        assert np.allclose(img[:2, :2], corner) and np.abs(img[12:20, 12:20] - corner).mean() > 0.05
    assert cli.main(["render", str(tmp_path / "ball.ply"), "-o", str(tmp_path / "d.exr"), "--spp", "1",
                     "--width", "16", "--height", "16", "--material", '{"type": "diffuse", "color": 0.8}']) == 0
    assert cli.main(["render", str(tmp_path / "ball.ply"), "--material", '{"type": "diffus"}', "-o",
                     str(tmp_path / "x.exr")]) == 2
    (tmp_path / "s.json").write_text(json.dumps(SCENE))
    assert cli.main(["render", str(tmp_path / "s.json"), "--material", '{"type": "diffuse"}', "-o",
                     str(tmp_path / "y.exr")]) == 2


def small_scene(spp=4):
    return Scene.from_dict(dict(SCENE, film={"width": 16, "height": 16, "spp": spp}))


def test_time_limit_without_spp_renders_until_the_limit(tmp_path, capsys):
    """Without spp, time_limit renders passes until the limit, not the scene's spp (the README's
    `--time-limit 10` stopped at the scene's 16 spp after 0.2 s); with spp too, the first reached stops it.
    Mutation check: with render's until_limit (and cmd_render's) always False, the render stops at the scene's
    4 spp and the assertions on spp fail; with the adaptive_min_spp line removed, the adaptive render runs
    to its 20 s limit (first check after 10^6 / 8 passes) and fails on stopped."""
    scene = small_scene()
    t0 = time.perf_counter()
    r = render(scene, time_limit=1.5)
    elapsed = time.perf_counter() - t0
    assert r.stopped and r.spp > 4 and r.seconds >= 1.5 and elapsed < 6, (r.spp, r.seconds, elapsed)
    both = render(scene, spp=6, time_limit=60)
    assert both.spp == 6 and not both.stopped
    adaptive = render(scene, time_limit=20, adaptive_threshold=0.5)   # every pixel stops long before 20 s
    assert not adaptive.stopped and 16 <= adaptive.spp < 1000 and adaptive.seconds < 15, adaptive
    (tmp_path / "s.json").write_text(json.dumps(dict(SCENE, film={"width": 16, "height": 16, "spp": 4})))
    assert cli.main(["render", str(tmp_path / "s.json"), "-o", str(tmp_path / "o.exr"), "--time-limit", "1"]) == 0
    meta = imageio.read_exr_metadata(tmp_path / "o.exr")
    assert meta["rtsss:stopped"] == 1 and meta["rtsss:spp"] > 4 and meta["rtsss:seconds"] >= 1
    err = capsys.readouterr().err
    assert f"time limit of 1 s reached after {meta['rtsss:spp']} samples per pixel" in err, err


def fake_tqdm(monkeypatch, terminal: bool):
    """tqdm.auto replaced (sys.modules) by a recorder of the bars made; like tqdm's, a bar of disable=None is
    disabled where the output is no terminal."""
    import sys
    import types
    bars = []

    class Bar:
        def __init__(self, total=None, disable=False, **kwargs):
            self.total, self.n, self.closed, self.asked = total, 0, False, disable
            self.disable = (not terminal) if disable is None else disable
            bars.append(self)

        def update(self, k):
            self.n += k

        def close(self):
            self.closed = True

    auto = types.ModuleType("tqdm.auto")
    auto.tqdm = Bar
    package = types.ModuleType("tqdm")
    package.auto = auto
    monkeypatch.setitem(sys.modules, "tqdm", package)
    monkeypatch.setitem(sys.modules, "tqdm.auto", auto)
    return bars


def test_the_default_progress_is_a_tqdm_bar_where_there_is_a_terminal(monkeypatch):
    """progress=None (the default) draws a tqdm.auto bar, asked with disable=None (tqdm then draws nothing
    without a terminal, and Jupyter's widget in a notebook); progress=False and a callback use no tqdm; a
    render until its time limit has a bar without an end. Mutation checks: with the default path only for
    progress=True, no bar is made and the first assertion fails; with progress=False taken as None, a bar is
    made for it; with disable=False always, the bar is asked with False, not None (and the real tqdm then
    writes to the stream below)."""
    scene = small_scene(spp=3)
    bars = fake_tqdm(monkeypatch, terminal=True)
    render(scene)
    assert len(bars) == 1 and bars[0].asked is None and bars[0].total == 16 * 16 * 3, bars
    assert bars[0].n == 16 * 16 * 3 and bars[0].closed
    render(scene, progress=False)
    seen = []
    render(scene, progress=lambda done, total: seen.append(done))
    assert len(bars) == 1 and seen[-1] == 16 * 16 * 3
    render(scene, time_limit=0.2)
    assert len(bars) == 2 and bars[1].total is None and bars[1].n >= 16 * 16 and bars[1].closed
    bars = fake_tqdm(monkeypatch, terminal=False)
    assert render(scene).spp == 3 and len(bars) == 1 and bars[0].n == 0 and bars[0].closed
    monkeypatch.undo()
    pytest.importorskip("tqdm")
    import io
    import sys
    stream = io.StringIO()   # no terminal, whatever runs the tests: the real tqdm draws nothing
    monkeypatch.setattr(sys, "stderr", stream)
    assert render(scene).spp == 3 and stream.getvalue() == ""
