#!/usr/bin/env bash
# One entry point for set-up, the main job and the test suite (README commands 1 and 2).
#   tools/dev.sh main   install packages if missing, build Release, run the main job
#   tools/dev.sh test   install packages if missing, build Release + ASan/UBSan, run all tests
#   tools/dev.sh build  install packages if missing, build Release only
# Idempotent: installed packages, configured build folders and built targets are reused.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
JOBS="${FIGURINE_JOBS:-2}"

PACKAGES=(
  cmake g++ ninja-build pkg-config git
  libgtest-dev libgmock-dev libbenchmark-dev
  libglm-dev nlohmann-json3-dev libtinygltf-dev libstb-dev
  libvulkan-dev mesa-vulkan-drivers vulkan-tools vulkan-validationlayers
  glslang-tools glslang-dev spirv-tools libglfw3-dev xvfb xauth
  libbullet-dev nodejs npm
)

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

install_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  # node/npm may come from elsewhere than Debian on some images; accept working binaries.
  if command -v node >/dev/null && command -v npm >/dev/null; then
    local kept=()
    for p in "${missing[@]}"; do [ "$p" = nodejs ] || [ "$p" = npm ] || kept+=("$p"); done
    missing=("${kept[@]+"${kept[@]}"}")
  fi
  if [ "${#missing[@]}" -gt 0 ]; then
    echo "== installing: ${missing[*]}"
    as_root apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
  if [ ! -d tools/node/node_modules/gltf-validator ]; then
    echo "== installing the glTF validator (npm)"
    (cd tools/node && npm ci --no-audit --no-fund --loglevel=error)
  fi
}

configure() {  # configure DIR [cmake args...]
  local dir="$1"; shift
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S . -B "$dir" -G Ninja "$@" >/dev/null
  fi
}

build_release() {
  configure build/release -DCMAKE_BUILD_TYPE=Release
  cmake --build build/release -j "$JOBS"
}

build_asan() {
  # The CPU modules (core, avatar, cloth) and their tests under ASan + UBSan.
  configure build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFIGURINE_SANITIZE=ON \
    -DFIGURINE_BUILD_ENGINE=OFF
  cmake --build build/asan -j "$JOBS"
}

run_main() {
  "$ROOT/tools/main_job.sh" "$ROOT/build/release"
}

run_tests() {
  echo "== tests (Release)"
  local rc=0
  ctest --test-dir build/release --output-on-failure -j "$JOBS" || rc=1
  echo "== tests (ASan + UBSan, CPU modules)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build/asan --output-on-failure -j "$JOBS" || rc=1
  return $rc
}

case "${1:-}" in
  main) install_packages; build_release; run_main ;;
  test) install_packages; build_release; build_asan; run_tests ;;
  build) install_packages; build_release ;;
  *) echo "usage: tools/dev.sh main|test|build" >&2; exit 2 ;;
esac
