# bundle: builds the GPU binaries here (no GPU needed) and packs everything a GPU run needs
# into .gpu-bundle/reyes-gpu.tar.xz (<= 64 MiB): bin/ (production build: reyes, the GPU
# tests), verify/bin/ (the same from a REYES_VERIFICATION_BUILD=ON build: strict IEEE on host
# and device), lib/ (the non-system shared libraries ldd finds: Embree, OpenEXR, oneTBB, ...).
# The fixtures travel with the working tree.
#
#   scripts/gpu bundle                 both builds
#   scripts/gpu bundle --no-verify     production build only
#   scripts/gpu bundle --old REV       also old/bin/reyes and old/verify/bin/reyes built from
#                                      commit REV, for scripts/compare-builds and a benchmark
#                                      against the old binary in the same GPU call
#   scripts/gpu bundle --old REV --old-production-only
#                                      REV's production build only (a benchmark baseline)
#
# With --old, the old binaries are taken from the current bundle when its old/COMMIT is REV:
# an old commit does not change, and rebuilding it from scratch costs ~20 min on 2 cores.
# Sourced by scripts/gpu (in $root, with the arguments after "bundle").
set -euo pipefail
shopt -s nullglob
export PATH=/usr/local/cuda/bin:$PATH
jobs=${JOBS:-$(nproc)}
builds=("build-gpu:OFF")
old_rev=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --no-verify) verify_off=1 ;;
    --old) old_rev=$2; shift ;;
    --old-production-only) old_production_only=1 ;;
    *) echo "scripts/gpu bundle: unknown argument $1" >&2; exit 64 ;;
  esac
  shift
done
[[ -n ${verify_off:-} ]] || builds+=("build-gpu-verify:ON")
targets=(reyes reyes_gpu_tests)

stage=$(mktemp -d /tmp/reyes-gpu-bundle.XXXXXX)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/bin" "$stage/verify/bin" "$stage/lib"
for b in "${builds[@]}"; do
  dir=${b%%:*}
  verify=${b##*:}
  if [[ ! -f $dir/build.ninja ]]; then
    cmake -S . -B "$dir" -G Ninja -DREYES_ENABLE_CUDA=ON -DREYES_VERIFICATION_BUILD="$verify" \
      -DCMAKE_CUDA_COMPILER=/usr/local/cuda/bin/nvcc -DCMAKE_BUILD_TYPE=Release >/dev/null
  fi
  ninja -C "$dir" -j"$jobs" "${targets[@]}"
  dest=$stage/bin
  [[ $verify == ON ]] && dest=$stage/verify/bin
  cp "$dir/bin/reyes" "$dir/tests/reyes_gpu_tests" "$dest/"
done
old_reused=""
if [[ -n $old_rev && -f .gpu-bundle/reyes-gpu.tar.xz ]]; then
  want=$(git rev-parse --short "$old_rev")
  have=$(tar -xJOf .gpu-bundle/reyes-gpu.tar.xz ./old/COMMIT 2>/dev/null || true)
  if [[ $have == "$want" ]]; then
    tar -C "$stage" -xJf .gpu-bundle/reyes-gpu.tar.xz ./old
    if [[ -n ${old_production_only:-} || -f $stage/old/verify/bin/reyes ]]; then
      old_reused=1
      echo "scripts/gpu bundle: old/ ($want) taken from the current bundle"
    else
      rm -rf "$stage/old"
    fi
  fi
fi
if [[ -n $old_rev && -z $old_reused ]]; then
  # The old commit in its own worktree, built the way its own CMake builds (reyes only).
  old_src=/tmp/reyes-old-$old_rev
  [[ -d $old_src ]] || git worktree add -f --detach "$old_src" "$old_rev" >/dev/null
  mkdir -p "$stage/old/bin" "$stage/old/verify/bin"
  old_builds=(OFF)
  [[ -n ${old_production_only:-} ]] || old_builds+=(ON)
  for v in "${old_builds[@]}"; do
    dir=$root/build-old-$old_rev-$v
    [[ -f $dir/build.ninja ]] || cmake -S "$old_src" -B "$dir" -G Ninja -DREYES_ENABLE_CUDA=ON \
      -DREYES_VERIFICATION_BUILD=$v -DCMAKE_CUDA_COMPILER=/usr/local/cuda/bin/nvcc \
      -DCMAKE_BUILD_TYPE=Release >/dev/null
    ninja -C "$dir" -j"$jobs" reyes
    dest=$stage/old/bin
    [[ $v == ON ]] && dest=$stage/old/verify/bin
    cp "$dir/bin/reyes" "$dest/"
  done
  git -C "$old_src" rev-parse --short HEAD >"$stage/old/COMMIT"
fi
# Shared libraries outside the base system (the device machine runs Ubuntu 24.04, whose libc,
# libstdc++ and libgcc_s are newer than Debian 12's, so those stay the system's).
for exe in "$stage"/bin/* "$stage"/verify/bin/* "$stage"/old/bin/* "$stage"/old/verify/bin/*; do
  ldd "$exe" | awk '/=> \//{print $3}'
done | sort -u | while read -r lib; do
  case $(basename "$lib") in
    libc.so*|libm.so*|libdl.so*|libpthread.so*|librt.so*|ld-linux*|libgcc_s.so*|libstdc++.so*) ;;
    *) cp -L "$lib" "$stage/lib/" ;;
  esac
done
git rev-parse --short HEAD >"$stage/COMMIT" 2>/dev/null || echo unknown >"$stage/COMMIT"
date -u +%Y-%m-%dT%H:%M:%SZ >"$stage/BUILT"
mkdir -p .gpu-bundle
tar -C "$stage" -cf - . | xz -T0 -6 >.gpu-bundle/reyes-gpu.tar.xz
size=$(stat -c %s .gpu-bundle/reyes-gpu.tar.xz)
echo "scripts/gpu bundle: .gpu-bundle/reyes-gpu.tar.xz $((size / 1024 / 1024)) MiB ($(ls "$stage/lib" | wc -l) libraries)"
if ((size > 60 * 1024 * 1024)); then
  echo "scripts/gpu bundle: bundle too large for the device machine (64 MiB with the working tree)" >&2
  exit 1
fi
