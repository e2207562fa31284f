#!/usr/bin/env bash
# bench/device_frames.sh - on the device machine, from the repository root: clean real-time frames
# (bench/realtime_frames.py: a Session's accumulated frames raw and denoised by OIDN's CUDA device against a
# converged render, and the denoiser's time). Builds rtsss with CUDA unless this machine already has that
# build from bench/device_ab.sh. Carry (60 MiB): .devo (devdeb.tar.xz only: the Debian Embree/TBB packages),
# .whl, .devassets, .oidn (pyoidn.tar.xz: pyoidn 2.5.1 without its SYCL/HIP devices, and the cffi/pycparser
# cp312 wheels).
set -eo pipefail; R=$PWD; S=/tmp/rtsss-site; L=/tmp/rtlib; O=/tmp/oidn-site; mkdir -p $S $L $O
export RTSSS_ASSETS=$R/.devassets
if ! LD_LIBRARY_PATH=$L PYTHONPATH=$S python3 -c "import rtsss._core as c; assert c.cuda_available()[0]" 2>/dev/null; then
  python3 -c "import tarfile; tarfile.open('.devo/devdeb.tar.xz').extractall('.', filter='tar')"
  D=$R/.devdeb/root
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target $S .whl/*.whl
  ln -sf $D/usr/lib/x86_64-linux-gnu/lib*.so.* $L/
  t0=$(date +%s); CMAKE_PREFIX_PATH=$D/usr CPATH=$D/usr/include CMAKE_BUILD_PARALLEL_LEVEL=$(nproc) python3 -m pip install -q --no-build-isolation --no-deps --no-compile --target $S --upgrade -Cbuild-dir=build/gpu -Ccmake.define.CMAKE_CUDA_ARCHITECTURES=90 . > $OUT/build.log 2>&1 || { tail -40 $OUT/build.log; exit 1; }; echo "build: $(( $(date +%s) - t0 )) s"
fi
python3 -c "import tarfile; tarfile.open('.oidn/pyoidn.tar.xz').extractall('$O', filter='tar')"
python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target $O .oidn/*.whl
export LD_LIBRARY_PATH=$L PYTHONPATH=$S:$O
nvidia-smi --query-gpu=name --format=csv,noheader
timeout ${TEST_TIMEOUT:-120} python3 -m pytest -q -p no:cacheprovider tests/test_denoise.py tests/test_session.py 2>&1 | tail -3 || true
PYTHONUNBUFFERED=1 timeout ${FRAMES_TIMEOUT:-240} python3 bench/realtime_frames.py "$@"
