#!/usr/bin/env bash
# bench/device_frames.sh - on the device machine, from the repository root: clean real-time frames
# (bench/realtime_frames.py: a Session's accumulated frames raw and denoised by OIDN's CUDA device against a
# converged render, and the denoiser's time). Builds rtsss with CUDA unless this machine already has that
# build from bench/device_ab.sh. Carry (60 MiB): .devo (devdeb.tar.xz only: the Debian Embree/TBB packages),
# .whl, .devassets, .oidn (pyoidn.tar.xz: pyoidn 2.5.1 without its SYCL/HIP devices, and the cffi/pycparser
# cp312 wheels).
set -eo pipefail; R=$PWD; . bench/device_env.sh; O=/tmp/oidn-site; mkdir -p $O
export RTSSS_ASSETS=$R/.devassets
dev_ensure_build .devo/devdeb.tar.xz
dev_untar .oidn/pyoidn.tar.xz $O
dev_wheels $O .oidn/*.whl
export LD_LIBRARY_PATH=$L PYTHONPATH=$S:$O
nvidia-smi --query-gpu=name --format=csv,noheader
timeout ${TEST_TIMEOUT:-120} python3 -m pytest -q -p no:cacheprovider tests/test_denoise.py tests/test_session.py 2>&1 | tail -3 || true
PYTHONUNBUFFERED=1 timeout ${FRAMES_TIMEOUT:-240} python3 bench/realtime_frames.py "$@"
