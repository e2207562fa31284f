#!/usr/bin/env bash
# rtsss.sh - set up (only what is missing) and run rtsss.
#
#   ./rtsss.sh render [ARGS...]   render the bundled default scene (or SCENE)
#   ./rtsss.sh test [PYTEST...]   run the test suite
#   ./rtsss.sh setup              only install what is missing
#   ./rtsss.sh [ARGS...]          any other rtsss command, e.g. ./rtsss.sh info SCENE
#
# First run on a fresh Debian 12: installs the system packages (compiler,
# CMake, Ninja, Python, Embree 3, TBB) with apt, creates .venv, installs the
# Python dependencies and builds the package. Later runs check each step in
# well under a second and rebuild (incrementally) only when sources changed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV="${RTSSS_VENV:-$ROOT/.venv}"
APT_PACKAGES=(g++ cmake ninja-build python3 python3-venv python3-dev libembree-dev libtbb-dev)
PY_DEPS=("numpy>=1.22" "trimesh>=4.0" "OpenEXR>=3.2" "Pillow>=9" "flip-evaluator>=1.5" "pyoidn>=2.4" "tqdm>=4" "ray>=2.9"
         "nanobind>=2.0" "scikit-build-core>=0.9" "pytest>=7" "scipy>=1.8" "iadpython==0.5.3"
         "mitsuba==3.9.1" "pygltflib>=1.16")

log() { printf '[rtsss] %s\n' "$*" >&2; }

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
    log "need root to run: $*"; exit 1; fi
}

setup_system() {
  local missing=()
  for p in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    log "installing system packages: ${missing[*]}"
    as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

python_ok() {  # a Python >= 3.9 with venv and development headers
  "$1" - <<'PY' 2>/dev/null
import os, sys, sysconfig, venv, ensurepip
assert sys.version_info >= (3, 9)
assert os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h"))
PY
}

setup_venv() {
  if [ ! -x "$VENV/bin/python" ]; then
    local py="${PYTHON:-python3}"
    command -v "$py" >/dev/null && python_ok "$py" || py=/usr/bin/python3
    log "creating virtual environment $VENV with $("$py" --version)"
    "$py" -m venv "$VENV"
  fi
  local want have=""
  want="$(printf '%s\n' "${PY_DEPS[@]}" | sha1sum | cut -c1-16)"
  [ -f "$VENV/.rtsss-deps" ] && have="$(cat "$VENV/.rtsss-deps")"
  if [ "$want" != "$have" ]; then
    log "installing Python dependencies"
    "$VENV/bin/python" -m pip install -q --upgrade pip
    "$VENV/bin/python" -m pip install -q "${PY_DEPS[@]}"
    echo "$want" > "$VENV/.rtsss-deps"
  fi
}

source_hash() {
  (cd "$ROOT" && find CMakeLists.txt pyproject.toml include src python -type f \
      -not -path '*/__pycache__/*' -not -name '*.pyc' -print0 | sort -z | xargs -0 sha1sum | sha1sum | cut -c1-16)
}

setup_package() {
  local want have=""
  want="$(source_hash)"
  [ -f "$VENV/.rtsss-build" ] && have="$(cat "$VENV/.rtsss-build")"
  if [ "$want" != "$have" ]; then
    log "building rtsss (incremental; first build takes a minute or two)"
    (cd "$ROOT" && CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)}" \
       "$VENV/bin/python" -m pip install -q --no-build-isolation --no-deps .)
    echo "$want" > "$VENV/.rtsss-build"
  fi
}

setup() { setup_system; setup_venv; setup_package; }

cmd="${1:-render}"
[ $# -gt 0 ] && shift
case "$cmd" in
  setup) setup ;;
  test)
    setup
    cd "$ROOT"
    exec "$VENV/bin/python" -m pytest "$@"
    ;;
  *)
    setup
    # In the caller's directory: relative paths (a scene, a mesh, -o) are the caller's, as with any command.
    exec "$VENV/bin/python" -m rtsss.cli "$cmd" "$@"
    ;;
esac
