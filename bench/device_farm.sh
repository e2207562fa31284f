#!/usr/bin/env bash
# bench/device_farm.sh - on the device machine, from the repository root: the farm's scaling (issue 14,
# docs/farm.md "Scaling"): bench/farm_scaling.py on the CPU with 1-16 workers of one thread against one
# process on every core, then one GPU render against the farm with one GPU per task. Builds rtsss with CUDA
# unless this machine already has that build (bench/device_ab.sh, device_frames.sh). Carry (about 50 MiB):
# .devo (devdeb.tar.xz only: the Debian Embree/TBB packages), .whl, .ray (ray.tar.xz from
# bench/strip_ray_wheel.py: Ray 2.61 stripped, with its dependencies, as a site-packages tree).
# Env: WORKERS (1,2,4,8,16), CPU_ARGS (--size 256 --spp 128 --batches-per-worker 2), GPU_ARGS (--size 1024
# --spp 512: 12 s in one process on an H200, so that each task's scene load and CUDA context, about a second,
# do not swamp it as they did at 512^2 x 256 spp, 1.5 s), CPU_TIMEOUT (240 s; 1-16 workers at 256 spp ran past
# 200 s), GPU_TIMEOUT (120 s); the whole run ends within about 560 s.
set -eo pipefail; R=$PWD; . bench/device_env.sh; Y=/tmp/ray-site
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
dev_ensure_build .devo/devdeb.tar.xz
t0=$(date +%s); rm -rf $Y; mkdir -p $Y
dev_untar .ray/ray.tar.xz $Y
python3 -m compileall -q -j0 $Y $S > /dev/null || true   # each of Ray's processes would compile its modules again
export LD_LIBRARY_PATH=$L PYTHONPATH=$S:$Y RAY_USAGE_STATS_ENABLED=0 PYTHONUNBUFFERED=1
python3 -c "import ray, rtsss, sys; print(f'ray {ray.__version__}, rtsss {rtsss.__version__}, python {sys.version.split()[0]}')"
echo "ray unpacked: $(( $(date +%s) - t0 )) s; $(nproc) cores; /dev/shm: $(df -h /dev/shm | awk 'NR==2 {print $4}') free"
rc=0
timeout -k 10 ${CPU_TIMEOUT:-240} python3 bench/farm_scaling.py --workers ${WORKERS:-1,2,4,8,16} ${CPU_ARGS:---size 256 --spp 128 --batches-per-worker 2} --json $OUT/farm_cpu.json || { rc=$?; echo "farm_scaling.py (cpu): exit $rc"; }
timeout -k 10 ${GPU_TIMEOUT:-120} python3 bench/farm_scaling.py --device cuda ${GPU_ARGS:---size 1024 --spp 512} --json $OUT/farm_gpu.json || { rc=$?; echo "farm_scaling.py (cuda): exit $rc"; }
tar czf $OUT/ray-logs.tgz -C /tmp/ray/session_latest logs 2>/dev/null || true
exit $rc
