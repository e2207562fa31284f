#!/usr/bin/env bash
# bench/device_check.sh - the shortest useful device run: build this tree with CUDA and run the GPU tests
# (CPU/GPU parity of every kernel, screen-space lookups, adaptive sampling, the GPU Session); no timings (a
# timed run builds the landed commit beside it: bench/device_ab.sh). Carry: .devo (devdeb.tar.xz), .whl.
set -eo pipefail; . bench/device_env.sh
dev_ensure_build .devo/devdeb.tar.xz
export LD_LIBRARY_PATH=$L PYTHONPATH=$S
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
timeout ${TEST_TIMEOUT:-180} python3 -m pytest -q -p no:cacheprovider ${TESTS:-tests/test_cuda.py tests/test_session.py tests/test_screen_space.py} 2>&1 | tail -25
