#!/usr/bin/env bash
# bench/device_variants.sh - on the device machine, from the repository root: one lease that compares
#   * the landed commit (unpacked in .baseline) and this tree: the GPU tests, and bench/frame_ab.py's frames;
#   * this tree with extra render options: OPTION_SETS, JSON objects separated by ';' (bench_gpu.py's
#     RTSSS_BENCH_OPTIONS), each one's frames and query counts;
#   * build variants of this tree: VARIANTS, space-separated NAME=FLAGS, FLAGS the backend's extra nvcc flags
#     (CMake's RTSSS_CUDA_FLAGS, a ;-list), each built beside the others, tested (VARIANT_TESTS: a pytest -k
#     expression over TESTS) and timed.
# BASE2 (a folder holding another commit, git archive'd as .baseline is) is built and A/B-timed against the tree
# too. Every build runs at once (the backend's two CUDA files each take one core for a minute or two). Carry: .dev,
# .whl, .devassets, .baseline (as bench/device_ab.sh). Example (the fourteenth session's run):
#   VARIANTS="fmad_off=--fmad=false" VARIANT_TESTS=wide_bvh SANITIZE=1 \
#   OPTION_SETS='{"gap_detour": false};{"interface": "dielectric"}' bash bench/device_variants.sh
set -eo pipefail; R=$PWD; . bench/device_env.sh; B=/tmp/rtsss-base; mkdir -p $B
dev_debs .dev/devdeb.tar.xz; export RTSSS_ASSETS=$R/.devassets
dev_wheels $S .whl/*.whl .dev/mitsuba-wheels/*.whl
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader; nvcc --version | tail -1
t0=$(date +%s)
(cd .baseline && dev_build $B /tmp/build-base $OUT/base_build.log 4 || echo "baseline build failed") &
# BASE2=DIR: one more commit unpacked in DIR (carried), built too and timed against this tree as well.
[ -z "$BASE2" ] || { mkdir -p /tmp/rtsss-base2; (cd "$BASE2" && dev_build /tmp/rtsss-base2 /tmp/build-base2 $OUT/base2_build.log 4 ||
                     echo "second baseline build failed") & }
for v in $VARIANTS; do
  name=${v%%=*}; flags=${v#*=}; mkdir -p /tmp/rtsss-var-$name
  (dev_build /tmp/rtsss-var-$name /tmp/build-var-$name $OUT/var_$name.log 4 "-Ccmake.define.RTSSS_CUDA_FLAGS=$flags" ||
     echo "variant $name build failed") &
done
dev_build_tree
wait
echo "builds: $(( $(date +%s) - t0 )) s"
export LD_LIBRARY_PATH=$L PYTHONPATH=$S
TESTS=${TESTS:-tests/test_cuda.py}
timeout ${TEST_TIMEOUT:-150} python3 -m pytest -q -p no:cacheprovider $TESTS > $OUT/tests.log 2>&1 || true; tail -4 $OUT/tests.log
for v in $VARIANTS; do
  name=${v%%=*}
  PYTHONPATH=/tmp/rtsss-var-$name:$S timeout 90 python3 -m pytest -q -p no:cacheprovider $TESTS -k "${VARIANT_TESTS:-cuda}" \
    > $OUT/var_${name}_tests.log 2>&1 || true
  echo "variant $name tests: $(tail -1 $OUT/var_${name}_tests.log)"
done
python3 bench/frame_ab.py --base $B:$S --new $S --rounds ${ROUNDS:-1} --logs $OUT || true
[ -z "$BASE2" ] || { mkdir -p $OUT/base2; python3 bench/frame_ab.py --base /tmp/rtsss-base2:$S --new $S --rounds ${ROUNDS:-1} --logs $OUT/base2 || true; }
show() { { grep -E "_(frame_ms|rays_split_closest_shadow_probe|rays_per_pixel) \|" "$1" || tail -3 "$1"; } |
         sed -E 's/^\| //; s/ \| /=/; s/ \|$//; s/_frame_ms//' | tr '\n' ' '; echo; }
IFS=';' read -ra SETS <<< "${OPTION_SETS:-}"
i=0
for o in "${SETS[@]}"; do
  i=$((i + 1)); f=$OUT/frames_set${i}_$(echo "$o" | tr -cd 'a-z_').log  # (the index: sets differing in numbers only)
  RTSSS_BENCH_OPTIONS="$o" timeout 90 python3 bench/bench_gpu.py --frames-only > "$f" 2>&1 || true
  echo "tree $o:"; show "$f"
done
for f in $OUT/frames_base*.log $OUT/frames_new*.log; do [ -f "$f" ] && { echo "(frame_ab's $(basename $f)):"; show "$f"; }; done
for v in $VARIANTS; do
  name=${v%%=*}
  PYTHONPATH=/tmp/rtsss-var-$name:$S timeout 90 python3 bench/bench_gpu.py --frames-only > $OUT/var_${name}_frames.log 2>&1 || true
  echo "variant $name:"; show $OUT/var_${name}_frames.log
done
# SANITIZE=1: bench/device_sanitize.py under compute-sanitizer, for the tree and each variant whose frames failed
# with a CUDA error.
if [ -n "$SANITIZE" ]; then
  CS=$(command -v compute-sanitizer || ls /usr/local/cuda*/bin/compute-sanitizer 2>/dev/null | head -1 || true)
  [ -n "$CS" ] || echo "no compute-sanitizer"
  runs="$S=$OUT/frames_new1.log"
  for v in $VARIANTS; do runs="$runs /tmp/rtsss-var-${v%%=*}:$S=$OUT/var_${v%%=*}_frames.log"; done
  for r in $runs; do
    p=${r%%=*}; log=${r#*=}
    [ -n "$CS" ] && grep -q "CUDA:" "$log" 2>/dev/null || continue
    echo "sanitize $p:"
    PYTHONPATH=$p timeout 150 $CS --print-limit 5 python3 bench/device_sanitize.py 2>&1 |
      grep -v "Saved host backtrace\|Host Frame\|^=========     in " | head -40 || true
  done
fi
