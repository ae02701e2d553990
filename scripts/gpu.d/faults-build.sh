# faults-build: planted faults in GPU-only code: each patch in scripts/planted-faults.d/gpu/ is
# one realistic bug in gpu/src (the shared stage functions are covered by
# scripts/planted-faults on the CPU suite). Applies each patch in turn to a scratch worktree
# of HEAD (default /tmp/reyes-gpu-faults-wt, kept with its build between runs), builds
# reyes_gpu_tests in the verification build (strict IEEE: the GPU's stage outputs and colours
# must then equal the CPU's, so a fault that changes only a last bit shows, where the
# production build's tests allow tolerances) and packs one binary per fault into
# .gpu-faults/faults.tar.xz. `scripts/gpu run faults` runs them on the GPU machine.
#
#   scripts/gpu faults-build [WORKTREE]
# Sourced by scripts/gpu (in $root, with the arguments after "faults-build").
set -e
wt=${1:-/tmp/reyes-gpu-faults-wt}
export PATH=/usr/local/cuda/bin:$PATH
[[ -d $wt ]] || git worktree add -f --detach "$wt" HEAD >/dev/null
git -C "$wt" checkout -q --detach HEAD
git -C "$wt" reset -q --hard "$(git rev-parse HEAD)"
[[ -f $wt/build-verify/build.ninja ]] || cmake -S "$wt" -B "$wt/build-verify" -G Ninja \
  -DREYES_ENABLE_CUDA=ON -DREYES_VERIFICATION_BUILD=ON \
  -DCMAKE_CUDA_COMPILER=/usr/local/cuda/bin/nvcc -DCMAKE_BUILD_TYPE=Release >/dev/null
stage=$(mktemp -d /tmp/reyes-gpu-faults.XXXXXX)
trap 'rm -rf "$stage"' EXIT
for p in scripts/planted-faults.d/gpu/*.patch; do
  name=$(basename "$p" .patch)
  echo "[gpu-faults] $name" >&2
  git -C "$wt" apply "$root/$p"
  ninja -C "$wt/build-verify" -j"${JOBS:-2}" reyes_gpu_tests >/dev/null
  mkdir -p "$stage/$name"
  cp "$wt/build-verify/tests/reyes_gpu_tests" "$stage/$name/"
  grep -E '^# (stage|fault):' "$p" >"$stage/$name/FAULT"
  git -C "$wt" apply -R "$root/$p"
done
git rev-parse --short HEAD >"$stage/COMMIT"
mkdir -p .gpu-faults
tar -C "$stage" -cf - . | xz -T"${JOBS:-2}" -6 >.gpu-faults/faults.tar.xz
echo "scripts/gpu faults-build: .gpu-faults/faults.tar.xz $(du -m .gpu-faults/faults.tar.xz | cut -f1) MiB" >&2
