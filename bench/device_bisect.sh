#!/usr/bin/env bash
# bench/device_bisect.sh DIR... - on the device machine, from the repository root: builds every DIR (a commit
# git archive'd into a carried folder, as .baseline is: bench/device_carry.sh, or `git archive C | tar -x -C DIR`)
# at once, then times each with bench/frames_quick.py in one lease ($QUICK: its arguments), printing which build
# (its .commit) each line is of: where a slowdown between two landed commits came in. Carry .devo (or .dev),
# .whl, .devassets and the folders.
set -eo pipefail; . bench/device_env.sh
dev_debs "$( [ -f .devo/devdeb.tar.xz ] && echo .devo/devdeb.tar.xz || echo .dev/devdeb.tar.xz )"
export RTSSS_ASSETS=$PWD/.devassets
dev_wheels $S .whl/*.whl
nvidia-smi --query-gpu=name --format=csv,noheader
t0=$(date +%s); i=0
for d in "$@"; do
  i=$((i + 1)); mkdir -p /tmp/bisect-$i
  (cd "$d" && dev_build /tmp/bisect-$i /tmp/bisect-build-$i $OUT/bisect_$i.log 4 || echo "$d: build failed") &
done
wait
echo "builds: $(( $(date +%s) - t0 )) s"
export LD_LIBRARY_PATH=$L
for round in 1 2; do
  i=0
  for d in "$@"; do
    i=$((i + 1))
    echo "== $(cat "$d/.commit" 2>/dev/null || echo "$d") (round $round)"
    PYTHONPATH=/tmp/bisect-$i:$S timeout 120 python3 bench/frames_quick.py ${QUICK:---rounds 1} || true
  done
done
