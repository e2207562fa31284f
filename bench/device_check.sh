#!/usr/bin/env bash
# bench/device_check.sh - the shortest useful device run: build this tree with CUDA and run the GPU tests
# (CPU/GPU parity of every kernel, screen-space lookups, adaptive sampling, the GPU Session); no timings (a
# timed run builds the landed commit beside it: bench/device_ab.sh). Carry: .devo (devdeb.tar.xz), .whl.
set -eo pipefail; R=$PWD; S=/tmp/rtsss-site; L=/tmp/rtlib; mkdir -p $S $L
python3 -c "import tarfile; tarfile.open('.devo/devdeb.tar.xz').extractall('.', filter='tar')"
D=$R/.devdeb/root
python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target $S .whl/*.whl
ln -sf $D/usr/lib/x86_64-linux-gnu/lib*.so.* $L/
t0=$(date +%s); CMAKE_PREFIX_PATH=$D/usr CPATH=$D/usr/include CMAKE_BUILD_PARALLEL_LEVEL=$(nproc) python3 -m pip install -q --no-build-isolation --no-deps --no-compile --target $S --upgrade -Cbuild-dir=build/gpu -Ccmake.define.CMAKE_CUDA_ARCHITECTURES=90 . > $OUT/build.log 2>&1 || { tail -40 $OUT/build.log; exit 1; }; echo "build: $(( $(date +%s) - t0 )) s"
export LD_LIBRARY_PATH=$L PYTHONPATH=$S
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
timeout ${TEST_TIMEOUT:-180} python3 -m pytest -q -p no:cacheprovider ${TESTS:-tests/test_cuda.py tests/test_session.py tests/test_screen_space.py} 2>&1 | tail -25
