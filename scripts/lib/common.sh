# Shared by the scripts: the Debian packages the project needs, and one build function.
# shellcheck shell=bash

REYES_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
REYES_PACKAGES=(cmake ninja-build g++ pkg-config libembree-dev libopenexr-dev libimath-dev
  libtbb-dev libglm-dev libgtest-dev libcli11-dev nlohmann-json3-dev libstb-dev libosd-dev)
# The fuzzers and sanitizer builds: clang with libFuzzer and the sanitizer runtimes.
REYES_CLANG_PACKAGES=(clang-14 libclang-rt-14-dev)
# One instrumented build serves the ASan+UBSan suite and the fuzzers (scripts/sanitize, fuzz).
REYES_ASAN_DIR="${REYES_ASAN_DIR:-$REYES_ROOT/build-asan}"
REYES_ASAN_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1"

# Installs whatever of the given packages is missing (idempotent; needs root or sudo).
ensure_packages() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "[reyes] installing: ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

# Configures and builds into $1 (default build/); extra arguments go to cmake --build.
reyes_build() {
  local dir="${1:-$REYES_ROOT/build}"
  shift || true
  local werror=OFF
  [ -n "${CI:-}" ] && werror=ON
  cmake -S "$REYES_ROOT" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DREYES_WERROR=$werror >&2
  cmake --build "$dir" -j "$(nproc)" "$@" >&2
}
