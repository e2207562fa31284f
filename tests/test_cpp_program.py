"""The layers stand on their own: the header SDK configures and builds
without Embree or TBB, and a C++ program (examples/render_sphere.cpp)
renders a scene with the renderer core, without Python."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CMAKE = shutil.which("cmake")
GEN = ["-G", "Ninja"] if shutil.which("ninja") else []
pytestmark = pytest.mark.skipif(CMAKE is None or shutil.which("g++") is None, reason="cmake or g++ not found")


def cmake(*args, cwd=None):
    r = subprocess.run([CMAKE, *args], capture_output=True, text=True, cwd=cwd)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-4000:]
    return r.stdout + r.stderr


def test_header_sdk_configures_without_embree(tmp_path):
    out = cmake("-S", str(ROOT), "-B", str(tmp_path), *GEN, "-DRTSSS_PYTHON=OFF", "-DRTSSS_CUDA=OFF",
                "-DCMAKE_DISABLE_FIND_PACKAGE_embree=ON", "-DCMAKE_DISABLE_FIND_PACKAGE_TBB=ON")
    assert "header SDK only" in out
    cmake("--build", str(tmp_path), "-j", "2")
    ctest = subprocess.run([shutil.which("ctest") or "ctest"], cwd=tmp_path, capture_output=True, text=True)
    assert ctest.returncode == 0 and "100% tests passed" in ctest.stdout, ctest.stdout + ctest.stderr
    # Installed, the SDK is a package: find_package(rtsss) gives rtsss::rtsss (found in review: no export).
    prefix, consumer = tmp_path / "prefix", tmp_path / "consumer"
    cmake("--install", str(tmp_path), "--component", "sdk", "--prefix", str(prefix))
    consumer.mkdir()
    (consumer / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.18)\nproject(consumer CXX)\nfind_package(rtsss 0.2 CONFIG REQUIRED)\n"
        "add_executable(c main.cpp)\ntarget_link_libraries(c PRIVATE rtsss::rtsss)\n")
    (consumer / "main.cpp").write_text("#include <rtsss/rtsss.h>\nint main() { rtsss::SubsurfaceMaterial m; return "
                                       "rtsss::validate(m).field == rtsss::MaterialField::none ? 0 : 1; }\n")
    cmake("-S", str(consumer), "-B", str(consumer / "b"), *GEN, f"-DCMAKE_PREFIX_PATH={prefix}")
    cmake("--build", str(consumer / "b"))
    assert subprocess.run([str(consumer / "b" / "c")]).returncode == 0
    # ...but the renderer, which needs them, says so in one line instead of failing obscurely.
    r = subprocess.run([CMAKE, "-S", str(ROOT), "-B", str(tmp_path / "py"), *GEN, "-DRTSSS_CUDA=OFF",
                        "-DRTSSS_EXAMPLES=ON", "-DCMAKE_DISABLE_FIND_PACKAGE_embree=ON"], capture_output=True,
                       text=True)
    assert r.returncode != 0 and "needs Embree 3 and TBB" in r.stdout + r.stderr


def test_the_cpp_program_builds_without_python_options(tmp_path):
    """Found in review: the README's -DRTSSS_EXAMPLES=ON failed on a machine without nanobind, because the
    Python extension was on by default; it is off unless pip's build (pyproject.toml) asks for it."""
    cmake("-S", str(ROOT), "-B", str(tmp_path), *GEN, "-DRTSSS_EXAMPLES=ON", "-DRTSSS_CUDA=OFF",
          "-DPython_EXECUTABLE=/nonexistent/python3")   # (no Python at all: it configures, nothing asks for one)


@pytest.fixture(scope="module")
def render_sphere():
    """The example, built once into build/cpp-example (kept between runs: incremental), -Werror."""
    build = ROOT / "build" / "cpp-example"
    cmake("-S", str(ROOT), "-B", str(build), *GEN, "-DRTSSS_PYTHON=OFF", "-DRTSSS_EXAMPLES=ON", "-DRTSSS_CUDA=OFF",
          "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_CXX_FLAGS=-Werror")  # the core and the example build warning-free
    cmake("--build", str(build), "--target", "render_sphere", "-j", "2")
    return build / "render_sphere"


def read_pfm(path: Path) -> np.ndarray:
    data = path.read_bytes()
    head, rest = data.split(b"\n", 3)[:3], data.split(b"\n", 3)[3]
    assert head[0] == b"PF"
    w, h = map(int, head[1].split())
    assert float(head[2]) < 0  # little-endian
    return np.frombuffer(rest, "<f4").reshape(h, w, 3)[::-1]


