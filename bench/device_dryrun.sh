#!/usr/bin/env bash
# bench/device_dryrun.sh SCRIPT CARRY... - runs a device script (bench/device_*.sh) on this machine, without
# a GPU, as the device machine would, so that its unpacking, installs and builds are known to work before
# device time is spent on it; its GPU steps then fail here ("no CUDA device"), which is all they can do.
#   bash bench/device_dryrun.sh bench/device_frames.sh .devo .whl .devassets .oidn
# What it sets up, as the device has it: a copy of the tracked tree and the CARRY folders in /tmp/devsim
# ($OUT = /tmp/devsim/out); Python 3.12 with the device's packages (numpy, scipy, pytest, nanobind,
# scikit-build-core, Pillow) in a venv made once in /tmp/devpy from $PY312 (default python3.12; needs the
# package registry once); nvcc from $NVCC_DIR (default /tmp/cu13/nvidia/cu13: the pip wheels named in
# bench/nvcc_check.sh, unpacked into one folder); nvidia-smi faked where there is none. Other environment
# variables (SKIP_MITSUBA=1, ROUNDS=1, ...) pass through to the script.
set -euo pipefail
[ $# -ge 1 ] || { sed -n 2,12p "$0"; exit 2; }
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"; SCRIPT=$1; shift
SIM=/tmp/devsim; NVCC_DIR=${NVCC_DIR:-/tmp/cu13/nvidia/cu13}
[ -x "$NVCC_DIR/bin/nvcc" ] || { echo "no nvcc in $NVCC_DIR/bin (set NVCC_DIR; bench/nvcc_check.sh says how to get one)"; exit 2; }
# CMake's FindCUDAToolkit looks for libcudart.so, which the runtime wheel ships only as libcudart.so.13.
[ -e "$NVCC_DIR/lib/libcudart.so" ] || ln -s "$(cd "$NVCC_DIR/lib" && ls libcudart.so.* | head -1)" "$NVCC_DIR/lib/libcudart.so"
if [ ! -x /tmp/devpy/bin/python3 ]; then
  "${PY312:-python3.12}" -m venv /tmp/devpy
  /tmp/devpy/bin/pip install -q numpy scipy pytest nanobind scikit-build-core pillow
fi
mkdir -p /tmp/devsim-bin
command -v nvidia-smi > /dev/null || printf '#!/bin/sh\necho "no GPU (bench/device_dryrun.sh)"\n' > /tmp/devsim-bin/nvidia-smi
chmod +x /tmp/devsim-bin/* 2>/dev/null || true
rm -rf "$SIM"; mkdir -p "$SIM/out"
(cd "$ROOT" && git ls-files -z -co --exclude-standard | tar --null -T - -cf - | tar -xf - -C "$SIM")
for c in "$@"; do cp -r "$ROOT/$c" "$SIM/"; done
cd "$SIM" && PATH=/tmp/devsim-bin:/tmp/devpy/bin:$NVCC_DIR/bin:$PATH CUDAToolkit_ROOT=$NVCC_DIR OUT=$SIM/out \
  bash "$SCRIPT"
