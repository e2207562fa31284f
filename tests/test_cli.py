"""The rtsss command line: arguments, options, progress, Ctrl-C, errors, renders."""

import importlib.util
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import rtsss._core
from rtsss import cli, imageio
from rtsss.rendering import RenderResult

from cli_util import run_cli

HAS_SCENE = importlib.util.find_spec("rtsss.scene") is not None
HAS_RENDERER = hasattr(rtsss._core, "render") and HAS_SCENE
needs_scene = pytest.mark.skipif(not HAS_SCENE, reason="rtsss.scene is not written yet")
needs_renderer = pytest.mark.skipif(not HAS_RENDERER, reason="rtsss._core.render is not built yet")


def assert_one_error_line(proc, *fragments):
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rtsss: error: "), proc.stderr
    assert "Traceback" not in proc.stderr
    for fragment in fragments:
        assert fragment in lines[0]


# --------------------------------------------------------------------------------------------------------------------
# Arguments and options


def test_render_arguments():
    args = cli.build_parser().parse_args(
        ["render", "s.json", "-o", "o.exr", "--spp", "8", "--integrator", "path", "--threads", "3", "--seed", "7",
         "--width", "64", "--height", "32", "--exposure", "-1.5", "--opt", "max_depth=2", "--opt", "specular=false"])
    assert (args.scene, args.output, args.spp, args.integrator, args.threads, args.seed) == \
        ("s.json", "o.exr", 8, "path", 3, 7)
    assert (args.width, args.height, args.exposure, args.tonemap) == (64, 32, -1.5, "aces")
    assert args.opt == ["max_depth=2", "specular=false"] and args.run is cli.cmd_render


def test_render_argument_defaults():
    args = cli.build_parser().parse_args(["render"])
    assert args.scene is None and args.output is None and args.spp is None and args.integrator is None
    assert (args.threads, args.seed, args.width, args.height, args.exposure, args.opt) == (0, 0, None, None, 0.0, [])


@pytest.mark.parametrize("pair, expected", [
    ("max_depth=4", ("max_depth", 4)),
    ("specular=false", ("specular", False)),
    ("diffusion=true", ("diffusion", True)),
    ("max_radius=0.01", ("max_radius", 0.01)),
    ("max_radius=1e-3", ("max_radius", 1e-3)),
    ("probe_kernel=normal", ("probe_kernel", "normal")),
    ('probe_kernel="camera_facing"', ("probe_kernel", "camera_facing")),
    (" interface = dielectric", ("interface", "dielectric")),
    ("boundary=dielectric", ("boundary", "dielectric")),  # a deprecated name is still accepted
])
def test_parse_option(pair, expected):
    assert cli.parse_option(pair) == expected
    assert type(cli.parse_option(pair)[1]) is type(expected[1])


@pytest.mark.parametrize("pair, message", [
    ("max_depth", "expected KEY=VALUE"),
    ("=4", "expected KEY=VALUE"),
    ("spp=4", "unknown integrator option"),
    ("max_dept=4", "unknown integrator option"),
    ("max_depth=[1, 2]", "expected true, false, a number or a string"),
    ("max_depth=null", "expected true, false, a number or a string"),
])
def test_parse_option_errors(pair, message):
    with pytest.raises(cli.CliError, match=re.escape(message)):
        cli.parse_option(pair)


def test_parse_options_last_wins():
    assert cli.parse_options(["max_depth=1", "specular=false", "max_depth=3"]) == {"max_depth": 3, "specular": False}


def test_output_paths():
    assert cli.output_paths(None, "ear") == (Path("out/ear.exr"), Path("out/ear.png"))
    assert cli.output_paths("a/b.exr", "ear") == (Path("a/b.exr"), Path("a/b.png"))
    assert cli.output_paths("a/b", "ear") == (Path("a/b.exr"), Path("a/b.png"))
    for ext in (".png", ".jpg", ".JPEG", ".hdr"):   # the format by extension (issue 12)
        assert cli.output_paths(f"a/b{ext}", "ear") == (None, Path(f"a/b{ext}"))
    with pytest.raises(cli.CliError, match=r"unknown output format '\.tif'.*\.exr"):
        cli.output_paths("a/b.tif", "ear")


