# bench/device_env.sh - sourced by the device scripts (device_ab.sh, device_check.sh, device_frames.sh,
# device_farm.sh), from the repository root on the device machine: the setup they share. The machine has
# nvcc, cmake, Python 3.12 with numpy/scipy/pytest/nanobind/scikit-build-core and no package registry, so
# Embree/TBB come as Debian packages in a carried devdeb.tar.xz and the Python packages as carried wheels.
# bench/device_dryrun.sh runs any of these scripts on a machine without a GPU, up to the first GPU step.
S=/tmp/rtsss-site; L=/tmp/rtlib; mkdir -p "$S" "$L"

dev_untar() {  # $1: a carried .tar.xz, unpacked into the folder $2 (the device has no xz tool; Python reads it)
  python3 -c "import sys, tarfile; tarfile.open(sys.argv[1]).extractall(sys.argv[2], filter='tar')" "$1" "$2"
}

dev_debs() {  # $1: devdeb.tar.xz (from .dev or .devo): unpacked under .devdeb/root ($D), its libraries linked into $L
  dev_untar "$1" .
  D=$PWD/.devdeb/root
  ln -sf "$D"/usr/lib/x86_64-linux-gnu/lib*.so.* "$L"/
}

dev_wheels() {  # $1: target folder, then the wheels: installed offline, without their dependencies
  local t=$1; shift
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target "$t" "$@"
}

dev_build() {  # $1: target folder, $2: build folder, $3: log, [$4: parallel jobs, then more -C settings]: the tree
               # in the current folder with CUDA (sm_90)
  CMAKE_PREFIX_PATH=$D/usr CPATH=$D/usr/include CMAKE_BUILD_PARALLEL_LEVEL=${4:-$(nproc)} python3 -m pip install -q \
    --no-build-isolation --no-deps --no-compile --upgrade --target "$1" -Cbuild-dir="$2" \
    -Ccmake.define.CMAKE_CUDA_ARCHITECTURES=90 "${@:5}" . > "$3" 2>&1
}

dev_tree_hash() {  # what a build of the current folder is made from
  find src include python CMakeLists.txt pyproject.toml -type f ! -name '*.pyc' | LC_ALL=C sort | xargs cat | md5sum | cut -c1-32
}

dev_cuda_built() {  # whether $S holds a build of this very tree whose CUDA backend finds a device (a warm
                    # machine keeps /tmp between calls, and an older tree's build there must not be tested)
  [ "$(cat "$S/.rtsss-tree" 2>/dev/null)" = "$(dev_tree_hash)" ] &&
    LD_LIBRARY_PATH=$L PYTHONPATH=$S python3 -c "import rtsss._core as c; assert c.cuda_available()[0]" 2>/dev/null
}

dev_build_tree() {  # this tree built into $S (after dev_debs and the wheels), stamped with its hash, timed
  local t0; t0=$(date +%s)
  dev_build "$S" build/gpu "$OUT/build.log" || { tail -40 "$OUT/build.log"; exit 1; }
  dev_tree_hash > "$S/.rtsss-tree"
  echo "build: $(( $(date +%s) - t0 )) s"
}

dev_ensure_build() {  # $1: devdeb.tar.xz: this tree built into $S with the carried wheels, unless it already is
  dev_cuda_built && return 0
  dev_debs "$1"
  dev_wheels "$S" .whl/*.whl
  dev_build_tree
}
