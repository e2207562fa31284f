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
# Optional build variants, e.g. RTSSS_GPU_VARIANTS="RTSSS_CUDA_MAXRREGCOUNT=128 RTSSS_CUDA_MAXRREGCOUNT=168":
# each is built (in parallel with the main build) into its own
# folder and timed on the frame benchmark only, after the main run.
pids=()
for v in ${RTSSS_GPU_VARIANTS:-}; do
  tag=$(echo "$v" | tr -c 'A-Za-z0-9\n' '_')
  mkdir -p "/tmp/rtsss-variant-$tag"
  [ -n "${RTSSS_WHEELS:-}" ] && python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target "/tmp/rtsss-variant-$tag" "$RTSSS_WHEELS"/*.whl
  ( python3 -m pip install -q --no-build-isolation --no-deps --no-compile --target "/tmp/rtsss-variant-$tag" --upgrade \
      -Cbuild-dir="build/gpu-$tag" -Ccmake.define.CMAKE_CUDA_ARCHITECTURES=90 -Ccmake.define."$v" . \
      > "/tmp/rtsss-variant-$tag.log" 2>&1 ) &
  pids+=($!)
done
# The previously landed commit (bench/LANDED; RTSSS_BASE_REF overrides), from a git worktree, built beside
# this tree: bench/frame_ab.py times both in this run and fails on unexplained slowdowns.
BASE_REF="${RTSSS_BASE_REF:-$(sed -n 's/^\([0-9a-f]\{7,40\}\).*/\1/p' bench/LANDED | head -1)}"
BASE_SITE=/tmp/rtsss-base
if [ -n "$BASE_REF" ] && git rev-parse --verify -q "$BASE_REF^{commit}" > /dev/null; then
  rm -rf /tmp/rtsss-base-src && git worktree add -f --detach /tmp/rtsss-base-src "$BASE_REF" > /dev/null
  ( cd /tmp/rtsss-base-src && CMAKE_BUILD_PARALLEL_LEVEL=$(( $(nproc) / 2 + 1 )) python3 -m pip install -q \
      --no-build-isolation --no-deps --no-compile --target "$BASE_SITE" --upgrade -Cbuild-dir=/tmp/rtsss-base-build \
      -Ccmake.define.CMAKE_CUDA_ARCHITECTURES=90 . > /tmp/rtsss-base.log 2>&1 ) &
  pids+=($!)
else
  echo "no baseline: $BASE_REF is not a commit of this clone (set RTSSS_BASE_REF)"; BASE_REF=""
fi
t0=$(date +%s)
CMAKE_BUILD_PARALLEL_LEVEL=$(nproc) python3 -m pip install -q --no-build-isolation --no-deps --no-compile \
  --target "$SITE" --upgrade -Cbuild-dir=build/gpu -Ccmake.define.CMAKE_CUDA_ARCHITECTURES=90 .
echo "build: $(( $(date +%s) - t0 )) s"
for p in "${pids[@]}"; do wait "$p" || echo "variant build failed (see /tmp/rtsss-variant-*.log)"; done
export PYTHONPATH="$SITE:${PYTHONPATH:-}"
cd /tmp && python3 -c "import rtsss, rtsss._core as c; print('rtsss', rtsss.__version__, 'cuda', c.cuda_available())"
# The GPU tests of the suite (parity, hits, nvcc header check), where pytest is installed.
if python3 -c "import pytest" 2>/dev/null; then
  cd "$ROOT" && python3 -m pytest -q -p no:cacheprovider tests/test_cuda.py tests/test_bvh.py tests/test_compile.py 2>&1 | tail -8 || true
fi
cd "$ROOT" && PYTHONUNBUFFERED=1 python3 bench/bench_gpu.py ${RTSSS_GPU_BENCH_ARGS:-}
status=0
if [ -n "$BASE_REF" ]; then
  echo "== frames: $BASE_REF (landed) against this tree, alternately"
  PYTHONPATH="$BASE_SITE:${PYTHONPATH}" python3 -c "import rtsss" 2>/dev/null || tail -5 /tmp/rtsss-base.log
  python3 bench/frame_ab.py --base "$BASE_SITE:$SITE" --new "$SITE" --rounds "${RTSSS_AB_ROUNDS:-2}" || status=1
fi
for v in ${RTSSS_GPU_VARIANTS:-}; do
  tag=$(echo "$v" | tr -c 'A-Za-z0-9\n' '_')
  echo "== variant $v"
  tail -3 "/tmp/rtsss-variant-$tag.log"
  PYTHONPATH="/tmp/rtsss-variant-$tag" PYTHONUNBUFFERED=1 python3 bench/bench_gpu.py --frames-only || true
done
exit $status