# --------------------------------------------------------------------------------------------------------------------
# Progress


@pytest.mark.parametrize("seconds, text", [
    (0, "0:00"), (0.4, "0:00"), (59.4, "0:59"), (61, "1:01"), (3599.6, "1:00:00"), (3661, "1:01:01"),
    (None, "--:--"), (float("inf"), "--:--"), (float("nan"), "--:--"), (-3, "0:00"),
])
def test_format_duration(seconds, text):
    assert cli.format_duration(seconds) == text


@pytest.mark.parametrize("rate, text", [
    (0, "0"), (950, "950"), (999.6, "1 k"), (12_345, "12.3 k"), (999_999, "1 M"), (4.56e6, "4.56 M"),
    (1.2e9, "1.2 G"), (3.4e12, "3400 G"),
])
def test_format_rate(rate, text):
    assert cli.format_rate(rate) == text


def test_format_progress():
    line = cli.format_progress(50, 100, 10.0, samples_per_unit=1000, bar_width=10)
    assert line == "[#####-----]  50%  5 k samples/s  elapsed 0:10  left 0:10"
    assert cli.format_progress(0, 16, 0.0, bar_width=4) == "[----]   0%  0 samples/s  elapsed 0:00  left --:--"
    assert cli.format_progress(16, 16, 75.0, 65536, bar_width=4).startswith("[####] 100%  14 k samples/s")
    assert cli.format_progress(3, 12, 9.0, bar_width=0) == " 25%  0 samples/s  elapsed 0:09  left 0:27"


class FakeStream:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_progress_reporter_log_lines():
    """Not a terminal: one line at every 10 %, whatever the number of calls."""
    stream, clock = FakeStream(tty=False), FakeClock()
    report = cli.ProgressReporter(stream, pixel_samples=64 * 64 * 37, clock=clock)
    for done in range(1, 38):
        clock.now += 0.5
        assert report(done, 37) is True
    report.finish()
    lines = stream.text.splitlines()
    assert len(lines) == 10 and "\r" not in stream.text
    assert lines[-1] == "rtsss: 100%  8.19 k samples/s  elapsed 0:18  left 0:00"
    percents = [int(line.split("%")[0].split()[-1]) for line in lines]
    assert all(10 * k <= p < 10 * k + 10 for k, p in enumerate(percents, 1)), percents


def test_progress_reporter_terminal_redraws_one_line():
    stream, clock = FakeStream(tty=True), FakeClock()
    stop = []
    report = cli.ProgressReporter(stream, pixel_samples=1000, stop=lambda: bool(stop), clock=clock)
    assert report(1, 10)
    clock.now += 0.05
    assert report(2, 10)                      # too soon: not redrawn
    clock.now += 0.2
    stop.append(True)
    assert report(3, 10) is False             # asked to stop
    report.finish()
    assert stream.text.count("\r") == 2 and stream.text.endswith("\n") and stream.text.count("\n") == 1
    assert stream.text.split("\r")[-1].startswith("rtsss: [#######-----------------]  30%")


def test_stop_on_ctrl_c():
    """The first Ctrl-C sets the flag and leaves the default action (kill) for
    a second one; the previous handler is back afterwards."""
    before = signal.getsignal(signal.SIGINT)
    stream = FakeStream(tty=False)
    with cli.StopOnCtrlC(stream) as ctrl_c:
        assert not ctrl_c.requested
        signal.raise_signal(signal.SIGINT)
        assert ctrl_c.requested and signal.getsignal(signal.SIGINT) is signal.SIG_DFL
    assert signal.getsignal(signal.SIGINT) is before
    assert "Ctrl-C again" in stream.text


# --------------------------------------------------------------------------------------------------------------------
# The render command with a fake scene and renderer (needs neither the core nor rtsss.scene)


