#!/usr/bin/env bash
# bench/device_ab.sh - on the device machine, from the repository root: the working tree and the
# landed commit (unpacked in .baseline) built with CUDA side by side, the GPU tests, both timed
# alternately (bench_gpu.py --frames-only), then bench/speed_vs_mitsuba.py (SKIP_MITSUBA=1 skips it; ROUNDS=1 times each build once, SKIP_DIELECTRIC=1 skips the dielectric frames, SKIP_THINSLAB=1 the thin_slab-off frames, SKIP_SPLIT=1 the per-pass split, SKIP_LAYOUTS=1 the two BVH layouts' frames and rays; TESTS the GPU test files, default test_cuda, test_bvh, test_compile). Carry: .dev (devdeb.tar.xz:
# the Debian Embree/TBB packages unpacked and xz-packed; mitsuba-wheels/: cp312 mitsuba + drjit
# stripped by bench/strip_mitsuba_wheel.py), .whl, .devassets, .baseline (the landed commit of bench/LANDED, unpacked: git archive $(cut -c1-7 bench/LANDED) | tar -x -C .baseline).
set -eo pipefail; R=$PWD; . bench/device_env.sh; B=/tmp/rtsss-base; mkdir -p $B
dev_debs .dev/devdeb.tar.xz; export RTSSS_ASSETS=$R/.devassets
dev_wheels $S .whl/*.whl .dev/mitsuba-wheels/*.whl
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader; nvcc --version | tail -1
(cd .baseline && dev_build $B /tmp/build-base $OUT/base_build.log 8 || echo "baseline build failed") &
dev_build_tree
wait
export LD_LIBRARY_PATH=$L PYTHONPATH=$S
(cd /tmp && python3 -c "import rtsss, rtsss._core as c; print('rtsss', rtsss.__version__, 'cuda', c.cuda_available())")
timeout ${TEST_TIMEOUT:-200} python3 -m pytest -q -p no:cacheprovider ${TESTS:-tests/test_cuda.py tests/test_bvh.py tests/test_compile.py} > $OUT/tests.log 2>&1 || true; tail -4 $OUT/tests.log
# Both builds' frames, alternately; the ratio of every configuration, unexplained slowdowns > 3 % flagged.
python3 bench/frame_ab.py --base $B:$S --new $S --rounds ${ROUNDS:-2} --logs $OUT || true
# AB_DIELECTRIC=1: the same A/B behind the rough dielectric layer (the ProductionRough* kernels).
[ -z "$AB_DIELECTRIC" ] || { mkdir -p $OUT/dielectric; RTSSS_BENCH_OPTIONS='{"interface": "dielectric"}' python3 bench/frame_ab.py --base $B:$S --new $S --rounds ${ROUNDS:-2} --logs $OUT/dielectric || true; }
# The split of HEAD's cost by its switches (RTSSS_BENCH_OPTIONS: extra render options for the frames).
[ -n "$SKIP_THINSLAB" ] || RTSSS_BENCH_OPTIONS='{"thin_slab": false}' timeout 60 python3 bench/bench_gpu.py --frames-only > $OUT/frames_new_thinslab_off.log 2>&1 || true
[ -n "$SKIP_DIELECTRIC" ] || RTSSS_BENCH_OPTIONS='{"interface": "dielectric"}' timeout 60 python3 bench/bench_gpu.py --frames-only > $OUT/frames_new_dielectric.log 2>&1 || true
# The BVH layouts (bvh_layout), frames and ray rates, one after the other (SKIP_LAYOUTS=1 skips them).
[ -n "$SKIP_LAYOUTS" ] || for L in bvh2 cwbvh; do RTSSS_BVH_LAYOUT=$L timeout 120 python3 bench/bench_gpu.py --frames-and-rays > $OUT/layout_$L.log 2>&1 || true; grep -H "frame_ms |\|grays |\|local_bytes" $OUT/layout_$L.log | grep -v min_ms || true; done
[ -n "$SKIP_SPLIT" ] || timeout 150 python3 bench/bench_gpu.py --split > $OUT/split.log 2>&1 || true
{ grep -H "frame_ms |\|local_bytes" $OUT/frames_*.log | grep -v min_ms || true; }; [ -f $OUT/split.log ] && cat $OUT/split.log
[ -n "$SKIP_MITSUBA" ] && exit 0
PYTHONUNBUFFERED=1 timeout 170 python3 bench/speed_vs_mitsuba.py --out $OUT --scenes grey,chromatic --spp 16 --reps 3 > $OUT/speed.log 2>&1 || true
tail -20 $OUT/speed.log