@pytest.mark.parametrize("args", [["spp=4"], ["spp=2", "integrator=randomwalk", "interface=dielectric"],
                                  ["spp=2", "integrator=path"]])
def test_cpp_program_renders_without_python(render_sphere, tmp_path, args):
    out = tmp_path / "img.pfm"
    r = subprocess.run([str(render_sphere), str(out), *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    img = read_pfm(out)
    assert img.shape == (72, 96, 3) and np.all(np.isfinite(img))
    assert 0.01 < img.mean() < 10
    # the sphere (centre) is lit and shows the skin's red-first colour; the image is a function of the seed
    centre = img[30:42, 42:54].mean(axis=(0, 1))
    assert centre[0] > centre[1] > centre[2] > 0
    again = tmp_path / "again.pfm"
    subprocess.run([str(render_sphere), str(again), *args], check=True, capture_output=True)
    assert again.read_bytes() == out.read_bytes()


def test_cpp_program_accumulates_frames_as_one_render(render_sphere, tmp_path):
    """The C++ side of a viewer's loop (CpuScene::accumulate): four frames of two passes are the render of
    eight passes, to the byte."""
    one, four = tmp_path / "one.pfm", tmp_path / "four.pfm"
    subprocess.run([str(render_sphere), str(one), "spp=8"], check=True, capture_output=True)
    r = subprocess.run([str(render_sphere), str(four), "spp=8", "frames=4"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert four.read_bytes() == one.read_bytes()
    r = subprocess.run([str(render_sphere), str(four), "spp=8", "frames=3"], capture_output=True, text=True)
    assert r.returncode == 1 and "frames = 3 does not divide spp = 8" in r.stderr


def test_cpp_program_names_a_bad_option(render_sphere, tmp_path):
    r = subprocess.run([str(render_sphere), str(tmp_path / "x.pfm"), "probe_kernel=sideways"],
                       capture_output=True, text=True)
    assert r.returncode == 1
    assert r.stderr.strip() == ("render_sphere: probe_kernel = 'sideways' is not one of 'normal', 'camera_facing', "
                                "'three_axis'")


def test_cpp_program_never_overwrites_what_it_should_not(render_sphere, tmp_path):
    """Found in review: the first argument, whatever it named (a scene file, '--help'), was overwritten with a
    PFM; a failed write (a full disk) exited 0 with a truncated image; frames=2x was read as 2."""
    import resource
    import signal
    scene = tmp_path / "scene.json"
    scene.write_text("{}")
    run = lambda *a, **kw: subprocess.run([str(render_sphere), *map(str, a)], capture_output=True,  # noqa: E731
                                          text=True, **kw)
    r = run(scene, "spp=1")
    assert r.returncode == 1 and "must be a .pfm file" in r.stderr and scene.read_text() == "{}"
    r = run("--help")
    assert r.returncode == 0 and "usage:" in r.stdout and not (Path.cwd() / "--help").exists()
    out = tmp_path / "o.pfm"
    assert run(out, "spp=1").returncode == 0
    first = out.read_bytes()
    r = run(out, "spp=2")
    assert r.returncode == 1 and "exists; give force=true" in r.stderr and out.read_bytes() == first
    assert run(out, "spp=2", "force=true").returncode == 0 and out.read_bytes() != first
    for bad, said in (("spp=8.0", "spp = 8.0: expected an integer"), ("spp=1000000.5", "spp = 1000000.5:"),
                      ("spp=99999999999999999999", "spp = 1e+20: expected an integer")):
        r = run(tmp_path / "b.pfm", bad)   # the value as written (8.0 was 'spp = 8 is out of range')
        assert r.returncode == 1 and said in r.stderr, r.stderr
    for bad in ("frames=2x", "frames=99999999999", "force=yes"):
        r = run(tmp_path / "b.pfm", "spp=8", bad)
        assert r.returncode == 1 and bad.split("=")[0] in r.stderr and not (tmp_path / "b.pfm").exists(), bad

    def small_files():   # a file-size limit of 10 KB: the write fails (EFBIG) as on a full disk
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (10240, 10240))
    r = run(tmp_path / "big.pfm", "spp=1", preexec_fn=small_files)
    assert r.returncode == 1 and "write failed" in r.stderr and not (tmp_path / "big.pfm").exists(), r.stderr