class FakeScene:
    def __init__(self, width=8, height=6, spp=4):
        self.width, self.height, self.spp = width, height, spp

    def set_film(self, width, height, spp):
        self.width, self.height, self.spp = width, height, spp


def fake_renderer(calls, interrupt_at=None):
    """A stand-in for rtsss.render: one progress call per pass;
    ``interrupt_at``: send ourselves SIGINT (Ctrl-C) during that pass."""
    def render(scene, *, spp=None, integrator=None, seed=0, threads=0, progress=None, **options):
        n = spp or scene.spp
        calls.append(dict(scene=scene, spp=n, integrator=integrator, seed=seed, threads=threads, options=options))
        done = 0
        for k in range(1, n + 1):
            if k == interrupt_at:
                signal.raise_signal(signal.SIGINT)
                break
            done = k
            if not progress(k, n):
                break
        color = np.full((scene.height, scene.width, 3), 0.5, np.float32)
        aovs = {"color": color, "depth": np.ones((scene.height, scene.width, 1), np.float32)}
        return RenderResult(color=color, aovs=aovs, spp=done, seconds=0.25, integrator=integrator or "rtsss",
                            stopped=done < n)
    return render


@pytest.fixture
def fake(monkeypatch):
    scene, calls = FakeScene(), []

    def install(interrupt_at=None):
        monkeypatch.setattr(cli, "open_scene", lambda path, *rest: scene)
        monkeypatch.setattr(cli, "scene_stem", lambda path: "fake")
        monkeypatch.setattr(cli, "_renderer", lambda: fake_renderer(calls, interrupt_at))
        return scene, calls
    return install


