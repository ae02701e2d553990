# the CPU reference's scaling on the GPU machine's host (docs/benchmarks.md, "CPU scaling"): the
# whole `reyes render SCENE --resolution 1920x1080 --spp 16 --threads N -q` command timed for N
# = 1 2 4 8 16 (SCALING_THREADS), this build and the bundle's old one side by side, on the
# teapot and the coherent mbdof_teapot (SCALING_SCENES: tags teapot, coherent, domes_10k);
# --stats JSON (stage times) in cpu-scaling/; and the images of 1, 2, 7 and 16 threads compared
# byte for byte
mkdir -p "$R/cpu-scaling"
scripts/make-stress-scenes "$R/stress" >/dev/null
el "CPU scaling, whole render command: $(nproc) host cores"
for tag in ${SCALING_SCENES:-teapot coherent}; do
  case $tag in
    teapot) args="fixtures/teapot.rib" ;;
    coherent) args="fixtures/mbdof_teapot.rib --sampler coherent" ;;
    domes_10k) args="$R/stress/domes_10k.rib" ;;
    *) el "unknown scaling scene $tag"; continue ;;
  esac
  for n in ${SCALING_THREADS:-1 2 4 8 16}; do
    for side in new old; do
      bin=$rg/bin/reyes
      [[ $side == old ]] && bin=$rg/old/bin/reyes
      [[ -x $bin ]] || continue
      out=$R/cpu-scaling/$tag-$side-$n
      t0_ms=$(date +%s%3N)
      timeout 120 "$bin" render $args --resolution 1920x1080 --spp 16 --threads "$n" -q \
        --backend cpu --stats "$out.json" -o "/tmp/scaling-$tag-$side-$n.exr" >"$out.log" 2>&1
      rc=$?
      echo "$(($(date +%s%3N) - t0_ms))" >"$out.wall_ms"
      el "$tag $side threads $n rc=$rc wall $(cat "$out.wall_ms") ms"
    done
  done
  for n in 1 2 7 16; do
    [[ -f /tmp/scaling-$tag-new-$n.exr ]] ||
      timeout 120 "$rg/bin/reyes" render $args --resolution 1920x1080 --spp 16 --threads "$n" -q \
        --backend cpu -o "/tmp/scaling-$tag-new-$n.exr" >/dev/null 2>&1
  done
  for n in 2 7 16; do
    cmp -s "/tmp/scaling-$tag-new-1.exr" "/tmp/scaling-$tag-new-$n.exr" &&
      el "$tag: $n threads' image identical to 1 thread's" ||
      el "$tag: $n threads' image DIFFERS from 1 thread's"
  done
done
rm -f /tmp/scaling-*.exr
