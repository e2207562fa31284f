#!/usr/bin/env bash
# bench/sanitize.sh - the C++ core under AddressSanitizer and UndefinedBehaviorSanitizer (issue 11).
# Builds the package with -DRTSSS_SANITIZE=ON into its own folder (the normal install is untouched), then
# runs, with libasan preloaded into Python: the render, limits and hardening tests, and a fuzz campaign.
# Any ASan error or UB report aborts the process and fails the run. Usage, from the repository root:
#     bash bench/sanitize.sh [MUTANTS]        (default 400 scene + 100 file mutants)
set -eo pipefail
R=$(cd "$(dirname "$0")/.." && pwd); V=${RTSSS_VENV:-$R/.venv}; T=${TMPDIR:-/tmp}/rtsss-asan
N=${1:-400}
mkdir -p "$T"
(cd "$R" && "$V/bin/python" -m pip install -q --no-build-isolation --no-deps --target "$T" --upgrade \
    -Cbuild-dir=build/asan -Ccmake.define.RTSSS_SANITIZE=ON -Ccmake.build-type=RelWithDebInfo .)
# libstdc++ preloaded with libasan: Python itself does not link it, and ASan's __cxa_throw interceptor
# then finds no real __cxa_throw ("CHECK failed: asan_interceptors.cpp:320") at the first C++ exception.
ASAN_LIB=$(${CXX:-g++} -print-file-name=libasan.so); STDCXX=$(${CXX:-g++} -print-file-name=libstdc++.so)
export LD_PRELOAD="$ASAN_LIB $STDCXX" ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:halt_on_error=1 \
       UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 PYTHONPATH="$T"
cd "$R"
"$V/bin/python" -c "import rtsss, rtsss._core; print('rtsss', rtsss.__version__, 'from', rtsss.__file__)"
"$V/bin/python" -m pytest -q -p no:cacheprovider -x tests/test_render.py tests/test_limits.py tests/test_hardening.py \
    tests/test_scene_geometry.py tests/test_transport.py
"$V/bin/python" tests/fuzz/fuzz.py --scenes "$N" --files $((N / 4)) --workers "$(nproc)" --timeout 300 \
    --out out/fuzz-asan
