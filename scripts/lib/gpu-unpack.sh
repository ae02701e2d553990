# Sourced by the scripts that run on the GPU machine. reyes_gpu_unpack unpacks
# .gpu-bundle/reyes-gpu.tar.xz into /tmp/reyes-gpu (REYES_GPU_DIR) once per bundle, under a
# lock: scripts started side by side in one call (the planted faults beside the production
# check) share one copy instead of one deleting the tree the other is running from. A stamp
# written after the unpack, not the binaries' own times (tar keeps the build's), says which
# bundle the tree holds.
REYES_GPU_DIR=/tmp/reyes-gpu
reyes_gpu_unpack() {
  local bundle=.gpu-bundle/reyes-gpu.tar.xz stamp=$REYES_GPU_DIR/.unpacked
  [[ -f $bundle ]] || { echo "no $bundle: build it with scripts/gpu-bundle and carry .gpu-bundle" >&2; return 1; }
  (
    flock 9
    if [[ ! -f $stamp || $bundle -nt $stamp ]]; then
      rm -rf "$REYES_GPU_DIR" && mkdir -p "$REYES_GPU_DIR" &&
        xz -dc "$bundle" | tar -C "$REYES_GPU_DIR" -xf - && touch "$stamp"
    fi
  ) 9>/tmp/reyes-gpu.lock
}
