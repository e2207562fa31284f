"""The headers compile warning-free as plain C++17 and, where nvcc exists, as CUDA."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "tests" / "cpp" / "all_headers.cpp"
WARN = ["-Wall", "-Wextra", "-Werror", "-Wshadow", "-Wconversion", "-Wdouble-promotion", "-Wpedantic",
        "-Wfloat-conversion", "-Wcast-qual", "-Wundef"]


@pytest.mark.parametrize("flags", [["-O0"], ["-O2"], ["-O2", "-ffast-math"]])
def test_gxx_warning_free_and_runs(tmp_path, flags):
    cxx = shutil.which("g++")
    if cxx is None:
        pytest.skip("g++ not found")
    exe = tmp_path / "all_headers"
    r = subprocess.run([cxx, "-std=c++17", *WARN, *flags, f"-I{ROOT / 'include'}", str(SRC), "-o", str(exe)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_is_finite_survives_fast_math(tmp_path):
    cxx = shutil.which("g++")
    if cxx is None:
        pytest.skip("g++ not found")
    src = tmp_path / "nan.cpp"
    src.write_text('#include <rtsss/rtsss.h>\n#include <cstdio>\n#include <cstdlib>\n'
                   'int main(int argc, char** argv) { float z = std::strtof(argc > 1 ? argv[1] : "0", nullptr);\n'
                   ' rtsss::SubsurfaceMaterial m; m.scale = z;\n'
                   ' return rtsss::validate(m).field == rtsss::MaterialField::scale ? 0 : 1; }\n')
    exe = tmp_path / "nan"
    r = subprocess.run([cxx, "-std=c++17", "-O2", "-ffast-math", f"-I{ROOT / 'include'}", str(src), "-o", str(exe)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for bad in ("nan", "inf", "-inf"):  # parsed at run time: the compiler cannot fold them
        assert subprocess.run([str(exe), bad]).returncode == 0, f"validate() let {bad} through under -ffast-math"


def test_nvcc_compiles_headers_for_device(tmp_path):
    nvcc = shutil.which("nvcc")
    if nvcc is None:
        pytest.skip("nvcc not found: CUDA compile check skipped (runs on the GPU machine, see bench/RESULTS.md)")
    obj = tmp_path / "all_headers.o"
    r = subprocess.run([nvcc, "-std=c++17", "-x", "cu", "-c", "-DRTSSS_NO_MAIN", "-arch=sm_90",
                        "--Werror", "all-warnings", "-Xcompiler", "-Wall,-Wextra,-Werror",
                        f"-I{ROOT / 'include'}", str(SRC), "-o", str(obj)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_the_data_tables_are_one_copy_however_many_units_use_them(tmp_path):
    """albedo_map_data.h and thin_slab_data.h hold ~430 KB of tables. Found in review: as namespace-scope
    constexpr arrays (internal linkage) every translation unit that built a map kept its own copy; as inline
    constexpr variables the linker keeps one. Four units against one: the binary may grow by the code only."""
    cxx = shutil.which("g++")
    if cxx is None:
        pytest.skip("g++ not found")
    units = []
    for i in range(4):
        units.append(tmp_path / f"tu{i}.cpp")
        units[-1].write_text(f"#include <rtsss/rtsss.h>\nfloat f{i}(float x) {{ return rtsss::make_albedo_map(1.4f, "
                             f"x).y[3] + rtsss::make_thin_slab_table(1.4f, x).kappa[1][1][1][1]; }}\n")
    calls = " + ".join(f"f{i}(0.{i + 1}f)" for i in range(4))
    (tmp_path / "main4.cpp").write_text("#include <cstdio>\n" + "".join(f"float f{i}(float);" for i in range(4)) +
                                        f"\nint main() {{ std::printf(\"%g\\n\", double({calls})); }}\n")
    (tmp_path / "main1.cpp").write_text("#include <cstdio>\nfloat f0(float);\nint main() { std::printf(\"%g\\n\", "
                                        "double(f0(0.1f))); }\n")
    sizes = {}
    for name, files in (("one", ["main1.cpp", "tu0.cpp"]), ("four", ["main4.cpp"] + [u.name for u in units])):
        r = subprocess.run([cxx, "-std=c++17", "-O2", f"-I{ROOT / 'include'}", *files, "-o", name], cwd=tmp_path,
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        sizes[name] = (tmp_path / name).stat().st_size
    assert sizes["four"] < sizes["one"] + 100_000, sizes   # one more copy of the tables would add ~430 KB


def test_add_subdirectory_configures_the_sdk_alone(tmp_path):
    """docs/library.md's CMake integration, as written. Found in review: add_subdirectory failed to configure
    (RTSSS_PYTHON on, nanobind missing) and, with it off, still built the renderer, bench and CUDA targets."""
    cmake, cxx = shutil.which("cmake"), shutil.which("g++")
    if cmake is None or cxx is None:
        pytest.skip("cmake or g++ not found")
    (tmp_path / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.18)\nproject(consumer CXX)\n"
        f"add_subdirectory(\"{ROOT}\" rtsss)\n"
        "add_executable(my_renderer main.cpp)\ntarget_link_libraries(my_renderer PRIVATE rtsss::rtsss)\n")
    (tmp_path / "main.cpp").write_text("#include <rtsss/rtsss.h>\n#include <cstdio>\n"
                                       "int main() { std::printf(\"%g\\n\", double(rtsss::eval_hg(1.f, 0.f))); }\n")
    build = tmp_path / "build"
    r = subprocess.run([cmake, "-S", str(tmp_path), "-B", str(build), f"-DCMAKE_CXX_COMPILER={cxx}",
                        "-DCMAKE_PREFIX_PATH=/nonexistent"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    r = subprocess.run([cmake, "--build", str(build), "--target", "help"], capture_output=True, text=True, timeout=300)
    targets = {ln.split()[-1].split(":")[0] for ln in r.stdout.splitlines() if ln.startswith("...")}
    assert not {t for t in targets if t.startswith("rtsss_") or t.startswith("bench")}, sorted(targets)
    r = subprocess.run([cmake, "--build", str(build)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    out = subprocess.run([str(build / "my_renderer")], capture_output=True, text=True).stdout
    assert abs(float(out) - 1 / (4 * 3.141592653589793)) < 1e-6


def test_one_version_everywhere():
    """config.h's RTSSS_VERSION_*, CMake's project version and the Python package's agree (review finding: the
    headers said 0.1.0 while docs and deprecated.h spoke of the names of 0.2)."""
    import re
    import tomllib
    config = (ROOT / "include" / "rtsss" / "config.h").read_text()
    parts = [re.search(rf"#define RTSSS_VERSION_{k} (\d+)", config).group(1) for k in ("MAJOR", "MINOR", "PATCH")]
    string = re.search(r'#define RTSSS_VERSION_STRING "([^"]+)"', config).group(1)
    cmake = re.search(r"project\(rtsss VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)
    package = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert ".".join(parts) == string == cmake == package, (parts, string, cmake, package)
    import rtsss
    assert rtsss.__version__ == package
