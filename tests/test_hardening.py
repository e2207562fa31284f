"""Issue 11's defects, each on a small generated reproducer (never a shared
asset): what used to crash, print a traceback, lose an interrupt, overwrite
an input or print a misleading message, and what happens now.

Mutation checks (run by hand, each caught): without the check of negative face indices the negative PLY
index reads silently; with check_outputs a no-op the envmap input is refused no more; with writing() a no-op
the interrupted write exits without its EXR; without Interrupts.check the swallowed Ctrl-C renders on; with the
progress product back in 32 bits the total wraps; without the FLIP guard flip-evaluator exits the process with
255; without the PID in the temporary's name the name test fails; without check_uris the escaping glTF URIs
are read; without the rotation's reduction (schema and core) and Embree's ray guard the fuzz finding's scene
aborts its process (SIGABRT, exit -6)."""

from __future__ import annotations

import base64
import copy
import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from rtsss import Scene, SceneError, imageio, render
from rtsss import cli
from rtsss.compare import compare_images
from rtsss.rendering import check_memory

BASE = {"camera": {"position": [0.0, 0.3, 3.0], "look_at": [0.0, 0.0, 0.0], "fov": 40},
        "film": {"width": 8, "height": 8, "spp": 1},
        "materials": {"skin": {"type": "subsurface", "transmission_color": [0.8, 0.5, 0.4],
                               "scattering_color": [1, 0.4, 0.2], "scale": 0.05},
                      "d": {"type": "diffuse", "color": 0.5}},
        "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.5, "material": "skin"},
                   {"type": "plane", "center": [0, -0.5, 0], "size": [3, 3], "material": "d"}],
        "lights": [{"type": "constant", "radiance": 0.5}]}

PLY = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
       "3 0 1 {i}\n3 0 2 3\n")


def cli_run(*args, cwd, timeout=120):
    return subprocess.run([sys.executable, "-m", "rtsss.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)


def one_error_line(r, *words):
    assert r.returncode == 2, (r.returncode, r.stderr[-3000:])
    assert "Traceback" not in r.stderr, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("rtsss: error:")]
    assert len(lines) == 1, r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def write_scene(folder, d, name="s.json"):
    (folder / name).write_text(json.dumps(d))
    return folder / name


# ------------------------------------------------------------------------------------------------ files and meshes
def test_symlink_loop_as_texture_mesh_or_envmap_is_one_error(tmp_path):
    os.symlink("loop.png", tmp_path / "loop.png")
    os.symlink("loop.ply", tmp_path / "loop.ply")
    os.symlink("loop.exr", tmp_path / "loop.exr")
    cases = [({"materials": {**BASE["materials"], "d": {"type": "diffuse", "color": {"texture": "loop.png"}}}},
              "materials.d.color.texture"),
             ({"shapes": [BASE["shapes"][0], {"type": "mesh", "file": "loop.ply", "material": "d"}]}, "shapes[1].file"),
             ({"lights": [{"type": "envmap", "file": "loop.exr"}]}, "lights[0].file")]
    for change, path in cases:
        with pytest.raises(SceneError, match="^" + re.escape(path) + ": .*symlink loop"):
            Scene.from_dict(dict(copy.deepcopy(BASE), **change), base_dir=tmp_path)


@pytest.mark.parametrize("index", [7, -1, 4])
def test_ply_face_index_out_of_range_is_refused(tmp_path, index):
    """Beyond the vertex count: an IndexError traceback before; negative: numpy wrapped it, a wrong mesh."""
    (tmp_path / "m.ply").write_text(PLY.format(i=index))
    d = copy.deepcopy(BASE)
    d["shapes"][1] = {"type": "mesh", "file": "m.ply", "material": "d"}
    with pytest.raises(SceneError, match=rf"shapes\[1\]\.file: .*refers to vertex {index}, and the file has 4"):
        Scene.from_dict(d, base_dir=tmp_path)
    (tmp_path / "ok.ply").write_text(PLY.format(i=3))   # the same file with a valid index reads
    d["shapes"][1]["file"] = "ok.ply"
    Scene.from_dict(d, base_dir=tmp_path)


def test_texture_that_is_a_directory_fifo_or_empty_says_so(tmp_path):
    (tmp_path / "dir.png").mkdir()
    os.mkfifo(tmp_path / "fifo.png")
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "empty.glb").write_bytes(b"")
    for name, words in (("dir.png", "is a directory"), ("fifo.png", "not a regular file"),
                        ("empty.png", "is empty")):
        d = copy.deepcopy(BASE)
        d["materials"]["d"]["color"] = {"texture": name}
        with pytest.raises(SceneError, match=rf"materials\.d\.color\.texture: .*{words}"):
            Scene.from_dict(d, base_dir=tmp_path)
    d = copy.deepcopy(BASE)
    d["shapes"][1] = {"type": "mesh", "file": "empty.glb", "material": "d"}
    with pytest.raises(SceneError, match=r"shapes\[1\]\.file: .*is empty"):
        Scene.from_dict(d, base_dir=tmp_path)
    with pytest.raises(SceneError, match=r"is empty"):
        Scene.from_file(tmp_path / "empty.glb")


