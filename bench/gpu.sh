#!/usr/bin/env bash
# bench/gpu.sh - on a machine with an NVIDIA GPU and nvcc: build rtsss with the
# CUDA backend, check CPU/GPU parity and time the GPU benchmarks; prints a
# table last (bench/bench_gpu.py).
#
# Needs Embree 3 / TBB (system packages, or unpacked Debian packages in
# $RTSSS_DEB_ROOT) and the Python dependencies (installed, or wheels in
# $RTSSS_WHEELS). Set RTSSS_ASSETS to a folder holding lps_head.obj and
# stanford_dragon_100k.ply for the mesh benchmarks.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
SITE="${RTSSS_SITE:-/tmp/rtsss-site}"
mkdir -p "$SITE"
if [ -n "${RTSSS_DEB_ROOT:-}" ]; then
  export CMAKE_PREFIX_PATH="$RTSSS_DEB_ROOT/usr:${CMAKE_PREFIX_PATH:-}"
  export LD_LIBRARY_PATH="$RTSSS_DEB_ROOT/usr/lib/x86_64-linux-gnu:${LD_LIBRARY_PATH:-}"
  export CPATH="$RTSSS_DEB_ROOT/usr/include:${CPATH:-}"
fi
if [ -n "${RTSSS_WHEELS:-}" ]; then
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target "$SITE" "$RTSSS_WHEELS"/*.whl
fi
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader
nvcc --version | tail -1
t0=$(date +%s)
CMAKE_BUILD_PARALLEL_LEVEL=$(nproc) python3 -m pip install -q --no-build-isolation --no-deps --no-compile \
  --target "$SITE" --upgrade -Cbuild-dir=build/gpu -Ccmake.define.CMAKE_CUDA_ARCHITECTURES=90 .
echo "build: $(( $(date +%s) - t0 )) s"
export PYTHONPATH="$SITE:${PYTHONPATH:-}"
cd /tmp && python3 -c "import rtsss, rtsss._core as c; print('rtsss', rtsss.__version__, 'cuda', c.cuda_available())"
cd "$ROOT" && PYTHONUNBUFFERED=1 python3 bench/bench_gpu.py