def test_render_writes_exr_and_png(tmp_path, fake, capsys):
    scene, calls = fake()
    rc = cli.main(["render", "-o", str(tmp_path / "img.exr"), "--seed", "5", "--threads", "2", "--integrator", "path",
                   "--opt", "max_depth=3", "--opt", "specular=false", "--width", "10", "--height", "7"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["img.exr", "img.png"]
    assert calls == [dict(scene=scene, spp=4, integrator="path", seed=5, threads=2,
                          options={"max_depth": 3, "specular": False})]
    aovs = imageio.read_exr(tmp_path / "img.exr")
    assert sorted(aovs) == ["color", "depth"] and aovs["color"].shape == (7, 10, 3)
    assert f"wrote {tmp_path / 'img.exr'} (color, depth)" in out and f"wrote {tmp_path / 'img.png'}" in out
    assert "10x7, 4 spp, integrator path, 0.25 s" in out


def test_render_default_output_folder(tmp_path, fake, monkeypatch):
    fake()
    monkeypatch.chdir(tmp_path)
    assert cli.main(["render"]) == 0
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["fake.exr", "fake.png"]


def test_ctrl_c_writes_what_was_rendered(tmp_path, fake, capsys):
    fake(interrupt_at=3)
    before = signal.getsignal(signal.SIGINT)
    rc = cli.main(["render", "-o", str(tmp_path / "img.exr"), "--spp", "10"])
    out, err = capsys.readouterr()
    assert rc == 130
    assert "stopped after 2 of 10 samples per pixel" in err
    assert "2 of 10 spp" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["img.exr", "img.png"]
    assert signal.getsignal(signal.SIGINT) is before


def test_ctrl_c_before_the_first_pass_writes_nothing(tmp_path, fake, capsys):
    fake(interrupt_at=1)
    assert cli.main(["render", "-o", str(tmp_path / "img.exr")]) == 130
    assert "nothing written" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_errors_in_process(tmp_path, fake, capsys):
    fake()
    assert cli.main(["render", "-o", str(tmp_path / "img.tif")]) == 2
    assert cli.main(["render", "--opt", "bogus=1"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and all(line.startswith("rtsss: error: ") for line in err)
    assert list(tmp_path.iterdir()) == []


def test_missing_image_package_fails_before_rendering(tmp_path, fake, monkeypatch, capsys):
    _, calls = fake()
    monkeypatch.setitem(sys.modules, "OpenEXR", None)  # import OpenEXR now raises ImportError
    assert cli.main(["render", "-o", str(tmp_path / "img.exr")]) == 2
    assert capsys.readouterr().err == ("rtsss: error: reading and writing .exr files needs the OpenEXR package "
                                       "(pip install OpenEXR)\n")
    assert calls == [] and list(tmp_path.iterdir()) == []


def test_warnings_print_as_one_line(monkeypatch, capsys):
    import warnings

    def warn_and_succeed(args):
        warnings.warn("shapes[0]: the mesh is not closed", RuntimeWarning)
        return 0
    monkeypatch.setattr(cli, "cmd_info", warn_and_succeed)
    assert cli.main(["info"]) == 0
    assert capsys.readouterr().err == "rtsss: warning: shapes[0]: the mesh is not closed\n"


# --------------------------------------------------------------------------------------------------------------------
# Errors through the real entry point (subprocesses)


def test_missing_scene_file(tmp_path):
    missing = tmp_path / "nope.json"
    assert_one_error_line(run_cli("render", missing, "-o", tmp_path / "x.exr"), str(missing), "no such")
    assert_one_error_line(run_cli("info", missing), str(missing))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, fragment", [
    (["render", "--opt", "max_dept=2"], "unknown integrator option"),
    (["render", "--opt", "max_depth"], "expected KEY=VALUE"),
    (["render", "--spp", "0"], "--spp"),
    (["render", "--spp", "many"], "--spp"),
    (["render", "--integrator", "magic"], "--integrator"),
    (["render", "--exposure", "nan"], "--exposure"),
    (["render", "--frobnicate"], "--frobnicate"),
    (["frobnicate"], "frobnicate"),
    ([], "choose a command"),
])
def test_usage_errors(args, fragment):
    assert_one_error_line(run_cli(*args), fragment)


@needs_scene
def test_bad_option_value_is_one_line(tmp_path):
    """A known option with a bad value fails in rtsss.rendering.check_options, before rendering."""
    proc = run_cli("render", "-o", tmp_path / "x.exr", "--opt", "max_depth=-1", "--width", "8", "--height", "8")
    assert_one_error_line(proc, "max_depth")
    assert list(tmp_path.iterdir()) == []


@needs_scene
def test_invalid_scene_file_is_one_line(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"materials": {"m": {"type": "diffuse"}},
                               "shapes": [{"type": "sphere", "radius": -1, "material": "m"}]}))
    assert_one_error_line(run_cli("info", bad), "radius")
    bad.write_text("{ not json")
    assert_one_error_line(run_cli("render", bad, "-o", tmp_path / "x.exr"))


@needs_scene
def test_scene_warnings_print_as_warnings(tmp_path):
    """An open mesh with a subsurface material is a warning, not an error."""
    scene = {"materials": {"skin": {"type": "subsurface"}},
             "shapes": [{"type": "mesh", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]],
                         "material": "skin"}],
             "lights": [{"type": "constant", "radiance": [1, 1, 1]}]}
    (tmp_path / "open.json").write_text(json.dumps(scene))
    proc = run_cli("info", tmp_path / "open.json")
    assert proc.returncode == 0, proc.stderr
    assert any(line.startswith("rtsss: warning: ") for line in proc.stderr.splitlines()), proc.stderr
    assert "Traceback" not in proc.stderr


@needs_scene
def test_info_default_scene():
    proc = run_cli("info")
    assert proc.returncode == 0, proc.stderr
    assert "512" in proc.stdout


def test_selfcheck(capsys):
    assert cli.main(["selfcheck"]) == 0
    assert "[ok]" in capsys.readouterr().out


# --------------------------------------------------------------------------------------------------------------------
# Real renders (once rtsss._core.render exists)


