#!/usr/bin/env bash
# bench/device_carry.sh [WHAT...] - makes the ignored carry folders that the device scripts (bench/device_*.sh)
# unpack on a machine with no package registry, from this machine's Debian packages and PyPI. Each folder is
# skipped when it is already there (delete it to remake it). WHAT: any of devo dev whl devassets baseline oidn
# ray (default: devo dev whl devassets baseline, what device_ab.sh and device_check.sh need).
#   .devo/devdeb.tar.xz   Debian's Embree 3 and TBB packages (runtime and -dev), unpacked under .devdeb/root
#   .dev/                 the same devdeb.tar.xz, and mitsuba-wheels/: Mitsuba 3.9.1 and drjit 1.5.0 for cp312
#                         stripped by bench/strip_mitsuba_wheel.py
#   .whl/                 the cp312 wheels pip would fetch that the device lacks (trimesh, OpenEXR, flip-evaluator)
#   .devassets/           the meshes and the HDR map of $RTSSS_ASSETS (default ../shared/assets)
#   .baseline/            the commit named in bench/LANDED (or $BASELINE), unpacked (the A/B's other build)
#   .oidn/                pyoidn 2.5.1 without its SYCL/HIP libraries (pyoidn.tar.xz), cffi and pycparser wheels
#   .ray/ray.tar.xz       Ray 2.61 stripped by bench/strip_ray_wheel.py
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"; cd "$ROOT"
PY=${PYTHON:-python3}; TMP=${TMPDIR:-/tmp}/rtsss-carry; mkdir -p "$TMP"
pipdl() { "$PY" -m pip download -q --only-binary=:all: --python-version 3.12 --platform manylinux2014_x86_64 \
  --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 --implementation cp --no-deps "$@"; }
xz_tar() {  # $1: output .tar.xz (absolute), $2: what to pack, relative to the current folder
  "$PY" -c "import sys, tarfile; t = tarfile.open(sys.argv[1], 'w:xz', preset=9); t.add(sys.argv[2]); t.close()" "$1" "$2"
}
devdeb() {  # $1: output devdeb.tar.xz
  [ -f "$1" ] && return 0
  local d=$TMP/debs; rm -rf "$d"; mkdir -p "$d/.devdeb/root"
  (cd "$d" && apt-get download -q libembree3-3 libembree-dev libtbb12 libtbb-dev libtbbmalloc2 libtbbbind-2-5 \
    > /dev/null)
  for f in "$d"/*.deb; do dpkg -x "$f" "$d/.devdeb/root"; done
  rm -rf "$d/.devdeb/root/usr/share/doc" "$d/.devdeb/root/usr/share/man"
  mkdir -p "$(dirname "$1")"; (cd "$d" && xz_tar "$ROOT/$1" .devdeb)
  echo "$1: $(du -h "$1" | cut -f1)"
}
for w in ${@:-devo dev whl devassets baseline}; do
  case $w in
    devo) devdeb .devo/devdeb.tar.xz ;;
    dev) devdeb .dev/devdeb.tar.xz
      if ! ls .dev/mitsuba-wheels/mitsuba-*.whl > /dev/null 2>&1; then
        rm -rf "$TMP/mi"; mkdir -p "$TMP/mi"
        pipdl -d "$TMP/mi" mitsuba==3.9.1 drjit==1.5.0
        "$PY" bench/strip_mitsuba_wheel.py "$TMP"/mi/*.whl -o .dev/mitsuba-wheels
      fi ;;
    whl) ls .whl/trimesh-*.whl > /dev/null 2>&1 || { mkdir -p .whl; pipdl -d .whl trimesh OpenEXR flip-evaluator; }
      ls .whl ;;
    devassets) a=${RTSSS_ASSETS:-$ROOT/../shared/assets}
      [ -d .devassets ] || { [ -d "$a" ] && cp -r "$a" .devassets || echo "no assets in $a: .devassets not made"; } ;;
    baseline) c=${BASELINE:-$(cut -c1-7 bench/LANDED)}
      if [ "$(cat .baseline/.commit 2>/dev/null)" != "$c" ]; then
        rm -rf .baseline; mkdir .baseline; git archive "$c" | tar -x -C .baseline; echo "$c" > .baseline/.commit
      fi; echo ".baseline: $(cat .baseline/.commit)" ;;
    oidn) if [ ! -f .oidn/pyoidn.tar.xz ]; then
        rm -rf "$TMP/oidn" && mkdir -p "$TMP/oidn/site" .oidn
        pipdl -d "$TMP/oidn" pyoidn==2.5.1; pipdl -d .oidn cffi pycparser
        "$PY" -m zipfile -e "$TMP"/oidn/pyoidn-*.whl "$TMP/oidn/site"
        # Only the CPU and CUDA devices: no SYCL or HIP device, nor SYCL's Unified Runtime (libur_*, level zero,
        # libumf) and TBB's optional NUMA binders; the wheel's copies of one library under three names become links.
        find "$TMP/oidn/site" \( -name '*sycl*' -o -name '*hip*' -o -name 'libur_*' -o -name 'libumf*' \
             -o -name 'libtbbbind*' \) -name '*.so*' -delete
        for d in $(find "$TMP/oidn/site" -name 'libOpenImageDenoise_core.so*' -printf '%h\n' | sort -u); do
          (cd "$d" && for f in libtbb libOpenImageDenoise; do
             full=$(ls $f.so.*.* 2>/dev/null | grep -v _ | head -1) || true; [ -n "$full" ] || continue
             for n in $f.so $f.so.[0-9]*; do [ "$n" = "$full" ] || [ ! -f "$n" ] || ln -sf "$full" "$n"; done
           done)
        done
        (cd "$TMP/oidn/site" && xz_tar "$ROOT/.oidn/pyoidn.tar.xz" .)
      fi; du -sh .oidn ;;
    ray) [ -f .ray/ray.tar.xz ] || { pipdl -d "$TMP" ray==2.61.0; "$PY" bench/strip_ray_wheel.py \
        --wheel "$(ls "$TMP"/ray-2.61.0-*.whl | head -1)" -o .ray/ray.tar.xz; } ;;
    *) echo "unknown carry folder: $w (devo dev whl devassets baseline oidn ray)"; exit 2 ;;
  esac
done
du -shc .devo .dev .whl .devassets .baseline .oidn .ray 2>/dev/null || true