def test_huge_values_are_clipped_in_messages_and_fast(tmp_path):
    d = copy.deepcopy(BASE)
    d["materials"]["skin"]["type"] = "x" * 20_000_000
    t0 = time.perf_counter()
    with pytest.raises(SceneError) as e:
        Scene.from_dict(d)
    assert time.perf_counter() - t0 < 5
    assert len(str(e.value)) < 1100 and "(20000000 characters)" in str(e.value)
    d = copy.deepcopy(BASE)
    d["k" * 5_000_000] = 1   # a huge unknown key
    d["materials"]["m" * 5_000_000] = {"type": "diffus"}   # and a huge name in a path
    for bad in ({"k" * 5_000_000: 1}, {"materials": {**BASE["materials"], "m" * 5_000_000: {"type": "diffus"}}}):
        t0 = time.perf_counter()
        with pytest.raises(SceneError) as e:
            Scene.from_dict(dict(copy.deepcopy(BASE), **bad))
        assert len(str(e.value)) <= 1100 and time.perf_counter() - t0 < 5, str(e.value)[:200]


def test_a_5000_digit_integer_names_its_json_path(tmp_path):
    text = json.dumps(BASE).replace('"width": 8', '"width": ' + "9" * 5000)
    (tmp_path / "s.json").write_text(text)
    with pytest.raises(SceneError, match=r"^film\.width = inf"):
        Scene.from_file(tmp_path / "s.json")


@pytest.mark.parametrize("x, transform", [(1e39, None), (1e308, {"scale": 2}), (1e200, {"scale": 1e200})])
def test_mesh_far_out_gives_the_bound_not_numpy_warnings(recwarn, x, transform):
    d = copy.deepcopy(BASE)
    d["shapes"][1] = {"type": "mesh", "positions": [[x, 0, 0], [0, 1, 0], [0, 0, 1]], "indices": [[0, 1, 2]],
                      "material": "d", "transform": transform}
    with pytest.raises(SceneError, match=r"shapes\[1\]: a vertex lies at .* expected within \+-1e\+08 m"):
        Scene.from_dict(d)
    assert not [w for w in recwarn if "overflow" in str(w.message) or "invalid" in str(w.message)]


