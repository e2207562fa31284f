#!/usr/bin/env bash
# bench/nvcc_check.sh [TREE] - without a GPU: compiles TREE's CUDA backend (default: this tree) for sm_90 as
# the build does (C++17, fast math, 128 registers) and prints every kernel's registers and stack (spill) per
# thread from ptxas, the first sign of a slowdown that a device run then measures (bench/RESULTS.md).
# Needs an nvcc: on PATH, or $NVCC (the pip wheels nvidia-cuda-nvcc, -runtime, -cccl, -crt and nvidia-nvvm
# 13.x unpacked into one folder give one: nvidia/cu13/bin/nvcc).
set -euo pipefail
TREE="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
NVCC="${NVCC:-$(command -v nvcc || true)}"
[ -n "$NVCC" ] || { echo "no nvcc (set NVCC)"; exit 2; }
# Each translation unit of the backend (trees before the wide BVH have render_cuda.cu alone), side by side; the
# logs of an earlier tree's other units removed first.
rm -f /tmp/nvcc_check_*.cu.log /tmp/nvcc_check_*.cu.o
pids=()
for cu in "$TREE"/src/cuda/*.cu; do
  "$NVCC" -c "$cu" -o "/tmp/nvcc_check_$(basename "$cu").o" -std=c++17 --expt-relaxed-constexpr --use_fast_math \
    -maxrregcount=128 -arch=sm_90 -I"$TREE/include" -I"$TREE/src" -Xptxas -v > "/tmp/nvcc_check_$(basename "$cu").log" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || { cat /tmp/nvcc_check_*.log | grep -m 20 -i "error"; echo "nvcc failed (/tmp/nvcc_check_*.log)"; exit 1; }; done
cat /tmp/nvcc_check_*.cu.log > /tmp/nvcc_check.log
cat /tmp/nvcc_check.log |
  awk '/Compiling entry function/ { match($0, /render_pass[A-Za-z0-9_]*|screen_pass[A-Za-z0-9_]*|count_pass[A-Za-z0-9_]*/);
                                    k = substr($0, RSTART, RLENGTH) }
       /Used [0-9]+ registers/ && k != "" { match($0, /Used [0-9]+ registers/); r = substr($0, RSTART + 5, RLENGTH - 15);
                                    s = "0"; if (match($0, /[0-9]+ bytes cumulative stack/)) s = substr($0, RSTART, RLENGTH - 23);
                                    printf "%-72s %4s registers %6s bytes stack\n", k, r, s; k = "" }' |
  sed -E "s/^(screen_pass[A-Za-z0-9_]*)CountingTracer[A-Za-z0-9_]*/\1 (counted)/;
          s/INS0_9WithGlassINS0_6MethodILb([01])ELb([01])EE[A-Za-z0-9_]*/<WithGlass<Method<\1,\2>>>/;
          s/INS0_9WithGlassINS0_10(RandomWalk|RtxcrStudy)E[A-Za-z0-9_]*/<WithGlass<\1>>/;
          s/INS0_6MethodILb([01])ELb([01])EE[A-Za-z0-9_]*/<Method<\1,\2>>/; s/INS0_10(RandomWalk|RtxcrStudy)E[A-Za-z0-9_]*/<\1>/"
# The device functions ptxas kept as calls (its "Function properties" lines, the kernels' own left out), one line
# each with its policy and the number of tracer instantiations: where the call boundaries of the rough kernels fall
# decides 13-34% of a traced frame (bench/RESULTS.md, the nineteenth session), so a change that moves one shows here.
echo "functions left as calls (policy: count over the tracers):"
CPPFILT="$(command -v c++filt || true)"
[ -n "$CPPFILT" ] || echo "  (no c++filt: the names below are mangled, and counted one per instantiation)"
grep -h "Function properties for" /tmp/nvcc_check_*.cu.log | sed -E 's/.*Function properties for //' |
  { if [ -n "$CPPFILT" ]; then "$CPPFILT"; else cat; fi; } |
  { grep -v -E "^(void )?rtsss::render::gpu::[a-z_]+(<|\(|$)" || true; } |  # (the kernels; none kept: no lines)
  sed -E 's/\(.*//; s/^(.* )?rtsss::render::([a-z_]+)$/\2/' |
  sed -E 's/^.* rtsss::render::([a-z_]+)<.*(WithGlass<rtsss::render::)(Method<(true|false), (true|false)>|RandomWalk|RtxcrStudy).*/\1 WithGlass<\3>/' |
  sed -E 's/^.* rtsss::render::([a-z_]+)<.*(Method<(true|false), (true|false)>|RandomWalk|RtxcrStudy).*/\1 \2/' |
  sed -E 's/Method<true, /Method<1,/; s/Method<false, /Method<0,/; s/,true>/,1>/; s/,false>/,0>/' | sort | uniq -c |
  awk '{ printf "  %-28s %-14s x%s\n", $2, $3, $1 }'