@needs_renderer
def test_small_render_writes_both_files_atomically(tmp_path):
    exr, png = tmp_path / "ear.exr", tmp_path / "ear.png"
    exr.write_bytes(b"old")  # replaced whole, never partly
    png.write_bytes(b"old")
    proc = run_cli("render", "-o", exr, "--width", "32", "--height", "32", "--spp", "4", "--threads", "2")
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ear.exr", "ear.png"]
    aovs = imageio.read_exr(exr)
    assert aovs["color"].shape == (32, 32, 3) and np.all(np.isfinite(aovs["color"]))
    assert {"albedo", "normal", "depth"} <= set(aovs)
    from PIL import Image

    with Image.open(png) as im:
        assert im.size == (32, 32)
    assert str(exr) in proc.stdout and str(png) in proc.stdout
    assert "32x32, 4 spp, integrator rtsss" in proc.stdout
    assert "Traceback" not in proc.stderr


@needs_renderer
@pytest.mark.skipif(os.name != "posix", reason="needs a pseudo-terminal and SIGINT")
def test_ctrl_c_stops_a_real_render(tmp_path):
    """Under a terminal the progress bar appears; Ctrl-C stops after the pass
    in progress, the image is still written and the exit status is 130."""
    import pty

    master, slave = pty.openpty()
    exr = tmp_path / "stop.exr"
    proc = subprocess.Popen([sys.executable, "-m", "rtsss.cli", "render", "-o", str(exr), "--width", "48",
                             "--height", "48", "--spp", "100000"], stdout=subprocess.PIPE, stderr=slave, text=True)
    os.close(slave)
    seen, deadline = b"", time.monotonic() + 120
    try:
        while b"samples/s" not in seen and time.monotonic() < deadline:
            seen += os.read(master, 4096)
        assert b"samples/s" in seen, seen
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    err = seen.decode(errors="replace")
    assert proc.returncode == 130, err
    m = re.search(r"stopped after (\d+) of 100000 samples per pixel", err)
    assert m and 1 <= int(m.group(1)) < 100000, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stop.exr", "stop.png"]
    assert imageio.read_exr(exr)["color"].shape == (48, 48, 3)


def test_render_preset_realtime_and_opt_override(tmp_path, fake, capsys):
    scene, calls = fake()
    rc = cli.main(["render", "-o", str(tmp_path / "img.exr"), "--settings", "realtime", "--opt", "max_depth=2"])
    assert rc == 0, capsys.readouterr().err
    assert calls[0]["options"] == {"probe_samples": 4, "transmission_samples": 1, "scattering_samples": 4,
                                   "max_depth": 2, "sss_indirect": False, "diffusion_lookup": "screen"}
    # Every preset is a valid set of integrator options.
    from rtsss.rendering import check_options
    for name, opts in cli.PRESETS.items():
        check_options("rtsss", 1, 0, 0, dict(opts))


def test_progress_reporter_clock_starts_with_the_passes():
    """Found in review: the CLI made its reporter before the scene was converted, so under --time-limit its
    percent ran ahead by the conversion's time. rtsss.render calls begin() when its passes (and its limit's
    clock) start."""
    import numpy as np

    stream, clock = FakeStream(tty=False), FakeClock()
    report = cli.ProgressReporter(stream, pixel_samples=100, clock=clock, time_limit=10.0)
    clock.now += 5.0              # loading the scene
    report.begin()
    clock.now += 1.0              # the first pass
    report(1, 1000)
    assert stream.text.splitlines()[-1].startswith("rtsss:  10%"), stream.text
    # and render calls it: a callable with begin() gets it once, before the first pass
    import rtsss
    from rtsss.scene import Scene

    calls = []

    class Probe:
        def begin(self):
            calls.append("begin")

        def __call__(self, done, total):
            calls.append(done)
            return True

    s = Scene()
    s.set_camera(position=[0, 0, 3], look_at=[0, 0, 0])
    s.set_film(width=8, height=8, spp=2)
    s.add_material("d", type="diffuse")
    s.add_shape("sphere", material="d")
    s.add_light("constant", radiance=[1, 1, 1])
    rtsss.render(s, spp=2, integrator="path", progress=Probe())
    assert calls[0] == "begin" and calls.count("begin") == 1 and np.all([c != "begin" for c in calls[1:]])