def test_corrupt_exr_prints_nothing_to_stdout(tmp_path, capfd):
    good = tmp_path / "good.exr"
    imageio.write_exr(good, {"color": np.ones((8, 8, 3), np.float32)})
    data = bytearray(good.read_bytes())
    data[len(data) // 2:] = b"\x00" * (len(data) - len(data) // 2)
    (tmp_path / "bad.exr").write_bytes(bytes(data[:len(data) * 3 // 4]))
    capfd.readouterr()
    with pytest.raises(ValueError, match="not a readable OpenEXR file"):
        imageio.read_exr(tmp_path / "bad.exr")
    out, _ = capfd.readouterr()
    assert out == ""


# ------------------------------------------------------------------------------------------------ glTF URIs
def gltf_with_buffer(uri, folder):
    """A one-triangle glTF whose buffer is at `uri` (the data written to folder/tri.bin too)."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    idx = np.array([0, 1, 2], np.uint16).tobytes() + b"\0\0"
    blob = pos + idx
    (folder / "tri.bin").write_bytes(blob)
    if uri == "data:":
        uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    return {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
            "buffers": [{"uri": uri, "byteLength": len(blob)}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                            {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                           "min": [0, 0, 0], "max": [1, 1, 0]},
                          {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}


def test_gltf_uris_stay_inside_the_files_folder(tmp_path):
    pytest.importorskip("trimesh")
    sub = tmp_path / "model"
    sub.mkdir()
    outside = tmp_path / "secret.bin"
    (sub / "link.bin").symlink_to(outside)
    cases = {"tri.bin": None, "data:": None,
             str(sub / "tri.bin"): "absolute path", "../secret.bin": "leaves the file's folder",
             "link.bin": "leaves the file's folder", "file:///etc/passwd": "scheme",
             "http://example.com/tri.bin": "scheme", "https://example.com/tri.bin": "scheme",
             "%2E%2E/secret.bin": "leaves the file's folder"}
    for uri, refused in cases.items():
        g = gltf_with_buffer(uri, sub)
        outside.write_bytes((sub / "tri.bin").read_bytes())
        (sub / "m.gltf").write_text(json.dumps(g))
        if refused is None:
            s = Scene.from_file(sub / "m.gltf")
            assert sum(m.num_triangles for m in s.shapes) == 1
        else:
            with pytest.raises(SceneError, match=refused):
                Scene.from_file(sub / "m.gltf")
            d = copy.deepcopy(BASE)   # as a mesh file of a JSON scene: the same rule
            d["shapes"][1] = {"type": "mesh", "file": str(sub / "m.gltf"), "material": "d"}
            with pytest.raises(SceneError, match=refused):
                Scene.from_dict(d)


# ------------------------------------------------------------------------------------------------ outputs
def test_outputs_never_overwrite_inputs(tmp_path):
    env = tmp_path / "env.exr"
    imageio.write_exr(env, {"color": np.full((4, 8, 3), 0.5, np.float32)})
    before = env.read_bytes()
    d = copy.deepcopy(BASE)
    d["lights"] = [{"type": "envmap", "file": "env.exr"}]
    scene = write_scene(tmp_path, d)
    one_error_line(cli_run("render", scene, "-o", "env.exr", cwd=tmp_path), "env.exr", "overwrite an input")
    assert env.read_bytes() == before
    # the PNG beside the EXR: -o tex.exr next to the texture tex.png
    from PIL import Image
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tmp_path / "tex.png")
    png = (tmp_path / "tex.png").read_bytes()
    d = copy.deepcopy(BASE)
    d["materials"]["d"]["color"] = {"texture": "tex.png"}
    scene = write_scene(tmp_path, d, "t.json")
    one_error_line(cli_run("render", scene, "-o", "tex.exr", cwd=tmp_path), "tex.png", "overwrite an input")
    assert (tmp_path / "tex.png").read_bytes() == png and not (tmp_path / "tex.exr").exists()
    one_error_line(cli_run("render", scene, "-o", "t.json", cwd=tmp_path), "unknown output format")
    one_error_line(cli_run("render", scene, "-o", "tex.png", cwd=tmp_path), "tex.png", "overwrite an input")


def test_bad_output_is_refused_before_rendering(tmp_path):
    scene = write_scene(tmp_path, BASE)
    (tmp_path / "out.exr").mkdir()
    t0 = time.perf_counter()
    r = cli_run("render", scene, "-o", "out.exr", "--spp", "1000000", cwd=tmp_path)   # a long render, never run
    one_error_line(r, "out.exr", "is a directory")
    assert time.perf_counter() - t0 < 30
    if os.geteuid() != 0:   # root writes into read-only folders
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        try:
            line = one_error_line(cli_run("render", scene, "-o", "ro/x.exr", "--spp", "1000000", cwd=tmp_path),
                                  "ro/x.exr", "cannot write")
            assert ".tmp" not in line.split("(")[0]
        finally:
            ro.chmod(0o755)


def test_exposure_is_checked_before_anything_is_written(tmp_path):
    scene = write_scene(tmp_path, BASE)
    r = cli_run("render", scene, "-o", "o.exr", "--exposure", "1100", cwd=tmp_path)
    assert r.returncode == 2 and "--exposure" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "o.exr").exists() and not (tmp_path / "o.png").exists()
    with pytest.raises(ValueError, match="exposure"):
        imageio.to_srgb8(np.ones((2, 2, 3)), exposure=1100)


def dead_pid():
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temporaries_of_dead_writers_are_removed(tmp_path):
    pid = dead_pid()
    stale = tmp_path / f".img.exr.{pid}.abcd1234.tmp"
    mine = tmp_path / f".img.exr.{os.getpid()}.zzzz9999.tmp"
    other = tmp_path / ".notes.tmp"
    for f in (stale, mine, other):
        f.write_bytes(b"x" * 100)
    imageio.write_exr(tmp_path / "img.exr", {"color": np.zeros((2, 2, 3), np.float32)})
    assert not stale.exists() and mine.exists() and other.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([".img.exr.%d.zzzz9999.tmp" % os.getpid(),
                                                                  ".notes.tmp", "img.exr"])


def test_a_failed_write_leaves_no_temporary(tmp_path, monkeypatch):
    """The temporary carries the writer's PID (so a later write can tell it stale) and goes on any error."""
    names = []

    def boom(self, path):
        names.append(os.path.basename(path))
        raise KeyboardInterrupt

    import OpenEXR
    monkeypatch.setattr(OpenEXR.File, "write", boom)
    with pytest.raises(KeyboardInterrupt):
        imageio.write_exr(tmp_path / "a.exr", {"color": np.zeros((2, 2, 3), np.float32)})
    assert list(tmp_path.iterdir()) == []
    assert re.fullmatch(rf"\.a\.exr\.{os.getpid()}@{imageio._host()}\.[A-Za-z0-9_]{{8}}\.tmp", names[0]), names


def test_temporaries_of_other_machines_are_left_alone(tmp_path):
    """Review finding: in a folder shared between machines (batches, checkpoints on NFS), a write removed
    another machine's write in progress, its PID being no process here."""
    pid = dead_pid()
    here = tmp_path / f".b0.exr.{pid}@{imageio._host()}.abcd1234.tmp"
    there = tmp_path / f".b1.exr.{pid}@other-node-7.abcd1234.tmp"
    for f in (here, there):
        f.write_bytes(b"x")
    imageio.write_exr(tmp_path / "b2.exr", {"color": np.zeros((2, 2, 3), np.float32)})
    assert not here.exists() and there.exists()


# ------------------------------------------------------------------------------------------------ interrupts
def render_in_process(scene, out, monkeypatch) -> int:
    """`rtsss render SCENE -o OUT` through cli.main in this process, its signal handlers put back after."""
    monkeypatch.setattr(cli.Interrupts, "requested", False)
    previous = signal.getsignal(signal.SIGINT)
    try:
        return cli.main(["render", str(scene), "-o", str(out)])
    finally:
        signal.signal(signal.SIGINT, previous)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


def test_ctrl_c_during_the_write_finishes_it_then_exits_130(tmp_path, monkeypatch, capsys):
    scene = write_scene(tmp_path, BASE)
    real = imageio.write_exr

    def interrupted_write(path, aovs, **kw):
        os.kill(os.getpid(), signal.SIGINT)   # Ctrl-C in the middle of the write
        time.sleep(0.05)
        real(path, aovs, **kw)

    monkeypatch.setattr(imageio, "write_exr", interrupted_write)
    rc = render_in_process(scene, tmp_path / "o.exr", monkeypatch)
    assert rc == 130
    assert set(imageio.read_exr(tmp_path / "o.exr")) >= {"color"} and (tmp_path / "o.png").exists()
    assert "finishing the write" in capsys.readouterr().err


def test_a_swallowed_ctrl_c_while_loading_still_stops(tmp_path, monkeypatch, capsys):
    """trimesh's imports catch BaseException: the Ctrl-C is lost unless it is remembered."""
    scene = write_scene(tmp_path, BASE)
    real = cli.open_scene

    def loading_swallows(path, *rest):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        except BaseException:  # noqa: BLE001 - as trimesh does
            pass
        return real(path, *rest)

    monkeypatch.setattr(cli, "open_scene", loading_swallows)
    rc = render_in_process(scene, tmp_path / "o.exr", monkeypatch)
    assert rc == 130 and not (tmp_path / "o.exr").exists()
    assert "interrupted" in capsys.readouterr().err


def test_ctrl_c_at_any_moment_gives_no_traceback(tmp_path):
    """Real SIGINTs at moments from loading to writing: exit 130 (or the render finished first: 0; or killed
    by the signal in the interpreter's shutdown after main() returned, with the outputs whole: -2), never a
    traceback. The moments are counted from main()'s call, which the child marks with a file: Python's own
    start-up and the import of rtsss.cli (its standard-library imports; ~30 ms here) are not ours and not
    sampled. Counted from the process's start instead, a loaded CI machine's SIGINT once came before Python
    had installed its handler (killed at once, no output: a CI failure of stop 34)."""
    d = copy.deepcopy(BASE)
    d["film"].update(width=48, height=48, spp=64)
    scene = write_scene(tmp_path, d)
    # The moments scale with this machine's start-up time (a loaded CI machine starts slower).
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "rtsss.cli", "--version"], capture_output=True, check=True)
    start = time.perf_counter() - t0
    marker = tmp_path / "main-called"
    child = ("import pathlib, sys; from rtsss import cli; pathlib.Path(sys.argv[1]).touch(); "
             "sys.exit(cli.main(sys.argv[2:]))")
    seen = set()
    for delay in (0.05 * start, 0.2 * start, 0.6 * start, 1 * start, 2 * start, 3 * start, 5 * start):
        marker.unlink(missing_ok=True)
        cmd = [sys.executable, "-c", child, str(marker), "render", str(scene), "-o", str(tmp_path / "o.exr")]
        p = subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=tmp_path)
        deadline = time.perf_counter() + 120
        while not marker.exists() and p.poll() is None and time.perf_counter() < deadline:
            time.sleep(0.001)
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
        assert "Traceback" not in err, (delay, err)
        # -2: killed by the SIGINT after main() returned, in the interpreter's shutdown: the outputs are whole
        assert p.returncode in (0, 130, -2), (delay, p.returncode, err)
        if p.returncode == -2:
            assert "wrote" in out and "color" in imageio.read_exr(tmp_path / "o.exr"), (delay, out, err)
        seen.add(p.returncode)
    assert 130 in seen


# ------------------------------------------------------------------------------------------------ limits
def test_progress_counts_past_2_to_the_31():
    d = copy.deepcopy(BASE)
    d["film"].update(width=64, height=64)
    seen = []

    def progress(done, total):
        seen.append((done, total))
        return False

    render(Scene.from_dict(d), spp=1_000_000, integrator="path", progress=progress)
    assert seen[0][1] == 64 * 64 * 1_000_000 and seen[0][0] >= 0


def test_memory_is_estimated_before_rendering():
    with pytest.raises(MemoryError, match=r"16384 x 8192 = 134217728 pixels needs about 43 GB.*12 GB is available"):
        check_memory(16384, 8192, available=12 * 10**9)
    check_memory(2048, 2048, available=12 * 10**9)


def test_compare_against_an_all_black_reference(tmp_path):
    c = compare_images(np.ones((8, 8, 3)), np.zeros((8, 8, 3)))
    assert c.flip is None and "reference has no positive pixel" in c.summary()
    imageio.write_exr(tmp_path / "t.exr", {"color": np.ones((8, 8, 3), np.float32)})
    imageio.write_exr(tmp_path / "r.exr", {"color": np.zeros((8, 8, 3), np.float32)})
    r = cli_run("compare", "t.exr", "r.exr", cwd=tmp_path)
    assert r.returncode == 0 and "relative RMSE" in r.stdout and "no positive pixel" in r.stdout, r
    r = cli_run("compare", "t.exr", "r.exr", "--no-flip", cwd=tmp_path)
    assert r.returncode == 0 and "install" not in r.stdout and "--no-flip" in r.stdout


# ------------------------------------------------------------------------------------------------ fuzz findings
def test_fuzz_finding_envmap_rotation_of_1e38_degrees(tmp_path):
    """The fuzzer's one crash (seed 2): rotation 1.7e38 degrees -> inf radians -> NaN directions -> Embree's
    ray.valid() assertion aborted the process. In a subprocess, since the failure mode is SIGABRT."""
    d = copy.deepcopy(BASE)
    d["lights"] = [{"type": "envmap", "image": None, "rotation": 1.7e38}]
    code = f"""
import json, numpy as np
from rtsss import Scene, render
d = json.loads({json.dumps(json.dumps(d))})
d["lights"][0]["image"] = np.full((4, 8, 3), 0.5, np.float32)
for integ in ("path", "rtsss", "randomwalk"):
    r = render(Scene.from_dict(d), spp=2, integrator=integ)
    assert all(np.isfinite(v).all() for v in r.aovs.values()), integ
print("finite")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "finite" in r.stdout, (r.returncode, r.stderr[-2000:])
    from rtsss import _core  # the core reduces it too (a C++ caller bypasses the schema)
    core = Scene.from_dict(dict(d, lights=[{"type": "envmap", "image": np.full((4, 8, 3), 0.5, np.float32)}])).to_core()
    core["lights"][0]["rotation"] = 1.7e38
    out = render_core_scene(core)
    assert all(np.isfinite(v).all() for v in out.aovs.values())


def render_core_scene(core):
    from render_util import CoreScene
    from rtsss.rendering import render as render_core
    return render_core(CoreScene(core), spp=2, integrator="path")


def test_gltf_face_index_out_of_range_is_refused(tmp_path):
    pytest.importorskip("trimesh")
    g = gltf_with_buffer("tri.bin", tmp_path)
    blob = bytearray((tmp_path / "tri.bin").read_bytes())
    blob[40:42] = (7).to_bytes(2, "little")   # the third index: vertex 7 of 3
    (tmp_path / "tri.bin").write_bytes(bytes(blob))
    (tmp_path / "m.gltf").write_text(json.dumps(g))
    with pytest.raises(SceneError, match=r"vertex 7, and the file has 3 vertices|cannot read glTF"):
        Scene.from_file(tmp_path / "m.gltf")


# ------------------------------------------------------------------------------------------------ units
@pytest.mark.parametrize("scale, warned", [(4.0, "larger than the object"), (1e-4, "under a thousandth"),
                                           (1e-7, "too dense for the ray tracer"), (0.05, None), (0.4, None)])
def test_a_mean_free_path_out_of_proportion_is_warned(scale, warned):
    """Issue 12: scale 4.0 (millimetres typed as metres) on a 1 m sphere rendered see-through, silently.
    Mutation check: with mean_free_path_note returning None the two warned cases fail."""
    d = copy.deepcopy(BASE)
    d["materials"]["skin"]["scale"] = scale
    with __import__("warnings").catch_warnings(record=True) as caught:
        __import__("warnings").simplefilter("always")
        s = Scene.from_dict(d)
    notes = [w for w in s.warnings if "mean free path" in w]
    if warned is None:
        assert notes == []
    else:
        assert len(notes) == 1 and warned in notes[0] and "shapes[0]" in notes[0] and "'skin'" in notes[0], notes
        assert any(warned in str(w.message) for w in caught)


def test_a_closed_pipe_is_not_an_error():
    """`rtsss info SCENE | head -1`: the reader leaves early; no "rtsss: error: Broken pipe", exit 0.
    Here the pipe's reading end is closed before the command writes at all. Mutation check: without the
    BrokenPipeError branch the stderr holds that error line and the exit status is 2."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    r_fd, w_fd = os.pipe()
    os.close(r_fd)
    try:
        p = subprocess.run([sys.executable, "-m", "rtsss.cli", "info", str(root / "examples" / "scene.json")],
                           stdout=w_fd, stderr=subprocess.PIPE, timeout=60)
    finally:
        os.close(w_fd)
    err = p.stderr.decode()
    assert p.returncode == 0 and "Broken pipe" not in err and "Traceback" not in err and "Exception" not in err, (
        p.returncode, err)
